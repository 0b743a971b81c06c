"""The interval type-2 Takagi-Sugeno model of one output dimension, Eqs. (1)-(19).

Notation (EQUATIONS.md): ``K`` training samples with inputs ``s ∈ R^I`` and one output
``ξ``; ``L`` rules; ``S = [1, sᵀ]`` the regressors of a local model; ``μ_l`` type-1
memberships, ``[lo μ_l, up μ_l]`` interval memberships, ``Δμ_l`` their spread;
``a̲_l, ā_l`` the lower and upper coefficient vectors (length ``I + 1``).

A fitted model is a :class:`Type2FuzzyModel`: plain arrays, from which later
wrappers (via-point modulation, collision avoidance) derive new models without
refitting. The functions here compute the pieces of its antecedent identification
(Eqs. 8-10, 15) and the reproduction of one model (Eqs. 15-19, through
:class:`~t2fmp_sklearn.fuzzy.ModelStack`), vectorised over samples and rules; the
consequents are in :mod:`~t2fmp_sklearn.fuzzy._consequents`. NumPy alone.

References
----------
.. [1] R. Babuška, "Fuzzy Modeling for Control", Kluwer, 1998 (the projection of
   G-K antecedents, ch. 5).
"""

from typing import NamedTuple

import numpy as np

from ._intervals import INTERVALS
from ._stack import ModelStack


class Type2FuzzyModel(NamedTuple):
    """One fitted interval type-2 fuzzy model (the model of one output dimension).

    Rule ``l``: IF ``s`` is ``C̃_l`` THEN ``ξ̃_l = [a̲_l · [1; s], ā_l · [1; s]]``
    (Eqs. (1)-(2)).

    Attributes
    ----------
    centers : ndarray of shape (n_rules, n_inputs + 1)
        Cluster centres ``c_l = [s_c,l; ξ_c,l]`` in the joint input-output space.
    covariances : ndarray of shape (n_rules, n_inputs + 1, n_inputs + 1)
        Fuzzy covariances ``F_l`` (Eq. (7)); ``covariances[:, -1, -1]`` is ``f_l``,
        the output variance used in Eqs. (10) and (19).
    norm_matrices : ndarray of shape (n_rules, n_inputs + 1, n_inputs + 1)
        Norm-inducing matrices ``A_l`` (Eq. (6)).
    input_norms : ndarray of shape (n_rules, n_inputs, n_inputs)
        The matrices ``Â_l`` of the input-space distance of Eq. (15).
    membership_spread : ndarray of shape (n_rules,)
        ``Δμ_l`` of Eqs. (8), (9) and (16).
    lower_coef : ndarray of shape (n_rules, n_inputs + 1)
        ``a̲_l = [a̲_l0, a̲_l1, ..., a̲_lI]`` (intercept first).
    upper_coef : ndarray of shape (n_rules, n_inputs + 1)
        ``ā_l``.
    pinned : ndarray of shape (n_rules,) of bool
        Rules that must be matched exactly where they are crisp (the via-point rules
        of trajectory modulation). Near a pinned rule the membership spreads of the
        other rules are damped (see :func:`~t2fmp_sklearn.fuzzy.interval_memberships`).
    fuzzifier : float
        ``m`` of Eqs. (5) and (15).
    interval : {"proportional", "smooth-clip", "clip"}, default="proportional"
        How the interval memberships are formed from ``μ`` and ``Δμ``
        (:mod:`~t2fmp_sklearn.fuzzy._intervals`); ``"clip"`` is Eq. (9) as printed.
    softening : ndarray of shape (n_rules,) or None, default=None
        ``δ_l >= 0`` added to the squared input distance of Eq. (15),
        ``D_l + δ_l``; None (or zeros) is Eq. (15) as printed.
    band_coef : ndarray of shape (n_rules, n_inputs + 1) or None, default=None
        The calibrated band (:mod:`~t2fmp_sklearn.fuzzy._band`): row ``l`` holds
        ``[v_l, u_l1, ..., u_lI] >= 0``, the output variance of rule ``l`` and its
        input-uncertainty variances, so that ``σ²(s) = Σ_l μ_l(s) (v_l + Σ_i u_li
        (∂ξ/∂s_i)²)``. None: the band of Eq. (19), ``Σ_l μ_l(s) f_l``.
    band_conditioning : ndarray of shape (n_rules, n_rules) or None, default=None
        ``M`` of a band conditioned on exact via-points: the band above times
        ``1 - φ(s)ᵀ M φ(s)`` with ``φ = μ / ‖μ‖`` (zero at each via-point). None:
        unconditioned.
    """

    centers: np.ndarray
    covariances: np.ndarray
    norm_matrices: np.ndarray
    input_norms: np.ndarray
    membership_spread: np.ndarray
    lower_coef: np.ndarray
    upper_coef: np.ndarray
    pinned: np.ndarray
    fuzzifier: float
    interval: str = INTERVALS[0]
    softening: np.ndarray | None = None
    band_coef: np.ndarray | None = None
    band_conditioning: np.ndarray | None = None

    @property
    def n_rules(self):
        """Number of rules ``L``."""
        return self.centers.shape[0]


