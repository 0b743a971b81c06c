"""Table IV of the paper: trajectory reproduction of letters A and G by every method.

HSMM, GMR (``GMRRegressor`` and the ``gmr`` package), KMP, the type-1 fuzzy model and
the T2FMP (default and paper-exact configurations) learn letter A (H = 10) and G
(H = 12) from clean demonstrations with 8 and 16 components, each over several seeds;
the pointwise mean and geometric median of the demonstrations give the reference rows.
Writes ``table_4_methods.md``/``.csv`` and, with matplotlib, the reproductions with
their bands as in Fig. 6 (``table_4_methods_fig6.png``).
"""

from _harness import run_main
from _letters import run_comparison

# Table IV of the paper: method -> (Tc [s], Et, St), 8 components.
PAPER = {
    "A": {
        "HSMM": (4.642, 2.591, 0.088),
        "GMR": (1.314, 1.282, 0.081),
        "KMP": (2.350, 1.335, 0.060),
        "Type-1": (0.369, 1.121, 0.072),
        "T2FMP": (0.370, 1.002, 0.063),
    },
    "G": {
        "HSMM": (5.037, 2.271, 0.095),
        "GMR": (1.753, 1.541, 0.085),
        "KMP": (2.739, 1.619, 0.074),
        "Type-1": (0.411, 1.442, 0.080),
        "T2FMP": (0.423, 1.386, 0.074),
    },
}


def main(args):
    run_comparison(
        args,
        name="table_4_methods",
        title="Table IV: reproduction of A and G by HSMM, GMR, KMP, Type-1 and T2FMP",
        paper=PAPER,
        figure="table_4_methods_fig6",
    )


if __name__ == "__main__":
    run_main(main)
