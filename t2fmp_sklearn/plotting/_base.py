"""What the displays share: the lazy matplotlib import, labels, axes and legends."""

import numpy as np

#: The extra that installs matplotlib.
PLOT_EXTRA = "plot"


def pyplot(caller):
    """``matplotlib.pyplot``, or an ImportError that names the ``plot`` extra.

    Parameters
    ----------
    caller : str
        What needs it, for the message (``"TrajectoryDisplay.plot"``).
    """
    try:
        import matplotlib.pyplot as plt
    except ImportError as error:
        raise ImportError(
            f"{caller} needs matplotlib: pip install 't2fmp-sklearn[{PLOT_EXTRA}]'."
        ) from error
    return plt


def axis_label(name, unit=None):
    """``"name [unit]"``, or the name alone when the unit is not known."""
    return f"{name} [{unit}]" if unit else str(name)


def derived_unit(output_unit, input_unit, order):
    """The unit of the ``order``-th derivative in the input (``"m/s²"``).

    Outputs without a unit count as dimensionless (``"1/s"``); without an input
    unit the derivative's unit is not known (None).
    """
    if not input_unit:
        return None
    denominator = input_unit if order == 1 else f"{input_unit}²"
    if len(input_unit) > 1 and order > 1:
        denominator = f"({input_unit})²"
    return f"{output_unit or 1}/{denominator}"


def output_names(names, n_outputs):
    """The names of the outputs: given (one per output), else x, y, z or y1..yn."""
    if names is None:
        if n_outputs <= 3:
            return ["x", "y", "z"][:n_outputs]
        return [f"y{r + 1}" for r in range(n_outputs)]
    names = [str(name) for name in names]
    if len(names) != n_outputs:
        raise ValueError(f"{len(names)} output names given for {n_outputs} outputs.")
    return names


def time_inputs(X, what="X"):
    """Inputs of one column (time) as a float array of shape (n_samples, 1)."""
    X = np.asarray(X, dtype=float)
    X = X[:, np.newaxis] if X.ndim == 1 else X
    if X.ndim != 2 or X.shape[1] != 1:
        raise ValueError(
            f"{what} must hold one input (time) per row, got an array of shape "
            f"{X.shape}."
        )
    if X.shape[0] == 0 or not np.all(np.isfinite(X)):
        raise ValueError(f"{what} must be non-empty and finite.")
    return X


def new_axes(ax, caller, projection=None, figsize=(6.0, 4.5)):
    """The figure and axes to draw on: those given, or a new figure's."""
    if ax is not None:
        return ax.figure, ax
    plt = pyplot(caller)
    fig = plt.figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot(projection=projection)


def is_3d(ax):
    """Whether the axes are a 3-D projection."""
    return getattr(ax, "name", "") == "3d"


def place_legend(ax, legend=True):
    """One legend entry per label, outside the data, right of the axes."""
    if not legend:
        return None
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))
    if not unique:
        return None
    return ax.legend(
        unique.values(),
        unique.keys(),
        loc="upper left",
        bbox_to_anchor=(1.04, 1.0),
        borderaxespad=0.0,
        fontsize="small",
    )


def merged(defaults, given):
    """Keyword arguments of a matplotlib call: the defaults updated by the user's."""
    return {**defaults, **(given or {})}
