"""Speed of the simulated A1: physics steps per second and the passive drop's real-time factor.

Run: ``/work/venv/bin/python benchmarks/bench_sim.py [--repeats N]``. Prints one line per
figure; each is the best of ``--repeats`` runs (the machine is shared, so the best run is
the least disturbed one).
"""

from __future__ import annotations

import argparse
import time
import timeit

import mujoco
import numpy as np

from sim import QuadrupedSim, airborne_state
from sim.controllers import make_controller
from sim.runner import run_episode
from sim.scenarios import make_scenario


def best_us_per_step(make, step, steps: int, repeats: int) -> float:
    """Best wall time per step over ``repeats`` fresh runs of ``steps`` steps, µs."""
    best = float("inf")
    for _ in range(repeats):
        target = make()
        start = time.perf_counter()
        for _ in range(steps):
            step(target)
        best = min(best, (time.perf_counter() - start) / steps)
    return best * 1e6


def report(label: str, us: float) -> None:
    print(f"{label:<58s} {1e6 / us:9.0f} steps/s  {us:7.1f} us/step")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--steps", type=int, default=3000)
    args = parser.parse_args()
    repeats, steps = args.repeats, args.steps
    zeros = np.zeros(12)
    rng = np.random.default_rng(0)
    torques = rng.uniform(-33.5, 33.5, (steps, 12))

    print(f"MuJoCo {mujoco.__version__}; best of {repeats} runs of {steps} steps (1 ms each)")
    report(
        "flat, raw mujoco.mj_step (standing start, no torque)",
        best_us_per_step(
            lambda: QuadrupedSim("flat", 0),
            lambda s: mujoco.mj_step(s.model, s.data),
            steps,
            repeats,
        ),
    )
    report(
        "flat, QuadrupedSim.step(zeros) (standing start)",
        best_us_per_step(lambda: QuadrupedSim("flat", 0), lambda s: s.step(zeros), steps, repeats),
    )

    def random_torque_step(s: QuadrupedSim) -> None:
        s.step(torques[s.step_count])

    report(
        "flat, QuadrupedSim.step(random torques)",
        best_us_per_step(lambda: QuadrupedSim("flat", 0), random_torque_step, steps, repeats),
    )
    report(
        "flat, QuadrupedSim.step + reads of q, v, foot_contacts",
        best_us_per_step(
            lambda: QuadrupedSim("flat", 0),
            lambda s: (s.step(zeros), s.q, s.v, s.foot_contacts),
            steps,
            repeats,
        ),
    )
    report(
        "stones, QuadrupedSim.step(zeros) (standing start, stones at rest)",
        best_us_per_step(
            lambda: QuadrupedSim("stones", 0), lambda s: s.step(zeros), steps, repeats
        ),
    )
    onto_stones = airborne_state(height_m=0.45, base_xy_m=(0.8, 0.0))
    report(
        "stones, QuadrupedSim.step_passive (dropped onto the stones)",
        best_us_per_step(
            lambda: QuadrupedSim("stones", 0, initial_state=onto_stones),
            lambda s: s.step_passive(),
            steps,
            repeats,
        ),
    )
    report(
        "ledge, QuadrupedSim.step(zeros) (standing start)",
        best_us_per_step(lambda: QuadrupedSim("ledge", 0), lambda s: s.step(zeros), steps, repeats),
    )

    probe = QuadrupedSim("flat", 0)
    probe.step(zeros)
    for label, stmt in (
        ("read q (after a step)", "s._q_stamp = -1; s.q"),
        ("read v (after a step)", "s._v_stamp = -1; s.v"),
        ("read foot_contacts", "s.foot_contacts"),
    ):
        n = 20000
        us = min(timeit.repeat(stmt, globals={"s": probe}, number=n, repeat=repeats)) / n * 1e6
        print(f"{label:<58s} {us:7.2f} us")

    scenario, controller = make_scenario("drop"), make_controller("passive")
    for record in (False, True):
        best = max(
            run_episode(scenario.make_sim(0), controller, 2.0, record=record)[0].real_time_factor
            for _ in range(repeats)
        )
        label = "passive drop, 2 s, real-time factor" + (" (with log)" if record else "")
        print(f"{label:<58s} {best:9.1f} x")


if __name__ == "__main__":
    main()
