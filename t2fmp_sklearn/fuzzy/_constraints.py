"""Linear constraints on the local models and their quadratic programs, Eqs. (13)-(14).

A constraint object states inequalities on the coefficient vectors
``a = [a_0, a_1, ..., a_I]`` of the local models ``ξ_l(s) = a · [1; s]`` of some rules
of one output model, in the units of the training data. The regressor turns every
constraint into rows ``C a >= d`` and solves the constrained least-squares problems of
Eqs. (13)-(14) with cvxpy and the Clarabel solver.

Three kinds cover the usual needs:

- :class:`OutputBounds`: ``lower <= ξ_l(s) <= upper`` for every ``s`` in an input box
  (positions inside a workspace). A linear function is bounded on a box iff it is
  bounded at the box's vertices, so the box gives ``2^I`` rows per bound, not one per
  input sample. Since the model output is a convex combination of the local outputs
  (Eq. (18)), bounding every local output bounds the output.
- :class:`SlopeBounds`: ``lower <= a_j <= upper`` for the coefficient of input ``j``
  (for a time input: bounds on each local model's velocity).
- :class:`LinearConstraint`: raw rows ``A a >= b``.

An equality (``lower == upper``, or two opposite rows with opposite right-hand
sides) is passed to the solver as an equality, not as two opposite inequalities:
an interior-point solver needs a strictly feasible point, which a pair of opposite
inequalities does not have.

Each quadratic program is built once per shape with cvxpy parameters (disciplined
parametrised programming) and re-solved by changing parameter values; the problems
live in a per-thread cache, never in an estimator's state, and are solved without
warm start (whatever the solver options say), so that a result does not depend on
what the cache solved before, nor on the thread.
"""

import threading
import warnings
from dataclasses import dataclass
from itertools import product
from numbers import Integral, Real

import numpy as np

_BOUNDS = ("lower", "upper", "both")


class SolverWarning(UserWarning):
    """The QP solver reported an inaccurate optimum, which was used anyway."""


def _check_bound(bound):
    if bound not in _BOUNDS:
        raise ValueError(f"bound must be one of {_BOUNDS}, got {bound!r}.")


def _check_limit(value, name, owner):
    """A bound as a float, ``None`` for no bound (also for ``-inf`` / ``+inf``).

    ``name`` is ``"lower"`` or ``"upper"``; an infinite bound on its own side means
    no bound, one on the other side (``lower=inf``) can never hold.
    """
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, Real):
        raise TypeError(
            f"{owner}: {name} must be a real number or None, got "
            f"{type(value).__name__} {value!r}."
        )
    value = float(value)
    if np.isnan(value):
        raise ValueError(f"{owner}: {name} must be a number or None, got nan.")
    if np.isinf(value):
        if (value < 0) == (name == "lower"):
            return None  # lower=-inf, upper=+inf: no bound on that side
        raise ValueError(
            f"{owner}: {name}={value} can never hold; use a finite bound or None."
        )
    return value


def _checked_limits(constraint, owner):
    """``(lower, upper)`` of a bounds object, validated and ordered."""
    lower = _check_limit(constraint.lower, "lower", owner)
    upper = _check_limit(constraint.upper, "upper", owner)
    if lower is not None and upper is not None and lower > upper:
        raise ValueError(
            f"{owner}: lower={constraint.lower} > upper={constraint.upper} (output "
            f"{constraint.output})."
        )
    return lower, upper


def _input_box(box, n_inputs, owner):
    """The input box as an array of shape (2, n_inputs), or a ValueError."""
    try:
        box = np.asarray(box, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{owner}: input_range must be numeric [low, high] per input ({exc})."
        ) from exc
    if n_inputs == 1 and box.shape == (2,):
        box = box[:, None]
    if box.shape != (2, n_inputs):
        raise ValueError(
            f"{owner}: input_range must have shape (2, n_inputs) = (2, {n_inputs}), "
            f"[low, high] per input, got shape {box.shape}."
        )
    if not np.all(np.isfinite(box)):
        raise ValueError(f"{owner}: input_range must be finite, got {box.tolist()}.")
    if not np.all(box[0] <= box[1]):
        raise ValueError(f"{owner}: input_range low > high: {box.tolist()}.")
    return box


