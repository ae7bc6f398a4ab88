"""tava's C++ core (trust-aware value alignment); use the package `tava`, which wraps this module.

Type stubs of the extension (python/src/module.cpp); tests/python/test_packaging.py checks that they name exactly
the module's public classes, functions and attributes."""

from typing import Dict, List, Optional, Sequence, Tuple, Union, overload

__version__: str

class Error(RuntimeError):
    """Any other error of the library."""

class StateError(Error):
    """A call in the wrong state (e.g. submit() before prompt())."""

class TrustParams:
    """θ = (α0, β0, v_s, v_f) of the Beta trust dynamics (model.md §3)"""

    alpha0: float
    beta0: float
    v_s: float
    v_f: float
    @overload
    def __init__(self, alpha0: float = 1.0, beta0: float = 1.0, v_s: float = 20.0, v_f: float = 30.0) -> None: ...
    @overload
    def __init__(self, values: Sequence[float]) -> None:
        """from (alpha0, beta0, v_s, v_f)"""
    def to_dict(self) -> Dict[str, float]: ...

class TrustFit:
    """θ fitted to trust reports, with the fit's diagnostics"""

    theta: TrustParams
    log_likelihood: float
    log_posterior: float
    projected_gradient_norm: float
    iterations: int
    converged: bool
    def to_dict(self) -> dict: ...

class Prompt:
    """the recommendation for the current site"""

    site: int
    after_scan: float
    recommendation: int
    q: List[float]
    trust_estimate: float
    optimized_weights: List[float]
    def to_dict(self) -> dict: ...

class SiteRecord:
    """what happened at one site (0-based site), after the robot's updates"""

    site: int
    prior_threat: float
    after_scan: float
    threat: int
    recommendation: int
    action: int
    agreed: bool
    success: bool
    trust_report: float
    trust_estimate: float
    weight_estimate: List[float]
    belief_updated: bool
    fit: TrustFit
    world_spent: List[float]
    def to_dict(self) -> dict: ...

class Solution:
    """the trust-aware MDP's recommendation for one site"""

    recommendation: int
    action: str
    q: List[float]
    trust: float
    def to_dict(self) -> dict: ...

class Scenario:
    """objectives × actions with their cost tables"""

    def __init__(self, health_cost: float = 10.0, time_cost: float = 10.0) -> None:
        """the paper's search-and-threat scenario with model costs H and C"""
    @staticmethod
    def from_study(study: Union[str, Study]) -> Scenario:
        """the scenario of a preset (exp1, exp2), a study file or a Study"""
    @property
    def name(self) -> str: ...
    @property
    def actions(self) -> List[str]: ...
    @property
    def objectives(self) -> List[str]: ...
    @property
    def num_objectives(self) -> int: ...
    @property
    def num_actions(self) -> int: ...
    def model_cost(self, objective: int, outcome: int, action: int) -> float: ...
    def expected_rewards(self, weights: Sequence[float], threat_level: float) -> List[float]:
        """E R(a) per action at threat level d (model.md §2)"""

class Study:
    """a study: a preset (exp1, exp2) or a TOML study file"""

    name: str
    description: str
    sites: int
    prior: str
    layout_seeds: List[int]
    def __init__(self, spec: str = "exp2") -> None: ...
    @property
    def strategies(self) -> List[str]: ...
    @property
    def missions(self) -> int: ...
    def scenario(self) -> Scenario: ...
    def to_toml(self) -> str: ...

