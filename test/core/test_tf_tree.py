"""tf_tree: the transforms robot_state_publisher publishes, checked against Pinocchio's forward kinematics."""
from __future__ import annotations

import math
import re

import numpy as np
import pinocchio as pin
import pytest

from rehab_robot.core.dh import JOINT_NAMES, ExoGeometry
from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.exo9_urdf import exo9_urdf
from rehab_robot.core.exo_model import ExoModel
from rehab_robot.core.tf_tree import (JointKind, TfTree, parse_urdf_joints, quaternion_matrix, rpy_quaternion,
                                      world_poses)

URDF = exo9_urdf(ExoGeometry())
LINKS = re.findall(r'<link name="([^"]+)"', URDF)
JOINT_TYPES = dict(re.findall(r'<joint name="([^"]+)" type="([^"]+)"', URDF))


@pytest.fixture(scope='module')
def model():
    return ExoModel(URDF)


@pytest.fixture(scope='module')
def tree():
    return TfTree.from_urdf(URDF)


def _random_q(model, rng):
    lo, hi = model.limits()
    return rng.uniform(lo, hi)


def test_composed_transforms_give_every_link_its_pinocchio_world_pose(model, tree):
    rng = np.random.default_rng(7)
    for _ in range(25):
        q = _random_q(model, rng)
        poses = world_poses([*tree.static_transforms(), *tree.transforms(JOINT_NAMES, q)], 'world')
        expected = model.frame_poses(q, LINKS)
        assert set(poses) == set(LINKS)
        for link in LINKS:
            np.testing.assert_allclose(poses[link], expected[link], rtol=0, atol=1e-12, err_msg=link)


def test_fixed_joints_are_static_and_movable_joints_come_per_sample(tree):
    static = {(t.parent, t.child) for t in tree.static_transforms()}
    moving = tree.transforms(JOINT_NAMES, np.zeros(len(JOINT_NAMES)))
    joints = {j.name: j for j in parse_urdf_joints(URDF)}
    assert static == {(j.parent, j.child) for j in joints.values() if JOINT_TYPES[j.name] == 'fixed'}
    assert [(t.parent, t.child) for t in moving] == [(joints[n].parent, joints[n].child) for n in JOINT_NAMES]
    assert len(static) + len(moving) == len(JOINT_TYPES)


def test_every_link_but_the_root_is_the_child_of_exactly_one_transform(tree):
    children = [t.child for t in tree.static_transforms()] + [
        t.child for t in tree.transforms(JOINT_NAMES, np.zeros(len(JOINT_NAMES)))]
    assert sorted(children) == sorted(set(LINKS) - {'world'})


def test_rotations_are_unit_quaternions(model, tree):
    q = _random_q(model, np.random.default_rng(3))
    for t in [*tree.static_transforms(), *tree.transforms(JOINT_NAMES, q)]:
        assert math.isclose(sum(c * c for c in t.rotation), 1.0, abs_tol=1e-14)


def test_names_not_in_the_urdf_are_ignored_and_unnamed_joints_left_out(tree):
    out = tree.transforms(['gripper', 'joint3'], [0.5, 0.2])
    assert [t.child for t in out] == ['link3']


def test_joint_state_order_does_not_matter(model, tree):
    q = _random_q(model, np.random.default_rng(5))
    forward = tree.transforms(JOINT_NAMES, q)
    backward = tree.transforms(JOINT_NAMES[::-1], q[::-1])
    assert forward == backward


def test_non_finite_position_is_refused_naming_the_joint(tree):
    q = np.zeros(len(JOINT_NAMES))
    q[4] = math.nan
    with pytest.raises(InvalidInput, match='joint5'):
        tree.transforms(JOINT_NAMES, q)


def test_names_and_positions_of_different_lengths_are_refused(tree):
    with pytest.raises(InvalidInput, match='9 names, 0 positions'):
        tree.transforms(JOINT_NAMES, [])


