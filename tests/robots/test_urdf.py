"""Reading real URDFs: transmissions, dummy roots, fixed links, meshes, bad input."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import sim  # noqa: F401  (selects the GL backend before MuJoCo is imported)
from control.model import Robot
from mp_ompl.errors import OutOfRangeError, UnknownNameError
from robots import A1, QuadrupedDescription, describe_urdf
from robots.go1 import GO1
from robots.urdf import Urdf, mesh_vertices, mujoco_urdf, rpy_matrix
from sim.model import build_spec

GO1_URDF = "go1_description/urdf/go1.urdf"


def _urdf(text: str) -> Urdf:
    return Urdf(ET.fromstring(text), "test.urdf")


def _feet_agree(description: QuadrupedDescription, seed: int) -> float:
    """Largest |foot position pinocchio - MuJoCo| (m) over random poses."""
    robot = Robot(description)
    model = build_spec(robot=description).compile()
    data, pin_data = mujoco.MjData(model), robot.model.createData()
    frames = [robot.model.getFrameId(f) for f in description.foot_frames]
    sites = [model.site(f).id for f in description.foot_frames]
    limits = description.joint_limits()
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(10):
        quat = rng.normal(size=4)
        q = np.concatenate(
            [
                rng.uniform(-1, 1, 3),
                quat / np.linalg.norm(quat),
                rng.uniform(limits.lower_rad, limits.upper_rad),
            ]
        )
        data.qpos[:] = np.concatenate([q[0:3], q[6:7], q[3:6], q[7:]])
        mujoco.mj_kinematics(model, data)
        pin.framesForwardKinematics(robot.model, pin_data, q)
        pin_feet = np.array([pin_data.oMf[f].translation for f in frames])
        worst = max(worst, float(np.abs(pin_feet - data.site_xpos[sites]).max()))
    return worst


# -- the Go1 (transmissions, a dummy root, rotor and camera links) -------------------------


def test_go1_limits_come_from_its_joints_not_its_transmissions() -> None:
    urdf = GO1.urdf()
    assert len(urdf.element.findall("transmission")) == 12  # each names a joint, no <limit>
    limits = GO1.joint_limits()
    # The URDF's own numbers for the front-left leg (hip, thigh, calf).
    np.testing.assert_array_equal(limits.lower_rad[:3], [-0.863, -0.686, -2.818])
    np.testing.assert_array_equal(limits.upper_rad[:3], [0.863, 4.501, -0.888])
    np.testing.assert_array_equal(limits.effort_nm[:3], [23.7, 23.7, 35.55])


def test_go1_free_joint_sits_on_the_trunk_and_keeps_every_gram() -> None:
    urdf = GO1.urdf()
    assert urdf.free_body() == ("trunk", ("base",))  # base: 1e-6 kg, singular inertia
    model = build_spec(robot=GO1).compile()
    assert model.body(int(model.jnt_bodyid[0])).name == "trunk"
    bodies = {model.body(i).name for i in range(model.nbody)}
    assert not {b for b in bodies if "rotor" in b or "camera" in b or b == "base"}  # fused
    assert float(model.body_mass.sum()) == pytest.approx(urdf.total_mass_kg(), rel=1e-13)
    assert pin.computeTotalMass(Robot(GO1).model) == pytest.approx(urdf.total_mass_kg(), rel=1e-13)


def test_go1_description_is_what_its_urdf_says() -> None:
    inferred = describe_urdf("go1", GO1_URDF)
    assert inferred.joint_names == GO1.joint_names
    assert inferred.foot_frames == GO1.foot_frames
    assert inferred.trunk_body == GO1.trunk_body
    assert inferred.fall_bodies == GO1.fall_bodies


def test_dummy_root_offset_is_composed_into_the_free_body(tmp_path: Path) -> None:
    """A dummy root whose fixed joint to the trunk is not the identity: MuJoCo's free body
    then has the root's frame (pinocchio's free-flyer frame) and the feet still agree."""
    root = ET.parse(GO1.urdf_path()).getroot()
    (joint,) = [j for j in root.findall("joint") if j.get("name") == "floating_base"]
    joint.find("origin").attrib.update(xyz="0.05 -0.02 0.03", rpy="0.3 -0.2 0.5")
    path = tmp_path / "go1_offset.urdf"
    ET.ElementTree(root).write(path)
    moved = QuadrupedDescription(
        **{**GO1.__dict__, "name": "go1_offset", "urdf_relative": str(path)}
    )
    assert _feet_agree(moved, seed=3) < 1e-9
    model = build_spec(robot=moved).compile()
    assert float(model.body_mass.sum()) == pytest.approx(moved.urdf().total_mass_kg(), rel=1e-13)


# -- meshes ---------------------------------------------------------------------------------


def test_stl_collision_meshes_load_from_example_robot_data_and_give_the_foot_radius() -> None:
    go2 = describe_urdf("go2", "go2_description/urdf/go2.urdf")
    model = build_spec(robot=go2).compile()
    foot = model.geom(go2.foot_frames[0])
    assert foot.type == mujoco.mjtGeom.mjGEOM_MESH
    # MuJoCo's own copy of the mesh, placed in the foot body: its lowest point lies one
    # foot radius below the foot frame (the site).
    mesh = int(model.geom_dataid[foot.id])
    start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, model.geom_quat[foot.id])
    vertices = (
        model.mesh_vert[start : start + count] @ rotation.reshape(3, 3).T + model.geom_pos[foot.id]
    )
    site = model.site(go2.foot_frames[0])
    assert model.site_bodyid[site.id] == foot.bodyid
    depth = float(site.pos[2] - vertices[:, 2].min())
    assert go2.foot_radius_m() == pytest.approx(depth, abs=1e-6)


def test_mesh_trunk_half_extents_hold_mujocos_mesh() -> None:
    go2 = describe_urdf("go2", "go2_description/urdf/go2.urdf")
    model = build_spec(robot=go2).compile()
    geom = model.geom(go2.trunk_body)
    assert geom.type == mujoco.mjtGeom.mjGEOM_MESH
    mesh = int(model.geom_dataid[geom.id])
    start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, model.geom_quat[geom.id])
    vertices = (
        model.mesh_vert[start : start + count] @ rotation.reshape(3, 3).T + model.geom_pos[geom.id]
    )
    # float32 vertices in MuJoCo: agree to a micrometre.
    np.testing.assert_allclose(go2.trunk_half_extents_m(), np.abs(vertices).max(axis=0), atol=1e-6)


_COLLADA = """<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="millimetre" meter="0.001"/></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="6">0 0 0 100 40 20</float_array></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n">
    <matrix>1 0 0 50 0 1 0 0 0 0 1 0 0 0 0 1</matrix><instance_geometry url="#g"/>
  </node></visual_scene></library_visual_scenes>
