"""Reading real URDFs: the kinematic tree, inertias, collision meshes, and a MuJoCo-ready copy.

Real URDFs (example-robot-data's Unitree, ANYbotics, IIT and ODRI robots) carry more than a
tree of links: ``<transmission>`` blocks whose ``<joint name=...>`` elements are not joints,
``<gazebo>`` blocks, dummy root links (no or negligible mass, sometimes a degenerate inertia
that MuJoCo rejects), fixed rotor, camera and sensor links, and collision meshes given as
``package://`` URIs. :class:`Urdf` reads only the robot's direct ``<link>`` and ``<joint>``
children and checks that they form one tree; :func:`mujoco_urdf` writes the copy of the URDF
that MuJoCo's own URDF parser is given (see its docstring for every edit).

This module imports neither pinocchio nor MuJoCo (layering): it works on the XML and numpy.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from mp_ompl.errors import OutOfRangeError, UnavailableError, UnknownNameError
from robots.paths import robots_dir

#: Joint types of the URDF specification.
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
#: Joint types that move (one degree of freedom each).
MOVING_JOINT_TYPES = ("revolute", "continuous", "prismatic")
#: A root link lighter than this (kg) is a placeholder frame, not a body: pinocchio keeps
#: its mass, MuJoCo gets it merged into the first real body below it.
DUMMY_MASS_KG = 1e-4
#: Mesh formats MuJoCo's compiler loads.
MUJOCO_MESH_SUFFIXES = (".stl", ".obj", ".msh")


class Inertial(NamedTuple):
    """A rigid body's mass properties in some frame F.

    Attributes:
        mass_kg: mass.
        com_m: (3,) centre of mass in F, m.
        inertia_kgm2: (3, 3) inertia about the centre of mass, F's axes, kg·m².
    """

    mass_kg: float
    com_m: np.ndarray
    inertia_kgm2: np.ndarray


# -- poses --------------------------------------------------------------------------------


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw (rad, fixed axes x, y, z) as a (3, 3) rotation matrix."""
    r, p, y = (float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_rpy(rotation: np.ndarray) -> np.ndarray:
    """Inverse of :func:`rpy_matrix` (pitch in [-π/2, π/2]), rad."""
    pitch = math.atan2(-rotation[2, 0], math.hypot(rotation[0, 0], rotation[1, 0]))
    if abs(math.cos(pitch)) < 1e-12:  # gimbal lock: put all the rotation in yaw
        return np.array([0.0, pitch, math.atan2(-rotation[0, 1], rotation[1, 1])])
    roll = math.atan2(rotation[2, 1], rotation[2, 2])
    yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    return np.array([roll, pitch, yaw])


def _floats(text: str | None, n: int, field: str) -> np.ndarray:
    if text is None:
        return np.zeros(n)
    try:
        values = np.array([float(s) for s in text.split()], dtype=np.float64)
    except ValueError as exc:
        raise OutOfRangeError(field, text, f"{n} numbers") from exc
    if values.shape != (n,) or not np.all(np.isfinite(values)):
        raise OutOfRangeError(field, text, f"{n} finite numbers")
    return values


def origin_pose(element: ET.Element | None, field: str) -> np.ndarray:
    """The (4, 4) pose of an element's ``<origin>`` (identity when absent)."""
    pose = np.eye(4)
    origin = None if element is None else element.find("origin")
    if origin is not None:
        pose[:3, :3] = rpy_matrix(_floats(origin.get("rpy"), 3, f"{field}.origin.rpy"))
        pose[:3, 3] = _floats(origin.get("xyz"), 3, f"{field}.origin.xyz")
    return pose


def _set_origin(element: ET.Element, pose: np.ndarray) -> None:
    origin = element.find("origin")
    if origin is None:
        origin = ET.Element("origin")
        element.insert(0, origin)
    origin.set("xyz", " ".join(repr(float(c)) for c in pose[:3, 3]))
    origin.set("rpy", " ".join(repr(float(c)) for c in matrix_rpy(pose[:3, :3])))


# -- inertia ------------------------------------------------------------------------------


def combine_inertials(parts: list[Inertial]) -> Inertial:
    """Mass properties of rigidly joined parts, all given in the same frame."""
    mass = sum(p.mass_kg for p in parts)
    if mass <= 0.0:
        return Inertial(0.0, np.zeros(3), np.zeros((3, 3)))
    com = sum((p.mass_kg * p.com_m for p in parts), np.zeros(3)) / mass
    inertia = np.zeros((3, 3))
    for p in parts:
        d = p.com_m - com
        inertia += p.inertia_kgm2 + p.mass_kg * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return Inertial(float(mass), com, inertia)


def transform_inertial(inertial: Inertial, pose: np.ndarray) -> Inertial:
    """``inertial`` given in frame C, expressed in frame P where ``pose`` is C's pose in P."""
    rotation = pose[:3, :3]
    return Inertial(
        inertial.mass_kg,
        rotation @ inertial.com_m + pose[:3, 3],
        rotation @ inertial.inertia_kgm2 @ rotation.T,
    )


def inertia_is_valid(inertial: Inertial | None) -> bool:
    """Whether MuJoCo accepts these mass properties for a body: positive mass, positive
    definite inertia satisfying the triangle inequality (A + B >= C)."""
    if inertial is None or inertial.mass_kg <= 0.0:
        return False
    eig = np.linalg.eigvalsh(0.5 * (inertial.inertia_kgm2 + inertial.inertia_kgm2.T))
    if eig[0] <= 1e-12 * max(float(eig[-1]), 1e-300):
        return False
    return bool(eig[0] + eig[1] >= eig[2] * (1.0 - 1e-9))


def read_inertial(link: ET.Element, field: str) -> Inertial | None:
    """A ``<link>`` element's mass properties in its frame (None without ``<inertial>``).

    Raises:
        OutOfRangeError: a negative or malformed mass or inertia entry.
    """
    element = link.find("inertial")
    if element is None:
        return None
    mass_tag = element.find("mass")
    mass = _floats(None if mass_tag is None else mass_tag.get("value"), 1, f"{field}.mass")
    if mass[0] < 0.0:
        raise OutOfRangeError(f"{field}.mass", float(mass[0]), ">= 0 kg")
    tag = element.find("inertia")
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    values = {k: 0.0 for k in keys}
    if tag is not None:
        for k in keys:
            values[k] = float(_floats(tag.get(k, "0"), 1, f"{field}.inertia.{k}")[0])
    inertia = np.array(
        [
            [values["ixx"], values["ixy"], values["ixz"]],
            [values["ixy"], values["iyy"], values["iyz"]],
            [values["ixz"], values["iyz"], values["izz"]],
        ]
    )
    pose = origin_pose(element, field)
    return transform_inertial(Inertial(float(mass[0]), np.zeros(3), inertia), pose)


# -- the tree -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Leg:
    """One limb found in the tree, from the free body out.

    Attributes:
        joints: its moving joints, in order.
        links: their child links.
        foot: the one link named ``*foot*`` (any case) rigidly attached to the last link,
            or None.
        branches: the last link carries more than one moving joint (a hand, a gripper):
            not a leg chain.
    """

    joints: tuple[str, ...]
    links: tuple[str, ...]
    foot: str | None
    branches: bool = False


class Urdf:
    """A URDF's kinematic tree: only the robot's direct ``<link>`` and ``<joint>`` children.

    ``<transmission>``, ``<gazebo>`` and other blocks may hold ``<joint>`` elements of their
    own (without origin, axis or limit); they are not joints of the tree and are ignored.

    Args:
        root: the parsed ``<robot>`` element (not modified).
        source: where it came from (for error messages).
        path: the URDF file, if any (relative mesh file names resolve against its folder).

    Raises:
        OutOfRangeError: not a ``<robot>``; a joint without name, type, parent or child; an
            unknown joint type; two joints or links of one name; a link with two parent
            joints; not exactly one root link; a malformed number.
        UnknownNameError: a joint's parent or child is not a link of the URDF.
    """

    def __init__(self, root: ET.Element, source: str, path: Path | None = None) -> None:
        self.element = root
        self.source = source
        self.path = path
        if root.tag != "robot":
            raise OutOfRangeError(f"{source}: root element", root.tag, "<robot>")
        self.links: dict[str, ET.Element] = {}
        for link_element in root.findall("link"):
            name = link_element.get("name")
            if not name or name in self.links:
                raise OutOfRangeError(f"{source}: link name", name, "unique, non-empty names")
            self.links[name] = link_element
        self.joints: dict[str, ET.Element] = {}
        self.parent_of: dict[str, str] = {}  # child link -> joint
        self.children_of: dict[str, list[str]] = {name: [] for name in self.links}
        for joint in root.findall("joint"):
            name = joint.get("name")
            if not name or name in self.joints:
                raise OutOfRangeError(f"{source}: joint name", name, "unique, non-empty names")
            kind = joint.get("type")
            if kind not in JOINT_TYPES:
                raise OutOfRangeError(f"{source}: joint {name!r} type", kind, str(JOINT_TYPES))
            ends = []
            for end in ("parent", "child"):
                tag = joint.find(end)
                link = None if tag is None else tag.get("link")
                if link is None:
                    raise OutOfRangeError(f"{source}: joint {name!r} {end}", None, "a link name")
                if link not in self.links:
                    raise UnknownNameError(f"{source}: joint {name!r} {end}", link, self.links)
                ends.append(link)
            parent, child = ends
            if child in self.parent_of:
                raise OutOfRangeError(
                    f"{source}: link {child!r} parent joints",
                    (self.parent_of[child], name),
                    "one parent joint per link (a tree)",
                )
            self.joints[name] = joint
            self.parent_of[child] = name
            self.children_of[parent].append(name)
        roots = [name for name in self.links if name not in self.parent_of]
        if len(roots) != 1:
            raise OutOfRangeError(f"{source}: root links", tuple(roots), "exactly one (a tree)")
        self.root_link = roots[0]
        reached = set(self.subtree(self.root_link))
        if len(reached) != len(self.links):  # a cycle detached from the root
            raise OutOfRangeError(
                f"{source}: links unreachable from {self.root_link!r}",
                tuple(sorted(set(self.links) - reached)),
                "none (a tree)",
            )

    @classmethod
    def from_file(cls, path: Path, source: str | None = None) -> Urdf:
        """Parse a URDF file (``source``: its name in messages, the file name by default).

        Raises:
            UnavailableError: the file cannot be read.
            OutOfRangeError: it is not well-formed XML, or (see the class) not a tree.
        """
        try:
            root = ET.parse(path).getroot()
        except OSError as exc:
            raise UnavailableError(str(path), f"cannot read the URDF: {exc}") from exc
        except ET.ParseError as exc:
            raise OutOfRangeError(
                f"{source or path.name}: XML", str(exc), "well-formed XML"
            ) from exc
        return cls(root, source or path.name, path)

    # -- structure ----------------------------------------------------------------------

    def joint_type(self, joint: str) -> str:
        return str(self.joints[joint].get("type"))

    def child(self, joint: str) -> str:
        # __init__ checked that every joint has a <child link=...>.
        return str(self.joints[joint].find("child").get("link"))  # type: ignore[union-attr]

    def parent(self, joint: str) -> str:
        # __init__ checked that every joint has a <parent link=...>.
        return str(self.joints[joint].find("parent").get("link"))  # type: ignore[union-attr]

    def joint_pose(self, joint: str) -> np.ndarray:
        """The child link's (4, 4) pose in the parent link's frame at joint position zero."""
        return origin_pose(self.joints[joint], f"{self.source}: joint {joint!r}")

    def subtree(self, link: str) -> Iterator[str]:
        """``link`` and every link below it, depth first in document order."""
        stack = [link]
        seen: set[str] = set()
        while stack:
            name = stack.pop()
            if name in seen:
                continue
            seen.add(name)
            yield name
            stack.extend(self.child(j) for j in reversed(self.children_of[name]))

    def fixed_subtree(self, link: str) -> Iterator[tuple[str, np.ndarray]]:
        """Links rigidly attached to ``link`` (through fixed joints only), with their poses
        in ``link``'s frame; ``link`` itself first."""
        stack = [(link, np.eye(4))]
        while stack:
            name, pose = stack.pop()
            yield name, pose
            for joint in reversed(self.children_of[name]):
                if self.joint_type(joint) == "fixed":
                    stack.append((self.child(joint), pose @ self.joint_pose(joint)))

    def moving_joints(self) -> tuple[str, ...]:
        """Every joint that moves, document order."""
        return tuple(j for j in self.joints if self.joint_type(j) in MOVING_JOINT_TYPES)

    def pinocchio_order(self) -> tuple[str, ...]:
        """Moving joints in the order pinocchio numbers them: depth first from the root,
        siblings by joint name (urdfdom keeps a link's child joints in a name-sorted map)."""
        out: list[str] = []

        def visit(link: str) -> None:
            for joint in sorted(self.children_of[link]):
                if self.joint_type(joint) in MOVING_JOINT_TYPES:
                    out.append(joint)
                visit(self.child(joint))

        visit(self.root_link)
        return tuple(out)

    def inertial(self, link: str) -> Inertial | None:
        """The link's mass properties in its own frame, or None without ``<inertial>``.

        Raises:
            OutOfRangeError: a negative or malformed mass or inertia entry.
        """
        return read_inertial(self.links[link], f"{self.source}: link {link!r} inertial")

    def total_mass_kg(self) -> float:
        """Sum of every link's mass, kg."""
        return float(sum(i.mass_kg for i in map(self.inertial, self.links) if i is not None))

    def limit(self, joint: str) -> tuple[float, float, float, float]:
        """(lower, upper, velocity, effort) of a moving joint's ``<limit>`` (rad or m, rad/s
        or m/s, N·m or N).

        Raises:
            UnknownNameError: no such joint.
            OutOfRangeError: no ``<limit>``, or an attribute missing or not a number.
        """
        if joint not in self.joints:
            raise UnknownNameError(f"{self.source}: joint", joint, self.joints)
        limit = self.joints[joint].find("limit")
        field = f"{self.source}: joint {joint!r} limit"
        if limit is None:
            raise OutOfRangeError(field, None, "a <limit> with lower, upper, velocity, effort")
        values = []
        for key in ("lower", "upper", "velocity", "effort"):
            text = limit.get(key)
            if text is None:
                raise OutOfRangeError(f"{field}.{key}", None, "a number")
            values.append(float(_floats(text, 1, f"{field}.{key}")[0]))
        if values[0] > values[1]:
            raise OutOfRangeError(f"{field}.lower", values[0], f"<= upper ({values[1]})")
        return values[0], values[1], values[2], values[3]

    # -- floating base and legs ---------------------------------------------------------

    def free_body(self) -> tuple[str, tuple[str, ...]]:
        """The link that carries the free joint in MuJoCo, and the dummy links above it.

        Starting at the root: a root lighter than :data:`DUMMY_MASS_KG` or with an inertia
        MuJoCo rejects, whose only child joint is fixed, is a placeholder frame; its child
        takes its place (repeatedly). The result is the first link with mass (or the last
        placeholder that has several children: the legs hang from it).
        """
        link = self.root_link
        dummies: list[str] = []
        while True:
            inertial = self.inertial(link)
            massive = (
                inertial is not None
                and inertia_is_valid(inertial)
                and inertial.mass_kg >= DUMMY_MASS_KG
            )
            children = self.children_of[link]
            if massive or len(children) != 1 or self.joint_type(children[0]) != "fixed":
                return link, tuple(dummies)
            dummies.append(link)
            link = self.child(children[0])

    def legs(self) -> tuple[Leg, ...]:
        """The chains of moving joints that branch off the free body, pinocchio order.

        Each follows its moving joints from the free body out while every link has one
        moving child (see :class:`Leg`).
        """
        order = {j: i for i, j in enumerate(self.pinocchio_order())}
        free, _ = self.free_body()
        starts: list[str] = []
        for link, _pose in self.fixed_subtree(free):
            starts.extend(j for j in self.children_of[link] if self.joint_type(j) != "fixed")
        legs = []
        for start in sorted(starts, key=lambda j: order.get(j, -1)):
            joints, links, joint = [], [], start
            while True:
                joints.append(joint)
                links.append(self.child(joint))
                below = [
                    j
                    for name, _ in self.fixed_subtree(self.child(joint))
                    for j in self.children_of[name]
                    if self.joint_type(j) != "fixed"
                ]
                if len(below) != 1:
                    break
                joint = below[0]
            feet = [n for n, _ in self.fixed_subtree(links[-1]) if "foot" in n.lower()]
            foot = feet[0] if len(feet) == 1 else None
            legs.append(Leg(tuple(joints), tuple(links), foot, branches=bool(below)))
        return tuple(legs)

    # -- meshes -------------------------------------------------------------------------

    def resolve_mesh(self, filename: str) -> Path:
        """The file a ``<mesh filename=...>`` names.

        ``package://PKG/REST`` resolves under example-robot-data's ``robots`` folder (as
        ``PKG/REST``, or as ``REST`` when PKG is ``example-robot-data`` whose URIs read
        ``package://example-robot-data/robots/...``), then beside the URDF's package;
        ``file://`` and absolute paths are taken as they are; relative ones resolve against
        the URDF's folder.

        Raises:
            UnavailableError: no such file.
        """
        candidates: list[Path] = []
        if filename.startswith("package://"):
            package, _, rest = filename.removeprefix("package://").partition("/")
            base = robots_dir()
            if package == "example-robot-data":
                candidates += [base / rest.removeprefix("robots/"), base.parent / rest]
            candidates.append(base / package / rest)
            if self.path is not None:  # a package beside the URDF's own package folder
                for parent in self.path.parents:
                    if parent.name == package:
                        candidates.append(parent / rest)
        elif filename.startswith("file://"):
            candidates.append(Path(filename.removeprefix("file://")))
        elif Path(filename).is_absolute():
            candidates.append(Path(filename))
        elif self.path is not None:
            candidates.append(self.path.parent / filename)
        for candidate in candidates:
            if candidate.is_file():
                return candidate.resolve()
        raise UnavailableError(
            f"mesh {filename!r}", f"not found (looked at {', '.join(map(str, candidates))})"
        )


# -- mesh vertices (for fallbacks and radii) ----------------------------------------------


def mesh_vertices(path: Path) -> np.ndarray:
    """(n, 3) vertices of an STL (binary or ASCII) or COLLADA (``.dae``) mesh, in the
    mesh file's own frame and unit converted to metres (COLLADA: every instanced geometry
    placed by its scene nodes' ``<matrix>`` transforms and the ``<unit meter=...>`` scale).

    Raises:
        UnavailableError: another format, or a file this reader cannot interpret.
    """
    suffix = path.suffix.lower()
    try:
        if suffix == ".stl":
            return _stl_vertices(path)
        if suffix == ".dae":
            return _collada_vertices(path)
    except (OSError, ValueError, ET.ParseError) as exc:
        raise UnavailableError(f"mesh {path.name}", f"cannot read it: {exc}") from exc
    raise UnavailableError(f"mesh {path.name}", f"format {suffix!r} not readable here")


def _stl_vertices(path: Path) -> np.ndarray:
    data = path.read_bytes()
    if len(data) >= 84:
        count = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
        if 84 + 50 * count == len(data):  # binary: 50-byte triangles after an 84-byte head
            record = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
            triangles = np.frombuffer(data, dtype=record, count=count, offset=84)
            return triangles["v"].reshape(-1, 3).astype(np.float64)
    words = data.decode("ascii", errors="replace").split()
    rows = [words[i + 1 : i + 4] for i, w in enumerate(words) if w == "vertex"]
    if not rows:
        raise ValueError("no vertices")
    return np.array(rows, dtype=np.float64)


def _collada_vertices(path: Path) -> np.ndarray:
    root = ET.parse(path).getroot()
    ns = root.tag[: root.tag.index("}") + 1] if root.tag.startswith("{") else ""
    unit = root.find(f"{ns}asset/{ns}unit")
    scale = float(unit.get("meter", "1")) if unit is not None else 1.0
    geometries: dict[str, np.ndarray] = {}
    for geometry in root.iter(f"{ns}geometry"):
        mesh = geometry.find(f"{ns}mesh")
        if mesh is None:
            continue
        sources = {s.get("id"): s for s in mesh.findall(f"{ns}source")}
        vertices = mesh.find(f"{ns}vertices")
        if vertices is None:
            continue
        position = next(
            (i for i in vertices.findall(f"{ns}input") if i.get("semantic") == "POSITION"), None
        )
        if position is None:
            continue
        source = sources.get(position.get("source", "").lstrip("#"))
        array = None if source is None else source.find(f"{ns}float_array")
        if array is None or not array.text:
            continue
        geometries[geometry.get("id", "")] = np.array(array.text.split(), float).reshape(-1, 3)
    placed: list[np.ndarray] = []

    def visit(node: ET.Element, pose: np.ndarray) -> None:
        for child in node:
            tag = child.tag.removeprefix(ns)
            if tag in ("translate", "rotate", "scale", "lookat", "skew"):
                raise ValueError(f"scene node transform <{tag}> not supported")
        matrix = node.find(f"{ns}matrix")
        if matrix is not None:
            pose = pose @ np.array((matrix.text or "").split(), float).reshape(4, 4)
        for instance in node.findall(f"{ns}instance_geometry"):
            points = geometries.get(instance.get("url", "").lstrip("#"))
            if points is not None:
                placed.append(points @ pose[:3, :3].T + pose[:3, 3])
        for child in node.findall(f"{ns}node"):
            visit(child, pose)

    scenes = list(root.iter(f"{ns}visual_scene"))
    for scene in scenes:
        for node in scene.findall(f"{ns}node"):
            visit(node, np.eye(4))
    if not scenes:
        placed = list(geometries.values())
    if not placed:
        raise ValueError("no instanced mesh geometry")
    return np.concatenate(placed) * scale


def _mesh_scale(mesh: ET.Element, field: str) -> np.ndarray:
    text = mesh.get("scale")
    return np.ones(3) if text is None else _floats(text, 3, f"{field}.scale")


# -- the copy MuJoCo reads ----------------------------------------------------------------


def mujoco_urdf(urdf: Urdf, leg_link_order: dict[str, int] | None = None) -> str:
    """The URDF text handed to MuJoCo's URDF parser (``mujoco.MjSpec.from_string``).

    Edits, each only where the URDF needs it (a URDF needing none comes back with its
    links and joints unchanged):

    - only the robot's direct ``<link>``, ``<joint>`` and ``<material>`` children are kept
      (``<transmission>``, ``<gazebo>`` ... dropped);
    - ``leg_link_order`` (link name -> leg index): the legs' links and joints are moved,
      stably, into that leg order, so MuJoCo's joint order is pinocchio's;
    - dummy root links (:meth:`Urdf.free_body`): their mass moves into the free body; when
      the fixed offset from the root to the free body is not the identity, the free body's
      inertial, geometry and child joints are re-expressed in the root's frame and the
      offset set to identity, so the free joint's pose is pinocchio's free-flyer pose;
    - a free body whose own inertia MuJoCo rejects absorbs the mass of every link rigidly
      attached to it;
    - every other fixed-attached link whose inertia MuJoCo rejects (positive mass with a
      singular inertia) gives its mass to its parent link; massless fixed links are left
      for MuJoCo's ``fusestatic`` to merge (the total mass is unchanged by all of this);
    - collision meshes: ``package://`` and relative file names become absolute paths
      (compiler ``strippath="false"``); MuJoCo collides with their convex hulls. A mesh
      MuJoCo cannot load (COLLADA ``.dae``) is replaced by the box bounding its vertices,
      placed in the mesh's frame; a mesh that cannot be read at all is dropped (the link
      keeps its other geoms);
    - visual elements are dropped (MuJoCo discards URDF visuals and would otherwise try to
      load their meshes).

    Raises:
        UnavailableError: a collision mesh MuJoCo could load is missing.
    """
    root = ET.fromstring(ET.tostring(urdf.element))
    for element in list(root):
        if element.tag not in ("link", "joint", "material"):
            root.remove(element)
    # Names are unique and non-empty: the URDF this copies was validated when parsed.
    links = {str(link.get("name")): link for link in root.findall("link")}
    joints = {str(joint.get("name")): joint for joint in root.findall("joint")}

    def inertial(link: str) -> Inertial | None:  # as edited so far
        return read_inertial(links[link], f"{urdf.source}: link {link!r} inertial")

    def set_inertial(link: str, value: Inertial | None) -> None:
        element = links[link]
        old = element.find("inertial")
        if old is not None:
            element.remove(old)
        if value is None or value.mass_kg <= 0.0:
            # An explicit zero: without <inertial> MuJoCo would infer mass from the geoms.
            value = Inertial(0.0, np.zeros(3), np.zeros((3, 3)))
        new = ET.Element("inertial")
        ET.SubElement(new, "origin", xyz=" ".join(repr(float(c)) for c in value.com_m), rpy="0 0 0")
        ET.SubElement(new, "mass", value=repr(value.mass_kg))
        i = value.inertia_kgm2
        ET.SubElement(
            new,
            "inertia",
            ixx=repr(float(i[0, 0])),
            ixy=repr(float(i[0, 1])),
            ixz=repr(float(i[0, 2])),
            iyy=repr(float(i[1, 1])),
            iyz=repr(float(i[1, 2])),
            izz=repr(float(i[2, 2])),
        )
        element.insert(0, new)

    # 0. a link without <inertial> is massless for pinocchio; MuJoCo would give it the
    #    mass of its geoms (inertiafromgeom="auto") unless told it has none.
    for name, link_element in links.items():
        if link_element.find("inertial") is None and link_element.find("collision") is not None:
            set_inertial(name, None)

    # 1. dummy root links: their mass moves down into the free body, offsets composed.
    free, dummies = urdf.free_body()
    offset = np.eye(4)
    carried: list[Inertial] = []
    for dummy in dummies:
        (joint,) = urdf.children_of[dummy]
        mass = inertial(dummy)
        if mass is not None:
            carried.append(transform_inertial(mass, offset))
            set_inertial(dummy, None)
        offset = offset @ urdf.joint_pose(joint)
    if dummies:
        own = inertial(free)
        parts = [transform_inertial(own, offset)] if own is not None else []
        if not np.array_equal(offset, np.eye(4)):
            # Re-express the free body in the root's frame: the free joint's pose in
            # MuJoCo is then the root link's, which is pinocchio's free-flyer frame.
            free_element = links[free]
            for element in free_element.findall("collision") + free_element.findall("visual"):
                _set_origin(element, offset @ origin_pose(element, free))
            for joint in urdf.children_of[free]:
                _set_origin(joints[joint], offset @ urdf.joint_pose(joint))
            _set_origin(joints[urdf.children_of[dummies[-1]][0]], np.eye(4))
            set_inertial(free, combine_inertials(parts + carried))
        elif carried:
            set_inertial(free, combine_inertials(parts + carried))
        # (no carried mass and an identity offset: the free body is left as it is)

    # 2. a free body MuJoCo rejects absorbs its rigidly attached links.
    if not inertia_is_valid(inertial(free) if free in links else None):
        parts = []
        for link, pose in urdf.fixed_subtree(free):
            mass = inertial(link)
            if mass is not None:
                parts.append(transform_inertial(mass, pose))
                if link != free:
                    set_inertial(link, None)
        if parts:
            set_inertial(free, combine_inertials(parts))

    # 3. other fixed links MuJoCo would reject give their mass to their parent (leaves
    #    first, so a chain of them ends in a real body).
    order = list(urdf.subtree(urdf.root_link))
    for link in reversed(order):
        parent_joint = urdf.parent_of.get(link)
        if parent_joint is None or urdf.joint_type(parent_joint) != "fixed" or link in dummies:
            continue
        mass = inertial(link)
        if mass is None or mass.mass_kg == 0.0 or inertia_is_valid(mass):
            continue
        parent = urdf.parent(parent_joint)
        moved = transform_inertial(mass, urdf.joint_pose(parent_joint))
        parent_mass = inertial(parent)
        set_inertial(parent, combine_inertials([moved] + ([parent_mass] if parent_mass else [])))
        set_inertial(link, None)

    # 4. geometry: visuals out, collision meshes resolved or replaced.
    has_mesh = False
    for name, link_element in links.items():
        for visual in link_element.findall("visual"):
            link_element.remove(visual)
        for collision in link_element.findall("collision"):
            mesh = collision.find("geometry/mesh")
            if mesh is None:
                continue
            field = f"{urdf.source}: link {name!r} collision mesh"
            filename = mesh.get("filename", "")
            if Path(filename).suffix.lower() in MUJOCO_MESH_SUFFIXES:
                mesh.set("filename", str(urdf.resolve_mesh(filename)))
                has_mesh = True
                continue
            try:
                points = mesh_vertices(urdf.resolve_mesh(filename)) * _mesh_scale(mesh, field)
            except UnavailableError:
                link_element.remove(collision)
                continue
            low, high = points.min(axis=0), points.max(axis=0)
            pose = origin_pose(collision, field).copy()
            pose[:3, 3] += pose[:3, :3] @ (0.5 * (low + high))
            _set_origin(collision, pose)
            geometry = collision.find("geometry")
            assert geometry is not None  # the mesh was found under it
            geometry.remove(mesh)
            size = np.maximum(high - low, 1e-4)  # a flat mesh still gets a thin box
            ET.SubElement(geometry, "box", size=" ".join(repr(float(s)) for s in size))
    if has_mesh:
        extension = ET.Element("mujoco")
        ET.SubElement(extension, "compiler", strippath="false")
        root.insert(0, extension)

    # 5. legs in the requested order.
    if leg_link_order:

        def leg_of(element: ET.Element) -> int:
            if element.tag == "link":
                return leg_link_order.get(element.get("name", ""), -1)
            if element.tag == "joint":
                child = element.find("child")
                return leg_link_order.get("" if child is None else child.get("link", ""), -1)
            return -1

        legs = [element for element in root if leg_of(element) >= 0]
        for element in legs:
            root.remove(element)
        for element in sorted(legs, key=leg_of):
            root.append(element)
    return ET.tostring(root, encoding="unicode")
