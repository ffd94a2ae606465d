"""A real volume from the project's shared data (Bucky, 32^3 uint8, the paper's): the field
against scipy, and first hits against the field, a float64 reference and (on a subsample) the
exact mpmath first root.

Skipped when the shared data folder is absent (a user's fresh clone); CI provides it.
"""

from __future__ import annotations

import csv
import hashlib

import numpy as np
import pytest
from conftest import random_points, scipy_field, special_points
from reference import bernstein_eval, compose_exact, first_root_exact

import waveiso
from waveiso.cells import cells_containing, gather, to_index_space
from waveiso.raw import read_raw

NAME = "bucky_32x32x32_uint8.raw"
ISO = 51.0  # 0.2 of the range, the isovalue of NVIDIA's volume samples for this file


@pytest.fixture
def bucky(shared_data) -> np.ndarray:
    path = shared_data / NAME
    with open(shared_data / "MANIFEST.tsv", encoding="utf-8", newline="") as f:
        row = next(r for r in csv.DictReader(f, delimiter="\t") if r["file"] == NAME)
    volume = read_raw(path)
    assert volume.shape == (32, 32, 32) and volume.dtype == np.uint8
    digest = hashlib.sha256(volume.tobytes()).hexdigest()
    assert digest == row["sha256_uncompressed_raw"], f"{path} is not the file of MANIFEST.tsv"
    return volume.astype(np.float64)


@pytest.mark.parametrize("degree", [1, 2, 3])
def test01_field_matches_scipy(bucky: np.ndarray, degree: int) -> None:
    seed = 4000 + degree
    rng = np.random.default_rng(seed)
    points = np.concatenate([random_points(rng, bucky.shape, 5000), special_points(rng, bucky.shape, 500)])
    values, _ = waveiso.evaluate(bucky, points, degree)
    np.testing.assert_allclose(values, scipy_field(bucky, points, degree), rtol=0, atol=1e-12 * 255,
                               err_msg=f"seed={seed} degree={degree}")


# Allowed |s - s*| of a finder run in `dtype` to its tolerance: 2 x tolerance (the finder's stop
# rule; LR81 converges quadratically, so its true error is far below it) plus the rounding noise
# over the slope: SB2 composes each coefficient to within 4 eps (max|c| + |iso|) (test_02's
# asserted bound), hence g everywhere on [0, 1] (the Bernstein basis sums to 1), the finder's
# N-step de Casteljau adds <= N eps of that scale, and a simple root moves by the perturbation
# over |g'(s*)|. Observed: float32 |ds| <= 0.063 of the bound, float64 RF <= 0.25; 2 fixed LR81
# iterations reach 99 times it (degree 1), 8 (degree 2), 0.31 (degree 3: nearly converged there).
SB2_COMPOSE_EPS = 4.0
EPS = {np.float32: float(np.finfo(np.float32).eps), np.float64: float(np.finfo(np.float64).eps)}
F32_TOLERANCE = 1e-6
# Hit/miss may differ from the exact reference only on ill-posed segments: another root, or a
# complex root (a near-tangency), within this distance in s of the first root or of [0, 1]
# (first_root_exact's clearance; the same threshold as test_03).
WELL_POSED = 1e-3
# Float64 reference hits of the 20 000 segments (seeds 4101-4103); segments whose status a
# platform's rounding (FMA, compiler) can flip are near-tangent ones: a few at most.
EXPECTED_HITS = {1: 4406, 2: 2334, 3: 1683}
HITS_SLACK = 3


def root_error_bound(cells: np.ndarray, g: np.ndarray, root: np.ndarray, tolerance: float, dtype: type) -> np.ndarray:
    """2 tol + (4 + N) eps (max|c| + |iso|) / |g'(s*)|, g the composed Bernstein rows (n, N+1)."""
    n_deg = g.shape[1] - 1
    slope = np.abs(bernstein_eval(n_deg * np.diff(g, axis=1), root))
    scale = np.abs(cells.astype(np.float64)).reshape(len(cells), -1).max(axis=1) + abs(ISO)
    return 2 * tolerance + (SB2_COMPOSE_EPS + n_deg) * EPS[dtype] * scale / slope


def segments(bucky: np.ndarray, degree: int) -> tuple:
    """20 000 random segments through the cells that empty-space skipping lets through, their
    ends float32 numbers (so that float32 and float64 finders see the same polynomial):
    (seed, cell index, u0, u1, cells)."""
    seed = 4100 + degree
    rng = np.random.default_rng(seed)
    active = cells_containing(bucky, degree, ISO)
    index = active[rng.integers(0, len(active), 20_000)]
    u0, u1 = (rng.uniform(size=(len(index), 3)).astype(np.float32).astype(np.float64) for _ in range(2))
    return seed, index, u0, u1, gather(bucky, index, degree)


def solve_float32(cells: np.ndarray, u0: np.ndarray, u1: np.ndarray, degree: int) -> tuple:
    """The float32 renderer setting: SB2 + LR81 (the cells are uint8 values, exact in float32)."""
    return waveiso.solve_cells(cells.astype(np.float32), u0.astype(np.float32), u1.astype(np.float32), ISO,
                               degree, "sb2", "lr81", tolerance=F32_TOLERANCE, dtype=np.float32)[:2]


