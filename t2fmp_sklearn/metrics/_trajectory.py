"""Trajectory metrics of the T2FMP paper: Et, St, Em, and demonstration summaries.

Notation (section 10 of the paper's metrics): a demonstration set stacks H
demonstrations ``ξ^tr[n, h]`` of N_h samples each, row by row, with a ``groups``
vector giving the demonstration of every row. The rows of one demonstration are
contiguous and in time order, as in :func:`sklearn.model_selection.LeaveOneGroupOut`
splits of such data.

- Et, the mean distance to the demonstrations (:func:`trajectory_error`);
- St, the smoothness of a trajectory, lower is smoother (:func:`smoothness`);
- Em, the mean distance between an original and a modulated trajectory
  (:func:`modulation_error`);
- the pointwise mean and geometric median of aligned demonstrations
  (:func:`demonstration_mean`, :func:`demonstration_median`); the geometric median
  is the trajectory with the smallest possible Et.
"""

import warnings

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.utils.validation import check_array

from ..utils import check_groups

# Distances below this fraction of the data extent count as "coinciding" points in
# the Weiszfeld iterations; far below any meaningful trajectory resolution.
_COINCIDE_RTOL = 1e-12


def _check_trajectory(y, name):
    """Validate a trajectory or a stack of demonstrations.

    Parameters
    ----------
    y : array-like of shape (n_samples, n_outputs) or (n_samples,)
        Finite values.
    name : str
        Name used in error messages.

    Returns
    -------
    y : ndarray of shape (n_samples, n_outputs)
        The values as float64, 1-D input turned into one column.
    is_1d : bool
        Whether the input was 1-D.
    """
    y = check_array(y, ensure_2d=False, dtype=np.float64, input_name=name)
    if y.ndim == 1:
        return y[:, np.newaxis], True
    return y, False


def _check_groups(groups, n_samples):
    """Validate the demonstration labels of stacked rows.

    Parameters
    ----------
    groups : array-like of shape (n_samples,) or None
        Demonstration label of every row; None means a single demonstration.
    n_samples : int
        Number of rows the labels must describe.

    Returns
    -------
    inverse : ndarray of shape (n_samples,)
        Index in ``0 .. n_groups - 1`` of the demonstration of every row.
    starts : ndarray of shape (n_groups,)
        Row index where each demonstration starts.
    counts : ndarray of shape (n_groups,)
        Number of rows of each demonstration.
    """
    groups = check_groups(groups, n_samples, contiguous=True)
    if groups is None:
        return (
            np.zeros(n_samples, dtype=np.intp),
            np.zeros(1, dtype=np.intp),
            np.array([n_samples]),
        )
    _, starts, inverse, counts = np.unique(
        groups, return_index=True, return_inverse=True, return_counts=True
    )
    return inverse.reshape(-1), starts, counts


def _group_means(values, inverse, counts):
    """Mean of ``values`` over the rows of each group.

    Parameters
    ----------
    values : ndarray of shape (n_samples,)
        One value per row.
    inverse : ndarray of shape (n_samples,)
        Group index of every row.
    counts : ndarray of shape (n_groups,)
        Number of rows of each group (all > 0).

    Returns
    -------
    means : ndarray of shape (n_groups,)
    """
    return np.bincount(inverse, weights=values, minlength=counts.size) / counts


