"""Controller cost per tick and closed-loop real-time factor of the A1 primitives, and the
QP plugins measured on the real ID-QP.

Run: ``python benchmarks/bench_control.py`` (about a minute; ``--quick`` halves it).
Prints one line per figure; nothing here is asserted (speed is not tested).
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def closed_loop(quick: bool) -> None:
    from loco.runner import run_primitive
    from sim.initial_states import airborne_state

    scale = 0.5 if quick else 1.0
    toss = airborne_state(height_m=0.5, velocity_world_mps=(0.5, 0.0, 0.0))
    cases = [
        ("lie", {}, "standing", 3.0),
        ("stand", {"h": 0.25, "theta_y": 0.1}, "standing", 3.0),
        ("walk", {"h": 0.25, "vx": 0.2}, "standing", 6.0),
        ("walk", {"h": 0.25, "vy": 0.15, "wz": 0.4}, "standing", 6.0),
        ("land", {}, (toss.q, toss.v), 2.5),
    ]
    print("closed loop (1 kHz, flat ground): controller ms per tick median / p99, RTF")
    for name, args, start, duration in cases:
        r = run_primitive(name, args, start=start, duration_s=duration * scale)
        label = f"{name}({', '.join(f'{k}={v:g}' for k, v in args.items())})"
        print(
            f"  {label:32s} median {r.controller_ms['median']:.3f} ms  "
            f"p99 {r.controller_ms['p99']:.3f} ms  real-time factor {r.real_time_factor:.2f}  "
            f"qp_failures {r.qp_failures}  fell {r.fell}"
        )


def _qp_instances(n: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(q, v, stance) from a trotting run: the QP as the controller meets it."""
    from loco.runner import run_primitive

    r = run_primitive("walk", {"h": 0.25, "vx": 0.2}, start="standing", duration_s=2.0)
    idx = np.linspace(200, r.log.t_s.size - 1, n).astype(int)
    return [(r.log.q[k], r.log.v[k], r.log.contacts[k]) for k in idx]


def qp_solvers(quick: bool) -> None:
    import casadi as ca

    from control.controllers.trunk_tracking import TrunkTracker
    from control.kinematics import feet_world
    from control.model import default_robot
    from control.qp import N_CON, N_VAR, SOLVER_OPTIONS

    robot = default_robot()
    instances = _qp_instances(100 if quick else 300)
    print("ID-QP (30 variables, 46 rows) on states of a trot, per solve incl. assembly:")
    reference = None
    for solver in SOLVER_OPTIONS:
        tr = TrunkTracker(robot, solver=solver)
        taus, times, fails = [], [], 0
        for q, v, stance in instances:
            tr.set_trunk_reference(
                q[0:3], (0.2, 0.0, 0.0), (0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0)
            )
            tr.qp.foot_ref[:, 0:3] = feet_world(q, robot.geometry)
            out = np.zeros(12)
            tr.integrate = False
            ok = tr.solve(q, v, stance, 0.001, out)
            t0 = time.perf_counter()
            for _ in range(5):
                tr.qp.solve()
            times.append((time.perf_counter() - t0) / 5)
            fails += not ok
            taus.append(out)
        taus = np.array(taus)
        if reference is None:
            reference = taus
        dev = float(np.abs(taus - reference).max())
        print(
            f"  {solver:8s} median {np.median(times) * 1e3:.3f} ms  p99 "
            f"{np.percentile(times, 99) * 1e3:.3f} ms  failures {fails}/{len(instances)}  "
            f"max |τ - τ_daqp| {dev:.2e} N·m"
        )
    # The cost of calling a conic plugin through a dict vs through a FunctionBuffer.
    rng = np.random.default_rng(0)
    A = rng.normal(size=(N_CON, N_VAR))
    Hm = rng.normal(size=(N_VAR, N_VAR))
    H = Hm @ Hm.T + np.eye(N_VAR)
    g = rng.normal(size=N_VAR)
    lba, uba = -1e3 * np.ones(N_CON), 1e3 * np.ones(N_CON)
    conic = ca.conic(
        "bare",
        "daqp",
        {"h": ca.Sparsity.dense(N_VAR, N_VAR), "a": ca.Sparsity.dense(N_CON, N_VAR)},
        {"error_on_fail": False},
    )
    args = {"h": H, "g": g, "a": A, "lba": lba, "uba": uba}
    conic(**args)
    t0 = time.perf_counter()
    for _ in range(200):
        conic(**args)
    dict_ms = (time.perf_counter() - t0) / 200 * 1e3
    buf, ev = conic.buffer()
    inf = np.full(N_VAR, np.inf)
    keep = [H.reshape(-1), g, A.reshape(-1, order="F"), lba, uba, -inf, inf]
    for i, arr in enumerate(keep):
        buf.set_arg(i, memoryview(arr))
    x = np.zeros(N_VAR)
    buf.set_res(0, memoryview(x))
    ev()
    t0 = time.perf_counter()
    for _ in range(2000):
        ev()
    buf_ms = (time.perf_counter() - t0) / 2000 * 1e3
    print(
        f"  bare daqp, random dense QP: dict call {dict_ms:.3f} ms, FunctionBuffer {buf_ms:.3f} ms"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter runs")
    args = parser.parse_args()
    closed_loop(args.quick)
    qp_solvers(args.quick)


if __name__ == "__main__":
    main()
