"""Rendered first hits on real and generated volumes, where no closed form exists:

* Bucky (32^3 uint8 from the shared data, iso 51, anisotropic spacing and an offset origin)
  against an independent dense-sampling reference: scipy map_coordinates every 0.02 world units
  along a few hundred pixel rays, the first sign change bisected 40 times.
* Every composition x root finder against a float64-tolerance reference on the Marschner-Lobb
  signal, which is badly undersampled on purpose: many thin, curved features; that reference,
  and every setting on a subset of its pixels, against the same dense sampling.

The dense reference can only miss a crossing (one thinner than its step), never invent one, so
the renderer's hit must never lie beyond the reference's, and each renderer hit must lie on the
surface: |F(hit) - iso| is float32-small.
"""

from __future__ import annotations

import numpy as np
import pytest
from render_reference import camera_rays, dense_first_hit, field, to_index

import waveiso
from waveiso.raw import read_raw
from waveiso.volumes import MARSCHNER_LOBB_ISO, marschner_lobb

BUCKY = "bucky_32x32x32_uint8.raw"
BUCKY_ISO = 51.0
SPACING = (1.0, 1.1, 0.9)
ORIGIN = (2.0, -3.0, 1.0)
# Depth agreement with the reference (world units): the reference's bisection is exact to 1e-12;
# the renderer's float32 roots (cell tolerance 1e-5) gave <= 2.5e-5 here. Asserted: 2e-4.
DEPTH_TOL = 2e-4
# |F(hit) - iso| at the renderer's hits: float32 positions times |grad F| (<= ~60 per voxel here)
# gave <= 3e-4. Asserted: 3e-3 (of a 0..255 range).
FIELD_TOL = 3e-3
# Pixels allowed to disagree in hit/miss: tangential contacts along the silhouette (0 seen).
ALLOWED_MISMATCH = 2


@pytest.fixture
def bucky_samples(shared_data) -> np.ndarray:
    return read_raw(shared_data / BUCKY)


@pytest.mark.parametrize("degree", [1, 2, 3])
def test01_bucky_against_dense_sampling(bucky_samples: np.ndarray, degree: int) -> None:
    seed = 6100 + degree
    volume = waveiso.Volume(bucky_samples, spacing=SPACING, origin=ORIGIN)
    camera = waveiso.Camera.framing(volume, width=160, height=120, radius=20.0)
    frame = waveiso.Renderer(volume, degree).render(camera, iso=BUCKY_ISO)
    eye, dirs = camera_rays(camera)
    # 200 pixels the renderer says hit, 100 it says miss (silhouette pixels included by chance).
    rng = np.random.default_rng(seed)
    hits, misses = np.flatnonzero(frame.mask), np.flatnonzero(~frame.mask)
    assert len(hits) > 2000 and len(misses) > 2000, f"seed={seed}: the view shows too little"
    pixels = np.concatenate([rng.choice(hits, 200, replace=False), rng.choice(misses, 100, replace=False)])
    d_world = dirs.reshape(-1, 3)[pixels]
    d_index = d_world / np.asarray(SPACING)  # t stays the world distance
    samples = bucky_samples.astype(np.float64)
    reference = dense_first_hit(samples, to_index(eye, SPACING, ORIGIN), d_index, BUCKY_ISO, degree, step=0.02)
    got = frame.depth.reshape(-1)[pixels].astype(np.float64)
    label = f"seed={seed} degree={degree}"

    mismatch = np.isfinite(reference) != np.isfinite(got)
    assert mismatch.sum() <= ALLOWED_MISMATCH, f"{label}: {mismatch.sum()} of 300 rays differ in hit/miss"
    both = np.isfinite(reference) & np.isfinite(got)
    assert both.sum() >= 190, f"{label}: only {both.sum()} common hits"
    # Never beyond a crossing that the reference found; equal where both found the same one.
    assert np.all(got[both] <= reference[both] + DEPTH_TOL), f"{label}: a crossing before the renderer's hit"
    err = np.abs(got[both] - reference[both])
    assert err.max() <= DEPTH_TOL, f"{label}: depth differs by up to {err.max():.3g}"
    # The renderer's hits lie on the surface.
    found = np.isfinite(got)
    at = to_index(eye, SPACING, ORIGIN) + got[found, None] * d_index[found]
    off = np.abs(field(samples, at, degree) - BUCKY_ISO).max()
    assert off <= FIELD_TOL, f"{label}: |F(hit) - iso| up to {off:.3g}"


@pytest.fixture(scope="module")
def marschner_lobb_scene() -> tuple[waveiso.Renderer, waveiso.Camera]:
    volume = waveiso.Volume(marschner_lobb(41))
    return waveiso.Renderer(volume), waveiso.Camera.framing(volume, width=128, height=96, radius=22.0)


# Tolerances against the reference (RF, tolerance 1e-7): measured maxima of LR81, RF and Sturm
# with every composition <= 4.6e-5 world units (voxels), 0 hit/miss differences; MR07 stops at
# its knot-storage cap (roots/mr07.h: not certified) and was off by up to 0.056 (99th percentile
# 4.2e-3), also 0 differences in hit/miss.
AGREE = {"lr81": (2e-4, 2e-4), "rf": (2e-4, 2e-4), "sturm": (2e-4, 2e-4), "mr07": (0.25, 2e-2)}  # max, 99th pct