def trajectory_error(y_true, y_pred, *, groups=None):
    """Mean distance Et between a trajectory and the demonstrations.

    ``Et = (1/H) Σ_h (1/N_h) Σ_n ‖ξ(n) − ξ^tr[n, h]‖``: the Euclidean distance
    over the output columns, averaged over the samples of each demonstration,
    then over the H demonstrations (the paper's section "Performance
    evaluation"). Lower is better.

    Parameters
    ----------
    y_true : array-like of shape (n_samples, n_outputs) or (n_samples,)
        The demonstrations ``ξ^tr``, stacked row by row; 1-D means one output.
    y_pred : array-like of shape (n_samples, n_outputs) or (N, n_outputs)
        Either a prediction for every row of ``y_true``, or one trajectory of N
        samples that is compared with every demonstration, sample n with sample
        n (all demonstrations must then have N samples). 1-D when ``y_true`` is.
    groups : array-like of shape (n_samples,), default=None
        Demonstration label of every row of ``y_true``; the rows of a
        demonstration are contiguous and in time order. None means that
        ``y_true`` is a single demonstration.

    Returns
    -------
    error : float
        Et, in the units of the outputs.

    Raises
    ------
    ValueError
        If an input is not finite, the shapes disagree, a demonstration's rows
        are not contiguous, or ``y_pred`` is one trajectory whose length differs
        from a demonstration's.

    See Also
    --------
    demonstration_median : The trajectory with the smallest Et.
    modulation_error : The same distance between two trajectories, Em.

    Notes
    -----
    When every demonstration has the same number of samples, Et is the mean
    distance over all rows, so ``groups`` only matters for unequal lengths and
    for comparing one trajectory with every demonstration.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.metrics import trajectory_error
    >>> demos = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0], [1.0, 2.0]])
    >>> trajectory_error(demos, [[0.0, 1.0], [1.0, 1.0]], groups=[0, 0, 1, 1])
    1.0
    """
    y_true, _ = _check_trajectory(y_true, "y_true")
    y_pred, _ = _check_trajectory(y_pred, "y_pred")
    n_samples, n_outputs = y_true.shape
    if y_pred.shape[1] != n_outputs:
        raise ValueError(
            f"y_true and y_pred must have the same number of outputs, got "
            f"{n_outputs} and {y_pred.shape[1]}."
        )
    inverse, starts, counts = _check_groups(groups, n_samples)
    if y_pred.shape[0] != n_samples:
        # One trajectory against every demonstration: sample n of y_pred is
        # compared with sample n of each demonstration.
        n_points = y_pred.shape[0]
        if np.any(counts != n_points):
            raise ValueError(
                f"y_pred has {n_points} rows: neither one per row of y_true "
                f"({n_samples}) nor one trajectory as long as every "
                f"demonstration (demonstration lengths: "
                f"{np.unique(counts).tolist()})."
            )
        y_pred = y_pred[np.arange(n_samples) - starts[inverse]]
    distance = np.linalg.norm(y_true - y_pred, axis=1)
    return float(np.mean(_group_means(distance, inverse, counts)))


def smoothness(trajectory, *, groups=None):
    """Smoothness St of a trajectory: summed squared steps over its length.

    ``St = Σ_{n=1}^{N−1} ‖ξ(n+1) − ξ(n)‖² / N`` (the paper's section "Performance
    evaluation"; divided by N, not N − 1, as in the paper). Lower is smoother.

    Parameters
    ----------
    trajectory : array-like of shape (n_samples, n_outputs) or (n_samples,)
        The trajectory, or several trajectories stacked row by row, in time
        order.
    groups : array-like of shape (n_samples,), default=None
        Trajectory label of every row (rows of one trajectory contiguous).
        With labels, the mean St over the trajectories is returned; steps
        across two trajectories are never counted. None means one trajectory.

    Returns
    -------
    st : float
        St, in squared units of the outputs. A single sample gives 0.

    Raises
    ------
    ValueError
        If the input is not finite or the rows of a trajectory are not
        contiguous.

    See Also
    --------
    trajectory_error : Mean distance to the demonstrations, Et.

    Examples
    --------
    >>> from t2fmp_sklearn.metrics import smoothness
    >>> smoothness([0.0, 1.0, 2.0, 3.0])
    0.75
    >>> smoothness([0.0, 1.0, 5.0, 7.0], groups=[0, 0, 1, 1])
    1.25
    """
    trajectory, _ = _check_trajectory(trajectory, "trajectory")
    inverse, _, counts = _check_groups(groups, trajectory.shape[0])
    step = np.sum(np.diff(trajectory, axis=0) ** 2, axis=1)
    within = inverse[1:] == inverse[:-1]
    summed = np.bincount(
        inverse[1:][within], weights=step[within], minlength=counts.size
    )
    return float(np.mean(summed / counts))


