"""The exoskeleton URDF: FK equals the DH product, committed file is current, patient fit, inertias."""
import dataclasses
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from rehab_robot import config
from rehab_robot.commands.urdf import urdf_text
from rehab_robot.core.dh import JOINT_NAMES, ExoGeometry, dh_frames, home_q
from rehab_robot.core.exo9_urdf import exo9_urdf
from rehab_robot.core.inertia import is_physical
from rehab_robot.core.patient_profile import PatientProfile

DH_FRAMES = ('0', '1', '2', '3', '4', '5', '6', '7', '8', 'V1', 'V2', '9')
NAMED = {'shoulder_pivot': '4', 'elbow_pivot': '6', 'wrist_pivot': '7', 'handle': '9'}


def _model(geometry):
    model = pin.buildModelFromXML(exo9_urdf(geometry))
    return model, model.createData()


def _random_q(geometry, rng):
    return np.array([rng.uniform(geometry.limits[n].lower, geometry.limits[n].upper) for n in JOINT_NAMES])


@pytest.mark.parametrize('geometry', [config.load_geometry(),
                                      ExoGeometry(a2=0.3, a3=0.2, a4=0.1, d6=0.27, a7=0.29, a8=0.05,
                                                  aV1=0.07, d9=0.1, base_xyz=(0.2, -0.1, 0.05))],
                         ids=['default', 'other'])
def test_pinocchio_fk_equals_dh_product_at_random_configurations(geometry):
    model, data = _model(geometry)
    assert [model.names[i] for i in range(1, model.njoints)] == list(JOINT_NAMES)
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(250):
        q = _random_q(geometry, rng)
        pin.framesForwardKinematics(model, data, q)
        expected = dh_frames(geometry, q)
        for name in DH_FRAMES:
            got = data.oMf[model.getFrameId('dh' + name)].homogeneous
            worst = max(worst, np.abs(got - expected[name]).max())
        for frame, row in NAMED.items():
            got = data.oMf[model.getFrameId(frame)].homogeneous
            worst = max(worst, np.abs(got - expected[row]).max())
    assert worst < 1e-12


def test_cuffs_sit_halfway_along_the_robot_segments_with_documented_axes():
    geometry = config.load_geometry()
    model, data = _model(geometry)
    rng = np.random.default_rng(3)
    for _ in range(50):
        q = _random_q(geometry, rng)
        pin.framesForwardKinematics(model, data, q)
        F = dh_frames(geometry, q)
        o4, o6, o7 = F['4'][:3, 3], F['6'][:3, 3], F['7'][:3, 3]
        elbow_axis = F['6'][:3, 2]
        for cuff, (a, b) in {'upper_arm_cuff': (o4, o6), 'forearm_cuff': (o6, o7)}.items():
            M = data.oMf[model.getFrameId(cuff)]
            np.testing.assert_allclose(M.translation, (a + b) / 2, atol=1e-12)
            R = M.rotation
            np.testing.assert_allclose(R[:, 2], (b - a) / np.linalg.norm(b - a), atol=1e-12)
            # y = z × x is minus the elbow axis, so x lies in the arm plane (normal to the elbow axis)
            np.testing.assert_allclose(R[:, 1], -elbow_axis, atol=1e-12)


def test_cuff_axes_point_up_and_right_at_home():
    model, data = _model(config.load_geometry())
    pin.framesForwardKinematics(model, data, home_q())
    for cuff in ('upper_arm_cuff', 'forearm_cuff'):
        R = data.oMf[model.getFrameId(cuff)].rotation
        np.testing.assert_allclose(R, np.array([[0, 1, 0], [0, 0, 1], [1, 0, 0]]), atol=1e-12)


def test_committed_urdfs_equal_the_generator_output():
    for robot in ('exo9', 'arm2'):
        committed = config.urdf_path(f'{robot}.urdf').read_text()
        assert committed == urdf_text(robot), (
            f'urdf/{robot}.urdf is stale or hand-edited: regenerate it with '
            f'`rehab-robot urdf --robot {robot} --out urdf/{robot}.urdf`')


def test_generator_output_is_deterministic_and_depends_on_geometry():
    geometry = config.load_geometry()
    assert exo9_urdf(geometry) == exo9_urdf(dataclasses.replace(geometry))
    assert exo9_urdf(geometry) != exo9_urdf(dataclasses.replace(geometry, d6=0.30))


def test_patient_fit_sets_upper_arm_and_forearm_lengths():
    patient = PatientProfile(upper_arm_length=0.28, forearm_length=0.25)
    geometry = config.geometry_for_patient(patient, config.load_geometry())
    model, data = _model(geometry)
    rng = np.random.default_rng(11)
    for _ in range(20):
        pin.framesForwardKinematics(model, data, _random_q(geometry, rng))
        o4, o6, o7 = (data.oMf[model.getFrameId(f)].translation
                      for f in ('shoulder_pivot', 'elbow_pivot', 'wrist_pivot'))
        assert np.linalg.norm(o6 - o4) == pytest.approx(0.30, abs=1e-12)   # d6 = 0.28 + 0.02
        assert np.linalg.norm(o7 - o6) == pytest.approx(0.25, abs=1e-12)   # a7 = forearm


def test_every_massive_link_has_positive_mass_and_physical_inertia():
    root = ET.fromstring(exo9_urdf(config.load_geometry()))
    massive = 0
    for link in root.iter('link'):
        inertial = link.find('inertial')
        if inertial is None:
            continue
        massive += 1
        assert float(inertial.find('mass').get('value')) > 0, link.get('name')
        i = inertial.find('inertia').attrib
        I = np.array([[i['ixx'], i['ixy'], i['ixz']], [i['ixy'], i['iyy'], i['iyz']],
                      [i['ixz'], i['iyz'], i['izz']]], dtype=float)
        assert is_physical(I), (link.get('name'), I)
    assert massive == 11   # link1 … link9, link_v1, link_v2


def test_every_moving_body_has_mass_in_pinocchio():
    model, _ = _model(config.load_geometry())
    for i in range(1, model.njoints):
        assert model.inertias[i].mass > 0, model.names[i]


def test_named_frames_exist():
    model, _ = _model(config.load_geometry())
    for name in ('world', 'base_link', 'shoulder_pivot', 'elbow_pivot', 'wrist_pivot',
                 'upper_arm_cuff', 'forearm_cuff', 'handle', 'link_v1', 'link_v2',
                 *(f'link{i}' for i in range(1, 10)), *(f'dh{n}' for n in DH_FRAMES)):
        assert model.existFrame(name), name


def test_joint_limits_come_from_the_geometry():
    geometry = config.load_geometry()
    model, _ = _model(geometry)
    for k, name in enumerate(JOINT_NAMES):
        assert model.lowerPositionLimit[k] == geometry.limits[name].lower
        assert model.upperPositionLimit[k] == geometry.limits[name].upper
        assert model.velocityLimit[k] == geometry.limits[name].velocity
        assert model.effortLimit[k] == geometry.limits[name].effort


def test_every_moving_link_has_visual_geometry_that_pinocchio_reads():
    import xml.etree.ElementTree as ET
    import pinocchio as pin
    text = (config.urdf_path('exo9.urdf')).read_text()
    root = ET.fromstring(text)
    massive = [l for l in root.iter('link') if l.find('inertial') is not None]
    assert massive and all(l.find('visual') is not None for l in massive)
    model = pin.buildModelFromXML(text)
    geom = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.VISUAL)
    assert geom.ngeoms == sum(len(l.findall('visual')) for l in root.iter('link'))
