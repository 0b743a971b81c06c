"""Tests of TrajectoryModulator: Algorithm 2 (Eqs. 20-22), pass-through, smoothness."""

import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.frozen import FrozenEstimator
from sklearn.model_selection import GridSearchCV, KFold
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.fuzzy import (
    PAPER_PARAMETERS,
    OutputBounds,
    SlopeBounds,
    predict_model,
)
from t2fmp_sklearn.metrics import modulation_error, refinement_test, rms_acceleration
from t2fmp_sklearn.primitives import (
    AUTO_THRESHOLD_FRACTION,
    VIA_COEF,
    TrajectoryModulator,
    centre_spacing,
    modulate_model,
    modulation_error_scorer,
    modulation_reference,
    replacements,
)
from t2fmp_sklearn.primitives._via_points import distinct_via_points
from t2fmp_sklearn.utils import check_via_points

N_CLUSTERS = 8
CRISP = [name for name in VIA_COEF if name != "smooth"]


@pytest.fixture(scope="module")
def letter():
    X, y, groups = make_letter_demos("G", n_demos=6, random_state=0)
    return X, y, groups


@pytest.fixture(scope="module")
def fitted(letter):
    """A modulator without via-points: the learned primitive, fitted once."""
    X, y, groups = letter
    primitive = Type2FuzzyRegressor(N_CLUSTERS, random_state=0)
    return TrajectoryModulator(primitive).fit(X, y, groups=groups)


@pytest.fixture(scope="module")
def grid(letter):
    return np.unique(letter[0])[:, None]


def _with(fitted, **params):
    """A new fitted modulator like the shared one, with other parameters (which
    apply from its next modulate)."""
    return fitted.modulate(fitted.via_inputs_, fitted.via_outputs_).set_params(**params)


def _extent(fitted, grid):
    return float(np.max(np.ptp(fitted.predict(grid), axis=0)))


def _via(fitted, times, offsets):
    times = np.asarray(times, dtype=float).reshape(-1, 1)
    return times, fitted.estimator_.predict(times) + np.asarray(offsets)


def _three_via_points(fitted):
    """Via-points at 20 %, 50 % and 80 % of the letter, 2 units off."""
    return _via(fitted, [0.4, 1.0, 1.6], [[2.0, -2.0], [-2.0, 2.0], [2.0, 2.0]])


# ---------------------------------------------------------------------------
# Pass-through, continuity, small change (properties over random via-points)
# ---------------------------------------------------------------------------

# 1, 3 or 10 via-points at distinct times on a 1 ms grid from 20 % of the duration
# before the start to 20 % after the end (the demonstrations span t in [0, 2)), with
# output offsets from the learned trajectory.
via_sets = st.integers(0, 2).flatmap(
    lambda k: st.tuples(
        st.lists(
            st.integers(-400, 2400).map(lambda ms: ms / 1000),
            min_size=[1, 3, 10][k],
            max_size=[1, 3, 10][k],
            unique=True,
        ),
        st.lists(
            st.floats(-3.0, 3.0, allow_nan=False),
            min_size=2 * [1, 3, 10][k],
            max_size=2 * [1, 3, 10][k],
        ),
    )
)


@settings(max_examples=30, deadline=None)
@given(via=via_sets, via_coef=st.sampled_from(VIA_COEF))
def test_passes_through_every_via_point(fitted, grid, via, via_coef):
    times, offsets = via
    via_inputs, via_outputs = _via(fitted, times, np.reshape(offsets, (-1, 2)))
    modulated = _with(fitted, via_coef=via_coef).modulate(via_inputs, via_outputs)
    error = np.abs(modulated.predict(via_inputs) - via_outputs).max()
    assert error <= 1e-6 * _extent(fitted, grid)
    assert np.all(np.isfinite(modulated.predict(np.linspace(-1, 3, 401)[:, None])))


@settings(max_examples=30, deadline=None)
@given(via=via_sets)
def test_continuous_and_smooth_around_via_points(fitted, grid, via):
    times, offsets = via
    via_inputs, via_outputs = _via(fitted, times, np.reshape(offsets, (-1, 2)))
    modulated = fitted.modulate(via_inputs, via_outputs)
    extent, duration = _extent(fitted, grid), np.ptp(grid)
    at = modulated.predict(via_inputs)

    def increments(h):
        right = modulated.predict(via_inputs + h) - at
        left = at - modulated.predict(via_inputs - h)
        # Right and left increments, and the gap between the one-sided slopes.
        return np.stack([np.abs(right), np.abs(left), np.abs(right - left) / h])

    # Allowances for rounding, for outputs of size `extent`.
    noise = np.array([1e-10, 1e-10, 1e-6 / duration])[:, None, None] * extent
    coarse, fine, finer = (increments(f * duration) for f in (1e-5, 1e-6, 1e-7))
    # Ten times closer, the output moves about ten times less on either side (a jump
    # would not shrink), and the one-sided slopes agree ten times better (a kink
    # would leave them apart): continuous and differentiable at every via-point.
    # Either of two refinements will do, in case one increment is small by chance
    # (a slope crossing zero between the scales).
    assert np.all((fine <= 0.2 * coarse + noise) | (finer <= 0.2 * fine + noise))