def modulation_error(original, modulated):
    """Mean distance Em between an original and a modulated trajectory.

    ``Em = (1/K) Σ_k ‖oξ(k) − mξ(k)‖`` over the K samples (the paper's section
    "Performance evaluation"):
    how far trajectory modulation (via-points, end-points) moved the trajectory.

    Parameters
    ----------
    original : array-like of shape (n_samples, n_outputs) or (n_samples,)
        The trajectory before modulation, ``oξ``.
    modulated : array-like of shape (n_samples, n_outputs) or (n_samples,)
        The trajectory after modulation, ``mξ``, on the same inputs.

    Returns
    -------
    em : float
        Em, in the units of the outputs.

    Raises
    ------
    ValueError
        If an input is not finite or the shapes differ.

    See Also
    --------
    trajectory_error : The same distance to a set of demonstrations, Et.

    Examples
    --------
    >>> from t2fmp_sklearn.metrics import modulation_error
    >>> modulation_error([[0.0, 0.0], [1.0, 1.0]], [[0.0, 0.0], [4.0, 5.0]])
    2.5
    """
    original, _ = _check_trajectory(original, "original")
    modulated, _ = _check_trajectory(modulated, "modulated")
    if original.shape != modulated.shape:
        raise ValueError(
            f"original and modulated must have the same shape, got "
            f"{original.shape} and {modulated.shape}."
        )
    return float(np.mean(np.linalg.norm(original - modulated, axis=1)))


def _stack_demonstrations(y, groups):
    """Reshape aligned demonstrations into a (H, N, n_outputs) array.

    Parameters
    ----------
    y : array-like of shape (n_samples, n_outputs) or (n_samples,)
        Demonstrations stacked row by row.
    groups : array-like of shape (n_samples,)
        Demonstration label of every row (rows of a demonstration contiguous).

    Returns
    -------
    points : ndarray of shape (n_demos, n_points, n_outputs)
        Demonstrations in order of first appearance.
    is_1d : bool
        Whether ``y`` was 1-D.
    """
    y, is_1d = _check_trajectory(y, "y")
    if groups is None:
        raise ValueError("groups is required: one demonstration label per row.")
    _, _, counts = _check_groups(groups, y.shape[0])
    if np.any(counts != counts[0]):
        raise ValueError(
            "All demonstrations must have the same number of samples to be "
            f"aligned pointwise, got lengths {np.unique(counts).tolist()}."
        )
    # Contiguous rows, so a plain reshape keeps time order within each demo.
    return y.reshape(counts.size, counts[0], y.shape[1]), is_1d


def _optimal_vertex(points, atol):
    """Find, per time step, a demonstration point that is a geometric median.

    A point ``p_j`` (of multiplicity ``m_j``) minimises the sum of distances iff
    the resultant of the unit vectors from ``p_j`` to the other points has a
    norm ``≤ m_j``; Weiszfeld iterations converge slowly to such a vertex, so
    it is detected directly.

    Parameters
    ----------
    points : ndarray of shape (n_demos, n_points, n_outputs)
        Aligned demonstrations.
    atol : float
        Distance under which two points coincide.

    Returns
    -------
    vertex : ndarray of shape (n_points, n_outputs)
        The optimal demonstration point where there is one, else zeros.
    found : ndarray of shape (n_points,), dtype=bool
        Time steps whose geometric median is a demonstration point.
    """
    vertex = np.zeros(points.shape[1:])
    found = np.zeros(points.shape[1], dtype=bool)
    # A loop over the demonstrations (not over samples) keeps memory at
    # O(n_demos * n_points) instead of the all-pairs O(n_demos**2 * n_points).
    for candidate in points:
        diff = points - candidate
        dist = np.linalg.norm(diff, axis=2)
        apart = dist > atol
        inv_dist = np.divide(1.0, dist, out=np.zeros_like(dist), where=apart)
        resultant = np.linalg.norm(np.sum(diff * inv_dist[..., None], axis=0), axis=1)
        optimal = (resultant <= np.sum(~apart, axis=0)) & ~found
        vertex[optimal] = candidate[optimal]
        found |= optimal
    return vertex, found


