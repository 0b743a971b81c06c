"""Demonstration data and point clouds: embedded generators and file loaders.

The generators (:func:`make_letter_demos`, :func:`make_retimed_demos`,
:func:`make_point_cloud`) are the package's own data and need no download; the
loaders read users' files in the PbDlib/LASA MAT-file, CSV and point-cloud (text,
ASCII PCD) formats.
"""

from ._letters import LETTERS, make_letter_demos
from ._loaders import load_demonstrations, load_point_cloud
from ._point_clouds import POINT_CLOUD_SHAPES, make_point_cloud
from ._retimed import make_retimed_demos

__all__ = [
    "LETTERS",
    "POINT_CLOUD_SHAPES",
    "load_demonstrations",
    "load_point_cloud",
    "make_letter_demos",
    "make_point_cloud",
    "make_retimed_demos",
]
