"""Multiresolution rendering from Python (issue 4): Renderer(levels=) and render(lod=ε), the
level image, the stats, incremental frames, and bad input. The wavelet mathematics itself
(perfect reconstruction, subdivision, crack-freeness against a masked double synthesis) is
tested in C++ (tests/cpp/test_wavelet.cpp); here: the same guarantees through the public API."""

from __future__ import annotations

import math

import numpy as np
import pytest
from render_reference import camera_rays, field
from scipy.ndimage import correlate1d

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
    small = waveiso.Volume(np.arange(1000, dtype=np.float32).reshape(10, 10, 10))  # levels 1..3, none by default
    with pytest.raises(ValueError, match=r"^lod: this renderer has no wavelet levels \(by default a 10x10x10 volume "
                                         r"gets none\); create it with levels=1..3 or render with lod=None$"):
        waveiso.Renderer(small).render(camera(), iso=500.5, lod=0.1)
    tiny = waveiso.Volume(np.arange(8, dtype=np.float32).reshape(2, 2, 2))
    with pytest.raises(ValueError, match=r"^lod: a 2x2x2 volume is too small for a wavelet hierarchy \(it needs 3 "
                                         r"samples along an axis\); render it with lod=None$"):
        waveiso.Renderer(tiny).render(camera(), iso=3.5, lod=0.1)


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
    # Per pixel: each frame's root within the cell tolerance (in s, over a segment <= sqrt(3)
    # voxels) of its own polynomial's; the reconstructed float32 coefficients differ from the
    # samples by rounding, ~eps32 max|F| per pass (levels x 3 separable passes, eps/2 each), which
    # moves the surface by that over |grad F| = 1 (a distance) and the depth by that over cos(θ),
    # θ between the ray and the sphere's normal; plus one float32 ulp of each depth. Observed:
    # <= 0.18 of it, 6.9e-5 at most (bounds 5.5e-5 .. 6.1e-4 per pixel, median 6e-5).
    eye, dirs = camera_rays(camera())
    tol = waveiso.render_defaults()["tolerance"]
    hit = eye + plain.depth[both, None].astype(np.float64) * dirs[both]
    normal = (hit - CENTRE) / np.linalg.norm(hit - CENTRE, axis=1, keepdims=True)
    cos = np.abs(np.einsum("ij,ij->i", normal, dirs[both]))
    eta = 1.5 * r.levels * np.finfo(np.float32).eps * float(ball().max())
    bound = 2 * math.sqrt(3) * tol + eta / cos + 2 * np.spacing(plain.depth[both])
    err = np.abs(full.depth[both].astype(np.float64) - plain.depth[both])
    worst = int(np.argmax(err / bound))
    assert np.all(err <= bound), f"degree {degree}: |depth difference| {err[worst]:.3g} > {bound[worst]:.3g}"
    assert np.all(full.level[full.mask] == 0) and np.all(full.level[~full.mask] == waveiso.NO_LEVEL)
    assert plain.stats["lod"] is None and np.all(plain.level[plain.mask] == 0)


def test05_mixed_levels_stats_and_level_image() -> None:
    # A ball large against the chunks (8 level-0 nodes, 16 at level 1), seen from near one side:
    # its near half renders at level 0, its far half coarser.
    n, c, radius = 64, np.array([31.5, 32.2, 30.8]), 24.0
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float64)
    samples = np.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2).astype(np.float32)
    vol = waveiso.Volume(samples)
    cam = waveiso.Camera(eye=(-25.0, 20.0, 45.0), target=tuple(c), up=(0, 0, 1), fov_y=50.0, width=96, height=72)
    r = waveiso.Renderer(vol, degree=3)
    f = r.render(cam, iso=radius, lod=0.1)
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
    # max over the coarse pixels only (the median above is mostly level-0 pixels, equal by construction)
    check_coarse_hits(samples, r, cam, radius, 0.1, f, plain)


# DESIGN §6 analysis low-pass of degree 3, CDF(4,2) (coarse node m on fine node 2m): an
# independent numpy version of the hierarchy's coarse levels, to bound what coarse levels may
# move the surface by.
ANALYSIS_LOW_PASS_3 = np.array([3.0, -12.0, 5.0, 40.0, 5.0, -12.0, 3.0]) / 32.0


