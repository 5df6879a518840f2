"""The simulated patient's intent and impairments: the joint torques their muscles make, and the
activation of each EMG channel's muscle.

Intent (an enum): RELAXED makes no voluntary torque; FOLLOWING pulls the wrist and the elbow toward the
current task target pose (``set_target``) with Cartesian PD forces mapped to the arm's joints through
the wrist and elbow Jacobians, τ = Jₑᵀ·Fₑ + J_wᵀ·F_w, plus support of the arm's own weight — scaled by
``strength`` [0, 1] and bounded per joint by strength·max_torque.

Impairments (from the PatientProfile, on top of either intent):

* spasticity [0, 1]: a velocity-dependent stretch reflex, resisting joint speeds above a threshold,
  τ = −spasticity·gain·sign(v)·(|v| − v_th) (shoulder flexion, abduction, elbow; not the axial
  rotation, which has little inertia and no clinical test here);
* tremor_amplitude [rad]: a sinusoidal torque at ``tremor_frequency`` (5 Hz, a typical pathological
  tremor) on shoulder flexion and the elbow, sized so that the *free* arm would swing by that angle:
  amplitude A·M_jj·(2πf)², with M_jj the joint's inertia at the start pose.

Muscle activation per EMG channel, from the total active (voluntary + reflex + tremor) torque: the
shoulder's three joint torques are turned into the muscles' moment in `world`, its axial part
(humeral rotation, no channel records it) removed; each movement of config/emg_muscles.yaml has a
drive = max(0, ±component)/max_torque (MOVEMENT_DRIVES: flexion/extension about x, abduction/
adduction about −y, horizontal abduction/adduction about −z, elbow flexion/extension), and each
channel's muscle adds up the drives of the movements it serves (a muscle that helps two moments
works for both), clipped to [0, 1]. So the
posture decides whether raising the arm sideways is abduction (arm down) or horizontal abduction (arm
forward), as it does for the real deltoid. A relaxed, unimpaired patient's muscles are silent.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .emg_trigger import EmgMuscleMap
from .errors import ConfigurationError, InvalidInput
from .human_arm_dynamics import NQ_HUMAN, HumanArmDynamics
from .patient_profile import PatientProfile

#: What performs each movement of config/emg_muscles.yaml: (quantity, sign). Quantities are the
#: shoulder's muscle moment m (world [N·m], its component along the upper arm — axial rotation —
#: removed) about +x (0: flexion raises the arm forward), about −y (1: abduction raises it sideways to
#: the right), about −z (2: horizontal abduction swings it outward), and the elbow torque (3).
MOVEMENT_DRIVES = {
    'shoulder_flexion': (0, +1.0),
    'shoulder_extension': (0, -1.0),
    'shoulder_abduction': (1, +1.0),
    'shoulder_adduction': (1, -1.0),
    'horizontal_abduction': (2, +1.0),
    'horizontal_adduction': (2, -1.0),
    'elbow_flexion': (3, +1.0),
    'elbow_extension': (3, -1.0),
}
#: The joints the stretch reflex and the tremor act on (indices into the human joints).
REFLEX_JOINTS = (0, 1, 3)
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
TREMOR_JOINTS = (0, 3)


class Intent(enum.Enum):
    """What the patient tries to do."""
    RELAXED = 'relaxed'
    FOLLOWING = 'following'


@dataclass(frozen=True, kw_only=True)
class PatientParams:
    """The simulated patient: intent, impairment and their muscles' limits.

    strength [0, 1], spasticity [0, 1], tremor_amplitude [rad] as in PatientProfile; PD gains of the
    voluntary pull at the wrist and the elbow [N/m, N·s/m]; max_torque [N·m] per human joint (healthy
    adult maximal voluntary torques, order of magnitude); reflex_threshold [rad/s], reflex_gain
    [N·m·s/rad] at spasticity 1; tremor_frequency [Hz].
    """
    intent: Intent = Intent.RELAXED
    strength: float = 0.8
    spasticity: float = 0.0
    tremor_amplitude: float = 0.0
    tremor_frequency: float = 5.0
    wrist_stiffness: float = 300.0
    wrist_damping: float = 30.0
    elbow_stiffness: float = 150.0
    elbow_damping: float = 15.0
    max_torque: tuple[float, float, float, float] = (50.0, 45.0, 30.0, 55.0)
    reflex_threshold: float = 0.5
    reflex_gain: float = 2.0

    def __post_init__(self) -> None:
        object.__setattr__(self, 'intent', Intent(self.intent))
        for name, lo, hi in (('strength', 0.0, 1.0), ('spasticity', 0.0, 1.0), ('tremor_amplitude', 0.0, 0.2),
                             ('tremor_frequency', 0.5, 20.0), ('wrist_stiffness', 0.0, 5000.0),
                             ('wrist_damping', 0.0, 500.0), ('elbow_stiffness', 0.0, 5000.0),
                             ('elbow_damping', 0.0, 500.0), ('reflex_threshold', 0.0, 10.0),
                             ('reflex_gain', 0.0, 20.0)):
            if not lo <= getattr(self, name) <= hi:
                raise ConfigurationError(name, getattr(self, name), f'must be within [{lo}, {hi}]')
        if len(self.max_torque) != NQ_HUMAN or not all(0.0 < t <= 300.0 for t in self.max_torque):
            raise ConfigurationError('max_torque', self.max_torque, f'needs {NQ_HUMAN} values in (0, 300] N·m')

    @classmethod
    def from_profile(cls, profile: PatientProfile, intent: Intent = Intent.FOLLOWING, **overrides) -> 'PatientParams':
        """Strength, spasticity and tremor of ``profile`` with ``intent``; keyword overrides win."""
        values = dict(intent=intent, strength=profile.strength, spasticity=profile.spasticity,
                      tremor_amplitude=profile.tremor_amplitude)
        values.update(overrides)
        return cls(**values)


def drive_matrix(muscle_map: EmgMuscleMap) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(channel × movement 0/1 mask, quantity index and sign per movement) for ``muscle_map``.

    Raises ConfigurationError for a movement this model cannot perform (not in MOVEMENT_DRIVES)."""
    unknown = [m for m in muscle_map.movement_names if m not in MOVEMENT_DRIVES]
    if unknown:
        raise ConfigurationError('movement', unknown[0],
                                 f'the simulated patient cannot perform it (known: {", ".join(MOVEMENT_DRIVES)})')
    index = np.array([MOVEMENT_DRIVES[m][0] for m in muscle_map.movement_names], dtype=int)
    sign = np.array([MOVEMENT_DRIVES[m][1] for m in muscle_map.movement_names])
    return muscle_map.mask(), index, sign


