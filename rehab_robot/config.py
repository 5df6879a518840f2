"""Reading configuration files into the core's typed records (the core itself never reads files)."""
from __future__ import annotations

import os
from pathlib import Path

import yaml

from .core.dh import ExoGeometry
from .core.errors import ConfigurationError
from .core.patient_profile import PatientProfile


def package_share() -> Path:
    """The directory holding config/ and urdf/: the source tree, or share/rehab_robot when installed."""
    here = Path(__file__).resolve().parent.parent
    if (here / 'config').is_dir() and (here / 'urdf').is_dir():
        return here
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory('rehab_robot'))
    except Exception as exc:  # noqa: BLE001 - any failure means: not found
        raise FileNotFoundError('cannot find rehab_robot config/ and urdf/ '
                                f'(source tree or ament index): {exc}') from exc


def config_path(name: str) -> Path:
    """Path of a file in config/."""
    return package_share() / 'config' / name


def urdf_path(name: str = 'exo9.urdf') -> Path:
    """Path of a file in urdf/."""
    return package_share() / 'urdf' / name


def _load_mapping(path: os.PathLike | str) -> dict:
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ConfigurationError(str(path), None, f'cannot read: {exc.strerror}') from exc
    except yaml.YAMLError as exc:
        raise ConfigurationError(str(path), None, f'not valid YAML: {exc}') from exc
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigurationError(str(path), type(data).__name__, 'must be a mapping of keys to values')
    return data


def _build(cls, data: dict, source: str):
    import dataclasses
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ConfigurationError(f'{source}: {unknown[0]}', data[unknown[0]],
                                 f'unknown key (known: {", ".join(sorted(known))})')
    kwargs = {k: (tuple(v) if isinstance(v, list) else v) for k, v in data.items()}
    try:
        return cls(**kwargs)
    except TypeError as exc:
        raise ConfigurationError(source, data, str(exc)) from exc


def load_geometry(path: os.PathLike | str | None = None, **overrides) -> ExoGeometry:
    """ExoGeometry from a YAML file (default config/exo9_geometry.yaml), with keyword overrides."""
    path = path or config_path('exo9_geometry.yaml')
    data = _load_mapping(path)
    data.update(overrides)
    return _build(ExoGeometry, data, str(path))


def load_patient(path: os.PathLike | str | None = None) -> PatientProfile:
    """PatientProfile from a YAML file (default config/patient_default.yaml)."""
    path = path or config_path('patient_default.yaml')
    return _build(PatientProfile, _load_mapping(path), str(path))


def geometry_for_patient(patient: PatientProfile, base: ExoGeometry | None = None) -> ExoGeometry:
    """The robot adjusted to a patient: forearm a7 equal to theirs, upper arm d6 2 cm longer.

    The paper prefers a robot upper arm longer than the human's (§III); both are clamped to the
    mechanism's adjustment range (26-34 cm, 24-30 cm), so lengths outside it raise.
    """
    import dataclasses
    from .core.dh import FOREARM_RANGE, UPPER_ARM_RANGE
    base = base or load_geometry()
    d6 = min(max(patient.upper_arm_length + 0.02, UPPER_ARM_RANGE[0]), UPPER_ARM_RANGE[1])
    if patient.upper_arm_length > d6 + 1e-12:
        raise ConfigurationError('upper_arm_length', patient.upper_arm_length,
                                 f'longer than the robot upper arm can be set ({UPPER_ARM_RANGE[1]} m)')
    a7 = patient.forearm_length
    if not FOREARM_RANGE[0] <= a7 <= FOREARM_RANGE[1]:
        raise ConfigurationError('forearm_length', a7,
                                 f'the robot forearm adjusts only within {FOREARM_RANGE} m')
    return dataclasses.replace(base, d6=d6, a7=a7)


def load_emg_muscles(path: os.PathLike | str | None = None):
    """EmgMuscleMap (channel order and movement → muscles) from YAML (default config/emg_muscles.yaml).

    The file holds ``channels`` (a list of names, the amplifier's column order) and ``movements``
    (a mapping movement name → list of channel names that must all be active, paper eq. 22).
    """
    from .core.emg_trigger import EmgMuscleMap, Movement
    path = path or config_path('emg_muscles.yaml')
    data = _load_mapping(path)
    unknown = sorted(set(data) - {'channels', 'movements'})
    if unknown:
        raise ConfigurationError(f'{path}: {unknown[0]}', data[unknown[0]], 'unknown key (known: channels, movements)')
    channels = data.get('channels')
    movements = data.get('movements') or {}
    if not isinstance(channels, list) or not all(isinstance(c, str) for c in channels):
        raise ConfigurationError(f'{path}: channels', channels, 'must be a list of channel names')
    if not isinstance(movements, dict):
        raise ConfigurationError(f'{path}: movements', movements, 'must map movement names to channel lists')
    for name, muscles in movements.items():
        if not isinstance(muscles, list) or not all(isinstance(c, str) for c in muscles):
            raise ConfigurationError(f'{path}: movements.{name}', muscles, 'must be a list of channel names')
    return EmgMuscleMap(channels=tuple(channels),
                        movements=tuple(Movement(name=str(n), channels=tuple(m)) for n, m in movements.items()))
