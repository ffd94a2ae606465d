"""waveiso.load / waveiso.read_file on DICOM series and multi-frame files, written here by pydicom
itself. The slices' samples are a function of their world position (VALUE), so every check of
order and geometry is one comparison: the value read at index (i, j, k) must be VALUE at
origin + spacing * (i, j, k), whatever order the files, slices and axes were written in.
Covered: ordering by position (not file name or InstanceNumber), flipped and permuted axes, the
modality rescale (integer and float, per slice), slices of different pixel types, several series
and dataset=, multi-frame files (functional groups, legacy, RLE), missing and malformed geometry,
and every refusal as a one-line ValueError that starts with the file or folder name; and the CLI
(info, render, outputs onto a slice)."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import cli, require_module

import waveiso
from waveiso.formats import FormatWarning, read_file, source_files

NX, NY, NZ = 6, 5, 4
PIXEL_SPACING = (0.5, 0.25)  # DICOM order: between rows (y), between columns (x)
STEP = 2.0  # between slices
FIRST = np.array([10.0, -20.0, 30.0])  # ImagePositionPatient of the slice nearest -normal
AXIAL = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
DICOMDIR = "1.2.840.10008.1.3.10"  # the SOP class of a DICOMDIR


@pytest.fixture
def pydicom():
    return require_module("pydicom")


def value(world: np.ndarray) -> np.ndarray:
    """The field every test samples: distinct integers at the grid's world points (all of
    whose coordinates are multiples of 1/4), within uint16 after the rescales used here."""
    x, y, z = np.moveaxis(np.asarray(world, dtype=np.float64), -1, 0)
    return 1000 + 4 * x + 40 * y + 400 * z


def grid(orientation=AXIAL, first=FIRST, step=STEP, pixel_spacing=PIXEL_SPACING, nz=NZ, ny=NY, nx=NX):
    """World positions (nz, ny, nx, 3) of the samples of slices of `orientation`, the k-th at
    first + k * step * normal."""
    row, col = np.asarray(orientation[:3]), np.asarray(orientation[3:])
    normal = np.cross(row, col)
    k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    return (first + i[..., None] * pixel_spacing[1] * row + j[..., None] * pixel_spacing[0] * col
            + k[..., None] * step * normal)


def dataset(pydicom, stored: np.ndarray, *, position=None, orientation=AXIAL, series="1.2.3.4",
            number=1, instance=1, slope=None, intercept=None, frames=None):
    """A CT image dataset holding `stored` (uint16, (rows, columns) or (frames, rows, columns))."""
    from pydicom.dataset import Dataset, FileMetaDataset
    from pydicom.uid import CTImageStorage, ExplicitVRLittleEndian, generate_uid

    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = CTImageStorage
    meta.MediaStorageSOPInstanceUID = generate_uid()
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    ds = Dataset()
    ds.file_meta = meta
    ds.SOPClassUID, ds.SOPInstanceUID = CTImageStorage, meta.MediaStorageSOPInstanceUID
    ds.Modality, ds.SeriesInstanceUID, ds.SeriesNumber, ds.InstanceNumber = "CT", series, number, instance
    ds.Rows, ds.Columns = stored.shape[-2:]
    ds.SamplesPerPixel, ds.PhotometricInterpretation = 1, "MONOCHROME2"
    ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 0
    if frames is not None:
        ds.NumberOfFrames = frames
    else:
        ds.PixelSpacing = list(PIXEL_SPACING)
        if orientation is not None:
            ds.ImageOrientationPatient = list(orientation)
        if position is not None:
            ds.ImagePositionPatient = [float(v) for v in position]
    if slope is not None:
        ds.RescaleSlope = slope
    if intercept is not None:
        ds.RescaleIntercept = intercept
    ds.PixelData = np.ascontiguousarray(stored, dtype=np.uint16).tobytes()
    return ds


def non_image(pydicom, sop_class: str, series: str | None = None):
    """A DICOM object without pixel data or image attributes: a DICOMDIR, a report (SR)."""
    from pydicom.dataset import Dataset, FileMetaDataset
    from pydicom.uid import ExplicitVRLittleEndian, generate_uid

    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID, meta.MediaStorageSOPInstanceUID = sop_class, generate_uid()
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    ds = Dataset()
    ds.file_meta = meta
    ds.SOPClassUID, ds.SOPInstanceUID = sop_class, meta.MediaStorageSOPInstanceUID
    if series is not None:
        ds.SeriesInstanceUID = series
    return ds


def typed(ds, stored: np.ndarray):
    """`ds` holding `stored` in its own type: BitsAllocated and PixelRepresentation to match."""
    ds.BitsAllocated = ds.BitsStored = 8 * stored.dtype.itemsize
    ds.HighBit, ds.PixelRepresentation = ds.BitsStored - 1, int(stored.dtype.kind == "i")
    ds.PixelData = np.ascontiguousarray(stored).tobytes()
    return ds


def write(ds, path: Path) -> Path:
    ds.save_as(str(path), enforce_file_format=True)
    return path


def write_series(pydicom, folder: Path, world: np.ndarray, *, order=None, names=None, rescale=(1, -1024),
                 field=value, **kwargs) -> np.ndarray:
    """One file per slice of `world` (nz, ny, nx, 3), written in `order` under `names`, of the
    modality values `field` (stored through `rescale`); slice k's InstanceNumber counts down, so
    that it never orders the slices. Returns the modality values."""
    folder.mkdir(exist_ok=True)
    slope, intercept = rescale
    values = field(world)
    stored = np.rint((values - intercept) / slope).astype(np.uint16)
    nz = world.shape[0]
    for n, k in enumerate(order if order is not None else range(nz)):
        name = names[n] if names is not None else f"IM{n:04d}"
        write(dataset(pydicom, stored[k], position=world[k, 0, 0], instance=nz - k, slope=slope,
                      intercept=intercept, **kwargs), folder / name)
    return values


def check_world(file, expected_value=value) -> None:
    """Every sample read equals VALUE at its world position origin + spacing * index."""
    nz, ny, nx = file.array.shape
    k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    world = np.asarray(file.origin) + np.stack([i, j, k], axis=-1) * np.asarray(file.spacing)
    np.testing.assert_allclose(file.array, expected_value(world), rtol=0, atol=1e-9)


def read_quietly(path, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error", FormatWarning)  # a test that expects no note fails on one
        return read_file(path, **kwargs)


# ---- series: order and geometry ------------------------------------------------------------------


def test01_axial_series_in_any_file_order(tmp_path: Path, pydicom) -> None:
    """Files written out of order, under names that sort neither way (some .dcm, most without an
    extension) and InstanceNumbers that count down: ordered by position, spaced by it."""
    names = ["b7", "IM10.dcm", "a2", "1.2.840.5", "IM9"]
    folder = tmp_path / "series"
    write_series(pydicom, folder, grid(nz=5), order=[3, 0, 4, 1, 2], names=names)
    (folder / "notes.txt").write_text("not DICOM: passed over")
    write(non_image(pydicom, DICOMDIR), folder / "DICOMDIR")  # passed over too,
    write(non_image(pydicom, "1.2.840.10008.5.1.4.1.1.88.11", series="9.9"), folder / "report")  # as is a report
    file = read_quietly(folder)
    assert file.format == "dicom-folder" and file.array.shape == (5, NY, NX)
    assert file.array.dtype == np.int16  # stored uint16 - 1024, whole numbers
    assert file.spacing == (PIXEL_SPACING[1], PIXEL_SPACING[0], STEP) and file.origin == tuple(FIRST)
    check_world(file)
    assert sorted(p.name for p in source_files(folder)) == sorted([*names, "DICOMDIR", "report"])


def test02_flipped_axes_keep_every_world_position(tmp_path: Path, pydicom) -> None:
    """Rows along -x, columns along -y, slices along +z (the normal of those two): the reader
    flips x and y and moves the origin to the far corner."""
    orientation = (-1.0, 0.0, 0.0, 0.0, -1.0, 0.0)
    write_series(pydicom, tmp_path / "s", grid(orientation), orientation=orientation)
    file = read_quietly(tmp_path / "s")
    assert file.spacing == (PIXEL_SPACING[1], PIXEL_SPACING[0], STEP)
    check_world(file)


def test03_slices_stacked_against_the_normal(tmp_path: Path, pydicom) -> None:
    """Positions that fall as the files go (feet first): still one ascending grid."""
    world = grid()[::-1]
    write_series(pydicom, tmp_path / "s", world)
    file = read_quietly(tmp_path / "s")
    assert file.origin == tuple(FIRST)
    check_world(file)


def test04_coronal_series_drops_the_rotation_with_a_warning(tmp_path: Path, pydicom) -> None:
    orientation = (1.0, 0.0, 0.0, 0.0, 0.0, -1.0)  # rows along x, columns down z: coronal
    world = grid(orientation)
    values = write_series(pydicom, tmp_path / "cor", world, orientation=orientation)
    with pytest.warns(FormatWarning, match=r"^cor: the header places the grid rotated or sheared"):
        file = read_file(tmp_path / "cor")
    assert file.spacing == (PIXEL_SPACING[1], PIXEL_SPACING[0], STEP)
    assert file.origin == tuple(world[0, 0, 0])
    np.testing.assert_array_equal(file.array, values)  # the samples as the grid holds them, unrotated


# ---- samples: the modality rescale ---------------------------------------------------------------


def test05_rescale_kinds(tmp_path: Path, pydicom) -> None:
    """Integer rescales stay integer in the narrowest type; a fractional slope gives float64; no
    rescale keeps the stored type."""
    def below_int16(world: np.ndarray) -> np.ndarray:
        return value(world) - 50000  # -35275 and less: int32 (which read_file makes float64, exactly)

    # (1, -30000): stored values beyond int16 whose sums fit it (computed in int16, wrapping)
    for rescale, field, dtype in (((1, 0), value, np.uint16), ((1, -1024), value, np.int16),
                                  ((1, -30000), value, np.int16),
                                  ((1, -40000), below_int16, np.int32), ((0.5, -3000.5), value, np.float64)):
        folder = tmp_path / f"r{rescale[0]}_{rescale[1]}"
        write_series(pydicom, folder, grid(), rescale=rescale, field=field)
        file = read_quietly(folder)
        assert file.stored_dtype == np.dtype(dtype).name, rescale
        check_world(file, field)


def test06_per_slice_rescale(tmp_path: Path, pydicom) -> None:
    """PET and some MR scanners give each slice its own slope."""
    folder = tmp_path / "pet"
    folder.mkdir()
    world = grid()
    values = value(world)
    for k in range(NZ):
        slope = 0.5 * (k + 1)
        stored = np.rint(values[k] / slope).astype(np.uint16)
        write(dataset(pydicom, stored, position=world[k, 0, 0], slope=slope, intercept=0), folder / f"{k}.dcm")
    file = read_quietly(folder)
    assert file.array.dtype == np.float64
    expected = np.stack([np.rint(values[k] / (0.5 * (k + 1))) * (0.5 * (k + 1)) for k in range(NZ)])
    np.testing.assert_array_equal(file.array, expected)


# ---- several series ------------------------------------------------------------------------------


def test07_several_series_need_dataset(tmp_path: Path, pydicom) -> None:
    folder = tmp_path / "study"
    write_series(pydicom, folder, grid(), names=[f"a{k}" for k in range(NZ)], series="1.2.3.1", number=2)
    shifted = grid(first=FIRST + 100)
    write_series(pydicom, folder, shifted, names=[f"b{k}" for k in range(NZ)], series="1.2.3.2", number=3)
    with pytest.raises(ValueError) as e:
        read_file(folder)
    message = str(e.value)
    assert message.startswith("study: holds 2 series (SeriesNumber 2, 4 files, SeriesInstanceUID 1.2.3.1; "
                              "SeriesNumber 3, 4 files, SeriesInstanceUID 1.2.3.2); pass dataset="), message
    by_number = read_quietly(folder, dataset="2")
    check_world(by_number)
    assert by_number.dataset == "1.2.3.1"  # the series read, by the UID dataset= also takes
    assert by_number.description == "CT, SeriesNumber 2, 4 slices, Explicit VR Little Endian"
    by_uid = read_quietly(folder, dataset="1.2.3.2")
    assert by_uid.origin == tuple(FIRST + 100) and by_uid.dataset == "1.2.3.2"
    check_world(by_uid)
    with pytest.raises(ValueError, match=r"^study: expected one series with SeriesInstanceUID or SeriesNumber '7', "
                                         r"found none \(SeriesNumber 2"):
        read_file(folder, dataset="7")


# ---- multi-frame files ---------------------------------------------------------------------------


def enhanced(pydicom, path: Path, world: np.ndarray, order, *, shared_rescale=(1, -1024)) -> Path:
    """An enhanced multi-frame file whose frames are the slices of `world` in `order`, placed by
    their per-frame groups, with the orientation, pixel measures and rescale shared."""
    from pydicom.dataset import Dataset
    from pydicom.sequence import Sequence

    slope, intercept = shared_rescale
    stored = np.rint((value(world) - intercept) / slope).astype(np.uint16)[list(order)]
    ds = dataset(pydicom, stored, frames=len(order))
    measures, orient, transform = Dataset(), Dataset(), Dataset()
    measures.PixelSpacing, measures.SliceThickness = list(PIXEL_SPACING), STEP
    orient.ImageOrientationPatient = list(AXIAL)
    transform.RescaleSlope, transform.RescaleIntercept, transform.RescaleType = slope, intercept, "HU"
    shared = Dataset()
    shared.PixelMeasuresSequence = Sequence([measures])
    shared.PlaneOrientationSequence = Sequence([orient])
    shared.PixelValueTransformationSequence = Sequence([transform])
    ds.SharedFunctionalGroupsSequence = Sequence([shared])
    frames = []
    for k in order:
        position, item = Dataset(), Dataset()
        position.ImagePositionPatient = [float(v) for v in world[k, 0, 0]]
        item.PlanePositionSequence = Sequence([position])
        frames.append(item)
    ds.PerFrameFunctionalGroupsSequence = Sequence(frames)
    return write(ds, path)


def test08_enhanced_multi_frame_file(tmp_path: Path, pydicom) -> None:
    path = enhanced(pydicom, tmp_path / "scan.dcm", grid(), order=[2, 0, 3, 1])
    file = read_quietly(path)
    assert file.format == "dicom" and file.array.dtype == np.int16
    assert file.dataset is None and file.description == "CT, SeriesNumber 1, 4 frames, Explicit VR Little Endian"
    assert file.spacing == (PIXEL_SPACING[1], PIXEL_SPACING[0], STEP) and file.origin == tuple(FIRST)
    check_world(file)
    # in a folder of its own, it is the series
    (tmp_path / "f").mkdir()
    path.rename(tmp_path / "f" / "scan.dcm")
    check_world(read_quietly(tmp_path / "f"))


def test09_legacy_multi_frame_file_uses_the_declared_step(tmp_path: Path, pydicom) -> None:
    world = grid()
    ds = dataset(pydicom, (value(world)).astype(np.uint16), frames=NZ)
    ds.PixelSpacing, ds.ImageOrientationPatient = list(PIXEL_SPACING), list(AXIAL)
    ds.ImagePositionPatient, ds.SpacingBetweenSlices = [float(v) for v in FIRST], STEP
    file = read_quietly(write(ds, tmp_path / "nm.dcm"))
    assert file.array.dtype == np.uint16 and file.origin == tuple(FIRST)
    check_world(file)


# ---- missing geometry: defaults, each said -------------------------------------------------------


def test10_no_positions_orders_by_instance_number(tmp_path: Path, pydicom) -> None:
    folder = tmp_path / "sc"
    folder.mkdir()
    values = value(grid())
    for k in range(NZ):  # written in reverse, InstanceNumber k + 1: the order to follow
        ds = dataset(pydicom, values[k].astype(np.uint16), instance=k + 1)
        ds.SliceThickness = 3.0
        write(ds, folder / f"{NZ - k}.dcm")
    with pytest.warns(FormatWarning, match=r"ordered by InstanceNumber and placed 3 apart \(SpacingBetweenSlices or "
                                           r"SliceThickness\) from the origin 0 0 0"):
        file = read_file(folder)
    assert file.spacing == (PIXEL_SPACING[1], PIXEL_SPACING[0], 3.0) and file.origin == (0.0, 0.0, 0.0)
    np.testing.assert_array_equal(file.array, values)


def test11_uneven_slices_are_a_warning(tmp_path: Path, pydicom) -> None:
    """A missing slice: placed at the mean spacing, and said."""
    world = grid(nz=5)
    write_series(pydicom, tmp_path / "gap", world, order=[0, 1, 3, 4])
    with pytest.warns(FormatWarning, match=r"^gap: the slices are unevenly spaced \(2 to 4 apart along the normal: a "
                                           r"missing slice\?\); they are placed at their mean spacing 2\.66667$"):
        file = read_file(tmp_path / "gap")
    assert file.array.shape == (4, NY, NX)


# ---- refusals: one line, starting with the name --------------------------------------------------


def refusal(tmp_path: Path, pydicom, case: str) -> tuple[Path, str]:
    """A folder or file that must be refused, and the start of the message."""
    folder = tmp_path / "bad"
    world = grid()
    if case == "one slice file":
        write_series(pydicom, folder, world[:1])
        return folder / "IM0000", "IM0000: a single 6x5 DICOM slice, not a volume; pass its folder"
    if case == "one slice folder":
        write_series(pydicom, folder, world[:1])
        return folder, "bad/IM0000: a single DICOM slice, not a volume"
    if case == "two slices at one position":
        write_series(pydicom, folder, world[[0, 1, 1, 2]])
        return folder, "bad/IM0002: lies at the position of bad/IM0001 (10 -20 32): several echoes"
    if case == "a localizer":
        write_series(pydicom, folder, world)
        write(dataset(pydicom, np.zeros((NY, NX), np.uint16), position=FIRST, orientation=(1, 0, 0, 0, 0, -1)),
              folder / "scout")
        return folder, "bad/scout: expected the orientation 1 0 0 0 1 0 of bad/IM0000, got 1 0 0 0 0 -1"
    if case == "slices of two sizes":
        write_series(pydicom, folder, world)
        write(dataset(pydicom, np.zeros((NY + 1, NX), np.uint16), position=FIRST + [0, 0, 100]), folder / "big")
        return folder, "bad/big: expected a 6x5 image like bad/IM0000, got 6x6"
    if case == "colour":
        write_series(pydicom, folder, world)
        ds = dataset(pydicom, np.zeros((NY, NX * 3), np.uint16), position=FIRST + [0, 0, 100])
        ds.SamplesPerPixel, ds.PhotometricInterpretation, ds.PlanarConfiguration = 3, "RGB", 0
        write(ds, folder / "rgb")
        return folder, "bad/rgb: expected grayscale samples (SamplesPerPixel 1), got 3 (RGB)"
    if case == "compressed pixels that do not decode":
        from pydicom.uid import JPEGLSLossless

        write_series(pydicom, folder, world)
        ds = dataset(pydicom, np.zeros((NY, NX), np.uint16), position=FIRST + [0, 0, 100])
        ds.file_meta.TransferSyntaxUID = JPEGLSLossless
        ds.PixelData = pydicom.encaps.encapsulate([b"\xff\xd8 not a JPEG-LS stream \xff\xd9"])
        ds["PixelData"].VR = "OB"
        write(ds, folder / "jls")
        return folder, "bad/jls: cannot decode its pixel data (JPEG-LS Lossless Image Compression: "
    if case.startswith("a slice cut short"):
        # pydicom reads what there is without complaint: each cut must still be refused
        write_series(pydicom, folder, world)
        data = (folder / "IM0002").read_bytes()
        cut = {"in its pixels": len(data) - 10, "before its pixels": data.find(b"\xe0\x7f\x10\x00"),
               "in its header": 600, "before its series": 200}[case[18:]]
        (folder / "IM0002").write_bytes(data[:cut])
        return folder, {"in its pixels": "bad/IM0002: cannot decode its pixel data (Explicit VR Little Endian: ",
                        "before its pixels": "bad/IM0002: cannot decode its pixel data (Explicit VR Little Endian: "
                                             "The dataset has no 'Pixel Data'",
                        "in its header": "bad/IM0002: a DICOM file without image attributes (Rows, Columns), in the "
                                         "series of the images (a truncated file?)",
                        "before its series": "bad/IM0002: a DICOM file without image attributes (Rows, Columns), "
                                             "without a series (a truncated file?)"}[case[18:]]
    if case == "no images":
        folder.mkdir()
        write(non_image(pydicom, DICOMDIR), folder / "DICOMDIR")
        return folder, "bad: expected DICOM images, found 1 DICOM files without image data (a DICOMDIR?"
    if case == "a slice without a position":
        write_series(pydicom, folder, world)
        ds = dataset(pydicom, np.zeros((NY, NX), np.uint16))
        write(ds, folder / "IM9")
        return folder, "bad/IM9: no valid ImagePositionPatient, which bad/IM0000 gives (a volume needs it of every " \
                       "slice or of none)"
    if case == "the first slice without an orientation":
        write_series(pydicom, folder, world[1:])
        write(dataset(pydicom, np.zeros((NY, NX), np.uint16), position=world[0, 0, 0], orientation=None),
              folder / "A0")
        return folder, "bad/A0: no valid ImageOrientationPatient, which bad/IM0000 gives"
    if case == "directions not unit":
        write_series(pydicom, folder, world, orientation=(2.0, 0.0, 0.0, 0.0, 0.5, 0.0))
        return folder, "bad/IM0000: ImageOrientationPatient 2 0 0 0 0.5 0 is not two orthogonal unit directions"
    if case == "a TIFF beside a series":
        write_series(pydicom, folder, world)
        (folder / "screenshot.tif").write_bytes(b"II*\x00")  # the folder is refused before any file is read
        return folder, "bad: expected a folder of TIFF slices or of DICOM files, found both (1 TIFF file: " \
                       "screenshot.tif, 4 DICOM files: IM0000, IM0001, ...); move the ones that are not part of"
    if case == "64-bit integer slices beside signed ones":  # float64 would round them
        write_series(pydicom, folder, world)
        for n, stored in enumerate([np.full((NY, NX), 2**63 + 1, np.uint64), np.full((NY, NX), -1, np.int16)]):
            ds = dataset(pydicom, np.zeros((NY, NX), np.uint16), position=FIRST + [0, 0, 100 + STEP * n])
            write(typed(ds, stored), folder / f"t{n}")
        return folder, "bad/t1: expected samples that one type holds exactly with those of the slices before it " \
                       "(from bad/IM0000, held as uint64), got int16 (float64 rounds 64-bit integers)"
    if case.startswith("more frames declared than held"):  # refused at once, not after 3 million frames
        ds = dataset(pydicom, np.zeros((2, NY, NX), np.uint16), frames=2)
        compressed = case.endswith("compressed")
        if compressed:
            ds.compress(pydicom.uid.RLELossless)
        ds.NumberOfFrames = 3_000_000
        held = "at most 2 frames (its 2 compressed fragments)" if compressed else \
            "2 frames of 6x5 16-bit samples (120 bytes)"
        return write(ds, tmp_path / "mf.dcm"), f"mf.dcm: NumberOfFrames is 3000000 but its pixel data holds {held}"
    if case == "dataset on a multi-frame file":
        path = enhanced(pydicom, tmp_path / "mf.dcm", world, order=range(NZ))
        return path, "mf.dcm: dataset= (--dataset) is for Zarr stores, HDF5 files and DICOM folders"
    raise AssertionError(case)


CASES = ["one slice file", "one slice folder", "two slices at one position", "a localizer", "slices of two sizes",
         "colour", "compressed pixels that do not decode", "a slice cut short in its pixels",
         "a slice cut short before its pixels", "a slice cut short in its header",
         "a slice cut short before its series", "no images", "a slice without a position",
         "the first slice without an orientation", "directions not unit", "a TIFF beside a series",
         "64-bit integer slices beside signed ones", "more frames declared than held",
         "more frames declared than held, compressed", "dataset on a multi-frame file"]


@pytest.mark.parametrize("case", CASES)
def test12_refusals(tmp_path: Path, pydicom, case: str) -> None:
    path, start = refusal(tmp_path, pydicom, case)
    kwargs = {"dataset": "1"} if case == "dataset on a multi-frame file" else {}
    with pytest.raises(ValueError) as e:
        read_file(path, **kwargs)
    message = str(e.value)
    assert message.startswith(start) and "\n" not in message, message


def test13_missing_pydicom_names_the_package(tmp_path: Path, pydicom, monkeypatch: pytest.MonkeyPatch) -> None:
    write_series(pydicom, tmp_path / "s", grid())
    monkeypatch.setitem(sys.modules, "pydicom", None)  # import pydicom now raises ImportError
    with pytest.raises(ValueError, match=r"^s: reading DICOM files needs the Python package 'pydicom' "
                                         r"\(pip install pydicom, or pip install 'waveiso\[formats\]'\)$"):
        read_file(tmp_path / "s")


# ---- rendering and the command line --------------------------------------------------------------


def ball_series(pydicom, folder: Path) -> np.ndarray:
    """conftest-like ball, r² around the centre of a 16³ grid, as an axial CT series."""
    k, j, i = np.meshgrid(*(np.arange(16),) * 3, indexing="ij")
    r2 = np.minimum((i - 7.5) ** 2 + (j - 7.2) ** 2 + (k - 7.7) ** 2, 255).astype(np.uint16)
    folder.mkdir()
    for z in range(16):
        write(dataset(pydicom, r2[z], position=(0.0, 0.0, 2.0 * z), instance=z + 1), folder / f"{15 - z:02d}")
    return r2


def test14_renders_as_the_array_does(tmp_path: Path, pydicom) -> None:
    r2 = ball_series(pydicom, tmp_path / "ball")
    volume = waveiso.load(tmp_path / "ball")
    direct = waveiso.Volume(r2, spacing=(0.25, 0.5, 2.0))
    camera = waveiso.Camera.framing(direct, 48, 40)
    a = waveiso.Renderer(volume).render(camera, iso=30)
    b = waveiso.Renderer(direct).render(camera, iso=30)
    assert a.stats["hits"] >= 50
    np.testing.assert_array_equal(a.image, b.image)
    np.testing.assert_array_equal(a.depth, b.depth)


def test15_cli_info_render_and_a_slice_as_output(capsys: pytest.CaptureFixture, tmp_path: Path, pydicom) -> None:
    folder = tmp_path / "ball"
    ball_series(pydicom, folder)
    code, out, err = cli(capsys, "info", folder, "--json")
    assert code == 0 and err == "", err
    report = json.loads(out)
    assert report["format"] == "dicom-folder" and report["shape"] == [16, 16, 16]
    assert report["spacing"] == [0.25, 0.5, 2.0]
    assert report["dataset"] == "1.2.3.4" and report["description"].startswith("CT, SeriesNumber 1, 16 slices")
    code, out, err = cli(capsys, "info", folder)
    assert code == 0 and "\ndataset   1.2.3.4\nseries    CT, SeriesNumber 1, 16 slices, " in out, out
    code, out, err = cli(capsys, "render", folder, "--iso", 30, "--size", "16x12", "-o", tmp_path / "out.png",
                         "--json")
    assert code == 0 and err == "", err
    assert (tmp_path / "out.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads(out)["volume"]["dataset"] == "1.2.3.4"  # the series rendered, in --stats/--json
    before = (folder / "03").read_bytes()
    code, out, err = cli(capsys, "render", folder, "--iso", 30, "--size", "16x12", "-o", tmp_path / "o.png",
                         "--depth", folder / "03")
    assert code == 1 and "03" in err and not (tmp_path / "o.png").exists(), err
    assert (folder / "03").read_bytes() == before


# ---- what scanners and archives write: passed over, normalised, made sense of --------------------


def test16_files_without_file_meta_or_preamble(tmp_path: Path, pydicom) -> None:
    """Older writers: no preamble, no file meta header, implicit VR. pydicom reads the elements;
    the transfer syntax for the pixels is the encoding they were read in."""
    folder = tmp_path / "old"
    folder.mkdir()
    world = grid()
    stored = value(world).astype(np.uint16)
    for k in range(NZ):
        ds = dataset(pydicom, stored[k], position=world[k, 0, 0])
        del ds.file_meta
        ds.save_as(str(folder / f"IM{k}.dcm"), implicit_vr=True, little_endian=True, enforce_file_format=False)
    assert (folder / "IM0.dcm").read_bytes()[128:132] != b"DICM"
    check_world(read_quietly(folder))


def test17_junk_beside_a_series(tmp_path: Path, pydicom) -> None:
    """A Mac's ._ files and hidden files are not read; a .dcm file without any DICOM in it is
    passed over with a warning."""
    folder = tmp_path / "cd"
    write_series(pydicom, folder, grid())
    (folder / "._IM0000").write_bytes(b"\x00\x05\x16\x07 AppleDouble")
    write(dataset(pydicom, np.zeros((NY, NX), np.uint16), position=FIRST + [0, 0, 100]), folder / ".hidden.dcm")
    (folder / "thumb.dcm").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 4)
    with pytest.warns(FormatWarning, match=r"^cd: thumb\.dcm is passed over: no DICOM elements in it$"):
        file = read_file(folder)
    check_world(file)
    assert "thumb.dcm" in [p.name for p in source_files(folder)] and ".hidden.dcm" not in \
        [p.name for p in source_files(folder)]


def test18_geometry_as_scanners_write_it(tmp_path: Path, pydicom) -> None:
    """Direction cosines a little off unit length are normalised (the spacings stay exact);
    negative pixel spacings are taken by magnitude, with a warning; 1 µm slices 1 m from the
    origin are distinct positions."""
    orientation = (1.0009, 0.0, 0.0, 0.0, 0.9995, 0.0)
    write_series(pydicom, tmp_path / "a", grid(), orientation=orientation)
    file = read_quietly(tmp_path / "a")
    assert file.spacing == (PIXEL_SPACING[1], PIXEL_SPACING[0], STEP)

    folder = tmp_path / "neg"
    folder.mkdir()
    world = grid()
    for k in range(NZ):
        ds = dataset(pydicom, value(world[k]).astype(np.uint16), position=world[k, 0, 0])
        ds.PixelSpacing = [-PIXEL_SPACING[0], -PIXEL_SPACING[1]]
        write(ds, folder / f"{k}")
    with pytest.warns(FormatWarning, match=r"^neg: PixelSpacing -0\.5 -0\.25 is negative; its magnitude is used$"):
        file = read_file(folder)
    assert file.spacing == (PIXEL_SPACING[1], PIXEL_SPACING[0], STEP)

    thin = grid(first=np.array([0.0, 0.0, 1000.0]), step=1e-3)
    write_series(pydicom, tmp_path / "thin", thin)
    assert read_quietly(tmp_path / "thin").array.shape == (NZ, NY, NX)


def test19_series_numbers_and_uids(tmp_path: Path, pydicom) -> None:
    """A SeriesNumber written "02" is series 2; a UID that equals another series' number names its
    own series."""
    folder = tmp_path / "study"
    write_series(pydicom, folder, grid(), names=[f"a{k}" for k in range(NZ)], series="7", number="02")
    shifted = grid(first=FIRST + 100)
    write_series(pydicom, folder, shifted, names=[f"b{k}" for k in range(NZ)], series="1.2.9", number=7)
    assert read_quietly(folder, dataset="2").origin == tuple(FIRST)
    assert read_quietly(folder, dataset="7").origin == tuple(FIRST)  # the UID "7", not SeriesNumber 7
    assert read_quietly(folder, dataset="1.2.9").origin == tuple(FIRST + 100)


def test20_rescale_beyond_every_integer_type(tmp_path: Path, pydicom) -> None:
    folder = tmp_path / "big"
    write_series(pydicom, folder, grid(), rescale=(1, 0))
    for path in folder.iterdir():
        ds = pydicom.dcmread(path)
        ds.RescaleIntercept = "1e19"
        write(ds, path)
    file = read_quietly(folder)
    assert file.array.dtype == np.float64
    check_world(file, lambda w: value(w) + 1e19)


def test21_legacy_multi_frame_step_from_the_shared_groups(tmp_path: Path, pydicom) -> None:
    from pydicom.dataset import Dataset
    from pydicom.sequence import Sequence

    world = grid()
    ds = dataset(pydicom, value(world).astype(np.uint16), frames=NZ)
    ds.ImageOrientationPatient, ds.ImagePositionPatient = list(AXIAL), [float(v) for v in FIRST]
    measures, shared = Dataset(), Dataset()
    measures.PixelSpacing, measures.SliceThickness = list(PIXEL_SPACING), STEP
    shared.PixelMeasuresSequence = Sequence([measures])
    ds.SharedFunctionalGroupsSequence = Sequence([shared])
    check_world(read_quietly(write(ds, tmp_path / "mf.dcm")))


def test22_a_folder_named_dot(tmp_path: Path, pydicom, monkeypatch: pytest.MonkeyPatch) -> None:
    """Messages start with the folder's own name, also where it was given as "."."""
    write_series(pydicom, tmp_path / "here", grid()[[0, 1, 1]])
    monkeypatch.chdir(tmp_path / "here")
    with pytest.raises(ValueError, match=r"^here/IM0002: lies at the position of here/IM0001"):
        read_file(".")