@pytest.mark.parametrize("via_coef", VIA_COEF)
def test_modulated_trajectory_is_twice_differentiable(fitted, via_coef):
    """The refinement test around and between the via-points, and beyond the
    demonstrated range: velocity and acceleration steps shrink with the step."""
    via_inputs, via_outputs = _via(
        fitted, [0.4, 1.0, 1.6, 2.3], [[2, -2], [-2, 2], [2, 2], [1, 1]]
    )
    modulated = _with(fitted, via_coef=via_coef).modulate(via_inputs, via_outputs)
    for start, stop in [(-0.2, 2.4), (0.35, 0.45), (0.95, 1.05), (2.25, 2.35)]:
        result = refinement_test(modulated.predict, start, stop, n_points=1000)
        assert result.velocity_ratio >= 3.0, (start, stop)
        assert result.acceleration_ratio >= 3.0, (start, stop)


def test_printed_algorithm_is_twice_differentiable_with_the_paper_primitive(letter):
    """``via_coef="min_norm"`` with the printed identification: the clipped
    intervals of Eq. (9) have kinks of their own (the primitive's), not the via
    rules: the trajectory is C² in a neighbourhood of each via-point."""
    X, y, groups = letter
    primitive = Type2FuzzyRegressor(N_CLUSTERS, random_state=0, **PAPER_PARAMETERS)
    modulator = TrajectoryModulator(primitive, via_coef="min_norm")
    modulator.fit(X, y, groups=groups)
    via_inputs, via_outputs = _via(modulator, [0.4, 1.0], [[1, -1], [-1, 1]])
    modulated = modulator.modulate(via_inputs, via_outputs)
    np.testing.assert_allclose(modulated.predict(via_inputs), via_outputs, atol=1e-9)
    for time in (0.4, 1.0):
        result = refinement_test(
            modulated.predict, time - 0.002, time + 0.002, n_points=400
        )
        assert result.velocity_ratio >= 3.0
        assert result.acceleration_ratio >= 3.0


def test_output_is_continuous_along_the_trajectory(fitted, grid):
    via_inputs, via_outputs = _via(fitted, [0.3, 1.0, 1.7], [[2, -2], [-2, 2], [2, 2]])
    modulated = fitted.modulate(via_inputs, via_outputs)
    fine = np.linspace(-0.2, 2.2, 24_001)[:, None]
    steps = np.linalg.norm(np.diff(modulated.predict(fine), axis=0), axis=1)
    learned_steps = np.linalg.norm(np.diff(fitted.predict(fine), axis=0), axis=1)
    # On a grid 100x finer than the data, the largest step stays of the order of
    # the learned trajectory's: no jump anywhere (a jump would not shrink with h).
    assert steps.max() <= 5 * learned_steps.max()


@pytest.mark.parametrize("via_coef", ["smooth", "global"])
def test_via_point_on_the_trajectory_changes_almost_nothing(fitted, grid, via_coef):
    extent = _extent(fitted, grid)
    learned = fitted.predict(grid)
    modulator = _with(fitted, via_coef=via_coef)
    for time in (0.4, 1.0, 1.6):
        on, outputs = _via(fitted, [time], [[0.0, 0.0]])
        unchanged = modulation_error(
            learned, modulator.modulate(on, outputs).predict(grid)
        )
        moved = modulation_error(
            learned, modulator.modulate(on, outputs + 0.1 * extent).predict(grid)
        )
        assert unchanged <= 0.01 * extent
        assert unchanged <= 0.5 * moved


def test_small_modulation_error_far_from_the_via_point(fitted, grid):
    on, outputs = _via(fitted, [1.0], [[2.0, 2.0]])
    modulated = fitted.modulate(on, outputs)
    far = grid[np.abs(grid[:, 0] - 1.0) > 0.5]
    change = np.linalg.norm(modulated.predict(far) - fitted.predict(far), axis=1)
    assert np.mean(change) <= 0.25 * np.hypot(2.0, 2.0)


# ---------------------------------------------------------------------------
# "smooth": the learned rules, constrained least squares, the fall-back
# ---------------------------------------------------------------------------


def _adaptation_acceleration(fitted, modulated):
    """RMS acceleration of the change of the trajectory on the demonstrated range."""
    t = np.linspace(0.0, 2.0, 4001)
    change = modulated.predict(t[:, None]) - fitted.predict(t[:, None])
    return rms_acceleration(change, t)


def test_smooth_keeps_the_learned_antecedents(fitted):
    via_inputs, via_outputs = _three_via_points(fitted)
    modulated = fitted.modulate(via_inputs, via_outputs)
    pairs = zip(fitted.estimator_.models_, modulated.models_, strict=True)
    for learned, model in pairs:
        for field in ("centers", "input_norms", "membership_spread", "softening"):
            np.testing.assert_array_equal(
                getattr(model, field), getattr(learned, field)
            )
        # The lower and upper coefficients move together: the half-widths stay.
        np.testing.assert_allclose(
            model.upper_coef - model.lower_coef,
            learned.upper_coef - learned.lower_coef,
            atol=1e-9,
        )
        assert not np.allclose(model.lower_coef, learned.lower_coef)
    np.testing.assert_array_equal(modulated.via_rules_, -1)
    np.testing.assert_array_equal(modulated.replaced_rules_, -1)


def test_smooth_changes_the_acceleration_less_than_crisp_rules(fitted):
    via_inputs, via_outputs = _three_via_points(fitted)
    smooth = fitted.modulate(via_inputs, via_outputs)
    crisp = _with(fitted, via_coef="global").modulate(via_inputs, via_outputs)
    assert _adaptation_acceleration(fitted, smooth) < 0.7 * _adaptation_acceleration(
        fitted, crisp
    )


