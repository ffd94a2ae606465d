"""Synthetic test volumes, generated in numpy (no data files needed)."""

from __future__ import annotations

import numpy as np

__all__ = ["BUCKYBALL_ISO", "MARSCHNER_LOBB_ISO", "buckyball", "marschner_lobb", "truncated_icosahedron"]

# The isovalue at which the Marschner-Lobb signal is usually shown.
MARSCHNER_LOBB_ISO = 0.5
# An isovalue of buckyball() at which the atoms are joined by their bonds into one cage.
BUCKYBALL_ISO = 0.3

_PHI = (1.0 + 5.0 ** 0.5) / 2.0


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


def truncated_icosahedron() -> np.ndarray:
    """The 60 vertices of a truncated icosahedron with edge length 2, centred at the origin: the
    carbon atoms of C60. All cyclic permutations of (0, +-1, +-3 phi), (+-1, +-(2 + phi), +-2 phi)
    and (+-phi, +-2, +-(2 phi + 1)), phi the golden ratio; circumradius sqrt(9 phi + 10) ~ 4.956.
    Returns float64 (60, 3) rows (x, y, z)."""
    points = []
    for base in ((0.0, 1.0, 3.0 * _PHI), (1.0, 2.0 + _PHI, 2.0 * _PHI), (_PHI, 2.0, 2.0 * _PHI + 1.0)):
        for signs in np.ndindex(2, 2, 2):
            p = tuple(b * (-1.0 if s else 1.0) for b, s in zip(base, signs))
            if base[0] == 0.0 and signs[0]:  # -0 is 0
                continue
            for shift in range(3):  # the even (cyclic) permutations
                points.append(np.roll(p, shift))
    return np.array(points)


def buckyball(size: int = 64, sigma: float = 0.55, extent: float = 6.5) -> np.ndarray:
    """A C60 density: one Gaussian exp(-|x - a|^2 / (2 sigma^2)) per carbon atom a (the vertices
    of truncated_icosahedron(), bond length 2), summed, sampled on a size^3 grid over
    [-extent, extent]^3. At BUCKYBALL_ISO the surface is the cage of atoms and bonds. Separable,
    so cheap at any size. Returns float32 of shape (size, size, size), indexed [z, y, x]."""
    if size < 2:
        raise ValueError(f"size: expected at least 2 samples per axis, got {size}")
    t = np.linspace(-extent, extent, size)
    density = np.zeros((size, size, size))
    for x, y, z in truncated_icosahedron():
        gx, gy, gz = (np.exp(-((t - c) ** 2) / (2.0 * sigma * sigma)) for c in (x, y, z))
        density += gz[:, None, None] * gy[None, :, None] * gx[None, None, :]
    return density.astype(np.float32)
