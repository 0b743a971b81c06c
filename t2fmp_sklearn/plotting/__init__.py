"""Figures of trajectories, velocity profiles and obstacle scenes (extra ``plot``).

Displays in scikit-learn's style (as :class:`sklearn.metrics.PredictionErrorDisplay`):
``Display.from_estimator(estimator, ...)`` computes what is drawn and plots it,
``Display(...)`` takes the computed arrays, and ``display.plot(ax=...)`` draws
them, leaving the fitted ``figure_`` and ``ax_``.

- :class:`TrajectoryDisplay`: demonstrations, the reproduction, its band
  ``predict(X, return_std=True)`` (Eq. (19)) and via-points, in the 2-D or 3-D
  output space or against time;
- :class:`VelocityProfileDisplay`: speed ``‖dξ/dt‖`` and acceleration
  ``‖d²ξ/dt²‖`` from ``predict_derivatives``;
- :class:`EnvironmentDisplay`: a point cloud, the boundary ``Γ = 1`` of an
  :class:`~t2fmp_sklearn.environment.EnvironmentClassifier` (Eq. (29)) and a path
  coloured by its certificate.

Axis labels are built from names and units (``"x [m]"``); derived quantities get
derived units (``"speed [m/s]"``). matplotlib is imported when a figure is drawn.
"""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._environment": ["EnvironmentDisplay"],
        "._trajectory": ["TrajectoryDisplay"],
        "._velocity": ["VelocityProfileDisplay"],
    },
)
