"""Volume files: ``waveiso.read_file`` (samples, spacing and origin) and ``waveiso.load`` (a Volume).

    volume = waveiso.load("head.nrrd")                        # spacing/origin from the header
    volume = waveiso.load("scan.bin", dims=(256, 256, 128), dtype="uint16", byte_order="big")
    info = waveiso.read_file("brain.nii.gz")                  # VolumeFile: array, spacing, origin
    volume = waveiso.load("cells.h5", dataset="images/raw")   # one dataset of several

The loader is chosen by the file's extension (case-insensitive):

    .raw, .raw.gz   raw samples, x fastest: size and type from a name like
                    NAME_256x256x128_uint16.raw[.gz] or from dims/dtype; little-endian unless
                    byte_order="big". Any other extension is read as raw when dims and dtype
                    are both given (that is how an anonymous .bin or .dat file is read).
    .nrrd, .nhdr    NRRD, attached or detached header (pynrrd)
    .nii, .nii.gz   NIfTI-1/2 (nibabel)
    .tif, .tiff     a multi-page TIFF, one page per z slice (also where each page is a series of
                    its own, but for OME images); spacing from OME-XML physical sizes or ImageJ
                    metadata; colour, and channels or time points beside z, are refused (tifffile)
    a folder        a stack of single-page .tif/.tiff slices, in natural name order
                    (slice_2 before slice_10) (tifffile); a Zarr store if it is one (below)
    .npy            one numpy array of shape (nz, ny, nx)
    .npz            the array named "volume", or the only array; optional arrays "spacing"
                    and "origin" of 3 numbers (x, y, z) act as its header
    .mha, .mhd      MetaImage, one file or a header and its data file (metaimageio)
    .vti            VTK XML image data (vtk, an optional dependency; see below)
    .zarr           a Zarr store, format 2 or 3 (a folder; zarr 3): an array, an OME-Zarr
                    image (NGFF v0.4/v0.5: its full resolution, placed by the axes, scale and
                    translation of its metadata), or a group with one 3-D array
    .h5, .hdf5,     HDF5: the only 3-D dataset; its attributes "spacing" and "origin" (x, y, z),
    .he5            or "element_size_um" (z, y, x), give its geometry (h5py)
    a folder        a DICOM series (CT, MR, ...): the slices in it, ordered and placed by their
                    headers, in modality units (Hounsfield for CT) (pydicom)
    .dcm, .dicom    one multi-frame DICOM image (enhanced CT/MR) (pydicom)

A folder is a Zarr store where its name ends in .zarr or it holds zarr.json, .zgroup or
.zarray; else a TIFF stack where it holds .tif/.tiff files; else a DICOM series where it holds
DICOM files; one that holds both TIFF and DICOM files is refused as ambiguous. Zarr and HDF5
files may hold many arrays: ``dataset=`` (``--dataset``) names the one to read, as a path inside
the file ("images/raw"; a group so named: its only 3-D array, or its OME-Zarr image);
waveiso.zarr_hdf5 has the rules. A DICOM folder may hold several series: ``dataset=`` names one
by its SeriesNumber or SeriesInstanceUID; waveiso.dicom has the rules. Units are not converted:
an OME-Zarr spacing is in the file's units, element_size_um's in micrometres.

Library choices. pynrrd, nibabel and tifffile are the reference Python readers of their formats.
For MetaImage the full implementations are ITK and SimpleITK (tens of MB each); metaimageio is a
small, maintained, MIT-licensed reader of the documented MetaIO header that needs only numpy, so
it is the one used (extra ``formats``). For VTK's .vti files (XML with inline/appended, base64
or raw, optionally compressed blocks) the only complete reader is VTK itself (a ~100 MB wheel),
and the light alternatives are young or pull in h5py and more; rather than hand-parse that
format, .vti files are read through ``vtk`` when it is installed (extra ``vti``), and otherwise
the error says to install it. Zarr stores are read by zarr, the reference implementation
(version 3 reads both store formats; an older zarr is refused), and
HDF5 files by h5py, the NumPy binding of the HDF5 library, and DICOM by pydicom, the reference
Python implementation of the standard. Every library is imported only when
a file of its kind is read. pynrrd and metaimageio decompress a whole stream before they compare
its size with the header's (a decompression bomb of kilobytes fills the memory), and metaimageio
refuses compressed data without CompressedDataSize, which ITK reads (the stream is then the rest
of the data file): so waveiso decompresses NRRD's gzip and bzip2 data and MetaImage's zlib data
itself, with the standard library, no further than the header's sizes (waveiso.raw.decompress_into,
as for .raw.gz), after checking that they fit in the memory available. A NRRD "byte skip" then
counts decompressed bytes, as in teem: with gzip, -1 puts the data at the end of the decompressed
stream and -N-1 N bytes before it; with bzip2 a negative skip reads as 0. Bytes after a NRRD's
last gzip member or bzip2 stream that start no further one end its data, as in pynrrd and teem.
MetaImage geometry (ElementSpacing, Offset, TransformMatrix and their synonyms) is read from the
header, and a multi-channel image is refused from it, before any data.

Conventions (DESIGN §1): arrays are (nz, ny, nx), x fastest; ``dims``, ``spacing`` and
``origin`` are (x, y, z). Spacing and origin come from the file's header (1 and 0 where it has
none); ``spacing=``/``origin=`` given explicitly replace them.

Header geometry. NIfTI (the affine) and NRRD ("space directions", "space origin") may place
the grid anywhere in a world frame; waveiso's grids are axis-aligned with positive spacings.
Rule: where the index-to-world matrix is diagonal, the spacing is the absolute value of its
diagonal and the origin its translation; an axis with a negative entry is flipped (the array is
reversed along it and the origin moved to what was the last sample), so every sample keeps its
world position exactly. Otherwise (a rotated, sheared or axis-permuted grid) the spacing is the
length of each axis's direction vector (for a NIfTI qform: pixdim, which it scales by), the
origin the translation, and the rotation is dropped, with a FormatWarning saying so. The same
applies to a MetaImage TransformMatrix, a .vti Direction and DICOM's slice orientation and
positions.

Sample types. waveiso.Volume takes uint8, uint16, int16, float32 and float64. Files of every
format may hold other numeric types; these are converted exactly where possible: int8 to int16,
float16 to float32, int32, uint32, int64 and uint64 to float64 (integers beyond 2^53 are rounded
there, with a FormatWarning), and bool to uint8 (``VolumeFile.stored_dtype`` keeps the type in
the file). Raw files name one of these types (RAW_DTYPES); bool is not among them (use uint8).
waveiso computes in float32 (render.py, "float32 arithmetic"): VolumeFile.volume() refuses
float64 samples that float32 cannot hold at all (beyond its range, or all rounding to one value).

Errors are ValueErrors whose message is one line that starts with the file name and says what
was expected and what was found: an unknown extension, a missing library (and the package to
install), a header that promises more data than the file holds, compressed data that decompress
to more or fewer bytes than it promises, absurd sizes or sizes beyond the memory available, a
corrupt file. A file that cannot be read (no permission, a disk error) is the OSError that says
so, naming the file.
"""

from __future__ import annotations

import contextlib
import logging
import math
import operator
import os
import re
import shlex
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, NamedTuple, Sequence

import numpy as np

from waveiso.dicom import dicom_files, is_dicom_file, read_dicom
from waveiso.zarr_hdf5 import hdf5_files, read_hdf5, read_zarr
from waveiso.raw import check_memory, decompress_into, parse_raw_name, read_raw

__all__ = ["EXTENSIONS", "RAW_DTYPES", "VOLUME_DTYPES", "FormatWarning", "VolumeFile", "load", "read_file",
           "source_files"]

# The sample types waveiso.Volume takes.
VOLUME_DTYPES = ("uint8", "uint16", "int16", "float32", "float64")
# The other types of files, and the type of VOLUME_DTYPES each is converted to: the narrowest
# that holds every value exactly (64-bit integers: up to 2^53).
_CONVERSIONS = {"int8": "int16", "float16": "float32", "int32": "float64", "uint32": "float64",
                "int64": "float64", "uint64": "float64"}
# The sample types a raw file may name (bool has no defined byte layout: use uint8).
RAW_DTYPES = VOLUME_DTYPES + tuple(_CONVERSIONS)

