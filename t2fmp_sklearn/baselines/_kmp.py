"""Kernelized movement primitives (KMP), the kernel baseline of [1].

KMP learns from a probabilistic *reference database* rather than from the raw
demonstrations: a Gaussian mixture regression (GMR) of the demonstrations gives,
at N reference inputs, a mean and a covariance of the outputs. A kernelized
regression then reproduces this reference and can be adapted to via-points by
editing the database. Notation of [1] (section "Kernelized movement primitives"):

- database ``D = {s_n, μ_n, Σ_n}``, n = 1..N: inputs ``s_n ∈ R^I``, means
  ``μ_n ∈ R^O`` and covariances ``Σ_n ∈ R^(O×O)``;
- kernel ``k(s, s') = exp(−ℓ ‖s − s'‖²)`` (``ℓ`` is ``gamma``), applied to every
  output alike: the block kernel is ``k(s, s') I_O``;
- ``K = [k(s_i, s_j) I_O]`` (NO × NO), ``Σ = blockdiag(Σ_1, ..., Σ_N)``,
  ``μ = [μ_1; ...; μ_N]``, ``k* = [k(s*, s_1) I_O, ..., k(s*, s_N) I_O]``;
- KMP mean ``E[ξ(s*)] = k* (K + λ Σ)^-1 μ``, here of the means relative to
  the mean training output ``μ̄`` (added back), on centred and scaled inputs;
- KMP covariance ``D[ξ(s*)] = (N / λ_c) (k(s*, s*) I_O − k* (K + λ_c Σ)^-1 k*ᵀ)``.

Both systems are solved through their Cholesky factors, never through an
explicit inverse. Via-points are new database entries with a small covariance;
a via-point whose input lies within ``via_replace_distance`` of a reference
input replaces that entry ([1], "Trajectory modulation"). The edited system is
solved through the factor of the fitted one (a bordered solve, O(N²) per
via-point, :mod:`._kmp_solver`), never refactorised.
Superposition fuses several databases with priorities ``γ_u(s)`` summing to 1:
``Σ(s) = (Σ_u (Σ_u / γ_u)^-1)^-1`` and ``μ(s) = Σ(s) Σ_u (Σ_u / γ_u)^-1 μ_u``
([1], "Trajectory superposition").

References
----------
.. [1] Y. Huang, L. Rozo, J. Silvério, D. G. Caldwell, "Kernelized movement
   primitives", The International Journal of Robotics Research 38(7),
   833-852, 2019.
"""

from numbers import Integral, Real

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.distance import cdist
from sklearn.base import clone
from sklearn.metrics.pairwise import rbf_kernel
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted

from ..utils import Interval, StrOptions, reference_inputs
from ._base import BaselineRegressor
from ._gmr import GMRRegressor
from ._kmp_math import (
    _FREE_OUTPUT_VARIANCE,
    _free_output_covariances,
    check_system_size,
    data_scales,
    kmp_covariance,
    kmp_derivatives,
    kmp_system,
)
from ._kmp_solver import EditedSystem, upper_cholesky

#: Fitted attributes that do not depend on the database.
_FIT_METADATA = (
    "n_features_in_",
    "feature_names_in_",
    "n_outputs_",
    "n_iter_",
    "gamma_",
    "mean_regularization_",
    "covariance_regularization_",
    "via_covariance_",
    "via_replace_distance_",
    "output_ndim_",
    "input_offset_",
    "input_scale_",
    "output_offset_",
)

#: The "scale" settings, relative to the squared input scale ``s_x²`` and the
#: mean output variance ``s_y²`` of the training data (:func:`data_scales`),
#: and for λ_c to the number N of reference inputs. On the letters (2 s of
#: time on 200 reference inputs, positions of variance ~20 cm²) they give
#: about γ = 60, λ = 0.01, λ_c = 50, ε = 1e-6 and 5.8e-4 s.
_SCALED = {
    "gamma": 20.0,  # ℓ = 20 / s_x²: a kernel width of 16 % of s_x
    "mean_regularization": 0.2,  # λ = 0.2 / s_y²
    "covariance_regularization": 5.0,  # λ_c = 5 N / s_y²
    "via_covariance": 5e-8,  # ε = 5e-8 s_y²
    "via_replace_distance": 1e-3,  # 1e-3 s_x
}


