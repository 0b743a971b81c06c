"""Robust identification and the calibrated band: consequents by demonstration.

With the antecedents fixed, the reproduction of Eq. (18) at the training inputs is
linear in the centre coefficients of the rules, ``ξ̂ = B a + U δ`` (``B`` the
type-reduced design, ``δ`` the spreads of Eqs. (10)-(12) and ``U`` their design),
and the consequents are weighted least squares: the local ones of Eq. (12) or the
global ones of the regressor's default. Split by demonstration, each least-squares
problem is a sum of one small Gram matrix per demonstration, and two things have a
closed form that needs no refit:

- **demonstration weights** ``w_h`` multiply the Gram matrices, so re-weighting a
  demonstration is a sum and a solve (:func:`demonstration_weights`);
- **leave-one-demonstration-out** residuals, the error of the model identified
  without demonstration ``h`` on demonstration ``h``, are a downdate of the sum and
  a solve per demonstration (:meth:`ConsequentProblem.loo_residuals`).

The robust identification down-weights a demonstration whose leave-one-out
residuals, standardised by the band fitted without it, exceed the median
demonstration's by more than a factor ``c`` (``robust_threshold``): ``w_h = min(1,
c · median / s_h)``, the inverse of its excess variance, iterated to a fixed
point. The calibrated band (:mod:`~t2fmp_sklearn.fuzzy._band`) is fitted to the
squared leave-one-out residuals by non-negative least squares and scaled so that
the residuals, standardised by a band fitted without their own demonstration (a
cross-fit), fall within ``±1.96σ`` at the Gaussian rate of 95 %
(:data:`CALIBRATION_LEVELS`).

Everything runs on the standardised data of the identification. The antecedents
(clusters, ``Δμ``, the spreads ``δ``) are held fixed when a demonstration is left
out: on the letters the leave-one-out residuals of a full refit, clustering
included, are within 0.5 % of these in root mean square.
"""

import warnings
from statistics import NormalDist

import numpy as np
from scipy.optimize import nnls

from ._consequents import _solve_spd, cholesky_objective
from ._model import output_spread
from ._stack import ModelStack

#: The coverages at which the band is calibrated (at their Gaussian half-widths):
#: 95 %, the band's ±1.96σ; the 80 % coverage follows from the shape of the
#: residuals (both measured in ``benchmarks/results/bench_uncertainty.md``).
CALIBRATION_LEVELS = (0.95,)

#: Weight under which a demonstration counts as discarded (a warning names it).
DISCARD_WEIGHT = 0.1

#: Fewest demonstrations for the robust weights: with fewer, a median
#: demonstration does not say what the consistent ones are.
MIN_ROBUST_DEMOS = 5

#: Fixed-point iterations of the demonstration weights, and their tolerance.
_MAX_ROBUST_ITER = 5
_ROBUST_TOL = 1e-3


def segment_sums(values, starts):
    """Sums of the rows of ``values`` over the contiguous segments at ``starts``."""
    return np.add.reduceat(values, starts, axis=0)


