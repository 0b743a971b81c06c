"""Tests of HSMMRegressor: its HMM against hmmlearn, its duration model, and
the conventions of the other baselines on time inputs."""

import itertools
import pickle
import sys
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.special import logsumexp
from scipy.stats import multivariate_normal
from sklearn.base import clone
from sklearn.exceptions import ConvergenceWarning, NotFittedError

from t2fmp_sklearn.baselines import GMRRegressor, HSMMRegressor
from t2fmp_sklearn.baselines._hsmm import duration_forward, smoothed_activations
from t2fmp_sklearn.datasets import make_letter_demos, make_retimed_demos
from t2fmp_sklearn.metrics import (
    demonstration_mean,
    refinement_test,
    shape_error,
    trajectory_error,
)

hmm = pytest.importorskip("hmmlearn.hmm")


@pytest.fixture(scope="module")
def letter():
    """Six demonstrations of G on a 200-point grid (t = 0 ... 1.99)."""
    return make_letter_demos("G", n_demos=6, random_state=0)


@pytest.fixture(scope="module")
def hsmm(letter):
    return HSMMRegressor().fit(*letter)


def _extent(y):
    return float(np.max(np.ptp(y, axis=0)))


def _sequences(X, y, groups):
    """The joint data and the lengths of the demonstrations, each in time order."""
    order = np.lexsort((X[:, 0], groups))
    data = np.column_stack([X, y])[order]
    return data, np.unique(groups[order], return_counts=True)[1]


def _reference_log_likelihood(data, lengths, startprob, transmat, means, covs):
    """Sum over the sequences of the HMM forward recursion, written plainly."""
    total = 0.0
    for sequence in np.split(data, np.cumsum(lengths)[:-1]):
        log_b = np.column_stack(
            [
                multivariate_normal(m, c).logpdf(sequence)
                for m, c in zip(means, covs, strict=True)
            ]
        )
        with np.errstate(divide="ignore"):
            log_a, log_alpha = np.log(transmat), np.log(startprob) + log_b[0]
        for row in log_b[1:]:
            log_alpha = logsumexp(log_alpha[:, None] + log_a, axis=0) + row
        total += logsumexp(log_alpha)
    return total


def test_log_likelihood_is_hmmlearns_on_the_same_parameters(letter, hsmm):
    X, y, groups = letter
    data, lengths = _sequences(X, y, groups)
    parameters = (
        hsmm.hmm_.startprob_,
        hsmm.hmm_.transmat_,
        hsmm.means_,
        hsmm.covariances_,
    )
    reference = _reference_log_likelihood(data, lengths, *parameters)
    assert_allclose(hsmm.log_likelihood_, reference, rtol=1e-10)
    # hmmlearn's own forward pass, given the parameters in the units of the data.
    raw = hmm.GaussianHMM(len(hsmm.means_), covariance_type="full", init_params="")
    raw.startprob_, raw.transmat_, raw.means_, raw.covars_ = parameters
    assert_allclose(raw.score(data, lengths), reference, rtol=1e-10)
    # The demonstrations are separate sequences: one sequence scores otherwise.
    assert abs(raw.score(data) - reference) > 1.0


def test_left_to_right_chain_and_em_never_decreases(hsmm):
    transmat = hsmm.hmm_.transmat_
    assert_allclose(transmat, np.triu(np.tril(transmat, 1)), atol=0)
    assert_allclose(hsmm.hmm_.startprob_, np.eye(hsmm.n_states)[0])
    history = np.asarray(hsmm.hmm_.monitor_.history)
    assert np.all(np.diff(history) >= -1e-9 * np.abs(history[1:]))
    assert hsmm.converged_ and hsmm.n_iter_ == len(history)


def _segmented_demos(lengths, levels, rng):
    """Piecewise-constant outputs at ``levels``, one segment per state."""
    X, y, groups = [], [], []
    for h, segment_lengths in enumerate(lengths):
        values = np.repeat(levels, segment_lengths)
        values = values + 0.01 * rng.normal(size=values.size)
        X.append(0.01 * np.arange(values.size))
        y.append(values)
        groups.append(np.full(values.size, h))
    return np.concatenate(X)[:, None], np.concatenate(y), np.concatenate(groups)


