"""The Unitree A1's bundle: its description and everything chosen for it."""

from control.model import A1_CONTROL
from loco.roa import a1_fit
from loco.roa.scenarios import SamplerRanges
from loco.robots.bundle import NominalCommands, RobotBundle
from robots import A1 as A1_DESCRIPTION
from sim.model import SimParams

#: The A1: example-robot-data's description, the control parameters the controllers were
#: tuned with, Unitree's and mujoco_menagerie's simulator numbers, the paper's commands
#: Stand(h = 0.25 m) and Walk(h = 0.25 m, vx = 0.2 m/s), and the fit policy and sampler
#: ranges its installed data files (``control/data/roa/a1/``) were identified with.
A1 = RobotBundle(
    name="a1",
    description=A1_DESCRIPTION,
    control=A1_CONTROL,
    sim=SimParams(),
    commands=NominalCommands(stand_xi=(0.25, 0.0, 0.0, 0.0), walk_xi=(0.25, 0.2, 0.0, 0.0)),
    fit=a1_fit,
    samplers=SamplerRanges(),
)
