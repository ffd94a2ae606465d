"""Independent references for the single-surface tests: the ray's polynomial composed and solved
in mpmath at 30 digits, from the original float64 coefficients and the float64 ray.

Nothing here uses waveiso: f(eye + t d) is expanded by plain polynomial arithmetic, the box is
clipped slab by slab, and the real roots come from mpmath.polyroots.
"""

from __future__ import annotations

from dataclasses import dataclass

import mpmath
import numpy as np
from reference import poly_mul

mpmath.mp.dps = 30


def ray_polynomial(c: np.ndarray, eye: np.ndarray, d: np.ndarray) -> list:
    """Power-form coefficients (ascending) of g(t) = f(eye + t d), f given by c[i][j][k]."""
    lines = [[mpmath.mpf(float(eye[a])), mpmath.mpf(float(d[a]))] for a in range(3)]
    powers = []
    for a in range(3):
        p = [[mpmath.mpf(1)]]
        for _ in range(c.shape[a] - 1):
            p.append(poly_mul(p[-1], lines[a]))
        powers.append(p)
    g = [mpmath.mpf(0)]
    for i, j, k in np.argwhere(c != 0):
        term = [mpmath.mpf(float(c[i, j, k])) * v for v in poly_mul(poly_mul(powers[0][i], powers[1][j]), powers[2][k])]
        g = [(g[n] if n < len(g) else 0) + (term[n] if n < len(term) else 0) for n in range(max(len(g), len(term)))]
    return g


def clip(eye: np.ndarray, d: np.ndarray, lo, hi) -> tuple[float, float] | None:
    """The ray's parameter interval inside the box, t >= 0, or None."""
    t0, t1 = 0.0, np.inf
    for a in range(3):
        if d[a] == 0:
            if not lo[a] <= eye[a] <= hi[a]:
                return None
            continue
        ta, tb = sorted(((lo[a] - eye[a]) / d[a], (hi[a] - eye[a]) / d[a]))
        t0, t1 = max(t0, ta), min(t1, tb)
    return (t0, t1) if t0 <= t1 else None


def slope(g: list, t) -> mpmath.mpf:
    return mpmath.polyval([n * a for n, a in enumerate(g)][1:], t, asc=True) if len(g) > 1 else mpmath.mpf(0)


@dataclass
class RayRoot:
    t: float | None        # first root in [t0, t1], None if there is none
    slope: float            # |g'(t)| there (0 without a root)
    margin: float           # distance of that root (or of the nearest real root) to [t0, t1]'s ends


def first_root(g: list, t0: float, t1: float) -> RayRoot:
    """The first real root of g in [t0, t1] and how well it is conditioned."""
    while len(g) > 1 and g[-1] == 0:
        g = g[:-1]
    if len(g) == 1:
        return RayRoot(None, 0.0, np.inf)
    roots = mpmath.polyroots(g, maxsteps=200, extraprec=60, asc=True)
    real = sorted(float(mpmath.re(r)) for r in roots if abs(mpmath.im(r)) < 1e-25 * max(1, abs(r)))
    inside = [r for r in real if t0 <= r <= t1]
    edges = [abs(r - t0) for r in real] + [abs(r - t1) for r in real]
    margin = min(edges, default=np.inf)
    if not inside:
        return RayRoot(None, 0.0, margin)
    t = inside[0]
    return RayRoot(t, float(abs(slope(g, t))), margin)


def term_scale(c: np.ndarray, point: np.ndarray) -> float:
    """sum |c_ijk x^i y^j z^k| at a point: the size of the terms whose rounding perturbs f."""
    return float(sum(abs(c[i, j, k] * point[0] ** i * point[1] ** j * point[2] ** k) for i, j, k in np.argwhere(c != 0)))
