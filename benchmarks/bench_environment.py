"""Table VIII of the paper: environment classification, learning time and quality.

Experiment V of the paper classifies the space around 2-D point clouds of about
11 000 points as collision or free with the fuzzy cluster-based classifier
(20 clusters, gain 2), a Gaussian mixture (20 full-covariance components, boundary
at a minimum Mahalanobis distance of 3 to the means) and an RBF support vector
regression of the distance to the cloud, on clean clouds and clouds with outliers,
and reports the learning times Tl. This script measures, for the same three
methods and the exact nearest-point rule:

- ``Tl``: the learning time (median over repeats) and its ratio to ours;
- the time to classify 10 000 query positions;
- the classification quality against the exact answer: query positions uniform in
  the cloud's bounding box grown by 25 % of its largest width ``W`` on every side,
  whose distance to the CLEAN cloud (``scipy.spatial.cKDTree``) is within
  ``0.01 W`` ("near": inside the shape or touching it) should be collision, and
  those farther than ``0.1 W`` ("far") should be free;
- the same free fraction beyond ``0.2 W``, to show how far outliers push the
  boundary out;
- for the clustering methods, the fraction of centres (means) farther than
  ``0.1 W`` from the clean cloud, i.e. in free space (the paper's claim: the fuzzy
  centres stay in the dense part of a noisy cloud, the Gaussian means do not).

Sections (``--sections``): ``classification`` (the table above, one section per
cloud, and a summary against the targets), ``subsample`` (the measurement behind
the default ``max_samples``, and fits of 10^5 and 10^6 points), ``fmpec`` (the
collision avoidance of Experiment VI, Fig. 13, in :mod:`_fmpec_section`: whether
FMPEC's paths are certified free, how far they moved, their smoothness, length,
self-crossings and time, for the minimal regulation and the paper's Step C, with
and without Step D; written to its own results file, ``bench_environment_fmpec``).
"""

import warnings
from contextlib import nullcontext

import numpy as np
import pandas as pd
from _fmpec_section import fmpec_section
from _harness import ResultsWriter, progress, run_main, shared_data_dir, time_callable
from scipy.spatial import cKDTree
from sklearn.mixture import GaussianMixture
from sklearn.svm import SVR
from threadpoolctl import threadpool_limits

from t2fmp_sklearn.datasets import load_point_cloud, make_point_cloud
from t2fmp_sklearn.environment import EnvironmentClassifier

N_CLUSTERS = 20  # the paper's N_E and GMM components
GAIN = 2.0  # the paper's λ
MAHALANOBIS_BOUNDARY = 3.0  # the paper's GMM boundary
OUTLIER_FRACTION = 0.1
NEAR, FAR = 0.01, 0.1  # margins of the exact answer, in units of W
# The distance-threshold rules (SVR, exact) call "collision" closer than TAU * W,
# the paper's 0.08 m scaled to a cloud of about 2.7 m (between NEAR and FAR).
TAU = 0.03
SVR_TRAIN, SVR_TRAIN_QUICK = 5000, 1000  # uniform training positions of the SVR
SVR_LENGTH = 0.1  # RBF length scale, in units of W
N_QUERY, N_TIMING = 20000, 10000

EMBEDDED_2D = ("c", "u", "ring")
EMBEDDED_3D = ("torus", "cup", "wall")

# Table VIII of the paper (2-D clouds): N_P and Tl in seconds.
PAPER_TABLE = pd.DataFrame(
    {
        "N_P": [10777, 12624, 12073, 10308],
        "Tl ours [s]": [0.834, 0.701, 0.918, 0.855],
        "Tl GMM [s]": [3.570, 4.128, 6.979, 5.726],
        "Tl SVR [s]": [2.746, 2.901, 2.794, 2.358],
    },
    index=pd.Index(["Bunny", "Angel", "Parasaurolophus", "Chicken"], name="cloud"),
)


# ---------------------------------------------------------------------------
# Data
# ---------------------------------------------------------------------------


