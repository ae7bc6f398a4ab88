"""The agent: solve, IRL, trust fit and Session — known answers of the C++ tests, and the CLI's answers."""
import math
import os

import pytest

import tava

THETA = tava.TrustParams(3, 2, 1, 3)


def test_version_is_the_projects(cli):
    assert tava.__version__ == cli("--version").stdout.split()[-1]


# ---- solve: Mdp.OneSiteIsMyopic and Mdp.TwoSitesByHand of tests/core/mdp_test.cpp -----------------------------

def test_one_site_by_hand():
    sol = tava.solve(0.3, THETA, sites_left=1, robot_health_weight=0.8, kappa=0)
    assert sol.q == pytest.approx([-2.32, -2.08], abs=1e-12)
    assert sol.recommendation == 1 and sol.action == scenario_action(1)
    assert sol.trust == pytest.approx(0.6, abs=1e-15)
    q0 = 1 / (1 + math.exp(0.08))
    sol = tava.solve(0.3, THETA, sites_left=1, robot_health_weight=0.8)
    assert sol.q[0] == pytest.approx(0.6 * -2.4 + 0.4 * (q0 * -2.4 + (1 - q0) * -2.0), abs=1e-12)
    sol = tava.solve(0.3, THETA, sites_left=1, robot_health_weight=0.5, model_health_weight=0.8,
                     behaviour="disuse")
    assert sol.q == pytest.approx([-2.9, -5.0], abs=1e-12)
    sol = tava.solve(0.3, THETA, sites_left=1, robot_health_weight=0.8, kappa=0, successes=2, failures=1)
    assert sol.trust == pytest.approx(0.5, abs=1e-15)


def scenario_action(index):
    return tava.Scenario().actions[index]


def test_two_sites_by_hand():
    sol = tava.solve(0.3, THETA, sites_left=2, prior_threat=0.5, robot_health_weight=0.8, kappa=0)
    assert sol.q == pytest.approx([-4.49875, -4.36375], abs=1e-12)
    assert sol.recommendation == 1
    myopic = tava.solve(0.3, THETA, sites_left=2, prior_threat=0.5, robot_health_weight=0.8, kappa=0, gamma=0)
    assert myopic.q == pytest.approx([-2.32, -2.08], abs=1e-12)


def threshold(sites_left, **kw):
    """The after-scan level at which the recommendation turns from 0 (alone) to 1 (the armored robot)."""
    lo, hi = 0.0, 1.0
    assert tava.solve(lo, sites_left=sites_left, **kw).recommendation == 0
    assert tava.solve(hi, sites_left=sites_left, **kw).recommendation == 1
    for _ in range(60):
        mid = (lo + hi) / 2
        if tava.solve(mid, sites_left=sites_left, **kw).recommendation == 0:
            lo = mid
        else:
            hi = mid
    return hi


def test_k1_threshold_by_hand():
    # K = 1 with w = (0.8, 0.2): the fallback term is the same for both actions, so the robot recommends the
    # armored robot iff E R(1) = −2 > E R(0) = −8·s, i.e. above s = 0.25, whatever θ and κ.
    for theta in (THETA, tava.TrustParams(60, 30, 15, 35)):
        for kappa in (0.0, 0.2, 5.0):
            assert threshold(1, theta=theta, robot_health_weight=0.8, kappa=kappa) == pytest.approx(0.25, abs=1e-12)


def test_k40_threshold_is_the_clis(cli):
    # At K = 40 the look-ahead moves the threshold from the myopic 0.25 to 0.3164 (θ = (60, 30, 15, 35),
    # w = 0.8): the CLI, solving the same MDP, recommends the same on either side of it, and the recommendation
    # is "alone" everywhere below it and the robot everywhere above (one switch).
    theta = tava.TrustParams(60, 30, 15, 35)
    s = threshold(40, theta=theta, robot_health_weight=0.8)
    assert s == pytest.approx(0.3163635905, abs=1e-9)
    for i in range(101):
        scan = i / 100
        assert tava.solve(scan, theta, robot_health_weight=0.8).recommendation == (scan > s)
    for scan, expected in ((s - 1e-9, 0), (s + 1e-9, 1)):
        doc = cli("solve", "--after-scan", repr(scan), "--theta", "60,30,15,35", "--robot-health-weight", "0.8",
                  "--json", json_output=True)
        assert doc["recommendation"] == expected
        ours = tava.solve(scan, theta, robot_health_weight=0.8)
        assert ours.q == doc["q"] and ours.trust == doc["trust"] and ours.recommendation == expected


