"""tava.simulate's shards and tava.sweep's shares: on a dask.distributed LocalCluster (in-process, no network)
they give the frames of one run, and the sweep's table is the bytes `tava sweep` writes."""
import os

import pytest

import tava
from tava import _tava

pd = pytest.importorskip("pandas")
distributed = pytest.importorskip("distributed")

VARY = {"population.kappa": [0.1, 1.0], "model.gamma": "0.8:0.9:3"}
GRID = dict(vary=VARY, participants=(3, 4), replications=2, seed=5)


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(processes=False, n_workers=2, threads_per_worker=1,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as c:
        yield c


def test_simulate_shards_on_a_local_cluster_are_one_run(client):
    one = tava.simulate("exp2", participants=7, seed=3, threads=1, as_frame=True)
    futures = [client.submit(tava.simulate, "exp2", 7, 3, 1, True, (i, 3), pure=False) for i in (1, 2, 3)]
    parts = client.gather(futures)
    assert [len(p.missions) for p in parts] == [6, 6, 9]  # participants 1-2, 3-4, 5-7 x 3 missions
    pd.testing.assert_frame_equal(pd.concat([p.missions for p in parts], ignore_index=True), one.missions)
    pd.testing.assert_frame_equal(pd.concat([p.trials for p in parts], ignore_index=True), one.trials)


def test_sweep_shares_on_a_local_cluster_are_one_run(client):
    one = tava.sweep("exp2", **GRID, threads=1, as_frame=True)
    assert len(one) == 12 * len(set(one["measure"])) * 3
    assert list(one.columns[:4]) == ["cell", "population.kappa", "model.gamma", "participants"]
    assert sorted(set(one["model.gamma"])) == [0.8, 0.85, 0.9]
    futures = [client.submit(tava.sweep, "exp2", task=(i, 4), threads=1, pure=False, **GRID) for i in (1, 2, 3, 4)]
    shares = client.gather(futures)
    assert [len(s.cells) for s in shares] == [3, 3, 3, 3]
    pd.testing.assert_frame_equal(tava.merge_sweep(reversed(shares), as_frame=True), one)


def test_the_sweep_table_is_the_bytes_of_tava_sweep(cli, tmp_path):
    cli("sweep", "--vary", "population.kappa=0.1,1", "--vary", "model.gamma=0.8:0.9:3", "--participants", "3,4",
        "--replications", "2", "--seed", "5", "--out", tmp_path / "cli")
    share = tava.sweep("exp2", **GRID, task=(1, 1))
    text, _ = _tava._sweep_csv(share.sweep, share.cells)
    with open(tmp_path / "cli" / "sweep.csv", encoding="utf-8", newline="") as f:
        assert text == f.read()
    cells = sorted(os.listdir(tmp_path / "cli" / "cells"))
    assert len(cells) == 12
    with open(tmp_path / "cli" / "cells" / cells[4], encoding="utf-8") as f:
        assert f.read() == share.cells[4]


def test_a_missing_share_or_another_sweep_is_refused():
    shares = [tava.sweep("exp2", **GRID, task=(i, 3)) for i in (1, 3)]
    with pytest.raises(ValueError, match=r"cell 5 of 12 is in none of them"):
        tava.merge_sweep(shares)
    other = tava.sweep("exp2", **{**GRID, "seed": 6}, task=(2, 3))
    with pytest.raises(ValueError, match="different sweeps"):
        tava.merge_sweep([shares[0], other, shares[1]])
    with pytest.raises(ValueError, match=r"--vary model\.gamma: 1\.5 is outside \[0, 1\]"):
        tava.sweep("exp2", vary={"model.gamma": [0.5, 1.5]}, participants=(3,), replications=1)
    with pytest.raises(ValueError, match=r"task: I 4 is outside \[1, 3\]"):
        tava.sweep("exp2", **GRID, task=(4, 3))
