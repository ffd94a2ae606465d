"""``waveiso view FILE``: the interactive viewer in the foreground, until Ctrl+C.

It checks that the port is free before reading the file (a port in use is a one-line error at
once, not after a long load), reads the volume, builds its octree, prints the page's address on
stdout and opens it in the default web browser (unless --no-browser). Binding to a host other
than the loopback address says on stderr that the viewer is reachable from the network.
"""

from __future__ import annotations

import argparse
import sys
import webbrowser
from collections.abc import Callable
from typing import Any

from waveiso.cli import _finite, _threads
from waveiso.progress import Progress
from waveiso.viewer.viewer import DEFAULT_HOST

__all__ = ["DEFAULT_PORT", "add_arguments", "run"]

DEFAULT_PORT = 8765


def _port(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number 0..65535, got {text!r}") from None
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port number 0..65535, got {port}")
    return port


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--iso", type=_finite, default=None, metavar="V",
                   help="initial isovalue (default: the Otsu threshold of the samples, as waveiso info suggests)")
    p.add_argument("--port", type=_port, default=DEFAULT_PORT,
                   help=f"port to serve on (default {DEFAULT_PORT}; 0 for any free port)")
    p.add_argument("--host", default=DEFAULT_HOST,
                   help=f"address to serve on (default {DEFAULT_HOST}: this machine only; from elsewhere, "
                        f"forward the port with ssh -L)")
    p.add_argument("--no-browser", action="store_true", help="do not open the page in a web browser")
    p.add_argument("--degree", type=int, choices=(1, 2, 3), default=3, help="initial B-spline degree (default 3)")
    p.add_argument("--threads", type=_threads, default=0, help="render threads, 0 for every core (default 0)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    p.add_argument("--progress", action="store_true", help="progress bars even when stderr is not a terminal")


def run(args: argparse.Namespace, read_volume_file: Callable[[], Any]) -> int:
    from waveiso.viewer.viewer import Viewer, bind_socket, is_loopback, require_packages

    require_packages()
    progress = Progress.choose(quiet=args.quiet, force=args.progress)
    if args.port != 0:
        bind_socket(args.host, args.port).close()
    with progress.step(f"loading {args.volume.name}"):
        file = read_volume_file()
    with progress.step("building the volume"):
        viewer = Viewer(file, iso=args.iso, name=args.volume.name, host=args.host, port=args.port,
                        degree=args.degree, threads=args.threads)
    try:
        with progress.step("building the octree"):
            viewer.renderer.build()
        if not is_loopback(args.host):
            print(f"waveiso: warning: serving on {args.host}: anyone who can reach this address can use the "
                  f"viewer and see the volume", file=sys.stderr)
        print(f"waveiso view: {args.volume.name} at {viewer.url} (Ctrl+C to stop)", flush=True)
        if not args.no_browser:
            webbrowser.open(viewer.url)
        viewer.wait()
    except KeyboardInterrupt:
        pass
    finally:
        viewer.close()
    return 0