@pytest.mark.parametrize("degree", [1, 2, 3])
def test02_first_hits_lie_on_the_surface(bucky: np.ndarray, degree: int) -> None:
    """The float64 reference hits satisfy F(p) = iso, and the float32 renderer setting (SB2 +
    LR81) finds the same hits, each within the conditioning-aware bound above."""
    seed, index, u0, u1, cells = segments(bucky, degree)
    ref_status, ref_s, _ = waveiso.solve_cells(cells, u0, u1, ISO, degree, "sb2", "rf", tolerance=1e-12)
    hit = ref_status == waveiso.HIT
    assert abs(hit.sum() - EXPECTED_HITS[degree]) <= HITS_SLACK, (
        f"seed={seed}: {hit.sum()} hits instead of {EXPECTED_HITS[degree]}")

    # F(p) - iso at the hits: root error 1e-12 times |grad F| (< 255 x 3) plus compose rounding.
    p = to_index_space(index[hit], u0[hit] + ref_s[hit, None] * (u1 - u0)[hit], degree)
    field, _ = waveiso.evaluate(bucky, p, degree)
    assert np.abs(field - ISO).max() <= 1e-9 * 255, f"seed={seed} degree={degree}"

    status, s = solve_float32(cells, u0, u1, degree)
    # Near-tangent cells can flip between hit and miss under float32 rounding. Observed: none.
    changed = np.sum(status != ref_status)
    assert changed <= 5, f"seed={seed} degree={degree}: {changed} cells changed between hit and miss"
    both = hit & (status == waveiso.HIT)
    err = np.abs(s[both].astype(np.float64) - ref_s[both])
    g = waveiso.compose(cells[both], u0[both], u1[both], ISO, degree)
    bound = root_error_bound(cells[both], g, ref_s[both], F32_TOLERANCE, np.float32)
    worst = int(np.argmax(err / bound))
    assert np.all(err <= bound), (f"seed={seed} degree={degree}: |ds| = {err[worst]:.3g} > bound {bound[worst]:.3g} "
                                  f"(max |ds| {err.max():.3g})")


@pytest.mark.parametrize("degree", [1, 2, 3])
def test03_first_hits_match_mpmath(bucky: np.ndarray, degree: int) -> None:
    """On a subsample of the segments, 60 the float64 finder calls hits and 40 misses, both
    settings against an independent reference: the mpmath composition (compose_exact) and its
    exact first root (first_root_exact). Hit and miss agree on every well-posed segment, and
    every hit lies within the conditioning-aware bound of the exact root."""
    seed, _, u0, u1, cells = segments(bucky, degree)
    ref_status, ref_s, _ = waveiso.solve_cells(cells, u0, u1, ISO, degree, "sb2", "rf", tolerance=1e-12)
    rng = np.random.default_rng(seed + 100)
    pick = np.concatenate([rng.choice(np.flatnonzero(ref_status == waveiso.HIT), 60, replace=False),
                           rng.choice(np.flatnonzero(ref_status == waveiso.MISS), 40, replace=False)])
    cells, u0, u1 = cells[pick], u0[pick], u1[pick]
    exact = np.array([[float(x) for x in compose_exact(cells[i], u0[i], u1[i], ISO, degree)] for i in range(len(pick))])
    roots = [first_root_exact(row) for row in exact]
    first = np.array([np.nan if r is None else r for r, _ in roots])
    well_posed = np.array([clearance >= WELL_POSED for _, clearance in roots])
    # Observed: all 100 (clearances >= 0.026); fewer would leave the hit/miss check little to do.
    assert well_posed.sum() >= 90, f"seed={seed}: only {well_posed.sum()} of 100 segments well-posed"
    f32_status, f32_s = solve_float32(cells, u0, u1, degree)
    settings = {"float64 RF": (ref_status[pick], ref_s[pick], 1e-12, np.float64),
                "float32 LR81": (f32_status, f32_s, F32_TOLERANCE, np.float32)}
    for name, (status, s, tolerance, dtype) in settings.items():
        label = f"seed={seed} degree={degree} {name}"
        expected = np.where(np.isnan(first), waveiso.MISS, waveiso.HIT)
        wrong = np.flatnonzero((status != expected) & well_posed)
        assert len(wrong) == 0, (f"{label}: status {status[wrong[0]]} instead of {expected[wrong[0]]} for segment "
                                 f"{pick[wrong[0]]} (exact first root {first[wrong[0]]})")
        both = (status == waveiso.HIT) & (expected == waveiso.HIT)
        err = np.abs(s[both].astype(np.float64) - first[both])
        bound = root_error_bound(cells[both], exact[both], first[both], tolerance, dtype)
        worst = int(np.argmax(err / bound))
        assert np.all(err <= bound), f"{label}: |s - s*| = {err[worst]:.3g} > bound {bound[worst]:.3g}"