class PatientModel:
    """The patient's active joint torques and muscle activations for the human arm model."""

    def __init__(self, params: PatientParams, human: HumanArmDynamics, q_start: np.ndarray,
                 muscle_map: EmgMuscleMap, tremor_phase: float = 0.0):
        self.params = params
        self.human = human
        self.channels = muscle_map.channels
        self._mask, self._quantity, self._sign = drive_matrix(muscle_map)
        self._max = np.array(params.max_torque)
        # what a full drive of each quantity is [N·m]: flexion, (horizontal) ab/adduction, elbow
        self._full = np.array([self._max[0], self._max[1], self._max[1], self._max[3]])[self._quantity]
        self._limit = params.strength * self._max
        M = pin.crba(human.model, human.data, np.asarray(q_start, dtype=float))
        w = 2.0 * math.pi * params.tremor_frequency
        self._tremor = np.zeros(NQ_HUMAN)
        for j in TREMOR_JOINTS:
            self._tremor[j] = params.tremor_amplitude * M[j, j] * w * w
        self._tremor_omega = w
        self._tremor_phase = tremor_phase
        self._reflex = np.zeros(NQ_HUMAN)
        self._reflex[list(REFLEX_JOINTS)] = params.spasticity * params.reflex_gain
        self._elbow_frame = human.frame_ids['elbow']
        self._wrist_frame = human.frame_ids['wrist']
        self._impaired = bool(params.spasticity > 0.0 or params.tremor_amplitude > 0.0)
        self._zeros = np.zeros(NQ_HUMAN)
        self._zeros.flags.writeable = False
        self._J_points = np.zeros((6, NQ_HUMAN))
        self._x_points = np.zeros(6)
        self._stiffness = np.repeat([params.elbow_stiffness, params.wrist_stiffness], 3)
        self._damping = np.repeat([params.elbow_damping, params.wrist_damping], 3)
        self._target = np.zeros(6)
        self.target_elbow: np.ndarray | None = None
        self.target_wrist: np.ndarray | None = None

    def set_target(self, elbow, wrist) -> None:
        """The pose the patient pulls toward when FOLLOWING: elbow and wrist in `world` [m]."""
        e, w = np.asarray(elbow, dtype=float), np.asarray(wrist, dtype=float)
        if e.shape != (3,) or w.shape != (3,) or not (np.all(np.isfinite(e)) and np.all(np.isfinite(w))):
            raise InvalidInput('patient target (elbow, wrist)', (e.tolist(), w.tolist()),
                               'must be two points of three finite numbers [m]')
        self.target_elbow, self.target_wrist = e, w
        self._target = np.concatenate([e, w])

    def voluntary_torque(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Voluntary joint torques [N·m] (needs human.update_kinematics(q)): zero unless FOLLOWING
        with a target."""
        p = self.params
        if p.intent is not Intent.FOLLOWING or self.target_wrist is None or p.strength == 0.0:
            return np.zeros(NQ_HUMAN)
        model, data = self.human.model, self.human.data
        # elbow rows 0-2, wrist rows 3-5: one stacked PD for both points
        J, x = self._J_points, self._x_points
        J[:3] = pin.getFrameJacobian(model, data, self._elbow_frame, _LWA)[:3]
        J[3:] = pin.getFrameJacobian(model, data, self._wrist_frame, _LWA)[:3]
        x[:3] = pin.updateFramePlacement(model, data, self._elbow_frame).translation
        x[3:] = pin.updateFramePlacement(model, data, self._wrist_frame).translation
        F = self._stiffness * (self._target - x) - self._damping * (J @ v)
        tau = J.T @ F + pin.computeGeneralizedGravity(model, data, q)
        tau *= p.strength
        return np.minimum(np.maximum(tau, -self._limit), self._limit)

    @property
    def impaired(self) -> bool:
        """True when spasticity or tremor make involuntary torques."""
        return self._impaired

    def involuntary_torque(self, t: float, v: np.ndarray) -> np.ndarray:
        """Stretch-reflex and tremor torques [N·m] at time t [s], velocity v [rad/s]."""
        if not self._impaired:
            return self._zeros
        excess = np.maximum(np.abs(v) - self.params.reflex_threshold, 0.0)
        reflex = -self._reflex * np.sign(v) * excess
        return reflex + self._tremor * math.sin(self._tremor_omega * t + self._tremor_phase)

    def activation(self, active_torque: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Activation [0, 1] per EMG channel from the muscles' joint torques [N·m] at pose q [rad]."""
        m = shoulder_moment(q, active_torque)
        quantities = np.array([m[0], -m[1], -m[2], active_torque[3]])
        drive = np.maximum(self._sign * quantities[self._quantity], 0.0) / self._full
        return np.minimum(self._mask @ drive, 1.0)


def shoulder_moment(q, tau) -> tuple[float, float, float]:
    """The shoulder muscles' moment m in `world` [N·m] without its axial part (humeral rotation).

    The shoulder axes at q (core/human_arm_dynamics.py) are a0 = x, a1 = Rx(q0)·(−y) and a2 = −u
    (u the upper arm's direction, u ⊥ a1). The full moment M has a_j·M = τ_j, so M·u = −τ2 and
    m = M + τ2·u satisfies a0·m = τ0 + τ2·(a0·u), a1·m = τ1, u·m = 0: solved here by hand (plain
    floats: this runs every step).
    """
    c0, s0, c1, s1 = math.cos(q[0]), math.sin(q[0]), math.cos(q[1]), math.sin(q[1])
    a1y, a1z = -c0, -s0
    ux, uy, uz = s1, c1 * s0, -c1 * c0
    mx = float(tau[0]) + float(tau[2]) * ux        # a0 = (1, 0, 0) picks m_x
    # a1y·my + a1z·mz = τ1 and uy·my + uz·mz = −ux·mx
    r1, r2 = float(tau[1]), -ux * mx
    det = a1y * uz - a1z * uy                      # = c1: zero only with the arm straight sideways
    if not abs(det) > 1e-9:
        return 0.0, 0.0, 0.0                       # gimbal lock: the moment is undefined
    return mx, (r1 * uz - a1z * r2) / det, (a1y * r2 - r1 * uy) / det
