"""Lazy public names of the subpackages (PEP 562).

Every ``__init__.py`` of the package declares where its public names live and
imports nothing until a name is used, so that importing one numpy-only module
(the packed reproduction, :mod:`t2fmp_sklearn.export`) loads neither
scikit-learn, SciPy nor cvxpy. ``__all__`` and ``dir()`` list every name, so that
``from t2fmp_sklearn.fuzzy import *`` and the API documentation see them all.
"""

import importlib
import sys


def attach(package, modules, submodules=()):
    """The ``__getattr__``, ``__dir__`` and ``__all__`` of a lazy package.

    Parameters
    ----------
    package : str
        The ``__name__`` of the package.
    modules : dict of {str: list of str}
        The module defining them (relative to ``package``, ``"._gk"`` or
        ``".._fuzzy_math"``, or absolute, ``"sklearn.base"``) -> public names, as
        the ``from module import names`` statements they replace.
    submodules : sequence of str, default=()
        Subpackages reachable as attributes (``t2fmp_sklearn.fuzzy``) without an
        explicit import, as with eager imports; not part of ``__all__``.

    Returns
    -------
    __getattr__ : callable
        Imports the defining module on the first use of a name.
    __dir__ : callable
    __all__ : list of str
        The public names, sorted.
    """
    names = {name: module for module, listed in modules.items() for name in listed}
    submodules = frozenset(submodules)

    def __getattr__(name):
        if name in names:
            value = getattr(importlib.import_module(names[name], package), name)
        elif name in submodules:
            value = importlib.import_module(f"{package}.{name}")
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        # Cached in the package: the next use is a plain attribute lookup.
        setattr(sys.modules[package], name, value)
        return value

    def __dir__():
        return sorted(set(vars(sys.modules[package])) | set(names) | submodules)

    return __getattr__, __dir__, sorted(names)