def grown_box(cloud):
    """Bounding box grown by 25 % of its largest width W on every side, and W."""
    low, high = cloud.min(axis=0), cloud.max(axis=0)
    width = float(np.max(high - low))
    return low - 0.25 * width, high + 0.25 * width, width


def with_outliers(clean, fraction, rng):
    """Replace a random ``fraction`` of the points by points uniform in the box."""
    noisy = clean.copy()
    low, high, _ = grown_box(clean)
    index = rng.choice(len(clean), int(round(fraction * len(clean))), replace=False)
    noisy[index] = rng.uniform(low, high, (index.size, clean.shape[1]))
    return noisy


def clean_clouds(args):
    """(name, clean cloud) of the classification section; notes on the data."""
    n_points = 1000 if args.quick else 11000
    shapes = ("c",) if args.quick else EMBEDDED_2D + EMBEDDED_3D
    clouds = [
        (
            f"{shape} ({make_point_cloud(shape, 1).shape[1]}-D, embedded)",
            make_point_cloud(shape, n_points, random_state=args.seed),
        )
        for shape in shapes
    ]
    folder = shared_data_dir()
    bunny = None if folder is None else folder / "pointclouds-probreg"
    if bunny is not None and bunny.is_dir() and not args.quick:
        # bunny-y seen from the side is the classic silhouette: the 2-D cloud of the
        # paper's Fig. 11; bunny-x is a 3-D surface scan.
        silhouette = load_point_cloud(bunny / "bunny-y.txt")[:, :2]
        clouds.insert(0, ("bunny-y silhouette (2-D, x-y)", silhouette))
        clouds.insert(1, ("bunny-x (3-D)", load_point_cloud(bunny / "bunny-x.txt")))
        note = (
            "Real clouds read from `pointclouds-probreg/` of the shared data folder "
            "($T2FMP_DATA_DIR, else ../shared/data; not copied)."
        )
    else:
        note = "Real bunny clouds not used (quick run, or shared data absent)."
    return clouds, note


# ---------------------------------------------------------------------------
# The methods: fit(cloud, width, seed) -> model; collision(model, queries) -> bool
# ---------------------------------------------------------------------------


def fit_ours(cloud, width, seed):
    return EnvironmentClassifier(N_CLUSTERS, gain=GAIN, random_state=seed).fit(cloud)


def collision_ours(model, queries):
    return model.predict(queries) == -1


def fit_gmm(cloud, width, seed):
    return GaussianMixture(N_CLUSTERS, covariance_type="full", random_state=seed).fit(
        cloud
    )


def collision_gmm(model, queries):
    # ‖Lᵀ (x - μ)‖ with L the Cholesky factor of the precision: Mahalanobis distance.
    whitened = (
        np.einsum("nd,kde->kne", queries, model.precisions_cholesky_)
        - np.einsum("kd,kde->ke", model.means_, model.precisions_cholesky_)[:, None]
    )
    nearest = np.sqrt(np.min(np.sum(whitened**2, axis=2), axis=0))
    return nearest < MAHALANOBIS_BOUNDARY


def fit_svr(cloud, width, seed, n_train=SVR_TRAIN):
    rng = np.random.default_rng(seed)
    low, high, _ = grown_box(cloud)
    positions = rng.uniform(low, high, (n_train, cloud.shape[1]))
    distances = cKDTree(cloud).query(positions)[0]
    svr = SVR(
        kernel="rbf",
        gamma=1.0 / (2.0 * (SVR_LENGTH * width) ** 2),
        C=0.1 * width,
        epsilon=TAU * width / 4.0,
    )
    return svr.fit(positions, distances), TAU * width


def collision_svr(model, queries):
    svr, threshold = model
    return svr.predict(queries) < threshold


def fit_exact(cloud, width, seed):
    return cKDTree(cloud), TAU * width


def collision_exact(model, queries):
    tree, threshold = model
    return tree.query(queries)[0] < threshold


METHODS = {
    "ours (G-K, λ=2)": (fit_ours, collision_ours),
    "GMM (full, Mahalanobis 3)": (fit_gmm, collision_gmm),
    "SVR (RBF, distance)": (fit_svr, collision_svr),
    "exact (kd-tree, τ)": (fit_exact, collision_exact),
}


