"""What the demonstration sections share: settings, figure writing, speed profiles."""

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: The demo's letters have no physical size: their positions are in arbitrary
#: units, their time in seconds (the figures' axis labels).
POSITION_UNIT = "a.u."
TIME_UNIT = "s"


def speed(estimator, t):
    """Speed ``‖dξ/dt‖`` of a fitted trajectory estimator along the inputs ``t``.

    Parameters
    ----------
    estimator : fitted estimator
        With ``predict_derivatives`` (analytic velocity), else ``predict``
        (differenced).
    t : ndarray of shape (n_samples, 1)

    Returns
    -------
    speed : ndarray of shape (n_samples,)
    """
    if hasattr(estimator, "predict_derivatives"):
        velocity = estimator.predict_derivatives(t, order=1)[1][:, :, 0]
    else:
        velocity = np.gradient(estimator.predict(t), t[:, 0], axis=0)
    return np.linalg.norm(velocity, axis=1)


@dataclass
class DemoContext:
    """Settings shared by the sections and the figures they wrote.

    Attributes
    ----------
    letter : str
        The letter the sections learn.
    seed : int
        Their random seed.
    output_dir : Path or None
        The folder of the figures and of the files a section writes (the model
        files of the deployment section); None: no figure, and such files go to a
        temporary folder.
    plots : bool
        Whether the figures are drawn (the other files are written either way).
    written : list of Path
        The figures written so far.
    """

    letter: str = "G"
    seed: int = 0
    output_dir: Path | None = None
    plots: bool = True
    written: list = field(default_factory=list)

    def figure(self, name, draw):
        """Draw a figure with ``draw(plt)`` and save it as ``<output_dir>/<name>.png``.

        Does nothing when no output folder is set, ``plots`` is False or
        matplotlib is not installed.
        """
        if self.output_dir is None or not self.plots:
            return
        try:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            return
        self.output_dir.mkdir(parents=True, exist_ok=True)
        fig = draw(plt)
        path = self.output_dir / f"{name}.png"
        fig.savefig(path, dpi=110, bbox_inches="tight")
        plt.close(fig)
        self.written.append(path)
