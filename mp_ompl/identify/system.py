"""What identification needs from a robot, and the campaign trial that runs one sample.

A robot package provides a *system factory*: a module-level function, named
``"package.module:function"``, that takes scalar keyword parameters and returns an
:class:`IdentificationSystem`. Every campaign worker calls it itself (cached per process),
so only the factory's name, its parameters and a seed cross process boundaries.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

import numpy as np

from mp_ompl.errors import MalformedArrayError, OutOfRangeError, UnknownNameError
from mp_ompl.identify.features import FeatureMap
from mp_ompl.primitive import MotionPrimitive


class StartSample(NamedTuple):
    """One start of a primitive: state x0 (n,), arguments ξ (a,), initial time t0 (s)."""

    x0: np.ndarray
    xi: np.ndarray
    t0_s: float


class ClosedLoopRun(NamedTuple):
    """A closed-loop run of the primitive's controller from a start.

    Attributes:
        times_s: (m,) primitive time of each sample (s), increasing, times_s[0] = t0.
        states: (m, n) the state at each sample.
        safe: False if the rollout saw a failure C cannot express (a fall, a simulator
            error); True otherwise.
        failure: what failed ("" when nothing did).
    """

    times_s: np.ndarray
    states: np.ndarray
    safe: bool
    failure: str = ""


#: ``sample_start(rng) -> StartSample``.
StartSampler = Callable[[np.random.Generator], StartSample]
#: ``rollout(x0, xi, t0_s, rng) -> ClosedLoopRun``: the closed loop from (x0, ξ, t0).
RolloutFn = Callable[[np.ndarray, np.ndarray, float, np.random.Generator], ClosedLoopRun]


class IdentificationSystem(NamedTuple):
    """A primitive with the sampler of its starts, its rollout and the features of S."""

    primitive: MotionPrimitive
    sample_start: StartSampler
    rollout: RolloutFn
    features: FeatureMap


_CACHE: dict[tuple[str, tuple[tuple[str, Any], ...]], IdentificationSystem] = {}
SYSTEM_KEY = "system"


def load_factory(name: str) -> Callable[..., IdentificationSystem]:
    """The factory ``"package.module:function"``.

    Raises:
        UnknownNameError: malformed name, or no such module or attribute.
    """
    if not isinstance(name, str) or name.count(":") != 1:
        raise UnknownNameError("system factory", name, ("package.module:function",))
    module_name, attr = name.split(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as e:
        raise UnknownNameError("system factory module", module_name, ("importable modules",)) from e
    fn = getattr(module, attr, None)
    if not callable(fn):
        raise UnknownNameError(f"system factory in {module_name}", attr, ("callables",))
    return fn


def build_system(factory: str, params: Mapping[str, Any]) -> IdentificationSystem:
    """``factory(**params)``, built once per process and parameter set.

    Raises:
        UnknownNameError: see :func:`load_factory`.
        OutOfRangeError: the factory did not return an IdentificationSystem.
    """
    key = (factory, tuple(sorted(params.items())))
    system = _CACHE.get(key)
    if system is None:
        system = load_factory(factory)(**params)
        if not isinstance(system, IdentificationSystem):
            raise OutOfRangeError(
                f"{factory}() result", type(system).__name__, "IdentificationSystem"
            )
        _CACHE[key] = system
    return system


def _check_run(run: ClosedLoopRun, dim: int, t0_s: float) -> tuple[np.ndarray, np.ndarray]:
    times = np.asarray(run.times_s, dtype=float)
    states = np.asarray(run.states, dtype=float)
    if times.ndim != 1 or times.size < 1 or states.shape != (times.size, dim):
        raise MalformedArrayError(
            "rollout (times_s, states)", (times.shape, states.shape), f"(m,), (m, {dim})"
        )
    if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0) or abs(times[0] - t0_s) > 1e-9:
        raise MalformedArrayError(
            "rollout times_s", times[:3], f"finite, increasing, from t0={t0_s:g}"
        )
    return times, states


#: Times since t0 (s) at which a trial records the extremes of φ(x) - φ(x*) over the rest
#: of its run (``tube_low``, ``tube_high``): the exit tube after a Δt_min is read at the
#: last grid time <= Δt_min, a window that contains the one after Δt_min (conservative).
TUBE_GRID_S = (0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0)


def setpoint_trace(
    primitive: MotionPrimitive, x0: np.ndarray, xi: np.ndarray, times_s: np.ndarray
) -> np.ndarray:
    """x*(x0, ξ, t) (m, n) at the run's times (s)."""
    return np.array([primitive.setpoint(x0, xi, float(t)) for t in times_s])


