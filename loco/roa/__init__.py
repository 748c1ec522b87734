"""Safe regions of attraction of the A1's primitives, measured in the simulator.

:mod:`loco.roa.scenarios` draws the situations each primitive meets in practice (kicks,
pulls, lying, tosses, walking on stones); :mod:`loco.roa.trial` replays one and records the
tested primitive's run. The robot-agnostic statistics live in :mod:`mp_ompl.identify`.
"""

from mp_ompl.identify.estimate import FitConfig

#: How the A1's safe RoAs are fitted: ε is 1.5 × the 90th percentile of the settled error
#: of safe runs, and the envelope (M, α) must bound 90 % of the safe runs' traces — the
#: robot's typical tracking, with a margin, rather than its worst run. A safe run that
#: never settles (feet that slid under a kick, a trot that keeps drifting from a command)
#: is then labelled a failure, which S must exclude to be certified, instead of loosening
#: ε or the envelope for every run; with the envelope over all runs, Walk's traces admit no
#: decaying exponential at all. The rest are the defaults: S a box certified at
#: P(success | x0 ∈ S) >= 0.99 with a one-sided 95 % Clopper–Pearson bound on held-out runs.
A1_FIT = FitConfig(epsilon_quantile=0.9, epsilon_margin=1.5, envelope_quantile=0.9)