def test23_a_real_ct_scan_as_a_series_renders_as_its_raw_file(tmp_path: Path, pydicom, shared_data: Path) -> None:
    """headsq (64x64x93 int16 CT, 3.2 x 3.2 x 1.5 mm) written as a shuffled series of CT slices
    in stored values with intercept -1024, read back, equals the raw file read with its spacing:
    the same samples, the same geometry, the same frame, pixel for pixel."""
    raw = read_file(shared_data / "headsq_64x64x93_int16.raw", spacing=(3.2, 3.2, 1.5))
    folder = tmp_path / "headsq"
    folder.mkdir()
    order = np.random.default_rng(23).permutation(raw.array.shape[0])
    for n, k in enumerate(order):
        ds = dataset(pydicom, (raw.array[k].astype(np.int32) + 1024).astype(np.uint16),
                     position=(0.0, 0.0, 1.5 * k), intercept=-1024, instance=n + 1)
        ds.PixelSpacing = [3.2, 3.2]
        write(ds, folder / f"{n:03d}.dcm")
    series = read_quietly(folder)
    assert series.array.dtype == raw.array.dtype == np.int16
    np.testing.assert_array_equal(series.array, raw.array)
    assert series.spacing == raw.spacing and series.origin == raw.origin
    camera = waveiso.Camera.framing(raw.volume(), 64, 48)
    iso = float(np.percentile(raw.array, 60))
    a = waveiso.Renderer(series.volume()).render(camera, iso=iso)
    b = waveiso.Renderer(raw.volume()).render(camera, iso=iso)
    assert a.stats["hits"] > 64 * 48 // 10
    np.testing.assert_array_equal(a.image, b.image)


