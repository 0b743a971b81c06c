"""Input checks shared by the estimators of several subpackages.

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


def check_groups(groups, n_samples):
    """Demonstration labels: one sortable label per sample, or None.

    Parameters
    ----------
    groups : array-like of shape (n_samples,) or None
    n_samples : int

    Returns
    -------
    groups : ndarray of shape (n_samples,) or None
    """
    if groups is None:
        return None
    groups = np.asarray(groups)
    if groups.shape != (n_samples,):
        raise ValueError(
            f"groups must have shape ({n_samples},) like X, got {groups.shape}."
        )
    if groups.dtype.kind == "f" and not np.all(np.isfinite(groups)):
        raise ValueError("groups must not contain NaN or infinity.")
    if groups.dtype.kind == "O" and any(g is None for g in groups.tolist()):
        raise ValueError("groups must not contain None.")
    try:
        np.unique(groups)
    except TypeError as exc:
        raise TypeError(
            "groups must hold labels of one kind (all numbers or all strings), "
            f"which can be sorted ({exc})."
        ) from exc
    return groups


def check_positive_weights(sample_weight, n_clusters):
    """At least ``n_clusters`` samples of positive weight, for the clustering.

    Parameters
    ----------
    sample_weight : ndarray of shape (n_samples,)
        Non-negative weights.
    n_clusters : int
    """
    n_positive = int(np.count_nonzero(sample_weight > 0))
    if n_positive < n_clusters:
        raise ValueError(
            f"sample_weight has {n_positive} positive weight(s); the clustering "
            f"into n_clusters={n_clusters} clusters needs at least as many samples "
            "of positive weight."
        )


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
