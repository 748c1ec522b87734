"""Tracking error e(t) = ||W (x(t) - x*(x0, ξ, t))|| of each A1 primitive's closed loop
against its setpoint, for the cases of issue 9 (flat arena, seed 0, 4 s).

Prints, per case, the largest e(t) in a few time windows and the final e, then the
physical components' worst values after 1 s (height m, world velocity m/s, yaw rad,
largest joint error rad); run with ``PYTHONPATH=$PWD python benchmarks/bench_setpoints.py``.
"""

from __future__ import annotations

from control.primitives import PRIMITIVES
from loco.runner import run_primitive
from loco.setpoint_tracking import tracking_trace

CASES = [
    ("stand", {"h": 0.30, "theta_y": 0.1}, "standing"),
    ("walk", {"h": 0.25, "vx": 0.2}, "standing"),
    ("walk", {"h": 0.25, "vx": 0.3, "vy": 0.1, "wz": 0.3}, "standing"),
    ("lie", {}, "standing"),
    ("land", {}, "airborne"),
]
WINDOWS_S = [(0.0, 0.1), (0.1, 0.5), (0.5, 1.0), (1.0, 2.0), (2.0, 4.0)]


def main() -> None:
    head = " ".join(f"{a:.1f}-{b:.1f}s" for a, b in WINDOWS_S)
    print(f"{'case':58s} {head}   final")
    components = []
    for name, args, start in CASES:
        r = run_primitive(name, args, start=start, duration_s=4.0, seed=0)
        p = PRIMITIVES[name]()
        xi = p.args.from_mapping(args, name)
        tr = tracking_trace(p, xi, r.log.t_s, r.log.q, r.log.v, stride=5)
        cells = []
        for a, b in WINDOWS_S:
            k = (tr.t_s >= a) & (tr.t_s < b)
            cells.append(f"{tr.weighted[k].max():8.3f}")
        label = f"{name} {args} from {start}"
        print(f"{label:58s} {' '.join(cells)} {tr.weighted[-1]:7.3f}")
        late = tr.after(1.0)
        components.append(
            (
                label,
                (
                    abs(late.height_m).max(),
                    abs(late.velocity_heading_mps).max(),
                    abs(late.yaw_rad).max(),
                    late.joints_rad.max(),
                ),
            )
        )
    print(f"\n{'after 1 s: worst':58s}   |dz| m |dv| m/s |dyaw| rad |dq| rad")
    for label, vals in components:
        print(f"{label:58s} " + " ".join(f"{v:8.3f}" for v in vals))


if __name__ == "__main__":
    main()
