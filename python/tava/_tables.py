"""The study tables of data.md as NumPy structured arrays or pandas DataFrames.

Column types are those of libs/study/dataset.hpp's column tables (which write the files of data.md):
text columns are Python ``str`` (object), counts and 0/1 flags ``int64``, measures ``float64`` with an empty
cell (a human-only or simulated-only column) read as NaN; an integer column with empty cells (questionnaires.csv's
``mission`` of the answers before the missions, ``position`` of the preference slider) is ``float64`` with NaN. Columns added later are read as numbers when every
cell is one, else as text.
"""

import csv
import io
import os

from . import _tava

_TEXT, _INT, _FLOAT = "O", "<i8", "<f8"
_DTYPES = {"text": _TEXT, "int": _INT, "uint": "<u8", "float": _FLOAT}

# {table: {column: dtype}}, from the C++ type of each column (libs/study/dataset.hpp, via _tava._columns()).
SCHEMAS = {table: {name: _DTYPES[kind] for name, kind in columns} for table, columns in _tava._columns().items()}


def _pandas():
    try:
        import pandas
    except ImportError:
        return None
    return pandas


def _is_number(cell):
    try:
        float(cell)
        return True
    except ValueError:
        return False


def _column(name, cells, dtype, source):
    import numpy as np

    if dtype is None:
        dtype = _FLOAT if all(c == "" or _is_number(c) for c in cells) else _TEXT
    if dtype == _TEXT:
        return np.array(cells, dtype=object), dtype
    if dtype == _FLOAT:
        try:
            return np.array([float(c) if c != "" else np.nan for c in cells], dtype=np.float64), dtype
        except ValueError as e:
            raise ValueError(f"{source}: column {name}: {e}") from None
    if "" in cells:  # an optional integer column with empty cells (e.g. a demographics row's mission): NaN
        try:
            return np.array([float(c) if c != "" else np.nan for c in cells], dtype=np.float64), _FLOAT
        except ValueError as e:
            raise ValueError(f"{source}: column {name}: {e}") from None
    values = []
    for row, c in enumerate(cells, start=2):
        try:
            values.append(int(c))
        except ValueError:
            raise ValueError(f"{source}: column {name}, line {row}: '{c}' is not an integer") from None
    return np.array(values, dtype=dtype), dtype


# Table Schema types (a package's datapackage.json, docs/data.md) as the dtypes above: datetime and object (JSON
# text) stay text.
_TABLE_SCHEMA = {"string": _TEXT, "datetime": _TEXT, "object": _TEXT, "integer": _INT, "number": _FLOAT}


def package_schemas(descriptor):
    """{table: {column: dtype}} from a Data Package descriptor (datapackage.json as a dict)."""
    out = {}
    for resource in descriptor.get("resources", []):
        name = os.path.splitext(os.path.basename(resource.get("path", "")))[0]
        fields = resource.get("schema", {}).get("fields", [])
        out[name] = {f["name"]: _TABLE_SCHEMA.get(f.get("type"), None) for f in fields}
    return out


def parse_table(text, table, source, as_frame=None, schema=None):
    """A CSV text of data.md's table `table` as a structured array, or a DataFrame (as_frame=None: when
    pandas is installed). `schema`: {column: dtype} of a package (its datapackage.json) for the columns the
    column tables do not know (a study's questionnaire columns)."""
    schema = {**(schema or {}), **SCHEMAS.get(table, {})}  # the column tables' own types (uint too) first
    rows = list(csv.reader(io.StringIO(text, newline="")))
    if not rows:
        raise ValueError(f"{source}: empty file, expected a header row")
    header, body = rows[0], rows[1:]
    for line, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise ValueError(f"{source}: line {line} has {len(row)} fields, the header {len(header)}")
    import numpy as np

    columns, dtypes = [], []
    for j, name in enumerate(header):
        values, dtype = _column(name, [row[j] for row in body], schema.get(name), source)
        columns.append(values)
        dtypes.append((name, dtype))
    pandas = _pandas() if as_frame is None else (_pandas() if as_frame else None)
    if as_frame and pandas is None:
        raise ValueError("as_frame: True needs pandas (Debian: python3-pandas), which is not installed")
    if pandas is not None:
        return pandas.DataFrame({name: values for (name, _), values in zip(dtypes, columns)}, columns=header)
    out = np.empty(len(body), dtype=np.dtype(dtypes))
    for (name, _), values in zip(dtypes, columns):
        out[name] = values
    return out


def read_table(path, table, as_frame=None, schema=None):
    with open(path, encoding="utf-8", newline="") as f:
        return parse_table(f.read(), table, os.fspath(path), as_frame, schema)