def test_durations_are_the_state_occupancies():
    rng = np.random.default_rng(0)
    true_means, true_stds = np.array([20.0, 35.0, 25.0]), np.array([2.0, 4.0, 3.0])
    lengths = np.rint(rng.normal(true_means, true_stds, size=(12, 3))).astype(int)
    X, y, groups = _segmented_demos(lengths, np.array([0.0, 5.0, 10.0]), rng)
    model = HSMMRegressor(3, min_duration_std=0.0).fit(X, y, groups)
    assert_allclose(model.duration_means_, lengths.mean(axis=0), atol=0.05)
    assert_allclose(model.duration_stds_, lengths.std(axis=0), atol=0.05)
    # The floor is a fraction of the mean duration.
    floored = HSMMRegressor(3, min_duration_std=0.5).fit(X, y, groups)
    assert_allclose(floored.duration_stds_, 0.5 * floored.duration_means_)
    # The time step is the sampling interval; the reproduction follows the
    # mean durations: the switch to the last level comes near their sum.
    assert_allclose(model.time_step_, 0.01)
    switch = 0.01 * lengths.mean(axis=0)[:2].sum()
    assert (
        model.predict([[switch - 0.05]])[0] < 6.0 < model.predict([[switch + 0.05]])[0]
    )


def test_forward_variable_is_the_enumeration_of_the_durations():
    rng = np.random.default_rng(1)
    pmf = rng.uniform(size=(3, 4))
    pmf /= pmf.sum(axis=1, keepdims=True)
    transitions = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    n_steps = 14
    activations = duration_forward(np.eye(3)[0], transitions, pmf, n_steps)
    # Every pair of durations of the first two states; the last state follows.
    expected = np.zeros((n_steps, 3))
    for d1, d2 in itertools.product(range(1, 5), repeat=2):
        state = np.repeat([0, 1, 2], [d1, d2, n_steps])[:n_steps]
        expected[np.arange(n_steps), state] += pmf[0, d1 - 1] * pmf[1, d2 - 1]
    assert_allclose(activations, expected, atol=1e-14)


def test_smoothed_activations_are_weights_with_their_derivatives():
    rng = np.random.default_rng(2)
    activations = rng.dirichlet(np.ones(4), size=30)
    u = np.linspace(-20.0, 50.0, 701) + 1e-3
    h, dh, d2h = smoothed_activations(u, activations, 1.5, order=2)
    assert np.all(h >= 0) and np.all(h <= 1)
    assert_allclose(h.sum(axis=1), 1.0, atol=1e-12)
    assert_allclose(h[0], activations[0])
    assert_allclose(h[-1], activations[-1])
    step = 1e-5
    plus, minus = (
        smoothed_activations(u + s, activations, 1.5, 1) for s in (step, -step)
    )
    assert_allclose(dh, (plus[0] - minus[0]) / (2 * step), atol=1e-7)
    assert_allclose(d2h, (plus[1] - minus[1]) / (2 * step), atol=1e-6)


def test_groups_are_honoured(letter, hsmm):
    X, y, groups = letter
    assert hsmm.n_demonstrations_ == 6
    # Durations in samples of one demonstration (200 each), not of the stack.
    assert abs(hsmm.duration_means_.sum() - 200.0) < 1.0
    assert_allclose(hsmm.time_step_, X[1, 0] - X[0, 0])
    order = np.random.default_rng(0).permutation(X.shape[0])
    shuffled = HSMMRegressor().fit(X[order], y[order], groups[order])
    assert_allclose(shuffled.predict(X[:200]), hsmm.predict(X[:200]), atol=1e-8)


def test_units_and_offsets_do_not_change_the_result(letter, hsmm):
    X, y, groups = letter
    time_scale, time_offset = 5.0, -3.0
    scale, offset = np.array([100.0, 0.01]), np.array([-50.0, 7.0])
    moved = HSMMRegressor().fit(
        time_scale * X + time_offset, scale * y + offset, groups
    )
    mean, std = hsmm.predict(X[:200], return_std=True)
    moved_mean, moved_std = moved.predict(time_scale * X[:200] + time_offset, True)
    assert_allclose((moved_mean - offset) / scale, mean, rtol=1e-6, atol=1e-6)
    assert_allclose(moved_std, scale * std, rtol=1e-6)
    assert_allclose(moved.duration_means_, hsmm.duration_means_, rtol=1e-6)


def test_reproduction_is_as_close_as_gmr(letter, hsmm):
    X, y, groups = letter
    gmr = GMRRegressor(8, random_state=0).fit(X, y)
    reference = trajectory_error(y, gmr.predict(X[:200]), groups=groups)
    assert trajectory_error(y, hsmm.predict(X[:200]), groups=groups) <= 1.2 * reference


def test_reproduction_is_c2(hsmm):
    result = refinement_test(hsmm.predict, 0.0, 1.99, n_points=1000, factor=4)
    assert 3.5 < result.velocity_ratio < 4.5
    assert 3.5 < result.acceleration_ratio < 4.5