def test_smoothing_trades_divergence_for_acceleration(fitted, grid):
    via_inputs, via_outputs = _three_via_points(fitted)
    learned = fitted.predict(grid)
    acceleration, divergence = [], []
    for smoothing in (0.0, 0.1, 1.0):
        modulated = _with(fitted, smoothing=smoothing).modulate(via_inputs, via_outputs)
        acceleration.append(_adaptation_acceleration(fitted, modulated))
        divergence.append(modulation_error(learned, modulated.predict(grid)))
    assert acceleration[0] > acceleration[1] > acceleration[2]
    assert divergence[0] < divergence[1] < divergence[2]


def test_narrower_via_rules_diverge_less(fitted, grid):
    via_inputs, via_outputs = _three_via_points(fitted)
    learned = fitted.predict(grid)
    errors = [
        modulation_error(
            learned,
            _with(fitted, via_coef="global", via_width=width)
            .modulate(via_inputs, via_outputs)
            .predict(grid),
        )
        for width in (1.0, 0.5)
    ]
    assert errors[1] < errors[0]


def test_crowded_via_points_get_crisp_rules_of_their_own(fitted, grid):
    """Two via-points 1 ms apart with opposite offsets: the learned rules cannot
    follow them without swinging far beyond; crisp rules are inserted instead,
    and the trajectory stays near the learned one away from them."""
    via_inputs, via_outputs = _via(fitted, [1.0, 1.001], [[3.0, 0.0], [-3.0, 0.0]])
    modulated = fitted.modulate(via_inputs, via_outputs)
    assert np.all(modulated.via_rules_[0] >= 0)
    assert all(modulated.models_[0].pinned[modulated.via_rules_[0]])
    np.testing.assert_allclose(modulated.predict(via_inputs), via_outputs, atol=1e-9)
    far = grid[np.abs(grid[:, 0] - 1.0) > 0.3]
    change = np.abs(modulated.predict(far) - fitted.predict(far)).max()
    assert change <= 0.2 * _extent(fitted, grid)


def test_inverse_of_the_learned_least_squares_is_shared_and_reused(fitted):
    via_inputs, via_outputs = _three_via_points(fitted)
    first = fitted.modulate(via_inputs, via_outputs)
    second = first.modulate(via_inputs + 0.1, via_outputs)
    assert second.learned_.inverse_cache is fitted.learned_.inverse_cache
    assert list(fitted.learned_.inverse_cache) == [fitted.smoothing]
    np.testing.assert_allclose(second.predict(via_inputs + 0.1), via_outputs, atol=1e-9)


# ---------------------------------------------------------------------------
# Time origin and units
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("via_coef", VIA_COEF)
@pytest.mark.parametrize(
    "input_scale, origin, output_scale",
    [
        (1.0, 1e5, 1.0),
        (1.0, 1.7e9, 1.0),
        (1e-3, 0.0, 1.0),
        (1e3, 0.0, 1.0),
        (1.0, 0.0, 1e-3),
        (1.0, 0.0, 1e3),
    ],
)
def test_time_origin_and_units_do_not_change_the_modulation(
    letter, via_coef, input_scale, origin, output_scale
):
    X, y, groups = letter
    times = np.array([[0.4], [1.0], [1.6], [2.3]])
    offsets = np.array([[1.0, -1.0], [2.0, 0.5], [-1.0, 1.0], [0.5, 0.5]])

    def modulated(X, y, times, scale):
        modulator = TrajectoryModulator(
            Type2FuzzyRegressor(N_CLUSTERS, random_state=0), via_coef=via_coef
        ).fit(X, y, groups=groups)
        outputs = modulator.estimator_.predict(times) + scale * offsets
        return modulator.modulate(times, outputs), outputs

    reference, _ = modulated(X, y, times, 1.0)
    shifted, outputs = modulated(
        X * input_scale + origin,
        y * output_scale,
        times * input_scale + origin,
        output_scale,
    )
    t = np.linspace(-0.2, 2.4, 261)[:, None]
    expected = reference.predict(t) * output_scale
    extent = np.max(np.ptp(expected, axis=0))
    change = np.abs(shifted.predict(t * input_scale + origin) - expected).max()
    assert change <= 1e-3 * extent
    # Via-points met to 1e-6 of the extent; at epoch seconds the data-unit
    # coefficients of the primitive (a_0 + a_1 t with t ~ 1e9) themselves round at
    # about 1e-6 of it.
    met = np.abs(shifted.predict(times * input_scale + origin) - outputs).max()
    assert met <= (1e-5 if origin > 1e6 else 1e-6) * extent


# ---------------------------------------------------------------------------
# Eqs. (20)-(21): replace or insert (crisp via rules)
# ---------------------------------------------------------------------------


def test_replacements_choose_the_closest_claim():
    nearest = np.array([2, 2, 0, 1])
    distance = np.array([0.3, 0.1, 0.5, 0.05])
    np.testing.assert_array_equal(
        replacements(nearest, distance, 0.4), [False, True, False, True]
    )
    assert not replacements(nearest, distance, 0.0).any()