def coarse_fields(samples: np.ndarray, levels: int, pad: int = 32) -> list:
    """Level l's coefficients (l = 0..levels) of the clamped volume, padded by `pad` nodes."""
    out = [np.pad(samples.astype(np.float64), pad, mode="edge")]  # the clamp of DESIGN §1
    for _ in range(levels):
        a = out[-1]
        for axis in range(3):
            a = correlate1d(a, ANALYSIS_LOW_PASS_3, axis=axis, mode="nearest")
            a = np.take(a, np.arange(0, a.shape[axis], 2), axis=axis)
        out.append(a)
    return out


def coarse_field(levels: list, level: int, points: np.ndarray, pad: int = 32) -> np.ndarray:
    """The level's cubic B-spline at fine index-space points (x, y, z)."""
    return field(levels[level], (points + pad) / 2.0**level, 3)


def check_coarse_hits(vol_samples: np.ndarray, r: waveiso.Renderer, cam: waveiso.Camera, iso: float, eps: float,
                      frame: waveiso.Frame, plain: waveiso.Frame) -> None:
    """Pixels rendered at coarse levels lie on the multiresolution surface, which may differ from
    the full-resolution one by the details it masks. Every chunk of the coarsest level is active
    here (a node's diameter over ε exceeds every distance from the eye to the volume), so at most the
    details of levels 1 .. L-1 are masked: the rendered field is F_0 less part of them, within
    Δ = sup|F_1 - F_0| + ... + sup|F_{L-1} - F_0| of F_0 on the surface (sup over the plain
    frame's hits; F_l the independent numpy levels above, checked against the coarsest frame; an
    envelope rather than a proof, since a partial mask could overshoot a full one).
    So along each coarse pixel's ray, F_0 stays within Δ + η of iso between the plain depth and
    the lod depth (for this distance field |grad F| = 1: the depth error over the normal is at
    most Δ + η). η: the root tolerance over a level-(L-1) cell's segment, 2^(L-1) sqrt(3) tol,
    times |grad F|, plus float32 rounding of the levels (~ L eps max|F|). Observed here: F_0
    within 8.8e-4 of iso (depth errors up to 0.018 on grazing rays), Δ + η = 0.082."""
    eye, dirs = camera_rays(cam)
    levels = coarse_fields(vol_samples, r.levels)
    tol = waveiso.render_defaults()["tolerance"]
    node_diameter = 2**r.levels * math.sqrt(3.0)  # of the coarsest level, unit spacing
    corners = np.array(np.meshgrid(*[[0.0, n - 1.0] for n in vol_samples.shape[::-1]])).reshape(3, -1).T
    assert node_diameter / eps > np.linalg.norm(corners - eye, axis=1).max()
    # The numpy coarsest level is the renderer's: its hits lie on F_L = iso, up to the root
    # tolerance over a level-L segment (times |grad F| = 1), doubled for float32 rounding.
    # Observed 6.2e-6 of the 2.8e-4 (a level off by half a fine node would give ~0.5).
    coarsest = r.render(cam, iso=iso, lod=1e6)
    assert coarsest.mask.sum() > 1000 and np.all(coarsest.level[coarsest.mask] == r.levels)
    at = eye + coarsest.depth[coarsest.mask, None] * dirs[coarsest.mask]
    off = np.abs(coarse_field(levels, r.levels, at) - iso).max()
    assert off <= 2 * 2**r.levels * math.sqrt(3) * tol, f"numpy level {r.levels} is not the renderer's: {off:.3g}"

    surface = eye + plain.depth[plain.mask, None] * dirs[plain.mask]
    f0 = coarse_field(levels, 0, surface)
    delta = sum(np.abs(coarse_field(levels, level, surface) - f0).max() for level in range(1, r.levels))
    eta = 2 ** (r.levels - 1) * math.sqrt(3) * tol + r.levels * np.finfo(np.float32).eps * float(vol_samples.max())
    coarse = frame.mask & plain.mask & (frame.level > 0)
    assert coarse.sum() > 300, f"only {coarse.sum()} coarse pixels"
    t = np.linspace(plain.depth[coarse], frame.depth[coarse], 9, axis=1).astype(np.float64)  # (pixels, 9)
    along = eye + t[..., None] * dirs[coarse][:, None, :]
    off = np.abs(coarse_field(levels, 0, along.reshape(-1, 3)) - iso).reshape(t.shape).max(axis=1)
    worst = int(np.argmax(off))
    depth_error = np.abs(frame.depth[coarse] - plain.depth[coarse])
    assert off[worst] <= delta + eta, (f"a coarse pixel's hit lies {off[worst]:.3g} off the surface in F "
                                       f"(bound {delta + eta:.3g}), depth error {depth_error[worst]:.3g}")


