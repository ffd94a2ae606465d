"""``Viewer``: the interactive viewer of one volume, served from a background thread.

    from waveiso.viewer import Viewer
    viewer = Viewer(samples, iso=51)        # a numpy array, a Volume, a VolumeFile or a Renderer
    viewer.url                              # http://127.0.0.1:PORT/ (port 0: any free one)
    viewer                                  # in Jupyter: the page inline, in an iframe
    viewer.close()                          # or use it as a context manager

The command ``waveiso view FILE`` runs the same viewer in the foreground. The page is served on
127.0.0.1 unless another host is given; from a remote machine (a GPU server), forward the port:
``ssh -L 8765:127.0.0.1:8765 server``, then open http://127.0.0.1:8765/ locally.

Without an isovalue the viewer starts at the Otsu threshold of the samples where it has them
(an array or a VolumeFile, as ``waveiso info`` suggests), else at the middle of the value range.
The port is bound in the constructor, so a port in use is a ValueError there, in one line.
"""

from __future__ import annotations

import asyncio
import errno
import ipaddress
import math
import numbers
import socket
import threading
from collections.abc import Iterable
from html import escape
from typing import Any

import numpy as np

from waveiso.demo import BACKGROUND
from waveiso.formats import VolumeFile
from waveiso.image import background_colour
from waveiso.info import suggestions
from waveiso.render import Camera, Renderer, Volume

__all__ = ["DEFAULT_HOST", "Viewer", "suggested_isovalues"]

DEFAULT_HOST = "127.0.0.1"
# The initial camera is fitted for a square image: the volume's bounding sphere then fits the
# vertical field of view, so it stays whole in any page at least as wide as it is tall.
_FRAMING = (640, 640)


def require_packages() -> None:
    """ValueError naming the extra to install unless aiohttp and Pillow import."""
    try:
        import aiohttp  # noqa: F401
        import PIL  # noqa: F401
    except ImportError as e:
        raise ValueError(f"the viewer needs aiohttp and Pillow ({e.name} is missing): "
                         f"pip install 'waveiso[viewer]'") from None


def suggested_isovalues(samples: np.ndarray) -> tuple[float, list[float]]:
    """The Otsu threshold of the finite samples (2 classes) and all suggestions of ``waveiso
    info`` (2 and 3 classes), sorted; for constant samples, their value and no suggestions."""
    values = samples[np.isfinite(samples)] if samples.dtype.kind == "f" else samples.reshape(-1)
    if values.size == 0:
        raise ValueError("volume: no finite samples")
    lo, hi = float(values.min()), float(values.max())
    two, every = suggestions(values)
    return (two[0] if two else lo if lo == hi else (lo + hi) / 2), every


def _finite(name: str, value: Any) -> float:
    """value as a finite float; TypeError or ValueError naming `name` otherwise."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a number, got {value!r}")
    try:
        number = float(value)
    except OverflowError:  # an int beyond float's range
        number = math.inf
    if not math.isfinite(number):
        raise ValueError(f"{name}: expected a finite number, got {number}")
    return number


def _isovalues(values: Any) -> list[float]:
    """The suggested isovalues as floats; TypeError or ValueError naming `isovalues` otherwise."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise TypeError(f"isovalues: expected a list of numbers, got {values!r}")
    return [_finite(f"isovalues[{k}]", value) for k, value in enumerate(values)]


def is_loopback(host: str) -> bool:
    """Whether host names this machine only (localhost, 127.0.0.0/8, ::1)."""
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def bind_socket(host: str, port: int) -> socket.socket:
    """A socket listening on host:port (port 0: any free one); a port in use is a one-line ValueError."""
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ValueError(f"--port: expected 0..65535, got {port!r}")
    try:
        family, kind, proto, _, address = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM,
                                                             flags=socket.AI_PASSIVE)[0]
    except socket.gaierror as e:
        raise ValueError(f"--host: cannot resolve {host!r} ({e.strerror})") from None
    sock = socket.socket(family, kind, proto)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # restart at once; never shares a listening port
    try:
        sock.bind(address)
        sock.listen(128)
    except OSError as e:
        sock.close()
        if e.errno == errno.EADDRINUSE:
            raise ValueError(f"port {port} on {host} is already in use (choose another with --port, "
                             f"or --port 0 for any free one)") from None
        raise ValueError(f"cannot listen on {host}:{port}: {e.strerror}") from None
    return sock


