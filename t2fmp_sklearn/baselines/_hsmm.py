"""Hidden semi-Markov model (HSMM) of the demonstrations, reproduced as in GMR.

The HSMM movement primitive of [1], [2]: a left-to-right chain of K states, each
a Gaussian over the joint data ``d = [t; ξ]`` (time and outputs), and each with
an explicit duration distribution. Notation, per state k of K:

- ``μ_k``, ``Σ_k``: the joint Gaussian emission (full covariance), learnt with
  the transitions ``a_jk`` by the EM of a Gaussian HMM over the demonstrations
  as separate sequences (``hmmlearn`` [3]);
- ``p_k(d) ∝ N(d; μ_k^D, (σ_k^D)²)``, d = 1..D: the duration of a visit, in
  samples, estimated from the state occupancy of every demonstration;
- the forward variable over the durations alone (no observation), in the
  residual-duration form of [4]: ``r_n(k, d)`` is the probability of being in
  state k at step n with d steps left,
  ``r_0(k, d) = π_k p_k(d)``,
  ``r_n(k, d) = r_(n-1)(k, d+1) + Σ_j r_(n-1)(j, 1) ã_jk p_k(d)``
  (``ã``: the transitions without self-transitions), and the state activation
  ``h_k(n) = Σ_d r_n(k, d)``;
- the reproduction at time t, at step ``u = (t − t_0) / Δt``:
  ``m(t) = Σ_k h_k(u) m_k(t)`` with the conditional means
  ``m_k(t) = μ_k^ξ + Σ_k^ξt (Σ_k^tt)^-1 (t − μ_k^t)`` and the covariance
  ``Σ_k h_k (Σ_k^ξ|t + (m_k − m)(m_k − m)ᵀ)``, as in GMR.

The activations are computed at the integer steps; between them they are
smoothed with a Gaussian kernel of ``activation_smoothing`` steps (a normalised
Nadaraya-Watson average of the step activations), which keeps them non-negative
and summing to 1 and makes the reproduction C^∞ in t.

References
----------
.. [1] S. Calinon, A. Pistillo, D. G. Caldwell, "Encoding the time and space
   constraints of a task in explicit-duration hidden Markov model", IEEE/RSJ
   IROS, 2011.
.. [2] S. Calinon, "A tutorial on task-parameterized movement learning and
   retrieval", Intelligent Service Robotics 9(1), 1-29, 2016.
.. [3] hmmlearn: hidden Markov models in Python with a scikit-learn like API,
   https://hmmlearn.readthedocs.io.
.. [4] S.-Z. Yu, H. Kobayashi, "An efficient forward-backward algorithm for an
   explicit-duration hidden Markov model", IEEE Signal Processing Letters
   10(1), 11-14, 2003.
"""

import warnings
from numbers import Integral, Real

import numpy as np
from scipy.special import logsumexp, softmax
from sklearn.exceptions import ConvergenceWarning
from sklearn.utils import gen_batches

from ..utils import Interval
from ._base import BaselineRegressor
from ._gmr_math import condition_gaussians
from ._movement_primitives import _demonstrations, _time_column

#: How the optional dependency is installed, for the error that names it.
_INSTALL = 'pip install "t2fmp-sklearn[baselines]"'
#: Half-width of the smoothing window, in kernel standard deviations: the
#: weight of a step beyond it is below exp(-40) of the nearest one's, under
#: the rounding of the sum.
_WINDOW_SIGMAS = 9.0
#: Duration support beyond the longest mean duration, in duration stds.
_DURATION_SIGMAS = 6.0
#: Queries per batch of the smoothed activations.
_BATCH = 8192


def _gaussian_hmm():
    """``hmmlearn.hmm.GaussianHMM``, imported on first use."""
    try:
        from hmmlearn.hmm import GaussianHMM
    except ImportError as exc:
        raise ImportError(
            f"HSMMRegressor fits its HMM with hmmlearn: {_INSTALL}."
        ) from exc
    return GaussianHMM


