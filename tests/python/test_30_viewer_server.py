"""The viewer's server (waveiso.viewer) without a browser: its configuration, the controls read
from the renderer (a new backend or an ``lod`` keyword appears by itself), frames streamed over
the websocket (the core's render, JPEG-encoded), previews, stale requests dropped, bad requests
answered in one line, screenshots, other origins refused, a port in use, and ``waveiso view``."""

from __future__ import annotations

import asyncio
import io
import json
import socket
import subprocess
import sys
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from conftest import require_module

import waveiso
from waveiso.demo import BACKGROUND
from waveiso.image import composite
from waveiso.viewer import Viewer, suggested_isovalues
from waveiso.viewer.controls import controls
from waveiso.viewer.frames import unpack
from waveiso.viewer.latest import LatestOnly
from waveiso.viewer.preview import FIRST_SCALE, MIN_SCALE, PreviewSizer
from waveiso.viewer.requests import parse_request
from waveiso.volumes import BUCKYBALL_ISO, buckyball

SIZE = (96, 72)

aiohttp = Image = None  # the viewer's libraries, imported by the viewer_libraries fixture


@pytest.fixture(scope="module")
def viewer_libraries() -> None:
    """aiohttp and Pillow, for every test that serves a viewer (all but test10): skipped without
    them on a user's machine, failed under CI, which installs both (requirements-dev.txt;
    conftest.require_module)."""
    global aiohttp, Image
    aiohttp = require_module("aiohttp")
    Image = require_module("PIL.Image", "pillow")


@pytest.fixture(scope="module")
def volume() -> np.ndarray:
    return buckyball(32).astype(np.float32)


@pytest.fixture(scope="module")
def viewer(viewer_libraries: None, volume: np.ndarray):
    with Viewer(volume, iso=BUCKYBALL_ISO, name="bucky.npy") as v:
        yield v


def frame_request(viewer: Viewer, seq: int = 1, preview: bool = False, **changes) -> dict:
    c = viewer.app.camera
    request = {"seq": seq, "preview": preview, "width": SIZE[0], "height": SIZE[1], "iso": BUCKYBALL_ISO,
               "camera": {"eye": list(c.eye), "target": list(c.target), "up": list(c.up), "fov_y": c.fov_y},
               "params": {}}
    request.update(changes)
    return request


async def exchange(viewer: Viewer, requests: list, replies: int, origin: str | None = None) -> list:
    """Send the requests on one websocket at once; collect `replies` messages (binary: unpacked)."""
    headers = {"Origin": origin} if origin else {}
    async with aiohttp.ClientSession() as session:
        async with session.ws_connect(viewer.url + "api/ws", headers=headers) as ws:
            for r in requests:
                await ws.send_str(r if isinstance(r, str) else json.dumps(r))
            out = []
            for _ in range(replies):
                message = await asyncio.wait_for(ws.receive(), timeout=60)
                out.append(unpack(message.data) if message.type == aiohttp.WSMsgType.BINARY else json.loads(message.data))
            return out


def get(url: str) -> bytes:
    with urllib.request.urlopen(url, timeout=30) as response:
        return response.read()


def test01_config(viewer: Viewer, volume: np.ndarray) -> None:
    config = json.loads(get(viewer.url + "api/config"))
    assert config["name"] == "bucky.npy" and config["iso"] == pytest.approx(BUCKYBALL_ISO)
    assert config["volume"]["dims"] == [32, 32, 32] and config["volume"]["dtype"] == "float32"
    assert config["volume"]["value_range"] == pytest.approx([float(volume.min()), float(volume.max())])
    assert config["isovalues"] == pytest.approx(suggested_isovalues(volume)[1])
    names = [c["name"] for c in config["controls"]]
    assert names == ["degree", "method", "rootfinder", "composition", "sampling_step", "backend", "lod", "colour"]
    by_name = {c["name"]: c for c in config["controls"]}
    assert [o["value"] for o in by_name["backend"]["options"]] == list(waveiso.backends())
    assert [o["value"] for o in by_name["rootfinder"]["options"]] == list(waveiso.ROOT_FINDERS)
    assert by_name["rootfinder"]["when"] == {"method": ["exact"]}
    from waveiso.viewer.server import STATIC  # shipped in the wheel, beside the modules

    assert STATIC.parent == Path(waveiso.__file__).parent / "viewer"
    assert sorted(p.name for p in STATIC.iterdir()) == ["index.html", "viewer.css", "viewer.js"]
    page = get(viewer.url).decode()
    assert '<script src="/static/viewer.js">' in page and "http" not in page.replace(viewer.url, "")  # no CDN
    assert b"new WebSocket" in get(viewer.url + "static/viewer.js")


