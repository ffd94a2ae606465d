"""``evaluate``: the B-spline field of a volume and its gradient (the core's, with a one-line
error naming the argument where nanobind cannot convert one, instead of its multi-line list of
supported signatures)."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from waveiso import _core

__all__ = ["evaluate"]


def _conversion_problem(volume: Any, points: Any, degree: Any) -> str:
    """Which argument nanobind refused, and why, in one line."""
    if isinstance(degree, bool) or not isinstance(degree, numbers.Integral) or degree not in (1, 2, 3):
        return f"degree: expected 1, 2 or 3, got {degree!r}"
    for name, value, shape in (("volume", volume, "(nz, ny, nx)"), ("points", points, "(n, 3)")):
        if not isinstance(value, np.ndarray):
            return (f"{name}: expected a float32 or float64 numpy array of shape {shape} for evaluate(), "
                    f"got {type(value).__name__}")
    return "evaluate(): volume and points: expected float32 or float64 numpy arrays"


def evaluate(volume: np.ndarray, points: np.ndarray, degree: int) -> tuple[np.ndarray, np.ndarray]:
    try:
        return _core.evaluate(volume, points, degree)
    except TypeError as e:
        if "incompatible function arguments" not in str(e):  # the core's own one-line errors
            raise
        raise TypeError(_conversion_problem(volume, points, degree)) from None


evaluate.__doc__ = _core.evaluate.__doc__.partition("\n\n")[2]  # the core's, less its signature line