def left_to_right_init(data, lengths, n_states, reg_covar):
    """Initial HMM parameters: states along the time of every demonstration.

    Sample j of a demonstration of n samples has the phase ``j / (n − 1)``;
    state k is initialised from every sample, weighted by a Gaussian of the
    distance of its phase to ``(k + ½) / K`` (standard deviation ``1 / (2K)``),
    so that no state is empty, however short the demonstrations.

    Parameters
    ----------
    data : ndarray of shape (n_samples, n_dims)
        The demonstrations, stacked in time order.
    lengths : ndarray of shape (n_demos,)
        Samples per demonstration.
    n_states : int
    reg_covar : float
        Added to the diagonal of every covariance.

    Returns
    -------
    startprob : ndarray of shape (n_states,)
        ``[1, 0, ..., 0]``.
    transmat : ndarray of shape (n_states, n_states)
        Left-to-right: ``a_kk = 1 − 1/L``, ``a_k,k+1 = 1/L`` with L the mean
        samples per state (at least 2); the last state absorbs.
    means : ndarray of shape (n_states, n_dims)
    covariances : ndarray of shape (n_states, n_dims, n_dims)
    """
    phase = np.concatenate(
        [np.linspace(0.0, 1.0, n) if n > 1 else [0.5] for n in lengths]
    )
    centres = (np.arange(n_states) + 0.5) / n_states
    log_weight = -0.5 * ((phase[:, None] - centres) * (2.0 * n_states)) ** 2
    weights = softmax(log_weight, axis=0)  # (n_samples, n_states), columns sum to 1
    means = weights.T @ data
    centred = data[:, None, :] - means  # (n, k, d)
    covariances = np.einsum("nk,nki,nkj->kij", weights, centred, centred)
    covariances += reg_covar * np.eye(data.shape[1])
    stay = 1.0 - 1.0 / max(np.mean(lengths) / n_states, 2.0)
    transmat = np.diag(np.full(n_states, stay)) + np.diag(
        np.full(n_states - 1, 1.0 - stay), k=1
    )
    transmat[-1, -1] = 1.0
    startprob = np.zeros(n_states)
    startprob[0] = 1.0
    return startprob, transmat, means, covariances


def duration_model(posteriors, lengths, min_duration_std):
    """Gaussian duration of every state, in samples, from the state occupancy.

    The occupancy of state k in a demonstration is ``Σ_n γ_n(k)``, the expected
    number of its samples in state k (γ: the HMM posteriors). In a
    left-to-right chain every state is visited once, so this is a sample of its
    duration; the mean and standard deviation over the demonstrations give
    ``μ_k^D`` and ``σ_k^D``.

    Parameters
    ----------
    posteriors : ndarray of shape (n_samples, n_states)
        γ of the stacked demonstrations.
    lengths : ndarray of shape (n_demos,)
    min_duration_std : float
        Lower bound of ``σ_k^D`` as a fraction of ``μ_k^D`` (a single
        demonstration gives a standard deviation of 0).

    Returns
    -------
    means, stds : ndarray of shape (n_states,)
        ``μ_k^D`` and ``σ_k^D``, in samples.
    """
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    occupancy = np.add.reduceat(posteriors, starts, axis=0)  # (n_demos, n_states)
    means = occupancy.mean(axis=0)
    stds = np.maximum(occupancy.std(axis=0), min_duration_std * means)
    return means, stds


def duration_probabilities(means, stds):
    """``p_k(d)`` for d = 1..D, the Gaussian durations discretised and normalised.

    D covers every state's mean plus ``_DURATION_SIGMAS`` of its standard
    deviations. Normalised in log space, so that a standard deviation far
    below one step puts the whole mass on the nearest duration.

    Returns
    -------
    pmf : ndarray of shape (n_states, D)
        Rows sum to 1; column d − 1 is the probability of d steps.
    """
    support = max(int(np.ceil(np.max(means + _DURATION_SIGMAS * stds))), 1)
    durations = np.arange(1, support + 1)
    with np.errstate(divide="ignore"):
        log_pmf = -0.5 * ((durations - means[:, None]) / stds[:, None]) ** 2
    log_pmf = np.where(np.isfinite(log_pmf), log_pmf, -np.inf)
    log_pmf[:, 0] = np.where(np.all(np.isinf(log_pmf), axis=1), 0.0, log_pmf[:, 0])
    return np.exp(log_pmf - logsumexp(log_pmf, axis=1, keepdims=True))


def semi_markov_transitions(transmat):
    """The HMM transitions without self-transitions, ``ã_jk``, rows summing to 1.

    A state that leaves to no other (the last of a left-to-right chain) starts
    a new visit of itself, so that the forward variable keeps its mass.
    """
    transitions = transmat - np.diag(np.diag(transmat))
    leaving = transitions.sum(axis=1)
    absorbing = leaving <= 0.0
    transitions[absorbing, absorbing] = 1.0
    return transitions / np.where(absorbing, 1.0, leaving)[:, None]