def _scaled_or_given(name, value, input_scale, output_scale, n_reference):
    """The value of a "scale"-able setting for data of the given squared scales
    and ``n_reference`` reference inputs."""
    if value != "scale":
        return float(value)
    factor = _SCALED[name]
    return {
        "gamma": factor / input_scale,
        "mean_regularization": factor / output_scale,
        "covariance_regularization": factor * n_reference / output_scale,
        "via_covariance": factor * output_scale,
        "via_replace_distance": factor * np.sqrt(input_scale),
    }[name]


def _edited_system(upper, regularization, rhs, inputs, covariances, rows, gamma):
    """The system ``K + λΣ`` of a database through the factor of its first rows.

    ``upper`` factors the entries ``rows`` of the database (in that order); the
    entries after them (appended by a modulation) are bordered on
    (:class:`EditedSystem`).
    """
    n_outputs = covariances.shape[1]
    n_kept = rows.size
    if n_kept == inputs.shape[0]:
        return EditedSystem.whole(upper, rhs)
    rows = (rows[:, None] * n_outputs + np.arange(n_outputs)).ravel()
    appended = slice(n_kept, None)
    n_appended = inputs.shape[0] - n_kept
    if n_kept:
        cross = np.kron(
            rbf_kernel(inputs[:n_kept], inputs[appended], gamma), np.eye(n_outputs)
        )
    else:  # every fitted entry replaced (a database of one input)
        cross = np.zeros((0, n_appended * n_outputs))
    corner = kmp_system(inputs[appended], covariances[appended], gamma, regularization)
    return EditedSystem(upper, rows, cross, corner, rhs)