def _weiszfeld_step(points, median, atol):
    """One Weiszfeld iteration with the Vardi-Zhang fix, at every time step.

    Parameters
    ----------
    points : ndarray of shape (n_demos, n_points, n_outputs)
        Aligned demonstrations.
    median : ndarray of shape (n_points, n_outputs)
        Current iterate.
    atol : float
        Distance under which a point coincides with the iterate.

    Returns
    -------
    median : ndarray of shape (n_points, n_outputs)
        Next iterate; it never increases the sum of distances.
    """
    diff = points - median
    dist = np.linalg.norm(diff, axis=2)
    apart = dist > atol
    weight = np.divide(1.0, dist, out=np.zeros_like(dist), where=apart)
    total = np.sum(weight, axis=0)
    # Sum of unit vectors towards the points that do not coincide with the
    # iterate; the plain Weiszfeld step is median + resultant / total.
    resultant = np.sum(diff * weight[..., None], axis=0)
    total = total[:, np.newaxis]
    step = np.divide(resultant, total, out=np.zeros_like(resultant), where=total > 0)
    # Vardi & Zhang (2000): points sitting on the iterate pull with strength
    # n_coincide; shrink the step by min(1, n_coincide / ‖resultant‖).
    n_coincide = np.sum(~apart, axis=0)
    norm = np.linalg.norm(resultant, axis=1)
    ratio = np.divide(
        n_coincide, norm, out=np.where(n_coincide > 0, 1.0, 0.0), where=norm > 0
    )
    shrink = np.minimum(ratio, 1.0)
    return median + (1.0 - shrink)[:, None] * step


def _sum_of_distances(points, median):
    """Objective of the geometric median at every time step.

    Parameters
    ----------
    points, median : ndarray
        As for :func:`_weiszfeld_step`.

    Returns
    -------
    total : ndarray of shape (n_points,)
    """
    return np.sum(np.linalg.norm(points - median, axis=2), axis=0)


def _newton_step(points, median, atol):
    """One Newton step on the sum of distances, at every time step.

    The objective is smooth away from the points, with gradient
    ``Σ_h u_h`` and Hessian ``Σ_h (I − u_h u_hᵀ) / d_h`` (``u_h`` the unit vector
    from point h to the iterate, ``d_h`` its distance). Newton converges
    quadratically where Weiszfeld crawls: an optimum close to a data point.

    Parameters
    ----------
    points, median, atol
        As for :func:`_weiszfeld_step` (the points within ``atol`` are left out).

    Returns
    -------
    median : ndarray of shape (n_points, n_outputs)
        Newton candidate; not necessarily a descent, the caller checks.
    """
    diff = median - points
    dist = np.linalg.norm(diff, axis=2)
    weight = np.divide(1.0, dist, out=np.zeros_like(dist), where=dist > atol)
    unit = diff * weight[..., np.newaxis]
    gradient = np.sum(unit, axis=0)
    eye = np.eye(points.shape[2])
    hessian = np.einsum("hn,ij->nij", weight, eye) - np.einsum(
        "hn,hni,hnj->nij", weight, unit, unit
    )
    # The Hessian is only semi-definite (collinear points): a relative ridge
    # keeps every small system solvable.
    ridge = 1e-10 * np.sum(weight, axis=0) + np.finfo(float).tiny
    hessian += ridge[:, np.newaxis, np.newaxis] * eye
    return median - np.linalg.solve(hessian, gradient[..., np.newaxis])[..., 0]


def _geometric_median(points, max_iter, tol):
    """Pointwise geometric median of aligned demonstrations.

    Parameters
    ----------
    points : ndarray of shape (n_demos, n_points, n_outputs)
        Aligned demonstrations.
    max_iter : int
        Maximum number of iterations.
    tol : float
        Stop when no iterate moves more than ``tol`` times the data extent.

    Returns
    -------
    median : ndarray of shape (n_points, n_outputs)
    """
    if points.shape[2] == 1:
        # In 1-D the geometric median is the ordinary median (for an even
        # count, the midpoint of the set of minimisers).
        return np.median(points, axis=0)
    extent = float(np.max(np.ptp(points.reshape(-1, points.shape[2]), axis=0)))
    if extent == 0.0:
        return points[0].copy()
    atol = _COINCIDE_RTOL * extent
    median, found = _optimal_vertex(points, atol)
    active = ~found
    if not np.any(active):
        return median
    todo = points[:, active]
    current = np.mean(todo, axis=0)
    # Time steps leave the iterations once their estimate stops moving.
    pending = np.arange(current.shape[0])
    for _ in range(max_iter):
        at_step = todo[:, pending]
        # Weiszfeld never increases the objective; Newton is taken where it
        # does better, which keeps the descent and adds fast local convergence.
        updated = _weiszfeld_step(at_step, current[pending], atol)
        newton = _newton_step(at_step, current[pending], atol)
        better = _sum_of_distances(at_step, newton) < _sum_of_distances(
            at_step, updated
        )
        updated[better] = newton[better]
        moved = np.linalg.norm(updated - current[pending], axis=1)
        current[pending] = updated
        pending = pending[moved > tol * extent]
        if pending.size == 0:
            break
    else:
        warnings.warn(
            f"The geometric median did not converge in max_iter={max_iter} "
            f"iterations at {pending.size} time steps (largest last move "
            f"{moved.max():.3g}, tolerance {tol * extent:.3g}); increase "
            "max_iter or tol.",
            ConvergenceWarning,
            stacklevel=3,
        )
    median[active] = current
    return median


