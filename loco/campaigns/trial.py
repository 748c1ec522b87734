"""One campaign trial: the cell's experiment, seeded, run by one method in lockstep.

:func:`campaign_trial` is a campaign-engine trial (``trial(params, seed) -> row``): the
params name the campaign, the method, the planner and the cell; the seed draws the rest
(kick time, gait phase, which rear foot, the stone layout, the toss heading). Lockstep
planning (iteration-budgeted searches applied after a fixed latency) makes a trial's
result independent of the worker it lands on and of the machine's load, with every
planner: OMPL's (``planner`` rrt, kpiece, est) are seeded per request like ours
(:meth:`mp_ompl.ompl.PlanningSetup.make_planner`), not by what ran before on a worker.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from loco.campaigns.definitions import DEFAULT_ROBOT, Campaign, campaign  # noqa: F401
from loco.executive import ExecutiveConfig
from loco.experiments.base import Experiment, no_disturbances
from loco.experiments.ledge import toss_state

#: Kick onset (s): standing, any time after the start; walking, after the 0.5 s ramp at a
#: random gait phase (the trot's period is 0.3 s).
KICK_STAND_S = (1.0, 2.0)
KICK_WALK_S = (2.0, 3.0)
PULL_START_S = (2.0, 3.0)
#: Toss heading about the ledge's normal (rad): it must go over the edge.
TOSS_HEADING_RAD = math.pi / 4


def _kick(level_ns: float, direction_deg: float, window_s: tuple[float, float]):
    def disturbances(rng: np.random.Generator) -> tuple:
        from sim import TrunkKick

        d = math.radians(direction_deg)
        impulse = level_ns * np.array([math.cos(d), math.sin(d), 0.0])
        return (TrunkKick(impulse_ns=impulse, start_s=float(rng.uniform(*window_s))),)

    return disturbances


def _pull(force_n: float, pull_s: float):
    def disturbances(rng: np.random.Generator) -> tuple:
        from sim import LegPull

        leg = "RL" if rng.random() < 0.5 else "RR"
        start = float(rng.uniform(*PULL_START_S))
        force = np.array([-force_n, 0.0, 0.0])  # backward
        return (LegPull(leg=leg, force_n=force, start_s=start, duration_s=pull_s),)

    return disturbances


def _toss(speed_mps: float):
    def start(sim, rng: np.random.Generator):
        return toss_state(sim, speed_mps, rng.uniform(-TOSS_HEADING_RAD, TOSS_HEADING_RAD))

    return start


def _standing(sim, rng: np.random.Generator):
    del rng
    return sim.named_state("standing")


def cell_experiment(spec: Campaign, cell: Mapping[str, object]) -> Experiment:
    """The experiment of one cell of ``spec`` (its command: the robot's nominal one of
    ``spec.command``, resolved when it runs)."""
    start, disturbances = _standing, no_disturbances
    if spec.name in ("kick-stand", "kick-walk"):
        window = KICK_STAND_S if spec.name == "kick-stand" else KICK_WALK_S
        disturbances = _kick(float(cell["impulse_ns"]), float(cell["direction_deg"]), window)
    elif spec.name == "leg-pull":
        disturbances = _pull(float(cell["force_n"]), float(cell["pull_s"]))
    elif spec.name == "ledge":
        start = _toss(float(cell["speed_mps"]))
    return Experiment(
        name=spec.name,
        arena=spec.arena,
        command=spec.command,
        duration_s=spec.duration_s,
        start=start,
        disturbances=disturbances,
        description=f"campaign {spec.name}",
    )


def campaign_trial(params: Mapping[str, object], seed: int) -> dict[str, object]:
    """Run one trial; its row: success, fell, falls, recover_s (nan if never), distance_m,
    replans, plan_ms (median, nan without plans), primitives (those used, in order),
    switches, missed_handovers (hand-overs found missed, :class:`loco.executive.ExecutiveConfig`
    ``missed_handover_s``), uncertified_moves (switches that started a primitive outside
    its S, Roll or damping: :mod:`loco.switches`) and uncertified_kinds (their distinct
    kinds, sorted and comma-joined; "" when every switch was certified). The robot is
    ``params["robot"]``, found through its entry point (absent: :data:`DEFAULT_ROBOT`'s
    bundle)."""
    from loco.run import run_experiment

    spec = campaign(str(params["campaign"]))
    exp = cell_experiment(spec, params)
    config = ExecutiveConfig(planner=str(params["planner"]))
    result = run_experiment(
        exp,
        int(seed) % 2**31,
        mode="lockstep",
        config=config,
        method=str(params["method"]),
        progress=False,
        robot=params.get("robot"),  # None: the A1 (DEFAULT_ROBOT)
    )
    used = list(dict.fromkeys(e["primitive"] for e in result.timeline))
    plan = result.plan_ms["median"]
    return {
        "success": bool(result.success),
        "fell": bool(result.fell),
        "falls": int(result.falls),
        "recover_s": math.nan if result.recover_s is None else float(result.recover_s),
        "distance_m": float(result.distance_m),
        "replans": int(result.replans),
        "plan_ms": math.nan if plan is None else float(plan),
        "primitives": "+".join(used),
        "switches": len(result.timeline),
        "missed_handovers": sum(e["type"] == "missed_handover" for e in result.events),
        "uncertified_moves": len(result.uncertified),
        "uncertified_kinds": uncertified_kinds(result.uncertified),
    }


def uncertified_kinds(moves: list[dict]) -> str:
    """The distinct kinds of ``moves`` (``{t_s, kind, primitive}`` each), sorted and
    comma-joined ("" for none; a move without a kind counts as ``unclassified``)."""
    return ",".join(sorted({str(m["kind"] or "unclassified") for m in moves}))
