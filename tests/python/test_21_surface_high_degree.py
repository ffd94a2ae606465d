"""AlgebraicSurface beyond the paper's tri-cubic surfaces: per-axis degrees 4..6.

Where the largest axis degree D exceeds 3, our method's homogeneous composition runs with
run-time loop bounds (src/cpu/surface_homogeneous_dynamic.cpp, ray degrees 4..18) and the tensor
composition its D = 4..6 instances (surface_tensor.cpp); the frustum form [RS08] has a kernel per
ray degree. Random polynomials with coefficient arrays like (5, 3, 2), (7, 2, 3) and (5, 5, 5)
are rendered by each, the eye outside and inside the box, and every pixel is checked against
the first root of its ray polynomial solved in mpmath (test_20's check_against_mpmath, whose
bound is the float pipeline's error: term sizes times degree times float epsilon over |g'|).

Each surface passes through a random point p of its box and every camera looks at p, so that
the surface is in view. mpmath's roots are the slow part (~15 ms a ray at ray degree 7, ~50 ms
at 12), hence small images and total degrees capped below the array's where noted.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_20_surface_render import check_against_mpmath

import waveiso

BOX = ((-1.0, -0.5, -1.0), (1.0, 1.0, 1.0))

# name: (coefficient shape, cap on the total degree i + j + k, image sizes of the mpmath checks
# with the eye outside and inside the box: inside, every ray meets the box and costs a root)
CASES = {
    "532": ((5, 3, 2), 7, (7, 5), (5, 4)),         # axis degrees (4, 2, 1), dense: total degree 7
    "723": ((7, 2, 3), 9, (7, 5), (5, 4)),         # (6, 1, 2), the largest axis degree, dense: total 9
    "555-sextic": ((5, 5, 5), 6, (7, 5), (5, 4)),  # (4, 4, 4) with total degree 6, like Figure 4 (b)
    "555": ((5, 5, 5), 12, (5, 4), (4, 3)),        # (4, 4, 4), dense: total 12, the slowest for mpmath
}


def random_surface(rng: np.random.Generator, shape: tuple[int, int, int], cap: int) -> tuple[
        waveiso.AlgebraicSurface, np.ndarray]:
    """A random sparse polynomial with exactly the axis degrees shape - 1 and total degree cap,
    shifted by a constant so that it vanishes at a random point p of the box; (surface, p)."""
    i, j, k = np.indices(shape)
    allowed = i + j + k <= cap
    c = np.where(allowed & (rng.random(shape) < 0.6), rng.uniform(-1, 1, shape), 0.0)
    top = [(shape[0] - 1, 0, 0), (0, shape[1] - 1, 0), (0, 0, shape[2] - 1)]
    for index in top:  # each axis's highest power is present
        c[index] = rng.choice([-1, 1]) * rng.uniform(0.3, 1.0)
    if cap == sum(shape) - 3:  # uncapped: the full tensor-product term too
        c[tuple(n - 1 for n in shape)] = rng.uniform(0.3, 1.0)
    lo, hi = np.array(BOX[0]), np.array(BOX[1])
    p = lo + rng.uniform(0.25, 0.75, 3) * (hi - lo)
    surface = waveiso.AlgebraicSurface(c, box=BOX)
    c[0, 0, 0] -= float(surface.evaluate(p[None])[0])
    return waveiso.AlgebraicSurface(c, box=BOX), p


def camera_on(rng: np.random.Generator, p: np.ndarray, inside: bool, size: tuple[int, int]) -> waveiso.Camera:
    """A camera looking at p: from a random point inside the box, or from 1.8 box diagonals away
    with a field of view that holds the whole box."""
    lo, hi = np.array(BOX[0]), np.array(BOX[1])
    if inside:
        eye = p
        while np.linalg.norm(eye - p) < 0.3:
            eye = lo + rng.uniform(0.1, 0.9, 3) * (hi - lo)
        fov = 60.0
    else:
        direction = rng.normal(size=3)
        eye = (lo + hi) / 2 + 1.8 * np.linalg.norm(hi - lo) * direction / np.linalg.norm(direction)
        fov = 24.0
    return waveiso.Camera(eye=tuple(eye), target=tuple(p), up=(0, 0, 1), fov_y=fov, width=size[0], height=size[1])


@pytest.mark.parametrize("name", list(CASES))
def test01_depth_matches_mpmath_roots(name: str) -> None:
    """Exact and frustum methods, the eye outside and inside the box, each on its own random
    camera; stats confirm the axis degrees, and so that the dynamic homogeneous kernel ran."""
    shape, cap, *sizes = CASES[name]
    seed = 2100 + list(CASES).index(name)
    rng = np.random.default_rng(seed)
    surface, p = random_surface(rng, shape, cap)
    assert surface.degree == cap, f"seed={seed}"
    checked = 0
    for inside in (False, True):
        for method in ("exact", "frustum"):
            camera = camera_on(rng, p, inside, sizes[inside])
            stats = surface.render(camera, method=method).stats
            assert stats["axis_degrees"] == tuple(n - 1 for n in shape) and stats["surface_degree"] == cap
            if method == "exact":
                assert (stats["composition"], stats["degree"]) == ("homogeneous", cap), stats
            n = check_against_mpmath(surface, camera, method=method)
            # the centre of the image looks at p, on the surface: some rays always hit
            assert n > 0, f"seed={seed}, {method}, inside={inside}: no hit checked"
            checked += n
    assert checked >= sizes[1][0] * sizes[1][1], f"seed={seed}: only {checked} hits checked"


@pytest.mark.parametrize("name", list(CASES))
def test02_compositions_and_methods_agree(name: str) -> None:
    """On larger images (no mpmath): the homogeneous composition, the tensor one (ray degree 3D,
    12..18, the same polynomial degree-elevated) and the frustum form draw the same surface.
    Grazing rays near silhouettes may go either way, and the degree-elevated tensor form is
    worse conditioned: allowed on 1 % of the hits, as in test_20's test04 and test05."""
    shape, cap, *_ = CASES[name]
    seed = 2200 + list(CASES).index(name)
    rng = np.random.default_rng(seed)
    surface, p = random_surface(rng, shape, cap)
    for inside in (False, True):
        camera = camera_on(rng, p, inside, (48, 36))
        ref = surface.render(camera, composition="homogeneous")
        assert ref.stats["hits"] > 100, f"seed={seed}, inside={inside}: {ref.stats['hits']} hits"
        for kwargs in ({"composition": "tensor"}, {"method": "frustum"}):
            frame = surface.render(camera, **kwargs)
            if "composition" in kwargs:
                assert frame.stats["degree"] == 3 * max(shape) - 3, frame.stats
            both = ref.mask & frame.mask
            label = f"seed={seed}, inside={inside}, {kwargs}"
            assert np.count_nonzero(ref.mask != frame.mask) <= both.sum() // 100, label
            assert np.count_nonzero(np.abs(ref.depth[both] - frame.depth[both]) > 1e-3) <= both.sum() // 100, label
