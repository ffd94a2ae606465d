"""The renderer's Python contract (issue 3): Volume, Camera, Renderer.render and the Frame it
returns — types, shapes, dtypes, +inf on a miss, zero-copy arrays, stats, PNG output, backends,
the octree cache and the GIL."""

from __future__ import annotations

import dataclasses
import re
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import require_module
from render_reference import pixel_rays, r2_field, r2_iso

import waveiso

SHAPE = (20, 24, 28)  # (nz, ny, nx)
CENTRE = (13.5, 11.25, 9.5)  # (x, y, z), index space
RADIUS = 6.0
STATS_KEYS = {"render_ms", "rays", "hits", "threads", "degree", "method", "composition", "rootfinder",
              "octree_build_ms", "octree_built", "bytes_per_voxel", "scene_bytes", "volume_bytes", "octree_bytes",
              "iterations", "tolerance", "sampling_step", "bisections", "leaf_cells", "width", "height", "iso",
              "backend", "mrays_per_s", "volume_build_ms"}


@pytest.fixture(scope="module")
def sphere() -> waveiso.Volume:
    return waveiso.Volume(r2_field(SHAPE, CENTRE))


def camera(width: int = 64, height: int = 48, **kwargs) -> waveiso.Camera:
    args = dict(eye=(40.0, -30.0, 25.0), target=(13.5, 11.25, 9.5), up=(0, 0, 1), fov_y=30.0, width=width,
                height=height)
    args.update(kwargs)
    return waveiso.Camera(**args)


def test01_contract_types_shapes_dtypes(sphere: waveiso.Volume) -> None:
    renderer = waveiso.Renderer(sphere, degree=3)
    frame = renderer.render(camera(64, 48), iso=r2_iso(RADIUS, 3), rootfinder="lr81", composition="sb2",
                            method="exact", backend="cpu")
    assert isinstance(frame, waveiso.Frame)
    assert frame.depth.dtype == np.float32 and frame.depth.shape == (48, 64)
    assert frame.normal.dtype == np.float32 and frame.normal.shape == (48, 64, 3)
    assert frame.image.dtype == np.uint8 and frame.image.shape == (48, 64, 4)
    assert isinstance(frame.stats, dict) and STATS_KEYS <= set(frame.stats)
    s = frame.stats
    assert s["rays"] == 64 * 48 and 0 < s["hits"] < s["rays"] and s["render_ms"] > 0
    assert s["hits"] == int(np.isfinite(frame.depth).sum())
    assert (s["degree"], s["method"], s["composition"], s["rootfinder"], s["backend"]) == (3, "exact", "sb2", "lr81",
                                                                                           "cpu")
    assert s["threads"] >= 1 and s["bytes_per_voxel"] >= 4.0 and s["octree_built"] is True
    assert s["cpu_isa"] in ("avx2", "baseline")
    # A miss is +inf, a zero normal and a transparent pixel; a hit is finite, unit, opaque.
    miss = ~np.isfinite(frame.depth)
    assert np.all(np.isposinf(frame.depth[miss])) and not np.isnan(frame.depth).any()
    assert np.all(frame.normal[miss] == 0) and np.all(frame.image[miss] == 0)
    np.testing.assert_allclose(np.linalg.norm(frame.normal[~miss], axis=-1), 1.0, atol=1e-5)
    assert np.all(frame.image[~miss, 3] == 255) and np.all(frame.depth[~miss] > 0)
    assert frame.mask.dtype == bool and np.array_equal(frame.mask, ~miss)


def test02_contract_defaults(sphere: waveiso.Volume) -> None:
    """Every argument beyond camera and iso has the contract's default."""
    a = waveiso.Renderer(sphere).render(camera(), iso=r2_iso(RADIUS, 3))
    b = waveiso.Renderer(sphere, degree=3).render(camera(), r2_iso(RADIUS, 3), "lr81", "sb2", "exact", "cpu")
    assert np.array_equal(a.depth, b.depth) and np.array_equal(a.image, b.image)
    assert (a.stats["degree"], a.stats["rootfinder"], a.stats["composition"]) == (3, "lr81", "sb2")
    volume = waveiso.Volume(np.zeros((2, 2, 2), np.uint8))
    assert volume.spacing == (1.0, 1.0, 1.0) and volume.origin == (0.0, 0.0, 0.0)


