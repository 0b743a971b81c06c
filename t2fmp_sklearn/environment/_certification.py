"""A certified collision check of a trajectory between its evaluation points.

The classifier of Eq. (29) of the paper is checked point-wise at the evaluation inputs
``s(k)``, which says nothing of the path between them: a thin wall crossed between
two inputs, or a disc entered by the chord of a coarse sampling, is not seen. This
module certifies whole segments instead.

With the memberships of Eq. (5), the distance loss of Eq. (28) has the closed form

    ``J(p) = Σ_i μ_i(p)^m D_i(p) = (Σ_i D_i(p)^(-q))^(-(m-1))``,  ``q = 1/(m-1)``,

with ``D_i(p) = ‖p - e_i‖²_{A_i}`` (the classifier computes ``J`` so). ``J`` is
increasing in every ``D_i``, so ``Γ = J / (λη²) >= 1`` holds wherever each ``D_i``
is at least some ``D_i^lo`` with ``(Σ_i (D_i^lo)^(-q))^(-(m-1)) >= λη²``. On a
straight segment ``p(τ) = p_0 + τ (p_1 - p_0)``, ``τ ∈ [0, 1]``, every ``D_i`` is a
convex quadratic in ``τ``, whose minimum over the segment is closed form: those
minima give a lower bound of ``Γ`` over the whole segment.

The trajectory between two inputs is a curve, not its chord. For a C² curve the
distance from the chord is at most ``max ‖d²ξ/dτ²‖ / 8`` over the segment, which is
estimated from the analytic derivatives of the T2FMP at the segment's ends (the
curve is not known in between), in two ways whose larger is the tube radius ``r``:
the second derivative at the ends doubled (:data:`CURVATURE_SAFETY`, for its change
within the segment), and half the largest gap between the velocity at an end and
the chord's (exact for a corner in the middle: the velocity jumps of the printed
clipped memberships, twice the bound for a constant acceleration). The bound is
taken over the tube of radius ``r`` about the chord:
``sqrt(D_i) >= sqrt(D_i^chord) - ‖A_i^(1/2)‖ r``.

Where the bound of a segment is below one and its ends are free, the segment is
bisected *in the input*: the trajectory is evaluated at the middle input, so the
polyline converges to the curve (and the tube shrinks four times per halving).
Bisection stops on every branch when the bound certifies it, when a point in
collision is found, or at a depth limit (then the segment is not certified).
"""

from typing import NamedTuple

import numpy as np
from sklearn.utils import gen_batches

from .._fuzzy_math import TINY
from ._classifier import loss_from_distances

#: Halvings of an evaluation segment before it is declared not certified: a piece
#: of 1/4096 of the segment.
MAX_DEPTH = 12

#: Factor on the second derivative at a segment's ends in the chord-to-curve bound.
CURVATURE_SAFETY = 2.0

# Segment-cluster pairs per chunk of the bound (a few MiB of temporaries).
_CHUNK_PAIRS = 1 << 16


class ClassifierForm(NamedTuple):
    """The fitted quantities of ``Γ`` (Eqs. (26)-(29)) that the certificate needs.

    Attributes
    ----------
    centers : ndarray of shape (n_clusters, n_dims)
        ``e_i``.
    norm_matrices : ndarray of shape (n_clusters, n_dims, n_dims)
        ``A_i``.
    norm_bounds : ndarray of shape (n_clusters,)
        ``‖A_i^(1/2)‖ = sqrt(largest eigenvalue of A_i)``: the largest factor by
        which the ``A_i``-norm stretches a Euclidean length.
    threshold : float
        ``λ η²``, the loss on the boundary ``Γ = 1``.
    fuzzifier : float
        ``m > 1``.
    """

    centers: np.ndarray
    norm_matrices: np.ndarray
    norm_bounds: np.ndarray
    threshold: float
    fuzzifier: float


def classifier_form(environment):
    """:class:`ClassifierForm` of a fitted environment classifier.

    Parameters
    ----------
    environment : EnvironmentClassifier
        Fitted (possibly wrapped in a ``FrozenEstimator``, whose attributes are its
        estimator's).

    Returns
    -------
    form : ClassifierForm

    Raises
    ------
    TypeError
        If the environment lacks the fitted attributes of the fuzzy classifier.
    """
    names = ("cluster_centers_", "norm_matrices_", "threshold_", "fuzzifier_")
    missing = [name for name in names if not hasattr(environment, name)]
    if missing:
        raise TypeError(
            "FMPEC certifies the path between evaluation points with the closed form "
            "of Γ (Eqs. (26)-(29)): environment must be a fitted "
            f"EnvironmentClassifier; {type(environment).__name__} has no "
            f"{', '.join(missing)}."
        )
    norm_matrices = np.asarray(environment.norm_matrices_, dtype=np.float64)
    eigenvalues = np.linalg.eigvalsh(norm_matrices)
    return ClassifierForm(
        centers=np.asarray(environment.cluster_centers_, dtype=np.float64),
        norm_matrices=norm_matrices,
        norm_bounds=np.sqrt(np.maximum(eigenvalues[:, -1], 0.0)),
        threshold=float(environment.threshold_),
        fuzzifier=float(environment.fuzzifier_),
    )


