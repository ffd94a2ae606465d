"""DICOM volumes: a folder of slices (a CT or MR series) or one multi-frame file. waveiso.formats
imports pydicom and calls read_dicom with it; this module chooses the series, orders its slices
and works out their geometry.

Which files. In a folder, every file with the DICOM preamble ("DICM" at byte 128), and every
.dcm/.dicom file, is read (scanners and PACS exports name slices IM0001, 1.2.840..., or anything
else); objects without pixel data (a DICOMDIR, reports) are passed over. Sub-folders are not
searched; a file without pixel data that may be a slice cut short is refused. The images of a folder
are grouped by SeriesInstanceUID: one series is the volume; of several, ``series`` (``dataset=``,
``--dataset``) names one by its SeriesInstanceUID or SeriesNumber, and without it the error lists
them. A single file is read alone when it holds several frames (an enhanced CT/MR image); a file of
one slice is refused with the folder to pass instead.

Order and geometry. Slices are ordered along the normal of their ImageOrientationPatient (the
cross product of its row and column directions) by the projection of their
ImagePositionPatient, as DICOM readers do, not by file name or InstanceNumber, which need not
follow the anatomy. The index-to-world transform has columns PixelSpacing[1] times the row
direction (x: along a row), PixelSpacing[0] times the column direction (y: down the columns)
and the step from one slice position to the next (z); its translation is the first slice's
position. waveiso.formats then applies its header-geometry rule to it (an axis-aligned grid
keeps every sample's world position; a coronal, sagittal, oblique or gantry-tilted one has its
rotation dropped, with a FormatWarning). World coordinates are DICOM's patient coordinates (LPS,
in mm), not NIfTI's RAS. Slices must share their size, orientation and pixel spacing, and no two
may lie at the same position (several echoes or time points in one series); unevenly spaced
slices (a missing one) are placed at their mean spacing, with a FormatWarning, since a volume
is a regular grid. Multi-frame files take the same attributes per frame from their functional
groups (per-frame, else shared), or, lacking those, from the top level with frames
SpacingBetweenSlices (else SliceThickness) apart along the normal. Without ImagePositionPatient
single-frame slices are ordered by InstanceNumber, the same way apart; missing geometry
otherwise defaults to spacing 1 and the identity orientation, each with a FormatWarning.

Samples. The stored values go through each slice's RescaleSlope and RescaleIntercept (CT's
Hounsfield units) as the modality LUT of the standard says. With slope 1 and whole-number
intercepts the result stays integer, in the narrowest of uint8, int16, uint16 and int32 that
holds it; otherwise it is float64. Colour images (SamplesPerPixel > 1) are refused. Compressed
pixel data (JPEG, JPEG-LS, JPEG 2000) needs pydicom's decoder plugins (e.g. pylibjpeg); without
them the error names the file and its transfer syntax.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

__all__ = ["dicom_files", "is_dicom_file", "read_dicom"]

_EXTENSIONS = (".dcm", ".dicom")
_LISTED = 12  # series named in an error message, at most
# Orientations closer than this (direction cosines) are the same; DICOM writes them as decimal
# strings of at most 16 characters, so equal orientations may differ in the last digits.
_ORIENTATION_TOL = 1e-4
# Slice steps within this fraction of the mean are even (decimal round-off of the positions);
# a missing slice is a whole step off.
_SPACING_TOL = 1e-2
_IDENTITY = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
_DICOMDIR = "1.2.840.10008.1.3.10"  # Media Storage Directory Storage
# A volume: its samples (nz, ny, nx), the matrix and translation that map index (x, y, z) to
# world, and notes on what the headers left to defaults.
_Volume = tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]


def is_dicom_file(path: Path) -> bool:
    """A regular file with the DICOM preamble, or named .dcm/.dicom."""
    if not path.is_file():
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
    slope: float
    intercept: float
    instance: int | None
    declared_step: float | None  # SpacingBetweenSlices, else SliceThickness: for want of positions
    pixels: Callable[[], np.ndarray]  # the stored values, (rows, columns)


def read_dicom(pydicom: Any, path: Path, series: str | None) -> _Volume:
    """The volume of the DICOM folder or multi-frame file ``path`` (see above)."""
    if path.is_dir():
        images, notes = _folder_images(pydicom, path, series)
    else:
        images, notes = _file_images(pydicom, path)
    array, matrix, translation, geometry_notes = _stack(path.name, images)
    return array, matrix, translation, notes + geometry_notes


def _read(pydicom: Any, file: Path, label: str) -> Any:
    try:  # force: a .dcm file without the preamble (older writers) is still DICOM
        return pydicom.dcmread(str(file), force=True)
    except Exception as e:
        raise ValueError(f"{label}: not a readable DICOM file ({_text(e)})") from None


def _text(e: BaseException) -> str:
    return str(e).strip().replace("\n", " ") or type(e).__name__


def _folder_images(pydicom: Any, folder: Path, series: str | None) -> tuple[list[_Image], list[str]]:
    files = dicom_files(folder)
    if not files:
        raise ValueError(f"{folder}: expected a folder of DICOM files (or of .tif/.tiff slices), found none")
    groups: dict[str, list[tuple[Path, Any]]] = {}
    others = []
    for file in files:
        ds = _read(pydicom, file, f"{folder.name}/{file.name}")
        if "PixelData" in ds:
            groups.setdefault(str(ds.get("SeriesInstanceUID", "")), []).append((file, ds))
        else:
            others.append((file, ds))
    for file, ds in others:
        _check_not_an_image(f"{folder.name}/{file.name}", ds, groups)
    if not groups:
        raise ValueError(f"{folder.name}: expected DICOM images, found {len(files)} DICOM files without pixel data "
                         "(a DICOMDIR? pass the folder that holds a series' slices)")
    if series is not None:
        chosen = [uid for uid, members in groups.items()
                  if series in (uid, str(members[0][1].get("SeriesNumber", "")))]
        if len(chosen) != 1:
            found = "none" if not chosen else f"{len(chosen)} with that SeriesNumber"
            raise ValueError(f"{folder.name}: expected one series with SeriesInstanceUID or SeriesNumber {series!r}, "
                             f"found {found} ({_listing(groups)})")
        members = groups[chosen[0]]
    elif len(groups) > 1:
        raise ValueError(f"{folder.name}: holds {len(groups)} series ({_listing(groups)}); pass dataset= "
                         "(--dataset) with the SeriesNumber or SeriesInstanceUID of the one to read")
    else:
        members = next(iter(groups.values()))
    multi = [file for file, ds in members if _frames(ds) > 1]
    if multi and len(members) > 1:
        raise ValueError(f"{folder.name}/{multi[0].name}: a series mixes multi-frame and other files "
                         f"({len(members)} files); pass the multi-frame file itself")
    if multi:
        return _frame_images(f"{folder.name}/{multi[0].name}", members[0][1])
    return [_slice_image(f"{folder.name}/{file.name}", ds) for file, ds in members], []


def _check_not_an_image(label: str, ds: Any, groups: dict[str, list[tuple[Path, Any]]]) -> None:
    """Pass over a DICOMDIR or an object of another series without image attributes (a report,
    a presentation state); refuse anything else without pixel data. pydicom reads a truncated
    file without complaint, as far as it goes, so a slice cut short before its pixel data looks
    like such an object: it still has its series's UID, or, cut before that, no series at all."""
    meta = getattr(ds, "file_meta", None)
    if getattr(meta, "MediaStorageSOPClassUID", None) == _DICOMDIR or "DirectoryRecordSequence" in ds:
        return
    series = ds.get("SeriesInstanceUID")
    if series is not None and str(series) not in groups and "Rows" not in ds:
        return
    raise ValueError(f"{label}: a DICOM file without pixel data, "
                     f"{'in the series of the images' if series is not None else 'without a series'} "
                     "(a truncated file?)")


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


