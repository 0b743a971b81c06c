"""Orientations as rotation vectors in the tangent space at a reference rotation.

A pose table holds positions and a unit quaternion per row. Quaternions are not a
vector space: ``q`` and ``-q`` are the same orientation (the double cover of the
rotations), and a weighted sum of unit quaternions is not unit. The logarithmic map
at a reference rotation ``R̄``,

    ``v = log(R̄⁻¹ R)``  (a rotation vector, ``‖v‖ ≤ π``),

turns every orientation into a point of ``R³`` whatever the sign of its quaternion,
and the exponential map ``R = R̄ exp(v)`` turns any ``v`` back into a rotation. A
regressor fitted on ``v`` (a T2FMP, whose outputs are C² in the inputs) thus gives
orientations that are C² in the inputs, and the quaternion
``q̄ ⊗ (sin(‖v‖/2) v/‖v‖, cos(‖v‖/2))`` is a smooth function of ``v`` (its sign
never jumps along a continuous ``v``).

The chart is exact for rotations about one axis through ``R̄`` and distorts
tangential distances by ``θ / (2 sin(θ/2))`` at an angle ``θ`` from ``R̄``; it
breaks at ``θ = π``, where the logarithm jumps between ``v`` and ``-v``.
Demonstrations that come close to ``π`` from their mean therefore warn.
"""

import warnings
from numbers import Integral, Real

import numpy as np
from scipy.spatial.transform import Rotation
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_array, check_is_fitted, validate_data

from .._rotvec import rotvec_axis_length
from ..utils import Interval, _fit_context

#: Names of the three tangent coordinates in ``get_feature_names_out``.
TANGENT_NAMES = ("rotvec_x", "rotvec_y", "rotvec_z")


def _rotations(quaternions, scalar_first, fallback):
    """Rotations of quaternion rows; rows of zero norm are ``fallback``.

    Every row is divided by its largest magnitude first, so that neither tiny nor
    huge (finite) rows under- or overflow in the norm that ``from_quat`` takes.
    """
    scale = np.max(np.abs(quaternions), axis=1, keepdims=True)
    degenerate = scale[:, 0] == 0.0
    rows = quaternions / np.where(degenerate[:, None], 1.0, scale)
    if degenerate.any():
        rows[degenerate] = fallback
    return Rotation.from_quat(rows, scalar_first=scalar_first)


def _periodic_rotvec(rotvecs):
    """Rotation vectors with their length reduced modulo 4π.

    ``exp(v/2)`` is 4π-periodic along any direction, so the reduction changes
    neither the rotation nor the sign of its quaternion, and keeps lengths where
    ``from_rotvec``'s trigonometry is accurate (its length computed with scaling,
    so that huge finite vectors do not overflow; an overflowing length counts 0).
    """
    axis, length = rotvec_axis_length(rotvecs)
    return axis * length


