"""The Unitree A1 hosted in MuJoCo through dm-control (never imports OMPL).

The model is built at run time from example-robot-data's A1 URDF (:mod:`sim.model`), in
one of three arenas (:mod:`sim.arenas`): ``"flat"``, ``"stones"`` (seeded loose box
stones a few cm high) and ``"ledge"`` (a 0.5 m platform). Physics step: 1 ms.

Contract for controllers (names are stable):

``QuadrupedSim(arena, random_state, *, initial_state="standing", disturbances=(), params=None,
passive_damping_nms_per_rad=0.0)``
    The fast host for a 1 kHz loop, no dm_env overhead.

    - ``reset(initial_state=None, random_state=None, disturbances=None)``: back to t = 0.
    - ``step(tau_nm)``: one 1 ms step with 12 joint torques (N·m) in pinocchio joint order
      (``robots.A1.joint_names``). NaN, Inf or ``|tau| > torque_limit_nm`` (33.5 N·m, from
      the URDF) raises :class:`mp_ompl.errors.OutOfRangeError` naming the joint, the value
      and the limit; nothing is clipped.
    - ``step_passive()``: zero motor torque, plus ``passive_damping_nms_per_rad`` joint
      damping (settable).
    - ``q`` (19,): base position (world, m), base quaternion **x, y, z, w**, 12 joint
      angles (rad). ``v`` (18,): base linear velocity **in the base frame** (m/s), base
      angular velocity in the base frame (rad/s), 12 joint velocities (rad/s) — exactly
      pinocchio's ``JointModelFreeFlyer`` convention for the same URDF (tested against
      pinocchio). ``foot_contacts`` (4,) bool in ``LEG_NAMES`` order, from MuJoCo contacts
      of the foot spheres. ``foot_pos_world`` (4, 3).
      **These are preallocated buffers/views that the next step overwrites**; use
      ``state()`` for copies.
    - ``time_s``, ``step_count``, ``dt_s``, ``tau_nm`` (last applied), ``torque_limit_nm``.
    - ``fell`` (trunk, a hip or a thigh touches the environment now), ``has_fallen`` and
      ``fall_time_s`` (latched since reset), ``mujoco_warnings`` (count since reset).
    - ``physics``: the dm_control ``Physics`` (its ``step`` is this simulator's); ``model``
      and ``data`` (raw MuJoCo). After editing ``data`` by hand call ``forward()``.
    - ``named_state(name, **kw)``: a named initial state on this arena's spawn surface.
    - A diverged simulation raises :class:`PhysicsDivergedError` (MuJoCo's silent
      auto-reset is disabled).

Initial states (pinocchio convention, ``InitialState(q, v)``): ``standing_state()``,
``lying_state()``, ``supine_state()``, ``airborne_state(height_m=0.5,
velocity_world_mps=...)``; by name with ``initial_state("lying" | "supine" | "standing" |
"airborne", **kw)`` (``INITIAL_STATES``); ``airborne_min_height_m(rpy_rad=...)`` is the
lowest base height at which a tilted stance's feet clear the ground.

Disturbances, scheduled in sim time after reset: ``TrunkKick(impulse_ns, start_s,
duration_s=0.01)`` and ``LegPull(leg, segment="foot" | "calf", force_n, start_s,
duration_s)``; ``TrunkKick.random(random_state, ...)`` draws a seeded kick.

``QuadrupedEnv(arena, random_state, *, initial_state="standing", control_timestep_s=0.001,
time_limit_s=inf, ...)``: a dm_env ``Environment`` (dm_control ``control.Environment``)
over the same model, with observation specs ``q``, ``v``, ``foot_contacts`` and a
(12,) torque action spec bounded by the limits.

Rendering: ``rendering_unavailable_reason()`` (``None`` when offscreen rendering works,
otherwise one line), ``OffscreenRenderer`` (frames from the tracking camera), ``Mp4Writer``
(the ffmpeg binary PyPI's imageio-ffmpeg ships). Importing :mod:`sim` on a Linux machine
without a display picks ``MUJOCO_GL`` before MuJoCo or dm_control read it: ``osmesa`` where
OSMesa creates a context, else ``disable`` (runs work and say once that there is no video);
an explicit ``MUJOCO_GL`` is kept (see :mod:`sim._gl`).

Names are exported lazily, so ``import sim`` (and the CLI) stays cheap until one is used.
"""

from __future__ import annotations

import importlib

from sim._gl import choose_gl_backend

choose_gl_backend()

from sim.errors import PhysicsDivergedError  # noqa: E402  (after the GL choice, by design)

_LAZY: dict[str, str] = {
    "QuadrupedSim": "sim.quadruped_sim",
    "QuadrupedEnv": "sim.env",
    "QuadrupedTask": "sim.task",
    "QuadrupedPhysics": "sim.physics",
    "SimParams": "sim.model",
    "build_spec": "sim.model",
    "Arena": "sim.arenas",
    "ARENAS": "sim.arenas",
    "FlatArena": "sim.arenas",
    "StonesArena": "sim.arenas",
    "Stone": "sim.arenas",
    "LedgeArena": "sim.arenas",
    "make_arena": "sim.arenas",
    "Disturbance": "sim.disturbances",
    "TrunkKick": "sim.disturbances",
    "LegPull": "sim.disturbances",
    "InitialState": "sim.initial_states",
    "INITIAL_STATES": "sim.initial_states",
    "initial_state": "sim.initial_states",
    "standing_state": "sim.initial_states",
    "lying_state": "sim.initial_states",
    "supine_state": "sim.initial_states",
    "airborne_min_height_m": "sim.initial_states",
    "airborne_state": "sim.initial_states",
    "NOMINAL_STANCE_RAD": "sim.initial_states",
    "LYING_RAD": "sim.initial_states",
    "rendering_unavailable_reason": "sim.render",
    "OffscreenRenderer": "sim.render",
    "Mp4Writer": "sim.video",
    "run_episode": "sim.runner",
    "EpisodeResult": "sim.runner",
    "EpisodeLog": "sim.runner",
}

__all__ = [
    "PhysicsDivergedError",
    *_LAZY,
]


def __getattr__(name: str) -> object:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'sim' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
