"""The Unitree Go1's bundle: example-robot-data's Go1 and everything chosen for it.

What differs from the A1's bundle, and why:

- Description: :data:`robots.go1.GO1` (URDF and names only) with the numbers its URDF
  lacks: the rotor armature of mujoco_menagerie's ``unitree_go1/go1.xml`` (0.01 kg·m²,
  as the A1's) and the poses. Go1's thigh and calf are 0.213 m (A1: 0.2 m) and its calf
  range is [-2.818, -0.888] rad (A1: [-2.6965, -0.916]); the standing pose keeps the A1's
  joint angles (menagerie's Go1 ``home`` keyframe is the same thigh/calf fold), which puts
  the trunk about 0.29 m above the ground.
- Control: the A1's controllers with the heights scaled to the Go1's legs (Land's foot
  depths, Lie's fold kept 0.1 rad inside the Go1's calf limit).
- Simulator: the A1's options (damping, friction, armature as menagerie's Go1); the
  motor torque limits come from the URDF's ``<limit effort>`` (23.7 N·m hip and thigh,
  35.55 N·m calf) by construction of :mod:`sim.model`.
- Commands: Stand(h) and Walk(h, vx = 0.2 m/s) at a height the Go1's legs reach with the
  A1's knee bend ratio.
- Fit policy: the A1's (:func:`loco.roa.a1_fit`, which reads the description it is
  given); data files under ``control/data/roa/go1/``.
"""

from dataclasses import replace

from control.model import A1_CONTROL, LandParams
from loco.roa import a1_fit
from loco.roa.scenarios import SamplerRanges
from loco.robots.bundle import NominalCommands, RobotBundle
from robots.go1 import GO1 as GO1_URDF_DESCRIPTION
from sim.model import SimParams

#: Stand's and Walk's nominal trunk height, m: the A1's 0.25 m scaled by the leg length.
GO1_STAND_HEIGHT_M = 0.27

#: The Go1's description with the numbers its URDF lacks (armature, poses).
GO1_DESCRIPTION = replace(
    GO1_URDF_DESCRIPTION,
    armature_kgm2=0.01,
    nominal_stance_rad=(0.0, 0.9, -1.8),
    lying_rad=(0.5, 1.6, -2.8),
)

#: The Go1's control parameters: the A1's, with Land's depths scaled to its legs.
GO1_CONTROL = replace(
    A1_CONTROL,
    lie_leg_rad=(0.0, 1.2, -2.7),
    land=replace(LandParams(), air_depth_m=0.29, rest_depth_m=GO1_STAND_HEIGHT_M - 0.01),
)

#: The Go1's bundle.
GO1 = RobotBundle(
    name="go1",
    description=GO1_DESCRIPTION,
    control=GO1_CONTROL,
    sim=SimParams(),
    commands=NominalCommands(
        stand_xi=(GO1_STAND_HEIGHT_M, 0.0, 0.0, 0.0),
        walk_xi=(GO1_STAND_HEIGHT_M, 0.2, 0.0, 0.0),
    ),
    fit=a1_fit,
    samplers=SamplerRanges(
        stand_xi=(GO1_STAND_HEIGHT_M, 0.0, 0.0, 0.0),
        walk_xi=(GO1_STAND_HEIGHT_M, 0.2, 0.0, 0.0),
        walking_xi_low=(GO1_STAND_HEIGHT_M - 0.03, -0.3, -0.15, -0.4),
        walking_xi_high=(GO1_STAND_HEIGHT_M + 0.03, 0.3, 0.15, 0.4),
        lying_calf_clip_rad=(-2.81, -1.0),
    ),
)
