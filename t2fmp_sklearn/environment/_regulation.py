"""The least change of a fitted T2FMP that puts its colliding segments beyond planes.

FMPEC's default regulation (``regulation="minimal"``). The learnt T2FMP keeps its
antecedents, and its consequents change by the least amount that puts the
colliding part of the trajectory on the origin's side of the planes ``Λc`` of
Steps B-C:

- the lower and upper local models of every rule ``l`` of every output model ``r``
  move by coefficient vectors ``Δ̲_rl`` and ``Δ̄_rl``, so that the output of
  Eq. (18) changes by
  ``δξ_r(s) = ½ Σ_l (lo w_rl(s) [1; s]ᵀ Δ̲_rl + up w_rl(s) [1; s]ᵀ Δ̄_rl)`` with
  the normalised lower and upper weights ``w`` of the learnt model. ``δξ`` is
  linear in the changes and as smooth in ``s`` as the weights: the regulated
  trajectory is as smooth as the learnt one (C∞ for the default memberships);
- the objective is a weighted mean of ``‖δξ(s)‖²`` over reference inputs (the
  evaluation inputs, refined): ``v(s) = 1 + min(d(s) / (ρ W), 4)^4``, with
  ``d(s)`` the distance of the learnt trajectory at ``s`` to the obstacle (the
  nearest point found in collision so far, or on the core of the collision area,
  :func:`~t2fmp_sklearn.environment._certification.core_surface`), ``W`` its
  extent and ``ρ`` = :data:`NEAR_FRACTION`: the learnt path a fifth of its extent
  or more from the obstacle weighs 257 times more than the path at the obstacle,
  so that it stays where it is, and the path near the obstacle moves as the
  planes need;
- the constraints are ``βᵀ (ξ(s) + δξ(s)) + γ >= 0`` for every plane at the inputs
  of its colliding segment (the plane bounds of Eqs. (31)-(37) put on the output
  instead of on the local models), the estimator's own constraints on the changed
  local models, and ``δξ = 0`` at the first and last evaluation inputs (the ends
  stay).

The ends are eliminated beforehand (a null space) and the variables whitened by
the objective's Cholesky factor, so that what is left is a least-distance program
``min ½‖y‖² s.t. M y >= d``, solved exactly by Lawson and Hanson's reduction to
non-negative least squares ([1], :func:`scipy.optimize.nnls`). Inputs are
standardised: the result does not depend on an offset of the input.

References
----------
.. [1] C. L. Lawson, R. J. Hanson, "Solving Least Squares Problems", SIAM, 1995
   (ch. 23: least distance programming).
"""

from typing import NamedTuple

import numpy as np
import scipy.linalg
import scipy.optimize
from scipy.spatial import cKDTree

from .._fuzzy_math import standardization

#: Reference inputs of the objective: at least this many along the trajectory.
_MIN_REFERENCE = 256

#: ``ρ``: the distance to the obstacle, in units of the trajectory's extent, from
#: which the weight of the deviation grows (as the fourth power of the distance).
NEAR_FRACTION = 0.05

#: Distances beyond ``_FAR ρ W`` (a fifth of the extent) weigh as that one,
#: ``1 + 4^4 = 257``: every point clearly away from the collisions counts alike,
#: so that the change is pushed towards them rather than merely away from the
#: farthest points.
_FAR = 4.0

#: Ridge of the objective relative to its trace: changes that move no reference
#: point (the lower and upper weights are nearly proportional) stay bounded.
_RIDGE = 1e-6

#: Iterations of the non-negative least squares per row (its default is 3).
_NNLS_ITERATIONS = 10

#: ``-r[-1]`` below which the least-distance program is declared infeasible (it
#: is ``1 - dᵀu`` in (0, 1] for feasible rows of unit norm).
_INFEASIBLE = 1e-12


class PlaneConstraint(NamedTuple):
    """One plane ``βᵀx + γ >= 0`` to be met at some inputs.

    Attributes
    ----------
    normal : ndarray of shape (n_outputs,)
        ``β``.
    offset : float
        ``γ``.
    inputs : ndarray of shape (n_rows, n_inputs)
        Inputs of the colliding segment.
    """

    normal: np.ndarray
    offset: float
    inputs: np.ndarray