class Viewer:
    """Viewer(volume, iso=None, *, name="volume", host="127.0.0.1", port=0, degree=3, threads=0,
    camera=None, isovalues=None, background=demo.BACKGROUND)

    volume: a numpy array (nz, ny, nx), a waveiso.Volume, a waveiso.VolumeFile (read_file) or a
    waveiso.Renderer (its degree, threads and octrees are used). camera: the initial view
    (default Camera.framing). isovalues: the suggestions the page offers as buttons.
    """

    def __init__(self, volume: Any, iso: float | None = None, *, name: str = "volume", host: str = DEFAULT_HOST,
                 port: int = 0, degree: int = 3, threads: int = 0, camera: Camera | None = None,
                 isovalues: list[float] | None = None,
                 background: tuple[float, float, float] = BACKGROUND) -> None:
        require_packages()
        from aiohttp import web

        from waveiso.viewer.server import ViewerApp

        # Checked here, before any work: the server would otherwise fail on every request.
        if not isinstance(volume, (np.ndarray, Volume, VolumeFile, Renderer)):
            raise TypeError(f"volume: expected a numpy array, a waveiso.Volume, a waveiso.VolumeFile or a "
                            f"waveiso.Renderer, got {type(volume).__name__}")
        if not isinstance(name, str):
            raise TypeError(f"name: expected a string (the volume's name on the page), got {name!r}")
        if not isinstance(host, str):
            raise TypeError(f"host: expected a host name or address such as {DEFAULT_HOST!r}, got {host!r}")
        if camera is not None and not isinstance(camera, Camera):
            raise TypeError(f"camera: expected a waveiso.Camera or None, got {type(camera).__name__}")
        background = background_colour(background)
        if isovalues is not None:
            isovalues = _isovalues(isovalues)
        if iso is not None:
            iso = _finite("iso", iso)
        suggested: tuple[float | None, list[float]] = (None, [])
        if isinstance(volume, VolumeFile):
            suggested = suggested_isovalues(volume.array)
            volume = volume.volume()
        elif isinstance(volume, np.ndarray):
            suggested = suggested_isovalues(volume)
            volume = Volume(volume)
        renderer = volume if isinstance(volume, Renderer) else Renderer(volume, degree, threads=threads)
        lo, hi = renderer.volume.value_range
        iso = suggested[0] if iso is None else iso
        iso = (lo + hi) / 2 if iso is None else iso
        camera = camera or Camera.framing(renderer.volume, *_FRAMING)
        self.app = ViewerApp(renderer, iso=iso, camera=camera, name=name, background=background,
                             isovalues=tuple(suggested[1] if isovalues is None else isovalues),
                             loopback_only=is_loopback(host))
        self.renderer = renderer
        sock = bind_socket(host, port)
        self.host, self.port = host, sock.getsockname()[1]
        self._loop = asyncio.new_event_loop()
        self._closed = threading.Event()
        started = threading.Event()
        failure: list[BaseException] = []

        def serve() -> None:
            asyncio.set_event_loop(self._loop)
            runner = web.AppRunner(self.app.application(), access_log=None)
            try:
                self._loop.run_until_complete(runner.setup())
                self._loop.run_until_complete(web.SockSite(runner, sock).start())
            except BaseException as e:  # reported by the constructor
                failure.append(e)
                self._loop.close()
                started.set()
                return
            started.set()
            try:
                self._loop.run_forever()
            finally:
                self._loop.run_until_complete(runner.cleanup())
                self._loop.close()
                sock.close()
                self._closed.set()

        self._thread = threading.Thread(target=serve, name="waveiso-viewer", daemon=True)
        self._thread.start()
        started.wait()
        if failure:
            sock.close()
            raise ValueError(f"viewer: could not start the server ({failure[0]})")

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/"

    def close(self) -> None:
        """Stop serving (open pages lose their connection); idempotent."""
        if self._thread.is_alive():
            self._loop.call_soon_threadsafe(self._loop.stop)
            self._thread.join()
        self.app.executor.shutdown(wait=True, cancel_futures=True)

    def wait(self, timeout: float | None = None) -> bool:
        """Block until closed (or `timeout` seconds); True once closed."""
        return self._closed.wait(timeout)

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def _repr_html_(self) -> str:  # Jupyter: the page itself, inline
        return (f'<iframe src="{escape(self.url)}" width="100%" height="640" style="border:0" '
                f'title="waveiso viewer"></iframe>')

    def __repr__(self) -> str:
        state = "closed" if self._closed.is_set() else self.url
        return f"<waveiso.viewer.Viewer {self.app.name} at {state}>"
