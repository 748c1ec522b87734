"""The Unitree A1 hosted in MuJoCo through dm-control (never imports OMPL)."""

from sim.errors import SimError

__all__ = ["SimError"]