def duration_forward(startprob, transitions, pmf, n_steps):
    """State activations ``h_k(n)`` of the forward variable over the durations alone.

    The residual-duration recursion of the module notes, vectorised over
    states and durations (the steps are sequential).

    Parameters
    ----------
    startprob : ndarray of shape (n_states,)
        ``π``.
    transitions : ndarray of shape (n_states, n_states)
        ``ã`` (:func:`semi_markov_transitions`).
    pmf : ndarray of shape (n_states, D)
        ``p_k(d)`` (:func:`duration_probabilities`).
    n_steps : int

    Returns
    -------
    activations : ndarray of shape (n_steps, n_states)
        ``h_k(n)``, n = 0..n_steps − 1; rows sum to 1.
    """
    remaining = startprob[:, None] * pmf  # r_0(k, d)
    activations = np.empty((n_steps, startprob.size))
    for n in range(n_steps):
        activations[n] = remaining.sum(axis=1)
        entering = remaining[:, 0] @ transitions  # visits ending at n start anew
        remaining[:, :-1] = remaining[:, 1:]
        remaining[:, -1] = 0.0
        remaining += entering[:, None] * pmf
    return activations / activations.sum(axis=1, keepdims=True)


def smoothed_activations(steps, activations, width, order=0):
    """Activations between the steps: a Gaussian-kernel average, and its derivatives.

    ``h(u) = Σ_n w_n(u) h(n)`` with ``w_n ∝ exp(−(u − n)² / (2 width²))``
    normalised over the steps n within ``_WINDOW_SIGMAS`` widths of u; steps
    before the first and after the last computed one repeat them. With
    ``c_n = (n − Σ_j w_j j) / width²``: ``h' = Σ_n w_n c_n h(n)`` and
    ``h'' = Σ_n w_n (c_n² − Σ_j w_j c_j²) h(n)``.

    Parameters
    ----------
    steps : ndarray of shape (n_queries,)
        Step positions u (real).
    activations : ndarray of shape (n_steps, n_states)
        ``h(n)`` at n = 0..n_steps − 1.
    width : float
        Kernel standard deviation, in steps.
    order : {0, 1, 2}, default=0

    Returns
    -------
    derivatives : list of ndarray of shape (n_queries, n_states)
        ``h(u)`` and its derivatives in u, as far as ``order``.
    """
    half = int(np.ceil(_WINDOW_SIGMAS * width))
    offsets = np.arange(-half, half + 2)
    # Beyond these bounds every step of the window repeats the first or the
    # last: h is constant there, and the clamp keeps the arithmetic finite.
    steps = np.clip(steps, -half - 1.0, len(activations) + half)
    results = [np.empty((steps.size, activations.shape[1])) for _ in range(order + 1)]
    for batch in gen_batches(steps.size, _BATCH):
        u = steps[batch]
        # Distances n - u within the window, computed from floor(u): no
        # cancellation for large u.
        base = np.floor(u)
        distance = offsets + (base - u)[:, None]
        weights = softmax(-0.5 * (distance / width) ** 2, axis=1)
        index = np.clip(
            base[:, None].astype(np.int64) + offsets, 0, len(activations) - 1
        )
        values = activations[index]  # (q, window, states)
        results[0][batch] = np.einsum("qw,qwk->qk", weights, values)
        if order == 0:
            continue
        centred = (
            distance - np.sum(weights * distance, axis=1, keepdims=True)
        ) / width**2
        results[1][batch] = np.einsum("qw,qwk->qk", weights * centred, values)
        if order == 2:
            spread = np.sum(weights * centred**2, axis=1, keepdims=True)
            results[2][batch] = np.einsum(
                "qw,qwk->qk", weights * (centred**2 - spread), values
            )
    return results