@pytest.mark.parametrize("via_coef", CRISP)
def test_via_point_at_a_centre_replaces_that_rule(fitted, via_coef):
    learned = fitted.estimator_.models_[0]
    rule = 3
    time = learned.centers[rule, 0]
    inputs = np.array([[time]])
    outputs = np.array([[1.0, np.nan]])
    modulated = _with(fitted, threshold=0.0, via_coef=via_coef).modulate(
        inputs, outputs
    )
    model = modulated.models_[0]
    assert model.n_rules == learned.n_rules
    assert modulated.replaced_rules_[0, 0] == rule
    assert modulated.nearest_rules_[0, 0] == rule
    # The rule's centre is gone, the others are kept in order, the via rule is last.
    kept = np.delete(learned.centers, rule, axis=0)
    np.testing.assert_array_equal(model.centers[:-1], kept)
    np.testing.assert_array_equal(model.centers[-1], [time, 1.0])
    np.testing.assert_array_equal(model.input_norms[-1], learned.input_norms[rule])
    np.testing.assert_array_equal(model.norm_matrices[-1], learned.norm_matrices[rule])
    assert model.pinned[-1] and not model.pinned[:-1].any()
    assert model.softening[-1] == 0.0  # crisp at its input
    assert modulated.via_rules_[0, 0] == model.n_rules - 1


def test_via_width_narrows_the_via_rule(fitted):
    learned = fitted.estimator_.models_[0]
    modulated = _with(fitted, via_coef="global", via_width=0.5).modulate(
        [[1.0]], [[1.0, np.nan]]
    )
    model = modulated.models_[0]
    nearest = modulated.nearest_rules_[0, 0]
    np.testing.assert_allclose(
        model.input_norms[-1], 4.0 * learned.input_norms[nearest]
    )


def test_far_via_point_is_inserted(fitted):
    learned = fitted.estimator_.models_[1]
    modulated = _with(fitted, via_coef="global").modulate([[5.0]], [[np.nan, 0.0]])
    model = modulated.models_[1]
    assert model.n_rules == learned.n_rules + 1
    assert modulated.replaced_rules_[1, 0] == -1
    np.testing.assert_array_equal(model.centers[:-1], learned.centers)
    # The nearest centre to t = 5 is the last one in time.
    assert modulated.nearest_rules_[1, 0] == np.argmax(learned.centers[:, 0])


def test_far_via_point_with_the_learned_rules(fitted):
    modulated = fitted.modulate([[5.0]], [[np.nan, 0.0]])
    assert modulated.via_rules_[1, 0] == -1
    np.testing.assert_allclose(modulated.predict([[5.0]])[0, 1], 0.0, atol=1e-9)


def test_threshold_decides_between_replace_and_insert(fitted):
    learned = fitted.estimator_.models_[0]
    order = np.argsort(learned.centers[:, 0])
    a, b = learned.centers[order[2], 0], learned.centers[order[3], 0]
    # Via-points 0.2 of the way from centre a to centre b (nearest a) and 0.7 of the
    # way (nearest b, at 0.3).
    inputs = np.array([[a + 0.2 * (b - a)], [a + 0.7 * (b - a)]])
    outputs = np.array([[0.0, np.nan], [1.0, np.nan]])
    expected = {0.1: [-1, -1], 0.25: [order[2], -1], 0.5: [order[2], order[3]]}
    for fraction, replaced in expected.items():
        modulated = _with(
            fitted, via_coef="global", threshold=fraction * (b - a)
        ).modulate(inputs, outputs)
        np.testing.assert_array_equal(modulated.replaced_rules_[0], replaced)
        n_inserted = sum(rule == -1 for rule in replaced)
        assert modulated.models_[0].n_rules == learned.n_rules + n_inserted
        removed = [rule for rule in replaced if rule >= 0]
        np.testing.assert_array_equal(
            modulated.models_[0].centers[: learned.n_rules - len(removed)],
            np.delete(learned.centers, removed, axis=0),
        )
    # Two via-points claiming centre a: the closer replaces it, the other is inserted.
    close = np.array([[a + 0.2 * (b - a)], [a + 0.1 * (b - a)]])
    modulated = _with(fitted, via_coef="global", threshold=0.5 * (b - a)).modulate(
        close, outputs
    )
    np.testing.assert_array_equal(modulated.replaced_rules_[0], [-1, order[2]])
    np.testing.assert_array_equal(modulated.nearest_rules_[0], [order[2], order[2]])


def test_auto_threshold_is_a_fraction_of_the_centre_spacing(fitted):
    expected = [
        AUTO_THRESHOLD_FRACTION * centre_spacing(model.centers[:, :1])
        for model in fitted.estimator_.models_
    ]
    np.testing.assert_allclose(fitted.threshold_, expected)
    assert np.all(fitted.threshold_ > 0)


def test_centre_spacing_against_a_loop():
    rng = np.random.default_rng(0)
    centres = rng.normal(size=(7, 2))
    nearest = [
        min(np.linalg.norm(c - d) for j, d in enumerate(centres) if j != i)
        for i, c in enumerate(centres)
    ]
    assert centre_spacing(centres) == pytest.approx(np.median(nearest))
    assert centre_spacing(centres[:1]) == 0.0


# ---------------------------------------------------------------------------
# Eq. (22): the solutions
# ---------------------------------------------------------------------------