def test03_arrays_are_zero_copy_views_of_one_buffer(sphere: waveiso.Volume) -> None:
    frame = waveiso.Renderer(sphere).render(camera(), iso=r2_iso(RADIUS, 3))
    for array in (frame.depth, frame.normal, frame.image):
        assert not array.flags.owndata and array.base is not None and array.flags.c_contiguous
        assert array.flags.writeable
    depth, image = frame.depth, frame.image
    del frame  # the arrays keep the C++ buffers alive on their own
    assert np.isfinite(depth).any() and image[..., 3].max() == 255


def test04_volume_dtypes_and_placement() -> None:
    base = np.arange(3 * 4 * 5).reshape(3, 4, 5)
    for dtype in (np.uint8, np.uint16, np.int16, np.float32, np.float64):
        v = waveiso.Volume(base.astype(dtype), spacing=(0.5, 1, 2), origin=(-1, 0, 3))
        assert v.shape == (3, 4, 5) and v.dtype == np.dtype(dtype).name
        assert v.value_range == (0.0, 59.0) and v.spacing == (0.5, 1.0, 2.0) and v.origin == (-1.0, 0.0, 3.0)
        assert v.bounds == ((-1.0, 0.0, 3.0), (1.0, 3.0, 7.0))
    # Strided views and read-only arrays are fine; the array is not referenced afterwards.
    strided = np.arange(6 * 8 * 10, dtype=np.float32).reshape(6, 8, 10)[::2, ::2, ::2]
    assert waveiso.Volume(strided).value_range == (float(strided.min()), float(strided.max()))
    ro = np.frombuffer(np.zeros(27, np.int16).tobytes(), np.int16).reshape(3, 3, 3)
    assert waveiso.Volume(ro).shape == (3, 3, 3)
    assert "Volume(shape=(3, 4, 5)" in repr(waveiso.Volume(base.astype(np.uint8)))
    # None: the defaults for spacing and origin; a one-line TypeError for the array
    v = waveiso.Volume(base.astype(np.uint8), spacing=None, origin=None)
    assert v.spacing == (1.0, 1.0, 1.0) and v.origin == (0.0, 0.0, 0.0)
    with pytest.raises(TypeError, match=r"^array: expected a numpy array of shape \(nz, ny, nx\) and dtype .*, "
                                        r"got NoneType$"):
        waveiso.Volume(None)


def test05_camera_value_type() -> None:
    cam = waveiso.Camera(eye=np.array([1, 2, 3]), target=[0, 0, 0], up=(0, 0, 1), fov_y=45, width=np.int64(32),
                         height=24)
    assert cam.eye == (1.0, 2.0, 3.0) and cam.target == (0.0, 0.0, 0.0) and isinstance(cam.width, int)
    np.testing.assert_allclose(cam.directions(), pixel_rays(cam.eye, cam.target, cam.up, 45, 32, 24), atol=1e-15)
    assert dataclasses.is_dataclass(cam)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cam.eye = (0, 0, 0)  # frozen
    assert cam.eye == (1.0, 2.0, 3.0)


def test06_framing_sees_the_whole_volume() -> None:
    """Camera.framing fits the box's bounding sphere: every corner projects into the image."""
    volume = waveiso.Volume(np.zeros((10, 20, 40), np.uint8), spacing=(1, 1, 2.5), origin=(5, -3, 0))
    for size in ((64, 48), (48, 64)):
        cam = waveiso.Camera.framing(volume, width=size[0], height=size[1])
        lo, hi = np.array(volume.bounds)
        np.testing.assert_allclose(cam.target, (lo + hi) / 2)
        corners = np.array([[lo[0] if i & 1 else hi[0], lo[1] if i & 2 else hi[1], lo[2] if i & 4 else hi[2]]
                            for i in range(8)])
        forward = np.subtract(cam.target, cam.eye)
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, cam.up)
        right /= np.linalg.norm(right)
        up = np.cross(right, forward)
        rel = corners - cam.eye
        depth = rel @ forward
        tan_y = np.tan(np.radians(cam.fov_y) / 2)
        assert np.all(np.abs(rel @ right / depth) <= tan_y * cam.width / cam.height + 1e-9)
        assert np.all(np.abs(rel @ up / depth) <= tan_y + 1e-9)
    # Looking straight down z, the default up (z) is replaced.
    cam = waveiso.Camera.framing(volume, direction=(0, 0, 1))
    assert cam.up != (0.0, 0.0, 1.0)


