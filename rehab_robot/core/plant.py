"""The whole simulated hardware: exoskeleton + patient's arm + straps + patient + sensors, at 1 kHz.

One ``Plant.step(torque_command)`` advances the coupled system by dt = 1 ms:

1. the torque command (9 joints [N·m | N]) is checked — a bad one raises InvalidInput and changes
   nothing;
2. at the current state: robot and human kinematics, the straps' forces (core/cuffs.py), the patient's
   active torques and muscle activations (core/patient.py);
3. the sensors are read at this state (sample-and-hold at the start of the cycle, as a real drive
   latches its inputs): encoders (positions quantised to ``counts_per_rev`` per turn, joint 1 to
   ``prismatic_resolution``; velocities from the drive's estimator, true + Gaussian noise), the four
   strain-gauge bridges (each sensor's component of its cuff's force, in the cuff frame, → bridge volts
   through force_sensors.force_to_raw's affine calibration and rail clip — the model of
   force_sensors.ideal_raw, which test_plant checks it against — plus a constant zero offset per
   bridge and Gaussian noise), EMG (``samples_per_step`` = 2 samples at
   2 kHz, from the activation, through emg_synth), and the true human pose S, E, W for metrics;
4. both bodies advance with semi-implicit Euler (core/exo_dynamics.py says why): the robot under the
   saturated command, friction, stops and the straps; the arm under gravity, its passive joints, the
   straps and the patient's muscles.

``step`` returns the PlantSample of the state it started from (time t before the step), so a
controller that answers each sample with the next command has the one-cycle delay of a real 1 kHz loop.

Start: the human at ``start_pose`` (default: the circle task's first pose, core/circle_task.py) and the
robot at its IK solution (core/ik.py), both at rest, the straps fixed relaxed at that configuration.

Determinism: every random number comes from ``seed`` (noise generator, EMG generator and tremor phase
are spawned from one SeedSequence), so the same seed and the same commands give bit-identical samples.
Zero torque is safe: the robot sags under gravity into its stops, with the arm hanging on its straps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from . import circle_task, human_arm
from .cuffs import CUFF_NAMES, ROBOT_CUFF_FRAMES, CuffCoupling, CuffParams, add_strap_frames, attach
from .dh import ExoGeometry
from .emg_synth import EmgSynthesizer, activation_to_rms
from .emg_trigger import EmgMuscleMap
from .errors import ConfigurationError, RehabRobotError
from .exo_dynamics import ExoDynamics, ExoDynamicsParams, check_joint_vector
from .exo_model import ExoModel
from .force_sensors import SensorSpec, default_sensors, force_to_raw
from .human_arm_dynamics import HumanArmDynamics, HumanArmParams, pose_to_angles
from .ik import IkSolver
from .patient import PatientModel, PatientParams
from .patient_profile import PatientProfile

DT = 1e-3  # [s]
_ZEROS9, _ZEROS4 = np.zeros(9), np.zeros(4)


class SimulationDiverged(RehabRobotError):
    """The state became non-finite: the parameters make the simulation unstable."""

    def __init__(self, t: float, q_robot, q_human):
        self.t, self.q_robot, self.q_human = t, q_robot, q_human
        super().__init__(f'simulation diverged at t = {t} s (robot q = {q_robot}, human q = {q_human}): '
                         'stiffness or gains too high for dt')


@dataclass(frozen=True, kw_only=True)
class SensorParams:
    """Encoder resolution, velocity and bridge noise (standard deviations), bridge zero offsets."""
    counts_per_rev: int = 4096            # revolute joints: 2π/4096 rad per count
    prismatic_resolution: float = 1e-5    # [m] joint 1
    velocity_noise: float = 0.002         # [rad/s | m/s]
    bridge_noise: float = 0.002           # [V] (0.04 N at 20 N/V)
    bridge_offset: float = 0.01           # [V] spread of each bridge's constant zero offset

    def __post_init__(self) -> None:
        if not 16 <= self.counts_per_rev <= 2 ** 24:
            raise ConfigurationError('counts_per_rev', self.counts_per_rev, 'must be within [16, 2^24]')
        for name, hi in (('prismatic_resolution', 1e-2), ('velocity_noise', 1.0), ('bridge_noise', 1.0),
                         ('bridge_offset', 1.0)):
            if not 0.0 <= getattr(self, name) <= hi:
                raise ConfigurationError(name, getattr(self, name), f'must be within [0, {hi}]')


@dataclass(frozen=True, kw_only=True)
class EmgParams:
    """EMG amplitude per channel: rest floor and full-activation RMS [µV]; mains hum [µV, Hz];
    ``samples_per_step`` samples per 1 ms step (2 = 2 kHz), delivered every ``block_steps`` steps.

    The amplifier delivers blocks (10 ms by default, as USB/wireless EMG amplifiers do): each step's
    activation sets the RMS of its own samples, but the samples come out with the sample of the
    block's last step. Blocks amortise the band-pass filter's per-call cost (~60 µs, whatever the size).
    """
    rest_rms: float = 3.0
    max_rms: float = 250.0
    hum_amplitude: float = 0.0
    mains_hz: float = 50.0
    samples_per_step: int = 2
    block_steps: int = 10

    def __post_init__(self) -> None:
        if not 0.0 < self.rest_rms < self.max_rms <= 5000.0:
            raise ConfigurationError('rest_rms/max_rms', (self.rest_rms, self.max_rms),
                                     'need 0 < rest_rms < max_rms ≤ 5000 µV')
        if not 1 <= self.samples_per_step <= 10:
            raise ConfigurationError('samples_per_step', self.samples_per_step, 'must be within [1, 10]')
        if not 1 <= self.block_steps <= 1000:
            raise ConfigurationError('block_steps', self.block_steps, 'must be within [1, 1000]')


@dataclass(frozen=True, kw_only=True)
class PlantParams:
    """Everything the plant is made of (see the parts' modules for their defaults)."""
    exo: ExoDynamicsParams = field(default_factory=ExoDynamicsParams)
    human: HumanArmParams = field(default_factory=HumanArmParams)
    cuffs: CuffParams = field(default_factory=CuffParams)
    patient: PatientParams = field(default_factory=PatientParams)
    sensors: SensorParams = field(default_factory=SensorParams)
    emg: EmgParams = field(default_factory=EmgParams)
    force_sensors: tuple[SensorSpec, ...] = field(default_factory=default_sensors)
    seed: int = 0

    def __post_init__(self) -> None:
        if not (isinstance(self.seed, int) and self.seed >= 0):
            raise ConfigurationError('seed', self.seed, 'must be a non-negative integer')
        cuffs = {s.cuff for s in self.force_sensors}
        if not cuffs <= set(ROBOT_CUFF_FRAMES.values()):
            raise ConfigurationError('force_sensors', sorted(cuffs), 'sensors must sit on the two cuffs')


@dataclass(frozen=True, kw_only=True)
class PlantSample:
    """What the hardware reports at time ``t`` [s], and the truth for metrics.

    q [m | rad] (encoders), v [m/s | rad/s] (drive estimate), joint1 … joint9; bridge [V] per force
    sensor (PlantParams.force_sensors order); emg [µV] (samples × channels: a whole block on a
    block's last step, else no rows; the block's first sample is at t − (block_steps − 1)·dt); shoulder, elbow,
    wrist [m] (true human pose, `world`); cuff_force [N] (true force of the human on each cuff,
    `world`, rows CUFF_NAMES); activation [0, 1] per EMG channel.
    """
    t: float
    q: np.ndarray
    v: np.ndarray
    bridge: np.ndarray
    emg: np.ndarray
    shoulder: np.ndarray
    elbow: np.ndarray
    wrist: np.ndarray
    cuff_force: np.ndarray
    activation: np.ndarray


def circle_start_pose(profile: PatientProfile, task: circle_task.CircleTask | None = None
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(S, E, W) [m] of the circle task's first pose for ``profile`` (the plant's default start)."""
    S, E, W = circle_task.arm_poses(task or circle_task.CircleTask(), human_arm.HumanArm.from_patient(profile), [0.0])
    return S[0], E[0], W[0]


class Plant:
    """The simulated hardware (module docstring). Owns the state and the simulation time."""

    def __init__(self, geometry: ExoGeometry, profile: PatientProfile, muscle_map: EmgMuscleMap,
                 params: PlantParams | None = None, start_pose=None):
        self.params = p = params or PlantParams()
        self.geometry, self.profile = geometry, profile
        self.dt = p.exo.dt
        seeds = np.random.SeedSequence(p.seed).spawn(3)
        self._rng = np.random.default_rng(seeds[0])
        self.robot = ExoDynamics(ExoModel.from_geometry(geometry), p.exo)
        self.human = HumanArmDynamics(profile, p.human)
        S, E, W = start_pose if start_pose is not None else circle_start_pose(profile)
        self.q_robot = np.array(IkSolver.for_patient(geometry, profile).solve(tuple(S), tuple(E), tuple(W)))
        self.v_robot = np.zeros(9)
        self.q_human = pose_to_angles(S, E, W)
        self.v_human = np.zeros(4)
        rm, rd, hm, hd = self.robot.model, self.robot.data, self.human.model, self.human.data
        pin.forwardKinematics(rm, rd, self.q_robot)
        pin.forwardKinematics(hm, hd, self.q_human)
        self.attachments = attach(rm, rd, hm, hd, geometry.l_hr)
        self.cuffs = CuffCoupling(*add_strap_frames(rm, hm, self.attachments), p.cuffs)
        self.robot.refresh_data()
        self.human.refresh_data()
        tremor_phase = float(np.random.default_rng(seeds[2]).uniform(0.0, 2.0 * math.pi))
        self.patient = PatientModel(p.patient, self.human, self.q_human, muscle_map, tremor_phase)
        self.channels = muscle_map.channels
        self.emg = EmgSynthesizer(n_channels=len(self.channels), sample_rate=p.emg.samples_per_step / self.dt,
                                  hum_amplitude=p.emg.hum_amplitude, mains_hz=p.emg.mains_hz,
                                  seed=int(seeds[1].generate_state(1)[0]))
        specs = p.force_sensors
        cuff_row = {frame: CUFF_NAMES.index(name) for name, frame in ROBOT_CUFF_FRAMES.items()}
        # sensor k reads direction_k · (force in its cuff's frame): a (sensors × 3·cuffs) matrix
        self._sensor_matrix = np.zeros((len(specs), 3 * len(CUFF_NAMES)))
        for k, spec in enumerate(specs):
            row = cuff_row[spec.cuff]
            self._sensor_matrix[k, 3 * row:3 * row + 3] = spec.direction
        self._bridge_offset = p.sensors.bridge_offset * self._rng.standard_normal(len(specs))
        # force_sensors.force_to_raw is affine inside the rails: take its coefficients once, so a step
        # costs two vector operations instead of a call per sensor
        self._raw_at_zero = force_to_raw(specs, np.zeros(len(specs)))
        self._raw_per_newton = force_to_raw(specs, np.ones(len(specs))) - self._raw_at_zero
        self._rail = np.array([spec.rail for spec in specs])
        self._neg_rail = -self._rail
        self._q_step = np.full(9, 2.0 * math.pi / p.sensors.counts_per_rev)
        self._q_step[0] = p.sensors.prismatic_resolution if p.sensors.prismatic_resolution > 0 else 1e-12
        self._inv_q_step = 1.0 / self._q_step
        self._frames = {n: self.human.frame_ids[n] for n in ('shoulder', 'elbow', 'wrist')}
        self._wrist_local = np.array([0.0, 0.0, -profile.forearm_length])
        self.t = 0.0
        self._steps = 0
        # the pieces of one evaluation, filled by _evaluate
        self._tau_cuff_robot = np.zeros(9)
        self._tau_human = np.zeros(4)
        self._activation = np.zeros(len(self.channels))
        e = p.emg
        self._activation_block = np.empty((e.block_steps, len(self.channels)))
        self._no_emg = np.empty((0, len(self.channels)))

    # --- inputs --------------------------------------------------------------------------------
    def set_patient_target(self, elbow, wrist) -> None:
        """Where a FOLLOWING patient pulls the elbow and the wrist now (`world` [m])."""
        self.patient.set_target(elbow, wrist)

    # --- one step ------------------------------------------------------------------------------
    def _evaluate(self) -> None:
        """Kinematics, strap forces, the patient's torques and activation at the current state."""
        rm, rd, hm, hd = self.robot.model, self.robot.data, self.human.model, self.human.data
        pin.computeJointJacobians(rm, rd, self.q_robot)
        pin.computeJointJacobians(hm, hd, self.q_human)
        tau_r, tau_h = self.cuffs.evaluate(rm, rd, self.v_robot, hm, hd, self.v_human)
        active = self.patient.voluntary_torque(self.q_human, self.v_human)
        if self.patient.impaired:
            active = active + self.patient.involuntary_torque(self.t, self.v_human)
        self._activation = self.patient.activation(active, self.q_human)
        self._tau_cuff_robot = tau_r
        self._tau_human = tau_h + active + self.human.passive_torque(self.q_human, self.v_human)

    def _sample(self) -> PlantSample:
        """The sensors at the evaluated state (draws this cycle's noise and EMG)."""
        s = self.params.sensors
        q_meas = np.rint(self.q_robot * self._inv_q_step) * self._q_step
        rng = self._rng
        noise = rng.standard_normal(9 + len(self._rail))   # one draw: velocities, then bridges
        v_meas = self.v_robot + s.velocity_noise * noise[:9]
        # each sensor reads its cuff's force along its direction (force_sensors.ideal_raw's model,
        # with the cuff rotations this step already has)
        along = self._sensor_matrix @ self.cuffs.local_forces().ravel()
        raw = np.minimum(np.maximum(self._raw_at_zero + self._raw_per_newton * along, self._neg_rail), self._rail)
        bridge = raw + self._bridge_offset + s.bridge_noise * noise[9:]
        e = self.params.emg
        k = self._steps % e.block_steps
        self._activation_block[k] = self._activation
        if k + 1 == e.block_steps:
            rms = activation_to_rms(self._activation_block, e.rest_rms, e.max_rms)
            emg = self.emg.generate(np.repeat(rms, e.samples_per_step, axis=0))
        else:
            emg = self._no_emg
        hd = self.human.data
        S = hd.oMi[1].translation.copy()
        E = hd.oMi[self.human.forearm_joint].translation.copy()
        W = hd.oMi[self.human.forearm_joint].act(self._wrist_local)
        return PlantSample(t=self.t, q=q_meas, v=v_meas, bridge=bridge, emg=emg, shoulder=S, elbow=E,
                           wrist=W, cuff_force=self.cuffs.force_world.copy(), activation=self._activation)

    #: Fail-safe holding brakes on every joint (spring-applied, released while the drives are enabled),
    #: as exoskeletons for patients have: with the brakes on, the robot is held where it is and the
    #: patient's arm moves only within the straps. The simulator engages them until the first command
    #: and whenever commands stop coming, so a lost controller never lets the column drop.
    brakes_engaged: bool = False

    def step(self, torque_command) -> PlantSample:
        """Advance by dt under ``torque_command`` (9 joint torques [N·m | N]); returns the sample of
        the state at the start of the step. InvalidInput (state unchanged) for a bad command.
        With :attr:`brakes_engaged` the robot's joints hold still whatever the torque."""
        tau = check_joint_vector('torque command', torque_command)
        self._evaluate()
        sample = self._sample()
        robot, human, dt = self.robot, self.human, self.dt
        a_h = human.acceleration(self.q_human, self.v_human, self._tau_human)
        if self.brakes_engaged:
            self.v_robot[:] = 0.0
        else:
            a_r = robot.acceleration(self.q_robot, self.v_robot, tau, self._tau_cuff_robot)
            self.v_robot += dt * a_r
            self.q_robot += dt * self.v_robot
        self.v_human += dt * a_h
        self.q_human += dt * self.v_human
        self._steps += 1
        self.t = self._steps * dt
        if not (self.q_robot @ _ZEROS9 == 0.0 and self.q_human @ _ZEROS4 == 0.0):   # NaN or inf
            raise SimulationDiverged(self.t, self.q_robot.tolist(), self.q_human.tolist())
        return sample

    # --- truth, for tests and metrics ----------------------------------------------------------
    @property
    def robot_description(self) -> str:
        """The URDF the robot's dynamics come from."""
        from .exo9_urdf import exo9_urdf
        return exo9_urdf(self.geometry)

    def human_pose(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """True S, E, W [m] of the patient's arm now."""
        return self.human.joint_points(self.q_human)
