"""Model FEL (Gomi & Kawato): a learned inverse-dynamics feed-forward that carries over to unseen reaches."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rehab_robot.core import arm2_dynamics as dyn
from rehab_robot.core.arm2_params import Arm2Params
from rehab_robot.core.errors import ConfigurationError
from rehab_robot.core.fel_model import (TRAINING_REACHES, UNSEEN_REACH, ModelFelConfig, evaluate_transfer,
                                        regressor, train)

P = Arm2Params()


@pytest.fixture(scope='module')
def trained():
    return train(P, ModelFelConfig())


def test_regressor_times_true_parameters_is_the_inverse_dynamics():
    rng = np.random.default_rng(0)
    damping = (0.2, 0.1)
    w = np.concatenate([dyn.coefficients(P).as_vector(), damping])
    q, qd, qdd = rng.uniform(-3, 3, (3, 20, 2))
    tau = regressor(q, qd, qdd) @ w
    expected = [dyn.inverse_dynamics(P, *x, damping) for x in zip(q, qd, qdd)]
    np.testing.assert_allclose(tau, expected, atol=1e-12)


def test_unseen_reach_is_not_in_the_training_set():
    assert all((r.start, r.goal, r.duration) != (UNSEEN_REACH.start, UNSEEN_REACH.goal, UNSEEN_REACH.duration)
               for r in TRAINING_REACHES)


def test_learned_model_cuts_the_error_on_an_unseen_reach_by_80_percent(trained):
    weights, _ = trained
    result = evaluate_transfer(P, ModelFelConfig(), weights)
    assert np.all(result.reduction() >= 0.80)


def test_training_error_falls_from_first_to_last_epoch(trained):
    _, errors = trained
    n = len(TRAINING_REACHES)
    assert np.all(errors[-n:].mean(axis=0) < 0.2 * errors[:n].mean(axis=0))


def test_gravity_weights_are_learned_close_to_the_true_values(trained):
    weights, _ = trained
    true = dyn.coefficients(P)
    assert weights[3] == pytest.approx(true.g1, rel=0.05)
    assert weights[4] == pytest.approx(true.g2, rel=0.05)


@pytest.mark.parametrize('field, value', [('eta', 0.0), ('eta', math.nan), ('epochs', 0)])
def test_bad_learning_settings_are_rejected(field, value):
    with pytest.raises(ConfigurationError, match=field):
        ModelFelConfig(**{field: value})
