"""Demonstration data and point clouds: embedded generators and file loaders.

The generators (:func:`make_letter_demos`, :func:`make_retimed_demos`,
:func:`make_pose_demos`, :func:`make_point_cloud`) are the package's own data and
need no download; the loaders read users' files in the PbDlib/LASA MAT-file, CSV,
pose-table and point-cloud (text, ASCII PCD) formats.
"""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._letters": ["LETTERS", "make_letter_demos"],
        "._loaders": ["data_dir", "load_demonstrations", "load_point_cloud"],
        "._point_clouds": ["POINT_CLOUD_SHAPES", "make_point_cloud"],
        "._poses": ["POSE_COLUMNS", "load_pose_table", "make_pose_demos"],
        "._retimed": ["make_retimed_demos"],
    },
)