def antecedent_norms(covariances, norm_matrices, n_inputs, antecedent="marginal"):
    """The input-space norms ``Â_l`` of Eq. (15).

    Parameters
    ----------
    covariances : ndarray of shape (n_rules, n_inputs + 1, n_inputs + 1)
        Fuzzy covariances ``F_l``.
    norm_matrices : ndarray of shape (n_rules, n_inputs + 1, n_inputs + 1)
        Norm-inducing matrices ``A_l``.
    n_inputs : int
        ``I``.
    antecedent : {"paper", "marginal"}, default="marginal"
        ``"paper"``: ``Â_l`` is ``A_l`` without its last row and column, as printed
        in Eq. (15) (for a 1-D input this is the precision of ``s`` *given*
        ``ξ``, so clusters on steep trajectory segments become narrow in time);
        ``"marginal"``: the G-K norm of the input marginal of each cluster,
        ``det(F_ss)^(1/I) F_ss^(-1)``, which measures inputs by the spread of the
        cluster's inputs alone (the usual projection of G-K antecedents, [1]).

    Returns
    -------
    input_norms : ndarray of shape (n_rules, n_inputs, n_inputs)
    """
    if antecedent == "paper":
        return np.ascontiguousarray(norm_matrices[:, :n_inputs, :n_inputs])
    marginal = covariances[:, :n_inputs, :n_inputs]
    eigenvalues, eigenvectors = np.linalg.eigh(marginal)
    eigenvalues = np.maximum(eigenvalues, eigenvalues[:, -1:] * 1e-15)
    gain = np.exp(np.mean(np.log(eigenvalues), axis=1))
    return np.einsum(
        "lij,lj,lkj->lik", eigenvectors, gain[:, None] / eigenvalues, eigenvectors
    )


def membership_softening(model, softening):
    """Softening ``δ_l`` of the input distances of Eq. (15) for given antecedents.

    ``δ_l = κ tr(Â_l F_ss,l) / I``: ``κ`` times the mean squared input distance, per
    input, of the cluster's own data from its centre (``F_ss,l`` the input block of
    the fuzzy covariance, Eq. (7)). The memberships then measure how far an input is
    from the cluster's data rather than from its centre alone: they are no longer
    flat (equal to one) at every centre, so the blend of Eq. (18) does not follow
    each local line up to its centre and turn sharply in between, and two centres
    close in input no longer switch over a short interval.

    Parameters
    ----------
    model : Type2FuzzyModel
        Antecedents (centres, covariances, input norms).
    softening : float
        ``κ >= 0``; 0 gives Eq. (15) as printed.

    Returns
    -------
    delta : ndarray of shape (n_rules,) or None
        None for ``κ = 0``.
    """
    if softening == 0.0:
        return None
    n_inputs = model.input_norms.shape[1]
    inputs = model.covariances[:, :n_inputs, :n_inputs]
    spread = np.einsum("lij,lji->l", model.input_norms, inputs) / n_inputs
    return softening * np.maximum(spread, 0.0)