def test06a_view_direction() -> None:
    """view_direction: azimuth about up from x (from y where up is x), elevation above the plane
    normal to up; the default view's direction is azimuth -55, elevation 30 with z up."""
    close = np.testing.assert_allclose
    assert waveiso.view_direction(-55, 30) == waveiso.render.DEFAULT_VIEW_DIRECTION
    close(waveiso.view_direction(0, 0), (1, 0, 0), atol=1e-15)
    close(waveiso.view_direction(90, 0), (0, 1, 0), atol=1e-15)
    close(waveiso.view_direction(-90, 0), (0, -1, 0), atol=1e-15)
    close(waveiso.view_direction(123, 90), (0, 0, 1), atol=1e-15)
    close(waveiso.view_direction(0, 0, up=(0, 0, -5)), (1, 0, 0), atol=1e-15)
    close(waveiso.view_direction(90, 0, up=(0, 0, -1)), (0, -1, 0), atol=1e-15)  # counter-clockwise seen from -z
    close(waveiso.view_direction(0, 0, up=(2, 0, 0)), (0, 1, 0), atol=1e-15)
    close(waveiso.view_direction(0, 0, up=(1, 0.005, 0)), (-0.005, 1, 0), atol=1e-4)  # no flip beside x
    close(waveiso.view_direction(0, 0, up=(1e308, 1e308, 0)), (np.sqrt(0.5), -np.sqrt(0.5), 0), atol=1e-15)
    close(waveiso.view_direction(0, 45, up=(0, 1, 0)), (np.sqrt(0.5), np.sqrt(0.5), 0), atol=1e-15)
    for az, el in ((17, -40), (-200, 89), (359, 5)):  # unit length, elevation measured from the plane
        d = np.array(waveiso.view_direction(az, el, up=(1, 2, 3)))
        close(np.linalg.norm(d), 1.0)
        close(np.degrees(np.arcsin(d @ np.array([1, 2, 3]) / np.sqrt(14))), el)
    for args, kind, text in (((0, 91), ValueError, "elevation in [-90, 90]"),
                             ((float("nan"), 0), ValueError, "finite azimuth"),
                             ((0, 0, (0, 0, 0)), ValueError, "up: expected a non-zero vector"),
                             (("north", 0), TypeError, "azimuth: expected a number")):
        with pytest.raises(kind, match=re.escape(text)):
            waveiso.view_direction(*args)


def test06b_a_long_thin_volume_costs_memory_for_its_cells_only() -> None:
    """A rod of 3 x 3 x 2000 samples: its octree's cubic domain has 1024^3 leaves (8.6 GB
    stored densely); stored over the rod's cells, it is a few thousand nodes, and the surface
    (a plane across the rod) is where it should be."""
    k = np.arange(2000, dtype=np.float32)[:, None, None]
    rod = waveiso.Volume(np.broadcast_to(k, (2000, 3, 3)).copy())
    renderer = waveiso.Renderer(rod, degree=1)
    camera = waveiso.Camera(eye=(1.0, 1.0, 1500.7), target=(1.0, 1.0, 0.0), up=(0, 1, 0), fov_y=0.5, width=8,
                            height=6)
    frame = renderer.render(camera, iso=1234.5)  # f = z, so the plane z = 1234.5 (degree 1)
    assert frame.stats["octree_bytes"] < 20_000, frame.stats["octree_bytes"]
    hit = np.isfinite(frame.depth)
    assert hit.any()
    np.testing.assert_allclose(frame.depth[hit] * np.abs(camera.directions()[hit][:, 2]), 1500.7 - 1234.5, rtol=1e-5)


