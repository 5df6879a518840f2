"""Default numbers of the exoskeleton's control core, in one place, each with the reason for it.

Every tuple holds one value per joint, joint1 … joint9 (``dh.JOINT_NAMES``). Joint 1 is the
prismatic column, so its entries are in N, m, N/m, … where the others are in N·m, rad, N·m/rad.
The typed records of pid.py, impedance.py, modes.py, safety.py and controller.py take their
defaults from here; a node builds them from its ROS parameters with the same field names.
"""
from __future__ import annotations

import math

from .dh import DEFAULT_LIMITS, JOINT_NAMES


def _per_joint(attr: str, factor: float = 1.0) -> tuple[float, ...]:
    return tuple(factor * getattr(DEFAULT_LIMITS[name], attr) for name in JOINT_NAMES)


#: Control period of the controller node [s] (500 Hz, the rate of /joint_states and /joint_commands).
CONTROL_PERIOD = 0.002

# --- local PID (paper §IV.A) ------------------------------------------------------------------
#: Effective inertia each joint drives [kg | kg·m²]: the robot's own (ExoModel.mass_matrix
#: diagonal at home with the elbow at 90°: 10.7, 3.7, 1.8, 0.70, 0.45, 0.06, 0.085, 0.0008,
#: 0.00002) plus the default patient's arm (1.9 kg upper arm, 1.3 kg forearm and hand), rounded.
#: The wrist joints assume 0.02 kg·m² of actuator (reflected rotor) inertia and hand, which the
#: URDF lacks. Only used to place the PID poles; gains stay stable for 2× errors either way.
JOINT_INERTIA = (15.0, 3.0, 1.5, 0.8, 0.6, 0.1, 0.12, 0.02, 0.02)
#: Closed-loop bandwidth [rad/s] per joint: 2 Hz for the carriage (joints 1-4), 2.5 Hz for the
#: arm and wrist. Rehabilitation needs compliance more than precision (paper §IV.A): low gains keep
#: the robot soft against the patient. With the inertia coupling (inertia_coupling.py) every mode of
#: the coupled robot damps at 3ω ≤ 47 1/s and a step settles with 8 ms of command delay (10 ms does
#: not: test_inertia_coupling). Measured (lockstep, the tests' sessions): 1.5 / 2 Hz, coupled — the
#: relaxed patient's hold drifted 0.9-1.3 mm (the issue's bound is 1 mm); 2 / 2.5 Hz — 0.64 mm, and
#: the passive circle 3.19 mm true / 0.69 mm measured; 2 / 3 Hz held 0.39 mm but lost the 8 ms.
JOINT_BANDWIDTH = (2 * math.pi * 2.0,) * 4 + (2 * math.pi * 2.5,) * 5
#: Passive mode's PID bandwidth per joint as a multiple of JOINT_BANDWIDTH (pid.faster). Measured on
#: the closed loop (plant + straps + following patient, 8 s circle, lockstep, with the computed-torque
#: feed-forward): factor 2 on joints 1-5 and 7 brings the robot's own wrist error from 1.5 to 0.5 mm
#: RMS, but the true wrist's path error only from 3.10 to 3.17 mm (the straps' give dominates), and in
#: real time (1-3 ms command delay) the faster loop rings on the light joints 6-7 into joint-speed
#: stops. So the default stays 1: the feed-forward does the tracking, the gains stay soft.
PASSIVE_BANDWIDTH_FACTOR = (1.0,) * 9

# --- feed-forward (passive mode, computed_torque.py) ------------------------------------------
#: The drives' nominal data (datasheet values: reflected rotor inertia [kg·m² | kg], viscous
#: [N·m·s/rad | N·s/m] and Coulomb [N·m | N] friction, tanh smoothing velocity [rad/s | m/s]);
#: the simulator's drives (exo_dynamics.DEFAULT_DRIVES) are built from the same sheet. The URDF
#: holds only the links, so without these the feed-forward misses most of the column's inertia.
DRIVE_ARMATURE = (2.0, 0.05, 0.05, 0.05, 0.05, 0.02, 0.02, 0.005, 0.005)
DRIVE_VISCOUS = (40.0, 0.5, 0.5, 0.5, 0.5, 0.2, 0.2, 0.02, 0.02)
DRIVE_COULOMB = (15.0, 0.5, 0.5, 0.5, 0.5, 0.3, 0.3, 0.05, 0.05)
DRIVE_COULOMB_VELOCITY = (0.02,) * 9
#: Derivative filter: time constant T_d / N (T_d = K_d / K_p).
DERIVATIVE_FILTER_N = 10.0
#: Actuator effort limits [N | N·m] (dh.DEFAULT_LIMITS): the PID output saturates here.
EFFORT_LIMITS = _per_joint('effort')

