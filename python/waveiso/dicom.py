"""DICOM volumes: a folder of slices (a CT or MR series) or one multi-frame file. waveiso.formats
imports pydicom and calls read_dicom with it; this module chooses the series, orders its slices
and works out their geometry.

Which files. In a folder, every file with the DICOM preamble ("DICM" at byte 128), and every
.dcm/.dicom file, is read (scanners and PACS exports name slices IM0001, 1.2.840..., or anything
else); hidden files (a name starting with ".", such as the "._IM0001" a Mac leaves beside each
file) are not, nor are sub-folders. Headers are read first, without pixel data; only the chosen
series' pixels are decoded, one slice at a time. Objects without image attributes are passed
over where they cannot be a slice: a DICOMDIR, a report or presentation state of another series,
a .dcm file that holds no DICOM at all (with a FormatWarning). Anything else without them is
refused: pydicom reads a file cut short without complaint, as far as it goes. The images of a
folder are grouped by SeriesInstanceUID: one series is the volume; of several, ``series``
(``dataset=``, ``--dataset``) names one by its SeriesInstanceUID or else its SeriesNumber
(compared as a number), and without it the error lists them. A single file is read alone when it
holds several frames (an enhanced CT/MR image); a file of one slice is refused with the folder to
pass instead. Files without a file meta header (older writers) are decoded in the encoding
pydicom read their elements in.

Order and geometry. Slices are ordered along the normal of their ImageOrientationPatient (the
cross product of its row and column directions, each normalised) by the projection of their
ImagePositionPatient, as DICOM readers do, not by file name or InstanceNumber, which need not
follow the anatomy. The index-to-world transform has columns PixelSpacing[1] times the row
direction (x: along a row), PixelSpacing[0] times the column direction (y: down the columns)
and the step from one slice position to the next (z); its translation is the first slice's
position. waveiso.formats then applies its header-geometry rule to it (an axis-aligned grid
keeps every sample's world position; a coronal, sagittal, oblique or gantry-tilted one has its
rotation dropped, with a FormatWarning). World coordinates are DICOM's patient coordinates (LPS,
in mm), not NIfTI's RAS. Slices must share their size, orientation and pixel spacing; each of
these and the position is given by every slice or by none (then it defaults, with a
FormatWarning: the identity orientation, spacing 1, and, without positions, InstanceNumber order
SpacingBetweenSlices (else SliceThickness, else 1) apart from the origin); a malformed value (not
the numbers it needs) counts as none, and the warning quotes it (its start, where long). No two
slices may lie at the same position (several echoes or time points in one series); unevenly
spaced slices (a missing one) are placed at their mean spacing, with a FormatWarning, since a
volume is a regular grid. Multi-frame files take the same attributes per frame from their
functional groups (per-frame, else shared, else the top level); frames without any position (a
legacy multi-frame image) are stacked from the top-level ImagePositionPatient along the normal,
the declared step apart; a NumberOfFrames beyond the frames that the pixel data holds is refused
before any frame is looked at. What pydicom warns of while reading (malformed values) becomes a
FormatWarning too.

Samples. The stored values go through each slice's RescaleSlope and RescaleIntercept (CT's
Hounsfield units) as the modality LUT of the standard says. With slope 1 and whole-number
intercepts the result stays integer, in the narrowest of uint8, int16, uint16 and int32 that
holds it; otherwise it is float64. Slices of different pixel types (BitsAllocated,
PixelRepresentation) keep their values, stacked in the type NumPy promotes them to (uint16 and
int16: int32); where that is float64 beside 64-bit integers (uint64 and a signed type, or a
floating-point one), which it would round, they are refused. Colour images (SamplesPerPixel > 1)
are refused. RLE pixel data pydicom decodes itself; JPEG (lossless, as most CT archives store
it, and baseline), JPEG-LS and JPEG 2000 need a decoder plugin of pydicom's: waveiso[formats]
installs GDCM (python-gdcm, BSD-licensed), which decodes all of them but 12-bit lossy JPEG (JPEG
Extended) and HTJ2K, for which pylibjpeg with pylibjpeg-libjpeg (GPL-3, so not installed by
waveiso) or with pylibjpeg-openjpeg is the plugin. Where a slice does not decode, the error names
the file, its transfer syntax and the package to install.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from io import BytesIO
from pathlib import Path
from typing import Any, Callable

import numpy as np

__all__ = ["dicom_files", "is_dicom_file", "read_dicom"]

_EXTENSIONS = (".dcm", ".dicom")
_LISTED = 12  # series named in an error message, at most
_QUOTED = 60  # characters of a malformed value that a warning quotes, at most (a header may hold thousands)
# Orientations closer than this (direction cosines) are the same; DICOM writes them as decimal
# strings of at most 16 characters, so equal orientations may differ in the last digits.
_ORIENTATION_TOL = 1e-4
# A direction cosine vector this far from unit length is an error, not round-off.
_UNIT_TOL = 1e-2
# Slice positions within this fraction of the mean step of an even grid are even (decimal
# round-off); a missing slice is a whole step off.
_SPACING_TOL = 1e-2
# Two slices closer than this fraction of their distance from the origin share a position: far
# below what 16-character decimal positions resolve between distinct slices.
_SAME_POSITION = 1e-9
_IDENTITY = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
_DICOMDIR = "1.2.840.10008.1.3.10"  # Media Storage Directory Storage
# The decoder plugin that waveiso[formats] installs, and those of the transfer syntaxes it does not
# decode: 12-bit lossy JPEG (JPEG Extended) and High-Throughput JPEG 2000.
_GDCM = "pip install python-gdcm, or pip install 'waveiso[formats]'"
_PLUGINS = {"1.2.840.10008.1.2.4.51": "12-bit lossy JPEG needs pylibjpeg with pylibjpeg-libjpeg (GPL-3): pip "
                                      "install pylibjpeg pylibjpeg-libjpeg",
            **{uid: "HTJ2K needs pylibjpeg with pylibjpeg-openjpeg: pip install pylibjpeg pylibjpeg-openjpeg"
               for uid in ("1.2.840.10008.1.2.4.201", "1.2.840.10008.1.2.4.202", "1.2.840.10008.1.2.4.203")}}
# A volume: its samples (nz, ny, nx), the matrix and translation that map index (x, y, z) to
# world, notes on what the headers left to defaults, the SeriesInstanceUID that dataset= takes
# (None for a multi-frame file) and what the series is, in words.
_Volume = tuple[np.ndarray, np.ndarray, np.ndarray, list[str], str | None, str]


def is_dicom_file(path: Path) -> bool:
    """A regular, not hidden, file with the DICOM preamble or named .dcm/.dicom."""
    if path.name.startswith(".") or not path.is_file():
        return False
    if path.name.lower().endswith(_EXTENSIONS):
        return True
    try:
        with path.open("rb") as f:
            head = f.read(132)
    except OSError:
        return False
    return head[128:132] == b"DICM"


def dicom_files(folder: Path) -> list[Path]:
    """The DICOM files directly in ``folder``, by name (their headers order the slices)."""
    return sorted(p for p in folder.iterdir() if is_dicom_file(p))


@dataclass
class _Image:
    """One 2-D image of a volume: a slice's file, or one frame of a multi-frame file."""

    label: str                   # what errors name: "folder/IM0004", "scan.dcm frame 3"
    position: np.ndarray | None  # ImagePositionPatient, the centre of the first pixel
    orientation: np.ndarray | None  # ImageOrientationPatient: row direction, column direction
    pixel_spacing: np.ndarray | None  # (between rows, between columns)
    written: dict[str, str]  # those three as written, by DICOM name ("" where absent): warnings quote them
    slope: float
    intercept: float
    instance: int | None
    declared_step: float | None  # SpacingBetweenSlices, else SliceThickness: for want of positions
    pixels: Callable[[], np.ndarray]  # the stored values, (rows, columns)