# ---- compressed pixel data -----------------------------------------------------------------------

# The lossless transfer syntaxes scanners and archives write, by GDCM's name (gdcm.TransferSyntax).
COMPRESSIONS = ["JPEGLosslessProcess14_1", "JPEGLSLossless", "JPEG2000Lossless", "RLELossless"]


def recompress(gdcm, path: Path, syntax: str) -> None:
    """Rewrites the DICOM file `path` with its pixel data compressed as `syntax`, by GDCM."""
    reader = gdcm.ImageReader()
    reader.SetFileName(str(path))
    assert reader.Read(), path
    change = gdcm.ImageChangeTransferSyntax()
    change.SetTransferSyntax(gdcm.TransferSyntax(getattr(gdcm.TransferSyntax, syntax)))
    change.SetInput(reader.GetImage())
    assert change.Change(), syntax
    writer = gdcm.ImageWriter()
    writer.SetFileName(str(path))
    writer.SetFile(reader.GetFile())
    writer.SetImage(change.GetOutput())
    assert writer.Write(), path


@pytest.mark.parametrize("syntax", COMPRESSIONS)
def test24_compressed_series_decode_exactly(tmp_path: Path, pydicom, syntax: str) -> None:
    """A series whose slices are JPEG Lossless, JPEG-LS, JPEG 2000 or RLE compressed reads as
    the uncompressed one: every sample VALUE at its world position (the decoder plugin that
    waveiso[formats] installs, GDCM, at work; RLE pydicom decodes itself). Slices of 40x36:
    GDCM's JPEG 2000 encoder refuses images smaller than its resolution levels need."""
    gdcm = require_module("gdcm", "python-gdcm")
    folder = tmp_path / "series"
    write_series(pydicom, folder, grid(ny=36, nx=40), order=[2, 0, 3, 1])
    for file in folder.iterdir():
        recompress(gdcm, file, syntax)
    syntax_uid = pydicom.dcmread(folder / "IM0000").file_meta.TransferSyntaxUID
    assert syntax_uid.is_compressed
    file = read_quietly(folder)
    assert file.array.shape == (NZ, 36, 40) and file.array.dtype == np.int16
    assert file.description == f"CT, SeriesNumber 1, {NZ} slices, {syntax_uid.name}"  # as waveiso info says
    check_world(file)


