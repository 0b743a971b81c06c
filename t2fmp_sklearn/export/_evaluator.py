"""The evaluators of exported models: NumPy alone, for a control loop.

:func:`load_evaluator` reads a model file of
:func:`~t2fmp_sklearn.export.export_model` (never unpickling) and returns an
evaluator with ``predict(X)`` and ``predict_derivatives(X, order)``, equal to the
estimator's methods. It reuses the package's own NumPy-only reproduction: the
:class:`~t2fmp_sklearn.fuzzy.RuleSet` and its packed
:class:`~t2fmp_sklearn.fuzzy.ModelStack` (Eqs. (15)-(19)), the superposition of
Eqs. (23)-(25) and the GMR of :mod:`~t2fmp_sklearn.baselines._gmr_math`; importing this
module loads neither scikit-learn, SciPy, cvxpy nor pandas.
"""

import math

import numpy as np

from ..baselines import ConditionalGaussians, gmr_derivatives
from ..primitives import Superposition
from ..utils import check_order
from ._archive import file_name
from ._chart import PoseChart
from ._errors import ModelFileError
from ._format import GMR_FIELDS, read_model_file, rules_from_arrays


class Evaluator:
    """A fitted model read from a model file: ``predict`` and its derivatives.

    Built by :func:`load_evaluator`. The inputs are checked (two dimensions,
    ``n_features_in_`` columns, finite), nothing more: the checks of a
    scikit-learn estimator cost more than the model itself for one time step.

    Attributes
    ----------
    header : dict
        The header of the model file (format version, estimator class, sizes).
    n_features_in_ : int
        Number of inputs.
    n_outputs_ : int
        Number of columns of :meth:`predict`: the outputs, or for a pose
        primitive the pose's (one more than the rules' outputs of
        :meth:`predict_derivatives`).
    chart : PoseChart or None
        For a pose primitive, the map from the rules' rotation vectors to the
        quaternions of :meth:`predict`.
    """

    def __init__(self, header, chart=None):
        self.header = header
        self.chart = chart
        self.n_features_in_ = int(header["n_features_in"])
        self.n_outputs_ = int(header["n_outputs"]) + (chart is not None)
        self._single_output = bool(header["single_output"])

    def __repr__(self):
        return (
            f"{type(self).__name__}(estimator={self.header.get('estimator')!r}, "
            f"n_features_in={self.n_features_in_}, n_outputs={self.n_outputs_})"
        )

    def _inputs(self, X):
        """``X`` as a finite float64 array of shape (n_samples, n_features)."""
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != self.n_features_in_:
            raise ValueError(
                f"X must have shape (n_samples, {self.n_features_in_}), got {X.shape}."
            )
        if not _all_finite(X):
            raise ValueError("X contains NaN or infinity.")
        return X

    def predict(self, X):
        """The outputs at inputs ``X``, as the estimator's ``predict``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)

        Returns
        -------
        y : ndarray of shape (n_samples,) or (n_samples, n_outputs)
            1-D when the estimator was fitted on a 1-D ``y``; poses (positions
            and unit quaternions) for a pose primitive.
        """
        y = self._evaluate(self._inputs(X), 0)[0]
        if self.chart is not None:
            return self.chart.poses(y)
        return y[:, 0] if self._single_output else y

    def predict_derivatives(self, X, order=2):
        """The outputs and their derivatives in the inputs, analytically.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
        order : {0, 1, 2}, default=2
            1 adds the velocity ``dY[n, r, i] = ∂ξ_r/∂s_i``, 2 the acceleration
            ``d2Y[n, r, i, j]`` too (for a time input).

        Returns
        -------
        derivatives : list of ndarray
            ``order + 1`` arrays, those of the estimator's ``predict_derivatives``
            (always with an output axis; for a pose primitive, of the rules'
            outputs: positions and rotation vectors).
        """
        return self._evaluate(self._inputs(X), check_order(order))

    def _evaluate(self, X, order):
        raise NotImplementedError


#: Largest array checked element by element in Python (a control loop's one
#: sample): below it, two NumPy calls cost more than the loop.
_SMALL = 16


def _all_finite(a):
    """Whether every element of the array ``a`` is finite."""
    if a.size <= _SMALL:
        return all(map(math.isfinite, a.ravel().tolist()))
    return bool(np.isfinite(a).all())


def _finite(arrays, X):
    """``arrays``, after checking that the reproduction did not overflow."""
    if not all(_all_finite(a) for a in arrays):
        raise ValueError(
            "The reproduction at some rows of X is not finite in float64: the "
            f"inputs (up to {float(np.max(np.abs(X))):.3g}) lie too far from the "
            "training inputs."
        )
    return arrays


