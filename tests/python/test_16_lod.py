"""Multiresolution rendering from Python (issue 4): Renderer(levels=) and render(lod=ε), the
level image, the stats, incremental frames, and bad input. The wavelet mathematics itself
(perfect reconstruction, subdivision, crack-freeness against a masked double synthesis) is
tested in C++ (tests/cpp/test_wavelet.cpp); here: the same guarantees through the public API."""

from __future__ import annotations

import math

import numpy as np
import pytest

import waveiso

N = 40
CENTRE = np.array([19.3, 20.6, 18.4])  # (x, y, z), index space
RADIUS = 11.0
LOD_KEYS = {"lod", "levels", "reconstruct_ms", "render_ms", "chunks_total", "chunks_active", "active_fraction",
            "chunks_reconstructed", "chunks_valid", "chunk", "hierarchy_build_ms", "hierarchy_built",
            "hierarchy_bytes", "reconstruction_bytes", "bytes_per_voxel"}


def ball(n: int = N) -> np.ndarray:
    """Distance to CENTRE: not a polynomial, so coarse levels really differ from level 0."""
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float64)
    return np.sqrt((x - CENTRE[0]) ** 2 + (y - CENTRE[1]) ** 2 + (z - CENTRE[2]) ** 2).astype(np.float32)


@pytest.fixture(scope="module")
def volume() -> waveiso.Volume:
    return waveiso.Volume(ball())


def camera(eye=(-30.0, 5.0, 35.0), size=(96, 72)) -> waveiso.Camera:
    return waveiso.Camera(eye=eye, target=tuple(CENTRE), up=(0, 0, 1), fov_y=40.0, width=size[0], height=size[1])


def test01_levels_default_and_bounds(volume: waveiso.Volume) -> None:
    r = waveiso.Renderer(volume)
    assert r.levels == 2  # 2^2 ≈ 39 / 8: the coarsest level is about one chunk
    assert waveiso.Renderer(volume, levels=0).levels == 0
    with pytest.raises(ValueError, match=r"levels: expected 0\.\.5 wavelet levels for a 40x40x40 volume"):
        waveiso.Renderer(volume, levels=6)
    with pytest.raises(ValueError, match="levels"):
        waveiso.Renderer(volume, levels=-1)
    with pytest.raises(TypeError, match="levels"):
        waveiso.Renderer(volume, levels=1.5)
    tiny = waveiso.Volume(np.zeros((2, 2, 2), np.float32))
    assert waveiso.Renderer(tiny).levels == 0  # too small for a wavelet level: plain rendering only


@pytest.mark.parametrize("lod", [-0.1, math.nan, math.inf])
def test02_bad_lod(volume: waveiso.Volume, lod: float) -> None:
    with pytest.raises(ValueError, match="lod: expected a finite threshold"):
        waveiso.Renderer(volume).render(camera(), iso=RADIUS, lod=lod)


def test03_lod_without_levels(volume: waveiso.Volume) -> None:
    with pytest.raises(ValueError, match=r"no wavelet levels \(levels=0\)"):
        waveiso.Renderer(volume, levels=0).render(camera(), iso=RADIUS, lod=0.1)
    with pytest.raises(TypeError, match="lod"):
        waveiso.Renderer(volume).render(camera(), iso=RADIUS, lod="fine")


@pytest.mark.parametrize("degree", [1, 2, 3])
def test04_full_resolution_equals_plain(volume: waveiso.Volume, degree: int) -> None:
    r = waveiso.Renderer(volume, degree=degree)
    plain = r.render(camera(), iso=RADIUS)
    full = r.render(camera(), iso=RADIUS, lod=0.0)
    assert full.stats["chunks_active"] == full.stats["chunks_total"] > 0
    assert full.stats["active_fraction"] == 1.0
    assert (plain.mask != full.mask).sum() <= 2  # float rounding of the reconstruction at silhouettes
    both = plain.mask & full.mask
    assert both.sum() > 1000
    np.testing.assert_allclose(full.depth[both], plain.depth[both], atol=1e-3)
    assert np.all(full.level[full.mask] == 0) and np.all(full.level[~full.mask] == waveiso.NO_LEVEL)
    assert plain.stats["lod"] is None and np.all(plain.level[plain.mask] == 0)


