"""human_points_fk: the robot's FK + l_hr along the elbow axis gives back the human elbow and wrist."""
from __future__ import annotations

import numpy as np
import pytest

from rehab_robot.config import geometry_for_patient, load_patient
from rehab_robot.core import human_arm
from rehab_robot.core.circle_task import CircleTask, arm_poses
from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.exo_model import ExoModel
from rehab_robot.core.human_points_fk import human_elbow_wrist
from rehab_robot.core.ik import IkSolver


@pytest.fixture(scope='module')
def setup():
    patient = load_patient()
    geometry = geometry_for_patient(patient)
    S, E, W = arm_poses(CircleTask(), human_arm.HumanArm.from_patient(patient), np.linspace(0.0, 10.0, 12))
    q = IkSolver.for_patient(geometry, patient).solve_batch(S, E, W).q
    return ExoModel.from_geometry(geometry), geometry, E, W, q


def test_fk_of_the_ik_solution_returns_the_human_elbow_and_wrist(setup):
    model, geometry, E, W, q = setup
    got_e, got_w = human_elbow_wrist(model, q, geometry.l_hr)
    assert np.abs(got_e - E).max() < 1e-9 and np.abs(got_w - W).max() < 1e-9


def test_without_the_offset_the_points_are_the_robot_pivots_l_hr_away(setup):
    model, geometry, E, W, q = setup
    _, robot_w = human_elbow_wrist(model, q, 0.0)
    assert np.linalg.norm(robot_w - W, axis=1) == pytest.approx(np.full(len(W), geometry.l_hr))


def test_bad_input_is_refused(setup):
    model, geometry, _, _, q = setup
    with pytest.raises(InvalidInput, match='N×9'):
        human_elbow_wrist(model, q[:, :8], geometry.l_hr)
    with pytest.raises(InvalidInput, match='l_hr'):
        human_elbow_wrist(model, q, float('nan'))
