"""A legged robot's description: URDF location, names, limits and geometry read from it.

The URDF comes from the installed ``example-robot-data`` distribution. Version 6 ships no
Python module: its files lie under ``cmeel.prefix/share/example-robot-data/robots`` inside
site-packages, so we look there (and in every ``sys.path`` entry, for editable and user
installs) instead of hard-coding a path. Everything read from the URDF is cached per
description (descriptions are frozen, hence hashable).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from robots.paths import urdf_path as _urdf_path
from robots.urdf import Urdf, mesh_vertices, origin_pose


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
    ``leg_names`` order, per leg (abduction, hip flexion, knee) ``joint_parts``; the URDF
    names them ``joint_format.format(leg=..., part=...)`` (the A1: ``{leg}_{part}_joint``
    with parts hip, thigh, calf) and the feet ``foot_format.format(leg=...)``. Links are
    ``{leg}_{part}``. :func:`describe_urdf` builds a description from a URDF's structure.

    Attributes:
        name: registry name (``"a1"``).
        urdf_relative: the URDF's path under example-robot-data's ``robots`` folder.
        leg_names: legs in pinocchio's (the URDF's alphabetical) order.
        trunk_body: the free-floating link (pinocchio's free-flyer frame).
        leg_link_parts: each leg's links that carry collision geoms, ``{leg}_{part}``
            (documentation: the MuJoCo builder names every geom after its body).
        fall_link_parts: leg links whose contact with the environment means a fall.
        extra_geom_bodies: bodies whose (tiny, internal) collision geoms are dropped.
        armature_kgm2: reflected rotor inertia per joint, kg·m² (the URDF has none).
        nominal_stance_rad: one leg's (hip, thigh, calf) standing pose, rad.
        lying_rad: one left leg's (hip, thigh, calf) folded pose for lying, rad (right
            legs mirror the hip).
        joint_parts: the three joints' part names in ``joint_format``.
        joint_format: a joint's URDF name from ``leg`` and ``part``.
        foot_format: a foot link's (pinocchio frame's) URDF name from ``leg``.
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
    joint_parts: tuple[str, str, str] = ("hip", "thigh", "calf")
    joint_format: str = "{leg}_{part}_joint"
    foot_format: str = "{leg}_foot"

    # -- names and sizes ---------------------------------------------------------------

    @property
    def joint_names(self) -> tuple[str, ...]:
        fmt = self.joint_format
        return tuple(
            fmt.format(leg=leg, part=p) for leg in self.leg_names for p in self.joint_parts
        )

    @property
    def foot_frames(self) -> tuple[str, ...]:
        return tuple(self.foot_format.format(leg=leg) for leg in self.leg_names)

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

    def urdf(self) -> Urdf:
        """The URDF's kinematic tree (shared: do not modify it).

        Raises:
            UnavailableError: the URDF is missing or not XML.
            OutOfRangeError, UnknownNameError: not a tree of links and joints.
        """
        return _urdf(self.urdf_relative)

    def joint_limits(self) -> JointLimits:
        """Position, velocity and effort limits of the joints, read from the URDF's
        ``<joint>`` elements (not those of ``<transmission>`` blocks).

        Raises:
            UnknownNameError: a joint of ``joint_names`` is not in the URDF.
            OutOfRangeError: its ``<limit>`` is missing or incomplete.
        """
        return _joint_limits(self)

    def foot_radius_m(self) -> float:
        """Radius of the foot, m: the first foot's collision sphere (its centre is the
        foot frame). A foot whose collision is a mesh: the depth of the mesh's lowest point
        below the foot frame along the frame's z axis (the sphere's radius for a sphere
        centred on the frame).

        Raises:
            OutOfRangeError: the foot link has no sphere or mesh collision.
            UnavailableError: its mesh cannot be read.
        """
        return _foot_radius_m(self)

    def trunk_half_extents_m(self) -> tuple[float, float, float]:
        """Half sizes (x, y, z) of the URDF's trunk collision box, m. A trunk whose
        collision is a mesh: the half sizes of the smallest box centred on the trunk frame
        that holds the mesh.

        Raises:
            OutOfRangeError: the trunk link has no box or mesh collision.
            UnavailableError: its mesh cannot be read.
        """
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
def _urdf(relative: str) -> Urdf:
    return Urdf.from_file(_urdf_path(relative), relative)


def _urdf_root(relative: str) -> ET.Element:
    return _urdf(relative).element


def _link(robot: QuadrupedDescription, name: str) -> ET.Element:
    urdf = robot.urdf()
    if name not in urdf.links:
        raise UnknownNameError(f"{robot.name}: link", name, urdf.links)
    return urdf.links[name]


@cache
def _joint_limits(robot: QuadrupedDescription) -> JointLimits:
    urdf = robot.urdf()
    rows = [urdf.limit(name) for name in robot.joint_names]
    table = np.array(rows, dtype=np.float64)  # (n_joints, 4)
    columns = [np.ascontiguousarray(table[:, i]) for i in range(4)]
    for column in columns:
        column.setflags(write=False)
    return JointLimits(*columns)


@cache
def _foot_radius_m(robot: QuadrupedDescription) -> float:
    foot = robot.foot_frames[0]
    link = _link(robot, foot)
    sphere = link.find("collision/geometry/sphere")
    if sphere is not None:
        return float(sphere.get("radius", "nan"))
    for collision in link.findall("collision"):
        mesh = collision.find("geometry/mesh")
        if mesh is None:
            continue
        urdf = robot.urdf()
        points = mesh_vertices(urdf.resolve_mesh(mesh.get("filename", "")))
        scale = np.array([float(s) for s in mesh.get("scale", "1 1 1").split()])
        pose = origin_pose(collision, f"{robot.name}: link {foot!r} collision")
        in_foot = (points * scale) @ pose[:3, :3].T + pose[:3, 3]
        return float(-in_foot[:, 2].min())
    raise OutOfRangeError(f"{robot.name}: link {foot!r} collision", None, "a sphere or a mesh")


@cache
def _trunk_half_extents_m(robot: QuadrupedDescription) -> tuple[float, float, float]:
    link = _link(robot, robot.trunk_body)
    box = link.find("collision/geometry/box")
    if box is not None:
        size = box.get("size", "").split()
        # A <box size="x y z"> has three entries; the tuple's length is not tracked.
        return tuple(0.5 * float(s) for s in size)  # type: ignore[return-value]
    for collision in link.findall("collision"):
        mesh = collision.find("geometry/mesh")
        if mesh is None:
            continue
        points = mesh_vertices(robot.urdf().resolve_mesh(mesh.get("filename", "")))
        scale = np.array([float(s) for s in mesh.get("scale", "1 1 1").split()])
        pose = origin_pose(collision, f"{robot.name}: link {robot.trunk_body!r} collision")
        in_trunk = (points * scale) @ pose[:3, :3].T + pose[:3, 3]
        # Mesh vertices are 3-D points (shape (n, 3)); the tuple's length is not tracked.
        return tuple(float(h) for h in np.abs(in_trunk).max(axis=0))  # type: ignore[return-value]
    raise OutOfRangeError(
        f"{robot.name}: link {robot.trunk_body!r} collision", None, "a box or a mesh"
    )


def describe_urdf(name: str, urdf_relative: str) -> QuadrupedDescription:
    """A description of the quadruped in ``urdf_relative``, read from its structure.

    The free body is :meth:`robots.urdf.Urdf.free_body`; the legs are the four chains of
    three moving joints below it, in pinocchio's order. Names are split at their first
    ``_``: the leg (``FL``, ``lf``, ``HR`` ...) and the part (``hip_joint``, ``HAA`` ...);
    every leg must use the same parts, and its foot (the one link named ``*foot*`` below
    its last joint) the same suffix. Poses and armature keep the defaults (the A1's): a
    description for control still needs its own.

    Raises:
        OutOfRangeError: not four legs of three moving joints, no foot, or names that do
            not share one ``{leg}_{part}`` pattern (the message names which).
        UnavailableError: the URDF is missing.
    """
    urdf = _urdf(urdf_relative)
    field = f"{urdf_relative}"
    moving = urdf.moving_joints()
    if len(moving) != 12:
        raise OutOfRangeError(f"{field}: moving joints", len(moving), "12 (4 legs x 3)")
    legs = urdf.legs()
    shape = tuple(len(leg.joints) if not leg.branches else f"{len(leg.joints)}+" for leg in legs)
    if shape != (3, 3, 3, 3):
        raise OutOfRangeError(f"{field}: joints per chain below the trunk", shape, "(3, 3, 3, 3)")
    leg_names: list[str] = []
    feet: set[str] = set()
    parts: tuple[str, str, str] | None = None
    link_parts: tuple[str, ...] = ()
    for leg in legs:
        if leg.foot is None:
            raise OutOfRangeError(
                f"{field}: foot below {leg.joints[-1]!r}", None, "one *foot* link"
            )
        prefix = leg.joints[0].split("_", 1)[0]
        names = (*leg.joints, leg.foot, *leg.links[:2])
        if not all(n.startswith(prefix + "_") for n in names):
            raise OutOfRangeError(f"{field}: leg names", names, f"all '{prefix}_*'")
        strip = tuple(n[len(prefix) + 1 :] for n in names)
        if parts is None:
            parts, link_parts = (strip[0], strip[1], strip[2]), strip[4:]
        if strip[:3] != parts or strip[4:] != link_parts:
            raise OutOfRangeError(f"{field}: leg {prefix} parts", strip, f"{parts + link_parts}")
        leg_names.append(prefix)
        feet.add(strip[3])
    if len(feet) != 1:
        raise OutOfRangeError(f"{field}: foot names", tuple(sorted(feet)), "one suffix")
    assert parts is not None  # the shape check above guarantees four legs
    free, _ = urdf.free_body()
    return QuadrupedDescription(
        name=name,
        urdf_relative=urdf_relative,
        leg_names=tuple(leg_names),
        trunk_body=free,
        leg_link_parts=(),
        fall_link_parts=link_parts,
        joint_parts=parts,
        joint_format="{leg}_{part}",
        foot_format="{leg}_" + feet.pop(),
    )
