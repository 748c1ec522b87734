"""Per-trial seeds: a function of the campaign seed and the trial's index, nothing else."""

from __future__ import annotations

import numpy as np

from mp_ompl.errors import OutOfRangeError

#: Seeds fit in a signed 64-bit Parquet column.
_SEED_MASK = (1 << 63) - 1


def check_campaign_seed(seed: object) -> int:
    """``seed`` as a non-negative int.

    Raises:
        OutOfRangeError: not an integer >= 0 (bools are rejected too).
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or int(seed) < 0:
        raise OutOfRangeError("seed", seed, "integers >= 0")
    return int(seed)


def trial_seed(campaign_seed: int, index: int) -> int:
    """The seed (in [0, 2^63)) of trial ``index`` of the campaign seeded ``campaign_seed``.

    It is the ``index``-th child of ``SeedSequence(campaign_seed)`` (the same stream as
    ``SeedSequence(campaign_seed).spawn(n)[index]``), so it does not depend on how many
    trials run, on which worker, or in what order.

    Raises:
        OutOfRangeError: a negative seed or index.
    """
    seed = check_campaign_seed(campaign_seed)
    if isinstance(index, bool) or not isinstance(index, int | np.integer) or int(index) < 0:
        raise OutOfRangeError("trial index", index, "integers >= 0")
    child = np.random.SeedSequence(seed, spawn_key=(int(index),))
    return int(child.generate_state(1, np.uint64)[0]) & _SEED_MASK


def trial_seeds(campaign_seed: int, n_trials: int) -> np.ndarray:
    """Seeds (n_trials,) int64 of trials 0 .. n_trials - 1 (see :func:`trial_seed`)."""
    return np.array([trial_seed(campaign_seed, i) for i in range(n_trials)], dtype=np.int64)