# Extension -> format name, longest first so that ".nii.gz" wins over ".gz".
_FORMATS = (
    (".raw.gz", "raw"), (".raw", "raw"),
    (".nrrd", "nrrd"), (".nhdr", "nrrd"),
    (".nii.gz", "nifti"), (".nii", "nifti"),
    (".tiff", "tiff"), (".tif", "tiff"),
    (".npy", "npy"), (".npz", "npz"),
    (".mha", "metaimage"), (".mhd", "metaimage"),
    (".vti", "vti"),
    (".zarr", "zarr"),
    (".hdf5", "hdf5"), (".h5", "hdf5"), (".he5", "hdf5"),
    (".dcm", "dicom"), (".dicom", "dicom"),
)
EXTENSIONS: tuple[str, ...] = tuple(ext for ext, _ in _FORMATS)
_SUPPORTED = (".raw[.gz], .nrrd/.nhdr, .nii[.gz], .tif/.tiff or a folder of them, .npy, .npz, .mha/.mhd, .vti, "
              ".zarr, .h5/.hdf5/.he5, a folder of DICOM slices, .dcm/.dicom (multi-frame)")
_LABELS = {"raw": "raw", "nrrd": "NRRD", "nifti": "NIfTI", "tiff": "TIFF", "tiff-folder": "TIFF folder",
           "npy": ".npy", "npz": ".npz", "metaimage": "MetaImage", "vti": "VTK image data", "zarr": "Zarr",
           "hdf5": "HDF5", "dicom": "DICOM", "dicom-folder": "DICOM folder"}
# The formats whose files hold several arrays (or series), one of which dataset= names.
_DATASET_FORMATS = ("zarr", "hdf5", "dicom-folder")
# The files that mark a folder as a Zarr store (format 3; format 2 group and array).
_ZARR_METADATA = ("zarr.json", ".zgroup", ".zarray")
# The package that provides each library; the extra that installs it (pyproject.toml).
_PACKAGES = {"nrrd": "pynrrd", "nibabel": "nibabel", "tifffile": "tifffile", "metaimageio": "metaimageio",
             "vtkmodules": "vtk", "zarr": "zarr", "h5py": "h5py",
             "pydicom": "pydicom"}
_EXTRAS = {"vtkmodules": "vti"}
# Deflate never expands more than 1032:1; a compressed header promising more is lying.
_DEFLATE_MAX_RATIO = 1032


class FormatWarning(UserWarning):
    """A file's header or samples say something waveiso cannot represent exactly (e.g. a rotated
    grid, int64 samples beyond 2^53, float64 samples finer than float32 resolves)."""


@dataclass(frozen=True)
class VolumeFile:
    """A volume as read from a file: ``array`` of shape (nz, ny, nx) in native byte order,
    ``spacing`` and ``origin`` as (x, y, z), the ``format`` that read it and the sample type
    in the file (``stored_dtype``; ``array.dtype`` differs where it was converted). In a file of
    several arrays or series (Zarr, HDF5, a DICOM folder) ``dataset`` is the one read, as
    ``dataset=`` names it (its path in the file, or its SeriesInstanceUID); ``description`` says
    what a DICOM series or multi-frame image is (modality, series, slices, transfer syntax)."""

    path: Path
    format: str
    array: np.ndarray
    spacing: tuple[float, float, float]
    origin: tuple[float, float, float]
    stored_dtype: str
    notes: tuple[str, ...] = field(default=())
    dataset: str | None = None
    description: str = ""

    @property
    def dims(self) -> tuple[int, int, int]:
        """Samples along (x, y, z)."""
        nz, ny, nx = self.array.shape
        return nx, ny, nz

    def volume(self) -> Any:
        """The waveiso.Volume of these samples, spacing and origin. ValueError, starting with the
        file name, for whatever a Volume refuses (NaN or Inf samples, an axis of one sample)."""
        from waveiso.render import Volume

        try:
            return Volume(self.array, spacing=self.spacing, origin=self.origin)
        except ValueError as e:
            raise ValueError(f"{self.path.name}: {e}") from None


def load(path: str | Path, *, dims: Sequence[int] | None = None, dtype: str | None = None,
         byte_order: str | None = None, spacing: Sequence[float] | None = None,
         origin: Sequence[float] | None = None, dataset: str | None = None) -> Any:
    """Read a volume file (see the module docstring for the formats) as a waveiso.Volume.

    Args:
        path: the file (or a folder of TIFF slices or of DICOM files, or a Zarr store).
        dims: (nx, ny, nz) samples along x, y, z, for raw files whose name does not say them.
        dtype: sample type of a raw file (one of RAW_DTYPES: uint8, uint16, int16, float32,
            float64, or int8, float16, int32, uint32, int64, uint64, which are converted).
        byte_order: "little" (default) or "big", for raw files.
        spacing: (sx, sy, sz), replaces the header's spacing.
        origin: (ox, oy, oz), replaces the header's origin.
        dataset: the array to read from a Zarr store or HDF5 file, a path inside it such as
            "images/raw" (default: its only 3-D array, or its OME-Zarr image's full resolution);
            the series of a DICOM folder, its SeriesInstanceUID or SeriesNumber (default: its
            only series).

    ValueError (one line, starting with the file name) for unreadable, truncated or
    inconsistent files and unknown extensions.
    """
    return read_file(path, dims=dims, dtype=dtype, byte_order=byte_order, spacing=spacing, origin=origin,
                     dataset=dataset).volume()