def test25_slices_compressed_by_other_software(tmp_path: Path, pydicom) -> None:
    """pydicom's own test image (MR_small: 64x64 int16) as other software compressed it (JPEG-LS,
    JPEG 2000, RLE), stacked into series of three slices, reads sample for sample as the
    uncompressed image does: an encoder other than GDCM's, so the check does not rest on one
    library's round trip."""
    require_module("gdcm", "python-gdcm")
    from pydicom.data import get_testdata_file
    from pydicom.uid import generate_uid

    def stacked(name: str) -> Path:
        folder = tmp_path / name
        folder.mkdir()
        series = generate_uid()
        for k in range(3):
            ds = pydicom.dcmread(get_testdata_file(name))
            ds.SeriesInstanceUID, ds.InstanceNumber = series, k + 1
            ds.SOPInstanceUID = ds.file_meta.MediaStorageSOPInstanceUID = generate_uid()
            ds.ImagePositionPatient = [-84.0, -91.0, 6.5 + 2.5 * k]
            write(ds, folder / f"IM{k}")
        return folder

    plain = read_quietly(stacked("MR_small.dcm"))
    assert plain.array.shape == (3, 64, 64) and plain.spacing == (0.3125, 0.3125, 2.5)
    for name in ["MR_small_jpeg_ls_lossless.dcm", "MR_small_jp2klossless.dcm", "MR_small_RLE.dcm"]:
        compressed = read_quietly(stacked(name))
        assert pydicom.dcmread(compressed.path / "IM0").file_meta.TransferSyntaxUID.is_compressed
        np.testing.assert_array_equal(compressed.array, plain.array, err_msg=name)
        assert (compressed.spacing, compressed.origin) == (plain.spacing, plain.origin)


