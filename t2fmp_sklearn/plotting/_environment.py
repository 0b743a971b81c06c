"""The environment display: a point cloud, its boundary Γ = 1 and a checked path."""

import numpy as np

from ._base import (
    axis_label,
    is_3d,
    merged,
    new_axes,
    output_names,
    place_legend,
)

#: Colour of the segments of a path that are not shown free.
_NOT_FREE_COLOUR = "magenta"


def _bounds(arrays, margin):
    """Lower and upper corners of the points of ``arrays``, grown by ``margin``
    times the largest width."""
    points = np.vstack([a for a in arrays if a is not None])
    low, high = points.min(axis=0), points.max(axis=0)
    pad = margin * float(np.max(high - low))
    return low - pad, high + pad


def gamma_grid(environment, low, high, resolution, n_slices):
    """``Γ`` (Eq. (29), ``score_samples``) on a grid over a box.

    Parameters
    ----------
    environment : EnvironmentClassifier
        Fitted, on 2 or 3 dimensions.
    low, high : ndarray of shape (n_dims,)
        Corners of the box.
    resolution : int
        Grid points along each of the first two axes.
    n_slices : int
        In 3-D, the number of planes ``z = const``, evenly inside the box.

    Returns
    -------
    grid : tuple of ndarray
        The coordinates along x and y, and in 3-D the heights of the slices.
    gamma : ndarray
        ``Γ``, of shape (resolution, resolution) indexed ``[y, x]``; in 3-D of
        shape (n_slices, resolution, resolution) indexed ``[slice, y, x]``.
    """
    xs = np.linspace(low[0], high[0], resolution)
    ys = np.linspace(low[1], high[1], resolution)
    xx, yy = np.meshgrid(xs, ys)
    if low.size == 2:
        gamma = environment.score_samples(np.c_[xx.ravel(), yy.ravel()])
        return (xs, ys), gamma.reshape(xx.shape)
    zs = np.linspace(low[2], high[2], n_slices + 2)[1:-1]
    points = np.concatenate(
        [np.c_[xx.ravel(), yy.ravel(), np.full(xx.size, z)] for z in zs]
    )
    gamma = environment.score_samples(points).reshape(n_slices, *xx.shape)
    return (xs, ys, zs), gamma


