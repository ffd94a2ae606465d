"""Orbit animations (waveiso.orbit, ``waveiso render --orbit N``): the cameras against scipy's
rotations, the output names, GIF / MP4 / PNG frames read back, atomic writes (nothing left on
failure), and the command line: frame k is exactly the still render of camera k."""

from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import ball, require_module
from PIL import Image
from scipy.spatial.transform import Rotation

import waveiso
from waveiso.cli import main
from waveiso.image import composite
from waveiso.orbit import AnimationTarget, AnimationWriter, animation_target, gif_frame_delay, orbit_cameras


@pytest.mark.parametrize("up", [(0, 0, 1), (0, 1, 0), (0.3, -0.2, 0.9)])
def test01_cameras_turn_about_up_through_the_target(up: tuple) -> None:
    camera = waveiso.Camera(eye=(40.0, -25.0, 30.0), target=(10.0, 12.0, 9.0), up=up, width=64, height=48)
    frames = 12
    cameras = orbit_cameras(camera, frames)
    assert len(cameras) == frames and cameras[0] == camera
    axis = np.array(up, float) / np.linalg.norm(up)
    offset = np.array(camera.eye) - camera.target
    for k, c in enumerate(cameras):
        expected = Rotation.from_rotvec(axis * 2 * math.pi * k / frames).apply(offset)  # right-handed about up
        np.testing.assert_allclose(np.array(c.eye) - c.target, expected, rtol=0, atol=1e-12)
        assert (c.target, c.up, c.fov_y, c.width, c.height) == (camera.target, camera.up, camera.fov_y, 64, 48)


def test02_camera_count_is_checked() -> None:
    camera = waveiso.Camera(eye=(1, 0, 0), target=(0, 0, 0))
    for bad in (0, -1, 3601, 2.5, True, np.int64(0), np.bool_(True), "3"):
        with pytest.raises(ValueError, match="frames: expected 1..3600"):
            orbit_cameras(camera, bad)
    # numpy integers count as Camera's sizes do
    assert orbit_cameras(camera, np.int64(3)) == orbit_cameras(camera, 3)
    assert len(orbit_cameras(camera, np.uint16(2))) == 2


def test03_output_names() -> None:
    assert animation_target(Path("a/spin.GIF")) == AnimationTarget("gif", Path("a/spin.GIF"))
    assert animation_target(Path("spin.mp4")).kind == "mp4"
    frames = animation_target(Path("out/f_%03d.png"))
    assert frames.paths(3) == [Path("out/f_000.png"), Path("out/f_001.png"), Path("out/f_002.png")]
    assert animation_target(Path("f%d.png")).paths(11)[10] == Path("f10.png")
    for bad in ("x.png", "x_%03d_%d.png", "x_%s.png", "x_%03d.gif", "x.avi", "x_%%03d.png"):
        with pytest.raises(ValueError, match="expected OUT.gif, OUT.mp4 or a PNG pattern"):
            animation_target(Path(bad))


