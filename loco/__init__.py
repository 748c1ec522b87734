"""The closed loop: motion primitive graphs run on the A1 at 1 kHz (Section IV-C).

- :mod:`loco.executive`: the 1 kHz executive over a plant with the simulator's interface
  (path following, replan triggers, fallback).
- :mod:`loco.planning_worker`: planning in a separate process (``AsyncPlanner``) or
  in-process after a fixed latency (``LockstepPlanner``), with an OCS2-MRT-style buffer.
- :mod:`loco.experiments`: the paper's five experiments as named scenarios;
  :func:`loco.run.run_experiment` runs one.

``loco`` sits above ``mp_ompl``, ``control`` and ``sim``; nothing below imports it.
"""