class ConsequentProblem:
    """The consequent least squares of one output model, by demonstration.

    Arrays of samples are stored sample-minor (``..._t`` of shape (..., n)), the
    layout in which their products are contiguous.

    Parameters
    ----------
    model : Type2FuzzyModel
        Antecedents in standardised units (the coefficients are not used).
    Z : ndarray of shape (n_samples, n_inputs)
        Standardised inputs, the samples of each demonstration contiguous.
    target : ndarray of shape (n_samples,)
        Standardised output.
    memberships : ndarray of shape (n_samples, n_rules)
        Type-1 memberships of the training data ``[s; ξ_r]`` (Eq. (5)): the weights
        of Eq. (12) and of the spreads of Eq. (10).
    sample_weight : ndarray of shape (n_samples,) or None
    starts : ndarray of shape (n_demos,) of int or None
        First sample of every demonstration; None: no demonstrations (each sample
        is left out on its own, by the hat matrix).
    consequent : {"global", "local"}
    use_output_spread : bool
        ``output_spread`` of the regressor: whether ``δ`` comes from Eq. (10).

    Attributes
    ----------
    segments : list of (int, int)
        The sample range of every demonstration (one range without them).
    """

    def __init__(
        self,
        model,
        Z,
        target,
        memberships,
        sample_weight,
        starts,
        consequent,
        use_output_spread=True,
    ):
        n_samples, n_inputs = Z.shape
        p = n_inputs + 1
        n_rules = model.n_rules
        self.n_rules, self.p = n_rules, p
        self.target = target
        self.starts = starts
        self.consequent = consequent
        sw = np.ones(n_samples) if sample_weight is None else sample_weight
        self.sample_weight = sw
        self.segments = (
            [(0, n_samples)]
            if starts is None
            else list(zip(starts, np.append(starts[1:], n_samples), strict=True))
        )
        self.counts = np.array([b - a for a, b in self.segments])
        mu, w, gw, _ = ModelStack([model]).interval_weights(Z, 1)
        self.input_memberships = mu[0]  # (L, n): Eq. (15), for the band
        # Centre and spread weights of Eq. (18), ½ (ω_up ± ω_lo), and gradients.
        self._weights = np.stack([w[1, 0] + w[0, 0], w[1, 0] - w[0, 0]]) * 0.5
        self._gradients = np.stack([gw[1, 0] + gw[0, 0], gw[1, 0] - gw[0, 0]]) * 0.5
        S_t = np.concatenate([np.ones((1, n_samples)), Z.T])  # (p, n)
        self.regressors_t = S_t
        xi_spread = (
            output_spread(memberships, model.covariances)
            if use_output_spread
            else np.zeros(n_samples)
        )
        # Local problems (Eq. (12) and the spreads): per demonstration and rule,
        # the moments Σ_k W_kl [S_k S_kᵀ, S_k ξ_k, S_k Δξ_k] in one product each.
        local_w = memberships * sw[:, None]  # (n, L)
        self._local_w = local_w
        moments = np.concatenate(
            [
                (S_t[:, None, :] * S_t[None, :, :]).reshape(p * p, n_samples),
                S_t * target,
                S_t * xi_spread,
            ]
        ).T
        local = np.stack([local_w[a:b].T @ moments[a:b] for a, b in self.segments])
        n_demos = local.shape[0]
        self._local = [
            local[:, :, : p * p].reshape(n_demos, n_rules, p, p),
            local[:, :, p * p : p * p + p],
            local[:, :, p * p + p :],
        ]
        # The type-reduced designs B (centres) and U (spreads), (L p, n) each, and
        # the target, as the rows of one array.
        size = n_rules * p
        rows = np.empty((2 * size + 1, n_samples))
        np.multiply(
            self._weights[:, :, None, :],
            S_t[None, None],
            out=rows[: 2 * size].reshape(2, n_rules, p, n_samples),
        )
        rows[-1] = target
        self.design_t, self.spread_design_t = rows[:size], rows[size : 2 * size]
        if consequent == "global":
            # Bᵀ W [B, U, ξ] per demonstration: (P, 2P + 1) each.
            weighted = self.design_t * sw
            blocks = np.stack(
                [weighted[:, a:b] @ rows[:, a:b].T for a, b in self.segments]
            )
            self._global = [
                blocks[:, :, :size],
                blocks[:, :, size : 2 * size],
                blocks[:, :, -1],
            ]
        self._cache = self._variance = None

    @property
    def n_demos(self):
        """Number of demonstrations (1 without them)."""
        return len(self.segments)

    def _sums(self, parts, weights):
        """``Σ_h w_h part_h`` of every part."""
        if weights is None:
            return [part.sum(axis=0) for part in parts]
        return [np.tensordot(weights, part, axes=1) for part in parts]

    def solve(self, weights=None, delta=None):
        """Centre coefficients and spreads under demonstration weights.

        Parameters
        ----------
        weights : ndarray of shape (n_demos,) or None
        delta : ndarray of shape (n_rules, n_inputs + 1) or None, default=None
            Spreads to hold (the leave-one-out residuals hold those of all
            demonstrations); None: their least squares under ``weights``.

        Returns
        -------
        centre, delta : ndarray of shape (n_rules, n_inputs + 1)
        """
        gram, rhs, spread_rhs = self._sums(self._local, weights)
        if delta is None:
            delta = _solve_spd(gram, spread_rhs)
        if self.consequent == "local":
            return _solve_spd(gram, rhs), delta
        g_gram, g_cross, g_rhs = self._sums(self._global, weights)
        centre = _solve_spd(g_gram, g_rhs - g_cross @ delta.ravel())
        return centre.reshape(self.n_rules, self.p), delta

    def fitted(self, centre, delta):
        """The reproduction ``B a + U δ`` at the training inputs, shape (n,)."""
        return centre.ravel() @ self.design_t + delta.ravel() @ self.spread_design_t

    def fit(self, weights=None):
        """:meth:`solve`, the leave-one-out residuals and the slopes at the training
        inputs under these weights (kept for the next call with the same weights).

        Returns
        -------
        centre, delta : ndarray of shape (n_rules, n_inputs + 1)
        residuals : ndarray of shape (n_samples,)
            :meth:`loo_residuals`.
        gradients : ndarray of shape (n_inputs, n_samples)
            :meth:`gradients` of the solution.
        """
        key = None if weights is None else weights.tobytes()
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        centre, delta = self.solve(weights)
        result = (
            centre,
            delta,
            self.loo_residuals(weights, centre, delta),
            self.gradients(centre, delta),
        )
        self._cache = (key, result)
        self._variance = None
        return result

    def variance(self, weights=None, gradients=None):
        """The band's variance model fitted to the leave-one-out residuals.

        Parameters
        ----------
        weights : ndarray of shape (n_demos,) or None
        gradients : ndarray of shape (n_inputs, n_samples) or None, default=None
            The slopes of the band's input term; None: those of :meth:`fit`.

        Returns
        -------
        coef : ndarray of shape (n_rules * (n_inputs + 1),)
        variance, cross_fitted : ndarray of shape (n_samples,)
            The variance of each sample fitted on every demonstration, and
            without its own: :func:`fit_variance`.
        """
        _, _, residual, fitted_gradients = self.fit(weights)
        cached = gradients is None
        if cached and self._variance is not None:
            return self._variance
        design = self.band_design(fitted_gradients if cached else gradients)
        segments = None if self.starts is None else self.segments
        result = fit_variance(
            design, residual * residual, self.sample_weights(weights), segments
        )
        if cached:
            self._variance = result
        return result

    def loo_residuals(self, weights, centre, delta):
        """Residuals of the model identified without each sample's demonstration.

        The spreads ``δ`` are those of all demonstrations. Without demonstrations,
        each sample is left out on its own (the hat-matrix identity of least
        squares).

        Parameters
        ----------
        weights : ndarray of shape (n_demos,) or None
        centre, delta : ndarray of shape (n_rules, n_inputs + 1)
            :meth:`solve` under the same weights.

        Returns
        -------
        residuals : ndarray of shape (n_samples,)
        """
        offset = delta.ravel() @ self.spread_design_t
        if self.starts is None:
            return self._hat_residuals(centre, offset)
        w = np.ones(self.n_demos) if weights is None else weights
        if self.consequent == "local":
            gram, rhs, _ = self._local
            total_gram = np.tensordot(w, gram, axes=1)
            total_rhs = np.tensordot(w, rhs, axes=1)
            left = _solve_spd(
                total_gram[None] - w[:, None, None, None] * gram,
                total_rhs[None] - w[:, None, None] * rhs,
            )  # (H, L, p)
            coef = left.reshape(self.n_demos, -1)
        else:
            gram, cross, rhs = self._global
            total = np.tensordot(w, gram, axes=1)
            demo_rhs = rhs - cross @ delta.ravel()  # (H, P)
            coef = _solve_spd(
                total[None] - w[:, None, None] * gram,
                (w @ demo_rhs)[None] - w[:, None] * demo_rhs,
            )  # (H, P)
        prediction = np.einsum(
            "pn,np->n", self.design_t, np.repeat(coef, self.counts, axis=0)
        )
        return self.target - offset - prediction

    def _hat_residuals(self, centre, offset):
        """Leave-one-sample-out residuals by the hat matrix (no demonstrations)."""
        residual = self.target - offset - centre.ravel() @ self.design_t
        sw = self.sample_weight
        if self.consequent == "global":
            solved = np.linalg.solve(_regularised(self._global[0][0]), self.design_t)
            leverage = sw * np.einsum("pn,pn->n", self.design_t, solved)
            return residual / np.maximum(1.0 - leverage, 1e-12)
        # Local: leaving sample k out moves each rule's line by a rank-one update,
        # ``-G_l⁻¹ S_k W_kl e_kl / (1 - W_kl a_kl)`` with ``a_kl = S_kᵀ G_l⁻¹ S_k``.
        S_t = self.regressors_t
        inverse = np.linalg.inv(_regularised(self._local[0][0]))  # (L, p, p)
        quad = np.einsum("pn,lpq,qn->nl", S_t, inverse, S_t)
        local_residual = self.target[:, None] - (centre @ S_t).T  # e_kl
        w = self._local_w
        shift = w * local_residual * quad / np.maximum(1.0 - w * quad, 1e-12)
        return residual + np.sum(self._weights[0].T * shift, axis=1)

    def gradients(self, centre, delta):
        """``∂ξ̂/∂z`` of the reproduction at the training inputs, (n_inputs, n)."""
        coef = np.stack([centre, delta])  # (2, L, p)
        values = coef @ self.regressors_t  # (2, L, n): a · [1; z]
        gradient = np.einsum("blin,bln->in", self._gradients, values)
        gradient += np.einsum("bli,bln->in", coef[:, :, 1:], self._weights)
        return gradient

    def band_design(self, gradients):
        """Rows ``[μ_l, μ_l (∂ξ/∂z_i)²]`` of the band variance, (L (1 + I), n)."""
        mu = self.input_memberships  # (L, n)
        columns = np.concatenate([np.ones((1, mu.shape[1])), gradients * gradients])
        return (mu[:, None, :] * columns[None]).reshape(-1, mu.shape[1])

    def sample_weights(self, weights):
        """The weight of every sample: its sample weight times its demonstration's."""
        if weights is None or self.starts is None:
            return self.sample_weight
        return self.sample_weight * np.repeat(weights, self.counts)


