"""Seeded campaigns of independent trials, in-process or on Dask, into one Parquet table.

Robot-agnostic: it imports no simulator and nothing robot-specific. A trial builds its own
simulator from its parameters and seed on whichever worker runs it.

    from mp_ompl.campaign import run_campaign
    table = run_campaign(my_trial, {"gain": 2.0}, n_trials=500, seed=7, backend="dask",
                         out_path="runs.parquet")
"""

from mp_ompl.campaign.engine import BACKENDS, WORKER_ENV, TrialFn, run_campaign, run_trial
from mp_ompl.campaign.seeds import trial_seed, trial_seeds
from mp_ompl.campaign.store import read_campaign, stack_of
from mp_ompl.campaign.timeout import Deadline, TrialTimeout

__all__ = [
    "BACKENDS",
    "WORKER_ENV",
    "Deadline",
    "TrialFn",
    "TrialTimeout",
    "read_campaign",
    "run_campaign",
    "run_trial",
    "stack_of",
    "trial_seed",
    "trial_seeds",
]
