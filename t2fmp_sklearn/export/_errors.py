"""The error of a damaged, inconsistent or untrusted model file."""


class ModelFileError(ValueError):
    """A file that is no model file, or a damaged or inconsistent one.

    Raised by :func:`~t2fmp_sklearn.export.load_evaluator` (the message names the
    file and the field) and by :func:`~t2fmp_sklearn.export.load_estimator` (the
    types a skops file may not hold). A :class:`ValueError`, so that code catching
    those keeps working.
    """
