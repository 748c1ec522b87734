"""A quadruped (the Unitree A1 by default) as a MuJoCo model, built at run time from
example-robot-data's URDF.

MuJoCo parses a copy of the URDF that :func:`robots.urdf.mujoco_urdf` prepares (only the
robot's links and joints; dummy root links and inertias MuJoCo rejects merged into real
bodies; collision meshes resolved to files, COLLADA ones replaced by bounding boxes;
visuals dropped; the A1's needs none of these edits); :func:`build_spec` then edits the
resulting :class:`mujoco.MjSpec`:

- the legs' URDF elements are reordered to the description's leg order before parsing, so
  MuJoCo's joint, dof and actuator order is pinocchio's
  (``robots.QuadrupedDescription.joint_names``) and the joint part of ``qpos``/``qvel``
  maps one to one onto pinocchio's ``q[7:]``/``v[6:]``;
- a free joint on ``trunk_body``, the URDF's first link with mass (for the A1 ``trunk``:
  the URDF's ``base`` link is an empty frame fixed at the trunk origin, which is also
  pinocchio's free-flyer frame);
- fixed links (feet, rotors, IMU, cameras) merge into their parents (``fusestatic``);
- 12 torque motors, limits from the URDF (``effort``), joint ranges from the URDF;
- joint damping, rotor armature and friction loss, foot friction (sources below);
- names for the collision geoms (their body's name), a site on each foot frame, contact
  sensors for the feet and for the "fall" bodies (trunk, hips, thighs), a tracking camera;
- robot geoms collide with the environment only, never with each other (``contype=1``,
  ``conaffinity=0``): the URDF's boxes overlap at every joint.

Joint velocity limits (URDF ``velocity``) are not enforced by MuJoCo; they are exposed in
:meth:`robots.QuadrupedDescription.joint_limits` for safe sets.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import mujoco

from mp_ompl.errors import OutOfRangeError, SolverError
from robots import A1, QuadrupedDescription
from robots.urdf import mujoco_urdf

#: The free-floating body of the A1; its frame is pinocchio's free-flyer frame.
TRUNK_BODY = A1.trunk_body
#: Name of the free joint in MuJoCo.
ROOT_JOINT = "root"
#: Foot sites and foot collision geoms, pinocchio leg order (same names as the URDF frames).
#: (The robot's foot frames, :attr:`robots.QuadrupedDescription.foot_frames`.) Bodies whose
#: contact with the environment means the robot fell: ``QuadrupedDescription.fall_bodies``
#: (for the A1: the trunk, each hip — it carries the thigh-shoulder cylinder — and thigh).


def foot_contact_sensors(robot: QuadrupedDescription) -> tuple[str, ...]:
    """Contact sensors of the feet (MuJoCo ``contact`` sensors, data "found"), leg order."""
    return tuple(f"{leg}_foot_contact" for leg in robot.leg_names)


def fall_contact_sensors(robot: QuadrupedDescription) -> tuple[str, ...]:
    """Contact sensors of the fall bodies, in sensordata order after the feet's."""
    return tuple(f"{body}_contact" for body in robot.fall_bodies)


#: Camera following the robot's centre of mass, for videos.
TRACKING_CAMERA = "track"
#: Bit in ``geom_contype`` of every robot geom; environment geoms set it in ``conaffinity``.
ROBOT_CONTYPE = 1
#: Bits in ``contype``/``conaffinity`` of environment geoms (floor, stones, ledge).
WORLD_CONTYPE = 1
WORLD_CONAFFINITY = 1

_ROBOT_RGBA = {
    "trunk": (0.70, 0.75, 0.84, 1.0),  # URDF material "silver"
    "hip": (0.70, 0.75, 0.84, 1.0),
    "thigh_shoulder": (0.70, 0.75, 0.84, 1.0),
    "thigh": (0.70, 0.75, 0.84, 1.0),
    "calf": (0.20, 0.20, 0.20, 1.0),  # URDF material "grey"
    "foot": (0.10, 0.10, 0.10, 1.0),
}


