"""Inertia of simple solids: textbook values, parallel-axis combination, physical validity."""
import numpy as np
import pytest

from rehab_robot.core import inertia as rb
from rehab_robot.core.errors import InvalidInput


def test_cylinder_along_z_has_the_textbook_moments():
    p = rb.cylinder(2.0, 0.1, 0.0, (0, 0, 0), (0, 0, 0.6))
    np.testing.assert_allclose(p.com, (0, 0, 0.3))
    np.testing.assert_allclose(np.diag(p.inertia), [2 * (3 * 0.01 + 0.36) / 12] * 2 + [2 * 0.01 / 2])


def test_cylinder_inertia_rotates_with_its_axis():
    along_z = rb.cylinder(1.0, 0.05, 0.0, (0, 0, 0), (0, 0, 0.4)).inertia
    d = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    tilted = rb.cylinder(1.0, 0.05, 0.0, (0, 0, 0), 0.4 * d).inertia
    np.testing.assert_allclose(np.sort(np.linalg.eigvalsh(tilted)), np.sort(np.linalg.eigvalsh(along_z)))
    np.testing.assert_allclose(tilted @ d, along_z[2, 2] * d, atol=1e-15)   # d is the axial direction


def test_combine_applies_the_parallel_axis_theorem():
    a = rb.box(1.0, (0.1, 0.1, 0.1), (0.5, 0, 0))
    b = rb.box(1.0, (0.1, 0.1, 0.1), (-0.5, 0, 0))
    body = rb.combine([a, b])
    assert body.mass == 2.0
    np.testing.assert_allclose(body.com, (0, 0, 0), atol=1e-15)
    own = 1.0 / 12 * 0.02
    np.testing.assert_allclose(np.diag(body.inertia), [2 * own, 2 * own + 0.5, 2 * own + 0.5])


def test_is_physical_rejects_violations():
    assert rb.is_physical(np.diag([1.0, 1.0, 1.5]))
    assert not rb.is_physical(np.diag([1.0, 1.0, 2.5]))      # triangle inequality
    assert not rb.is_physical(np.diag([1.0, -1.0, 1.0]))     # not positive definite
    assert not rb.is_physical(np.array([[1, 0.5, 0], [0, 1, 0], [0, 0, 1.0]]))   # not symmetric
    assert not rb.is_physical(np.diag([np.nan, 1.0, 1.0]))


@pytest.mark.parametrize('mass', [0.0, -1.0, np.nan])
def test_non_positive_mass_raises(mass):
    with pytest.raises(InvalidInput):
        rb.cylinder(mass, 0.1, 0.1, (0, 0, 0))
    with pytest.raises(InvalidInput):
        rb.box(mass, (0.1, 0.1, 0.1), (0, 0, 0))