def _regularised(gram):
    """``gram`` with the ridge of ``_consequents._solve_spd``."""
    p = gram.shape[-1]
    ridge = 1e-10 * np.trace(gram, axis1=-2, axis2=-1) / p + np.finfo(float).tiny
    return gram + ridge[..., None, None] * np.eye(p)


def _nonnegative_fit(gram, rhs):
    """``argmin_{v >= 0} ½ vᵀ G v - rᵀ v`` (non-negative least squares)."""
    P, q = cholesky_objective(gram, rhs)
    return nnls(P, q)[0]


def fit_variance(design_t, squared, weights, segments=None):
    """Per-rule variances of the band by non-negative least squares.

    Parameters
    ----------
    design_t : ndarray of shape (n_coef, n_samples)
        :meth:`ConsequentProblem.band_design`.
    squared : ndarray of shape (n_samples,)
        Squared leave-one-out residuals.
    weights : ndarray of shape (n_samples,)
        Weight of every sample.
    segments : list of (int, int) or None, default=None
        The demonstrations' sample ranges, for the cross-fit: the variance of
        every sample fitted without its demonstration. It keeps the coefficients
        that the full fit sets to zero at zero (one batched solve instead of one
        non-negative problem per demonstration) and clips the others at zero.
        None (or one demonstration): the cross-fit is the in-sample fit.

    Returns
    -------
    coef : ndarray of shape (n_coef,)
    variance : ndarray of shape (n_samples,)
        The in-sample variances, floored.
    cross_fitted : ndarray of shape (n_samples,)
        The cross-fitted variances, floored.
    """
    weighted = design_t * weights
    floor = 1e-12 * float(np.mean(squared)) + np.finfo(float).tiny
    if segments is None or len(segments) < 2:
        coef = _nonnegative_fit(weighted @ design_t.T, weighted @ squared)
        variance = np.maximum(coef @ design_t, floor)
        return coef, variance, variance
    columns = np.concatenate([design_t, squared[None]]).T  # (n, n_coef + 1)
    blocks = np.stack([weighted[:, a:b] @ columns[a:b] for a, b in segments])
    grams, rhs = blocks[:, :, :-1], blocks[:, :, -1]
    total_gram, total_rhs = grams.sum(axis=0), rhs.sum(axis=0)
    coef = _nonnegative_fit(total_gram, total_rhs)
    variance = np.maximum(coef @ design_t, floor)
    active = np.flatnonzero(coef > 0.0)
    if active.size == 0:
        return coef, variance, variance
    left = (total_gram - grams)[:, active[:, None], active]
    left = _solve_spd(left, (total_rhs - rhs)[:, active])  # (n_demos, n_active)
    np.maximum(left, 0.0, out=left)
    counts = [b - a for a, b in segments]
    cross_fitted = np.einsum(
        "an,na->n", design_t[active], np.repeat(left, counts, axis=0)
    )
    return coef, variance, np.maximum(cross_fitted, floor)


