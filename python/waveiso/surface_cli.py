"""``waveiso surface``: render a single algebraic surface {f = 0} in a box to PNG (paper §4.1).

    waveiso surface "x^2 + y^2 + z^2 - (xyz)^3 - x^2 y - 1" --box -1.5 -1.5 -1.5 1.5 1.5 1.5 -o s.png
    waveiso surface --example fig4c -o fig4c.png --depth fig4c.npy --stats fig4c.json
    waveiso surface --example fig4c --method frustum -o ff.png        # the frustum form [RS08]
    waveiso surface --example fig4c --backend cuda -o fig4c.png         # on the GPU
    waveiso surface --list-examples

The formula is parsed by waveiso.polynomial (never evaluated as code). Without --eye/--target/--up
the camera frames the box as ``waveiso render`` frames a volume (an example brings its own view
direction); any of them given replaces that part of the view only. Errors are one line on stderr
and a non-zero exit status, outputs are written whole or not at all (waveiso.cli's rules).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from waveiso import ROOT_FINDERS
from waveiso.cli import (
    _ITERATIONS_UNUSED,
    _RENDER_OPTIONS,
    _add_camera_options,
    _camera,
    _check_outputs,
    _created_folders,
    _finite,
    _lower,
    _npy_bytes,
    _option_error,
    _threads,
    _threads_text,
    _UsageError,
)
from waveiso.image import write_files
from waveiso.surface import DEFAULT_BOX, SURFACE_COMPOSITIONS, SURFACE_METHODS, AlgebraicSurface
from waveiso.surface_examples import EXAMPLES, example

__all__ = ["add_surface_command"]


def add_surface_command(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser(
        "surface", help="render a single algebraic surface {f = 0} in a box to PNG",
        description="Render the surface {f = 0} of a polynomial f(x, y, z) inside a box to a PNG image (transparent "
                    "where rays miss), optionally with its depth (float32 .npy, world units, inf on a miss) and "
                    "statistics (.json). The formula takes numbers, x, y, z, + - * / ^ (or **), parentheses and "
                    "implicit products (16xyz, 4(x^2 + y^2)); each variable's degree is at most 6. The root "
                    "finder iterates to --tolerance; --tolerance 0 runs the paper's Figure 4 setting instead, "
                    "6(d+1) iterations for degree d (or --iterations). Without --eye/--target/--up the camera "
                    "frames the box.")
    p.add_argument("polynomial", nargs="?", metavar="EXPR", help="formula in x, y, z (quote it), e.g. 'x^2+y^2+z^2-1'")
    p.add_argument("--example", type=_lower, choices=tuple(EXAMPLES), metavar="NAME",
                   help=f"a built-in surface instead of EXPR: {', '.join(EXAMPLES)} (see --list-examples)")
    p.add_argument("--list-examples", action="store_true", help="print the built-in surfaces and exit")
    p.add_argument("--box", type=_finite, nargs=6, metavar=("X0", "Y0", "Z0", "X1", "Y1", "Z1"),
                   help="the box the surface is rendered in (default: the example's, else -1 -1 -1 1 1 1)")
    p.add_argument("-o", "--output", type=Path, metavar="OUT.png", help="image file to write (required)")
    p.add_argument("--depth", type=Path, metavar="OUT.npy", help="also write the depth as a float32 .npy array")
    p.add_argument("--stats", type=Path, metavar="OUT.json", help="also write timing and settings as JSON")
    method = p.add_argument_group("method")
    method.add_argument("--method", type=_lower, choices=SURFACE_METHODS, default="exact",
                        help="exact (our method: composition + first root) or frustum (the frustum form [RS08])")
    method.add_argument("--composition", type=_lower, choices=SURFACE_COMPOSITIONS, default="auto",
                        help="our method's composition: homogeneous (degree d), tensor (eq. 3, degree 3D) or "
                             "auto (default)")
    method.add_argument("--rootfinder", type=_lower, choices=ROOT_FINDERS, default="lr81", help="default lr81")
    method.add_argument("--tolerance", type=float, default=None,
                        help="root-finder tolerance in units of the ray's segment in the box, 0 for fixed "
                             "iterations (default 1e-6)")
    method.add_argument("--iterations", type=int, default=None,
                        help="fixed root-finder iterations with --tolerance 0 "
                             "(default: the paper's 6(d+1), at most 64)")
    method.add_argument("--threads", type=_threads, default=0, help="threads, 0 for every core (default 0)")
    method.add_argument("--backend", type=_lower, choices=("cpu", "cuda"), default="cpu",
                        help="cpu (default) or cuda: an error says why where cuda cannot run")
    _add_camera_options(p, target_help="default: the box's centre")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(run=_run_surface)


def _list_examples() -> int:
    for name, e in EXAMPLES.items():
        lo, hi = e.box
        print(f"{name}  {e.polynomial}\n        box {' '.join(f'{v:g}' for v in lo + hi)}  {e.description}")
    return 0


def _run_surface(args: argparse.Namespace) -> int:
    if args.list_examples:
        return _list_examples()
    if (args.polynomial is None) == (args.example is None):
        raise _UsageError("give either a formula EXPR or --example NAME (one of them)")
    if args.output is None:
        raise _UsageError("-o: an output image OUT.png is required")
    if args.output.suffix.lower() != ".png":
        raise _UsageError(f"-o: expected a .png file name, got {args.output}")
    outputs = _check_outputs(None, {"-o": args.output, "--depth": args.depth, "--stats": args.stats},
                             create_folders=True)
    with _created_folders(outputs.values()):  # as render's
        return _render_surface(args, outputs)


def _render_surface(args: argparse.Namespace, outputs: dict[str, Path]) -> int:
    """The work of surface once its arguments are checked: parse, render, write and report."""
    chosen = example(args.example) if args.example is not None else None
    formula = chosen.polynomial if chosen else args.polynomial
    if args.box is not None:
        box = (tuple(args.box[:3]), tuple(args.box[3:]))
    else:
        box = chosen.box if chosen else DEFAULT_BOX
    try:
        surface = AlgebraicSurface(formula, box, threads=args.threads)
    except ValueError as e:
        raise _option_error(e, {**_RENDER_OPTIONS, "box": "--box"}) from None
    camera = _camera(args, surface, chosen.direction if chosen else None)
    try:
        frame = surface.render(camera, rootfinder=args.rootfinder, composition=args.composition, method=args.method,
                               backend=args.backend, iterations=args.iterations, tolerance=args.tolerance)
    except ValueError as e:
        raise _option_error(e) from None

    contents = {outputs["-o"]: frame.png(None if args.background is None else tuple(args.background))}
    if "--depth" in outputs:
        contents[outputs["--depth"]] = _npy_bytes(frame.depth)
    if "--stats" in outputs:
        report = dict(frame.stats)
        report["example"] = args.example
        report["camera"] = {"eye": list(camera.eye), "target": list(camera.target), "up": list(camera.up),
                            "fov_y": camera.fov_y, "width": camera.width, "height": camera.height}
        names = {"-o": "image", "--depth": "depth", "--stats": "stats"}
        report["outputs"] = {names[option]: str(path) for option, path in outputs.items()}
        contents[outputs["--stats"]] = (json.dumps(report, indent=2) + "\n").encode()
    write_files(contents)
    if args.iterations is not None and args.tolerance != 0:
        print(f"waveiso: warning: {_ITERATIONS_UNUSED}", file=sys.stderr)
    if args.method == "frustum" and args.composition != "auto":
        print("waveiso: warning: --composition has no effect with --method frustum (the frustum form [RS08] "
              "composes no polynomial of ours)", file=sys.stderr)
    if not args.quiet:
        s = frame.stats
        how = s["method"] if s["composition"] is None else f"{s['method']} {s['composition']}"
        where = s["device"] if s["backend"] == "cuda" else _threads_text(s['threads'])
        print(f"rendered {s['width']}x{s['height']} in {s['render_ms']:.1f} ms ({s['hits']} hits, degree "
              f"{s['degree']}, {how}, {s['rootfinder']}, {where}) -> {args.output}", file=sys.stdout)
    return 0
