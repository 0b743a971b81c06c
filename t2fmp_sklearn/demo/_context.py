"""What the demonstration sections share: settings, figure writing, speed profiles."""

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..utils import single_blas_thread

#: The demo's letters have no physical size: their positions are in arbitrary
#: units, their time in seconds (the figures' axis labels).
POSITION_UNIT = "a.u."
TIME_UNIT = "s"


def timed(func):
    """Call ``func()`` with one BLAS thread; its result and wall-clock time.

    The demo's times are taken with one BLAS thread (as in a control loop): the
    fits and predictions multiply small matrices, for which several BLAS threads
    cost more in waking and synchronising than they save, the more so on a busy
    machine, and that cost would differ from one model to the next.

    Parameters
    ----------
    func : callable
        Called once without arguments.

    Returns
    -------
    result : object
        What ``func`` returned.
    seconds : float
    """
    with single_blas_thread():
        start = time.perf_counter()
        result = func()
        seconds = time.perf_counter() - start
    return result, seconds


def median_time(func, repeat=25):
    """Median wall-clock time of ``func()`` over ``repeat`` calls, in seconds.

    One call first, not timed (caches, lazy imports); all with one BLAS thread,
    as :func:`timed`.
    """
    with single_blas_thread():
        func()
        times = []
        for _ in range(repeat):
            start = time.perf_counter()
            func()
            times.append(time.perf_counter() - start)
    return float(np.median(times))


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
