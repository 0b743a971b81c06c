"""Sphinx configuration of the t2fmp-sklearn documentation.

Build the pages, the API reference and the example gallery (the examples run)::

    python -m sphinx -W --keep-going -b html docs docs/_build/html

``-D plot_gallery=0`` renders the examples without running them (the test suite
builds the documentation so, and runs the examples separately). The build needs
no network: there are no intersphinx inventories to fetch.
"""

import importlib
import inspect
import os
import pkgutil
import sys
from pathlib import Path

from sphinx.ext import autosummary
from sphinx.pycode import ModuleAnalyzer

DOCS = Path(__file__).resolve().parent
if (DOCS.parent / "t2fmp_sklearn" / "__init__.py").is_file():
    # A source checkout documents its own code, installed or not.
    sys.path.insert(0, str(DOCS.parent))

import t2fmp_sklearn  # noqa: E402

PACKAGE = "t2fmp_sklearn"

project = "t2fmp-sklearn"
author = "t2fmp-sklearn developers"
copyright = "t2fmp-sklearn developers"
release = t2fmp_sklearn.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]
# No sphinx.ext.intersphinx: its inventories are downloaded at build time, and
# the documentation must build offline. References to numpy, scipy or
# scikit-learn objects render as plain text.

source_suffix = {".rst": "restructuredtext"}
root_doc = "index"
templates_path = ["_templates"]
exclude_patterns = ["_build", "_templates", "examples"]
default_role = "literal"  # `x` reads as ``x``, as in the docstrings' prose
pygments_style = "sphinx"

# -- API reference ---------------------------------------------------------
# docs/api.rst lists the package; the templates in _templates/autosummary list
# every public module and, per module, the objects of its __all__ (API below).
autosummary_generate = True
# The summary of an API table ends at the first full stop: not at "Eq." and the
# like, with which most summaries here cite the paper.
autosummary.WELL_KNOWN_ABBREVIATIONS = (
    *getattr(autosummary, "WELL_KNOWN_ABBREVIATIONS", ()),
    *(" Eq.", " Eqs.", " Fig.", " e.g.", " vs."),
)
autodoc_default_options = {"member-order": "groupwise"}
autodoc_typehints = "none"
add_module_names = False
numpydoc_show_class_members = False  # autodoc lists the members
numpydoc_class_members_toctree = False
numpydoc_attributes_as_param_list = True
numpydoc_xref_param_type = False

# -- Example gallery -------------------------------------------------------
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("T2FMP_EXAMPLES_PLOT", "1")  # the examples draw their figures
sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"\.py$",  # run every example, not only plot_*.py
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "abort_on_example_error": True,
    "doc_module": (PACKAGE,),
    "backreferences_dir": None,
    "min_reported_time": 1,
}

# -- HTML ------------------------------------------------------------------
html_theme = "alabaster"
html_static_path = ["_static"]
html_css_files = ["t2fmp.css"]
html_title = f"{project} {release}"
html_show_sourcelink = False
html_theme_options = {
    "description": "Type-2 fuzzy movement primitives as scikit-learn estimators",
    "fixed_sidebar": True,
    "page_width": "1100px",
    "sidebar_width": "230px",
}


# -- The public API, computed from __all__ -----------------------------------