def _modulate_output(fitted, letter, via_coef, times, values, output=0):
    model = fitted.estimator_.models_[output]
    inputs = np.asarray(times, dtype=float)[:, None]
    return modulate_model(
        model,
        inputs,
        np.asarray(values, dtype=float),
        threshold=0.0,
        via_coef=via_coef,
        reference=modulation_reference([model], letter[0]),
    )


def test_closed_form_solutions_of_eq_22(fitted, letter):
    times, values = [0.45, 1.25], [3.0, -4.0]
    model = fitted.estimator_.models_[0]
    S = np.c_[np.ones(2), times]
    nearest_model, nearest, _ = _modulate_output(
        fitted, letter, "nearest", times, values
    )
    centre = 0.5 * (model.lower_coef + model.upper_coef)
    np.testing.assert_allclose(nearest_model.lower_coef[-2:, 1], centre[nearest, 1])
    # The minimum-norm solution of [1, z] b = ξ̂ in standardised inputs.
    mean, scale = letter[0].mean(), letter[0].std()
    z = (np.array(times) - mean) / scale
    slopes = z * np.array(values) / (1.0 + z**2) / scale
    norm_model, _, _ = _modulate_output(fitted, letter, "min_norm", times, values)
    np.testing.assert_allclose(norm_model.lower_coef[-2:, 1], slopes, rtol=1e-10)
    tangent_model, _, _ = _modulate_output(fitted, letter, "tangent", times, values)
    h = 1e-6
    slope = (
        predict_model(model, np.array(times)[:, None] + h)
        - predict_model(model, np.array(times)[:, None] - h)
    ) / (2 * h)
    np.testing.assert_allclose(tangent_model.lower_coef[-2:, 1], slope, rtol=1e-5)
    for m in (nearest_model, norm_model, tangent_model):
        # Eq. (22): through the via-point, lower = upper; the kept rules unchanged.
        np.testing.assert_allclose(np.sum(m.lower_coef[-2:] * S, axis=1), values)
        np.testing.assert_array_equal(m.lower_coef[-2:], m.upper_coef[-2:])
        np.testing.assert_array_equal(m.lower_coef[:-2], model.lower_coef)


def test_least_squares_solutions_diverge_least(fitted, letter):
    """``global`` frees more coefficients than ``min_divergence``, which optimises
    the slopes that the closed forms fix: the divergence on the reference grid can
    only decrease along that chain (up to the small anchoring)."""
    times, values = [0.45, 1.25, 1.8], [3.0, -4.0, 6.0]
    reference = fitted.learned_.reference.inputs
    learned = fitted.learned_.reference.outputs[:, 0]

    def divergence(via_coef):
        model, _, _ = _modulate_output(fitted, letter, via_coef, times, values)
        return np.sum((predict_model(model, reference) - learned) ** 2)

    closed = min(divergence(name) for name in ("tangent", "nearest", "min_norm"))
    assert divergence("min_divergence") <= 1.001 * closed
    assert divergence("global") <= 1.001 * divergence("min_divergence")
    model, _, _ = _modulate_output(fitted, letter, "min_divergence", times, values)
    np.testing.assert_array_equal(
        model.lower_coef[:-3], fitted.estimator_.models_[0].lower_coef
    )


@pytest.mark.parametrize("via_coef", ["smooth", "global"])
def test_least_squares_keep_the_lower_upper_half_widths(fitted, letter, via_coef):
    model, _, _ = _modulate_output(fitted, letter, via_coef, [0.45, 1.25], [3.0, -4.0])
    learned = fitted.estimator_.models_[0]
    # The learned rules come first (none replaced with ζ = 0); crisp via rules,
    # if any, are last.
    kept = model.upper_coef[: learned.n_rules] - model.lower_coef[: learned.n_rules]
    np.testing.assert_allclose(kept, learned.upper_coef - learned.lower_coef, atol=1e-9)
    assert not np.allclose(model.lower_coef[: learned.n_rules], learned.lower_coef)


@pytest.mark.parametrize("via_coef", ["smooth", "global", "tangent"])
def test_slope_constraint_on_the_via_rules(fitted, via_coef):
    via_inputs, via_outputs = _via(fitted, [0.5, 1.5], [[1.0, 1.0], [-1.0, 1.0]])
    constrained = clone(fitted).set_params(
        estimator=FrozenEstimator(fitted.estimator_),
        via_inputs=via_inputs,
        via_outputs=via_outputs,
        via_coef=via_coef,
        via_constraints=[SlopeBounds(lower=-1.0, upper=1.0, output=0, rules=[1])],
    )
    letter_X = fitted.learned_.reference.inputs
    constrained.fit(letter_X, fitted.estimator_.predict(letter_X))
    model = constrained.models_[0]
    slope = model.lower_coef[constrained.via_rules_[0, 1], 1]
    assert -1.0 - 1e-6 <= slope <= 1.0 + 1e-6
    np.testing.assert_allclose(constrained.predict(via_inputs), via_outputs, atol=1e-9)
    unconstrained = _with(fitted, via_coef="global").modulate(via_inputs, via_outputs)
    rule = unconstrained.via_rules_[0, 1]
    assert abs(unconstrained.models_[0].lower_coef[rule, 1]) > 1.0  # it was active