class EnvironmentDisplay:
    """A point cloud, the collision boundary ``Γ = 1`` and a path through it.

    The boundary of an :class:`~t2fmp_sklearn.environment.EnvironmentClassifier`,
    the level set ``Γ = 1`` of its ``score_samples`` (Eq. (29); ``Γ < 1`` is the
    collision area), is a contour in 2-D, with the collision area shaded; in 3-D
    it is drawn as contours on slices ``z = const`` through the scene. The path
    is drawn in its colour where it is free and in magenta on the segments that
    are not: with ``certified=True`` (the segment scores of FMPEC's certificate)
    "free" means certified free between the samples; otherwise it means
    ``Γ >= 1`` at both ends of the segment.

    Parameters
    ----------
    cloud : array-like of shape (n_points, n_dims)
        The point cloud (2 or 3 coordinates).
    grid : tuple of ndarray or None, default=None
        Coordinates of ``gamma`` (see :func:`gamma_grid`): x and y, and in 3-D
        the heights of the slices. None draws no boundary.
    gamma : ndarray or None, default=None
        ``Γ`` on the grid, indexed ``[y, x]`` (``[slice, y, x]`` in 3-D).
    path : array-like of shape (n_samples, n_dims) or None, default=None
        The path to draw.
    segment_scores : array-like of shape (n_samples - 1,) or None, default=None
        ``Γ`` per segment of the path (a segment is free when ``>= 1``).
    certified : bool, default=False
        Whether ``segment_scores`` are certified lower bounds over each segment
        (FMPEC's ``segment_scores_``), for the legend.
    reference_path : array-like of shape (n_ref, n_dims) or None, default=None
        A path to compare with, drawn dashed (the learnt path before FMPEC).
    output_names : list of str or None, default=None
        Names of the coordinates; None: x, y, z.
    output_unit : str or None, default=None
        Unit of the coordinates.
    estimator_name : str or None, default=None
        Label of the path; None: ``"path"``.

    Attributes
    ----------
    cloud_ : matplotlib PathCollection
        The drawn points.
    boundary_ : matplotlib ContourSet or list of ContourSet or None
        The contour ``Γ = 1`` (one per slice in 3-D).
    line_ : matplotlib Line2D or None
        The path.
    not_free_ : list of matplotlib Line2D
        The segments of the path not shown free.
    ax_ : matplotlib Axes
        The axes drawn on (a 3-D projection for a 3-D cloud).
    figure_ : matplotlib Figure
        The figure of the axes.

    See Also
    --------
    t2fmp_sklearn.environment.EnvironmentClassifier : ``Γ`` of Eq. (29).
    t2fmp_sklearn.environment.FMPEC : Collision avoidance and its certificate.
    TrajectoryDisplay : The trajectory with its demonstrations.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np
    >>> from t2fmp_sklearn.datasets import make_point_cloud
    >>> from t2fmp_sklearn.environment import EnvironmentClassifier
    >>> from t2fmp_sklearn.plotting import EnvironmentDisplay
    >>> cloud = make_point_cloud("ring", 1000, random_state=0)
    >>> env = EnvironmentClassifier(12, random_state=0).fit(cloud)
    >>> path = np.c_[np.linspace(-1.5, 1.5, 50), np.zeros(50)]
    >>> display = EnvironmentDisplay.from_estimator(env, cloud, path=path)
    >>> len(display.not_free_) > 0  # the path crosses the ring
    True
    """

    def __init__(
        self,
        *,
        cloud,
        grid=None,
        gamma=None,
        path=None,
        segment_scores=None,
        certified=False,
        reference_path=None,
        output_names=None,
        output_unit=None,
        estimator_name=None,
    ):
        self.cloud = cloud
        self.grid = grid
        self.gamma = gamma
        self.path = path
        self.segment_scores = segment_scores
        self.certified = certified
        self.reference_path = reference_path
        self.output_names = output_names
        self.output_unit = output_unit
        self.estimator_name = estimator_name

    def plot(
        self,
        ax=None,
        *,
        legend=True,
        max_points=4000,
        path_kwargs=None,
        cloud_kwargs=None,
        reference_kwargs=None,
    ):
        """Draw the display.

        Parameters
        ----------
        ax : matplotlib Axes or None, default=None
            Where to draw (a 3-D projection for a 3-D cloud); None: a new figure.
        legend : bool, default=True
            Draw a legend right of the axes, outside the data.
        max_points : int, default=4000
            At most this many cloud points are drawn (every k-th point).
        path_kwargs, cloud_kwargs, reference_kwargs : dict or None
            Keyword arguments of the matplotlib calls that draw the path, the
            cloud and the reference path.

        Returns
        -------
        display : EnvironmentDisplay
            ``self``, with ``figure_``, ``ax_`` and the artists.
        """
        cloud = np.asarray(self.cloud, dtype=float)
        if cloud.ndim != 2 or cloud.shape[1] not in (2, 3):
            raise ValueError(
                f"cloud must have 2 or 3 columns, got shape {cloud.shape}."
            )
        n_dims = cloud.shape[1]
        fig, ax = new_axes(ax, "EnvironmentDisplay.plot", "3d" if n_dims == 3 else None)
        if is_3d(ax) != (n_dims == 3):
            raise ValueError(f"A {n_dims}-D cloud needs {n_dims}-D axes.")
        step = max(1, int(np.ceil(len(cloud) / max_points)))
        style = merged(
            {
                "s": 2,
                "color": "tab:cyan",
                "label": f"point cloud ({len(cloud)} points)",
            },
            cloud_kwargs,
        )
        self.cloud_ = ax.scatter(*cloud[::step].T, **style)
        self.boundary_ = self._plot_boundary(ax)
        if self.reference_path is not None:
            reference = np.asarray(self.reference_path, dtype=float)
            style = merged(
                {"ls": "--", "color": "0.45", "lw": 1.0, "label": "learnt path"},
                reference_kwargs,
            )
            ax.plot(*reference.T, **style)
        self._plot_path(ax, path_kwargs)
        names = output_names(self.output_names, n_dims)
        labels = [axis_label(name, self.output_unit) for name in names]
        if n_dims == 3:
            self._frame_3d(ax, cloud, labels)
        else:
            ax.set(xlabel=labels[0], ylabel=labels[1])
            ax.set_aspect("equal", adjustable="datalim")
        place_legend(ax, legend)
        self.ax_, self.figure_ = ax, fig
        return self

    def _plot_boundary(self, ax):
        """The contour ``Γ = 1``: in the plane, or on each slice in 3-D."""
        if self.grid is None or self.gamma is None:
            return None
        gamma = np.asarray(self.gamma, dtype=float)
        if len(self.grid) == 2:
            if not gamma.min() < 1.0 < gamma.max():
                return None  # no boundary inside the drawn box
            xx, yy = np.meshgrid(*self.grid)
            ax.contourf(
                xx,
                yy,
                gamma,
                levels=[gamma.min() - 1.0, 1.0],
                colors=["0.85"],
                alpha=0.6,
            )
            ax.fill([], [], color="0.85", label="collision area Γ < 1")
            boundary = ax.contour(
                xx, yy, gamma, levels=[1.0], colors="k", linewidths=1.0
            )
            ax.plot([], [], "k-", lw=1.0, label="Γ = 1 (boundary)")
            return boundary
        xs, ys, zs = self.grid
        xx, yy = np.meshgrid(xs, ys)
        boundary = []
        for z, values in zip(zs, gamma, strict=True):
            if values.min() < 1.0 < values.max():
                boundary.append(
                    ax.contour(
                        xx,
                        yy,
                        values,
                        levels=[1.0],
                        zdir="z",
                        offset=z,
                        colors="k",
                        linewidths=0.8,
                    )
                )
        ax.plot(
            [],
            [],
            "k-",
            lw=0.8,
            label=f"Γ = 1 (boundary) on {len(zs)} slices z = const",
        )
        return boundary

    def _plot_path(self, ax, path_kwargs):
        """The path, with its segments that are not free in magenta."""
        self.line_, self.not_free_ = None, []
        if self.path is None:
            return
        path = np.asarray(self.path, dtype=float)
        scores = None
        if self.segment_scores is not None:
            scores = np.asarray(self.segment_scores, dtype=float).ravel()
            if scores.shape != (len(path) - 1,):
                raise ValueError(
                    f"segment_scores must have {len(path) - 1} values (one per "
                    f"segment), got {scores.size}."
                )
        name = self.estimator_name or "path"
        all_free = scores is not None and bool(np.all(scores >= 1.0))
        if self.certified and all_free:
            name = f"{name}: certified free"
        style = merged({"lw": 2.0, "color": "tab:orange", "label": name}, path_kwargs)
        (self.line_,) = ax.plot(*path.T, **style)
        if scores is not None:
            label = "not certified free" if self.certified else "Γ < 1 at a sample"
            for k in np.flatnonzero(scores < 1.0):
                self.not_free_ += ax.plot(
                    *path[k : k + 2].T,
                    color=_NOT_FREE_COLOUR,
                    lw=4.0,
                    label=label,
                    zorder=4,
                )
                label = None
        ax.plot(
            *path[0][:, np.newaxis],
            "o",
            color="tab:green",
            ms=7,
            label="start",
            zorder=5,
        )

    def _frame_3d(self, ax, cloud, labels):
        """Limits, box aspect and labels of a 3-D scene."""
        arrays = [cloud, self.path, self.reference_path]
        low, high = _bounds(
            [np.asarray(a, dtype=float) for a in arrays if a is not None], 0.02
        )
        ax.set(xlim=(low[0], high[0]), ylim=(low[1], high[1]), zlim=(low[2], high[2]))
        ax.set_box_aspect(np.maximum(high - low, 1e-3 * np.max(high - low)))
        ax.set(xlabel=labels[0], ylabel=labels[1], zlabel=labels[2])

    @classmethod
    def from_estimator(
        cls,
        estimator,
        cloud=None,
        *,
        path=None,
        segment_scores=None,
        certified=None,
        reference_path="auto",
        resolution=None,
        n_slices=5,
        margin=0.1,
        output_names=None,
        output_unit=None,
        name=None,
        ax=None,
        legend=True,
        **kwargs,
    ):
        """Evaluate ``Γ`` of a fitted classifier (or FMPEC) and draw the scene.

        Parameters
        ----------
        estimator : EnvironmentClassifier or FMPEC
            Fitted. For FMPEC: its ``environment_``, and by default its regulated
            ``trajectory_`` with the certificate ``segment_scores_`` and its
            ``original_trajectory_`` as the reference.
        cloud : array-like of shape (n_points, n_dims) or None, default=None
            The points to draw; None: FMPEC's ``cloud`` (required otherwise).
        path : array-like of shape (n_samples, n_dims) or None, default=None
            A path to draw (for FMPEC, instead of its ``trajectory_``).
        segment_scores : array-like of shape (n_samples - 1,) or None, default=None
            ``Γ`` per segment of ``path``; None: FMPEC's certificate for its own
            trajectory, else the smaller ``Γ`` of the two ends of each segment.
        certified : bool or None, default=None
            Whether ``segment_scores`` are certified bounds; None: True for
            FMPEC's own certificate, False otherwise.
        reference_path : "auto", array-like or None, default="auto"
            ``"auto"``: FMPEC's ``original_trajectory_``, none for a classifier.
        resolution : int or None, default=None
            Grid points along x and y: None is 200 in 2-D and 60 per slice in 3-D.
        n_slices : int, default=5
            In 3-D, slices ``z = const`` on which ``Γ = 1`` is drawn.
        margin : float, default=0.1
            In 2-D, the grid covers the cloud and the paths grown by this
            fraction of their largest width; in 3-D, the slices cover the cloud
            grown by a fifth of its largest width.
        output_names, output_unit
            As in the constructor.
        name : str or None, default=None
            Label of the path; None: the estimator's class name for FMPEC,
            ``"path"`` otherwise.
        ax, legend, **kwargs
            Passed to :meth:`plot`.

        Returns
        -------
        display : EnvironmentDisplay
        """
        environment, defaults = _scene(estimator, cloud, path, segment_scores)
        cloud = defaults["cloud"] if cloud is None else cloud
        if cloud is None:
            raise ValueError("cloud is required with an EnvironmentClassifier.")
        cloud = np.asarray(cloud, dtype=float)
        path = defaults["path"] if path is None else np.asarray(path, dtype=float)
        if isinstance(reference_path, str) and reference_path == "auto":
            reference_path = defaults["reference"]
        if segment_scores is None and path is not None:
            segment_scores = defaults["scores"]
            if segment_scores is None:
                at_points = environment.score_samples(path)
                segment_scores = np.minimum(at_points[:-1], at_points[1:])
        certified = defaults["certified"] if certified is None else certified
        low, high = _bounds([cloud, path, reference_path], margin)
        if cloud.shape[1] == 3:
            # Γ = 1 lies around the cloud: slice the cloud's box, grown by a fifth.
            low, high = _bounds([cloud], 0.2)
        if resolution is None:
            resolution = 200 if cloud.shape[1] == 2 else 60
        grid, gamma = gamma_grid(environment, low, high, resolution, n_slices)
        display = cls(
            cloud=cloud,
            grid=grid,
            gamma=gamma,
            path=path,
            segment_scores=segment_scores,
            certified=bool(certified),
            reference_path=reference_path,
            output_names=output_names,
            output_unit=output_unit,
            estimator_name=defaults["name"] if name is None else name,
        )
        return display.plot(ax, legend=legend, **kwargs)


def _scene(estimator, cloud, path, segment_scores):
    """The classifier and the default cloud, path, certificate and reference."""
    defaults = {
        "cloud": None,
        "path": None,
        "scores": None,
        "certified": False,
        "reference": None,
        "name": None,
    }
    environment = getattr(estimator, "environment_", None)
    if environment is None:
        if not hasattr(estimator, "score_samples"):
            raise TypeError(
                "estimator must be a fitted EnvironmentClassifier or FMPEC, got "
                f"{type(estimator).__name__}."
            )
        return estimator, defaults
    # A fitted FMPEC: its scene, its regulated path and their certificate.
    defaults.update(
        cloud=getattr(estimator, "cloud", None),
        reference=np.asarray(estimator.original_trajectory_),
        name=type(estimator).__name__,
    )
    if path is None:
        defaults.update(
            path=np.asarray(estimator.trajectory_),
            scores=None if segment_scores is not None else estimator.segment_scores_,
            certified=segment_scores is None,
        )
    return environment, defaults