def test05_mixed_levels_stats_and_level_image() -> None:
    # A ball large against the chunks (8 level-0 nodes, 16 at level 1), seen from near one side:
    # its near half renders at level 0, its far half coarser.
    n, c, radius = 64, np.array([31.5, 32.2, 30.8]), 24.0
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float64)
    vol = waveiso.Volume(np.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2).astype(np.float32))
    cam = waveiso.Camera(eye=(-25.0, 20.0, 45.0), target=tuple(c), up=(0, 0, 1), fov_y=50.0, width=96, height=72)
    r = waveiso.Renderer(vol, degree=3)
    f = r.render(cam, iso=radius, lod=0.8)
    assert LOD_KEYS <= f.stats.keys()
    assert 0.0 < f.stats["active_fraction"] < 1.0
    assert f.stats["hierarchy_built"] is True and f.stats["hierarchy_build_ms"] > 0
    assert f.level.dtype == np.uint8 and f.level.shape == f.depth.shape
    assert {0, 1} <= set(np.unique(f.level[f.mask]).tolist())
    img = f.level_image()
    assert img.shape == f.image.shape and img.dtype == np.uint8
    assert np.array_equal(img[..., 3], f.image[..., 3])
    coarse = f.mask & (f.level > 0)
    assert not np.array_equal(img[coarse, :3], f.image[coarse, :3])  # tinted
    # a closed surface stays closed: rays through the middle of the ball all hit
    d = cam.directions()
    o = np.array(cam.eye) - c
    b = d @ o
    deep = b * b - (o @ o - radius**2) > 100.0  # chords longer than 20 voxels
    assert deep.sum() > 1000 and f.mask[deep].all()
    # and stays near the full-resolution surface (the coarse approximation moves it a little)
    plain = r.render(cam, iso=radius)
    both = plain.mask & f.mask
    assert np.median(np.abs(f.depth[both] - plain.depth[both])) < 0.5


def test06_incremental_frames_and_threads(volume: waveiso.Volume) -> None:
    r = waveiso.Renderer(volume, degree=2)
    first = r.render(camera(), iso=RADIUS, lod=0.3)
    again = r.render(camera(), iso=RADIUS, lod=0.3)
    assert first.stats["chunks_reconstructed"] > 0 and again.stats["chunks_reconstructed"] == 0
    assert again.stats["hierarchy_built"] is False
    np.testing.assert_array_equal(first.depth, again.depth)
    other = r.render(camera(), iso=RADIUS, lod=0.3, threads=1)
    np.testing.assert_array_equal(first.depth, other.depth)
    # a fresh renderer reaches the same frame from scratch after the camera moved
    r.render(camera(eye=(-28.0, 9.0, 33.0)), iso=RADIUS, lod=0.3)
    back = r.render(camera(), iso=RADIUS, lod=0.3)
    np.testing.assert_array_equal(first.depth, back.depth)


def test07_coarser_with_larger_epsilon(volume: waveiso.Volume) -> None:
    r = waveiso.Renderer(volume, degree=3)
    fractions = [r.render(camera(), iso=RADIUS, lod=e).stats["active_fraction"] for e in (0.0, 0.5, 1.0, 1e6)]
    assert fractions == sorted(fractions, reverse=True) and fractions[0] == 1.0 and fractions[-1] == 0.0
    coarsest = r.render(camera(), iso=RADIUS, lod=1e6)
    assert coarsest.stats["hits"] > 1000 and np.all(coarsest.level[coarsest.mask] == r.levels)