def _rule_indices(rules, n_rules, what):
    """Validated rule indices (all rules for ``None``)."""
    if rules is None:
        return np.arange(n_rules)
    indices = np.atleast_1d(np.asarray(rules))
    if indices.dtype == bool or not (
        np.issubdtype(indices.dtype, np.integer) or indices.size == 0
    ):
        raise TypeError(
            f"{what}: rules must be None, an int or a sequence of int, got {rules!r}."
        )
    indices = np.unique(indices.astype(int))
    if indices.size and (indices.min() < 0 or indices.max() >= n_rules):
        raise ValueError(
            f"{what}: rules {indices.tolist()} out of range for {n_rules} rules."
        )
    return indices


def _check_output(output, what):
    if isinstance(output, bool) or not isinstance(output, Integral):
        raise TypeError(f"{what}: output must be an int, got {output!r}.")


@dataclass(frozen=True)
class LinearConstraint:
    """Raw linear inequalities ``A a >= b`` on the local models of one output.

    Parameters
    ----------
    A : array-like of shape (n_rows, n_inputs + 1)
        Rows acting on ``a = [a_0, a_1, ..., a_I]`` (intercept first).
    b : array-like of shape (n_rows,)
        Right-hand sides.
    output : int, default=0
        Index of the output dimension (the column of ``y``) whose model is
        constrained.
    rules : int, array-like of int or None, default=None
        Rules constrained; ``None`` means all.
    bound : {"lower", "upper", "both"}, default="both"
        Whether the rows act on the lower coefficients ``a̲`` (Eq. (13)), the upper
        coefficients ``ā`` (Eq. (14)) or both.

    Examples
    --------
    >>> from t2fmp_sklearn.fuzzy import LinearConstraint
    >>> c = LinearConstraint([[1.0, 0.0]], [0.0], output=1)  # intercepts >= 0
    >>> rules, C, d, bound = c.rows(n_inputs=1, n_rules=3, input_range=None)
    >>> rules, C
    (array([0, 1, 2]), array([[1., 0.]]))
    """

    A: object
    b: object
    output: int = 0
    rules: object = None
    bound: str = "both"

    def rows(self, n_inputs, n_rules, input_range):
        """Rows ``(rules, C, d, bound)`` of this constraint.

        Parameters
        ----------
        n_inputs : int
            ``I``.
        n_rules : int
            Number of rules of the output model.
        input_range : ndarray of shape (2, n_inputs) or None
            Unused (present for a common interface).

        Returns
        -------
        rules : ndarray of int
        C : ndarray of shape (n_rows, n_inputs + 1)
        d : ndarray of shape (n_rows,)
        bound : str
        """
        _check_bound(self.bound)
        _check_output(self.output, "LinearConstraint")
        try:
            A = np.atleast_2d(np.asarray(self.A, dtype=float))
            b = np.atleast_1d(np.asarray(self.b, dtype=float))
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"LinearConstraint: A and b must be numeric ({exc})."
            ) from exc
        if A.ndim != 2 or b.ndim != 1 or A.shape != (b.shape[0], n_inputs + 1):
            raise ValueError(
                f"LinearConstraint: A must have shape (n_rows, {n_inputs + 1}) and b "
                f"shape (n_rows,), got {A.shape} and {b.shape}."
            )
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
            raise ValueError(
                f"LinearConstraint (output {self.output}): A and b must be finite."
            )
        rules = _rule_indices(self.rules, n_rules, "LinearConstraint")
        return rules, A, b, self.bound