def refined_inputs(inputs, factor):
    """``factor - 1`` inputs evenly between every two consecutive ``inputs``.

    Parameters
    ----------
    inputs : ndarray of shape (n_points, n_inputs)
    factor : int
        ``>= 1``.

    Returns
    -------
    refined : ndarray of shape ((n_points - 1) * factor + 1, n_inputs)
    """
    if factor <= 1 or inputs.shape[0] < 2:
        return inputs
    fractions = np.arange(factor) / factor
    steps = np.diff(inputs, axis=0)
    inner = inputs[:-1, None, :] + fractions[None, :, None] * steps[:, None, :]
    return np.vstack([inner.reshape(-1, inputs.shape[1]), inputs[-1:]])


def objective_inputs(inputs):
    """The reference inputs of the objective: ``inputs`` refined to at least
    :data:`_MIN_REFERENCE` points."""
    factor = int(np.ceil(_MIN_REFERENCE / max(1, inputs.shape[0] - 1)))
    return refined_inputs(inputs, factor)


class ChangeBasis:
    """The map from coefficient changes ``Δ`` to trajectory changes ``δξ``.

    Parameters
    ----------
    regressor : Type2FuzzyRegressor
        The fitted (learnt) T2FMP.
    rules : sequence of ndarray of int
        The rules of every output model whose local models may change.
    reference : ndarray of shape (n_reference, n_inputs)
        Inputs that set the standardisation of the inputs (mean and scale).
    """

    def __init__(self, regressor, rules, reference):
        self.regressor = regressor
        self.rules = [np.asarray(r, dtype=int) for r in rules]
        self.mean, self.scale = standardization(reference)
        self.n_coef = reference.shape[1] + 1
        # Per rule: the change of its lower, then of its upper coefficients.
        self.n_block = 2 * self.n_coef
        sizes = [r.size * self.n_block for r in self.rules]
        self.slices = [
            slice(a, b)
            for a, b in zip(np.cumsum([0, *sizes[:-1]]), np.cumsum(sizes), strict=True)
        ]
        self.n_vars = int(sum(sizes))

    def designs(self, X):
        """``B_r`` with ``δξ_r(X) = B_r Δ_r`` for every output.

        Parameters
        ----------
        X : ndarray of shape (n, n_inputs)

        Returns
        -------
        designs : list of ndarray of shape (n, n_rules_r * 2 * (n_inputs + 1))
            Columns ordered (rule, lower or upper, coefficient).
        """
        weights = 0.5 * self.regressor.rules_.interval_weights(X)[1]  # (2, R, L, n)
        z = np.c_[np.ones(X.shape[0]), (X - self.mean) / self.scale]
        return [
            (
                weights[:, r, rules].transpose(2, 1, 0)[:, :, :, None]
                * z[:, None, None, :]
            ).reshape(X.shape[0], -1)
            for r, rules in enumerate(self.rules)
        ]

    def joint(self, designs, weights):
        """One row block ``Σ_r weights[r] B_r`` over all variables."""
        rows = np.zeros((designs[0].shape[0], self.n_vars))
        for r, design in enumerate(designs):
            rows[:, self.slices[r]] = weights[r] * design
        return rows

    def transform(self):
        """``T`` with ``[1; z] · Δ = [1; s] · T Δ``, ``z = (s - mean) / scale``."""
        T = np.zeros((self.n_coef, self.n_coef))
        T[0, 0] = 1.0
        T[0, 1:] = -self.mean / self.scale
        T[1:, 1:] = np.diag(1.0 / self.scale)
        return T

    def original_coef(self, x):
        """The changes ``x``, per output, as arrays (n_rules_r, 2, n_inputs + 1) of
        lower and upper coefficient changes in the data's units."""
        T = self.transform()
        return [
            x[self.slices[r]].reshape(-1, 2, self.n_coef) @ T.T
            for r in range(len(self.rules))
        ]

    def apply(self, x):
        """A fitted regressor like the learnt one, the changes ``x`` added to its
        rules."""
        learnt = self.regressor.rules_
        models = list(learnt.models)
        for r, change in enumerate(self.original_coef(x)):
            rules = self.rules[r]
            if rules.size == 0:
                continue
            lower, upper = models[r].lower_coef.copy(), models[r].upper_coef.copy()
            lower[rules] += change[:, 0]
            upper[rules] += change[:, 1]
            models[r] = models[r]._replace(lower_coef=lower, upper_coef=upper)
        return self.regressor.with_rules(learnt.with_coefficients(models))


