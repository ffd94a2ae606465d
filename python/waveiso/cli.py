"""The waveiso command line (``waveiso`` or ``python -m waveiso``).

Subcommands:
    render      render the isosurface of a volume file to PNG (+ depth .npy, stats .json)
    info        sizes, type, spacing, origin, value range, histogram and suggested isovalues
    view        the interactive viewer: a local web page (waveiso.viewer)
    demo        render two generated volumes (C60, Marschner-Lobb) to PNG, timed (waveiso.demo)
    bench       the renderer benchmark (Tables 3 and 4) on volume files or the built-in volumes
                (waveiso.render_bench)
    bench-core  benchmark every composition x root finder on Marschner-Lobb cells
                (waveiso.core_bench; also ``demo --core``)
    surface     render a single algebraic surface {f = 0} in a box (waveiso.surface_cli)

``waveiso render VOLUME --iso V -o OUT.png`` and ``waveiso info VOLUME`` read volumes through
waveiso.formats (the loader of ``waveiso.load``): NAME_XxYxZ_DTYPE.raw[.gz] files (size and type
from the name, or --dims X Y Z --dtype T [--byte-order big] for any raw file), NRRD, NIfTI, TIFF
stacks (a multi-page file or a folder of slices), .npy/.npz, MetaImage, VTK .vti, Zarr stores
(OME-Zarr too), HDF5 files (--dataset NAME picks one of their arrays) and DICOM series (a
folder of slices, --dataset picking a series; or a multi-frame .dcm file); spacing and origin
come from the file's header unless --spacing/--origin are given. Without --eye/--target the
camera frames the whole volume (see waveiso.render: it looks at the centre of the volume's box
from --azimuth/--elevation about the up axis, by default from the front, right and above with z
up, and fits the box's bounding sphere in the field of view, --zoom times closer); --eye or
--target given replaces that part of the default view only.

Errors are reported as one line on stderr with a non-zero exit status: 2 for bad arguments
(an unknown option, a value of the wrong form or outside its range, an output format the command
cannot write, more wavelet levels than the volume allows), 1 for failures while running (bad
files, bad volumes, degenerate cameras, outputs that would replace the input or each other, the CUDA
backend unavailable or failing, ...). No output file is ever left half-written, and none may be a
file the volume is read from (a detached header's data file, a slice of a TIFF or DICOM folder).
render and surface create the missing folders of their outputs, as demo does its --out, and remove
them again if they fail. An isovalue outside the volume's value range is a warning (the image is empty), not an
error (unless ``render --strict``), and so are options that have no effect in the given combination.

Progress bars (waveiso.progress) go to stderr, only when it is a terminal, unless --progress
forces them or --quiet silences them. ``render --orbit N`` writes an orbit animation
(waveiso.orbit); ``render --json`` prints the statistics as JSON on stdout.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import re
import sys
import time
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from waveiso import COMPOSITIONS, MAX_THREADS, ROOT_FINDERS, __version__
from waveiso.core_bench import CoreBenchConfig, format_report, run_core_bench
from waveiso.formats import RAW_DTYPES, FormatWarning, read_file, source_files
from waveiso.image import composite, encode_png, write_files
from waveiso.orbit import (
    MAX_FPS,
    MAX_ORBIT_FRAMES,
    AnimationTarget,
    AnimationWriter,
    animation_target,
    check_frame_size,
    gif_frame_delay,
    orbit_cameras,
)
from waveiso.progress import Progress
from waveiso.render import (
    DEFAULT_AZIMUTH,
    DEFAULT_ELEVATION,
    DEFAULT_FOV_Y,
    BackendUnavailableError,
    DEFAULT_UP,
    MAX_IMAGE_SIDE,
    METHODS,
    Camera,
    Frame,
    LEVEL_COLOUR_NAMES,
    NO_LEVEL,
    IsoOutsideRangeWarning,
    IsoValueWarning,
    Renderer,
    Volume,
    _iso_warning,
    render_defaults,
    view_direction,
)

__all__ = ["main"]

# bench-core --quick: a run of well under a second, for smoke tests.
_QUICK = {"cells": 10_000, "repeat": 1}
_FULL = {"cells": CoreBenchConfig.cells, "repeat": CoreBenchConfig.repeat}
_RENDER_SIZE = (800, 600)
_DEFAULT_FPS = 25.0  # a video rate that a GIF's delay in 1/100 s holds exactly (4)
_DEMO_SIZE, _DEMO_QUICK_SIZE = (640, 480), (320, 240)


class _Parser(argparse.ArgumentParser):
    # argparse takes an argument for a value where it looks like a negative number, and for an
    # option name otherwise; its own pattern (-1, -1.5) misses -1e2, -2. and -inf. No option of
    # waveiso starts with "-" and a digit, a dot or "inf"/"nan", so every such argument is a value.
    # (add_subparsers makes every subcommand's parser of this class too.)
    _NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*(e[-+]?\d+)?|\.\d+(e[-+]?\d+)?|inf(inity)?|nan)$", re.IGNORECASE)

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = self._NEGATIVE_NUMBER

    def error(self, message: str) -> None:  # argparse prints the usage too; one line is enough
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


class _UsageError(ValueError):
    """A bad argument found after parsing (exit status 2, like argparse's own errors)."""


# ---- argument types -----------------------------------------------------------------------------

def _comma_list(text: str, kind: type, valid, expected: str) -> tuple:
    """A comma-separated list of `kind` values that all pass `valid`, or an argparse error
    that says what was `expected`."""
    try:
        values = tuple(kind(v) for v in text.split(","))
    except ValueError:
        values = ()
    if not values or not all(valid(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
    return values


def _degrees(text: str) -> tuple[int, ...]:
    return _comma_list(text, int, lambda d: d in (1, 2, 3), "a comma-separated list of 1, 2, 3")


def _lods(text: str) -> tuple[float, ...]:
    return _comma_list(text, float, lambda e: np.isfinite(e) and e >= 0, "comma-separated numbers >= 0")


def _image_size(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if match is None:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as 1024x768, got {text!r}")
    width, height = int(match.group(1)), int(match.group(2))
    if not (1 <= width <= MAX_IMAGE_SIDE and 1 <= height <= MAX_IMAGE_SIDE):
        raise argparse.ArgumentTypeError(f"expected 1..{MAX_IMAGE_SIDE} pixels per side, got {width}x{height}")
    return width, height


def _int_within(text: str, lo: int, hi: int | None, expected: str) -> int:
    """An integer in [lo, hi] (hi None: no bound), or an argparse error saying what was `expected`."""
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or value < lo or (hi is not None and value > hi):
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
    return value


def _positive_int(text: str) -> int:
    return _int_within(text, 1, None, "a positive integer")


def _orbit_frames(text: str) -> int:
    return _int_within(text, 1, MAX_ORBIT_FRAMES, f"a frame count in 1..{MAX_ORBIT_FRAMES}")


def _non_negative_int(text: str) -> int:
    return _int_within(text, 0, None, "an integer >= 0")


def _threads(text: str) -> int:
    return _int_within(text, 0, MAX_THREADS, f"0 (all cores) or a count up to {MAX_THREADS}")


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not np.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _finite_where(text: str, ok: Callable[[float], bool], expected: str) -> float:
    """A finite number for which ok() holds, or an argparse error saying what was `expected`."""
    value = _finite(text)
    if not ok(value):
        raise argparse.ArgumentTypeError(f"expected {expected}, got {value:g}")
    return value


def _spacing(text: str) -> float:
    return _finite_where(text, lambda v: v > 0.0, "a positive sample spacing")


def _field_of_view(text: str) -> float:
    return _finite_where(text, lambda v: 0.0 < v < 180.0, "a field of view in (0, 180) degrees")


def _zoom(text: str) -> float:
    return _finite_where(text, lambda v: v > 0.0, "a zoom factor > 0")


def _elevation(text: str) -> float:
    return _finite_where(text, lambda v: -90.0 <= v <= 90.0, "an elevation in [-90, 90] degrees")


def _unit(text: str) -> float:
    return _finite_where(text, lambda v: 0.0 <= v <= 1.0, "a number in [0, 1]")


def _frame_rate(text: str) -> float:
    return _finite_where(text, lambda v: 0.0 < v <= MAX_FPS, f"a frame rate in (0, {MAX_FPS}]")


def _lower(text: str) -> str:
    return text.lower()


# ---- parser -------------------------------------------------------------------------------------

def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="waveiso", description="Exact isosurface ray casting of voxel volumes.")
    parser.add_argument("--version", action="version", version=f"waveiso {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_render(commands)
    _add_info(commands)
    _add_view(commands)
    _add_demo(commands)
    _add_bench(commands)
    _add_bench_core(commands)
    from waveiso.surface_cli import add_surface_command  # its own module; it imports helpers from here

    add_surface_command(commands)
    return parser


def _add_render(commands: argparse._SubParsersAction) -> None:
    defaults = render_defaults()
    p = commands.add_parser(
        "render", help="render the isosurface of a volume file to PNG",
        description="Render the isosurface of a volume to a PNG image (transparent where rays miss), optionally "
                    "with its depth (float32 .npy, world units, inf on a miss) and statistics (.json). "
                    "Without --eye/--target the camera frames the whole volume: it looks at the centre of "
                    "the volume's box from --azimuth/--elevation about the up axis (by default from the front, "
                    "right and above, z up) and fits the box's bounding sphere in the field of view.")
    p.add_argument("volume", type=Path, metavar="VOLUME", help=_VOLUME_HELP)
    p.add_argument("--iso", type=_finite, required=True, metavar="V", help="isovalue")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="OUT.png", help="image file to write")
    p.add_argument("--depth", type=Path, metavar="OUT.npy", help="also write the depth as a float32 .npy array")
    p.add_argument("--stats", type=Path, metavar="OUT.json", help="also write timing and settings as JSON")
    _add_volume_options(p)
    method = p.add_argument_group("method")
    method.add_argument("--degree", type=int, choices=(1, 2, 3), default=3,
                        help="B-spline degree: 1 tri-linear, 2 tri-quadratic, 3 tri-cubic (default 3)")
    method.add_argument("--method", type=_lower, choices=METHODS, default="exact",
                        help="exact (composition + first root) or sampling (fixed steps + bisection)")
    method.add_argument("--rootfinder", type=_lower, choices=ROOT_FINDERS, default="lr81", help="default lr81")
    method.add_argument("--composition", type=_lower, choices=COMPOSITIONS, default="sb2", help="default sb2")
    method.add_argument("--iterations", type=int, default=None,
                        help=f"root-finder iterations when --tolerance is 0 (default {defaults['iterations']})")
    method.add_argument("--tolerance", type=float, default=None,
                        help=f"root-finder tolerance in cell units, 0 for fixed iterations "
                             f"(default {defaults['tolerance']:.0e})")
    method.add_argument("--step", type=float, default=None,
                        help=f"sampling method: step in voxels (default {defaults['sampling_step']}); it also "
                             "samples at each octree leaf's exit, so a step beyond --leaf-cells changes little")
    method.add_argument("--bisections", type=int, default=None,
                        help=f"sampling method: bisection steps (default {defaults['bisections']})")
    method.add_argument("--leaf-cells", type=_positive_int, default=None,
                        help=f"octree leaf size in cells per axis (default {defaults['leaf_cells']}, "
                             f"{defaults['lod_leaf_cells']} for --lod frames)")
    method.add_argument("--threads", type=_threads, default=0, help="threads, 0 for every core (default 0)")
    lod = p.add_argument_group("multiresolution (wavelet hierarchy, paper §3.5)")
    lod.add_argument("--lod", type=_finite, default=None, metavar="EPS",
                     help="render the view-dependent wavelet reconstruction with threshold EPS >= 0: a chunk "
                          "is refined where its nodes look larger than EPS times their distance (0: full "
                          "resolution through the hierarchy; larger: coarser far away; 0.01 is moderate)")
    lod.add_argument("--levels", type=int, default=None,
                     help="wavelet levels (default: until the coarsest level is about one 8^3 chunk)")
    lod.add_argument("--level-image", type=Path, default=None, metavar="OUT.png",
                     help="also write the image tinted by the wavelet level of each pixel")
    method.add_argument("--backend", type=_lower, choices=("cpu", "cuda"), default="cpu",
                        help="cpu (default) or cuda: an error says why where cuda cannot run")
    _add_camera_options(p, target_help="default: the centre of the volume's box")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing on success, no progress bars")
    p.add_argument("--strict", action="store_true",
                   help="make an empty image an error, and write nothing: an isovalue outside the volume's value "
                        "range (otherwise a warning; exit status 2, found before rendering) or a frame in which no "
                        "ray hits the surface (otherwise an empty image; exit status 1)")
    _add_script_options(p, json_help="print the statistics (as --stats writes them) as JSON on stdout")
    anim = p.add_argument_group("orbit animation")
    anim.add_argument("--orbit", type=_orbit_frames, default=None, metavar="N",
                      help="render N frames orbiting the target about the up axis (360/N degrees apart) to "
                           "-o OUT.gif, OUT.mp4 or a PNG pattern such as frames_%%03d.png; --depth then holds an "
                           "(N, H, W) array and --stats every frame's statistics")
    anim.add_argument("--fps", type=_frame_rate, default=None, help=f"frame rate of a GIF or MP4 (default {_DEFAULT_FPS:g})")
    p.set_defaults(run=_run_render)


def _add_camera_options(p: argparse.ArgumentParser, target_help: str) -> None:
    """The camera group (--azimuth, --elevation, --zoom, --eye, --target, --up, --fov, --size) and
    --background of the commands that render an image (render, surface)."""
    cam = p.add_argument_group("camera (world coordinates)")
    cam.add_argument("--azimuth", type=_finite, default=None, metavar="DEG",
                     help=f"the eye's angle about the up axis, counter-clockwise from +x (default "
                          f"{DEFAULT_AZIMUTH:g}; -90 is the front, from -y)")
    cam.add_argument("--elevation", type=_elevation, default=None, metavar="DEG",
                     help=f"the eye's angle above the plane normal to up, -90..90 (default {DEFAULT_ELEVATION:g})")
    cam.add_argument("--zoom", type=_zoom, default=1.0, metavar="F",
                     help="bring the eye F times closer to the target (0.5: twice as far; default 1, where the "
                          "whole box fits)")
    cam.add_argument("--eye", type=_finite, nargs=3, metavar=("X", "Y", "Z"),
                     help="the eye itself, instead of --azimuth/--elevation")
    cam.add_argument("--target", type=_finite, nargs=3, metavar=("X", "Y", "Z"), help=target_help)
    cam.add_argument("--up", type=_finite, nargs=3, metavar=("X", "Y", "Z"),
                     help="default 0 0 1 (0 1 0 looking along z)")
    cam.add_argument("--fov", type=_field_of_view, default=DEFAULT_FOV_Y, metavar="DEG",
                     help=f"vertical field of view in degrees (default {DEFAULT_FOV_Y:g})")
    cam.add_argument("--size", type=_image_size, default=_RENDER_SIZE, metavar="WxH",
                     help=f"image size (default {_RENDER_SIZE[0]}x{_RENDER_SIZE[1]})")
    p.add_argument("--background", type=_unit, nargs=3, metavar=("R", "G", "B"),
                   help="opaque background colour in [0, 1] (default: transparent)")


def _add_script_options(p: argparse.ArgumentParser, json_help: str) -> None:
    p.add_argument("--json", action="store_true", help=json_help)
    p.add_argument("--progress", action="store_true",
                   help="show progress bars even when stderr is not a terminal (--quiet hides them)")


_VOLUME_HELP = ("volume file: NAME_XxYxZ_DTYPE.raw[.gz] (or any raw file with --dims/--dtype), .nrrd/.nhdr, "
                ".nii[.gz], .tif/.tiff (multi-page) or a folder of .tif slices, .npy, .npz, .mha/.mhd, .vti, "
                "a .zarr folder (Zarr, OME-Zarr), .h5/.hdf5/.he5, a folder of DICOM slices or a multi-frame .dcm")


def _add_volume_options(p: argparse.ArgumentParser) -> None:
    raw = p.add_argument_group("volume file (raw: size and type; Zarr, HDF5: which array; DICOM: which series; "
                               "any file: geometry)")
    raw.add_argument("--dims", type=_positive_int, nargs=3, metavar=("X", "Y", "Z"),
                     help="samples along x, y, z of a raw file (default: from the file name)")
    raw.add_argument("--dtype", type=_lower, choices=RAW_DTYPES,
                     help="sample type of a raw file (default: from the file name)")
    raw.add_argument("--byte-order", type=_lower, choices=("little", "big"), default=None,
                     help="byte order of a raw file's samples (default little)")
    raw.add_argument("--dataset", metavar="NAME",
                     help="the array of a Zarr store or HDF5 file to read, a path inside it like images/raw "
                          "(default: its only 3-D array, or its OME-Zarr image's full resolution); the series "
                          "of a DICOM folder, by SeriesNumber or SeriesInstanceUID (default: its only series)")
    raw.add_argument("--spacing", type=_spacing, nargs=3, default=None, metavar=("SX", "SY", "SZ"),
                     help="world distance between samples (default: from the file's header, else 1 1 1)")
    raw.add_argument("--origin", type=_finite, nargs=3, default=None, metavar=("OX", "OY", "OZ"),
                     help="world position of sample (0, 0, 0) (default: from the file's header, else 0 0 0)")


def _read_volume_file(args: argparse.Namespace):
    """The file named by args.volume, read with the --dims/--dtype/... options; FormatWarnings
    (e.g. a rotated grid) become one warning line each on stderr."""
    with _collected_warnings(FormatWarning) as messages:
        file = read_file(args.volume, dims=args.dims, dtype=args.dtype, byte_order=args.byte_order,
                         spacing=args.spacing, origin=args.origin, dataset=args.dataset)
    _print_warnings(messages)
    return file


def _add_info(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser(
        "info", help="sizes, type, spacing, value range, histogram and suggested isovalues of a volume file",
        description="Print a volume file's size (x y z), sample type, spacing, origin, value range, a "
                    "16-bin histogram and suggested isovalues. The suggestions are Otsu thresholds of a "
                    "256-bin histogram of the samples: the value that best splits them into two classes "
                    "(maximal between-class variance) and the two that best split them into three; each lies "
                    "between two populations of values (e.g. background | tissue | bone), where an isosurface "
                    "separates them.")
    p.add_argument("volume", type=Path, metavar="VOLUME", help=_VOLUME_HELP)
    _add_script_options(p, json_help="print the report as JSON instead")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    _add_volume_options(p)
    p.set_defaults(run=_run_info)


def _run_info(args: argparse.Namespace) -> int:
    from waveiso.info import format_summary, summarize

    with Progress.choose(quiet=args.quiet, force=args.progress).step(f"reading {args.volume.name}"):
        report = summarize(_read_volume_file(args))
    print(json.dumps(report, indent=2) if args.json else format_summary(report))
    return 0


def _add_bench(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser(
        "bench", help="benchmark the renderer (the paper's Tables 3 and 4) on volume files or built-in volumes",
        description="Render each volume at 1024x768 tri-linear, tri-quadratic and tri-cubic with the exact method "
                    "and with the sampling baseline, then with view-dependent wavelet reconstruction at a few ε, "
                    "and print the frame times as tables (median of --repeat frames after a warm-up). Without "
                    "VOLUME: the generated volumes of 'waveiso demo'. The C++ benchmarks of the source tree "
                    "(scripts/bench, BENCHMARKS.md) measure more; this needs only the installed package.")
    p.add_argument("volumes", type=Path, nargs="*", metavar="VOLUME", help=_VOLUME_HELP)
    p.add_argument("--iso", type=_finite, default=None, metavar="V",
                   help="isovalue (required with VOLUME; the built-in volumes have their own)")
    p.add_argument("--size", type=_image_size, default=None, metavar="WxH",
                   help="image size (default 1024x768, 256x192 with --quick)")
    p.add_argument("--repeat", type=_positive_int, default=None,
                   help="timed frames per method (default 3, 1 with --quick)")
    p.add_argument("--lod", type=_lods, default=(0.0, 0.0125, 0.0375), metavar="E1,E2,...",
                   help="ε values of the multiresolution rows (default 0,0.0125,0.0375)")
    p.add_argument("--quick", action="store_true",
                   help="a smoke run: 256x192, one frame each (an explicit --size or --repeat wins)")
    p.add_argument("--threads", type=_threads, default=0, help="threads, 0 for every core (default 0)")
    _add_script_options(p, json_help="print the results as JSON instead of tables")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    _add_volume_options(p)
    p.set_defaults(run=_run_bench)


def _run_bench(args: argparse.Namespace) -> int:
    from waveiso.demo import SCENES
    from waveiso.render_bench import BenchConfig, BenchVolume, format_report, run_render_bench

    if args.volumes and args.iso is None:
        raise _UsageError("--iso: required when volume files are given")
    progress = Progress.choose(quiet=args.quiet, force=args.progress)
    volumes = []
    for path in args.volumes:
        args.volume = path  # what _read_volume_file reads
        with progress.step(f"loading {path.name}"):
            file = _read_volume_file(args)
        volumes.append(BenchVolume(path.name, file.volume(), args.iso))
    if not volumes:
        if args.iso is not None:
            print("waveiso: warning: --iso has no effect without VOLUME files (the built-in volumes have their own)",
                  file=sys.stderr)
        volumes = [BenchVolume(s.name, Volume(s.make()), s.iso, s.radius) for s in SCENES]
    width, height = args.size if args.size is not None else (256, 192) if args.quick else (1024, 768)
    repeat = args.repeat if args.repeat is not None else 1 if args.quick else 3
    config = BenchConfig(width=width, height=height, repeat=repeat, lods=args.lod, threads=args.threads)
    with _collected_warnings(IsoValueWarning) as messages:
        reports = run_render_bench(volumes, config, step=progress.step)
    _print_warnings(messages)
    if args.json:
        print(json.dumps({"config": config.__dict__, "volumes": [r.__dict__ for r in reports]}, indent=2))
    else:
        print(format_report(reports, config))
    return 0


def _add_view(commands: argparse._SubParsersAction) -> None:
    from waveiso.viewer.command import add_arguments

    p = commands.add_parser(
        "view", help="interactive viewer: the isosurface in a local web page",
        description="Serve an interactive viewer of the volume's isosurface on a local web page and open it: orbit "
                    "(drag), pan (right-drag or shift-drag) and zoom (wheel) with the mouse, drag the isovalue, "
                    "switch degree, method, root finder, composition and backend, see the frame rate and the "
                    "renderer's statistics, save screenshots. Frames are rendered by waveiso and streamed to the "
                    "page, so it also works on a remote machine through an SSH tunnel (ssh -L PORT:127.0.0.1:PORT). "
                    "Needs the extra 'viewer' (aiohttp, Pillow).")
    p.add_argument("volume", type=Path, metavar="VOLUME", help=_VOLUME_HELP)
    add_arguments(p)
    _add_volume_options(p)
    p.set_defaults(run=_run_view)


def _run_view(args: argparse.Namespace) -> int:
    from waveiso.viewer.command import run

    return run(args, lambda: _read_volume_file(args))


def _add_demo(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser(
        "demo", help="render generated volumes (C60, Marschner-Lobb) to PNG, timed",
        description="Generate a C60 buckyball density (64^3) and the Marschner-Lobb signal (41^3) in numpy, render "
                    "each tri-cubic to waveiso-demo-<name>.png and print the render times. With --core: the "
                    "composition x root finder benchmark of the algebraic core instead (see bench-core).")
    p.add_argument("--out", type=Path, default=Path("."), metavar="DIR", help="output folder (default: current)")
    p.add_argument("--size", type=_image_size, default=None, metavar="WxH",
                   help=f"image size (default {_DEMO_SIZE[0]}x{_DEMO_SIZE[1]}, "
                        f"{_DEMO_QUICK_SIZE[0]}x{_DEMO_QUICK_SIZE[1]} with --quick)")
    p.add_argument("--quick", action="store_true", help="smaller images (or a short --core run)")
    p.add_argument("--degree", type=int, choices=(1, 2, 3), default=3, help="B-spline degree (default 3)")
    p.add_argument("--threads", type=_threads, default=0, help="threads, 0 for every core (default 0)")
    p.add_argument("--core", action="store_true", help="run the core benchmark (bench-core) instead")
    p.set_defaults(run=_run_demo)


def _add_bench_core(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser(
        "bench-core", help="benchmark compositions x root finders on Marschner-Lobb cells",
        description="Solve many random cells of the Marschner-Lobb volume with every composition method "
                    "and root finder in float32, timed in C++, checked against a float64 reference.")
    p.add_argument("--quick", action="store_true",
                   help=f"short run: {_QUICK['cells']} cells, {_QUICK['repeat']} repeat (explicit options win)")
    p.add_argument("--cells", type=int, help=f"random cells per degree (default {_FULL['cells']})")
    p.add_argument("--repeat", type=int, help=f"timed runs per pair, median reported (default {_FULL['repeat']})")
    p.add_argument("--degrees", type=_degrees, default=CoreBenchConfig.degrees, help="e.g. 1,3 (default 1,2,3)")
    p.add_argument("--size", type=int, default=CoreBenchConfig.size, help="samples per axis (default %(default)s)")
    p.add_argument("--iso", type=_finite, default=CoreBenchConfig.iso, help="isovalue (default %(default)s)")
    p.add_argument("--iterations", type=int, default=CoreBenchConfig.iterations,
                   help="fixed root-finder iterations (default %(default)s)")
    p.add_argument("--tolerance", type=float, default=CoreBenchConfig.tolerance,
                   help="if > 0, iterate to this tolerance in s instead")
    p.add_argument("--seed", type=_non_negative_int, default=CoreBenchConfig.seed,
                   help="random seed (default %(default)s)")
    p.add_argument("--json", type=Path, metavar="PATH", help="also write the figures and their context as JSON")
    p.set_defaults(run=_run_bench_core)


# ---- render -------------------------------------------------------------------------------------

def _file_keys(path: Path) -> list[Any]:
    """What names one file however it is named: the resolved path, and where the file exists its
    device and inode too (a hard link, a name in another case on a case-insensitive disk)."""
    try:
        status = path.stat()
    except OSError:
        return [path.resolve()]
    return [path.resolve(), (status.st_dev, status.st_ino)]


# The files the side outputs write, by their options (-o: the command's to check).
_OUTPUT_SUFFIXES = {"--depth": ".npy", "--stats": ".json", "--level-image": ".png"}


def _folder_problem(folder: Path) -> str | None:
    """Why `folder` is no folder and cannot be created, None where it is or can be: its nearest
    existing ancestor must be a folder that this process may write in."""
    base = next(f for f in (folder, *folder.parents) if os.path.lexists(f))
    if not base.exists():
        return f"cannot create folder {folder}: {base} is a broken link"
    if not base.is_dir():
        return f"cannot create folder {folder}: {base} is a file"
    if base != folder and not os.access(base, os.W_OK | os.X_OK):
        return f"cannot create folder {folder}: no permission to write in {base}"
    return None


@contextlib.contextmanager
def _created_folders(paths: Iterable[Path]) -> Iterator[None]:
    """Create the missing folders of the files `paths` (as demo --out does); where the command
    then fails, remove those made, so that a failed run leaves nothing behind."""
    created: list[Path] = []  # deepest first, the order to remove them in
    try:
        for folder in dict.fromkeys(path.parent for path in paths):
            created[:0] = [f for f in (folder, *folder.parents) if not f.exists()]
            try:
                folder.mkdir(parents=True, exist_ok=True)
            except OSError as e:  # what _folder_problem cannot foresee (a read-only file system, /proc)
                raise OSError(e.errno, f"cannot create folder: {e.strerror}", e.filename) from None
        yield
    except BaseException:
        for folder in created:
            with contextlib.suppress(OSError):  # never made (mkdir failed), or another process wrote there
                folder.rmdir()
        raise


def _check_outputs(source: Path | None, outputs: dict[str, Path | None],
                   frames: Sequence[Path] = (), create_folders: bool = False) -> dict[str, Path]:
    """Refuse outputs that would replace a file the input (if any) is read from (itself, a detached
    header's data file, a slice of a TIFF or DICOM folder: formats.source_files) or land in a folder read
    as a whole (a Zarr store), each other, folders, or files in missing folders (with
    `create_folders`: in folders that cannot be created, _folder_problem). `frames`, the files of an
    -o animation, are checked in place of -o. Then side outputs named for another file type than
    theirs (_OUTPUT_SUFFIXES), a _UsageError."""
    given = {option: path for option, path in outputs.items() if path is not None}
    sources = [] if source is None else source_files(source)
    # each name resolved once and looked up (an orbit has thousands of frames, a DICOM folder as many slices)
    read = {key: path for path in sources for key in _file_keys(path)}
    read_folders = {path.resolve(): path for path in sources if path.is_dir()}
    written: dict[Any, str] = {}  # the outputs so far, by _file_keys: their options
    folder_problems: dict[Path, str | None] = {}
    files = [(option, frame, _file_keys(frame)) for option, path in given.items()
             for frame in (frames if option == "-o" and frames else [path])]
    for option, path, keys in files:
        input_file = next((read[key] for key in keys if key in read), None)
        if input_file is not None:
            of = "" if input_file == source else f" (read for {source})"
            kind = "folder" if input_file.is_dir() else "file"
            raise ValueError(f"{option}: refusing to overwrite the input {kind} {input_file}{of}")
        input_folder = next((read_folders[f] for f in keys[0].parents if f in read_folders), None)
        if input_folder is not None:
            raise ValueError(f"{option}: refusing to write into the input folder {input_folder}")
        other = next((written[key] for key in keys if key in written), None)
        if other is not None:
            raise ValueError(f"{option}: {path} is also the {other} file")
        if path.is_dir():
            raise ValueError(f"{option}: {path} is a folder")
        if create_folders:
            if path.parent not in folder_problems:
                folder_problems[path.parent] = _folder_problem(path.parent)
            if folder_problems[path.parent] is not None:
                raise ValueError(f"{option}: {folder_problems[path.parent]}")
        elif not path.parent.is_dir():
            raise ValueError(f"{option}: folder {path.parent} does not exist")
        written.update(dict.fromkeys(keys, option))
    by_place = {keys[0]: (option, path) for option, path, keys in files}
    for option, path, keys in files:  # a folder to be made where another output goes
        outer = next((by_place[f] for f in keys[0].parents if f in by_place), None)
        if outer is not None:
            raise ValueError(f"{option}: {path} would be inside the {outer[0]} file {outer[1]}")
    for option, path in given.items():
        suffix = _OUTPUT_SUFFIXES.get(option)
        if suffix is not None and path.suffix.lower() != suffix:
            raise _UsageError(f"{option}: expected a {suffix} file name, got {path}")
    return given


def _camera(args: argparse.Namespace, volume: Volume,
            direction: tuple[float, float, float] | None = None) -> Camera:
    """The camera of the options: Camera.framing of the volume from --azimuth/--elevation about the
    up axis (else from `direction`, a surface example's view, where given), each of --eye,
    --target and --up replacing that part of it, and the eye --zoom times closer."""
    placed = args.azimuth is not None or args.elevation is not None
    if placed and args.eye is not None:
        raise _UsageError("--azimuth/--elevation place the eye, and so does --eye: give one or the other")
    up = DEFAULT_UP if args.up is None else tuple(args.up)
    if direction is None or placed:
        direction = view_direction(DEFAULT_AZIMUTH if args.azimuth is None else args.azimuth,
                                   DEFAULT_ELEVATION if args.elevation is None else args.elevation, up)
    width, height = args.size
    view = Camera.framing(volume, width=width, height=height, fov_y=args.fov, direction=direction, up=up)
    if args.eye is None and args.target is None and args.zoom == 1.0:
        return view
    target = np.array(args.target if args.target is not None else view.target)
    eye = np.array(args.eye) if args.eye is not None else target + (np.array(view.eye) - np.array(view.target))
    eye = target + (eye - target) / args.zoom
    if args.eye is None:
        up = view.up  # --up, or framing's stand-in where the view looks along it
    elif args.up is None:  # z up, unless that is the view direction
        forward = target - eye
        with np.errstate(over="ignore", invalid="ignore"):  # a distance beyond double: Camera says so
            norm = np.linalg.norm(forward)
            parallel = 0 < norm < np.inf and np.linalg.norm(np.cross(forward / norm, DEFAULT_UP)) < 1e-3
        up = (0.0, 1.0, 0.0) if parallel else DEFAULT_UP
    return Camera(eye=tuple(eye), target=tuple(target), up=up, fov_y=args.fov, width=width, height=height)


def _npy_bytes(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=False)
    return buffer.getvalue()


def _run_render(args: argparse.Namespace) -> int:
    source: Path = args.volume
    target = _animation_target(args)
    outputs = _check_outputs(source, {"-o": args.output, "--depth": args.depth, "--stats": args.stats,
                                      "--level-image": args.level_image},
                             frames=() if target is None else target.paths(args.orbit), create_folders=True)
    if args.level_image is not None and args.orbit is not None:
        raise _UsageError("--level-image: not available with --orbit (render the level image of a still)")
    if target is None:
        _check_still_output(args.output)
    animation = None
    if target is not None:
        background = None if args.background is None else tuple(args.background)
        animation = AnimationWriter(target, args.orbit, fps=_DEFAULT_FPS if args.fps is None else args.fps,
                                    background=background, size=args.size)
    progress = Progress.choose(quiet=args.quiet, force=args.progress)
    with _created_folders(outputs.values()):
        return _render_outputs(args, outputs, animation, progress)


def _render_outputs(args: argparse.Namespace, outputs: dict[str, Path], animation: AnimationWriter | None,
                    progress: Progress) -> int:
    """The work of render once its arguments are checked: load, render, write and report."""
    source: Path = args.volume
    start = time.perf_counter()
    with progress.step(f"loading {source.name}"):
        file = _read_volume_file(args)
        volume = file.volume()
    load_ms = (time.perf_counter() - start) * 1e3
    if args.strict:  # now, not after a render of nothing
        problem = _iso_warning(volume, args.iso)
        if isinstance(problem, IsoOutsideRangeWarning):
            raise _UsageError(str(problem))
    camera = _camera(args, volume)
    renderer = _renderer(args, volume)
    if animation is not None:
        return _run_orbit(args, animation, renderer, orbit_cameras(camera, args.orbit), outputs, progress,
                          _render_report(args, file, volume, camera, load_ms, outputs), start)
    with progress.step("rendering"), _collected_warnings(IsoValueWarning) as messages:
        frame = _render(renderer, camera, args)
    if args.strict:
        _require_hits(frame, "the image")
    _print_warnings([*messages, *_ineffective_options(args, None)])

    background = None if args.background is None else tuple(args.background)
    contents = {outputs["-o"]: frame.png(background)}
    if "--depth" in outputs:
        contents[outputs["--depth"]] = _npy_bytes(frame.depth)
    if "--level-image" in outputs:
        levels = frame.level_image()
        contents[outputs["--level-image"]] = encode_png(levels if background is None else composite(levels, background))
    report = {**frame.stats, **_render_report(args, file, volume, camera, load_ms, outputs)}
    if "--stats" in outputs:
        contents[outputs["--stats"]] = (json.dumps(report, indent=2) + "\n").encode()
    write_files(contents)
    if args.json:
        print(json.dumps(report, indent=2))
    elif not args.quiet:
        s = frame.stats
        lod = "" if s["lod"] is None else (f", lod {s['lod']:g}: {100 * s['active_fraction']:.0f}% of chunks active, "
                                           f"reconstructed in {s['reconstruct_ms']:.1f} ms")
        where = s["device"] if s["backend"] == "cuda" else _threads_text(s['threads'])
        print(f"rendered {s['width']}x{s['height']} in {s['render_ms']:.1f} ms ({s['hits']} hits, "
              f"degree {s['degree']}, {s['method']}, {where}{lod}) -> {args.output}")
        print(_setup_line(volume, s, load_ms, time.perf_counter() - start))
        if "--level-image" in outputs:
            print(_level_legend(frame))
    return 0


def _level_legend(frame: Frame) -> str:
    """The level image's legend: each level's tint and share of the hits."""
    levels = frame.level[frame.level != NO_LEVEL]
    if levels.size == 0:
        return "  level image: no hits"
    counts = np.bincount(levels)

    def share(n: int) -> str:
        percent = 100 * n / levels.size
        return "<1%" if percent < 0.5 else f"{percent:.0f}%"

    shares = [f"{level} {LEVEL_COLOUR_NAMES[min(level, len(LEVEL_COLOUR_NAMES) - 1)]} {share(n)}"
              for level, n in enumerate(counts) if n]
    return f"  level image, the hits by wavelet level (0: full resolution): {', '.join(shares)}"


def _setup_line(volume: Volume, stats: dict, load_ms: float, total_s: float) -> str:
    """The summary's second line: the volume as read (a wrong --dims or --byte-order shows in its
    values) and where the time went besides the frame (loading, the octree, the hierarchy)."""
    lo, hi = volume.value_range
    parts = [f"loaded in {load_ms / 1e3:.2f} s"]
    if stats.get("octree_built"):
        parts.append(f"octree {stats['octree_build_ms'] / 1e3:.2f} s")
    if stats.get("hierarchy_built"):
        parts.append(f"wavelet hierarchy {stats['hierarchy_build_ms'] / 1e3:.2f} s")
    shape = "x".join(str(n) for n in reversed(volume.shape))
    return f"  volume {shape} {volume.dtype}, values {lo:g}..{hi:g}; {', '.join(parts)}; {total_s:.2f} s in all"


def _threads_text(threads: int) -> str:
    return f"{threads} thread" if threads == 1 else f"{threads} threads"


_ITERATIONS_UNUSED = ("--iterations has no effect unless --tolerance is 0 (a tolerance > 0, as by default, iterates "
                      "until the root finder's error estimate is below it)")


@contextlib.contextmanager
def _collected_warnings(*always: type[Warning]) -> Iterator[list[str]]:
    """The messages of the warnings raised inside, each once (an orbit or a benchmark would repeat
    an IsoValueWarning once per frame), filled in on exit so that the command prints them after its
    progress lines, as its own warnings. Warnings of the classes `always` are never filtered out
    (Python's default shows a warning once per place, which would hide the second file's)."""
    messages: list[str] = []
    with warnings.catch_warnings(record=True) as caught:
        for category in always:
            warnings.simplefilter("always", category)
        yield messages
    messages.extend(dict.fromkeys(str(w.message) for w in caught))


def _print_warnings(messages: Sequence[str]) -> None:
    for message in messages:
        print(f"waveiso: warning: {message}", file=sys.stderr)


def _ineffective_options(args: argparse.Namespace, target: AnimationTarget | None) -> list[str]:
    """Warnings for the options given that have no effect with the others (accepted, as ever; told
    once the frames are rendered, so that an error stays the only line)."""
    messages = []
    if args.fps is not None and (target is None or target.kind == "png"):
        messages.append("--fps has no effect " + ("without --orbit" if target is None else "on PNG frames")
                        + " (it sets the frame rate of a GIF or MP4)")
    if args.fps is not None and target is not None and target.kind == "gif":
        played = 100.0 / gif_frame_delay(args.fps)
        if abs(played - args.fps) > 0.005 * args.fps:
            messages.append(f"--fps {args.fps:g}: a GIF's frame delay is a whole hundredth of a second (and at "
                            f"least 2 of them, as browsers play it), so it plays at {played:g} fps; an MP4 keeps "
                            "the rate")
    if args.method != "sampling":
        for option, value in (("--step", args.step), ("--bisections", args.bisections)):
            if value is not None:
                messages.append(f"{option} has no effect without --method sampling")
    if args.method == "sampling":
        for option, value in (("--iterations", args.iterations), ("--tolerance", args.tolerance)):
            if value is not None:
                messages.append(f"{option} has no effect with --method sampling (it finds no polynomial roots: "
                                "see --step, --bisections)")
    elif args.iterations is not None and args.tolerance != 0:
        messages.append(_ITERATIONS_UNUSED)
    if args.lod is None and args.levels is not None:
        messages.append("--levels has no effect without --lod (it sets the depth of the wavelet hierarchy)")
    if args.lod is None and args.level_image is not None:
        messages.append("--level-image without --lod: every pixel is at level 0 (full resolution), so the image "
                        "is the plain one")
    return messages


# Renderer's and render()'s arguments, as the options that set them. Their ValueErrors name the
# argument first ("iterations: expected 0..64, got 100"): those are bad arguments.
_RENDER_OPTIONS = {"degree": "--degree", "leaf_cells": "--leaf-cells", "levels": "--levels",
                   "iterations": "--iterations", "tolerance": "--tolerance", "sampling_step": "--step",
                   "bisections": "--bisections", "lod": "--lod"}


def _option_error(e: ValueError, options: dict[str, str] = _RENDER_OPTIONS) -> ValueError:
    """`e` as a _UsageError naming the option where it names an argument set by one of `options`
    (argument name -> option); else `e`."""
    name, colon, rest = str(e).partition(": ")
    if colon and name in options and not isinstance(e, BackendUnavailableError):
        return _UsageError(f"{options[name]}: {rest}")
    return e


def _renderer(args: argparse.Namespace, volume: Volume) -> Renderer:
    try:
        renderer = Renderer(volume, args.degree, threads=args.threads, leaf_cells=args.leaf_cells, levels=args.levels)
    except ValueError as e:
        raise _option_error(e) from None
    if args.lod is not None and renderer.levels == 0:
        size = "x".join(map(str, volume.shape[::-1]))
        most = (max(volume.shape) - 1).bit_length() - 1  # Renderer's rule: 2^levels <= longest side - 1
        if most < 1:
            raise _UsageError(f"--lod: a {size} volume is too small for a wavelet hierarchy (it needs 3 samples "
                              f"along an axis); render it without --lod")
        given = "--levels 0 makes" if args.levels == 0 else f"by default a {size} volume gets"
        raise _UsageError(f"--lod: needs wavelet levels, and {given} none: pass --levels 1..{most}, or render "
                          f"without --lod")
    return renderer


def _render(renderer: Renderer, camera: Camera, args: argparse.Namespace) -> Frame:
    """One frame with the method options (the same for a still and an orbit)."""
    try:
        return renderer.render(camera, iso=args.iso, rootfinder=args.rootfinder, composition=args.composition,
                               method=args.method, iterations=args.iterations, tolerance=args.tolerance,
                               sampling_step=args.step, bisections=args.bisections, lod=args.lod,
                               backend=args.backend)
    except ValueError as e:
        raise _option_error(e) from None


def _require_hits(frame: Frame, what: str) -> None:
    """--strict: a ValueError, before anything is written, where no ray hits the surface."""
    if frame.stats["hits"] == 0:
        raise ValueError(f"{what} is empty: no ray hits the isosurface at iso {frame.iso:g}")


def _render_report(args: argparse.Namespace, file, volume: Volume, camera: Camera, load_ms: float,
                   outputs: dict[str, Path]) -> dict:
    """What --stats and --json report beside the frame's statistics."""
    names = {"-o": "image", "--depth": "depth", "--stats": "stats", "--level-image": "level_image"}
    return {
        "load_ms": load_ms,
        "volume": {"file": str(args.volume), "format": file.format, "dataset": file.dataset,
                   "shape": list(volume.shape), "dtype": volume.dtype,
                   "spacing": list(volume.spacing), "origin": list(volume.origin),
                   "value_range": list(volume.value_range)},
        "camera": {"eye": list(camera.eye), "target": list(camera.target), "up": list(camera.up),
                   "fov_y": camera.fov_y, "width": camera.width, "height": camera.height},
        "outputs": {names[option]: str(path) for option, path in outputs.items()},
    }


# ---- render --orbit -----------------------------------------------------------------------------

def _check_still_output(path: Path) -> None:
    """A _UsageError unless `path` names one .png file; an animation's name (x.gif, x.mp4,
    frames_%03d.png) says that --orbit is missing, rather than write one image under it. Any
    other '%' is part of the still's name (50%.png, 100%%.png, 50%done.png: orbit's rule)."""
    try:
        kind = animation_target(path).kind
    except ValueError:
        kind = None
    if kind is not None:
        what = "a frame pattern" if kind == "png" else f"an animation ({kind.upper()})"
        raise _UsageError(f"-o: {path.name} names {what}: add --orbit N to render N frames of an orbit, or "
                          "name one .png file for a still")
    if path.suffix.lower() != ".png":
        raise _UsageError(f"-o: expected a .png file name, got {path}")


def _animation_target(args: argparse.Namespace) -> AnimationTarget | None:
    """With --orbit, the animation that -o names (a _UsageError for a name no animation takes, or a
    size it cannot hold); else None."""
    if args.orbit is None:
        return None
    try:
        target = animation_target(args.output)
        check_frame_size(target, *args.size)
    except ValueError as e:
        raise _UsageError(str(e)) from None
    return target


def _run_orbit(args: argparse.Namespace, animation: AnimationWriter, renderer: Renderer, cameras: list[Camera],
               outputs: dict[str, Path], progress: Progress, report: dict, start: float) -> int:
    stats, depths = [], []
    with _collected_warnings(IsoValueWarning) as messages, animation as out:
        for k, camera in enumerate(progress.items(cameras, "rendering the orbit", total=len(cameras), unit="frame")):
            frame = _render(renderer, camera, args)
            if args.strict:
                _require_hits(frame, f"frame {k} of the orbit")
            out.append(frame.image)
            stats.append(frame.stats)
            if "--depth" in outputs:
                depths.append(frame.depth)
    _print_warnings([*messages, *_ineffective_options(args, animation.target)])
    report = {**report, "orbit": {"frames": len(cameras), "fps": animation.fps, "kind": animation.target.kind},
              "render_ms": sum(s["render_ms"] for s in stats), "frames": stats}
    contents = {}
    if "--depth" in outputs:
        contents[outputs["--depth"]] = _npy_bytes(np.stack(depths))
    if "--stats" in outputs:
        contents[outputs["--stats"]] = (json.dumps(report, indent=2) + "\n").encode()
    write_files(contents)
    if args.json:
        print(json.dumps(report, indent=2))
    elif not args.quiet:
        s = stats[0]
        where = s["device"] if s["backend"] == "cuda" else _threads_text(s['threads'])
        frames = "1 frame" if len(stats) == 1 else f"{len(stats)} frames"
        print(f"rendered {frames} of {s['width']}x{s['height']} in {report['render_ms']:.1f} ms "
              f"(degree {s['degree']}, {s['method']}, {where}) -> {args.output}")
        print(_setup_line(renderer.volume, s, report["load_ms"], time.perf_counter() - start))
    return 0


# ---- demo and bench-core ------------------------------------------------------------------------

def _run_demo(args: argparse.Namespace) -> int:
    if args.core:
        return _run_bench_core(argparse.Namespace(
            quick=args.quick, cells=None, repeat=None, degrees=CoreBenchConfig.degrees, size=CoreBenchConfig.size,
            iso=CoreBenchConfig.iso, iterations=CoreBenchConfig.iterations, tolerance=CoreBenchConfig.tolerance,
            seed=CoreBenchConfig.seed, json=None))
    from waveiso.demo import run_demo

    problem = _folder_problem(args.out)
    if problem is not None:
        raise ValueError(f"--out: {problem}")
    width, height = args.size or (_DEMO_QUICK_SIZE if args.quick else _DEMO_SIZE)
    start = time.perf_counter()
    run_demo(args.out, width, height, degree=args.degree, threads=args.threads,
             report=lambda result: print(result.line(), flush=True))
    print(f"total {time.perf_counter() - start:.2f} s")
    return 0


# CoreBenchConfig's fields, as the options of bench-core that set them.
_BENCH_CORE_OPTIONS = {name: "--" + name for name in ("size", "cells", "repeat", "degrees", "iso", "iterations",
                                                      "tolerance")}


def _run_bench_core(args: argparse.Namespace) -> int:
    if args.json is not None and not args.json.parent.is_dir():  # fail before the run, not after
        raise ValueError(f"--json: folder {args.json.parent} does not exist")
    sizes = _QUICK if args.quick else _FULL
    config = CoreBenchConfig(
        size=args.size,
        cells=sizes["cells"] if args.cells is None else args.cells,
        degrees=args.degrees,
        iso=args.iso,
        iterations=args.iterations,
        tolerance=args.tolerance,
        repeat=sizes["repeat"] if args.repeat is None else args.repeat,
        seed=args.seed,
    )
    try:
        report = run_core_bench(config)
    except ValueError as e:  # CoreBenchConfig's checks, and an isovalue no cell contains
        raise _option_error(e, _BENCH_CORE_OPTIONS) from None
    print(format_report(report))
    if args.json is not None:
        write_files({args.json: (json.dumps(report, indent=2) + "\n").encode()})
        print(f"wrote {args.json}")
    return 0


# ---- entry point --------------------------------------------------------------------------------

def _message(e: BaseException) -> str:
    if isinstance(e, OSError) and e.strerror:
        return f"{e.filename}: {e.strerror}" if e.filename else e.strerror
    if isinstance(e, MemoryError):
        return "out of memory" + (f" ({e})" if str(e) else "")
    return str(e).strip().replace("\n", " ") or type(e).__name__


def _show_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int, file: Any = None,
                  line: str | None = None) -> None:
    _print_warnings([str(message)])


def main(argv: list[str] | None = None) -> int:
    args = _build_parser().parse_args(argv)
    with warnings.catch_warnings():
        warnings.showwarning = _show_warning  # one line, not Python's two with the source line
        try:
            code = args.run(args)
            sys.stdout.flush()  # here, where a closed pipe is caught, not at the interpreter's exit
            return code
        except BrokenPipeError:  # the reader of stdout went away (| head): stop quietly, as SIGPIPE would
            try:
                os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # nothing left to flush at exit
            except (OSError, ValueError):  # stdout is no file (an in-process caller's)
                pass
            return 141
        except _UsageError as e:
            print(f"waveiso: error: {e}", file=sys.stderr)
            return 2
        except (ValueError, TypeError, OSError, EOFError, MemoryError, RuntimeError) as e:  # RuntimeError: a GPU
            print(f"waveiso: error: {_message(e)}", file=sys.stderr)
            return 1
        except KeyboardInterrupt:
            print("waveiso: interrupted", file=sys.stderr)
            return 130
