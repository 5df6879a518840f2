"""Tests of rehab_robot.core.rom_coverage: the share agrees with per-pose solves; failures add up."""
import dataclasses
import math

import numpy as np

from rehab_robot.config import geometry_for_patient
from rehab_robot.core.errors import InvalidInput, UnreachablePose
from rehab_robot.core.human_arm import HumanArm, RangeOfMotion, forward_batch
from rehab_robot.core.ik import IkSolver
from rehab_robot.core.patient_profile import PatientProfile
from rehab_robot.core.rom_coverage import rom_coverage

PATIENT = PatientProfile()
ARM = HumanArm.from_patient(PATIENT)
SOLVER = IkSolver.for_patient(geometry_for_patient(PATIENT), PATIENT)


def test_share_equals_the_fraction_the_single_pose_solver_solves():
    cov = rom_coverage(SOLVER, ARM, samples=400, seed=9)
    angles = RangeOfMotion().sample(np.random.default_rng(9), 400)
    solved = 0
    for S, E, W in zip(*forward_batch(ARM, **angles)):
        try:
            SOLVER.solve(S, E, W)
            solved += 1
        except (InvalidInput, UnreachablePose):
            pass
    assert cov.share == solved / 400
    assert sum(cov.failures.values()) == 400 - solved


def test_the_default_links_cover_more_than_short_ones_and_reach_full_abduction():
    # a2 = a3 = 0.25 m (the first design) left the patient's shoulder out of the links' reach for a third
    # of the range of motion and stopped abduction at ~61°; the default 0.32 m links fix both.
    short = dataclasses.replace(SOLVER, geometry=dataclasses.replace(SOLVER.geometry, a2=0.25, a3=0.25))
    base, default = rom_coverage(short, ARM, samples=2000), rom_coverage(SOLVER, ARM, samples=2000)
    assert default.share > base.share and default.share > 0.9
    assert default.failures.get('PLANAR_OUT_OF_REACH', 0) < base.failures['PLANAR_OUT_OF_REACH']
    key = 'abduction (elevation in the frontal plane)'
    assert default.movements[key][1] > base.movements[key][1] + math.radians(30)