def _unit_directions(n_dims, n_directions):
    """Evenly spread unit vectors: a circle's, or a Fibonacci lattice on a sphere."""
    if n_dims == 1:
        return np.array([[-1.0], [1.0]])
    if n_dims == 2:
        angle = 2.0 * np.pi * np.arange(n_directions) / n_directions
        return np.c_[np.cos(angle), np.sin(angle)]
    if n_dims == 3:
        k = np.arange(n_directions) + 0.5
        z = 1.0 - 2.0 * k / n_directions
        angle = np.pi * (1.0 + 5.0**0.5) * k
        ring = np.sqrt(1.0 - z * z)
        return np.c_[ring * np.cos(angle), ring * np.sin(angle), z]
    directions = np.random.default_rng(0).standard_normal((n_directions, n_dims))
    return directions / np.linalg.norm(directions, axis=1, keepdims=True)


def core_surface(form, n_directions=64):
    """Points on the surfaces of the ellipsoids ``D_i = λη²`` of every cluster.

    ``J <= min_i D_i`` (a power mean of the distances is at most the smallest), so
    each ellipsoid ``{D_i < λη²}`` lies in the collision area: the union is a core
    of it, whose surface points give a distance to the obstacle (from below, the
    collision area being somewhat larger).

    Parameters
    ----------
    form : ClassifierForm
    n_directions : int, default=64
        Points per cluster (64 for 2-D, twice that in 3-D).

    Returns
    -------
    points : ndarray of shape (n_clusters * n_points, n_dims)
    """
    n_clusters, n_dims = form.centers.shape
    directions = _unit_directions(n_dims, n_directions * max(1, n_dims - 1))
    eigenvalues, eigenvectors = np.linalg.eigh(form.norm_matrices)
    # x - e = sqrt(λη²) V Λ^(-1/2) u has D = λη² for a unit u.
    radii = np.sqrt(form.threshold / np.maximum(eigenvalues, TINY))
    offsets = np.einsum("cij,cj,nj->cni", eigenvectors, radii, directions)
    return (form.centers[:, None, :] + offsets).reshape(-1, n_dims)


def segment_distance_minima(start, end, form):
    """Smallest ``D_i`` over each straight segment, in closed form.

    ``D_i(τ) = ‖p_0 - e_i + τ d‖²_{A_i} = α τ² + 2 b τ + c`` with ``d = p_1 - p_0``,
    ``α = dᵀ A_i d``, ``b = dᵀ A_i (p_0 - e_i)``, ``c = ‖p_0 - e_i‖²_{A_i}``; its
    minimum on [0, 1] is at ``τ* = clip(-b / α, 0, 1)``.

    Parameters
    ----------
    start, end : ndarray of shape (n_segments, n_dims)
        ``p_0`` and ``p_1``.
    form : ClassifierForm

    Returns
    -------
    minima : ndarray of shape (n_segments, n_clusters)
    """
    offset = start[:, None, :] - form.centers[None]  # (n, c, dims)
    chord = end - start
    A_offset = np.einsum("cij,ncj->nci", form.norm_matrices, offset)
    A_chord = np.einsum("cij,nj->nci", form.norm_matrices, chord)
    curvature = np.einsum("nci,ni->nc", A_chord, chord)
    slope = np.einsum("nci,nci->nc", A_chord, offset)
    value = np.einsum("nci,nci->nc", A_offset, offset)
    flat = curvature <= TINY
    tau = np.clip(-slope / np.where(flat, 1.0, curvature), 0.0, 1.0)
    tau[flat] = 0.0
    return np.maximum(value + tau * (2.0 * slope + curvature * tau), 0.0)


