"""Acceleration, jerk and the refinement test on known functions."""

import numpy as np
import pytest

from t2fmp_sklearn.metrics import (
    finite_derivatives,
    largest_acceleration_step,
    largest_velocity_step,
    refinement_test,
    rms_acceleration,
    rms_jerk,
)


def test_polynomials_have_their_exact_derivatives():
    t = np.linspace(0, 2, 201)
    y = np.c_[t**2, 3 * t**3]
    velocity, acceleration, jerk = finite_derivatives(y, t)
    assert velocity.shape == (200, 2) and jerk.shape == (198, 2)
    np.testing.assert_allclose(jerk[:, 1], 18.0, rtol=1e-6)
    assert rms_acceleration(t**2, t) == pytest.approx(2.0)
    assert rms_jerk(t**3, t[:, None]) == pytest.approx(6.0)


def test_non_uniform_sampling():
    t = np.sort(np.random.default_rng(0).uniform(0, 1, 300))
    assert rms_acceleration(5 * t**2, t) == pytest.approx(10.0, rel=1e-6)


def test_steps_shrink_for_smooth_and_stay_for_a_kink():
    for n in (100, 400):
        t = np.linspace(-1, 1, n)
        assert largest_velocity_step(np.sin(t), t) < 3.0 / n
    coarse = np.linspace(-1, 1, 101)  # the kink at a node of both grids
    fine = np.linspace(-1, 1, 401)
    assert largest_velocity_step(np.abs(fine), fine) == pytest.approx(
        largest_velocity_step(np.abs(coarse), coarse), rel=0.1
    )
    # A C¹ function with an acceleration jump: |t| t.
    assert largest_acceleration_step(np.abs(fine) * fine, fine) > 1.0


def test_refinement_test_tells_c2_from_c1():
    smooth = refinement_test(np.sin, 0.0, 3.0, n_points=500)
    assert smooth.velocity_ratio == pytest.approx(4.0, rel=0.01)
    assert smooth.acceleration_ratio == pytest.approx(4.0, rel=0.05)
    c1 = refinement_test(lambda t: np.abs(t - 0.3) * (t - 0.3), -1.0, 1.0, n_points=500)
    assert c1.velocity_ratio > 3.5 and c1.acceleration_ratio < 1.5
    assert smooth.acceleration == pytest.approx(np.sqrt(0.5 - np.sin(6) / 12), rel=1e-3)


@pytest.mark.parametrize(
    ("trajectory", "inputs", "match"),
    [
        (np.zeros(3), np.arange(3.0), "at least 4"),
        (np.zeros(5), np.arange(4.0), "one increasing input"),
        (np.zeros(5), np.array([0, 1, 1, 2, 3.0]), "strictly increasing"),
        (np.zeros(5), np.zeros((5, 2)), "one increasing input"),
    ],
)
def test_bad_inputs(trajectory, inputs, match):
    with pytest.raises(ValueError, match=match):
        rms_acceleration(trajectory, inputs)


def test_refinement_range_must_be_increasing():
    with pytest.raises(ValueError, match="start must be less than stop"):
        refinement_test(np.sin, 1.0, 0.0)