@dataclass(frozen=True)
class SimParams:
    """Physical parameters the URDF does not give, and simulation options.

    Attributes:
        timestep_s: physics time step, s (1 ms: the paper's control loop runs at 1 kHz).
        joint_damping_nms_per_rad: viscous damping per leg joint (hip, thigh, calf),
            N·m·s/rad. Unitree's own MuJoCo model ``unitree_mujoco/unitree_robots/a1/a1.xml``
            uses 0 on the abduction (hip) joints and 0.1 on thigh and calf.
        armature_kgm2: reflected rotor inertia per joint, kg·m². 0.01, as in Unitree's
            ``a1.xml`` and mujoco_menagerie's ``unitree_a1/a1.xml``.
        frictionloss_nm: dry joint friction (gearbox), N·m. 0.2, as in Unitree's ``a1.xml``.
        foot_friction: (sliding, torsional, rolling) friction of the foot spheres, with
            ``condim=6`` and contact priority 1 so they override the ground's: (0.8, 0.02,
            0.01) from mujoco_menagerie's ``unitree_a1/a1.xml`` foot class.
        body_friction: sliding friction of the other robot geoms, 0.6 (menagerie's ``a1``
            class default).
        impratio: friction-to-normal impedance ratio of the elliptic cones; 100 as in
            menagerie's and Unitree's A1 models (it reduces foot slip).
    """

    timestep_s: float = 0.001
    joint_damping_nms_per_rad: tuple[float, float, float] = (0.0, 0.1, 0.1)
    armature_kgm2: float = 0.01
    frictionloss_nm: float = 0.2
    foot_friction: tuple[float, float, float] = (0.8, 0.02, 0.01)
    body_friction: float = 0.6
    impratio: float = 100.0

    def __post_init__(self) -> None:
        if not 1e-4 <= self.timestep_s <= 0.01:
            raise OutOfRangeError("timestep_s", self.timestep_s, "[0.0001, 0.01] s")
        if len(self.joint_damping_nms_per_rad) != 3:
            raise OutOfRangeError(
                "joint_damping_nms_per_rad", self.joint_damping_nms_per_rad, "3 values"
            )
        for value in self.joint_damping_nms_per_rad:
            if not 0.0 <= value <= 100.0:
                raise OutOfRangeError("joint_damping_nms_per_rad", value, "[0, 100] N·m·s/rad")
        if not 0.0 <= self.armature_kgm2 <= 1.0:
            raise OutOfRangeError("armature_kgm2", self.armature_kgm2, "[0, 1] kg·m²")
        if not 0.0 <= self.frictionloss_nm <= 10.0:
            raise OutOfRangeError("frictionloss_nm", self.frictionloss_nm, "[0, 10] N·m")
        if len(self.foot_friction) != 3 or not all(0.0 <= f <= 5.0 for f in self.foot_friction):
            raise OutOfRangeError("foot_friction", self.foot_friction, "3 values in [0, 5]")
        if not 0.0 <= self.body_friction <= 5.0:
            raise OutOfRangeError("body_friction", self.body_friction, "[0, 5]")
        if not 1.0 <= self.impratio <= 1000.0:
            raise OutOfRangeError("impratio", self.impratio, "[1, 1000]")


def _leg_link_order(robot: QuadrupedDescription) -> dict[str, int]:
    """Every link of each leg -> that leg's index in ``leg_names``.

    A leg's links: the subtree of its first joint's child, and of the fixed links above
    it up to the free body that carry nothing else (ANYmal's hip mounts)."""
    urdf = robot.urdf()
    free, _ = urdf.free_body()
    order: dict[str, int] = {}
    joints = robot.joint_names
    for leg in urdf.legs():
        if leg.joints[0] not in joints:
            continue
        top = leg.links[0]
        while True:
            parent = urdf.parent(urdf.parent_of[top])
            if parent == free or parent not in urdf.parent_of or len(urdf.children_of[parent]) != 1:
                break
            top = parent
        index = joints.index(leg.joints[0]) // 3
        order.update((link, index) for link in urdf.subtree(top))
    return order


@cache
def _urdf_in_pinocchio_order(robot: QuadrupedDescription) -> str:
    """The URDF text MuJoCo parses (:func:`robots.urdf.mujoco_urdf`), with the legs' links
    and joints moved into ``leg_names`` order.

    MuJoCo builds its body tree in the order the URDF lists the joints (the A1's: FR, FL,
    RR, RL); pinocchio's is by joint name (FL, FR, RL, RR). The move is stable, so each
    leg's own elements keep their relative order.
    """
    return mujoco_urdf(robot.urdf(), _leg_link_order(robot))


def _leg_part(robot: QuadrupedDescription, body: str) -> str:
    for leg in robot.leg_names:
        if body.startswith(f"{leg}_"):
            return body[len(leg) + 1 :]
    return body


def _name_robot_geoms(spec: mujoco.MjSpec, robot: QuadrupedDescription) -> None:
    """Name every robot geom after its body (``{body}_{k}`` where a body has several), the
    foot's contact geom (its sphere, else its only geom) after the foot frame."""
    for body in robot.extra_geom_bodies:  # the A1's imu_link: a 1 mm box inside the trunk
        for geom in list(spec.body(body).geoms):
            spec.delete(geom)
    feet = set(robot.foot_frames)
    for body in spec.bodies:
        name = body.name
        geoms = list(body.geoms)
        if body == spec.worldbody or not geoms:
            continue
        contact = None
        if name in feet:
            spheres = [g for g in geoms if g.type == mujoco.mjtGeom.mjGEOM_SPHERE]
            contact = spheres[0] if len(spheres) == 1 else geoms[0] if len(geoms) == 1 else None
            if contact is None:
                raise SolverError("mujoco", f"foot {name!r}: {len(geoms)} geoms, no single sphere")
        if name == robot.trunk_body:
            rgba = _ROBOT_RGBA["trunk"]
        else:
            rgba = _ROBOT_RGBA.get(_leg_part(robot, name), _ROBOT_RGBA["thigh"])
        others = [g for g in geoms if g is not contact]
        for k, geom in enumerate(others):
            geom.name = name if len(geoms) == 1 else f"{name}_{k}"
            geom.rgba = rgba
        if contact is not None:
            contact.name = name
            contact.rgba = rgba


