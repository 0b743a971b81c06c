"""The trajectory display: demonstrations, reproduction, band and via-points."""

import inspect

import numpy as np

from ._base import (
    axis_label,
    is_3d,
    merged,
    new_axes,
    output_names,
    place_legend,
    pyplot,
    time_inputs,
)

#: Inputs at which ``from_estimator`` evaluates the reproduction by default.
N_POINTS = 500

#: Band ellipses drawn along a path in the plane.
_N_ELLIPSES = 24


def split_demonstrations(X, y, groups=None):
    """The demonstrations of stacked data as a list of (inputs, outputs) pairs.

    Parameters
    ----------
    X : array-like of shape (n_samples, 1)
        Inputs (time).
    y : array-like of shape (n_samples,) or (n_samples, n_outputs)
        Outputs.
    groups : array-like of shape (n_samples,), default=None
        Demonstration of each sample; None: one demonstration.

    Returns
    -------
    demonstrations : list of (ndarray, ndarray)
        The inputs, of shape (T_h, 1), and outputs, of shape (T_h, n_outputs), of
        each demonstration, in the order of first appearance of its group.
    """
    X = time_inputs(X)
    y = np.asarray(y, dtype=float)
    y = y[:, np.newaxis] if y.ndim == 1 else y
    if y.shape[0] != X.shape[0]:
        raise ValueError(f"X has {X.shape[0]} rows but y has {y.shape[0]}.")
    if groups is None:
        return [(X, y)]
    groups = np.asarray(groups)
    if groups.shape != (X.shape[0],):
        raise ValueError(f"groups must have shape ({X.shape[0]},), got {groups.shape}.")
    _, first = np.unique(groups, return_index=True)
    return [(X[groups == g], y[groups == g]) for g in groups[np.sort(first)]]


def has_band(estimator):
    """Whether ``estimator.predict`` takes ``return_std``."""
    try:
        return "return_std" in inspect.signature(estimator.predict).parameters
    except (TypeError, ValueError):
        return False


def fitted_via_points(estimator):
    """``(via_inputs_, via_outputs_)`` of a fitted modulator, None without them."""
    inputs = getattr(estimator, "via_inputs_", None)
    outputs = getattr(estimator, "via_outputs_", None)
    if inputs is None or outputs is None or len(inputs) == 0:
        return None
    return np.asarray(inputs, dtype=float), np.asarray(outputs, dtype=float)


