"""The Unitree A1 from example-robot-data."""

from robots.description import QuadrupedDescription

#: The A1. Physical numbers the URDF lacks (rotor armature) come from Unitree's own
#: ``unitree_mujoco/unitree_robots/a1/a1.xml`` and mujoco_menagerie's ``unitree_a1``.
A1 = QuadrupedDescription(
    name="a1",
    urdf_relative="a1_description/urdf/a1.urdf",
    leg_names=("FL", "FR", "RL", "RR"),
    trunk_body="trunk",
    leg_link_parts=("hip", "thigh_shoulder", "thigh", "calf", "foot"),
    fall_link_parts=("hip", "thigh"),
    extra_geom_bodies=("imu_link",),
    armature_kgm2=0.01,
    # mujoco_menagerie's A1 "home" keyframe: base 0.2686 m above flat ground.
    nominal_stance_rad=(0.0, 0.9, -1.8),
    # With the trunk box on the ground the lowest leg geom (the foot) is 1 mm above it and
    # the pose is nearly at rest without torque (calf 6.5 mrad inside its -2.6965 limit).
    lying_rad=(0.5, 1.6, -2.69),
)
