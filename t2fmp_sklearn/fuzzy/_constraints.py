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

Each quadratic program is built once per shape with cvxpy parameters (disciplined
parametrised programming) and re-solved by changing parameter values; the problems
live in a per-thread cache, never in an estimator's state, and are solved without
warm start, so that a result does not depend on what the cache solved before (nor
on the thread).
"""

import threading
import warnings
from dataclasses import dataclass
from itertools import product

import numpy as np

_BOUNDS = ("lower", "upper", "both")


class SolverWarning(UserWarning):
    """The QP solver reported an inaccurate optimum, which was used anyway."""


def _check_bound(bound):
    if bound not in _BOUNDS:
        raise ValueError(f"bound must be one of {_BOUNDS}, got {bound!r}.")


def _rule_indices(rules, n_rules, what):
    """Validated rule indices (all rules for ``None``)."""
    if rules is None:
        return np.arange(n_rules)
    indices = np.unique(np.atleast_1d(np.asarray(rules, dtype=int)))
    if indices.size and (indices.min() < 0 or indices.max() >= n_rules):
        raise ValueError(
            f"{what}: rules {indices.tolist()} out of range for {n_rules} rules."
        )
    return indices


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
        A = np.atleast_2d(np.asarray(self.A, dtype=float))
        b = np.atleast_1d(np.asarray(self.b, dtype=float))
        if A.shape[1] != n_inputs + 1 or A.shape[0] != b.shape[0]:
            raise ValueError(
                f"LinearConstraint: A must have shape (n_rows, {n_inputs + 1}) and b "
                f"shape (n_rows,), got {A.shape} and {b.shape}."
            )
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
            raise ValueError("LinearConstraint: A and b must be finite.")
        rules = _rule_indices(self.rules, n_rules, "LinearConstraint")
        return rules, A, b, self.bound


@dataclass(frozen=True)
class OutputBounds:
    """Bounds on the local outputs over an input box: ``lower <= a · [1; s] <= upper``.

    Parameters
    ----------
    lower, upper : float or None, default=None
        Bounds on the local output (``None``: no bound on that side).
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
        box = input_range if self.input_range is None else self.input_range
        box = np.asarray(box, dtype=float).reshape(2, n_inputs)
        if not np.all(box[0] <= box[1]):
            raise ValueError(f"OutputBounds: input_range low > high: {box.tolist()}.")
        vertices = np.array(list(product(*box.T)))  # (2^I, I)
        regressors = np.c_[np.ones(len(vertices)), vertices]
        C, d = [], []
        if self.lower is not None:
            C.append(regressors)
            d.append(np.full(len(vertices), float(self.lower)))
        if self.upper is not None:
            C.append(-regressors)
            d.append(np.full(len(vertices), -float(self.upper)))
        if (
            self.lower is not None
            and self.upper is not None
            and self.lower > self.upper
        ):
            raise ValueError(
                f"OutputBounds: lower={self.lower} > upper={self.upper} (output "
                f"{self.output})."
            )
        rules = _rule_indices(self.rules, n_rules, "OutputBounds")
        if not C:
            return rules, np.empty((0, n_inputs + 1)), np.empty(0), self.bound
        return rules, np.vstack(C), np.concatenate(d), self.bound