def read_file(path: str | Path, *, dims: Sequence[int] | None = None, dtype: str | None = None,
              byte_order: str | None = None, spacing: Sequence[float] | None = None,
              origin: Sequence[float] | None = None, dataset: str | None = None) -> VolumeFile:
    """Like ``load`` but returns the samples, spacing and origin as a VolumeFile (no Volume is
    built, so non-finite samples are kept; ``waveiso info`` reads files this way)."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path: expected a file name (str or pathlib.Path), got {type(path).__name__}")
    path = _named(Path(path))
    if not path.exists():
        raise ValueError(f"{path}: no such file")
    kind = _format_of(path, dims, dtype)
    if kind != "raw" and (dims is not None or dtype is not None or byte_order is not None):
        given = " and ".join(option for option, value in (("dims= (--dims)", dims), ("dtype= (--dtype)", dtype),
                                                          ("byte_order= (--byte-order)", byte_order))
                             if value is not None)
        raise ValueError(f"{path.name}: {given} are for raw files; a {_LABELS[kind]} file knows its shape and dtype"
                         if " and " in given else
                         f"{path.name}: {given} is for raw files; a {_LABELS[kind]} file knows its shape and dtype")
    if dataset is not None:
        if kind not in _DATASET_FORMATS:
            raise ValueError(f"{path.name}: dataset= (--dataset) is for Zarr stores, HDF5 files and DICOM folders, "
                             f"which hold several arrays or series; a {_LABELS[kind]} file is read as one volume")
        if not isinstance(dataset, str):
            raise ValueError(f"{path.name}: expected the dataset as a path inside the file like 'images/raw', got "
                             f"{dataset!r}")
        dataset = dataset.strip("/") or None  # "/": the root, as in HDF5
    if kind not in ("tiff-folder", "zarr", "dicom-folder") and not path.is_file():
        raise ValueError(f"{path}: not a regular file")
    reader = _READERS[kind]
    if kind == "raw":
        result = reader(path, dims, dtype, byte_order)
    elif kind in _DATASET_FORMATS:
        result = reader(path, dataset)
    else:
        result = reader(path)
    read = _Read(*result)
    array, conversion_notes = _check_array(path.name, read.array)
    notes = [*read.notes, *conversion_notes]
    stored = np.dtype(getattr(read.array, "dtype", array.dtype)).name
    final_spacing = _vec3(path.name, "spacing", spacing if spacing is not None else read.spacing,
                          positive=True, from_header=spacing is None)
    final_origin = _vec3(path.name, "origin", origin if origin is not None else read.origin,
                         positive=False, from_header=origin is None)
    for note in notes:
        warnings.warn(f"{path.name}: {note}", FormatWarning, stacklevel=2)
    return VolumeFile(path=path, format=kind, array=array, spacing=final_spacing, origin=final_origin,
                      stored_dtype=stored, notes=tuple(notes), dataset=read.dataset, description=read.description)


def source_files(path: str | Path) -> list[Path]:
    """The files whose bytes read_file(path) reads: the file itself, the data file(s) of a detached
    NRRD or MetaImage header, every slice of a TIFF folder and every DICOM file of a DICOM folder, a
    Zarr store's folder as a whole, the files an HDF5 file's links and datasets point to (so that no
    output replaces one of them, or lands in the store). Headers that cannot be parsed give [path]
    (read_file reports what is wrong)."""
    path = _named(Path(path))
    if path.is_dir():
        return _folder_contents(path)[1]
    name = path.name.lower()
    try:
        if name.endswith(".nhdr") or name.endswith(".nrrd"):
            import nrrd

            data = _nrrd_data_path(path, nrrd.read_header(str(path)))
            return [path] if data is None else [path, data]
        if name.endswith(".mhd") or name.endswith(".mha"):
            return [path, *(f for f in _metaimage_header(path).files if f != path)]
        if name.endswith((".h5", ".hdf5", ".he5")):
            import h5py

            return hdf5_files(h5py, path)
    except Exception:  # a header that does not parse: read_file names the problem
        return [path]
    return [path]


# ---- dispatch and checks ------------------------------------------------------------------------

def _named(path: Path) -> Path:
    """`path`, made absolute where it has no name of its own (".", ".."), so that every message
    can start with one."""
    return path.resolve() if path.name in ("", ".", "..") else path


def _format_of(path: Path, dims: Any, dtype: Any) -> str:
    if path.is_dir():
        return _folder_contents(path)[0]
    name = path.name.lower()
    for ext, kind in _FORMATS:
        if name.endswith(ext):
            return kind
    if dims is not None or dtype is not None or parse_raw_name(path.name) is not None:
        return "raw"  # an anonymous raw file (.bin, .dat, ...) described by --dims/--dtype
    if is_dicom_file(path):
        return "dicom"  # a DICOM file without an extension (IM0001, 1.2.840...)
    suffix = "".join(path.suffixes[-2:]) if path.suffixes else "(none)"
    raise ValueError(f"{path.name}: unknown volume format {suffix!r} (supported: {_SUPPORTED}); to read it as "
                     f"raw samples, x fastest, pass --dims X Y Z and --dtype T (dims= and dtype= in Python)")


def _folder_contents(folder: Path) -> tuple[str, list[Path]]:
    """The folder's format, zarr, tiff-folder or dicom-folder (the rule of the module docstring),
    and the files it is read from: the folder itself for Zarr, else its slices. A folder of none
    of these reads as a TIFF folder, whose reader says what it expected. A folder of both TIFF
    slices and DICOM files is refused: either guess would silently read a wrong volume (a series
    replaced by one stray screenshot, or TIFF slices mixed with a scan)."""
    if _is_zarr(folder):
        return "zarr", [folder]
    tiffs, dicoms = _tiff_slices(folder), dicom_files(folder)
    if tiffs and dicoms:
        raise ValueError(f"{folder.name}: expected a folder of TIFF slices or of DICOM files, found both "
                         f"({_counted(tiffs, 'TIFF file')}, {_counted(dicoms, 'DICOM file')}); move the ones "
                         "that are not part of the volume out of the folder")
    return ("dicom-folder", dicoms) if dicoms else ("tiff-folder", tiffs)


def _counted(files: list[Path], kind: str) -> str:
    """'1 TIFF file: shot.tif' or '120 DICOM files: IM0001, IM0002, ...', for messages."""
    names = ", ".join(f.name for f in files[:2]) + (", ..." if len(files) > 2 else "")
    return f"{len(files)} {kind}{'s' if len(files) != 1 else ''}: {names}"


def _is_zarr(folder: Path) -> bool:
    return folder.name.lower().endswith(".zarr") or any((folder / name).is_file() for name in _ZARR_METADATA)


def _require(module: str, path: Path, what: str) -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        package = _PACKAGES[module.split(".")[0]]
        extra = _EXTRAS.get(module.split(".")[0], "formats")
        raise ValueError(f"{path.name}: reading {what} files needs the Python package {package!r} "
                         f"(pip install {package}, or pip install 'waveiso[{extra}]')") from None


def _library_error(path: Path, what: str, e: BaseException) -> ValueError:
    if isinstance(e, KeyError):
        text = f"the header has no {str(e.args[0]) if e.args else ''!r} field"
    else:
        text = str(e).strip().replace("\n", " ") or type(e).__name__
    return ValueError(f"{path.name}: not a readable {what} file ({text})")


def _check_array(name: str, array: Any) -> tuple[np.ndarray, list[str]]:
    """The array as (nz, ny, nx) of a VOLUME_DTYPES type in native byte order, and notes on what
    its conversion could not keep."""
    if not isinstance(array, np.ndarray):
        array = np.asarray(array)
    if array.ndim > 3:  # trailing or leading singleton axes (a 4-D NIfTI with one volume, ...)
        squeezed = array.reshape([n for n in array.shape if n != 1] or [1])
        if squeezed.ndim == 3:
            array = squeezed
    if array.ndim != 3:
        raise ValueError(f"{name}: expected a 3-D volume of shape (nz, ny, nx), got shape {tuple(array.shape)}")
    if 0 in array.shape:
        raise ValueError(f"{name}: expected samples along every axis (at least 2 samples per axis to render), got "
                         f"shape {tuple(array.shape)} (nz, ny, nx)")
    if array.dtype.byteorder not in ("=", "|"):
        array = array.astype(array.dtype.newbyteorder("="))
    kind = array.dtype
    if kind.name in VOLUME_DTYPES:
        return array, []
    if kind.kind not in "biuf":
        raise ValueError(f"{name}: dtype {kind.name} is not supported (expected {', '.join(VOLUME_DTYPES)}, or "
                         f"{', '.join(_CONVERSIONS)} or bool, which are converted)")
    if kind.kind == "b":
        return array.astype(np.uint8), []
    converted = array.astype(_CONVERSIONS.get(kind.name, "float64"))  # float64: a longdouble
    return converted, _rounded_integers(array, converted)


def _rounded_integers(array: np.ndarray, converted: np.ndarray) -> list[str]:
    """A note where 64-bit integers did not survive their conversion to float64 (beyond 2^53)."""
    if array.dtype.kind not in "iu" or converted.dtype != np.float64 or array.dtype.itemsize < 8:
        return []
    beyond = (array > 2**53) | (array < -(2**53)) if array.dtype.kind == "i" else array > 2**53
    big = array[beyond]
    if big.size == 0:
        return []
    with np.errstate(invalid="ignore"):  # 2^63 and 2^64 (rounded up) do not cast back: they differ anyway
        rounded = int(np.count_nonzero(big.astype(np.float64).astype(array.dtype) != big))
    if rounded == 0:
        return []
    largest = max(abs(int(big.min())), abs(int(big.max())))
    return [f"{rounded} {array.dtype.name} samples beyond 2^53 (up to {largest}) are rounded in float64, the type "
            f"they are converted to (exact only up to 2^53)"]


def _vec3(name: str, what: str, value: Any, *, positive: bool, from_header: bool) -> tuple[float, float, float]:
    try:
        vec = tuple(float(v) for v in np.asarray(value, dtype=np.float64).reshape(-1))
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected 3 numbers (x, y, z) for the {what}, got {value!r}") from None
    if len(vec) != 3:
        raise ValueError(f"{name}: expected 3 numbers (x, y, z) for the {what}, got {len(vec)}")
    if not all(math.isfinite(v) for v in vec) or (positive and not all(v > 0 for v in vec)):
        need = "positive finite" if positive else "finite"
        found = " ".join(f"{v:g}" for v in vec)
        where = f" in the header (pass {what}= or --{what} to replace it)" if from_header else ""
        raise ValueError(f"{name}: expected a {need} {what}, got {found}{where}")
    return vec  # type: ignore[return-value]


def _check_bytes(name: str, shape: Sequence[int], itemsize: int, available: int | None, *,
                 compressed: int | None = None, what: str = "the header") -> None:
    """Refuse a header whose sizes are absurd or promise more data than the file holds."""
    shape = [int(n) for n in shape]
    if any(n < 0 for n in shape):
        raise ValueError(f"{name}: {what} gives negative sizes {tuple(shape)}")
    expected = math.prod(shape) * itemsize
    if available is not None and expected > available:
        raise ValueError(f"{name}: {what} promises {expected} bytes (sizes {tuple(shape)}, {itemsize}-byte "
                         f"samples) but the file holds {max(available, 0)}")
    if compressed is not None and expected > _DEFLATE_MAX_RATIO * compressed + 1024:
        raise ValueError(f"{name}: {what} promises {expected} bytes (sizes {tuple(shape)}) but {compressed} "
                         f"compressed bytes hold at most {_DEFLATE_MAX_RATIO * compressed + 1024}")


def _axis_aligned(name: str, array: np.ndarray, matrix: np.ndarray, translation: np.ndarray,
                  zooms: Sequence[float] | None = None
                  ) -> tuple[np.ndarray, tuple[float, ...], tuple[float, ...], list[str]]:
    """Apply the header-geometry rule of the module docstring. ``matrix`` maps index (i, j, k)
    (x, y, z) to a world offset (columns: the axes' step vectors); array is (nz, ny, nx)."""
    matrix = np.asarray(matrix, dtype=np.float64)
    translation = np.asarray(translation, dtype=np.float64).reshape(3)
    if not np.all(np.isfinite(matrix)) or not np.all(np.isfinite(translation)):
        raise ValueError(f"{name}: the header's index-to-world transform is not finite")
    scale = np.max(np.abs(matrix)) if matrix.size else 0.0
    off = matrix - np.diag(np.diag(matrix))
    if scale > 0 and np.all(np.abs(off) <= 1e-6 * scale):
        diag = np.diag(matrix).copy()
        origin = translation.copy()
        n = array.shape[::-1]  # (nx, ny, nz)
        for axis in range(3):
            if diag[axis] < 0:
                array = np.flip(array, axis=2 - axis)
                origin[axis] = translation[axis] + (n[axis] - 1) * diag[axis]
                diag[axis] = -diag[axis]
        return array, tuple(diag), tuple(origin), []
    lengths = np.linalg.norm(matrix, axis=0) if zooms is None else np.asarray(zooms, dtype=np.float64)
    note = ("the header places the grid rotated or sheared in world space; waveiso uses the axis spacings "
            f"{' '.join(f'{v:g}' for v in lengths)} and the origin {' '.join(f'{v:g}' for v in translation)} "
            "and ignores the rotation")
    return array, tuple(lengths), tuple(translation), [note]


# ---- readers: each returns (array (nz, ny, nx), spacing, origin, notes); those of files of -------
# ---- several arrays or series a _Read, which adds the one read ------------------------------------

_Result = tuple[np.ndarray, Any, Any, list[str]]


class _Read(NamedTuple):
    array: np.ndarray
    spacing: Any
    origin: Any
    notes: list[str]
    dataset: str | None = None  # what dataset= would name to read the same array or series
    description: str = ""  # that array or series in words (DICOM: modality, series, count, syntax)
_UNIT = (1.0, 1.0, 1.0)
_ZERO = (0.0, 0.0, 0.0)


def _read_raw(path: Path, dims: Any, dtype: Any, byte_order: Any) -> _Result:
    parsed = parse_raw_name(path.name)
    if (dims is None or dtype is None) and parsed is None:
        missing = [(option, keyword) for option, keyword, value in (("--dims X Y Z", "dims=", dims),
                                                                    ("--dtype T", "dtype=", dtype)) if value is None]
        raise ValueError(f"{path.name}: the name does not say the volume's size and type "
                         f"(NAME_XxYxZ_DTYPE.raw[.gz], e.g. head_256x256x128_uint16.raw): pass "
                         f"{' and '.join(o for o, _ in missing)} ({' and '.join(k for _, k in missing)} in Python)")
    kind = dtype if dtype is not None else parsed[1]
    try:
        np_kind = np.dtype(kind)
    except TypeError:
        np_kind = None
    # A type is named in full: numpy's codes mislead here ('u8' is uint64, 'f16' float128).
    if np_kind is None or (isinstance(kind, str) and kind != np_kind.name):
        where = " in the file name" if dtype is None else ""
        raise ValueError(f"{path.name}: unknown dtype {str(kind)!r}{where} (expected {', '.join(RAW_DTYPES)})")
    if np_kind.name not in RAW_DTYPES:
        raise ValueError(f"{path.name}: dtype {np_kind.name} is not supported (expected {', '.join(RAW_DTYPES)})")
    shape = parsed[0] if dims is None else None
    if dims is not None:
        given = dims
        try:
            dims = () if isinstance(dims, (str, bytes)) else tuple(operator.index(n) for n in dims)
        except TypeError:
            dims = ()
        if len(dims) != 3:
            raise ValueError(f"{path.name}: expected dims of 3 integers (nx, ny, nz), got {given!r}")
        shape = dims[::-1]
    if path.suffix.lower() == ".gz":  # deflate's bound: a size that no file of this length decompresses to
        _check_bytes(path.name, shape, np_kind.itemsize, None, compressed=path.stat().st_size,
                     what="the name" if dims is None else "the size given")
    return read_raw(path, shape, kind, byte_order or "little"), _UNIT, _ZERO, []


_NPY_MAGIC = b"\x93NUMPY"


def _read_npy(path: Path) -> _Result:
    with open(path, "rb") as f:
        if f.read(len(_NPY_MAGIC)) != _NPY_MAGIC:
            raise ValueError(f"{path.name}: not a .npy file (it does not start with numpy's magic bytes "
                             "\\x93NUMPY)")
    try:
        array = np.load(path, mmap_mode="r", allow_pickle=False)
    except ValueError as e:
        if "pickled" in str(e) or "Python objects" in str(e):  # numpy's advice to unpickle it is not for volumes
            raise ValueError(f"{path.name}: expected an array of numbers, found Python objects (dtype object), "
                             "which waveiso does not unpickle") from None
        raise ValueError(f"{path.name}: not a readable .npy file ({e})") from None
    except (OSError, EOFError) as e:
        raise ValueError(f"{path.name}: not a readable .npy file ({e})") from None
    if not isinstance(array, np.ndarray):
        raise ValueError(f"{path.name}: expected one array, got {type(array).__name__}")
    return array, _UNIT, _ZERO, []


def _read_npz(path: Path) -> _Result:
    try:
        with np.load(path, allow_pickle=False) as npz:
            names = list(npz.files)
            if "volume" in names:
                key = "volume"
            else:
                candidates = [n for n in names if n not in ("spacing", "origin")]
                if len(candidates) != 1:
                    raise ValueError(f"{path.name}: expected an array named 'volume' or a single array, "
                                     f"found {', '.join(names) or 'none'}")
                key = candidates[0]
            array = npz[key]
            if not isinstance(array, np.ndarray):  # numpy gives a member without the .npy magic as its bytes
                raise ValueError(f"{path.name}: expected its member {key!r} to be a .npy array, found {len(array)} "
                                 "bytes that do not start with numpy's magic bytes \\x93NUMPY")
            spacing = npz["spacing"] if "spacing" in names else _UNIT
            origin = npz["origin"] if "origin" in names else _ZERO
    except ValueError as e:
        if str(e).startswith(path.name):
            raise
        raise ValueError(f"{path.name}: not a readable .npz file ({e})") from None
    except (OSError, EOFError, KeyError) as e:
        raise ValueError(f"{path.name}: not a readable .npz file ({e})") from None
    except Exception as e:  # zipfile.BadZipFile and friends
        raise _library_error(path, ".npz", e) from None
    return array, spacing, origin, []


# The kinds of a NRRD axis along which samples lie (its domain kinds, or unknown); any other kind
# (RGB-color, vector, list, ...) makes the axis one of each sample's components.
_NRRD_DOMAIN_KINDS = ("domain", "space", "time", "???", "none")
# The compressed encodings (by each of their NRRD names) and their codec.
_NRRD_CODECS = {"gzip": "gzip", "gz": "gzip", "bzip2": "bzip2", "bz2": "bzip2"}


def _read_nrrd(path: Path) -> _Result:
    nrrd = _require("nrrd", path, "NRRD")
    with open(path, "rb") as fh:  # pynrrd leaves the file where attached data start
        try:
            header = nrrd.read_header(fh)
        except StopIteration:  # not even a first line
            raise ValueError(f"{path.name}: expected a NRRD header (a first line like NRRD0004), found an empty "
                             "file") from None
        except Exception as e:
            raise _library_error(path, "NRRD", e) from None
        sizes = [int(n) for n in np.atleast_1d(header.get("sizes", []))]
        kinds = [str(k) for k in header.get("kinds", [])]
        if any(k.lower() not in _NRRD_DOMAIN_KINDS for k in kinds):
            raise ValueError(f"{path.name}: expected axes of sample positions (kinds domain, space or time), found "
                             f"kinds {' '.join(kinds)} for sizes {' '.join(map(str, sizes))}: waveiso reads one "
                             "scalar per sample, not an axis of its components")
        try:
            kind = nrrd.reader._determine_datatype(header)
            itemsize = kind.itemsize
        except Exception as e:
            raise _library_error(path, "NRRD", e) from None
        encoding = str(header.get("encoding", "raw")).lower()
        data_file = header.get("data file") or header.get("datafile")
        data_path = _nrrd_data_path(path, header)
        skip = int(header.get("byte skip", header.get("byteskip", 0)) or 0)
        codec = _NRRD_CODECS.get(encoding)
        available: int | None = None
        if data_path is not None:
            if not data_path.is_file():
                raise ValueError(f"{path.name}: the header names the data file {data_file}, which does not exist")
            available = data_path.stat().st_size
        elif not data_file:
            available = path.stat().st_size - fh.tell()
        if encoding == "raw":  # "byte skip: -1": the data are the last bytes of the file, whatever comes before
            _check_bytes(path.name, sizes, itemsize, None if available is None or skip < 0 else available - skip)
        elif codec == "gzip" and available is not None:  # deflate's bound: bzip2 compresses far more
            _check_bytes(path.name, sizes, itemsize, None, compressed=available)  # (a skip counts decompressed bytes)
        if codec and (data_path is not None or not data_file):  # (pynrrd reads no LIST or pattern of files)
            # pynrrd decompresses the whole stream, however long, before it compares its size.
            data = _nrrd_decompressed(path, header, fh, data_path, kind, sizes, skip, codec)
        else:
            try:
                data = nrrd.read_data(header, fh, str(path), index_order="C")
            except MemoryError:
                raise
            except Exception as e:
                raise _library_error(path, "NRRD", e) from None
    if data.ndim != 3:
        raise ValueError(f"{path.name}: expected a 3-D NRRD volume, got {data.ndim} axes (sizes {tuple(sizes)})")
    return _nrrd_geometry(path.name, header, data)


def _nrrd_decompressed(path: Path, header: dict, fh: Any, data_path: Path | None, kind: np.dtype,
                       sizes: list[int], skip: int, codec: str) -> np.ndarray:
    """The samples of a gzip or bzip2 encoded NRRD, decompressed no further than the header's
    sizes need: after "line skip" lines of the data file, "byte skip" bytes of the decompressed
    data are skipped, as teem does (pynrrd skips them twice, before and after decompression):
    with gzip, -1 puts the data at the end of the decompressed stream and -N-1 N bytes before
    it; teem's bzip2 reader skips no bytes for a negative skip."""
    lines = int(header.get("line skip", header.get("lineskip", 0)) or 0)
    if lines < 0:
        raise ValueError(f"{path.name}: expected a line skip of 0 or more, got {lines}")
    if codec == "bzip2":
        skip = max(skip, 0)  # as teem's bzip2 reader, whose skipping loop counts up to a negative skip
    described = f"sizes {tuple(sizes)}"
    samples = f"{described}, {kind.itemsize}-byte samples"
    nbytes = math.prod(sizes) * kind.itemsize
    promise = None  # the samples' own
    if skip > 0:
        promise = f"the header promises {skip + nbytes} bytes (a byte skip of {skip}, then {samples})"
    elif skip < 0:
        then = "the last of them" if skip == -1 else f"then {-1 - skip} more at the end"
        promise = f"the header promises at least {nbytes - 1 - skip} bytes ({samples}, {then}: a byte skip of {skip})"
    stream = _data_at(data_path if data_path is not None else fh, lines=lines)
    return _decompressed(path, "NRRD", codec, kind, sizes, described, [(stream, promise)], skip=skip, trailing=True)


def _nrrd_geometry(name: str, header: dict, data: np.ndarray) -> _Result:
    """The samples placed by "space directions" and "space origin" (the centre of the first
    sample), else by "spacings" and "axis mins"."""
    directions = header.get("space directions")
    if directions is not None:
        directions = np.asarray(directions, dtype=np.float64)
        if directions.shape != (3, 3):
            raise ValueError(f"{name}: expected 3 space directions of 3 numbers, got shape {directions.shape}")
        translation = np.asarray(header.get("space origin", _ZERO), dtype=np.float64)
        if translation.shape != (3,) or not np.all(np.isfinite(translation)):
            raise ValueError(f"{name}: expected a space origin of 3 finite numbers, got "
                             f"{' '.join(f'{v:g}' for v in translation.reshape(-1))}")
        return _axis_aligned(name, data, directions.T, translation)
    spacing, origin = _UNIT, _ZERO
    if header.get("spacings") is not None:
        spacing = tuple(float(s) for s in header["spacings"])
        if header.get("axis mins") is not None:
            # A cell-centred axis's min is the edge of its first cell, half a spacing before that sample.
            centers = str(header.get("centers", "")).split() or list(header.get("centerings", ["node"] * 3))
            origin = tuple(float(m) + (s / 2 if c == "cell" else 0.0)
                           for m, s, c in zip(header["axis mins"], spacing, centers))
    return data, spacing, origin, []


def _nrrd_data_path(path: Path, header: dict) -> Path | None:
    """The detached data file a NRRD header names, resolved as pynrrd resolves it; None for
    attached data (and for the LIST and pattern forms, which pynrrd does not read)."""
    data_file = header.get("data file") or header.get("datafile")
    if not data_file or isinstance(data_file, (list, tuple)) or "LIST" in str(data_file) or "%" in str(data_file):
        return None
    return Path(data_file) if Path(data_file).is_absolute() else path.parent / data_file


def _decompressed(path: Path, format_name: str, codec: str, kind: np.dtype, sizes: Sequence[int], described: str,
                  streams: list[tuple[Any, str | None]], **options: Any) -> np.ndarray:
    """The samples of compressed data (type ``kind``; ``sizes`` x, y, z, which the messages call
    ``described``, "sizes (4, 3, 2)"), decompressed by waveiso.raw.decompress_into (``options``:
    its own) once check_memory allows them: ``streams`` fill equal shares of them in turn, each
    a context manager that gives a data file at its stream, and what the header promises of
    that stream (None: the samples)."""
    nbytes = math.prod(sizes) * kind.itemsize
    promise = f"the header promises {nbytes} bytes ({described}, {kind.itemsize}-byte samples)"
    check_memory(path.name, nbytes, promise)
    out = np.empty(tuple(sizes[::-1]), kind)
    flat = out.reshape(-1).view(np.uint8)
    share = nbytes // len(streams)
    for k, (stream, promised) in enumerate(streams):
        with stream as f:
            decompress_into(path.name, f, codec, flat[k * share:(k + 1) * share], promised or promise,
                            format_name=format_name, **options)
    return out


@contextlib.contextmanager
def _data_at(source: Path | Any, offset: int = 0, lines: int = 0) -> Iterator[Any]:
    """The data file ``source`` opened (or, open, from where it is), ``offset`` bytes and then
    ``lines`` lines further on."""
    with open(source, "rb") if isinstance(source, Path) else contextlib.nullcontext(source) as f:
        f.seek(offset, os.SEEK_CUR)
        for _ in range(lines):
            f.readline()
        yield f


def _read_nifti(path: Path) -> _Result:
    nib = _require("nibabel", path, "NIfTI")
    try:  # nibabel logs header fixes (e.g. zero pixdims set to 1): they become FormatWarnings
        image, logged = _logged(lambda: nib.load(str(path)), "nibabel.global")
        header = image.header
        shape = tuple(int(n) for n in header.get_data_shape())
    except Exception as e:
        raise _library_error(path, "NIfTI", e) from None
    fixes = [f"nibabel: {m}" for m in logged]
    if not hasattr(header, "get_data_offset"):
        raise ValueError(f"{path.name}: expected a NIfTI image, got {type(image).__name__}")
    itemsize = header.get_data_dtype().itemsize
    if path.name.lower().endswith(".gz"):
        _check_bytes(path.name, shape, itemsize, None, compressed=path.stat().st_size)
    else:
        offset = getattr(image.dataobj, "offset", None)
        if offset is not None:
            _check_bytes(path.name, shape, itemsize, path.stat().st_size - int(offset))
    # scl_slope/scl_inter make nibabel return floats of up to 8 bytes, beside the samples read
    scaled = getattr(image.dataobj, "slope", 1.0) != 1.0 or getattr(image.dataobj, "inter", 0.0) != 0.0
    check_memory(path.name, math.prod(shape) * (itemsize + 8 if scaled else itemsize),
                 f"the header promises shape {shape} of {itemsize}-byte samples"
                 f"{', scaled to floats' if scaled else ''}")
    try:
        data = np.asanyarray(image.dataobj)  # applies scl_slope/scl_inter where the header sets them
    except MemoryError:
        raise
    except Exception as e:
        raise _library_error(path, "NIfTI", e) from None
    while data.ndim > 3 and data.shape[-1] == 1:
        data = data[..., 0]
    if data.ndim != 3:
        raise ValueError(f"{path.name}: expected a 3-D NIfTI volume, got shape {tuple(data.shape)} (i, j, k, ...)")
    data = data.transpose(2, 1, 0)  # NIfTI [i, j, k] (x fastest in Fortran order) -> (nz, ny, nx)
    zooms = tuple(float(z) for z in header.get_zooms()[:3])
    sform = int(header.get("sform_code", 0)) != 0  # as nibabel chooses the affine
    if not sform and int(header.get("qform_code", 0)) == 0:
        # NIfTI "method 1" (no transform in the header): x = pixdim * index, no flip, no offset
        # (nibabel's fallback affine would follow the old Analyze radiological convention instead).
        return data, zooms, _ZERO, fixes
    # image.affine is the sform where its code is set (method 3), else the qform (method 2). The
    # qform scales a rotation by pixdim exactly; an sform is any affine, and pixdim need not
    # agree with it: its axes' lengths are the spacing.
    affine = np.asarray(image.affine, dtype=np.float64)
    data, spacing, origin, notes = _axis_aligned(path.name, data, affine[:3, :3], affine[:3, 3],
                                                 None if sform else zooms)
    return data, spacing, origin, fixes + notes


# OME's length units (PhysicalSize{X,Y,Z}Unit, default µm) in micrometres: where the axes are
# given in different units, the spacing is converted to the unit of the first of them.
_OME_UNITS_UM = {"pm": 1e-6, "Å": 1e-4, "nm": 1e-3, "µm": 1.0, "μm": 1.0, "um": 1.0, "mm": 1e3, "cm": 1e4,
                 "m": 1e6}
# tifffile's axis letters for channels and time points, which are no spatial axis of a volume
# (nor is its "S", colour samples). One of them alone beside y and x is read as z, with a note:
# tifffile labels any 3-D array it writes without axes as channels, and ImageJ stacks as time.
_TIFF_NOT_SPATIAL = {"C": "channels", "T": "time points"}


def _tiff_spacing(name: str, tif: Any) -> tuple[tuple[float, float, float], list[str]]:
    """OME-TIFF: the PhysicalSizeX/Y/Z of its first image; ImageJ: x/y from the resolution tags,
    z from the ImageJ 'spacing'; any other TIFF: 1 (its resolution tags are a print resolution,
    not a sample spacing). With notes on what could not be used."""
    if tif.is_ome and tif.ome_metadata:
        return _ome_spacing(name, tif.ome_metadata)
    meta = tif.imagej_metadata
    if not meta:
        return _UNIT, []
    page = tif.pages[0]
    spacing = [1.0, 1.0, float(meta.get("spacing", 1.0) or 1.0)]
    for axis, tag in ((0, "XResolution"), (1, "YResolution")):
        value = page.tags.get(tag)
        if value is not None:
            num, den = value.value
            if num > 0 and den > 0:
                spacing[axis] = den / num
    return tuple(spacing), []  # type: ignore[return-value]


def _ome_spacing(name: str, xml: str) -> tuple[tuple[float, float, float], list[str]]:
    """The physical sizes of the first Pixels element of OME-XML metadata, in one unit; an axis
    without one gets 1, with a note where another axis has one."""
    from xml.etree import ElementTree

    try:
        root = ElementTree.fromstring(xml)
    except ElementTree.ParseError as e:
        return _UNIT, [f"its OME-XML metadata does not parse ({e}); the spacing is 1 1 1"]
    pixels = next((e for e in root.iter() if e.tag.rsplit("}", 1)[-1] == "Pixels"), None)
    if pixels is None:
        return _UNIT, []
    given: dict[str, tuple[float, str]] = {}  # axis: (size, unit)
    for axis in "XYZ":
        text = pixels.get(f"PhysicalSize{axis}")
        if text is None:
            continue
        try:
            given[axis] = float(text), pixels.get(f"PhysicalSize{axis}Unit", "µm")
        except ValueError:
            raise ValueError(f"{name}: expected a number in the OME-XML PhysicalSize{axis}, got {text!r}") from None
    notes = []
    units = {unit for _, unit in given.values()}
    if len(units) > 1:
        if all(unit in _OME_UNITS_UM for unit in units):
            common = next(iter(given.values()))[1]
            given = {a: (size * _OME_UNITS_UM[unit] / _OME_UNITS_UM[common], common)
                     for a, (size, unit) in given.items()}
        else:
            in_units = ", ".join(f"{a.lower()} in {u}" for a, (_, u) in given.items())
            notes.append(f"its OME-XML spacings are given {in_units}, which waveiso cannot convert to one unit; the "
                         "numbers are used as they are")
    missing = [a for a in "XYZ" if a not in given]
    if given and missing:
        notes.append(f"its OME-XML gives no PhysicalSize{'/'.join(missing)}; "
                     f"{'they are' if len(missing) > 1 else 'it is'} taken as 1")
    spacing = tuple(given[a][0] if a in given else 1.0 for a in "XYZ")
    return spacing, notes  # type: ignore[return-value]


def _tiff_stack(name: str, tif: Any) -> tuple[list[Any], list[str]]:
    """The series whose images are the z slices: the first series, or, where each page was
    written as a series of its own (tifffile does so for one write() per page), all of them;
    with a note where other series are passed over. The images of an OME file are separate
    images (fields, positions), never slices of one stack."""
    first = tif.series[0]
    others = len(tif.series) - 1
    if others and len([n for n in first.shape if n != 1]) == 2:
        if tif.is_ome:
            raise ValueError(f"{name}: expected a stack of z slices, found {len(tif.series)} OME images of one "
                             f"2-D plane each (fields or positions, not a volume); if they are z slices, stack them "
                             "in numpy (tifffile.imread(path, series=k) each)")
        for k, series in enumerate(tif.series[1:], start=1):
            if series.shape != first.shape or series.dtype != first.dtype:
                raise ValueError(f"{name}: expected a stack of z slices, found {len(tif.series)} images of "
                                 f"different sizes or types ({'x'.join(map(str, first.shape[::-1]))} {first.dtype} "
                                 f"first, {'x'.join(map(str, series.shape[::-1]))} {series.dtype} at image {k})")
        return list(tif.series), []
    if not others:
        return [first], []
    return [first], [f"it holds {others + 1} series (images); the first, of shape {tuple(first.shape)}, is read and "
                     "the others are passed over"]


class _Collect(logging.Handler):
    """Collects what tifffile logs (it logs, rather than raises, many signs of a damaged file)."""

    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage().replace("\n", " "))


