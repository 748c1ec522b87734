"""Safe regions of attraction of the A1's primitives, measured in the simulator.

:mod:`loco.roa.scenarios` draws the situations each primitive meets in practice (kicks,
pulls, lying, tosses, walking on stones); :mod:`loco.roa.trial` replays one and records the
tested primitive's run. The robot-agnostic statistics live in :mod:`mp_ompl.identify`.
"""

from mp_ompl.identify.estimate import FitConfig

#: How the A1's safe RoAs are fitted: ε is 1.5 × the 90th percentile of the settled error
#: of safe runs (the robot's typical settled tracking, with a margin, rather than its worst
#: run: a safe run that never settles — feet that slid under a kick — is then a failure S
#: must exclude, not a reason to loosen ε for every run); the rest are the defaults (S a
#: box certified at P(success | x0 ∈ S) >= 0.99 with 95 % one-sided Clopper–Pearson).
A1_FIT = FitConfig(epsilon_quantile=0.9, epsilon_margin=1.5)