def _file_images(pydicom: Any, file: Path) -> tuple[list[_Image], list[str]]:
    ds = _read(pydicom, file, file.name)
    if "PixelData" not in ds:
        raise ValueError(f"{file.name}: expected a DICOM image, found no pixel data "
                         f"({str(ds.get('SOPClassUID', 'unknown SOP class'))})")
    if _frames(ds) == 1:
        raise ValueError(f"{file.name}: a single {ds.get('Columns')}x{ds.get('Rows')} DICOM slice, not a volume; "
                         f"pass its folder ({file.parent}) to read its series")
    return _frame_images(file.name, ds)


def _numbers(value: Any, count: int) -> np.ndarray | None:
    """A multi-valued DICOM attribute as `count` finite floats, or None where absent or malformed."""
    if value is None:
        return None
    items = [value] if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__") else list(value)
    try:
        numbers = np.asarray([float(v) for v in items], dtype=np.float64)
    except (TypeError, ValueError):
        return None
    return numbers if numbers.size == count and np.all(np.isfinite(numbers)) else None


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


def _pixels(ds: Any, label: str) -> Callable[[], np.ndarray]:
    """Decodes the stored values once, then drops the encoded bytes and pydicom's cached array."""
    def decode() -> np.ndarray:
        try:
            data = ds.pixel_array
        except Exception as e:
            syntax = getattr(getattr(ds, "file_meta", None), "TransferSyntaxUID", None)
            name = getattr(syntax, "name", str(syntax)) if syntax is not None else "unknown transfer syntax"
            raise ValueError(f"{label}: cannot decode its pixel data ({name}: {_text(e)})") from None
        del ds.PixelData
        return data

    return decode


