"""Synthetic 2-D and 3-D point clouds for environment classification.

The 2-D shapes are filled regions (points uniform over their area), as a planar
occupancy map would give. The 3-D shapes are surfaces (points uniform over their
area), as a depth camera or laser scanner would give. Every shape fits in about
[-1, 1]^d. Non-convex shapes ("c", "u", "ring", "torus", "cup", "bunny_like") are
the cases where a single convex hull or ellipsoid would misclassify free space; the
"wall" is a flat patch whose covariance is singular along its normal.
"""

from numbers import Integral, Real

import numpy as np
from sklearn.utils import check_random_state

from ..utils import Interval, validate_params


def _split_counts(n_points, areas, rng):
    """Split ``n_points`` among parts in proportion to their areas (multinomial)."""
    areas = np.asarray(areas, dtype=float)
    return rng.multinomial(n_points, areas / areas.sum())


def _annular_sector(n_points, r_in, r_out, angle_from, angle_to, rng):
    """Points uniform over an annular sector (a filled disk when r_in = 0).

    Parameters
    ----------
    n_points : int
        Number of points.
    r_in, r_out : float
        Inner and outer radius.
    angle_from, angle_to : float
        Angular range in radians, counter-clockwise from the x axis.
    rng : numpy.random.RandomState
        Random generator.

    Returns
    -------
    points : ndarray of shape (n_points, 2)
    """
    # The area element is r dr dθ, so r² (not r) is uniform.
    radius = np.sqrt(rng.uniform(r_in**2, r_out**2, n_points))
    angle = rng.uniform(angle_from, angle_to, n_points)
    return radius[:, np.newaxis] * np.column_stack([np.cos(angle), np.sin(angle)])


def _rectangles(n_points, lows, highs, rng):
    """Points uniform over a union of disjoint axis-aligned boxes.

    Parameters
    ----------
    n_points : int
        Number of points.
    lows, highs : array-like of shape (n_boxes, n_dims)
        Lower and upper corners of the boxes.
    rng : numpy.random.RandomState
        Random generator.

    Returns
    -------
    points : ndarray of shape (n_points, n_dims)
    """
    lows, highs = np.asarray(lows, dtype=float), np.asarray(highs, dtype=float)
    areas = np.prod(highs - lows, axis=1)
    box = rng.choice(len(lows), size=n_points, p=areas / areas.sum())
    return rng.uniform(lows[box], highs[box])


def _sample_c(n_points, rng):
    """Thick C: an annular sector of radii 0.55..1, open towards +x."""
    return _annular_sector(n_points, 0.55, 1.0, np.pi / 4, 7 * np.pi / 4, rng)


def _sample_u(n_points, rng):
    """Thick U: two vertical legs on a half annulus, open towards +y."""
    legs_lows, legs_highs = [[-1.0, 0.0], [0.5, 0.0]], [[-0.5, 1.0], [1.0, 1.0]]
    leg_area, bowl_area = 0.5, np.pi * (1.0 - 0.25) / 2
    n_legs, n_bowl = _split_counts(n_points, [2 * leg_area, bowl_area], rng)
    legs = _rectangles(n_legs, legs_lows, legs_highs, rng)
    bowl = _annular_sector(n_bowl, 0.5, 1.0, np.pi, 2 * np.pi, rng)
    return np.vstack([legs, bowl])


def _sample_ring(n_points, rng):
    """Annulus of radii 0.7..1."""
    return _annular_sector(n_points, 0.7, 1.0, 0.0, 2 * np.pi, rng)


def _sample_disk(n_points, rng):
    """Unit disk."""
    return _annular_sector(n_points, 0.0, 1.0, 0.0, 2 * np.pi, rng)


def _sample_box2d(n_points, rng):
    """Square [-1, 1]^2."""
    return rng.uniform(-1.0, 1.0, (n_points, 2))


def _unit_vectors(n_points, rng):
    """Directions uniform on the unit sphere, ndarray of shape (n_points, 3)."""
    normal = rng.standard_normal((n_points, 3))
    return normal / np.linalg.norm(normal, axis=1, keepdims=True)


def _sample_sphere(n_points, rng):
    """Surface of the unit sphere."""
    return _unit_vectors(n_points, rng)


