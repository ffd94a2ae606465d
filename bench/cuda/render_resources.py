#!/usr/bin/env python3
"""Registers, stack frame and spills of every CUDA render kernel, per degree (no GPU needed),
the multiresolution kernels (SB2 and sampling over a LodSceneView) included.

Compiles src/cuda/render_d{1,2,3}.cu and render_d3_sturm.cu (every composition) to sm_90 cubins
with the build's nvcc flags plus `-Xptxas -v`, reads ptxas's report per kernel (machine_code.py's
parser) and, where cuobjdump is found (as for machine_code.py), counts the local-memory loads and
stores (LDL/STL) in each kernel's SASS: the stack frame holds the octree walker's stack and
Sturm's sequence by design; spills are register overflow. Prints Markdown tables; writes
bench/results/cuda_render_resources.json.

usage: python3 bench/cuda/render_resources.py [--arch sm_90] [--jobs N] [--json PATH]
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
from machine_code import (  # noqa: E402
    compile_cubins, cubin_sass, find_cuobjdump, find_nvcc, nvcc_version, ptxas_resources, sass_counts)

SOURCES = ["render_d1.cu", "render_d2.cu", "render_d3.cu", "render_d3_sturm.cu"]
COMPOSITIONS = ["naive", "PF", "SB0", "SB1", "SB2"]  # enum order (poly/compose.h)
FINDERS = ["LR81", "MR07", "RF", "Sturm"]  # enum order (roots/first_root.h)
EXACT = re.compile(r"ExactMethodILi(\d)ELNS_11CompositionE(\d)ELNS_10RootFinderE(\d)E")
SAMPLING = re.compile(r"SamplingMethodILi(\d)E")


def kernel_key(mangled: str) -> tuple[int, str] | None:
    """(degree, "composition finder" or "sampling") of a render_pixels instantiation, prefixed
    "lod " for the multiresolution kernels (a LodSceneView scene)."""
    if "render_pixels" not in mangled:
        return None
    lod = "lod " if "LodSceneView" in mangled else ""  # FrameJobOf<const LodSceneView*>
    if m := EXACT.search(mangled):
        return int(m.group(1)), f"{lod}{COMPOSITIONS[int(m.group(2))]} {FINDERS[int(m.group(3))]}"
    if m := SAMPLING.search(mangled):
        return int(m.group(1)), f"{lod}sampling"
    return None


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arch", default="sm_90")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--json", default=str(ROOT / "bench" / "results" / "cuda_render_resources.json"))
    args = ap.parse_args()
    nvcc = find_nvcc()
    if nvcc is None:
        print("render_resources: nvcc not found (set NVCC); nothing to report")
        return 0
    cuobjdump = find_cuobjdump(nvcc)

    kernels: dict[tuple[int, str], dict] = {}
    note = f"nvcc: {nvcc_version(nvcc)}, {args.arch}"
    with tempfile.TemporaryDirectory() as tmp:
        built = compile_cubins(nvcc, args.arch, [ROOT / "src" / "cuda" / s for s in SOURCES], Path(tmp), args.jobs,
                               ["-DNDEBUG", "-DWAVEISO_CUDA_ALL_COMPOSITIONS=1"])
        for _, log in built:
            for name, facts in ptxas_resources(log).items():
                if (key := kernel_key(name)) is not None:
                    kernels.setdefault(key, {}).update(facts)
        if cuobjdump is None:
            note += "; SASS counts skipped: cuobjdump not found"
        else:
            for cubin, _ in built:
                sass, why_not = cubin_sass(cuobjdump, cubin)
                if sass is None:
                    note += f"; SASS counts skipped: {why_not}"
                    break
                for name, counts in sass_counts(sass).items():
                    if (key := kernel_key(name)) is not None:
                        kernels.setdefault(key, {}).update(LDL=counts["LDL"], STL=counts["STL"])

    print("# CUDA render kernels: registers / stack frame bytes / spill stores+loads bytes"
          + (" / SASS LDL+STL" if cuobjdump else "") + "\n")
    print(note)
    for degree in (1, 2, 3):
        print(f"\nDegree {degree} (tri-{['linear', 'quadratic', 'cubic'][degree - 1]}); "
              f"sampling: {cell(kernels.get((degree, 'sampling')))}; "
              f"multiresolution sampling: {cell(kernels.get((degree, 'lod sampling')))}\n")
        print("| composition | " + " | ".join(FINDERS) + " |")
        print("|" + " --- |" * (len(FINDERS) + 1))
        for c in COMPOSITIONS:
            print(f"| {c} | " + " | ".join(cell(kernels.get((degree, f"{c} {f}"))) for f in FINDERS) + " |")
        print("| SB2, multiresolution | " + " | ".join(cell(kernels.get((degree, f"lod SB2 {f}"))) for f in FINDERS)
              + " |")
    path = Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"note": note, "kernels": [
        {"degree": d, "kernel": k, **v} for (d, k), v in sorted(kernels.items())]}, indent=2) + "\n")
    print(f"\nwrote {path}")
    expected = [f"{c} {f}" for c in COMPOSITIONS for f in FINDERS] + [f"lod SB2 {f}" for f in FINDERS]
    missing = [(d, k) for d in (1, 2, 3) for k in expected + ["sampling", "lod sampling"] if (d, k) not in kernels]
    if missing:
        sys.exit(f"render_resources: no ptxas report for {missing}")
    return 0


def cell(facts: dict | None) -> str:
    if not facts:
        return "-"
    text = f"{facts['registers']} / {facts['stack']} / {facts['spill_stores'] + facts['spill_loads']}"
    if "LDL" in facts:
        text += f" / {facts['LDL'] + facts['STL']}"
    return text


if __name__ == "__main__":
    sys.exit(main())