@pytest.mark.usefixtures("viewer_libraries")
def test02_controls_follow_the_renderer(volume: np.ndarray, monkeypatch: pytest.MonkeyPatch) -> None:
    import waveiso.viewer.controls as controls_module

    class LodRenderer(waveiso.Renderer):  # what the wavelet renderer will look like: render(..., lod=)
        def render(self, camera, iso, rootfinder="lr81", composition="sb2", method="exact", backend="cpu", *,
                   degree=None, sampling_step=None, lod=0.01):
            self.lod = lod
            return super().render(camera, iso, rootfinder, composition, method, backend, degree=degree,
                                  sampling_step=sampling_step)

    class PlainRenderer(waveiso.Renderer):  # a renderer without lod= gets neither slider nor colour menu
        def render(self, camera, iso, rootfinder="lr81", composition="sb2", method="exact", backend="cpu", *,
                   degree=None, sampling_step=None):
            return super().render(camera, iso, rootfinder, composition, method, backend, degree=degree,
                                  sampling_step=sampling_step)

    renderer = LodRenderer(waveiso.Volume(volume))
    found = {c["name"]: c for c in controls(renderer)}
    assert found["lod"]["kind"] == "range" and found["lod"]["value"] == 0.01 and found["lod"]["min"] == 0.0
    assert found["lod"]["max"] == waveiso.render_defaults()["lod_max"]
    assert not {"lod", "colour"} & {c["name"] for c in controls(PlainRenderer(waveiso.Volume(volume)))}
    monkeypatch.setattr(controls_module, "backends", lambda: ("cpu", "cuda"))
    backend = {c["name"]: c for c in controls(renderer)}["backend"]
    assert [(o["value"], o["label"]) for o in backend["options"]] == [("cpu", "CPU"), ("cuda", "CUDA")]
    # A request sets lod within its range only, and the renderer receives it.
    with Viewer(renderer, iso=BUCKYBALL_ISO) as v:
        (header, _), = asyncio.run(exchange(v, [frame_request(v, params={"lod": 0.05})], 1))
        assert header["params"]["lod"] == 0.05 and renderer.lod == 0.05
        (error,) = asyncio.run(exchange(v, [frame_request(v, params={"lod": 5.0})], 1))
        assert "params.lod: expected a number in [0, 0.0625], got 5" in error["message"]


@pytest.mark.usefixtures("viewer_libraries")
def test02b_level_colours(volume: np.ndarray) -> None:
    # colour="levels" streams Frame.level_image(): at a coarse ε the hits are tinted, the misses not
    with Viewer(volume, iso=BUCKYBALL_ISO) as v:
        (shaded, shaded_jpeg), = asyncio.run(exchange(v, [frame_request(v, params={"lod": 0.0625})], 1))
        (tinted, tinted_jpeg), = asyncio.run(exchange(v, [frame_request(v, params={"lod": 0.0625, "colour": "levels"})], 1))
        assert tinted["params"]["colour"] == "levels" and tinted["stats"]["lod"] == 0.0625
        a = np.asarray(Image.open(io.BytesIO(shaded_jpeg)), dtype=np.float64)
        b = np.asarray(Image.open(io.BytesIO(tinted_jpeg)), dtype=np.float64)
        assert np.abs(a - b).mean() > 2.0