@dataclass(frozen=True)
class OutputBounds:
    """Bounds on the local outputs over an input box: ``lower <= a · [1; s] <= upper``.

    Parameters
    ----------
    lower, upper : float or None, default=None
        Bounds on the local output (``None``, or ``-inf`` for ``lower`` and
        ``inf`` for ``upper``: no bound on that side; ``lower == upper``: an
        equality).
    output : int, default=0
        Index of the output dimension constrained.
    input_range : array-like of shape (2, n_inputs) or None, default=None
        ``[low, high]`` per input; ``None`` means the range of the training inputs.
    rules : int, array-like of int or None, default=None
        Rules constrained; ``None`` means all.
    bound : {"lower", "upper", "both"}, default="both"
        Coefficients constrained (see :class:`LinearConstraint`).

    Examples
    --------
    >>> from t2fmp_sklearn.fuzzy import OutputBounds
    >>> rows = OutputBounds(lower=-1.0, upper=2.0).rows(1, 4, [[0.0], [1.0]])
    >>> rows[1], rows[2]
    (array([[ 1.,  0.],
           [ 1.,  1.],
           [-1., -0.],
           [-1., -1.]]), array([-1., -1., -2., -2.]))
    """

    lower: float | None = None
    upper: float | None = None
    output: int = 0
    input_range: object = None
    rules: object = None
    bound: str = "both"

    def rows(self, n_inputs, n_rules, input_range):
        """Rows at the vertices of the input box (see :meth:`LinearConstraint.rows`)."""
        _check_bound(self.bound)
        _check_output(self.output, "OutputBounds")
        lower, upper = _checked_limits(self, "OutputBounds")
        box = input_range if self.input_range is None else self.input_range
        box = _input_box(box, n_inputs, "OutputBounds")
        vertices = np.array(list(product(*box.T)))  # (2^I, I)
        regressors = np.c_[np.ones(len(vertices)), vertices]
        C, d = [np.empty((0, n_inputs + 1))], [np.empty(0)]
        if lower is not None:
            C.append(regressors)
            d.append(np.full(len(vertices), lower))
        if upper is not None:
            C.append(-regressors)
            d.append(np.full(len(vertices), -upper))
        rules = _rule_indices(self.rules, n_rules, "OutputBounds")
        return rules, np.vstack(C), np.concatenate(d), self.bound


@dataclass(frozen=True)
class SlopeBounds:
    """Bounds on one slope of the local models: ``lower <= a_j <= upper``.

    For a time input, ``a_j`` is the velocity of each local model (the model's own
    velocity also has a term from the changing memberships).

    Parameters
    ----------
    lower, upper : float or None, default=None
        Bounds on the coefficient of input ``feature`` (``None`` or an infinity
        on its own side: no bound; ``lower == upper``: an equality).
    output : int, default=0
        Index of the output dimension constrained.
    feature : int, default=0
        Index of the input whose coefficient is bounded.
    rules, bound
        As for :class:`OutputBounds`.

    Examples
    --------
    >>> from t2fmp_sklearn.fuzzy import SlopeBounds
    >>> SlopeBounds(upper=3.0).rows(1, 2, None)[1:3]
    (array([[-0., -1.]]), array([-3.]))
    """

    lower: float | None = None
    upper: float | None = None
    output: int = 0
    feature: int = 0
    rules: object = None
    bound: str = "both"

    def rows(self, n_inputs, n_rules, input_range):
        """Rows on the slope coefficient (see :meth:`LinearConstraint.rows`)."""
        _check_bound(self.bound)
        _check_output(self.output, "SlopeBounds")
        lower, upper = _checked_limits(self, "SlopeBounds")
        if (
            isinstance(self.feature, bool)
            or not isinstance(self.feature, Integral)
            or not 0 <= self.feature < n_inputs
        ):
            raise ValueError(
                f"SlopeBounds: feature must be an int in [0, {n_inputs}) (the index "
                f"of an input), got {self.feature!r}."
            )
        unit = np.zeros(n_inputs + 1)
        unit[1 + self.feature] = 1.0
        C, d = [], []
        if lower is not None:
            C.append(unit)
            d.append(lower)
        if upper is not None:
            C.append(-unit)
            d.append(-upper)
        rules = _rule_indices(self.rules, n_rules, "SlopeBounds")
        return rules, np.array(C).reshape(-1, n_inputs + 1), np.array(d), self.bound