def read_dicom(pydicom: Any, path: Path, series: str | None) -> _Volume:
    """The volume of the DICOM folder or multi-frame file ``path`` (see above)."""
    notes: list[str] = []
    folder = path.is_dir()
    if folder:
        images, header = _folder_images(pydicom, path, series, notes)
    else:
        images, header = _file_images(pydicom, path, notes)
    array, matrix, translation = _stack(path.name, images, notes)
    uid = (str(header.get("SeriesInstanceUID", "")) or None) if folder else None
    return (array, matrix, translation, list(dict.fromkeys(notes)),  # pydicom repeats itself per file
            uid, _description(header, len(images), "slices" if folder else "frames"))


def _description(ds: Any, count: int, what: str) -> str:
    """'CT, SeriesNumber 3 'Abdomen 1.0', 120 slices, JPEG Lossless ...': what was read."""
    number, text = ds.get("SeriesNumber"), str(ds.get("SeriesDescription", "")).strip()
    series = " ".join(part for part in (f"SeriesNumber {number}" if number is not None else "",
                                        repr(text) if text else "") if part)
    syntax = _syntax(ds)
    parts = [str(ds.get("Modality", "")).strip(), series, f"{count} {what}", getattr(syntax, "name", "")]
    return ", ".join(part for part in parts if part)


