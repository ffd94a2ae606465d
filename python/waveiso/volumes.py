"""Synthetic test volumes, generated in numpy (no data files needed)."""

from __future__ import annotations

import numpy as np

__all__ = ["MARSCHNER_LOBB_ISO", "marschner_lobb"]

# The isovalue at which the Marschner-Lobb signal is usually shown.
MARSCHNER_LOBB_ISO = 0.5


def marschner_lobb(size: int = 41, f_m: float = 6.0, alpha: float = 0.25) -> np.ndarray:
    """The Marschner-Lobb test signal sampled on a size^3 grid over [-1, 1]^3.

    rho(x, y, z) = (1 - sin(pi z / 2) + alpha (1 + cos(2 pi f_m cos(pi r / 2)))) / (2 (1 + alpha)),
    r = sqrt(x^2 + y^2) (Marschner & Lobb, "An evaluation of reconstruction filters for volume
    rendering", Vis 1994). Values lie in [0, 1]; the standard parameters are f_m = 6,
    alpha = 0.25 at 41^3, which is badly undersampled on purpose: reconstruction filters differ
    visibly. Returns float64 of shape (size, size, size), indexed [z, y, x].
    """
    if size < 2:
        raise ValueError(f"size: expected at least 2 samples per axis, got {size}")
    t = np.linspace(-1.0, 1.0, size)
    z, y, x = np.meshgrid(t, t, t, indexing="ij")
    r = np.sqrt(x * x + y * y)
    rho_r = np.cos(2.0 * np.pi * f_m * np.cos(np.pi * r / 2.0))
    return (1.0 - np.sin(np.pi * z / 2.0) + alpha * (1.0 + rho_r)) / (2.0 * (1.0 + alpha))