def _check_monochrome(ds: Any, label: str) -> None:
    samples = int(ds.get("SamplesPerPixel", 1) or 1)
    if samples != 1:
        raise ValueError(f"{label}: expected grayscale samples (SamplesPerPixel 1), got {samples} "
                         f"({ds.get('PhotometricInterpretation', 'colour')})")


def _slice_image(label: str, ds: Any) -> _Image:
    _check_monochrome(ds, label)
    return _Image(label=label, position=_numbers(ds.get("ImagePositionPatient"), 3),
                  orientation=_numbers(ds.get("ImageOrientationPatient"), 6),
                  pixel_spacing=_numbers(ds.get("PixelSpacing"), 2),
                  slope=_scalar(ds.get("RescaleSlope"), 1.0), intercept=_scalar(ds.get("RescaleIntercept"), 0.0),
                  instance=_instance(ds), declared_step=_declared_step(ds), pixels=_pixels(ds, label))


def _group_item(groups: Any, sequence: str) -> Any:
    """The first item of ``sequence`` in one functional-groups item, or None."""
    if groups is None:
        return None
    items = groups.get(sequence)
    return items[0] if items else None


def _frame_images(label: str, ds: Any) -> tuple[list[_Image], list[str]]:
    """The frames of a multi-frame file, with their functional groups' geometry."""
    _check_monochrome(ds, label)
    frames = _frames(ds)
    shared = (ds.get("SharedFunctionalGroupsSequence") or [None])[0]
    per_frame = list(ds.get("PerFrameFunctionalGroupsSequence") or [])
    if per_frame and len(per_frame) != frames:
        raise ValueError(f"{label}: NumberOfFrames is {frames} but PerFrameFunctionalGroupsSequence has "
                         f"{len(per_frame)} items")
    decoded: list[np.ndarray] = []

    def frame_pixels(k: int) -> Callable[[], np.ndarray]:
        def get() -> np.ndarray:
            if not decoded:
                data = _pixels(ds, label)()
                if data.ndim != 3 or data.shape[0] != frames:
                    raise ValueError(f"{label}: expected {frames} frames of pixel data, got shape {data.shape}")
                decoded.append(data)
            return decoded[0][k]

        return get

    def attribute(k: int, sequence: str, name: str) -> Any:
        for groups in ((per_frame[k] if per_frame else None), shared):
            item = _group_item(groups, sequence)
            if item is not None and name in item:
                return item.get(name)
        return None

    images = []
    for k in range(frames):
        slope = attribute(k, "PixelValueTransformationSequence", "RescaleSlope")
        intercept = attribute(k, "PixelValueTransformationSequence", "RescaleIntercept")
        images.append(_Image(
            label=f"{label} frame {k + 1}",
            position=_numbers(attribute(k, "PlanePositionSequence", "ImagePositionPatient"), 3),
            orientation=_numbers(attribute(k, "PlaneOrientationSequence", "ImageOrientationPatient")
                                 or ds.get("ImageOrientationPatient"), 6),
            pixel_spacing=_numbers(attribute(k, "PixelMeasuresSequence", "PixelSpacing") or ds.get("PixelSpacing"), 2),
            slope=_scalar(slope if slope is not None else ds.get("RescaleSlope"), 1.0),
            intercept=_scalar(intercept if intercept is not None else ds.get("RescaleIntercept"), 0.0),
            instance=k, declared_step=_declared_step(ds), pixels=frame_pixels(k)))
    notes: list[str] = []
    if all(image.position is None for image in images):
        # a legacy multi-frame image: frames stacked from the first position, a fixed step apart
        origin = _numbers(ds.get("ImagePositionPatient"), 3)
        step = _declared_step(ds)
        if step is None:
            step = 1.0
            notes.append("the file gives no frame positions, SpacingBetweenSlices or SliceThickness; frames are "
                         "placed 1 apart")
        orientation = images[0].orientation if images[0].orientation is not None else np.asarray(_IDENTITY)
        normal = np.cross(orientation[:3], orientation[3:])
        base = origin if origin is not None else np.zeros(3)
        for k, image in enumerate(images):
            image.position = base + k * step * normal
        if origin is None:
            notes.append("the file gives no ImagePositionPatient; the first frame is placed at the origin 0 0 0")
    return images, notes


