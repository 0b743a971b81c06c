"""Reading the NPZ archive of a model file within the sizes its header declares.

A model file is a ZIP archive of ``.npy`` members. :func:`open_archive` reads the
member list from the ZIP central directory and the JSON header (a bounded
member); :func:`read_arrays` then reads exactly the members the header declares,
each refused before it is decompressed if the central directory gives it more
bytes than its declared shape holds, and refused again if its stream holds more.
Every array is read as float64 (or bool) of its declared shape, never cast: a
member of another dtype, shape or layout is refused. Whatever the damage, a
:class:`~t2fmp_sklearn.export.ModelFileError` names the file and the member;
memory stays bounded by the declared sizes.

NumPy alone: this module is imported by the evaluator of a control loop.
"""

import json
import os
import struct
import zipfile
import zlib

import numpy as np

from ._errors import ModelFileError

#: Largest JSON header, in bytes of its ``.npy`` member (UTF-32 text).
MAX_HEADER_BYTES = 1 << 22

#: Largest ``.npy`` preamble (magic, version, dict of dtype and shape) of a member.
MAX_NPY_PREAMBLE = 4096

#: What a damaged archive or member raises inside ``zipfile``, ``zlib`` and
#: ``numpy.lib.format`` (checksum, truncation, a bad preamble, a bad encoding).
DAMAGE = (
    zipfile.BadZipFile,
    zipfile.LargeZipFile,
    EOFError,
    OSError,
    ValueError,
    NotImplementedError,
    RuntimeError,
    zlib.error,
    struct.error,
    UnicodeError,
    OverflowError,
    IndexError,
    KeyError,
    TypeError,
    SyntaxError,
    MemoryError,
)

#: The dtypes a model file's arrays have: float64 (either byte order) and bool.
_FLOAT = (np.dtype("<f8"), np.dtype(">f8"))
_BOOL = np.dtype("|b1")


def file_name(path):
    """How a file is named in errors: its path, or a file object's name."""
    if hasattr(path, "read"):
        return str(getattr(path, "name", "<file object>"))
    return os.fspath(path)


class Archive:
    """The open ZIP archive of a model file: its members and its name.

    Parameters
    ----------
    file : binary file object
    name : str
        The file's name in errors.
    """

    def __init__(self, file, name):
        self.name = name
        try:
            self.zip = zipfile.ZipFile(file)
            infos = self.zip.infolist()
        except DAMAGE as error:
            raise ModelFileError(
                f"{name}: not a model file (not a readable NPZ archive: {error})."
            ) from error
        self.members = {}
        for info in infos:
            if not info.filename.endswith(".npy") or info.filename in self.members:
                raise ModelFileError(
                    f"{name}: the archive holds a member {info.filename!r} that is "
                    "no array of a model file (or twice)."
                )
            self.members[info.filename] = info

    def error(self, key, message):
        """A ModelFileError naming the file and the field ``key``."""
        return ModelFileError(f"{self.name}: field {key!r}: {message}")

    def read(self, key, shape, dtype, max_bytes=None):
        """The member ``key`` as an array of the given shape and dtype.

        Parameters
        ----------
        key : str
            The member's name without ``.npy``.
        shape : tuple of int or None
            The declared shape; None accepts a 0-d array (the header).
        dtype : {"f", "b", "U"}
            float64, bool, or a 0-d unicode string.
        max_bytes : int or None
            For ``"U"``: the largest member accepted.
        """
        info = self.members.get(key + ".npy")
        if info is None:
            raise self.error(key, "missing from the file.")
        if dtype == "U":
            limit = max_bytes
        else:
            limit = int(np.prod(shape, dtype=object)) * 8 ** (dtype == "f")
        if info.file_size > limit + MAX_NPY_PREAMBLE:
            raise self.error(
                key,
                f"its member holds {info.file_size} bytes once uncompressed, more "
                f"than the {limit} bytes of data that the header declares.",
            )
        try:
            with self.zip.open(info) as stream:
                array = self._parse(key, stream, shape, dtype, limit)
        except ModelFileError:
            raise
        except DAMAGE as error:
            message = f"unreadable ({type(error).__name__}: {error})."
            raise self.error(key, message) from error
        return array

    def _parse(self, key, stream, shape, dtype, limit):
        """The array of an open member, its preamble checked before its data."""
        version = np.lib.format.read_magic(stream)
        if version == (1, 0):
            read_header = np.lib.format.read_array_header_1_0
        elif version == (2, 0):
            read_header = np.lib.format.read_array_header_2_0
        else:
            raise self.error(key, f"an .npy version {version} that is not read.")
        found_shape, fortran, found_dtype = read_header(
            stream, max_header_size=MAX_NPY_PREAMBLE
        )
        if dtype == "U":
            ok = found_dtype.kind == "U" and found_shape == ()
        elif dtype == "f":
            ok = found_dtype in _FLOAT
        else:
            ok = found_dtype == _BOOL
        if not ok or found_dtype.fields is not None or found_dtype.hasobject:
            expected = {"U": "a unicode string", "f": "float64", "b": "bool"}[dtype]
            raise self.error(
                key,
                f"has dtype {found_dtype} (shape {found_shape}); expected {expected}.",
            )
        if dtype != "U" and found_shape != tuple(shape):
            raise self.error(
                key,
                f"has shape {found_shape}; expected {tuple(shape)} from the header.",
            )
        n_bytes = found_dtype.itemsize * int(np.prod(found_shape, dtype=object))
        if n_bytes > limit:
            raise self.error(key, f"holds {n_bytes} bytes, more than {limit}.")
        data = stream.read(n_bytes + 1)  # one more: a longer stream is refused
        if len(data) != n_bytes:
            raise self.error(
                key,
                f"its data has {len(data)} bytes{'+' if len(data) > n_bytes else ''}"
                f"; its shape and dtype take {n_bytes}.",
            )
        if dtype == "b" and np.frombuffer(data, np.uint8).max(initial=0) > 1:
            raise self.error(key, "holds bytes that are no booleans.")
        array = np.frombuffer(data, found_dtype).reshape(
            found_shape, order="F" if fortran else "C"
        )
        if dtype == "f":
            return np.ascontiguousarray(array, dtype=np.float64)
        return array.copy()


def read_header(archive):
    """The JSON header of an open archive, as a dict."""
    text = archive.read("header", None, "U", MAX_HEADER_BYTES)
    try:
        header = json.loads(str(text))
    except (ValueError, RecursionError) as error:
        raise archive.error("header", f"not readable JSON ({error}).") from error
    if not isinstance(header, dict):
        raise archive.error("header", f"a JSON {type(header).__name__}, not an object.")
    return header


def unexpected_members(archive, keys):
    """Refuse an archive that holds members beyond ``keys`` (and the header)."""
    extra = sorted(
        name[:-4]
        for name in archive.members
        if name[:-4] not in keys and name != "header.npy"
    )
    if extra:
        raise archive.error(
            extra[0],
            f"the archive holds arrays its header does not declare: {extra}.",
        )
