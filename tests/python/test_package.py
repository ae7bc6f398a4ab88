"""read_study of a study package: participants.csv and events.csv, the column types of its datapackage.json, a
folder and its zip alike (docs/data.md, "The study package")."""
import json
import zipfile

import numpy as np

import tava
from tava import _tava


def _columns(table):
    return [name for name, _ in _tava._columns()[table]]


def _package(folder, cli):
    cli("simulate", "--participants", 2, "--seed", 4, "--out", folder)
    header = _columns("participants")
    row = {c: "" for c in header}
    row.update(study="s", participant="p00001", source="human", pilot="0", excluded="1", status="active",
               started_at="2026-12-15T13:04:05.678Z", device="phone", flag_fast="0", hidden_s="1.5", reloads="2",
               flag_hidden="0", tab_conflicts="0")
    (folder / "participants.csv").write_text(",".join(header) + "\n" + ",".join(row[c] for c in header) + "\n")
    (folder / "events.csv").write_text(",".join(_columns("events")) + "\n"
                                       's,p00001,2026-12-15T13:04:05.678Z,12.5,1,3,choice,"{""action"":1}"\n'
                                       "s,p00001,2026-12-15T13:04:06.000Z,,,,answer,{}\n")
    descriptor = json.loads((folder / "datapackage.json").read_text())
    out = json.loads(cli("codebook", "--json").stdout)
    descriptor["resources"] += [r for r in out["resources"] if r["path"] in ("participants.csv", "events.csv")]
    (folder / "datapackage.json").write_text(json.dumps(descriptor))
    return folder


def test_reads_participants_and_events_with_the_package_types(tmp_path, cli):
    d = tava.read_study(_package(tmp_path, cli), as_frame=False)
    p, e = d.participants, d.events
    assert list(p.dtype.names) == _columns("participants") and len(p) == 1
    assert p.dtype["excluded"] == np.int64 and p["excluded"][0] == 1
    assert p.dtype["hidden_s"] == np.float64 and p["hidden_s"][0] == 1.5
    assert p.dtype["viewport_width"] == np.float64 and np.isnan(p["viewport_width"][0])  # integer, empty: NaN
    assert p["started_at"][0] == "2026-12-15T13:04:05.678Z" and p["device"][0] == "phone"
    assert e.dtype["client_ms"] == np.float64 and e["client_ms"][0] == 12.5 and np.isnan(e["client_ms"][1])
    assert json.loads(e["detail"][0]) == {"action": 1} and list(e["event"]) == ["choice", "answer"]
    assert d.datapackage["resources"][0]["path"] == "missions.csv"
    assert d.trials.dtype["threat"] == np.int64 and d.missions.dtype["performance"] == np.float64


def test_a_zip_reads_as_its_folder(tmp_path, cli):
    folder = _package(tmp_path / "pkg", cli)
    archive = tmp_path / "package.zip"
    with zipfile.ZipFile(archive, "w") as z:
        for f in folder.iterdir():
            z.write(f, f.name)
    a, b = tava.read_study(folder, as_frame=False), tava.read_study(archive, as_frame=False)
    for name in ("missions", "trials", "participants", "events"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype
        for column in x.dtype.names:
            if x.dtype[column] == np.float64:
                assert np.array_equal(x[column], y[column], equal_nan=True)
            else:
                assert list(x[column]) == list(y[column])
    assert a.study_toml == b.study_toml and a.study_toml.startswith("# tava study file")
