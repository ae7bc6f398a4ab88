"""tava: trust-aware value alignment (Bhat et al., HRI 2024) — the agent, the simulator and the data.

The C++ core through pybind11 (the extension ``tava._tava``); see docs/python.md.

    import tava
    s = tava.Session("exp2", "adaptive-learner", initial_trust=0.7, mission=1)
    p = s.prompt(0.8)                      # recommendation, q, trust_estimate
    r = s.submit(p.recommendation, 1, 0.74)
    runs = tava.simulate("exp2", participants=24, seed=1)   # runs.missions, runs.trials
"""

import json
import os
import sys

from . import _build

if sys.version_info[:2] != _build.PYTHON_VERSION:
    raise ImportError(
        "tava: this module was built for Python %d.%d (%s), and this is Python %d.%d (%s); import it with that "
        "interpreter, or rebuild it for this one (docs/python.md: pip install . --no-build-isolation)"
        % (*_build.PYTHON_VERSION, _build.PYTHON_EXECUTABLE, *sys.version_info[:2], sys.executable))

from . import _tables, _tava  # noqa: E402
from ._tava import (
    Error,
    Prompt,
    Scenario,
    Session,
    SiteRecord,
    Solution,
    StateError,
    Study,
    TrustFit,
    TrustParams,
    WeightBelief,
    __version__,
    fit_trust,
    solve,
)

__all__ = [
    "Error", "Prompt", "Scenario", "Session", "SiteRecord", "Solution", "StateError", "Study", "StudyData",
    "SweepShare", "TrustFit", "TrustParams", "WeightBelief", "__version__", "fit_trust", "irl", "merge_sweep",
    "read_study", "simulate", "solve", "sweep",
]


class StudyData:
    """The tables of a study (data.md): ``missions``, ``trials``, ``questionnaires``, ``participants`` and
    ``events`` (None when the folder has none), each a pandas DataFrame when pandas is installed, else a NumPy
    structured array; ``study_toml`` is the study as run (None when absent); ``datapackage`` the package's
    descriptor (None without datapackage.json)."""

    def __init__(self, missions, trials, questionnaires=None, study_toml=None, participants=None, events=None,
                 datapackage=None):
        self.missions = missions
        self.trials = trials
        self.questionnaires = questionnaires
        self.study_toml = study_toml
        self.participants = participants
        self.events = events
        self.datapackage = datapackage

    def to_dict(self):
        return {"missions": self.missions, "trials": self.trials, "questionnaires": self.questionnaires,
                "study_toml": self.study_toml}

    def __repr__(self):
        q = "none" if self.questionnaires is None else len(self.questionnaires)
        return f"StudyData(missions={len(self.missions)} rows, trials={len(self.trials)} rows, questionnaires={q})"


def simulate(study="exp2", participants=24, seed=1, threads=None, as_frame=None, shard=None):
    """`tava simulate`: the study (a preset name, a study file or a Study) with simulated participants.

    Returns StudyData whose tables hold exactly the values of the CSVs `tava simulate --seed SEED` writes
    (whatever `threads`). shard=(i, n): only the i-th (1-based) of n slices of the participants, the rows of
    `tava simulate --shard I/N`; the shards' tables in order, concatenated, are the unsharded tables (so shards
    can run on a dask.distributed cluster, docs/python.md). as_frame: None = DataFrames when pandas is installed,
    True/False to force. The GIL is released while the participants run; Ctrl-C stops the run between blocks of
    participants."""
    missions, trials, toml = _tava._simulate_csv(study, participants, seed, threads,
                                                  None if shard is None else tuple(shard))
    return StudyData(_tables.parse_table(missions, "missions", "simulate missions", as_frame),
                     _tables.parse_table(trials, "trials", "simulate trials", as_frame), None, toml)


class SweepShare:
    """A share of a sweep's cells (`tava sweep --task I/N`): the sweep's description, its study file and the
    cell files, plain texts (picklable, so a share can come back from a dask.distributed worker)."""

    def __init__(self, sweep, study_toml, cells):
        self.sweep = sweep
        self.study_toml = study_toml
        self.cells = list(cells)

    def __repr__(self):
        return f"SweepShare({len(self.cells)} cells)"


def _vary_args(vary):
    args = []
    for key, values in (vary or {}).items():
        text = values if isinstance(values, str) else ",".join(repr(float(v)) for v in values)
        args.append(f"{key}={text}")
    return args


