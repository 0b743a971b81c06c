"""The rule base of a modulated model: Eqs. (20)-(21) and Step 2 of Algorithm 2.

For each output model and each via-point that fixes that output:

1. Eq. (20): the learned rule whose centre input is nearest to ``ŝ`` (Euclidean).
2. Eq. (21): if it lies within ``ζ``, the via-point replaces it (its rule is
   removed); otherwise the via-point is inserted. A learned rule is replaced by one
   via-point at most (the closest); via-point rules are never replaced.
3. Step 2: the new rule, centred at ``[ŝ; ξ̂_r]``, takes the norm matrices ``A``
   and ``Â`` of that nearest learned rule (its range of influence), divided by
   ``via_width²`` (``via_width = 1``: the paper's Step 2).

A via-point rule is crisp: ``pinned``, without softening, so that its membership
is 1 at its input and the spreads of every rule are damped around it; the output
there is the rule's own local output, which Eq. (22) makes pass through the
via-point (:mod:`~t2fmp_sklearn.primitives._via_rules`).
"""

import numpy as np
from scipy.spatial.distance import cdist

from ..fuzzy import Type2FuzzyModel

#: The solutions of the under-determined Eq. (22) (``via_coef``), the default first.
VIA_COEF = ("smooth", "global", "min_divergence", "tangent", "nearest", "min_norm")

#: ``threshold="auto"``: ζ is this fraction of the median spacing of the centres.
AUTO_THRESHOLD_FRACTION = 0.25


def centre_spacing(centre_inputs):
    """Median distance from each centre's input to the nearest other centre's input.

    Parameters
    ----------
    centre_inputs : ndarray of shape (n_rules, n_inputs)
        Input parts ``s_c,l`` of the cluster centres.

    Returns
    -------
    spacing : float
        0 for a single rule.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.primitives import centre_spacing
    >>> centre_spacing(np.array([[0.0], [1.0], [3.0]]))
    1.0
    """
    if centre_inputs.shape[0] < 2:
        return 0.0
    distances = cdist(centre_inputs, centre_inputs)
    np.fill_diagonal(distances, np.inf)
    return float(np.median(distances.min(axis=1)))


def nearest_rules(via_inputs, centre_inputs, tolerance=0.0):
    """The centre nearest to each via-point's input, Eq. (20) (Euclidean distance).

    Parameters
    ----------
    via_inputs : ndarray of shape (n_via, n_inputs)
        ``ŝ(i)``.
    centre_inputs : ndarray of shape (n_rules, n_inputs)
        ``s_c,l`` of the candidate rules.
    tolerance : float, default=0.0
        Distance under which a centre coincides with a via-point's input.

    Returns
    -------
    nearest : ndarray of shape (n_via,) of int
        Index of the nearest centre.
    distance : ndarray of shape (n_via,)
        Its distance.
    coincident : ndarray of shape (n_rules,) of bool
        Centres within ``tolerance`` of the input of a via-point.
    """
    if via_inputs.shape[1] == 1:  # a time input: no need for cdist's checks
        distances = np.abs(via_inputs - centre_inputs.T)
    else:
        distances = cdist(via_inputs, centre_inputs)
    nearest = distances.argmin(axis=1)
    coincident = np.any(distances <= tolerance, axis=0)
    return nearest, distances[np.arange(len(nearest)), nearest], coincident


def replacements(nearest, distance, threshold):
    """Which via-points replace their nearest rule, Eq. (21).

    A via-point within ``threshold`` of its nearest centre replaces that rule. When
    several claim the same rule, the closest replaces it (the first one on ties) and
    the others are inserted, so that every via-point keeps a rule of its own.

    Parameters
    ----------
    nearest : ndarray of shape (n_via,) of int
    distance : ndarray of shape (n_via,)
    threshold : float
        ``ζ``.

    Returns
    -------
    replace : ndarray of shape (n_via,) of bool

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.primitives import replacements
    >>> replacements(np.array([0, 0, 1]), np.array([0.2, 0.1, 0.5]), 0.3)
    array([False,  True, False])
    """
    within = distance <= threshold
    if not within.any():  # every via-point is inserted
        return within
    order = np.argsort(distance, kind="stable")
    candidates = order[within[order]]
    # The first (closest) candidate of each rule, by a stable sort on the rule.
    claimed = nearest[candidates]
    by_rule = np.argsort(claimed, kind="stable")
    first = np.ones(len(candidates), dtype=bool)
    first[1:] = claimed[by_rule[1:]] != claimed[by_rule[:-1]]
    replace = np.zeros(len(nearest), dtype=bool)
    replace[candidates[by_rule[first]]] = True
    return replace