def demonstration_mean(y, groups):
    """Pointwise mean trajectory of aligned demonstrations.

    Parameters
    ----------
    y : array-like of shape (n_samples, n_outputs) or (n_samples,)
        H demonstrations of N samples each, stacked row by row.
    groups : array-like of shape (n_samples,)
        Demonstration label of every row; the rows of a demonstration are
        contiguous and in time order.

    Returns
    -------
    mean : ndarray of shape (N, n_outputs) or (N,)
        Mean over the demonstrations at every time step; 1-D when ``y`` is.

    Raises
    ------
    ValueError
        If the demonstrations have different lengths, or the input is not
        finite or not contiguous.

    See Also
    --------
    demonstration_median : The pointwise geometric median, which minimises Et.

    Examples
    --------
    >>> from t2fmp_sklearn.metrics import demonstration_mean
    >>> demonstration_mean([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 3.0]],
    ...                    groups=[0, 0, 1, 1])
    array([[1., 0.],
           [2., 2.]])
    """
    points, is_1d = _stack_demonstrations(y, groups)
    mean = np.mean(points, axis=0)
    return mean[:, 0] if is_1d else mean


def demonstration_median(y, groups, *, max_iter=200, tol=1e-9):
    """Pointwise geometric median trajectory of aligned demonstrations.

    At every time step n, the point that minimises ``Σ_h ‖z − ξ^tr[n, h]‖``.
    The resulting trajectory has the smallest Et (:func:`trajectory_error`) of
    any trajectory: the lower bound of Et for the demonstration set.

    Parameters
    ----------
    y, groups : array-like
        The demonstrations, as for :func:`demonstration_mean`.
    max_iter : int, default=200
        Maximum number of iterations.
    tol : float, default=1e-9
        Relative tolerance: iterations stop when no time step's estimate moves
        more than ``tol`` times the extent of the data.

    Returns
    -------
    median : ndarray of shape (N, n_outputs) or (N,)
        Geometric median at every time step; 1-D when ``y`` is.

    Raises
    ------
    ValueError
        If the demonstrations have different lengths, or the input is not
        finite or not contiguous.

    Warns
    -----
    ConvergenceWarning
        If ``max_iter`` iterations do not reach the tolerance.

    See Also
    --------
    demonstration_mean : The pointwise mean.
    trajectory_error : Et, which this trajectory minimises.

    Notes
    -----
    Time steps whose median is one of the demonstration points are found
    directly from the optimality condition of such a point; the others are
    solved by Weiszfeld iterations, vectorised over all time steps, with the
    modification of Vardi and Zhang [1]_ for an iterate that lands on a point.
    At every step a Newton step replaces the Weiszfeld step where it lowers the
    sum of distances more, so the descent is kept and the convergence is fast
    also when the median lies close to a demonstration point.
    For one output column this is the ordinary median (``numpy.median``).

    References
    ----------
    .. [1] Vardi, Zhang, "The multivariate L1-median and associated data
       depth", PNAS 97(4), 2000.

    Examples
    --------
    >>> from t2fmp_sklearn.metrics import demonstration_median
    >>> y = [[0.0, 0.0], [0.0, 1.0], [2.0, 0.0], [0.0, 1.0], [0.0, 0.0], [0.0, 3.0]]
    >>> demonstration_median(y, groups=[0, 0, 1, 1, 2, 2])
    array([[0., 0.],
           [0., 1.]])
    """
    if max_iter < 1:
        raise ValueError(f"max_iter must be a positive integer, got {max_iter}.")
    if not tol >= 0:
        raise ValueError(f"tol must be non-negative, got {tol}.")
    points, is_1d = _stack_demonstrations(y, groups)
    median = _geometric_median(points, max_iter, tol)
    return median[:, 0] if is_1d else median