def _pinned_null_space(basis, pinned):
    """Columns spanning the changes with ``δξ = 0`` at the ``pinned`` inputs."""
    blocks = [scipy.linalg.null_space(design) for design in basis.designs(pinned)]
    return scipy.linalg.block_diag(*blocks)


def _estimator_rows(basis, constraints, input_range):
    """Rows ``C x >= d`` of the estimator's own constraints on the changed models.

    A constraint ``A a >= b`` on the lower (upper) coefficients ``a`` of a rule
    reads ``A T Δ >= b - A a`` for its changed coefficients ``a + T Δ``.
    """
    n_inputs = basis.n_coef - 1
    T = basis.transform()
    C, d = [np.empty((0, basis.n_vars))], [np.empty(0)]
    for constraint in constraints:
        r = int(constraint.output)
        model = basis.regressor.rules_[r]
        rules, A, b, bound = constraint.rows(n_inputs, model.n_rules, input_range)
        sides = {"lower": (0,), "upper": (1,), "both": (0, 1)}[bound]
        for position, rule in enumerate(basis.rules[r].tolist()):
            if rule not in rules:
                continue
            for side in sides:
                column = basis.slices[r].start + position * basis.n_block
                column += side * basis.n_coef
                rows = np.zeros((A.shape[0], basis.n_vars))
                rows[:, column : column + basis.n_coef] = A @ T
                C.append(rows)
                d.append(b - A @ (model.lower_coef, model.upper_coef)[side][rule])
    return np.vstack(C), np.concatenate(d)


def least_distance(M, d):
    """``min ½‖y‖² s.t. M y >= d``, exactly, by non-negative least squares.

    Lawson and Hanson's reduction of a least-distance program ([1], ch. 23): with
    ``E = [Mᵀ; dᵀ]`` and ``f = (0, ..., 0, 1)``, the residual ``r = E u - f`` of
    the non-negative least squares ``min ‖E u - f‖, u >= 0`` gives the solution
    ``y = -r[:-1] / r[-1]``, and ``r = 0`` means that no ``y`` meets the rows.
    The active-set iteration touches the few active rows only (one row per
    constraint input, most of them inactive at the solution).

    Parameters
    ----------
    M : ndarray of shape (n_rows, n_vars)
    d : ndarray of shape (n_rows,)

    Returns
    -------
    y : ndarray of shape (n_vars,) or None
        None if the rows are infeasible.
    """
    # Rows of unit norm: the reduction is then well scaled. A zero row holds iff
    # d <= 0 (checked by the caller) and is left out.
    norms = np.linalg.norm(M, axis=1)
    keep = norms > 0.0
    E = np.vstack([(M[keep] / norms[keep, None]).T, d[keep] / norms[keep]])
    f = np.zeros(E.shape[0])
    f[-1] = 1.0
    try:
        u, _ = scipy.optimize.nnls(E, f, maxiter=_NNLS_ITERATIONS * E.shape[1])
    except RuntimeError as error:  # iteration limit
        raise ValueError(f"the regulation's program did not settle ({error})") from None
    residual = E @ u - f
    if -residual[-1] <= _INFEASIBLE:
        return None
    return -residual[:-1] / residual[-1]