# --- impedance / EMG-gated impedance (eqs. 19-23) ---------------------------------------------
#: Stiffness K of eq. 20/23 [N/m | N·m/rad]: a patient torque of 2 N·m on the shoulder moves the
#: target by 0.05 rad; 20 N on the column lifts it by 1 cm.
IMPEDANCE_STIFFNESS = (2000.0, 40.0, 40.0, 40.0, 40.0, 20.0, 20.0, 5.0, 5.0)
#: Fastest the active-mode target may move [m/s | rad/s]: half the joint velocity limits.
TARGET_RATE_LIMIT = _per_joint('velocity', 0.5)
#: The target is kept this far inside the joint limits / patient ROM [m | rad], so tracking
#: overshoot does not trip the position stop.
TARGET_MARGIN = (0.01,) + (0.02,) * 8
#: Which joints each EMG-triggered movement (eq. 22; the movements of config/emg_muscles.yaml)
#: may move, and in which direction of q (+1, -1, or 0 for both). Signs from the DH model at
#: home (arm straight ahead): q5 < 0 raises the upper arm, q4 < 0 swings it outwards (to the
#: patient's right, horizontal abduction), q7 < 0 flexes the elbow (the joint limits forbid
#: q7 > -0.087, hyperextension). Joints no movement names (1-3: the shoulder carriage, 6: humeral
#: rotation, 8-9: wrist) keep their target in active mode: no recorded muscle says where they go.
MOVEMENT_GATES: dict[str, dict[str, int]] = {
    'shoulder_flexion': {'joint5': -1},       # raise the arm forwards
    'shoulder_extension': {'joint5': +1},     # lower / pull it back
    'shoulder_abduction': {'joint5': -1},     # raise it sideways (elevation in the arm's plane)
    'shoulder_adduction': {'joint5': +1},     # bring it down to the side
    'horizontal_abduction': {'joint4': -1},   # swing it outwards
    'horizontal_adduction': {'joint4': +1},   # swing it across the chest
    'elbow_flexion': {'joint7': -1},
    'elbow_extension': {'joint7': +1},
}

# --- mode switch ----------------------------------------------------------------------------
#: Speed the setpoint moves at from the old mode's target to the new one [m/s | rad/s]:
#: 0.4 of the velocity limits, faster than the circle task's joints (~0.3 rad/s) so it catches up.
TRANSITION_SPEED = _per_joint('velocity', 0.4)

# --- safety (DESIGN §7) ---------------------------------------------------------------------
#: Joint speed that triggers a protective stop [m/s | rad/s]: the joint velocity limits.
MAX_JOINT_SPEED = _per_joint('velocity')
#: How long the PID may demand more than the effort limit before it is a stop [s]: a blocked
#: joint or a patient fighting the robot, not a transient.
TORQUE_SATURATION_TIME = 0.25
#: Interaction torque in joint space that triggers a stop [N | N·m]: 3/4 of what the actuator can
#: resist; beyond it the patient is fighting the robot (spasm) or a cuff is caught.
MAX_INTERACTION_TORQUE = _per_joint('effort', 0.75)
#: Force on any one cuff sensor that triggers a stop [N] (well below the ~140 N quasi-static
#: limits of ISO/TS 15066 for hand and arm).
MAX_INTERACTION_FORCE = 100.0
#: Oldest acceptable age of each input [s], measured by the node on a steady clock: 10 periods
#: of the 500 Hz streams (joint states, forces), 10 periods of the ≥ 100 Hz ones (targets, EMG).
MAX_AGE_JOINT_STATE = 0.02
MAX_AGE_INTERACTION = 0.02
MAX_AGE_TARGETS = 0.10
MAX_AGE_TRIGGERS = 0.10
#: Consecutive invalid inputs tolerated before a protective stop (10 ms at 500 Hz).
MAX_CONSECUTIVE_INVALID = 5

# --- safe hold after a protective stop --------------------------------------------------------
#: The hold is a soft, well-damped PD around the pose where the stop happened, plus gravity
#: compensation: stiffness 1/10 of the PID's, damping equal to it, feedback torque at most half
#: the effort limit — it holds the arm up without pushing hard against a patient in spasm.
HOLD_STIFFNESS_FRACTION = 0.1
HOLD_DAMPING_FRACTION = 1.0
HOLD_TORQUE_FRACTION = 0.5
