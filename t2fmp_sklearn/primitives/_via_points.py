"""Via-points and keypoints: the inputs they are compared on, coinciding ones.

Their shapes are checked by :func:`~t2fmp_sklearn.utils.check_via_points`, the one
check of every estimator that takes via-points.

A via-point ``(ŝ, ξ̂)`` has an input ``ŝ ∈ R^I`` and outputs ``ξ̂ ∈ R^O`` (NaN: that
output is free). Two via-points whose inputs are closer than
:func:`same_input_tolerance` are one input: the squared distances of Eq. (15) could
not tell them apart.
"""

import numpy as np
from scipy.sparse.csgraph import connected_components
from scipy.spatial.distance import cdist

# Inputs closer than this fraction of the input range are the same input.
_SAME_INPUT_RTOL = 1e-9


def same_input_tolerance(inputs):
    """Distance under which two inputs count as the same: 1e-9 of their range.

    Closer inputs cannot be told apart by the squared distances of Eq. (15) (they
    underflow, or a crisp membership of one would be shared with the other).

    Parameters
    ----------
    inputs : ndarray of shape (n_samples, n_inputs)
        Inputs that set the scale (the training inputs).

    Returns
    -------
    tolerance : float
    """
    scale = float(np.max(np.ptp(inputs, axis=0))) if inputs.size else 0.0
    if scale == 0.0:
        scale = float(np.max(np.abs(inputs))) if inputs.size else 1.0
    return _SAME_INPUT_RTOL * (scale if scale > 0.0 else 1.0)


def distinct_via_points(via_inputs, values, what, tolerance=0.0):
    """Merge coinciding via-points of one output; reject conflicting ones.

    Via-points whose inputs are at most ``tolerance`` apart (Euclidean; transitively)
    are one via-point: they are merged when they ask the same value, and conflict
    otherwise.

    Parameters
    ----------
    via_inputs : ndarray of shape (n_via, n_inputs)
    values : ndarray of shape (n_via,)
        Finite values of one output.
    what : str
        Name of the output in error messages.
    tolerance : float, default=0.0
        Distance under which two inputs are the same (the squared distances of the
        memberships, Eq. (15), would not tell them apart).

    Returns
    -------
    unique_inputs : ndarray of shape (n_distinct, n_inputs)
        The first via-point of each group, in the order of first appearance.
    unique_values : ndarray of shape (n_distinct,)
    position : ndarray of shape (n_via,) of int
        Row of ``unique_inputs`` of each via-point.

    Raises
    ------
    ValueError
        If two via-points have the same input and different values: no trajectory
        passes through both. The message gives the inputs and values to full
        precision (``repr``).
    """
    n_via = len(values)
    near = cdist(via_inputs, via_inputs) <= tolerance
    if np.count_nonzero(near) == n_via:  # only the diagonal: all distinct
        return via_inputs, values, np.arange(n_via)
    _, labels = connected_components(near, directed=False)
    _, first, position = np.unique(labels, return_index=True, return_inverse=True)
    # Groups numbered by their first member, so that the order of the via-points
    # is kept.
    rank = np.empty(len(first), dtype=int)
    rank[np.argsort(first)] = np.arange(len(first))
    position = rank[position.ravel()]
    first = np.sort(first)
    conflict = values[first][position] != values
    if np.any(conflict):
        i = int(np.flatnonzero(conflict)[0])
        j = int(first[position[i]])
        if np.array_equal(via_inputs[i], via_inputs[j]):
            where = f"the same input {_full(via_inputs[i])}"
        else:
            where = (
                f"inputs {_full(via_inputs[j])} and {_full(via_inputs[i])}, within "
                f"the tolerance {tolerance!r} under which inputs are the same,"
            )
        raise ValueError(
            f"Conflicting via-points {j} and {i} for {what}: {where} with different "
            f"values {float(values[j])!r} and {float(values[i])!r}."
        )
    return via_inputs[first], values[first], position


def _full(point):
    """A point's coordinates to full precision, ``[0.1, 2.0000000000000004]``."""
    return "[" + ", ".join(repr(float(v)) for v in point) + "]"
