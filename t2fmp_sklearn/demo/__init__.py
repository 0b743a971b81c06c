"""The demonstration program of ``t2fmp demo``: sections fitted on embedded data."""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._context": ["DemoContext", "speed"],
        "._fmpec": ["fmpec_2d_section", "fmpec_3d_section"],
        "._learning": ["clustering_section", "reproduction_section"],
        "._modulation": ["modulation_section", "superposition_section"],
        "._runner": ["SECTIONS", "run_demo"],
    },
)
