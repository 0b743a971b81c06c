"""The velocity-profile display: speed and acceleration along a trajectory."""

import numpy as np

from ._base import (
    axis_label,
    derived_unit,
    merged,
    place_legend,
    pyplot,
    time_inputs,
)
from ._trajectory import fitted_via_points

_KINDS = ("both", "speed", "acceleration")


def speed_and_acceleration(estimator, X):
    """``‖dξ/dt‖`` and ``‖d²ξ/dt²‖`` of a fitted estimator at the inputs ``X``.

    Parameters
    ----------
    estimator : fitted estimator
        With ``predict_derivatives(X, order=2)`` returning ``[Y, dY, d2Y]``.
    X : ndarray of shape (n_points, 1)
        Inputs (time).

    Returns
    -------
    speed, acceleration : ndarray of shape (n_points,)
        The Euclidean norms of the velocity and acceleration over the outputs.
    """
    if not hasattr(estimator, "predict_derivatives"):
        raise TypeError(
            f"{type(estimator).__name__} has no predict_derivatives: the profile is "
            "that of the analytic derivatives (a T2FMP, a modulator, a "
            "superposition, GMR or an exported evaluator; for FMPEC, its "
            "estimator_)."
        )
    _, velocity, acceleration = estimator.predict_derivatives(X, order=2)
    velocity = np.asarray(velocity).reshape(X.shape[0], -1)
    acceleration = np.asarray(acceleration).reshape(X.shape[0], -1)
    return np.linalg.norm(velocity, axis=1), np.linalg.norm(acceleration, axis=1)