def coverage_scale(z, weights, levels=CALIBRATION_LEVELS):
    """The scale ``c`` at which ``|z| <= c · z_level`` holds the Gaussian rates.

    Minimises ``Σ_j (F(c z_j) - p_j)²`` over ``c`` (``F`` the weighted empirical
    distribution of ``z``, ``p_j`` the levels and ``z_j`` their Gaussian half-widths),
    searched between the scales that meet each level alone.

    Parameters
    ----------
    z : ndarray of shape (n,)
        Standardised absolute residuals.
    weights : ndarray of shape (n,)
        Non-negative, not all zero.
    levels : tuple of float, default=(0.8, 0.95)

    Returns
    -------
    scale : float
        Positive (1 when every residual is zero).
    """
    half_widths = np.array([NormalDist().inv_cdf(0.5 + p / 2) for p in levels])
    order = np.argsort(z)
    values = z[order]
    cumulative = np.cumsum(weights[order])
    cumulative /= cumulative[-1]
    # The scale meeting each level alone: the weighted quantile over its half-width.
    quantiles = values[np.minimum(np.searchsorted(cumulative, levels), values.size - 1)]
    alone = quantiles / half_widths
    if not np.any(alone > 0.0):
        return 1.0
    if alone.size == 1:
        return float(alone[0])
    low, high = np.min(alone[alone > 0.0]), np.max(alone)
    candidates = np.geomspace(low, high, 65) if high > low else np.array([low])
    reach = np.searchsorted(values, candidates[:, None] * half_widths, side="right")
    covered = np.where(reach > 0, cumulative[np.maximum(reach - 1, 0)], 0.0)
    loss = np.sum((covered - np.asarray(levels)) ** 2, axis=1)
    return float(candidates[np.argmin(loss)])


