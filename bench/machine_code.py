#!/usr/bin/env python3
"""Machine-code facts behind Tables 1 and 2: registers, stack and FMUL/FADD/FFMA counts.

CUDA (no GPU needed): compiles bench/cuda/table_kernels.cu to an sm_90 cubin with
`nvcc -cubin -Xptxas -v` (registers, stack frame, spills per kernel) and disassembles it with
`cuobjdump -sass` (static counts of FMUL, FADD, FFMA and of local-memory loads/stores per kernel).
The paper's Table 1 counts come from the CUDA compiler's machine code the same way.

CPU: compiles bench/stack_frames.cpp with the host C++ compiler and -O3 -fstack-usage (stack
frame of each function, everything it calls inlined; GCC, or clang >= 14).

Each part is skipped, with a message, when its tool is missing: nvcc ($NVCC, PATH,
/usr/local/cuda/bin), cuobjdump ($CUOBJDUMP, PATH, beside nvcc, or the pip package
nvidia-cuda-cuobjdump in a virtual environment; it needs nvdisasm, package nvidia-cuda-nvdisasm,
beside it or on PATH), the C++ compiler ($CXX, c++, g++).
Standard library only. Prints Markdown tables; writes bench/results/machine_code.json.

usage: python3 bench/machine_code.py [--arch sm_90] [--json PATH]
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
INCLUDE = ROOT / "include"

TABLE1 = ["naive", "pf", "sb0", "sb1", "sb2"]
TABLE1_NAMES = {"naive": "naive", "pf": "PF", "sb0": "SB0", "sb1": "SB1", "sb2": "SB2"}
PAPER_TABLE1 = {  # GTX 285: mul, add, registers
    "naive": (1839, 990, 135), "pf": (234, 360, 27), "sb0": (741, 483, 72),
    "sb1": (687, 490, 60), "sb2": (720, 558, 66),
}
TABLE2 = ["lr81", "mr07", "rf", "sturm", "sturm_f32"]
TABLE2_NAMES = {"lr81": "LR81", "mr07": "MR07", "rf": "RF", "sturm": "Sturm",
                "sturm_f32": "Sturm f32 (paper's)"}
PAPER_TABLE2_REG = {"lr81": "42", "mr07": "30+9d+2i", "rf": "43", "sturm": "-", "sturm_f32": "73"}
TRANSFORMS = ["transform_power", "transform_sb"]
UNROLL = ["unroll_templated", "unroll_dynamic"]


def find_tool(env: str, names: list[str], extra: list[Path]) -> Path | None:
    """$env if set (a path or a name on PATH; None if neither), else the first of names on PATH,
    else the first existing file of extra."""
    if value := os.environ.get(env):
        found = shutil.which(value)
        return Path(found) if found else None
    for n in names:
        if found := shutil.which(n):
            return Path(found)
    return next((p for p in extra if p.is_file()), None)


def run(cmd: list[str], env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)


# ---- CUDA ---------------------------------------------------------------------------------------

def ptxas_resources(log: str) -> dict[str, dict]:
    """Per kernel: registers, stack frame bytes, spill stores/loads, from `ptxas -v` output."""
    out: dict[str, dict] = {}
    current = None
    for line in log.splitlines():
        if m := re.search(r"Function properties for (\w+)", line):
            current = out.setdefault(m.group(1), {})
        elif current is not None and (m := re.search(
                r"(\d+) bytes stack frame, (\d+) bytes spill stores, (\d+) bytes spill loads", line)):
            current.update(stack=int(m.group(1)), spill_stores=int(m.group(2)),
                           spill_loads=int(m.group(3)))
        elif current is not None and (m := re.search(r"Used (\d+) registers", line)):
            current["registers"] = int(m.group(1))
    return out


SASS_INSTRUCTION = re.compile(r"/\*[0-9a-f]{4,}\*/\s+(?:@!?U?P[T0-9]+\s+)?([A-Z][A-Z0-9_]*)")
COUNTED = {"FMUL": "FMUL", "FMUL32I": "FMUL", "FADD": "FADD", "FADD32I": "FADD",
           "FFMA": "FFMA", "FFMA32I": "FFMA", "LDL": "LDL", "STL": "STL"}


def sass_counts(sass: str) -> dict[str, dict]:
    """Per kernel: static counts of FMUL, FADD, FFMA, LDL, STL and of all instructions."""
    out: dict[str, dict] = {}
    current = None
    for line in sass.splitlines():
        if m := re.search(r"Function : (\w+)", line):
            current = out.setdefault(m.group(1), {k: 0 for k in ("FMUL", "FADD", "FFMA", "LDL",
                                                                  "STL", "instructions")})
        elif current is not None and (m := SASS_INSTRUCTION.search(line)):
            current["instructions"] += 1
            if (kind := COUNTED.get(m.group(1))) is not None:
                current[kind] += 1
    return out


NVCC_FLAGS = ["-std=c++20", "--expt-relaxed-constexpr", "-O3"]


def find_nvcc() -> Path | None:
    return find_tool("NVCC", ["nvcc"], [Path("/usr/local/cuda/bin/nvcc")])


def find_cuobjdump(nvcc: Path) -> Path | None:
    """cuobjdump: $CUOBJDUMP, PATH, beside nvcc, or the pip package's in a virtual environment."""
    venvs = [ROOT / ".venv", Path(sys.prefix)]
    pip_bins = [Path(p) for v in venvs for p in
                glob.glob(str(v / "lib" / "python3*" / "site-packages" / "nvidia" / "cu*" / "bin" / "cuobjdump"))]
    return find_tool("CUOBJDUMP", ["cuobjdump"], [nvcc.parent / "cuobjdump", *pip_bins])