</COLLADA>"""


def test_collada_collision_becomes_the_box_around_its_vertices(tmp_path: Path) -> None:
    (tmp_path / "part.dae").write_text(_COLLADA)
    vertices = mesh_vertices(tmp_path / "part.dae")  # mm, moved 50 mm along x by the node
    np.testing.assert_allclose(vertices, [[0.05, 0, 0], [0.15, 0.04, 0.02]])
    (tmp_path / "r.urdf").write_text(
        '<robot name="r"><link name="a"><inertial><mass value="1"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'
        '<collision><origin xyz="1 0 0"/>'
        '<geometry><mesh filename="part.dae" scale="2 1 1"/></geometry></collision></link></robot>'
    )
    spec = mujoco.MjSpec.from_string(mujoco_urdf(Urdf.from_file(tmp_path / "r.urdf")))
    model = spec.compile()
    (geom,) = range(model.ngeom)
    assert model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_BOX
    np.testing.assert_allclose(model.geom_size[geom], [0.1, 0.02, 0.01], atol=1e-12)
    np.testing.assert_allclose(model.geom_pos[geom], [1.2, 0.02, 0.01], atol=1e-12)


# -- inertias MuJoCo would reject -------------------------------------------------------------


def test_degenerate_fixed_link_inertia_moves_to_its_parent() -> None:
    text = """<robot name="r">
      <link name="a"><inertial><mass value="2"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <link name="s"><inertial><origin xyz="0 0 1"/><mass value="1e-6"/>
        <inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" iyy="1e-6" iyz="1e-6" izz="1e-6"/></inertial>
        <collision><geometry><sphere radius="0.1"/></geometry></collision></link>
      <joint name="f" type="fixed"><origin xyz="1 0 0"/><parent link="a"/><child link="s"/></joint>
    </robot>"""
    with pytest.raises(ValueError, match="positive eigenvalues"):  # as the URDF stands
        mujoco.MjSpec.from_string(text).compile()
    spec = mujoco.MjSpec.from_string(mujoco_urdf(_urdf(text)))
    spec.body("a").add_freejoint()
    spec.compiler.fusestatic = True
    model = spec.compile()
    assert model.nbody == 2  # s fused into a
    assert float(model.body_mass[1]) == pytest.approx(2.000001, rel=1e-15)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    # The fused centre of mass: s's 1e-6 kg sits at (1, 0, 1) in a's frame.
    np.testing.assert_allclose(data.xipos[1], np.array([1e-6, 0, 1e-6]) / 2.000001, atol=1e-15)


def test_a_link_without_inertial_stays_massless() -> None:
    """URDF: no <inertial> means no mass (pinocchio agrees); MuJoCo alone would give the
    link the mass of its collision box at water density (25 kg here)."""
    text = """<robot name="r">
      <link name="a"><inertial><mass value="2"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <link name="cover">
        <collision><geometry><box size="0.5 0.5 0.1"/></geometry></collision></link>
      <joint name="f" type="fixed"><parent link="a"/><child link="cover"/></joint>
    </robot>"""
    for urdf_text, mass_kg in ((text, 27.0), (mujoco_urdf(_urdf(text)), 2.0)):
        spec = mujoco.MjSpec.from_string(urdf_text)
        spec.body("a").add_freejoint()
        assert float(spec.compile().body_mass.sum()) == pytest.approx(mass_kg, rel=1e-12)


# -- bad input ------------------------------------------------------------------------------


def test_a_joint_without_limit_is_named() -> None:
    urdf = _urdf(
        '<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
        '<parent link="a"/><child link="b"/><axis xyz="0 1 0"/></joint>'
        '<transmission name="t"><joint name="j"/></transmission></robot>'
    )
    assert tuple(urdf.joints) == ("j",)  # the transmission's <joint> is not a joint
    with pytest.raises(OutOfRangeError, match=r"^test.urdf: joint 'j' limit=None not in"):
        urdf.limit("j")
    with pytest.raises(UnknownNameError, match=r"joint='k' not in \{j\}"):
        urdf.limit("k")


@pytest.mark.parametrize(
    ("body", "error", "message"),
    [
        (
            '<joint name="j" type="fixed"><parent link="a"/><child link="c"/></joint>',
            UnknownNameError,
            r"joint 'j' child='c' not in \{a, b\}",
        ),
        (
            '<joint name="j" type="hinge"><parent link="a"/><child link="b"/></joint>',
            OutOfRangeError,
            r"joint 'j' type='hinge' not in",
        ),
        (
            '<joint name="j" type="fixed"><parent link="a"/></joint>',
            OutOfRangeError,
            r"joint 'j' child=None not in a link name",
        ),
        ("", OutOfRangeError, r"root links=\('a', 'b'\) not in exactly one"),
    ],
)
def test_malformed_trees_are_rejected_naming_the_field(
    body: str, error: type, message: str
) -> None:
    with pytest.raises(error, match=message):
        _urdf(f'<robot name="r"><link name="a"/><link name="b"/>{body}</robot>')


def test_a_file_that_is_not_xml_is_named(tmp_path: Path) -> None:
    (tmp_path / "bad.urdf").write_text("<robot><link name='a'></robot>")
    with pytest.raises(OutOfRangeError, match=r"^bad.urdf: XML='mismatched tag"):
        Urdf.from_file(tmp_path / "bad.urdf")


def test_a_trunk_body_that_is_not_the_free_body_is_rejected() -> None:
    wrong = QuadrupedDescription(**{**GO1.__dict__, "trunk_body": "base"})
    with pytest.raises(OutOfRangeError, match=r"go1: trunk_body='base' not in \{'trunk'\}"):
        build_spec(robot=wrong)


def test_a1_urdf_needs_no_edit() -> None:
    """The A1's URDF reaches MuJoCo with its links and joints as they are (its model is the
    one every identified data file was fitted on)."""
    edited = ET.fromstring(mujoco_urdf(A1.urdf()))
    original = A1.urdf().element
    for tag in ("link", "joint"):
        mine = {e.get("name"): e for e in edited.findall(tag)}
        for element in original.findall(tag):
            theirs = (
                ET.tostring(element.find("inertial"))
                if tag == "link" and element.find("inertial") is not None
                else None
            )
            if theirs is not None:
                assert ET.tostring(mine[element.get("name")].find("inertial")) == theirs
            if tag == "joint":
                assert ET.tostring(mine[element.get("name")]) == ET.tostring(element)


def test_rpy_round_trip() -> None:
    from robots.urdf import matrix_rpy

    for rpy in ([0.3, -0.2, 0.5], [0.0, 1.2, -3.0], [-2.0, 0.1, 0.0]):
        np.testing.assert_allclose(
            rpy_matrix(matrix_rpy(rpy_matrix(np.array(rpy)))), rpy_matrix(np.array(rpy)), atol=1e-14
        )
