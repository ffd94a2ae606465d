"""Raw volume files: NAME_XxYxZ_DTYPE.raw, optionally gzipped (.raw.gz).

x changes fastest (C order [z][y][x]) and multi-byte types are little-endian, the layout of the
Open SciVis datasets and of DESIGN §1.
"""

from __future__ import annotations

import gzip
import re
from pathlib import Path

import numpy as np

__all__ = ["read_raw"]

_NAME = re.compile(r"_(\d+)x(\d+)x(\d+)_([a-z]+\d+)\.raw(\.gz)?$")


def read_raw(path: str | Path, shape: tuple[int, int, int] | None = None, dtype: str | None = None) -> np.ndarray:
    """Read a raw volume as an array of shape (nz, ny, nx).

    The size (as X x Y x Z) and dtype (uint8, uint16, int16, float32, ...) come from the file name
    unless ``shape`` (nz, ny, nx) and ``dtype`` are given. The byte count must match exactly.
    """
    path = Path(path)
    match = _NAME.search(path.name)
    if shape is None or dtype is None:
        if match is None:
            raise ValueError(f"{path.name}: expected a name like NAME_64x64x32_uint8.raw[.gz], or pass shape and dtype")
        nx, ny, nz = (int(g) for g in match.group(1, 2, 3))
        shape = shape or (nz, ny, nx)
        dtype = dtype or match.group(4)
    kind = np.dtype(dtype).newbyteorder("<")
    data = gzip.decompress(path.read_bytes()) if path.suffix == ".gz" else path.read_bytes()
    expected = int(np.prod(shape)) * kind.itemsize
    if len(data) != expected:
        raise ValueError(f"{path.name}: expected {expected} bytes for shape {tuple(shape)} {kind.name}, "
                         f"got {len(data)}")
    return np.frombuffer(data, dtype=kind).reshape(shape).astype(kind.newbyteorder("="), copy=False)