def _read(pydicom: Any, file: Path, label: str, notes: list[str], *, pixels: bool) -> Any:
    """The dataset of `file` (its header only, unless `pixels`), ready to decode: a file without a
    file meta header gets the transfer syntax of the encoding pydicom read it in."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:  # force: a file without the preamble (older writers) is still DICOM
            ds = pydicom.dcmread(str(file), force=True, stop_before_pixels=not pixels)
        except Exception as e:
            raise ValueError(f"{label}: not a readable DICOM file ({_text(e)})") from None
    notes += [f"pydicom: {_text(w.message)}" for w in caught if issubclass(w.category, UserWarning)]
    meta = getattr(ds, "file_meta", None)
    if meta is not None and "TransferSyntaxUID" not in meta:
        implicit, little = ds.original_encoding
        uid = pydicom.uid
        meta.TransferSyntaxUID = (uid.ImplicitVRLittleEndian if implicit else
                                  uid.ExplicitVRLittleEndian if little else uid.ExplicitVRBigEndian)
    return ds


def _text(e: Any) -> str:
    return " ".join(str(e).split()) or type(e).__name__  # one line


def _folder_images(pydicom: Any, folder: Path, series: str | None, notes: list[str]) -> tuple[list[_Image], Any]:
    """The images of the folder's series, and the header of one of its files."""
    files = dicom_files(folder)
    if not files:
        raise ValueError(f"{folder}: expected a folder of DICOM files (or of .tif/.tiff slices), found none")
    groups: dict[str, list[tuple[Path, Any]]] = {}
    others = []
    for file in files:
        ds = _read(pydicom, file, f"{folder.name}/{file.name}", notes, pixels=False)
        if "Rows" in ds and "Columns" in ds:
            groups.setdefault(str(ds.get("SeriesInstanceUID", "")), []).append((file, ds))
        else:
            others.append((file, ds))
    for file, ds in others:
        _pass_over(f"{folder.name}/{file.name}", ds, groups, notes)
    if not groups:
        raise ValueError(f"{folder.name}: expected DICOM images, found {len(files)} DICOM files without image data "
                         "(a DICOMDIR? pass the folder that holds a series' slices)")
    if series is not None:
        members = groups[_chosen(folder.name, groups, series)]
    elif len(groups) > 1:
        raise ValueError(f"{folder.name}: holds {len(groups)} series ({_listing(groups)}); pass dataset= "
                         "(--dataset) with the SeriesNumber or SeriesInstanceUID of the one to read")
    else:
        members = next(iter(groups.values()))
    multi = [file for file, ds in members if _frames(ds) > 1]
    if multi and len(members) > 1:
        raise ValueError(f"{folder.name}/{multi[0].name}: a series of {len(members)} files of which "
                         f"{len(multi)} hold several frames; pass one multi-frame file itself")
    header = members[0][1]
    if multi:
        return _frame_images(pydicom, multi[0], f"{folder.name}/{multi[0].name}", header, notes), header
    return [_slice_image(pydicom, file, f"{folder.name}/{file.name}", ds, notes) for file, ds in members], header


def _pass_over(label: str, ds: Any, groups: dict[str, list[tuple[Path, Any]]], notes: list[str]) -> None:
    """Pass over a DICOMDIR, an object of another series without image attributes (a report, a
    presentation state) or a .dcm file without any DICOM in it; refuse anything else without
    image attributes. pydicom reads a file cut short without complaint, as far as it goes, so a
    slice cut before its image attributes still has its series's UID, or, cut before that, its
    preamble or SOP class."""
    meta = getattr(ds, "file_meta", None)
    if getattr(meta, "MediaStorageSOPClassUID", None) == _DICOMDIR or "DirectoryRecordSequence" in ds:
        return
    series = ds.get("SeriesInstanceUID")
    if series is not None and str(series) not in groups:
        return
    if series is None and ds.preamble is None and "SOPClassUID" not in ds and "MediaStorageSOPClassUID" not in (
            meta or {}):
        notes.append(f"{label.split('/', 1)[-1]} is passed over: no DICOM elements in it")
        return
    raise ValueError(f"{label}: a DICOM file without image attributes (Rows, Columns), "
                     f"{'in the series of the images' if series is not None else 'without a series'} "
                     "(a truncated file?)")


