"""The demonstration run of ``t2fmp demo``: each section fits on embedded data.

Every section is a function ``section(context) -> (title, table, notes)`` that may
also draw a figure through ``context.figure(name)`` (a no-op without matplotlib).
Sections run in the order of :data:`SECTIONS`.
"""

from ._alignment import alignment_section
from ._deployment import deployment_section
from ._fmpec import fmpec_sections
from ._learning import clustering_section, reproduction_section
from ._modulation import modulation_section, superposition_section
from ._orientation import orientation_section

SECTIONS = [
    clustering_section,
    reproduction_section,
    alignment_section,
    modulation_section,
    superposition_section,
    *fmpec_sections,
    orientation_section,
    deployment_section,
]


def run_demo(context, sections=None, stream=None):
    """Run the sections and print their tables.

    Parameters
    ----------
    context : DemoContext
        Letter, seed and output folder.
    sections : list of callables, default=None
        The sections to run; all of :data:`SECTIONS` by default.
    stream : file-like, default=None
        Where to print (standard output by default).

    Returns
    -------
    results : list of (title, DataFrame, notes)
    """
    results = []
    for section in SECTIONS if sections is None else sections:
        title, table, notes = section(context)
        print(f"\n== {title} ==", file=stream)
        print(table.to_string(float_format=lambda v: f"{v:.4g}"), file=stream)
        print(notes, file=stream)
        results.append((title, table, notes))
    if context.written:
        print("\nFigures: " + ", ".join(str(p) for p in context.written), file=stream)
    return results