def _declared_step(ds: Any) -> float | None:
    """The slice step a header declares: SpacingBetweenSlices, else SliceThickness."""
    for name in ("SpacingBetweenSlices", "SliceThickness"):
        step = _scalar(ds.get(name), 0.0)
        if step > 0:
            return step
    return None


def _stack(name: str, images: list[_Image]) -> _Volume:
    """The images ordered into a volume, with its index-to-world transform."""
    if len(images) < 2:
        only = images[0].label if images else name
        raise ValueError(f"{only}: a single DICOM slice, not a volume (a volume needs 2 slices or more)")
    orientation, pixel_spacing, notes = _common_plane(images)
    row, column = orientation[:3], orientation[3:]
    normal = np.cross(row, column)
    images, positions, order_notes = _ordered(images, normal)
    slice_step = (positions[-1] - positions[0]) / (len(images) - 1)
    matrix = np.column_stack([row * pixel_spacing[1], column * pixel_spacing[0], slice_step])
    return _samples(images), matrix, positions[0], notes + order_notes


def _common_plane(images: list[_Image]) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """The orientation and pixel spacing that every image must share."""
    notes: list[str] = []
    first = images[0]
    orientation = first.orientation
    if orientation is None:
        orientation = np.asarray(_IDENTITY)
        notes.append("the slices give no ImageOrientationPatient; axial slices (rows along x, columns along y) "
                     "are assumed")
    row, column = orientation[:3], orientation[3:]
    if (not np.isclose(np.linalg.norm(np.cross(row, column)), 1.0, atol=1e-3)
            or abs(float(np.dot(row, column))) > 1e-3):
        raise ValueError(f"{first.label}: ImageOrientationPatient {_text_of(orientation)} is not two orthogonal "
                         "unit directions")
    for image in images[1:]:
        if image.orientation is not None and np.max(np.abs(image.orientation - orientation)) > _ORIENTATION_TOL:
            raise ValueError(f"{image.label}: expected the orientation {_text_of(orientation)} of {first.label}, got "
                             f"{_text_of(image.orientation)} (a localizer among the slices? a volume needs "
                             "parallel slices)")
    pixel_spacing = first.pixel_spacing
    if pixel_spacing is None or np.any(pixel_spacing <= 0):
        pixel_spacing = np.ones(2)
        notes.append("the slices give no valid PixelSpacing; the pixels are placed 1 apart")
    for image in images[1:]:
        if image.pixel_spacing is not None and not np.allclose(image.pixel_spacing, pixel_spacing, rtol=1e-6):
            raise ValueError(f"{image.label}: expected the PixelSpacing {_text_of(pixel_spacing)} of {first.label}, "
                             f"got {_text_of(image.pixel_spacing)}")
    return orientation, pixel_spacing, notes


