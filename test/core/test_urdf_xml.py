"""URDF XML helpers: exact round-trip numbers, well-formed elements, bad input rejected."""
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from rehab_robot.core import urdf_xml as ux
from rehab_robot.core.errors import InvalidInput


def test_numbers_round_trip_exactly_and_negative_zero_is_normalised():
    for value in (math.pi / 2, 0.1 + 0.2, 1e-17, -3.5):
        assert float(ux.fmt(value)) == value
    assert ux.fmt(-0.0) == '0.0'


def test_joint_element_has_origin_axis_and_limits():
    text = ux.joint('j', 'revolute', 'a', 'b', xyz=(1, 2, 3), rpy=(0.5, 0, -0.25), axis=(0, 0, 1),
                    limit=ux.Limit(lower=-1, upper=1, velocity=2, effort=3))
    el = ET.fromstring(text)
    assert el.get('type') == 'revolute'
    assert el.find('parent').get('link') == 'a' and el.find('child').get('link') == 'b'
    assert [float(v) for v in el.find('origin').get('xyz').split()] == [1, 2, 3]
    assert [float(v) for v in el.find('origin').get('rpy').split()] == [0.5, 0, -0.25]
    assert {k: float(v) for k, v in el.find('limit').attrib.items()} == \
        {'lower': -1, 'upper': 1, 'velocity': 2, 'effort': 3}


def test_link_inertial_is_written_in_full():
    I = np.array([[1.0, 0.1, 0.2], [0.1, 2.0, 0.3], [0.2, 0.3, 3.0]])
    el = ET.fromstring(ux.link('l', ux.Inertial(mass=1.5, com=(0, 0, 0.1), inertia=I)))
    attrs = {k: float(v) for k, v in el.find('inertial/inertia').attrib.items()}
    assert attrs == {'ixx': 1.0, 'ixy': 0.1, 'ixz': 0.2, 'iyy': 2.0, 'iyz': 0.3, 'izz': 3.0}
    assert float(el.find('inertial/mass').get('value')) == 1.5


def test_bad_input_raises():
    with pytest.raises(InvalidInput):
        ux.fmt(float('nan'))
    with pytest.raises(InvalidInput):
        ux.joint('j', 'continuous', 'a', 'b')
    with pytest.raises(InvalidInput):
        ux.joint('j', 'revolute', 'a', 'b')          # no limit
    with pytest.raises(InvalidInput):
        ux.vec((1.0, 2.0))
    with pytest.raises(InvalidInput):
        ux.robot('r', [], comment='a -- b')
