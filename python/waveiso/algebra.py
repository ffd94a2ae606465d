"""The algebraic core per cell: ``compose`` (a cell's polynomial along a segment in Bernstein
form), ``first_root`` (its first root by one of four root finders) and ``solve_cells`` (both in
one timed loop). The core's functions, with one-line errors for arguments of the wrong type (see
``waveiso._conversion_errors``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from waveiso import _core
from waveiso._conversion_errors import call

__all__ = ["compose", "first_root", "solve_cells"]


def compose(cells: np.ndarray, u0: np.ndarray, u1: np.ndarray, iso: float, degree: int,
            composition: str = "sb2", dtype: Any = "float64") -> np.ndarray:
    return call(_core.compose, cells=cells, u0=u0, u1=u1, iso=iso, degree=degree, composition=composition,
                dtype=dtype)


def first_root(coeffs: np.ndarray, rootfinder: str = "lr81", iterations: int = 5, tolerance: float = 0.0,
               dtype: Any = "float64") -> tuple[np.ndarray, np.ndarray]:
    return call(_core.first_root, coeffs=coeffs, rootfinder=rootfinder, iterations=iterations,
                tolerance=tolerance, dtype=dtype)


def solve_cells(cells: np.ndarray, u0: np.ndarray, u1: np.ndarray, iso: float, degree: int,
                composition: str = "sb2", rootfinder: str = "lr81", iterations: int = 5, tolerance: float = 0.0,
                dtype: Any = "float64") -> tuple[np.ndarray, np.ndarray, float]:
    return call(_core.solve_cells, cells=cells, u0=u0, u1=u1, iso=iso, degree=degree, composition=composition,
                rootfinder=rootfinder, iterations=iterations, tolerance=tolerance, dtype=dtype)


for _function in (compose, first_root, solve_cells):  # the core's docs, less their signature lines
    _function.__doc__ = getattr(_core, _function.__name__).__doc__.partition("\n\n")[2]
del _function