def test07_stats_and_octree_cache(sphere: waveiso.Volume) -> None:
    renderer = waveiso.Renderer(sphere, degree=2, leaf_cells=3)  # not the default
    first = renderer.render(camera(), iso=r2_iso(RADIUS, 2))
    second = renderer.render(camera(), iso=r2_iso(RADIUS, 2))
    assert first.stats["octree_built"] is True and second.stats["octree_built"] is False
    assert first.stats["octree_build_ms"] == second.stats["octree_build_ms"] >= 0
    assert first.stats["leaf_cells"] == 3 and first.stats["degree"] == 2
    other = renderer.render(camera(), iso=r2_iso(RADIUS, 3), degree=3)  # another degree: another octree
    assert other.stats["octree_built"] is True and other.stats["degree"] == 3
    built = renderer.build(1)
    assert built["octree_built"] is True and renderer.build(1)["octree_built"] is False
    voxels = np.prod(SHAPE)
    assert built["bytes_per_voxel"] == pytest.approx((built["volume_bytes"] + built["octree_bytes"]) / voxels)
    assert np.array_equal(first.depth, second.depth)


def test08_frame_png(tmp_path: Path, sphere: waveiso.Volume) -> None:
    frame = waveiso.Renderer(sphere).render(camera(40, 30), iso=r2_iso(RADIUS, 3))
    png = frame._repr_png_()
    assert png.startswith(b"\x89PNG\r\n\x1a\n") and png == frame.png()
    path = frame.save(tmp_path / "frame.png")
    assert path == tmp_path / "frame.png" and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["frame.png"]  # no temporary left behind
    pil = require_module("PIL.Image", "pillow")  # required under CI
    with pil.open(path) as im:
        assert im.size == (40, 30) and im.mode == "RGBA"
        np.testing.assert_array_equal(np.asarray(im), frame.image)
    with pil.open(frame.save(tmp_path / "bg.png", background=(0.2, 0.4, 0.6))) as im:
        rgb = np.asarray(im)
        assert im.mode == "RGB" and np.all(rgb[~frame.mask] == (51, 102, 153))
    assert "40x30" in repr(frame)
    with pytest.raises(ValueError, match="folder"):
        frame.save(tmp_path / "missing" / "x.png")
    with pytest.raises(ValueError, match=r"\.png"):
        frame.save(tmp_path / "x.jpg")


def test09_builtin_png_encoder_matches_pillow(monkeypatch: pytest.MonkeyPatch) -> None:
    """Without Pillow, images are still written (stdlib zlib encoder), pixel for pixel the same."""
    pil = require_module("PIL.Image", "pillow")  # required under CI
    import io

    from waveiso import image

    rgba = np.random.default_rng(9).integers(0, 256, size=(7, 5, 4), dtype=np.uint8)
    monkeypatch.setitem(sys.modules, "PIL", None)  # import PIL now fails
    data = image.encode_png(rgba)
    monkeypatch.undo()
    assert data.startswith(b"\x89PNG\r\n\x1a\n")
    with pil.open(io.BytesIO(data)) as im:
        np.testing.assert_array_equal(np.asarray(im), rgba)


def test10_backends() -> None:
    """backends() always offers the CPU; what else this build and machine run, and the errors for
    what they cannot, are tested in test_40_backends.py."""
    assert waveiso.backends()[0] == "cpu"
    volume = waveiso.Volume(np.zeros((2, 2, 2), np.uint8))
    renderer = waveiso.Renderer(volume)
    with pytest.raises(ValueError, match="backend: expected one of 'cpu', 'cuda', got 'opencl'"):
        renderer.render(camera(), iso=0.5, backend="opencl")


def test11_render_releases_the_gil(sphere: waveiso.Volume) -> None:
    """A Python thread keeps running while a frame renders in another one."""
    renderer = waveiso.Renderer(sphere, threads=1)
    size = (200, 150)  # grown until a frame takes long enough to count ticks during it
    while True:
        cam = camera(*size, fov_y=16.0)
        if renderer.render(cam, iso=r2_iso(RADIUS, 3)).stats["render_ms"] > 50 or size[0] >= 3200:
            break
        size = (2 * size[0], 2 * size[1])
    ticks = []
    done = threading.Event()

    def tick() -> None:
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=tick)
    thread.start()
    try:
        start = time.perf_counter()
        frame = renderer.render(cam, iso=r2_iso(RADIUS, 3))
        end = time.perf_counter()
    finally:
        done.set()
        thread.join()
    during = [t for t in ticks if start < t < end]
    assert frame.stats["render_ms"] > 20, f"a {size} frame is too fast to tell"
    assert len(during) >= 5, f"only {len(during)} ticks during a {frame.stats['render_ms']:.0f} ms render"