class VelocityProfileDisplay:
    """Speed and acceleration of a trajectory against time.

    The speed ``‖dξ/dt‖`` and the acceleration magnitude ``‖d²ξ/dt²‖`` (Euclidean
    norms over the outputs) of the analytic derivatives of ``predict_derivatives``
    (the velocity and acceleration references a robot receives). Several
    estimators are compared by drawing each on the same axes.

    Parameters
    ----------
    inputs : array-like of shape (n_points, 1)
        Inputs (time).
    speed : array-like of shape (n_points,)
        ``‖dξ/dt‖`` at the inputs.
    acceleration : array-like of shape (n_points,) or None, default=None
        ``‖d²ξ/dt²‖`` at the inputs; None: the speed alone.
    via_inputs : array-like of shape (n_via, 1) or None, default=None
        Inputs of via-points, marked by vertical lines.
    input_name : str, default="t"
        Name of the input.
    output_unit, input_unit : str or None, default=None
        Units of the outputs and the input, for the derived units (``"m/s"``).
    estimator_name : str or None, default=None
        Label of the curves.

    Attributes
    ----------
    lines_ : list of matplotlib Line2D
        The speed curve, then the acceleration curve (when drawn).
    ax_ : matplotlib Axes or ndarray of two Axes
        The axes drawn on (two, speed then acceleration, with ``kind="both"``).
    figure_ : matplotlib Figure
        The figure of the axes.

    See Also
    --------
    TrajectoryDisplay : The trajectory itself.
    t2fmp_sklearn.metrics.rms_acceleration : The RMS of the acceleration.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> from t2fmp_sklearn.plotting import VelocityProfileDisplay
    >>> X, y, groups = make_letter_demos("G", n_demos=4, random_state=0)
    >>> model = Type2FuzzyRegressor(6, random_state=0).fit(X, y, groups=groups)
    >>> t = np.linspace(0.0, 2.0, 200)[:, None]
    >>> display = VelocityProfileDisplay.from_estimator(model, t, input_unit="s")
    >>> [ax.get_ylabel() for ax in display.ax_]
    ['speed [1/s]', 'acceleration [1/s²]']
    """

    def __init__(
        self,
        *,
        inputs,
        speed,
        acceleration=None,
        via_inputs=None,
        input_name="t",
        output_unit=None,
        input_unit=None,
        estimator_name=None,
    ):
        self.inputs = inputs
        self.speed = speed
        self.acceleration = acceleration
        self.via_inputs = via_inputs
        self.input_name = input_name
        self.output_unit = output_unit
        self.input_unit = input_unit
        self.estimator_name = estimator_name

    def _axes(self, ax, kind):
        """The axes of each curve, in the order speed, acceleration."""
        n_axes = 2 if kind == "both" else 1
        if ax is None:
            plt = pyplot("VelocityProfileDisplay.plot")
            _, ax = plt.subplots(
                n_axes,
                1,
                sharex=True,
                squeeze=False,
                figsize=(6.0, 1.5 + 2.0 * n_axes),
                layout="constrained",
            )
        axes = np.asarray(ax, dtype=object).ravel()
        if axes.size != n_axes:
            raise ValueError(f"kind={kind!r} draws on {n_axes} axes, got {axes.size}.")
        return axes

    def plot(self, ax=None, *, kind="both", legend=True, line_kwargs=None):
        """Draw the display.

        Parameters
        ----------
        ax : matplotlib Axes, sequence of two Axes or None, default=None
            Where to draw: two axes (speed, acceleration) for ``kind="both"``,
            one otherwise. None: a new figure.
        kind : {"both", "speed", "acceleration"}, default="both"
            The curves drawn.
        legend : bool, default=True
            Draw a legend right of the first axes, outside the data.
        line_kwargs : dict or None, default=None
            Keyword arguments of the curves' ``plot`` calls.

        Returns
        -------
        display : VelocityProfileDisplay
            ``self``, with ``figure_``, ``ax_`` and ``lines_``.
        """
        if kind not in _KINDS:
            raise ValueError(f"kind must be one of {_KINDS}, got {kind!r}.")
        if kind != "speed" and self.acceleration is None:
            raise ValueError(f"kind={kind!r} needs the acceleration.")
        t = time_inputs(self.inputs, "inputs")[:, 0]
        curves = {
            "speed": (self.speed, 1),
            "acceleration": (self.acceleration, 2),
        }
        drawn = ["speed", "acceleration"] if kind == "both" else [kind]
        axes = self._axes(ax, kind)
        style = merged({"lw": 1.5, "label": self.estimator_name}, line_kwargs)
        self.lines_ = []
        for axis, quantity in zip(axes, drawn, strict=True):
            values, order = curves[quantity]
            values = np.asarray(values, dtype=float).ravel()
            if values.shape != t.shape:
                raise ValueError(f"{quantity} must have one value per input.")
            self.lines_ += axis.plot(t, values, **style)
            if self.via_inputs is not None:
                for via in np.asarray(self.via_inputs, dtype=float).ravel():
                    axis.axvline(
                        via, color="tab:blue", lw=0.6, ls=":", label="via-point times"
                    )
            unit = derived_unit(self.output_unit, self.input_unit, order)
            axis.set_ylabel(axis_label(quantity, unit))
        axes[-1].set_xlabel(axis_label(self.input_name, self.input_unit))
        if style.get("label") is not None or self.via_inputs is not None:
            place_legend(axes[0], legend)
        self.ax_ = axes if axes.size > 1 else axes[0]
        self.figure_ = axes[0].figure
        return self

    @classmethod
    def from_estimator(
        cls,
        estimator,
        X,
        *,
        via_inputs="auto",
        input_name="t",
        output_unit=None,
        input_unit=None,
        name=None,
        ax=None,
        kind="both",
        legend=True,
        line_kwargs=None,
    ):
        """Compute the speed and acceleration of a fitted estimator and draw them.

        Parameters
        ----------
        estimator : fitted estimator
            With ``predict_derivatives`` (a T2FMP, a modulator, a superposition,
            GMR, an exported evaluator).
        X : array-like of shape (n_points, 1)
            Inputs (time) at which the profile is evaluated.
        via_inputs : "auto", array-like or None, default="auto"
            Inputs of via-points to mark; ``"auto"``: a fitted modulator's
            ``via_inputs_``, if any.
        input_name, output_unit, input_unit
            As in the constructor.
        name : str or None, default=None
            Label of the curves; None: the estimator's class name.
        ax, kind, legend, line_kwargs
            Passed to :meth:`plot`.

        Returns
        -------
        display : VelocityProfileDisplay
        """
        X = time_inputs(X)
        speed, acceleration = speed_and_acceleration(estimator, X)
        if isinstance(via_inputs, str) and via_inputs == "auto":
            via = fitted_via_points(estimator)
            via_inputs = None if via is None else via[0]
        display = cls(
            inputs=X,
            speed=speed,
            acceleration=acceleration,
            via_inputs=via_inputs,
            input_name=input_name,
            output_unit=output_unit,
            input_unit=input_unit,
            estimator_name=type(estimator).__name__ if name is None else name,
        )
        return display.plot(ax, kind=kind, legend=legend, line_kwargs=line_kwargs)
