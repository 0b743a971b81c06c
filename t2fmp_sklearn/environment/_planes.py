"""Steps A and B of FMPEC (Algorithm 3): the colliding segment and its plane.

Step A finds the colliding segments ``[a, b]`` of the checked trajectory (one per
separate collision, :func:`colliding_runs`) and, for every output model ``r``, the
rules ``L_r,ab`` of greatest membership (Eq. (15)) on each; Step B builds the
plane ``Λ1`` (``βᵀx + ε = 0``) through ``ξ(a)`` and ``ξ(b)``, perpendicular to the
plane ``Λ0`` through the origin ``p_o``, ``ξ(a)`` and ``ξ(b)``, and ``Λc``
(``βᵀx + γ = 0``), ``Λ1`` moved by ``ψ`` towards ``p_o`` (Eqs. (30)-(32)).
``β`` is a unit vector pointing to ``p_o``'s side, so ``γ = ε - ψ`` and
``βᵀx + γ > 0`` on that side: the intent of Eqs. (31)-(32), whose printed signs did
not survive.
"""

from typing import NamedTuple

import numpy as np

#: Relative size below which a vector of the plane construction counts as zero.
_DEGENERATE = 1e-9


class CollisionPlane(NamedTuple):
    """The plane ``Λc`` of a colliding segment (Step B) and the rules it regulates.

    Attributes
    ----------
    normal : ndarray of shape (n_outputs,)
        ``β``, a unit vector pointing to the origin's side.
    offset : float
        ``γ`` of ``Λc``: ``βᵀx + γ = 0``; ``βᵀx + γ > 0`` on the origin's side.
    support_offset : float
        ``ε`` of ``Λ1`` (``βᵀx + ε = 0``, through ``ξ(a)`` and ``ξ(b)``), so that
        ``γ = ε - ψ``.
    plane_offset : float
        ``ψ``, the distance from ``Λ1`` to ``Λc``.
    first, last : int
        ``a`` and ``b``: the first and last evaluation points of the colliding
        segment (in collision, or the ends of a segment with a collision between
        them).
    dominant_rules : tuple of ndarray of int
        ``L_r,ab`` for every output ``r``: the rules of greatest membership at some
        evaluation input of ``[a, b]``. The bounded data are those whose dominant
        rule is in this set (Eq. (37)).
    rules : tuple of ndarray of int
        The rules the paper's Step C regulates, for every output: ``L_r,ab`` and
        the rules whose membership reaches ``membership_threshold`` somewhere on
        ``[a, b]``, but for those that dominate at the start or the end of the
        trajectory. (The minimal regulation may change every rule.)
    degenerate : bool
        Whether ``Λ0`` was undefined (``a == b``, or ``p_o``, ``ξ(a)``, ``ξ(b)``
        collinear) and ``β`` came from the fallback (see :class:`FMPEC`).
    """

    normal: np.ndarray
    offset: float
    support_offset: float
    plane_offset: float
    first: int
    last: int
    dominant_rules: tuple
    rules: tuple
    degenerate: bool


def _memberships(regressor, X):
    """Type-1 memberships (Eq. (15)) of every output model, rule-major."""
    memberships = regressor.rules_.memberships(X)
    return [memberships[r, : m.n_rules] for r, m in enumerate(regressor.rules_)]


def _segment_rules(memberships, first, last, threshold):
    """``L_r,ab`` (Step A) and the regulated rules of one output model.

    Parameters
    ----------
    memberships : ndarray of shape (n_rules, n_points)
        Memberships at the evaluation inputs.
    first, last : int
        ``a`` and ``b``.
    threshold : float
        Membership on ``[a, b]`` from which a rule is regulated.

    Returns
    -------
    dominant : ndarray of int
        The rules of greatest membership somewhere on ``[a, b]``.
    regulated : ndarray of int
        ``dominant`` and the rules whose membership reaches ``threshold`` there,
        but for the rules of greatest membership at the first or last point.
    """
    segment = memberships[:, first : last + 1]
    dominant = np.unique(np.argmax(segment, axis=0))
    significant = np.flatnonzero(segment.max(axis=1) >= threshold)
    # The rules that hold the ends are left to the demonstrations (unless dominant
    # on the segment): regulating them would move the start or the end.
    ends = np.argmax(memberships[:, [0, -1]], axis=0)
    return dominant, np.union1d(dominant, np.setdiff1d(significant, ends))