def centres_of(model):
    """Cluster centres or Gaussian means of a fitted model, else None."""
    if isinstance(model, EnvironmentClassifier):
        return model.cluster_centers_
    if isinstance(model, GaussianMixture):
        return model.means_
    return None


# ---------------------------------------------------------------------------
# Sections
# ---------------------------------------------------------------------------


def quality(collision, truth):
    """Fractions of near positions called collision, of far ones called free."""
    near = float(collision[truth <= NEAR].mean())
    far = float(1.0 - collision[truth >= FAR].mean())
    farther = float(1.0 - collision[truth >= 2 * FAR].mean())
    return near, far, farther


def evaluate_cloud(clean, args, rng):
    """Rows (outliers, method) of one cloud's table."""
    low, high, width = grown_box(clean)
    n_query = 5000 if args.quick else N_QUERY
    queries = rng.uniform(low, high, (n_query, clean.shape[1]))
    timing_queries = queries[:N_TIMING]
    tree = cKDTree(clean)
    truth = tree.query(queries)[0] / width
    repeat = 1 if args.quick else 3
    rows = []
    for label, fraction in (("clean", 0.0), ("10 % outliers", OUTLIER_FRACTION)):
        cloud = with_outliers(clean, fraction, rng) if fraction else clean
        tl_ours = None
        for method, (fit, collision) in METHODS.items():
            if fit is fit_svr and args.quick:
                fit = _quick_svr
            timing = time_callable(
                lambda fit=fit, cloud=cloud: fit(cloud, width, args.seed),
                repeat=repeat,
                min_time=0.0,
                warmup=0,
            )
            model = fit(cloud, width, args.seed)
            classify = time_callable(
                lambda c=collision, m=model: c(m, timing_queries),
                repeat=1 if args.quick else 7,
            )
            near_collision, far_free, farther_free = quality(
                collision(model, queries), truth
            )
            centres = centres_of(model)
            in_free_space = (
                np.nan
                if centres is None
                else float(np.mean(tree.query(centres)[0] >= FAR * width))
            )
            tl_ours = timing.median if tl_ours is None else tl_ours
            rows.append(
                {
                    "cloud": label,
                    "method": method,
                    "N_P": len(cloud),
                    "Tl [s]": timing.median,
                    "Tl / ours": timing.median / tl_ours,
                    "classify 10k [ms]": 1e3 * classify.median,
                    "near → collision": near_collision,
                    "far → free": far_free,
                    "far (0.2 W) → free": farther_free,
                    "centres in free space": in_free_space,
                }
            )
    return rows


def summary_rows(name, table):
    """Targets of the brief for one cloud, from its table."""
    frame = table.set_index(["cloud", "method"])
    ours = "ours (G-K, λ=2)"
    row = {"cloud": name}
    row["Tl ours / GMM (clean)"] = (
        frame.loc[("clean", ours), "Tl [s]"]
        / frame.loc[("clean", "GMM (full, Mahalanobis 3)"), "Tl [s]"]
    )
    row["Tl ours / SVR (clean)"] = (
        frame.loc[("clean", ours), "Tl [s]"]
        / frame.loc[("clean", "SVR (RBF, distance)"), "Tl [s]"]
    )
    row["ours classify 10k [ms]"] = frame.loc[("clean", ours), "classify 10k [ms]"]
    for method, short in zip(METHODS, ("ours", "GMM", "SVR", "exact"), strict=True):
        drop = (
            frame.loc[("clean", method), "far → free"]
            - frame.loc[("10 % outliers", method), "far → free"]
        )
        row[f"far-free drop {short} [pp]"] = 100.0 * drop
    return row


