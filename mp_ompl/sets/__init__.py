"""State sets with smooth signed margins: the C, Ω and S of a motion primitive."""

from mp_ompl.sets.ball import Ball
from mp_ompl.sets.base import StateSet
from mp_ompl.sets.box import Box
from mp_ompl.sets.everywhere import Everywhere
from mp_ompl.sets.function_set import FunctionSet
from mp_ompl.sets.intersection import Intersection
from mp_ompl.sets.nowhere import Nowhere

__all__ = ["Ball", "Box", "Everywhere", "FunctionSet", "Intersection", "Nowhere", "StateSet"]
