"""A legged robot's description: URDF location, names, limits and geometry read from it.

The URDF comes from the installed ``example-robot-data`` distribution. Version 6 ships no
Python module: its files lie under ``cmeel.prefix/share/example-robot-data/robots`` inside
site-packages, so we look there (and in every ``sys.path`` entry, for editable and user
installs) instead of hard-coding a path. Everything read from the URDF is cached per
description (descriptions are frozen, hence hashable).
"""

from __future__ import annotations

import sys
import sysconfig
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from mp_ompl.errors import UnavailableError, UnknownNameError

_ROBOTS_DIR = Path("cmeel.prefix/share/example-robot-data/robots")


class JointLimits(NamedTuple):
    """Limits of the actuated joints from the URDF, joint order; read-only arrays (n_joints,)."""

    lower_rad: np.ndarray
    upper_rad: np.ndarray
    velocity_radps: np.ndarray
    effort_nm: np.ndarray


@dataclass(frozen=True)
class QuadrupedDescription:
    """A quadruped with 3-DOF legs (hip abduction, thigh, calf) and a free-floating trunk.

    Joint order everywhere (pinocchio, MuJoCo, torques) is ``joint_names``: legs in
    ``leg_names`` order, per leg ``hip, thigh, calf``; the URDF names them
    ``{leg}_{part}_joint`` and the feet ``{leg}_foot``.

    Attributes:
        name: registry name (``"a1"``).
        urdf_relative: the URDF's path under example-robot-data's ``robots`` folder.
        leg_names: legs in pinocchio's (the URDF's alphabetical) order.
        trunk_body: the free-floating link (pinocchio's free-flyer frame).
        leg_link_parts: each leg's links with one collision geom, ``{leg}_{part}``.
        fall_link_parts: leg links whose contact with the environment means a fall.
        extra_geom_bodies: bodies whose (tiny, internal) collision geoms are dropped.
        armature_kgm2: reflected rotor inertia per joint, kg·m² (the URDF has none).
        nominal_stance_rad: one leg's (hip, thigh, calf) standing pose, rad.
        lying_rad: one left leg's (hip, thigh, calf) folded pose for lying, rad (right
            legs mirror the hip).
    """

    name: str
    urdf_relative: str
    leg_names: tuple[str, ...]
    trunk_body: str
    leg_link_parts: tuple[str, ...]
    fall_link_parts: tuple[str, ...]
    extra_geom_bodies: tuple[str, ...] = ()
    armature_kgm2: float = 0.0
    nominal_stance_rad: tuple[float, float, float] = (0.0, 0.9, -1.8)
    lying_rad: tuple[float, float, float] = (0.5, 1.6, -2.69)

    # -- names and sizes ---------------------------------------------------------------

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(f"{leg}_{p}_joint" for leg in self.leg_names for p in ("hip", "thigh", "calf"))

    @property
    def foot_frames(self) -> tuple[str, ...]:
        return tuple(f"{leg}_foot" for leg in self.leg_names)

    @property
    def fall_bodies(self) -> tuple[str, ...]:
        """The trunk, then each fall link part of every leg."""
        parts = tuple(f"{leg}_{p}" for p in self.fall_link_parts for leg in self.leg_names)
        return (self.trunk_body, *parts)

    @property
    def n_legs(self) -> int:
        return len(self.leg_names)

    @property
    def n_joints(self) -> int:
        return 3 * len(self.leg_names)

    @property
    def nq(self) -> int:
        """Size of q = (base position (3), quaternion xyzw (4), joints)."""
        return 7 + self.n_joints

    @property
    def nv(self) -> int:
        """Size of v = (base linear (3), base angular (3), joints), base frame."""
        return 6 + self.n_joints

    @property
    def nx(self) -> int:
        return self.nq + self.nv

    # -- read from the URDF (cached) ---------------------------------------------------

    def urdf_path(self) -> Path:
        """Absolute path of the URDF.

        Raises:
            UnavailableError: example-robot-data is not installed where Python looks.
        """
        return _urdf_path(self.urdf_relative)

    def urdf_root(self) -> ET.Element:
        """The parsed URDF (shared: do not modify it)."""
        return _urdf_root(self.urdf_relative)

    def joint_limits(self) -> JointLimits:
        """Position, velocity and effort limits of the joints, read from the URDF."""
        return _joint_limits(self)

    def foot_radius_m(self) -> float:
        """Radius of the URDF's foot collision spheres, m (the foot frame is the centre)."""
        return _foot_radius_m(self)

    def trunk_half_extents_m(self) -> tuple[float, float, float]:
        """Half sizes (x, y, z) of the URDF's trunk collision box, m."""
        return _trunk_half_extents_m(self)


#: Registered descriptions by name.
ROBOTS: dict[str, str] = {"a1": "robots.a1:A1"}


def robot_description(name: str) -> QuadrupedDescription:
    """The registered description ``name``.

    Raises:
        UnknownNameError: not a key of :data:`ROBOTS`.
    """
    import importlib

    if name not in ROBOTS:
        raise UnknownNameError("robot", name, ROBOTS)
    module, attr = ROBOTS[name].split(":")
    return getattr(importlib.import_module(module), attr)


@cache
def _urdf_path(relative: str) -> Path:
    roots = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"], *sys.path]
    searched = []
    for root in dict.fromkeys(roots):
        if not root:
            continue
        candidate = Path(root) / _ROBOTS_DIR / relative
        searched.append(str(Path(root) / _ROBOTS_DIR))
        if candidate.is_file():
            return candidate.resolve()
    raise UnavailableError(
        relative,
        f"not found under {', '.join(searched) or '(no site-packages)'}; "
        "install it with `pip install example-robot-data`",
    )


@cache
def _urdf_root(relative: str) -> ET.Element:
    return ET.parse(_urdf_path(relative)).getroot()


def _link(robot: QuadrupedDescription, name: str) -> ET.Element:
    return next(link for link in robot.urdf_root().iter("link") if link.get("name") == name)


@cache
def _joint_limits(robot: QuadrupedDescription) -> JointLimits:
    joints = {j.get("name"): j for j in robot.urdf_root().iter("joint")}
    rows = []
    for name in robot.joint_names:
        limit = joints[name].find("limit")
        rows.append([float(limit.get(key)) for key in ("lower", "upper", "velocity", "effort")])
    table = np.array(rows, dtype=np.float64)  # (n_joints, 4)
    columns = [np.ascontiguousarray(table[:, i]) for i in range(4)]
    for column in columns:
        column.setflags(write=False)
    return JointLimits(*columns)


@cache
def _foot_radius_m(robot: QuadrupedDescription) -> float:
    sphere = _link(robot, robot.foot_frames[0]).find("collision/geometry/sphere")
    return float(sphere.get("radius"))


@cache
def _trunk_half_extents_m(robot: QuadrupedDescription) -> tuple[float, float, float]:
    size = _link(robot, robot.trunk_body).find("collision/geometry/box").get("size").split()
    return tuple(0.5 * float(s) for s in size)  # type: ignore[return-value]
