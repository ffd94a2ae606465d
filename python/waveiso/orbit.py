"""Orbit animations (``waveiso render --orbit N``): N cameras around the target, and the files
the frames go to.

    cameras = orbit_cameras(camera, 36)              # frame k: the eye turned by k * 10 degrees
    target = animation_target(Path("spin.gif"))      # .gif, .mp4 or a PNG pattern frames_%03d.png
    with AnimationWriter(target, len(cameras), fps=25) as out:
        for c in cameras:
            out.append(renderer.render(c, iso).image)  # RGBA; composited over `background`

The orbit turns the eye about the axis through the target along the camera's up vector,
counter-clockwise seen from above (right-handed about up), by 360/N degrees per frame; frame 0 is
the given camera, and the last frame stops one step short of it so the animation loops. Target,
up, field of view and image size stay as they are.

Outputs: GIF (Pillow, looping), MP4 (H.264, yuv420p, through imageio's ffmpeg
writer and the ffmpeg binary of imageio-ffmpeg; yuv420p needs an even width and height), or one
PNG per frame from a printf-style pattern (frames_%03d.png: frames_000.png, frames_001.png, ...;
needs neither imageio nor ffmpeg). GIF and MP4 have no alpha, so frames are composited over the
background colour (default: the demo's dark grey, demo.BACKGROUND); PNG frames stay transparent
unless a background is given.
Every output is written under a temporary name in its folder and renamed into place only once it
is complete (all PNG frames together), so a failed or interrupted run leaves nothing behind.
"""

from __future__ import annotations

import math
import numbers
import os
import re
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from waveiso.demo import BACKGROUND
from waveiso.image import StagedFiles, composite, encode_png
from waveiso.render import Camera

__all__ = ["MAX_FPS", "MAX_ORBIT_FRAMES", "AnimationTarget", "AnimationWriter", "animation_target",
           "check_frame_size", "gif_frame_delay", "orbit_cameras"]

MAX_ORBIT_FRAMES = 3600
MAX_FPS = 240
# A frame number's conversion (%d, %03d), but not one that runs on into a word: in 50%done.png
# the '%' is part of a name.
_PATTERN = re.compile(r"%0?\d*d(?![^\W\d_])")


def gif_frame_delay(fps: float) -> int:
    """The frame delay of a GIF at `fps`, in the hundredths of a second its format counts in: the
    nearest to 1/fps (halves up), at least 2, since browsers play shorter delays at 10 fps, and at
    most 65535, the largest its 16-bit field holds."""
    return min(65535, max(2, math.floor(100.0 / fps + 0.5)))


def orbit_cameras(camera: Camera, frames: int) -> list[Camera]:
    """`frames` cameras whose eyes turn about the line through camera.target along camera.up."""
    if isinstance(frames, (bool, np.bool_)) or not isinstance(frames, numbers.Integral) \
            or not 1 <= frames <= MAX_ORBIT_FRAMES:  # numpy integers too, as Camera's sizes
        raise ValueError(f"frames: expected 1..{MAX_ORBIT_FRAMES} frames, got {frames!r}")
    frames = int(frames)
    target = np.array(camera.target)
    axis = np.array(camera.up) / np.linalg.norm(camera.up)
    offset = np.array(camera.eye) - target
    along = axis * np.dot(offset, axis)
    radial = offset - along
    side = np.cross(axis, radial)  # radial turned by +90 degrees about the axis
    cameras = []
    for k in range(frames):
        angle = 2.0 * math.pi * k / frames
        eye = target + along + math.cos(angle) * radial + math.sin(angle) * side
        cameras.append(replace(camera, eye=tuple(eye)))
    return cameras


@dataclass(frozen=True)
class AnimationTarget:
    """Where an animation goes: kind "gif", "mp4" or "png" (a pattern, one file per frame)."""

    kind: str
    path: Path

    def paths(self, frames: int) -> list[Path]:
        """The files the animation writes."""
        if self.kind != "png":
            return [self.path]
        return [self.path.with_name(self.path.name % k) for k in range(frames)]