def test_infeasible_via_constraint_is_an_error(fitted):
    X = fitted.learned_.reference.inputs
    bounded = TrajectoryModulator(
        FrozenEstimator(fitted.estimator_),
        via_inputs=[[1.0]],
        via_outputs=[[5.0, 0.0]],
        via_constraints=[OutputBounds(upper=4.0, output=0, input_range=[[0.5], [1.5]])],
    )
    with pytest.raises(ValueError, match="infeasible"):
        bounded.fit(X, fitted.estimator_.predict(X))


# ---------------------------------------------------------------------------
# Analytic derivatives
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("via_coef", ["smooth", "global", "min_norm"])
def test_predict_derivatives_match_finite_differences(fitted, via_coef):
    via_inputs, via_outputs = _three_via_points(fitted)
    modulated = _with(fitted, via_coef=via_coef).modulate(via_inputs, via_outputs)
    # On a grid, beyond the range, and exactly at the via inputs (where a crisp
    # via rule's distance is zero).
    X = np.r_[np.linspace(-0.3, 2.3, 27)[:, None], via_inputs]
    Y, dY, d2Y = modulated.predict_derivatives(X)
    assert Y.shape == (30, 2) and dY.shape == (30, 2, 1) and d2Y.shape == (30, 2, 1, 1)
    np.testing.assert_allclose(Y, modulated.predict(X), atol=1e-12)
    h = 1e-5
    slope = (modulated.predict(X + h) - modulated.predict(X - h)) / (2 * h)
    np.testing.assert_allclose(dY[:, :, 0], slope, rtol=1e-6, atol=1e-6)
    curvature = (
        modulated.predict_derivatives(X + h, 1)[1]
        - modulated.predict_derivatives(X - h, 1)[1]
    ) / (2 * h)
    np.testing.assert_allclose(
        d2Y[:, :, 0, 0], curvature[:, :, 0], rtol=1e-5, atol=1e-4
    )


