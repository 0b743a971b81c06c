"""The fitted model of a trajectory superposition, Eqs. (23)-(25).

A :class:`Superposition` is what a fitted
:class:`~t2fmp_sklearn.primitives.TrajectorySuperposition` reproduces (its
``rules_``) and what the evaluator of an exported superposition reproduces: the
candidates (one :class:`~t2fmp_sklearn.fuzzy.RuleSet` of all their models, or the
fitted candidate estimators), the keypoints and the parameters of the priorities.
Its outputs and their derivatives are computed in one way,
:meth:`Superposition.predict_derivatives` (the maths of
:mod:`~t2fmp_sklearn.primitives._superposition_math`). NumPy alone.
"""

import numpy as np

from ._superposition_math import (
    distance_products,
    priority_derivatives,
    squared_distances,
    superposed_derivatives,
)


class CandidateEstimators:
    """Fitted candidate estimators, reproduced side by side like a rule set.

    For candidates without rules of their own: each ``predict`` (and
    ``predict_derivatives`` for the derivatives) is called on the same inputs.

    Parameters
    ----------
    estimators : list of (str, estimator)
        The fitted candidates and their names.
    n_outputs : int
        Outputs of every candidate.
    """

    input_units = None

    def __init__(self, estimators, n_outputs):
        self.estimators = list(estimators)
        self.n_outputs = n_outputs * len(self.estimators)
        self._n_candidate_outputs = n_outputs

    def predict_derivatives(self, X, order=2):
        """The candidates' outputs (and derivatives), side by side: (n, U O, ...)."""
        n = X.shape[0]
        if order == 0:
            parts = [
                np.asarray(c.predict(X), dtype=float).reshape(
                    n, self._n_candidate_outputs
                )
                for _, c in self.estimators
            ]
            return [np.concatenate(parts, axis=1)]
        per_candidate = []
        for name, candidate in self.estimators:
            method = getattr(candidate, "predict_derivatives", None)
            if method is None:
                raise TypeError(
                    f"Candidate {name!r} ({type(candidate).__name__}) has no "
                    "predict_derivatives method: the derivatives of a superposition "
                    "need those of every candidate."
                )
            per_candidate.append(method(X, order=order))
        return [
            np.concatenate([parts[i] for parts in per_candidate], axis=1)
            for i in range(order + 1)
        ]


class Superposition:
    """Candidate trajectories blended through their keypoints, Eqs. (23)-(25).

    Parameters
    ----------
    candidates : RuleSet or CandidateEstimators
        The candidates, reproduced together: their outputs side by side, candidate
        after candidate (``n_candidates * n_outputs`` columns).
    n_candidates : int
    keypoint_inputs : ndarray of shape (n_keypoints, n_inputs)
    keypoint_outputs : ndarray of shape (n_keypoints, n_outputs)
        In the space of the candidates' outputs; NaN where an output is free.
    input_scale : float
        ``λ`` of the joint keypoint distance (0 as printed).
    fuzzifier : float
        ``m`` of Eq. (24).

    Attributes
    ----------
    n_outputs : int
        Outputs of the superposed trajectory (those of each candidate).
    input_units : tuple or None
        The candidates' input units.
    """

    def __init__(
        self,
        candidates,
        n_candidates,
        keypoint_inputs,
        keypoint_outputs,
        input_scale,
        fuzzifier,
    ):
        self.candidates = candidates
        self.n_candidates = int(n_candidates)
        self.keypoint_inputs = keypoint_inputs
        self.keypoint_outputs = keypoint_outputs
        self.input_scale = float(input_scale)
        self.fuzzifier = float(fuzzifier)
        self.n_outputs = candidates.n_outputs // self.n_candidates

    @property
    def input_units(self):
        """The candidates' standardisation of the inputs."""
        return self.candidates.input_units

    @property
    def models(self):
        """The candidates' models, candidate after candidate (for rule sets)."""
        return self.candidates.models

    def _candidate_derivatives(self, X, order):
        """The candidates' outputs and derivatives, ``(U, n, O, ...)`` each."""
        shape = (X.shape[0], self.n_candidates, self.n_outputs)
        return [
            np.moveaxis(part.reshape(shape + part.shape[2:]), 1, 0)
            for part in self.candidates.predict_derivatives(X, order)
        ]

    def _priorities(self, candidates, X):
        """The priorities of Eq. (24) and their derivatives."""
        distances = squared_distances(
            candidates, X, self.keypoint_inputs, self.keypoint_outputs, self.input_scale
        )
        return priority_derivatives(distance_products(distances), self.fuzzifier)

    def predict_derivatives(self, X, order=2):
        """The superposed trajectory and its derivatives, Eq. (25) by the product
        rule from the candidates' own derivatives.

        ``X`` (n_samples, n_inputs) and ``order`` (0, 1 or 2) as for the rule
        sets; returns ``Y`` (n, O), ``dY`` (n, O, I) and ``d2Y`` (n, O, I, I) up
        to ``order``.
        """
        candidates = self._candidate_derivatives(X, order)
        return superposed_derivatives(candidates, self._priorities(candidates, X))

    def predict(self, X, return_std=False):
        """The superposed trajectory, Eq. (25).

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_inputs)
        return_std : bool, default=False
            Not available: a superposition has no band.

        Returns
        -------
        y : ndarray of shape (n_samples, n_outputs)
        """
        if return_std:
            raise ValueError(
                "A trajectory superposition has no band: return_std must be False."
            )
        return self.predict_derivatives(X, 0)[0]

    def priorities(self, X):
        """The priority of every candidate at ``X``, Eq. (24): (n, n_candidates)."""
        candidates = self._candidate_derivatives(X, 0)
        return self._priorities(candidates, X)[0].T

    def candidate_outputs(self, X):
        """Every candidate's outputs at ``X``: (n_candidates, n, n_outputs)."""
        return self._candidate_derivatives(X, 0)[0]
