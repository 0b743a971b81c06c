"""What a regulated trajectory is measured by: free part, length, crossings, smoothness.

Used by the FMPEC sections of ``t2fmp demo`` and by ``benchmarks/
bench_environment.py``, so that both report the same quantities:

- the certified check (:mod:`~t2fmp_sklearn.environment._certification`) of the
  learnt and the regulated path;
- the clearance, signed: for a path free by ``Γ`` (``Γ ≥ 1`` at every point), its
  smallest distance to the clean point cloud; for a colliding path, minus its
  penetration depth, the largest distance from one of its points with ``Γ < 1`` to
  the free area ``Γ ≥ 1`` (:func:`penetration_depth`);
- the free-part deviation: the largest distance between the regulated and the
  learnt trajectory at the inputs where the learnt path is clearly free (at least
  :data:`FREE_MARGIN` of its extent from the clean cloud), in units of the extent;
- the length ratio and the self-crossings of the path (a polyline of the dense
  sampling, in the plane of the learnt path's two principal axes);
- the refinement test (:func:`~t2fmp_sklearn.metrics.refinement_test`) and the RMS
  acceleration and jerk of the regulated ``predict``.
"""

import numpy as np
from scipy.spatial import cKDTree

from ..metrics import refinement_test
from ._certification import _unit_directions, check_path, classifier_form

#: Learnt points this far from the obstacle, in units of the trajectory's extent,
#: are clearly free.
FREE_MARGIN = 0.2

#: Dense inputs of the measured paths, and points of the refinement test.
_N_DENSE, _N_REFINEMENT = 2001, 1000

# Segment pairs per chunk of the crossing count.
_CHUNK = 1 << 18

# The search for the way out of the collision area: directions per point (2-D;
# twice that in 3-D), coarse steps along each, bisections of the crossing step, and
# the largest number of colliding points measured (evenly spread along the path).
_N_DIRECTIONS, _N_STEPS, _N_BISECTIONS, _N_DEPTHS = 32, 48, 30, 256


def path_length(path):
    """Length of a polyline, ndarray of shape (n_points, n_dims)."""
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def plane_frame(path):
    """The two principal axes of a path's points, ndarray of shape (2, n_dims)."""
    if path.shape[1] == 2:
        return np.eye(2)
    return np.linalg.svd(path - path.mean(axis=0), full_matrices=False)[2][:2]


def self_crossings(path, frame):
    """Proper crossings between non-adjacent segments of a path seen in a plane.

    Parameters
    ----------
    path : ndarray of shape (n_points, n_dims)
    frame : ndarray of shape (2, n_dims)
        The plane (:func:`plane_frame` of a reference path).

    Returns
    -------
    n_crossings : int
    """
    flat = path @ frame.T
    start, step = flat[:-1], np.diff(flat, axis=0)
    i, j = np.triu_indices(start.shape[0], k=2)
    count = 0
    for chunk in range(0, i.size, _CHUNK):
        a, b = i[chunk : chunk + _CHUNK], j[chunk : chunk + _CHUNK]
        r, s, gap = step[a], step[b], start[b] - start[a]
        cross = r[:, 0] * s[:, 1] - r[:, 1] * s[:, 0]
        safe = np.where(cross == 0.0, 1.0, cross)
        t = (gap[:, 0] * s[:, 1] - gap[:, 1] * s[:, 0]) / safe
        u = (gap[:, 0] * r[:, 1] - gap[:, 1] * r[:, 0]) / safe
        inside = (t > 0.0) & (t < 1.0) & (u > 0.0) & (u < 1.0)
        count += int(np.sum(inside & (cross != 0.0)))
    return count


