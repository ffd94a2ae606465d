"""The viewer's web application (aiohttp): the page, its configuration, the frame stream and
screenshots.

    GET  /                the page (static/index.html; its script and style under /static/)
    GET  /api/config      JSON: the volume, the initial camera and isovalue, suggested isovalues,
                          the controls (controls.py) and the background colour
    GET  /api/ws          websocket: the page sends frame requests (requests.py) as text; each
                          rendered one comes back as one binary message (frames.py) whose header
                          has seq, preview, width, height, iso, params, stats, encode_ms,
                          dropped (requests skipped since the last frame) and warnings; a bad
                          request or a failed render comes back as text
                          {"type": "error", "seq": n, "message": "..."}
    POST /api/screenshot  a frame request as the JSON body -> that frame at full size, PNG

One worker thread renders every frame, for every open page: a Renderer draws one frame at a time,
and its renders release the GIL, so the event loop keeps reading requests meanwhile. Each
websocket keeps only its newest waiting request (latest.py): while a drag outpaces the renderer,
the positions in between are skipped, never queued. Preview requests (sent while dragging) are
rendered smaller (preview.py), and the page shows them scaled up until the full frame it asks
for on release arrives.

A request that carries an Origin header must come from this server's own page: another web site
open in the same browser cannot drive the viewer on 127.0.0.1 or read its frames. A server bound
to a loopback address also answers only requests addressed to a loopback name (Host 127.0.0.1,
localhost or ::1, as through an SSH tunnel), so a site whose name is made to resolve to
127.0.0.1 (DNS rebinding) is refused too.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import sys
import time
import traceback
import warnings
import weakref
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import numpy as np
from aiohttp import WSCloseCode, WSMsgType, web

from waveiso import __version__
from waveiso.render import MAX_IMAGE_SIDE, Camera, IsoValueWarning, Renderer
from waveiso.viewer.controls import VIEW_CONTROLS, controls
from waveiso.viewer.frames import PREVIEW_QUALITY, QUALITY, encode, json_safe, pack
from waveiso.viewer.latest import LatestOnly
from waveiso.viewer.preview import PreviewSizer
from waveiso.viewer.requests import FrameRequest, parse_request
from waveiso.viewer.viewer import is_loopback

__all__ = ["STATIC", "ViewerApp"]

STATIC = Path(__file__).resolve().parent / "static"
_MAX_MESSAGE = 64 * 1024  # a frame request is a few hundred bytes


def _one_line(e: BaseException) -> str:
    return str(e).strip().replace("\n", " ") or type(e).__name__


class ViewerApp:
    """The state shared by every page of one viewer: the renderer, what the page starts with,
    and the worker thread."""

    def __init__(self, renderer: Renderer, *, iso: float, camera: Camera, name: str = "volume",
                 isovalues: tuple[float, ...] = (), background: tuple[float, float, float] = (0.1, 0.1, 0.12),
                 loopback_only: bool = True) -> None:
        self.renderer, self.iso, self.camera, self.name = renderer, float(iso), camera, name
        self.loopback_only = loopback_only
        self.isovalues, self.background = tuple(isovalues), tuple(background)
        self.controls = controls(renderer)
        self.executor = ThreadPoolExecutor(1, thread_name_prefix="waveiso-render")
        self._sockets: weakref.WeakSet[web.WebSocketResponse] = weakref.WeakSet()

    def config(self) -> dict:
        volume, c = self.renderer.volume, self.camera
        shape = volume.shape
        return json_safe({
            "name": self.name, "version": __version__,
            "volume": {"dims": [shape[2], shape[1], shape[0]], "dtype": volume.dtype, "spacing": volume.spacing,
                       "origin": volume.origin, "bounds": volume.bounds, "value_range": volume.value_range},
            "iso": self.iso, "isovalues": self.isovalues,
            "camera": {"eye": c.eye, "target": c.target, "up": c.up, "fov_y": c.fov_y},
            "controls": self.controls, "background": self.background, "max_side": MAX_IMAGE_SIDE,
        })

    # ---- rendering (in the worker thread) ------------------------------------------------------

    def _render(self, request: FrameRequest, width: int, height: int) -> tuple[Any, list[str]]:
        camera = replace(request.camera, width=width, height=height)
        params = {k: v for k, v in request.params.items() if k not in VIEW_CONTROLS}
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", IsoValueWarning)
            frame = self.renderer.render(camera, request.iso, **params)
        return frame, [str(w.message) for w in caught]

    @staticmethod
    def _pixels(frame: Any, request: FrameRequest) -> np.ndarray:
        """The frame's RGBA as the colour control asks: shaded, or tinted by wavelet level."""
        return frame.level_image() if request.params.get("colour") == "levels" else frame.image

    def stream_frame(self, request: FrameRequest, sizer: PreviewSizer) -> tuple[dict, bytes]:
        """The header and JPEG of one streamed frame."""
        width, height = request.camera.width, request.camera.height
        if request.preview:
            width, height = sizer.size(width, height)
        frame, notes = self._render(request, width, height)
        sizer.observe(width * height, frame.stats["render_ms"])
        start = time.perf_counter()
        jpeg = encode(self._pixels(frame, request), self.background, "jpeg",
                      PREVIEW_QUALITY if request.preview else QUALITY)
        header = {"type": "frame", "seq": request.seq, "preview": request.preview, "width": width, "height": height,
                  "iso": request.iso, "params": request.params, "stats": frame.stats,
                  "encode_ms": (time.perf_counter() - start) * 1e3, "warnings": notes}
        return header, jpeg

    def screenshot(self, request: FrameRequest) -> bytes:
        frame, _ = self._render(request, request.camera.width, request.camera.height)
        return encode(self._pixels(frame, request), self.background, "png")

    # ---- web ----------------------------------------------------------------------------------

    def application(self) -> web.Application:
        app = web.Application(client_max_size=_MAX_MESSAGE, middlewares=[self._check_host])
        app.router.add_get("/", self._index)
        app.router.add_get("/api/config", self._config)
        app.router.add_get("/api/ws", self._session)
        app.router.add_post("/api/screenshot", self._screenshot)
        app.router.add_static("/static/", STATIC, append_version=False)
        app.on_response_prepare.append(_no_cache)
        app.on_shutdown.append(self._close_sockets)
        return app

    @web.middleware
    async def _check_host(self, request: web.Request, handler: Any) -> web.StreamResponse:
        if self.loopback_only and not is_loopback(request.url.host or ""):
            raise web.HTTPForbidden(text="waveiso viewer: this server answers requests to 127.0.0.1 or localhost only")
        return await handler(request)

    async def _close_sockets(self, app: web.Application) -> None:
        # Open pages would otherwise hold the shutdown until aiohttp's timeout.
        for ws in list(self._sockets):
            await ws.close(code=WSCloseCode.GOING_AWAY, message=b"waveiso viewer stopped")

    async def _index(self, request: web.Request) -> web.StreamResponse:
        return web.FileResponse(STATIC / "index.html")

    async def _config(self, request: web.Request) -> web.Response:
        return web.json_response(self.config())

    async def _screenshot(self, request: web.Request) -> web.Response:
        _require_same_origin(request)
        try:
            frame_request = parse_request(await request.json(), self.controls)
            png = await asyncio.get_running_loop().run_in_executor(self.executor, self.screenshot, frame_request)
        except (ValueError, TypeError) as e:
            return web.json_response({"type": "error", "message": _one_line(e)}, status=400)
        name = f"{Path(self.name).name.split('.')[0] or 'waveiso'}_iso{frame_request.iso:g}.png"
        return web.Response(body=png, content_type="image/png",
                            headers={"Content-Disposition": f'attachment; filename="{name}"'})

    async def _session(self, request: web.Request) -> web.WebSocketResponse:
        _require_same_origin(request)
        ws = web.WebSocketResponse(max_msg_size=_MAX_MESSAGE, heartbeat=30.0)
        await ws.prepare(request)
        self._sockets.add(ws)
        mailbox: LatestOnly[FrameRequest] = LatestOnly()
        renders = asyncio.create_task(self._render_loop(ws, mailbox))
        try:
            async for message in ws:
                if message.type != WSMsgType.TEXT:
                    continue
                try:
                    mailbox.put(parse_request(json.loads(message.data), self.controls))
                except (ValueError, TypeError) as e:  # json.JSONDecodeError is a ValueError
                    await ws.send_json({"type": "error", "seq": None, "message": _one_line(e)})
        finally:
            renders.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await renders
        return ws

    async def _render_loop(self, ws: web.WebSocketResponse, mailbox: LatestOnly[FrameRequest]) -> None:
        loop = asyncio.get_running_loop()
        sizer = PreviewSizer()
        while not ws.closed:
            request = await mailbox.get()
            try:
                header, jpeg = await loop.run_in_executor(self.executor, self.stream_frame, request, sizer)
            except Exception as e:  # the page shows it and the session goes on
                if not isinstance(e, (ValueError, TypeError, MemoryError)):
                    traceback.print_exc(file=sys.stderr)
                reply: Any = {"type": "error", "seq": request.seq, "message": _one_line(e)}
            else:
                header["dropped"] = mailbox.take_dropped()
                reply = pack(header, jpeg)
            if ws.closed:
                return
            try:
                await (ws.send_bytes(reply) if isinstance(reply, bytes) else ws.send_json(reply))
            except ConnectionError:
                return


def _require_same_origin(request: web.Request) -> None:
    origin = request.headers.get("Origin")
    if origin is not None and urlsplit(origin).netloc != request.host:
        raise web.HTTPForbidden(text="waveiso viewer: requests from other origins are refused")


async def _no_cache(request: web.Request, response: web.StreamResponse) -> None:
    response.headers["Cache-Control"] = "no-store"  # a newer waveiso's page must never meet an old script
