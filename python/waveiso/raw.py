"""Raw volume files: NAME_XxYxZ_DTYPE.raw, optionally gzipped (.raw.gz).

x changes fastest (C order [z][y][x]) and multi-byte types are little-endian unless
``byte_order="big"`` is given, the layout of the Open SciVis datasets and of DESIGN §1.
"""

from __future__ import annotations

import gzip
import math
import re
import zlib
from pathlib import Path

import numpy as np

__all__ = ["parse_raw_name", "read_raw"]

_NAME = re.compile(r"_(\d+)x(\d+)x(\d+)_([a-z]+\d+)\.raw(\.gz)?$", re.IGNORECASE)  # any case, like every extension


def parse_raw_name(name: str) -> tuple[tuple[int, int, int], str] | None:
    """((nz, ny, nx), dtype) from a file name like NAME_64x64x32_uint8.raw[.gz], else None."""
    match = _NAME.search(name)
    if match is None:
        return None
    nx, ny, nz = (int(g) for g in match.group(1, 2, 3))
    return (nz, ny, nx), match.group(4).lower()


_BYTE_ORDERS = {"little": "<", "big": ">"}


def _dtype(name: str, dtype: str | np.dtype, byte_order: str = "little") -> np.dtype:
    try:
        kind = np.dtype(dtype)
    except TypeError:
        raise ValueError(f"{name}: unknown dtype {str(dtype)!r}") from None
    # A type is named in full: numpy's codes mislead here ('u8' is uint64, 'f16' float128),
    # and the byte order is byte_order's.
    if isinstance(dtype, str) and dtype != kind.name:
        raise ValueError(f"{name}: expected a dtype name such as uint8, int16 or float32, got {dtype!r} "
                         f"(numpy reads it as {kind.name})")
    if kind.kind not in "uif" or kind.itemsize > 8:
        raise ValueError(f"{name}: expected an integer or floating-point dtype, got {kind.name}")
    if byte_order not in _BYTE_ORDERS:
        raise ValueError(f"{name}: expected a byte order of little or big, got {byte_order!r}")
    return kind.newbyteorder(_BYTE_ORDERS[byte_order])


def read_raw(path: str | Path, shape: tuple[int, int, int] | None = None, dtype: str | None = None,
             byte_order: str = "little") -> np.ndarray:
    """Read a raw volume as an array of shape (nz, ny, nx).

    The size (as X x Y x Z) and dtype (uint8, uint16, int16, float32, ...) come from the file name
    unless ``shape`` (nz, ny, nx) and ``dtype`` are given; ``byte_order`` is "little" (the
    default) or "big". The byte count must match exactly
    (ValueError otherwise, also for a corrupt or truncated .gz); the file is read only as far
    as that count needs.
    """
    path = Path(path)
    parsed = parse_raw_name(path.name)
    if shape is None or dtype is None:
        if parsed is None:
            raise ValueError(f"{path.name}: expected a name like NAME_64x64x32_uint8.raw[.gz], or pass shape and dtype")
        shape = shape or parsed[0]
        dtype = dtype or parsed[1]
    shape = tuple(int(n) for n in shape)
    if len(shape) != 3 or any(n < 0 for n in shape):
        raise ValueError(f"{path.name}: expected a shape of 3 sizes >= 0 (nz, ny, nx), got {shape}")
    kind = _dtype(path.name, dtype, byte_order)
    expected = math.prod(shape) * kind.itemsize  # Python ints: numpy's int64 wraps for huge names
    if path.suffix.lower() == ".gz":
        try:
            with gzip.open(path, "rb") as f:
                data = f.read(expected + 1)  # one byte more tells a longer file from an exact one
        except (EOFError, zlib.error, gzip.BadGzipFile) as e:
            raise ValueError(f"{path.name}: truncated or corrupt gzip data ({e})") from None
    else:
        size = path.stat().st_size
        if size != expected:
            raise ValueError(f"{path.name}: expected {expected} bytes for shape {shape} {kind.name}, got {size}")
        data = path.read_bytes()
    if len(data) != expected:
        got = f"more than {expected}" if len(data) > expected else str(len(data))
        raise ValueError(f"{path.name}: expected {expected} bytes for shape {shape} {kind.name}, got {got}")
    return np.frombuffer(data, dtype=kind).reshape(shape).astype(kind.newbyteorder("="), copy=False)
