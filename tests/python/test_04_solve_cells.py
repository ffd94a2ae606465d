"""solve_cells(): composition and first root in one timed C++ loop, equal to compose + first_root."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest
from reference import bernstein_eval

import waveiso

DEGREES = (1, 2, 3)


def random_inputs(seed: int, degree: int, n: int) -> tuple:
    rng = np.random.default_rng(seed)
    cells = rng.uniform(-1.0, 1.0, size=(n,) + (degree + 1,) * 3)
    return cells, rng.uniform(size=(n, 3)), rng.uniform(size=(n, 3))


@pytest.mark.parametrize("rootfinder", waveiso.ROOT_FINDERS)
@pytest.mark.parametrize("composition", waveiso.COMPOSITIONS)
@pytest.mark.parametrize("degree", DEGREES)
def test01_equals_first_root_of_compose(degree: int, composition: str, rootfinder: str) -> None:
    """The same polynomial reaches the same finder, up to the scale compose divides out: a power
    of two for degrees 1 and 2 (bit-identical roots), 216 for degree 3 (one rounding per
    coefficient). That moves converged roots by ~1e-16 / |g'|; after a fixed 5 iterations it can
    tip a branch of the finder, so there only the hit/miss decisions are compared."""
    seed = 3000 + degree
    cells, u0, u1 = random_inputs(seed, degree, 400)
    iso = 0.05
    for options in ({"iterations": 5}, {"tolerance": 1e-12}):
        status, s, ms = waveiso.solve_cells(cells, u0, u1, iso, degree, composition, rootfinder, **options)
        g = waveiso.compose(cells, u0, u1, iso, degree, composition)
        want_status, want_s = waveiso.first_root(g, rootfinder, **options)
        assert isinstance(ms, float) and ms >= 0.0
        if degree < 3:
            np.testing.assert_array_equal(status, want_status, err_msg=f"seed={seed} {options}")
            np.testing.assert_array_equal(s, want_s, err_msg=f"seed={seed} {options}")
        else:
            same = status == want_status
            assert same.mean() >= 0.99, f"seed={seed} {options}: {np.sum(~same)} status changes"
            hit = same & (status == waveiso.HIT)
            if "tolerance" in options:
                np.testing.assert_allclose(s[hit], want_s[hit], rtol=0, atol=1e-9, err_msg=f"seed={seed} {options}")


# Allowed |s - s*| of a finder run in `dtype` with a tolerance, against the float64 reference
# (RF, tolerance 1e-12: its own error ~1e-12, negligible here). 2 x tolerance: the finder's stop
# rule (LR81's estimate change, quadratically convergent, so the true error is far below it).
# Noise: SB2 composes each coefficient to within 4 eps (max|c| + |iso|) (the bound test_02 asserts),
# hence g everywhere on [0, 1] (the Bernstein basis sums to 1), and the finder's N-step de
# Casteljau adds <= N eps of that scale; a simple root moves by the perturbation over |g'(s*)|.
# Observed: |ds| <= 0.036 of the bound (2 fixed LR81 iterations: up to 1800 times it).
SB2_COMPOSE_EPS = 4.0
EPS = {np.float32: float(np.finfo(np.float32).eps), np.float64: float(np.finfo(np.float64).eps)}


def root_error_bound(cells: np.ndarray, iso: float, g: np.ndarray, root: np.ndarray, tolerance: float,
                     dtype: type) -> np.ndarray:
    """2 tol + (4 + N) eps (max|c| + |iso|) / |g'(s*)|, g the composed Bernstein rows (n, N+1)."""
    n_deg = g.shape[1] - 1
    slope = np.abs(bernstein_eval(n_deg * np.diff(g, axis=1), root))
    scale = np.abs(cells.astype(np.float64)).reshape(len(cells), -1).max(axis=1) + abs(iso)
    return 2 * tolerance + (SB2_COMPOSE_EPS + n_deg) * EPS[dtype] * scale / slope


@pytest.mark.parametrize("degree", DEGREES)
def test02_float32_agrees_with_float64(degree: int) -> None:
    """The float32 loop, fed the same (rounded) inputs, finds the float64 roots up to float32
    accuracy: every common hit within the conditioning-aware bound above."""
    seed = 3100 + degree
    cells, u0, u1 = (a.astype(np.float32) for a in random_inputs(seed, degree, 2000))
    ref_status, ref_s, _ = waveiso.solve_cells(cells, u0, u1, 0.0, degree, "sb2", "rf", tolerance=1e-12)
    tolerance = 1e-6
    status, s, _ = waveiso.solve_cells(cells, u0, u1, 0.0, degree, "sb2", "lr81", tolerance=tolerance, dtype=np.float32)
    assert s.dtype == np.float32
    changed = np.sum(status != ref_status)
    assert changed <= 2, f"seed={seed}: {changed} cells changed between hit and miss"
    both = (status == waveiso.HIT) & (ref_status == waveiso.HIT)
    assert both.sum() >= 400, f"seed={seed}: only {both.sum()} common hits"  # 735, 470, 517 for degrees 1-3
    err = np.abs(s[both].astype(np.float64) - ref_s[both])
    g = waveiso.compose(cells[both], u0[both], u1[both], 0.0, degree)
    bound = root_error_bound(cells[both], 0.0, g, ref_s[both], tolerance, np.float32)
    worst = int(np.argmax(err / bound))
    assert np.all(err <= bound), (f"seed={seed} degree={degree}: |ds| = {err[worst]:.3g} > bound {bound[worst]:.3g} "
                                  f"(max |ds| {err.max():.3g})")


def test03_empty_input() -> None:
    status, s, ms = waveiso.solve_cells(np.zeros((0, 2, 2, 2)), np.zeros((0, 3)), np.zeros((0, 3)), 0.0, 1)
    assert status.shape == (0,) and s.shape == (0,) and ms >= 0.0


def test04_non_finite_cells_are_invalid() -> None:
    cells, u0, u1 = random_inputs(3300, 2, 4)
    cells[1, 0, 2, 1] = np.nan
    cells[3, 2, 2, 2] = -np.inf
    status, s, _ = waveiso.solve_cells(cells, u0, u1, 0.0, 2, "sb1", "rf")
    assert status[1] == waveiso.INVALID and status[3] == waveiso.INVALID
    assert np.isnan(s[1]) and np.isnan(s[3])


def test05_releases_the_gil() -> None:
    """While solve_cells runs, other Python threads run: the loop does not hold the GIL."""
    cells, u0, u1 = random_inputs(3400, 3, 200_000)
    window = {}

    def solve() -> None:
        window["start"] = time.perf_counter()
        window["ms"] = waveiso.solve_cells(cells, u0, u1, 0.0, 3, "naive", "sturm", tolerance=1e-12)[2]
        window["end"] = time.perf_counter()

    ticks = []
    worker = threading.Thread(target=solve)
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    # The inner 80% of the C++ loop's own run time, away from argument checks and conversion.
    loop_end = window["end"]
    margin = 0.1 * window["ms"] / 1e3
    loop_start = loop_end - window["ms"] / 1e3
    inner = [t for t in ticks if loop_start + margin < t < loop_end - margin]
    assert window["ms"] > 20, "the loop is too short to tell"
    assert len(inner) > 10, f"main thread ran {len(inner)} times during a {window['ms']:.0f} ms loop"
