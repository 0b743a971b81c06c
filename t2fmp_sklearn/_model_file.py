"""The model files of the ``t2fmp`` command line, written and read with skops.

A model file holds a dict: the fitted estimator the later commands use, the
demonstrations it was learnt from (``t2fmp avoid`` fits FMPEC on them), the names
and units of the columns, the via-points of ``t2fmp replan`` and the obstacle and
certificate of ``t2fmp avoid``. It is written with :func:`skops.io.dump` (extra
``export``), never with pickle, and read by
:func:`~t2fmp_sklearn.export.load_estimator`, the one place that decides which
types a file may hold: an explicit list of the package's estimator classes and of
the types they hold, besides the primitives, containers, NumPy arrays and
scikit-learn estimators skops trusts itself. A file that holds anything else is
refused before any of it is built.
"""

from pathlib import Path

#: The ``format`` entry of a model file, and its layout version.
MODEL_FORMAT = "t2fmp-cli-model"
MODEL_VERSION = 1

#: The extra that installs skops.
EXPORT_EXTRA = "export"

#: The entries every model file has.
_REQUIRED = (
    "format",
    "version",
    "estimator",
    "X",
    "y",
    "groups",
    "input_columns",
    "output_columns",
    "input_units",
    "output_units",
    "steps",
)


def _skops_io():
    """``skops.io``, or an ImportError that names the ``export`` extra."""
    try:
        import skops.io
    except ImportError as error:
        raise ImportError(
            "Model files are written with skops: pip install "
            f"'t2fmp-sklearn[{EXPORT_EXTRA}]'."
        ) from error
    return skops.io


def _load_trusted(path):
    """Load a skops file whose types are all trusted, else raise a ValueError.

    The one allow-list of the package decides:
    :func:`~t2fmp_sklearn.export.load_estimator` and its
    :func:`~t2fmp_sklearn.export.trusted_types`.

    Parameters
    ----------
    path : pathlib.Path
        A file written by :func:`save_model`.

    Returns
    -------
    content : object
        What the file holds.
    """
    _skops_io()  # the ImportError that names the extra
    from .export import load_estimator

    return load_estimator(path)


def save_model(path, content):
    """Write a model file.

    Parameters
    ----------
    path : str or path-like
        Where to write.
    content : dict
        The entries of :data:`_REQUIRED` (``format`` and ``version`` are set
        here) and any of ``via_inputs``, ``via_outputs``, ``cloud``,
        ``environment``, ``certificate``.
    """
    sio = _skops_io()
    content = {**content, "format": MODEL_FORMAT, "version": MODEL_VERSION}
    sio.dump(content, Path(path))


def load_model(path):
    """Read a model file written by :func:`save_model`.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    content : dict

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    ValueError
        If it is not a model file of this layout, or holds untrusted types.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"No such model file: {path}.")
    content = _load_trusted(path)
    if not isinstance(content, dict) or content.get("format") != MODEL_FORMAT:
        raise ValueError(f"{path}: not a t2fmp model file (written by 't2fmp fit').")
    if content.get("version") != MODEL_VERSION:
        raise ValueError(
            f"{path}: model file version {content.get('version')!r}; this version of "
            f"t2fmp reads version {MODEL_VERSION}."
        )
    missing = [key for key in _REQUIRED if key not in content]
    if missing:
        raise ValueError(f"{path}: the model file lacks {missing}.")
    return content
