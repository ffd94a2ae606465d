"""A real volume from the project's shared data (Bucky, 32^3 uint8, the paper's): the field
against scipy, and float32 first hits against a float64 reference and against the field.

Skipped when the shared data folder is absent (a user's fresh clone); CI provides it.
"""

from __future__ import annotations

import csv
import hashlib

import numpy as np
import pytest
from conftest import random_points, scipy_field, special_points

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


@pytest.mark.parametrize("degree", [1, 2, 3])
def test02_first_hits_lie_on_the_surface(bucky: np.ndarray, degree: int) -> None:
    """Random segments through the cells that empty-space skipping lets through: the float64
    reference hits satisfy F(p) = iso, and the float32 renderer setting (SB2 + LR81) finds the
    same hits, up to float32 accuracy."""
    seed = 4100 + degree
    rng = np.random.default_rng(seed)
    active = cells_containing(bucky, degree, ISO)
    index = active[rng.integers(0, len(active), 20_000)]
    u0, u1 = rng.uniform(size=(len(index), 3)), rng.uniform(size=(len(index), 3))
    cells = gather(bucky, index, degree)
    ref_status, ref_s, _ = waveiso.solve_cells(cells, u0, u1, ISO, degree, "sb2", "rf", tolerance=1e-12)
    hit = ref_status == waveiso.HIT
    assert hit.sum() >= 1000, f"seed={seed}: only {hit.sum()} hits, the test would prove little"

    # F(p) - iso at the hits: root error 1e-12 times |grad F| (< 255 x 3) plus compose rounding.
    p = to_index_space(index[hit], u0[hit] + ref_s[hit, None] * (u1 - u0)[hit], degree)
    field, _ = waveiso.evaluate(bucky, p, degree)
    assert np.abs(field - ISO).max() <= 1e-9 * 255, f"seed={seed} degree={degree}"

    status, s, _ = waveiso.solve_cells(cells.astype(np.float32), u0.astype(np.float32), u1.astype(np.float32), ISO,
                                       degree, "sb2", "lr81", tolerance=1e-6, dtype=np.float32)
    # float32 rounding of the coefficients (6e-8 relative) moves a root by that over the slope:
    # ~1e-6 for most cells, more for grazing ones, and can flip near-tangent cells. Observed:
    # no flips, 99th percentile 2e-6; asserted with a margin of 10.
    changed = np.sum(status != ref_status)
    assert changed <= 5, f"seed={seed} degree={degree}: {changed} cells changed between hit and miss"
    both = hit & (status == waveiso.HIT)
    err = np.quantile(np.abs(s[both] - ref_s[both]), 0.99)
    assert err <= 2e-5, f"seed={seed} degree={degree}: 99th percentile of |ds| is {err:.3g}"
