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
    centres = 0.5 * (edges[:-1] + edges[1:])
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
    report["value_range"] = [lo, hi]
    report["mean"] = float(values.mean(dtype=np.float64))
    if lo == hi:
        report["histogram"] = {"edges": [lo, hi], "counts": [int(values.size)]}
        report["suggested_isovalues"] = []
        return report
    counts, edges = np.histogram(values, bins=HISTOGRAM_BINS, range=(lo, hi))
    report["histogram"] = {"edges": [float(e) for e in edges], "counts": [int(c) for c in counts]}
    fine, fine_edges = np.histogram(values, bins=_OTSU_BINS, range=(lo, hi))
    isos = otsu_thresholds(fine, fine_edges, 2) + otsu_thresholds(fine, fine_edges, 3)
    unique: list[float] = []
    for v in sorted(isos):
        if lo < v < hi and all(abs(v - u) > 1e-9 * (hi - lo) for u in unique):
            unique.append(float(np.float32(v)))
    report["suggested_isovalues"] = unique
    return report


def _g(v: float) -> str:
    return f"{v:.6g}"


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
    lines.append(f"range     {_g(lo)} .. {_g(hi)} (mean {_g(report['mean'])})")
    counts, edges = report["histogram"]["counts"], report["histogram"]["edges"]
    lines.append(f"histogram ({len(counts)} bins, bar length ~ sqrt(count))")
    peak = max(counts) if counts else 0
    width = max(len(_g(e)) for e in edges)
    count_width = max(len(str(c)) for c in counts)
    for k, c in enumerate(counts):
        bar = "#" * (int(round(_BAR * np.sqrt(c / peak))) if peak else 0)
        if c and not bar:
            bar = "."
        close = "]" if k == len(counts) - 1 else ")"
        lines.append(f"  [{_g(edges[k]):>{width}}, {_g(edges[k + 1]):>{width}}{close} {c:>{count_width}} {bar}")
    isos = report["suggested_isovalues"]
    lines.append("suggested isovalues  " + (" ".join(map(_g, isos)) if isos else "(none: the volume is constant)")
                 + ("  (Otsu thresholds: 2 and 3 classes)" if isos else ""))
    return "\n".join(lines)