def _chosen(name: str, groups: dict[str, list[tuple[Path, Any]]], series: str) -> str:
    """The SeriesInstanceUID that `series` names: a UID, else a SeriesNumber (as a number)."""
    if series in groups:
        return series
    chosen = [uid for uid, members in groups.items() if _same_number(series, members[0][1].get("SeriesNumber"))]
    if len(chosen) != 1:
        found = "none" if not chosen else f"{len(chosen)} with that SeriesNumber"
        raise ValueError(f"{name}: expected one series with SeriesInstanceUID or SeriesNumber {series!r}, found "
                         f"{found} ({_listing(groups)})")
    return chosen[0]


def _same_number(given: str, number: Any) -> bool:
    if number is None:
        return False
    try:
        return int(given) == int(number)
    except (TypeError, ValueError):
        return given.strip() == str(number).strip()


def _listing(groups: dict[str, list[tuple[Path, Any]]]) -> str:
    entries = []
    for uid, members in list(groups.items())[:_LISTED]:
        ds = members[0][1]
        description = str(ds.get("SeriesDescription", "")).strip()
        number = ds.get("SeriesNumber")
        entries.append(f"SeriesNumber {number if number is not None else '(none)'}"
                       f"{f' {description!r}' if description else ''}, {len(members)} file"
                       f"{'s' if len(members) != 1 else ''}, SeriesInstanceUID {uid or '(none)'}")
    more = f"; and {len(groups) - _LISTED} more" if len(groups) > _LISTED else ""
    return "; ".join(entries) + more


def _frames(ds: Any) -> int:
    try:
        return int(ds.get("NumberOfFrames", 1) or 1)
    except (TypeError, ValueError):
        return 1


def _file_images(pydicom: Any, file: Path, notes: list[str]) -> tuple[list[_Image], Any]:
    """The frames of a multi-frame file, and its header."""
    ds = _read(pydicom, file, file.name, notes, pixels=False)
    if "Rows" not in ds or "Columns" not in ds:
        raise ValueError(f"{file.name}: expected a DICOM image, found no image attributes (Rows, Columns) "
                         f"({str(ds.get('SOPClassUID', 'unknown SOP class'))})")
    if _frames(ds) == 1:
        raise ValueError(f"{file.name}: a single {ds.get('Columns')}x{ds.get('Rows')} DICOM slice, not a volume; "
                         f"pass its folder ({file.parent}) to read its series")
    return _frame_images(pydicom, file, file.name, ds, notes), ds


def _numbers(value: Any, count: int) -> np.ndarray | None:
    """A multi-valued DICOM attribute as `count` finite floats, or None where absent or malformed."""
    if value is None:
        return None
    try:
        numbers = np.asarray([float(v) for v in _items(value)], dtype=np.float64)
    except (TypeError, ValueError):
        return None
    return numbers if numbers.size == count and np.all(np.isfinite(numbers)) else None


def _written(value: Any) -> str:
    """A multi-valued DICOM attribute as a header writes it, values separated by backslashes."""
    return "" if value is None else "\\".join(str(v) for v in _items(value))


def _geometry(position: Any, orientation: Any, spacing: Any) -> dict[str, Any]:
    """The geometry fields of an _Image, of its ImagePositionPatient, ImageOrientationPatient and
    PixelSpacing values."""
    return {"position": _numbers(position, 3), "orientation": _numbers(orientation, 6),
            "pixel_spacing": _numbers(spacing, 2),
            "written": {"ImagePositionPatient": _written(position), "ImageOrientationPatient": _written(orientation),
                        "PixelSpacing": _written(spacing)}}


def _not_given(images: list[_Image], name: str, count: int) -> str:
    """Why no image gives a valid `name`: that none gives it, or that the first one written is
    malformed (not `count` finite numbers), quoted."""
    malformed = next((image for image in images if image.written[name]), None)
    return f"the slices give no {name}" if malformed is None else \
        _malformed(name, malformed.written[name], malformed.label, count)


def _malformed(name: str, written: str, label: str, count: int) -> str:
    quoted = written if len(written) <= _QUOTED else written[:_QUOTED - 3] + "..."
    return f'{name} "{quoted}" of {label} is malformed (expected {count} finite numbers)'


def _items(value: Any) -> list[Any]:
    return [value] if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__") else list(value)