class Session:
    """the robot's per-site state machine for one mission (model.md §6)"""

    def __init__(self, study: Union[str, Study] = "exp2", strategy: str = "adaptive-learner", *,
                 initial_trust: float, mission: Optional[int] = None, sites: Optional[int] = None,
                 prior_threats: Optional[Sequence[float]] = None, robot_health_weight: Optional[float] = None,
                 robot_weights: Optional[Sequence[float]] = None) -> None: ...
    def prompt(self, after_scan: float) -> Prompt:
        """the recommendation for the current site, given the drone's after-scan threat level"""
    def submit(self, action: int, threat: int, trust_report: float) -> SiteRecord:
        """completes the site: the human's action, the revealed threat (0/1), the trust report in [0, 1]"""
    @property
    def phase(self) -> str: ...
    @property
    def finished(self) -> bool: ...
    @property
    def site(self) -> int: ...
    @property
    def sites(self) -> int: ...
    @property
    def prior_threats(self) -> List[float]: ...
    @property
    def strategy(self) -> str: ...
    @property
    def study(self) -> Study: ...
    @property
    def successes(self) -> int: ...
    @property
    def failures(self) -> int: ...
    @property
    def trust_fit(self) -> TrustFit: ...
    @property
    def trust_estimate(self) -> float: ...
    @property
    def robot_weights(self) -> List[float]: ...
    @property
    def weight_estimate(self) -> List[float]: ...
    @property
    def records(self) -> List[SiteRecord]: ...
    def summary(self, preference_health: float) -> Dict[str, object]:
        """the mission's measures (model.md §7) of the sites submitted so far"""

class WeightBelief:
    """the IRL posterior over the human's health weight on a grid (model.md §6)"""

    def __init__(self, prior: str = "uniform", step: float = 0.05, kappa: float = 0.2, behaviour: str = "brd",
                 health_cost: float = 10.0, time_cost: float = 10.0) -> None: ...
    def update(self, recommendation: int, action: int, trust: float, after_scan: float) -> bool:
        """paper eq. 7; the trust is clipped like a trust report. False: impossible under every weight (unchanged)"""
    @property
    def grid(self) -> List[float]: ...
    @property
    def probabilities(self) -> List[float]: ...
    @property
    def mean(self) -> List[float]: ...
    @property
    def posterior_mean(self) -> float: ...
    @property
    def prior(self) -> str: ...
    @property
    def step(self) -> float: ...
    def to_dict(self) -> dict: ...

def solve(after_scan: float, theta: Union[TrustParams, Sequence[float]], sites_left: int = 40,
          prior_threat: float = 0.575, robot_health_weight: float = 0.5, model_health_weight: Optional[float] = None,
          successes: int = 0, failures: int = 0, kappa: float = 0.2, gamma: float = 0.9, health_cost: float = 10.0,
          time_cost: float = 10.0, behaviour: str = "brd") -> Solution:
    """the recommendation for one site: the trust-aware MDP over the K remaining sites (`tava solve`)"""

def fit_trust(initial: float, reports: Sequence[Tuple[int, float]] = ..., estimation: str = "mle") -> TrustFit:
    """θ fitted to the pre-mission report and (performance, trust) per site (`tava fit-trust`)"""

def _simulate_csv(study: Union[str, Study], participants: int, seed: int, threads: Optional[int] = None,
                  shard: Optional[Tuple[int, int]] = None) -> Tuple[str, str, str]:
    """(missions.csv, trials.csv, study.toml) as `tava simulate` writes them; the GIL is released while it runs"""

def _sweep_share(study: Union[str, Study], vary: List[str], participants: List[int], replications: int, seed: int,
                 alpha: float, task: Optional[Tuple[int, int]] = None,
                 threads: Optional[int] = None) -> Tuple[str, str, List[str]]:
    """(sweep.json, study.toml, [cell files]) of `tava sweep --task I/N`; the GIL is released while it runs"""

def _sweep_csv(sweep: str, cells: List[str]) -> Tuple[str, str]:
    """(sweep.csv, datapackage.json) of a sweep from the cell files of all its shares"""

def _headers() -> Tuple[str, str]: ...
def _columns() -> Dict[str, List[Tuple[str, str]]]:
    """{table: [(column, kind)]}: the columns of missions.csv, trials.csv, questionnaires.csv in file order, kind
    'text', 'int', 'uint' or 'float' (libs/study/dataset.hpp)"""
