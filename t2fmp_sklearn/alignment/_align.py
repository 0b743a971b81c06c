"""align_demonstrations: every demonstration on the time axis of one reference.

The demonstrations are compared on their outputs, standardised per column over
all of them; each is matched with the reference by dynamic time warping, the
path smoothed into a monotone C² warp (:func:`monotone_warp`), and the
demonstration read along the warp at the reference's samples.
"""

from numbers import Integral
from typing import NamedTuple

import numpy as np
from sklearn.utils import check_array

from ..utils import Interval, StrOptions, check_groups, validate_params
from ._dtw import barycenter, distance_matrix, warping_path
from ._warps import mean_timing, monotone_warp, resample_along

#: The references computed from the demonstrations (any other value is a label).
REFERENCES = ("medoid", "barycenter")


class AlignedDemonstrations(NamedTuple):
    """The demonstrations on one time axis (unpacks as ``X, y, groups, ...``).

    Attributes
    ----------
    X : ndarray of shape (n_demos * n_reference, n_features)
        The reference's inputs, once per demonstration.
    y : ndarray of shape (n_demos * n_reference, n_outputs) or (n_demos * n_reference,)
        Each demonstration's outputs read along its warp; 1-D when ``y`` was.
    groups : ndarray of shape (n_demos * n_reference,)
        The demonstration of each row, in the sorted order of the labels.
    reference : object
        The label of the demonstration whose time axis all now share.
    warps : ndarray of shape (n_demos, n_reference)
        Row ``h``: the first input (time) of demonstration ``h``, in its own
        units, matched with each sample of the reference; rows in the sorted
        order of the labels. Strictly increasing.
    """

    X: np.ndarray
    y: np.ndarray
    groups: np.ndarray
    reference: object
    warps: np.ndarray


def _split(X, y, groups):
    """Labels, and each demonstration's inputs and outputs in the order of time."""
    labels, inverse = np.unique(groups, return_inverse=True)
    inverse = inverse.ravel()
    order = np.lexsort((*X.T[::-1], inverse))
    bounds = np.cumsum(np.bincount(inverse, minlength=labels.size))[:-1]
    return (
        labels,
        np.split(X[order], bounds),
        np.split(y[order], bounds),
    )


def _reference_index(reference, labels, features):
    """Index of the reference demonstration, and the series the others match."""
    if isinstance(reference, str) and reference in REFERENCES:
        if labels.size == 1:
            return 0, features[0]
        index = int(np.argmin(distance_matrix(features).sum(axis=1)))  # the medoid
        if reference == "barycenter":  # DBA started from the medoid, its length
            return index, barycenter(features, features[index])
        return index, features[index]
    found = np.flatnonzero(labels == reference)
    if found.size == 0:
        raise ValueError(
            f"reference must be 'medoid', 'barycenter' or a label of groups; "
            f"{reference!r} is neither (labels: {labels.tolist()[:10]})."
        )
    return int(found[0]), features[int(found[0])]