class RulesEvaluator(Evaluator):
    """A T2FMP, a (modulated) trajectory modulator or FMPEC: a rule set.

    Attributes
    ----------
    rules : RuleSet
        The fitted rules, Eqs. (15)-(19).
    """

    def __init__(self, header, rules, chart=None):
        super().__init__(header, chart)
        self.rules = rules
        rules.pack()  # every path packed at load, none in the control loop

    def _evaluate(self, X, order):
        row = self.rules.predict_one(X, order)  # a control loop's step: finite
        if row is not None:
            return row
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            derivatives = self.rules.predict_derivatives(X, order)
        return _finite(derivatives, X)


class SuperpositionEvaluator(Evaluator):
    """A trajectory superposition of rule-set candidates, Eqs. (23)-(25).

    Attributes
    ----------
    model : Superposition
        The candidates' rules (candidate after candidate), the keypoints and the
        priorities' parameters: the model the estimator reproduces.
    """

    def __init__(self, header, model, chart=None):
        super().__init__(header, chart)
        self.model = model
        model.candidates.pack()

    def _evaluate(self, X, order):
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            derivatives = self.model.predict_derivatives(X, order)
        return _finite(derivatives, X)


class GMREvaluator(Evaluator):
    """A Gaussian mixture regression, :class:`~t2fmp_sklearn.baselines.GMRRegressor`."""

    def __init__(self, header, conditional):
        super().__init__(header)
        self._conditional = ConditionalGaussians(**conditional)

    def _evaluate(self, X, order):
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            derivatives = gmr_derivatives(X, self._conditional, order)
        return _finite(derivatives, X)


def _input_units(arrays):
    if "input_units/mean" not in arrays:
        return None
    return arrays["input_units/mean"], arrays["input_units/scale"]


def _chart(header, arrays):
    chart = header.get("chart")
    if chart is None:
        return None
    return PoseChart(
        arrays["chart/reference"],
        chart["quaternion_columns"],
        chart["scalar_first"],
        header["n_outputs"],
    )


def _evaluator(header, arrays):
    """The evaluator of a read (and checked) model file."""
    kind = header["kind"]
    if kind == "gmr":
        conditional = {field: arrays[f"gmr/{field}"] for field in GMR_FIELDS}
        return GMREvaluator(header, conditional)
    rules = rules_from_arrays(header, arrays, _input_units(arrays))
    if kind == "rules":
        return RulesEvaluator(header, rules, _chart(header, arrays))
    model = Superposition(
        rules,
        header["n_candidates"],
        arrays["keypoint_inputs"],
        arrays["keypoint_outputs"],
        float(header["input_scale"]),
        float(header["fuzzifier"]),
    )
    return SuperpositionEvaluator(header, model, _chart(header, arrays))


def load_evaluator(path):
    """The evaluator of a model file written by :func:`export_model`.

    Reads the file with NumPy alone and never unpickles. Every field is checked
    before the evaluator is built: the header (types, ranges, sizes consistent
    with one another), then each array it declares, read within its declared
    size (a larger member is refused before it is decompressed), of its declared
    shape and dtype (float64, or bool for ``pinned``; nothing is cast) and of
    valid values (finite, fuzzifiers > 1, membership spreads in [0, 1], variances
    non-negative, input norms positive semi-definite). A file holding arrays its
    header does not declare is refused.

    Parameters
    ----------
    path : str or path-like or binary file object
        A ``.npz`` model file.

    Returns
    -------
    evaluator : RulesEvaluator or SuperpositionEvaluator or GMREvaluator
        With ``predict(X)`` and ``predict_derivatives(X, order)``.

    Raises
    ------
    ModelFileError
        A :class:`ValueError`, if the file is not a model file, is of a newer
        format version, or any of its fields is damaged or inconsistent; the
        message names the file and the field.
    FileNotFoundError
        If there is no such file.

    Examples
    --------
    >>> import io
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> from t2fmp_sklearn.export import export_model, load_evaluator
    >>> X, y, groups = make_letter_demos("A", n_demos=4, random_state=0)
    >>> model = Type2FuzzyRegressor(6, random_state=0).fit(X, y, groups=groups)
    >>> file = io.BytesIO()
    >>> export_model(model, file)
    >>> _ = file.seek(0)
    >>> evaluator = load_evaluator(file)
    >>> bool(abs(evaluator.predict(X[:5]) - model.predict(X[:5])).max() < 1e-12)
    True
    """
    header, arrays = read_model_file(path)
    try:
        with np.errstate(all="ignore"):
            return _evaluator(header, arrays)
    except (ValueError, TypeError, KeyError, IndexError, ArithmeticError) as error:
        if isinstance(error, ModelFileError):
            raise
        raise ModelFileError(
            f"{file_name(path)}: the model cannot be built from its fields "
            f"({type(error).__name__}: {error})."
        ) from error