def _logged(read: Any, name: str = "tifffile") -> tuple[Any, list[str]]:
    """read(), and what the logger ``name`` logged meanwhile (kept off stderr)."""
    logger = logging.getLogger(name)
    handler, propagate, handlers = _Collect(), logger.propagate, list(logger.handlers)
    for h in handlers:  # nibabel gives its logger a stderr handler of its own
        logger.removeHandler(h)
    logger.addHandler(handler)
    logger.propagate = False
    try:
        return read(), handler.messages
    finally:
        logger.removeHandler(handler)
        for h in handlers:
            logger.addHandler(h)
        logger.propagate = propagate


def _read_tiff(path: Path) -> _Result:
    tifffile = _require("tifffile", path, "TIFF")

    def read() -> tuple[np.ndarray, str, tuple[float, float, float], list[str]]:
        with tifffile.TiffFile(str(path)) as tif:
            size = path.stat().st_size
            stack, stack_notes = _tiff_stack(path.name, tif)
            pages = [page for series in stack for page in series.pages]
            for k, page in enumerate(pages):
                if page is None:
                    continue
                end = max((o + c for o, c in zip(page.dataoffsets, page.databytecounts)), default=0)
                if end > size:
                    raise ValueError(f"{path.name}: truncated TIFF file: slice {k} needs {end} bytes, the file "
                                     f"holds {size}")
            images = (tif.imagej_metadata or {}).get("images")
            if len(stack) == 1:
                data, axes = stack[0].asarray(), stack[0].axes
            else:  # single images, one per series
                data, axes = np.empty((len(stack), *stack[0].shape), stack[0].dtype), "I" + stack[0].axes
                for k, series in enumerate(stack):
                    data[k] = series.asarray().reshape(series.shape)
            if images is not None and int(images) != int(np.prod(data.shape[:-2])):
                raise ValueError(f"{path.name}: truncated TIFF file: the ImageJ header promises {images} slices, "
                                 f"found {int(np.prod(data.shape[:-2]))}")
            spacing, spacing_notes = _tiff_spacing(path.name, tif)
            return data, axes, spacing, stack_notes + spacing_notes

    try:
        (data, axes, spacing, notes), logged = _logged(read)
    except MemoryError:
        raise
    except ValueError as e:
        if str(e).startswith(path.name):
            raise
        raise _library_error(path, "TIFF", e) from None
    except Exception as e:
        raise _library_error(path, "TIFF", e) from None
    damaged = [m for m in logged if "invalid" in m.lower() or "corrupt" in m.lower() or "truncat" in m.lower()]
    if damaged:
        message = damaged[-1].split("> ", 1)[-1]
        raise ValueError(f"{path.name}: truncated or corrupt TIFF file ({message})")
    sizes = {a: n for a, n in zip(axes, data.shape) if n != 1}
    for letter in _TIFF_NOT_SPATIAL:  # one of them alone beside y and x: the slices of a volume, labelled so
        if set(sizes) == {letter, "Y", "X"}:
            notes.append(f"its metadata calls its {sizes[letter]} images {_TIFF_NOT_SPATIAL[letter]} (axes {axes}); "
                         "they are read as z slices")
            sizes.pop(letter)
    if "S" in sizes:
        raise ValueError(f"{path.name}: expected grayscale z slices, found {sizes['S']} colour samples per pixel "
                         f"(axes {axes}, shape {tuple(data.shape)}); if they are slices (tifffile takes an axis of "
                         "3 or 4 for colour), write the file with photometric='minisblack'")
    for letter, what in _TIFF_NOT_SPATIAL.items():
        if letter in sizes:
            raise ValueError(f"{path.name}: expected grayscale z slices, found {sizes[letter]} {what} beside them "
                             f"(axes {axes}, shape {tuple(data.shape)}); save one {what[:-1]} as its own file")
    data = data.reshape([n for n in data.shape if n != 1] or [1]) if data.ndim > 3 else data
    if data.ndim == 2:
        raise ValueError(f"{path.name}: expected a stack of z slices, found a single {data.shape[1]}x{data.shape[0]} "
                         "image (pass a multi-page TIFF or a folder of slices)")
    if data.ndim != 3:
        raise ValueError(f"{path.name}: expected grayscale z slices (nz, ny, nx), got shape {data.shape}")
    return data, spacing, _ZERO, notes