def test_derivatives_match_finite_differences(hsmm):
    t = np.array([[0.013], [0.41], [1.27], [1.98], [2.5]])
    value, velocity, acceleration = hsmm.predict_derivatives(t)
    assert_allclose(value, hsmm.predict(t), rtol=1e-12)
    h = 1e-5
    step = (hsmm.predict(t + h) - hsmm.predict(t - h)) / (2 * h)
    assert_allclose(velocity[:, :, 0], step, rtol=1e-5, atol=1e-5 * np.abs(step).max())
    curvature = (
        hsmm.predict_derivatives(t + h, 1)[1] - hsmm.predict_derivatives(t - h, 1)[1]
    )
    curvature = curvature[:, :, 0] / (2 * h)
    assert_allclose(
        acceleration[:, :, 0, 0], curvature, atol=1e-4 * np.abs(curvature).max()
    )


def test_std_is_finite_and_positive_everywhere(letter, hsmm):
    X, y, groups = letter
    t = np.concatenate([X[:200, 0], [-1e300, -1e6, -5.0, 9.0, 1e6, 1e300]])[:, None]
    mean, std = hsmm.predict(t, return_std=True)
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(std))
    assert np.all(std > 0)
    # A constant output still has a positive spread.
    flat = HSMMRegressor(4).fit(X, np.full(len(X), 2.0), groups)
    flat_mean, flat_std = flat.predict(X[:200], return_std=True)
    assert_allclose(flat_mean, 2.0, atol=1e-9)
    assert np.all(flat_std > 0)


def test_timing_variability_is_learnt_by_the_durations():
    """Constant-speed demonstrations of 140-320 samples: the HSMM keeps the shape
    that raw-time GMR blurs."""
    X, y, groups = make_retimed_demos("C", 8, speed_variation=0.0, random_state=0)
    _, sync, sync_groups = make_letter_demos("C", 8, random_state=0)
    path = demonstration_mean(sync, sync_groups)
    t = np.linspace(X.min(), X.max(), 400)[:, None]
    hsmm_error = shape_error(HSMMRegressor().fit(X, y, groups).predict(t), path)
    gmr_error = shape_error(GMRRegressor(8, random_state=0).fit(X, y).predict(t), path)
    assert hsmm_error < 0.8 * gmr_error


def test_estimator_conventions_on_time_inputs(letter, hsmm):
    """What the generic checks test, on one time column (they use several)."""
    X, y, groups = letter
    with pytest.raises(NotFittedError):
        HSMMRegressor().predict(X[:5])
    assert hsmm.n_features_in_ == 1
    prediction = hsmm.predict(X[:200])
    assert_allclose(clone(hsmm).fit(X, y, groups).predict(X[:200]), prediction)
    restored = pickle.loads(pickle.dumps(hsmm))
    assert_allclose(restored.predict(X[:200]), prediction)
    assert_allclose(hsmm.predict(X[10:20]), prediction[10:20], atol=1e-12)
    assert_allclose(hsmm.predict(X[:200].tolist()), prediction)
    single = HSMMRegressor(4).fit(X, y[:, 0], groups)
    assert single.predict(X[:3]).shape == (3,)
    assert single.predict_derivatives(X[:3])[2].shape == (3, 1, 1, 1)
    # Without groups, one demonstration; short ones and more states than
    # samples still give finite predictions.
    assert HSMMRegressor(3).fit(X[:200], y[:200]).n_demonstrations_ == 1
    tiny = HSMMRegressor(8).fit(X[:5], y[:5])
    assert np.all(np.isfinite(tiny.predict(X[:200], return_std=True)))


def test_no_convergence_is_reported(letter):
    with pytest.warns(ConvergenceWarning, match="did not converge"):
        model = HSMMRegressor(max_iter=1).fit(*letter)
    assert not model.converged_ and model.n_iter_ == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error", ConvergenceWarning)
        HSMMRegressor(max_iter=200).fit(*letter)


def test_bad_inputs_are_refused_with_clear_errors(letter, hsmm):
    X, y, groups = letter
    with pytest.raises(ValueError, match="one column"):
        HSMMRegressor().fit(np.hstack([X, X]), y, groups)
    bad = X.copy()
    bad[3, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        HSMMRegressor().fit(bad, y, groups)
    with pytest.raises(ValueError, match="groups"):
        HSMMRegressor().fit(X, y, groups[:-1])
    with pytest.raises(ValueError, match="n_states"):
        HSMMRegressor(0).fit(X, y, groups)
    with pytest.raises(ValueError, match="reg_covar"):
        HSMMRegressor(reg_covar=0.0).fit(X, y, groups)
    with pytest.raises(ValueError, match="features"):
        hsmm.predict(np.hstack([X, X]))
    with pytest.raises(ValueError, match="infinity"):
        hsmm.predict([[np.inf]])


def test_missing_package_names_the_extra(letter, monkeypatch):
    monkeypatch.setitem(sys.modules, "hmmlearn", None)
    monkeypatch.setitem(sys.modules, "hmmlearn.hmm", None)
    with pytest.raises(ImportError, match=r"t2fmp-sklearn\[baselines\]"):
        HSMMRegressor().fit(*letter)