def animation_target(path: Path) -> AnimationTarget:
    """The animation output named by `path`; ValueError naming the accepted forms otherwise."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".gif", ".mp4") and "%" not in path.name:
        return AnimationTarget(suffix[1:], path)
    if suffix == ".png" and len(_PATTERN.findall(path.name)) == 1 and path.name.count("%") == 1:
        return AnimationTarget("png", path)
    raise ValueError(f"-o: with --orbit, expected OUT.gif, OUT.mp4 or a PNG pattern such as frames_%03d.png, "
                     f"got {path}")


def check_frame_size(target: AnimationTarget, width: int, height: int) -> None:
    """ValueError where the animation cannot hold frames of this size (MP4: odd sides)."""
    if target.kind == "mp4" and (width % 2 or height % 2):
        raise ValueError(f"--size: MP4 (yuv420p) needs an even width and height, got {width}x{height}")


def _writer_module(kind: str) -> Any:
    """The library that writes `kind` ("gif": PIL.Image, "mp4": imageio), or a ValueError naming the extra."""
    try:
        if kind == "gif":
            from PIL import Image

            return Image
        import imageio.v2

        return imageio.v2
    except ImportError:
        needs = "GIF output needs Pillow" if kind == "gif" else "MP4 output needs imageio"
        raise ValueError(f"{needs} (pip install 'waveiso[animation]'); PNG frames (-o frames_%03d.png) "
                         "do not") from None


class AnimationWriter:
    """Collects or streams the frames of one animation; the output appears on a clean exit only.

    AnimationWriter(target, frames, fps=25, background=None, size=None): frames are composited
    over `background` (3 numbers in [0, 1]); for GIF/MP4 None means demo.BACKGROUND, for PNG
    frames it keeps them transparent. `size` (width, height), when known ahead, is checked at
    once (MP4 needs even sides) instead of at the first frame.
    """

    def __init__(self, target: AnimationTarget, frames: int, fps: float = 25.0,
                 background: tuple[float, float, float] | None = None, size: tuple[int, int] | None = None) -> None:
        if not (math.isfinite(fps) and 0 < fps <= MAX_FPS):
            raise ValueError(f"--fps: expected a frame rate in (0, {MAX_FPS}], got {fps:g}")
        if size is not None:
            check_frame_size(target, *size)
        self.target, self.frames, self.fps = target, frames, float(fps)
        self.background = background if background is not None or target.kind == "png" else BACKGROUND
        self._gif: list[Any] = []  # GIF: the frames in 256 colours (PIL images)
        self._pngs = StagedFiles()  # PNG frames: encoded, each written (under a temporary name) as it comes
        self._temporary: str | None = None
        self._writer: Any = None
        self._count = 0
        self._size: tuple[int, int] | None = None
        if target.kind != "png":
            self._library = _writer_module(target.kind)

    def __enter__(self) -> AnimationWriter:
        return self

    def append(self, rgba: np.ndarray) -> None:
        """Add the next frame (uint8 (H, W, 4), every frame the same size)."""
        height, width = rgba.shape[:2]
        if self._size is None:
            check_frame_size(self.target, width, height)
            self._size = (width, height)
        elif self._size != (width, height):
            raise ValueError(f"animation: frame {self._count} is {width}x{height}, the first was "
                             f"{self._size[0]}x{self._size[1]}")
        image = rgba if self.background is None else composite(rgba, self.background)
        if self.target.kind == "png":
            self._pngs.add(self.target.paths(self.frames)[self._count], encode_png(image))
        elif self.target.kind == "gif":
            # Pillow writes a GIF in one call, so the frames wait; reduced to 256 colours now, as
            # its writer would reduce them then (the file is the same), they hold one byte a pixel
            pil = self._library  # PIL.Image
            self._gif.append(pil.fromarray(image).convert("P", palette=pil.Palette.ADAPTIVE))
        else:
            if self._writer is None:
                self._writer = self._library.get_writer(
                    self._temporary_name(), format="FFMPEG", mode="I", fps=self.fps, codec="libx264",
                    pixelformat="yuv420p", macro_block_size=1, ffmpeg_log_level="error")
            self._writer.append_data(image)
        self._count += 1

    def _temporary_name(self) -> str:
        path = self.target.path
        try:
            fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f".part{path.suffix}", dir=path.parent)
        except OSError as e:  # name the output, not the temporary file
            raise OSError(e.errno, e.strerror, str(path)) from None
        os.close(fd)
        self._temporary = name
        return name

    def _commit(self) -> None:
        if self._count != self.frames:
            raise ValueError(f"animation: expected {self.frames} frames, got {self._count}")
        if self.target.kind == "png":
            self._pngs.commit()
            return
        if self.target.kind == "gif":
            first, *rest = self._gif
            first.save(self._temporary_name(), format="GIF", save_all=True, append_images=rest,
                       duration=10 * gif_frame_delay(self.fps), loop=0)  # Pillow truncates ms to 1/100 s
        else:
            self._writer.close()
            self._writer = None
        umask = os.umask(0)  # mkstemp makes 0600 files; give the output the usual permissions
        os.umask(umask)
        os.chmod(self._temporary, 0o666 & ~umask)
        os.replace(self._temporary, self.target.path)
        self._temporary = None

    def __exit__(self, kind: Any, value: Any, traceback: Any) -> None:
        try:
            if kind is None:
                self._commit()
        finally:
            if self._writer is not None:
                try:
                    self._writer.close()
                except Exception:  # the run already failed; its own error is the one to report
                    pass
            if self._temporary is not None and os.path.exists(self._temporary):
                os.unlink(self._temporary)
            self._pngs.discard()  # the PNG frames not committed