def test26_compressed_without_a_decoder_names_the_package(tmp_path: Path, pydicom) -> None:
    """Where no decoder plugin is installed, the error names the slice, its transfer syntax and
    what to install. A fresh interpreter, in which GDCM and pylibjpeg cannot be imported: pydicom
    decides which plugins it has when it is first imported."""
    gdcm = require_module("gdcm", "python-gdcm")
    folder = tmp_path / "scan"
    write_series(pydicom, folder, grid())
    for file in folder.iterdir():
        recompress(gdcm, file, "JPEGLosslessProcess14_1")
    script = ("import sys\n"
              "for name in ('gdcm', 'pylibjpeg', 'libjpeg', 'openjpeg', 'jpeg_ls'):\n"
              "    sys.modules[name] = None\n"
              "from waveiso.formats import read_file\n"
              f"read_file({str(folder)!r})\n")
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert result.returncode != 0
    last = result.stderr.strip().splitlines()[-1]
    assert last == ("ValueError: scan/IM0000: cannot decode its pixel data: JPEG Lossless, Non-Hierarchical, "
                    "First-Order Prediction (Process 14 [Selection Value 1]) needs a decoder plugin of pydicom's, "
                    "and none is installed (pip install python-gdcm, or pip install 'waveiso[formats]')"), \
        result.stderr