def nvcc_version(nvcc: Path) -> str:
    return run([str(nvcc), "--version"]).stdout.strip().splitlines()[-1]


def cubin_flags(arch: str, extra: list[str] | None = None) -> list[str]:
    """nvcc's flags for a cubin of `arch` with ptxas's resource report, `extra` after NVCC_FLAGS."""
    return [*NVCC_FLAGS, *(extra or []), "-cubin", f"-arch={arch}", "-Xptxas", "-v"]


def compile_cubin(nvcc: Path, arch: str, source: Path, cubin: Path, extra: list[str] | None = None) -> str:
    """Compiles `source` to `cubin` with cubin_flags; ptxas's report (exits with nvcc's output
    where it fails)."""
    res = run([str(nvcc), *cubin_flags(arch, extra), "-I", str(INCLUDE), "-o", str(cubin), str(source)])
    if res.returncode != 0:
        sys.exit(f"nvcc failed on {source.name}:\n{res.stdout}{res.stderr}")
    return res.stdout + res.stderr


def compile_cubins(nvcc: Path, arch: str, sources: list[Path], tmp: Path, jobs: int,
                   extra: list[str] | None = None) -> list[tuple[Path, str]]:
    """compile_cubin of each source into tmp, `jobs` at once: (cubin, ptxas report) per source."""
    cubins = [tmp / (s.name + ".cubin") for s in sources]
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        logs = list(pool.map(lambda sc: compile_cubin(nvcc, arch, *sc, extra), zip(sources, cubins)))
    return list(zip(cubins, logs))


def cubin_sass(cuobjdump: Path, cubin: Path) -> tuple[str | None, str]:
    """The SASS of `cubin` (cuobjdump -sass, which runs nvdisasm from beside it or PATH), or None
    and why not."""
    env = dict(os.environ, PATH=f"{cuobjdump.parent}{os.pathsep}{os.environ.get('PATH', '')}")
    res = run([str(cuobjdump), "-sass", str(cubin)], env=env)
    if res.returncode != 0:
        return None, f"cuobjdump failed: {res.stderr.strip()}"
    return res.stdout, ""


def cuda_facts(arch: str, tmp: Path) -> tuple[dict | None, str]:
    nvcc = find_nvcc()
    if nvcc is None:
        return None, "CUDA part skipped: nvcc not found (set NVCC)"
    cubin = tmp / "table_kernels.cubin"
    kernels = ptxas_resources(compile_cubin(nvcc, arch, BENCH / "cuda" / "table_kernels.cu", cubin))
    note = f"nvcc: {nvcc_version(nvcc)}; flags: {' '.join(cubin_flags(arch))}"

    cuobjdump = find_cuobjdump(nvcc)
    if cuobjdump is None:
        return {"kernels": kernels, "sass": False}, note + "\nSASS counts skipped: cuobjdump not found"
    sass, why_not = cubin_sass(cuobjdump, cubin)
    if sass is None:
        return {"kernels": kernels, "sass": False}, note + f"\nSASS counts skipped: {why_not}"
    for name, counts in sass_counts(sass).items():
        kernels.setdefault(name, {}).update(counts)
    return {"kernels": kernels, "sass": True, "arch": arch}, note + f"\ncuobjdump: {cuobjdump}"


# ---- CPU ----------------------------------------------------------------------------------------