def _sample_box(n_points, rng):
    """Surface of the cube [-1, 1]^3 (six faces of equal area)."""
    points = rng.uniform(-1.0, 1.0, (n_points, 3))
    face = rng.randint(6, size=n_points)
    # Face k pins coordinate k % 3 to -1 (k < 3) or +1 (k >= 3).
    points[np.arange(n_points), face % 3] = np.where(face < 3, -1.0, 1.0)
    return points


def _sample_wall(n_points, rng):
    """Planar patch y = 0, x and z in [-1, 1] (zero thickness, normal along y)."""
    patch = rng.uniform(-1.0, 1.0, (n_points, 2))
    return np.column_stack([patch[:, 0], np.zeros(n_points), patch[:, 1]])


def _sample_cup(n_points, rng):
    """Open cup: the side of a cylinder of radius 0.7, z in [-1, 1], and its bottom."""
    radius, height = 0.7, 2.0
    n_side, n_bottom = _split_counts(
        n_points, [2 * np.pi * radius * height, np.pi * radius**2], rng
    )
    angle = rng.uniform(0.0, 2 * np.pi, n_side)
    side = np.column_stack(
        [
            radius * np.cos(angle),
            radius * np.sin(angle),
            rng.uniform(-1.0, 1.0, n_side),
        ]
    )
    bottom = _annular_sector(n_bottom, 0.0, radius, 0.0, 2 * np.pi, rng)
    bottom = np.column_stack([bottom, np.full(n_bottom, -1.0)])
    return np.vstack([side, bottom])


def _sample_torus(n_points, rng):
    """Surface of a torus with tube centre radius 0.7 and tube radius 0.3."""
    major, minor = 0.7, 0.3
    # The area element is proportional to (major + minor cos v): accept the tube
    # angle v with that probability, in vectorised batches.
    kept = np.empty(0)
    while kept.size < n_points:
        v = rng.uniform(0.0, 2 * np.pi, 2 * n_points)
        accept = rng.uniform(0.0, major + minor, v.size) < major + minor * np.cos(v)
        kept = np.concatenate([kept, v[accept]])
    v = kept[:n_points]
    u = rng.uniform(0.0, 2 * np.pi, n_points)
    ring = major + minor * np.cos(v)
    return np.column_stack([ring * np.cos(u), ring * np.sin(u), minor * np.sin(v)])