def _natural_key(path: Path) -> list[Any]:
    return [int(part) if part.isdigit() else part.lower() for part in re.split(r"(\d+)", path.name)]


def _tiff_slices(path: Path) -> list[Path]:
    """The slices of a TIFF folder, in natural name order; hidden files (macOS's '._name.tif'
    resource forks) are none."""
    return sorted((p for p in path.iterdir()
                   if not p.name.startswith(".") and p.is_file() and p.suffix.lower() in (".tif", ".tiff")),
                  key=_natural_key)


def _read_tiff_folder(path: Path) -> _Result:
    files = _tiff_slices(path)
    if not files:
        raise ValueError(f"{path}: expected a folder of .tif/.tiff slices or of DICOM files, found neither")
    tifffile = _require("tifffile", path, "TIFF")
    slices = []
    spacing = _UNIT
    for k, file in enumerate(files):
        def read(file: Path = file) -> tuple[np.ndarray, tuple[float, float, float]]:
            with tifffile.TiffFile(str(file)) as tif:
                return tif.asarray(), _tiff_spacing(f"{path.name}/{file.name}", tif)[0]

        try:
            (image, file_spacing), logged = _logged(read)
        except MemoryError:
            raise
        except Exception as e:
            raise ValueError(f"{path.name}/{file.name}: not a readable TIFF file "
                             f"({str(e).strip() or type(e).__name__})") from None
        damaged = [m for m in logged if "invalid" in m.lower() or "corrupt" in m.lower() or "truncat" in m.lower()]
        if damaged:
            raise ValueError(f"{path.name}/{file.name}: truncated or corrupt TIFF file "
                             f"({damaged[-1].split('> ', 1)[-1]})")
        if k == 0:
            spacing = (file_spacing[0], file_spacing[1], 1.0)
        if image.ndim != 2:
            raise ValueError(f"{path.name}/{file.name}: expected a single grayscale slice, got shape {image.shape}")
        if slices and (image.shape != slices[0].shape or image.dtype != slices[0].dtype):
            raise ValueError(f"{path.name}/{file.name}: expected a {slices[0].shape[1]}x{slices[0].shape[0]} "
                             f"{slices[0].dtype} slice like {files[0].name}, got {image.shape[1]}x{image.shape[0]} "
                             f"{image.dtype}")
        slices.append(image)
    return np.stack(slices), spacing, _ZERO, []