def frames_rgba(n: int = 4, size: tuple[int, int] = (48, 32)) -> list[np.ndarray]:
    """Smooth, distinct RGBA frames, half transparent."""
    w, h = size
    y, x = np.mgrid[0:h, 0:w]
    out = []
    for k in range(n):
        rgba = np.zeros((h, w, 4), np.uint8)
        rgba[..., 0] = (x * 255 // (w - 1) + 40 * k) % 256
        rgba[..., 1] = y * 255 // (h - 1)
        rgba[..., 2] = 40 * k
        rgba[..., 3] = np.where(x < w // 2, 255, 0)
        out.append(rgba)
    return out


def test04_png_frames_exact_and_transparent(tmp_path: Path) -> None:
    images = frames_rgba()
    with AnimationWriter(animation_target(tmp_path / "f_%02d.png"), len(images)) as out:
        for k, rgba in enumerate(images):
            out.append(rgba)
            # each frame goes to disk as it comes (not held in memory), under a temporary name
            staged = sorted(p.name for p in tmp_path.iterdir())
            assert len(staged) == k + 1 and all(n.startswith(".f_") and n.endswith(".part") for n in staged), staged
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f_00.png", "f_01.png", "f_02.png", "f_03.png"]
    for k, rgba in enumerate(images):
        np.testing.assert_array_equal(np.asarray(Image.open(tmp_path / f"f_{k:02d}.png")), rgba)


@pytest.mark.parametrize("kind", ["gif", "mp4"])
def test05_gif_and_mp4_read_back(tmp_path: Path, kind: str) -> None:
    iio = require_module("imageio.v3", "imageio")
    if kind == "mp4":
        require_module("imageio_ffmpeg", "imageio-ffmpeg")
    images = frames_rgba(6, (64, 48))
    background = (0.2, 0.4, 0.6)
    path = tmp_path / f"spin.{kind}"
    with AnimationWriter(animation_target(path), len(images), fps=10, background=background) as out:
        for rgba in images:
            out.append(rgba)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary file left
    read = iio.imread(path, plugin="pillow" if kind == "gif" else "FFMPEG", index=None)
    read = read[..., :3] if read.shape[-1] == 4 else read
    assert read.shape == (6, 48, 64, 3)
    # GIF quantises each frame to a 256-colour palette, H.264 (yuv420p) subsamples chroma: both
    # are lossy; the mean error per channel stays well below the frames' differences (40+ levels).
    for k, rgba in enumerate(images):
        error = np.abs(read[k].astype(int) - composite(rgba, background)).mean()
        assert error < (4 if kind == "gif" else 8), (kind, k, error)


def test05a_gif_frame_delays(tmp_path: Path, raw_file: Path, capsys: pytest.CaptureFixture) -> None:
    """A GIF counts its frame delay in hundredths of a second: the nearest to 1/fps, at least 2
    (browsers play shorter ones at 10 fps); the CLI says so where the rate played differs."""
    from PIL import Image

    fps = (10, 12, 15, 7, 8, 25, 30, 60, 240, 0.5, 0.001)
    assert [gif_frame_delay(f) for f in fps] == [10, 8, 7, 14, 13, 4, 3, 2, 2, 200, 65535]
    for fps in (25, 12, 60, 0.001):
        path = tmp_path / f"spin{fps}.gif"
        images = frames_rgba(3, (16, 12))  # distinct: Pillow merges equal frames, adding their delays
        with AnimationWriter(animation_target(path), len(images), fps=fps) as out:
            for rgba in images:
                out.append(rgba)
        with Image.open(path) as gif:
            assert gif.n_frames == 3 and gif.info["duration"] == 10 * gif_frame_delay(fps)
    for fps, warned in ((25, None), (12, "--fps 12: a GIF's frame delay is a whole hundredth of a second (and at "
                                         "least 2 of them, as browsers play it), so it plays at 12.5 fps")):
        assert main(["render", str(raw_file), "--iso", "40", "--size", "16x12", "--orbit", "2", "--fps", str(fps),
                     "-o", str(tmp_path / "cli.gif")]) == 0
        err = capsys.readouterr().err
        assert (warned in err) if warned else "GIF" not in err, err


def test05b_a_missing_writer_names_the_extra(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """GIF needs Pillow, MP4 imageio: without it, one ValueError naming the extra, before any
    frame is rendered; PNG frames need neither."""
    for module, name, needs in (("PIL", "spin.gif", "GIF output needs Pillow"),
                                ("imageio", "spin.mp4", "MP4 output needs imageio")):
        with monkeypatch.context() as patch:
            patch.setitem(sys.modules, module, None)  # `import module` raises ImportError
            with pytest.raises(ValueError, match=re.escape(f"{needs} (pip install 'waveiso[animation]')")):
                AnimationWriter(animation_target(tmp_path / name), 2)
            with AnimationWriter(animation_target(tmp_path / "f_%d.png"), 1) as out:
                out.append(frames_rgba(1)[0])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f_0.png"]


def test06_failures_leave_nothing(tmp_path: Path) -> None:
    images = frames_rgba(3)
    for name in ("spin.gif", "f_%d.png"):
        with pytest.raises(RuntimeError, match="render failed"):
            with AnimationWriter(animation_target(tmp_path / name), 3) as out:
                out.append(images[0])
                raise RuntimeError("render failed")
        with pytest.raises(ValueError, match="expected 3 frames, got 2"):
            with AnimationWriter(animation_target(tmp_path / name), 3) as out:
                out.append(images[0])
                out.append(images[1])
    with pytest.raises(ValueError, match="frame 1 is 20x10, the first was 48x32"):
        with AnimationWriter(animation_target(tmp_path / "x.gif"), 2) as out:
            out.append(images[0])
            out.append(np.zeros((10, 20, 4), np.uint8))
    with pytest.raises(ValueError, match="MP4 .* needs an even width and height, got 63x48"):
        AnimationWriter(animation_target(tmp_path / "x.mp4"), 2, size=(63, 48))
    with pytest.raises(ValueError, match=r"--fps: expected a frame rate in \(0, 240\]"):
        AnimationWriter(animation_target(tmp_path / "x.gif"), 2, fps=0)
    assert list(tmp_path.iterdir()) == []


def test07_cli_frames_are_the_still_renders(tmp_path: Path, raw_file: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "out"
    out.mkdir()
    size, frames = "40x30", 4
    assert main(["render", str(raw_file), "--iso", "40", "--size", size, "--orbit", str(frames), "-o",
                 str(out / "f_%03d.png"), "--stats", str(out / "s.json"), "--depth", str(out / "d.npy"), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads((out / "s.json").read_text())
    assert printed["orbit"] == {"frames": frames, "fps": 25.0, "kind": "png"} and len(printed["frames"]) == frames
    depth = np.load(out / "d.npy")
    assert depth.shape == (frames, 30, 40) and depth.dtype == np.float32
    # Each frame must be the still render of its orbit camera: same pixels, same depth.
    volume = waveiso.Volume(ball())
    still = waveiso.Camera(**{k: tuple(v) if isinstance(v, list) else v for k, v in printed["camera"].items()})
    renderer = waveiso.Renderer(volume)
    for k, camera in enumerate(orbit_cameras(still, frames)):
        frame = renderer.render(camera, iso=40.0)
        np.testing.assert_array_equal(np.asarray(Image.open(out / f"f_{k:03d}.png")), frame.image)
        np.testing.assert_array_equal(depth[k], frame.depth)
        assert printed["frames"][k]["hits"] == int(frame.mask.sum()) > 0
    # The orbit moves the view: the frames are not all the same.
    assert any(not np.array_equal(depth[0], depth[k]) for k in range(1, frames))
    # Without --json, the summary: the frames, then the volume and the time besides them.
    assert main(["render", str(raw_file), "--iso", "40", "--size", size, "--orbit", "1", "-o",
                 str(out / "one.gif")]) == 0
    summary, setup = capsys.readouterr().out.splitlines()
    assert summary.startswith("rendered 1 frame of 40x30 in ") and setup.startswith("  volume ") and \
        setup.endswith(" s in all"), (summary, setup)


def test08_cli_animation_errors(tmp_path: Path, raw_file: Path, capsys: pytest.CaptureFixture) -> None:
    cases = [  # bad arguments exit with 2, a folder that cannot be made with 1
        (["--orbit", "3", "-o", str(tmp_path / "x.png")], "expected OUT.gif, OUT.mp4 or a PNG pattern", 2),
        (["--orbit", "3", "--size", "41x30", "-o", str(tmp_path / "x.mp4")], "needs an even width and height", 2),
        (["-o", str(tmp_path / "x.gif")], "-o: x.gif names an animation (GIF): add --orbit N to render N frames", 2),
        (["-o", str(tmp_path / "f_%03d.png")], "-o: f_%03d.png names a frame pattern: add --orbit N", 2),
        (["--orbit", "3", "-o", str(raw_file / "f_%d.png")], "is a file", 1),
    ]
    for extra, fragment, code in cases:
        assert main(["render", str(raw_file), "--iso", "40", *extra]) == code, extra
        err = capsys.readouterr().err
        assert err.startswith("waveiso: error: ") and fragment in err and err.count("\n") == 1, err
    with pytest.raises(SystemExit) as exit_status:  # argparse checks the frame rate
        main(["render", str(raw_file), "--iso", "40", "--orbit", "3", "--fps", "0", "-o", str(tmp_path / "x.gif")])
    err = capsys.readouterr().err
    assert exit_status.value.code == 2 and "--fps: expected a frame rate in (0, 240], got 0" in err
    # A frame name that is the input: refused before anything is written.
    source = tmp_path / "f_001.png"
    source.write_bytes(ball().tobytes())
    before = source.read_bytes()
    assert main(["render", str(source), "--dims", "28", "24", "20", "--dtype", "uint8", "--iso", "40",
                 "--orbit", "3", "-o", str(tmp_path / "f_%03d.png")]) == 1
    assert "refusing to overwrite the input file" in capsys.readouterr().err
    assert source.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ball_28x24x20_uint8.raw", "f_001.png"]
