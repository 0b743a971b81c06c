"""Solving with an edited KMP system through the factor of the original one.

A via-point update of KMP removes some database entries and appends others: the
new system is ``M = [[A_kk, B], [Bᵀ, C]]``, with ``A = RᵀR`` the factorised
system of the fitted database, ``k`` its kept rows, ``B`` the kernel between the
kept and the appended entries and ``C`` the appended entries' own block. ``M`` is
never formed nor factorised: with ``r`` the removed rows and ``G = A^-1 E_r``
(``E_r`` their unit columns),

- ``A_kk^-1 v = w_k − G_k G_rr^-1 w_r`` with ``w = A^-1 [v; 0]``, the inverse of a
  principal submatrix from the inverse of the whole;
- the appended entries enter through the Schur complement
  ``S = C − Bᵀ A_kk^-1 B`` (a bordered solve).

Setting up costs two triangular solves with R against ``r + p`` right-hand sides
(``p`` appended rows), O(n² (r + p)) with no copy of R: the update is
incremental, against the O(n³) of factorising M. R is shared with the fitted
estimator, and must not be modified.
"""

import numpy as np
from scipy.linalg import LinAlgError, cho_solve, cholesky, solve_triangular


def upper_cholesky(matrix):
    """Upper Cholesky factor R of a symmetric positive definite matrix (A = RᵀR).

    Parameters
    ----------
    matrix : ndarray of shape (n, n)

    Returns
    -------
    upper : ndarray of shape (n, n)
        Upper triangular.

    Raises
    ------
    ValueError
        If the matrix is not numerically positive definite.
    """
    try:
        return cholesky(matrix, lower=False, check_finite=False)
    except LinAlgError as exc:
        raise ValueError(
            "The KMP system K + λΣ is not numerically positive definite; "
            "increase the via-point covariance or the regularisation."
        ) from exc


class EditedSystem:
    """The system ``M = [[A_kk, B], [Bᵀ, C]]`` solved through A's factor.

    Parameters
    ----------
    upper : ndarray of shape (n, n)
        Upper Cholesky factor R of the original system A (shared, not copied).
    kept : ndarray of int, shape (n_kept,)
        Increasing indices of the rows of A that are kept.
    cross : ndarray of shape (n_kept, p)
        Block B between the kept and the appended rows.
    corner : ndarray of shape (p, p)
        Block C of the appended rows.
    rhs : ndarray of shape (n_kept + p, q), default=None
        Right-hand sides solved in the same pass over R as the set-up (R is
        read once instead of twice); their solution is ``self.solution``.

    Attributes
    ----------
    solution : ndarray of shape (n_kept + p, q) or None
        ``M^-1 rhs``.
    """

    def __init__(self, upper, kept, cross, corner, rhs=None):
        n = upper.shape[0]
        self.upper, self.kept = upper, kept
        self.removed = np.setdiff1d(np.arange(n), kept)
        self.cross = cross
        n_removed, n_border = self.removed.size, cross.shape[1]
        n_rhs = 0 if rhs is None else rhs.shape[1]
        # One batch of solves with R: the removed unit columns, B and the
        # right-hand sides' kept part, padded with zeros at the removed rows.
        batch = np.zeros((n, n_removed + n_border + n_rhs))
        batch[self.removed, np.arange(n_removed)] = 1.0
        batch[kept, n_removed : n_removed + n_border] = cross
        if n_rhs:
            batch[kept, n_removed + n_border :] = rhs[: kept.size]
        solved = cho_solve((upper, False), batch, check_finite=False)
        self._removed_kept = solved[kept, :n_removed]  # (A^-1)_kr = G_k
        self._removed_factor = (
            upper_cholesky(solved[self.removed, :n_removed]) if n_removed else None
        )
        # Y = A_kk^-1 B and the Schur complement S = C − Bᵀ Y.
        deflated = self._deflate(solved[:, n_removed:])
        self._border = deflated[:, :n_border]
        self._schur_factor = (
            upper_cholesky(corner - cross.T @ self._border) if corner.size else None
        )
        self.solution = (
            None if rhs is None else self._bordered(deflated[:, n_border:], rhs)
        )

    @classmethod
    def whole(cls, upper, rhs=None):
        """The original system itself: nothing removed, nothing appended."""
        n = upper.shape[0]
        return cls(upper, np.arange(n), np.empty((n, 0)), np.empty((0, 0)), rhs)

    def _deflate(self, solved):
        """``A_kk^-1 v`` from ``w = A^-1 [v; 0]``: ``w_k − G_k G_rr^-1 w_r``."""
        kept_part = solved[self.kept]
        if self._removed_factor is None:
            return kept_part
        correction = cho_solve(
            (self._removed_factor, False), solved[self.removed], check_finite=False
        )
        return kept_part - self._removed_kept @ correction

    def _kept_solve(self, rhs):
        """``A_kk^-1 rhs`` for rhs of shape (n_kept, q)."""
        padded = np.zeros((self.upper.shape[0], rhs.shape[1]))
        padded[self.kept] = rhs
        return self._deflate(cho_solve((self.upper, False), padded, check_finite=False))

    def solve(self, rhs):
        """``M^-1 rhs`` for rhs of shape (n_kept + p, q), of the same shape."""
        return self._bordered(self._kept_solve(rhs[: self.kept.size]), rhs)

    def _bordered(self, head, rhs):
        """``M^-1 rhs`` from ``head = A_kk^-1 rhs_k`` (block elimination)."""
        n_kept = self.kept.size
        if self._schur_factor is None:
            return head
        tail = cho_solve(
            (self._schur_factor, False),
            rhs[n_kept:] - self.cross.T @ head,
            check_finite=False,
        )
        return np.vstack([head - self._border @ tail, tail])

    def whitened(self, rhs):
        """Signed factors of the quadratic form ``rhsᵀ M^-1 rhs``.

        Parameters
        ----------
        rhs : ndarray of shape (n_kept + p, q)

        Returns
        -------
        terms : list of (float, ndarray of shape (·, q))
            ``rhsᵀ M^-1 rhs = Σ sign · WᵀW`` over the terms: the original
            system's ``R^-ᵀ [v; 0]``, minus the removed rows' part, plus the
            appended rows' Schur part (block inverse of M).
        """
        n_kept = self.kept.size
        padded = np.zeros((self.upper.shape[0], rhs.shape[1]))
        padded[self.kept] = rhs[:n_kept]
        signed = [(1.0, self.upper, padded)]
        if self._removed_factor is not None:
            signed.append(
                (-1.0, self._removed_factor, self._removed_kept.T @ padded[self.kept])
            )
        if self._schur_factor is not None:
            mismatch = self._border.T @ rhs[:n_kept] - rhs[n_kept:]
            signed.append((1.0, self._schur_factor, mismatch))
        return [
            (sign, solve_triangular(factor, part, trans="T", check_finite=False))
            for sign, factor, part in signed
        ]
