"""Bad input to the renderer's Python API raises ValueError or TypeError with a message naming
the argument, the rule and the value found (STYLE B6). Each row: call, exception, fragments."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import waveiso
from conftest import check_named_error

GOOD = np.zeros((3, 4, 5), np.uint8)
GOOD[1, 2, 2] = 100


def volume_with(value: float, dtype=np.float64) -> np.ndarray:
    a = np.zeros((3, 4, 5), dtype)
    a[0, 1, 2] = value  # z=0, y=1, x=2
    return a


def cam(**kwargs) -> waveiso.Camera:
    args = dict(eye=(10.0, -8.0, 6.0), target=(2.0, 1.5, 1.0), up=(0, 0, 1), fov_y=40, width=16, height=12)
    args.update(kwargs)
    return waveiso.Camera(**args)


RENDERER = None


def render(**kwargs):
    global RENDERER
    if RENDERER is None:
        RENDERER = waveiso.Renderer(waveiso.Volume(GOOD))
    args = dict(camera=cam(), iso=50.0)
    args.update(kwargs)
    return RENDERER.render(**args)


class ArrayLike:
    """What h5py datasets and zarr arrays look like to a caller: a dtype and a shape, no buffer."""

    dtype, shape = GOOD.dtype, GOOD.shape


VOLUME_CASES = {
    "int32 samples": (lambda: waveiso.Volume(GOOD.astype(np.int32)),
                      TypeError, ["array", "uint8, uint16, int16, float32 or float64", "got int32"]),
    "int8 samples": (lambda: waveiso.Volume(GOOD.astype(np.int8)), TypeError, ["got int8"]),
    "float16 samples": (lambda: waveiso.Volume(GOOD.astype(np.float16)), TypeError, ["got float16"]),
    "bool samples": (lambda: waveiso.Volume(GOOD.astype(bool)), TypeError, ["got bool"]),
    "complex samples": (lambda: waveiso.Volume(GOOD.astype(np.complex64)), TypeError, ["got complex64"]),
    "big-endian samples": (lambda: waveiso.Volume(GOOD.astype(">u2")), TypeError,
                           ["array", "got an array of dtype >u2 (non-native byte order: convert with "
                                     ".astype(array.dtype.newbyteorder('=')))"]),
    "object samples": (lambda: waveiso.Volume(GOOD.astype(object)), TypeError,
                       ["got an array of dtype object (not a numeric sample type)"]),
    "array-like, no buffer": (lambda: waveiso.Volume(ArrayLike()), TypeError,  # as an h5py or zarr array
                              ["got ArrayLike (not a numpy array: pass numpy.asarray(...) of it)"]),
    "list": (lambda: waveiso.Volume([[[1, 2], [3, 4]]]), TypeError, ["array", "numpy array", "list"]),
    "2-D array": (lambda: waveiso.Volume(GOOD[0]), ValueError, ["array", "(nz, ny, nx)", "got (4, 5)"]),
    "4-D array": (lambda: waveiso.Volume(GOOD[None]), ValueError, ["array", "got (1, 3, 4, 5)"]),
    "zero-size axis": (lambda: waveiso.Volume(np.zeros((0, 4, 5), np.uint8)),
                       ValueError, ["at least 2 samples", "got (0, 4, 5)"]),
    "1-voxel axis": (lambda: waveiso.Volume(np.zeros((4, 1, 5), np.float32)),
                     ValueError, ["at least 2 samples", "got (4, 1, 5)"]),
    "single voxel": (lambda: waveiso.Volume(np.zeros((1, 1, 1))), ValueError, ["got (1, 1, 1)"]),
    "axis beyond 2^24": (lambda: waveiso.Volume(np.zeros((2, 2, 2**24 + 1), np.uint8)),  # calloc'ed, not touched
                         ValueError, ["volume too long along x: 16777217 samples, at most 16777216"]),
    "NaN sample": (lambda: waveiso.Volume(volume_with(np.nan)), ValueError, ["x=2, y=1, z=0", "not finite"]),
    "infinite sample": (lambda: waveiso.Volume(volume_with(-np.inf, np.float32)), ValueError, ["x=2, y=1, z=0"]),
    "sample beyond float32": (lambda: waveiso.Volume(volume_with(1e300)), ValueError, ["x=2, y=1, z=0", "= 1e+300 lies beyond float32's range", "rescale"]),
    "float64 variation float32 cannot hold": (lambda: waveiso.Volume(np.full((3, 4, 5), 1e5) + volume_with(1e-9)),
                                              ValueError, ["round to 100000 in float32", "subtract an offset"]),
    "sample beyond 2^96": (lambda: waveiso.Volume(volume_with(-1e30, np.float32)), ValueError,
                           ["up to 1e+30", "exceed 2^96", "overflow float32", "rescale"]),
    "extent overflows": (lambda: waveiso.Volume(GOOD, spacing=(1e308, 1, 1)), ValueError,
                         ["extent along x is not finite"]),
    "spacing below float32": (lambda: waveiso.Volume(GOOD, spacing=(1, 1e-39, 1)), ValueError,
                              ["spacing along y of 1e-39", "beyond float32's range", "another unit"]),
    "spacing beyond float32": (lambda: waveiso.Volume(GOOD, spacing=(1, 1, 1e39)), ValueError,
                               ["spacing along z of 1e+39", "beyond float32's range"]),
    "origin beyond float32": (lambda: waveiso.Volume(GOOD, origin=(-1e39, 0, 0)), ValueError,
                              ["extent along x (origin -1e+39, 5 samples 1 apart) lies beyond float32's range"]),
    "zero spacing": (lambda: waveiso.Volume(GOOD, spacing=(1, 0, 1)), ValueError, ["spacing", "> 0", "(1, 0, 1)"]),
    "negative spacing": (lambda: waveiso.Volume(GOOD, spacing=(-1, 1, 1)), ValueError, ["spacing", "(-1, 1, 1)"]),
    "NaN spacing": (lambda: waveiso.Volume(GOOD, spacing=(1, np.nan, 1)), ValueError, ["spacing", "finite"]),
    "2 spacings": (lambda: waveiso.Volume(GOOD, spacing=(1, 1)), ValueError, ["spacing", "3 numbers", "got 2"]),
    "text spacing": (lambda: waveiso.Volume(GOOD, spacing="111"), TypeError, ["spacing", "3 numbers", "'111'"]),
    "infinite origin": (lambda: waveiso.Volume(GOOD, origin=(0, np.inf, 0)), ValueError, ["origin", "finite", "inf"]),
    "scalar origin": (lambda: waveiso.Volume(GOOD, origin=5.0), TypeError, ["origin", "3 numbers", "5.0"]),
}

CAMERA_CASES = {
    "eye = target": (lambda: cam(eye=(1, 2, 3), target=(1, 2, 3)), ValueError, ["camera", "eye and target coincide"]),
    "up parallel to the view": (lambda: cam(eye=(0, 0, 10), target=(0, 0, 0), up=(0, 0, 2)),
                                ValueError, ["camera", "up is parallel to the view direction"]),
    "up antiparallel": (lambda: cam(eye=(0, 5, 0), target=(0, 0, 0), up=(0, 1, 0)), ValueError, ["up is parallel"]),
    "zero up": (lambda: cam(up=(0, 0, 0)), ValueError, ["camera", "up vector is zero"]),
    "eye too far": (lambda: cam(eye=(1e300, 0, 0)), ValueError,
                    ["camera", "distance from eye to target overflows", "(1e+300, 0.0, 0.0)"]),
    "eye and target too far apart": (lambda: cam(eye=(1e308, 0, 0), target=(-1e308, 0, 0)), ValueError,
                                     ["distance from eye to target overflows"]),
    "up too long": (lambda: cam(up=(1e300, 1e300, 1e300)), ValueError, ["up: its length overflows"]),
    "fov 0": (lambda: cam(fov_y=0), ValueError, ["fov_y", "(0, 180)", "got 0"]),
    "fov 180": (lambda: cam(fov_y=180), ValueError, ["fov_y", "got 180"]),
    "fov NaN": (lambda: cam(fov_y=float("nan")), ValueError, ["fov_y", "(0, 180)", "got nan"]),
    "fov text": (lambda: cam(fov_y="40"), TypeError, ["fov_y", "number", "'40'"]),
    "width 0": (lambda: cam(width=0), ValueError, ["width", "1..16384", "got 0"]),
    "negative height": (lambda: cam(height=-5), ValueError, ["height", "got -5"]),
    "absurd width": (lambda: cam(width=20000), ValueError, ["width", "1..16384", "got 20000"]),
    "absurd height": (lambda: cam(height=16385), ValueError, ["height", "got 16385"]),
    "fractional width": (lambda: cam(width=32.5), TypeError, ["width", "integer", "32.5"]),
    "2-vector eye": (lambda: cam(eye=(1, 2)), ValueError, ["eye", "3 numbers"]),
    "NaN target": (lambda: cam(target=(0, np.nan, 0)), ValueError, ["target", "finite"]),
    "text eye": (lambda: cam(eye="abc"), TypeError, ["eye", "3 numbers", "'abc'"]),
    "framing a numpy array": (lambda: waveiso.Camera.framing(GOOD), TypeError, ["volume", "waveiso.Volume", "ndarray"]),
    "framing with fov 200": (lambda: waveiso.Camera.framing(waveiso.Volume(GOOD), fov_y=200),
                             ValueError, ["fov_y", "got 200"]),
}

RENDERER_CASES = {
    "degree 0": (lambda: waveiso.Renderer(waveiso.Volume(GOOD), degree=0),
                 ValueError, ["degree", "1, 2 or 3", "got 0"]),
    "degree 4": (lambda: waveiso.Renderer(waveiso.Volume(GOOD), degree=4), ValueError, ["degree", "got 4"]),
    "degree text": (lambda: waveiso.Renderer(waveiso.Volume(GOOD), degree="3"), TypeError, ["degree", "'3'"]),
    "negative threads": (lambda: waveiso.Renderer(waveiso.Volume(GOOD), threads=-1), ValueError, ["threads", "got -1"]),
    "leaf 0": (lambda: waveiso.Renderer(waveiso.Volume(GOOD), leaf_cells=0),
               ValueError, ["leaf_cells", "1..64", "got 0"]),
    "leaf 65": (lambda: waveiso.Renderer(waveiso.Volume(GOOD), leaf_cells=65), ValueError, ["leaf_cells", "got 65"]),
    "a list as volume": (lambda: waveiso.Renderer([[1]]), TypeError, ["volume", "waveiso.Volume", "list"]),
    "bad array as volume": (lambda: waveiso.Renderer(np.zeros((2, 2))), ValueError, ["array", "got (2, 2)"]),
    # render
    "unknown root finder": (lambda: render(rootfinder="newton"),
                            ValueError, ["rootfinder", "'lr81', 'mr07', 'rf', 'sturm'", "got 'newton'"]),
    "unknown composition": (lambda: render(composition="sb3"),
                            ValueError, ["composition", "'naive', 'pf', 'sb0', 'sb1', 'sb2'", "got 'sb3'"]),
    "unknown method": (lambda: render(method="raymarch"), ValueError, ["method", "'exact', 'sampling'", "'raymarch'"]),
    "root finder None": (lambda: render(rootfinder=None), TypeError, ["rootfinder", "None"]),
    "NaN iso": (lambda: render(iso=float("nan")), ValueError, ["iso", "nan"]),
    "text iso": (lambda: render(iso="50"), TypeError, ["iso", "number", "'50'"]),
    "no camera": (lambda: render(camera=(1, 2, 3)), TypeError, ["camera", "waveiso.Camera", "tuple"]),
    "degree 5 per frame": (lambda: render(degree=5), ValueError, ["degree", "got 5"]),
    "65 iterations": (lambda: render(iterations=65), ValueError, ["iterations", "0..64", "got 65"]),
    "negative iterations": (lambda: render(iterations=-1), ValueError, ["iterations", "got -1"]),
    "negative tolerance": (lambda: render(tolerance=-1e-3), ValueError, ["tolerance", ">= 0", "-0.001"]),
    "NaN tolerance": (lambda: render(tolerance=float("nan")), ValueError, ["tolerance", "nan"]),
    "zero step": (lambda: render(method="sampling", sampling_step=0),
                  ValueError, ["sampling_step", ">= 0.001", "got 0"]),
    "tiny step": (lambda: render(method="sampling", sampling_step=1e-4), ValueError, ["sampling_step", "got 1e-04"]),
    "NaN step": (lambda: render(sampling_step=float("nan")), ValueError, ["sampling_step", "nan"]),
    "too many samples": (lambda: waveiso.Renderer((np.arange(24000) % 2).astype(np.uint8).reshape(2, 2, 6000))
                         .render(cam(), 0.5, method="sampling", sampling_step=1e-3),
                         ValueError, ["sampling_step", "samples per ray"]),
    "huge integer iso": (lambda: render(iso=10**400), ValueError, ["iso", "finite", "1e+400"]),
    "colour name as background": (lambda: render().png(background="white"),
                                  ValueError, ["background", "3 numbers in [0, 1]", "'white'"]),
    # A relative name: test01 runs in its tmp_path, so a save that went through would land there.
    "object as background": (lambda: render().save("never.png", background=object()),
                             ValueError, ["background", "3 numbers in [0, 1]", "object"]),
    "41 bisections": (lambda: render(bisections=41), ValueError, ["bisections", "0..40", "got 41"]),
    "negative lod": (lambda: render(lod=-1), ValueError, ["lod", "threshold ε >= 0", "got -1"]),
    "negative threads per frame": (lambda: render(threads=-2), ValueError, ["threads", "got -2"]),
    "fractional threads": (lambda: render(threads=1.5), TypeError, ["threads", "1.5"]),
}

CASES = {**VOLUME_CASES, **CAMERA_CASES, **RENDERER_CASES}


@pytest.mark.parametrize("name", list(CASES))
def test01_bad_input_is_named(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # the cases that name a file name it relative to here
    check_named_error(name, CASES[name], one_line=True)
    assert list(tmp_path.iterdir()) == [], f"{name}: a refused call wrote files"


def test02_errors_leave_the_renderer_usable() -> None:
    renderer = waveiso.Renderer(waveiso.Volume(GOOD))
    for bad in (dict(rootfinder="x"), dict(iterations=99), dict(method="y")):
        with pytest.raises(ValueError):
            renderer.render(cam(), iso=50.0, **bad)
    frame = renderer.render(cam(), iso=50.0)
    assert frame.depth.shape == (12, 16)


def test03_names_are_case_insensitive() -> None:
    frame = render(rootfinder="LR81", composition="SB2", method="Exact", backend="CPU")
    assert (frame.stats["rootfinder"], frame.stats["composition"], frame.stats["method"]) == ("lr81", "sb2", "exact")


def test04_the_sample_limit_binds_the_sampling_method_only() -> None:
    # Strongly anisotropic spacing: 0.5 voxels of the smallest spacing would be 2.1e7 samples per ray.
    volume = waveiso.Volume(np.pad(GOOD, 2), spacing=(1, 1, 1e-6))
    camera = waveiso.Camera.framing(volume, width=16, height=12)
    renderer = waveiso.Renderer(volume, degree=1)
    for step in (None, 1e-3):
        frame = renderer.render(camera, iso=50.0, sampling_step=step)
        assert frame.stats["sampling_step"] == pytest.approx(0.5 if step is None else 1e-3)
    with pytest.raises(ValueError, match="sampling_step: 0.5 voxels would take up to .* samples per ray"):
        renderer.render(camera, iso=50.0, method="sampling")
    with pytest.raises(ValueError, match="sampling_step: expected a finite step >= 0.001"):
        renderer.render(camera, iso=50.0, sampling_step=0)  # a bad step stays an error for every method


def test05_a_frame_larger_than_the_memory_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    # As if the system had 1 MiB available: a 400x300 frame takes 21 bytes a pixel, 2.4 MiB.
    monkeypatch.setattr(waveiso._memory, "available", lambda: 2**20)
    message = r"a 400x300 frame needs 2\.4 MiB for its depth, normals, colours and levels, but only 1\.0 MiB"
    with pytest.raises(MemoryError, match=message):
        render(camera=cam(width=400, height=300))
    surface = waveiso.AlgebraicSurface("x^2 + y^2 + z^2 - 0.5")
    with pytest.raises(MemoryError, match=message):
        surface.render(cam(width=400, height=300))
    assert render(camera=cam(width=40, height=30)).depth.shape == (30, 40)  # 25 KiB fits


# The render() cases of bad arguments: told before the frame's memory is checked (the core calls
# that check back once the arguments are valid), so that the caller hears of the argument.
ARGUMENT_CASES = ["unknown root finder", "unknown composition", "unknown method", "root finder None",
                  "degree 5 per frame", "65 iterations", "negative iterations", "negative tolerance", "NaN tolerance",
                  "zero step", "tiny step", "NaN step", "too many samples", "41 bisections", "negative lod",
                  "negative threads per frame", "fractional threads"]


@pytest.mark.parametrize("name", ARGUMENT_CASES)
def test06_bad_arguments_come_before_the_frame_memory(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(waveiso._memory, "available", lambda: 0)  # no frame fits
    check_named_error(name, CASES[name], one_line=True)
    with pytest.raises(MemoryError, match="a 16x12 frame needs"):
        render()


def test06b_a_surface_checks_its_arguments_before_the_frame_memory(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(waveiso._memory, "available", lambda: 0)
    surface = waveiso.AlgebraicSurface("x^2 + y^2 + z^2 - 0.5")
    with pytest.raises(ValueError, match="rootfinder: expected one of"):
        surface.render(cam(), rootfinder="newton")
    with pytest.raises(ValueError, match="threads"):
        surface.render(cam(), threads=-2)
    with pytest.raises(MemoryError, match="a 16x12 frame needs"):
        surface.render(cam())


def test07_the_address_space_limit_counts(monkeypatch: pytest.MonkeyPatch) -> None:
    """Under ulimit -v, the memory available is what the limit leaves of this process's address
    space (here a fake limit 64 MiB above its size: setting one would bind the whole test run)."""
    resource = pytest.importorskip("resource")
    statm = Path("/proc/self/statm")
    if not statm.is_file():
        pytest.skip("needs Linux's /proc")
    in_use = int(statm.read_text().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    real = resource.getrlimit

    def limit(which: int, soft: int) -> tuple[int, int]:
        return (soft, resource.RLIM_INFINITY) if which == resource.RLIMIT_AS else real(which)

    monkeypatch.setattr(resource, "getrlimit", lambda which: limit(which, resource.RLIM_INFINITY))
    assert waveiso._memory.available() > 64 * 2**20  # no limit: the system's memory
    monkeypatch.setattr(resource, "getrlimit", lambda which: limit(which, in_use + 64 * 2**20))
    assert 0 < waveiso._memory.available() <= 64 * 2**20
    with pytest.raises(MemoryError, match=r"a 4000x1000 frame needs 80\.1 MiB .* but only [0-9.]+ MiB"):
        render(camera=cam(width=4000, height=1000))
    assert render(camera=cam(width=40, height=30)).depth.shape == (30, 40)