def _scalar(value: Any, default: float) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        return default
    return number if math.isfinite(number) else default


def _instance(ds: Any) -> int | None:
    try:
        return int(ds.get("InstanceNumber"))
    except (TypeError, ValueError):
        return None


def _pixels(pydicom: Any, file: Path, label: str, notes: list[str]) -> Callable[[], np.ndarray]:
    """Reads `file` again, whole, and decodes its stored values (for want of memory, the headers
    of a folder were read without them)."""
    return lambda: _decoded(pydicom, _read(pydicom, file, label, notes, pixels=True), label)


def _decoded(pydicom: Any, ds: Any, label: str) -> np.ndarray:
    """The stored values of the dataset `ds`, read whole; where they do not decode, an error
    naming the transfer syntax and the package to install."""
    try:
        return ds.pixel_array
    except Exception as e:
        syntax = _syntax(ds)
        plugin = _PLUGINS.get(str(syntax), _GDCM)
        if _no_decoder(pydicom, syntax):
            raise ValueError(f"{label}: cannot decode its pixel data: {_syntax_name(syntax)} needs a decoder plugin "
                             f"of pydicom's, and none is installed ({plugin})") from None
        hint = f"; {plugin}" if str(syntax) in _PLUGINS else ""
        raise ValueError(f"{label}: cannot decode its pixel data ({_syntax_name(syntax)}: {_text(e)}){hint}") from None


def _syntax(ds: Any) -> Any:
    return getattr(getattr(ds, "file_meta", None), "TransferSyntaxUID", None)


def _syntax_name(syntax: Any) -> str:
    return getattr(syntax, "name", str(syntax)) if syntax is not None else "unknown transfer syntax"


def _no_decoder(pydicom: Any, syntax: Any) -> bool:
    """Whether `syntax` is a compressed transfer syntax that pydicom knows and that none of its
    installed plugins decodes."""
    try:
        return bool(syntax.is_compressed) and not pydicom.pixels.get_decoder(syntax).is_available
    except Exception:  # a syntax pydicom has no decoder for at all, or a malformed UID
        return False


def _check_monochrome(ds: Any, label: str) -> None:
    samples = int(ds.get("SamplesPerPixel", 1) or 1)
    if samples != 1:
        raise ValueError(f"{label}: expected grayscale samples (SamplesPerPixel 1), got {samples} "
                         f"({ds.get('PhotometricInterpretation', 'colour')})")


def _slice_image(pydicom: Any, file: Path, label: str, ds: Any, notes: list[str]) -> _Image:
    _check_monochrome(ds, label)
    return _Image(label=label, **_geometry(ds.get("ImagePositionPatient"), ds.get("ImageOrientationPatient"),
                                           ds.get("PixelSpacing")),
                  slope=_scalar(ds.get("RescaleSlope"), 1.0), intercept=_scalar(ds.get("RescaleIntercept"), 0.0),
                  instance=_instance(ds), declared_step=_declared_step(ds),
                  pixels=_pixels(pydicom, file, label, notes))


def _group_item(groups: Any, sequence: str) -> Any:
    """The first item of ``sequence`` in one functional-groups item, or None."""
    if groups is None:
        return None
    items = groups.get(sequence)
    return items[0] if items else None


