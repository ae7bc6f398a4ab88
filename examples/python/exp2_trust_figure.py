"""(b) Notebook-style: simulate exp2 and draw mean trust over the sites per strategy.

    PYTHONPATH=build/python python3 examples/python/exp2_trust_figure.py [--participants 24] [--out out/exp2-trust.png]

Uses pandas when installed (Debian: python3-pandas) and matplotlib to draw (python3-matplotlib); without
matplotlib it prints the table instead.
"""
import argparse

import numpy as np

import tava

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--participants", type=int, default=24)
parser.add_argument("--seed", type=int, default=1)
parser.add_argument("--out", default="exp2-trust.png")
args = parser.parse_args()

# %% Simulate the paper's experiment 2 (uniform prior, robot weight 0.5): the same values `tava simulate` writes.
data = tava.simulate("exp2", participants=args.participants, seed=args.seed, as_frame=False)
trials = data.trials
strategies = ["non-learner", "non-adaptive-learner", "adaptive-learner"]
sites = np.arange(1, trials["site"].max() + 1)

# %% Mean trust report per strategy and site.
curves = {}
for strategy in strategies:
    chosen = trials[trials["strategy"] == strategy]
    curves[strategy] = np.array([chosen["trust_report"][chosen["site"] == i].mean() for i in sites])

# %% Draw (or print).
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    plt = None

if plt is None:
    print("site  " + "  ".join(f"{s:>20}" for s in strategies))
    for i, site in enumerate(sites):
        print(f"{site:4d}  " + "  ".join(f"{curves[s][i]:20.3f}" for s in strategies))
else:
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for strategy in strategies:
        ax.plot(sites, curves[strategy], label=strategy)
    ax.set_xlabel("site")
    ax.set_ylabel("mean trust report")
    ax.set_ylim(0, 1)
    ax.set_title(f"exp2, {args.participants} simulated participants (seed {args.seed})")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")
for strategy in strategies:
    print(f"{strategy}: end-of-mission trust {curves[strategy][-1]:.2f}")
