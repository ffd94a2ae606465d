"""first_root(): every finder's first root in [0, 1] against an mpmath reference (DESIGN §4).

Test polynomials of degree 3, 6 and 9 come from two sources: products of chosen real and
complex-conjugate factors, and compositions of random cells along random segments (what the
renderer produces). The reference first root is found by mpmath on the exact polynomial that
the finders receive (the float coefficients). Only well-posed problems are asserted on: every
other root at least WELL_POSED away from the first root, and no complex root within WELL_POSED
of [0, 1] (near-tangencies may legitimately go either way, DESIGN §1).
"""

from __future__ import annotations

import functools
from math import comb

import numpy as np
import pytest
from numpy.polynomial import polynomial as P
from reference import bernstein_eval, first_root_exact

import waveiso

DEGREES = (3, 6, 9)
WELL_POSED = 1e-3
TOLERANCE = {np.float64: 1e-10, np.float32: 1e-5}
EPS = {np.float32: float(np.finfo(np.float32).eps), np.float64: float(np.finfo(np.float64).eps)}
CASES_PER_SOURCE = 60


def power_to_bernstein(a: np.ndarray) -> np.ndarray:
    n = len(a) - 1
    return np.array([sum(comb(k, i) / comb(n, i) * a[i] for i in range(k + 1)) for k in range(n + 1)])