def _read_metaimage(path: Path) -> _Result:
    metaimageio = _require("metaimageio", path, "MetaImage")
    # Everything but uncompressed samples is read here, from the header's fields: metaimageio
    # reads no header without its data, reads a multi-channel image whole, and decompresses
    # without a bound (nor at all without CompressedDataSize, which ITK does without).
    header = _metaimage_header(path)
    fields = header.fields
    sizes = _metaimage_sizes(path, header)
    if len(sizes) != 3 or fields.get("ndims", "3") != "3":
        raise ValueError(f"{path.name}: expected a 3-D MetaImage (NDims = 3), got DimSize {tuple(sizes)}")
    kind = metaimageio.reader.TYPES.get(fields.get("elementtype", "").upper())
    if kind is None:
        raise ValueError(f"{path.name}: expected an ElementType of {', '.join(metaimageio.reader.TYPES)}, got "
                         f"{fields.get('elementtype', 'none')}")
    channels = _metaimage_int(path, fields, "ElementNumberOfChannels", 1) or 1  # 0 reads as 1, as in metaimageio
    if channels != 1:
        raise ValueError(f"{path.name}: expected one channel per sample, got ElementNumberOfChannels = {channels}")
    itemsize = np.dtype(kind).itemsize
    compressed = fields.get("compresseddata", "").upper() == "TRUE"
    skip = max(_metaimage_int(path, fields, "HeaderSize", 0), 0)  # -1 ("skip to the data") reads as 0 in metaimageio
    missing = next((file for file in header.files if file != path and not file.is_file()), None)
    if missing is not None:
        raise ValueError(f"{path.name}: the header names the data file {missing.name}, which does not exist")
    if len(header.files) == 1:
        data_file = header.files[0]
        available = data_file.stat().st_size - (header.size if data_file == path else 0) - skip
        if compressed:
            _check_bytes(path.name, sizes[::-1], itemsize, None, compressed=max(available, 0))
        else:
            _check_bytes(path.name, sizes[::-1], itemsize, available)
    if compressed:
        data = _metaimage_inflated(path, header, sizes, np.dtype(kind), skip)
    else:
        try:
            data = np.asarray(metaimageio.read(str(path))[0])
        except MemoryError:
            raise
        except Exception as e:
            raise _library_error(path, "MetaImage", e) from None
    spacing, origin, matrix = _metaimage_geometry(path, fields)
    if matrix is not None and not np.allclose(matrix, np.eye(3), atol=1e-6):
        return _axis_aligned(path.name, data, matrix * spacing, origin, None)
    return data, spacing, origin, []