class TrajectoryDisplay:
    """Demonstrations, a reproduction, its band and via-points.

    Drawn in the output space (``kind="path"``: a plane for 2 outputs, a 3-D
    scene for 3) or against time (``kind="time"``: one axes per output). Build it
    with :meth:`from_estimator`, or from arrays with the constructor and
    :meth:`plot`.

    Parameters
    ----------
    inputs : array-like of shape (n_points, 1)
        Inputs (time) of the reproduction.
    trajectory : array-like of shape (n_points, n_outputs)
        The reproduction at ``inputs``.
    std : array-like of shape (n_points, n_outputs) or None, default=None
        Standard deviation of each output (the band of Eq. (19) from
        ``predict(X, return_std=True)``); None draws no band.
    demonstrations : list of (array-like, array-like) or None, default=None
        ``(inputs, outputs)`` of each demonstration, of shapes (T_h, 1) and
        (T_h, n_outputs).
    via_points : (array-like, array-like) or None, default=None
        ``(via_inputs, via_outputs)`` of shapes (n_via, 1) and (n_via, n_outputs);
        NaN marks an output left free.
    output_names : list of str or None, default=None
        One name per output; None: x, y, z (y1..yn beyond three outputs).
    input_name : str, default="t"
        Name of the input.
    output_unit : str or None, default=None
        Unit of the outputs (``"m"``); None: not known.
    input_unit : str or None, default=None
        Unit of the input (``"s"``); None: not known.
    estimator_name : str or None, default=None
        Label of the reproduction; None: ``"reproduction"``.

    Attributes
    ----------
    line_ : matplotlib Line2D or list of Line2D
        The reproduction (one line per output with ``kind="time"``).
    band_ : list of matplotlib artists
        The band: ellipses along a planar path, filled areas against time; empty
        without a band (and in 3-D).
    demonstration_lines_ : list of matplotlib Line2D
        The demonstrations.
    via_points_ : list of matplotlib Line2D
        The via-point markers.
    ax_ : matplotlib Axes or ndarray of Axes
        The axes drawn on; with ``kind="time"``, one per output.
    figure_ : matplotlib Figure
        The figure of the axes.

    See Also
    --------
    VelocityProfileDisplay : Speed and acceleration of a trajectory.
    EnvironmentDisplay : A path in a point-cloud scene.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> from t2fmp_sklearn.plotting import TrajectoryDisplay
    >>> X, y, groups = make_letter_demos("G", n_demos=4, random_state=0)
    >>> model = Type2FuzzyRegressor(6, random_state=0).fit(X, y, groups=groups)
    >>> display = TrajectoryDisplay.from_estimator(
    ...     model, X, y, groups=groups, input_unit="s")
    >>> display.ax_.get_xlabel(), len(display.demonstration_lines_)
    ('x', 4)
    """

    def __init__(
        self,
        *,
        inputs,
        trajectory,
        std=None,
        demonstrations=None,
        via_points=None,
        output_names=None,
        input_name="t",
        output_unit=None,
        input_unit=None,
        estimator_name=None,
    ):
        self.inputs = inputs
        self.trajectory = trajectory
        self.std = std
        self.demonstrations = demonstrations
        self.via_points = via_points
        self.output_names = output_names
        self.input_name = input_name
        self.output_unit = output_unit
        self.input_unit = input_unit
        self.estimator_name = estimator_name

    def _arrays(self):
        """Inputs, trajectory (2-D), std (or None) and the output names."""
        inputs = time_inputs(self.inputs, "inputs")
        trajectory = np.asarray(self.trajectory, dtype=float)
        trajectory = trajectory[:, np.newaxis] if trajectory.ndim == 1 else trajectory
        if trajectory.shape[0] != inputs.shape[0]:
            raise ValueError(
                f"trajectory has {trajectory.shape[0]} rows for {inputs.shape[0]} "
                "inputs."
            )
        std = None
        if self.std is not None:
            std = np.asarray(self.std, dtype=float).reshape(trajectory.shape)
        names = output_names(self.output_names, trajectory.shape[1])
        return inputs, trajectory, std, names

    def plot(
        self,
        ax=None,
        *,
        kind="auto",
        n_std=1.96,
        legend=True,
        via_label="via-points",
        line_kwargs=None,
        band_kwargs=None,
        demo_kwargs=None,
        via_kwargs=None,
    ):
        """Draw the display.

        Parameters
        ----------
        ax : matplotlib Axes, sequence of Axes or None, default=None
            Where to draw: one axes for ``kind="path"`` (a 3-D projection for
            three outputs), one axes per output for ``kind="time"``. None: a new
            figure.
        kind : {"auto", "path", "time"}, default="auto"
            ``"path"``: in the output space (2 or 3 outputs); ``"time"``: each
            output against the input; ``"auto"``: ``"path"`` for 2 or 3 outputs.
        n_std : float, default=1.96
            Half-width of the band in standard deviations (1.96: 95 % of a
            Gaussian).
        legend : bool, default=True
            Draw a legend, right of the (first) axes, outside the data.
        via_label : str, default="via-points"
            Legend label of the via-points (``"via-poses"`` for poses).
        line_kwargs, band_kwargs, demo_kwargs, via_kwargs : dict or None
            Keyword arguments of the matplotlib calls that draw the reproduction,
            the band, the demonstrations and the via-points.

        Returns
        -------
        display : TrajectoryDisplay
            ``self``, with ``figure_``, ``ax_`` and the artists.
        """
        inputs, trajectory, std, names = self._arrays()
        n_outputs = trajectory.shape[1]
        if kind == "auto":
            kind = "path" if n_outputs in (2, 3) else "time"
        if kind not in ("path", "time"):
            raise ValueError(f"kind must be 'auto', 'path' or 'time', got {kind!r}.")
        styles = {
            "line": merged(
                {"lw": 2.0, "label": self.estimator_name or "reproduction"},
                line_kwargs,
            ),
            "band": merged({"alpha": 0.2, "lw": 0}, band_kwargs),
            "demo": merged({"color": "0.7", "lw": 0.8}, demo_kwargs),
            "via": merged(
                {
                    "ls": "none",
                    "marker": "o",
                    "mfc": "none",
                    "mew": 1.5,
                    "ms": 7,
                    "color": "tab:blue",
                    "label": via_label,
                },
                via_kwargs,
            ),
        }
        self.band_, self.demonstration_lines_, self.via_points_ = [], [], []
        if kind == "path":
            self._plot_path(ax, trajectory, std, names, n_std, styles)
            first = self.ax_
        else:
            self._plot_time(ax, inputs, trajectory, std, names, n_std, styles)
            first = self.ax_[0]
        place_legend(first, legend)
        self.figure_ = first.figure
        return self

    def _demonstration_label(self):
        n = len(self.demonstrations or [])
        return f"demonstrations ({n})" if n != 1 else "demonstration"

    def _plot_path(self, ax, trajectory, std, names, n_std, styles):
        """The path in the plane or in 3-D."""
        n_outputs = trajectory.shape[1]
        if n_outputs not in (2, 3):
            raise ValueError(f"kind='path' needs 2 or 3 outputs, not {n_outputs}.")
        projection = "3d" if n_outputs == 3 else None
        fig, ax = new_axes(ax, "TrajectoryDisplay.plot", projection)
        if is_3d(ax) != (n_outputs == 3):
            raise ValueError(
                f"{n_outputs} outputs need {'3-D' if n_outputs == 3 else '2-D'} axes."
            )
        label = self._demonstration_label()
        for _, outputs in self.demonstrations or []:
            outputs = np.asarray(outputs, dtype=float).reshape(-1, n_outputs)
            (line,) = ax.plot(*outputs.T, label=label, **styles["demo"])
            self.demonstration_lines_.append(line)
            label = None
        if std is not None and n_outputs == 2:
            self.band_ = self._ellipses(ax, trajectory, std, n_std, styles)
        (self.line_,) = ax.plot(*trajectory.T, **styles["line"])
        if self.via_points is not None:
            via = np.asarray(self.via_points[1], dtype=float).reshape(-1, n_outputs)
            self.via_points_ = ax.plot(*via.T, **styles["via"])
        labels = [axis_label(name, self.output_unit) for name in names]
        if n_outputs == 3:
            ax.set(xlabel=labels[0], ylabel=labels[1], zlabel=labels[2])
        else:
            ax.set(xlabel=labels[0], ylabel=labels[1])
            ax.set_aspect("equal", adjustable="datalim")
        self.ax_ = ax

    def _ellipses(self, ax, trajectory, std, n_std, styles):
        """The band along a planar path: ``±n_std σ`` ellipses at even steps."""
        from matplotlib.patches import Ellipse

        index = np.linspace(0, len(trajectory) - 1, _N_ELLIPSES).round().astype(int)
        colour = styles["band"].pop("color", "tab:green")
        label = f"±{n_std:g}σ band"
        patches = []
        for k in np.unique(index):
            patch = Ellipse(
                trajectory[k],
                2 * n_std * std[k, 0],
                2 * n_std * std[k, 1],
                facecolor=colour,
                label=label,
                **styles["band"],
            )
            patches.append(ax.add_patch(patch))
            label = None
        return patches

    def _plot_time(self, ax, inputs, trajectory, std, names, n_std, styles):
        """Each output against the input, with the band as a filled area."""
        n_outputs = trajectory.shape[1]
        if ax is None:
            plt = pyplot("TrajectoryDisplay.plot")
            fig, ax = plt.subplots(
                n_outputs,
                1,
                sharex=True,
                squeeze=False,
                figsize=(6.0, 1.0 + 2.0 * n_outputs),
                layout="constrained",
            )
        axes = np.asarray(ax, dtype=object).ravel()
        if axes.size != n_outputs:
            raise ValueError(f"kind='time' needs {n_outputs} axes, got {axes.size}.")
        t = inputs[:, 0]
        band_style = dict(styles["band"])
        band_style.setdefault("color", "tab:green")
        self.line_ = []
        for r, axis in enumerate(axes):
            label = self._demonstration_label() if r == 0 else None
            for demo_inputs, outputs in self.demonstrations or []:
                outputs = np.asarray(outputs, dtype=float).reshape(-1, n_outputs)
                (line,) = axis.plot(
                    np.asarray(demo_inputs, dtype=float).ravel(),
                    outputs[:, r],
                    label=label,
                    **styles["demo"],
                )
                self.demonstration_lines_.append(line)
                label = None
            if std is not None:
                self.band_.append(
                    axis.fill_between(
                        t,
                        trajectory[:, r] - n_std * std[:, r],
                        trajectory[:, r] + n_std * std[:, r],
                        label=f"±{n_std:g}σ band" if r == 0 else None,
                        **band_style,
                    )
                )
            line_style = dict(styles["line"])
            line_style["label"] = line_style["label"] if r == 0 else None
            self.line_ += axis.plot(t, trajectory[:, r], **line_style)
            if self.via_points is not None:
                via_in, via_out = (np.asarray(v, dtype=float) for v in self.via_points)
                via_style = dict(styles["via"])
                via_style["label"] = via_style["label"] if r == 0 else None
                self.via_points_ += axis.plot(
                    via_in.ravel(), via_out.reshape(-1, n_outputs)[:, r], **via_style
                )
            axis.set_ylabel(axis_label(names[r], self.output_unit))
        axes[-1].set_xlabel(axis_label(self.input_name, self.input_unit))
        self.ax_ = axes

    @classmethod
    def from_estimator(
        cls,
        estimator,
        X,
        y=None,
        *,
        groups=None,
        inputs=None,
        via_points="auto",
        band="auto",
        output_names=None,
        input_name="t",
        output_unit=None,
        input_unit=None,
        name=None,
        ax=None,
        kind="auto",
        n_std=1.96,
        legend=True,
        **kwargs,
    ):
        """Reproduce a fitted trajectory estimator and draw it.

        Parameters
        ----------
        estimator : fitted estimator
            With ``predict`` (a T2FMP, a modulator, FMPEC, GMR, an exported
            evaluator, ...).
        X : array-like of shape (n_samples, 1)
            Inputs (time): of the demonstrations when ``y`` is given, else of the
            reproduction.
        y : array-like of shape (n_samples, n_outputs) or None, default=None
            Outputs of the demonstrations, drawn in grey.
        groups : array-like of shape (n_samples,) or None, default=None
            Demonstration of each sample of ``X`` and ``y``.
        inputs : array-like of shape (n_points, 1) or None, default=None
            Where the reproduction is evaluated; None: 500 inputs evenly spaced
            over the range of ``X``.
        via_points : "auto", (array-like, array-like) or None, default="auto"
            ``"auto"``: the ``via_inputs_`` and ``via_outputs_`` of a fitted
            modulator, if any.
        band : "auto" or bool, default="auto"
            Draw the band of ``predict(inputs, return_std=True)``; ``"auto"``:
            when ``predict`` takes ``return_std``.
        output_names, input_name, output_unit, input_unit
            As in the constructor.
        name : str or None, default=None
            Label of the reproduction; None: the estimator's class name.
        ax, kind, n_std, legend, **kwargs
            Passed to :meth:`plot`.

        Returns
        -------
        display : TrajectoryDisplay
        """
        X = time_inputs(X)
        if inputs is None:
            inputs = np.linspace(X.min(), X.max(), N_POINTS)[:, np.newaxis]
        inputs = time_inputs(inputs, "inputs")
        if band == "auto":
            band = has_band(estimator)
        std = None
        if band:
            trajectory, std = estimator.predict(inputs, return_std=True)
        else:
            trajectory = estimator.predict(inputs)
        if isinstance(via_points, str) and via_points == "auto":
            via_points = fitted_via_points(estimator)
        display = cls(
            inputs=inputs,
            trajectory=trajectory,
            std=std,
            demonstrations=None if y is None else split_demonstrations(X, y, groups),
            via_points=via_points,
            output_names=output_names,
            input_name=input_name,
            output_unit=output_unit,
            input_unit=input_unit,
            estimator_name=type(estimator).__name__ if name is None else name,
        )
        return display.plot(ax, kind=kind, n_std=n_std, legend=legend, **kwargs)
