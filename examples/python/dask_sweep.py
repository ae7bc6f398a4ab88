"""A sweep's shares and a simulation's shards on a dask.distributed cluster (docs/python.md).

    python3 examples/python/dask_sweep.py [--scheduler ADDRESS] [--tasks N]

Without --scheduler: a LocalCluster in this process (two workers, no network). Each share runs where dask puts it;
the merged table is the one `tava sweep` writes with the same options, whatever the workers.
"""
import argparse

import distributed

import tava

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--scheduler", help="a running dask scheduler (e.g. tcp://127.0.0.1:8786)")
parser.add_argument("--tasks", type=int, default=4, help="shares of the sweep's cells")
parser.add_argument("--replications", type=int, default=10)
args = parser.parse_args()

grid = dict(vary={"population.kappa": [0.1, 0.5, 1.0], "model.gamma": "0.8:0.9:3"}, participants=(6, 12),
            replications=args.replications, seed=1)
if args.scheduler:
    client = distributed.Client(args.scheduler)
else:
    cluster = distributed.LocalCluster(processes=False, n_workers=2, threads_per_worker=1, dashboard_address=None)
    client = distributed.Client(cluster)
with client:
    futures = [client.submit(tava.sweep, "exp2", task=(i, args.tasks), threads=1, pure=False, **grid)
               for i in range(1, args.tasks + 1)]
    table = tava.merge_sweep(client.gather(futures), as_frame=True)
    shards = client.gather([client.submit(tava.simulate, "exp2", 24, 1, 1, True, (i, args.tasks), pure=False)
                            for i in range(1, args.tasks + 1)])
missions = sum(len(s.missions) for s in shards)
power = table[table["measure"] == "end_trust"].drop_duplicates("cell")
print(f"sweep: {table['cell'].nunique()} cells in {args.tasks} shares; simulate: {missions} mission rows")
print(power[["population.kappa", "model.gamma", "participants", "power"]].to_string(index=False))