def _metaimage_inflated(path: Path, header: _MetaImageHeader, sizes: list[int], kind: np.dtype,
                        skip: int) -> np.ndarray:
    """The samples of a compressed MetaImage, decompressed no further than DimSize needs: each
    data file (LOCAL: the header's own) a zlib stream of the whole volume, or of one z slice
    where the header names one file per slice, after the header, HeaderSize bytes and any
    HeaderSizesPerDataFile. Without CompressedDataSize (or 0) the stream is the rest of the
    file, as ITK reads it."""
    fields, files = header.fields, header.files
    if not files or len(files) not in (1, sizes[2]):
        raise ValueError(f"{path.name}: expected one data file, or one per z slice ({sizes[2]}), for compressed "
                         f"data, got {len(files)}")
    if "headersizeperslice" in fields:  # headers between the slices of one zlib stream: none ITK writes
        raise ValueError(f"{path.name}: expected no HeaderSizePerSlice with compressed data, got "
                         f"{fields['headersizeperslice']!r}")
    limit = _metaimage_int(path, fields, "CompressedDataSize", 0)
    if limit < 0:
        raise ValueError(f"{path.name}: expected a CompressedDataSize of 0 or more, got {limit}")
    extra = fields.get("headersizesperdatafile", "").split() or ["0"] * len(files)
    try:
        extra = [int(n) for n in extra]
    except ValueError:
        extra = []
    if len(extra) != len(files):
        raise ValueError(f"{path.name}: expected {len(files)} whole numbers in HeaderSizesPerDataFile (one per data "
                         f"file), got {fields['headersizesperdatafile']!r}")
    msb = any(fields.get(key, "").upper() == "TRUE" for key in ("binarydatabyteordermsb", "elementbyteordermsb"))
    described = f"DimSize {' '.join(map(str, sizes))}"
    share = math.prod(sizes) * kind.itemsize // len(files)
    streams = [(_data_at(file, (header.size if file == path else 0) + skip + extra[k]),
                None if len(files) == 1 else
                f"the header promises {share} bytes in {file.name} (one z slice of {described}, {kind.itemsize}-byte "
                "samples)") for k, file in enumerate(files)]
    return _decompressed(path, "MetaImage", "zlib", kind.newbyteorder(">" if msb else "<"), sizes, described,
                         streams, limit=limit or None)


def _metaimage_int(path: Path, fields: dict[str, str], key: str, default: int) -> int:
    text = fields.get(key.lower())
    if text is None:
        return default
    try:
        return int(text)
    except ValueError:
        raise ValueError(f"{path.name}: expected a whole number in {key}, got {text!r}") from None