class KMPRegressor(BaselineRegressor):
    """Kernelized movement primitives (KMP) on a GMR reference trajectory.

    ``fit`` builds the reference database of [1]_: a :class:`GMRRegressor`
    with ``n_components`` components is fitted on the joint data ``[X, y]``
    and evaluated at the reference inputs ``s_n``, giving means ``μ_n`` and
    conditional covariances ``Σ_n``. ``predict`` returns the KMP mean
    ``μ̄ + k* (K + λΣ)^-1 (μ − μ̄)`` (``μ̄`` the mean training output) and,
    with ``return_std``, the per-output standard deviation of the KMP
    covariance ``(N/λ_c)(k** − k* (K + λ_c Σ)^-1 k*ᵀ)``,
    with the Gaussian kernel ``k(s, s') = exp(−ℓ ‖s − s'‖²)`` on every output
    (``k* = [k(s*, s_n) I_O]``). :meth:`modulate` adapts the trajectory to
    via-points and returns a new fitted estimator; :func:`kmp_superpose`
    fuses several of them with priorities.

    The kernel and the regularisations are by default relative to the data
    (``"scale"``), so that the result does not depend on the units; the
    settings of the KMP authors' letter demonstrations are ``gamma=6.0,
    mean_regularization=1.0, covariance_regularization=60.0,
    via_covariance=1e-6, via_replace_distance=5e-4`` (for time in seconds and
    positions in centimetres).

    Parameters
    ----------
    n_components : int, default=8
        Number of components of the GMR reference model (the main knob of
        the reference; it replaces the ``n_components`` of ``reference``).
    reference : GMRRegressor or None, default=None
        Configuration of the GMR reference model; its ``n_components`` and
        ``random_state`` are replaced by this estimator's. None:
        ``GMRRegressor()`` (full covariances, ``reg_covar=1e-6``, k-means
        initialisation). Searched as ``reference__reg_covar``, ...
    n_reference : int or None, default=None
        Number N of reference inputs. None: every distinct training input (the
        time grid of demonstrations sampled at common times). An int with one
        input feature: N evenly spaced inputs over the training range; with
        several features: N distinct training inputs at evenly spaced ranks.
        Fit time grows as (N·O)³ and memory as (N·O)² (two N·O × N·O
        factors): with several input features and no common grid, set it to
        bound N. ``N·O`` may be at most 8 000 (each factor is then 512 MB),
        also after :meth:`modulate` appends via-points; ``fit`` refuses larger
        systems before allocating them (e.g. None on one demonstration of 1e5
        samples).
    gamma : float or "scale", default="scale"
        Kernel parameter ``ℓ`` of ``k(s, s') = exp(−ℓ ‖s − s'‖²)``, in inverse
        squared input units (the length scale of scikit-learn's ``RBF`` is
        ``1 / sqrt(2ℓ)``). "scale": ``ℓ = 20 / s_x²`` with
        ``s_x² = Σ_i Var(X_i)`` the squared scale of the training inputs
        (γ = 60 for 2-s strokes; the authors' letters use 6).
    mean_regularization : float or "scale", default="scale"
        ``λ`` of the KMP mean, in inverse squared output units. "scale":
        ``λ = 0.2 / s_y²`` with ``s_y²`` the mean variance of the training
        outputs (about 0.01 on the letters in cm; the authors use 1).
    covariance_regularization : float or "scale", default="scale"
        ``λ_c`` of the KMP covariance. "scale": ``λ_c = 5 N / s_y²`` with N
        the number of reference inputs (about 50 on the letters' 200 inputs;
        the authors use 60). Growing with N, it keeps the predicted spread
        independent of how densely the reference is sampled.
    via_covariance : float or "scale", default="scale"
        Default via-point covariance ``ε``, used as ``ε I_O`` by
        :meth:`modulate`. "scale": ``ε = 5e-8 s_y²`` (about 1e-6 on the
        letters, the authors' value).
    via_replace_distance : float or "scale", default="scale"
        A via-point replaces the nearest reference entry when their inputs are
        at most this (Euclidean) distance apart, and is inserted otherwise
        (the update rule of [1]_). "scale": ``1e-3 s_x`` (5.8e-4 s on 2-s
        strokes; the authors' code uses 5e-4 s). 0 replaces only an entry at
        exactly the same input.
    random_state : int, RandomState instance or None, default=None
        Seeds the GMR reference model.

    Attributes
    ----------
    reference_model_ : GMRRegressor or None
        The fitted GMR reference model (None for the result of
        :func:`kmp_superpose`).
    reference_inputs_ : ndarray of shape (n_reference, n_features)
        Database inputs ``s_n`` (via-points included after :meth:`modulate`).
    reference_means_ : ndarray of shape (n_reference, n_outputs)
        Database means ``μ_n``.
    reference_covariances_ : ndarray of shape (n_reference, n_outputs, n_outputs)
        Database covariances ``Σ_n``.
    dual_coef_ : ndarray of shape (n_reference, n_outputs)
        ``(K + λΣ)^-1 (μ − μ̄)``, one row per database entry (``μ̄`` is
        ``output_offset_``).
    mean_cholesky_ : ndarray of shape (n_fitted * n_outputs, \
            n_fitted * n_outputs)
        Upper Cholesky factor R of ``K + λΣ`` (``RᵀR``, point-major) of the
        fitted database (of ``n_fitted`` entries). The estimators returned
        by :meth:`modulate` share it and solve their edited system through it.
    covariance_cholesky_ : ndarray of shape (n_fitted * n_outputs, \
            n_fitted * n_outputs)
        Upper Cholesky factor of ``K + λ_c Σ`` of the fitted database.
    factored_rows_ : ndarray of shape (n_fitted,) of int
        The entries of the fitted database that head the current one, in the
        order of the factors (the rest were appended by :meth:`modulate`).
    gamma_, mean_regularization_, covariance_regularization_ : float
        The ``ℓ``, ``λ`` and ``λ_c`` in use (the "scale" ones computed).
    input_offset_ : ndarray of shape (n_features,)
        Mean of the training inputs; the kernel sees inputs centred on it.
    input_scale_ : float
        ``s_x``; the kernel sees inputs in this unit (with ``ℓ s_x²``).
    output_offset_ : ndarray of shape (n_outputs,)
        Mean ``μ̄`` of the training outputs: the KMP regresses the database
        means relative to it, and tends to it far from the reference.
    via_covariance_, via_replace_distance_ : float
        The ``ε`` and replacement distance in use.
    n_iter_ : int
        EM iterations of the GMR reference model.
    n_outputs_, n_features_in_, feature_names_in_
        The numbers of outputs O and of input features, and the feature
        names (string column names of ``X`` only), as for GMRRegressor.

    See Also
    --------
    GMRRegressor : The reference model.
    kmp_superpose : Fuse several KMPs with priority functions.

    Notes
    -----
    KMP is not invariant to units with fixed settings: the kernel is
    unitless, ``λΣ`` is in squared output units and ``ℓ`` in inverse squared
    input units. The "scale" settings make it so (scaling the inputs or the
    outputs scales the result alike, up to the GMR's absolute ``reg_covar``).
    They were chosen on the letters, where with them KMP reproduces as GMR
    does (the KMP mean follows its reference closely for a short kernel and a
    small ``λ``). The inputs are centred and scaled and the outputs centred
    before the kernel regression, so that an offset (``y + 1000``, time from
    an epoch) or a constant output changes nothing but the offset. Far from
    every reference input the kernel vanishes, so the mean tends to the mean
    training output and the standard deviation to ``sqrt(N/λ_c)``. ``fit``
    accepts ``groups`` and ignores them; there is no ``sample_weight``, as
    the GMR reference has none.

    References
    ----------
    .. [1] Y. Huang, L. Rozo, J. Silvério, D. G. Caldwell, "Kernelized movement
       primitives", The International Journal of Robotics Research 38(7),
       833-852, 2019.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.baselines import KMPRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> X, y, groups = make_letter_demos("G", n_demos=4, n_points=100,
    ...                                  random_state=0)
    >>> kmp = KMPRegressor(n_components=6, random_state=0).fit(X, y)
    >>> kmp.reference_inputs_.shape
    (100, 1)
    >>> via = kmp.modulate([[1.0]], [[0.0, 0.0]], via_covariance=1e-10)
    >>> bool(np.allclose(via.predict([[1.0]]), 0.0, atol=1e-4))
    True
    >>> via.reference_inputs_.shape  # t = 1.0 is on the grid: replaced
    (100, 1)
    """

    _parameter_constraints: dict = {
        "n_components": [Interval(Integral, 1, None, closed="left")],
        "reference": [GMRRegressor, None],
        "n_reference": [Interval(Integral, 1, None, closed="left"), None],
        **dict.fromkeys(
            ("gamma", "mean_regularization", "covariance_regularization"),
            [Interval(Real, 0.0, None, closed="neither"), StrOptions({"scale"})],
        ),
        "via_covariance": [
            Interval(Real, 0.0, None, closed="neither"),
            StrOptions({"scale"}),
        ],
        "via_replace_distance": [
            Interval(Real, 0.0, None, closed="left"),
            StrOptions({"scale"}),
        ],
        "random_state": ["random_state"],
    }

    def __init__(
        self,
        n_components=8,
        *,
        reference=None,
        n_reference=None,
        gamma="scale",
        mean_regularization="scale",
        covariance_regularization="scale",
        via_covariance="scale",
        via_replace_distance="scale",
        random_state=None,
    ):
        self.n_components = n_components
        self.reference = reference
        self.n_reference = n_reference
        self.gamma = gamma
        # The regularisations of the mean and covariance systems, then the
        # via-point settings.
        self.mean_regularization, self.covariance_regularization = (
            mean_regularization,
            covariance_regularization,
        )
        self.via_covariance = via_covariance
        self.via_replace_distance = via_replace_distance
        self.random_state = random_state

    def _fit(self, X, Y, groups):
        """Build the GMR reference database and factorise the KMP systems."""
        base = GMRRegressor() if self.reference is None else self.reference
        self.reference_model_ = clone(base).set_params(
            n_components=self.n_components,
            random_state=check_random_state(self.random_state),
        )
        scales = data_scales(X, Y)
        inputs = reference_inputs(X, self.n_reference)
        check_system_size(inputs.shape[0], Y.shape[1])
        self.reference_model_.fit(X, Y)
        for name in _SCALED:
            value = _scaled_or_given(
                name, getattr(self, name), *scales, inputs.shape[0]
            )
            setattr(self, f"{name}_", value)
        # The kernel sees centred inputs in units of s_x and the system centred
        # outputs: the result is the same in any units and offsets.
        self.input_offset_ = np.mean(X, axis=0)
        self.input_scale_ = float(np.sqrt(scales[0]))
        self.output_offset_ = np.mean(Y, axis=0)
        unit_gamma = self.gamma_ * self.input_scale_**2
        if not (np.isfinite(unit_gamma) and unit_gamma > 0):
            raise ValueError(
                f"gamma={self.gamma_} is out of range for inputs of scale "
                f"{self.input_scale_:.3g}: gamma * scale**2 must be positive "
                "and finite."
            )
        means, covariances = self.reference_model_.predict_distribution(inputs)
        self.n_iter_ = self.reference_model_.n_iter_
        self._set_database(inputs, means, covariances)
        return self

    def modulate(self, via_inputs, via_outputs, *, via_covariance=None):
        """Adapt the trajectory to via-points; return a new fitted estimator.

        Every via-point ``(s̄, ξ̄)`` becomes a database entry with mean ``ξ̄``
        and covariance ``Σ̄`` (small: the trajectory then passes through it).
        It replaces the reference entry whose input is nearest to ``s̄`` if
        they are at most ``via_replace_distance`` apart, and is inserted
        otherwise ([1], "Trajectory modulation"). The edited system is solved
        through the Cholesky factor of the fitted one (O(N²) per via-point,
        no refactorisation); the covariance system likewise, when a
        covariance is predicted. This estimator is not changed.

        Parameters
        ----------
        via_inputs : array-like of shape (n_via, n_features)
            Inputs ``s̄`` of the via-points (e.g. the via-times).
        via_outputs : array-like of shape (n_via, n_outputs)
            Desired outputs ``ξ̄``. NaN leaves an output free at that via-point:
            it gets the current prediction as mean, no correlation with the
            other outputs and a variance 1e8 times the largest reference
            variance, so it carries no information. A 1-D array is accepted
            when there is a single output.
        via_covariance : float or array-like of shape (n_outputs, n_outputs) \
                or (n_via, n_outputs, n_outputs), default=None
            Covariance ``Σ̄`` of the via-points: a float ``ε`` gives ``ε I_O``;
            None uses ``via_covariance_``. Matrices must be symmetric
            positive definite.

        Returns
        -------
        modulated : KMPRegressor
            A fitted copy with the via-points in its database.

        Raises
        ------
        ValueError
            If the estimator is not fitted, an input is not finite (NaN is
            allowed in ``via_outputs``), a shape is wrong, a via-point has no
            desired output, two via-points compete for the same reference
            entry or lie within ``via_replace_distance`` of each other, or a
            covariance is not positive definite.
        """
        check_is_fitted(self)
        via_inputs, via_outputs, via_cov = self._check_via_points(
            via_inputs, via_outputs, via_covariance
        )
        via_outputs, via_cov = self._fill_free_outputs(via_inputs, via_outputs, via_cov)
        replaced = self._replaced_entries(via_inputs)
        # The database is [fitted entries kept; appended entries]: the replaced
        # ones leave their part, the via-points are appended.
        n_kept = self.factored_rows_.size
        kept = np.setdiff1d(np.arange(self.reference_inputs_.shape[0]), replaced)
        database = (
            np.vstack([self.reference_inputs_[kept], via_inputs]),
            np.vstack([self.reference_means_[kept], via_outputs]),
            np.concatenate([self.reference_covariances_[kept], via_cov]),
        )
        fitted_kept = self.factored_rows_[kept[kept < n_kept]]
        return self._with_database(
            database,
            fitted=(self.mean_cholesky_, self.covariance_cholesky_, fitted_kept),
            reference_model=self.reference_model_,
        )

    def with_database(self, inputs, means, covariances):
        """A new fitted KMP with this one's settings on another reference database.

        The database of a superposition of KMPs (:func:`kmp_superpose`), say:
        factorised afresh; this estimator is not changed.

        Parameters
        ----------
        inputs : ndarray of shape (n_reference, n_features)
        means : ndarray of shape (n_reference, n_outputs)
        covariances : ndarray of shape (n_reference, n_outputs, n_outputs)

        Returns
        -------
        kmp : KMPRegressor
        """
        check_is_fitted(self)
        return self._with_database((inputs, means, covariances))

    def _with_database(self, database, *, fitted=None, reference_model=None):
        """A new fitted KMP with this one's parameters and fit metadata, on a database.

        The one constructor of derived estimators (modulation, superposition):
        ``database`` is ``(inputs, means, covariances)``; ``fitted`` the factors
        of a fitted database and the indices of its entries that head
        ``database`` (the rest is appended), factorised afresh when None.
        """
        derived = clone(self)
        for name in _FIT_METADATA:
            if hasattr(self, name):
                setattr(derived, name, getattr(self, name))
        derived.reference_model_ = reference_model
        for name, value in self._database(*database, fitted=fitted).items():
            setattr(derived, name, value)
        return derived

    def _set_database(self, inputs, means, covariances):
        """Store a database, its factors and the KMP mean's dual coefficients."""
        for name, value in self._database(inputs, means, covariances).items():
            setattr(self, name, value)

    def _database(self, inputs, means, covariances, *, fitted=None):
        """The fitted attributes of a database under this KMP's settings.

        Returns
        -------
        attributes : dict
            ``reference_inputs_``, ``reference_means_``,
            ``reference_covariances_``, the factors ``mean_cholesky_`` and
            ``covariance_cholesky_``, ``factored_rows_`` (the database rows in
            the order of the factors) and ``dual_coef_``.
        """
        check_system_size(inputs.shape[0], self.n_outputs_)
        standard, gamma = self._standardized(inputs), self._unit_gamma()
        if fitted is None:
            mean_factor = upper_cholesky(
                kmp_system(standard, covariances, gamma, self.mean_regularization_)
            )
            covariance_factor = upper_cholesky(
                kmp_system(
                    standard, covariances, gamma, self.covariance_regularization_
                )
            )
            fitted = (mean_factor, covariance_factor, np.arange(inputs.shape[0]))
        system = _edited_system(
            fitted[0],
            self.mean_regularization_,
            (means - self.output_offset_).reshape(-1, 1),
            standard,
            covariances,
            fitted[2],
            gamma,
        )
        return {
            "reference_inputs_": inputs,
            "reference_means_": means,
            "reference_covariances_": covariances,
            "mean_cholesky_": fitted[0],
            "covariance_cholesky_": fitted[1],
            "factored_rows_": fitted[2],
            "dual_coef_": system.solution.reshape(means.shape),
        }

    def _system(self, upper, regularization, rhs=None):
        """The system ``K + λΣ`` of the database, solved through a fitted factor.

        Parameters
        ----------
        upper : ndarray
            ``mean_cholesky_`` or ``covariance_cholesky_``.
        regularization : float
            Its ``λ``.
        rhs : ndarray of shape (n_reference * n_outputs, q), default=None
            Solved in the same pass (``system.solution``).

        Returns
        -------
        system : EditedSystem
        """
        return _edited_system(
            upper,
            regularization,
            rhs,
            self._standardized(self.reference_inputs_),
            self.reference_covariances_,
            self.factored_rows_,
            self._unit_gamma(),
        )

    def _standardized(self, inputs):
        """Inputs centred and in units of the training inputs' scale ``s_x``."""
        return (inputs - self.input_offset_) / self.input_scale_

    def _unit_gamma(self):
        """``ℓ`` for the standardised inputs: ``ℓ s_x²``."""
        return self.gamma_ * self.input_scale_**2

    def _kernel_rows(self, X):
        """``k(s*, s_n)`` of validated inputs and the database, (n_samples, N)."""
        return rbf_kernel(
            self._standardized(X),
            self._standardized(self.reference_inputs_),
            self._unit_gamma(),
        )

    def _predict_mean(self, X):
        """KMP mean at validated inputs, shape (n_samples, n_outputs)."""
        return self.output_offset_ + self._kernel_rows(X) @ self.dual_coef_

    def _predict_mean_std(self, X):
        """KMP mean and the square root of the diagonal of its covariance."""
        mean, cov = self._predict_mean_cov(X)
        return mean, np.sqrt(np.maximum(np.diagonal(cov, axis1=1, axis2=2), 0.0))

    def _derivatives(self, X, order):
        """Analytic derivatives of the KMP mean (:func:`kmp_derivatives`)."""
        derivatives = kmp_derivatives(
            self._standardized(X),
            self._standardized(self.reference_inputs_),
            self.dual_coef_,
            self._unit_gamma(),
            order,
        )
        # Back from standardised inputs: d/ds = (1 / s_x) d/du.
        derivatives[0] = derivatives[0] + self.output_offset_
        return [values / self.input_scale_**k for k, values in enumerate(derivatives)]

    def _predict_mean_cov(self, X):
        """KMP mean (n_samples, n_outputs) and covariance (n_samples,
        n_outputs, n_outputs) at validated inputs (fused by
        :func:`kmp_superpose`)."""
        kernel_rows = self._kernel_rows(X)
        n_reference = self.reference_inputs_.shape[0]
        cov = kmp_covariance(
            kernel_rows,
            self._system(self.covariance_cholesky_, self.covariance_regularization_),
            self.n_outputs_,
            n_reference / self.covariance_regularization_,
        )
        return self.output_offset_ + kernel_rows @ self.dual_coef_, cov

    def _fill_free_outputs(self, via_inputs, via_outputs, via_cov):
        """Give the NaN (free) via-outputs the current prediction and no weight."""
        free = np.isnan(via_outputs)
        if not free.any():
            return via_outputs, via_cov
        largest = np.max(np.diagonal(self.reference_covariances_, 0, 1, 2))
        return (
            np.where(free, self._predict_mean(via_inputs), via_outputs),
            _free_output_covariances(via_cov, free, _FREE_OUTPUT_VARIANCE * largest),
        )

    def _check_via_points(self, via_inputs, via_outputs, via_covariance):
        """Validate via-points; return float arrays and covariances (n_via, O, O)."""
        via_inputs, via_outputs = self._check_via_arrays(via_inputs, via_outputs)
        return (
            via_inputs,
            via_outputs,
            self._check_via_covariance(via_covariance, via_inputs.shape[0]),
        )

    def _check_via_covariance(self, via_covariance, n_via):
        """Via-point covariances as an array of shape (n_via, n_outputs, n_outputs)."""
        n_outputs = self.n_outputs_
        if via_covariance is None:
            via_covariance = self.via_covariance_
        cov = np.asarray(via_covariance, dtype=np.float64)
        if cov.ndim == 0:
            if not (np.isfinite(cov) and cov > 0):
                raise ValueError(
                    f"via_covariance must be positive and finite, got {cov}."
                )
            return np.broadcast_to(
                cov * np.eye(n_outputs), (n_via, n_outputs, n_outputs)
            )
        if cov.shape == (n_outputs, n_outputs):
            cov = np.broadcast_to(cov, (n_via, n_outputs, n_outputs))
        if cov.shape != (n_via, n_outputs, n_outputs):
            raise ValueError(
                f"via_covariance must be a float or of shape ({n_outputs}, "
                f"{n_outputs}) or ({n_via}, {n_outputs}, {n_outputs}), got "
                f"{cov.shape}."
            )
        if not np.all(np.isfinite(cov)) or not np.allclose(cov, np.swapaxes(cov, 1, 2)):
            raise ValueError("via_covariance must be finite and symmetric.")
        try:
            np.linalg.cholesky(cov)
        except np.linalg.LinAlgError as exc:
            raise ValueError("via_covariance must be positive definite.") from exc
        return cov

    def _replaced_entries(self, via_inputs):
        """Database indices replaced by via-points (the update rule of [1]).

        ``via_inputs`` is (n_via, n_features); the result (n_replaced,) holds
        the index of the entry each replacing via-point takes over.
        """
        threshold = self.via_replace_distance_
        if via_inputs.shape[0] > 1:
            gaps = cdist(via_inputs, via_inputs)
            np.fill_diagonal(gaps, np.inf)
            close = np.argwhere(np.triu(gaps <= threshold))
            if close.size:
                raise ValueError(
                    f"via-points {close[0].tolist()} are within "
                    f"via_replace_distance={threshold} of each other; give one "
                    "via-point per input."
                )
        distance, nearest = cKDTree(self.reference_inputs_).query(via_inputs)
        replaced = nearest[distance <= threshold]
        if np.unique(replaced).size < replaced.size:
            raise ValueError(
                "Several via-points would replace the same reference entry; "
                "space them more than via_replace_distance="
                f"{threshold} from each other's nearest reference input."
            )
        return replaced
