"""The model files of the ``t2fmp`` command line, written and read with skops.

A model file holds a dict: the fitted estimator the later commands use, the
demonstrations it was learnt from (``t2fmp avoid`` fits FMPEC on them), the names
and units of the columns, the via-points of ``t2fmp replan`` and the obstacle and
certificate of ``t2fmp avoid``. It is written with :func:`skops.io.dump` (extra
``export``), never with pickle, and read by :func:`_load_trusted`, the one place
that decides which types a file may hold: an explicit list of the package's
estimator classes and of the types they hold, besides the primitives, containers,
NumPy arrays and scikit-learn estimators skops trusts itself. A file that holds
anything else is refused before any of it is built.
"""

import json
import zipfile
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


def _qualified(cls):
    """The name under which skops reports a class: ``module.Name``."""
    return f"{cls.__module__}.{cls.__qualname__}"


def allowed_types():
    """The type names a model file may hold beyond skops's own trusted types.

    The classes are named through their public import paths and their names
    taken from the class objects, so that the list follows a class that moves
    between private modules; no name prefix and no function is trusted.

    Returns
    -------
    names : frozenset of str
    """
    from .cluster import GKClustering
    from .environment import FMPEC, CollisionPlane, EnvironmentClassifier
    from .fuzzy import RuleSet, Type2FuzzyModel, Type2FuzzyRegressor
    from .primitives import LearnedPrimitive, ModulationReference, TrajectoryModulator

    classes = (
        Type2FuzzyRegressor,  # t2fmp fit
        RuleSet,  # its fitted rules_
        Type2FuzzyModel,  # one output model of a rule set
        TrajectoryModulator,  # t2fmp replan
        ModulationReference,  # the modulator's learned least squares
        LearnedPrimitive,  # the modulator's learned models
        FMPEC,  # t2fmp avoid
        CollisionPlane,  # FMPEC's planes_
        EnvironmentClassifier,  # FMPEC's environment_
        GKClustering,  # an environment's or a T2FMP's clusterer parameter
    )
    return frozenset(_qualified(cls) for cls in classes)


def _load_trusted(path):
    """Load a skops file whose types are all trusted, else raise a ValueError.

    Parameters
    ----------
    path : pathlib.Path
        A file written by :func:`save_model`.

    Returns
    -------
    content : object
        What the file holds.
    """
    sio = _skops_io()
    data = path.read_bytes()  # read once: what is checked is what is loaded
    try:
        untrusted = sio.get_untrusted_types(data=data)
        refused = sorted(set(untrusted) - allowed_types())
        if refused:
            raise ValueError(
                f"{path}: the file holds types that t2fmp does not load: {refused}."
            )
        return sio.loads(data, trusted=list(untrusted))
    except (zipfile.BadZipFile, json.JSONDecodeError, KeyError, TypeError) as error:
        raise ValueError(f"{path}: not a readable model file ({error}).") from error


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