def _metaimage_geometry(path: Path, fields: dict[str, str]) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Spacing, origin and direction matrix (the axes' direction cosines as its columns) of the
    header's fields, under the names metaimageio takes, the first given of each."""

    def numbers(keys: tuple[str, ...], count: int) -> np.ndarray | None:
        key = next((k for k in keys if k.lower() in fields), None)
        if key is None:
            return None
        text = fields[key.lower()]
        try:
            values = np.array(text.split(), dtype=np.float64)
        except ValueError:
            values = np.empty(0)
        if values.size != count:
            raise ValueError(f"{path.name}: expected {count} numbers in {key}, got {text!r}")
        return values

    spacing = numbers(("ElementSpacing", "ElementSize"), 3)
    origin = numbers(("Offset", "Position", "Origin"), 3)
    matrix = numbers(("TransformMatrix", "Orientation", "Rotation"), 9)
    return (np.asarray(_UNIT) if spacing is None else spacing, np.asarray(_ZERO) if origin is None else origin,
            None if matrix is None else matrix.reshape(3, 3).T)


class _MetaImageHeader(NamedTuple):
    fields: dict[str, str]  # 'Key = Value' by lower-case key (metaimageio takes keys in any case)
    size: int  # bytes, up to the end of the ElementDataFile line: where LOCAL data start
    files: list[Path]  # the data files, as metaimageio resolves them; [] for no (or a bad) ElementDataFile


def _metaimage_header(path: Path) -> _MetaImageHeader:
    """The header, read once: its lines up to ElementDataFile (at most 1001), and after a LIST
    the names of its data files, one a line."""
    fields: dict[str, str] = {}
    size = 0
    key = value = ""
    with open(path, "rb") as f:
        for count, raw in enumerate(f, 1):
            line = raw.decode("latin-1")
            size += len(raw)
            key, _, value = line.partition("=")
            key, value = key.strip().lower(), value.strip()
            if not line.startswith("#"):
                fields[key] = value
            if key == "elementdatafile" or count > 1000:
                break
        listed = key == "elementdatafile" and value.upper() == "LIST"
        names = [line.decode("latin-1").strip() for line in f] if listed else []
    return _MetaImageHeader(fields, size, _metaimage_data_files(path, key, value, names))


def _metaimage_sizes(path: Path, header: _MetaImageHeader) -> list[int]:
    """DimSize. Refuses a file that is no MetaImage header (metaimageio fails on it with an
    internal error) and absurd DimSize values before metaimageio sees them."""
    if "elementdatafile" not in header.fields:
        raise ValueError(f"{path.name}: not a MetaImage header: expected 'Key = Value' lines ending with "
                         "ElementDataFile (the data's file, or LOCAL), found no ElementDataFile line")
    value = header.fields.get("dimsize", "")
    try:
        sizes = [int(v) for v in value.split()]
    except ValueError:
        raise ValueError(f"{path.name}: expected whole numbers in DimSize, got {value!r}") from None
    if any(n < 0 for n in sizes):
        raise ValueError(f"{path.name}: the header gives negative sizes {tuple(sizes)}")
    data_file = header.files[0] if len(header.files) == 1 else None
    if data_file is not None and data_file.is_file() and math.prod(sizes) > data_file.stat().st_size:
        # Not even one byte per sample (compressed data aside, which deflate bounds above).
        if math.prod(sizes) > _DEFLATE_MAX_RATIO * data_file.stat().st_size + 1024:
            raise ValueError(f"{path.name}: the header promises {math.prod(sizes)} samples (DimSize "
                             f"{' '.join(map(str, sizes))}) but the data file holds "
                             f"{data_file.stat().st_size} bytes")
    return sizes


def _metaimage_data_files(path: Path, key: str, value: str, listed: list[str]) -> list[Path]:
    """The data files of the header's last line (``key`` = ``value``, ``listed``: the lines
    after a LIST): the header itself for LOCAL, the lines after LIST, or a pattern
    "name%03d.raw first last step"."""
    if key != "elementdatafile":
        return []
    if value.upper() == "LOCAL":
        return [path]
    if value.upper() == "LIST":
        names = [name for name in listed if name]
    elif "%" in value:
        try:
            pattern, first, last, step = shlex.split(value)[:4]
            names = [pattern % k for k in range(int(first), int(last) + int(step), int(step))]
        except (ValueError, TypeError):  # metaimageio refuses such a header when it reads it
            return []
    else:
        names = [value]
    return [Path(name) if Path(name).is_absolute() else path.parent / name for name in names]


def _read_vti(path: Path) -> _Result:
    xml = _require("vtkmodules.vtkIOXML", path, ".vti")
    support = _require("vtkmodules.util.numpy_support", path, ".vti")
    common = _require("vtkmodules.vtkCommonCore", path, ".vti")
    common.vtkObject.GlobalWarningDisplayOff()  # VTK prints its errors; we raise them instead
    reader = xml.vtkXMLImageDataReader()
    if not reader.CanReadFile(str(path)):
        raise ValueError(f"{path.name}: not a readable VTK image data (.vti) file")
    reader.SetFileName(str(path))
    reader.Update()
    image = reader.GetOutput()
    if reader.GetErrorCode() != 0 or image is None:
        raise ValueError(f"{path.name}: not a readable VTK image data (.vti) file "
                         f"(VTK reader error code {reader.GetErrorCode()}: truncated or corrupt data?)")
    nx, ny, nz = image.GetDimensions()
    scalars = image.GetPointData().GetScalars()
    if scalars is None and image.GetPointData().GetNumberOfArrays() > 0:
        scalars = image.GetPointData().GetArray(0)
    if scalars is None:
        raise ValueError(f"{path.name}: expected point data (one scalar per sample), found none")
    if scalars.GetNumberOfComponents() != 1:
        raise ValueError(f"{path.name}: expected one component per sample, got {scalars.GetNumberOfComponents()}")
    data = support.vtk_to_numpy(scalars)
    if data.size != nx * ny * nz:
        raise ValueError(f"{path.name}: the extent promises {nx * ny * nz} samples ({nx}x{ny}x{nz}) but the file "
                         f"holds {data.size}")
    data = np.array(data).reshape(nz, ny, nx)
    spacing = image.GetSpacing()
    direction = np.eye(3)
    if hasattr(image, "GetDirectionMatrix"):
        m = image.GetDirectionMatrix()
        direction = np.array([[m.GetElement(r, c) for c in range(3)] for r in range(3)])
    # VTK's origin is the position of index 0; the samples start at the extent's first index.
    matrix = direction * np.asarray(spacing)
    origin = np.asarray(image.GetOrigin()) + matrix @ np.asarray(image.GetExtent()[::2], dtype=np.float64)
    if not np.allclose(direction, np.eye(3), atol=1e-6):
        return _axis_aligned(path.name, data, matrix, origin, None)
    return data, spacing, tuple(origin), []


def _read_zarr(path: Path, dataset: str | None) -> _Read:
    if not path.is_dir():
        raise ValueError(f"{path.name}: expected a Zarr store (a folder), found a file")
    if not any((path / name).is_file() for name in _ZARR_METADATA):
        raise ValueError(f"{path.name}: expected a Zarr store (a folder holding zarr.json, .zgroup or .zarray), "
                         "found none of these files")
    zarr = _require("zarr", path, "Zarr")
    if int(zarr.__version__.split(".")[0]) < 3:  # zarr 2: another API, and format 2 stores only
        raise ValueError(f"{path.name}: reading Zarr stores needs zarr 3 or later, found zarr {zarr.__version__} "
                         "(pip install 'zarr>=3')")
    return _read_tree(path, "Zarr", lambda: read_zarr(zarr, path, dataset))


def _read_hdf5(path: Path, dataset: str | None) -> _Read:
    h5py = _require("h5py", path, "HDF5")
    return _read_tree(path, "HDF5", lambda: read_hdf5(h5py, path, dataset))


def _read_tree(path: Path, what: str, read: Any) -> _Read:
    """read() of waveiso.zarr_hdf5, with what the library raises as a one-line error."""
    try:
        data, spacing, origin, dataset = read()
    except MemoryError:
        raise
    except Exception as e:  # OSError of a truncated HDF5 file, zarr's errors of a damaged chunk, ...
        if isinstance(e, ValueError) and str(e).startswith(f"{path.name}: "):
            raise
        raise _library_error(path, what, e) from None
    return _Read(data, spacing, origin, [], dataset)


def _read_dicom(path: Path, series: str | None = None) -> _Read:
    pydicom = _require("pydicom", path, "DICOM")
    try:
        data, matrix, translation, notes, uid, description = read_dicom(pydicom, path, series)
    except MemoryError:
        raise
    except Exception as e:  # what pydicom raises of a damaged file that parsed
        if isinstance(e, ValueError) and str(e).startswith((f"{path.name}", f"{path}")):
            raise
        raise _library_error(path, "DICOM", e) from None
    data, spacing, origin, geometry_notes = _axis_aligned(path.name, data, matrix, translation)
    return _Read(data, spacing, origin, notes + geometry_notes, uid, description)


_READERS = {"raw": _read_raw, "npy": _read_npy, "npz": _read_npz, "nrrd": _read_nrrd, "nifti": _read_nifti,
            "tiff": _read_tiff, "tiff-folder": _read_tiff_folder, "metaimage": _read_metaimage, "vti": _read_vti,
            "zarr": _read_zarr, "hdf5": _read_hdf5, "dicom": _read_dicom, "dicom-folder": _read_dicom}
