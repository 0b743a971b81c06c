"""Letter demonstrations as people record them: different lengths and speeds.

The demonstrations of :func:`~t2fmp_sklearn.datasets.make_letter_demos` are
re-timed one by one: each gets its own number of samples at a fixed sampling
rate (so its own duration) and its own smooth, strictly increasing speed profile
along the stroke. A model fitted on the raw time stamps then averages different
stroke points at the same time; aligning the demonstrations in time
(:func:`~t2fmp_sklearn.alignment.align_demonstrations`) undoes the re-timing.

Notation: ``phase`` is the normalised time of the synchronised demonstration,
in [0, 1]; the re-timed demonstration reaches phase ``φ(u)`` at its own
normalised time ``u``.
"""

from numbers import Integral, Real

import numpy as np
from sklearn.utils import check_random_state

from ..alignment import resample_along
from ..utils import Interval, validate_params
from ._letters import _N_WARP_MODES, _random_time_warp, make_letter_demos


@validate_params(
    {
        "letter": [str],
        "n_demos": [Interval(Integral, 1, None, closed="left")],
        "min_points": [Interval(Integral, 4, None, closed="left")],
        "max_points": [Interval(Integral, 4, None, closed="left")],
        "speed_variation": [Interval(Real, 0, None, closed="left")],
        "sampling_period": [Interval(Real, 0, None, closed="neither")],
        "n_points": [Interval(Integral, 4, None, closed="left")],
        "noise": [Interval(Real, 0, None, closed="left")],
        "deformation": [Interval(Real, 0, None, closed="left")],
        "random_state": ["random_state"],
        "return_phase": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def make_retimed_demos(
    letter,
    n_demos=10,
    *,
    min_points=140,
    max_points=320,
    speed_variation=0.3,
    sampling_period=0.01,
    n_points=200,
    noise=0.05,
    deformation=0.05,
    random_state=None,
    return_phase=False,
):
    """Letter demonstrations of different lengths and speeds.

    The demonstrations of ``make_letter_demos(letter, n_demos, n_points,
    noise=noise, deformation=deformation, random_state=random_state)`` (the
    *synchronised* ones: the same int seed gives them exactly), each re-timed:
    demonstration ``h`` gets ``N_h`` samples, drawn uniformly in
    ``[min_points, max_points]``, one every ``sampling_period``, and reaches the
    stroke point of phase ``φ_h(u)`` at its normalised time ``u``, where
    ``φ_h`` integrates a random positive speed that varies smoothly along the
    stroke. The positions are read from the cubic interpolant of the
    synchronised demonstration, so that the shapes are the same.

    Parameters
    ----------
    letter : str
        Capital letter to write, one of :data:`LETTERS`.
    n_demos : int, default=10
        Number of demonstrations H.
    min_points, max_points : int, default=140, 320
        Bounds on the number of samples of a demonstration (inclusive).
    speed_variation : float, default=0.3
        Scale of the speed variation within the stroke, as a fraction of its
        duration: stroke points are reached about ``speed_variation`` of the
        duration earlier or later than at constant speed. 0: every
        demonstration is the synchronised one at its own constant speed.
    sampling_period : float, default=0.01
        Time between two samples (0.01: 100 Hz).
    n_points : int, default=200
        Number of samples of the synchronised demonstrations.
    noise, deformation : float, default=0.05
        As in :func:`make_letter_demos` (the noise is that of the synchronised
        samples, re-timed with them).
    random_state : int, RandomState instance or None, default=None
        Seeds the synchronised demonstrations, then the lengths and speeds.
    return_phase : bool, default=False
        Also return the phase of the synchronised stroke at every sample (the
        true correspondence between the demonstrations).

    Returns
    -------
    X : ndarray of shape (n_samples, 1)
        Time stamps, from 0 in every demonstration.
    y : ndarray of shape (n_samples, 2)
        Pen positions (x, y).
    groups : ndarray of shape (n_samples,)
        Demonstration id in 0..n_demos-1, samples contiguous and in time order.
    phase : ndarray of shape (n_samples,)
        Only with ``return_phase=True``: ``φ_h(u)`` of every sample, in [0, 1].

    See Also
    --------
    make_letter_demos : The synchronised demonstrations.
    t2fmp_sklearn.alignment.align_demonstrations : Align them in time.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.datasets import make_retimed_demos
    >>> X, y, groups = make_retimed_demos("G", n_demos=4, random_state=0)
    >>> np.bincount(groups).tolist()
    [233, 178, 147, 254]
    >>> float(X[1, 0])
    0.01
    """
    if min_points > max_points:
        raise ValueError(
            f"min_points={min_points} must not exceed max_points={max_points}."
        )
    rng = check_random_state(random_state)
    _, y_sync, _ = make_letter_demos(
        letter,
        n_demos,
        n_points,
        noise=noise,
        deformation=deformation,
        random_state=rng,
    )
    lengths = rng.randint(min_points, max_points + 1, size=n_demos)
    X, y, phases = [], [], []
    for h, length in enumerate(lengths):
        u = np.linspace(0.0, 1.0, length)
        phase = _random_time_warp(
            u, speed_variation, rng.standard_normal(_N_WARP_MODES)
        )
        y.append(resample_along(y_sync[h * n_points : (h + 1) * n_points], phase))
        X.append(np.arange(length) * sampling_period)
        phases.append(phase)
    X = np.concatenate(X)[:, np.newaxis]
    groups = np.repeat(np.arange(n_demos), lengths)
    if return_phase:
        return X, np.concatenate(y), groups, np.concatenate(phases)
    return X, np.concatenate(y), groups
