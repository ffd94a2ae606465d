"""Images out of waveiso: PNG encoding and files that are written whole or not at all.

PNG goes through Pillow when it is installed (``pip install waveiso[image]``) and through a small
encoder on the standard library's zlib otherwise, so saving an image never needs more than
numpy. Files are written to a temporary name in the target folder and renamed into place, so an
interrupted or failed write never leaves a partial file behind.
"""

from __future__ import annotations

import io
import os
import struct
import tempfile
import zlib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["StagedFiles", "background_colour", "composite", "encode_png", "write_files"]


def _check_image(rgba: np.ndarray) -> np.ndarray:
    rgba = np.asarray(rgba)
    if rgba.dtype != np.uint8 or rgba.ndim != 3 or rgba.shape[2] not in (3, 4):
        raise ValueError(f"image: expected a uint8 array of shape (H, W, 3) or (H, W, 4), got {rgba.dtype} "
                         f"{rgba.shape}")
    return np.ascontiguousarray(rgba)


def background_colour(background: Any) -> tuple[float, float, float]:
    """background as 3 floats (r, g, b); ValueError naming `background` unless it is 3 numbers
    in [0, 1] (a colour name such as "white" included)."""
    try:
        bg = np.asarray(background, dtype=np.float64)
    except (TypeError, ValueError):
        bg = None
    if bg is None or bg.shape != (3,) or not np.all((bg >= 0) & (bg <= 1)):
        raise ValueError(f"background: expected 3 numbers in [0, 1] (r, g, b), got {background!r}")
    return (float(bg[0]), float(bg[1]), float(bg[2]))


def composite(rgba: np.ndarray, background: Sequence[float]) -> np.ndarray:
    """The RGBA image over an opaque background colour (3 numbers in [0, 1]); (H, W, 3) uint8."""
    rgba = _check_image(rgba)
    bg = np.array(background_colour(background))
    if rgba.shape[2] == 3:
        return rgba
    alpha = rgba[..., 3:4] / 255.0
    out = rgba[..., :3] * alpha + np.round(bg * 255.0) * (1.0 - alpha)
    return np.clip(np.round(out), 0, 255).astype(np.uint8)


def _encode_png_zlib(rgba: np.ndarray) -> bytes:
    height, width, channels = rgba.shape

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    # Every scanline with filter type 0 (none).
    raw = np.concatenate([np.zeros((height, 1), np.uint8), rgba.reshape(height, width * channels)], axis=1)
    header = struct.pack(">IIBBBBB", width, height, 8, 6 if channels == 4 else 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw.tobytes(), 6))
            + chunk(b"IEND", b""))


def encode_png(rgba: np.ndarray) -> bytes:
    """PNG bytes of a uint8 (H, W, 4) RGBA or (H, W, 3) RGB image, row 0 at the top."""
    rgba = _check_image(rgba)
    try:
        from PIL import Image
    except ImportError:
        return _encode_png_zlib(rgba)
    buffer = io.BytesIO()
    Image.fromarray(rgba, "RGBA" if rgba.shape[2] == 4 else "RGB").save(buffer, format="PNG")
    return buffer.getvalue()


class StagedFiles:
    """Files written whole or not at all, several together: add() writes each at once to a
    temporary name in its target folder (so that its bytes need not stay in memory), commit()
    renames them all into place, and leaving the ``with`` block removes whatever was not
    committed (all of it after an error)."""

    def __init__(self) -> None:
        self._staged: list[tuple[str, Path]] = []
        self._umask = os.umask(0)  # mkstemp creates 0600 files; give them the usual permissions instead
        os.umask(self._umask)

    def __enter__(self) -> StagedFiles:
        return self

    def add(self, path: Path, data: bytes) -> None:
        path = Path(path)
        try:
            fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent or ".")
            self._staged.append((name, path))
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.chmod(name, 0o666 & ~self._umask)
        except OSError as e:  # name the file asked for, not its temporary one
            raise OSError(e.errno, e.strerror, str(path)) from None

    def commit(self) -> None:
        while self._staged:
            name, path = self._staged[0]
            try:
                os.replace(name, path)
            except OSError as e:
                raise OSError(e.errno, e.strerror, str(path)) from None
            self._staged.pop(0)

    def discard(self) -> None:
        """Remove the files added and not committed."""
        for name, _path in self._staged:
            if os.path.exists(name):
                os.unlink(name)
        self._staged = []

    def __exit__(self, *_: Any) -> None:
        self.discard()


def write_files(contents: dict[Path, bytes]) -> None:
    """Write every file, each whole or not at all: all go to temporary files in their target
    folders first and are renamed into place only once every one of them is written."""
    with StagedFiles() as staged:
        for path, data in contents.items():
            staged.add(path, data)
        staged.commit()