def classification_section(args, writer):
    """Learning time and quality of the four methods on every cloud."""
    rng = np.random.default_rng(args.seed)
    clouds, data_note = clean_clouds(args)
    # Untimed warm-up of every method: imports and first-call caches.
    warm = make_point_cloud("c", 500, random_state=0)
    for fit, collision in METHODS.values():
        fit = _quick_svr if fit is fit_svr else fit
        collision(fit(warm, 2.0, 0), warm[:10])
    summary = []
    for name, clean in progress(clouds, "clouds"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # convergence warnings of any method
            table = pd.DataFrame(evaluate_cloud(clean, args, rng))
        writer.add_table(
            table.set_index(["cloud", "method"]), heading=name, float_format="{:.3g}"
        )
        summary.append(summary_rows(name, table))
    writer.add_table(
        pd.DataFrame(summary).set_index("cloud"),
        heading="Summary against the targets",
        notes=(
            "Targets: Tl ours / GMM <= 0.3 and ours / SVR <= 0.05 on ~11 000 "
            "points; classifying 10 000 positions <= 10 ms; with 10 % outliers, our "
            "far-free fraction within 2 percentage points of the clean cloud's "
            "while GMM's and SVR's degrade. `far-free drop` is the clean minus "
            f"the noisy far-free fraction, in points. {data_note}"
        ),
        float_format="{:.3g}",
    )
    writer.add_table(
        PAPER_TABLE.assign(
            **{
                "ours / GMM": PAPER_TABLE["Tl ours [s]"] / PAPER_TABLE["Tl GMM [s]"],
                "ours / SVR": PAPER_TABLE["Tl ours [s]"] / PAPER_TABLE["Tl SVR [s]"],
            }
        ),
        heading="Table VIII of the paper (its 2-D clouds, its machine)",
        notes="For reference: the paper's clouds are not available.",
        float_format="{:.3g}",
    )


def subsample_section(args, writer):
    """Quality and time against max_samples; fits of very large clouds."""
    rng = np.random.default_rng(args.seed)
    n_points = 3000 if args.quick else 50000
    sizes = (1000, None) if args.quick else (1000, 2000, "auto", 10000, 20000, None)
    seeds = range(1) if args.quick else range(args.seed, args.seed + 2)
    shapes = ("c",) if args.quick else ("c", "torus", "cup")
    rows = []
    for shape in progress(shapes, "subsample"):
        clean = make_point_cloud(shape, n_points, random_state=args.seed)
        cloud = with_outliers(clean, OUTLIER_FRACTION, rng)
        low, high, width = grown_box(clean)
        queries = rng.uniform(low, high, (N_QUERY // 2, clean.shape[1]))
        truth = cKDTree(clean).query(queries)[0] / width
        for size in sizes:
            times, scores = [], []
            for seed in seeds:
                env = EnvironmentClassifier(
                    N_CLUSTERS, gain=GAIN, max_samples=size, random_state=seed
                )
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    times.append(
                        time_callable(
                            lambda env=env, cloud=cloud: env.fit(cloud),
                            repeat=1,
                            min_time=0.0,
                            warmup=0,
                        ).median
                    )
                scores.append(quality(collision_ours(env, queries), truth))
            scores = np.array(scores)
            rows.append(
                {
                    "cloud": f"{shape}, {n_points} points, 10 % outliers",
                    "max_samples": "whole cloud" if size is None else str(size),
                    "points clustered": env.max_samples_,
                    "Tl [s] (median)": float(np.median(times)),
                    "near → collision": scores[:, 0].mean(),
                    "far → free": scores[:, 1].mean(),
                    "far → free (std over seeds)": scores[:, 1].std(),
                }
            )
    writer.add_table(
        pd.DataFrame(rows).set_index(["cloud", "max_samples"]),
        heading="Subsample size of the clustering (max_samples)",
        notes=(
            f"Mean over {len(seeds)} seeds. `auto` is 250 points per cluster "
            f"({250 * N_CLUSTERS} here)."
        ),
        float_format="{:.3g}",
    )
    large = []
    for n_large in (10**4, 10**5) if args.quick else (10**5, 10**6):
        cloud = with_outliers(
            make_point_cloud("bunny_like", n_large, random_state=args.seed),
            OUTLIER_FRACTION,
            rng,
        )
        env = EnvironmentClassifier(N_CLUSTERS, gain=GAIN, random_state=args.seed)
        fit_time = time_callable(
            lambda env=env, cloud=cloud: env.fit(cloud),
            repeat=1,
            min_time=0.0,
            warmup=0,
        ).median
        score_time = time_callable(
            lambda env=env, cloud=cloud: env.score_samples(cloud),
            repeat=1,
            min_time=0.0,
            warmup=0,
        ).median
        large.append(
            {
                "N_P": n_large,
                "points clustered": env.max_samples_,
                "Tl [s]": fit_time,
                "Γ of the whole cloud [s]": score_time,
            }
        )
    writer.add_table(
        pd.DataFrame(large).set_index("N_P"),
        heading="Large clouds (bunny_like, 3-D, 10 % outliers)",
        notes="Default max_samples; η² and Γ over the whole cloud in chunks.",
        float_format="{:.3g}",
    )


SECTIONS = {
    "classification": classification_section,
    "subsample": subsample_section,
    "fmpec": fmpec_section,
}

NOTES = f"""\
Methods: ours = `EnvironmentClassifier({N_CLUSTERS}, gain={GAIN})` (defaults
otherwise: `max_samples="auto"` = 250 points per cluster, `max_condition=100`,
`tol=1e-3`); GMM = `sklearn.mixture.GaussianMixture({N_CLUSTERS}, "full")`
(defaults), collision where the smallest Mahalanobis distance to a mean is below
{MAHALANOBIS_BOUNDARY:g}; SVR = `sklearn.svm.SVR` with an RBF kernel of length scale
{SVR_LENGTH:g} W (`gamma = 1 / (2 (0.1 W)^2)`), `C = 0.1 W`, `epsilon = τ / 4`, fitted
on {SVR_TRAIN} positions ({SVR_TRAIN_QUICK} in quick mode) uniform in the grown box
with their distance to the nearest cloud point as target (the kd-tree and the
distances are part of its Tl), collision where the predicted distance is below
τ = {TAU:g} W; exact = `cKDTree` of the cloud,
collision closer than τ to a cloud point (Tl = building the tree). W is the largest
width of the clean cloud's bounding box; query positions are uniform in that box
grown by 0.25 W on every side. Quality is measured against the clean cloud:
`near → collision` is the fraction of positions within {NEAR:g} W of it classified
as collision, `far → free` the fraction of positions farther than {FAR:g} W classified
as free (`far (0.2 W) → free` beyond {2 * FAR:g} W); `centres in free space` is the
fraction of cluster centres (Gaussian means) farther than {FAR:g} W from the clean
cloud. Outliers: {OUTLIER_FRACTION:.0%} of the points replaced by points uniform in
the grown box. Tl is the median over 3 fits (1 in quick mode); classification times
are medians over 7 runs. The machine is shared with other processes, so every
method runs with one BLAS/OpenMP thread (`--threads`): with two, the small matrix
products of all methods were two to five times slower and erratic. Times are
comparable within a run, as ratios."""


def _quick_svr(cloud, width, seed):
    return fit_svr(cloud, width, seed, n_train=SVR_TRAIN_QUICK)


def add_arguments(parser):
    parser.add_argument(
        "--sections",
        nargs="+",
        choices=list(SECTIONS),
        default=list(SECTIONS),
        help="sections to run (default: all); the results file holds only those",
    )
    parser.add_argument(
        "--threads",
        type=int,
        default=1,
        help="BLAS and OpenMP threads of every method (default 1; 0: no limit)",
    )


def main(args):
    threads = "no limit" if args.threads == 0 else args.threads
    writer = ResultsWriter.from_args(
        args,
        "bench_environment",
        "Table VIII: environment classification (learning time, quality)",
        notes=NOTES + f"\n\nBLAS and OpenMP threads of every method: {threads}.",
    )
    limit = nullcontext() if args.threads == 0 else threadpool_limits(args.threads)
    with limit:
        for name in args.sections:
            SECTIONS[name](args, writer)
    # The FMPEC section writes its own file: this one only holds the others.
    if set(args.sections) - {"fmpec"}:
        writer.write()


if __name__ == "__main__":
    run_main(main, add_arguments=add_arguments)
