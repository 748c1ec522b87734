"""Safe regions of attraction of the A1's primitives, measured in the simulator.

:mod:`loco.roa.scenarios` draws the situations each primitive meets in practice (kicks,
pulls, lying, tosses, walking on stones); :mod:`loco.roa.trial` replays one and records the
tested primitive's run. The robot-agnostic statistics live in :mod:`mp_ompl.identify`.
"""