def _rotation_y(angle):
    """Rotation matrix about the y axis, ndarray of shape (3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


# Body, head, two ears and a tail of a sitting rabbit, facing +x, as ellipsoids
# (centre, semi-axes, rotation about y). Units are rescaled to [-1, 1] below.
_BUNNY_PARTS = (
    ((-0.15, 0.0, -0.35), (0.75, 0.55, 0.5), 0.0),
    ((0.55, 0.0, 0.15), (0.35, 0.3, 0.3), 0.0),
    ((0.4, 0.13, 0.65), (0.09, 0.06, 0.38), -0.35),
    ((0.4, -0.13, 0.65), (0.09, 0.06, 0.38), -0.35),
    ((-0.9, 0.0, -0.3), (0.13, 0.13, 0.13), 0.0),
)


def _ellipsoid_area(axes):
    """Surface area of an ellipsoid (Knud Thomsen's approximation, < 1.1 % error)."""
    p = 1.6075
    a, b, c = np.asarray(axes) ** p
    return 4 * np.pi * ((a * b + a * c + b * c) / 3) ** (1 / p)


def _ellipsoid_surface(n_points, centre, axes, rotation, rng):
    """Points uniform over an ellipsoid's surface.

    Parameters
    ----------
    n_points : int
        Number of points.
    centre : array-like of shape (3,)
        Centre of the ellipsoid.
    axes : array-like of shape (3,)
        Semi-axes before rotation.
    rotation : ndarray of shape (3, 3)
        Rotation applied to the axis-aligned ellipsoid.
    rng : numpy.random.RandomState
        Random generator.

    Returns
    -------
    points : ndarray of shape (n_points, 3)
    """
    axes = np.asarray(axes, dtype=float)
    # Stretching the unit sphere by `axes` scales its area element by
    # |u / axes| * prod(axes): keep sphere points with probability ∝ |u / axes|.
    kept = np.empty((0, 3))
    while len(kept) < n_points:
        u = _unit_vectors(2 * n_points, rng)
        weight = np.linalg.norm(u / axes, axis=1) * axes.min()
        kept = np.vstack([kept, u[rng.uniform(size=len(u)) < weight]])
    return (kept[:n_points] * axes) @ rotation.T + np.asarray(centre)


def _inside_ellipsoid(points, centre, axes, rotation):
    """Boolean mask of points strictly inside an ellipsoid."""
    local = (points - np.asarray(centre)) @ rotation / np.asarray(axes)
    return np.einsum("ij,ij->i", local, local) < 1.0


def _bunny_half_extent():
    """Half-widths and centre of the axis-aligned bounding box of the bunny parts."""
    lows, highs = [], []
    for centre, axes, angle in _BUNNY_PARTS:
        # Half-extent of a rotated ellipsoid along each axis: |R diag(axes)| row norms.
        reach = np.linalg.norm(_rotation_y(angle) * np.asarray(axes), axis=1)
        lows.append(np.asarray(centre) - reach)
        highs.append(np.asarray(centre) + reach)
    low, high = np.min(lows, axis=0), np.max(highs, axis=0)
    return (high - low) / 2, (high + low) / 2


def _sample_bunny_like(n_points, rng):
    """Surface of the union of the rabbit's ellipsoids, scaled to [-1, 1]."""
    parts = [(c, a, _rotation_y(t)) for c, a, t in _BUNNY_PARTS]
    counts = _split_counts(n_points, [_ellipsoid_area(a) for _, a, _ in parts], rng)
    kept = np.empty((0, 3))
    # Each part's surface inside another part is hidden: drop it and draw again
    # (the parts keep their area proportions, so the union stays uniform).
    while len(kept) < n_points:
        batch = []
        for i, (centre, axes, rotation) in enumerate(parts):
            points = _ellipsoid_surface(2 * counts[i] + 1, centre, axes, rotation, rng)
            hidden = np.zeros(len(points), dtype=bool)
            for j, other in enumerate(parts):
                if j != i:
                    hidden |= _inside_ellipsoid(points, *other)
            batch.append(points[~hidden])
        batch = np.vstack(batch)
        kept = np.vstack([kept, batch[rng.permutation(len(batch))]])
    half, centre = _bunny_half_extent()
    return (kept[:n_points] - centre) / half.max()


# name: (dimension, sampler, lower corner, upper corner of the nominal bounding box)
_SHAPES = {
    "c": (2, _sample_c, (-1.0, -1.0), (np.sqrt(0.5), 1.0)),
    "u": (2, _sample_u, (-1.0, -1.0), (1.0, 1.0)),
    "ring": (2, _sample_ring, (-1.0, -1.0), (1.0, 1.0)),
    "disk": (2, _sample_disk, (-1.0, -1.0), (1.0, 1.0)),
    "box2d": (2, _sample_box2d, (-1.0, -1.0), (1.0, 1.0)),
    "sphere": (3, _sample_sphere, (-1.0, -1.0, -1.0), (1.0, 1.0, 1.0)),
    "box": (3, _sample_box, (-1.0, -1.0, -1.0), (1.0, 1.0, 1.0)),
    "wall": (3, _sample_wall, (-1.0, 0.0, -1.0), (1.0, 0.0, 1.0)),
    "cup": (3, _sample_cup, (-0.7, -0.7, -1.0), (0.7, 0.7, 1.0)),
    "torus": (3, _sample_torus, (-1.0, -1.0, -0.3), (1.0, 1.0, 0.3)),
    "bunny_like": (3, _sample_bunny_like, None, None),
}

POINT_CLOUD_SHAPES = {name: spec[0] for name, spec in _SHAPES.items()}


def _bounding_box(shape):
    """Nominal bounding box of a shape, as (lower, upper) ndarrays of shape (d,)."""
    _, _, low, high = _SHAPES[shape]
    if low is None:
        half, centre = _bunny_half_extent()
        half = half / half.max()
        return -half, half
    return np.asarray(low), np.asarray(high)


def _outlier_box(low, high):
    """Bounding box grown on every side by 25 % of its largest width.

    The box is 50 % larger along its longest side; a flat shape (the wall) gets
    the same margin along its normal, so its outliers leave the plane.
    """
    margin = 0.25 * np.max(high - low)
    return low - margin, high + margin


@validate_params(
    {
        "shape": [str],
        "n_points": [Interval(Integral, 1, None, closed="left")],
        "outlier_fraction": [Interval(Real, 0, 1, closed="left")],
        "noise": [Interval(Real, 0, None, closed="left")],
        "random_state": ["random_state"],
        "return_inlier_mask": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def make_point_cloud(
    shape,
    n_points=2000,
    *,
    outlier_fraction=0.0,
    noise=0.0,
    random_state=None,
    return_inlier_mask=False,
):
    """Generate a synthetic 2-D or 3-D point cloud of a named shape.

    2-D shapes are filled regions, sampled uniformly over their area:

    - ``"c"``: thick C, an annular sector (radii 0.55 to 1) open towards +x.
    - ``"u"``: thick U, two legs of width 0.5 on a half annulus, open towards +y.
    - ``"ring"``: annulus of radii 0.7 to 1.
    - ``"disk"``: unit disk (convex).
    - ``"box2d"``: square [-1, 1]^2 (convex).

    3-D shapes are surfaces, sampled uniformly over their area:

    - ``"sphere"``: unit sphere (convex).
    - ``"box"``: the six faces of the cube [-1, 1]^3 (convex).
    - ``"wall"``: planar patch y = 0, x and z in [-1, 1]; zero thickness, so its
      covariance is singular along the normal (the planar-degenerate case).
    - ``"cup"``: open cup, the side of a cylinder of radius 0.7 (z in [-1, 1])
      with its bottom disk at z = -1 (non-convex).
    - ``"torus"``: torus of tube-centre radius 0.7 and tube radius 0.3.
    - ``"bunny_like"``: sitting rabbit (body, head, two ears, tail) made of
      ellipsoids, the surface of their union, facing +x.

    Parameters
    ----------
    shape : str
        Shape name, a key of :data:`POINT_CLOUD_SHAPES`.
    n_points : int, default=2000
        Total number of points, outliers included.
    outlier_fraction : float, default=0.0
        Fraction in [0, 1) of the points replaced by outliers, uniform in the
        shape's bounding box grown on every side by 25 % of its largest width (50 %
        larger along the longest side; the flat wall gets the same margin along its
        normal). ``round(outlier_fraction * n_points)`` points are replaced, at
        random positions in the output.
    noise : float, default=0.0
        Standard deviation of the Gaussian jitter added to the shape points (not to
        the outliers).
    random_state : int, RandomState instance or None, default=None
        Seed or generator; an int gives reproducible output.
    return_inlier_mask : bool, default=False
        If True, also return the mask of the shape points.

    Returns
    -------
    points : ndarray of shape (n_points, n_dims)
        The cloud; ``n_dims`` is ``POINT_CLOUD_SHAPES[shape]``.
    inlier_mask : ndarray of shape (n_points,)
        Only if ``return_inlier_mask=True``: True for shape points, False for
        outliers.

    Raises
    ------
    ValueError
        If ``shape`` is not a known shape name.

    See Also
    --------
    load_point_cloud : Read point clouds from files.

    Examples
    --------
    >>> from t2fmp_sklearn.datasets import make_point_cloud
    >>> points, inliers = make_point_cloud(
    ...     "torus", 500, outlier_fraction=0.1, random_state=0,
    ...     return_inlier_mask=True)
    >>> points.shape, int((~inliers).sum())
    ((500, 3), 50)
    """
    if shape not in _SHAPES:
        raise ValueError(
            f"Unknown shape {shape!r}; available shapes: "
            f"{', '.join(f'{k} ({d}-D)' for k, d in POINT_CLOUD_SHAPES.items())}."
        )
    rng = check_random_state(random_state)
    dim, sampler, _, _ = _SHAPES[shape]
    # Samplers that combine parts return them part by part: shuffle the order.
    points = sampler(n_points, rng)[rng.permutation(n_points)]
    points = points + noise * rng.standard_normal((n_points, dim))

    n_outliers = int(round(outlier_fraction * n_points))
    inlier_mask = np.ones(n_points, dtype=bool)
    outliers = rng.choice(n_points, size=n_outliers, replace=False)
    inlier_mask[outliers] = False
    low, high = _outlier_box(*_bounding_box(shape))
    points[outliers] = rng.uniform(low, high, (n_outliers, dim))
    if return_inlier_mask:
        return points, inlier_mask
    return points
