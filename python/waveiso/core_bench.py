"""The core benchmark (``waveiso bench-core``, ``waveiso demo --core``): every composition x root
finder on random cells of the Marschner-Lobb volume.

For each degree, random cells of the volume, drawn among those that empty-space skipping would
let through (their coefficient range contains the isovalue), are cut by random segments; every pair of a
composition method (paper Table 1) and a root finder (Table 2) solves all of them in float32
through ``solve_cells``, which times its loop in C++. Each pair is checked against a float64
reference in tolerance mode on the same float32 inputs: how many cells change from hit to miss
or back, and the largest root disagreement |s - s_ref| (in units of the cell-local ray parameter
s in [0, 1]) where both hit. Speeds are single-thread figures, medians over the repeats.
"""

from __future__ import annotations

import dataclasses
import platform
import sys
import time
from dataclasses import dataclass

import numpy as np

from waveiso import _core
from waveiso.cells import cells_containing, gather
from waveiso.volumes import MARSCHNER_LOBB_ISO, marschner_lobb

__all__ = ["CoreBenchConfig", "Reference", "format_report", "random_segments", "run_core_bench"]


@dataclass(frozen=True)
class CoreBenchConfig:
    """Settings of one benchmark run; the defaults take about five seconds on one core."""

    size: int = 41
    cells: int = 50_000
    degrees: tuple[int, ...] = (1, 2, 3)
    iso: float = MARSCHNER_LOBB_ISO
    iterations: int = 5  # fixed-iteration mode of the float32 runs (the paper's)...
    tolerance: float = 0.0  # ...unless > 0: tolerance mode
    repeat: int = 3
    seed: int = 0

    def validate(self) -> None:
        if self.size < 4:
            raise ValueError(f"size: expected at least 4 samples per axis, got {self.size}")
        if self.cells < 1:
            raise ValueError(f"cells: expected at least 1, got {self.cells}")
        if self.repeat < 1:
            raise ValueError(f"repeat: expected at least 1, got {self.repeat}")
        bad = [d for d in self.degrees if d not in _core.DEGREES]
        if bad or not self.degrees:
            raise ValueError(f"degrees: expected a non-empty subset of 1, 2, 3, got {list(self.degrees)}")
        if not 0 <= self.iterations <= _core.MAX_ITERATIONS:
            raise ValueError(f"iterations: expected 0..{_core.MAX_ITERATIONS}, got {self.iterations}")
        if not (np.isfinite(self.tolerance) and self.tolerance >= 0):
            raise ValueError(f"tolerance: expected a finite number >= 0, got {self.tolerance}")


@dataclass(frozen=True)
class Reference:
    """What the float32 runs are checked against."""

    composition: str = "sb2"  # the most accurate method of Table 1
    rootfinder: str = "rf"  # bracketing: its tolerance bounds the error in s
    tolerance: float = 1e-12
    dtype: str = "float64"


# Warm-up cells per pair before timing (caches, branch predictors, lazy page mapping).
_WARM_UP_CELLS = 2_000


