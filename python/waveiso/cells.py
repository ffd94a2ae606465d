"""Cells of the tensor-product B-spline in numpy: which cell holds a point, and its coefficients.

The conventions are those of DESIGN §1 and of the C++ core (``evaluate`` uses the same rules):
per axis, for odd degree d the cell of x is [i, i+1] with i = floor(x); for even d it is
[i - 1/2, i + 1/2] with i = floor(x + 1/2). The cell reads coefficients i - d//2 ... i - d//2 + d,
clamped to [0, n-1], and its local coordinate is u = x - i (+ 1/2 for even d), in [0, 1]. For odd
d a point on the upper face of the box, x = n-1, belongs to the last cell [n-2, n-1] at u = 1.

Cell indices are (n, 3) integer arrays of (i, j, k) along (x, y, z); coefficient blocks are
(n, d+1, d+1, d+1) arrays indexed [cell, x, y, z], what ``compose`` and ``solve_cells`` take.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cell_shift", "cells_containing", "gather", "locate", "to_index_space"]


def _check_degree(degree: int) -> None:
    if degree not in (1, 2, 3):
        raise ValueError(f"degree: expected 1, 2 or 3, got {degree!r}")


def cell_shift(degree: int) -> float:
    """Offset of the local coordinate: u = x - i + cell_shift(degree) (1/2 for even degrees)."""
    _check_degree(degree)
    return 0.5 if degree % 2 == 0 else 0.0


def locate(points: np.ndarray, shape: tuple[int, int, int], degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Cell index (n, 3) and local coordinates u (n, 3) of index-space points (x, y, z).

    ``shape`` is the volume's (nz, ny, nx); points must lie in the box [0, n-1] per axis.
    """
    _check_degree(degree)
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points: expected shape (n, 3), got {points.shape}")
    extent = np.array(shape[::-1], dtype=np.int64)  # (nx, ny, nz)
    if not np.all((points >= 0) & (points <= extent - 1)):
        raise ValueError(f"points: expected (x, y, z) inside the index box [0, n-1] for n = {tuple(extent)}")
    shift = cell_shift(degree)
    index = np.floor(points + shift).astype(np.int64)
    if degree % 2 == 1:
        index = np.minimum(index, np.maximum(extent - 2, 0))
    return index, points - index + shift


def to_index_space(index: np.ndarray, u: np.ndarray, degree: int) -> np.ndarray:
    """Index-space points (x, y, z) of local coordinates u in the cells ``index``."""
    return np.asarray(index, dtype=np.float64) - cell_shift(degree) + np.asarray(u, dtype=np.float64)


def gather(volume: np.ndarray, index: np.ndarray, degree: int) -> np.ndarray:
    """The (d+1)^3 B-spline coefficients of each cell, shape (n, d+1, d+1, d+1), [cell, x, y, z].

    ``volume`` has shape (nz, ny, nx); coefficient indices outside it are clamped to the edge.
    The result has the volume's dtype.
    """
    _check_degree(degree)
    volume = np.asarray(volume)
    if volume.ndim != 3:
        raise ValueError(f"volume: expected shape (nz, ny, nx), got {volume.shape}")
    index = np.asarray(index, dtype=np.int64)
    if index.ndim != 2 or index.shape[1] != 3:
        raise ValueError(f"index: expected shape (n, 3), got {index.shape}")
    offsets = np.arange(degree + 1) - degree // 2
    nz, ny, nx = volume.shape
    x = np.clip(index[:, 0, None] + offsets, 0, nx - 1)
    y = np.clip(index[:, 1, None] + offsets, 0, ny - 1)
    z = np.clip(index[:, 2, None] + offsets, 0, nz - 1)
    # Broadcast to [cell, x, y, z]; the volume itself is indexed [z, y, x].
    return volume[z[:, None, None, :], y[:, None, :, None], x[:, :, None, None]]


def cells_containing(volume: np.ndarray, degree: int, iso: float) -> np.ndarray:
    """Indices (m, 3) of the cells that lie wholly inside the volume's box and whose coefficient
    range contains iso: those that empty-space skipping lets through (convex hull property,
    DESIGN §5). Odd degrees have cells [i, i+1], i = 0..n-2; even degrees [i - 1/2, i + 1/2],
    i = 1..n-2 (the outermost half cells stick out of the box)."""
    _check_degree(degree)
    low = 0 if degree % 2 == 1 else 1
    axes = [np.arange(low, n - 1) for n in np.shape(volume)[::-1]]  # x, y, z
    index = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    coefficients = gather(volume, index, degree).reshape(len(index), -1)
    inside = (coefficients.min(axis=1) <= iso) & (iso <= coefficients.max(axis=1))
    return index[inside]
