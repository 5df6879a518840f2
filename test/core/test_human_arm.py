"""Tests of rehab_robot.core.human_arm: the angle convention, the swivel inverse, the range of motion."""
import math

import numpy as np
import pytest

from rehab_robot.core import human_arm as ha
from rehab_robot.core.errors import InvalidInput

ARM = ha.HumanArm(upper_arm_length=0.30, forearm_length=0.26, shoulder=(-0.3, 0.3, 1.1))


def _dirs(**angles):
    pose = ha.forward(ARM, ha.ArmAngles(**angles))
    S, E, W = (np.asarray(p) for p in (pose.shoulder, pose.elbow, pose.wrist))
    return (E - S) / 0.30, (W - E) / 0.26


def test_convention_hanging_abducted_flexed_and_internal_rotation():
    u, f = _dirs(plane=0.0, elevation=0.0, rotation=0.0, flexion=math.pi / 2)
    np.testing.assert_allclose(u, [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(f, [0, 1, 0], atol=1e-12)          # forearm forward
    u, _ = _dirs(plane=0.0, elevation=math.pi / 2, rotation=0.0, flexion=0.0)
    np.testing.assert_allclose(u, [1, 0, 0], atol=1e-12)          # abduction: to the right
    u, _ = _dirs(plane=math.pi / 2, elevation=math.pi / 2, rotation=0.0, flexion=0.0)
    np.testing.assert_allclose(u, [0, 1, 0], atol=1e-12)          # flexion: forward
    _, f = _dirs(plane=0.0, elevation=0.0, rotation=math.pi / 2, flexion=math.pi / 2)
    np.testing.assert_allclose(f, [-1, 0, 0], atol=1e-12)         # internal rotation: toward the body


def test_forward_keeps_segment_lengths_and_flexion_angle():
    rng = np.random.default_rng(1)
    angles = ha.RangeOfMotion().sample(rng, 500)
    S, E, W = ha.forward_batch(ARM, **angles)
    np.testing.assert_allclose(np.linalg.norm(E - S, axis=1), 0.30, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(W - E, axis=1), 0.26, atol=1e-12)
    cosang = np.einsum('ij,ij->i', E - S, W - E) / (0.30 * 0.26)
    np.testing.assert_allclose(np.arccos(np.clip(cosang, -1, 1)), angles['flexion'], atol=1e-7)


def test_angles_of_inverts_forward_away_from_gimbal_lock():
    rng = np.random.default_rng(2)
    for _ in range(200):
        a = ha.ArmAngles(plane=rng.uniform(-1.5, 2.2), elevation=rng.uniform(0.2, 2.9),
                         rotation=rng.uniform(-1.5, 1.2), flexion=rng.uniform(0.2, 2.5))
        b = ha.angles_of(ha.forward(ARM, a))
        np.testing.assert_allclose([b.plane, b.elevation, b.rotation, b.flexion],
                                   [a.plane, a.elevation, a.rotation, a.flexion], atol=1e-9)


def test_inverse_reaches_the_wrist_with_the_arm_lengths_and_swivel_zero_is_lowest():
    wrist = np.array([-0.25, 0.70, 1.05])
    circle = ha.elbow_circle(ARM, wrist)
    swivels = np.linspace(-math.pi, math.pi, 721)
    elbows = np.array([ha.elbow_at_swivel(circle, s) for s in swivels])
    np.testing.assert_allclose(np.linalg.norm(elbows - ARM.shoulder, axis=1), 0.30, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(wrist - elbows, axis=1), 0.26, atol=1e-12)
    lowest = np.asarray(ha.inverse(ARM, wrist).elbow)
    assert lowest[2] <= elbows[:, 2].min() + 1e-12
    outward = np.asarray(ha.inverse(ARM, wrist, swivel=0.5).elbow)
    assert outward[0] > lowest[0]                    # positive swivel raises the elbow outward


def test_minimum_elbow_movement_picks_the_nearest_point_of_the_circle():
    wrist = np.array([-0.2, 0.7, 1.1])
    previous = np.array([-0.35, 0.5, 0.95])
    chosen = np.asarray(ha.inverse(ARM, wrist, previous_elbow=previous).elbow)
    circle = ha.elbow_circle(ARM, wrist)
    dense = np.array([ha.elbow_at_swivel(circle, s) for s in np.linspace(-math.pi, math.pi, 20001)])
    assert np.linalg.norm(chosen - previous) <= np.linalg.norm(dense - previous, axis=1).min() + 1e-9


def test_swivel_of_recovers_the_swivel():
    circle = ha.elbow_circle(ARM, [-0.1, 0.6, 0.9])
    for s in np.linspace(-3.0, 3.0, 13):
        assert ha.swivel_of(circle, ha.elbow_at_swivel(circle, s)) == pytest.approx(s, abs=1e-12)


def test_vertical_shoulder_wrist_axis_uses_the_backward_fallback():
    circle = ha.elbow_circle(ARM, np.asarray(ARM.shoulder) + [0.0, 0.0, -0.40])
    np.testing.assert_allclose(circle.e1, [0, -1, 0], atol=1e-12)


@pytest.mark.parametrize('wrist', [[-0.3, 0.9, 1.1], [-0.3, 0.32, 1.1]])
def test_wrist_out_of_reach_raises(wrist):
    with pytest.raises(ha.WristOutOfReach):
        ha.inverse(ARM, wrist)


def test_bad_inputs_raise_invalid_input():
    with pytest.raises(InvalidInput):
        ha.inverse(ARM, [float('nan'), 0.6, 1.0])
    with pytest.raises(InvalidInput):
        ha.inverse(ARM, [-0.3, 0.7, 1.0], previous_elbow=[0.0, float('inf'), 0.0])
    with pytest.raises(InvalidInput):
        ha.inverse(ARM, [-0.3, 0.7, 1.0], swivel=float('nan'))
    with pytest.raises(InvalidInput):
        ha.HumanArm(upper_arm_length=0.0, forearm_length=0.26, shoulder=(0, 0, 0))


def test_range_of_motion_contains_its_samples_and_rejects_beyond():
    rom = ha.RangeOfMotion()
    s = rom.sample(np.random.default_rng(3), 300)
    for i in range(300):
        assert rom.contains(ha.ArmAngles(**{k: float(v[i]) for k, v in s.items()}))
    assert not rom.contains(ha.ArmAngles(plane=-math.pi / 2, elevation=math.radians(70), rotation=0, flexion=1))
    assert not rom.contains(ha.ArmAngles(plane=1.0, elevation=1.0, rotation=math.radians(80), flexion=1))
    assert not rom.contains(ha.ArmAngles(plane=1.0, elevation=1.0, rotation=0.0, flexion=math.radians(151)))
    assert rom.max_elevation(-math.pi / 2) == pytest.approx(rom.extension)
    assert rom.max_elevation(math.pi / 2) == pytest.approx(rom.flexion)
