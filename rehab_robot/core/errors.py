"""The error hierarchy of rehab_robot. Every exception carries the offending values as attributes.

Checks are written so that NaN fails them (``not lo <= x <= hi``), never passes them.
Modules define their own specific errors by subclassing one of these bases.
"""
from __future__ import annotations


class RehabRobotError(Exception):
    """Base of every error this package raises on purpose."""


class InvalidInput(RehabRobotError, ValueError):
    """An input value is malformed: non-finite, wrong size, wrong name, out of its domain."""

    def __init__(self, what: str, value: object, why: str):
        self.what = what
        self.value = value
        self.why = why
        super().__init__(f'{what} = {value!r}: {why}')


class ConfigurationError(RehabRobotError, ValueError):
    """A configuration or parameter value is invalid."""

    def __init__(self, name: str, value: object, why: str):
        self.name = name
        self.value = value
        self.why = why
        super().__init__(f'parameter {name} = {value!r}: {why}')


class SafetyLimitExceeded(RehabRobotError):
    """A safety limit was hit (joint position, speed, torque, interaction force)."""

    def __init__(self, joint: str, value: float, limit: object, quantity: str = 'position'):
        self.joint = joint
        self.value = value
        self.limit = limit
        self.quantity = quantity
        super().__init__(f'{joint}: {quantity} {value!r} outside limit {limit!r}')


class UnreachablePose(RehabRobotError):
    """A human arm pose the robot cannot follow (out of reach, singular, outside joint limits)."""

    def __init__(self, reason: str, **values: object):
        self.reason = reason
        self.values = values
        detail = ', '.join(f'{k}={v!r}' for k, v in values.items())
        super().__init__(f'{reason}' + (f' ({detail})' if detail else ''))


def check_finite(what: str, values) -> None:
    """Raise InvalidInput unless every number in ``values`` is finite."""
    import math
    for v in (values if hasattr(values, '__iter__') else (values,)):
        if not math.isfinite(v):
            raise InvalidInput(what, values, 'must be finite (no NaN or infinity)')


def check_range(what: str, value: float, lo: float, hi: float) -> None:
    """Raise InvalidInput unless lo <= value <= hi (NaN fails)."""
    if not lo <= value <= hi:
        raise InvalidInput(what, value, f'must be within [{lo}, {hi}]')
