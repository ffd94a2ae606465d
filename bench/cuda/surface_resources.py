#!/usr/bin/env python3
"""Registers, stack frame and spills of every CUDA surface kernel (no GPU needed): our method
with the homogeneous composition (run-time loop bounds, and unrolled for the Figure 4 degrees
3D = d), with the tensor composition, and the frustum form, per degree and root finder.

Compiles src/cuda/surface_{lr81,mr07,rf,sturm}.cu to sm_90 cubins with the build's nvcc flags
plus `-Xptxas -v` and reads ptxas's report per kernel (machine_code.py's parser). The stack
frame holds what is indexed at run time by design (the run-time-bounds composition's power
tables, Sturm's sequence); spills are register overflow. Prints Markdown tables; writes
bench/results/cuda_surface_resources.json.

usage: python3 bench/cuda/surface_resources.py [--arch sm_90] [--jobs N] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(HERE.parent))
from machine_code import compile_cubins, find_nvcc, nvcc_version, ptxas_resources  # noqa: E402

SOURCES = ["surface_lr81.cu", "surface_mr07.cu", "surface_rf.cu", "surface_sturm.cu"]
FINDERS = ["LR81", "MR07", "RF", "Sturm"]  # enum order (roots/first_root.h)
MAX_DEGREE, MAX_AXIS_DEGREE = 18, 6  # waveiso/algebraic/surface.h
EXACT = re.compile(r"SurfaceExactMethodILNS_18SurfaceCompositionE(\d)ELi(\d+)ELi(\d+)ELNS_10RootFinderE(\d)E")
FRUSTUM = re.compile(r"SurfaceFrustumMethodILi(\d+)ELNS_10RootFinderE(\d)E")


def kernel_key(mangled: str) -> tuple[str, int, str] | None:
    """(family, degree parameter, finder) of a surface_pixels instantiation: family "homogeneous
    dynamic" or "homogeneous unrolled" (degree d), "tensor" (tensor degree D) or "frustum" (d)."""
    if "surface_pixels" not in mangled:
        return None
    if m := EXACT.search(mangled):
        composition, n, d, f = (int(g) for g in m.groups())
        if composition == 1:
            return "tensor", d, FINDERS[f]
        return ("homogeneous dynamic" if d == 0 else "homogeneous unrolled"), n, FINDERS[f]
    if m := FRUSTUM.search(mangled):
        return "frustum", int(m.group(1)), FINDERS[int(m.group(2))]
    return None


def cell(facts: dict | None) -> str:
    if not facts:
        return "-"
    return f"{facts['registers']} / {facts['stack']} / {facts['spill_stores'] + facts['spill_loads']}"


FAMILIES = {  # family: (what the degree parameter is, its values)
    "homogeneous dynamic": ("d", range(1, MAX_DEGREE + 1)),
    "homogeneous unrolled": ("d = 3D", (3, 6, 9)),
    "tensor": ("D (degree 3D)", range(1, MAX_AXIS_DEGREE + 1)),
    "frustum": ("d", range(1, MAX_DEGREE + 1)),
}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arch", default="sm_90")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--json", default=str(ROOT / "bench" / "results" / "cuda_surface_resources.json"))
    args = ap.parse_args()
    nvcc = find_nvcc()
    if nvcc is None:
        print("surface_resources: nvcc not found (set NVCC); nothing to report")
        return 0
    kernels: dict[tuple[str, int, str], dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        built = compile_cubins(nvcc, args.arch, [ROOT / "src" / "cuda" / s for s in SOURCES], Path(tmp), args.jobs,
                               ["-DNDEBUG"])
    for _, log in built:
        for name, facts in ptxas_resources(log).items():
            if (key := kernel_key(name)) is not None:
                kernels.setdefault(key, {}).update(facts)
    note = f"nvcc: {nvcc_version(nvcc)}, {args.arch}"
    print("# CUDA surface kernels: registers / stack frame bytes / spill stores+loads bytes\n")
    print(note)
    for family, (what, values) in FAMILIES.items():
        print(f"\n{family}\n")
        print(f"| {what} | " + " | ".join(FINDERS) + " |")
        print("|" + " --- |" * (len(FINDERS) + 1))
        for n in values:
            print(f"| {n} | " + " | ".join(cell(kernels.get((family, n, f))) for f in FINDERS) + " |")
    path = Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"note": note, "kernels": [
        {"family": fam, "degree": n, "finder": f, **v} for (fam, n, f), v in sorted(kernels.items())]},
        indent=2) + "\n")
    print(f"\nwrote {path}")
    missing = [(fam, n, f) for fam, (_, values) in FAMILIES.items() for n in values for f in FINDERS
               if (fam, n, f) not in kernels]
    if missing:
        sys.exit(f"surface_resources: no ptxas report for {missing}")
    spilling = sorted({f for (fam, n, f), v in kernels.items() if v["spill_stores"] + v["spill_loads"] > 0})
    if set(spilling) - {"Sturm"}:
        sys.exit(f"surface_resources: kernels of {spilling} spill; only Sturm's may (src/cuda/CMakeLists.txt)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