def test12_concurrent_renders_are_serialised(sphere: waveiso.Volume) -> None:
    """Two Python threads rendering with one Renderer get the same frames as one thread."""
    renderer = waveiso.Renderer(sphere)
    reference = renderer.render(camera(96, 72), iso=r2_iso(RADIUS, 3)).depth
    results = []

    def work() -> None:
        for _ in range(3):
            results.append(renderer.render(camera(96, 72), iso=r2_iso(RADIUS, 3)).depth)

    threads = [threading.Thread(target=work) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 6 and all(np.array_equal(r, reference) for r in results)


def test13_numpy_volume_and_repr() -> None:
    renderer = waveiso.Renderer(np.zeros((3, 3, 3), np.float32), degree=1, threads=1)
    assert renderer.threads == 1 and renderer.degree == 1 and "Renderer degree=1" in repr(renderer)
    defaults = waveiso.render_defaults()
    assert set(defaults) == {"iterations", "tolerance", "sampling_step", "bisections", "leaf_cells", "lod_leaf_cells",
                             "chunk", "lod_max"}
    assert renderer.leaf_cells == defaults["leaf_cells"] and renderer.lod_leaf_cells == defaults["lod_leaf_cells"]


def test14_float32_arithmetic_is_told() -> None:
    """The core computes in float32: a float64 volume whose value range float32 resolves in fewer
    than 2^16 steps gives a FormatWarning that says how to fix it; one it cannot hold at all is
    refused; the isovalue is compared with the range as it is rendered, in float32."""
    base = np.random.default_rng(9).random(SHAPE)
    with pytest.warns(waveiso.FormatWarning, match=r"lose precision in float32.*only 32 across the value range.*"
                                                    r"subtract an offset such as 100000"):
        waveiso.Renderer(waveiso.Volume(1e5 + np.round(base * 32) / 128))
    with pytest.warns(waveiso.FormatWarning, match=r"rescale .* \(e\.g\. multiply them by 1e42"):
        waveiso.Renderer(base * 1e-42)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for quiet in (base, 1e3 + base * 100, base * 1e-30, (base * 65535).astype(np.uint16)):
            waveiso.Renderer(quiet)
    with pytest.raises(ValueError, match=r"= 1e\+300 lies beyond float32's range"):
        waveiso.Renderer(np.full(SHAPE, 1e300))
    with pytest.raises(ValueError, match=r"samples from .* to .*e-30\d all round to 0 in float32, .* rescale"):
        waveiso.Renderer(base * 1e-300)
    flat = waveiso.Renderer(np.full((3, 3, 3), 0.1))
    camera = waveiso.Camera.framing(flat.volume, width=8, height=6)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        frame = flat.render(camera, iso=0.1)  # 0.1 rounds to the samples' float32 value: inside the range
    assert [w.category for w in caught] == [waveiso.IsoAtRangeEndWarning]  # (both of its ends)
    assert frame.stats["iso"] == float(np.float32(0.1))


def test14b_numbers_may_be_0d_arrays() -> None:
    """A 0-d array (what np.asarray(x) or some reductions give) is taken as its number: the same
    frame as from the float; arrays of more dimensions stay a TypeError."""
    renderer = waveiso.Renderer(np.arange(27, dtype=np.float32).reshape(3, 3, 3))
    camera = waveiso.Camera.framing(renderer.volume, width=8, height=6, fov_y=np.array(35.0))
    want = renderer.render(camera, iso=13.5)
    got = renderer.render(camera, iso=np.array(13.5))
    assert got.stats["iso"] == 13.5 and np.array_equal(got.depth, want.depth) and want.stats["hits"] > 0
    with pytest.raises(TypeError, match=r"iso: expected a number, got array\(\[13.5\]\)"):
        renderer.render(camera, iso=np.array([13.5]))


def test15_volumes_and_renderers_cannot_be_pickled_and_say_why() -> None:
    import copy
    import pickle

    volume = waveiso.Volume(np.zeros((3, 3, 3), np.float32))
    for thing, name in ((volume, "Volume"), (waveiso.Renderer(volume, degree=1), "Renderer")):
        for attempt in (pickle.dumps, copy.deepcopy, copy.copy):
            with pytest.raises(TypeError, match=rf"^cannot pickle a waveiso\.{name}: it holds the samples in native "
                                                r"memory; pass the numpy array, spacing and origin to other processes"):
                attempt(thing)