def _unit(vector):
    """``vector / ‖vector‖`` and the norm."""
    norm = float(np.linalg.norm(vector))
    return (vector / norm if norm > 0.0 else vector), norm


def _orthogonal_to(direction):
    """A unit vector perpendicular to a unit ``direction`` (any dimension)."""
    axis = np.zeros_like(direction)
    axis[np.argmin(np.abs(direction))] = 1.0
    return _unit(axis - (axis @ direction) * direction)[0]


def _plane_normal(first, last, origin, obstacle):
    """Normal ``β`` of ``Λ1`` (Eq. (30)), pointing to the origin's side.

    ``Λ1`` contains ``ξ(a)`` and ``ξ(b)`` and is perpendicular to ``Λ0`` (through
    ``p_o``, ``ξ(a)``, ``ξ(b)``, normal ``α``): ``β ⊥ α`` and ``β ⊥ ξ(b) - ξ(a)``,
    so ``β = α × (ξ(b) - ξ(a))`` is the direction in ``Λ0`` from the chord
    ``ξ(a) ξ(b)`` towards ``p_o``. In 2-D, ``Λ0`` is the plane of the positions and
    ``Λ1`` the line through ``ξ(a)`` and ``ξ(b)``.

    Fallback where ``Λ0`` is undefined (``a == b``, or ``p_o`` on the chord's
    line): the direction from the nearest cluster centre of the environment to the
    chord's midpoint, perpendicular to the chord (away from the obstacle); if that
    vanishes too, the direction to ``p_o`` perpendicular to the chord, then any
    perpendicular.

    Parameters
    ----------
    first, last, origin : ndarray of shape (n_outputs,)
        ``ξ(a)``, ``ξ(b)``, ``p_o``.
    obstacle : ndarray of shape (n_outputs,)
        The environment's cluster centre nearest to the chord's midpoint.

    Returns
    -------
    normal : ndarray of shape (n_outputs,)
        Unit ``β``.
    degenerate : bool
        Whether the fallback was used.
    """
    chord, length = _unit(last - first)
    to_origin = origin - first
    scale = max(length, float(np.linalg.norm(to_origin)))
    has_chord = length > _DEGENERATE * scale
    if has_chord:
        if chord.size == 3:
            normal = np.cross(np.cross(chord, to_origin), chord)
        else:
            # The chord's normal scaled by p_o's distance to the chord's line,
            # as in 3-D: it vanishes (a degenerate Λ0) when p_o is on that line.
            normal = np.array([-chord[1], chord[0]])
            normal = normal * (normal @ to_origin)
        normal, norm = _unit(normal)
        if norm > _DEGENERATE * scale:
            return normal, False
    middle = 0.5 * (first + last)
    for candidate in (middle - obstacle, origin - middle):
        if has_chord:
            candidate = candidate - (candidate @ chord) * chord
        normal, norm = _unit(candidate)
        if norm > _DEGENERATE * scale:
            return normal, True
    if has_chord:
        return _orthogonal_to(chord), True
    return _orthogonal_to(_unit(np.ones_like(first))[0]), True


