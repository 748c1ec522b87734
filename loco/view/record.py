"""A run's replay: what the browser page draws, as one JSON document.

The replay holds the scene (every geom of the simulator's MuJoCo model: the arena's static
ones once, the robot's per frame as world poses), the disturbances (where and when each
force acts), the primitive timeline with each switch's reason and certificate, each
primitive's S margin at every frame, the plan requests with their trigger, latency and
planned chain, and the tube checks that triggered a replan.

It is written by a run (``loco.log.write_outputs`` with the simulator at hand) as
``replay.json``, or rebuilt from a run folder of a named experiment (the simulator is
rebuilt from the experiment's name and seed, exactly as :func:`loco.run.run_experiment`
builds it, and checked against the logged start).
"""

from __future__ import annotations

import itertools
import json
import math
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from mp_ompl.errors import MalformedArrayError, MpOmplError

#: File name of a recorded replay inside a run folder.
REPLAY_FILE = "replay.json"
#: Format version of the replay document (bumped when the page must change with it).
REPLAY_VERSION = 1
#: Time between replay frames (s of sim time): 50 frames per second of motion.
FRAME_DT_S = 0.02
#: How long a short disturbance (a kick lasts 10 ms) stays drawn after it ends (s).
DISTURBANCE_HOLD_S = 0.3
#: Files a run folder written with ``--out`` must hold.
RUN_FILES = ("log.npz", "events.jsonl", "summary.json")
#: Arrays of log.npz the replay reads, with their trailing shapes.
LOG_ARRAYS: dict[str, tuple[int, ...]] = {
    "t_s": (),
    "q": (19,),
    "v": (18,),
    "contacts": (4,),
    "active": (),
    "ground_z_m": (),
    "replan": (),
    "disturbance_n": (),
    "fell": (),
}
#: Decimals kept in the replay (positions in m, rotation entries, margins).
DECIMALS = 4


class RunFolderError(MpOmplError, ValueError):
    """A run folder (or one of its files) cannot be replayed.

    Attributes:
        field: the folder or file (``"log.npz"``, ``"events.jsonl:3"``).
        value: the offending path or value.
        allowed: what was expected.
    """

    def __init__(self, field: str, value: object, allowed: str) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field}={value!s} not in {allowed}")


class RunFolder(NamedTuple):
    """A run folder's contents: log arrays (name -> array, n ticks), events, summary."""

    path: Path
    log: dict[str, np.ndarray]
    events: list[dict]
    summary: dict