def insert_via_rules(
    model,
    via_inputs,
    via_values,
    nearest,
    replace,
    remove=None,
    *,
    coefficients=None,
    width=1.0,
):
    """The modulated rule base: Eq. (21) and Step 2 of Algorithm 2 of [1].

    The replaced rules are removed; one pinned rule per via-point is appended,
    centred at ``[ŝ; ξ̂_r]``, with the norm matrices of its nearest rule divided by
    ``width²``, no softening, ``Δμ = 0`` and the covariance of its nearest rule
    with the output row and column set to zero (no output variance in Eq. (19)
    where the output is prescribed).

    Parameters
    ----------
    model : Type2FuzzyModel
        The learned model of one output.
    via_inputs : ndarray of shape (n_via, n_inputs)
    via_values : ndarray of shape (n_via,)
        ``ξ̂_r(i)``, finite.
    nearest : ndarray of shape (n_via,) of int
        Nearest rule of each via-point (Eq. (20)).
    replace : ndarray of shape (n_via,) of bool
        Eq. (21).
    remove : ndarray of shape (n_rules,) of bool, default=None
        Further rules to remove (learned rules centred exactly at a via-point's
        input besides the replaced one: they would share its crisp membership).
    coefficients : ndarray of shape (n_via, n_inputs + 1), default=None
        Coefficients ``a`` of the via rules (lower = upper); None: those of the
        nearest rules' centres, as placeholders.
    width : float, default=1.0
        Range of influence of a via rule relative to its nearest rule (the norms
        are divided by ``width²``).

    Returns
    -------
    modulated : Type2FuzzyModel
        The kept rules first (in their order), then the via-point rules in the order
        of ``via_inputs``.
    keep : ndarray of shape (n_rules,) of bool
        The learned rules kept.
    """
    keep = np.ones(model.n_rules, dtype=bool) if remove is None else ~remove
    keep[nearest[replace]] = False
    n_via = len(via_values)
    # The kept rules, then a copy of each via-point's nearest rule, edited below.
    rules = np.concatenate([np.flatnonzero(keep), nearest])
    via = slice(len(rules) - n_via, None)
    centers = model.centers[rules]
    centers[via, :-1] = via_inputs
    centers[via, -1] = via_values
    covariances = model.covariances[rules]
    covariances[via, -1, :] = 0.0
    covariances[via, :, -1] = 0.0
    norm_matrices = model.norm_matrices[rules]
    input_norms = model.input_norms[rules]
    if width != 1.0:
        norm_matrices[via] /= width**2
        input_norms[via] /= width**2
    spread = model.membership_spread[rules]
    spread[via] = 0.0
    if coefficients is None:
        coefficients = 0.5 * (model.lower_coef[nearest] + model.upper_coef[nearest])
    lower = model.lower_coef[rules]
    lower[via] = coefficients
    upper = model.upper_coef[rules]
    upper[via] = coefficients
    pinned = model.pinned[rules]
    pinned[via] = True
    softening = model.softening
    if softening is not None:  # crisp at its input: no softening
        softening = softening[rules]
        softening[via] = 0.0
    band_coef = model.band_coef
    if band_coef is not None:  # no variance at a via-point: the band closes there
        band_coef = band_coef[rules]
        band_coef[via] = 0.0
    modulated = Type2FuzzyModel(
        centers=centers,
        covariances=covariances,
        norm_matrices=norm_matrices,
        input_norms=input_norms,
        membership_spread=spread,
        lower_coef=lower,
        upper_coef=upper,
        pinned=pinned,
        fuzzifier=model.fuzzifier,
        interval=model.interval,
        softening=softening,
        band_coef=band_coef,
    )
    return modulated, keep


def via_structure(model, via_inputs, threshold, tolerance):
    """Eqs. (20)-(21) for one output model: nearest rules, replacements, removals.

    Pinned rules of ``model`` (via rules of an earlier modulation) are never
    replaced.

    Parameters
    ----------
    model : Type2FuzzyModel
    via_inputs : ndarray of shape (n_via, n_inputs)
        Distinct via-point inputs.
    threshold : float
        ``ζ``.
    tolerance : float
        Distance under which a centre coincides with a via-point's input.

    Returns
    -------
    nearest : ndarray of shape (n_via,) of int
        Index in ``model`` of each via-point's nearest rule, Eq. (20).
    replace : ndarray of shape (n_via,) of bool
        Eq. (21).
    remove : ndarray of shape (n_rules,) of bool
        Learned rules centred at a via-point's input (removed as well).
    """
    n_inputs = via_inputs.shape[1]
    if model.pinned.any():
        candidates = np.flatnonzero(~model.pinned)
        nearest, distance, coincident = nearest_rules(
            via_inputs, model.centers[candidates, :n_inputs], tolerance
        )
        nearest = candidates[nearest]
        remove = np.zeros(model.n_rules, dtype=bool)
        remove[candidates[coincident]] = True
    else:
        nearest, distance, remove = nearest_rules(
            via_inputs, model.centers[:, :n_inputs], tolerance
        )
    return nearest, replacements(nearest, distance, threshold), remove