@pytest.mark.parametrize("case", ["12-bit lossy JPEG", "HTJ2K"])
def test27_syntaxes_gdcm_does_not_decode_name_their_plugin(tmp_path: Path, pydicom, case: str) -> None:
    """12-bit lossy JPEG (pydicom's JPEG-lossy.dcm) fails in GDCM, and nothing installed here
    decodes HTJ2K (MR_small's JPEG 2000 stream, relabelled): each error names what would."""
    require_module("gdcm", "python-gdcm")
    from pydicom.data import get_testdata_file
    from pydicom.uid import generate_uid

    name, syntax = {"12-bit lossy JPEG": ("JPEG-lossy.dcm", None),
                    "HTJ2K": ("MR_small_jp2klossless.dcm", "1.2.840.10008.1.2.4.201")}[case]
    folder = tmp_path / "scan"
    folder.mkdir()
    for k in range(3):
        ds = pydicom.dcmread(get_testdata_file(name))
        ds.InstanceNumber, ds.SOPInstanceUID = k + 1, generate_uid()
        if syntax is not None:
            ds.file_meta.TransferSyntaxUID = syntax
            ds.ImagePositionPatient = [0.0, 0.0, 2.5 * k]
        write(ds, folder / f"IM{k}")
    with pytest.raises(ValueError) as e, warnings.catch_warnings():
        warnings.simplefilter("ignore", FormatWarning)  # JPEG-lossy.dcm has no positions
        read_file(folder)
    message = str(e.value)
    assert "\n" not in message and "  " not in message, message
    if case == "HTJ2K":
        assert message == ("scan/IM0: cannot decode its pixel data: High-Throughput JPEG 2000 Image Compression "
                           "(Lossless Only) needs a decoder plugin of pydicom's, and none is installed (HTJ2K needs "
                           "pylibjpeg with pylibjpeg-openjpeg: pip install pylibjpeg pylibjpeg-openjpeg)"), message
    else:
        assert message.startswith("scan/IM0: cannot decode its pixel data (JPEG Extended (Process 2 and 4): "), message
        assert message.endswith("); 12-bit lossy JPEG needs pylibjpeg with pylibjpeg-libjpeg (GPL-3): pip install "
                                "pylibjpeg pylibjpeg-libjpeg"), message


