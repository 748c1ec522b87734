"""Monte Carlo robustness campaigns: the executive against the baselines, with success
curves (:mod:`loco.campaigns.definitions`, :mod:`loco.campaigns.report`)."""
