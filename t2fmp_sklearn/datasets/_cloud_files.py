"""Point-cloud files of other programs: PCD and PLY (extra ``io``).

PCD (the Point Cloud Library's format: ASCII, binary or compressed binary) is read
by ``pypcd4``, PLY (ASCII or binary) by ``plyfile``; both are imported when a file
of their format is read. Such a file comes from elsewhere and is not trusted: both
readers parse numbers only (nothing in a file is run), whatever they raise on a
malformed file becomes a ValueError naming the file, and the coordinates must be
the fields x, y (and z), finite, with at least one point.
"""

import importlib
import io
import struct

import numpy as np

#: The extra that installs the readers.
IO_EXTRA = "io"

#: What a malformed file can make the readers raise (pydantic's validation
#: errors of pypcd4 are ValueErrors).
_PARSE_ERRORS = (
    ValueError,
    KeyError,
    IndexError,
    TypeError,
    RuntimeError,
    EOFError,
    MemoryError,
    struct.error,
)


def _summary(error):
    """The first lines of a reader's message, without links to its documentation."""
    lines = [line.strip() for line in str(error).splitlines()]
    lines = [line for line in lines if line and "://" not in line]
    return "; ".join(lines[:3])


def _reader(module, what):
    """The reader module, or an ImportError that names the ``io`` extra."""
    try:
        return importlib.import_module(module)
    except ImportError as error:
        raise ImportError(
            f"Reading {what} files needs {module}: pip install "
            f"'t2fmp-sklearn[{IO_EXTRA}]'."
        ) from error


def checked_points(points, path):
    """Point coordinates as a finite float64 array, or a ValueError.

    Parameters
    ----------
    points : array-like of shape (n_points, n_dims)
    path : pathlib.Path
        The file, for the messages.

    Returns
    -------
    points : ndarray of shape (n_points, 2) or (n_points, 3)
    """
    try:
        points = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ValueError(
            f"{path}: the coordinates are not numbers ({error})."
        ) from error
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise ValueError(
            f"{path}: points must have 2 or 3 columns (coordinates), got an array "
            f"of shape {points.shape}."
        )
    if points.shape[0] == 0:
        raise ValueError(f"{path}: no points.")
    n_bad = int(np.count_nonzero(~np.isfinite(points).all(axis=1)))
    if n_bad:
        raise ValueError(
            f"{path}: {n_bad} of {points.shape[0]} points have non-finite "
            "coordinates (remove invalid points, such as the NaN of an organised "
            "depth-camera cloud, first)."
        )
    return np.ascontiguousarray(points)


def _axes(names, path, what):
    """The coordinate fields among ``names``: x and y, and z when present."""
    if "x" not in names or "y" not in names:
        raise ValueError(f"{path}: the {what} has no x and y fields; it has {names}.")
    return ["x", "y", "z"] if "z" in names else ["x", "y"]


#: PCD versions before 0.7: their layout is 0.7's without the optional VIEWPOINT
#: line, but pypcd4 accepts the version 0.7 alone.
_OLDER_PCD_VERSIONS = {b".5", b"0.5", b".6", b"0.6"}

#: Lines of a PCD file searched for its VERSION line (the header has at most 11).
_PCD_HEADER_LINES = 12


def _pcd_stream(path):
    """The bytes of a PCD file, its VERSION line stated as 0.7 if older."""
    lines = path.read_bytes().split(b"\n", _PCD_HEADER_LINES)
    for k, line in enumerate(lines[:-1]):
        words = line.split()
        if words[:1] == [b"DATA"]:
            break
        if words[:1] == [b"VERSION"] and words[1:] and words[1] in _OLDER_PCD_VERSIONS:
            lines[k] = b"VERSION 0.7"
            break
    return io.BytesIO(b"\n".join(lines))


def read_pcd(path):
    """The x, y (and z) fields of a PCD file.

    Parameters
    ----------
    path : pathlib.Path
        A PCD file (versions 0.5 to 0.7), ``DATA ascii``, ``binary`` or
        ``binary_compressed``; versions 0.5 and 0.6 are read as 0.7.

    Returns
    -------
    points : ndarray of shape (n_points, 2) or (n_points, 3)
    """
    pypcd4 = _reader("pypcd4", "PCD")
    try:
        cloud = pypcd4.PointCloud.from_fileobj(_pcd_stream(path))
    except _PARSE_ERRORS as error:
        raise ValueError(f"{path}: not a readable PCD file ({_summary(error)}).") from (
            error
        )
    header = cloud.metadata
    lengths = {
        len(header.fields),
        len(header.size),
        len(header.type),
        len(header.count),
    }
    if len(lengths) != 1:
        raise ValueError(
            f"{path}: the PCD header's FIELDS, SIZE, TYPE and COUNT differ in length."
        )
    axes = _axes(list(cloud.fields), path, "PCD header")
    declared, stored = cloud.points, int(np.size(cloud.pc_data))
    if declared != stored:
        raise ValueError(
            f"{path}: the PCD header declares {declared} points, the data holds "
            f"{stored}."
        )
    # One record per point; a file of one ASCII point parses as a 0-d record.
    records = np.atleast_1d(cloud.pc_data)
    return checked_points(np.column_stack([records[a] for a in axes]), path)


def read_ply(path):
    """The x, y (and z) properties of the vertices of a PLY file.

    Parameters
    ----------
    path : pathlib.Path
        A PLY file, ASCII or binary, with a ``vertex`` element.

    Returns
    -------
    points : ndarray of shape (n_points, 2) or (n_points, 3)
    """
    plyfile = _reader("plyfile", "PLY")
    try:
        with open(path, "rb") as stream:
            data = plyfile.PlyData.read(stream, mmap=False)
    except (plyfile.PlyParseError, *_PARSE_ERRORS) as error:
        raise ValueError(f"{path}: not a readable PLY file ({_summary(error)}).") from (
            error
        )
    elements = [element.name for element in data.elements]
    if "vertex" not in elements:
        raise ValueError(f"{path}: no 'vertex' element; the file has {elements}.")
    vertex = data["vertex"]
    axes = _axes([prop.name for prop in vertex.properties], path, "vertex element")
    if any(isinstance(vertex.ply_property(a), plyfile.PlyListProperty) for a in axes):
        raise ValueError(f"{path}: the vertex coordinates are lists, not numbers.")
    return checked_points(
        np.column_stack([np.asarray(vertex[a]).reshape(-1) for a in axes]), path
    )
