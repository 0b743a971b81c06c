"""The demonstration program of ``t2fmp demo``: sections fitted on embedded data."""

from ._context import DemoContext, speed
from ._fmpec import fmpec_2d_section, fmpec_3d_section
from ._learning import clustering_section, reproduction_section
from ._modulation import modulation_section, superposition_section
from ._runner import SECTIONS, run_demo

__all__ = [
    "SECTIONS",
    "DemoContext",
    "clustering_section",
    "fmpec_2d_section",
    "fmpec_3d_section",
    "modulation_section",
    "reproduction_section",
    "run_demo",
    "speed",
    "superposition_section",
]