def colliding_runs(check, trajectory, clear):
    """The colliding segments of Step A: one ``[a, b]`` per separate collision.

    Step A of [1] takes ``a`` and ``b`` as the first and last colliding points,
    which for a path that meets the obstacle twice with a long free excursion in
    between (a letter whose stroke goes into the obstacle, out to its end and
    back) makes the whole excursion one segment to be pushed. Here the colliding
    points (:func:`colliding_indices`) are split into runs of consecutive
    indices, and two runs are kept apart when some point between them is
    ``clear`` (far from the obstacle); otherwise (the inside of a shell, the
    hollow of a C) they are merged.

    Parameters
    ----------
    check : PathCheck
        The certified check of the trajectory.
    trajectory : ndarray of shape (n_points, n_outputs)
        ``ξ`` at the evaluation inputs.
    clear : callable
        Maps points (n, n_outputs) to a boolean array (n,): far from the obstacle.

    Returns
    -------
    runs : list of (int, int)
        ``(a, b)`` of every separate collision, in trajectory order.
    """
    indices = colliding_indices(check)
    breaks = np.flatnonzero(np.diff(indices) > 1)
    runs = [
        [int(run[0]), int(run[-1])] for run in np.split(indices, breaks + 1) if run.size
    ]
    merged = runs[:1]
    for a, b in runs[1:]:
        gap = trajectory[merged[-1][1] + 1 : a]
        if np.any(clear(gap)):
            merged.append([a, b])
        else:
            merged[-1][1] = b
    return [tuple(run) for run in merged]


def colliding_indices(check):
    """The evaluation points of Step A: in collision, or around a collision.

    Parameters
    ----------
    check : PathCheck
        The certified check of the trajectory
        (:func:`~t2fmp_sklearn.environment._certification.check_path`).

    Returns
    -------
    indices : ndarray of int
        The points with ``Γ < 1`` and both ends of every segment with a collision
        (or no certificate) between its free ends, sorted.
    """
    inner = np.flatnonzero(check.inner)
    return np.union1d(np.flatnonzero(check.scores < 1.0), np.r_[inner, inner + 1])


def collision_plane(trajectory, colliding, memberships, context, earlier, offset):
    """Steps A and B: the colliding segment, ``L_r,ab`` and the plane ``Λc``.

    ``earlier`` are the planes of the earlier iterations: while the colliding
    segment overlaps the latest of them that it overlaps, ``β`` keeps that plane's
    side, so that a segment pushed past the line of sight of ``p_o`` goes on
    instead of swinging back.

    Parameters
    ----------
    trajectory : ndarray of shape (n_points, n_outputs)
        ``ξ`` at the evaluation inputs.
    colliding : ndarray of int
        The colliding points (:func:`colliding_indices`, or the ends of a run of
        :func:`colliding_runs`), not empty.
    memberships : list of ndarray of shape (n_rules_r, n_points)
        Type-1 memberships of every output model at the evaluation inputs.
    context : dict
        ``origin`` (``p_o``), ``centres`` (the environment's cluster centres, for
        the fallback of a degenerate ``Λ0``) and ``threshold`` (the membership
        threshold of the regulated rules).
    earlier : list of CollisionPlane
    offset : float
        ``ψ``.

    Returns
    -------
    plane : CollisionPlane
    """
    a, b = int(colliding[0]), int(colliding[-1])
    first, last = trajectory[a], trajectory[b]
    middle = 0.5 * (first + last)
    centres = context["centres"]
    nearest = centres[np.argmin(np.sum((centres - middle) ** 2, axis=1))]
    normal, degenerate = _plane_normal(first, last, context["origin"], nearest)
    overlapping = [p for p in earlier if a <= p.last and p.first <= b]
    if overlapping and normal @ overlapping[-1].normal < 0.0:
        normal = -normal
    support = -float(normal @ first)  # Λ1 through ξ(a), and ξ(b) as β ⊥ chord
    dominant, rules = zip(
        *(_segment_rules(m, a, b, context["threshold"]) for m in memberships),
        strict=True,
    )
    return CollisionPlane(
        normal=normal,
        offset=support - offset,
        support_offset=support,
        plane_offset=offset,
        first=a,
        last=b,
        dominant_rules=dominant,
        rules=rules,
        degenerate=degenerate,
    )
