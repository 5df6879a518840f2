"""The exoskeleton's four strain-gauge force sensors (Tsai et al. §II.B, Fig. 3).

Each sensor is a pair of strain gauges in a bridge whose amplifier gives a voltage ``raw`` [V]
proportional to the force component along one direction fixed in its cuff frame (urdf/exo9.urdf):

=======================  ===============  =========  =============================================
sensor                   cuff frame       direction  positive when the human pushes the cuff …
=======================  ===============  =========  =============================================
``upper_arm_flexion``    upper_arm_cuff   +x         into shoulder flexion (up, at home)
``upper_arm_abduction``  upper_arm_cuff   +y         into horizontal abduction (+x world, at home)
``forearm_flexion``      forearm_cuff     +x         into elbow flexion (up, at home)
``forearm_rotation``     forearm_cuff     +y         into external shoulder rotation (+x world, home)
=======================  ===============  =========  =============================================

(cuff axes: z along the segment, distal; x the flexion direction in the arm plane; y = z × x; see
core/exo9_urdf.py). Forces are those the human exerts on the robot [N].

Pipeline (:class:`ForceSensorArray`): raw [V] → force [N] = gain·(raw − offset) (calibration) →
minus the tare (the mean force over a rest window) → 2nd-order Butterworth low-pass (streaming) →
status: SATURATED when |raw| is at the amplifier rail (the force is unknown), OVERLOAD when the
tared force exceeds the rated force. :func:`interaction_torque` maps the trusted forces to joint
space, τ = Σᵢ Jᵢᵀ Fᵢ, with the cuff frames' Jacobians. :func:`ideal_raw` is the inverse model the
simulator uses: cuff forces → the bridge voltages an ideal sensor would output.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from .errors import ConfigurationError, InvalidInput, RehabRobotError
from .exo_model import ExoModel
from .lowpass import LowPass

SENSOR_NAMES = ('upper_arm_flexion', 'upper_arm_abduction', 'forearm_flexion', 'forearm_rotation')
CUFF_FRAMES = ('upper_arm_cuff', 'forearm_cuff')


class SensorStatus(enum.Enum):
    """How far one sensor's force can be trusted in one sample."""
    OK = 'ok'
    OVERLOAD = 'overload'      # the force is beyond the sensor's rating (measured, but a safety stop)
    SATURATED = 'saturated'    # the amplifier is at its rail: the force is unknown

    @property
    def trusted(self) -> bool:
        """True when the force value is a measurement (OK or OVERLOAD)."""
        return self is not SensorStatus.SATURATED


class NotAtRest(RehabRobotError):
    """The tare window does not look like rest (force varies too much, or a sensor saturated)."""

    def __init__(self, sensor: str, value: float, limit: float, quantity: str):
        self.sensor, self.value, self.limit, self.quantity = sensor, value, limit, quantity
        super().__init__(f'cannot tare {sensor}: {quantity} {value!r} exceeds {limit!r}; '
                         'ask the patient to relax and keep the arm still, then tare again')


@dataclass(frozen=True, kw_only=True)
class Calibration:
    """force [N] = gain [N/V] · (raw [V] − offset [V])."""
    gain: float
    offset: float = 0.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.gain) and self.gain != 0.0):
            raise ConfigurationError('gain', self.gain, 'must be finite and non-zero [N/V]')
        if not np.isfinite(self.offset):
            raise ConfigurationError('offset', self.offset, 'must be finite [V]')


@dataclass(frozen=True, kw_only=True)
class SensorSpec:
    """One force sensor: where it sits, what it measures, its calibration and its limits."""
    name: str
    cuff: str                                  # URDF frame of the cuff
    direction: tuple[float, float, float]      # unit vector in the cuff frame
    calibration: Calibration
    rated_force: float = 150.0                 # [N] beyond this: OVERLOAD
    rail: float = 10.0                         # [V] amplifier output limit (±)
    rail_margin: float = 0.02                  # |raw| ≥ (1 − margin)·rail counts as SATURATED

    def __post_init__(self) -> None:
        d = np.asarray(self.direction, dtype=float)
        if d.shape != (3,) or not abs(np.linalg.norm(d) - 1.0) < 1e-9:
            raise ConfigurationError(f'{self.name}.direction', self.direction, 'must be a unit 3-vector')
        if not 0.0 < self.rated_force < 1e4:
            raise ConfigurationError(f'{self.name}.rated_force', self.rated_force, 'must be within (0, 1e4) N')
        if not 0.0 < self.rail < 1e3:
            raise ConfigurationError(f'{self.name}.rail', self.rail, 'must be within (0, 1000) V')
        if not 0.0 <= self.rail_margin < 0.5:
            raise ConfigurationError(f'{self.name}.rail_margin', self.rail_margin, 'must be within [0, 0.5)')

    @property
    def saturation_level(self) -> float:
        """|raw| [V] at or above which the sensor counts as saturated."""
        return (1.0 - self.rail_margin) * self.rail


