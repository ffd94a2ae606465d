"""Raw volume files: NAME_XxYxZ_DTYPE.raw, optionally gzipped (.raw.gz).

x changes fastest (C order [z][y][x]) and multi-byte types are little-endian unless
``byte_order="big"`` is given, the layout of the Open SciVis datasets and of DESIGN §1.

Compressed data (here, and in waveiso.formats for NRRD and MetaImage) are decompressed by
``decompress_into``, a chunk at a time into an array of the size the name or header promises
(``check_memory`` first refuses one larger than the memory available): a stream that holds more,
such as a decompression bomb of a few kilobytes that inflates to terabytes, is refused as soon
as it passes that size, so memory never exceeds it.
"""

from __future__ import annotations

import bz2
import math
import re
import zlib
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from waveiso import _memory

__all__ = ["check_memory", "decompress_into", "parse_raw_name", "read_raw"]

_NAME = re.compile(r"_(\d+)x(\d+)x(\d+)_([a-z]+\d+)\.raw(\.gz)?$", re.IGNORECASE)  # any case, like every extension
# Bytes decompressed (and compressed bytes read) at a time.
_CHUNK = 1 << 20


def parse_raw_name(name: str) -> tuple[tuple[int, int, int], str] | None:
    """((nz, ny, nx), dtype) from a file name like NAME_64x64x32_uint8.raw[.gz], else None."""
    match = _NAME.search(name)
    if match is None:
        return None
    nx, ny, nz = (int(g) for g in match.group(1, 2, 3))
    return (nz, ny, nx), match.group(4).lower()


_BYTE_ORDERS = {"little": "<", "big": ">"}


def _dtype(name: str, dtype: str | np.dtype, byte_order: str = "little") -> np.dtype:
    try:
        kind = np.dtype(dtype)
    except TypeError:
        raise ValueError(f"{name}: unknown dtype {str(dtype)!r}") from None
    # A type is named in full: numpy's codes mislead here ('u8' is uint64, 'f16' float128),
    # and the byte order is byte_order's.
    if isinstance(dtype, str) and dtype != kind.name:
        raise ValueError(f"{name}: expected a dtype name such as uint8, int16 or float32, got {dtype!r} "
                         f"(numpy reads it as {kind.name})")
    if kind.kind not in "uif" or kind.itemsize > 8:
        raise ValueError(f"{name}: expected an integer or floating-point dtype, got {kind.name}")
    if byte_order not in _BYTE_ORDERS:
        raise ValueError(f"{name}: expected a byte order of little or big, got {byte_order!r}")
    return kind.newbyteorder(_BYTE_ORDERS[byte_order])


def read_raw(path: str | Path, shape: tuple[int, int, int] | None = None, dtype: str | None = None,
             byte_order: str = "little") -> np.ndarray:
    """Read a raw volume as an array of shape (nz, ny, nx).

    The size (as X x Y x Z) and dtype (uint8, uint16, int16, float32, ...) come from the file name
    unless ``shape`` (nz, ny, nx) and ``dtype`` are given; ``byte_order`` is "little" (the
    default) or "big". The byte count must match exactly
    (ValueError otherwise, also for a corrupt or truncated .gz, and for a size beyond the memory
    available); a .gz is decompressed only as far as that count needs.
    """
    path = Path(path)
    parsed = parse_raw_name(path.name)
    if shape is None or dtype is None:
        if parsed is None:
            raise ValueError(f"{path.name}: expected a name like NAME_64x64x32_uint8.raw[.gz], or pass shape and dtype")
        shape = shape or parsed[0]
        dtype = dtype or parsed[1]
    shape = tuple(int(n) for n in shape)
    if len(shape) != 3 or any(n < 0 for n in shape):
        raise ValueError(f"{path.name}: expected a shape of 3 sizes >= 0 (nz, ny, nx), got {shape}")
    kind = _dtype(path.name, dtype, byte_order)
    expected = math.prod(shape) * kind.itemsize  # Python ints: numpy's int64 wraps for huge names
    promise = f"expected {expected} bytes for shape {shape} {kind.name}"
    if path.suffix.lower() == ".gz":
        check_memory(path.name, expected, promise)
        data = np.empty(expected, np.uint8)
        with open(path, "rb") as f:
            decompress_into(path.name, f, "gzip", data, promise)
    else:
        size = path.stat().st_size
        if size != expected:
            raise ValueError(f"{path.name}: {promise}, got {size}")
        data = np.frombuffer(path.read_bytes(), np.uint8)
        if len(data) != expected:  # the file changed since stat
            raise ValueError(f"{path.name}: {promise}, got {len(data)}")
    return data.view(kind).reshape(shape).astype(kind.newbyteorder("="), copy=False)


def check_memory(name: str, size: int, promise: str) -> None:
    """Refuse to allocate ``size`` bytes beyond the memory available: Linux kills a process that
    fills the memory rather than refuse it the allocation. ``promise`` says what asks for them
    ("expected 64 bytes for shape (4, 4, 4) uint8"), as the message does."""
    available = _memory.available()
    if available is not None and size > available:
        raise ValueError(f"{name}: {promise}, but only {max(available, 0)} bytes of memory are available")