@validate_params(
    {
        "X": ["array-like"],
        "y": ["array-like"],
        "groups": ["array-like", None],
        "reference": "no_validation",
        "timing": [StrOptions({"mean", "reference"})],
        "warp_knots": [Interval(Integral, 1, None, closed="left")],
    },
    prefer_skip_nested_validation=True,
)
def align_demonstrations(
    X, y, groups, *, reference="medoid", timing="mean", warp_knots=24
):
    """Resample every demonstration onto the time axis of one reference.

    Each demonstration is matched with the reference by dynamic time warping
    (DTW) on the outputs, standardised per column over all demonstrations; the
    DTW path is smoothed into a strictly increasing C² warp (a monotone cubic
    B-spline fitted to the path), and the demonstration is read along the warp,
    by its cubic interpolant, at every sample of the reference. The aligned
    demonstrations all have the reference's inputs, so that sample ``n`` of
    each is the same point of the movement: the data any estimator (T2FMP,
    GMR, KMP, ProMP) expects.

    Parameters
    ----------
    X : array-like of shape (n_samples, n_features)
        Inputs; the first column is the time (within a demonstration the samples
        are put in its order).
    y : array-like of shape (n_samples,) or (n_samples, n_outputs)
        Outputs (positions, ...), compared by the DTW.
    groups : array-like of shape (n_samples,)
        Demonstration of each sample; at least 2 samples each, any lengths.
    reference : "medoid", "barycenter" or a label of ``groups``, default="medoid"
        The time axis. ``"medoid"``: the demonstration with the smallest sum of
        DTW distances to the others. ``"barycenter"``: the medoid's time axis,
        the demonstrations matched with their DTW barycenter average (DBA,
        started from the medoid) instead of with the medoid itself. A label:
        that demonstration.
    timing : {"mean", "reference"}, default="mean"
        ``"mean"``: the reference's time stamps, at which the aligned
        demonstrations progress at the mean speed of all of them
        (:func:`mean_timing`); ``"reference"``: at the reference's own speed
        (a reference with a slow start and a rushed end passes its haste on to
        every aligned demonstration).
    warp_knots : int, default=24
        Interior knots of the warps' splines: more follow faster changes of
        relative speed, fewer smooth the warps more.

    Returns
    -------
    aligned : AlignedDemonstrations
        ``(X, y, groups, reference, warps)``, see :class:`AlignedDemonstrations`.

    Raises
    ------
    ImportError
        If dtaidistance (the ``alignment`` extra) is not installed.
    ValueError
        If a demonstration has fewer than 2 samples, the input is not finite, or
        ``reference`` is neither a computed reference nor a label.

    See Also
    --------
    t2fmp_sklearn.Type2FuzzyRegressor : ``time_alignment="dtw"`` aligns in ``fit``.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.alignment import align_demonstrations
    >>> from t2fmp_sklearn.datasets import make_retimed_demos
    >>> X, y, groups = make_retimed_demos("G", n_demos=4, random_state=0)
    >>> X_a, y_a, groups_a, reference, warps = align_demonstrations(X, y, groups)
    >>> np.bincount(groups_a).tolist(), warps.shape
    ([147, 147, 147, 147], (4, 147))
    >>> bool(np.all(np.diff(warps, axis=1) > 0))
    True
    """
    X = check_array(X, dtype=np.float64, input_name="X")
    y = check_array(y, dtype=np.float64, ensure_2d=False, input_name="y")
    groups = check_groups(groups, X.shape[0])
    if groups is None:
        raise ValueError("groups is required: the demonstration of every sample.")
    if y.shape[0] != X.shape[0] or y.ndim > 2:
        raise ValueError(
            f"y must have shape ({X.shape[0]},) or ({X.shape[0]}, n_outputs), got "
            f"{y.shape}."
        )
    Y = y.reshape(X.shape[0], -1)
    labels, inputs, outputs = _split(X, Y, groups)
    lengths = np.array([len(x) for x in inputs])
    if lengths.min() < 2:
        raise ValueError(
            "Every demonstration needs at least 2 samples to be aligned; "
            f"{labels[np.argmin(lengths)]!r} has {lengths.min()}."
        )
    scale = Y.std(axis=0)
    scale = np.where(scale > 0, scale, 1.0)  # a constant output: no information
    features = [(o - Y.mean(axis=0)) / scale for o in outputs]
    index, target = _reference_index(reference, labels, features)
    n_reference = lengths[index]
    tau = np.linspace(0.0, 1.0, n_reference)
    splines = [
        monotone_warp(warping_path(target, f), n_reference, len(f), warp_knots)
        for f in features
    ]
    if timing == "mean":
        tau = mean_timing(splines, tau)
    warps, aligned = [], []
    for x, o, warp in zip(inputs, outputs, splines, strict=True):
        positions = warp(tau)
        aligned.append(resample_along(o, positions))
        warps.append(np.interp(positions * (len(x) - 1), np.arange(len(x)), x[:, 0]))
    y_aligned = np.concatenate(aligned)
    return AlignedDemonstrations(
        X=np.tile(inputs[index], (labels.size, 1)),
        y=y_aligned if y.ndim == 2 else y_aligned.ravel(),
        groups=np.repeat(labels, n_reference),
        reference=labels[index].item()
        if hasattr(labels[index], "item")
        else labels[index],
        warps=np.array(warps),
    )
