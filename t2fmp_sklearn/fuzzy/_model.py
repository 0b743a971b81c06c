"""The interval type-2 Takagi-Sugeno model of one output dimension, Eqs. (1)-(19).

Notation (EQUATIONS.md): ``K`` training samples with inputs ``s ∈ R^I`` and one output
``ξ``; ``L`` rules; ``S = [1, sᵀ]`` the regressors of a local model; ``μ_l`` type-1
memberships, ``[lo μ_l, up μ_l]`` interval memberships, ``Δμ_l`` their spread;
``a̲_l, ā_l`` the lower and upper coefficient vectors (length ``I + 1``).

A fitted model is a :class:`Type2FuzzyModel`: plain arrays that later wrappers
(via-point modulation, collision avoidance) copy and edit without refitting. The
functions here compute its reproduction (Eqs. 15-19) and the pieces of its
identification (Eqs. 8-12), vectorised over samples and rules.

References
----------
.. [1] D. Sun, Q. Liao, A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives for
   Imitation Learning", IEEE Transactions on Robotics.
.. [2] R. Babuška, "Fuzzy Modeling for Control", Kluwer, 1998 (global and local
   least-squares estimation of Takagi-Sugeno consequents, ch. 5).
"""

import copy
from typing import NamedTuple

import numpy as np
import scipy.linalg
from sklearn.utils import gen_batches

from .._fuzzy_math import block_memberships, norm_factors
from ..utils import single_blas_thread
from ._derivatives import output_derivatives, weight_derivatives
from ._intervals import INTERVALS, LOWER_FLOOR, undamped_bounds