def decompress_into(name: str, fh: BinaryIO, codec: str, out: np.ndarray, promise: str, *, skip: int = 0,
                    trailing: bool = False, limit: int | None = None, format_name: str | None = None) -> None:
    """Fill ``out`` (uint8) with the gzip, bzip2 or zlib stream that starts at fh's position,
    after its first ``skip`` bytes, which are decompressed and dropped: the stream must hold
    exactly ``skip`` + out's size bytes, and one that proves shorter, or longer as soon as it
    does, is refused, naming ``promise`` (what gave out its size, as for check_memory) and what
    was found. A negative skip, -1 - N (NRRD's "byte skip" -1 or -N-1, as teem reads it with
    gzip), puts the data N bytes before the end of the stream, which is then decompressed twice
    (first to find its length), so that memory stays at out's size.

    Concatenated gzip members and bzip2 streams are one stream, as gunzip and bunzip2 read them,
    and zero bytes after a gzip member are padding, as Python's gzip reads them; other bytes
    after a member that start no further one are an error, or with ``trailing`` the end of the
    stream (NRRD: pynrrd and teem ignore them). What follows the end of a zlib stream
    (MetaImage's compression) is ignored, as ITK ignores it; ``limit``: the most compressed
    bytes a zlib stream may take. ``format_name`` ("NRRD"): where a stream that does not
    decompress makes its file "not a readable NRRD file", as waveiso.formats words what the
    format's library raises. An error reading fh is an OSError that names its file."""
    view = memoryview(out).cast("B")
    end = -1 - skip if skip < 0 else 0  # bytes after the data
    wanted = max(skip, 0) + len(view) + end  # for a negative skip: at least that many
    stream = _Decompressed(fh, codec, limit, trailing)
    try:
        if skip < 0:  # a chunk at a time; with gzip (teem's only such skip) deflate's 1032:1 bounds how long
            start = fh.tell()
            total = _drop(stream, None)
            if total < wanted:
                raise ValueError(f"{name}: {promise}, got {total} from its {codec} data")
            skip, wanted = total - len(view) - end, total
            fh.seek(start)
            stream = _Decompressed(fh, codec, limit, trailing)
        if _drop(stream, skip) == skip:
            stream.fill(view)
        # One byte more than the end tells a longer stream (and checks the last gzip checksum).
        more = stream.produced == wanted - end and _drop(stream, end + 1) > end
    except _CorruptData as e:
        damage = f"truncated or corrupt {codec} data after {stream.produced} of {wanted} bytes"
        raise ValueError(f"{name}: not a readable {format_name} file ({damage}: {e}; {promise})" if format_name else
                         f"{name}: {damage} ({e}; {promise})") from None
    except OSError as e:  # reading the file, not decoding its data
        raise OSError(e.errno, e.strerror, getattr(fh, "name", name)) from None
    if more or stream.produced < wanted:
        found = f"more than {wanted}" if more else str(stream.produced)
        raise ValueError(f"{name}: {promise}, got {found} from its {codec} data")


def _drop(stream: _Decompressed, count: int | None) -> int:
    """Decompress up to ``count`` bytes (None: all there are) through a small buffer; how many
    there were."""
    scratch = memoryview(bytearray(_CHUNK if count is None else min(count, _CHUNK)))
    done = 0
    while count is None or done < count:
        n = stream.fill(scratch if count is None else scratch[:count - done])
        if not n:
            break
        done += n
    return done


class _CorruptData(Exception):
    """Compressed data that do not decompress (the decompressor's error, or a stream cut short)."""


# The bytes that start a gzip member and a bzip2 stream.
_MAGIC = {"gzip": b"\x1f\x8b", "bzip2": b"BZh"}


class _Decompressed:
    """The decompressed bytes of the stream at fh's position (decompress_into has the rules),
    never more at a time than asked for. (The standard library's gzip reader raises on bytes
    after a member that are no member; it has no zlib stream reader.) ``produced``: the bytes
    given so far."""

    def __init__(self, fh: BinaryIO, codec: str, limit: int | None, trailing: bool) -> None:
        self._fh, self._codec, self._left, self._trailing = fh, codec, limit, trailing
        self._decompressor = self._new()
        self._input = b""
        self._ended = False
        self.produced = 0

    def fill(self, buffer: memoryview) -> int:
        """Fill as much of ``buffer`` as the stream has; how many bytes that was."""
        done = 0
        while done < len(buffer) and not self._ended:
            if self._decompressor.eof:
                self._ended = not self._next_member()
                continue
            try:
                # Never more than asked for (no bomb), nor than a chunk (its bytes are a copy).
                data = self._decompressor.decompress(self._input, min(len(buffer) - done, _CHUNK))
            except (zlib.error, OSError, EOFError) as e:  # bz2's errors are OSErrors
                raise _CorruptData(str(e)) from None
            self._input = getattr(self._decompressor, "unconsumed_tail", b"")  # bz2 keeps the rest itself
            buffer[done:done + len(data)] = data
            done += len(data)
            self.produced += len(data)
            if not data and not self._decompressor.eof:  # it needs more input
                self._input = self._read()
                if not self._input:
                    raise _CorruptData(f"the compressed data end before the end of the {self._codec} stream")
        return done

    def _new(self) -> Any:
        if self._codec == "bzip2":
            return bz2.BZ2Decompressor()
        return zlib.decompressobj(zlib.MAX_WBITS | 16 if self._codec == "gzip" else zlib.MAX_WBITS)

    def _next_member(self) -> bool:
        """After the end of a member: whether another one follows (then it is being decompressed)."""
        if self._codec == "zlib":
            return False
        magic, rest = _MAGIC[self._codec], self._decompressor.unused_data
        while True:
            if self._codec == "gzip":
                rest = rest.lstrip(b"\0")
            more = b"" if len(rest) >= len(magic) else self._read()
            if not more:
                break
            rest += more
        if rest.startswith(magic):
            self._decompressor, self._input = self._new(), rest
            return True
        if rest and not self._trailing:
            raise _CorruptData(f"bytes that start no {self._codec} member follow its end: {rest[:len(magic)]!r}")
        return False

    def _read(self) -> bytes:
        size = _CHUNK if self._left is None else min(_CHUNK, self._left)
        data = self._fh.read(size)
        if self._left is not None:
            self._left -= len(data)
        return data
