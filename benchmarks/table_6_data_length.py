"""Table VI of the paper: learning time Tc versus the length N of the demonstrations.

Letters A (H = 10) and G (H = 12), every demonstration resampled to N points in
{200, 400, 1000, 2000} along time with a cubic spline (same time span, so the time
step shrinks). Tc of HSMM, GMR, KMP, the T2FMP (default and paper-exact) and its
type-1 version, with the ratios to the T2FMP (and HSMM's to GMR) and the growth of
each Tc from N = 200. KMP solves an (N·O)-square system: its cost grows as N³ once
the factorisation dominates; the fuzzy models and GMR grow about linearly in N.
"""

import time
import warnings

import numpy as np
import pandas as pd
from _harness import ResultsWriter, progress, run_main
from _letters import (
    LETTERS_IV,
    METHODS,
    METHODS_NOTE,
    N_DEMOS_IV,
    available_sources,
    load_letter,
    resample,
    threads_note,
    warm_up,
)

N_POINTS = [200, 400, 1000, 2000]
METHOD_NAMES = ["HSMM", "GMR", "KMP", "T2FMP", "T2FMP (paper-exact)", "Type-1"]
# Table VI of the paper, seconds: N -> (HSMM, GMR, KMP, T2FMP).
PAPER = {
    "A": [
        (4.753, 1.309, 1.760, 0.328),
        (12.167, 1.325, 3.691, 0.444),
        (70.711, 1.349, 27.171, 0.364),
        (304.019, 1.530, 174.871, 0.362),
    ],
    "G": [
        (5.256, 2.170, 2.507, 0.409),
        (19.912, 2.151, 4.698, 0.475),
        (81.438, 2.315, 28.015, 0.508),
        (360.025, 2.291, 203.701, 0.544),
    ],
}
# Seconds of fitting allowed per cell after the first fit (caps the repeats).
TIME_PER_CELL = 2.0