@pytest.mark.parametrize("degree", [1, 2, 3])
def test02_all_compositions_and_root_finders_agree(marschner_lobb_scene, degree: int) -> None:
    renderer, camera = marschner_lobb_scene
    reference = renderer.render(camera, iso=MARSCHNER_LOBB_ISO, degree=degree, composition="sb2", rootfinder="rf",
                                tolerance=1e-7)
    assert reference.stats["hits"] > 3000
    # The reference frame itself, and through it every setting, against the independent dense
    # sampling on 150 pixels it says hit and 50 it says miss: DEPTH_TOL and ALLOWED_MISMATCH as
    # for Bucky (observed: 0 differences in hit/miss, reference within 1.9e-5 of the dense hits).
    seed = 6200 + degree
    rng = np.random.default_rng(seed)
    pixels = np.concatenate([rng.choice(np.flatnonzero(reference.mask), 150, replace=False),
                             rng.choice(np.flatnonzero(~reference.mask), 50, replace=False)])
    eye, dirs = camera_rays(camera)
    samples = marschner_lobb(41)  # the scene's volume: spacing 1, origin 0
    dense = dense_first_hit(samples, to_index(eye, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0)), dirs.reshape(-1, 3)[pixels],
                            MARSCHNER_LOBB_ISO, degree, step=0.02)

    def against_dense(frame: waveiso.Frame, worst: float, label: str) -> None:
        got = frame.depth.reshape(-1)[pixels].astype(np.float64)
        mismatch = np.isfinite(dense) != np.isfinite(got)
        assert mismatch.sum() <= ALLOWED_MISMATCH, f"seed={seed} {label}: {mismatch.sum()} of 200 rays differ (dense)"
        both = np.isfinite(dense) & np.isfinite(got)
        err = np.abs(got[both] - dense[both])
        assert err.max() <= worst + DEPTH_TOL, f"seed={seed} {label}: depth differs from dense by up to {err.max():.3g}"

    against_dense(reference, 0.0, f"degree {degree}, reference")
    for composition in waveiso.COMPOSITIONS:
        for rootfinder in waveiso.ROOT_FINDERS:
            frame = renderer.render(camera, iso=MARSCHNER_LOBB_ISO, degree=degree, composition=composition,
                                    rootfinder=rootfinder)
            label = f"degree {degree}, {composition} + {rootfinder}"
            assert (frame.stats["composition"], frame.stats["rootfinder"]) == (composition, rootfinder)
            mismatch = np.sum(frame.mask != reference.mask)
            assert mismatch <= ALLOWED_MISMATCH, f"{label}: {mismatch} pixels differ in hit/miss"
            both = frame.mask & reference.mask
            err = np.abs(frame.depth[both] - reference.depth[both])
            worst, p99 = AGREE[rootfinder]
            assert err.max() <= worst and np.quantile(err, 0.99) <= p99, (
                f"{label}: depth differs by up to {err.max():.3g} (99th percentile {np.quantile(err, 0.99):.3g})")
            against_dense(frame, worst, label)  # its agreement with the reference, plus the reference's


def test03_root_finder_accuracy_knobs(marschner_lobb_scene) -> None:
    """Fixed-iteration mode (tolerance 0) is selectable and reported; more iterations, and a
    tighter tolerance, move the hits towards the reference."""
    renderer, camera = marschner_lobb_scene
    reference = renderer.render(camera, iso=MARSCHNER_LOBB_ISO, rootfinder="rf", tolerance=1e-7)
    errors = {}
    for iterations, tolerance in ((2, 0.0), (5, 0.0), (5, 1e-1), (5, 1e-3), (5, 1e-6)):
        frame = renderer.render(camera, iso=MARSCHNER_LOBB_ISO, iterations=iterations, tolerance=tolerance)
        assert frame.stats["iterations"] == iterations and frame.stats["tolerance"] == pytest.approx(tolerance)
        both = frame.mask & reference.mask
        errors[(iterations, tolerance)] = np.abs(frame.depth[both] - reference.depth[both]).max()
    assert errors[(5, 1e-6)] <= errors[(5, 1e-3)] and errors[(5, 1e-6)] <= 2e-4, errors
    # Strictly, by a factor 100: a tolerance of 0.1 in s (cells of one voxel) leaves errors of
    # that order (observed 0.25) where 1e-6 reaches float32 accuracy (7.6e-6); LR81 converges
    # quadratically, so 2 iterations stop far short of 5 (observed 0.14 against 1.5e-5).
    assert 100 * errors[(5, 1e-6)] < errors[(5, 1e-1)], errors
    assert 100 * errors[(5, 0.0)] < errors[(2, 0.0)], errors


def test04_bucky_thread_count_invariance(bucky_samples: np.ndarray) -> None:
    volume = waveiso.Volume(bucky_samples)
    camera = waveiso.Camera.framing(volume, width=160, height=120, radius=20.0)
    for method in waveiso.METHODS:
        frames = [waveiso.Renderer(volume, 3, threads=n).render(camera, iso=BUCKY_ISO, method=method)
                  for n in (1, 2, 5)]
        for f in frames[1:]:
            for name in ("depth", "normal", "image"):
                assert np.array_equal(getattr(f, name), getattr(frames[0], name)), (method, name)
