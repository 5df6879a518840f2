"""Reading configuration files into typed records (rehab_robot/config.py)."""
import pytest

from rehab_robot.config import geometry_for_patient, load_geometry, load_patient
from rehab_robot.core.errors import ConfigurationError
from rehab_robot.core.patient_profile import PatientProfile


def test_default_files_load():
    geometry = load_geometry()
    patient = load_patient()
    assert geometry.d6 >= patient.upper_arm_length  # the paper's preference: robot upper arm longer


def test_unknown_key_is_named(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text('upper_arm_lenght: 0.3\n')
    with pytest.raises(ConfigurationError, match='upper_arm_lenght'):
        load_patient(path)


def test_invalid_yaml_is_reported_with_the_file(tmp_path):
    path = tmp_path / 'bad.yaml'
    path.write_text('a2: [0.1\n')
    with pytest.raises(ConfigurationError, match='not valid YAML'):
        load_geometry(path)


def test_missing_file_is_reported(tmp_path):
    with pytest.raises(ConfigurationError, match='cannot read'):
        load_patient(tmp_path / 'nope.yaml')


def test_out_of_range_patient_value_names_the_field(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text('forearm_length: .nan\n')
    with pytest.raises(ConfigurationError, match='forearm_length'):
        load_patient(path)


def test_robot_is_adjusted_to_the_patient():
    g = geometry_for_patient(PatientProfile(upper_arm_length=0.28, forearm_length=0.25))
    assert g.d6 == pytest.approx(0.30) and g.a7 == pytest.approx(0.25)


def test_patient_the_robot_cannot_fit_is_refused():
    with pytest.raises(ConfigurationError, match='forearm_length'):
        geometry_for_patient(PatientProfile(forearm_length=0.32))
    with pytest.raises(ConfigurationError, match='upper_arm_length'):
        geometry_for_patient(PatientProfile(upper_arm_length=0.36))