def fit_time(factory, demos, seed, max_repeat):
    """Median fit time: one fit, then repeats while they fit in TIME_PER_CELL."""

    def fit():
        model = factory(8, seed)
        start = time.perf_counter()
        model.fit(demos.X, demos.y, groups=demos.groups)
        return time.perf_counter() - start, model

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        first, model = fit()
        repeat = int(np.clip(TIME_PER_CELL // max(first, 1e-9), 0, max_repeat - 1))
        times = [first, *(fit()[0] for _ in range(repeat))]
    return float(np.median(times)), len(times), model


def growth_exponent(shorter, longer, ratio=2.0):
    """Exponent p of Tc ∝ N^p from the times at N and ``ratio`` N."""
    return float(np.log(longer / shorter) / np.log(ratio))


def paper_table(letter, index):
    """The paper's times and their ratios, in our column names."""
    rows = np.array(PAPER[letter], dtype=float)
    hsmm, gmr, kmp, t2fmp = rows.T
    table = pd.DataFrame(
        {
            "HSMM [s]": hsmm,
            "GMR [s]": gmr,
            "KMP [s]": kmp,
            "T2FMP [s]": t2fmp,
            "KMP/T2FMP": kmp / t2fmp,
            "GMR/T2FMP": gmr / t2fmp,
            "HSMM/GMR": hsmm / gmr,
            "HSMM growth": hsmm / hsmm[0],
            "KMP growth": kmp / kmp[0],
            "T2FMP growth": t2fmp / t2fmp[0],
        }
    )
    if list(index) != N_POINTS:  # a quick run's lengths: nothing to compare
        return None
    table.index = index
    return table


def main(args):
    n_points = [100, 200] if args.quick else N_POINTS
    max_repeat = 1 if args.quick else 5
    source = available_sources(LETTERS_IV)[0]
    warm_up(METHOD_NAMES)
    writer_sections, data_notes, exponents = [], [], []
    for letter in LETTERS_IV:
        base = load_letter(letter, N_DEMOS_IV[letter], source=source, seed=args.seed)
        data_notes.append(f"{base.source} (H = {base.n_demos})")
        rows = []
        for n in progress(n_points, f"N ({letter})"):
            demos = resample(base, n)
            row = {"N": n}
            for name in METHOD_NAMES:
                tc, n_runs, model = fit_time(
                    METHODS[name], demos, args.seed, max_repeat
                )
                row[f"{name} [s]"] = tc
                row[f"{name} runs"] = n_runs
                if name == "T2FMP":
                    row["T2FMP G-K iterations"] = str(
                        np.asarray(model.n_iter_).tolist()
                    )
                if name == "HSMM":
                    row["HSMM EM iterations"] = model.n_iter_
            rows.append(row)
        table = pd.DataFrame(rows).set_index("N")
        t2fmp, kmp, hsmm = table["T2FMP [s]"], table["KMP [s]"], table["HSMM [s]"]
        table["KMP/T2FMP"] = kmp / t2fmp
        table["GMR/T2FMP"] = table["GMR [s]"] / t2fmp
        table["HSMM/GMR"] = hsmm / table["GMR [s]"]
        table["HSMM growth"] = hsmm / hsmm.iloc[0]
        table["KMP growth"] = kmp / kmp.iloc[0]
        table["T2FMP growth"] = t2fmp / t2fmp.iloc[0]
        # Times and ratios first, then the bookkeeping columns.
        extra = [c for c in table.columns if c.endswith((" runs", "iterations"))]
        table = table[[c for c in table.columns if c not in extra] + extra]
        # Local exponent of Tc ∝ N^p between the two longest lengths.
        ratio = n_points[-1] / n_points[-2]
        exponents.append(
            f"{letter}: HSMM {growth_exponent(*hsmm.iloc[-2:], ratio):.2f}, "
            f"KMP {growth_exponent(*kmp.iloc[-2:], ratio):.2f}, "
            f"T2FMP {growth_exponent(*t2fmp.iloc[-2:], ratio):.2f}"
        )
        writer_sections.append((letter, base.n_demos, table))
    paper_exponents = "; ".join(
        f"{letter}: HSMM {growth_exponent(longer[0], longest[0]):.2f}, "
        f"KMP {growth_exponent(longer[2], longest[2]):.2f}"
        for letter, (*_, longer, longest) in PAPER.items()
    )
    writer = ResultsWriter.from_args(
        args,
        "table_6_data_length",
        "Table VI: learning time Tc versus the number of points N per demonstration",
        notes=(
            "Data: " + "; ".join(data_notes) + ". Every demonstration is resampled "
            "to N points over the same time span with a not-a-knot cubic spline "
            "(scipy CubicSpline), so N = 200 is the original data. 8 components, "
            f"seed {args.seed}. `<method> [s]`: median fit time over `<method> runs` "
            f"fits (after the first, repeats while they fit in {TIME_PER_CELL:g} s, "
            f"at most {max_repeat}). `KMP/T2FMP`, `GMR/T2FMP`: Tc ratios to our "
            "default T2FMP, `HSMM/GMR` to GMRRegressor's; `growth`: Tc divided by "
            "Tc at the shortest N; `HSMM EM iterations`: of its last fit. KMP uses "
            "every distinct time as a reference input (N of them), so it factorises "
            "two (2N)-square matrices. Exponent p of Tc ∝ N^p between the two "
            f"longest lengths: {'; '.join(exponents)} (paper: {paper_exponents}). "
            "HSMM = `HSMMRegressor(8)`, whose EM (hmmlearn) and forward variable "
            "run over every sample. The paper's T2FMP figures stand beside our "
            "default T2FMP.\n\n"
            f"{METHODS_NOTE}\n\n{threads_note()}"
        ),
    )
    for letter, n_demos, table in writer_sections:
        writer.add_table(
            table,
            heading=f"Letter {letter} (H = {n_demos})",
            paper=paper_table(letter, table.index),
        )
    writer.write()


if __name__ == "__main__":
    run_main(main)
