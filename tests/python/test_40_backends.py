"""Backend selection: ``waveiso.backends()`` lists what this build and this machine can run;
asking for CUDA where it cannot run raises ``BackendUnavailableError`` saying why (not compiled
in, no driver, no device), in Python and in the CLI; ``import waveiso`` and the CPU path never
depend on a driver or a GPU. Where a GPU is present, a CUDA frame agrees with the CPU frame, for
volumes and for algebraic surfaces (the C++ suite in tests/cuda compares every configuration)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from render_reference import r2_field

import waveiso
from waveiso import _core

STATUS = _core.cuda_status()
REASONS = ("not compiled in", "no CUDA driver", "no CUDA device", "CUDA driver too old", "no usable CUDA device")
if os.environ.get("WAVEISO_REQUIRE_GPU") == "1" and not STATUS["available"]:
    # on a GPU machine a missing backend is an error, not a skip (as .ci/run does for shared data)
    raise RuntimeError(f"WAVEISO_REQUIRE_GPU=1, but the CUDA backend is not available: {STATUS['reason']}")
needs_gpu = pytest.mark.skipif(not STATUS["available"], reason=f"CUDA backend not available: {STATUS['reason']}")
needs_no_gpu = pytest.mark.skipif(STATUS["available"], reason="a usable GPU is present")

SHAPE = (20, 24, 28)
CENTRE = (13.5, 11.5, 9.5)
ISO = 40.0  # a sphere of radius ~6.3 in the r² field


def sphere_renderer() -> waveiso.Renderer:
    return waveiso.Renderer(waveiso.Volume(r2_field(SHAPE, CENTRE).astype(np.float32), spacing=(1.0, 0.9, 1.2)))


def camera(width: int = 64, height: int = 48) -> waveiso.Camera:
    return waveiso.Camera(eye=(45, -30, 35), target=(13.5, 10.4, 11.4), width=width, height=height)


def assert_frames_agree(cpu: waveiso.Frame, gpu: waveiso.Frame, what: str, min_hits: int) -> None:
    """The same hits but for a few silhouette pixels, depths within 1e-3 but for a few (float32
    arithmetic in another order: the C++ suite in tests/cuda bounds each configuration)."""
    differ = int(np.count_nonzero(cpu.mask != gpu.mask))
    assert differ <= 4, f"{what}: {differ} pixels differ in hit or miss"
    both = cpu.mask & gpu.mask
    assert both.sum() > min_hits, f"{what}: {both.sum()} hits"
    error = np.abs(cpu.depth[both] - gpu.depth[both])
    assert np.count_nonzero(error > 1e-3) <= 4, f"{what}: depth differs by up to {error.max()}"


def test01_the_status_is_consistent() -> None:
    assert set(STATUS) == {"compiled", "available", "reason", "device", "compositions", "surface_rootfinders"}
    assert STATUS["compositions"] in ((), ("sb2",), waveiso.COMPOSITIONS)
    assert (STATUS["compositions"] != ()) == STATUS["compiled"]
    assert STATUS["surface_rootfinders"] in ((), ("lr81",), waveiso.ROOT_FINDERS)
    assert (STATUS["surface_rootfinders"] != ()) == STATUS["compiled"]
    assert waveiso.backends() == (("cpu", "cuda") if STATUS["available"] else ("cpu",))
    assert _core.cuda_status() == STATUS  # probed once
    if STATUS["available"]:
        assert STATUS["compiled"] and STATUS["reason"] == "" and "compute capability" in STATUS["device"]
    else:
        assert STATUS["reason"].startswith(REASONS) and "\n" not in STATUS["reason"], STATUS["reason"]
        assert STATUS["reason"].startswith("not compiled in") == (not STATUS["compiled"])


@needs_no_gpu
def test02_cuda_where_it_cannot_run_says_why() -> None:
    renderer = sphere_renderer()
    expected = f"CUDA backend not available: {STATUS['reason']}"
    for name in ("cuda", "CUDA"):
        with pytest.raises(waveiso.BackendUnavailableError, match=f"^{re.escape(expected)}$"):
            renderer.render(camera(), ISO, backend=name)
    assert issubclass(waveiso.BackendUnavailableError, RuntimeError)
    frame = renderer.render(camera(), ISO, backend="cpu")  # the CPU path is untouched
    assert frame.stats["backend"] == "cpu" and frame.stats["hits"] > 0


def test03_import_without_a_device_keeps_the_cpu_path() -> None:
    """With every GPU hidden, the module still imports and renders on the CPU; the status names why
    CUDA is unavailable (no device, or no driver or no CUDA in the build, whichever comes first)."""
    code = ("import numpy as np, waveiso; s = waveiso._core.cuda_status(); "
            "v = waveiso.Volume(np.arange(64, dtype=np.float32).reshape(4, 4, 4)); "
            "f = waveiso.Renderer(v).render(waveiso.Camera.framing(v, 16, 12), 30.0); "
            "print(waveiso.backends(), f.stats['hits'] > 0, s['reason'])")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         env=dict(os.environ, CUDA_VISIBLE_DEVICES=""))
    assert run.returncode == 0, run.stderr
    backends, rendered, reason = run.stdout.strip().split(" ", 2)
    assert backends == "('cpu',)" and rendered == "True", run.stdout
    assert reason.startswith(REASONS) and not reason.startswith(("CUDA driver too old", "no usable")), reason


@needs_no_gpu
def test04_the_cli_says_why_and_writes_nothing(tmp_path: Path) -> None:
    raw = tmp_path / "ball_28x24x20_uint8.raw"
    raw.write_bytes(np.minimum(r2_field(SHAPE, CENTRE), 255).astype(np.uint8).tobytes())
    out = tmp_path / "ball.png"
    run = subprocess.run([sys.executable, "-m", "waveiso", "render", str(raw), "--iso", "40", "-o", str(out),
                          "--backend", "cuda"], capture_output=True, text=True, timeout=120)
    assert run.returncode == 1
    assert run.stderr == f"waveiso: error: CUDA backend not available: {STATUS['reason']}\n"
    assert not out.exists()


def test05_backend_names_are_checked() -> None:
    renderer = sphere_renderer()
    with pytest.raises(ValueError, match="backend: expected one of 'cpu', 'cuda', got 'opencl'"):
        renderer.render(camera(), ISO, backend="opencl")
    with pytest.raises(TypeError, match="backend: expected a name such as 'cpu', got 3"):
        renderer.render(camera(), ISO, backend=3)


@needs_gpu
def test06_a_cuda_frame_agrees_with_the_cpu_frame() -> None:
    renderer = sphere_renderer()
    cam = camera(160, 120)
    for method in ("exact", "sampling"):
        cpu = renderer.render(cam, ISO, method=method)
        gpu = renderer.render(cam, ISO, method=method, backend="cuda")
        assert gpu.stats["backend"] == "cuda" and gpu.stats["device"] == STATUS["device"]
        assert gpu.stats["kernel_ms"] > 0 and gpu.stats["render_ms"] >= gpu.stats["kernel_ms"]
        assert gpu.depth.shape == cpu.depth.shape and gpu.image.dtype == np.uint8
        assert_frames_agree(cpu, gpu, method, 2000)
    for composition in waveiso.COMPOSITIONS:
        if composition in STATUS["compositions"]:
            for rootfinder in waveiso.ROOT_FINDERS:
                assert_frames_agree(renderer.render(cam, ISO, rootfinder, composition),
                                    renderer.render(cam, ISO, rootfinder, composition, backend="cuda"),
                                    f"{composition} + {rootfinder}", 2000)
        else:
            with pytest.raises(waveiso.BackendUnavailableError, match="has kernels for sb2 only"):
                renderer.render(cam, ISO, composition=composition, backend="cuda")
    again = renderer.render(cam, ISO, backend="cuda")
    assert again.stats["scene_uploaded"] is False  # the device scene of degree 3 was kept
    with pytest.raises(ValueError, match="threads: the cuda backend has no thread count, got 2"):
        renderer.render(cam, ISO, backend="cuda", threads=2)


@needs_no_gpu
def test07_multiresolution_on_cuda_where_it_cannot_run_says_why() -> None:
    renderer = waveiso.Renderer(waveiso.Volume(r2_field(SHAPE, CENTRE).astype(np.float32)), levels=1)
    expected = f"CUDA backend not available: {STATUS['reason']}"
    with pytest.raises(waveiso.BackendUnavailableError, match=f"^{re.escape(expected)}$"):
        renderer.render(camera(), ISO, lod=0.0125, backend="cuda")
    assert renderer.render(camera(), ISO, lod=0.0125).stats["hits"] > 0  # the CPU path is untouched


@needs_gpu
def test08_a_cuda_multiresolution_frame_agrees_with_the_cpu_frame() -> None:
    """The wavelet gathers and the mixed-level frame on the device against the CPU (the C++ suite in
    tests/cuda compares the reconstructed coefficients themselves)."""
    # test_16_lod's mixed-level ball: its near half renders at level 0, its far half coarser
    n, c, radius = 64, np.array([31.5, 32.2, 30.8]), 24.0
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float64)
    volume = waveiso.Volume(np.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2).astype(np.float32))
    cam = waveiso.Camera(eye=(-25.0, 20.0, 45.0), target=tuple(c), up=(0, 0, 1), fov_y=50.0, width=160, height=120)
    cpu_renderer, gpu_renderer = waveiso.Renderer(volume), waveiso.Renderer(volume)
    for lod in (0.0, 0.1, 0.1):  # the last one incremental
        cpu = cpu_renderer.render(cam, radius, lod=lod)
        gpu = gpu_renderer.render(cam, radius, lod=lod, backend="cuda")
        assert gpu.stats["backend"] == "cuda" and gpu.stats["reconstruct_kernel_ms"] >= 0
        assert gpu.stats["chunks_active"] == cpu.stats["chunks_active"]
        assert gpu.stats["chunks_reconstructed"] == cpu.stats["chunks_reconstructed"]
        differ = int(np.count_nonzero(cpu.mask != gpu.mask))
        assert differ <= 4, f"lod {lod}: {differ} pixels differ in hit or miss"
        both = cpu.mask & gpu.mask
        assert both.sum() > 2000
        assert np.count_nonzero(np.abs(cpu.depth[both] - gpu.depth[both]) > 1e-3) <= 4
        assert np.count_nonzero(cpu.level[both] != gpu.level[both]) <= 4
    assert {0, 1} <= set(np.unique(gpu.level[gpu.mask]).tolist()), "mixed levels expected at lod 0.1"
    with pytest.raises(waveiso.BackendUnavailableError, match="SB2 composition only|kernels for sb2 only"):
        gpu_renderer.render(cam, radius, lod=0.1, composition="sb1", backend="cuda")


@needs_no_gpu
def test09_a_surface_on_cuda_where_it_cannot_run_says_why(tmp_path: Path) -> None:
    surface = waveiso.AlgebraicSurface.example("fig4c")
    cam = waveiso.Camera.framing(surface, width=48, height=36)
    expected = f"CUDA backend not available: {STATUS['reason']}"
    for method in ("exact", "frustum"):
        with pytest.raises(waveiso.BackendUnavailableError, match=f"^{re.escape(expected)}$"):
            surface.render(cam, method=method, backend="cuda")
    frame = surface.render(cam)  # the CPU path is untouched
    assert frame.stats["backend"] == "cpu" and frame.stats["hits"] > 0
    out = tmp_path / "fig4c.png"
    run = subprocess.run([sys.executable, "-m", "waveiso", "surface", "--example", "fig4c", "-o", str(out),
                          "--size", "32x24", "--backend", "cuda"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 1
    assert run.stderr == f"waveiso: error: {expected}\n"
    assert not out.exists()


@needs_gpu
def test10_a_cuda_surface_frame_agrees_with_the_cpu_frame(tmp_path: Path) -> None:
    for name in ("fig4a", "fig4b", "fig4c"):
        surface = waveiso.AlgebraicSurface.example(name)
        cam = waveiso.Camera.framing(surface, width=160, height=120)
        for method in ("exact", "frustum"):
            cpu = surface.render(cam, method=method)
            gpu = surface.render(cam, method=method, backend="cuda")
            assert gpu.stats["backend"] == "cuda" and gpu.stats["device"] == STATUS["device"]
            assert gpu.stats["kernel_ms"] > 0 and gpu.stats["render_ms"] >= gpu.stats["kernel_ms"]
            assert gpu.stats["threads"] == 0 and gpu.stats["degree"] == cpu.stats["degree"]
            assert gpu.stats["composition"] == cpu.stats["composition"]
            assert_frames_agree(cpu, gpu, f"{name} {method}", 1000)
    surface = waveiso.AlgebraicSurface.example("fig4a")
    cam = waveiso.Camera.framing(surface, width=64, height=48)
    for rootfinder in waveiso.ROOT_FINDERS:
        if rootfinder in STATUS["surface_rootfinders"]:
            assert_frames_agree(surface.render(cam, rootfinder=rootfinder),
                                surface.render(cam, rootfinder=rootfinder, backend="cuda"), f"fig4a {rootfinder}", 300)
        else:
            with pytest.raises(waveiso.BackendUnavailableError, match="surface kernels for lr81 only"):
                surface.render(cam, rootfinder=rootfinder, backend="cuda")
    with pytest.raises(ValueError, match="threads: the cuda backend has no thread count, got 2"):
        surface.render(cam, backend="cuda", threads=2)
    out = tmp_path / "fig4c.png"
    run = subprocess.run([sys.executable, "-m", "waveiso", "surface", "--example", "fig4c", "-o", str(out),
                          "--size", "32x24", "--backend", "cuda"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert out.exists() and STATUS["device"] in run.stdout
