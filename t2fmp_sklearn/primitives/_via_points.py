"""Validation of via-points and keypoints, and the inputs they are compared on.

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


def _as_float(values, name):
    try:
        return np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric: {exc}") from exc


def check_via_points(
    via_inputs, via_outputs, n_inputs, n_outputs, names=("via_inputs", "via_outputs")
):
    """Validate via-points against the dimensions of the training data.

    Parameters
    ----------
    via_inputs : array-like of shape (n_via, n_inputs) or None
        Finite. A 1-D array is read as one input per via-point when there is one
        input.
    via_outputs : array-like of shape (n_via, n_outputs) or None
        Finite or NaN (NaN leaves that output free at that via-point). A 1-D array
        is read as one value per via-point when there is one output.
    n_inputs, n_outputs : int
        Dimensions of the training data.
    names : tuple of str, default=("via_inputs", "via_outputs")
        How the two arrays are named in error messages (the keypoints of a
        superposition use the same checks).

    Returns
    -------
    via_inputs : ndarray of shape (n_via, n_inputs)
    via_outputs : ndarray of shape (n_via, n_outputs)

    Raises
    ------
    ValueError
        If only one of the two is given, a shape disagrees, an input is not finite
        or an output is infinite.
    """
    inputs_name, outputs_name = names
    if via_inputs is None and via_outputs is None:
        return np.empty((0, n_inputs)), np.empty((0, n_outputs))
    if via_inputs is None or via_outputs is None:
        raise ValueError(f"{inputs_name} and {outputs_name} must be given together.")
    inputs = _as_float(via_inputs, inputs_name)
    outputs = _as_float(via_outputs, outputs_name)
    if inputs.ndim == 1 and n_inputs == 1:
        inputs = inputs[:, None]
    if outputs.ndim == 1 and n_outputs == 1:
        outputs = outputs[:, None]
    if inputs.ndim != 2 or inputs.shape[1] != n_inputs:
        raise ValueError(
            f"{inputs_name} must have shape (n_points, {n_inputs}) like the training "
            f"inputs, got {inputs.shape}."
        )
    if outputs.ndim != 2 or outputs.shape != (inputs.shape[0], n_outputs):
        raise ValueError(
            f"{outputs_name} must have shape ({inputs.shape[0]}, {n_outputs}) (one "
            f"row per point of {inputs_name}, one column per output), got "
            f"{outputs.shape}."
        )
    if not np.all(np.isfinite(inputs)):
        raise ValueError(f"{inputs_name} must be finite (no NaN or infinity).")
    if np.any(np.isinf(outputs)):
        raise ValueError(
            f"{outputs_name} must be finite or NaN (NaN leaves an output free); got "
            "an infinity."
        )
    return inputs, outputs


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


def reference_inputs(X, n_reference=100):
    """Up to ``n_reference`` distinct training inputs at evenly spaced ranks.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_inputs)
    n_reference : int, default=100

    Returns
    -------
    reference : ndarray of shape (min(n_distinct, n_reference), n_inputs)
        Sorted lexicographically (in time order for a time input).
    """
    distinct = np.unique(X, axis=0)
    if len(distinct) <= n_reference:
        return distinct
    ranks = np.round(np.linspace(0, len(distinct) - 1, n_reference)).astype(int)
    return distinct[ranks]