def sweep(study="exp2", vary=None, participants=(12, 24), replications=100, seed=1, alpha=0.05, task=None,
          threads=None, as_frame=None):
    """`tava sweep`: a full factorial grid of study-file keys × sample sizes × replications.

    vary: {key: [values]} or {key: "LO:HI:N"} (keys by their study-file path, e.g. "population.kappa").
    Without task: the table of sweep.csv, exactly the values `tava sweep` writes with the same options. With
    task=(i, n): the i-th (1-based) of n shares of the cells as a SweepShare; merge_sweep(shares) gives the table
    of the whole sweep, whichever machines or workers ran the shares."""
    share = SweepShare(*_tava._sweep_share(study, _vary_args(vary), list(participants), replications, seed, alpha,
                                           None if task is None else tuple(task), threads))
    return share if task is not None else merge_sweep([share], as_frame)


def merge_sweep(shares, as_frame=None):
    """The table of sweep.csv from SweepShares of one sweep that together hold every cell (`tava sweep
    --merge`). ValueError naming the cell when one is missing or a share belongs to another sweep."""
    shares = list(shares)
    if not shares:
        raise ValueError("shares: none given")
    for s in shares[1:]:
        if s.sweep != shares[0].sweep or s.study_toml != shares[0].study_toml:
            raise ValueError("shares: they belong to different sweeps (sweep or study differs)")
    text, package = _tava._sweep_csv(shares[0].sweep, [c for s in shares for c in s.cells])
    schema = _tables.package_schemas(json.loads(package)).get("sweep")
    return _tables.parse_table(text, "sweep", "sweep.csv", as_frame, schema)


def read_study(folder, as_frame=None):
    """The tables of a study folder (`tava simulate --out`, the server's exports, a study package of `tava export`)
    or of a package's zip (GET /api/admin/export/package.zip): missions.csv and, when present, trials.csv,
    questionnaires.csv, participants.csv and events.csv. Column types: the package's datapackage.json when there
    is one for the columns data.md's do not type (Table Schema: integer, number; string, datetime and object stay
    text)."""
    folder = os.fspath(folder)
    if folder.endswith(".zip"):
        import zipfile

        with zipfile.ZipFile(folder) as z:
            files = {n: z.read(n).decode("utf-8") for n in z.namelist() if "/" not in n}
    elif os.path.isdir(folder):
        files = {}
        for n in os.listdir(folder):
            if n.endswith((".csv", ".json", ".toml")) and os.path.isfile(os.path.join(folder, n)):
                with open(os.path.join(folder, n), encoding="utf-8", newline="") as f:
                    files[n] = f.read()
    else:
        raise ValueError(f"folder: {folder} is neither a folder (with missions.csv) nor a package's .zip")
    if "missions.csv" not in files:
        raise ValueError(f"folder: {folder} has no missions.csv (a folder of `tava simulate --out`, the exports or "
                         "a study package)")
    descriptor = json.loads(files["datapackage.json"]) if "datapackage.json" in files else None
    schemas = _tables.package_schemas(descriptor) if descriptor else {}

    def table(name):
        text = files.get(name + ".csv")
        if text is None:
            return None
        return _tables.parse_table(text, name, os.path.join(folder, name + ".csv"), as_frame, schemas.get(name))

    return StudyData(table("missions"), table("trials"), table("questionnaires"), files.get("study.toml"),
                     table("participants"), table("events"), descriptor)


def irl(observations, step=0.05, prior="uniform", kappa=0.2, health_cost=10.0, time_cost=10.0, behaviour="brd"):
    """`tava irl`: the posterior over the health weight after (recommendation, action, trust, after_scan)
    observations, in order. Returns the WeightBelief; its ``updated`` lists per observation whether it changed
    the belief."""
    belief = WeightBelief(prior=prior, step=step, kappa=kappa, behaviour=behaviour, health_cost=health_cost,
                          time_cost=time_cost)
    updated = []
    for index, observation in enumerate(observations, start=1):
        try:
            rec, act, trust, after_scan = observation
        except (TypeError, ValueError):
            raise ValueError(f"observations #{index}: {observation!r} is not 4 values: "
                             "recommendation, action, trust, after_scan") from None
        updated.append(belief.update(rec, act, trust, after_scan))
    return belief, updated

