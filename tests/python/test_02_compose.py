"""compose(): a cell's polynomial along a segment, by every method of Table 1, equals an mpmath
high-precision composition and the field evaluated directly along the segment."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from conftest import random_volume
from reference import bernstein_eval, compose_exact

import waveiso
from waveiso.cells import gather, locate, to_index_space

DEGREES = (1, 2, 3)

# Error bounds in units of eps * (max|c| + |iso|) of the compute type. Measured over 300 random
# cells per degree and precision (u in [0, 1]) the worst cases were 1.4 (SB0-SB2: products of
# terms in [0, 1] by design, paper §3.2), 3.3 (PF: Horner in power form) and 18 (naive: expanded
# powers, cancellation); asserted with a margin of about 3.
ERROR_BOUND = {"sb0": 4.0, "sb1": 4.0, "sb2": 4.0, "pf": 10.0, "naive": 64.0}
EPS = {np.float32: float(np.finfo(np.float32).eps), np.float64: float(np.finfo(np.float64).eps)}


def random_segments(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Both ends uniform in the unit cell."""
    return rng.uniform(size=(n, 3)), rng.uniform(size=(n, 3))


@functools.cache
def mpmath_case(degree: int, dtype: type) -> tuple:
    """Random cells and segments, rounded to dtype, and their exact compositions."""
    seed = 1000 + degree
    rng = np.random.default_rng(seed)
    n = 40
    cells = rng.uniform(-1.0, 1.0, size=(n,) + (degree + 1,) * 3).astype(dtype)
    u0, u1 = (u.astype(dtype) for u in random_segments(rng, n))
    iso = float(dtype(rng.uniform(-0.5, 0.5)))
    exact = np.array([[float(x) for x in compose_exact(cells[i], u0[i], u1[i], iso, degree)] for i in range(n)])
    return seed, cells, u0, u1, iso, exact


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("composition", waveiso.COMPOSITIONS)
@pytest.mark.parametrize("degree", DEGREES)
def test01_matches_mpmath(degree: int, composition: str, dtype: type) -> None:
    seed, cells, u0, u1, iso, exact = mpmath_case(degree, dtype)
    got = waveiso.compose(cells, u0, u1, iso, degree, composition, dtype=dtype)
    assert got.shape == (len(cells), 3 * degree + 1) and got.dtype == dtype
    scale = np.abs(cells).reshape(len(cells), -1).max(axis=1, keepdims=True) + abs(iso)
    err = np.abs(got - exact) / (EPS[dtype] * scale)
    assert err.max() <= ERROR_BOUND[composition], (
        f"seed={seed} degree={degree} {composition} {dtype.__name__}: "
        f"error {err.max():.1f} eps (cell {err.max(axis=1).argmax()})")


def segments_in_box(rng: np.random.Generator, shape: tuple, degree: int, n: int) -> tuple:
    """Random segments inside one cell each and inside the volume's box: (cell index, u0, u1)."""
    hi = np.array(shape[::-1], dtype=np.float64) - 1.0
    index, u0 = locate(rng.uniform(size=(n, 3)) * hi, shape, degree)
    origin = to_index_space(index, np.zeros(3), degree)
    u1 = np.clip(origin + rng.uniform(size=(n, 3)), 0.0, hi) - origin
    return index, u0, u1