@dataclass(frozen=True)
class SlopeBounds:
    """Bounds on one slope of the local models: ``lower <= a_j <= upper``.

    For a time input, ``a_j`` is the velocity of each local model (the model's own
    velocity also has a term from the changing memberships).

    Parameters
    ----------
    lower, upper : float or None, default=None
        Bounds on the coefficient of input ``feature``.
    output : int, default=0
        Index of the output dimension constrained.
    feature : int, default=0
        Index of the input whose coefficient is bounded.
    rules : int, array-like of int or None, default=None
        Rules constrained; ``None`` means all.
    bound : {"lower", "upper", "both"}, default="both"
        Coefficients constrained (see :class:`LinearConstraint`).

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
        if not 0 <= self.feature < n_inputs:
            raise ValueError(
                f"SlopeBounds: feature={self.feature} out of range for {n_inputs} "
                "inputs."
            )
        unit = np.zeros(n_inputs + 1)
        unit[1 + self.feature] = 1.0
        C, d = [], []
        if self.lower is not None:
            C.append(unit)
            d.append(float(self.lower))
        if self.upper is not None:
            C.append(-unit)
            d.append(-float(self.upper))
        rules = _rule_indices(self.rules, n_rules, "SlopeBounds")
        return rules, np.array(C).reshape(-1, n_inputs + 1), np.array(d), self.bound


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
        Whether a zero row asks ``0 >= d`` with ``d > 0``.
    """
    norms = np.linalg.norm(C, axis=1)
    zero = norms <= 1e-300
    infeasible = bool(np.any(d[zero] > 0.0))
    C, d, norms = C[~zero], d[~zero], norms[~zero]
    C = C / norms[:, None]
    d = d / norms
    if C.shape[0] == 0:
        return C, d, infeasible
    keys = np.round(C, 12)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    merged_d = np.full(first.size, -np.inf)
    np.maximum.at(merged_d, inverse, d)
    return C[first], merged_d, infeasible


class _LeastSquaresProgram:
    """``min ½‖P x - q‖²  s.t.  C x >= d`` as a parametrised cvxpy problem."""

    def __init__(self, n_vars, n_rows):
        import cvxpy as cp

        self.x = cp.Variable(n_vars)
        self.P = cp.Parameter((n_vars, n_vars))
        self.q = cp.Parameter(n_vars)
        self.C = cp.Parameter((n_rows, n_vars))
        self.d = cp.Parameter(n_rows)
        objective = cp.Minimize(0.5 * cp.sum_squares(self.P @ self.x - self.q))
        self.problem = cp.Problem(objective, [self.C @ self.x >= self.d])
        assert self.problem.is_dcp(dpp=True)

    def solve(self, P, q, C, d, solver_options):
        self.P.value, self.q.value, self.C.value, self.d.value = P, q, C, d
        # No warm start: a re-used Clarabel instance gives results (to round-off)
        # that depend on the problems it solved before.
        options = {"warm_start": False, **(solver_options or {})}
        self.problem.solve(solver="CLARABEL", **options)
        return self.problem.status, self.x.value


_CACHE = threading.local()


def _program(n_vars, n_rows):
    """The cached problem of this shape for the current thread."""
    cache = getattr(_CACHE, "programs", None)
    if cache is None:
        cache = _CACHE.programs = {}
    key = (n_vars, n_rows)
    if key not in cache:
        if len(cache) >= 64:
            cache.pop(next(iter(cache)))
        cache[key] = _LeastSquaresProgram(n_vars, n_rows)
    return cache[key]


def solve_constrained_lsq(P, q, C, d, *, solver_options=None, describe=""):
    """Solve ``min ½‖P x - q‖² s.t. C x >= d`` with cvxpy and Clarabel.

    Parameters
    ----------
    P : ndarray of shape (n, n)
    q : ndarray of shape (n,)
    C : ndarray of shape (m, n)
    d : ndarray of shape (m,)
    solver_options : dict, default=None
        Keyword arguments of ``cvxpy.Problem.solve`` (Clarabel settings;
        ``warm_start`` is False unless given).
    describe : str, default=""
        What is being solved, for error messages ("output 1, rules [2, 3]").

    Returns
    -------
    x : ndarray of shape (n,) or None
        The solution; ``None`` if the problem is infeasible.

    Raises
    ------
    ValueError
        If the solver ends with a status other than optimal, optimal-inaccurate
        (which warns) or infeasible.
    """
    import cvxpy as cp

    status, x = _program(P.shape[1], C.shape[0]).solve(P, q, C, d, solver_options)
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