def segment_lower_bounds(start, end, form, radius=None):
    """A lower bound of ``Γ`` over each segment, or over a tube about it.

    Parameters
    ----------
    start, end : ndarray of shape (n_segments, n_dims)
        The segments' ends.
    form : ClassifierForm
    radius : ndarray of shape (n_segments,) or None, default=None
        Radius of the tube about each segment (Euclidean); None: the segment alone.

    Returns
    -------
    bounds : ndarray of shape (n_segments,)
        ``Γ >= bounds`` everywhere on the segment (tube); equal to ``Γ`` at a point
        (``start == end``, no radius).
    """
    n_segments = start.shape[0]
    bounds = np.empty(n_segments)
    if n_segments == 0:
        return bounds
    rows = max(1, _CHUNK_PAIRS // max(1, form.centers.shape[0]))
    for chunk in gen_batches(n_segments, rows):
        minima = segment_distance_minima(start[chunk], end[chunk], form)
        if radius is not None:
            # sqrt(D) is the A-norm distance: moving by r changes it by at most
            # ‖A^(1/2)‖ r (triangle inequality).
            reach = radius[chunk, None] * form.norm_bounds[None]
            minima = np.maximum(np.sqrt(minima) - reach, 0.0) ** 2
        bounds[chunk] = loss_from_distances(minima, form.fuzzifier) / form.threshold
    return bounds


class PathCheck(NamedTuple):
    """The result of :func:`check_path`.

    Attributes
    ----------
    scores : ndarray of shape (n_points,)
        ``Γ`` at the evaluation points.
    segment_scores : ndarray of shape (n_points - 1,)
        Per segment between consecutive evaluation points: the certified lower
        bound of ``Γ`` on it, or, where a point in collision was found on it (an
        end included), the lowest ``Γ`` found there.
    inner : ndarray of shape (n_points - 1,) of bool
        Segments with free ends on which a point in collision was found, or that
        were not certified at the depth limit: collisions between evaluation
        points.
    colliding_inputs : ndarray of shape (n_found, n_inputs)
        The inputs between evaluation points found in collision.
    colliding_points : ndarray of shape (n_found, n_outputs)
        The trajectory there.
    colliding_segments : ndarray of shape (n_found,) of int
        The evaluation segment ``k`` (between inputs ``k`` and ``k + 1``) of each.
    min_score : float
        The lowest ``Γ`` found if some point collides; otherwise the certified
        lower bound of ``Γ`` along the whole path (``>= 1`` iff ``certified``).
    certified : bool
        Whether every segment is certified free.
    n_evaluations : int
        Trajectory evaluations spent on bisection.
    """

    scores: np.ndarray
    segment_scores: np.ndarray
    inner: np.ndarray
    colliding_inputs: np.ndarray
    colliding_points: np.ndarray
    colliding_segments: np.ndarray
    min_score: float
    certified: bool
    n_evaluations: int


class _Segments(NamedTuple):
    """The pieces still to be checked, one row each."""

    parent: np.ndarray  # evaluation segment of each piece, (n,)
    inputs: tuple  # (s_0, s_1), each (n, n_inputs)
    points: tuple  # (ξ(s_0), ξ(s_1)), each (n, n_outputs)
    scores: tuple  # (Γ(s_0), Γ(s_1)), each (n,)
    velocities: tuple  # (dξ/dτ at s_0, at s_1) along the piece, each (n, n_outputs)
    bends: tuple  # (d²ξ/dτ² at s_0, at s_1) along the piece, each (n, n_outputs)


def _along(derivatives, direction):
    """First and second derivatives along the input step ``δ`` (``τ ∈ [0, 1]``).

    ``dξ/dτ = Σ_i δ_i ∂ξ/∂s_i`` and ``d²ξ/dτ² = Σ_ij δ_i δ_j ∂²ξ/∂s_i∂s_j``, each
    of shape (n, n_outputs).
    """
    _, gradients, hessians = derivatives
    return (
        np.einsum("nri,ni->nr", gradients, direction),
        np.einsum("nrij,ni,nj->nr", hessians, direction, direction),
    )


def _evaluate(regressor, environment, X):
    """Positions, ``Γ`` and derivatives ``[Y, dY, d2Y]`` of the trajectory at ``X``."""
    derivatives = regressor.predict_derivatives(X, order=2)
    return derivatives[0], environment.score_samples(derivatives[0]), derivatives


def _tube_radius(pieces):
    """Chord-to-curve distance bound of every piece (module docstring)."""
    chord = pieces.points[1] - pieces.points[0]
    bend = np.maximum(*(np.linalg.norm(b, axis=1) for b in pieces.bends))
    turn = np.maximum(*(np.linalg.norm(v - chord, axis=1) for v in pieces.velocities))
    return np.maximum(CURVATURE_SAFETY * bend / 8.0, turn / 2.0)


def _split(pieces, regressor, environment):
    """Halve every piece at its middle input; the halves, and what was found."""
    s0, s1 = pieces.inputs
    middle = 0.5 * (s0 + s1)
    Y, score, derivatives = _evaluate(regressor, environment, middle)
    # Along a half the input step halves: dξ/dτ halves, d²ξ/dτ² is a quarter.
    velocity, bend = _along(derivatives, 0.5 * (s1 - s0))
    halves = _Segments(
        parent=np.concatenate([pieces.parent, pieces.parent]),
        inputs=(np.vstack([s0, middle]), np.vstack([middle, s1])),
        points=(np.vstack([pieces.points[0], Y]), np.vstack([Y, pieces.points[1]])),
        scores=(
            np.concatenate([pieces.scores[0], score]),
            np.concatenate([score, pieces.scores[1]]),
        ),
        velocities=(
            np.vstack([0.5 * pieces.velocities[0], velocity]),
            np.vstack([velocity, 0.5 * pieces.velocities[1]]),
        ),
        bends=(
            np.vstack([0.25 * pieces.bends[0], bend]),
            np.vstack([bend, 0.25 * pieces.bends[1]]),
        ),
    )
    return halves, middle, Y, score


def _subset(pieces, keep):
    return _Segments(
        parent=pieces.parent[keep],
        inputs=tuple(a[keep] for a in pieces.inputs),
        points=tuple(a[keep] for a in pieces.points),
        scores=tuple(a[keep] for a in pieces.scores),
        velocities=tuple(a[keep] for a in pieces.velocities),
        bends=tuple(a[keep] for a in pieces.bends),
    )


def check_path(regressor, environment, form, inputs, max_depth=MAX_DEPTH):
    """Check the trajectory of a regressor between consecutive evaluation inputs.

    The path is the trajectory along the straight lines between consecutive
    inputs ``s(k)``, ``s(k+1)`` (for a time input, the whole time range between
    them). See the module docstring for the bound and the bisection.

    Parameters
    ----------
    regressor : Type2FuzzyRegressor
        Fitted; its ``predict_derivatives`` gives the trajectory and its Hessian.
    environment : EnvironmentClassifier
        Fitted; its ``score_samples`` gives ``Γ`` at points.
    form : ClassifierForm
        The same classifier's quantities (:func:`classifier_form`).
    inputs : ndarray of shape (n_points, n_inputs)
        The evaluation inputs, in trajectory order.
    max_depth : int, default=MAX_DEPTH
        Halvings of an evaluation segment before it is declared not certified.

    Returns
    -------
    check : PathCheck
    """
    trajectory, scores, derivatives = _evaluate(regressor, environment, inputs)
    n_segments = inputs.shape[0] - 1
    steps = np.diff(inputs, axis=0)
    starts = _along([d[:-1] for d in derivatives], steps)
    ends = _along([d[1:] for d in derivatives], steps)
    pieces = _Segments(
        parent=np.arange(n_segments),
        inputs=(inputs[:-1], inputs[1:]),
        points=(trajectory[:-1], trajectory[1:]),
        scores=(scores[:-1], scores[1:]),
        velocities=(starts[0], ends[0]),
        bends=(starts[1], ends[1]),
    )
    bound = np.full(n_segments, np.inf)  # smallest bound of a piece
    lowest = np.full(n_segments, np.inf)  # lowest Γ of a point found in collision
    found, n_evaluations = [], 0
    for depth in range(max_depth + 1):
        worst_end = np.minimum(*pieces.scores)
        hit = worst_end < 1.0
        np.minimum.at(lowest, pieces.parent[hit], worst_end[hit])
        pieces = _subset(pieces, ~hit)
        piece_bound = segment_lower_bounds(*pieces.points, form, _tube_radius(pieces))
        open_ = piece_bound < 1.0
        if depth == max_depth or not open_.any():
            np.minimum.at(bound, pieces.parent, piece_bound)
            break
        np.minimum.at(bound, pieces.parent[~open_], piece_bound[~open_])
        pieces = _subset(pieces, open_)
        parents = pieces.parent
        pieces, middle, Y, score = _split(pieces, regressor, environment)
        n_evaluations += middle.shape[0]
        hit = score < 1.0
        found.append((middle[hit], Y[hit], parents[hit]))
    colliding = np.isfinite(lowest)
    segment_scores = np.where(colliding, lowest, bound)
    free_ends = (scores[:-1] >= 1.0) & (scores[1:] >= 1.0)
    inner = free_ends & (colliding | (bound < 1.0))
    lowest_found = min(float(scores.min()), float(lowest.min()))
    min_score = lowest_found if lowest_found < 1.0 else float(bound.min())
    return PathCheck(
        scores=scores,
        segment_scores=segment_scores,
        inner=inner,
        colliding_inputs=np.vstack([inputs[:0], *(f[0] for f in found)]),
        colliding_points=np.vstack([trajectory[:0], *(f[1] for f in found)]),
        colliding_segments=np.concatenate(
            [np.empty(0, dtype=int), *(f[2] for f in found)]
        ),
        min_score=min_score,
        certified=bool(min_score >= 1.0),
        n_evaluations=n_evaluations,
    )