def _ordered(images: list[_Image], normal: np.ndarray) -> tuple[list[_Image], np.ndarray, list[str]]:
    """The images in ascending order along the normal, and their positions (n, 3)."""
    notes: list[str] = []
    if all(image.position is not None for image in images):
        images = sorted(images, key=lambda image: float(np.dot(image.position, normal)))
        positions = np.stack([image.position for image in images])
    else:
        instances = [image.instance for image in images]
        if None in instances or len(set(instances)) != len(images):
            missing = next(image for image in images if image.position is None)
            raise ValueError(f"{missing.label}: no ImagePositionPatient, and the slices' InstanceNumbers do not order "
                             "them (missing or repeated)")
        images = sorted(images, key=lambda image: image.instance)
        step = images[0].declared_step
        source = "SpacingBetweenSlices or SliceThickness" if step is not None else "for want of a declared step"
        step = step if step is not None else 1.0
        notes.append("the slices give no ImagePositionPatient; they are ordered by InstanceNumber and placed "
                     f"{step:g} apart ({source}) from the origin 0 0 0")
        positions = np.arange(len(images))[:, None] * step * normal
    along = positions @ normal
    steps = np.diff(along)
    for k, gap in enumerate(steps):
        if gap <= 1e-6 * max(1.0, float(np.max(np.abs(along)))):
            raise ValueError(f"{images[k + 1].label}: lies at the position of {images[k].label} "
                             f"({_text_of(positions[k])}): several echoes, phases or time points in one series? "
                             "a volume needs one slice per position")
    slice_step = (positions[-1] - positions[0]) / (len(images) - 1)
    mean = float(np.linalg.norm(slice_step))
    even = positions[0] + np.arange(len(images))[:, None] * slice_step
    if np.max(np.linalg.norm(positions - even, axis=1)) > _SPACING_TOL * mean:
        notes.append(f"the slices are unevenly spaced ({float(steps.min()):g} to {float(steps.max()):g} apart along "
                     f"the normal: a missing slice?); they are placed at their mean spacing {mean:g}")
    return images, positions, notes


def _samples(images: list[_Image]) -> np.ndarray:
    """The images' modality values, (nz, ny, nx): decoded one by one into one array, each file's
    encoded pixels released once decoded (a series is read with about one copy of it held)."""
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
        stored[k] = plane
    return _modality(stored, np.asarray([i.slope for i in images]), np.asarray([i.intercept for i in images]))


def _text_of(values: np.ndarray) -> str:
    return " ".join(f"{v:g}" for v in values)


def _modality(stored: np.ndarray, slopes: np.ndarray, intercepts: np.ndarray) -> np.ndarray:
    """The modality LUT: stored * slope + intercept per slice, integer where that is exact."""
    integral = stored.dtype.kind in "iu" and np.all(slopes == 1) and np.all(intercepts == np.round(intercepts))
    if not integral:
        return stored.astype(np.float64) * slopes[:, None, None] + intercepts[:, None, None]
    if np.all(intercepts == 0):
        return stored
    shift = [int(v) for v in intercepts]
    per_slice_min = stored.reshape(len(stored), -1).min(axis=1)
    per_slice_max = stored.reshape(len(stored), -1).max(axis=1)
    lo = min(int(m) + c for m, c in zip(per_slice_min, shift))
    hi = max(int(m) + c for m, c in zip(per_slice_max, shift))
    for dtype in (np.uint8, np.int16, np.uint16, np.int32, np.int64):
        info = np.iinfo(dtype)
        if info.min <= lo and hi <= info.max:
            break
    # Integer addition wraps modulo 2^bits, so the sum is exact in `dtype` wherever the true sum
    # fits it, even where a stored value or an intercept alone does not (uint16 40000 - 30000
    # in int16): no wider temporary array is needed.
    values = stored.astype(dtype)
    with np.errstate(over="ignore"):
        values += np.asarray(shift, dtype=np.int64).astype(dtype)[:, None, None]
    return values