class MinimalRegulation:
    """The least change of a learnt T2FMP under a growing list of planes.

    Parameters
    ----------
    regressor : Type2FuzzyRegressor
        The learnt T2FMP (never modified).
    inputs : ndarray of shape (n_points, n_inputs)
        The evaluation inputs, in trajectory order: the first and last are pinned,
        and their refinement is the reference of the objective.
    obstacle : ndarray of shape (n_obstacle, n_outputs) or None, default=None
        Points of the obstacle (the core surface of the collision area) for the
        distances of the objective's weights; the points found in collision are
        added with the planes.
    constraints : sequence of constraint objects, default=()
        The estimator's own constraints, imposed on the changed local models.
    input_range : ndarray of shape (2, n_inputs) or None, default=None
        The training input box (for ``OutputBounds`` without a range).
    """

    def __init__(
        self, regressor, inputs, *, obstacle=None, constraints=(), input_range=None
    ):
        reference = objective_inputs(inputs)
        self.basis = ChangeBasis(
            regressor, [np.arange(m.n_rules) for m in regressor.rules_], reference
        )
        self.learnt = regressor.predict(reference)
        self.extent = float(np.ptp(self.learnt, axis=0).max())
        self.null = _pinned_null_space(self.basis, inputs[[0, -1]])
        self.reference_designs = [
            design / np.sqrt(reference.shape[0])
            for design in self.basis.designs(reference)
        ]
        C, d = _estimator_rows(self.basis, constraints, input_range)
        self.rows, self.bounds = [C @ self.null], [d]
        self.hits = np.empty((0, self.learnt.shape[1]))
        self.obstacle = (
            np.inf if obstacle is None else cKDTree(obstacle).query(self.learnt)[0]
        )

    def add(self, plane, hits):
        """Add a plane and the points found in collision on the current path.

        Parameters
        ----------
        plane : PlaneConstraint
        hits : ndarray of shape (n_hits, n_outputs)
        """
        designs = self.basis.designs(plane.inputs)
        learnt = self.basis.regressor.predict(plane.inputs)
        self.rows.append(self.basis.joint(designs, plane.normal) @ self.null)
        self.bounds.append(-(learnt @ plane.normal + plane.offset))
        self.hits = np.vstack([self.hits, hits])

    def weights(self):
        """``v(s) = 1 + min(d(s) / (ρ W), 4)^4`` of the reference inputs."""
        distance = self.obstacle
        if self.hits.shape[0]:
            distance = np.minimum(distance, cKDTree(self.hits).query(self.learnt)[0])
        if np.all(np.isinf(distance)):
            return np.ones(self.learnt.shape[0])
        relative = np.minimum(distance / (NEAR_FRACTION * self.extent), _FAR)
        return 1.0 + relative**4

    def _factor(self):
        """Cholesky factor of the objective on the pinned null space."""
        weights = np.sqrt(self.weights())[:, None]
        gram = np.zeros((self.basis.n_vars, self.basis.n_vars))
        for r, design in enumerate(self.reference_designs):
            block = self.basis.slices[r]
            weighted = weights * design
            gram[block, block] = weighted.T @ weighted
        gram = self.null.T @ gram @ self.null
        ridge = _RIDGE * np.trace(gram) / gram.shape[0] + np.finfo(float).tiny
        return scipy.linalg.cholesky(gram + ridge * np.eye(gram.shape[0]), lower=True)

    def solve(self):
        """The regulated T2FMP under every plane added so far.

        Returns
        -------
        regulated : Type2FuzzyRegressor

        Raises
        ------
        ValueError
            If no change of the rules meets every constraint.
        """
        factor = self._factor()
        # Whitened variables y = Lᵀ x: the objective is ½‖y‖².
        M = scipy.linalg.solve_triangular(factor, np.vstack(self.rows).T, lower=True).T
        d = np.concatenate(self.bounds)
        zero = np.linalg.norm(M, axis=1) == 0.0
        y = None if np.any(d[zero] > 0.0) else least_distance(M, d)
        if y is None:
            raise ValueError(
                "no change of the rules puts the colliding segment beyond the planes "
                "while keeping the ends and the estimator's own constraints"
            )
        x = scipy.linalg.solve_triangular(factor.T, y, lower=False)
        return self.basis.apply(self.null @ x)