def _frame_images(pydicom: Any, file: Path, label: str, ds: Any, notes: list[str]) -> list[_Image]:
    """The frames of a multi-frame file, with their functional groups' geometry."""
    _check_monochrome(ds, label)
    frames = _frames(ds)
    shared = (ds.get("SharedFunctionalGroupsSequence") or [None])[0]
    per_frame = list(ds.get("PerFrameFunctionalGroupsSequence") or [])
    if per_frame and len(per_frame) != frames:
        raise ValueError(f"{label}: NumberOfFrames is {frames} but PerFrameFunctionalGroupsSequence has "
                         f"{len(per_frame)} items")
    whole = [_read(pydicom, file, label, notes, pixels=True)]  # popped to decode: its bytes go then
    _check_frames(pydicom, whole[0], label, frames)
    decoded: list[np.ndarray] = []

    def frame_pixels(k: int) -> Callable[[], np.ndarray]:
        def get() -> np.ndarray:
            if not decoded:
                data = _decoded(pydicom, whole.pop(), label)
                if data.ndim != 3 or data.shape[0] != frames:
                    raise ValueError(f"{label}: expected {frames} frames of pixel data, got shape {data.shape}")
                decoded.append(data)
            return decoded[0][k]

        return get

    def attribute(k: int, sequence: str, name: str, top_level: bool = True) -> Any:
        """`name` from frame k's functional groups, else the shared ones, else the top level."""
        for groups in ((per_frame[k] if per_frame else None), shared):
            item = _group_item(groups, sequence)
            if item is not None and name in item:
                return item.get(name)
        return ds.get(name) if top_level else None

    images = []
    for k in range(frames):
        step = [_scalar(attribute(k, "PixelMeasuresSequence", name), 0.0)
                for name in ("SpacingBetweenSlices", "SliceThickness")]
        images.append(_Image(
            label=f"{label} frame {k + 1}",
            **_geometry(attribute(k, "PlanePositionSequence", "ImagePositionPatient", top_level=False),
                        attribute(k, "PlaneOrientationSequence", "ImageOrientationPatient"),
                        attribute(k, "PixelMeasuresSequence", "PixelSpacing")),
            slope=_scalar(attribute(k, "PixelValueTransformationSequence", "RescaleSlope"), 1.0),
            intercept=_scalar(attribute(k, "PixelValueTransformationSequence", "RescaleIntercept"), 0.0),
            instance=k, declared_step=next((s for s in step if s > 0), None), pixels=frame_pixels(k)))
    if any(image.position is not None for image in images):
        return images  # placed by their functional groups (a frame without a position: _stack refuses)
    # A legacy multi-frame image: one ImagePositionPatient for all, the frames a fixed step apart.
    origin = _numbers(ds.get("ImagePositionPatient"), 3)
    orientation = _unit_orientation(images[0].label, images[0].orientation) if images[0].orientation is not None \
        else np.asarray(_IDENTITY)
    step = images[0].declared_step
    if step is None:
        step = 1.0
        notes.append("the file gives no frame positions, SpacingBetweenSlices or SliceThickness; frames are "
                     "placed 1 apart")
    if origin is None:
        origin = np.zeros(3)
        written = _written(ds.get("ImagePositionPatient"))
        given = (_malformed("ImagePositionPatient", written, label, 3) if written else
                 "the file gives no ImagePositionPatient")
        notes.append(f"{given}; the first frame is placed at the origin 0 0 0")
    normal = np.cross(orientation[:3], orientation[3:])
    for k, image in enumerate(images):
        image.position = origin + k * step * normal
    return images


def _check_frames(pydicom: Any, ds: Any, label: str, frames: int) -> None:
    """Refuses a NumberOfFrames beyond the frames that the pixel data of `ds` holds, before
    anything runs per frame: a damaged header may declare millions for a few (and pydicom
    allocates all of them before it decodes the first compressed one)."""
    element = next((ds[name] for name in ("PixelData", "FloatPixelData", "DoubleFloatPixelData") if name in ds),
                   None)
    data = (element.value or b"") if element is not None else b""
    if element is not None and element.is_undefined_length:
        # Encapsulated: no fragment holds data of two frames (PS3.5 A.4), so the fragments after
        # the Basic Offset Table bound the frames, whatever each one decodes to.
        try:
            buffer = BytesIO(data)
            pydicom.encaps.parse_basic_offsets(buffer)
            held, _ = pydicom.encaps.parse_fragments(buffer)
        except Exception as e:
            raise ValueError(f"{label}: cannot decode its pixel data ({_syntax_name(_syntax(ds))}: "
                             f"{_text(e)})") from None
        found = f"at most {held} frames (its {held} compressed fragments)"
    else:  # in bits: frames of BitsAllocated 1 are packed, each need not start a byte
        rows, columns, bits = (int(ds.get(name) or 0) for name in ("Rows", "Columns", "BitsAllocated"))
        frame = rows * columns * bits  # SamplesPerPixel is 1 (_check_monochrome)
        held = len(data) * 8 // frame if frame else 0
        found = f"{held} frames of {columns}x{rows} {bits}-bit samples ({len(data)} bytes)"
    if held < frames:
        raise ValueError(f"{label}: NumberOfFrames is {frames} but its pixel data holds {found}")


def _declared_step(ds: Any) -> float | None:
    """The slice step a header declares: SpacingBetweenSlices, else SliceThickness."""
    for name in ("SpacingBetweenSlices", "SliceThickness"):
        step = _scalar(ds.get(name), 0.0)
        if step > 0:
            return step
    return None


