"""The DH model of Table I (core/dh.py)."""
import math

import numpy as np
import pytest

from rehab_robot.core.dh import ExoGeometry, JOINT_NAMES, dh_frames, dh_transform, home_q
from rehab_robot.core.errors import ConfigurationError


def test_home_pose_points_the_arm_straight_ahead_and_horizontal():
    g = ExoGeometry()
    f = dh_frames(g, home_q())
    o4, o6, o7 = (f[k][:3, 3] for k in ('4', '6', '7'))
    np.testing.assert_allclose((o6 - o4) / np.linalg.norm(o6 - o4), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose((o7 - o6) / np.linalg.norm(o7 - o6), [0, 1, 0], atol=1e-15)
    assert np.linalg.norm(o6 - o4) == pytest.approx(g.d6)
    assert np.linalg.norm(o7 - o6) == pytest.approx(g.a7)
    assert o4[2] == pytest.approx(home_q()[0])  # eq. 17: the column height is the shoulder pivot height


def test_dh_transform_is_a_rigid_motion():
    rng = np.random.default_rng(1)
    for _ in range(50):
        T = dh_transform(*rng.uniform(-3, 3, size=4))
        R = T[:3, :3]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(R) == pytest.approx(1.0)


def test_joints_1_to_4_move_the_shoulder_pivot_in_a_horizontal_plane():
    g = ExoGeometry()
    rng = np.random.default_rng(2)
    for _ in range(20):
        q = home_q()
        q[1:4] = rng.uniform(-3, 3, size=3)
        f = dh_frames(g, q)
        assert f['4'][2, 3] == pytest.approx(q[0])
        assert abs(f['4'][2, 2]) < 1e-12  # z4 horizontal: joint 5 swings the upper arm vertically


def test_wrong_number_of_joint_values_is_refused():
    with pytest.raises(ValueError, match='9 values'):
        dh_frames(ExoGeometry(), np.zeros(8))


@pytest.mark.parametrize('field, value', [('d6', 0.40), ('a7', 0.20), ('a2', float('nan')), ('l_hr', -0.1)])
def test_geometry_outside_the_mechanism_range_is_refused(field, value):
    with pytest.raises(ConfigurationError, match=field):
        ExoGeometry(**{field: value})


def test_geometry_base_placement_must_be_finite():
    with pytest.raises(ConfigurationError, match='base_xyz'):
        ExoGeometry(base_xyz=(0.0, math.inf, 0.0))


def test_every_joint_has_a_limit():
    assert set(ExoGeometry().limits) == set(JOINT_NAMES)