def membership_spread(memberships, alignment):
    """``Δμ_l`` of Eq. (8): the mean half-range of the memberships at aligned points.

    ``Δμ_l = (1/N) Σ_n (max_h μ_l(d[n,h]) - min_h μ_l(d[n,h])) / 2``, where the samples
    sharing an alignment label ``n`` are the ``H`` demonstrations' points at the same
    position along the trajectory. Labels held by a single sample are skipped.

    Parameters
    ----------
    memberships : ndarray of shape (n_samples, n_rules)
        Type-1 memberships of the training data (Eq. (5)).
    alignment : ndarray of shape (n_samples,) of int
        Alignment label of each sample.

    Returns
    -------
    spread : ndarray of shape (n_rules,)
        In [0, 0.5]; zeros when no label is shared.
    """
    order = np.argsort(alignment, kind="stable")
    labels, starts, counts = np.unique(
        alignment[order], return_index=True, return_counts=True
    )
    shared = counts > 1
    if not shared.any():
        return np.zeros(memberships.shape[1])
    sorted_memberships = memberships[order]
    highest = np.maximum.reduceat(sorted_memberships, starts, axis=0)[shared]
    lowest = np.minimum.reduceat(sorted_memberships, starts, axis=0)[shared]
    return np.mean(highest - lowest, axis=0) / 2.0


def output_spread(memberships, covariances):
    """Per-datum output spread ``Δξ(k) = Σ_l μ_l(d(k)) sqrt(f_l)``, Eq. (10).

    Parameters
    ----------
    memberships : ndarray of shape (n_samples, n_rules)
        Type-1 memberships of the training data.
    covariances : ndarray of shape (n_rules, n_inputs + 1, n_inputs + 1)
        Fuzzy covariances; ``f_l`` is their last diagonal element.

    Returns
    -------
    spread : ndarray of shape (n_samples,)
    """
    return memberships @ np.sqrt(np.maximum(covariances[:, -1, -1], 0.0))


def type2_weights(model, X):
    """Type-1 memberships and the normalised lower and upper weights at ``X``.

    Eqs. (15), (16) and the normalisation of Eq. (18), with the spread damping near
    pinned rules.

    Parameters
    ----------
    model : Type2FuzzyModel
    X : ndarray of shape (n_samples, n_inputs)

    Returns
    -------
    memberships, lower_weights, upper_weights : ndarray of shape (n_rules, n_samples)
        The weights of each sample sum to one.
    """
    memberships, weights, _, _ = ModelStack([model]).interval_weights(X)
    return memberships[0], weights[0, 0], weights[1, 0]


def predict_model(model, X, return_std=False):
    """Output of one type-2 fuzzy model, Eqs. (15)-(18), and its band.

    ``ξ = Σ_l lo μ̃_l lo ξ_l / (2 Σ_l lo μ̃_l) + Σ_l up μ̃_l up ξ_l / (2 Σ_l up μ̃_l)``.

    Parameters
    ----------
    model : Type2FuzzyModel
    X : ndarray of shape (n_samples, n_inputs)
    return_std : bool, default=False
        Also return the band: the calibrated one where the model has
        ``band_coef`` (:mod:`~t2fmp_sklearn.fuzzy._band`), else ``sqrt(Σ_l μ_l(s)
        f_l)``, the output standard deviation of the membership-weighted cluster
        covariance of Eq. (19).

    Returns
    -------
    y : ndarray of shape (n_samples,)
    std : ndarray of shape (n_samples,), only if ``return_std``
    """
    from ._ruleset import RuleSet  # the rule set packs this module's models

    result = RuleSet([model]).predict(X, return_std)
    if return_std:
        return result[0][:, 0], result[1][:, 0]
    return result[:, 0]