def test06_incremental_frames_and_threads(volume: waveiso.Volume) -> None:
    r = waveiso.Renderer(volume, degree=2)
    first = r.render(camera(), iso=RADIUS, lod=0.0375)
    again = r.render(camera(), iso=RADIUS, lod=0.0375)
    assert first.stats["chunks_reconstructed"] > 0 and again.stats["chunks_reconstructed"] == 0
    assert again.stats["hierarchy_built"] is False
    np.testing.assert_array_equal(first.depth, again.depth)
    other = r.render(camera(), iso=RADIUS, lod=0.0375, threads=1)
    np.testing.assert_array_equal(first.depth, other.depth)
    # a fresh renderer reaches the same frame from scratch after the camera moved
    r.render(camera(eye=(-28.0, 9.0, 33.0)), iso=RADIUS, lod=0.0375)
    back = r.render(camera(), iso=RADIUS, lod=0.0375)
    np.testing.assert_array_equal(first.depth, back.depth)


def test07_coarser_with_larger_epsilon(volume: waveiso.Volume) -> None:
    r = waveiso.Renderer(volume, degree=3)
    fractions = [r.render(camera(), iso=RADIUS, lod=e).stats["active_fraction"] for e in (0.0, 0.0625, 0.125, 1e6)]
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
    coarse = r.render(cam, iso=20, lod=0.0125)
    assert coarse.stats["active_fraction"] < 0.5 and coarse.stats["hits"] > 0.5 * plain.stats["hits"]


def test09_cli(tmp_path) -> None:
    import json
    import subprocess
    import sys

    raw = tmp_path / f"ball_{N}x{N}x{N}_float32.raw"
    ball().tofile(raw)
    from PIL import Image

    out, levels, stats = tmp_path / "b.png", tmp_path / "levels.png", tmp_path / "b.json"
    run = subprocess.run([sys.executable, "-m", "waveiso", "render", str(raw), "--iso", str(RADIUS), "--size", "64x48",
                          "--lod", "0.0625", "--levels", "2", "--level-image", str(levels), "-o", str(out),
                          "--stats", str(stats)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "% of chunks active" in run.stdout
    legend = run.stdout.splitlines()[-1]  # each level's tint and share of the hits, as in the stats
    report = json.loads(stats.read_text())
    import waveiso.render

    names = waveiso.render.LEVEL_COLOUR_NAMES
    level = np.array(Image.open(levels))[..., 3] > 0  # the hits
    prefix = "  level image, the hits by wavelet level (0: full resolution): "
    assert legend.startswith(prefix), legend
    shares = {int(part.split()[0]): (part.split()[1], part.split()[2]) for part in legend[len(prefix):].split(", ")}
    assert set(shares) <= {0, 1, 2} and len(shares) >= 2 and level.sum() == report["hits"], legend
    assert all(name == names[k] and name_share.endswith("%") for k, (name, name_share) in shares.items())
    assert report["lod"] == 0.0625 and report["levels"] == 2 and report["outputs"]["level_image"] == str(levels)
    assert levels.read_bytes().startswith(b"\x89PNG") and out.read_bytes().startswith(b"\x89PNG")
    # --background makes both images opaque, the level image's misses of that colour as well
    run = subprocess.run([sys.executable, "-m", "waveiso", "render", str(raw), "--iso", str(RADIUS), "--size", "64x48",
                          "--lod", "0.0625", "--levels", "2", "--level-image", str(levels), "-o", str(out),
                          "--background", "1", "0.5", "0"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr

    image, level_image = (np.asarray(Image.open(path)) for path in (out, levels))
    assert image.shape == level_image.shape == (48, 64, 3)
    misses = np.all(image == (255, 128, 0), axis=-1)
    assert 0 < misses.sum() < misses.size and np.all(level_image[misses] == (255, 128, 0))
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
