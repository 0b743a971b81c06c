"""Input checks shared by the estimators of several subpackages, and the one choice
of reference inputs.

Each raises a ``ValueError`` or ``TypeError`` that names the parameter and what was
expected.
"""

from numbers import Integral

import numpy as np


def check_order(order):
    """A derivative order of ``predict_derivatives``: 0, 1 or 2.

    Parameters
    ----------
    order : object

    Returns
    -------
    order : int
    """
    if isinstance(order, bool) or order not in (0, 1, 2):
        raise ValueError(f"order must be 0, 1 or 2, got {order!r}.")
    return int(order)


def check_groups(groups, n_samples, *, contiguous=False):
    """Demonstration labels: one sortable label per sample, or None.

    The one check of the ``groups`` of every estimator and metric.

    Parameters
    ----------
    groups : array-like of shape (n_samples,) or None
    n_samples : int
    contiguous : bool, default=False
        Require the rows of each demonstration to be contiguous (the metrics,
        which take the rows of a demonstration in their order, need it; the
        estimators sort the samples themselves).

    Returns
    -------
    groups : ndarray of shape (n_samples,) or None
    """
    if groups is None:
        return None
    groups = np.asarray(groups)
    if groups.shape != (n_samples,):
        raise ValueError(
            f"groups must have shape ({n_samples},) (one label per sample, like X), "
            f"got {groups.shape}."
        )
    if groups.dtype.kind == "f" and not np.all(np.isfinite(groups)):
        raise ValueError("groups must not contain NaN or infinity.")
    if groups.dtype.kind == "O" and any(g is None for g in groups.tolist()):
        raise ValueError("groups must not contain None.")
    try:
        _, inverse, counts = np.unique(groups, return_inverse=True, return_counts=True)
    except TypeError as exc:
        raise TypeError(
            "groups must hold labels of one kind (all numbers or all strings), "
            f"which can be sorted ({exc})."
        ) from exc
    if contiguous:
        inverse = inverse.reshape(-1)
        # A label that reappears after another one splits its rows: time order
        # inside a demonstration would then be undefined.
        n_runs = 1 + np.count_nonzero(inverse[1:] != inverse[:-1])
        if n_runs != counts.size:
            raise ValueError(
                "The rows of each demonstration must be contiguous (sorted by "
                f"demonstration, in time order): found {counts.size} groups split "
                f"into {n_runs} runs of rows."
            )
    return groups


def check_clustering_samples(X, sample_weight, n_clusters):
    """Enough samples, and valid weights, for a clustering into ``n_clusters``.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_features)
    sample_weight : array-like of shape (n_samples,) or None
    n_clusters : int

    Returns
    -------
    sample_weight : ndarray of shape (n_samples,) or None
        Non-negative, at least ``n_clusters`` of them positive.
    """
    if X.shape[0] < n_clusters:
        raise ValueError(
            f"n_samples={X.shape[0]} should be >= n_clusters={n_clusters}."
        )
    if sample_weight is None:
        return None
    from sklearn.utils.validation import _check_sample_weight  # not NumPy-only

    sample_weight = _check_sample_weight(sample_weight, X, ensure_non_negative=True)
    n_positive = int(np.count_nonzero(sample_weight > 0))
    if n_positive < n_clusters:
        raise ValueError(
            f"sample_weight has {n_positive} positive weight(s); the clustering "
            f"into n_clusters={n_clusters} clusters needs at least as many samples "
            "of positive weight."
        )
    return sample_weight


def constraint_output(constraint, n_outputs, parameter="constraints"):
    """The output a constraint object names, checked against ``n_outputs``.

    Parameters
    ----------
    constraint : OutputBounds, SlopeBounds or LinearConstraint
    n_outputs : int
    parameter : str, default="constraints"
        The parameter that holds the constraint, for the messages.

    Returns
    -------
    output : int
    """
    if not hasattr(constraint, "rows"):
        raise TypeError(
            f"{parameter} must be OutputBounds, SlopeBounds or LinearConstraint "
            f"objects, got {type(constraint).__name__}."
        )
    output = constraint.output
    if isinstance(output, bool) or not isinstance(output, Integral):
        raise TypeError(
            f"{type(constraint).__name__}: output must be an int, got {output!r}."
        )
    if not 0 <= output < n_outputs:
        raise ValueError(
            f"A constraint of {parameter} names output {output}, but there are "
            f"{n_outputs} output(s)."
        )
    return int(output)


def reference_inputs(X, n_reference=100):
    """Inputs at which a learnt trajectory is referenced, from the training inputs.

    The one rule of the modulation's reference grid, of KMP's reference database
    and of the via-point checks.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_inputs)
        Training inputs.
    n_reference : int or None, default=100
        None: every distinct input row (for demonstrations on a common time grid,
        the grid). An int with one input that varies: that many evenly spaced
        points from the smallest to the largest input. Otherwise at most that many
        distinct input rows at evenly spaced ranks of their lexicographic order.

    Returns
    -------
    inputs : ndarray of shape (n_reference, n_inputs)
        Sorted (in time order for a time input).
    """
    distinct = np.unique(X, axis=0)
    if n_reference is None:
        return distinct
    if X.shape[1] == 1 and distinct.shape[0] > 1:
        return np.linspace(distinct[0, 0], distinct[-1, 0], n_reference)[:, None]
    if distinct.shape[0] <= n_reference:
        return distinct
    ranks = np.linspace(0, distinct.shape[0] - 1, n_reference)
    return distinct[np.unique(np.round(ranks).astype(np.intp))]


def _as_float(values, name):
    if np.iscomplexobj(values):
        raise ValueError(f"{name} must be real, got complex values.")
    try:
        return np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric: {exc}") from exc


def check_via_points(
    via_inputs,
    via_outputs,
    n_inputs,
    n_outputs,
    names=("via_inputs", "via_outputs"),
    *,
    require_output=False,
):
    """Validate via-points against the dimensions of the training data.

    The one check of the via-points of every estimator: the modulator, the
    superposition's keypoints and the baselines' conditioning.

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
    require_output : bool, default=False
        Reject a via-point whose outputs are all NaN (it asks nothing).

    Returns
    -------
    via_inputs : ndarray of shape (n_via, n_inputs)
    via_outputs : ndarray of shape (n_via, n_outputs)

    Raises
    ------
    ValueError
        If only one of the two is given, a shape disagrees, an input is not finite,
        an output is infinite, or (``require_output``) a via-point has no output.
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
    if require_output:
        unconstrained = np.flatnonzero(np.all(np.isnan(outputs), axis=1))
        if unconstrained.size:
            raise ValueError(
                f"via-point(s) {unconstrained.tolist()} have no desired output "
                "(all NaN)."
            )
    return inputs, outputs