def demonstration_weights(problems, threshold):
    """Robust weights of the demonstrations, shared by every output model.

    Parameters
    ----------
    problems : list of ConsequentProblem
        One per output, on the same demonstrations.
    threshold : float
        ``c >= 1``: a demonstration whose mean standardised squared leave-one-out
        residual is ``s_h > c`` times the median demonstration's gets the weight
        ``c · median / s_h``.

    Returns
    -------
    weights : ndarray of shape (n_demos,)
        In (0, 1].
    ratios : ndarray of shape (n_demos,)
        ``s_h / median``, of the final weights.
    """
    first = problems[0]
    n_demos, starts = first.n_demos, first.starts
    weights = np.ones(n_demos)
    ratios = np.ones(n_demos)
    sw = first.sample_weight
    totals = segment_sums(sw, starts)
    valid = totals > 0.0
    for _ in range(_MAX_ROBUST_ITER):
        standardised = np.zeros(first.target.size)
        for problem in problems:
            residual = problem.fit(weights)[2]
            standardised += residual * residual / problem.variance(weights)[1]
        spread = segment_sums(sw * standardised, starts) / np.where(valid, totals, 1.0)
        median = np.median(spread[valid])
        ratios = spread / median if median > 0.0 else np.ones(n_demos)
        new = np.where(
            valid, np.minimum(1.0, threshold / np.maximum(ratios, 1e-300)), 1.0
        )
        converged = np.max(np.abs(new - weights)) < _ROBUST_TOL
        weights = new
        if converged:
            break
    return weights, ratios


def calibrated_band(problem, weights, final=None):
    """The band coefficients of one output model, in standardised units.

    Parameters
    ----------
    problem : ConsequentProblem
    weights : ndarray of shape (n_demos,) or None
        Demonstration weights.
    final : tuple of (ndarray, ndarray) or None, default=None
        The model's centre coefficients and spreads where they differ from the
        unconstrained solution (constraints): the slopes of the band's input term
        are those of the model.

    Returns
    -------
    band_coef : ndarray of shape (n_rules, n_inputs + 1)
        ``[v_l, u_l]`` on the standardised inputs and output.
    scale : float
        The calibration factor of the standard deviation.
    """
    residual = problem.fit(weights)[2]
    gradients = None if final is None else problem.gradients(*final)
    coef, _, variance = problem.variance(weights, gradients)
    sample_w = problem.sample_weights(weights)
    squared = residual * residual
    positive = sample_w > 0.0
    if not positive.any():
        positive = np.ones_like(positive)
    scale = coverage_scale(
        np.abs(residual[positive]) / np.sqrt(variance[positive]), sample_w[positive]
    )
    coef = coef.reshape(problem.n_rules, -1) * scale**2
    # A floor under every rule's variance: the band is positive also where the
    # demonstrations coincide (a zero band would divide by zero downstream).
    coef[:, 0] += 1e-12 * float(np.mean(squared)) + np.finfo(float).tiny
    return coef, scale