def test03_frames_are_the_core_render(viewer: Viewer) -> None:
    (header, jpeg), = asyncio.run(exchange(viewer, [frame_request(viewer, params={"degree": 2})], 1))
    assert (header["seq"], header["preview"], header["width"], header["height"]) == (1, False, *SIZE)
    assert header["stats"]["degree"] == 2 and header["stats"]["rays"] == SIZE[0] * SIZE[1] and header["dropped"] == 0
    shown = np.asarray(Image.open(io.BytesIO(jpeg)).convert("RGB")).astype(int)
    camera = waveiso.Camera(**{**{k: tuple(v) for k, v in frame_request(viewer)["camera"].items() if k != "fov_y"},
                               "fov_y": viewer.app.camera.fov_y, "width": SIZE[0], "height": SIZE[1]})
    frame = viewer.renderer.render(camera, BUCKYBALL_ISO, degree=2)
    expected = composite(frame.image, BACKGROUND).astype(int)
    assert frame.mask.mean() > 0.05  # the cage is in view
    # JPEG at quality 90: small mean error, against differences of ~100+ levels between surface and background.
    assert np.abs(shown - expected).mean() < 3.0


def test04_previews_are_smaller(viewer: Viewer) -> None:
    replies = asyncio.run(exchange(viewer, [frame_request(viewer, 1, preview=True)], 1))
    (header, jpeg), = replies
    assert header["preview"] is True
    assert (header["width"], header["height"]) == (round(SIZE[0] * FIRST_SCALE), round(SIZE[1] * FIRST_SCALE))
    assert Image.open(io.BytesIO(jpeg)).size == (header["width"], header["height"])


def test05_stale_requests_are_dropped(viewer: Viewer) -> None:
    """Ten requests at once: the last is rendered, and every one is either rendered or counted as dropped
    (how many are dropped depends on the machine's speed: none where the renderer keeps up)."""
    n = 10
    requests = [frame_request(viewer, seq, iso=BUCKYBALL_ISO + 0.01 * seq) for seq in range(1, n + 1)]

    async def run() -> list:
        async with aiohttp.ClientSession() as session:
            async with session.ws_connect(viewer.url + "api/ws") as ws:
                for r in requests:
                    await ws.send_str(json.dumps(r))
                frames = []
                while not frames or frames[-1][0]["seq"] != n:
                    frames.append(unpack((await asyncio.wait_for(ws.receive(), timeout=60)).data))
                return frames

    frames = asyncio.run(run())
    seqs = [h["seq"] for h, _ in frames]
    assert seqs == sorted(set(seqs)) and seqs[-1] == n  # in order, each rendered at most once, the last one
    assert len(seqs) + sum(h["dropped"] for h, _ in frames) == n
    assert frames[-1][0]["iso"] == pytest.approx(BUCKYBALL_ISO + 0.01 * n)


def test06_bad_requests_one_line_and_the_session_goes_on(viewer: Viewer) -> None:
    bad = [
        ("not json", "Expecting value"),
        (json.dumps([1, 2]), "request: expected a JSON object"),
        (frame_request(viewer, params={"degree": 4}), "params.degree: expected one of 1, 2, 3, got 4"),
        (frame_request(viewer, params={"degree": 3.0}), "params.degree: expected one of"),
        (frame_request(viewer, params={"shading": "flat"}), "params: unknown parameter 'shading'"),
        (frame_request(viewer, iso=float("nan")), "iso: expected a finite number"),
        (frame_request(viewer, width=0), "width: expected 1.."),
        (frame_request(viewer, camera={"eye": [1, 2], "target": [0, 0, 0], "up": [0, 0, 1], "fov_y": 30}),
         "eye: expected 3 numbers"),
        (frame_request(viewer, seq="one"), "seq: expected an integer"),
    ]
    replies = asyncio.run(exchange(viewer, [b for b, _ in bad] + [frame_request(viewer, 99)], len(bad) + 1))
    for (request, fragment), reply in zip(bad, replies):
        assert reply["type"] == "error" and fragment in reply["message"] and "\n" not in reply["message"], reply
    assert replies[-1][0]["seq"] == 99  # still rendering
    # A render that fails (the camera's up along its view direction) is reported, not fatal.
    c = viewer.app.camera
    up_along_view = frame_request(viewer, 5, camera={"eye": list(c.eye), "target": list(c.target),
                                                     "up": list(np.subtract(c.eye, c.target)), "fov_y": 30})
    error, (header, _) = asyncio.run(exchange(viewer, [up_along_view, frame_request(viewer, 6)], 2))
    assert error["seq"] is None and "up" in error["message"] and header["seq"] == 6