def test_predict_derivatives_with_two_inputs_and_one_output():
    rng = np.random.default_rng(0)
    X = rng.uniform(-1, 1, (300, 2))
    y = np.sin(2 * X[:, 0]) + X[:, 1] ** 2
    modulator = TrajectoryModulator(
        Type2FuzzyRegressor(6, membership_spread=0.05, random_state=0),
        via_inputs=[[0.0, 0.0], [0.9, -0.9]],
        via_outputs=[2.0, -1.0],
    ).fit(X, y)
    points = rng.uniform(-1, 1, (5, 2))
    Y, dY, d2Y = modulator.predict_derivatives(points)
    assert Y.shape == (5, 1) and dY.shape == (5, 1, 2) and d2Y.shape == (5, 1, 2, 2)
    h = 1e-5
    for i in range(2):
        step = np.eye(2)[i] * h
        ahead = modulator.predict(points + step)
        slope = (ahead - modulator.predict(points - step)) / (2 * h)
        np.testing.assert_allclose(dY[:, 0, i], slope, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(d2Y, np.swapaxes(d2Y, 2, 3), atol=1e-8)
    with pytest.raises(ValueError, match="order must be 0, 1 or 2"):
        modulator.predict_derivatives(points, order=3)


# ---------------------------------------------------------------------------
# Free outputs, conflicts, bad input
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("via_coef", ["smooth", "global"])
def test_nan_leaves_an_output_free(fitted, grid, via_coef):
    inputs, outputs = _via(fitted, [0.7, 1.4], [[2.0, 0.0], [0.0, 0.0]])
    outputs[:, 1] = np.nan
    modulated = _with(fitted, via_coef=via_coef).modulate(inputs, outputs)
    assert modulated.models_[1] is fitted.estimator_.models_[1]
    np.testing.assert_array_equal(modulated.via_rules_[1], [-1, -1])
    np.testing.assert_array_equal(
        modulated.predict(grid)[:, 1], fitted.estimator_.predict(grid)[:, 1]
    )
    np.testing.assert_allclose(modulated.predict(inputs)[:, 0], outputs[:, 0])


def test_partly_free_via_points_at_the_same_input(fitted):
    modulated = fitted.modulate([[1.0], [1.0]], [[2.0, np.nan], [np.nan, -3.0]])
    np.testing.assert_allclose(modulated.predict([[1.0]]), [[2.0, -3.0]])


def test_identical_via_points_are_merged(fitted):
    modulated = _with(fitted, via_coef="global").modulate(
        [[1.0], [0.2], [1.0]], [[2.0, 1.0], [0, 0], [2.0, 1.0]]
    )
    assert modulated.models_[0].pinned.sum() == 2
    assert modulated.via_rules_[0, 0] == modulated.via_rules_[0, 2]
    smooth = fitted.modulate([[1.0], [0.2], [1.0]], [[2.0, 1.0], [0, 0], [2.0, 1.0]])
    np.testing.assert_allclose(
        smooth.predict([[1.0], [0.2]]), [[2.0, 1.0], [0, 0]], atol=1e-9
    )


def test_nearly_coinciding_via_points_are_one_input(fitted):
    # Closer than 1e-9 of the input range: the squared distances of Eq. (15)
    # cannot tell them apart.
    merged = _with(fitted, via_coef="global").modulate(
        [[1.0], [1.0 + 1e-12]], [[2.0, 1.0], [2.0, 1.0]]
    )
    assert merged.models_[0].pinned.sum() == 1
    np.testing.assert_allclose(merged.predict([[1.0]]), [[2.0, 1.0]])
    with pytest.raises(ValueError, match="Conflicting via-points 0 and 1"):
        fitted.modulate([[0.0], [1e-300]], [[2.0, 1.0], [3.0, 1.0]])


def test_conflict_message_gives_the_values_to_full_precision(fitted):
    one_ulp = np.nextafter(0.5, 1.0)
    with pytest.raises(ValueError) as raised:
        fitted.modulate([[1.0], [np.nextafter(1.0, 2.0)]], [[0.5, 0.0], [one_ulp, 0.0]])
    message = str(raised.value)
    assert "0.5 and 0.5000000000000001" in message
    assert "within the tolerance" in message and "output 0" in message


def test_conflicting_via_points_are_an_error(fitted):
    with pytest.raises(ValueError, match="Conflicting via-points 0 and 2"):
        fitted.modulate([[1.0], [0.2], [1.0]], [[2.0, 1.0], [0, 0], [2.5, 1.0]])
    with pytest.raises(ValueError, match="output 1"):
        distinct_via_points(np.array([[1.0], [1.0]]), np.array([1.0, 2.0]), "output 1")


@pytest.mark.parametrize(
    "via_inputs, via_outputs, message",
    [
        ([[1.0, 2.0]], [[0.0, 0.0]], "via_inputs must have shape"),
        ([[1.0]], [[0.0, 0.0, 0.0]], "via_outputs must have shape"),
        ([[1.0], [2.0]], [[0.0, 0.0]], "via_outputs must have shape"),
        ([[np.nan]], [[0.0, 0.0]], "via_inputs must be finite"),
        ([[np.inf]], [[0.0, 0.0]], "via_inputs must be finite"),
        ([[1.0]], [[np.inf, 0.0]], "infinity"),
        ([["a"]], [[0.0, 0.0]], "numeric"),
        ([[1.0]], None, "together"),
    ],
)
def test_bad_via_points_are_rejected(fitted, via_inputs, via_outputs, message):
    with pytest.raises(ValueError, match=message):
        fitted.modulate(via_inputs, via_outputs)


@pytest.mark.parametrize(
    "params, name",
    [
        ({"via_width": 0.0}, "via_width"),
        ({"smoothing": -1.0}, "smoothing"),
        ({"via_coef": "printed"}, "via_coef"),
    ],
)
def test_bad_parameters_name_themselves(letter, params, name):
    X, y, _ = letter
    with pytest.raises(ValueError, match=name):
        TrajectoryModulator(Type2FuzzyRegressor(3), **params).fit(X[::10], y[::10])


def test_one_dimensional_via_arrays_with_one_input_or_output():
    inputs, outputs = check_via_points([0.5, 1.0], [1.0, 2.0], 1, 1)
    assert inputs.shape == (2, 1) and outputs.shape == (2, 1)
    with pytest.raises(ValueError, match="via_outputs"):
        check_via_points([0.5, 1.0], [1.0, 2.0], 1, 2)


def test_modulate_before_fit_is_an_error():
    with pytest.raises(NotFittedError):
        TrajectoryModulator().modulate([[1.0]], [[0.0, 0.0]])


def test_fit_rejects_a_primitive_without_fuzzy_models(letter):
    from sklearn.linear_model import LinearRegression

    X, y, _ = letter
    with pytest.raises(TypeError, match="rules_"):
        TrajectoryModulator(LinearRegression()).fit(X, y)


# ---------------------------------------------------------------------------
# Estimator behaviour: modulate is a copy, frozen primitives, composition
# ---------------------------------------------------------------------------


def test_modulate_returns_a_new_modulator_and_leaves_the_original(fitted, grid):
    before = fitted.predict(grid)
    models_before = list(fitted.models_)
    inputs, outputs = _via(fitted, [0.6], [[3.0, 3.0]])
    modulated = fitted.modulate(inputs, outputs)
    assert modulated is not fitted
    assert modulated.estimator_ is fitted.estimator_
    assert fitted.models_ == models_before
    np.testing.assert_array_equal(fitted.predict(grid), before)
    assert modulated.get_params()["via_inputs"] is inputs
    np.testing.assert_array_equal(modulated.via_inputs_, inputs)


@pytest.mark.parametrize("via_coef", ["smooth", "global"])
def test_modulate_equals_fit_with_the_same_via_points(fitted, letter, grid, via_coef):
    X, y, groups = letter
    inputs, outputs = _via(fitted, [0.3, 1.2], [[1.0, -1.0], [0.5, 2.0]])
    modulated = _with(fitted, via_coef=via_coef).modulate(inputs, outputs)
    refitted = clone(modulated).fit(X, y, groups=groups)
    np.testing.assert_allclose(refitted.predict(grid), modulated.predict(grid))


def test_fit_clones_the_estimator(letter):
    X, y, groups = letter
    primitive = Type2FuzzyRegressor(4, random_state=0)
    modulator = TrajectoryModulator(primitive).fit(X[::4], y[::4])
    assert not hasattr(primitive, "models_")
    assert modulator.estimator_ is not primitive


def test_frozen_primitive_is_not_refitted(fitted, letter, grid):
    X, y, _ = letter
    frozen = FrozenEstimator(fitted.estimator_)
    inputs, outputs = _via(fitted, [1.0], [[1.0, 1.0]])
    modulator = TrajectoryModulator(frozen, via_inputs=inputs, via_outputs=outputs).fit(
        X, y
    )
    assert modulator.estimator_.estimator is fitted.estimator_
    np.testing.assert_allclose(
        modulator.predict(grid), fitted.modulate(inputs, outputs).predict(grid)
    )


def test_return_std_with_crisp_via_rules_pinches_at_the_via_points(fitted):
    inputs, outputs = _via(fitted, [0.5, 1.5], [[1.0, np.nan], [1.0, np.nan]])
    crisp = _with(fitted, via_coef="global").modulate(inputs, outputs)
    mean, std = crisp.predict(inputs, return_std=True)
    np.testing.assert_allclose(mean[:, 0], outputs[:, 0])
    np.testing.assert_array_equal(std[:, 0], 0.0)
    assert np.all(std[:, 1] > 0)  # the free output keeps its band
    # "smooth" keeps the rules and conditions their band on the via-points: it
    # closes at them too, and the free output keeps the learned band.
    _, learned = fitted.predict(inputs, return_std=True)
    _, smooth = fitted.modulate(inputs, outputs).predict(inputs, return_std=True)
    assert np.all(smooth[:, 0] <= 1e-5 * learned[:, 0])
    np.testing.assert_allclose(smooth[:, 1], learned[:, 1])


def test_single_output_and_two_inputs():
    rng = np.random.default_rng(0)
    X = rng.uniform(-1, 1, (300, 2))
    y = np.sin(2 * X[:, 0]) + X[:, 1] ** 2
    for via_coef in ("smooth", "global"):
        modulator = TrajectoryModulator(
            Type2FuzzyRegressor(6, membership_spread=0.05, random_state=0),
            via_inputs=[[0.0, 0.0], [0.9, -0.9], [1.5, 1.5]],
            via_outputs=[2.0, -1.0, 0.0],
            via_coef=via_coef,
        ).fit(X, y)
        prediction = modulator.predict(modulator.via_inputs_)
        assert prediction.shape == (3,)
        np.testing.assert_allclose(prediction, [2.0, -1.0, 0.0], atol=1e-9)


def test_pickle_round_trip(fitted, grid):
    inputs, outputs = _via(fitted, [0.5], [[1.0, 2.0]])
    modulated = fitted.modulate(inputs, outputs)
    restored = pickle.loads(pickle.dumps(modulated))
    np.testing.assert_array_equal(restored.predict(grid), modulated.predict(grid))
    np.testing.assert_array_equal(
        restored.modulate(inputs, outputs).predict(grid), modulated.predict(grid)
    )


def test_scorer_is_minus_em_against_the_primitive(fitted, grid):
    assert modulation_error_scorer(fitted, grid) == 0.0
    inputs, outputs = _via(fitted, [1.0], [[2.0, 0.0]])
    modulated = fitted.modulate(inputs, outputs)
    learned = fitted.estimator_.predict(grid)
    expected = -modulation_error(learned, modulated.predict(grid))
    assert modulation_error_scorer(modulated, grid) == pytest.approx(expected)
    assert expected < 0
    with pytest.raises(TypeError, match="TrajectoryModulator"):
        modulation_error_scorer(fitted.estimator_, grid)


def test_grid_search_in_a_pipeline(letter):
    X, y, _ = letter
    X, y = X[::3], y[::3]
    pipeline = make_pipeline(
        FunctionTransformer(),
        TrajectoryModulator(
            Type2FuzzyRegressor(4, membership_spread=0.05, random_state=0),
            via_inputs=[[0.5], [1.5]],
            via_outputs=[[0.0, 0.0], [2.0, 2.0]],
        ),
    )
    search = GridSearchCV(
        pipeline,
        {
            "trajectorymodulator__smoothing": [0.0, 0.1],
            "trajectorymodulator__estimator__n_clusters": [4, 6],
        },
        scoring=modulation_error_scorer,
        cv=KFold(2, shuffle=True, random_state=0),
    ).fit(X, y)
    assert np.all(search.cv_results_["mean_test_score"] <= 0)
    best = search.best_estimator_
    np.testing.assert_allclose(
        best.predict([[0.5], [1.5]]), [[0, 0], [2, 2]], atol=1e-9
    )


def test_demo_section_reports_the_via_points_it_meets(tmp_path):
    from t2fmp_sklearn.demo import DemoContext, modulation_section

    context = DemoContext(output_dir=tmp_path)
    title, table, notes = modulation_section(context)
    assert "modulation" in title.lower()
    assert len(table) == 3 and table["error"].max() <= 1e-9
    assert "Tm" in notes and "Em =" in notes and "St =" in notes
    assert "RMS acceleration" in notes
    pytest.importorskip("matplotlib")
    assert (tmp_path / "modulation.png").is_file()


def test_too_many_constrained_via_points_are_refused_before_solving(
    fitted, monkeypatch
):
    from t2fmp_sklearn.primitives import _via_rules

    def never(*args, **kwargs):
        raise AssertionError("the quadratic programme was set up")

    monkeypatch.setattr(_via_rules, "_constrained_solution", never)
    times = np.linspace(0.01, 1.97, 1000)[:, None]
    bounded = _with(fitted, via_constraints=[OutputBounds(upper=1e3, output=0)])
    with pytest.raises(ValueError, match="at most 200"):
        bounded.modulate(times, fitted.predict(times))
    # Without constraints the same via-points are accepted.
    free = _with(fitted).modulate(times[::5], fitted.predict(times[::5]))
    assert free.via_inputs_.shape == (200, 1)
