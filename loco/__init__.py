"""The top layer: planner, controllers and simulator run together.

Everything that combines :mod:`mp_ompl` (planning), :mod:`control` (the robot's control laws
and primitives) and :mod:`sim` (the simulated robot) lives here, so those packages never
import one another:

- :mod:`loco.executive`: the paper's motion primitive control framework (Section IV-C), the
  1 kHz loop over a plant with the simulator's interface (path following, replan triggers,
  fallback);
- :mod:`loco.planning_worker`: planning in a separate process (``AsyncPlanner``) or
  in-process after a fixed latency (``LockstepPlanner``), with an OCS2-MRT-style buffer;
- :mod:`loco.experiments`: the paper's five experiments; :func:`loco.run.run_experiment`;
- :mod:`loco.roa`: the A1's safe regions of attraction measured in the simulator;
- :mod:`loco.baselines`, :mod:`loco.campaigns`: the state-machine baseline and the
  robustness campaigns;
- :mod:`loco.runner`: one primitive closed loop (``mp-ompl run-primitive``).
"""