def default_sensors(gain: float = 20.0, offset: float = 0.0) -> tuple[SensorSpec, ...]:
    """The four sensors with one calibration: 20 N/V puts ±196 N inside a ±10 V amplifier output."""
    cal = Calibration(gain=gain, offset=offset)
    x, y = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)
    return (SensorSpec(name='upper_arm_flexion', cuff='upper_arm_cuff', direction=x, calibration=cal),
            SensorSpec(name='upper_arm_abduction', cuff='upper_arm_cuff', direction=y, calibration=cal),
            SensorSpec(name='forearm_flexion', cuff='forearm_cuff', direction=x, calibration=cal),
            SensorSpec(name='forearm_rotation', cuff='forearm_cuff', direction=y, calibration=cal))


def _vector(what: str, values, n: int) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if values.shape != (n,):
        raise InvalidInput(what, values.shape, f'must have {n} values ({", ".join(SENSOR_NAMES[:n])})')
    if not np.all(np.isfinite(values)):
        raise InvalidInput(what, values.tolist(), 'must be finite (no NaN or infinity)')
    return values


def raw_to_force(specs, raw) -> np.ndarray:
    """Calibrated forces [N] from raw bridge signals [V] (not tared, not filtered)."""
    raw = _vector('raw bridge signals [V]', raw, len(specs))
    return np.array([s.calibration.gain * (r - s.calibration.offset) for s, r in zip(specs, raw)])


def force_to_raw(specs, force) -> np.ndarray:
    """Raw bridge signals [V] of calibrated forces [N] (the inverse of raw_to_force), clipped to each
    amplifier's rail as a real amplifier would."""
    force = _vector('forces [N]', force, len(specs))
    raw = np.array([s.calibration.offset + f / s.calibration.gain for s, f in zip(specs, force)])
    rails = np.array([s.rail for s in specs])
    return np.clip(raw, -rails, rails)


def sensor_statuses(specs, raw, tared_force) -> tuple[SensorStatus, ...]:
    """Per sensor: SATURATED (|raw| at the rail), else OVERLOAD (|force| > rated), else OK."""
    out = []
    for s, r, f in zip(specs, raw, tared_force):
        if abs(r) >= s.saturation_level:
            out.append(SensorStatus.SATURATED)
        elif not abs(f) <= s.rated_force:
            out.append(SensorStatus.OVERLOAD)
        else:
            out.append(SensorStatus.OK)
    return tuple(out)


@dataclass(frozen=True, kw_only=True)
class ForceSample:
    """One processed sample: filtered, tared forces [N] and a status per sensor (SENSOR_NAMES order)."""
    forces: np.ndarray
    status: tuple[SensorStatus, ...]

    @property
    def trusted(self) -> np.ndarray:
        """Boolean mask of the sensors whose force is a measurement."""
        return np.array([s.trusted for s in self.status])

    @property
    def ok(self) -> bool:
        """True when every sensor is OK (no saturation, no overload)."""
        return all(s is SensorStatus.OK for s in self.status)


