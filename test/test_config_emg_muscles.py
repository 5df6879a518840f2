"""config/emg_muscles.yaml and load_emg_muscles(): the 8 channels and the movement → muscles map."""
import pytest

from rehab_robot.config import load_emg_muscles
from rehab_robot.core.errors import ConfigurationError


def test_default_map_has_eight_upper_limb_channels_and_anatomical_sets():
    m = load_emg_muscles()
    assert m.channels == ('deltoid_anterior', 'deltoid_middle', 'deltoid_posterior', 'biceps', 'triceps',
                          'pectoralis_major', 'latissimus_dorsi', 'brachioradialis')
    sets = {mov.name: set(mov.channels) for mov in m.movements}
    assert 'deltoid_anterior' in sets['shoulder_flexion']
    assert sets['shoulder_abduction'] == {'deltoid_middle'}
    assert sets['shoulder_extension'] == {'deltoid_posterior', 'latissimus_dorsi'}
    assert sets['elbow_flexion'] == {'biceps', 'brachioradialis'}
    assert sets['elbow_extension'] == {'triceps'}
    assert sets['horizontal_adduction'] == {'pectoralis_major', 'deltoid_anterior'}
    # Antagonists never share a set, and every movement is told apart by its set.
    assert not sets['elbow_flexion'] & sets['elbow_extension']
    assert not sets['shoulder_flexion'] & sets['shoulder_extension']
    assert len({frozenset(s) for s in sets.values()}) == len(sets)
    assert set().union(*sets.values()) == set(m.channels)      # every electrode serves a movement


@pytest.mark.parametrize('text, match', [
    ('channels: [a, b]\nmovements: {m: [a, z]}\n', 'unknown channel'),
    ('channels: [a]\nmovements: {m: [a]}\nextra: 1\n', 'unknown key'),
    ('channels: a\nmovements: {}\n', 'list of channel names'),
    ('channels: [a]\nmovements: {m: a}\n', 'list of channel names'),
    ('channels: [a]\nmovements: [a]\n', 'movement names'),
    ('channels: [a, a]\n', 'unique'),
])
def test_bad_muscle_map_file_is_refused(tmp_path, text, match):
    path = tmp_path / 'emg.yaml'
    path.write_text(text)
    with pytest.raises(ConfigurationError, match=match):
        load_emg_muscles(path)