def cpu_frames(tmp: Path) -> tuple[dict | None, str]:
    cxx = find_tool("CXX", ["c++", "g++"], [])
    if cxx is None:
        return None, "CPU stack frames skipped: no C++ compiler found (set CXX)"
    obj = tmp / "stack_frames.o"
    flags = ["-std=c++20", "-O3", "-fstack-usage"]
    res = run([str(cxx), *flags, "-I", str(INCLUDE), "-c", str(BENCH / "stack_frames.cpp"), "-o", str(obj)])
    su = obj.with_suffix(".su")
    if res.returncode != 0 or not su.is_file():
        return None, f"CPU stack frames skipped: {cxx} -fstack-usage failed\n{res.stderr}"
    frames = {}
    for line in su.read_text().splitlines():
        # GCC writes the demangled name (...frames::table1_pf(...)), clang the mangled one
        # (..._ZN7waveiso5bench6frames9table1_pfE...).
        if m := re.search(r"frames::(\w+)\(.*\t(\d+)\t", line):
            frames[m.group(1)] = int(m.group(2))
        elif m := re.search(r"6frames(\d+)(\w+).*\t(\d+)\t", line):
            frames[m.group(2)[: int(m.group(1))]] = int(m.group(3))
    version = run([str(cxx), "--version"]).stdout.splitlines()[0]
    return frames, f"host: {version}; flags: {' '.join(flags)}"


# ---- report -------------------------------------------------------------------------------------

def table(title: str, header: list[str], rows: list[list]) -> None:
    print(f"\n{title}\n")
    print("| " + " | ".join(header) + " |")
    print("|" + " --- |" * len(header))
    for r in rows:
        print("| " + " | ".join(str(c) for c in r) + " |")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arch", default="sm_90", help="CUDA architecture (default sm_90: H100/H200)")
    ap.add_argument("--json", default=str(BENCH / "results" / "machine_code.json"))
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as d:
        cuda, cuda_note = cuda_facts(args.arch, Path(d))
        cpu, cpu_note = cpu_frames(Path(d))
    print("# Machine code: registers, stack and float instructions\n")
    print(cuda_note)
    print(cpu_note)

    k = cuda["kernels"] if cuda else {}
    sass = bool(cuda and cuda["sass"])
    cpu = cpu or {}

    def get(name: str, key: str):
        return k.get(name, {}).get(key, "-")

    def frame(name: str):
        return cpu.get(name, "-")

    def mul_add(name: str) -> tuple:
        if not sass:
            return "-", "-"
        e = k.get(name, {})
        return e["FMUL"] + e["FFMA"], e["FADD"] + e["FFMA"]

    rows = []
    for m in TABLE1:
        name = f"table1_{m}"
        mul, add = mul_add(name)
        p = PAPER_TABLE1[m]
        rows.append([TABLE1_NAMES[m], p[2], get(name, "registers"), get(name, "stack"),
                     get(name, "FMUL"), get(name, "FADD"), get(name, "FFMA"), f"{p[0]} / {p[1]}",
                     f"{mul} / {add}", frame(name)])
    for name in TRANSFORMS:
        mul, add = mul_add(name)
        rows.append([name, "-", get(name, "registers"), get(name, "stack"), get(name, "FMUL"),
                     get(name, "FADD"), get(name, "FFMA"), "-", f"{mul} / {add}", frame(name)])
    table(f"Table 1 kernels, D = 3, float, {args.arch} (static SASS counts; mul = FMUL + FFMA, "
          "add = FADD + FFMA)",
          ["method", "reg paper (GTX 285)", "reg", "stack B", "FMUL", "FADD", "FFMA",
           "mul / add paper", "mul / add SASS", "CPU frame B"], rows)

    rows = [[TABLE2_NAMES[f], PAPER_TABLE2_REG[f], get(f"table2_{f}", "registers"),
             get(f"table2_{f}", "stack"), get(f"table2_{f}", "LDL"), get(f"table2_{f}", "STL"),
             frame(f"table2_{f}")] for f in TABLE2]
    table(f"Table 2 kernels, degree 9, float, {args.arch}",
          ["finder", "reg paper (GTX 285)", "reg", "stack B", "LDL", "STL", "CPU frame B"], rows)

    rows = [[name.removeprefix("unroll_"), get(name, "registers"), get(name, "stack"),
             get(name, "LDL"), get(name, "STL"), get(name, "instructions"), frame(name)]
            for name in UNROLL]
    table(f"Unrolling (paper 3.6): SB2 + LR81, D = 3, {args.arch}",
          ["variant", "reg", "stack B", "LDL", "STL", "SASS instructions", "CPU frame B"], rows)

    path = Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"cuda": cuda, "cuda_note": cuda_note, "cpu_frames": cpu or None,
                                "cpu_note": cpu_note}, indent=2) + "\n")
    print(f"\nwrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
