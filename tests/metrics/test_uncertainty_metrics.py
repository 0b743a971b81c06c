"""band_coverage and winkler_score: what a band around a trajectory holds."""

import numpy as np
import pytest

from t2fmp_sklearn.metrics import band_coverage, winkler_score


def test_gaussian_samples_are_covered_at_the_nominal_rates():
    rng = np.random.default_rng(0)
    y = rng.normal(size=(50000, 2))
    mean, std = np.zeros_like(y), np.ones_like(y)
    assert band_coverage(y, mean, std, level=0.95) == pytest.approx(0.95, abs=0.005)
    assert band_coverage(y, mean, std, level=0.8) == pytest.approx(0.8, abs=0.005)


def test_winkler_score_charges_width_and_misses():
    # Inside: the width 2 z σ; outside: plus 2/α times the distance to the band.
    z = 1.959963984540054
    assert winkler_score([0.0], [0.0], [1.0]) == pytest.approx(2 * z)
    assert winkler_score([3.0], [0.0], [1.0]) == pytest.approx(2 * z + 40 * (3 - z))
    # The proper score: for Gaussian data the true σ beats a wider or narrower one.
    rng = np.random.default_rng(1)
    y = rng.normal(size=20000)
    scores = [winkler_score(y, 0 * y, s + 0 * y) for s in (0.7, 1.0, 1.4)]
    assert scores[1] < scores[0] and scores[1] < scores[2]


@pytest.mark.parametrize(
    "args, match",
    [
        (([0.0, 1.0], [0.0], [1.0, 1.0]), "same shape"),
        (([0.0], [np.nan], [1.0]), "finite"),
        (([0.0], [0.0], [-1.0]), "non-negative"),
        (([], [], []), "empty"),
    ],
)
def test_bad_input_is_refused(args, match):
    with pytest.raises(ValueError, match=match):
        band_coverage(*args)
    with pytest.raises(ValueError, match="level"):
        winkler_score([0.0], [0.0], [1.0], level=1.0)
