"""Whole fitted estimators in skops files, loaded through an explicit allow-list.

A skops file names the type of every object it holds and, for some nodes, a
function that the loader calls with arguments of the file. :func:`load_estimator`
reads those names before anything is built and loads the file only if every name
skops does not trust by itself is on :func:`trusted_types`: the package's estimator
and value classes and the few foreign classes they hold, each named exactly. No
function and no name prefix is trusted, so that a file cannot make the loader call
a function of the package (or import one of its modules) under a trusted name.
"""

import json
import os
import zipfile

from ._errors import ModelFileError

#: Classes of other libraries that the package's fitted estimators hold and skops
#: does not trust by itself, named as skops reports them: HSMM's hidden Markov
#: model and its convergence monitor (whose history is a deque), ProMP's model.
FOREIGN_TYPES = (
    "collections.deque",
    "hmmlearn.base.ConvergenceMonitor",
    "hmmlearn.hmm.GaussianHMM",
    "movement_primitives.promp.ProMP",
)


def _qualified(cls):
    """The name under which skops reports a class: ``module.Name``."""
    return f"{cls.__module__}.{cls.__qualname__}"


def trusted_types():
    """The type names that :func:`load_estimator` trusts beyond skops's own.

    The package's classes are named through their public import paths and their
    names taken from the class objects, so that the list follows a class that
    moves between private modules. Only classes are listed: no function and no
    name prefix.

    Returns
    -------
    names : frozenset of str
        Fully qualified class names, as :func:`skops.io.get_untrusted_types`
        reports them.
    """
    from scipy.spatial.transform import Rotation
    from sklearn.utils import Bunch

    from ..baselines import (
        ConditionalGaussians,
        DMPRegressor,
        GMRRegressor,
        HSMMRegressor,
        KMPRegressor,
        ProMPRegressor,
    )
    from ..cluster import GKClustering
    from ..environment import FMPEC, CollisionPlane, EnvironmentClassifier
    from ..fuzzy import (
        LinearConstraint,
        OutputBounds,
        RuleSet,
        SlopeBounds,
        Type2FuzzyModel,
        Type2FuzzyRegressor,
    )
    from ..orientation import QuaternionTangentSpace
    from ..primitives import (
        CandidateEstimators,
        LearnedPrimitive,
        ModulationReference,
        Superposition,
        TrajectoryModulator,
        TrajectorySuperposition,
    )

    classes = (
        # The estimators a user fits and saves.
        Type2FuzzyRegressor,
        TrajectoryModulator,
        TrajectorySuperposition,
        FMPEC,
        EnvironmentClassifier,
        GKClustering,
        QuaternionTangentSpace,  # a pose primitive's transformer
        GMRRegressor,
        KMPRegressor,  # holds a GMRRegressor
        HSMMRegressor,
        ProMPRegressor,
        DMPRegressor,
        # The values they hold as parameters or fitted attributes.
        RuleSet,  # rules_
        Type2FuzzyModel,  # one output model of a rule set
        LinearConstraint,  # the constraints parameter of a T2FMP
        OutputBounds,
        SlopeBounds,
        LearnedPrimitive,  # a modulator's learned models
        ModulationReference,  # a modulator's learned least squares
        Superposition,  # a superposition's rules_
        CandidateEstimators,  # its candidates when they have no rules
        CollisionPlane,  # FMPEC's planes_
        ConditionalGaussians,  # GMR's conditional_
        Bunch,  # a superposition's named_estimators_
        Rotation,  # QuaternionTangentSpace's reference_
    )
    return frozenset(_qualified(cls) for cls in classes) | frozenset(FOREIGN_TYPES)


def _skops_io():
    """``skops.io``, or an ImportError that names the ``export`` extra."""
    try:
        import skops.io
    except ImportError as error:
        raise ImportError(
            "skops files are read with skops: pip install 't2fmp-sklearn[export]'."
        ) from error
    return skops.io


def _file_bytes(path):
    """The bytes of a file given by path or as a binary file object, and its name."""
    if hasattr(path, "read"):
        data = path.read()
        if not isinstance(data, bytes):
            raise TypeError("A file object given to load_estimator must be binary.")
        return data, getattr(path, "name", "<file object>")
    with open(os.fspath(path), "rb") as file:  # a missing file: FileNotFoundError
        return file.read(), os.fspath(path)


#: What skops raises on a file that is no skops file, or a damaged one.
_UNREADABLE = (
    zipfile.BadZipFile,
    json.JSONDecodeError,
    UnicodeDecodeError,
    KeyError,
    TypeError,
    ValueError,
    AttributeError,
    IndexError,
    EOFError,
    RecursionError,
)


def load_estimator(path, *, trusted=()):
    """Load a skops file, trusting only the package's own classes.

    The types the file names are read first (nothing of the file is built nor
    any module imported); the file is refused if one of them is neither trusted
    by skops itself (Python containers, NumPy arrays, scikit-learn estimators)
    nor on :func:`trusted_types`, nor in ``trusted``.

    Parameters
    ----------
    path : str or path-like or binary file object
        A file written by :func:`skops.io.dump` (or the bytes of
        :func:`skops.io.dumps` in an :class:`io.BytesIO`).
    trusted : sequence of str, default=()
        Further type names to trust, exactly as
        :func:`skops.io.get_untrusted_types` reports them (the classes of a
        pipeline's own steps, say). Review every name: a function named here is
        called by the loader with arguments of the file.

    Returns
    -------
    estimator : object
        What the file holds.

    Raises
    ------
    ModelFileError
        If the file holds a type that is not trusted (the message names them
        all), or is no readable skops file.
    FileNotFoundError
        If there is no such file.
    ImportError
        If skops is not installed.

    Examples
    --------
    >>> import io
    >>> import skops.io as sio
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> from t2fmp_sklearn.export import load_estimator
    >>> X, y, groups = make_letter_demos("A", n_demos=3, random_state=0)
    >>> model = Type2FuzzyRegressor(4, random_state=0).fit(X, y, groups=groups)
    >>> loaded = load_estimator(io.BytesIO(sio.dumps(model)))
    >>> bool((loaded.predict(X) == model.predict(X)).all())
    True
    """
    if isinstance(trusted, str):
        raise TypeError("trusted must be a sequence of type names, not one string.")
    sio = _skops_io()
    data, name = _file_bytes(path)  # read once: what is checked is what is loaded
    try:
        untrusted = sio.get_untrusted_types(data=data)
    except _UNREADABLE as error:
        raise ModelFileError(
            f"{name}: not a readable model file (skops): {error}"
        ) from error
    refused = sorted(set(untrusted) - trusted_types() - set(trusted))
    if refused:
        raise ModelFileError(
            f"{name}: the file holds types that t2fmp-sklearn does not load: "
            f"{refused}. Only the classes of t2fmp_sklearn.export.trusted_types() "
            "(and those skops trusts itself) are loaded; a function never is."
        )
    try:
        return sio.loads(data, trusted=list(untrusted))
    except _UNREADABLE as error:
        raise ModelFileError(
            f"{name}: not a readable model file (skops): {error}"
        ) from error