def read_run(directory: str | Path) -> RunFolder:
    """Read and check the run folder ``directory`` (written by ``--out``).

    Raises:
        RunFolderError: the folder or one of :data:`RUN_FILES` is missing or unreadable,
            an events line or the summary is not JSON.
        MalformedArrayError: an array of :data:`LOG_ARRAYS` is missing, has the wrong
            shape or disagrees with the others in length.
    """
    path = Path(directory)
    allowed = "a run folder written by --out (" + ", ".join(RUN_FILES) + ")"
    if not path.is_dir():
        raise RunFolderError("run folder", path, allowed)
    missing = [name for name in RUN_FILES if not (path / name).is_file()]
    if missing:
        raise RunFolderError("run folder", path, f"{allowed}: missing {', '.join(missing)}")
    try:
        with np.load(path / "log.npz", allow_pickle=False) as npz:
            log = {k: np.asarray(npz[k]) for k in npz.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as e:
        raise RunFolderError(
            "log.npz", path / "log.npz", f"a readable .npz archive ({type(e).__name__}: {e})"
        ) from e
    n = None
    for key, tail in LOG_ARRAYS.items():
        if key not in log:
            raise MalformedArrayError(f"log.npz[{key!r}]", "missing", "present (see loco.run)")
        a = log[key]
        if a.ndim != 1 + len(tail) or a.shape[1:] != tail:
            raise MalformedArrayError(f"log.npz[{key!r}].shape", a.shape, f"(n, {tail})")
        if n is None:
            n = a.shape[0]
        elif a.shape[0] != n:
            raise MalformedArrayError(f"log.npz[{key!r}] rows", a.shape[0], f"{n} (as t_s)")
    if not n:
        raise MalformedArrayError("log.npz['t_s'] rows", 0, ">= 1 tick")
    if not np.isfinite(log["t_s"]).all():
        raise MalformedArrayError("log.npz['t_s']", "non-finite", "finite")
    events = []
    try:
        lines = (path / "events.jsonl").read_text().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise RunFolderError("events.jsonl", path / "events.jsonl", f"readable ({e})") from e
    for i, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            event = json.loads(line)
        except json.JSONDecodeError as e:
            raise RunFolderError(f"events.jsonl:{i}", line[:60], f"a JSON object ({e})") from e
        if not (isinstance(event, dict) and "t_s" in event and "type" in event):
            raise RunFolderError(f"events.jsonl:{i}", line[:60], "an object with t_s and type")
        events.append(event)
    try:
        summary = json.loads((path / "summary.json").read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise RunFolderError("summary.json", path / "summary.json", f"a JSON object ({e})") from e
    if not isinstance(summary, dict):
        raise RunFolderError("summary.json", type(summary).__name__, "a JSON object")
    return RunFolder(path, log, events, summary)


# -- the scene --------------------------------------------------------------------------

#: MuJoCo geom type codes -> the page's shape names.
_GEOM_TYPES = {0: "plane", 2: "sphere", 3: "capsule", 4: "ellipsoid", 5: "cylinder", 6: "box"}


def _r(a: np.ndarray) -> list:
    return np.round(np.asarray(a, dtype=np.float64), DECIMALS).tolist()


def _geom(m, g: int) -> dict:
    import mujoco

    return {
        "name": mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}",
        "type": _GEOM_TYPES.get(int(m.geom_type[g]), "box"),
        "size": _r(m.geom_size[g]),
        "rgba": _r(m.geom_rgba[g]),
    }


def scene_frames(sim, q_frames: np.ndarray, disturbances: Sequence = ()) -> tuple[dict, dict]:
    """The scene of ``sim`` (an :class:`sim.QuadrupedSim` after ``reset``) and the per-frame poses
    of its robot's geoms and disturbance points for configurations ``q_frames`` (F, 19)
    (pinocchio convention).

    Returns:
        (scene, frames): scene ``{"static": [geom + pos (3) + mat (9)], "moving": [geom]}``;
        frames ``{"geoms": (F, n_moving, 12) list (pos, row-major mat), "points": (F, D, 3)
        list of each disturbance's point of action (m, world)}``.

    The simulator's data is restored afterwards.
    """
    import mujoco

    from sim.state import q_to_qpos

    m, d = sim.model, sim.data
    qpos0 = d.qpos.copy()
    # The robot's geoms hang under its free-floating trunk; the rest (floor, ledge, loose
    # stones) is drawn where it lies now: the log records the robot's configuration only.
    root = m.body_rootid[m.body(sim.robot.trunk_body).id]
    moving = [g for g in range(m.ngeom) if m.body_rootid[m.geom_bodyid[g]] == root]
    static = [g for g in range(m.ngeom) if m.body_rootid[m.geom_bodyid[g]] != root]
    mujoco.mj_kinematics(m, d)
    scene = {
        "static": [
            {**_geom(m, g), "pos": _r(d.geom_xpos[g]), "mat": _r(d.geom_xmat[g])} for g in static
        ],
        "moving": [_geom(m, g) for g in moving],
        "loose_bodies": int(
            sum(1 for b in set(m.geom_bodyid[static].tolist()) if m.body_jntnum[b] > 0)
        ),
    }
    targets = []
    for dist in disturbances:
        plan = dist.schedule(float(m.opt.timestep))
        if plan.site is None:
            # A schedule without a body acts on the simulated robot's trunk.
            body = sim.robot.trunk_body if plan.body is None else plan.body
            targets.append(("body", m.body(body).id))
        else:
            targets.append(("site", m.site(plan.site).id))
    nf = q_frames.shape[0]
    geoms = np.empty((nf, len(moving), 12))
    points = np.empty((nf, len(targets), 3))
    robot_qpos = sim.mujoco_qpos
    try:
        for i in range(nf):
            q_to_qpos(q_frames[i], out=robot_qpos)
            mujoco.mj_kinematics(m, d)
            geoms[i, :, :3] = d.geom_xpos[moving]
            geoms[i, :, 3:] = d.geom_xmat[moving]
            for j, (kind, ident) in enumerate(targets):
                points[i, j] = d.xipos[ident] if kind == "body" else d.site_xpos[ident]
    finally:
        d.qpos[:] = qpos0
        mujoco.mj_forward(m, d)
    return scene, {"geoms": _r(geoms), "points": _r(points)}


def _disturbance_entries(disturbances: Sequence, dt_s: float, trunk_body: str) -> list[dict]:
    out = []
    for dist in disturbances:
        plan = dist.schedule(dt_s)
        info = dist.describe()
        out.append(
            {
                "kind": str(info.get("type", type(dist).__name__)),
                "start_s": plan.first_step * dt_s,
                "end_s": plan.end_step * dt_s,
                "force_world_n": _r(plan.force_world_n),
                "impulse_world_ns": _r(dist.impulse_world_ns(dt_s)),
                "body": trunk_body if plan.body is None else plan.body,
                "site": plan.site,
                "describe": json.loads(json.dumps(info, default=float)),
            }
        )
    return out


# -- the executive's story --------------------------------------------------------------


def _names() -> dict[int, str]:
    from loco.executive import DAMPING, PRIMITIVE_INDEX

    names = {i: name for name, i in PRIMITIVE_INDEX.items()}
    names[-1] = DAMPING
    return names


def timeline_segments(t_s: np.ndarray, active: np.ndarray, dt_s: float) -> list[dict]:
    """Runs of one active primitive: ``{"t0_s", "t1_s", "primitive"}``, in time order."""
    names = _names()
    change = np.flatnonzero(np.diff(active)) + 1
    edges = np.r_[0, change, t_s.size]
    return [
        {
            "t0_s": float(t_s[a]),
            "t1_s": float(t_s[b - 1] + dt_s),
            "primitive": names.get(int(active[a]), f"#{int(active[a])}"),
        }
        for a, b in itertools.pairwise(edges)
    ]


def switches(events: list[dict]) -> list[dict]:
    """The switch events, each with ``certified`` (True/False/None: the log has no such
    field) and ``kind`` (None when absent)."""
    out = []
    for e in events:
        if e.get("type") != "switch":
            continue
        cert = e.get("certified")
        out.append(
            {
                "t_s": float(e["t_s"]),
                "primitive": e.get("primitive"),
                "previous": e.get("previous"),
                "args": e.get("args", []),
                "reason": e.get("reason", ""),
                "certified": cert if isinstance(cert, bool) else None,
                "kind": e.get("kind"),
            }
        )
    return out


def plan_requests(events: list[dict]) -> list[dict]:
    """Each replan request with its trigger (and the tube deviation/bound when the tube
    triggered it) and the planner's replies (stage, status, latency, compute time, chain
    of primitives with their planned durations) or rejections."""
    by_id: dict[int, dict] = {}
    order = []
    for e in events:
        kind = e.get("type")
        rid = e.get("request_id")
        if kind == "replan_request" and rid is not None:
            req = {
                "id": int(rid),
                "t_s": float(e["t_s"]),
                "trigger": e.get("trigger", "?"),
                "deviation": e.get("deviation"),
                "bound": e.get("bound"),
                "replies": [],
            }
            by_id[int(rid)] = req
            order.append(req)
        elif kind in ("result", "result_rejected") and rid is not None and int(rid) in by_id:
            reply = {k: e.get(k) for k in ("t_s", "stage", "status", "reason")}
            reply["rejected"] = kind == "result_rejected"
            for k in ("latency_ms", "compute_ms", "cost", "error"):
                reply[k] = e.get(k)
            reply["primitives"] = e.get("primitives", [])
            reply["dt_s"] = e.get("dt_s", [])
            by_id[int(rid)]["replies"].append(reply)
    return order


def other_events(events: list[dict]) -> list[dict]:
    """Events that are neither switches nor plan traffic, as ``{"t_s", "type", "text"}``."""
    skip = {"switch", "replan_request", "result", "result_rejected"}
    out = []
    for e in events:
        if e.get("type") in skip:
            continue
        text = ", ".join(f"{k}={v}" for k, v in e.items() if k not in ("t_s", "type"))
        out.append({"t_s": float(e["t_s"]), "type": str(e["type"]), "text": text[:200]})
    return out


def s_margins(
    log: dict[str, np.ndarray],
    frames: np.ndarray,
    sw: list[dict],
    command: tuple[str, Sequence[float]] | None,
) -> dict[str, dict]:
    """Each primitive's S margin (smallest signed margin of its safe set, >= 0 inside) at
    the frames' ticks, evaluated on the logged simulator state with the primitive built
    over the logged ground estimate, as the executive builds it.

    The arguments ξ a primitive's S is evaluated with: those of its latest switch up to
    the frame, before its first switch those of its first switch, else the command's
    (when it is the commanded primitive). A primitive with arguments and none of these has
    no margin (None).

    Returns:
        name -> ``{"margin": [F] (None: no arguments known), "inside": [F] 0/1/None,
        "args_known": bool}``.
    """
    from control.primitives import quadruped_primitives

    x = np.concatenate([log["q"][frames], log["v"][frames]], axis=1)
    t = log["t_s"][frames]
    ground = np.round(log["ground_z_m"][frames], 6)
    out: dict[str, dict] = {}
    cache: dict[float, dict] = {}
    for g in np.unique(ground):
        cache[float(g)] = {p.name: p for p in quadruped_primitives(float(g))}
    names = next(iter(cache.values())).keys()
    for name in names:
        mine = [s for s in sw if s["primitive"] == name]
        n_args = len(next(iter(cache.values()))[name].args.low)
        xi = np.zeros((len(frames), n_args))
        known = np.ones(len(frames), dtype=bool)
        if n_args:
            if mine:
                xi[:] = mine[0]["args"]
                for s in mine:
                    xi[t >= s["t_s"] - 1e-9] = s["args"]
            elif command is not None and command[0] == name:
                xi[:] = command[1]
            else:
                known[:] = False
        margin = np.full(len(frames), np.nan)
        for g, prims in cache.items():
            sel = (ground == g) & known
            if sel.any():
                margin[sel] = prims[name].safe_roa.margin_batch(x[sel], xi[sel])
        out[name] = {
            "margin": [None if not math.isfinite(v) else float(f"{v:.4g}") for v in margin],
            "inside": [None if not math.isfinite(v) else int(v >= 0.0) for v in margin],
            "args_known": bool(known.any()),
        }
    return out


def frame_ticks(log: dict[str, np.ndarray], extra_s: Sequence[float] = ()) -> np.ndarray:
    """Tick indices of the replay's frames: every :data:`FRAME_DT_S`, the last tick, and
    the first tick at or after each time in ``extra_s`` (switches, disturbance onsets), so
    that no short event falls between two frames."""
    t = log["t_s"]
    n = t.size
    dt = float(np.median(np.diff(t))) if n > 1 else 1e-3
    step = max(1, round(FRAME_DT_S / dt))
    ticks = set(range(0, n, step)) | {n - 1}
    for s in extra_s:
        k = int(np.searchsorted(t, s - 1e-9))
        if 0 <= k < n:
            ticks.add(k)
    return np.array(sorted(ticks), dtype=np.int64)


def build_replay(
    run: RunFolder,
    sim,
    disturbances: Sequence = (),
    command: tuple[str, Sequence[float]] | None = None,
    scene_at: str = "end",
) -> dict:
    """The replay document of ``run`` over the scene of ``sim``.

    Args:
        run: the run's log, events and summary.
        sim: the run's :class:`sim.QuadrupedSim` (its arena, stones placed).
        disturbances: the run's disturbances (``sim.disturbances`` objects).
        command: the commanded (primitive, args), for its S margin before any switch.
        scene_at: when ``sim``'s loose bodies (stones) are where they lie: ``"end"`` of
            the run (recorded by the run) or ``"start"`` (rebuilt).
    """
    log, events, summary = run.log, run.events, run.summary
    t = log["t_s"]
    dt = float(sim.dt_s)
    sw = switches(events)
    dist = _disturbance_entries(disturbances, dt, sim.robot.trunk_body)
    frames = frame_ticks(log, [s["t_s"] for s in sw] + [d["start_s"] for d in dist])
    scene, poses = scene_frames(sim, log["q"][frames], disturbances)
    requests = plan_requests(events)
    lacks = [
        "per-tick tracking-tube deviation and bound (only the tube checks that "
        "triggered a replan carry them)",
        "the predicted state trajectory of a plan (only its chain of primitives and "
        "planned durations are logged)",
    ]
    if scene["loose_bodies"]:
        lacks.append(
            f"the poses of {scene['loose_bodies']} loose bodies (stones) over time: they are "
            f"drawn where they lay at the {scene_at} of the run"
        )
    return {
        "version": REPLAY_VERSION,
        "meta": {
            k: summary.get(k)
            for k in ("experiment", "seed", "mode", "success", "fell", "replans", "duration_s")
        }
        | {"dt_s": dt, "command": list(command) if command else None},
        "scene": scene,
        "frames": {
            "t_s": _r(t[frames]),
            "tick": frames.tolist(),
            "geoms": poses["geoms"],
            "base_pos_m": _r(log["q"][frames, :3]),
            "contacts": log["contacts"][frames].astype(int).tolist(),
            "ground_z_m": _r(log["ground_z_m"][frames]),
            "disturbance_n": _r(log["disturbance_n"][frames]),
            "fell": log["fell"][frames].astype(int).tolist(),
            "disturbance_points_m": poses["points"],
        },
        "disturbances": dist,
        "timeline": timeline_segments(t, log["active"], dt),
        "switches": sw,
        "requests": requests,
        "tube_checks": [
            {"t_s": r["t_s"], "deviation": r["deviation"], "bound": r["bound"]}
            for r in requests
            if r["trigger"] == "tube" and r["deviation"] is not None
        ],
        "s_margins": s_margins(log, frames, sw, command),
        "events": other_events(events),
        "lacks": lacks,
    }


def replay_json(replay: dict) -> bytes:
    """The replay as compact UTF-8 JSON (NaN/Inf as null)."""
    return json.dumps(replay, separators=(",", ":"), allow_nan=False).encode()


def write_replay(
    out_dir: str | Path,
    sim,
    disturbances: Sequence = (),
    command: tuple[str, Sequence[float]] | None = None,
) -> Path:
    """Build the replay of the run folder ``out_dir`` (its log, events and summary already
    written) over ``sim`` and write it as ``out_dir/replay.json``; returns the path."""
    run = read_run(out_dir)
    path = Path(out_dir) / REPLAY_FILE
    path.write_bytes(replay_json(build_replay(run, sim, disturbances, command)))
    return path


def rebuild_scene(summary: dict, q0: np.ndarray):
    """The simulator, disturbances and command of a named experiment's run, rebuilt from
    its summary's ``experiment`` and ``seed`` the way :func:`loco.run.run_experiment`
    builds them.

    Raises:
        RunFolderError: the summary names no known experiment or seed, or the rebuilt
            start differs from the logged one (the run was not a plain named experiment).
    """
    from loco.experiments import EXPERIMENTS, get_experiment
    from loco.robots import resolve_bundle

    name, seed = summary.get("experiment"), summary.get("seed")
    if name not in EXPERIMENTS or not isinstance(seed, int):
        raise RunFolderError(
            "summary.json experiment/seed",
            f"{name}/{seed}",
            f"a named experiment ({', '.join(EXPERIMENTS)}) and an int seed, or a "
            f"{REPLAY_FILE} recorded by the run",
        )
    exp = get_experiment(name)
    bundle = resolve_bundle(None)
    rng = np.random.default_rng(seed)
    sim = bundle.make_sim(exp.arena, seed)
    start = exp.start(sim, rng)
    disturbances = exp.disturbances(rng)
    sim.reset(initial_state=start, disturbances=disturbances)
    if not np.allclose(np.asarray(start[0]), q0, atol=1e-9):
        raise RunFolderError(
            "log.npz q[0]",
            "differs from the rebuilt start",
            f"the start of {name} seed {seed} (record the run's {REPLAY_FILE} instead)",
        )
    command = exp.command_for(bundle)
    return sim, tuple(disturbances), (command[0], tuple(command[1]))


def load_replay(directory: str | Path) -> bytes:
    """The replay of the run folder ``directory`` as JSON bytes: its ``replay.json`` when
    the run recorded one, else rebuilt from the folder (named experiments only).

    Raises:
        RunFolderError, MalformedArrayError: see :func:`read_run`, :func:`rebuild_scene`;
            a replay.json that is not this version's JSON.
    """
    run = read_run(directory)
    path = run.path / REPLAY_FILE
    if path.is_file():
        raw = path.read_bytes()
        try:
            doc = json.loads(raw)
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            raise RunFolderError(REPLAY_FILE, path, f"a JSON document ({e})") from e
        if not isinstance(doc, dict) or doc.get("version") != REPLAY_VERSION:
            version = doc.get("version") if isinstance(doc, dict) else None
            raise RunFolderError(f"{REPLAY_FILE} version", version, f"{REPLAY_VERSION}")
        return raw
    sim, disturbances, command = rebuild_scene(run.summary, run.log["q"][0])
    return replay_json(build_replay(run, sim, disturbances, command, scene_at="start"))
