"""The waveiso command line (``waveiso`` or ``python -m waveiso``).

Subcommands:
    demo    benchmark every composition x root finder on Marschner-Lobb cells (waveiso.demo)

Errors are reported as one line on stderr with a non-zero exit status: 2 for bad arguments,
1 for failures while running.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from waveiso import __version__
from waveiso.demo import DemoConfig, format_report, run_demo

__all__ = ["main"]

# --quick: a run of well under a second, for smoke tests.
_QUICK = {"cells": 10_000, "repeat": 1}
_FULL = {"cells": DemoConfig.cells, "repeat": DemoConfig.repeat}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse prints the usage too; one line is enough
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _degrees(text: str) -> tuple[int, ...]:
    try:
        degrees = tuple(int(d) for d in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a comma-separated list of 1, 2, 3, got {text!r}") from None
    if not degrees or any(d not in (1, 2, 3) for d in degrees):
        raise argparse.ArgumentTypeError(f"expected a comma-separated list of 1, 2, 3, got {text!r}")
    return degrees


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="waveiso", description="Wavelet-based multiresolution isosurface rendering.")
    parser.add_argument("--version", action="version", version=f"waveiso {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    demo = commands.add_parser(
        "demo", help="benchmark compositions x root finders on Marschner-Lobb cells",
        description="Solve many random cells of the Marschner-Lobb volume with every composition method "
                    "and root finder in float32, timed in C++, checked against a float64 reference.")
    demo.add_argument("--quick", action="store_true",
                      help=f"short run: {_QUICK['cells']} cells, {_QUICK['repeat']} repeat (explicit options win)")
    demo.add_argument("--cells", type=int, help=f"random cells per degree (default {_FULL['cells']})")
    demo.add_argument("--repeat", type=int, help=f"timed runs per pair, median reported (default {_FULL['repeat']})")
    demo.add_argument("--degrees", type=_degrees, default=DemoConfig.degrees, help="e.g. 1,3 (default 1,2,3)")
    demo.add_argument("--size", type=int, default=DemoConfig.size, help="samples per axis (default %(default)s)")
    demo.add_argument("--iso", type=float, default=DemoConfig.iso, help="isovalue (default %(default)s)")
    demo.add_argument("--iterations", type=int, default=DemoConfig.iterations,
                      help="fixed root-finder iterations (default %(default)s)")
    demo.add_argument("--tolerance", type=float, default=DemoConfig.tolerance,
                      help="if > 0, iterate to this tolerance in s instead")
    demo.add_argument("--seed", type=int, default=DemoConfig.seed, help="random seed (default %(default)s)")
    demo.add_argument("--json", type=Path, metavar="PATH", help="also write the figures and their context as JSON")
    demo.set_defaults(run=_run_demo)
    return parser


def _run_demo(args: argparse.Namespace) -> int:
    if args.json is not None and not args.json.parent.is_dir():  # fail before the run, not after
        raise ValueError(f"--json: folder {args.json.parent} does not exist")
    sizes = _QUICK if args.quick else _FULL
    config = DemoConfig(
        size=args.size,
        cells=sizes["cells"] if args.cells is None else args.cells,
        degrees=args.degrees,
        iso=args.iso,
        iterations=args.iterations,
        tolerance=args.tolerance,
        repeat=sizes["repeat"] if args.repeat is None else args.repeat,
        seed=args.seed,
    )
    report = run_demo(config)
    print(format_report(report))
    if args.json is not None:
        args.json.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")
    return 0


def main(argv: list[str] | None = None) -> int:
    args = _build_parser().parse_args(argv)
    try:
        return args.run(args)
    except (ValueError, TypeError, OSError) as e:
        print(f"waveiso: error: {e}", file=sys.stderr)
        return 1