def test_theta_as_four_numbers():
    assert tava.solve(0.3, (3, 2, 1, 3), sites_left=1, kappa=0).to_dict() == \
        tava.solve(0.3, THETA, sites_left=1, kappa=0).to_dict()
    assert tava.TrustParams([60, 30, 15, 35]).to_dict() == {"alpha0": 60, "beta0": 30, "v_s": 15, "v_f": 35}


def test_solve_defaults_are_the_clis(cli):
    doc = cli("solve", "--after-scan", "0.7", "--theta", "60,30,15,35", "--robot-health-weight", "0.8", "--json",
              json_output=True)
    ours = tava.solve(0.7, tava.TrustParams(60, 30, 15, 35), robot_health_weight=0.8)
    assert ours.to_dict() == {"recommendation": doc["recommendation"], "action": doc["action"], "q": doc["q"],
                              "trust": doc["trust"]}


# ---- IRL: tests/core/irl_test.cpp --------------------------------------------------------------------------

def test_irl_disuse_by_hand():
    belief, updated = tava.irl([(0, 1, 0.4, 0.5)], step=0.25, behaviour="disuse")
    assert updated == [True]
    assert belief.probabilities == pytest.approx([0, 0, 0, 0.5, 0.5], abs=1e-12)
    assert belief.posterior_mean == pytest.approx(0.875, abs=1e-12)
    follow = tava.WeightBelief(step=0.25, behaviour="disuse")
    assert follow.update(0, 0, 0.4, 0.5)
    assert follow.posterior_mean == pytest.approx(1.45 / 3.8, abs=1e-12)


def test_irl_bounded_rationality_by_hand():
    belief, _ = tava.irl([(1, 1, 0.5, 0.5)], step=0.5)
    L = [0.5 + 0.5 / (1 + math.exp(2.0)), 0.5 + 0.5 / (1 + math.exp(0.5)), 0.5 + 0.5 / (1 + math.exp(-1.0))]
    z = sum(L)
    assert belief.probabilities == pytest.approx([x / z for x in L], abs=1e-12)
    assert belief.posterior_mean == pytest.approx((0.5 * L[1] + L[2]) / z, abs=1e-12)
    assert belief.grid == [0.0, 0.5, 1.0]


def test_irl_impossible_observation_leaves_the_belief():
    belief, updated = tava.irl([(0, 1, 0.5, 0.0)], step=0.5, prior="informed", behaviour="disuse")
    assert updated == [False] and belief.probabilities == [0.0, 1.0, 0.0]


def test_irl_is_the_clis(cli):
    doc = cli("irl", "--observe", "0,1,0.4,0.5", "--observe", "1,1,0.6,0.8", "--prior", "informed", "--json",
              json_output=True)
    belief, updated = tava.irl([(0, 1, 0.4, 0.5), (1, 1, 0.6, 0.8)], prior="informed")
    assert belief.to_dict() == {k: doc[k] for k in ("posterior_mean", "posterior_mean_weights", "grid", "posterior")}
    assert updated == [o["updated"] for o in doc["observations"]]


# ---- trust fit ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("estimation", ["mle", "map"])
def test_fit_trust_is_the_clis(cli, estimation):
    doc = cli("fit-trust", "--initial", "0.6", "--reports", "1:0.7,1:0.74,0:0.5,1:0.66", "--estimation", estimation,
              "--json", json_output=True)
    fit = tava.fit_trust(0.6, [(1, 0.7), (1, 0.74), (0, 0.5), (1, 0.66)], estimation=estimation)
    assert fit.converged
    assert fit.theta.to_dict() == {k: doc[k] for k in ("alpha0", "beta0", "v_s", "v_f")}
    assert (fit.log_likelihood, fit.log_posterior, fit.iterations) == (doc["log_likelihood"], doc["log_posterior"],
                                                                       doc["iterations"])