def _public_modules():
    """The package and every submodule without an underscore in its path that
    declares ``__all__``, in import-path order."""
    names = [PACKAGE]
    for info in pkgutil.walk_packages(t2fmp_sklearn.__path__, prefix=PACKAGE + "."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    modules = [importlib.import_module(name) for name in sorted(names)]
    return [module for module in modules if hasattr(module, "__all__")]


def _kind(obj):
    if inspect.isclass(obj):
        return "exceptions" if issubclass(obj, BaseException) else "classes"
    if inspect.isroutine(obj):
        return "functions"
    return "data"


def _summary(obj):
    doc = inspect.getdoc(obj) or ""
    return doc.strip().split("\n\n")[0].replace("\n", " ")


def _attribute_doc(module, name, obj):
    """The ``#:`` comment or string literal documenting ``name`` where it is
    assigned: in ``module`` or in one of the modules of its package."""
    candidates = [module.__name__]
    if hasattr(module, "__path__"):
        candidates += [
            info.name
            for info in pkgutil.walk_packages(module.__path__, module.__name__ + ".")
        ]
    for candidate in candidates:
        source = importlib.import_module(candidate)
        if getattr(source, name, None) is not obj:
            continue
        docs = ModuleAnalyzer.for_module(candidate).find_attr_docs()
        if ("", name) in docs:
            return " ".join(line.strip() for line in docs[("", name)]).strip()
    return ""


def _api():
    """Per public module: its objects, sorted by kind, and where re-exported
    objects are documented (in the deepest public module that exports them);
    per documented class: the methods it has from other libraries."""
    modules = _public_modules()
    home = {}
    for module in modules:
        for name in module.__all__:
            obj = getattr(module, name)
            if name.startswith("_") or inspect.ismodule(obj):
                continue
            if _kind(obj) != "data" and not obj.__module__.startswith(PACKAGE):
                continue  # a third-party object: documented by its library
            previous = home.get(id(obj))
            if previous is None or module.__name__.count(".") > previous.count("."):
                home[id(obj)] = module.__name__
    api, inherited = {}, {}
    for module in modules:
        entry = {kind: [] for kind in ("classes", "exceptions", "functions", "data")}
        entry["elsewhere"], entry["submodules"] = [], []
        for name in module.__all__:
            obj = getattr(module, name)
            owner = home.get(id(obj))
            if owner is None:
                continue
            if owner != module.__name__:
                role = {"data": "data", "functions": "func"}.get(_kind(obj), "class")
                if role == "data":
                    summary = _attribute_doc(module, name, obj)
                else:
                    summary = _summary(obj)
                entry["elsewhere"].append((role, f"{owner}.{name}", summary))
            elif _kind(obj) == "data":
                value = repr(obj)
                doc = _attribute_doc(module, name, obj)
                entry["data"].append((name, value, doc))
            else:
                entry[_kind(obj)].append(name)
                if _kind(obj) == "classes":
                    inherited[f"{module.__name__}.{name}"] = _library_members(obj)
        for other in modules:
            parent, _, _ = other.__name__.rpartition(".")
            if parent == module.__name__:
                entry["submodules"].append(other.__name__)
        api[module.__name__] = entry
    return api, inherited


def _library_members(cls):
    """Public methods of ``cls`` defined by another library (scikit-learn's
    ``get_params``, ``score``, ...), as (name, defining class) pairs."""
    members = []
    for name in sorted(dir(cls)):
        attr = inspect.getattr_static(cls, name)
        function = getattr(attr, "fget", getattr(attr, "__func__", attr))
        module = getattr(function, "__module__", None) or ""
        if name.startswith("_") or not callable(function) or module.startswith(PACKAGE):
            continue
        owner = next((k for k in cls.__mro__ if name in vars(k)), cls)
        if owner.__module__ != "builtins":
            members.append((name, owner.__name__))
    return members


def _skip_library_members(app, what, name, obj, skip, options):
    """Document the package's own members only: the docstrings of scikit-learn's
    refer to its own documentation, which this build cannot link to; the fields
    of named tuples are documented in the class docstring."""
    if what != "class":
        return None
    if (getattr(obj, "__doc__", None) or "").startswith("Alias for field number"):
        return True  # a named tuple's field: its docstring says what it holds
    function = getattr(obj, "fget", getattr(obj, "__func__", obj))
    module = getattr(function, "__module__", None)
    if callable(function) and module is not None and not module.startswith(PACKAGE):
        return True
    return None


def _aliases(api):
    """``{exported name: documented name}`` of the re-exported objects, so that
    a reference to ``t2fmp_sklearn.GKClustering`` finds
    ``t2fmp_sklearn.cluster.GKClustering``."""
    aliases = {}
    for module, entry in api.items():
        for _, target, _ in entry["elsewhere"]:
            aliases[f"{module}.{target.rsplit('.', 1)[1]}"] = target
    return aliases


def _resolve_alias(app, env, node, contnode):
    """Resolve a Python reference through a re-exported name (and its members)."""
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "")
    for alias, documented in ALIASES.items():
        if target == alias or target.startswith(alias + "."):
            new_target = documented + target[len(alias) :]
            return env.get_domain("py").resolve_xref(
                env, node["refdoc"], app.builder, node["reftype"], new_target, node,
                contnode,
            )
    return None


def setup(app):
    app.connect("autodoc-skip-member", _skip_library_members)
    app.connect("missing-reference", _resolve_alias)


API, LIBRARY_MEMBERS = _api()
ALIASES = _aliases(API)
autosummary_context = {"api": API, "library_members": LIBRARY_MEMBERS}
