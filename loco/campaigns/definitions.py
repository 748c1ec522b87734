"""The robustness campaigns: what is commanded, what disturbs it, over which grid.

Each campaign is a grid of *cells* (a disturbance level, and for kicks a direction) with
``trials_per_cell`` seeded trials in each; a trial's remaining randomness (kick time, gait
phase, stone layout, which rear foot) comes from its seed. A trial succeeds when, at the
end, the commanded primitive is active and converged (:func:`loco.campaigns.trial.converged`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mp_ompl.errors import OutOfRangeError, UnknownNameError

#: The robot a trial's params name when they name none (the params of another robot carry
#: its name under ``"robot"``, so the A1's tables keep their columns).
DEFAULT_ROBOT = "a1"


@dataclass(frozen=True)
class Campaign:
    """One campaign.

    Attributes:
        name: ``kick-stand``, ``kick-walk``, ``leg-pull``, ``stones``, ``ledge``.
        command: the commanded primitive, at the robot's nominal ξ
            (``RobotBundle.commands``: for the A1, Stand(h = 0.25) and Walk(0.25, 0.2),
            the paper's).
        arena: the sim arena.
        level: the swept quantity's column name (``impulse_ns``...), and ``unit``.
        duration_s: sim time of a trial (s).
        cells: the grid, one dict of scalars per cell (``level`` and any other inputs).
    """

    name: str
    command: str
    arena: str
    level: str
    unit: str
    duration_s: float
    cells: Callable[[], list[dict[str, float | str]]]

    def grid(self, trials_per_cell: int) -> list[dict[str, float | str]]:
        """Every trial's inputs: each cell repeated ``trials_per_cell`` times.

        Raises:
            OutOfRangeError: trials_per_cell not an int in [1, 1000].
        """
        if isinstance(trials_per_cell, bool) or not isinstance(trials_per_cell, int):
            raise OutOfRangeError("trials_per_cell", trials_per_cell, "integers in [1, 1000]")
        if not 1 <= trials_per_cell <= 1000:
            raise OutOfRangeError("trials_per_cell", trials_per_cell, "integers in [1, 1000]")
        return [dict(cell) for cell in self.cells() for _ in range(trials_per_cell)]

    def trial_params(
        self,
        trials_per_cell: int,
        method: str = "mpg",
        planner: str = "mpg",
        robot: str = DEFAULT_ROBOT,
    ) -> list[dict[str, float | str]]:
        """:meth:`grid` with the campaign, the method, the planner and (unless it is
        :data:`DEFAULT_ROBOT`) the robot in every trial's inputs: what
        :func:`loco.campaigns.trial.campaign_trial` takes."""
        base = {"campaign": self.name, "method": method, "planner": planner}
        if robot != DEFAULT_ROBOT:
            base["robot"] = robot
        return [{**base, **cell} for cell in self.grid(trials_per_cell)]


#: Horizontal kick directions (deg from the trunk's forward axis, counter-clockwise).
KICK_DIRECTIONS_DEG = tuple(float(d) for d in np.arange(0.0, 360.0, 30.0))
#: kick-stand's impulses (N·s).
KICK_STAND_IMPULSES_NS = tuple(float(i) for i in np.arange(2.0, 20.0 + 1e-9, 2.0))
#: kick-walk's impulses (N·s): kick-stand's, continued in the same steps to 40 N·s.
KICK_WALK_IMPULSES_NS = tuple(float(i) for i in np.arange(2.0, 40.0 + 1e-9, 2.0))


def _kick_grid(impulses_ns: tuple[float, ...]) -> list[dict[str, float | str]]:
    # impulse-major: a grid continued to higher impulses keeps the cells (and so, for the
    # same trials per cell, the trial indices and seeds) of the shorter one as its prefix
    return [
        {"impulse_ns": impulse, "direction_deg": direction}
        for impulse in impulses_ns
        for direction in KICK_DIRECTIONS_DEG
    ]


def _kick_cells() -> list[dict[str, float | str]]:
    """kick-stand: 12 horizontal directions × 2–20 N·s in 2 N·s steps."""
    return _kick_grid(KICK_STAND_IMPULSES_NS)


def _kick_walk_cells() -> list[dict[str, float | str]]:
    """kick-walk: the 12 directions × 2–40 N·s in 2 N·s steps.

    A trotting robot steps under every kick of kick-stand's range, so up to 20 N·s
    neither the executive nor the state machine falls and the campaign cannot tell them
    apart. Above it the kick knocks a walking robot down in most directions, and the
    methods differ in whether it falls, how it gets back to walking, how long that takes
    and which of its moves are certified; a method without recovery (``single``) fails
    outright there. The levels up to 20 N·s come first, unchanged and in the same order,
    so trial ``i`` of a table of the old grid has the inputs and the seed (a function of
    ``i``) of trial ``i`` of this one: old and new tables compare trial by trial. Old
    tables ran 8 s trials, so they are rerun, not resumed into (the duration is not a
    column the engine can check).
    """
    return _kick_grid(KICK_WALK_IMPULSES_NS)


def _pull_cells() -> list[dict[str, float | str]]:
    # 40–160 N in 20 N steps × 0.5–2 s in 0.5 s steps
    return [
        {"force_n": float(force), "pull_s": float(duration)}
        for force in np.arange(40.0, 160.0 + 1e-9, 20.0)
        for duration in (0.5, 1.0, 1.5, 2.0)
    ]


def _stones_cells() -> list[dict[str, float | str]]:
    return [{"stones": 1.0}]  # the layout is the seed's


def _ledge_cells() -> list[dict[str, float | str]]:
    # toss speeds 0–1.5 m/s in 0.25 m/s steps; the heading is the seed's
    return [{"speed_mps": float(s)} for s in np.arange(0.0, 1.5 + 1e-9, 0.25)]


CAMPAIGNS: dict[str, Campaign] = {
    c.name: c
    for c in (
        # 8 s, like leg-pull and ledge: a robot kicked over (kick at 1-2 s) rolls back onto
        # its belly and needs seconds more to have Stand running again (a stand-up sequence
        # such as MIT's RecoveryStand alone takes several), so a shorter trial would cut
        # short the recoveries of both methods.
        Campaign("kick-stand", "stand", "flat", "impulse_ns", "N·s", 8.0, _kick_cells),
        # 12 s: a walking robot kicked over by the upper levels needs the state machine's
        # whole recovery (settle, fold, stand up) and then the trot's ramp and a converged
        # window before it counts as walking again; 8 s after a kick at 2-3 s cut that short,
        # so the state machine's falls were failures whether or not it recovered.
        Campaign("kick-walk", "walk", "flat", "impulse_ns", "N·s", 12.0, _kick_walk_cells),
        Campaign("leg-pull", "walk", "flat", "force_n", "N", 8.0, _pull_cells),
        Campaign("stones", "walk", "stones", "stones", "layout", 20.0, _stones_cells),
        Campaign("ledge", "walk", "ledge", "speed_mps", "m/s", 8.0, _ledge_cells),
    )
}


def campaign(name: str) -> Campaign:
    """The campaign ``name``.

    Raises:
        UnknownNameError: not a key of :data:`CAMPAIGNS`.
    """
    if name not in CAMPAIGNS:
        raise UnknownNameError("campaign", name, CAMPAIGNS)
    return CAMPAIGNS[name]
