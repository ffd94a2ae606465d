"""Volume files the command line reads: raw (NAME_XxYxZ_DTYPE.raw[.gz], or any raw file with an
explicit shape and dtype) and numpy .npy arrays of shape (nz, ny, nx).

Errors are ValueErrors whose message starts with the file name and names the problem: wrong
size for the shape, truncated or corrupt data, an unsupported dtype.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from waveiso.raw import parse_raw_name, read_raw

__all__ = ["VOLUME_DTYPES", "read_volume"]

# The sample types waveiso.Volume takes.
VOLUME_DTYPES = ("uint8", "uint16", "int16", "float32", "float64")


def _check_dtype(name: str, dtype: np.dtype | str) -> None:
    try:
        kind = np.dtype(dtype)
    except TypeError:
        raise ValueError(f"{name}: unknown dtype {str(dtype)!r} (expected {', '.join(VOLUME_DTYPES)})") from None
    if kind.name not in VOLUME_DTYPES:
        raise ValueError(f"{name}: dtype {kind.name} is not supported (expected {', '.join(VOLUME_DTYPES)})")


def read_volume(path: str | Path, shape: tuple[int, int, int] | None = None,
                dtype: str | None = None) -> np.ndarray:
    """The samples of a volume file as an array of shape (nz, ny, nx).

    ``.npy`` files hold the array itself (no shape or dtype may be given); anything else is read
    as raw little-endian samples, x fastest, whose shape (nz, ny, nx) and dtype come from
    ``shape``/``dtype`` or, where those are missing, from a name like NAME_64x64x32_uint8.raw[.gz].
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file" if not path.exists() else f"{path}: not a regular file")
    if path.suffix.lower() == ".npy":
        if shape is not None or dtype is not None:
            raise ValueError(f"{path.name}: --dims and --dtype are for raw files; "
                             "a .npy file knows its shape and dtype")
        try:
            array = np.load(path, mmap_mode="r", allow_pickle=False)
        except (ValueError, OSError, EOFError) as e:
            raise ValueError(f"{path.name}: not a readable .npy file ({e})") from None
        if not isinstance(array, np.ndarray):
            raise ValueError(f"{path.name}: expected one array, got {type(array).__name__}")
        if array.dtype.byteorder not in ("=", "|"):
            array = array.astype(array.dtype.newbyteorder("="))
        _check_dtype(path.name, array.dtype)
        if array.ndim != 3:
            raise ValueError(f"{path.name}: expected an array of shape (nz, ny, nx), got shape {array.shape}")
        return array
    parsed = parse_raw_name(path.name)
    if (shape is None or dtype is None) and parsed is None:
        missing = " and ".join(option for option, value in (("--dims X Y Z", shape), ("--dtype T", dtype))
                               if value is None)
        raise ValueError(f"{path.name}: the name does not say the volume's size and type "
                         f"(NAME_XxYxZ_DTYPE.raw[.gz], e.g. head_256x256x128_uint16.raw): pass {missing}")
    _check_dtype(path.name, dtype if dtype is not None else parsed[1])
    return read_raw(path, shape, dtype)