class ForceSensorArray:
    """The streaming pipeline of the four sensors: calibrate, tare, low-pass, check (see module doc)."""

    def __init__(self, specs: tuple[SensorSpec, ...] | None = None, *, sample_rate: float = 500.0,
                 cutoff: float = 20.0, rest_tolerance: float = 2.0):
        """``rest_tolerance`` [N]: largest standard deviation of a sensor's force accepted as rest."""
        self.specs = tuple(specs) if specs is not None else default_sensors()
        if not self.specs:
            raise ConfigurationError('specs', self.specs, 'need at least one sensor')
        if not 0.0 < rest_tolerance < 100.0:
            raise ConfigurationError('rest_tolerance', rest_tolerance, 'must be within (0, 100) N')
        self.rest_tolerance = rest_tolerance
        self.filter = LowPass(cutoff, sample_rate, channels=len(self.specs))
        self.tare_force = np.zeros(len(self.specs))
        self.tared = False

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.specs)

    def tare(self, raw_block) -> np.ndarray:
        """Set the zero of every sensor to its mean force over a rest window ``raw_block`` [V],
        shape (samples, sensors); returns the tare forces [N]. Raises NotAtRest when a sensor
        saturates or its force varies by more than ``rest_tolerance`` (standard deviation)."""
        block = np.asarray(raw_block, dtype=float)
        n = len(self.specs)
        if block.ndim != 2 or block.shape[1] != n or block.shape[0] < 1:
            raise InvalidInput('tare window shape', block.shape, f'must be (samples ≥ 1, {n})')
        forces = np.array([raw_to_force(self.specs, raw) for raw in block])
        for k, spec in enumerate(self.specs):
            peak = float(np.abs(block[:, k]).max())
            if peak >= spec.saturation_level:
                raise NotAtRest(spec.name, peak, spec.saturation_level, '|raw| [V]')
            spread = float(forces[:, k].std())
            if not spread <= self.rest_tolerance:
                raise NotAtRest(spec.name, spread, self.rest_tolerance, 'force standard deviation [N]')
        self.tare_force = forces.mean(axis=0)
        self.tared = True
        self.filter.reset(0.0)
        return self.tare_force.copy()

    def update(self, raw) -> ForceSample:
        """Process one sample of the raw bridge signals [V] (SENSOR_NAMES order).

        A saturated sensor still feeds its filter (the rail value is a bound, not a measurement);
        its status says not to trust it, and its filter recovers within a few cut-off periods."""
        raw = _vector('raw bridge signals [V]', raw, len(self.specs))
        tared = raw_to_force(self.specs, raw) - self.tare_force
        return ForceSample(forces=self.filter.step(tared), status=sensor_statuses(self.specs, raw, tared))


def cuff_forces(model: ExoModel, q, specs, forces, trusted=None) -> dict[str, np.ndarray]:
    """World force vectors [N] at each cuff frame from the sensors' scalar forces: Σ fᵢ·R_cuff·dᵢ
    over the trusted sensors (the components a cuff's sensors do not measure are zero)."""
    forces = _vector('sensor forces [N]', forces, len(specs))
    trusted = np.ones(len(specs), dtype=bool) if trusted is None else np.asarray(trusted, dtype=bool)
    cuffs = sorted({s.cuff for s in specs})
    poses = model.frame_poses(q, cuffs)
    out = {c: np.zeros(3) for c in cuffs}
    for s, f, use in zip(specs, forces, trusted):
        if use:
            out[s.cuff] += f * (poses[s.cuff][:3, :3] @ np.asarray(s.direction))
    return out


def interaction_torque(model: ExoModel, q, specs, forces, trusted=None) -> np.ndarray:
    """Joint torques [N·m | N] the human applies through the cuffs: τ = Σ_cuff J_cuffᵀ F_cuff with
    the cuff frames' linear LOCAL_WORLD_ALIGNED Jacobians (joint1 … joint9 order); untrusted
    sensors (``trusted`` False) contribute nothing. One kinematics pass for every cuff."""
    forces = _vector('sensor forces [N]', forces, len(specs))
    trusted = np.ones(len(specs), dtype=bool) if trusted is None else np.asarray(trusted, dtype=bool)
    kin = model.frame_kinematics(q, sorted({s.cuff for s in specs}))
    torque = np.zeros(model.n)
    for s, f, use in zip(specs, forces, trusted):
        if use:
            pose, J = kin[s.cuff]
            torque += J[:3].T @ (f * (pose[:3, :3] @ np.asarray(s.direction)))
    return torque


def ideal_raw(model: ExoModel, q, specs, cuff_force: dict[str, np.ndarray], tare=None) -> np.ndarray:
    """Raw bridge signals [V] that ideal sensors output for world forces ``cuff_force`` [N] at the
    cuffs (keyed by cuff frame), plus the constant force ``tare`` [N] each sensor reads at rest
    (default none): the simulator's strain-gauge model. Clipped to the amplifier rails."""
    unknown = sorted(set(cuff_force) - {s.cuff for s in specs})
    if unknown:
        raise InvalidInput('cuff frame', unknown[0], f'no sensor there (cuffs: {", ".join(CUFF_FRAMES)})')
    vectors = {c: _vector(f'force at {c} [N]', F, 3) for c, F in cuff_force.items()}
    tare = np.zeros(len(specs)) if tare is None else _vector('tare forces [N]', tare, len(specs))
    poses = model.frame_poses(q, sorted(vectors))
    measured = np.array([
        (poses[s.cuff][:3, :3] @ np.asarray(s.direction)) @ vectors[s.cuff] if s.cuff in vectors else 0.0
        for s in specs])
    return force_to_raw(specs, measured + tare)
