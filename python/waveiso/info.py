"""What ``waveiso info`` reports about a volume: sizes, type, geometry, value range, a histogram
and suggested isovalues.

Suggested isovalues are Otsu thresholds of the samples' histogram (256 bins over the finite
value range): the value that best splits the samples into two classes (maximal between-class
variance), then the two values that best split them into three. A threshold is the edge between
the last bin of one class and the first of the next, so it lies between the two populations -
for a scan, typically between background and tissue, and between tissue and bone. They are
sorted and duplicates dropped; a constant volume has none.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from waveiso.formats import VolumeFile

__all__ = ["HISTOGRAM_BINS", "format_summary", "otsu_thresholds", "summarize"]

HISTOGRAM_BINS = 16
_OTSU_BINS = 256
_BAR = 40


def otsu_thresholds(counts: np.ndarray, edges: np.ndarray, classes: int) -> list[float]:
    """The classes-1 thresholds (2 or 3 classes) maximising the between-class variance of a
    histogram, as bin edges."""
    counts = np.asarray(counts, dtype=np.float64)
    # Bin centres in bin units: the between-class variance only scales under an affine change of
    # the values, so the thresholds are the same, and no product of huge values overflows.
    centres = np.arange(len(counts)) + 0.5
    total = counts.sum()
    if total == 0 or len(counts) < classes:
        return []
    w = np.concatenate([[0.0], np.cumsum(counts)])  # w[k] = samples in bins < k
    m = np.concatenate([[0.0], np.cumsum(counts * centres)])
    n = len(counts)

    def score(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:  # sum over the class [lo, hi) of w * mu^2
        weight = w[hi] - w[lo]
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(weight > 0, (m[hi] - m[lo]) ** 2 / weight, -np.inf)

    if classes == 2:
        cuts = np.arange(1, n)
        best = cuts[np.argmax(score(np.zeros_like(cuts), cuts) + score(cuts, np.full_like(cuts, n)))]
        return [float(edges[best])]
    a, b = np.meshgrid(np.arange(1, n), np.arange(1, n), indexing="ij")
    valid = a < b
    a, b = a[valid], b[valid]
    if a.size == 0:
        return []
    total_score = score(np.zeros_like(a), a) + score(a, b) + score(b, np.full_like(b, n))
    k = int(np.argmax(total_score))
    if not np.isfinite(total_score[k]):
        return []
    return [float(edges[a[k]]), float(edges[b[k]])]


def summarize(file: VolumeFile) -> dict[str, Any]:
    """The facts ``waveiso info`` prints, as a JSON-ready dict."""
    array = file.array
    finite_mask = np.isfinite(array) if array.dtype.kind == "f" else None
    values = array[finite_mask] if finite_mask is not None else np.asarray(array).reshape(-1)
    nonfinite = int(array.size - values.size)
    report: dict[str, Any] = {
        "file": str(file.path),
        "format": file.format,
        "dims": list(file.dims),
        "shape": list(array.shape),
        "dtype": array.dtype.name,
        "stored_dtype": file.stored_dtype,
        "spacing": list(file.spacing),
        "origin": list(file.origin),
        "extent": [float((n - 1) * s) for n, s in zip(file.dims, file.spacing)],
        "samples": int(array.size),
        "nonfinite_samples": nonfinite,
        "notes": list(file.notes),
    }
    if values.size == 0:
        report.update(value_range=None, mean=None, histogram={"edges": [], "counts": []}, suggested_isovalues=[])
        return report
    lo, hi = float(values.min()), float(values.max())
    # Sums and differences of values near float64's limit overflow: compute them on the values
    # divided by a power of two near the largest magnitude, which is exact.
    scale = math.ldexp(1.0, math.frexp(max(abs(lo), abs(hi)))[1] - 1) if array.dtype.kind == "f" else 1.0
    scaled = values / scale if scale != 1.0 else values
    report["value_range"] = [lo, hi]
    report["mean"] = float(scaled.mean(dtype=np.float64)) * scale
    if lo == hi:
        report["histogram"] = {"edges": [lo, hi], "counts": [int(values.size)]}
        report["suggested_isovalues"] = []
        return report
    counts, edges = np.histogram(scaled, bins=HISTOGRAM_BINS, range=(lo / scale, hi / scale))
    report["histogram"] = {"edges": [float(e) * scale for e in edges], "counts": [int(c) for c in counts]}
    fine, fine_edges = np.histogram(scaled, bins=_OTSU_BINS, range=(lo / scale, hi / scale))
    isos = otsu_thresholds(fine, fine_edges * scale, 2) + otsu_thresholds(fine, fine_edges * scale, 3)
    # Rounded to float32, the isovalue the renderer uses, unless the samples are float64: their
    # suggestions keep the precision that tells them apart (render warns where float32 cannot).
    precision = np.float64 if array.dtype == np.float64 else np.float32
    unique: list[float] = []
    for v in sorted(float(precision(v)) for v in isos):
        if lo < v < hi and all(abs(v - u) > 1e-9 * (hi - lo) for u in unique):
            unique.append(v)
    report["suggested_isovalues"] = unique
    return report


def _g(v: float, digits: int = 6) -> str:
    return f"{v:.{digits}g}"


def _digits(values: list[float]) -> int:
    """The fewest significant digits (at least 6) at which distinct values print distinctly."""
    for digits in range(6, 17):
        if len({_g(v, digits) for v in values}) == len(set(values)):
            return digits
    return 17


def format_summary(report: dict[str, Any]) -> str:
    """The text ``waveiso info`` prints."""
    dims = "x".join(str(n) for n in report["dims"])
    dtype = report["dtype"] if report["dtype"] == report["stored_dtype"] else \
        f"{report['dtype']} (stored as {report['stored_dtype']})"
    lines = [
        f"file      {report['file']} ({report['format']})",
        f"dims      {dims} (x y z; array shape (nz, ny, nx) = ({', '.join(map(str, report['shape']))}))",
        f"dtype     {dtype}",
        f"spacing   {' '.join(map(_g, report['spacing']))}",
        f"origin    {' '.join(map(_g, report['origin']))}",
        f"extent    {' '.join(map(_g, report['extent']))} (world size of the box)",
    ]
    if report["nonfinite_samples"]:
        lines.append(f"warning   {report['nonfinite_samples']} samples are NaN or infinite (render refuses them)")
    for note in report["notes"]:
        lines.append(f"note      {note}")
    if report["value_range"] is None:
        lines.append("range     (no finite samples)")
        return "\n".join(lines)
    lo, hi = report["value_range"]
    counts, edges = report["histogram"]["counts"], report["histogram"]["edges"]
    isos = report["suggested_isovalues"]
    digits = _digits([lo, hi, *edges, *isos])  # e.g. 100000.0 .. 100000.255 needs 9
    lines.append(f"range     {_g(lo, digits)} .. {_g(hi, digits)} (mean {_g(report['mean'], digits)})")
    lines.append(f"histogram ({len(counts)} bins, bar length ~ sqrt(count))")
    peak = max(counts) if counts else 0
    width = max(len(_g(e, digits)) for e in edges)
    count_width = max(len(str(c)) for c in counts)
    for k, c in enumerate(counts):
        bar = "#" * (int(round(_BAR * np.sqrt(c / peak))) if peak else 0)
        if c and not bar:
            bar = "."
        close = "]" if k == len(counts) - 1 else ")"
        lines.append(f"  [{_g(edges[k], digits):>{width}}, {_g(edges[k + 1], digits):>{width}}{close} "
                     f"{c:>{count_width}} {bar}")
    lines.append("suggested isovalues  " + (" ".join(_g(v, digits) for v in isos) if isos else
                                            "(none: the volume is constant)")
                 + ("  (Otsu thresholds: 2 and 3 classes)" if isos else ""))
    return "\n".join(lines)
