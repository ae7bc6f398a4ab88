"""simulate: the CLI's CSVs byte for byte; the tables' values and types; the data reader; Ctrl-C."""
import os
import signal
import subprocess
import sys

import numpy as np
import pytest

import tava
from tava import _tava, _tables


@pytest.fixture(scope="module")
def cli_exp2(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("exp2")
    cli("simulate", "--study", "exp2", "--participants", "24", "--seed", "1", "--threads", "2", "--out", out)
    return out


def test_csv_bytes_are_the_clis(cli_exp2):
    for threads in (1, 2):
        missions, trials, toml = _tava._simulate_csv("exp2", 24, 1, threads)
        assert missions.encode() == (cli_exp2 / "missions.csv").read_bytes()
        assert trials.encode() == (cli_exp2 / "trials.csv").read_bytes()
        assert toml.encode() == (cli_exp2 / "study.toml").read_bytes()


def test_tables_are_the_files_values(cli_exp2):
    for as_frame in (False, True):
        ours = tava.simulate("exp2", participants=24, seed=1, as_frame=as_frame)
        theirs = tava.read_study(cli_exp2, as_frame=as_frame)
        for name in ("missions", "trials"):
            a, b = getattr(ours, name), getattr(theirs, name)
            if as_frame:
                import pandas

                pandas.testing.assert_frame_equal(a, b, check_exact=True)
            else:
                assert a.dtype == b.dtype and len(a) == len(b)
                for col in a.dtype.names:
                    assert np.array_equal(a[col], b[col], equal_nan=a.dtype[col].kind == "f"), col
        assert theirs.questionnaires is None and ours.study_toml == theirs.study_toml


def test_schema_types(cli_exp2):
    d = tava.read_study(cli_exp2, as_frame=False)
    m, t = d.missions, d.trials
    assert len(m) == 24 * 3 and len(t) == 24 * 3 * 40
    assert m.dtype["participant"] == object and m["participant"][0] == "sim-000001"
    assert m.dtype["mission"] == np.int64 and m.dtype["layout_seed"] == np.uint64
    assert m.dtype["average_trust"] == np.float64 and np.isnan(m["muir_trust"]).all()
    assert t.dtype["site"] == np.int64 and t["site"].min() == 1 and t["site"].max() == 40
    assert set(t["strategy"]) == {"non-learner", "non-adaptive-learner", "adaptive-learner"}
    assert np.isnan(t["decision_ms"]).all() and set(t["trust_fit_converged"]) <= {0, 1}
    assert list(m.dtype.names) == _tava._headers()[0].strip().split(",")


def test_questionnaires_and_quoting(tmp_path):
    (tmp_path / "missions.csv").write_text(_tava._headers()[0])
    (tmp_path / "trials.csv").write_text(_tava._headers()[1])
    (tmp_path / "questionnaires.csv").write_text(
        "study,participant,mission,strategy,instrument,item,response,position\n"
        's,p1,1,adaptive-learner,muir,muir_1,70,1\ns,p1,0,,demographics,comment,"fine, ""really""",2\n')
    d = tava.read_study(tmp_path, as_frame=False)
    assert len(d.missions) == 0 and len(d.trials) == 0
    q = d.questionnaires
    assert q.dtype["mission"] == np.int64 and list(q["response"]) == ["70", 'fine, "really"']
    assert list(q["position"]) == [1, 2]
    # As the server exports them: no mission before the missions, no position for the preference slider.
    (tmp_path / "questionnaires.csv").write_text(
        "study,participant,mission,strategy,instrument,item,response,position\n"
        "s,p1,,,demographics,age,23,1\ns,p1,1,aligned,preference,health,0.7,\n")
    q = tava.read_study(tmp_path, as_frame=False).questionnaires
    assert q.dtype["mission"] == np.float64 and np.isnan(q["mission"][0]) and q["mission"][1] == 1
    assert q["position"][0] == 1 and np.isnan(q["position"][1])


def test_read_errors_name_the_file_and_line(tmp_path):
    (tmp_path / "missions.csv").write_text(_tava._headers()[0] + "x\n")
    (tmp_path / "trials.csv").write_text(_tava._headers()[1])
    with pytest.raises(ValueError, match=r"missions.csv: line 2 has 1 fields, the header 27"):
        tava.read_study(tmp_path)


def test_imports_and_simulates_without_pandas():
    code = ("import sys; sys.modules['pandas'] = None\n"
            "import numpy, tava\n"
            "d = tava.simulate('exp1', participants=2, seed=3)\n"
            "assert isinstance(d.missions, numpy.ndarray) and len(d.trials) == 240\n"
            "try:\n    tava.simulate(participants=1, as_frame=True)\nexcept ValueError as e:\n"
            "    assert 'pandas' in str(e)\nelse:\n    raise SystemExit('no error')\n")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_works_from_any_folder(tmp_path):
    done = subprocess.run([sys.executable, "-c", "import tava; print(tava.__version__, tava.__file__)"],
                          cwd=tmp_path, capture_output=True, text=True, check=True)
    assert done.stdout.split()[0] == tava.__version__


def test_ctrl_c_interrupts_a_long_run():
    code = ("import sys, tava\nprint('started', flush=True)\n"
            "tava.simulate('exp2', participants=10000000, seed=1, threads=1)\n")
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    import time

    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    try:
        _, err = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        p.kill()
        raise AssertionError("SIGINT did not stop tava.simulate")
    assert p.returncode != 0 and "KeyboardInterrupt" in err