def test07_outside_range_is_a_warning(viewer: Viewer) -> None:
    (header, _), = asyncio.run(exchange(viewer, [frame_request(viewer, iso=1e6)], 1))
    assert header["stats"]["hits"] == 0 and "outside the volume's value range" in header["warnings"][0]


def test08_screenshot_and_origins(viewer: Viewer) -> None:
    body = json.dumps(frame_request(viewer, width=120, height=90)).encode()
    post = urllib.request.Request(viewer.url + "api/screenshot", data=body, headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(post, timeout=60) as response:
        assert response.headers["Content-Type"] == "image/png"
        assert 'filename="bucky_iso0.3.png"' in response.headers["Content-Disposition"]
        image = np.asarray(Image.open(io.BytesIO(response.read())))
    assert image.shape == (90, 120, 3) and image.std() > 10  # a surface over the background
    foreign = urllib.request.Request(viewer.url + "api/screenshot", data=body,
                                     headers={"Content-Type": "application/json", "Origin": "http://evil.example"})
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(foreign, timeout=30)
    assert refused.value.code == 403
    with pytest.raises(aiohttp.WSServerHandshakeError) as refused_ws:
        asyncio.run(exchange(viewer, [], 0, origin="http://evil.example"))
    assert refused_ws.value.status == 403
    own = f"http://127.0.0.1:{viewer.port}"
    assert asyncio.run(exchange(viewer, [frame_request(viewer)], 1, origin=own))[0][0]["seq"] == 1
    bad = urllib.request.Request(viewer.url + "api/screenshot", data=b"{}", headers={"Content-Type": "application/json"})
    with pytest.raises(urllib.error.HTTPError) as rejected:
        urllib.request.urlopen(bad, timeout=30)
    assert rejected.value.code == 400 and "camera: expected an object" in json.loads(rejected.value.read())["message"]


def test09_port_in_use(viewer: Viewer, volume: np.ndarray) -> None:
    with pytest.raises(ValueError, match=rf"^port {viewer.port} on 127.0.0.1 is already in use \(choose another"):
        Viewer(volume, port=viewer.port)
    with pytest.raises(ValueError, match="--port: expected 0..65535"):
        Viewer(volume, port=70000)


def test10_latest_only_and_preview_sizes() -> None:
    async def run() -> tuple:
        box: LatestOnly[int] = LatestOnly()
        for k in range(5):
            box.put(k)
        first = await box.get()
        box.put(7)
        return first, await box.get(), box.take_dropped(), box.take_dropped()

    assert asyncio.run(run()) == (4, 7, 4, 0)
    sizer = PreviewSizer(budget_ms=40.0)
    assert sizer.size(800, 600) == (400, 300)  # nothing measured yet
    sizer.observe(800 * 600, 400.0)  # 10x the budget at full size
    assert sizer.scale(800, 600) == pytest.approx(np.sqrt(0.1))
    sizer.observe(800 * 600, 20.0)  # moving average: (400 + 20) / 2 ms for the full frame
    assert sizer.scale(800, 600) == pytest.approx(np.sqrt(40 / 210))
    for _ in range(10):
        sizer.observe(800 * 600, 10.0)
    assert sizer.scale(800, 600) == 1.0  # fast enough: previews at full size
    sizer.observe(1, 1e9)
    assert sizer.scale(800, 600) == MIN_SCALE and sizer.size(8, 8) == (1, 1)


def test11_parse_request_defaults(viewer: Viewer) -> None:
    request = parse_request(frame_request(viewer, params={"method": "sampling"}), viewer.app.controls)
    assert request.params == {"degree": 3, "method": "sampling", "rootfinder": "lr81", "composition": "sb2",
                              "sampling_step": 0.5, "backend": "cpu", "lod": None, "colour": "shaded"}
    assert (request.camera.width, request.camera.height, request.preview) == (*SIZE, False)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.usefixtures("viewer_libraries")
def test12_cli_view(tmp_path: Path, volume: np.ndarray) -> None:
    path = tmp_path / "bucky.npy"
    np.save(path, volume)
    command = [sys.executable, "-m", "waveiso", "view", str(path), "--port", "0", "--no-browser"]
    server = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = server.stdout.readline()
        assert line.startswith("waveiso view: bucky.npy at http://127.0.0.1:") and "(Ctrl+C to stop)" in line, line
        url = line.split(" at ")[1].split()[0]
        config = json.loads(get(url + "api/config"))
        assert config["iso"] == pytest.approx(suggested_isovalues(volume)[0])  # Otsu, as waveiso info
        # The port is taken now: a second viewer on it fails at once, in one line, exit status 1.
        port = url.rstrip("/").rsplit(":", 1)[1]
        taken = subprocess.run([*command[:-3], "--port", port, "--no-browser"], capture_output=True, text=True,
                               timeout=60)
        assert taken.returncode == 1 and taken.stdout == ""
        assert taken.stderr == f"waveiso: error: port {port} on 127.0.0.1 is already in use (choose another with " \
                               f"--port, or --port 0 for any free one)\n"
        server.send_signal(2)  # Ctrl+C: a clean stop
        assert server.wait(timeout=30) == 0
        assert server.stderr.read() == ""
    finally:
        if server.poll() is None:
            server.kill()
            server.wait()


@pytest.mark.usefixtures("viewer_libraries")
def test13_cli_view_errors(tmp_path: Path) -> None:
    missing = subprocess.run([sys.executable, "-m", "waveiso", "view", str(tmp_path / "none.npy"), "--port",
                              str(free_port()), "--no-browser"], capture_output=True, text=True, timeout=60)
    assert missing.returncode == 1 and missing.stderr.startswith("waveiso: error: ")
    assert missing.stderr.count("\n") == 1 and "none.npy" in missing.stderr
    bad_port = subprocess.run([sys.executable, "-m", "waveiso", "view", "x.npy", "--port", "http"],
                              capture_output=True, text=True, timeout=60)
    assert bad_port.returncode == 2 and "expected a port number 0..65535, got 'http'" in bad_port.stderr


@pytest.mark.usefixtures("viewer_libraries")
def test14_failed_renders_are_reported_and_the_session_goes_on(volume: np.ndarray,
                                                               capfd: pytest.CaptureFixture) -> None:
    class Failing(waveiso.Renderer):
        def render(self, camera, iso, *args, **kwargs):
            if iso == 0.5:
                raise ValueError("sampling_step: too small for this volume")
            if iso == 0.6:
                raise RuntimeError("a bug")
            return super().render(camera, iso, *args, **kwargs)

    with Viewer(Failing(waveiso.Volume(volume)), iso=BUCKYBALL_ISO) as v:
        replies = asyncio.run(exchange(v, [frame_request(v, 1, iso=0.5)], 1))
        replies += asyncio.run(exchange(v, [frame_request(v, 2, iso=0.6)], 1))
        replies += asyncio.run(exchange(v, [frame_request(v, 3)], 1))
    assert replies[0] == {"type": "error", "seq": 1, "message": "sampling_step: too small for this volume"}
    assert replies[1] == {"type": "error", "seq": 2, "message": "a bug"}
    assert replies[2][0]["seq"] == 3
    err = capfd.readouterr().err
    assert "RuntimeError: a bug" in err and "ValueError" not in err  # a traceback for the bug only


def test15_loopback_server_answers_loopback_names_only(viewer: Viewer) -> None:
    """A page whose own name resolves to 127.0.0.1 (DNS rebinding) sends Host: its name; refused."""
    for host, status in ((f"evil.example:{viewer.port}", 403), (f"localhost:{viewer.port}", 200),
                         (f"127.0.0.1:{viewer.port}", 200), (f"[::1]:{viewer.port}", 200)):
        request = urllib.request.Request(viewer.url + "api/config", headers={"Host": host})
        try:
            with urllib.request.urlopen(request, timeout=30) as response:
                code = response.status
        except urllib.error.HTTPError as e:
            code = e.code
        assert code == status, host


def test16_lod_starts_off_and_is_offered_only_with_wavelet_levels(viewer: Viewer, volume: np.ndarray) -> None:
    lod = {c["name"]: c for c in viewer.app.controls}["lod"]
    assert lod["value"] is None and lod["optional"] is True and lod["start"] == 0.0
    # Plain frames by default (no hierarchy is built); null switches lod off, a number on.
    plain, off, on = (asyncio.run(exchange(viewer, [frame_request(viewer, params=params)], 1))[0][0]
                      for params in ({}, {"lod": None}, {"lod": 0.0}))
    assert plain["params"]["lod"] is None and plain["stats"]["lod"] is None and "hierarchy_built" not in plain["stats"]
    assert off["stats"]["lod"] is None and on["stats"]["lod"] == 0.0 and on["stats"]["hits"] == plain["stats"]["hits"]
    # No levels (levels=0, or a volume of 12 or fewer samples per side): no LOD control, and frames.
    g = np.linspace(-1, 1, 9)
    z, y, x = np.meshgrid(g, g, g, indexing="ij")
    for source in (waveiso.Renderer(waveiso.Volume(volume), levels=0), np.sqrt(x**2 + y**2 + z**2).astype(np.float32)):
        with Viewer(source, iso=0.6 if isinstance(source, np.ndarray) else BUCKYBALL_ISO) as v:
            assert v.renderer.levels == 0
            assert not {"lod", "colour"} & {c["name"] for c in v.app.controls}
            request = frame_request(v, iso=v.app.iso)
            (header, _), = asyncio.run(exchange(v, [request], 1))
            assert header["type"] == "frame" and header["stats"]["hits"] > 0
            (error,) = asyncio.run(exchange(v, [{**request, "params": {"lod": 0.1}}], 1))
            assert "params: unknown parameter 'lod'" in error["message"]
            body = json.dumps(request).encode()
            post = urllib.request.Request(v.url + "api/screenshot", data=body,
                                          headers={"Content-Type": "application/json"})
            with urllib.request.urlopen(post, timeout=60) as response:
                assert response.status == 200


@pytest.mark.parametrize("arguments, error, fragment", [
    ({"camera": "x"}, TypeError, "camera: expected a waveiso.Camera or None, got str"),
    ({"background": "red"}, ValueError, "background: expected 3 numbers in [0, 1] (r, g, b), got 'red'"),
    ({"background": (1, 2, 3)}, ValueError, "background: expected 3 numbers in [0, 1]"),
    ({"name": 5}, TypeError, "name: expected a string"),
    ({"isovalues": [1, "a"]}, TypeError, "isovalues[1]: expected a number, got 'a'"),
    ({"isovalues": [float("nan")]}, ValueError, "isovalues[0]: expected a finite number, got nan"),
    ({"isovalues": 5}, TypeError, "isovalues: expected a list of numbers, got 5"),
    ({"isovalues": "0.3"}, TypeError, "isovalues: expected a list of numbers, got '0.3'"),
    ({"iso": "0.3"}, TypeError, "iso: expected a number, got '0.3'"),
    ({"iso": 10**400}, ValueError, "iso: expected a finite number, got inf"),
    ({"host": 5}, TypeError, "host: expected a host name or address"),
    ({"degree": 4}, ValueError, "degree"),
])
@pytest.mark.usefixtures("viewer_libraries")
def test17_constructor_checks_its_arguments(volume: np.ndarray, arguments: dict, error: type, fragment: str) -> None:
    # In the constructor, in one line: not on every later request (a 500 or a 400 per frame).
    with pytest.raises(error) as info:
        Viewer(volume, **{"iso": BUCKYBALL_ISO, **arguments})
    assert fragment in str(info.value) and "\n" not in str(info.value), str(info.value)
    with pytest.raises(TypeError, match="volume: expected a numpy array, a waveiso.Volume, a waveiso.VolumeFile or a "
                                        "waveiso.Renderer, got list"):
        Viewer([[[1.0]]])
    with Viewer(volume, iso=np.float32(BUCKYBALL_ISO), isovalues=np.array([0.2, 0.4]),
                background=np.array([1.0, 1.0, 1.0])) as v:
        config = json.loads(get(v.url + "api/config"))
        assert config["isovalues"] == [0.2, 0.4] and config["background"] == [1.0, 1.0, 1.0]
