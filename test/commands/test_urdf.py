"""`rehab-robot urdf`: stdout / --out, patient fit, clear errors."""
import xml.etree.ElementTree as ET

from rehab_robot import cli, config


def _d6_a7(urdf: str) -> tuple[float, float]:
    root = ET.fromstring(urdf)
    origins = {j.get('name'): j.find('origin').get('xyz') for j in root.iter('joint')}
    return float(origins['dh6_joint'].split()[2]), float(origins['dh7_joint'].split()[1])


def test_default_writes_the_committed_exo9_to_stdout(capsys):
    assert cli.main(['urdf']) == 0
    assert capsys.readouterr().out == config.urdf_path('exo9.urdf').read_text()


def test_patient_file_sets_d6_and_a7(tmp_path):
    patient = tmp_path / 'p.yaml'
    patient.write_text('upper_arm_length: 0.28\nforearm_length: 0.25\n')
    out = tmp_path / 'exo.urdf'
    assert cli.main(['urdf', '--patient', str(patient), '--out', str(out)]) == 0
    d6, a7 = _d6_a7(out.read_text())
    assert abs(d6 - 0.30) < 1e-15 and a7 == 0.25


def test_arm2_to_file(tmp_path):
    out = tmp_path / 'arm2.urdf'
    assert cli.main(['urdf', '--robot', 'arm2', '--out', str(out)]) == 0
    assert ET.fromstring(out.read_text()).get('name') == 'arm2'


def test_patient_the_robot_cannot_fit_is_a_clear_error(tmp_path, capsys):
    patient = tmp_path / 'p.yaml'
    patient.write_text('upper_arm_length: 0.39\n')
    assert cli.main(['urdf', '--patient', str(patient)]) == 2
    assert 'upper_arm_length' in capsys.readouterr().err


def test_patient_option_is_refused_for_arm2(tmp_path, capsys):
    assert cli.main(['urdf', '--robot', 'arm2', '--patient', str(tmp_path / 'p.yaml')]) == 2
    assert 'exo9 only' in capsys.readouterr().err