def _stack(name: str, images: list[_Image], notes: list[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The images ordered into a volume, with its index-to-world transform."""
    if len(images) < 2:
        only = images[0].label if images else name
        raise ValueError(f"{only}: a single DICOM slice, not a volume (a volume needs 2 slices or more)")
    orientation, pixel_spacing = _common_plane(images, notes)
    row, column = orientation[:3], orientation[3:]
    normal = np.cross(row, column)
    images, positions = _ordered(images, normal, notes)
    slice_step = (positions[-1] - positions[0]) / (len(images) - 1)
    matrix = np.column_stack([row * pixel_spacing[1], column * pixel_spacing[0], slice_step])
    return _samples(images), matrix, positions[0]


def _given_by_all(images: list[_Image], attribute: str, what: str) -> _Image | None:
    """The first image that gives `attribute`; None where none does; an error where some do not."""
    having = [image for image in images if getattr(image, attribute) is not None]
    if having and len(having) != len(images):
        lacking = next(image for image in images if getattr(image, attribute) is None)
        raise ValueError(f"{lacking.label}: no valid {what}, which {having[0].label} gives (a volume needs it of "
                         "every slice or of none)")
    return having[0] if having else None


def _unit_orientation(label: str, orientation: np.ndarray) -> np.ndarray:
    """ImageOrientationPatient with both directions normalised; an error where they are not
    unit (beyond round-off) or not orthogonal."""
    row, column = orientation[:3], orientation[3:]
    lengths = np.linalg.norm(row), np.linalg.norm(column)
    if (abs(lengths[0] - 1) > _UNIT_TOL or abs(lengths[1] - 1) > _UNIT_TOL
            or abs(float(np.dot(row, column))) > _UNIT_TOL):
        raise ValueError(f"{label}: ImageOrientationPatient {_text_of(orientation)} is not two orthogonal unit "
                         "directions")
    return np.concatenate([row / lengths[0], column / lengths[1]])


def _common_plane(images: list[_Image], notes: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """The orientation (normalised) and pixel spacing that every image must share."""
    first = _given_by_all(images, "orientation", "ImageOrientationPatient")
    if first is None:
        orientation = np.asarray(_IDENTITY)
        notes.append(f"{_not_given(images, 'ImageOrientationPatient', 6)}; axial slices (rows along x, columns "
                     "along y) are assumed")
    else:
        orientation = first.orientation
        for image in images:
            if np.max(np.abs(image.orientation - orientation)) > _ORIENTATION_TOL:
                raise ValueError(f"{image.label}: expected the orientation {_text_of(orientation)} of {first.label}, "
                                 f"got {_text_of(image.orientation)} (a localizer among the slices? a volume needs "
                                 "parallel slices)")
        orientation = _unit_orientation(first.label, orientation)
    first = _given_by_all(images, "pixel_spacing", "PixelSpacing")
    if first is None:
        notes.append(f"{_not_given(images, 'PixelSpacing', 2)}; the pixels are placed 1 apart")
        return orientation, np.ones(2)
    given = first.pixel_spacing
    for image in images:
        if not np.allclose(image.pixel_spacing, given, rtol=1e-6):
            raise ValueError(f"{image.label}: expected the PixelSpacing {_text_of(given)} of {first.label}, got "
                             f"{_text_of(image.pixel_spacing)}")
    if np.any(given == 0):
        raise ValueError(f"{first.label}: PixelSpacing {_text_of(given)}: expected positive spacings")
    if np.any(given < 0):
        notes.append(f"PixelSpacing {_text_of(given)} is negative; its magnitude is used")
    return orientation, np.abs(given)


def _ordered(images: list[_Image], normal: np.ndarray, notes: list[str]) -> tuple[list[_Image], np.ndarray]:
    """The images in ascending order along the normal, and their positions (n, 3)."""
    if _given_by_all(images, "position", "ImagePositionPatient") is not None:
        images = sorted(images, key=lambda image: float(np.dot(image.position, normal)))
        positions = np.stack([image.position for image in images])
    else:
        instances = [image.instance for image in images]
        if None in instances or len(set(instances)) != len(images):
            raise ValueError(f"{images[0].label}: no valid ImagePositionPatient, and the slices' InstanceNumbers do "
                             "not order them (missing or repeated)")
        given = _not_given(images, "ImagePositionPatient", 3)
        images = sorted(images, key=lambda image: image.instance)
        step = images[0].declared_step
        source = "SpacingBetweenSlices or SliceThickness" if step is not None else "for want of a declared step"
        step = step if step is not None else 1.0
        notes.append(f"{given}; they are ordered by InstanceNumber and placed {step:g} apart ({source}) from the "
                     "origin 0 0 0")
        positions = np.arange(len(images))[:, None] * step * normal
    along = positions @ normal
    steps = np.diff(along)
    scale = max(1.0, float(np.max(np.abs(along))))
    for k, gap in enumerate(steps):
        if gap <= _SAME_POSITION * scale:
            raise ValueError(f"{images[k + 1].label}: lies at the position of {images[k].label} "
                             f"({_text_of(positions[k])}): several echoes, phases or time points in one series? "
                             "a volume needs one slice per position")
    slice_step = (positions[-1] - positions[0]) / (len(images) - 1)
    even = positions[0] + np.arange(len(images))[:, None] * slice_step
    if np.max(np.linalg.norm(positions - even, axis=1)) > _SPACING_TOL * float(np.linalg.norm(slice_step)):
        mean = (along[-1] - along[0]) / (len(images) - 1)
        notes.append(f"the slices are unevenly spaced ({float(steps.min()):g} to {float(steps.max()):g} apart along "
                     f"the normal: a missing slice?); they are placed at their mean spacing {mean:g}")
    return images, positions


def _samples(images: list[_Image]) -> np.ndarray:
    """The images' modality values, (nz, ny, nx), decoded one by one into one array."""
    stored = None
    for k, image in enumerate(images):
        plane = image.pixels()
        if plane.ndim != 2:
            raise ValueError(f"{image.label}: expected one 2-D grayscale image, got pixel data of shape {plane.shape}")
        if stored is None:
            stored = np.empty((len(images), *plane.shape), dtype=plane.dtype)
        elif plane.shape != stored.shape[1:]:
            raise ValueError(f"{image.label}: expected a {stored.shape[2]}x{stored.shape[1]} image like "
                             f"{images[0].label}, got {plane.shape[1]}x{plane.shape[0]}")
        elif plane.dtype != stored.dtype:
            # Slices may differ in BitsAllocated or PixelRepresentation. A viewer shows each slice's
            # own values, so the stack widens to a type that holds all of them exactly (uint8 and
            # uint16: uint16; uint16 and int16: int32) rather than wrap them into the first's type.
            wider = np.result_type(stored.dtype, plane.dtype)
            if wider.kind == "f" and any(t.kind in "iu" and t.itemsize == 8 for t in (stored.dtype, plane.dtype)):
                raise ValueError(f"{image.label}: expected samples that one type holds exactly with those of the "
                                 f"slices before it (from {images[0].label}, held as {stored.dtype}), got "
                                 f"{plane.dtype} (float64 rounds 64-bit integers)")
            if wider != stored.dtype:  # once per new type, not per slice
                stored = stored.astype(wider)
        stored[k] = plane
    return _modality(stored, np.asarray([i.slope for i in images]), np.asarray([i.intercept for i in images]))


def _text_of(values: np.ndarray) -> str:
    return " ".join(f"{v:g}" for v in values)


def _modality(stored: np.ndarray, slopes: np.ndarray, intercepts: np.ndarray) -> np.ndarray:
    """The modality LUT: stored * slope + intercept per slice, integer where that is exact."""
    integral = stored.dtype.kind in "iu" and np.all(slopes == 1) and np.all(intercepts == np.round(intercepts))
    if integral and np.all(intercepts == 0) and stored.dtype in (np.uint8, np.int16, np.uint16):
        return stored  # already one of the narrow types (a widened stack, say int32, is narrowed below)
    if integral:
        shift = [int(v) for v in intercepts]  # Python integers: no overflow, however large
        flat = stored.reshape(len(stored), -1)
        lo = min(int(m) + c for m, c in zip(flat.min(axis=1), shift))
        hi = max(int(m) + c for m, c in zip(flat.max(axis=1), shift))
        for dtype in (np.uint8, np.int16, np.uint16, np.int32):
            info = np.iinfo(dtype)
            if info.min <= lo and hi <= info.max:
                # Integer addition wraps modulo 2^bits, so the sum is exact in `dtype` wherever the
                # true sum fits it, even where a stored value or an intercept alone does not
                # (uint16 40000 - 30000 in int16): no wider temporary array is needed.
                values = stored.astype(dtype)
                wrapped = np.asarray([c % 2**info.bits for c in shift], dtype=np.uint64)
                with np.errstate(over="ignore"):
                    values += wrapped.astype(dtype)[:, None, None]
                return values
    return stored.astype(np.float64) * slopes[:, None, None] + intercepts[:, None, None]