def warn_discarded(weights, ratios, labels, stacklevel=4):
    """Warn, naming them, of demonstrations whose weight fell under DISCARD_WEIGHT.

    ``stacklevel`` 4 points at the caller of the regressor's ``fit`` (through its
    validation wrapper).
    """
    for label, weight, ratio in zip(labels, weights, ratios, strict=True):
        if weight < DISCARD_WEIGHT:
            warnings.warn(
                f"Demonstration {label!r} deviates from the others {ratio:.1f} times "
                "as much as the median demonstration (standardised leave-one-out "
                f"residuals): its weight is {weight:.3g}, so it is effectively "
                "discarded. Check that recording, or set robust_threshold=None to "
                "weigh every demonstration alike.",
                UserWarning,
                stacklevel=stacklevel,
            )


def demonstration_starts(groups):
    """First sample of every demonstration of rows sorted by demonstration.

    Parameters
    ----------
    groups : ndarray of shape (n_samples,) or None
        Labels, the rows of each demonstration contiguous (the canonical order of
        the identification), in sorted label order.

    Returns
    -------
    starts : ndarray of shape (n_demos,) of int or None
        None without groups or with fewer than two demonstrations (no
        demonstration can then be left out).
    """
    if groups is None:
        return None
    inverse = np.unique(groups, return_inverse=True)[1].ravel()
    starts = np.flatnonzero(np.r_[True, inverse[1:] != inverse[:-1]])
    return starts if starts.size >= 2 else None


def identify_consequents(antecedents, Z, targets, sample_weight, starts, options):
    """The consequents and bands of every output model, with shared demonstration
    weights (Eqs. (10)-(14), the robust weights and the calibrated band).

    Parameters
    ----------
    antecedents : list of (Type2FuzzyModel, ndarray, dict)
        Per output: the antecedents in standardised units, the memberships of the
        training data ``(n_samples, n_rules)`` and the constraint rows of its rules
        (``constraint_rows``).
    Z : ndarray of shape (n_samples, n_inputs)
        Standardised inputs, the samples of each demonstration contiguous.
    targets : list of ndarray of shape (n_samples,)
        Standardised outputs.
    sample_weight : ndarray of shape (n_samples,) or None
    starts : ndarray of shape (n_demos,) or None
        :func:`demonstration_starts`.
    options : IdentificationOptions

    Returns
    -------
    models : list of Type2FuzzyModel
        In standardised units, with coefficients and (``band="calibrated"``) band.
    weights : ndarray of shape (n_demos,) or None
        The demonstration weights (None without demonstrations).
    ratios : ndarray of shape (n_demos,) or None
        Each demonstration's standardised deviation over the median's.
    scales : ndarray of shape (n_outputs,)
        The calibration factors of the bands (NaN for ``band="paper"``).
    """
    from ._identification import fit_consequents

    problems = [
        ConsequentProblem(
            model,
            Z,
            target,
            memberships,
            sample_weight,
            starts,
            options.consequent,
            options.output_spread,
        )
        for (model, memberships, _), target in zip(antecedents, targets, strict=True)
    ]
    weights = ratios = None
    if starts is not None:
        weights, ratios = np.ones(starts.size), np.ones(starts.size)
        if options.robust_threshold is not None and starts.size >= MIN_ROBUST_DEMOS:
            weights, ratios = demonstration_weights(problems, options.robust_threshold)
    models, scales = [], []
    for r, ((model, memberships, per_rule), problem) in enumerate(
        zip(antecedents, problems, strict=True)
    ):
        centre, delta = problem.fit(weights)[:2]
        if per_rule:  # Eqs. (13)-(14): the quadratic programs, same weights
            lower, upper = fit_consequents(
                model,
                Z,
                targets[r],
                memberships,
                problem.sample_weights(weights),
                per_rule,
                options,
                output=r,
            )
        else:
            lower, upper = centre - delta, centre + delta
        band, scale = None, np.nan
        if options.band == "calibrated":
            final = (0.5 * (lower + upper), 0.5 * (upper - lower)) if per_rule else None
            band, scale = calibrated_band(problem, weights, final)
        models.append(
            model._replace(lower_coef=lower, upper_coef=upper, band_coef=band)
        )
        scales.append(scale)
    return models, weights, ratios, np.array(scales)
