"""Per-movement trigger (eq. 22): all channels of the set above threshold, hysteresis, min on/off."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from rehab_robot.core.emg_trigger import EmgMuscleMap, Movement, MovementTrigger, TriggerConfig
from rehab_robot.core.errors import ConfigurationError, InvalidInput

FS = 2000.0
MAP = EmgMuscleMap(channels=('a', 'b', 'c'),
                   movements=(Movement(name='single', channels=('a',)),
                              Movement(name='pair', channels=('b', 'c'))))
THRESHOLDS = np.array([10.0, 20.0, 5.0])
CFG = TriggerConfig(off_fraction=0.8, min_on_time=0.01, min_off_time=0.005)   # 20 and 10 samples


def make(config=CFG):
    trig = MovementTrigger(MAP, config, FS)
    trig.set_thresholds(THRESHOLDS)
    return trig


def run(trig, envelope, blocked=None, sizes=None):
    blocked = np.zeros((len(envelope), 2), bool) if blocked is None else blocked
    sizes = sizes or [len(envelope)]
    cuts = np.cumsum([0] + sizes)
    return np.concatenate([trig.process(envelope[a:b], blocked[a:b]) for a, b in zip(cuts[:-1], cuts[1:])])


def reference(envelope, blocked, thresholds, members, off_fraction, min_on, min_off):
    """A plain per-sample reading of the rules, for comparison."""
    n, n_mov = len(envelope), len(members)
    out = np.zeros((n, n_mov), bool)
    for m, chans in enumerate(members):
        state, since = False, min_off
        for i in range(n):
            ratios = [envelope[i, c] / thresholds[c] for c in chans]
            if state and (blocked[i, m] or (since >= min_on and min(ratios) <= off_fraction)):
                state, since = False, 0
            elif not state and not blocked[i, m] and since >= min_off and min(ratios) > 1.0:
                state, since = True, 0
            out[i, m] = state
            since += 1
    return out


def levels(*rows):
    """Envelope rows (a, b, c) [µV], each held for the given number of samples: (count, a, b, c)."""
    return np.concatenate([np.tile([a, b, c], (k, 1)) for k, a, b, c in rows]).astype(float)


def test_movement_needs_every_channel_of_its_set_above_threshold():
    env = levels((50, 0, 30, 1), (50, 0, 1, 6), (50, 0, 30, 6))   # b only, c only, both
    out = run(make(), env)
    assert not out[:100, 1].any()
    assert out[100:, 1].all()
    assert not out[:, 0].any()


def test_hysteresis_holds_between_off_fraction_and_threshold():
    env = levels((30, 15, 0, 0), (100, 9, 0, 0), (50, 7, 0, 0))     # on, 0.9·T, 0.7·T
    out = run(make(), env)[:, 0]
    assert out[:130].all()
    assert not out[130:].any()


def test_short_spike_is_held_for_the_minimum_on_time():
    env = levels((10, 0, 0, 0), (1, 50, 0, 0), (100, 0, 0, 0))
    out = run(make(), env)[:, 0]
    assert out.sum() == 20 and out[10:30].all()


def test_minimum_off_time_before_triggering_again():
    env = levels((25, 15, 0, 0), (3, 0, 0, 0), (40, 15, 0, 0))
    out = run(make(), env)[:, 0]
    assert out[:25].all() and not out[25:35].any() and out[35:].all()


def test_blocked_movement_turns_off_at_once_and_stays_off():
    env = levels((200, 15, 0, 0))
    blocked = np.zeros((200, 2), bool)
    blocked[5:100, 0] = True          # during the minimum on-time of the first onset
    out = run(make(), env, blocked)[:, 0]
    assert out[:5].all() and not out[5:100].any() and out[100:].all()


def test_nothing_triggers_before_thresholds_are_set():
    trig = MovementTrigger(MAP, CFG, FS)
    assert not run(trig, levels((50, 1e4, 1e4, 1e4))).any()
    trig.set_thresholds(THRESHOLDS)
    trig.set_thresholds(None)
    assert not run(trig, levels((50, 1e4, 1e4, 1e4))).any()


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1),
       sizes=st.lists(st.integers(min_value=0, max_value=90), min_size=1, max_size=15))
def test_matches_per_sample_rules_for_any_block_split(seed, sizes):
    rng = np.random.default_rng(seed)
    n = sum(sizes)
    # Envelopes that wander across the thresholds and the hysteresis band, with fault blocks.
    env = THRESHOLDS * np.exp(np.cumsum(rng.normal(0, 0.15, (n, 3)), axis=0) + rng.normal(0, 0.2, 3))
    blocked = np.repeat(rng.random((n // 25 + 1, 2)) < 0.15, 25, axis=0)[:n]
    got = run(make(), env, blocked, sizes)
    expected = reference(env, blocked, THRESHOLDS, [[0], [1, 2]], 0.8, 20, 10)
    assert np.array_equal(got, expected)


@pytest.mark.parametrize('bad', [[1.0, 2.0], [1.0, 0.0, 2.0], [1.0, float('nan'), 2.0], [1.0, -3.0, 2.0],
                                 [1.0, float('inf'), 2.0]])
def test_bad_thresholds_are_refused(bad):
    with pytest.raises(InvalidInput):
        MovementTrigger(MAP, CFG, FS).set_thresholds(bad)


def test_muscle_map_refuses_unknown_or_duplicate_names():
    with pytest.raises(ConfigurationError, match='unknown channel'):
        EmgMuscleMap(channels=('a',), movements=(Movement(name='m', channels=('z',)),))
    with pytest.raises(ConfigurationError):
        EmgMuscleMap(channels=('a', 'a'), movements=())
    with pytest.raises(ConfigurationError):
        EmgMuscleMap(channels=('a',), movements=(Movement(name='m', channels=('a',)),
                                                 Movement(name='m', channels=('a',))))


@pytest.mark.parametrize('kwargs', [{'off_fraction': 0.0}, {'off_fraction': 1.5}, {'off_fraction': float('nan')},
                                    {'min_on_time': -1.0}, {'min_off_time': float('nan')}])
def test_bad_trigger_configuration_is_refused(kwargs):
    with pytest.raises(ConfigurationError):
        TriggerConfig(**kwargs)