def tracking_errors(
    primitive: MotionPrimitive,
    x0: np.ndarray,
    xi: np.ndarray,
    times_s: np.ndarray,
    states: np.ndarray,
    ref: np.ndarray | None = None,
) -> np.ndarray:
    """e(t) = ||W (x(t) - x*(x0, ξ, t))|| (m,) along a run (W: the deviation weights);
    ``ref``: x* at ``times_s`` when already computed."""
    w = primitive.deviation_weights
    if ref is None:
        ref = setpoint_trace(primitive, x0, xi, times_s)
    return np.linalg.norm((states - ref) * w, axis=1)


def tube_extremes(
    features: FeatureMap, xi: np.ndarray, tau_s: np.ndarray, states: np.ndarray, ref: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(low, high), each (G·k,) row-major over (TUBE_GRID_S, features): the min and the
    max of φ(x(τ)) - φ(x*(τ)) over τ >= each grid time (NaN where the run ends before)."""
    dev = np.array(
        [
            features.numeric(x, xi) - features.numeric(r, xi)
            for x, r in zip(states, ref, strict=True)
        ]
    )  # (m, k)
    k = features.dim
    low = np.full((len(TUBE_GRID_S), k), np.nan)
    high = np.full((len(TUBE_GRID_S), k), np.nan)
    # suffix extremes: over samples i.. end
    suf_lo = np.minimum.accumulate(dev[::-1], axis=0)[::-1]
    suf_hi = np.maximum.accumulate(dev[::-1], axis=0)[::-1]
    first = np.searchsorted(tau_s, np.asarray(TUBE_GRID_S) - 1e-9)
    for g, i in enumerate(first.tolist()):
        if i < len(tau_s):
            low[g], high[g] = suf_lo[i], suf_hi[i]
    return low.reshape(-1), high.reshape(-1)


def identification_trial(params: Mapping[str, Any], seed: int) -> dict[str, Any]:
    """Campaign trial: sample a start, roll the closed loop out, measure it.

    ``params[SYSTEM_KEY]`` names the factory; the other entries are its keyword arguments.
    Outputs: x0, xi, t0_s, features (k,), d0 (the initial deviation ||W(x0 - x*(t0))||),
    dead_s (the primitive's dead time, s, :meth:`MotionPrimitive.dead_time_s`), tau_s
    (times since t0), err (e(t)), rollout_safe, in_safe_set (every sample in C),
    x0_in_safe_set (the start in C: only such starts can lie in S = C ∩ region), failure,
    tube_low / tube_high (see :func:`tube_extremes`).
    """
    factory = params[SYSTEM_KEY]
    system = build_system(factory, {k: v for k, v in params.items() if k != SYSTEM_KEY})
    prim = system.primitive
    rng = np.random.default_rng(seed)
    start = system.sample_start(rng)
    x0 = np.asarray(start.x0, dtype=float)
    xi = np.asarray(start.xi, dtype=float).reshape(-1)
    t0 = float(start.t0_s)
    if x0.shape != (prim.state_dim,) or not np.all(np.isfinite(x0)):
        raise MalformedArrayError("sampled x0", x0.shape, f"finite ({prim.state_dim},)")
    run = system.rollout(x0, xi, t0, rng)
    times, states = _check_run(run, prim.state_dim, t0)
    ref = setpoint_trace(prim, x0, xi, times)
    err = tracking_errors(prim, x0, xi, times, states, ref)
    tube_low, tube_high = tube_extremes(system.features, xi, times - t0, states, ref)
    in_c = all(prim.safe_set.contains(x, xi) for x in states)
    return {
        "x0": x0,
        "xi": xi,
        "t0_s": t0,
        "features": system.features.numeric(x0, xi),
        "d0": float(np.sqrt(prim.deviation_sq(x0, xi, t0))),
        "dead_s": float(prim.dead_time_s(x0, xi, t0)),
        "tau_s": times - t0,
        "err": err,
        "rollout_safe": bool(run.safe),
        "in_safe_set": bool(in_c),
        "x0_in_safe_set": bool(prim.safe_set.contains(x0, xi)),
        "failure": str(run.failure),
        "tube_low": tube_low,
        "tube_high": tube_high,
    }