class Type2FuzzyModel(NamedTuple):
    """One fitted interval type-2 fuzzy model (the model of one output dimension).

    Rule ``l``: IF ``s`` is ``C̃_l`` THEN ``ξ̃_l = [a̲_l · [1; s], ā_l · [1; s]]``
    (Eqs. (1)-(2) of [1]).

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
        in Eq. (15) of [1] (for a 1-D input this is the precision of ``s`` *given*
        ``ξ``, so clusters on steep trajectory segments become narrow in time);
        ``"marginal"``: the G-K norm of the input marginal of each cluster,
        ``det(F_ss)^(1/I) F_ss^(-1)``, which measures inputs by the spread of the
        cluster's inputs alone (the usual projection of G-K antecedents, [2]).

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


class ModelStack:
    """The models of several outputs packed for one vectorised reproduction pass.

    The rules of all models are laid out as arrays of shape
    ``(n_models, n_rules_max, ...)``; models with fewer rules are padded with rules
    at infinite distance (zero membership, zero coefficients), so that every sum
    over a model's rules is a sum over one axis. Everything that does not depend on
    the query (the whitening of the input norms, the stacked coefficients) is
    computed once here.

    Parameters
    ----------
    models : sequence of Type2FuzzyModel
        Models with the same number of inputs.
    """

    #: Rule-sample elements per block of samples, so that temporaries stay in cache.
    block_elements = 1 << 15

    def __init__(self, models):
        self.models = tuple(models)
        n_inputs = self.models[0].input_norms.shape[1]
        n_rules = max(m.n_rules for m in self.models)
        self.n_inputs = n_inputs
        self.shape = (len(self.models), n_rules)
        p = n_inputs + 1
        # Every per-rule field side by side in one table per model, padded to
        # n_rules rows: a handful of array operations whatever the number of models.
        # Columns: real, centre (I), norm (I·I), Δμ, a̲ (p), ā (p), f, pinned, δ.
        width = 1 + n_inputs + n_inputs**2 + 1 + 2 * p + 3
        table = np.zeros(self.shape + (width,))
        table[:, :, 1 + n_inputs : 1 + n_inputs + n_inputs**2] = np.eye(
            n_inputs
        ).ravel()
        for r, m in enumerate(self.models):
            table[r, : m.n_rules] = np.column_stack(
                [
                    np.ones(m.n_rules),
                    m.centers[:, :n_inputs],
                    m.input_norms.reshape(m.n_rules, -1),
                    m.membership_spread,
                    m.lower_coef,
                    m.upper_coef,
                    m.covariances[:, -1, -1],
                    m.pinned,
                    np.zeros(m.n_rules) if m.softening is None else m.softening,
                ]
            )
        columns = np.cumsum([0, 1, n_inputs, n_inputs**2, 1, p, p, 1, 1, 1])
        real, centers, norms, spread, lower, upper, variance, pinned, soft = (
            table[:, :, a:b] for a, b in zip(columns[:-1], columns[1:], strict=True)
        )
        real = real[:, :, 0] > 0.0
        factors = norm_factors(norms.reshape(self.shape + (n_inputs, n_inputs)))
        transposed = factors.transpose(0, 1, 3, 2)  # rows: whitened axes
        offsets = np.einsum("rlij,rlj->rli", transposed, centers)
        transposed = np.where(real[:, :, None, None], transposed, 0.0)
        offsets[~real] = np.inf  # 0 · x - inf: padding rules are infinitely far
        self.real = real
        self.softening = np.where(real, soft[:, :, 0], 0.0)[:, :, None]
        self.any_softening = bool(np.any(self.softening > 0.0))
        self.factors_t = transposed
        self.input_norms = np.where(
            real[:, :, None, None],
            norms.reshape(self.shape + (n_inputs, n_inputs)),
            0.0,
        )
        self.projection = transposed.reshape(-1, n_inputs)
        self.offsets = offsets.reshape(-1, 1)
        self.spread = spread
        # The signed spreads of the lower and upper memberships, and the matching
        # coefficients, stacked on a leading axis of two: one operation for both.
        self.signed_spread = np.stack([-spread, spread])
        self.coef_t = np.ascontiguousarray(
            np.stack([lower, upper]).transpose(0, 1, 3, 2)
        )
        self.variance = np.maximum(variance, 0.0)
        self.pinned = pinned
        self.any_pinned = bool(pinned.any())
        exponents = np.array([1.0 / (m.fuzzifier - 1.0) for m in self.models])
        self.exponent = (
            float(exponents[0])
            if np.all(exponents == exponents[0])
            else exponents[:, None, None]
        )
        kinds = np.array([m.interval for m in self.models])
        unknown = set(kinds.tolist()) - set(INTERVALS)
        if unknown:
            raise ValueError(
                f"Unknown interval construction(s) {sorted(unknown)}; expected one "
                f"of {list(INTERVALS)}."
            )
        self._kind_groups = tuple(
            (kind, np.flatnonzero(kinds == kind)) for kind in dict.fromkeys(kinds)
        )

    def kind_groups(self):
        """``(interval construction, indices of its models)`` pairs."""
        return self._kind_groups

    def with_coefficients(self, models):
        """This stack for models that differ from its own in their coefficients only.

        Everything that depends on the antecedents (the whitened norms, the spreads,
        the softening) is shared, so that re-estimating the consequents on fixed
        antecedents (trajectory modulation) does not pack the rules again.

        Parameters
        ----------
        models : sequence of Type2FuzzyModel
            One per model of this stack, with the same antecedents (not checked
            beyond the number of rules) and new ``lower_coef`` and ``upper_coef``.

        Returns
        -------
        stack : ModelStack
        """
        models = tuple(models)
        if len(models) != len(self.models) or any(
            new.n_rules != old.n_rules
            for new, old in zip(models, self.models, strict=True)
        ):
            raise ValueError("with_coefficients needs models with the same rules.")
        coef = np.zeros((2, self.shape[0], self.n_inputs + 1, self.shape[1]))
        for r, model in enumerate(models):
            coef[0, r, :, : model.n_rules] = model.lower_coef.T
            coef[1, r, :, : model.n_rules] = model.upper_coef.T
        stack = copy.copy(self)
        stack.models = models
        stack.coef_t = coef
        return stack

    def is_for(self, models):
        """Whether this stack was built from exactly these model objects."""
        return len(models) == len(self.models) and all(
            a is b for a, b in zip(models, self.models, strict=True)
        )

    def memberships(self, X):
        """Type-1 memberships (Eq. (15)) of each model's rules.

        Returns
        -------
        memberships : ndarray of shape (n_models, n_rules_max, n_samples)
        """
        whitened = self.projection @ X.T
        whitened -= self.offsets
        whitened *= whitened
        distances = whitened.reshape(*self.shape, self.n_inputs, -1)
        distances = distances[:, :, 0] if self.n_inputs == 1 else distances.sum(axis=2)
        if self.any_softening:
            distances += self.softening
        return block_memberships(distances, self.exponent)

    def intervals(self, X):
        """Memberships, interval memberships and their sums (Eqs. (15), (16), (18)).

        Each model's interval construction, with the damping near pinned rules
        (:func:`~t2fmp_sklearn.fuzzy.interval_memberships`). Where every lower
        membership of a model is zero, the lower term of Eq. (18) would be 0/0; the
        lower memberships carry a floor ``LOWER_FLOOR · μ`` (1e-12 of the type-1
        memberships), so that the lower term tends to the type-1 blend there.

        Returns
        -------
        memberships : ndarray of shape (n_models, n_rules_max, n_samples)
        bounds : ndarray of shape (2, n_models, n_rules_max, n_samples)
            The lower (``bounds[0]``) and upper (``bounds[1]``) memberships.
        totals : ndarray of shape (2, n_models, 1, n_samples)
            Their sums over the rules of each model.
        """
        memberships = self.memberships(X)
        damping = 1.0
        if self.any_pinned:
            pinned = np.sum(memberships * self.pinned, axis=1, keepdims=True)
            damping = np.clip(1.0 - pinned, 0.0, 1.0)
        if len(self._kind_groups) == 1:
            bounds = self._bounds(
                self._kind_groups[0][0],
                memberships,
                damping,
                self.spread,
                self.signed_spread,
            )
        else:
            bounds = np.empty((2,) + memberships.shape)
            for kind, models in self._kind_groups:
                bounds[:, models] = self._bounds(
                    kind,
                    memberships[models],
                    damping if np.ndim(damping) == 0 else damping[models],
                    self.spread[models],
                    self.signed_spread[:, models],
                )
        return memberships, bounds, bounds.sum(axis=2, keepdims=True)

    @staticmethod
    def _bounds(kind, memberships, damping, spread, signed_spread):
        """Lower and upper memberships of one construction, shape (2, ...)."""
        if kind == "clip":
            # max(0, μ - cΔμ) and min(1, μ + cΔμ) at once: μ - cΔμ <= 1, μ + cΔμ >= 0.
            bounds = memberships + signed_spread * damping
            np.clip(bounds, 0.0, 1.0, out=bounds)
            # A floor of LOWER_FLOOR · μ keeps the lower term of Eq. (18) defined
            # where every μ_l <= Δμ_l and continuous across that region's border.
            np.maximum(bounds[0], LOWER_FLOOR * memberships, out=bounds[0])
            return bounds
        if kind == "proportional" and not np.ndim(damping):
            # [(1 - Δμ) μ, (1 - Δμ) μ + Δμ] in place: the hot path of predict.
            bounds = np.empty((2,) + memberships.shape)
            np.multiply(memberships, 1.0 - spread, out=bounds[1])
            np.multiply(memberships, LOWER_FLOOR, out=bounds[0])
            bounds[0] += bounds[1]
            bounds[1] += spread
            return bounds
        bounds = undamped_bounds(memberships, spread, kind)
        if np.ndim(damping):  # (1 - c) μ + c b_0, exact where c = 1
            bounds *= damping
            bounds += (1.0 - damping) * memberships
        bounds[0] += LOWER_FLOOR * memberships
        return bounds

    def weight_derivatives(self, X, order=2):
        """Normalised interval weights of Eq. (18) and their input derivatives.

        See :func:`~t2fmp_sklearn.fuzzy._derivatives.weight_derivatives`.
        """
        return weight_derivatives(self, X, order)

    def predict_derivatives(self, X, order=2):
        """Outputs of all models and their derivatives in the inputs, analytic.

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_inputs)
        order : {0, 1, 2}, default=2

        Returns
        -------
        derivatives : list of ndarray
            ``Y`` of shape (n_samples, n_models), then ``dY`` of shape (n_samples,
            n_models, n_inputs) and ``d2Y`` of shape (n_samples, n_models, n_inputs,
            n_inputs), up to ``order``.
        """
        n_samples = X.shape[0]
        rows = max(
            64,
            self.block_elements
            // (
                int(np.prod(self.shape))
                * (1 + self.n_inputs * (order > 0) + self.n_inputs**2 * (order > 1))
            ),
        )
        if n_samples <= rows:
            return output_derivatives(self, X, order)
        blocks = [
            output_derivatives(self, X[b], order) for b in gen_batches(n_samples, rows)
        ]
        return [np.concatenate([blk[i] for blk in blocks]) for i in range(order + 1)]

    def predict(self, X, return_std=False):
        """Outputs of all models, Eqs. (15)-(18), and the band of Eq. (19).

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_inputs)
        return_std : bool, default=False

        Returns
        -------
        y : ndarray of shape (n_samples, n_models)
        std : ndarray of shape (n_samples, n_models), only if ``return_std``
        """
        n_samples = X.shape[0]
        rows_per_block = max(256, self.block_elements // int(np.prod(self.shape)))
        if n_samples <= rows_per_block:  # one block of small products
            return self._predict_block(X, return_std)
        y = np.empty((n_samples, self.shape[0]))
        std = np.empty_like(y) if return_std else None
        with single_blas_thread():
            for rows in gen_batches(n_samples, rows_per_block):
                block = self._predict_block(X[rows], return_std)
                if return_std:
                    y[rows], std[rows] = block
                else:
                    y[rows] = block
        return (y, std) if return_std else y

    def _predict_block(self, X, return_std):
        """:meth:`predict` on one block of samples."""
        memberships, bounds, totals = self.intervals(X)
        regressors = np.empty((self.n_inputs + 1, X.shape[0]))
        regressors[0] = 1.0
        regressors[1:] = X.T
        # Σ_l w_l (a_l · [1; s]) = (Σ_l w_l a_l) · [1; s]: contract the weights with
        # the coefficients (Eq. (17)) before the regressors, a smaller product.
        blended = np.matmul(self.coef_t, bounds)  # (2, n_models, n_inputs + 1, n)
        blended *= regressors
        y = (blended.sum(axis=2) / totals[:, :, 0]).sum(axis=0).T  # Eq. (18)
        y *= 0.5
        if not return_std:
            return y
        return y, np.sqrt(np.sum(memberships * self.variance, axis=1)).T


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
    memberships, bounds, totals = ModelStack([model]).intervals(X)
    weights = bounds / totals
    return memberships[0], weights[0, 0], weights[1, 0]


def predict_model(model, X, return_std=False):
    """Output of one type-2 fuzzy model, Eqs. (15)-(18), and its spread, Eq. (19).

    ``ξ = Σ_l lo μ̃_l lo ξ_l / (2 Σ_l lo μ̃_l) + Σ_l up μ̃_l up ξ_l / (2 Σ_l up μ̃_l)``.

    Parameters
    ----------
    model : Type2FuzzyModel
    X : ndarray of shape (n_samples, n_inputs)
    return_std : bool, default=False
        Also return ``sqrt(Σ_l μ_l(s) f_l)``, the output standard deviation of the
        membership-weighted cluster covariance of Eq. (19).

    Returns
    -------
    y : ndarray of shape (n_samples,)
    std : ndarray of shape (n_samples,), only if ``return_std``
    """
    result = ModelStack([model]).predict(X, return_std)
    if return_std:
        return result[0][:, 0], result[1][:, 0]
    return result[:, 0]


def _solve_spd(gram, rhs):
    """Solve ``gram x = rhs`` for a batch of symmetric PSD systems, ridge-guarded.

    A tiny ridge relative to each system's trace makes rank-deficient systems (a rule
    without weight, a constant input) return the minimum-norm-like solution instead
    of failing.
    """
    p = gram.shape[-1]
    ridge = 1e-10 * np.trace(gram, axis1=-2, axis2=-1) / p + np.finfo(float).tiny
    regularised = gram + ridge[..., None, None] * np.eye(p)
    return np.linalg.solve(regularised, rhs[..., None])[..., 0]


def local_consequents(regressors, weights, targets):
    """Weighted least squares per rule, Eq. (12) of [1].

    ``a_l = (Sᵀ W_l S)^(-1) Sᵀ W_l ξ`` with ``W_l = diag(weights[:, l])``.

    Parameters
    ----------
    regressors : ndarray of shape (n_samples, p)
        ``S``, rows ``[1, s(k)ᵀ]``.
    weights : ndarray of shape (n_samples, n_rules)
        Non-negative weights (the type-1 memberships, times sample weights).
    targets : ndarray of shape (n_samples,)
        ``ξ`` (or ``ξ ∓ Δξ`` for the lower and upper coefficients of Eq. (11)).

    Returns
    -------
    coef : ndarray of shape (n_rules, p)
    """
    # Sᵀ W_l for every rule, sample-minor: (n_rules, p, n_samples).
    weighted_t = np.ascontiguousarray(weights.T)[:, None, :] * regressors.T
    gram = weighted_t @ regressors
    rhs = weighted_t @ targets
    return _solve_spd(gram, rhs)


def global_design(regressors, lower_weights, upper_weights):
    """Design matrices of the type-reduced output, linear in the coefficients.

    Eq. (18) at the training inputs reads ``ξ = B_lo a̲ + B_up ā`` with
    ``B_lo[k, (l, i)] = lo w_l(s_k) S[k, i] / 2`` and likewise ``B_up``. They are
    returned transposed (sample-minor), the layout in which they are built and
    multiplied fastest.

    Parameters
    ----------
    regressors : ndarray of shape (n_samples, p)
    lower_weights, upper_weights : ndarray of shape (n_rules, n_samples)
        Normalised interval memberships (:func:`type2_weights`).

    Returns
    -------
    lower_design_t, upper_design_t : ndarray of shape (n_rules * p, n_samples)
        ``B_loᵀ`` and ``B_upᵀ``.
    """
    n_rules, n_samples = lower_weights.shape
    regressors_t = 0.5 * regressors.T  # (p, n_samples)
    lower = lower_weights[:, None, :] * regressors_t
    upper = upper_weights[:, None, :] * regressors_t
    return lower.reshape(-1, n_samples), upper.reshape(-1, n_samples)


def curvature_design(model, grid, mean, scale):
    """Design matrices of the output's Hessian in standardised inputs.

    With the antecedents fixed, the Hessian of Eq. (18) in ``z = (s - mean) /
    scale`` is linear in the coefficients (standardised, as in
    :func:`global_design`): ``∇²_z ξ = H_lo a̲ + H_up ā`` with, per rule ``l`` and
    bound ``b``, ``½ (∇²ω_bl f + ∇ω_bl a_zᵀ + a_z ∇ω_blᵀ)`` written on
    ``a = [a_0, a_z]`` (:mod:`~t2fmp_sklearn.fuzzy._derivatives`).

    Parameters
    ----------
    model : Type2FuzzyModel
        Antecedents (the coefficients are not used).
    grid : ndarray of shape (n_grid, n_inputs)
        Inputs, in data units, where the curvature is measured.
    mean, scale : ndarray of shape (n_inputs,)
        The standardisation ``z = (s - mean) / scale``.

    Returns
    -------
    lower_design, upper_design : ndarray of shape (n_grid * n_inputs**2, n_rules * p)
        Rows ordered (grid point, i, k); columns (rule, coefficient).
    """
    n_grid, n_inputs = grid.shape
    stack = ModelStack([model])
    w, gw, Hw = (a[:, 0] for a in stack.weight_derivatives(grid, order=2))
    gw = gw * scale[None, None, :, None]  # d/dz = scale · d/ds
    Hw = Hw * (scale[:, None] * scale[None, :])[None, None, :, :, None]
    z = (grid - mean) / scale
    n_rules = w.shape[1]
    p = n_inputs + 1
    design = np.zeros((2, n_grid, n_inputs, n_inputs, n_rules, p))
    design[..., 0] = Hw.transpose(0, 4, 2, 3, 1)
    design[..., 1:] = (
        Hw.transpose(0, 4, 2, 3, 1)[..., None] * z[None, :, None, None, None, :]
    )
    eye = np.eye(n_inputs)
    # ∇ω_i a_k + ∇ω_k a_i: the gradient joins the slope columns of both indices.
    grad = gw.transpose(0, 3, 2, 1)  # (2, n_grid, I, L)
    design[..., 1:] += grad[:, :, :, None, :, None] * eye[None, None, None, :, None, :]
    design[..., 1:] += grad[:, :, None, :, :, None] * eye[None, None, :, None, None, :]
    design *= 0.5
    design = design.reshape(2, n_grid * n_inputs**2, n_rules * p)
    return design[0], design[1]


def global_consequents(
    lower_design_t, upper_design_t, targets, offset, sample_weight=None, penalty=None
):
    """Centre coefficients by least squares on the type-reduced output.

    The lower and upper coefficients are ``a_l ∓ δ_l``, with the spreads ``δ_l``
    from the local estimation of Eqs. (10)-(12); the centres ``a`` minimise
    ``Σ_k w_k (ξ(k) - ξ̂(s_k))²`` over all rules at once ("global learning" of the
    consequents of a Takagi-Sugeno model, [2]), so that the model output, not each
    local model, fits the data.

    Parameters
    ----------
    lower_design_t, upper_design_t : ndarray of shape (n_rules * p, n_samples)
        From :func:`global_design`.
    targets : ndarray of shape (n_samples,)
    offset : ndarray of shape (n_rules * p,)
        ``δ`` flattened.
    sample_weight : ndarray of shape (n_samples,), default=None
    penalty : tuple of (ndarray, ndarray), default=None
        ``(G_p, r_p)`` of a quadratic penalty ``½ aᵀ G_p a - aᵀ r_p`` added to the
        objective (the curvature penalty of :func:`curvature_penalty`).

    Returns
    -------
    coef : ndarray of shape (n_rules * p,)
        The centre coefficients ``a`` flattened rule-major.
    gram : ndarray of shape (n_rules * p, n_rules * p)
        ``Bᵀ W B`` of the objective (for the constrained problem).
    rhs : ndarray of shape (n_rules * p,)
        ``Bᵀ W (ξ - offset term)``.
    """
    design_t = lower_design_t + upper_design_t
    residual_target = targets - offset @ (upper_design_t - lower_design_t)
    weighted_t = design_t if sample_weight is None else design_t * sample_weight
    gram = weighted_t @ design_t.T
    rhs = weighted_t @ residual_target
    if penalty is not None:
        gram = gram + penalty[0]
        rhs = rhs + penalty[1]
    return _solve_spd(gram, rhs), gram, rhs


def curvature_penalty(lower_design, upper_design, offset, weight):
    """``(G_p, r_p)`` of ``weight ‖H a + (H_up - H_lo) δ‖²``, ``H = H_lo + H_up``.

    The squared Hessian of the type-reduced output (:func:`curvature_design`) with
    the lower and upper coefficients ``a ∓ δ``, as a quadratic in the centres ``a``.

    Parameters
    ----------
    lower_design, upper_design : ndarray of shape (n_rows, n_rules * p)
    offset : ndarray of shape (n_rules * p,)
        ``δ`` flattened.
    weight : float
        Non-negative.

    Returns
    -------
    gram : ndarray of shape (n_rules * p, n_rules * p)
    rhs : ndarray of shape (n_rules * p,)
    """
    design = lower_design + upper_design
    fixed = (upper_design - lower_design) @ offset
    return weight * (design.T @ design), -weight * (design.T @ fixed)


def cholesky_objective(gram, rhs):
    """``P``, ``q`` with ``½ aᵀ G a - aᵀ r = ½ ‖P a - q‖² + const``.

    Used to state the least-squares objective of Eqs. (12)-(14) compactly for the
    quadratic programs: ``P = Lᵀ`` with ``G = L Lᵀ`` and ``q = L^(-1) r``.

    Parameters
    ----------
    gram : ndarray of shape (p, p)
    rhs : ndarray of shape (p,)

    Returns
    -------
    P : ndarray of shape (p, p)
    q : ndarray of shape (p,)
    """
    p = gram.shape[0]
    ridge = 1e-10 * np.trace(gram) / p + np.finfo(float).tiny
    factor = scipy.linalg.cholesky(gram + ridge * np.eye(p), lower=True)
    q = scipy.linalg.solve_triangular(factor, rhs, lower=True)
    return factor.T, q