def product_polynomial(rng: np.random.Generator, degree: int) -> np.ndarray:
    """Bernstein coefficients of c * prod (s - r_i) * prod ((s - a_j)^2 + b_j^2), real roots r_i
    and complex parts a_j in [-0.5, 1.5], b_j in [0.05, 1]."""
    n_real = rng.choice([k for k in range(degree + 1) if (degree - k) % 2 == 0])
    a = np.array([rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 2.0)])
    for r in rng.uniform(-0.5, 1.5, n_real):
        a = P.polymul(a, [-r, 1.0])
    for _ in range((degree - n_real) // 2):
        re, im = rng.uniform(-0.5, 1.5), rng.uniform(0.05, 1.0)
        a = P.polymul(a, [re * re + im * im, -2.0 * re, 1.0])
    return power_to_bernstein(a)


@functools.cache
def root_case(degree: int, dtype: type) -> tuple:
    """(seed, coefficients, exact first roots (NaN for none), exact derivative there)."""
    seed = 2000 + degree
    rng = np.random.default_rng(seed)
    d = degree // 3
    products = np.array([product_polynomial(rng, degree) for _ in range(CASES_PER_SOURCE)])
    cells = rng.uniform(-1.0, 1.0, size=(CASES_PER_SOURCE,) + (d + 1,) * 3)
    composed = waveiso.compose(cells, rng.uniform(size=(CASES_PER_SOURCE, 3)), rng.uniform(size=(CASES_PER_SOURCE, 3)),
                               float(rng.uniform(-0.2, 0.2)), d)
    coeffs = np.concatenate([products, composed]).astype(dtype)
    refs = [first_root_exact(c.astype(np.float64)) for c in coeffs]
    keep = np.array([clearance >= WELL_POSED for _, clearance in refs])
    first = np.array([np.nan if f is None else f for f, _ in refs])[keep]
    coeffs = coeffs[keep]
    # g'(s*) from the derivative's Bernstein coefficients N (b_{k+1} - b_k).
    slope = bernstein_eval(degree * np.diff(coeffs.astype(np.float64), axis=1), np.nan_to_num(first))
    return seed, coeffs, first, slope


def root_error_bound(coeffs: np.ndarray, slope: np.ndarray, tolerance: float, dtype: type) -> np.ndarray:
    """Allowed |s - s*|: the tolerance (both the bracketing finders' bracket width and the
    estimate change of LR81, whose quadratic convergence puts the actual error far below it), twice
    for safety, plus the root's sensitivity to rounding in evaluating g: a perturbation of
    ~N eps sum|b_k| of g moves a simple root by that over |g'(s*)|."""
    degree = coeffs.shape[1] - 1
    noise = 8 * degree * EPS[dtype] * np.abs(coeffs.astype(np.float64)).sum(axis=1)
    return 2 * tolerance + noise / np.abs(slope)


# MR07 converges linearly and its knot storage is capped (include/waveiso/roots/mr07.h), so in
# tolerance mode it can stop at the cap above the tolerance. Its contract, asserted here: the
# same hits and misses as the exact reference, each root within MR07_COARSE of the exact one.
MR07_COARSE = 1e-2
FINDERS = waveiso.ROOT_FINDERS


@pytest.mark.parametrize("degree", DEGREES)
@pytest.mark.parametrize("rootfinder", FINDERS)
def test01_tolerance_mode_matches_mpmath_float64(rootfinder: str, degree: int) -> None:
    check_against_reference(rootfinder, degree, np.float64)


@pytest.mark.parametrize("degree", DEGREES)
@pytest.mark.parametrize("rootfinder", FINDERS)
def test02_tolerance_mode_matches_mpmath_float32(rootfinder: str, degree: int) -> None:
    check_against_reference(rootfinder, degree, np.float32)


def check_against_reference(rootfinder: str, degree: int, dtype: type) -> None:
    seed, coeffs, first, slope = root_case(degree, dtype)
    status, s = waveiso.first_root(coeffs, rootfinder, tolerance=TOLERANCE[dtype], dtype=dtype)
    assert s.dtype == dtype
    expected = np.where(np.isnan(first), waveiso.MISS, waveiso.HIT)
    wrong = np.flatnonzero(status != expected)
    where = f"seed={seed} {rootfinder} degree={degree} {dtype.__name__}"
    assert len(wrong) == 0, (f"{where}: status {status[wrong[0]]} instead of {expected[wrong[0]]} for case "
                             f"{wrong[0]} (exact first root {first[wrong[0]]})")
    hit = expected == waveiso.HIT
    err = np.abs(s[hit].astype(np.float64) - first[hit])
    bound = root_error_bound(coeffs[hit], slope[hit], TOLERANCE[dtype], dtype)
    if rootfinder == "mr07":
        bound = np.maximum(bound, MR07_COARSE)
    worst = int(np.argmax(err / bound)) if hit.any() else 0
    assert np.all(err <= bound), f"{where}: |s - s*| = {err[worst]:.3g} > {bound[worst]:.3g} (root {first[hit][worst]})"


@pytest.mark.parametrize("iterations", [0, 3, 5, 8])
@pytest.mark.parametrize("degree", DEGREES)
def test03_fixed_iterations_sturm_bisects(degree: int, iterations: int) -> None:
    """Sturm decides hit or miss by an exact root count, then halves the bracket per iteration:
    after k iterations the midpoint is within 2^-(k+1) of the root."""
    seed, coeffs, first, slope = root_case(degree, np.float64)
    status, s = waveiso.first_root(coeffs, "sturm", iterations=iterations)
    hit = ~np.isnan(first)
    assert np.array_equal(status == waveiso.HIT, hit), f"seed={seed} degree={degree}"
    bound = 2.0 ** -(iterations + 1) + root_error_bound(coeffs[hit], slope[hit], 0.0, np.float64)
    assert np.all(np.abs(s[hit] - first[hit]) <= bound), f"seed={seed} degree={degree} iterations={iterations}"


@pytest.mark.parametrize("iterations", [0, 1, 5])
@pytest.mark.parametrize("degree", DEGREES)
def test04_fixed_iterations_rf_isolates_first(degree: int, iterations: int) -> None:
    """RF isolates the first root by subdivision before refining it: hit or miss does not depend
    on the iteration budget."""
    seed, coeffs, first, _ = root_case(degree, np.float64)
    status, _ = waveiso.first_root(coeffs, "rf", iterations=iterations)
    assert np.array_equal(status == waveiso.HIT, ~np.isnan(first)), f"seed={seed} degree={degree}"


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("degree", DEGREES)
@pytest.mark.parametrize("rootfinder", waveiso.ROOT_FINDERS)
def test05_results_are_well_formed(rootfinder: str, degree: int, dtype: type) -> None:
    """On arbitrary coefficients, in both modes: statuses are MISS or HIT, hits lie in [0, 1] and
    misses carry NaN."""
    seed = 2100 + degree
    coeffs = np.random.default_rng(seed).uniform(-1, 1, size=(3000, degree + 1))
    for options in ({"iterations": 4}, {"tolerance": TOLERANCE[dtype]}):
        status, s = waveiso.first_root(coeffs, rootfinder, dtype=dtype, **options)
        assert status.dtype == np.int8 and set(np.unique(status)) <= {waveiso.MISS, waveiso.HIT}, f"seed={seed}"
        hit = status == waveiso.HIT
        assert np.all((s[hit] >= 0) & (s[hit] <= 1)), f"seed={seed} {options}"
        assert np.all(np.isnan(s[~hit])), f"seed={seed} {options}"


@pytest.mark.parametrize("rootfinder", waveiso.ROOT_FINDERS)
def test06_non_finite_rows_are_invalid(rootfinder: str) -> None:
    coeffs = np.array([[1.0, -1.0, -1.0, 1.0], [np.nan, 1.0, 1.0, 1.0], [1.0, np.inf, -1.0, 1.0], [1.0, 1.0, 1.0, 1.0]])
    status, s = waveiso.first_root(coeffs, rootfinder, tolerance=1e-12)
    assert list(status) == [waveiso.HIT, waveiso.INVALID, waveiso.INVALID, waveiso.MISS]
    assert np.isnan(s[1:]).all() and 0 < s[0] < 1


def bernstein_from_roots(roots: list[float], degree: int) -> np.ndarray:
    a = P.polyfromroots(roots)
    return power_to_bernstein(np.concatenate([a, np.zeros(degree + 1 - len(a))]))


SPECIAL = {
    # name: (coefficients, exact first root or None)
    "identically zero": (np.zeros(4), 0.0),
    "root at s = 0": (np.array([0.0, 1.0, 2.0, 3.0]), 0.0),
    "root at s = 0, negative side": (np.array([0.0, -1.0, -1.0, -1.0]), 0.0),
    "root at s = 1": (np.array([1.0, 0.5, 0.2, 0.0]), 1.0),
    "three roots, first of them": (bernstein_from_roots([0.2, 0.5, 0.8], 3), 0.2),
    "degree 9, five roots in [0, 1]": (bernstein_from_roots([0.9, 0.1, 0.3, 0.5, 0.7, -1, 2, 3, 4], 9), 0.1),
    "no root, positive": (np.array([1.0, 0.1, 0.1, 0.1, 1.0, 2.0, 1.0]), None),
}


@pytest.mark.parametrize("rootfinder", waveiso.ROOT_FINDERS)
@pytest.mark.parametrize("name", list(SPECIAL))
def test07_special_polynomials(name: str, rootfinder: str) -> None:
    coeffs, root = SPECIAL[name]
    status, s = waveiso.first_root(coeffs[None, :], rootfinder, tolerance=1e-12)
    if root is None:
        assert status[0] == waveiso.MISS, f"{name}: {rootfinder} reports a root at {s[0]}"
    else:
        assert status[0] == waveiso.HIT and abs(s[0] - root) <= 1e-9, f"{name}: {rootfinder} gives {status[0]}, {s[0]}"


@pytest.mark.parametrize("rootfinder", waveiso.ROOT_FINDERS)
def test08_tangential_contact_may_go_either_way(rootfinder: str) -> None:
    """A double root at 0.5 (DESIGN §1): a hit is allowed, but only at the contact."""
    coeffs = bernstein_from_roots([0.5, 0.5, 3.0], 3)
    for dtype in (np.float64, np.float32):
        status, s = waveiso.first_root(coeffs[None, :], rootfinder, tolerance=1e-7, dtype=dtype)
        assert status[0] == waveiso.MISS or abs(s[0] - 0.5) <= 1e-3, f"{rootfinder} {dtype.__name__}: {s[0]}"