def random_segments(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Segments across the unit cell: lines through a uniform interior point with a uniform
    direction, clipped to [0, 1]^3. Returns the local coordinates (n, 3) of both ends."""
    p = rng.uniform(size=(n, 3))
    d = rng.normal(size=(n, 3))
    with np.errstate(divide="ignore"):
        inv = 1.0 / d
    t_a, t_b = -p * inv, (1.0 - p) * inv
    t_enter = np.minimum(t_a, t_b).max(axis=1, keepdims=True)
    t_exit = np.maximum(t_a, t_b).min(axis=1, keepdims=True)
    return np.clip(p + t_enter * d, 0.0, 1.0), np.clip(p + t_exit * d, 0.0, 1.0)


def _context() -> dict:
    return {
        "waveiso": _core.__version__,
        "build": _core.build_info(),
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "platform": platform.platform(),
        "machine": platform.machine(),
        "processor": _cpu_model(),
        "threads": 1,
    }


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def run_core_bench(config: CoreBenchConfig, reference: Reference = Reference()) -> dict:
    """Run the benchmark; returns a JSON-ready dict with context, settings and one row per
    (degree, composition, root finder)."""
    config.validate()
    start = time.perf_counter()
    rng = np.random.default_rng(config.seed)
    volume = marschner_lobb(config.size)
    rows = []
    for degree in config.degrees:
        active = cells_containing(volume, degree, config.iso)
        if len(active) == 0:
            raise ValueError(f"iso: no cell of the volume contains the isovalue {config.iso}")
        index = active[rng.integers(0, len(active), size=config.cells)]
        u0, u1 = random_segments(rng, config.cells)
        # The runs compute in float32 from float32 inputs; the reference sees the same inputs.
        cells = gather(volume, index, degree).astype(np.float32)
        u0, u1 = u0.astype(np.float32), u1.astype(np.float32)
        ref_status, ref_s, _ = _core.solve_cells(
            cells, u0, u1, config.iso, degree, reference.composition, reference.rootfinder,
            tolerance=reference.tolerance, dtype=reference.dtype)
        ref_hit = ref_status == _core.HIT
        for composition in _core.COMPOSITIONS:
            for rootfinder in _core.ROOT_FINDERS:
                options = dict(iso=config.iso, degree=degree, composition=composition, rootfinder=rootfinder,
                               iterations=config.iterations, tolerance=config.tolerance, dtype=np.float32)
                w = min(_WARM_UP_CELLS, config.cells)
                _core.solve_cells(cells[:w], u0[:w], u1[:w], **options)
                times = []
                for _ in range(config.repeat):
                    status, s, ms = _core.solve_cells(cells, u0, u1, **options)
                    times.append(ms)
                hit = status == _core.HIT
                both = hit & ref_hit
                ms_median = float(np.median(times))
                rows.append({
                    "degree": degree,
                    "composition": composition,
                    "rootfinder": rootfinder,
                    "ms": ms_median,
                    "ms_all": times,
                    "mcells_per_s": config.cells / ms_median / 1e3 if ms_median > 0 else None,
                    "hits": int(hit.sum()),
                    "invalid": int((status == _core.INVALID).sum()),
                    "reference_hits": int(ref_hit.sum()),
                    "hit_mismatches": int((hit != ref_hit).sum()),
                    "max_abs_ds": float(np.abs(s[both].astype(np.float64) - ref_s[both]).max()) if both.any() else 0.0,
                })
    return {
        "context": _context(),
        "config": dataclasses.asdict(config),
        "reference": dataclasses.asdict(reference),
        "volume": {"name": "marschner_lobb", "size": config.size, "f_m": 6.0, "alpha": 0.25},
        "results": rows,
        "total_s": time.perf_counter() - start,
    }


def format_report(report: dict) -> str:
    """The human-readable table of a run_core_bench report."""
    cfg, ref = report["config"], report["reference"]
    mode = f"tolerance {cfg['tolerance']:g}" if cfg["tolerance"] > 0 else f"{cfg['iterations']} iterations (fixed)"
    lines = [
        f"waveiso {report['context']['waveiso']} core benchmark: Marschner-Lobb {cfg['size']}^3 (f_m 6, alpha 0.25), "
        f"iso {cfg['iso']:g}",
        f"  {cfg['cells']} random cells per degree, random segments through them; float32, {mode}; "
        f"median of {cfg['repeat']} run(s), 1 thread",
        f"  reference: {ref['dtype']}, {ref['composition']} + {ref['rootfinder']}, tolerance {ref['tolerance']:g}, "
        "same inputs",
        "  vs ref: cells whose hit/miss differs from the reference; "
        "max |ds|: largest root error in s where both hit",
        "",
        f"{'d':>2}  {'composition':<11}  {'root':<6}  {'Mcells/s':>8}  {'hits':>7}  {'vs ref':>6}  {'max |ds|':>9}",
    ]
    for r in report["results"]:
        speed = "n/a" if r["mcells_per_s"] is None else f"{r['mcells_per_s']:.2f}"  # below the clock's resolution
        lines.append(f"{r['degree']:>2}  {r['composition']:<11}  {r['rootfinder']:<6}  {speed:>8}  "
                     f"{r['hits']:>7}  {r['hit_mismatches']:>6}  {r['max_abs_ds']:>9.2e}")
    lines.append("")
    lines.append(f"total {report['total_s']:.2f} s")
    return "\n".join(lines)
