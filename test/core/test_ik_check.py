"""Tests of rehab_robot.core.ik_check: zero residuals for IK solutions, and residuals that see errors."""
import numpy as np

from rehab_robot.config import geometry_for_patient
from rehab_robot.core.circle_task import CircleTask, arm_poses
from rehab_robot.core.exo_model import ExoModel
from rehab_robot.core.human_arm import HumanArm
from rehab_robot.core.ik import IkSolver
from rehab_robot.core.ik_check import ik_residuals
from rehab_robot.core.patient_profile import PatientProfile

PATIENT = PatientProfile()
GEOMETRY = geometry_for_patient(PATIENT)
MODEL = ExoModel.from_geometry(GEOMETRY)
TASK = CircleTask()
S, E, W = arm_poses(TASK, HumanArm.from_patient(PATIENT), TASK.times(10.0))
Q = IkSolver.for_patient(GEOMETRY, PATIENT).solve_batch(S, E, W).q


def test_ik_solutions_have_residuals_below_1e_9():
    r = ik_residuals(MODEL, GEOMETRY, S, E, W, Q)
    assert r.poses == len(S)
    assert max(r.o4, r.o6, r.o7, r.upper_arm, r.forearm, r.elbow_axis) <= 1e-9


def test_a_perturbed_joint_shows_up_in_the_residuals():
    q = Q.copy()
    q[:, 5] += 0.01     # joint 6 turns the elbow axis about the upper arm
    r = ik_residuals(MODEL, GEOMETRY, S, E, W, q)
    assert r.o4 <= 1e-9 and r.elbow_axis > 0.009 and r.o7 > 1e-3
