"""Analytic derivatives of the baselines, and their fit-time validation of groups."""

import numpy as np
import pytest

from t2fmp_sklearn.baselines import GMRRegressor, KMPRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.metrics import refinement_test


@pytest.fixture(scope="module")
def letter():
    X, y, groups = make_letter_demos("G", n_demos=6, random_state=0)
    return X, y, groups


def _central(predict, Q, h=1e-5):
    columns = []
    for i in range(Q.shape[1]):
        e = np.zeros(Q.shape[1])
        e[i] = h
        columns.append((predict(Q + e) - predict(Q - e)) / (2 * h))
    return np.stack(columns, axis=-1)


@pytest.mark.parametrize("Estimator", [GMRRegressor, KMPRegressor])
@pytest.mark.parametrize("n_inputs", [1, 2])
def test_derivatives_match_finite_differences(letter, Estimator, n_inputs):
    X, y, _ = letter
    if n_inputs == 2:
        X = np.c_[X, np.cos(X[:, 0])]
    model = Estimator(6, random_state=0).fit(X, y)
    Q = X[::37] + 1e-3
    Y, dY, d2Y = model.predict_derivatives(Q)
    np.testing.assert_allclose(Y, model.predict(Q), rtol=1e-12, atol=1e-12)
    first = _central(model.predict, Q)
    np.testing.assert_allclose(dY, first, atol=1e-5 * np.abs(first).max())
    second = _central(lambda q: model.predict_derivatives(q, order=1)[1], Q)
    np.testing.assert_allclose(d2Y, second, atol=1e-4 * np.abs(second).max())
    np.testing.assert_allclose(d2Y, np.swapaxes(d2Y, 2, 3), atol=1e-9)


@pytest.mark.parametrize("Estimator", [GMRRegressor, KMPRegressor])
def test_single_output_keeps_the_output_axis(Estimator):
    t = np.linspace(0, 1, 80)[:, None]
    model = Estimator(3, random_state=0).fit(t, np.sin(3 * t[:, 0]))
    Y, dY = model.predict_derivatives(t[:4], order=1)
    assert Y.shape == (4, 1) and dY.shape == (4, 1, 1)
    with pytest.raises(ValueError, match="order must be 0, 1 or 2"):
        model.predict_derivatives(t, order=-1)


@pytest.mark.parametrize("Estimator", [GMRRegressor, KMPRegressor])
def test_reproduction_is_c2(letter, Estimator):
    X, y, _ = letter
    model = Estimator(8, random_state=0).fit(X, y)
    result = refinement_test(model.predict, X.min(), X.max(), n_points=1000)
    assert result.velocity_ratio > 3.5 and result.acceleration_ratio > 3.5


@pytest.mark.parametrize("Estimator", [GMRRegressor, KMPRegressor])
def test_groups_of_the_wrong_length_are_refused(letter, Estimator):
    X, y, groups = letter
    with pytest.raises(ValueError, match=r"groups must have shape"):
        Estimator(4, random_state=0).fit(X, y, groups=groups[:-1])
    Estimator(4, random_state=0).fit(X, y, groups=groups)  # the right length is fine