SMALL = '''<robot name="small">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/>
  <joint name="spin" type="continuous"><parent link="base"/><child link="a"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.7 1.9"/><axis xyz="1 2 -2"/></joint>
  <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0 0.5 0" rpy="-1.1 0.4 0.2"/><axis xyz="0 3 4"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="follow" type="revolute"><parent link="b"/><child link="c"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
    <mimic joint="spin" multiplier="-2" offset="0.25"/></joint>
  <joint name="loose" type="floating"><parent link="c"/><child link="d"/></joint>
  <joint name="flat" type="planar"><parent link="c"/><child link="e"/><origin xyz="0 0 1"/></joint>
</robot>'''


def test_continuous_prismatic_and_mimic_joints_match_pinocchio():
    model = pin.buildModelFromXML(SMALL)
    data = model.createData()
    tree = TfTree.from_urdf(SMALL)
    rng = np.random.default_rng(11)
    for _ in range(10):
        spin, slide = rng.uniform(-3, 3), rng.uniform(-1, 1)
        q = pin.neutral(model)
        q[model.joints[model.getJointId('spin')].idx_q:][:2] = (math.cos(spin), math.sin(spin))
        q[model.joints[model.getJointId('slide')].idx_q] = slide
        q[model.joints[model.getJointId('follow')].idx_q] = -2 * spin + 0.25
        pin.framesForwardKinematics(model, data, q)
        poses = world_poses(tree.transforms(['spin', 'slide'], [spin, slide]), 'base')
        for link in ('a', 'b', 'c'):
            np.testing.assert_allclose(poses[link], data.oMf[model.getFrameId(link)].homogeneous, atol=1e-12)


def test_floating_joints_are_skipped_and_planar_joints_published_as_fixed():
    tree = TfTree.from_urdf(SMALL)
    assert [(t.parent, t.child) for t in tree.static_transforms()] == [('c', 'e')]
    assert 'd' not in {t.child for t in tree.transforms(['spin', 'slide', 'loose'], [0.0, 0.0, 1.0])}


def test_mimic_joint_needs_its_leader_in_the_state():
    tree = TfTree.from_urdf(SMALL)
    assert [t.child for t in tree.transforms(['slide', 'follow'], [0.1, 2.0])] == ['b']


def test_rpy_is_fixed_axis_roll_then_pitch_then_yaw():
    roll, pitch, yaw = 0.3, -0.7, 1.9
    expected = pin.rpy.rpyToMatrix(roll, pitch, yaw)
    np.testing.assert_allclose(quaternion_matrix(rpy_quaternion(roll, pitch, yaw)), expected, atol=1e-15)


@pytest.mark.parametrize('bad, match', [
    ('<robot><joint name="j" type="hinge"><parent link="a"/><child link="b"/></joint></robot>', 'type'),
    ('<robot><joint name="j" type="fixed"><child link="b"/></joint></robot>', 'parent'),
    ('<robot><joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/></joint></robot>',
     'zero vector'),
    ('<robot><joint name="j" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0 nan 0"/></joint></robot>',
     'finite'),
    ('<robot><joint name="j" type="fixed"><parent link="a"/><child link="b"/><origin rpy="0 0"/></joint></robot>',
     '3 finite numbers'),
    ('<robot><joint name="j" type="revolute"><parent link="a"/><child link="b"/><mimic joint="k"/></joint></robot>',
     'no joint'),
    ('<robot><joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>'
     '<joint name="j" type="fixed"><parent link="b"/><child link="c"/></joint></robot>', 'unique'),
    ('<robot><joint', 'well-formed'),
    ('<sdf/>', '<robot>'),
])
def test_malformed_urdf_is_a_typed_error_saying_what_is_wrong(bad, match):
    with pytest.raises(InvalidInput, match=match):
        parse_urdf_joints(bad)


def test_joint_kinds_are_read_from_the_urdf():
    kinds = {j.name: j.kind for j in parse_urdf_joints(SMALL)}
    assert kinds == {'spin': JointKind.CONTINUOUS, 'slide': JointKind.PRISMATIC, 'follow': JointKind.REVOLUTE,
                     'loose': JointKind.FLOATING, 'flat': JointKind.PLANAR}


def test_a_link_with_two_parents_is_refused_when_composing(tree):
    dup = [*tree.static_transforms(), *tree.static_transforms()[:1]]
    with pytest.raises(InvalidInput, match='more than one parent'):
        world_poses(dup, 'world')
