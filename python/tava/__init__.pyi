"""tava: trust-aware value alignment (Bhat et al., HRI 2024) — the agent, the simulator and the data.

Type stubs of the package (python/tava/__init__.py); the extension's are in _tava.pyi."""

import os
from typing import Any, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from ._tava import (
    Error as Error,
    Prompt as Prompt,
    Scenario as Scenario,
    Session as Session,
    SiteRecord as SiteRecord,
    Solution as Solution,
    StateError as StateError,
    Study as Study,
    TrustFit as TrustFit,
    TrustParams as TrustParams,
    WeightBelief as WeightBelief,
    __version__ as __version__,
    fit_trust as fit_trust,
    solve as solve,
)

__all__: List[str]

class StudyData:
    """The tables of a study (data.md): ``missions``, ``trials``, ``questionnaires``, ``participants`` and
    ``events`` (None when the folder has none), each a pandas DataFrame when pandas is installed, else a NumPy
    structured array; ``study_toml`` is the study as run (None when absent); ``datapackage`` the package's
    descriptor (None without datapackage.json)."""

    missions: Any
    trials: Any
    questionnaires: Optional[Any]
    study_toml: Optional[str]
    participants: Optional[Any]
    events: Optional[Any]
    datapackage: Optional[dict]
    def __init__(self, missions: Any, trials: Any, questionnaires: Optional[Any] = None,
                 study_toml: Optional[str] = None, participants: Optional[Any] = None, events: Optional[Any] = None,
                 datapackage: Optional[dict] = None) -> None: ...
    def to_dict(self) -> dict: ...

def simulate(study: Union[str, Study] = "exp2", participants: int = 24, seed: int = 1, threads: Optional[int] = None,
             as_frame: Optional[bool] = None, shard: Optional[Tuple[int, int]] = None) -> StudyData:
    """`tava simulate`: the study (a preset name, a study file or a Study) with simulated participants.

    Returns StudyData whose tables hold exactly the values of the CSVs `tava simulate --seed SEED` writes
    (whatever `threads`). shard=(i, n): only the i-th (1-based) of n slices of the participants, the rows of
    `tava simulate --shard I/N`; the shards' tables in order, concatenated, are the unsharded tables (so shards
    can run on a dask.distributed cluster, docs/python.md). as_frame: None = DataFrames when pandas is installed,
    True/False to force. The GIL is released while the participants run; Ctrl-C stops the run between blocks of
    participants."""

class SweepShare:
    """A share of a sweep's cells (`tava sweep --task I/N`): the sweep's description, its study file and the
    cell files, plain texts (picklable, so a share can come back from a dask.distributed worker)."""
    sweep: str
    study_toml: str
    cells: List[str]
    def __init__(self, sweep: str, study_toml: str, cells: Iterable[str]) -> None: ...

def sweep(study: Union[str, Study] = "exp2", vary: Optional[Mapping[str, Union[str, Sequence[float]]]] = None,
          participants: Sequence[int] = (12, 24), replications: int = 100, seed: int = 1, alpha: float = 0.05,
          task: Optional[Tuple[int, int]] = None, threads: Optional[int] = None,
          as_frame: Optional[bool] = None) -> Any:
    """`tava sweep`: a full factorial grid of study-file keys × sample sizes × replications.

    vary: {key: [values]} or {key: "LO:HI:N"} (keys by their study-file path, e.g. "population.kappa").
    Without task: the table of sweep.csv, exactly the values `tava sweep` writes with the same options. With
    task=(i, n): the i-th (1-based) of n shares of the cells as a SweepShare; merge_sweep(shares) gives the table
    of the whole sweep, whichever machines or workers ran the shares."""

def merge_sweep(shares: Iterable[SweepShare], as_frame: Optional[bool] = None) -> Any:
    """The table of sweep.csv from SweepShares of one sweep that together hold every cell (`tava sweep
    --merge`). ValueError naming the cell when one is missing or a share belongs to another sweep."""

def read_study(folder: Union[str, os.PathLike], as_frame: Optional[bool] = None) -> StudyData:
    """The tables of a study folder (`tava simulate --out`, the server's exports, a study package of `tava export`)
    or of a package's zip (GET /api/admin/export/package.zip): missions.csv and, when present, trials.csv,
    questionnaires.csv, participants.csv and events.csv. Column types: the package's datapackage.json when there
    is one for the columns data.md's do not type (Table Schema: integer, number; string, datetime and object stay
    text)."""

def irl(observations: Iterable[Tuple[int, int, float, float]], step: float = 0.05, prior: str = "uniform",
        kappa: float = 0.2, health_cost: float = 10.0, time_cost: float = 10.0,
        behaviour: str = "brd") -> Tuple[WeightBelief, List[bool]]:
    """`tava irl`: the posterior over the health weight after (recommendation, action, trust, after_scan)
    observations, in order. Returns the WeightBelief; its ``updated`` lists per observation whether it changed
    the belief."""
