"""What ``waveiso info`` reports about a volume: sizes, type, geometry, value range, a histogram
and suggested isovalues.

Suggested isovalues are Otsu thresholds of the samples' histogram (256 bins over the finite
value range): the value that best splits the samples into two classes (maximal between-class
variance), then the two values that best split them into three. A threshold is the edge between
the last bin of one class and the first of the next, so it lies between the two populations -
for a scan, typically between background and tissue, and between tissue and bone. Where empty
bins separate the classes, every edge among them splits alike: the threshold is the middle of
that gap (a 0/255 mask gives 127.5, not a value next to 0 or 255). They are sorted and
duplicates dropped; a constant volume has none.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from waveiso.formats import VolumeFile

__all__ = ["HISTOGRAM_BINS", "format_summary", "histogram", "otsu_thresholds", "suggest_isovalues", "suggestions",
           "summarize"]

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

    def middle(best: float, scores: np.ndarray, cut: int) -> float:
        """The middle of the run of cuts around ``cut`` (scores[c] of cut c + 1) that score as
        well: the cuts across empty bins, whose classes and so scores are exactly the same."""
        first = last = cut
        while first > 1 and scores[first - 2] == best:
            first -= 1
        while last < n - 1 and scores[last] == best:
            last += 1
        return 0.5 * (float(edges[first]) + float(edges[last]))

    cuts = np.arange(1, n)
    if classes == 2:
        scores = score(np.zeros_like(cuts), cuts) + score(cuts, np.full_like(cuts, n))
        k = int(np.argmax(scores))
        return [middle(scores[k], scores, int(cuts[k]))]
    a, b = np.meshgrid(cuts, cuts, indexing="ij")
    total_score = np.where(a < b, score(np.zeros_like(a), a) + score(a, b) + score(b, np.full_like(b, n)), -np.inf)
    i, j = np.unravel_index(int(np.argmax(total_score)), total_score.shape)
    best = total_score[i, j]
    if not np.isfinite(best):
        return []
    # each cut moved alone, the other held: the runs of empty bins around them
    return [middle(best, total_score[:, j], int(cuts[i])), middle(best, total_score[i, :], int(cuts[j]))]


def histogram(values: np.ndarray, bins: int) -> tuple[np.ndarray, np.ndarray]:
    """numpy's histogram of finite ``values`` that are not all equal, over their range, as
    (counts, edges). Computed on the values' offsets from the smallest, divided by a power of
    two near the largest magnitude (exact): values near float64's limit would overflow, and
    numpy finds no bins in a range far narrower than the values' magnitude."""
    lo, hi = values.min(), values.max()
    if values.dtype.kind == "f":
        scale = math.ldexp(1.0, math.frexp(max(abs(float(lo)), abs(float(hi))))[1] - 1)
        low, offsets = float(lo) / scale, values.astype(np.float64) / scale - float(lo) / scale
    else:
        scale, low, offsets = 1.0, float(lo), (values - lo).astype(np.float64)  # ints: the offsets exact
    counts, edges = np.histogram(offsets, bins=bins, range=(0.0, float(offsets.max())))
    return counts, (edges + low) * scale


def suggestions(values: np.ndarray) -> tuple[list[float], list[float]]:
    """The Otsu thresholds of finite ``values`` (see above) for 2 classes, and for 2 and 3
    sorted without duplicates, each strictly between the smallest and largest value: rounded to
    float32, the isovalue the renderer uses, unless the values are float64, whose suggestions
    keep the precision that tells them apart (render warns where float32 cannot)."""
    lo, hi = float(values.min()), float(values.max())
    if lo == hi:
        return [], []
    counts, edges = histogram(values, _OTSU_BINS)
    precision = np.float64 if values.dtype == np.float64 else np.float32

    def kept(thresholds: list[float]) -> list[float]:
        return [v for v in (float(precision(t)) for t in thresholds) if lo < v < hi]

    two = kept(otsu_thresholds(counts, edges, 2))
    every: list[float] = []
    for v in sorted(two + kept(otsu_thresholds(counts, edges, 3))):
        if all(abs(v - u) > 1e-9 * (hi - lo) for u in every):
            every.append(v)
    return two, every


def suggest_isovalues(samples: Any) -> list[float]:
    """Isovalues for a first look at a volume's samples (a numpy array, or a VolumeFile of
    waveiso.read_file): the Otsu thresholds that split its finite samples into two and into three
    classes (see above), sorted; what ``waveiso info`` suggests. Empty for a constant volume."""
    array = samples.array if isinstance(samples, VolumeFile) else np.asarray(samples)
    if array.dtype.kind not in "iuf":
        raise TypeError(f"samples: expected numbers (a numpy array or a VolumeFile), got {array.dtype} values")
    values = array[np.isfinite(array)] if array.dtype.kind == "f" else array.reshape(-1)
    return suggestions(values)[1] if values.size else []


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
        "dataset": file.dataset,
        "description": file.description,
    }
    if values.size == 0:
        report.update(value_range=None, mean=None, histogram={"edges": [], "counts": []}, suggested_isovalues=[])
        return report
    lo, hi = float(values.min()), float(values.max())
    # A sum of values near float64's limit overflows: take the mean of the values divided by a
    # power of two near the largest magnitude, which is exact.
    scale = math.ldexp(1.0, math.frexp(max(abs(lo), abs(hi)))[1] - 1) if array.dtype.kind == "f" else 1.0
    report["value_range"] = [lo, hi]
    report["mean"] = float((values / scale if scale != 1.0 else values).mean(dtype=np.float64)) * scale
    if lo == hi:
        report["histogram"] = {"edges": [lo, hi], "counts": [int(values.size)]}
        report["suggested_isovalues"] = []
        return report
    counts, edges = histogram(values, HISTOGRAM_BINS)
    report["histogram"] = {"edges": [float(e) for e in edges], "counts": [int(c) for c in counts]}
    report["suggested_isovalues"] = suggestions(values)[1]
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
    lines = [f"file      {report['file']} ({report['format']})"]
    if report["dataset"] is not None:  # the array or series of several that was read
        lines.append(f"dataset   {report['dataset']}")
    if report["description"]:
        lines.append(f"series    {report['description']}")
    lines += [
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
    none = "(none: the volume is constant)" if lo == hi else "(none: float32 has no value between the samples')"
    lines.append("suggested isovalues  " + (" ".join(_g(v, digits) for v in isos) if isos else none)
                 + ("  (Otsu thresholds: 2 and 3 classes)" if isos else ""))
    return "\n".join(lines)
