"""Bad input raises ValueError naming the field, the value and the accepted range (never a crash)."""
import re

import pytest

import tava

THETA = tava.TrustParams(60, 30, 15, 35)


def raises(call, *parts):
    with pytest.raises(ValueError) as e:
        call()
    for part in parts:
        assert re.search(part, str(e.value)), f"{part!r} not in {str(e.value)!r}"


def test_solve():
    raises(lambda: tava.solve(1.5, THETA), "after_scan", "1.5", r"\[0, 1\]")
    raises(lambda: tava.solve(float("nan"), THETA), "after_scan", "nan", r"\[0, 1\]")
    raises(lambda: tava.solve(0.3, THETA, sites_left=0), "sites_left", "0", r"\[1, 10000\]")
    raises(lambda: tava.solve(0.3, THETA, robot_health_weight=1.2), "robot_health_weight", "1.2")
    raises(lambda: tava.solve(0.3, THETA, model_health_weight=-0.5), "model_health_weight", "-0.5")
    raises(lambda: tava.solve(0.3, tava.TrustParams(60, -5, 15, 35)), "theta.beta0", "-5")
    raises(lambda: tava.TrustParams([1, 2, 3]), "theta", "3 values", "expected 4")
    raises(lambda: tava.solve(0.3, THETA, gamma=2), "gamma", "2", r"\[0, 1\]")
    raises(lambda: tava.solve(0.3, THETA, kappa=float("inf")), "kappa", "inf")
    raises(lambda: tava.solve(0.3, THETA, behaviour="x"), "behaviour", "'x'", "brd")
    raises(lambda: tava.solve(0.3, THETA, successes=-1), "successes", "-1")
    raises(lambda: tava.solve(0.3, THETA, health_cost=-1), "health_cost", "-1", r"\[0, 1e\+06\]")


def test_irl_and_fit():
    raises(lambda: tava.irl([(0, 2, 0.5, 0.5)]), "action", "2", "0 or 1")
    raises(lambda: tava.irl([(0, 1, 1.5, 0.5)]), "trust", "1.5", r"\[0, 1\]")
    raises(lambda: tava.irl([(0, 1, 0.5)]), "observations #1", "4 values")
    raises(lambda: tava.WeightBelief(step=0.3), "step")
    raises(lambda: tava.WeightBelief(step=0), "step", "0", r"\[1e-04, 1\]")
    raises(lambda: tava.WeightBelief(prior="nowhere.json"), "nowhere.json")
    raises(lambda: tava.fit_trust(-0.1), "initial", "-0.1", r"\[0, 1\]")
    raises(lambda: tava.fit_trust(0.5, [(1, 1.5)]), "site 1", "trust", "1.5")
    raises(lambda: tava.fit_trust(0.5, [(2, 0.5)]), "site 1", "performance", "2")
    raises(lambda: tava.fit_trust(0.5, estimation="bayes"), "estimation", "bayes")


def test_session():
    raises(lambda: tava.Session("exp2", "clever", initial_trust=0.5), "strategy", "clever")
    raises(lambda: tava.Session("nowhere.toml", initial_trust=0.5), "nowhere.toml")
    raises(lambda: tava.Session(initial_trust=1.5), "1.5")
    raises(lambda: tava.Session(initial_trust=0.5, mission=4), "mission", "4", r"\[1, 3\]")
    raises(lambda: tava.Session(initial_trust=0.5, sites=0), "sites", "0")
    raises(lambda: tava.Session(initial_trust=0.5, prior_threats=[0.5, 1.5]), "prior threat", "1.5")
    raises(lambda: tava.Session("exp2", "aligned", initial_trust=0.5), "robot_health_weight", "aligned")
    s = tava.Session(initial_trust=0.5, sites=2)
    raises(lambda: s.prompt(2.0), "2")
    s.prompt(0.5)
    raises(lambda: s.submit(2, 0, 0.5), "action", "2", r"\[0, 1\]")
    raises(lambda: s.submit(0, 2, 0.5), "threat", "2", r"\[0, 1\]")
    raises(lambda: s.submit(0, 0, -0.5), "-0.5")
    s.submit(0, 0, 0.5)  # the failed submits changed nothing
    assert s.site == 1


def test_simulate_and_read():
    raises(lambda: tava.simulate(participants=0), "participants", "0", r"\[1, 100000000\]")
    raises(lambda: tava.simulate(seed=-1), "seed", "-1")
    raises(lambda: tava.simulate(threads=0), "threads", "0", r"\[1, 256\]")
    raises(lambda: tava.simulate("exp9"), "exp9")
    raises(lambda: tava.read_study("/nonexistent-folder"), "/nonexistent-folder", "missions.csv")