def build_spec(params: SimParams | None = None, robot: QuadrupedDescription = A1) -> mujoco.MjSpec:
    """An editable spec of ``robot`` (the A1 by default) alone (no ground), ready for an
    arena to add to.

    Raises:
        mp_ompl.errors.UnavailableError: example-robot-data, or a collision mesh, is not
            installed.
        mp_ompl.errors.OutOfRangeError: ``robot.trunk_body`` is not the URDF's free body
            (its first link with mass), or the URDF is malformed.
        mp_ompl.errors.SolverError: MuJoCo rejects the URDF.
    """
    params = params or SimParams()
    free, _ = robot.urdf().free_body()
    if robot.trunk_body != free:
        raise OutOfRangeError(
            f"{robot.name}: trunk_body",
            robot.trunk_body,
            f"{{{free!r}}} (the first link with mass)",
        )
    try:
        spec = mujoco.MjSpec.from_string(_urdf_in_pinocchio_order(robot))
    except ValueError as exc:
        raise SolverError("mujoco", f"{robot.urdf_relative}: {exc}") from exc
    spec.modelname = robot.name
    spec.compiler.alignfree = False  # keep the trunk frame = pinocchio's free-flyer frame
    spec.compiler.fusestatic = True  # base, imu, shoulders, feet merge into their parents
    # The URDF's visuals were dropped while parsing; keeping discardvisual on would also
    # strip the arenas' materials and textures at compile time.
    spec.compiler.discardvisual = False

    option = spec.option
    option.timestep = params.timestep_s
    # implicitfast treats joint damping implicitly (stable for any passive damping).
    option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    option.impratio = params.impratio
    # MuJoCo would otherwise reset a diverged state silently; we raise instead.
    option.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET

    trunk = spec.body(robot.trunk_body)
    trunk.add_freejoint(name=ROOT_JOINT)
    trunk.sleep = mujoco.mjtSleepPolicy.mjSLEEP_NEVER
    _name_robot_geoms(spec, robot)

    for body in spec.bodies:
        for geom in body.geoms:
            geom.contype = ROBOT_CONTYPE
            geom.conaffinity = 0
            geom.friction = [params.body_friction, 0.005, 0.0001]
    for site in robot.foot_frames:
        foot = spec.body(site)
        if foot is None or spec.geom(site) is None:
            raise SolverError("mujoco", f"foot {site!r}: no such body with a collision geom")
        foot.add_site(name=site, size=[0.005, 0.0, 0.0], rgba=[1.0, 0.2, 0.2, 1.0])
        geom = spec.geom(site)
        geom.condim = 6
        geom.priority = 1
        geom.friction = list(params.foot_friction)

    limits = robot.joint_limits()
    for index, name in enumerate(robot.joint_names):
        joint = spec.joint(name)
        joint.damping = [params.joint_damping_nms_per_rad[index % 3], 0.0, 0.0]
        joint.armature = params.armature_kgm2
        joint.frictionloss = params.frictionloss_nm
        effort = float(limits.effort_nm[index])
        actuator = spec.add_actuator(name=name.removesuffix("_joint"), target=name)
        actuator.trntype = mujoco.mjtTrn.mjTRN_JOINT
        actuator.set_to_motor()
        actuator.ctrlrange = [-effort, effort]
        actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.forcerange = [-effort, effort]
        actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE

    feet = zip(foot_contact_sensors(robot), robot.foot_frames, strict=True)
    for sensor_name, geom_name in feet:
        _add_contact_sensor(spec, sensor_name, mujoco.mjtObj.mjOBJ_GEOM, geom_name)
    falls = zip(fall_contact_sensors(robot), robot.fall_bodies, strict=True)
    for sensor_name, body_name in falls:
        _add_contact_sensor(spec, sensor_name, mujoco.mjtObj.mjOBJ_BODY, body_name)

    camera = trunk.add_camera(name=TRACKING_CAMERA)
    camera.mode = mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM
    camera.pos = [0.0, -1.3, 0.45]
    camera.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
    camera.alt.xyaxes = [1.0, 0.0, 0.0, 0.0, 0.33, 1.0]
    return spec


def _add_contact_sensor(spec: mujoco.MjSpec, name: str, objtype: int, objname: str) -> None:
    sensor = spec.add_sensor(name=name, type=mujoco.mjtSensor.mjSENS_CONTACT)
    sensor.objtype = objtype
    sensor.objname = objname
    # intprm = (dataspec bits, reduce, num): data "found" (bit 0), no reduction, 1 slot:
    # the sensor reads the number of contacts involving the object.
    sensor.intprm[0] = 1
    sensor.intprm[1] = 0
    sensor.intprm[2] = 1