class QuaternionTangentSpace(TransformerMixin, BaseEstimator):
    """Map the quaternion columns of a pose table to a tangent space and back.

    ``transform`` replaces the four quaternion columns by the rotation vector
    ``v = log(R̄⁻¹ R)`` of each row's orientation relative to the reference
    ``R̄`` (the demonstrations' mean rotation, :meth:`Rotation.mean
    <scipy.spatial.transform.Rotation.mean>`), in the place of the first quaternion
    column; the other columns (positions) are kept as they are and in order.
    ``inverse_transform`` maps rotation vectors back to unit quaternions
    ``R̄ exp(v)``. Meant as the ``transformer`` of a
    :class:`~sklearn.compose.TransformedTargetRegressor` whose regressor learns the
    trajectory in the tangent space (see the user guide, *Orientation*).

    Parameters
    ----------
    quaternion_columns : sequence of 4 int
        Columns of the quaternion ``(x, y, z, w)`` (or ``(w, x, y, z)`` with
        ``scalar_first``), distinct, in ``[0, n_features)``.
    scalar_first : bool, default=False
        Whether the scalar part comes first in ``quaternion_columns``.
    warn_angle : float, default=150.0
        Angle in degrees from the reference beyond which :meth:`fit` warns that one
        chart does not cover the demonstrations well (the chart breaks at 180°,
        where the rotation vector jumps to its opposite).

    Attributes
    ----------
    reference_ : scipy.spatial.transform.Rotation
        ``R̄``, the mean rotation of the fitted orientations.
    max_angle_ : float
        Largest angle, in degrees, of a fitted orientation from ``R̄``.
    n_features_in_ : int
        Number of columns of the pose table.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Column names, when the table has string column names.
    n_features_out_ : int
        ``n_features_in_ - 1``.
    passthrough_columns_ : ndarray of int
        The columns of the pose table that are not the quaternion (positions), in
        order; they are the columns of the tangent table but ``tangent_columns_``.
    tangent_columns_ : ndarray of shape (3,) of int
        The columns of the rotation vector in the tangent table.

    See Also
    --------
    geodesic_angle : The angle between orientations.

    Notes
    -----
    A quaternion row of zero norm (no orientation) is read as the reference
    (tangent vector 0); rows are scaled before normalising, so finite input never
    gives non-finite output. Quaternions need not be unit or of consistent sign:
    ``q`` and ``-q`` give the same tangent vector. The returned quaternions are
    unit and ``q̄ ⊗ exp(v/2)`` with the canonical (``w ≥ 0``) ``q̄``: a smooth
    function of ``v``, so their sign is continuous along any continuous tangent
    trajectory.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.orientation import QuaternionTangentSpace
    >>> half = np.sqrt(0.5)
    >>> poses = np.array([[0.0, 0, 0, 1],           # x, y, z, w: identity
    ...                   [-half, 0, 0, -half]])    # 90° about x, negative sign
    >>> tangent = QuaternionTangentSpace([0, 1, 2, 3]).fit(poses)
    >>> tangent.transform(poses).round(4) + 0.0  # about x, ±45° from the mean
    array([[-0.7854,  0.    ,  0.    ],
           [ 0.7854,  0.    ,  0.    ]])
    >>> back = tangent.inverse_transform(tangent.transform(poses[[1]]))
    >>> bool(np.allclose(np.abs(back), half * np.array([1, 0, 0, 1])))
    True
    """

    _parameter_constraints: dict = {
        "quaternion_columns": ["array-like"],
        "scalar_first": ["boolean"],
        "warn_angle": [Interval(Real, 0.0, 180.0, closed="right")],
    }

    def __init__(self, quaternion_columns, *, scalar_first=False, warn_angle=150.0):
        self.quaternion_columns = quaternion_columns
        self.scalar_first = scalar_first
        self.warn_angle = warn_angle

    def _columns(self, n_features):
        """The quaternion columns, checked against the table's width."""
        columns = np.asarray(self.quaternion_columns)
        if (
            columns.shape != (4,)
            or not all(isinstance(c, Integral | np.integer) for c in columns.tolist())
            or len(set(columns.tolist())) != 4
            or columns.min() < 0
            or columns.max() >= n_features
        ):
            raise ValueError(
                "quaternion_columns must be 4 distinct column indices in "
                f"[0, {n_features}) (the pose table has {n_features} feature(s)), "
                f"got {self.quaternion_columns!r}."
            )
        return columns.astype(int)

    def _layout(self, n_features):
        """Where the columns go: other columns kept, the tangent at the first q."""
        columns = self._columns(n_features)
        first = int(columns.min())
        others = np.setdiff1d(np.arange(n_features), columns)
        before = others[others < first]
        self._quaternion = columns
        self.passthrough_columns_ = others
        # The tangent takes the place of the first quaternion column.
        self.tangent_columns_ = np.arange(len(before), len(before) + 3)
        self._kept = np.setdiff1d(np.arange(n_features - 1), self.tangent_columns_)

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y=None):
        """Fit the reference rotation, the mean of the table's orientations.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            The pose table (for a ``TransformedTargetRegressor``, its targets).
        y : None
            Ignored.

        Returns
        -------
        self : QuaternionTangentSpace

        Warns
        -----
        UserWarning
            If an orientation lies more than ``warn_angle`` from the reference.
        """
        X = validate_data(self, X, dtype=np.float64)
        self._layout(X.shape[1])
        identity = np.array([0.0, 0.0, 0.0, 1.0])
        if self.scalar_first:
            identity = np.roll(identity, 1)
        rotations = _rotations(X[:, self._quaternion], self.scalar_first, identity)
        # Rotation.mean is the chordal mean of the rotations: sign-invariant.
        self.reference_ = rotations.mean()
        self._reference_quat = self.reference_.as_quat(
            canonical=True, scalar_first=self.scalar_first
        )
        angles = np.linalg.norm((self.reference_.inv() * rotations).as_rotvec(), axis=1)
        self.max_angle_ = float(np.degrees(angles.max()))
        self.n_features_out_ = X.shape[1] - 1
        if self.max_angle_ > self.warn_angle:
            warnings.warn(
                f"An orientation lies {self.max_angle_:.1f}° from the mean rotation "
                f"(warn_angle={self.warn_angle}°): one tangent chart breaks at 180°, "
                "so a learnt orientation near there may turn the wrong way round. "
                "Split the motion, or give orientations relative to a rotation "
                "closer to all of them.",
                UserWarning,
                stacklevel=3,  # the caller of fit, through _fit_context
            )
        return self

    def transform(self, X):
        """Quaternion columns to rotation vectors at the reference.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Pose table; quaternions of any sign and norm.

        Returns
        -------
        Xt : ndarray of shape (n_samples, n_features - 1)
            The other columns in order, the tangent vector in the place of the
            first quaternion column.
        """
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        return self._to_tangent(X)

    def _to_tangent(self, X):
        rotations = _rotations(
            X[:, self._quaternion], self.scalar_first, self._reference_quat
        )
        tangent = (self.reference_.inv() * rotations).as_rotvec()
        Xt = np.empty((X.shape[0], self.n_features_out_))
        Xt[:, self._kept] = X[:, self.passthrough_columns_]
        Xt[:, self.tangent_columns_] = tangent
        return Xt

    def transform_partial(self, X):
        """:meth:`transform` for rows with free (NaN) coordinates, such as via-poses.

        A NaN position stays NaN; a quaternion is either given whole (its
        rotation vector is fixed) or NaN whole (its three tangent coordinates are
        free).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Pose rows, NaN where free; no infinity.

        Returns
        -------
        Xt : ndarray of shape (n_samples, n_features - 1)

        Raises
        ------
        ValueError
            If a quaternion is partly NaN.
        """
        check_is_fitted(self)
        X = check_array(X, dtype=np.float64, ensure_all_finite="allow-nan")
        if X.shape[1] != self.n_features_in_:
            raise ValueError(
                f"The poses have {X.shape[1]} columns; the pose table had "
                f"{self.n_features_in_}."
            )
        missing = np.isnan(X[:, self._quaternion])
        partial = missing.any(axis=1) & ~missing.all(axis=1)
        if partial.any():
            raise ValueError(
                "A quaternion is free (NaN) whole or not at all; rows "
                f"{np.flatnonzero(partial).tolist()} are partly NaN."
            )
        free = missing.all(axis=1)
        filled = X.copy()
        filled[np.ix_(free, self._quaternion)] = self._reference_quat
        Xt = self._to_tangent(np.nan_to_num(filled, nan=0.0))
        Xt[:, self._kept] = X[:, self.passthrough_columns_]  # NaN positions stay free
        Xt[np.ix_(free, self.tangent_columns_)] = np.nan
        return Xt

    def inverse_transform(self, X):
        """Rotation vectors back to unit quaternions, ``R̄ exp(v)``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features - 1)
            Tangent table, as returned by :meth:`transform`.

        Returns
        -------
        poses : ndarray of shape (n_samples, n_features)
            Unit quaternions, sign continuous in ``v``, in the quaternion columns.
        """
        check_is_fitted(self)
        X = check_array(X, dtype=np.float64)
        if X.shape[1] != self.n_features_out_:
            raise ValueError(
                f"X has {X.shape[1]} columns; the tangent table has "
                f"{self.n_features_out_}."
            )
        rotations = self.reference_ * Rotation.from_rotvec(
            _periodic_rotvec(X[:, self.tangent_columns_])
        )
        poses = np.empty((X.shape[0], self.n_features_in_))
        poses[:, self.passthrough_columns_] = X[:, self._kept]
        poses[:, self._quaternion] = rotations.as_quat(scalar_first=self.scalar_first)
        return poses

    def get_feature_names_out(self, input_features=None):
        """Names of the tangent table's columns.

        Parameters
        ----------
        input_features : array-like of str or None, default=None
            Names of the pose table's columns (default: ``feature_names_in_``, or
            ``x0, x1, ...``).

        Returns
        -------
        names : ndarray of str, shape (`n_features_out_`,)
        """
        check_is_fitted(self)
        if input_features is None:
            input_features = getattr(
                self,
                "feature_names_in_",
                [f"x{i}" for i in range(self.n_features_in_)],
            )
        input_features = np.asarray(input_features, dtype=object)
        if len(input_features) != self.n_features_in_:
            raise ValueError(
                f"input_features has {len(input_features)} names; expected "
                f"{self.n_features_in_}."
            )
        names = np.empty(self.n_features_out_, dtype=object)
        names[self._kept] = input_features[self.passthrough_columns_]
        names[self.tangent_columns_] = TANGENT_NAMES
        return names

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.transformer_tags.preserves_dtype = ["float64"]
        return tags