@pytest.mark.parametrize("composition", waveiso.COMPOSITIONS)
@pytest.mark.parametrize("degree", DEGREES)
def test02_equals_the_field_along_the_segment(degree: int, composition: str) -> None:
    """compose's polynomial at s equals evaluate() at u0 + s (u1 - u0): cells.locate and
    cells.gather in numpy agree with the C++ cell lookup, including clamped border cells."""
    seed = 1100 + degree
    rng = np.random.default_rng(seed)
    volume = random_volume(seed)
    index, u0, u1 = segments_in_box(rng, volume.shape, degree, 2000)
    iso = 0.125
    g = waveiso.compose(gather(volume, index, degree), u0, u1, iso, degree, composition)
    s = np.concatenate([np.zeros((len(g), 1)), np.ones((len(g), 1)), rng.uniform(size=(len(g), 4))], axis=1)
    points = to_index_space(index[:, None, :], u0[:, None, :] + s[:, :, None] * (u1 - u0)[:, None, :], degree)
    field, _ = waveiso.evaluate(volume, points.reshape(-1, 3), degree)
    err = np.abs(bernstein_eval(g, s) + iso - field.reshape(s.shape))
    bound = (ERROR_BOUND[composition] + 4) * EPS[np.float64] * (np.abs(volume).max() + iso)
    worst = np.unravel_index(np.argmax(err), err.shape)
    assert err[worst] <= bound, f"seed={seed} degree={degree} {composition}: error {err[worst]:.3g} at cell {worst[0]}"


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("composition", waveiso.COMPOSITIONS)
@pytest.mark.parametrize("degree", DEGREES)
def test03_scale_is_divided_out(degree: int, composition: str, dtype: type) -> None:
    """A constant cell gives f(s) - iso = c - iso: Python sees f - iso, not the core's
    kCellScale^3 (f - iso). Segment ends on multiples of 1/8 make every product exact; what is
    left is the rounding of 1/C(n, k) in the scaled-Bernstein unscaling, a few ulps."""
    n = 8
    cells = np.full((n,) + (degree + 1,) * 3, 0.75, dtype=dtype)
    rng = np.random.default_rng(1200)
    u0, u1 = (rng.integers(0, 9, size=(n, 3)) / 8.0 for _ in range(2))
    got = waveiso.compose(cells, u0, u1, 0.25, degree, composition, dtype=dtype)
    np.testing.assert_allclose(got, 0.5, rtol=4 * EPS[dtype], atol=0, err_msg=f"degree={degree} {composition}")


@pytest.mark.parametrize("degree", DEGREES)
def test04_degenerate_segment_is_constant(degree: int) -> None:
    """u0 == u1 (a ray grazing a cell corner, or a segment of length zero): f is constant."""
    seed = 1300 + degree
    rng = np.random.default_rng(seed)
    volume = random_volume(seed)
    index, u0, _ = segments_in_box(rng, volume.shape, degree, 200)
    for composition in waveiso.COMPOSITIONS:
        g = waveiso.compose(gather(volume, index, degree), u0, u0, 0.0, degree, composition)
        field, _ = waveiso.evaluate(volume, to_index_space(index, u0, degree), degree)
        np.testing.assert_allclose(g, np.repeat(field[:, None], g.shape[1], axis=1), rtol=0,
                                   atol=(ERROR_BOUND[composition] + 4) * EPS[np.float64] * np.abs(volume).max(),
                                   err_msg=f"seed={seed} degree={degree} {composition}")


def test05_strided_and_mixed_precision_inputs() -> None:
    """Strided views and float64 inputs to a float32 computation are converted once up front:
    the results equal those of C-contiguous inputs already in the compute type."""
    seed = 1400
    rng = np.random.default_rng(seed)
    degree = 3
    big = rng.uniform(-1, 1, size=(60, 4, 4, 4))
    cells = big[::-3]  # negative, non-unit stride along the cell axis
    u0, u1 = random_segments(rng, len(cells))
    u0f = np.asfortranarray(u0)
    for dtype in (np.float32, np.float64):
        want = waveiso.compose(np.ascontiguousarray(cells, dtype=dtype), u0.astype(dtype), u1.astype(dtype),
                               0.1, degree, "sb2", dtype=dtype)
        got = waveiso.compose(cells, u0f, u1, 0.1, degree, "sb2", dtype=dtype)
        np.testing.assert_array_equal(got, want, err_msg=f"seed={seed} {dtype.__name__}")


def test06_names_are_case_insensitive() -> None:
    rng = np.random.default_rng(1500)
    cells = rng.uniform(size=(5, 3, 3, 3))
    u0, u1 = random_segments(rng, 5)
    np.testing.assert_array_equal(waveiso.compose(cells, u0, u1, 0.5, 2, "SB2"),
                                  waveiso.compose(cells, u0, u1, 0.5, 2, "sb2"))
