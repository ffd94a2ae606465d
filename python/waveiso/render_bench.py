"""The renderer benchmark of ``waveiso bench``: the paper's Tables 3 and 4 through the Python API,
on any volume files or, without any, on the built-in generated volumes of ``waveiso demo``.

Per volume: frames per second at each degree with the exact method (SB2 + LR81) and of the
sampling baseline (tri-cubic, 0.5 voxel), each the median of `repeat` frames after a warm-up, with
Mrays/s and hits; then, tri-cubic, the view-dependent wavelet reconstruction at a few ε: the
reconstruction of a fresh hierarchy state, the frame, and the active chunks. The C++ benchmarks
in bench/ (BENCHMARKS.md) measure the same and more, with their own split of the frame time;
this one needs nothing but the installed package.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from waveiso.render import Camera, Renderer, Volume

__all__ = ["BenchConfig", "BenchVolume", "format_report", "run_render_bench"]


@dataclass(frozen=True)
class BenchVolume:
    name: str
    volume: Volume
    iso: float
    radius: float | None = None  # of the sphere the view fits (None: the whole box)


@dataclass(frozen=True)
class BenchConfig:
    width: int = 1024
    height: int = 768
    repeat: int = 3
    lods: tuple[float, ...] = (0.0, 0.0125, 0.0375)
    threads: int = 0


@dataclass
class VolumeReport:
    name: str
    shape: tuple[int, int, int]
    iso: float
    rows: list[dict] = field(default_factory=list)  # one per method
    lod_rows: list[dict] = field(default_factory=list)  # none where the volume gets no wavelet levels


def _median_frame(render: Callable[[], object], repeat: int) -> tuple[float, dict]:
    render()  # warm-up: builds the octree (or hierarchy) outside the timing
    frames = [render() for _ in range(repeat)]
    times = [f.stats["render_ms"] for f in frames]
    return statistics.median(times), frames[-1].stats


def run_render_bench(volumes: Sequence[BenchVolume], config: BenchConfig,
                     step: Callable[[str], object] | None = None) -> list[VolumeReport]:
    """Benchmark each volume; `step(description)` (a context manager factory, e.g. a progress
    bar's) wraps each measurement when given."""
    import contextlib

    step = step or (lambda _: contextlib.nullcontext())
    reports = []
    for bv in volumes:
        camera = Camera.framing(bv.volume, width=config.width, height=config.height,
                                **({} if bv.radius is None else {"radius": bv.radius}))
        report = VolumeReport(bv.name, bv.volume.shape, bv.iso)
        renderer = Renderer(bv.volume, 3, threads=config.threads)
        for degree, method in ((1, "exact"), (2, "exact"), (3, "exact"), (3, "sampling")):
            with step(f"{bv.name}: degree {degree} {method}"):
                ms, stats = _median_frame(lambda: renderer.render(camera, bv.iso, method=method, degree=degree),
                                          config.repeat)
            rays = stats["rays"]
            report.rows.append({"degree": degree, "method": method, "render_ms": ms, "fps": 1e3 / ms,
                                "mrays_per_s": rays / ms / 1e3, "hits": stats["hits"], "threads": stats["threads"],
                                "octree_build_ms": stats["octree_build_ms"]})
        if renderer.levels > 0:
            for lod in config.lods:
                with step(f"{bv.name}: lod {lod:g}"):
                    fresh = Renderer(bv.volume, 3, threads=config.threads, levels=renderer.levels)
                    first = fresh.render(camera, bv.iso, lod=lod)  # builds the hierarchy, reconstructs
                    ms, stats = _median_frame(lambda: fresh.render(camera, bv.iso, lod=lod), config.repeat)
                report.lod_rows.append({"lod": lod, "reconstruct_ms": first.stats["reconstruct_ms"],
                                        "render_ms": ms, "active_fraction": stats["active_fraction"],
                                        "chunks_reconstructed": first.stats["chunks_reconstructed"],
                                        "hierarchy_build_ms": first.stats["hierarchy_build_ms"],
                                        "hits": stats["hits"],
                                        "coarse_pixels": int(np.count_nonzero((first.level > 0) & first.mask))})
        reports.append(report)
    return reports


def format_report(reports: Sequence[VolumeReport], config: BenchConfig) -> str:
    """Markdown tables, one pair per volume."""
    out = [f"# waveiso bench: {config.width}x{config.height}, median of {config.repeat} frames\n"]
    for r in reports:
        nx, ny, nz = r.shape[2], r.shape[1], r.shape[0]
        out.append(f"## {r.name} ({nx}x{ny}x{nz}, iso {r.iso:g})\n")
        out.append("| method | ms | fps | Mrays/s | hits | threads |\n| --- | --- | --- | --- | --- | --- |")
        for row in r.rows:
            label = {1: "tri-linear", 2: "tri-quadratic", 3: "tri-cubic"}[row["degree"]]
            label = f"{label} {'exact (SB2 + LR81)' if row['method'] == 'exact' else 'sampling (0.5 voxel)'}"
            out.append(f"| {label} | {row['render_ms']:.1f} | {row['fps']:.2f} | {row['mrays_per_s']:.2f} | "
                       f"{row['hits']} | {row['threads']} |")
        if not r.lod_rows:
            out.append(f"\nNo wavelet reconstruction rows: a {nx}x{ny}x{nz} volume gets no wavelet levels "
                       "(waveiso.Renderer's default).")
        else:
            out.append("\nView-dependent wavelet reconstruction (tri-cubic)\n")
            out.append("| ε | reconstruction ms (fresh) | render ms | chunks active | coarse-level pixels |\n"
                       "| --- | --- | --- | --- | --- |")
            for row in r.lod_rows:
                out.append(f"| {row['lod']:g} | {row['reconstruct_ms']:.1f} | {row['render_ms']:.1f} | "
                           f"{100 * row['active_fraction']:.1f} % | {row['coarse_pixels']} |")
        out.append("")
    return "\n".join(out)