#: Rounding (decimals) of unit-norm rows when matching duplicated or opposite rows.
_ROW_DECIMALS = 12

#: Relative width under which ``lo <= c x <= hi`` is taken as ``c x = (lo + hi) / 2``.
_EQUALITY_WIDTH = 1e-12


def reduce_rows(C, d):
    """Drop redundant rows of ``C a >= d``: scale each row to unit norm, merge
    identical rows (keeping the largest right-hand side), drop zero rows that hold.

    Parameters
    ----------
    C : ndarray of shape (n_rows, p)
    d : ndarray of shape (n_rows,)

    Returns
    -------
    C, d : reduced arrays
    infeasible : bool
        Whether a zero row asks ``0 >= d`` with ``d > 0``, or two opposite rows ask
        ``c a >= lo`` and ``c a <= hi`` with ``lo > hi``.
    """
    norms = np.linalg.norm(C, axis=1)
    zero = norms <= 1e-300
    infeasible = bool(np.any(d[zero] > 0.0))
    C, d, norms = C[~zero], d[~zero], norms[~zero]
    C = C / norms[:, None]
    d = d / norms
    if C.shape[0] == 0:
        return C, d, infeasible
    keys = np.round(C, _ROW_DECIMALS)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    merged_d = np.full(first.size, -np.inf)
    np.maximum.at(merged_d, inverse, d)
    C = C[first]
    row, partner = _opposite_pairs(C)
    low, high = merged_d[row], -merged_d[partner]
    infeasible |= bool(np.any(low - high > _EQUALITY_WIDTH * _magnitude(low, high)))
    return C, merged_d, infeasible


def _magnitude(low, high):
    return np.maximum(np.abs(low), np.abs(high))


def _opposite_pairs(C):
    """Pairs ``(i, j)``, ``i < j``, of rows with ``C[j] = -C[i]`` (unit rows, no
    duplicates)."""
    keys = np.round(C, _ROW_DECIMALS)
    n_rows = keys.shape[0]
    _, inverse = np.unique(np.vstack([keys, -keys]), axis=0, return_inverse=True)
    inverse = inverse.ravel()
    owner = np.full(inverse.max() + 1, -1)
    owner[inverse[:n_rows]] = np.arange(n_rows)
    partner = owner[inverse[n_rows:]]  # row holding -C[i], or -1
    row = np.flatnonzero(partner > np.arange(n_rows))
    return row, partner[row]


def split_equalities(C, d):
    """Split ``C x >= d`` into inequalities and the equalities hidden in it.

    Two opposite rows ``c x >= lo`` and ``-c x >= -hi`` with ``hi - lo`` within
    ``1e-12`` of their magnitude (``lower == upper`` of a bound) are the equality
    ``c x = (lo + hi) / 2``.

    Parameters
    ----------
    C : ndarray of shape (n_rows, n)
    d : ndarray of shape (n_rows,)

    Returns
    -------
    C, d : ndarray of shape (n_inequalities, n) and (n_inequalities,)
        The remaining inequalities, reduced (:func:`reduce_rows`).
    E, f : ndarray of shape (n_equalities, n) and (n_equalities,)
        ``E x = f``.
    infeasible : bool
        As returned by :func:`reduce_rows`.
    """
    C, d, infeasible = reduce_rows(C, d)
    if C.shape[0] == 0:
        return C, d, np.empty((0, C.shape[1])), np.empty(0), infeasible
    row, partner = _opposite_pairs(C)
    low, high = d[row], -d[partner]
    tight = high - low <= _EQUALITY_WIDTH * _magnitude(low, high)
    row, partner = row[tight], partner[tight]
    keep = np.ones(C.shape[0], dtype=bool)
    keep[row] = keep[partner] = False
    E, f = C[row], 0.5 * (low[tight] + high[tight])
    return C[keep], d[keep], E, f, infeasible