def penetration_depth(environment, points, reach):
    """Distance of each point to the free area ``Γ ≥ 1`` of an environment.

    Searched along evenly spread directions from each point: the first step of
    ``_N_STEPS`` out to ``reach`` at which ``Γ ≥ 1``, refined by bisection; the
    depth is the shortest such way out (from above: the true nearest free point
    may lie between the directions). Zero at a free point.

    Parameters
    ----------
    environment : EnvironmentClassifier
        Fitted (its ``score_samples`` is ``Γ``).
    points : ndarray of shape (n_points, n_dims)
    reach : float
        The longest way out searched; a point with no free point within it has
        depth ``reach`` (a lower bound).

    Returns
    -------
    depth : ndarray of shape (n_points,)
    """
    points = np.asarray(points, dtype=np.float64)
    n_points, n_dims = points.shape
    depth = np.zeros(n_points)
    inside = environment.score_samples(points) < 1.0
    if not inside.any():
        return depth
    start = points[inside]
    directions = _unit_directions(n_dims, _N_DIRECTIONS * max(1, n_dims - 1))

    def free(radius):  # Γ >= 1 at start + radius u, shape (n_inside, n_directions)
        probes = start[:, None, :] + radius[..., None] * directions[None, :, :]
        gamma = environment.score_samples(probes.reshape(-1, n_dims))
        return gamma.reshape(radius.shape) >= 1.0

    steps = np.linspace(0.0, reach, _N_STEPS + 1)[1:]
    shape = (start.shape[0], directions.shape[0])
    out = np.stack([free(np.full(shape, step)) for step in steps])
    found = out.any(axis=0)
    first = np.argmax(out, axis=0)
    high = np.where(found, steps[first], reach)
    low = np.where(first > 0, steps[np.maximum(first - 1, 0)], 0.0)
    for _ in range(_N_BISECTIONS):  # Γ < 1 at low, Γ >= 1 at high
        middle = 0.5 * (low + high)
        now_free = free(middle) & found
        high = np.where(now_free, middle, high)
        low = np.where(now_free | ~found, low, middle)
    depth[inside] = high.min(axis=1)
    return depth


def signed_clearance(environment, path, clean):
    """The clearance of a path: its distance to the obstacle, negative inside it.

    Parameters
    ----------
    environment : EnvironmentClassifier
        Fitted on the obstacle's cloud; its ``Γ < 1`` is the collision area.
    path : ndarray of shape (n_points, n_dims)
        The path, densely sampled.
    clean : ndarray of shape (n_cloud, n_dims)
        The obstacle's points (without outliers).

    Returns
    -------
    clearance : float
        For a path with ``Γ ≥ 1`` at every point, its smallest distance to
        ``clean`` (``≥ 0``). For a colliding path, minus its penetration depth, a
        negative distance: the largest distance from one of its points with
        ``Γ < 1`` (up to 256 of them, evenly spread along the path) to the free
        area ``Γ ≥ 1``, searched along evenly spread directions from the point
        (32 in 2-D, 64 in 3-D), so from above.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.datasets import make_point_cloud
    >>> from t2fmp_sklearn.environment import EnvironmentClassifier, signed_clearance
    >>> disk = 0.5 * make_point_cloud("disk", 600, random_state=0)
    >>> env = EnvironmentClassifier(8, random_state=0).fit(disk)
    >>> x = np.linspace(-2.0, 2.0, 801)
    >>> through, above = np.c_[x, 0.0 * x], np.c_[x, 0.0 * x + 1.2]
    >>> bool(signed_clearance(env, through, disk) < -0.4)  # about the radius
    True
    >>> bool(signed_clearance(env, above, disk) > 0.6)
    True
    """
    path = np.asarray(path, dtype=np.float64)
    colliding = np.flatnonzero(environment.score_samples(path) < 1.0)
    if colliding.size == 0:
        return float(cKDTree(clean).query(path)[0].min())
    if colliding.size > _N_DEPTHS:
        colliding = colliding[np.linspace(0, colliding.size - 1, _N_DEPTHS).astype(int)]
    both = np.vstack([clean, path])
    reach = float(np.linalg.norm(np.ptp(both, axis=0)))
    return -float(penetration_depth(environment, path[colliding], reach).max())


