"""Baselines the executive is compared with: the commanded primitive alone, and a fixed
recovery state machine (:mod:`loco.baselines.fsm`), both on the same controllers."""