class _LeastSquaresProgram:
    """``min ½‖P x - q‖²  s.t.  C x >= d, E x = f`` as a parametrised cvxpy problem."""

    def __init__(self, n_vars, n_rows, n_equalities):
        import cvxpy as cp

        self.x = cp.Variable(n_vars)
        self.P = cp.Parameter((n_vars, n_vars))
        self.q = cp.Parameter(n_vars)
        self.rows = []
        constraints = []
        if n_rows:
            C, d = cp.Parameter((n_rows, n_vars)), cp.Parameter(n_rows)
            self.rows.append((C, d))
            constraints.append(C @ self.x >= d)
        if n_equalities:
            E, f = cp.Parameter((n_equalities, n_vars)), cp.Parameter(n_equalities)
            self.rows.append((E, f))
            constraints.append(E @ self.x == f)
        objective = cp.Minimize(0.5 * cp.sum_squares(self.P @ self.x - self.q))
        self.problem = cp.Problem(objective, constraints)
        assert self.problem.is_dcp(dpp=True)

    def solve(self, P, q, rows, solver_options):
        """Status and solution for the data ``P, q`` and ``rows = [(C, d), (E, f)]``
        (the non-empty blocks only)."""
        self.P.value, self.q.value = P, q
        for (A, b), (A_value, b_value) in zip(self.rows, rows, strict=True):
            A.value, b.value = A_value, b_value
        # Never a warm start: the re-used Clarabel instance would carry over the
        # settings and state of whatever this thread solved before (results then
        # differ in the last bits, or an earlier max_iter still applies).
        options = {**(solver_options or {}), "warm_start": False}
        self.problem.solve(solver="CLARABEL", **options)
        return self.problem.status, self.x.value


_CACHE = threading.local()


def _program(n_vars, n_rows, n_equalities):
    """The cached problem of this shape for the current thread."""
    cache = getattr(_CACHE, "programs", None)
    if cache is None:
        cache = _CACHE.programs = {}
    key = (n_vars, n_rows, n_equalities)
    if key not in cache:
        if len(cache) >= 64:
            cache.pop(next(iter(cache)))
        cache[key] = _LeastSquaresProgram(*key)
    return cache[key]


def solve_constrained_lsq(P, q, C, d, *, solver_options=None, describe=""):
    """Solve ``min ½‖P x - q‖² s.t. C x >= d`` with cvxpy and Clarabel.

    Opposite rows that leave no room between them are solved as equalities
    (:func:`split_equalities`).

    Parameters
    ----------
    P : ndarray of shape (n, n)
    q : ndarray of shape (n,)
    C : ndarray of shape (m, n)
    d : ndarray of shape (m,)
    solver_options : dict, default=None
        Keyword arguments of ``cvxpy.Problem.solve`` (Clarabel settings;
        ``warm_start`` is always False).
    describe : str, default=""
        What is being solved, for error messages ("output 1, rules [2, 3]").

    Returns
    -------
    x : ndarray of shape (n,) or None
        The solution; ``None`` if the problem is infeasible.

    Raises
    ------
    ValueError
        If the data are not finite, or the solver fails or ends with a status other
        than optimal, optimal-inaccurate (which warns) or infeasible.
    """
    import cvxpy as cp

    if not all(np.all(np.isfinite(a)) for a in (P, q, C, d)):
        raise ValueError(f"The constrained fit of {describe} has non-finite data.")
    C, d, E, f, infeasible = split_equalities(C, d)
    if infeasible:
        return None
    rows = [(A, b) for A, b in ((C, d), (E, f)) if A.shape[0]]
    program = _program(P.shape[1], C.shape[0], E.shape[0])
    try:
        status, x = program.solve(P, q, rows, solver_options)
    except cp.error.SolverError as exc:
        raise ValueError(
            f"The constrained fit of {describe} failed: the Clarabel solver stopped "
            f"with an error ({exc})."
        ) from exc
    if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        return None
    if status == cp.OPTIMAL_INACCURATE:
        warnings.warn(
            f"Clarabel returned an inaccurate optimum for {describe}; it is used.",
            SolverWarning,
            stacklevel=3,
        )
    elif status != cp.OPTIMAL:
        raise ValueError(f"The constrained fit of {describe} failed: status {status}.")
    return np.asarray(x, dtype=float)
