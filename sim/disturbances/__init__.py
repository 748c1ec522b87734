"""Scheduled external forces: :class:`TrunkKick` (impulse) and :class:`LegPull` (held force)."""

from sim.disturbances.base import Disturbance, ForceSchedule
from sim.disturbances.kick import TrunkKick
from sim.disturbances.pull import LegPull

__all__ = ["Disturbance", "ForceSchedule", "LegPull", "TrunkKick"]
