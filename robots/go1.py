"""The Unitree Go1 from example-robot-data: what the robot is (URDF and names) only.

Its URDF has a dummy ``base`` root link (1e-6 kg, singular inertia) above ``trunk``, fixed
rotor, IMU, camera and ultrasound links, and one ``<transmission>`` per joint; see
:mod:`robots.urdf` for how each is read. Poses (standing, lying) and the rotor armature
are not set here: they are choices for the robot's control and simulation parameters.
"""

from robots.description import QuadrupedDescription

#: The Go1's description. Legs in pinocchio's order; links ``{leg}_{part}``.
GO1 = QuadrupedDescription(
    name="go1",
    urdf_relative="go1_description/urdf/go1.urdf",
    leg_names=("FL", "FR", "RL", "RR"),
    trunk_body="trunk",
    leg_link_parts=("hip", "thigh", "calf", "foot"),
    fall_link_parts=("hip", "thigh"),
)