def test08_real_volume(shared_data) -> None:
    raw = shared_data / "hydrogen_atom_zfp8lossy_128x128x128_uint8.raw.gz"
    vol = waveiso.load(raw)
    r = waveiso.Renderer(vol, degree=3)
    assert r.levels == 4
    cam = waveiso.Camera.framing(vol, width=128, height=96)
    plain = r.render(cam, iso=20)
    full = r.render(cam, iso=20, lod=0.0)
    # Reconstructed float32 coefficients differ from the samples by rounding (about 1e-6 of the
    # range), which can flip a grazing ray between two sheets of the surface: a few pixels only.
    assert (plain.mask != full.mask).sum() <= 0.002 * plain.mask.size
    both = plain.mask & full.mask
    off = np.abs(full.depth[both] - plain.depth[both]) > 2e-3
    assert off.sum() <= 0.002 * both.sum(), off.sum()
    coarse = r.render(cam, iso=20, lod=0.1)
    assert coarse.stats["active_fraction"] < 0.5 and coarse.stats["hits"] > 0.5 * plain.stats["hits"]


def test09_cli(tmp_path) -> None:
    import json
    import subprocess
    import sys

    raw = tmp_path / f"ball_{N}x{N}x{N}_float32.raw"
    ball().tofile(raw)
    out, levels, stats = tmp_path / "b.png", tmp_path / "levels.png", tmp_path / "b.json"
    run = subprocess.run([sys.executable, "-m", "waveiso", "render", str(raw), "--iso", str(RADIUS), "--size", "64x48",
                          "--lod", "0.5", "--levels", "2", "--level-image", str(levels), "-o", str(out),
                          "--stats", str(stats)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "% of chunks active" in run.stdout
    report = json.loads(stats.read_text())
    assert report["lod"] == 0.5 and report["levels"] == 2 and report["outputs"]["level_image"] == str(levels)
    assert levels.read_bytes().startswith(b"\x89PNG") and out.read_bytes().startswith(b"\x89PNG")
    bad = subprocess.run([sys.executable, "-m", "waveiso", "render", str(raw), "--iso", "1", "--lod", "-1",
                          "-o", str(tmp_path / "x.png")], capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "--lod: expected a finite threshold" in bad.stderr
    assert not (tmp_path / "x.png").exists()
    bad = subprocess.run([sys.executable, "-m", "waveiso", "render", str(raw), "--iso", "1", "--levels", "9",
                          "-o", str(tmp_path / "x.png")], capture_output=True, text=True)
    assert bad.returncode == 2 and "--levels: expected 0..5" in bad.stderr


def test10_leaf_cells_per_kind_of_frame(volume: waveiso.Volume) -> None:
    # By default each kind of frame has the octree leaf size measured best for it; an explicit
    # leaf_cells sets both. Checked on what the size changes, not only on the stats' echo of it:
    # the plain octree's bytes and the lod traversal octree's (in reconstruction_bytes).
    defaults = waveiso.render_defaults()
    assert defaults["leaf_cells"] != defaults["lod_leaf_cells"]

    def frames(**kwargs):
        r = waveiso.Renderer(volume, degree=1, **kwargs)
        return r, r.render(camera(), iso=RADIUS), r.render(camera(), iso=RADIUS, lod=0.0)

    r, plain, lod = frames()
    assert (r.leaf_cells, r.lod_leaf_cells) == (defaults["leaf_cells"], defaults["lod_leaf_cells"])
    assert plain.stats["leaf_cells"] == defaults["leaf_cells"] and lod.stats["leaf_cells"] == defaults["lod_leaf_cells"]
    _, plain_as_plain, lod_as_plain = frames(leaf_cells=defaults["leaf_cells"])
    _, plain_as_lod, lod_as_lod = frames(leaf_cells=defaults["lod_leaf_cells"])
    assert plain.stats["octree_bytes"] == plain_as_plain.stats["octree_bytes"] != plain_as_lod.stats["octree_bytes"]
    assert (lod.stats["reconstruction_bytes"] == lod_as_lod.stats["reconstruction_bytes"]
            != lod_as_plain.stats["reconstruction_bytes"])
    fixed, plain3, lod3 = frames(leaf_cells=3)
    assert fixed.leaf_cells == fixed.lod_leaf_cells == 3
    assert plain3.stats["leaf_cells"] == lod3.stats["leaf_cells"] == 3
