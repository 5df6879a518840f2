"""`rehab-robot bench plant`: the median cost of one 1 kHz plant step, and of its parts.

Parts, each timed alone on the plant's own objects at a state reached by simulating: robot (its
kinematics + ABA with drives), human (kinematics + passive torques + ABA), cuffs (the two straps'
forces and Jacobian-transpose torques), patient (voluntary torque + activation), sensors (encoders,
bridges, the EMG share of one step: one block's generation divided by its steps). The whole step is
timed too; target ≤ 100 µs. Medians over repeated batches of the thread's CPU time (the wall-clock
median is given too); ratios are measured in the same run.
"""
from __future__ import annotations

import statistics
import time

import numpy as np
import pinocchio as pin

TARGET_US = 100.0


def _median_us(fn, batches: int, per_batch: int, clock=time.thread_time) -> float:
    """Median over batches of the mean time per call [µs]. The default clock is this thread's CPU
    time: the machine is shared, and a step's cost should not include the time it waited for a core."""
    times = []
    for _ in range(batches):
        t0 = clock()
        for _ in range(per_batch):
            fn()
        times.append((clock() - t0) / per_batch)
    return statistics.median(times) * 1e6


def run(quick: bool = False) -> dict:
    from ..config import load_emg_muscles, load_geometry, load_patient
    from ..core.patient import Intent, PatientParams
    from ..core.plant import Plant, PlantParams, circle_start_pose

    profile = load_patient()
    params = PlantParams(patient=PatientParams.from_profile(profile, Intent.FOLLOWING))
    plant = Plant(load_geometry(), profile, load_emg_muscles(), params)
    S, E, W = circle_start_pose(profile)
    plant.set_patient_target(E + np.array([0.0, 0.0, 0.02]), W + np.array([0.03, 0.0, 0.0]))
    hold = np.zeros(9)
    for _ in range(200):   # leave the exact start (everything moving, straps loaded)
        hold = plant.robot.gravity_torque(plant.q_robot)
        plant.step(hold)
    batches, per_batch = (5, 100) if quick else (15, 400)

    rm, rd = plant.robot.model, plant.robot.data
    hm, hd = plant.human.model, plant.human.data
    q_r, v_r, q_h, v_h = plant.q_robot.copy(), plant.v_robot.copy(), plant.q_human.copy(), plant.v_human.copy()
    tau_ext = np.zeros(9)

    def robot():
        pin.computeJointJacobians(rm, rd, q_r)
        plant.robot.acceleration(q_r, v_r, hold, tau_ext)

    def human():
        pin.computeJointJacobians(hm, hd, q_h)
        plant.human.acceleration(q_h, v_h, plant.human.passive_torque(q_h, v_h))

    def cuffs():
        plant.cuffs.evaluate(rm, rd, v_r, hm, hd, v_h)

    def patient():
        plant.patient.activation(plant.patient.voluntary_torque(q_h, v_h), q_h)

    rms = np.full((params.emg.block_steps * params.emg.samples_per_step, len(plant.channels)), 10.0)

    def emg_block():
        plant.emg.generate(rms)

    def step():
        plant.step(hold)

    parts = {name: _median_us(fn, batches, per_batch)
             for name, fn in (('robot_aba', robot), ('human', human), ('cuffs', cuffs), ('patient', patient))}
    parts['emg_per_step'] = _median_us(emg_block, batches, max(10, per_batch // 10)) / params.emg.block_steps
    whole = _median_us(step, batches, per_batch)
    wall = _median_us(step, batches, per_batch, clock=time.perf_counter)
    return {
        'benchmark': 'plant',
        'step_us_median': round(whole, 2),
        'target_us': TARGET_US,
        'within_target': whole <= TARGET_US,
        'parts_us_median': {k: round(v, 2) for k, v in parts.items()},
        'parts_share_of_step': {k: round(v / whole, 3) for k, v in parts.items()},
        'rest_of_step_us': round(whole - sum(parts.values()), 2),
        'step_us_median_wall_clock': round(wall, 2),
        'real_time_factor_wall_clock': round(1e3 / wall, 2),
        'clock': 'thread CPU time (wall clock also given: it includes waiting for a shared core)',
        'batches': batches, 'steps_per_batch': per_batch,
    }
