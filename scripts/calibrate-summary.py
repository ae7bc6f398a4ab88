#!/usr/bin/env python3
"""The README's calibration tables from a run of scripts/calibrate-paper.sh: calibrate-summary.py OUT CHOSEN FAMILY..."""
import csv
import json
import os
import sys

out, chosen, families = sys.argv[1], sys.argv[2], sys.argv[3:]
NAMES = {"average_trust": "average trust", "end_trust": "end trust", "agreements": "agreements",
         "performance": "performance"}
SHORT = {"non-learner": "non-learner", "non-adaptive-learner": "non-adaptive", "adaptive-learner": "adaptive"}


def load(family, direction):
    with open(os.path.join(out, "families", f"{family}-{direction}.json")) as f:
        return json.load(f)


def inside(rows):
    return sum(1 for r in rows if r["inside"])


print("| family | k | fit on Exp 1: D | → Exp 2: D | rows inside | fit on Exp 2: D | → Exp 1: D | rows inside |")
print("|---|---|---|---|---|---|---|---|")
for family in families:
    f, r = load(family, "forward"), load(family, "reverse")
    print(f"| {family}{' (chosen)' if family == chosen else ''} | {len(f['parameters'])} | {f['distance']:.1f} | "
          f"{f['validate']['fitted_distance']:.1f} | {inside(f['validate']['fitted'])} of {len(f['validate']['fitted'])} | "
          f"{r['distance']:.1f} | {r['validate']['fitted_distance']:.1f} | "
          f"{inside(r['validate']['fitted'])} of {len(r['validate']['fitted'])} |")
d = load(chosen, "forward")
print(f"\nDefault population (no fit): D against Exp 2 {d['validate']['default_distance']:.1f}, "
      f"{inside(d['validate']['default'])} of 12 inside; against Exp 1 "
      f"{load(chosen, 'reverse')['validate']['default_distance']:.1f}, "
      f"{inside(load(chosen, 'reverse')['validate']['default'])} of 12 inside.\n")

for direction, label in (("forward", "fitted on Exp 1"), ("reverse", "fitted on Exp 2")):
    doc = load(chosen, direction)
    print(f"**{chosen}, {label}** ({doc['se_method']}; distance {doc['distance']:.1f}, start "
          f"{doc['start_distance']:.1f}, {doc['evaluations']} evaluations):\n")
    print("| parameter | value | SE | bounds |")
    print("|---|---|---|---|")
    for p in doc["parameters"]:
        se = f"{p['se']:.3g}" if "se" in p else "—"
        print(f"| `{p['name']}` | {p['value']:.4g} | {se} | {p['lo']:g} – {p['hi']:g} |")
    print()
    print("| measure | strategy | paper | 95 % CI | default population | fitted |")
    print("|---|---|---|---|---|---|")
    for a, b in zip(doc["validate"]["default"], doc["validate"]["fitted"]):
        fmt = "{:.2f}"
        print(f"| {NAMES[a['measure']]} | {SHORT.get(a['strategy'], a['strategy'])} | {fmt.format(a['target_mean'])} | "
              f"{fmt.format(a['ci'][0])} – {fmt.format(a['ci'][1])} | {fmt.format(a['sim_mean'])} "
              f"{'inside' if a['inside'] else 'outside'} | {fmt.format(b['sim_mean'])} "
              f"{'inside' if b['inside'] else 'outside'} |")
    print(f"| **rows inside** | | | | **{inside(doc['validate']['default'])} of 12** | "
          f"**{inside(doc['validate']['fitted'])} of 12** |\n")

power = os.path.join(out, "power", "power.csv")
if os.path.exists(power):
    with open(power) as f:
        for row in csv.DictReader(f):
            if row["measure"] == "performance":
                p = float(row["power"])
                print(f"Exp 2 predicted by the Exp 1 fit, {row['replications']} simulated replications of "
                      f"{row['participants']} participants: the RM-ANOVA on performance is not significant "
                      f"(p ≥ .05) in {100 * (1 - p):.0f} % of them (power {p:.2f}).\n")
with open(os.path.join(out, "times.txt")) as f:
    print("Times: " + "; ".join(line.strip() for line in f))
