"""Timing of the Python module against the C++ core (figures in bench/README.md). Not a test.

    PYTHONPATH=build/python python3 bench/python_session.py [--missions 200]

Measures, each as the median over many calls:
  prompt_cached  Session.prompt(s) again with the same scan: the Session returns its open prompt without
                 solving, so this is the Python call overhead itself (argument conversion, the Prompt copy back)
  site_decision  submit() + the next prompt(), as BM_SiteDecision of bench_core.cpp times it in C++
  mission        a whole 40-site adaptive-learner mission driven from Python (Session construction included),
                 with a Python participant answering (as BM_Mission in C++, whose participant is C++)
"""
import argparse
import random
import statistics
import time

import tava

parser = argparse.ArgumentParser()
parser.add_argument("--missions", type=int, default=200)
args = parser.parse_args()

rng = random.Random(1)
clock = time.perf_counter_ns

cached, site, mission = [], [], []
for m in range(args.missions):
    start_mission = clock()
    s = tava.Session("exp2", "adaptive-learner", initial_trust=0.7, sites=40)
    scans = [rng.betavariate(4, 28) if rng.random() > 0.575 else 1 - rng.betavariate(4, 28) for _ in range(40)]
    p = s.prompt(scans[0])
    for i in range(40):
        t0 = clock()
        p = s.prompt(scans[i])
        cached.append(clock() - t0)
        action = p.recommendation if rng.random() < 0.7 else 1 - p.recommendation
        report = round(rng.betavariate(60, 30) * 50) / 50
        t0 = clock()
        s.submit(action, int(scans[i] > 0.5), report)
        if not s.finished:
            s.prompt(scans[i + 1])
        site.append(clock() - t0)
    mission.append(clock() - start_mission)


def show(name, samples, unit, scale):
    samples = sorted(samples)
    print(f"{name:14s} median {statistics.median(samples) / scale:9.2f} {unit}   "
          f"p95 {samples[len(samples) * 95 // 100] / scale:9.2f} {unit}   n = {len(samples)}")


print(f"tava {tava.__version__}, {args.missions} missions of 40 sites, adaptive learner, exp2")
show("prompt_cached", cached, "us", 1e3)
show("site_decision", site, "us", 1e3)
show("mission", mission, "ms", 1e6)