def free_deviation(learnt, regulated, clean, margin=FREE_MARGIN):
    """Largest deviation where the learnt path is clearly free, over its extent.

    Parameters
    ----------
    learnt, regulated : ndarray of shape (n_points, n_dims)
        The two trajectories at the same inputs.
    clean : ndarray of shape (n_cloud, n_dims)
        The obstacle's points (without outliers).
    margin : float, default=FREE_MARGIN
        Distance from the obstacle, in units of the extent.

    Returns
    -------
    deviation : float
        NaN when no learnt point is that far.
    """
    extent = float(np.ptp(learnt, axis=0).max())
    free = cKDTree(clean).query(learnt)[0] >= margin * extent
    if not free.any():
        return float("nan")
    return float(np.linalg.norm(regulated - learnt, axis=1)[free].max() / extent)


def regulation_report(fmpec, clean, regressor=None, learnt=None):
    """How well a fitted FMPEC avoided the obstacle, and what it cost the path.

    The trajectory is sampled on 2 001 inputs over the range of the evaluation
    inputs and compared with the learnt one (``W`` is the learnt path's largest
    extent along an output axis).

    Parameters
    ----------
    fmpec : FMPEC
        Fitted, on a single (time) input.
    clean : ndarray of shape (n_cloud, n_outputs)
        The obstacle's points (without outliers).
    regressor : Type2FuzzyRegressor or None, default=None
        The trajectory to measure; None: the regulated one (``fmpec.estimator_``).
    learnt : Type2FuzzyRegressor or None, default=None
        The reference of the deviations, lengths and crossings; None: the learnt
        T2FMP of ``fmpec`` (``original_estimator_``). The user's own T2FMP when
        ``fmpec`` identified another (``regulation="paper"``).

    Returns
    -------
    report : dict
        ``"certified"`` (bool) and ``"certified min Γ"``: the certified check of the
        path against the environment between the evaluation inputs;
        ``"min Γ at points"``: the smallest Γ of Eq. (29) at the evaluation inputs;
        ``"clearance"``: the :func:`signed_clearance` of the path: its smallest
        distance to ``clean`` when ``Γ ≥ 1`` at each of the 2 001 inputs, minus
        its penetration depth into ``Γ < 1`` otherwise;
        ``"free part moved / W"``: the largest deviation from the learnt path where
        that is at least :data:`FREE_MARGIN` ``· W`` from ``clean``;
        ``"max change / W"``: the largest deviation anywhere;
        ``"length ratio"``: length of the path over the learnt one;
        ``"self-crossings"`` and ``"self-crossings (learnt)"``: crossings of each
        path with itself in the plane of the learnt path's principal axes;
        ``"velocity ratio"``, ``"acceleration ratio"``, ``"RMS acceleration"`` and
        ``"RMS jerk"``: the :func:`~t2fmp_sklearn.metrics.refinement_test` of the
        path's ``predict`` (ratios near 4 for a C² path);
        ``"segment scores"``: the certified smallest Γ per segment.
    """
    regressor = fmpec.estimator_ if regressor is None else regressor
    learnt_model = fmpec.original_estimator_ if learnt is None else learnt
    env = fmpec.environment_
    inputs = fmpec.evaluation_inputs_
    check = check_path(regressor, env, classifier_form(env), inputs)
    low, high = float(inputs.min()), float(inputs.max())
    dense = np.linspace(low, high, _N_DENSE)[:, None]
    learnt = learnt_model.predict(dense)
    path = regressor.predict(dense)
    frame = plane_frame(learnt)
    smooth = refinement_test(regressor.predict, low, high, n_points=_N_REFINEMENT)
    extent = float(np.ptp(learnt, axis=0).max())
    return {
        "certified": check.certified,
        "certified min Γ": check.min_score,
        "min Γ at points": float(check.scores.min()),
        "clearance": signed_clearance(env, path, clean),
        "free part moved / W": free_deviation(learnt, path, clean),
        "max change / W": float(np.linalg.norm(path - learnt, axis=1).max() / extent),
        "length ratio": path_length(path) / path_length(learnt),
        "self-crossings": self_crossings(path, frame),
        "self-crossings (learnt)": self_crossings(learnt, frame),
        "velocity ratio": smooth.velocity_ratio,
        "acceleration ratio": smooth.acceleration_ratio,
        "RMS acceleration": smooth.acceleration,
        "RMS jerk": smooth.jerk,
        "segment scores": check.segment_scores,
    }
