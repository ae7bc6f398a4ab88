"""The study tables of data.md as NumPy structured arrays or pandas DataFrames.

Column types follow the schema of ../shared/design/data.md (libs/study/dataset.hpp writes the files):
text columns are Python ``str`` (object), counts and 0/1 flags ``int64``, measures ``float64`` with an empty
cell (a human-only or simulated-only column) read as NaN. Columns added later are read as numbers when every
cell is one, else as text.
"""

import csv
import io
import os

_TEXT, _INT, _FLOAT = "O", "<i8", "<f8"

MISSIONS = {
    "study": _TEXT, "participant": _TEXT, "source": _TEXT, "mission": _INT, "strategy": _TEXT, "prior": _TEXT,
    "layout_seed": "<u8", "sites": _INT, "preference_health": _FLOAT, "initial_trust": _FLOAT,
    "average_trust": _FLOAT, "end_trust": _FLOAT, "agreements": _INT, "end_health": _FLOAT,
    "time_used_s": _FLOAT, "performance": _FLOAT, "muir_trust": _FLOAT, "reliance_intentions": _FLOAT,
    "workload": _FLOAT, "estimated_health_weight": _FLOAT, "true_health_weight": _FLOAT, "true_alpha0": _FLOAT,
    "true_beta0": _FLOAT, "true_v_s": _FLOAT, "true_v_f": _FLOAT, "true_kappa": _FLOAT,
}

TRIALS = {
    "study": _TEXT, "participant": _TEXT, "source": _TEXT, "mission": _INT, "strategy": _TEXT, "site": _INT,
    "prior_threat": _FLOAT, "after_scan": _FLOAT, "threat": _INT, "recommendation": _INT, "action": _INT,
    "agreed": _INT, "success": _INT, "trust_report": _FLOAT, "trust_estimate": _FLOAT,
    "health_weight_estimate": _FLOAT, "alpha0": _FLOAT, "beta0": _FLOAT, "v_s": _FLOAT, "v_f": _FLOAT,
    "health": _FLOAT, "time_s": _FLOAT, "decision_ms": _FLOAT, "trust_fit_converged": _INT,
}

# `response` is a number or text (data.md), so it stays text.
QUESTIONNAIRES = {
    "study": _TEXT, "participant": _TEXT, "mission": _INT, "strategy": _TEXT, "instrument": _TEXT,
    "item": _TEXT, "response": _TEXT, "position": _INT,
}

SCHEMAS = {"missions": MISSIONS, "trials": TRIALS, "questionnaires": QUESTIONNAIRES}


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
    values = []
    for row, c in enumerate(cells, start=2):
        if c == "":
            raise ValueError(f"{source}: column {name}, line {row}: empty, expected an integer")
        try:
            values.append(int(c))
        except ValueError:
            raise ValueError(f"{source}: column {name}, line {row}: '{c}' is not an integer") from None
    return np.array(values, dtype=dtype), dtype


def parse_table(text, table, source, as_frame=None):
    """A CSV text of data.md's table `table` as a structured array, or a DataFrame (as_frame=None: when
    pandas is installed)."""
    schema = SCHEMAS[table]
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


def read_table(path, table, as_frame=None):
    with open(path, encoding="utf-8", newline="") as f:
        return parse_table(f.read(), table, os.fspath(path), as_frame)