def test_fit_trust_initial_only_converges():
    fit = tava.fit_trust(0.5)
    assert fit.converged and fit.to_dict()["theta"]["alpha0"] == fit.theta.alpha0


# ---- Session ------------------------------------------------------------------------------------------------

def test_session_mission_of_the_study():
    s = tava.Session("exp2", "adaptive-learner", initial_trust=0.7, mission=1)
    assert (s.sites, s.site, s.phase, s.strategy) == (40, 0, "awaiting_prompt", "adaptive-learner")
    assert s.study.name == "exp2-uninformed"
    with pytest.raises(tava.StateError):
        s.submit(0, 0, 0.5)
    p = s.prompt(0.8)
    assert p.site == 0 and p.recommendation in (0, 1) and len(p.q) == 2 and 0 < p.trust_estimate < 1
    assert p.to_dict() == s.prompt(0.8).to_dict()  # the same prompt again
    with pytest.raises(tava.StateError):
        s.prompt(0.3)
    r = s.submit(p.recommendation, 1, 0.74)
    assert r.site == 0 and r.agreed and r.threat == 1 and r.trust_report == 0.74
    d = r.to_dict()
    assert d["fit"]["theta"] == r.fit.theta.to_dict() and d["weight_estimate"] == r.weight_estimate
    sites = 1
    while not s.finished:
        p = s.prompt(0.2)
        s.submit(1 - p.recommendation, 0, 0.5)
        sites += 1
    assert sites == 40 and len(s.records) == 40 and s.phase == "finished"
    summary = s.summary(0.8)
    assert summary["agreements"] == 1 and summary["average_trust"] == pytest.approx((0.74 + 39 * 0.5) / 40)


def test_session_records_agree_with_the_library_twice():
    # Two sessions fed the same answers give the same records (a Session is deterministic).
    def run():
        s = tava.Session("exp1", "non-adaptive-learner", initial_trust=0.6, sites=10)
        out = []
        for i in range(10):
            p = s.prompt(i / 10)
            out.append(s.submit(p.recommendation if i % 3 else 1 - p.recommendation, i % 2, 0.6).to_dict())
        return out

    assert run() == run()


def test_session_prior_threats_and_aligned():
    s = tava.Session("exp2", "aligned", initial_trust=0.5, prior_threats=[0.1, 0.9], robot_health_weight=0.9)
    assert s.sites == 2 and s.prior_threats == [0.1, 0.9] and s.robot_weights == pytest.approx([0.9, 0.1])


def test_session_of_a_three_action_three_objective_study_file(source_dir):
    study = os.path.join(source_dir, "examples", "studies", "drone-battery.toml")
    s = tava.Session(study, "aligned", initial_trust=0.5, sites=3, robot_weights=[0.2, 0.3, 0.5])
    assert s.robot_weights == pytest.approx([0.2, 0.3, 0.5])
    p = s.prompt(0.6)
    assert len(p.q) == 3 and p.recommendation in (0, 1, 2)
    r = s.submit(2, 1, 0.7)
    assert r.action == 2 and len(r.weight_estimate) == 3
    with pytest.raises(ValueError, match="robot_health_weight"):
        tava.Session(study, "aligned", initial_trust=0.5, robot_health_weight=0.5)
    with pytest.raises(ValueError, match="robot_weights"):
        tava.Session(study, "aligned", initial_trust=0.5, robot_weights=[0.5, 0.5])
    with pytest.raises(ValueError, match="robot_weights"):
        tava.Session(study, "aligned", initial_trust=0.5)
    # The paper's task keeps robot_health_weight; robot_weights gives the same weights.
    a = tava.Session("exp2", "aligned", initial_trust=0.5, sites=2, robot_health_weight=0.8)
    b = tava.Session("exp2", "aligned", initial_trust=0.5, sites=2, robot_weights=[0.8, 0.2])
    assert a.robot_weights == pytest.approx(b.robot_weights)
    assert a.prompt(0.4).q == pytest.approx(b.prompt(0.4).q)
