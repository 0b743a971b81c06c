"""The demonstration run of ``t2fmp demo``: each section fits on embedded data.

Every section is a function ``section(context) -> (title, table, notes)`` that may
also draw a figure through ``context.figure(name)`` (a no-op without matplotlib).
Sections run in the order of :data:`SECTIONS`.
The tables and notes are printed at most :data:`WIDTH` characters wide: a table
wider than that continues in blocks of columns, the notes are wrapped.
"""

import textwrap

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


#: Largest width of the printed lines, in characters.
WIDTH = 100


def format_table(table, width=WIDTH):
    """A table as text of lines at most ``width`` characters long.

    Numbers with four significant digits; the columns that do not fit beside the
    index continue below, in blocks (each block's lines but the last end with
    ``\\``), as :meth:`pandas.DataFrame.to_string` splits them.

    Parameters
    ----------
    table : pandas.DataFrame
    width : int, default=WIDTH

    Returns
    -------
    text : str
    """
    return table.to_string(float_format=lambda v: f"{v:.4g}", line_width=width)


def format_notes(notes, width=WIDTH):
    """The notes of a section wrapped at ``width`` characters (words kept whole).

    Parameters
    ----------
    notes : str
    width : int, default=WIDTH

    Returns
    -------
    text : str
    """
    return textwrap.fill(
        " ".join(notes.split()),
        width=width,
        break_long_words=False,
        break_on_hyphens=False,
    )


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
        print(format_table(table), file=stream)
        print(format_notes(notes), file=stream)
        results.append((title, table, notes))
    if context.written:
        figures = "Figures: " + ", ".join(str(p) for p in context.written)
        print("\n" + format_notes(figures), file=stream)
    return results