class HSMMRegressor(BaselineRegressor):
    """Hidden semi-Markov model (HSMM) of the demonstrations, reproduced as in GMR.

    ``fit`` learns a left-to-right hidden Markov model of K states over the
    joint data ``[t, y]`` (Gaussian emissions with full covariances), by the
    EM of ``hmmlearn.hmm.GaussianHMM`` over the demonstrations as separate
    sequences, started from states spread along the time of every
    demonstration; then an explicit Gaussian duration per state, in samples,
    from its occupancy in every demonstration [1]_, [2]_. ``predict`` runs
    the HSMM forward variable over the duration model alone (no observation,
    the residual-duration recursion of [3]_), which gives the activation
    ``h_k`` of every state at every step, and returns the activation-weighted
    conditional mean ``m(t) = Σ_k h_k m_k(t)`` with
    ``m_k(t) = μ_k^ξ + Σ_k^ξt (Σ_k^tt)^-1 (t − μ_k^t)``, as GMR does with its
    responsibilities; ``return_std`` gives the per-output standard deviation
    of that mixture (law of total variance). This is the HSMM baseline of the
    T2FMP paper's comparisons.

    Parameters
    ----------
    n_states : int, default=8
        Number of states K (8 in the letter experiments of the T2FMP paper).
    reg_covar : float, default=1e-6
        Regularisation of the covariances, relative to the variance of the
        data (which are standardised inside): the M-step is that of a weak
        conjugate prior worth ``reg_covar · n_samples / K`` samples, centred
        on the initial state and with the identity as covariance, so that
        every covariance gets about ``reg_covar`` on its diagonal and a state
        that no sample reaches keeps finite parameters.
    max_iter : int, default=100
        Maximum number of EM iterations.
    tol : float, default=1e-3
        EM convergence threshold on the gain of the log-likelihood per sample.
    min_duration_std : float, default=0.1
        Lower bound of each state's duration standard deviation, as a fraction
        of its mean duration (the durations of a single demonstration have
        none).
    activation_smoothing : float, default=1.0
        Standard deviation, in samples, of the Gaussian kernel that smooths
        the step activations into a C^∞ function of time.

    Attributes
    ----------
    hmm_ : hmmlearn.hmm.GaussianHMM
        The fitted HMM, on the standardised data ``(d − data_offset_) /
        data_scale_``; its ``startprob_`` and ``transmat_`` are the
        left-to-right chain's.
    means_ : ndarray of shape (n_states, 1 + n_outputs)
        State means ``μ_k`` of ``[t, y]``, in the units of the data.
    covariances_ : ndarray of shape (n_states, 1 + n_outputs, 1 + n_outputs)
        State covariances ``Σ_k``, in the units of the data.
    conditional_ : ConditionalGaussians
        The states conditioned on time (as ``GMRRegressor.conditional_``).
    duration_means_, duration_stds_ : ndarray of shape (n_states,)
        ``μ_k^D`` and ``σ_k^D`` of the Gaussian durations, in samples.
    activations_ : ndarray of shape (n_steps, n_states)
        ``h_k(n)`` at the steps n = 0, 1, ... of the reproduction (through the
        longest demonstration and a margin of the smoothing window).
    start_time_ : float
        ``t_0``, the mean start time of the demonstrations.
    time_step_ : float
        ``Δt``, the mean sampling interval of the demonstrations (1 if they
        have no duration): a query time t is step ``(t − t_0) / Δt``.
    data_offset_, data_scale_ : ndarray of shape (1 + n_outputs,)
        Mean and standard deviation (1 for a constant column) of ``[t, y]``.
    log_likelihood_ : float
        Log-likelihood of the demonstrations under the fitted HMM, in the
        units of the data.
    n_demonstrations_ : int
        Number of demonstrations (groups) learnt from.
    n_iter_ : int
        EM iterations run.
    converged_ : bool
        Whether the EM stopped on ``tol`` before ``max_iter``.
    n_outputs_, n_features_in_, feature_names_in_
        As for :class:`GMRRegressor` (``n_features_in_`` is 1: time).

    See Also
    --------
    GMRRegressor : The same conditional means, weighted by the responsibilities
        of the input instead of the duration model.

    Notes
    -----
    ``X`` is one time column; ``groups`` are the demonstration labels (None:
    one demonstration), and the rows of each are put in time order. The
    durations are counted in samples, so the reproduction has the mean timing
    of the demonstrations when they share a sampling rate. The HMM's part is
    ``hmmlearn``'s (``pip install "t2fmp-sklearn[baselines]"``); the duration
    model, the forward variable and the reproduction are this module's.

    Smoothness: the forward variable is a sequence of steps; a spline through
    it could leave [0, 1], so the activations between the steps are the
    Gaussian-kernel average of ``activation_smoothing`` samples instead
    (non-negative, summing to 1, C^∞). Before the first step the activations
    are those of the start, after the last those of the end (the last state):
    outside the demonstrated times every state's linear conditional mean
    extends, blended as at the ends.

    References
    ----------
    .. [1] S. Calinon, A. Pistillo, D. G. Caldwell, "Encoding the time and
       space constraints of a task in explicit-duration hidden Markov model",
       IEEE/RSJ IROS, 2011.
    .. [2] S. Calinon, "A tutorial on task-parameterized movement learning and
       retrieval", Intelligent Service Robotics 9(1), 1-29, 2016.
    .. [3] S.-Z. Yu, H. Kobayashi, "An efficient forward-backward algorithm
       for an explicit-duration hidden Markov model", IEEE Signal Processing
       Letters 10(1), 11-14, 2003.

    Examples
    --------
    >>> from t2fmp_sklearn.baselines import HSMMRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> X, y, groups = make_letter_demos("G", n_demos=4, random_state=0)
    >>> hsmm = HSMMRegressor(n_states=8).fit(X, y, groups)
    >>> mean, std = hsmm.predict(X[:200], return_std=True)
    >>> mean.shape, std.shape
    ((200, 2), (200, 2))
    """

    _parameter_constraints: dict = {
        "n_states": [Interval(Integral, 1, None, closed="left")],
        "reg_covar": [Interval(Real, 0.0, None, closed="neither")],
        "max_iter": [Interval(Integral, 1, None, closed="left")],
        "tol": [Interval(Real, 0.0, None, closed="left")],
        "min_duration_std": [Interval(Real, 0.0, None, closed="left")],
        "activation_smoothing": [Interval(Real, 0.0, None, closed="neither")],
    }

    def __init__(
        self,
        n_states=8,
        *,
        reg_covar=1e-6,
        max_iter=100,
        tol=1e-3,
        min_duration_std=0.1,
        activation_smoothing=1.0,
    ):
        self.n_states = n_states
        self.reg_covar = reg_covar
        # The EM's stopping rule.
        self.max_iter, self.tol = max_iter, tol
        # The duration model and the smoothing of its activations.
        self.min_duration_std = min_duration_std
        self.activation_smoothing = activation_smoothing

    def _fit(self, X, Y, groups):
        """EM of the HMM, then the duration model and its activations."""
        _, demos = _demonstrations(self, X, Y, groups)
        data = np.vstack([np.column_stack([t, y]) for t, y in demos])
        lengths = np.array([t.size for t, _ in demos])
        self.n_demonstrations_ = len(demos)
        self._fit_hmm(data, lengths)
        starts = np.array([t[0] for t, _ in demos])
        span = sum(t[-1] - t[0] for t, _ in demos)
        gaps = int(np.sum(lengths - 1))
        self.start_time_ = float(starts.mean())
        self.time_step_ = float(span / gaps) if span > 0 and gaps > 0 else 1.0
        _, posteriors = self.hmm_.score_samples(self._standardise(data), lengths)
        self.duration_means_, self.duration_stds_ = duration_model(
            posteriors, lengths, self.min_duration_std
        )
        # Steps through the longest demonstration and until the chain has all
        # but surely reached its last state, then the smoothing window.
        last = max((t[-1] - self.start_time_) / self.time_step_ for t, _ in demos)
        chain = np.sum(self.duration_means_ + _DURATION_SIGMAS * self.duration_stds_)
        margin = int(np.ceil(_WINDOW_SIGMAS * self.activation_smoothing)) + 2
        n_steps = int(np.ceil(max(last, chain, 0.0))) + 1 + margin
        self.activations_ = duration_forward(
            self.hmm_.startprob_,
            semi_markov_transitions(self.hmm_.transmat_),
            duration_probabilities(self.duration_means_, self.duration_stds_),
            n_steps,
        )
        return self

    def _standardise(self, data):
        return (data - self.data_offset_) / self.data_scale_

    def _fit_hmm(self, data, lengths):
        """EM of the Gaussian HMM on the standardised data, from left to right."""
        self.data_offset_ = data.mean(axis=0)
        scale = data.std(axis=0)
        self.data_scale_ = np.where(scale > 0, scale, 1.0)
        standard = self._standardise(data)
        n_samples, n_dims = standard.shape
        startprob, transmat, means, covariances = left_to_right_init(
            standard, lengths, self.n_states, self.reg_covar
        )
        prior_weight = self.reg_covar * n_samples / self.n_states
        hmm = _gaussian_hmm()(
            n_components=self.n_states,
            covariance_type="full",
            means_prior=means,
            means_weight=prior_weight,
            covars_prior=prior_weight * np.eye(n_dims),
            covars_weight=n_dims + prior_weight,
            # A pseudo-count on the allowed transitions, so that a state no
            # demonstration reaches keeps a valid row.
            transmat_prior=1.0 + prior_weight,
            n_iter=self.max_iter,
            tol=self.tol * n_samples,
            params="tmc",
            init_params="",
        )
        hmm.startprob_, hmm.transmat_ = startprob, transmat
        hmm.means_, hmm.covars_ = means, covariances
        hmm.fit(standard, lengths)
        history = list(hmm.monitor_.history)
        self.hmm_ = hmm
        self.n_iter_ = int(hmm.monitor_.iter)
        self.converged_ = len(history) >= 2 and history[-1] - history[-2] < hmm.tol
        if not self.converged_:
            warnings.warn(
                f"The EM of the HMM did not converge in {self.n_iter_} iterations "
                "(raise max_iter or tol).",
                ConvergenceWarning,
                stacklevel=4,
            )
        log_jacobian = n_samples * np.sum(np.log(self.data_scale_))
        self.log_likelihood_ = float(hmm.score(standard, lengths) - log_jacobian)
        self.means_ = hmm.means_ * self.data_scale_ + self.data_offset_
        self.covariances_ = hmm.covars_ * np.outer(self.data_scale_, self.data_scale_)
        self.conditional_ = condition_gaussians(
            np.ones(self.n_states), self.means_, self.covariances_, 1
        )

    def _state_terms(self, X, order):
        """Activations (and their time derivatives) and the conditional means.

        Returns the list ``[h, dh/dt, d²h/dt²]`` up to ``order``, each of shape
        (n_samples, n_states), and ``m_k(t)`` of shape (n_samples, n_states,
        n_outputs).
        """
        time = _time_column(self, X)
        steps = (time - self.start_time_) / self.time_step_
        activations = smoothed_activations(
            steps, self.activations_, self.activation_smoothing, order
        )
        activations = [h / self.time_step_**k for k, h in enumerate(activations)]
        conditional = self.conditional_
        offset = time[:, None] - conditional.input_means[:, 0]
        state_means = (
            conditional.output_means
            + conditional.regression[:, :, 0] * offset[..., None]
        )
        return activations, state_means

    def _predict_mean(self, X):
        """``m(t) = Σ_k h_k m_k(t)`` at validated inputs."""
        (activation,), state_means = self._state_terms(X, 0)
        return np.einsum("nk,nko->no", activation, state_means)

    def _predict_mean_std(self, X):
        """``m(t)`` and the square root of the diagonal of its mixture covariance."""
        (activation,), state_means = self._state_terms(X, 0)
        mean = np.einsum("nk,nko->no", activation, state_means)
        within = np.diagonal(self.conditional_.covariances, axis1=1, axis2=2)
        # Σ_k h_k (σ_k² + (m_k − m)²), scaled by the largest spread of an active
        # state before squaring: far outside the demonstrated times the squares
        # would overflow.
        spread = state_means - mean[:, None]
        spread = np.where(activation[:, :, None] > 0.0, spread, 0.0)
        scale = np.maximum(np.abs(spread).max(axis=1), np.sqrt(within.max(axis=0)))
        terms = (np.sqrt(within) / scale[:, None]) ** 2 + (spread / scale[:, None]) ** 2
        return mean, scale * np.sqrt(np.einsum("nk,nko->no", activation, terms))

    def _derivatives(self, X, order):
        """``m``, ``dm/dt = Σ_k h_k' m_k + h_k R_k`` and
        ``d²m/dt² = Σ_k h_k'' m_k + 2 h_k' R_k`` (``R_k`` the slope of ``m_k``)."""
        activations, state_means = self._state_terms(X, order)
        slopes = self.conditional_.regression[:, :, 0]  # (k, o)
        result = [np.einsum("nk,nko->no", activations[0], state_means)]
        if order >= 1:
            velocity = np.einsum("nk,nko->no", activations[1], state_means)
            result.append((velocity + activations[0] @ slopes)[:, :, None])
        if order == 2:
            acceleration = np.einsum("nk,nko->no", activations[2], state_means)
            acceleration += 2.0 * activations[1] @ slopes
            result.append(acceleration[:, :, None, None])
        return result