# ---- what damaged or unusual headers give ----------------------------------------------------------


def test28_slices_of_different_pixel_types_keep_their_values(tmp_path: Path, pydicom) -> None:
    """Slices of one series that differ in BitsAllocated or PixelRepresentation are each read in
    their own type and stacked in one that holds them all exactly, not wrapped into the first's."""
    samples = {np.uint8: 100, np.uint16: 40000, np.int16: -5}  # each beyond the others' type
    world = grid()
    for name, types, dtype in (("bits", [np.uint8, np.uint16, np.uint16, np.uint8], "uint16"),
                               ("sign", [np.uint16, np.int16, np.uint16, np.int16], "int32")):
        folder = tmp_path / name
        folder.mkdir()
        for k, t in enumerate(types):
            ds = dataset(pydicom, np.zeros((NY, NX), np.uint16), position=world[k, 0, 0])
            write(typed(ds, np.full((NY, NX), samples[t] + k, t)), folder / f"IM{k}")
        file = read_quietly(folder)
        assert file.stored_dtype == dtype, name
        np.testing.assert_array_equal(file.array[:, 0, 0], [samples[t] + k for k, t in enumerate(types)])


def test29_multi_frame_compressed_reads_as_uncompressed(tmp_path: Path, pydicom) -> None:
    """An RLE-compressed enhanced file (pydicom's own encoder) passes the frame count check on its
    fragments and reads as the uncompressed file does."""
    path = enhanced(pydicom, tmp_path / "rle.dcm", grid(), order=[2, 0, 3, 1])
    ds = pydicom.dcmread(path)
    ds.compress(pydicom.uid.RLELossless)
    write(ds, path)
    file = read_quietly(path)
    assert file.description.endswith("4 frames, RLE Lossless")
    check_world(file)


