"""Independent references for the tests: numpy de Casteljau, and mpmath high-precision versions
of the basis transform (DESIGN §2), the composition (paper eq. 3) and the first root.

Floats are exact binary rationals, so at DPS significant digits these references are exact for
all purposes here: their own error is ~10^-DPS relative, far below anything asserted.
"""

from __future__ import annotations

from math import comb

import mpmath
import numpy as np

DPS = 40


def bernstein_eval(coeffs: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Evaluate rows of Bernstein coefficients (n, N+1) at s (n,) or (n, k) by de Casteljau."""
    coeffs = np.asarray(coeffs, dtype=np.float64)
    s = np.asarray(s, dtype=np.float64)
    squeeze = s.ndim == 1
    s = s.reshape(len(coeffs), -1)
    w = np.repeat(coeffs[:, None, :], s.shape[1], axis=1)
    t = s[:, :, None]
    for _ in range(coeffs.shape[1] - 1):
        w = (1.0 - t) * w[:, :, :-1] + t * w[:, :, 1:]
    out = w[:, :, 0]
    return out[:, 0] if squeeze else out


# ---- mpmath references ---------------------------------------------------------------------

def _mp(x) -> mpmath.mpf:
    return mpmath.mpf(float(x))


def bspline_to_bernstein_1d(c: list, degree: int) -> list:
    """DESIGN §2 table: B-spline coefficients of one cell -> its Bernstein coefficients."""
    if degree == 1:
        return [c[0], c[1]]
    if degree == 2:
        return [(c[0] + c[1]) / 2, c[1], (c[1] + c[2]) / 2]
    return [(c[0] + 4 * c[1] + c[2]) / 6, (2 * c[1] + c[2]) / 3, (c[1] + 2 * c[2]) / 3, (c[1] + 4 * c[2] + c[3]) / 6]


def poly_mul(a: list, b: list) -> list:
    """The product of two polynomials given by their coefficient lists (mpf, at the context's precision)."""
    out = [mpmath.mpf(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def power_to_bernstein(a: list) -> list:
    n = len(a) - 1
    return [sum(mpmath.mpf(comb(k, i)) / comb(n, i) * a[i] for i in range(k + 1)) for k in range(n + 1)]


def bernstein_to_power(b: list) -> list:
    n = len(b) - 1
    return [comb(n, i) * sum((-1) ** (i - k) * comb(i, k) * b[k] for k in range(i + 1)) for i in range(n + 1)]


def compose_exact(cell: np.ndarray, u0: np.ndarray, u1: np.ndarray, iso: float, degree: int) -> list:
    """Bernstein coefficients (degree 3d, as mpf) of f(s) - iso, f the cell's polynomial along
    u(s) = u0 + s (u1 - u0); ``cell`` is (d+1, d+1, d+1) B-spline coefficients [x][y][z]."""
    with mpmath.workdps(DPS):
        d = degree
        b = np.vectorize(_mp, otypes=[object])(np.asarray(cell))
        for axis in range(3):  # the tensor-product basis transform, one axis at a time
            b = np.apply_along_axis(lambda v: np.array(bspline_to_bernstein_1d(list(v), d), dtype=object), axis, b)
        # Per axis, the Bernstein basis polynomials C(d,i) u^i (1-u)^(d-i) of u(s), in power form.
        basis = []
        for a in range(3):
            u = [_mp(u0[a]), _mp(u1[a]) - _mp(u0[a])]
            q = [1 - u[0], -u[1]]
            polys = []
            for i in range(d + 1):
                p = [mpmath.mpf(comb(d, i))]
                for _ in range(i):
                    p = poly_mul(p, u)
                for _ in range(d - i):
                    p = poly_mul(p, q)
                polys.append(p)
            basis.append(polys)
        # f = sum_i Bx_i sum_j By_j sum_k b_ijk Bz_k, innermost sums first (the order of eq. 3).
        f = [mpmath.mpf(0)] * (3 * d + 1)
        for i in range(d + 1):
            g = [mpmath.mpf(0)] * (2 * d + 1)
            for j in range(d + 1):
                h = [sum(b[i, j, k] * basis[2][k][m] for k in range(d + 1)) for m in range(d + 1)]
                for m, t in enumerate(poly_mul(basis[1][j], h)):
                    g[m] += t
            for m, t in enumerate(poly_mul(basis[0][i], g)):
                f[m] += t
        return [x - _mp(iso) for x in power_to_bernstein(f)]


def first_root_exact(bernstein: np.ndarray) -> tuple[float | None, float]:
    """(first real root in [0, 1] or None, clearance) of the polynomial with these (float)
    Bernstein coefficients.

    Root candidates come from numpy's companion-matrix roots of the exact power form; each real
    candidate near [0, 1] is then refined by mpmath.findroot on the exact polynomial at DPS
    digits. The clearance is the distance of the nearest other root from the first root, and
    of the nearest root that is not a real root inside [0, 1] from that interval (a complex
    root near [0, 1] is a near-tangency): a small clearance means an ill-posed problem on which
    finders may legitimately disagree. numpy's accuracy is ample for that (thresholds ~1e-3).
    """
    with mpmath.workdps(DPS):
        b = [_mp(x) for x in bernstein]
        a = [float(x) for x in bernstein_to_power(b)]
        while a and a[-1] == 0.0:
            a.pop()
        roots = np.roots(a[::-1]) if len(a) > 1 else np.array([])

        def g(s):
            w = list(b)
            while len(w) > 1:  # de Casteljau
                w = [(1 - s) * w[i] + s * w[i + 1] for i in range(len(w) - 1)]
            return w[0]

        near = [r.real for r in roots if abs(r.imag) < 1e-6 and -1e-6 <= r.real <= 1 + 1e-6]
        refined = [mpmath.findroot(g, mpmath.mpf(x)) for x in near]
        inside = sorted(float(x) for x in refined if 0 <= x <= 1)
        first = inside[0] if inside else None
    clearance = np.inf
    for r in roots:
        if first is not None and abs(r - first) > 1e-9:
            clearance = min(clearance, abs(r - first))
        if not (abs(r.imag) < 1e-6 and 0 <= r.real <= 1):
            clearance = min(clearance, abs(r - min(max(r.real, 0.0), 1.0)))
    return first, float(clearance)
