"""Volume files the command line reads, as plain arrays: ``read_volume`` (kept for callers of
the first command line; new code uses ``waveiso.load`` or ``waveiso.formats.read_file``, which
also give the spacing and origin of the file's header).

Errors are ValueErrors whose message starts with the file name and names the problem: wrong
size for the shape, truncated or corrupt data, an unsupported dtype, an unknown extension.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from waveiso.formats import VOLUME_DTYPES, read_file

__all__ = ["VOLUME_DTYPES", "read_volume"]


def read_volume(path: str | Path, shape: tuple[int, int, int] | None = None,
                dtype: str | None = None) -> np.ndarray:
    """The samples of a volume file as an array of shape (nz, ny, nx).

    Any format of waveiso.formats; for raw files the shape (nz, ny, nx) and dtype come from
    ``shape``/``dtype`` or, where those are missing, from a name like NAME_64x64x32_uint8.raw[.gz].
    """
    dims = None if shape is None else tuple(shape)[::-1]
    return read_file(path, dims=dims, dtype=dtype).array