@pytest.mark.parametrize("spacing, quoted", [([0.5, 0.25, 0.5], r"0\.5\\0\.25\\0\.5"), (["nan", "nan"], r"nan\\nan")])
def test30_malformed_pixel_spacing_is_quoted(tmp_path: Path, pydicom, spacing, quoted: str) -> None:
    """A PixelSpacing that is not two finite numbers counts as none given, and the warning says it
    is malformed, as written, rather than that there is none."""
    folder = tmp_path / "ps"
    write_series(pydicom, folder, grid())
    for path in folder.iterdir():
        ds = pydicom.dcmread(path)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # pydicom's, of "nan"
            ds.PixelSpacing = spacing
        write(ds, path)
    with pytest.warns(FormatWarning, match=rf'^ps: PixelSpacing "{quoted}" of ps/IM0000 is malformed \(expected 2 '
                                           r"finite numbers\); the pixels are placed 1 apart$"):
        file = read_file(folder)
    assert file.spacing == (1.0, 1.0, STEP)


def test31_malformed_position_and_orientation_are_quoted(tmp_path: Path, pydicom) -> None:
    """As a malformed PixelSpacing (test30): an ImagePositionPatient or ImageOrientationPatient
    that is malformed on every slice counts as none given, and the warning quotes it, cut short
    where long, rather than say that there is none; so for a legacy multi-frame file's position."""
    folder = tmp_path / "po"
    write_series(pydicom, folder, grid())
    for k, path in enumerate(sorted(folder.iterdir())):
        ds = pydicom.dcmread(path)
        ds.ImagePositionPatient = [0.0, float(k)]
        ds.ImageOrientationPatient = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0] * 5
        write(ds, path)
    with pytest.warns(FormatWarning) as caught:
        file = read_file(folder)
    orientation = "\\".join(["1.0", "0.0", "0.0", "0.0", "1.0", "0.0"] * 5)[:57] + "..."  # 60 characters
    assert [str(w.message) for w in caught] == [
        f'po: ImageOrientationPatient "{orientation}" of po/IM0000 is malformed (expected 6 finite numbers); axial '
        "slices (rows along x, columns along y) are assumed",
        'po: ImagePositionPatient "0.0\\0.0" of po/IM0000 is malformed (expected 3 finite numbers); they are ordered '
        "by InstanceNumber and placed 1 apart (for want of a declared step) from the origin 0 0 0"]
    assert file.origin == (0.0, 0.0, 0.0)
    world = grid()
    ds = dataset(pydicom, (value(world)).astype(np.uint16), frames=NZ)
    ds.PixelSpacing, ds.ImageOrientationPatient = list(PIXEL_SPACING), list(AXIAL)
    ds.ImagePositionPatient, ds.SpacingBetweenSlices = [1.0, 2.0], STEP
    with pytest.warns(FormatWarning, match=r'^nm.dcm: ImagePositionPatient "1.0\\2.0" of nm.dcm is malformed '
                                           r"\(expected 3 finite numbers\); the first frame is placed at the origin "
                                           r"0 0 0$"):
        read_file(write(ds, tmp_path / "nm.dcm"))
