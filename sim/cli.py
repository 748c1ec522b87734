"""``mp-ompl sim``: run a scenario with a controller and report what happened.

Example: ``mp-ompl sim --scenario drop --controller passive --seed 0 --json``.
With ``--json`` one JSON object is printed; ``--out DIR`` writes ``log.npz`` (states,
contacts, torques) and, where offscreen rendering works, ``video.mp4`` (encoded by
imageio-ffmpeg's bundled ffmpeg). Where it does not — no display and no OSMesa, or
``MUJOCO_GL=disable`` to skip the video on purpose — the run still completes and one line
``mp-ompl sim: no video: <reason>`` goes to stderr.
Imports only the registries until ``run`` is called (MuJoCo loads there).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from mp_ompl.errors import MpOmplError, OutOfRangeError, UnknownNameError
from sim.controllers import CONTROLLERS
from sim.scenarios import SCENARIOS

if TYPE_CHECKING:
    from robots import QuadrupedDescription
    from sim.model import SimParams
    from sim.quadruped_sim import QuadrupedSim
    from sim.render import OffscreenRenderer
    from sim.video import Mp4Writer

#: Exception types that are the user's fault: one line on stderr, exit code 2.
ERRORS: tuple[type[BaseException], ...] = (MpOmplError,)

#: Video settings for --out.
VIDEO_WIDTH = 320
VIDEO_HEIGHT = 240
VIDEO_FPS = 30.0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``sim`` subcommand."""
    parser = subparsers.add_parser(
        "sim",
        help="simulate a robot in MuJoCo (dm-control): a scenario driven by a controller",
        description="Run a scenario (arena, start, disturbances) with a controller and report.",
    )
    parser.add_argument(
        "--scenario",
        default="drop",
        help=f"scenario name (registered: {', '.join(sorted(SCENARIOS))}; default drop)",
    )
    parser.add_argument(
        "--controller",
        default="passive",
        help=f"controller name (registered: {', '.join(sorted(CONTROLLERS))}; default passive)",
    )
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument(
        "--duration", type=float, default=None, help="simulated time, s (default: scenario's)"
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="directory for log.npz and video.mp4 (no video where rendering is unavailable, "
        "or with MUJOCO_GL=disable; one 'no video:' line says why)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--robot",
        default="a1",
        metavar="NAME",
        help="the robot: an installed robot bundle (mp_ompl.robots entry point; default a1)",
    )
    parser.set_defaults(run=run)


def robot_sim_parts(name: str) -> tuple[QuadrupedDescription, SimParams]:
    """The description and simulator parameters of the robot bundle ``name``, an entry
    point of ``mp_ompl.robots`` (a plugin: ``sim`` reads the bundle's ``description`` and
    ``sim`` attributes and imports none of the packages that define it).

    Raises:
        UnknownNameError: no such entry point (the message lists them).
    """
    import importlib.metadata

    points = {p.name: p for p in importlib.metadata.entry_points(group="mp_ompl.robots")}
    if name not in points:
        hint = "robots are the 'mp_ompl.robots' entry points; reinstall after adding one"
        raise UnknownNameError("robot", name, sorted(points), hint=hint)
    bundle = points[name].load()
    return bundle.description, bundle.sim


def run(args: argparse.Namespace) -> int:
    """Run the simulation described by ``args``; 0 when it ran to the end.

    Raises:
        MpOmplError: unknown scenario/controller, bad seed or duration, diverged physics.
    """
    from sim.controllers import make_controller
    from sim.scenarios import make_scenario

    if args.scenario not in SCENARIOS:
        raise UnknownNameError("scenario", args.scenario, SCENARIOS)
    if args.controller not in CONTROLLERS:
        raise UnknownNameError("controller", args.controller, CONTROLLERS)
    if not 0 <= args.seed < 2**32:
        raise OutOfRangeError("seed", args.seed, "[0, 2**32)")
    if args.out is not None and args.out.exists() and not args.out.is_dir():
        raise OutOfRangeError("out", str(args.out), "a directory (or a path to create)")

    description, params = robot_sim_parts(args.robot)
    scenario = make_scenario(args.scenario)
    controller = make_controller(args.controller)
    duration_s = scenario.default_duration_s if args.duration is None else args.duration

    from sim.runner import MAX_DURATION_S, run_episode

    if not 0.0 < duration_s <= MAX_DURATION_S:
        raise OutOfRangeError("duration", duration_s, f"(0, {MAX_DURATION_S}] s")

    sim = scenario.make_sim(args.seed, description, params)
    renderer = writer = None
    video_path: Path | None = None
    video_note: str | None = None
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        renderer, writer, video_note = _open_video(sim, args.out / "video.mp4")
        if writer is not None:
            video_path = writer.path

    def on_frame(current: QuadrupedSim) -> None:
        writer.write(renderer.render(current.data))

    try:
        result, log = run_episode(
            sim,
            controller,
            duration_s,
            record=args.out is not None,
            on_frame=on_frame if writer is not None else None,
            frame_period_s=1.0 / VIDEO_FPS,
        )
    finally:
        if renderer is not None:
            renderer.close()
        if writer is not None:
            writer.close()

    log_path = log.save_npz(args.out / "log.npz") if log is not None else None
    report = {
        "scenario": scenario.name,
        "controller": controller.name,
        "seed": args.seed,
        "fell": result.fell,
        "fall_time_s": result.fall_time_s,
        "final_base_height": result.final_base_height_m,
        "final_max_speed": result.final_max_speed,
        "finite": result.finite,
        "sim_time_s": result.sim_time_s,
        "wall_time_s": result.wall_time_s,
        "real_time_factor": result.real_time_factor,
        "mujoco_warnings": result.mujoco_warnings,
        "steps": result.steps,
        "log": str(log_path) if log_path else None,
        "video": str(video_path) if video_path else None,
    }
    if video_note is not None:
        print(f"mp-ompl sim: no video: {video_note}", file=sys.stderr)
    if args.json:
        print(json.dumps(report))
    else:
        print(
            f"{scenario.name} / {controller.name} (seed {args.seed}): "
            f"{'fell' if result.fell else 'did not fall'}"
            + (f" at {result.fall_time_s:.3f} s" if result.fall_time_s is not None else "")
            + f"; final base height {result.final_base_height_m:.3f} m; "
            f"{result.sim_time_s:.3f} s simulated in {result.wall_time_s:.3f} s "
            f"(x{result.real_time_factor:.1f} real time); "
            f"{result.mujoco_warnings} MuJoCo warnings"
        )
        for label, path in (("log", log_path), ("video", video_path)):
            if path is not None:
                print(f"{label}: {path}")
    return 0


def _open_video(
    sim: QuadrupedSim, path: Path
) -> tuple[OffscreenRenderer | None, Mp4Writer | None, str | None]:
    """(renderer, writer, None) or (None, None, reason) when video cannot be made here."""
    from sim.render import OffscreenRenderer, rendering_unavailable_reason
    from sim.video import Mp4Writer, video_unavailable_reason

    reason = rendering_unavailable_reason() or video_unavailable_reason()
    if reason is not None:
        return None, None, reason
    renderer = OffscreenRenderer(sim.model, width=VIDEO_WIDTH, height=VIDEO_HEIGHT)
    try:
        writer = Mp4Writer(path, width=VIDEO_WIDTH, height=VIDEO_HEIGHT, fps=VIDEO_FPS)
    except BaseException:
        renderer.close()
        raise
    return renderer, writer, None
