"""waveiso.load / waveiso.read_file: every volume format round-trips through the library that
writes it (pynrrd, nibabel, tifffile, metaimageio, numpy, vtk where installed), with anisotropic
shapes and spacings so that any axis-order mistake shows; header geometry (flipped and rotated
grids); explicit overrides; sample-type conversion; and bad files as one-line ValueErrors that
name the file."""

from __future__ import annotations

import bz2
import errno
import gzip
import io
import subprocess
import sys
import tracemalloc
import warnings
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import require_module

import waveiso
from waveiso.formats import FormatWarning, read_file
from waveiso.raw import decompress_into, read_raw

SHAPE = (5, 7, 9)  # (nz, ny, nx), all different
SPACING = (0.5, 0.75, 2.0)  # (x, y, z)
ORIGIN = (1.0, -2.0, 3.5)

# The libraries that write the test files, per test (not at module level: the raw, .npy and .npz
# tests need none of them). Missing, they skip a test on a user's machine and fail it under CI,
# which installs them all (requirements-dev.txt; conftest.require_module).
LIBRARIES = {"nrrd": "pynrrd", "nibabel": "nibabel", "tifffile": "tifffile", "metaimageio": "metaimageio"}


def library(name: str):
    return require_module(name, LIBRARIES[name])


@pytest.fixture
def nrrd():
    return library("nrrd")


@pytest.fixture
def nib():
    return library("nibabel")


@pytest.fixture
def tifffile():
    return library("tifffile")


@pytest.fixture
def metaimageio():
    return library("metaimageio")


def samples(dtype: str = "uint16", seed: int = 14) -> np.ndarray:
    """(nz, ny, nx) with a distinct value per sample where the type allows it."""
    a = np.random.default_rng(seed).permutation(np.prod(SHAPE)).reshape(SHAPE)
    return a.astype(dtype)


def read_quietly(path: Path):
    with warnings.catch_warnings():
        warnings.simplefilter("error", FormatWarning)  # a read that should give no note fails on one
        return read_file(path)


def check(file, array: np.ndarray, spacing=SPACING, origin=ORIGIN) -> None:
    assert file.array.shape == SHAPE and file.dims == SHAPE[::-1]
    np.testing.assert_array_equal(file.array, array)
    assert file.spacing == pytest.approx(spacing) and file.origin == pytest.approx(origin)


def nifti_affine(spacing=SPACING, origin=ORIGIN) -> np.ndarray:
    affine = np.diag([*spacing, 1.0])
    affine[:3, 3] = origin
    return affine


# ---- round trips ----------------------------------------------------------------------------------

def test01_raw_named_gzipped_explicit_and_big_endian(tmp_path: Path) -> None:
    a = samples("uint16")
    (tmp_path / "v_9x7x5_uint16.raw").write_bytes(a.astype("<u2").tobytes())
    (tmp_path / "v_9x7x5_uint16.raw.gz").write_bytes(gzip.compress(a.astype("<u2").tobytes()))
    (tmp_path / "big.dat").write_bytes(a.astype(">u2").tobytes())
    for name, kwargs in (("v_9x7x5_uint16.raw", {}), ("v_9x7x5_uint16.raw.gz", {}),
                         ("big.dat", {"dims": (9, 7, 5), "dtype": "uint16", "byte_order": "big"})):
        f = read_file(tmp_path / name, **kwargs)
        assert f.format == "raw" and f.array.dtype == np.uint16
        check(f, a, (1, 1, 1), (0, 0, 0))
    volume = waveiso.load(tmp_path / "big.dat", dims=(9, 7, 5), dtype="uint16", byte_order="big",
                          spacing=SPACING, origin=ORIGIN)
    assert isinstance(volume, waveiso.Volume)
    assert volume.shape == SHAPE and volume.spacing == SPACING and volume.origin == ORIGIN
    assert volume.value_range == (0.0, float(a.max()))


@pytest.mark.parametrize("variant", ["attached", "gzip", "detached"])
def test02_nrrd(tmp_path: Path, variant: str, nrrd) -> None:
    a = samples("int16")
    header = {"space": "left-posterior-superior", "space directions": np.diag(SPACING), "space origin": list(ORIGIN)}
    name = "v.nhdr" if variant == "detached" else "v.nrrd"
    if variant == "attached":
        header["encoding"] = "raw"
    nrrd.write(str(tmp_path / name), a, header, index_order="C", detached_header=variant == "detached")
    f = read_file(tmp_path / name)
    assert f.format == "nrrd" and f.array.dtype == np.int16
    check(f, a)


def test03_nrrd_flipped_axis_and_spacings_only(tmp_path: Path, nrrd) -> None:
    a = samples("float32")
    directions = np.diag([SPACING[0], -SPACING[1], SPACING[2]])  # y runs backwards in world space
    nrrd.write(str(tmp_path / "f.nrrd"), a, {"space": "right-anterior-superior", "space directions": directions,
                                             "space origin": list(ORIGIN)}, index_order="C")
    f = read_file(tmp_path / "f.nrrd")
    # The array is flipped along y so every sample keeps its world position.
    check(f, a[:, ::-1, :], SPACING, (ORIGIN[0], ORIGIN[1] - (SHAPE[1] - 1) * SPACING[1], ORIGIN[2]))
    nrrd.write(str(tmp_path / "s.nrrd"), a, {"spacings": list(SPACING)}, index_order="C")
    check(read_file(tmp_path / "s.nrrd"), a, SPACING, (0, 0, 0))


@pytest.mark.parametrize("name", ["v.nii", "v.nii.gz"])
def test04_nifti(tmp_path: Path, name: str, nib) -> None:
    a = samples("uint16")
    # NIfTI data arrays are indexed [i, j, k] with i = x: the transpose of waveiso's (nz, ny, nx).
    nib.save(nib.Nifti1Image(a.transpose(2, 1, 0), nifti_affine()), str(tmp_path / name))
    f = read_file(tmp_path / name)
    assert f.format == "nifti" and f.array.dtype == np.uint16
    check(f, a)
    assert waveiso.load(tmp_path / name).spacing == SPACING


def test04b_nifti_larger_than_the_memory_is_refused_before_it_is_read(tmp_path: Path, nib,
                                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    a = np.zeros((8, 6, 4), np.int16)
    nib.save(nib.Nifti1Image(a, nifti_affine()), str(tmp_path / "big.nii.gz"))
    scaled = nib.Nifti1Image(a, nifti_affine())
    scaled.header.set_slope_inter(2.0, 1.0)
    nib.save(scaled, str(tmp_path / "scaled.nii"))
    monkeypatch.setattr("waveiso._memory.available", lambda: 2 * a.size)  # the int16 samples fit, no more
    assert read_quietly(tmp_path / "big.nii.gz").array.shape == (4, 6, 8)
    with pytest.raises(ValueError, match=r"^scaled.nii: the header promises shape \(8, 6, 4\) of 2-byte samples, "
                                         r"scaled to floats, but only 384 bytes of memory are available$"):
        read_file(tmp_path / "scaled.nii")
    monkeypatch.setattr("waveiso._memory.available", lambda: (2 + 8) * a.size)  # and their float64 copy
    assert read_quietly(tmp_path / "scaled.nii").array.shape == (4, 6, 8)
    monkeypatch.setattr("waveiso._memory.available", lambda: 2 * a.size - 1)
    monkeypatch.setattr(nib.arrayproxy.ArrayProxy, "__array__", lambda *_, **__: pytest.fail("read before refused"))
    with pytest.raises(ValueError, match=r"^big.nii.gz: the header promises shape \(8, 6, 4\) of 2-byte samples, "
                                         r"but only 383 bytes"):
        read_file(tmp_path / "big.nii.gz")


def test05_nifti_flipped_and_rotated(tmp_path: Path, nib) -> None:
    a = samples("float32")
    affine = nifti_affine()
    affine[0, 0] = -SPACING[0]  # a radiological x axis
    nib.save(nib.Nifti1Image(a.transpose(2, 1, 0), affine), str(tmp_path / "flip.nii"))
    check(read_file(tmp_path / "flip.nii"), a[:, :, ::-1], SPACING,
          (ORIGIN[0] - (SHAPE[2] - 1) * SPACING[0], ORIGIN[1], ORIGIN[2]))

    c, s = np.cos(0.3), np.sin(0.3)
    affine = nifti_affine()
    affine[:3, :3] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.diag(SPACING)
    nib.save(nib.Nifti1Image(a.transpose(2, 1, 0), affine), str(tmp_path / "rot.nii"))
    with pytest.warns(FormatWarning, match="rotated or sheared"):
        f = read_file(tmp_path / "rot.nii")
    check(f, a)  # the zooms and the translation; the rotation is dropped
    assert f.notes and "ignores the rotation" in f.notes[0]


def test06_nifti_int32_is_converted_and_no_transform_is_method_1(tmp_path: Path, nib) -> None:
    a = samples("int32")
    nib.save(nib.Nifti1Image(a.transpose(2, 1, 0), nifti_affine()), str(tmp_path / "i.nii"))
    f = read_file(tmp_path / "i.nii")
    assert f.stored_dtype == "int32" and f.array.dtype == np.float64
    check(f, a.astype(np.float64))
    # No qform/sform: spacing from pixdim, origin 0 and no flip (not nibabel's Analyze-style fallback).
    image = nib.Nifti1Image(a.astype(np.int16).transpose(2, 1, 0), None)
    image.header.set_zooms(SPACING)
    nib.save(image, str(tmp_path / "m1.nii"))
    check(read_file(tmp_path / "m1.nii"), a.astype(np.int16), SPACING, (0, 0, 0))


def test07_tiff_multipage_and_folder(tmp_path: Path, tifffile) -> None:
    a = samples("uint16")
    tifffile.imwrite(tmp_path / "stack.tif", a, imagej=True, resolution=(1 / SPACING[0], 1 / SPACING[1]),
                     metadata={"spacing": SPACING[2], "unit": "um", "axes": "ZYX"})
    check(read_file(tmp_path / "stack.tif"), a, SPACING, (0, 0, 0))
    # Without axes tifffile calls the images channels, as ImageJ then does: read as z, with a note.
    tifffile.imwrite(tmp_path / "channels.tif", a, imagej=True, resolution=(1 / SPACING[0], 1 / SPACING[1]),
                     metadata={"spacing": SPACING[2], "unit": "um"})
    with pytest.warns(FormatWarning, match=r"^channels.tif: its metadata calls its 5 images channels \(axes CYX\); "
                                           r"they are read as z slices$"):
        check(read_file(tmp_path / "channels.tif"), a, SPACING, (0, 0, 0))
    tifffile.imwrite(tmp_path / "plain.tiff", a)  # no ImageJ metadata: unit spacing
    check(read_file(tmp_path / "plain.tiff"), a, (1, 1, 1), (0, 0, 0))

    folder = tmp_path / "slices"
    folder.mkdir()
    for z in range(SHAPE[0]):  # natural order: slice_2 before slice_10
        tifffile.imwrite(folder / f"slice_{2 * z + 2}.tif", a[z])
    (folder / "notes.txt").write_text("ignored")
    f = read_file(folder)
    assert f.format == "tiff-folder"
    check(f, a, (1, 1, 1), (0, 0, 0))
    check(read_file(folder, spacing=SPACING, origin=ORIGIN), a)


def test07b_tiff_pages_as_series_ome_geometry_and_axes(tmp_path: Path, tifffile) -> None:
    """A stack written one page at a time (tifffile makes each page a series of its own) reads
    as the stack, but OME images are never stacked; other series passed over are told.
    OME-TIFF's physical sizes are the spacing, in one unit. Colour, and channels or time points
    beside z, are refused by name; channels or time points alone are read as z, with a note."""
    a = samples("uint16")
    with tifffile.TiffWriter(tmp_path / "pages.tif") as tif:
        for image in a:
            tif.write(image)
    check(read_file(tmp_path / "pages.tif"), a, (1, 1, 1), (0, 0, 0))
    with tifffile.TiffWriter(tmp_path / "two.tif") as tif:
        tif.write(a[0])
        tif.write(a[1, :3])
    with pytest.raises(ValueError, match=r"^two.tif: expected a stack of z slices, found 2 images of different "
                                         r"sizes or types \(9x7 uint16 first, 9x3 uint16 at image 1\)$"):
        read_file(tmp_path / "two.tif")
    with tifffile.TiffWriter(tmp_path / "fields.ome.tif", ome=True) as tif:
        for image in a[:2]:
            tif.write(image, metadata={"axes": "YX"})
    with pytest.raises(ValueError, match=r"^fields.ome.tif: expected a stack of z slices, found 2 OME images of one "
                                         r"2-D plane each \(fields or positions, not a volume\)"):
        read_file(tmp_path / "fields.ome.tif")
    with tifffile.TiffWriter(tmp_path / "chunks.tif") as tif:  # 3-D writes: the first is read, and told
        tif.write(a[:2])
        tif.write(a[2:4])
    with pytest.warns(FormatWarning, match=r"^chunks.tif: it holds 2 series \(images\); the first, of shape "
                                           r"\(2, 7, 9\), is read and the others are passed over$"):
        assert read_file(tmp_path / "chunks.tif").array.shape == (2, 7, 9)

    ome = {"axes": "ZYX", "PhysicalSizeX": SPACING[0], "PhysicalSizeY": SPACING[1], "PhysicalSizeZ": SPACING[2]}
    tifffile.imwrite(tmp_path / "v.ome.tif", a, metadata=ome)
    check(read_quietly(tmp_path / "v.ome.tif"), a, SPACING, (0, 0, 0))
    units = {**ome, "PhysicalSizeX": 1000 * SPACING[0], "PhysicalSizeXUnit": "nm",
             "PhysicalSizeZ": SPACING[2] / 1000, "PhysicalSizeZUnit": "mm"}  # y: the default, µm
    tifffile.imwrite(tmp_path / "units.ome.tif", a, metadata=units)
    check(read_quietly(tmp_path / "units.ome.tif"), a, tuple(1000 * v for v in SPACING), (0, 0, 0))  # in nm
    tifffile.imwrite(tmp_path / "flat.ome.tif", a, metadata={"axes": "ZYX", "PhysicalSizeX": 0.5,
                                                              "PhysicalSizeY": 0.75})
    with pytest.warns(FormatWarning, match=r"^flat.ome.tif: its OME-XML gives no PhysicalSizeZ; it is taken as 1$"):
        check(read_file(tmp_path / "flat.ome.tif"), a, (0.5, 0.75, 1.0), (0, 0, 0))
    tifffile.imwrite(tmp_path / "frames.tif", a, imagej=True, metadata={"axes": "TYX"})
    with pytest.warns(FormatWarning, match=r"^frames.tif: its metadata calls its 5 images time points \(axes TYX\); "
                                           r"they are read as z slices$"):
        check(read_file(tmp_path / "frames.tif"), a, (1, 1, 1), (0, 0, 0))

    refused = {
        "rgb.tif": (np.zeros((7, 9, 3), np.uint8), {"photometric": "rgb"},
                    "3 colour samples per pixel (axes YXS, shape (7, 9, 3)); if they are slices (tifffile takes an "
                    "axis of 3 or 4 for colour), write the file with photometric='minisblack'"),
        "channels.ome.tif": (np.zeros((5, 2, 7, 9), np.uint16), {"metadata": {"axes": "ZCYX"}},
                             "2 channels beside them (axes ZCYX, shape (5, 2, 7, 9)); save one channel as its own "
                             "file"),
        "times.tif": (np.zeros((3, 5, 7, 9), np.uint16), {"imagej": True, "metadata": {"axes": "TZYX"}},
                      "3 time points beside them (axes TZYX"),
    }
    for name, (data, options, message) in refused.items():
        tifffile.imwrite(tmp_path / name, data, **options)
        with pytest.raises(ValueError) as e:
            read_file(tmp_path / name)
        assert str(e.value).startswith(f"{name}: expected grayscale z slices, found {message}"), str(e.value)


def test08_npy_and_npz(tmp_path: Path) -> None:
    a = samples("float64")
    np.save(tmp_path / "v.npy", a)
    check(read_file(tmp_path / "v.npy"), a, (1, 1, 1), (0, 0, 0))
    np.save(tmp_path / "big.npy", a.astype(">f8"))
    assert read_file(tmp_path / "big.npy").array.dtype == np.float64
    np.savez(tmp_path / "v.npz", volume=a, spacing=np.array(SPACING), origin=np.array(ORIGIN))
    check(read_file(tmp_path / "v.npz"), a)
    np.savez_compressed(tmp_path / "one.npz", anything=a)
    check(read_file(tmp_path / "one.npz"), a, (1, 1, 1), (0, 0, 0))
    check(read_file(tmp_path / "one.npz", spacing=SPACING, origin=ORIGIN), a)


@pytest.mark.parametrize("name", ["v.mha", "v.mhd"])
def test09_metaimage(tmp_path: Path, name: str, metaimageio) -> None:
    a = samples("int16")
    metaimageio.write(str(tmp_path / name), a, ElementSpacing=list(SPACING), Offset=list(ORIGIN))
    if name.endswith(".mhd"):
        assert any(p.suffix in (".raw", ".zraw") for p in tmp_path.iterdir())  # a separate data file
    f = read_file(tmp_path / name)
    assert f.format == "metaimage" and f.array.dtype == np.int16
    check(f, a)


def test10_vti(tmp_path: Path) -> None:
    require_module("vtkmodules", "vtk")  # the pyproject extra "vti"; in requirements-dev.txt
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOXML import vtkXMLImageDataWriter

    a = samples("float32")
    image = vtkImageData()
    image.SetDimensions(*SHAPE[::-1])
    image.SetSpacing(*SPACING)
    image.SetOrigin(*ORIGIN)
    image.GetPointData().SetScalars(numpy_to_vtk(a.reshape(-1)))
    writer = vtkXMLImageDataWriter()
    writer.SetFileName(str(tmp_path / "v.vti"))
    writer.SetInputData(image)
    assert writer.Write() == 1
    f = read_file(tmp_path / "v.vti")
    assert f.format == "vti"
    check(f, a)
    # bad files: one-line errors naming the file
    good = (tmp_path / "v.vti").read_bytes()
    (tmp_path / "cut.vti").write_bytes(good[: len(good) // 2])
    (tmp_path / "junk.vti").write_bytes(b"<VTKFile/>")
    for name in ("cut.vti", "junk.vti"):
        with pytest.raises(ValueError, match=rf"^{name}: not a readable VTK image data \(\.vti\) file"):
            read_file(tmp_path / name)
    image.GetPointData().SetScalars(numpy_to_vtk(np.repeat(a.reshape(-1, 1), 3, axis=1)))
    writer.SetFileName(str(tmp_path / "rgb.vti"))
    assert writer.Write() == 1
    with pytest.raises(ValueError, match="rgb.vti: expected one component per sample, got 3"):
        read_file(tmp_path / "rgb.vti")


def test11_overrides_and_volume(tmp_path: Path, nrrd) -> None:
    a = samples("uint16")
    nrrd.write(str(tmp_path / "v.nrrd"), a, {"space directions": np.diag(SPACING), "space origin": list(ORIGIN),
                                             "space": "left-posterior-superior"}, index_order="C")
    f = read_file(tmp_path / "v.nrrd", spacing=(1, 2, 3))
    check(f, a, (1, 2, 3), ORIGIN)  # spacing replaced, origin from the header
    volume = waveiso.load(tmp_path / "v.nrrd", origin=(0, 0, 0))
    assert volume.spacing == SPACING and volume.origin == (0, 0, 0)


def test12_import_waveiso_needs_no_format_library() -> None:
    libraries = ("nrrd", "nibabel", "tifffile", "metaimageio", "vtkmodules")
    code = f"import sys, waveiso; print(sorted(m for m in {libraries!r} if m in sys.modules))"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0 and run.stdout.strip() == "[]", run.stdout + run.stderr


# ---- bad files --------------------------------------------------------------------------------------

def _nrrd_bytes(tmp_path: Path) -> bytes:
    nrrd = library("nrrd")
    nrrd.write(str(tmp_path / "ok.nrrd"), samples("uint16"), {"encoding": "raw"}, index_order="C")
    return (tmp_path / "ok.nrrd").read_bytes()


def _nrrd_file(path: Path, fields: str, data: bytes, newline: str = "\n", encoding: str = "raw") -> Path:
    """An attached NRRD file of uint8 samples with the header ``fields`` ("sizes: 4 3 2; ...")."""
    lines = ["NRRD0004", "type: uint8", "dimension: 3", f"encoding: {encoding}", *fields.split("; ")]
    path.write_bytes((newline.join(lines) + newline * 2).encode() + data)
    return path


def _make_bad(tmp_path: Path, case: str) -> Path:
    a = samples("uint16")
    nib, metaimageio, nrrd, tifffile = (library(n) if n in BAD_LIBRARIES.get(case, ()) else None
                                        for n in ("nibabel", "metaimageio", "nrrd", "tifffile"))
    if case == "unknown extension":
        (tmp_path / "v.xyz").write_bytes(b"\0" * 64)
        return tmp_path / "v.xyz"
    if case == "missing file":
        return tmp_path / "nothere.nrrd"
    if case == "truncated nrrd":
        data = _nrrd_bytes(tmp_path)
        (tmp_path / "t.nrrd").write_bytes(data[:-100])
        return tmp_path / "t.nrrd"
    if case == "lying nrrd":  # absurd sizes in the header
        data = _nrrd_bytes(tmp_path).replace(b"sizes: 9 7 5", b"sizes: 90000 70000 50000")
        (tmp_path / "l.nrrd").write_bytes(data)
        return tmp_path / "l.nrrd"
    if case == "not an nrrd":
        (tmp_path / "g.nrrd").write_bytes(b"garbage\n" * 10)
        return tmp_path / "g.nrrd"
    if case == "truncated nifti":
        nib.save(nib.Nifti1Image(a.transpose(2, 1, 0), nifti_affine()), str(tmp_path / "ok.nii"))
        (tmp_path / "t.nii").write_bytes((tmp_path / "ok.nii").read_bytes()[:-50])
        return tmp_path / "t.nii"
    if case == "not a nifti":
        (tmp_path / "g.nii.gz").write_bytes(gzip.compress(b"x" * 500))
        return tmp_path / "g.nii.gz"
    if case == "truncated mha":
        metaimageio.write(str(tmp_path / "ok.mha"), a, ElementSpacing=list(SPACING))
        (tmp_path / "t.mha").write_bytes((tmp_path / "ok.mha").read_bytes()[:-10])
        return tmp_path / "t.mha"
    if case == "not a MetaImage header":
        (tmp_path / "g.mha").write_text("garbage\nObjectType = Image\nNDims = 3\n")
        return tmp_path / "g.mha"
    if case == "not a .npy file":
        (tmp_path / "g.npy").write_text("garbage\n")
        return tmp_path / "g.npy"
    if case == "npy of objects":
        np.save(tmp_path / "o.npy", np.array([{"a": 1}, None], dtype=object), allow_pickle=True)
        return tmp_path / "o.npy"
    if case == "lying mhd":
        (tmp_path / "l.raw").write_bytes(b"\0" * 100)
        (tmp_path / "l.mhd").write_text("ObjectType = Image\nNDims = 3\nDimSize = 100000 100000 100000\n"
                                        "ElementType = MET_UCHAR\nElementDataFile = l.raw\n")
        return tmp_path / "l.mhd"
    if case == "truncated tiff":
        tifffile.imwrite(tmp_path / "ok.tif", a)
        (tmp_path / "t.tif").write_bytes((tmp_path / "ok.tif").read_bytes()[:200])
        return tmp_path / "t.tif"
    if case == "single 2-D tiff":
        tifffile.imwrite(tmp_path / "flat.tif", a[0])
        return tmp_path / "flat.tif"
    if case == "empty folder":
        (tmp_path / "empty").mkdir()
        return tmp_path / "empty"
    if case == "mismatched slices":
        (tmp_path / "mixed").mkdir()
        tifffile.imwrite(tmp_path / "mixed" / "s1.tif", a[0])
        tifffile.imwrite(tmp_path / "mixed" / "s2.tif", a[0, :3])
        return tmp_path / "mixed"
    if case == "npz with many arrays":
        np.savez(tmp_path / "m.npz", a=a, b=a)
        return tmp_path / "m.npz"
    if case == "empty nrrd":
        (tmp_path / "e.nrrd").write_bytes(b"")
        return tmp_path / "e.nrrd"
    if case == "nrrd axis of 0 samples":
        return _nrrd_file(tmp_path / "z.nrrd", "sizes: 0 3 2", b"")
    if case == "nrrd space origin nan":
        return _nrrd_file(tmp_path / "n.nrrd", "sizes: 4 3 2; space dimension: 3; "
                          "space directions: (2,0,0) (0,3,0) (0,0,4); space origin: (nan,nan,nan)", bytes(24))
    if case == "nrrd colour axis":
        return _nrrd_file(tmp_path / "c.nrrd", "sizes: 3 8 4; kinds: RGB-color domain domain", bytes(96))
    if case == "raw name beyond int64":  # 2^64 bytes: numpy's int64 product wraps to 0
        (tmp_path / "v_4294967296x4294967296x1_uint8.raw").write_bytes(b"")
        return tmp_path / "v_4294967296x4294967296x1_uint8.raw"
    if case == "raw.gz name of a petabyte":
        (tmp_path / "v_100000x100000x100000_uint8.raw.gz").write_bytes(gzip.compress(bytes(100)))
        return tmp_path / "v_100000x100000x100000_uint8.raw.gz"
    if case == "raw axis of 0 samples":
        (tmp_path / "v_0x4x4_uint8.raw").write_bytes(b"")
        return tmp_path / "v_0x4x4_uint8.raw"
    if case == "npz member not an array":
        import zipfile

        with zipfile.ZipFile(tmp_path / "g.npz", "w") as z:
            z.writestr("volume.npy", b"garbage")
        return tmp_path / "g.npz"
    if case == "zero spacing in the header":
        nrrd.write(str(tmp_path / "z.nrrd"), a, {"spacings": [0.0, 1.0, 1.0]}, index_order="C")
        return tmp_path / "z.nrrd"
    raise AssertionError(case)


BAD = {
    "unknown extension": ("unknown volume format '.xyz' (supported: .raw[.gz], .nrrd/.nhdr, .nii[.gz]",),
    "missing file": ("no such file",),
    "truncated nrrd": ("the header promises 630 bytes", "the file holds 530"),
    "lying nrrd": ("the header promises 630000000000000 bytes",),
    "not an nrrd": ("not a readable NRRD file", "magic"),
    "truncated nifti": ("the header promises 630 bytes", "the file holds 580"),
    "not a nifti": ("not a readable NIfTI file",),
    "truncated mha": ("the header promises 630 bytes", "the file holds 620"),
    "not a MetaImage header": ("g.mha: not a MetaImage header: expected 'Key = Value' lines ending with "
                               "ElementDataFile (the data's file, or LOCAL), found no ElementDataFile line",),
    "not a .npy file": ("g.npy: not a .npy file (it does not start with numpy's magic bytes \\x93NUMPY)",),
    "npy of objects": ("o.npy: expected an array of numbers, found Python objects (dtype object), which waveiso "
                       "does not unpickle",),
    "lying mhd": ("the header promises 1000000000000000 samples (DimSize 100000 100000 100000)",
                  "the data file holds 100 bytes"),
    "truncated tiff": ("t.tif", "TIFF"),
    "single 2-D tiff": ("expected a stack of z slices, found a single 9x7 image",),
    "empty folder": ("expected a folder of .tif/.tiff slices or of DICOM files, found neither",),
    "mismatched slices": ("mixed/s2.tif: expected a 9x7 uint16 slice like s1.tif, got 9x3 uint16",),
    "npz with many arrays": ("expected an array named 'volume' or a single array, found a, b",),
    "zero spacing in the header": ("expected a positive finite spacing, got 0 1 1 in the header",),
    "empty nrrd": ("e.nrrd: expected a NRRD header (a first line like NRRD0004), found an empty file",),
    "nrrd axis of 0 samples": ("z.nrrd: expected samples along every axis (at least 2 samples per axis to render), "
                               "got shape (2, 3, 0) (nz, ny, nx)",),
    "nrrd space origin nan": ("n.nrrd: expected a space origin of 3 finite numbers, got nan nan nan",),
    "nrrd colour axis": ("c.nrrd: expected axes of sample positions (kinds domain, space or time), found kinds "
                         "RGB-color domain domain for sizes 3 8 4",),
    "raw name beyond int64": ("expected 18446744073709551616 bytes for shape (1, 4294967296, 4294967296) uint8, "
                              "got 0",),
    "raw.gz name of a petabyte": ("v_100000x100000x100000_uint8.raw.gz: the name promises 1000000000000000 bytes "
                                  "(sizes (100000, 100000, 100000)) but ",),
    "raw axis of 0 samples": ("v_0x4x4_uint8.raw: expected samples along every axis (at least 2 samples per axis "
                              "to render), got shape (4, 4, 0) (nz, ny, nx)",),
    "npz member not an array": ("g.npz: expected its member 'volume' to be a .npy array, found 7 bytes that do not "
                                "start with numpy's magic bytes \\x93NUMPY",),
}


# The libraries each bad file needs, to be written and read (the others need none).
BAD_LIBRARIES = {
    "truncated nrrd": ("nrrd",), "lying nrrd": ("nrrd",), "not an nrrd": ("nrrd",),
    "zero spacing in the header": ("nrrd",), "empty nrrd": ("nrrd",), "nrrd axis of 0 samples": ("nrrd",),
    "nrrd space origin nan": ("nrrd",), "nrrd colour axis": ("nrrd",),
    "truncated nifti": ("nibabel",), "not a nifti": ("nibabel",),
    "truncated mha": ("metaimageio",), "lying mhd": ("metaimageio",), "not a MetaImage header": ("metaimageio",),
    "truncated tiff": ("tifffile",), "single 2-D tiff": ("tifffile",), "mismatched slices": ("tifffile",),
}


@pytest.mark.parametrize("case", list(BAD))
def test13_bad_files_are_one_line_errors(tmp_path: Path, case: str) -> None:
    path = _make_bad(tmp_path, case)
    with pytest.raises(ValueError) as error:
        read_file(path)
    message = str(error.value)
    assert "\n" not in message and message.startswith((path.name, str(path))), message
    for fragment in BAD[case]:
        assert fragment in message, (case, message)


def test14_header_formats_refuse_raw_options_and_strict_types(tmp_path: Path, nrrd) -> None:
    nrrd.write(str(tmp_path / "v.nrrd"), samples("uint16"), index_order="C")
    with pytest.raises(ValueError, match=r"dims= \(--dims\) is for raw files; a NRRD file knows its shape and dtype"):
        read_file(tmp_path / "v.nrrd", dims=(9, 7, 5))
    np.save(tmp_path / "c.npy", samples("complex64"))
    with pytest.raises(ValueError, match="dtype complex64 is not supported"):
        read_file(tmp_path / "c.npy")
    (tmp_path / "x.dat").write_bytes(b"\0" * 8)
    with pytest.raises(ValueError, match="byte order of little or big"):
        read_file(tmp_path / "x.dat", dims=(2, 2, 2), dtype="uint8", byte_order="middle")


def test15_missing_library_names_the_package(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, nrrd) -> None:
    nrrd.write(str(tmp_path / "v.nrrd"), samples("uint16"), index_order="C")
    monkeypatch.setitem(sys.modules, "nrrd", None)  # import nrrd now raises ImportError
    with pytest.raises(ValueError, match=r"needs the Python package 'pynrrd' \(pip install pynrrd"):
        read_file(tmp_path / "v.nrrd")
    monkeypatch.setitem(sys.modules, "vtkmodules", None)
    monkeypatch.setitem(sys.modules, "vtkmodules.vtkIOXML", None)
    (tmp_path / "v.vti").write_text("<VTKFile/>")
    with pytest.raises(ValueError, match=r"needs the Python package 'vtk'.*waveiso\[vti\]"):
        read_file(tmp_path / "v.vti")


@pytest.mark.parametrize("stored, converted", [("int8", "int16"), ("float16", "float32"), ("int32", "float64"),
                                               ("uint32", "float64"), ("int64", "float64"), ("uint64", "float64"),
                                               ("bool", "uint8")])
def test16_npy_npz_and_raw_convert_like_the_header_formats(tmp_path: Path, stored: str, converted: str) -> None:
    a = (samples("uint8") % 2).astype(bool) if stored == "bool" else samples(stored)
    np.save(tmp_path / "v.npy", a)
    np.savez(tmp_path / "v.npz", volume=a, spacing=SPACING, origin=ORIGIN)
    paths = [tmp_path / "v.npy", tmp_path / "v.npz"]
    if stored != "bool":  # raw files name a numeric type
        paths.append(tmp_path / f"v_{SHAPE[2]}x{SHAPE[1]}x{SHAPE[0]}_{stored}.raw")
        a.tofile(paths[-1])
    for path in paths:
        f = read_file(path)
        assert f.stored_dtype == stored and f.array.dtype == converted, path.name
        np.testing.assert_array_equal(f.array, a.astype(converted))
        f.volume()


def test17_64_bit_integers_beyond_2_53_are_a_warning(tmp_path: Path, nrrd) -> None:
    exact = samples("int64") * 2**20 + 2**53  # beyond 2^53 but multiples of 2^20: exact in float64
    np.save(tmp_path / "exact.npy", exact)
    with warnings.catch_warnings():
        warnings.simplefilter("error", FormatWarning)
        assert read_file(tmp_path / "exact.npy").array.dtype == np.float64
    odd = samples("uint64") + np.uint64(2**60 + 1)
    nrrd.write(str(tmp_path / "odd.nrrd"), odd, index_order="C")
    np.save(tmp_path / "odd.npy", odd)
    for path in (tmp_path / "odd.nrrd", tmp_path / "odd.npy"):
        with pytest.warns(FormatWarning, match=rf"{path.name}: \d+ uint64 samples beyond 2\^53 .* rounded in float64"):
            read_file(path)


def test18_float64_samples_float32_cannot_hold_are_refused(tmp_path: Path) -> None:
    for name, a, message in [("huge.npy", samples("float64") * 1e300, "beyond float32's range"),
                             ("tiny.npy", samples("float64") * 1e-300, "all round to 0 in float32"),
                             ("flat.npy", 1e5 + samples("float64") * 1e-9, "all round to 100000 in float32")]:
        np.save(tmp_path / name, a)
        with pytest.raises(ValueError, match=rf"^{name}: volume sample.*{message}"):
            waveiso.load(tmp_path / name)


def test18b_path_and_dims_of_the_wrong_kind(tmp_path: Path) -> None:
    with pytest.raises(TypeError, match=r"^path: expected a file name \(str or pathlib\.Path\), got int$"):
        waveiso.load(123)
    raw = tmp_path / "v_4x4x4_uint8.raw"
    raw.write_bytes(bytes(64))
    for dims in ("4 4 4", (4, 4), (4.0, 4, 4), (4.7, 4, 4)):  # no silent int(4.7)
        with pytest.raises(ValueError, match=r"^v_4x4x4_uint8\.raw: expected dims of 3 integers \(nx, ny, nz\), got "):
            waveiso.load(raw, dims=dims)
    assert waveiso.load(raw, dims=np.array([4, 4, 4])).shape == (4, 4, 4)


def test19_source_files(tmp_path: Path, nrrd, metaimageio, tifffile) -> None:
    """Every file a volume is read from: detached NRRD data, MetaImage data files (one, LIST,
    pattern, LOCAL), the slices of a TIFF folder."""
    from waveiso.formats import source_files

    a = samples("uint8")
    nrrd.write(str(tmp_path / "d.nhdr"), a, {"encoding": "raw"}, index_order="C", detached_header=True)
    assert source_files(tmp_path / "d.nhdr") == [tmp_path / "d.nhdr", tmp_path / "d.raw"]
    assert read_file(tmp_path / "d.nhdr").array.shape == SHAPE
    metaimageio.write(str(tmp_path / "m.mhd"), a)
    assert source_files(tmp_path / "m.mhd") == [tmp_path / "m.mhd", tmp_path / "m.raw"]
    metaimageio.write(str(tmp_path / "l.mha"), a)
    assert source_files(tmp_path / "l.mha") == [tmp_path / "l.mha"]
    header = f"NDims = 3\nDimSize = {SHAPE[2]} {SHAPE[1]} {SHAPE[0]}\nElementType = MET_UCHAR\nElementDataFile = "
    for k, image in enumerate(a):
        image.tofile(tmp_path / f"z{k:02d}.raw")
    slices = [tmp_path / f"z{k:02d}.raw" for k in range(SHAPE[0])]
    (tmp_path / "list.mhd").write_text(header + "LIST\n" + "".join(f"{p.name}\n" for p in slices))
    (tmp_path / "pattern.mhd").write_text(header + f"z%02d.raw 0 {SHAPE[0] - 1} 1\n")
    for name in ("list.mhd", "pattern.mhd"):
        assert source_files(tmp_path / name) == [tmp_path / name, *slices], name
        np.testing.assert_array_equal(read_file(tmp_path / name).array, a)
    (tmp_path / "stack").mkdir()
    for k, image in enumerate(a):
        tifffile.imwrite(tmp_path / "stack" / f"s{k}.tif", image)
    assert source_files(tmp_path / "stack") == [tmp_path / "stack" / f"s{k}.tif" for k in range(SHAPE[0])]
    assert source_files(tmp_path / "v.npy") == [tmp_path / "v.npy"]


def test20_compressed_metaimage(tmp_path: Path, metaimageio) -> None:
    a = samples("int16")
    for name in ("z.mha", "z.mhd"):
        metaimageio.write(str(tmp_path / name), a, CompressedData=True, ElementSpacing=list(SPACING),
                          Offset=list(ORIGIN))
        check(read_quietly(tmp_path / name), a)


def test21_vti_whose_extent_does_not_start_at_0(tmp_path: Path) -> None:
    """VTK's origin is the position of index 0: the first sample, at the extent's first index,
    lies that many steps along the direction matrix from it."""
    require_module("vtkmodules", "vtk")
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOXML import vtkXMLImageDataWriter

    a = np.arange(24, dtype=np.uint16).reshape(2, 3, 4)
    for name, direction in (("v.vti", None), ("flip.vti", (-1, 0, 0, 0, 1, 0, 0, 0, 1))):
        image = vtkImageData()
        image.SetExtent(10, 13, 0, 2, 0, 1)
        image.SetSpacing(2, 1, 1)
        image.SetOrigin(*ORIGIN)
        if direction is not None:
            image.SetDirectionMatrix(*direction)
        image.GetPointData().SetScalars(numpy_to_vtk(a.reshape(-1)))
        writer = vtkXMLImageDataWriter()
        writer.SetFileName(str(tmp_path / name))
        writer.SetInputData(image)
        assert writer.Write() == 1
    f = read_quietly(tmp_path / "v.vti")
    np.testing.assert_array_equal(f.array, a)
    assert f.spacing == (2, 1, 1) and f.origin == (ORIGIN[0] + 20, ORIGIN[1], ORIGIN[2])
    f = read_quietly(tmp_path / "flip.vti")  # x runs backwards from ORIGIN - 20: flipped, last sample first
    np.testing.assert_array_equal(f.array, a[:, :, ::-1])
    assert f.spacing == (2, 1, 1) and f.origin == (ORIGIN[0] - 20 - 3 * 2, ORIGIN[1], ORIGIN[2])


def test22_nrrd_crlf_header_and_compressed_data(tmp_path: Path, nrrd) -> None:
    """A CRLF header ends at its first empty line, whatever the data hold (here "\\n\\n"); the
    deflate bound on compressed sizes is gzip's only (bzip2 compresses 128^3 zeros to 48 bytes)."""
    newlines = _nrrd_file(tmp_path / "crlf.nrrd", "sizes: 4 3 2", bytes([10] * 24), newline="\r\n")
    np.testing.assert_array_equal(read_quietly(newlines).array, np.full((2, 3, 4), 10, np.uint8))
    zeros = np.zeros((128, 128, 128), np.uint8)
    nrrd.write(str(tmp_path / "bz.nrrd"), zeros, {"encoding": "bzip2"}, index_order="C")
    assert (tmp_path / "bz.nrrd").stat().st_size < 1000
    np.testing.assert_array_equal(read_quietly(tmp_path / "bz.nrrd").array, zeros)
    nrrd.write(str(tmp_path / "gz.nrrd"), zeros[:2, :3, :4], {"encoding": "gzip"}, index_order="C")
    lying = (tmp_path / "gz.nrrd").read_bytes().replace(b"sizes: 4 3 2", b"sizes: 40000 30000 20000")
    (tmp_path / "lie.nrrd").write_bytes(lying)
    with pytest.raises(ValueError, match=r"^lie.nrrd: the header promises 24000000000000 bytes \(sizes \(40000, "
                                         r"30000, 20000\)\) but \d+ compressed bytes hold at most \d+$"):
        read_file(tmp_path / "lie.nrrd")


def test23_nrrd_axis_mins_of_cell_centred_axes(tmp_path: Path, nrrd) -> None:
    """A cell-centred axis's min is the edge of its first cell: the sample is half a spacing on."""
    fields = "sizes: 4 3 2; spacings: 2 3 4; axis mins: 1 1 1"
    for name, centers in (("c.nrrd", "centers: cell node cell"), ("cc.nrrd", "centerings: cell node cell")):
        f = read_quietly(_nrrd_file(tmp_path / name, f"{fields}; {centers}", bytes(24)))
        assert f.spacing == (2, 3, 4) and f.origin == (2, 1, 3), name
    assert read_quietly(_nrrd_file(tmp_path / "n.nrrd", fields, bytes(24))).origin == (1, 1, 1)


def test24_tiff_folder_passes_over_hidden_files(tmp_path: Path, tifffile) -> None:
    a = samples("uint8")
    for z in range(SHAPE[0]):
        tifffile.imwrite(tmp_path / f"s{z}.tif", a[z])
    (tmp_path / "._s0.tif").write_bytes(b"\0\5\26\7" + bytes(100))  # a macOS resource fork (AppleDouble)
    check(read_quietly(tmp_path), a, (1, 1, 1), (0, 0, 0))


def test25_nifti_spacing_is_that_of_the_transform_in_use(tmp_path: Path, nib) -> None:
    """With sform_code > 0 the sform (any affine) places the grid, and pixdim need not agree with
    it: the spacing is the length of its axes. A qform alone scales a rotation by pixdim."""
    a = samples("int16")
    c, s = np.cos(0.3), np.sin(0.3)
    rotated = nifti_affine()
    rotated[:3, :3] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.diag(SPACING)
    image = nib.Nifti1Image(a.transpose(2, 1, 0), None)
    image.set_qform(np.diag([4.0, 5.0, 6.0, 1.0]), code=1)  # pixdim 4 5 6
    image.set_sform(rotated, code=2)
    nib.save(image, str(tmp_path / "sform.nii"))
    assert nib.load(str(tmp_path / "sform.nii")).header.get_zooms() == (4, 5, 6)
    with pytest.warns(FormatWarning, match="rotated or sheared"):
        check(read_file(tmp_path / "sform.nii"), a)
    image = nib.Nifti1Image(a.transpose(2, 1, 0), None)
    image.set_qform(rotated, code=1)
    nib.save(image, str(tmp_path / "qform.nii"))
    with pytest.warns(FormatWarning, match="rotated or sheared"):
        f = read_file(tmp_path / "qform.nii")
    assert f.spacing == SPACING and f.origin == pytest.approx(ORIGIN)  # pixdim, exactly


# ---- compressed data: read no further than the header or name promises ----------------------------

# 16 MiB of zeros, compressed: decompression bombs of 16 KiB (gzip, zlib) and 40 bytes (bzip2).
BOMB = 16 << 20


def peak_of(read) -> tuple[int, Any]:
    """The most memory (bytes) that Python and numpy held at once while read() ran, and what it
    returned."""
    tracemalloc.start()
    try:
        result = read()
        return tracemalloc.get_traced_memory()[1], result
    finally:
        tracemalloc.stop()


def peak_bytes(read) -> tuple[int, str]:
    """peak_of(read), for a read() that raises a ValueError: its message."""

    def failing() -> str:
        with pytest.raises(ValueError) as error:
            read()
        return str(error.value)

    return peak_of(failing)


@pytest.mark.parametrize("encoding", ["bzip2", "gzip"])
def test26_nrrd_compressed_data_are_read_no_further_than_the_sizes(tmp_path: Path, encoding: str, nrrd,
                                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """A stream that decompresses to more than the header's sizes (a bomb: pynrrd inflates all of
    it) or to less is refused with both counts, and one cut short says how far it got; memory
    stays within the sizes, which are checked against the memory available first."""
    compress = bz2.compress if encoding == "bzip2" else gzip.compress
    bomb = _nrrd_file(tmp_path / "bomb.nrrd", "sizes: 4 3 2", compress(bytes(BOMB)), encoding=encoding)
    peak, message = peak_bytes(lambda: read_file(bomb))
    assert message == (f"bomb.nrrd: the header promises 24 bytes (sizes (4, 3, 2), 1-byte samples), got more than 24 "
                       f"from its {encoding} data")
    assert peak < BOMB // 4, peak
    short = _nrrd_file(tmp_path / "short.nrrd", "sizes: 4 3 2", compress(bytes(20)), encoding=encoding)
    with pytest.raises(ValueError, match=rf"^short.nrrd: the header promises 24 bytes \(sizes \(4, 3, 2\), 1-byte "
                                         rf"samples\), got 20 from its {encoding} data$"):
        read_file(short)
    noise = np.random.default_rng(26).integers(0, 256, 2400, dtype=np.uint8).tobytes()
    cut = _nrrd_file(tmp_path / "cut.nrrd", "sizes: 40 30 2", compress(noise)[:-100], encoding=encoding)
    with pytest.raises(ValueError, match=rf"^cut.nrrd: not a readable NRRD file \(truncated or corrupt {encoding} "
                                         r"data after (\d+) of 2400 bytes: .+; the header promises 2400 bytes \(sizes "
                                         r"\(40, 30, 2\), 1-byte samples\)\)$") as error:
        read_file(cut)
    got = int(error.value.args[0].split(" after ")[1].split()[0])
    assert 0 < got < 2400 if encoding == "gzip" else got == 0  # bzip2 gives nothing of a block cut short
    monkeypatch.setattr("waveiso._memory.available", lambda: 2**20)
    big = _nrrd_file(tmp_path / "big.nrrd", "sizes: 128 128 128", compress(bytes(2**21)), encoding=encoding)
    with pytest.raises(ValueError, match=r"^big.nrrd: the header promises 2097152 bytes \(sizes \(128, 128, 128\), "
                                         r"1-byte samples\), but only 1048576 bytes of memory are available$"):
        read_file(big)


@pytest.mark.parametrize("encoding", ["bzip2", "gzip"])
def test26b_nrrd_negative_byte_skip(tmp_path: Path, encoding: str, nrrd) -> None:
    """As teem reads them: with gzip, "byte skip: -1" puts the data at the end of the
    decompressed stream, -N-1 N bytes before it (the stream is read twice, holding no more than
    the data); teem's bzip2 reader skips nothing for a negative skip."""
    compress = bz2.compress if encoding == "bzip2" else gzip.compress
    a = np.arange(24, dtype=np.uint8).reshape(2, 3, 4)
    last = _nrrd_file(tmp_path / "last.nrrd", "sizes: 4 3 2; byte skip: -1", compress(a.tobytes()), encoding=encoding)
    np.testing.assert_array_equal(read_quietly(last).array, a)
    headed = _nrrd_file(tmp_path / "headed.nrrd", "sizes: 4 3 2; byte skip: -1", compress(b"HDR!" + a.tobytes()),
                        encoding=encoding)
    if encoding == "bzip2":  # read from the start, as teem does: 4 bytes too many
        with pytest.raises(ValueError, match=r"^headed.nrrd: the header promises 24 bytes \(sizes \(4, 3, 2\), "
                                             r"1-byte samples\), got more than 24 from its bzip2 data$"):
            read_file(headed)
        return
    np.testing.assert_array_equal(read_quietly(headed).array, a)
    inner = _nrrd_file(tmp_path / "inner.nrrd", "sizes: 4 3 2; byte skip: -3",
                       gzip.compress(b"HDR!" + a.tobytes()[:10]) + gzip.compress(a.tobytes()[10:] + b"xy") + b"\n")
    inner.write_bytes(inner.read_bytes().replace(b"encoding: raw", b"encoding: gzip"))
    np.testing.assert_array_equal(read_quietly(inner).array, a)
    bomb = _nrrd_file(tmp_path / "bomb.nrrd", "sizes: 4 3 2; byte skip: -1", gzip.compress(bytes(BOMB) + a.tobytes()),
                      encoding="gzip")
    peak, f = peak_of(lambda: read_quietly(bomb))
    np.testing.assert_array_equal(f.array, a)
    assert peak < BOMB // 4, peak
    few = _nrrd_file(tmp_path / "few.nrrd", "sizes: 4 3 2; byte skip: -4", gzip.compress(a.tobytes()), encoding="gzip")
    with pytest.raises(ValueError, match=r"^few.nrrd: the header promises at least 27 bytes \(sizes \(4, 3, 2\), "
                                         r"1-byte samples, then 3 more at the end: a byte skip of -4\), got 24 from "
                                         r"its gzip data$"):
        read_file(few)


@pytest.mark.parametrize("encoding", ["bzip2", "gzip"])
def test26c_nrrd_byte_skip_is_dropped_as_it_is_decompressed(tmp_path: Path, encoding: str, nrrd,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    """Byte skip counts decompressed bytes, as in teem, and they are dropped as they come: the
    samples are an aligned array of their own (an odd skip too), and a skip of more than the
    memory available is no obstacle."""
    compress = bz2.compress if encoding == "bzip2" else gzip.compress
    a = np.arange(24, dtype=np.uint16).reshape(2, 3, 4)
    for skip in (1, 3):
        skipped = _nrrd_file(tmp_path / "skip.nrrd", f"sizes: 4 3 2; byte skip: {skip}",
                             compress(b"abc"[:skip] + a.tobytes()), encoding=encoding)
        skipped.write_bytes(skipped.read_bytes().replace(b"type: uint8", b"type: uint16\nendian: little"))
        f = read_quietly(skipped)
        np.testing.assert_array_equal(f.array, a)
        assert f.array.flags.aligned and f.array.flags.c_contiguous
    long_skip = _nrrd_file(tmp_path / "long_skip.nrrd", f"sizes: 4 3 2; byte skip: {BOMB}",
                           compress(bytes(BOMB) + bytes(range(24))), encoding=encoding)
    monkeypatch.setattr("waveiso._memory.available", lambda: 2**20)
    peak, f = peak_of(lambda: read_quietly(long_skip))
    np.testing.assert_array_equal(f.array.reshape(-1), np.arange(24))
    assert peak < BOMB // 4, peak


@pytest.mark.parametrize("encoding", ["bzip2", "gzip"])
def test26d_nrrd_bytes_after_the_compressed_stream_end_its_data(tmp_path: Path, encoding: str, nrrd) -> None:
    """Bytes after the stream that start no further gzip member or bzip2 stream end the data,
    as pynrrd and teem read them (a .raw.gz is stricter: test27)."""
    compress = bz2.compress if encoding == "bzip2" else gzip.compress
    a = np.arange(24, dtype=np.uint8).reshape(2, 3, 4)
    after = _nrrd_file(tmp_path / "after.nrrd", "sizes: 4 3 2", compress(a.tobytes()) + b"\n", encoding=encoding)
    np.testing.assert_array_equal(read_quietly(after).array, a)
    short = _nrrd_file(tmp_path / "short.nrrd", "sizes: 4 3 2", compress(a.tobytes()[:20]) + b"\n", encoding=encoding)
    with pytest.raises(ValueError, match=rf"^short.nrrd: the header promises 24 bytes \(sizes \(4, 3, 2\), 1-byte "
                                         rf"samples\), got 20 from its {encoding} data$"):
        read_file(short)


def test27_read_raw_gz_is_bounded_by_its_size_and_the_memory(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """read_raw itself (not only read_file, which checks deflate's bound first) refuses a size
    beyond the memory available, rather than fail allocating it, and reads a bomb no further
    than its size."""
    monkeypatch.setattr("waveiso._memory.available", lambda: 2**30)
    huge = tmp_path / "v_100000x100000x100000_uint8.raw.gz"
    huge.write_bytes(gzip.compress(bytes(100)))
    with pytest.raises(ValueError, match=r"^v_100000x100000x100000_uint8.raw.gz: expected 1000000000000000 bytes for "
                                         r"shape \(100000, 100000, 100000\) uint8, but only 1073741824 bytes of memory "
                                         r"are available$"):
        read_raw(huge)
    bomb = tmp_path / "v_64x64x64_uint8.raw.gz"
    bomb.write_bytes(gzip.compress(bytes(1 << 20)) * (BOMB >> 20))  # gzip members, read as one stream
    peak, message = peak_bytes(lambda: read_raw(bomb))
    assert message == ("v_64x64x64_uint8.raw.gz: expected 262144 bytes for shape (64, 64, 64) uint8, got more than "
                       "262144 from its gzip data")
    assert peak < BOMB // 4, peak
    a = samples("uint16")
    split = tmp_path / "v_9x7x5_uint16.raw.gz"
    split.write_bytes(gzip.compress(a[:2].tobytes()) + gzip.compress(a[2:].tobytes()))
    np.testing.assert_array_equal(read_raw(split), a)
    # Zero padding after a member is read as Python's gzip reads it; other bytes after it are an error.
    split.write_bytes(gzip.compress(a.tobytes()) + bytes(10) + gzip.compress(b"") + bytes(3))
    np.testing.assert_array_equal(read_raw(split), a)
    split.write_bytes(gzip.compress(a.tobytes()) + b"\n")
    with pytest.raises(ValueError, match=r"^v_9x7x5_uint16.raw.gz: truncated or corrupt gzip data after 630 of 630 "
                                         r"bytes \(bytes that start no gzip member follow its end: b'\\n'; expected "
                                         r"630 bytes for shape \(5, 7, 9\) uint16\)$"):
        read_raw(split)
    split.write_bytes(gzip.compress(a.tobytes())[:-20])
    with pytest.raises(ValueError, match=r"^v_9x7x5_uint16.raw.gz: truncated or corrupt gzip data after \d+ of 630 "
                                         r"bytes \(the compressed data end before the end of the gzip stream; "
                                         r"expected 630 bytes for shape \(5, 7, 9\) uint16\)$"):
        read_raw(split)


def test28_multi_channel_metaimage_is_refused_before_its_data_are_read(tmp_path: Path, metaimageio,
                                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    def read(*args, **kwargs):
        raise AssertionError("the data were read")

    monkeypatch.setattr(metaimageio, "read", read)
    (tmp_path / "rgb.raw").write_bytes(bytes(3 * 24))
    (tmp_path / "rgb.mhd").write_text("ObjectType = Image\nNDims = 3\nDimSize = 4 3 2\nElementNumberOfChannels = 3\n"
                                      "ElementType = MET_UCHAR\nElementDataFile = rgb.raw\n")
    with pytest.raises(ValueError, match=r"^rgb.mhd: expected one channel per sample, got ElementNumberOfChannels = "
                                         r"3$"):
        read_file(tmp_path / "rgb.mhd")


def test29_compressed_metaimage_without_compressed_data_size(tmp_path: Path, metaimageio) -> None:
    """ITK takes the rest of the data file as the zlib stream where CompressedDataSize is absent
    (metaimageio refuses such a file), and ignores what follows the stream's end; the stream is
    read no further than DimSize, as in test26."""
    a = samples("int16")
    for name in ("z.mha", "z.mhd"):
        metaimageio.write(str(tmp_path / name), a, CompressedData=True, ElementSpacing=list(SPACING),
                          Offset=list(ORIGIN))
        header = (tmp_path / name).read_bytes()
        assert b"CompressedDataSize = " in header
        (tmp_path / name).write_bytes(b"".join(line for line in header.splitlines(keepends=True)
                                               if not line.startswith(b"CompressedDataSize")))
        check(read_quietly(tmp_path / name), a)
    zraw = next(tmp_path.glob("z.*raw"))
    zraw.write_bytes(zraw.read_bytes() + b"\0" * 100)
    check(read_quietly(tmp_path / "z.mhd"), a)
    for k in range(SHAPE[0]):  # a LIST: a zlib stream per slice file
        (tmp_path / f"s{k}.zraw").write_bytes(zlib.compress(a[k].tobytes()))
    (tmp_path / "list.mhd").write_text("ObjectType = Image\nNDims = 3\nDimSize = 9 7 5\nElementType = MET_SHORT\n"
                                       "CompressedData = True\nElementDataFile = LIST\n"
                                       + "".join(f"s{k}.zraw\n" for k in range(SHAPE[0])))
    check(read_quietly(tmp_path / "list.mhd"), a, (1, 1, 1), (0, 0, 0))
    header = b"ObjectType = Image\nNDims = 3\nDimSize = 4 3 2\nElementType = MET_UCHAR\nCompressedData = True\n"
    bomb = zlib.compress(bytes(BOMB))
    for name, size in (("bomb.mha", b""), ("sized.mha", b"CompressedDataSize = %d\n" % len(bomb))):
        (tmp_path / name).write_bytes(header + size + b"ElementDataFile = LOCAL\n" + bomb)
        peak, message = peak_bytes(lambda: read_file(tmp_path / name))
        assert message == (f"{name}: the header promises 24 bytes (DimSize 4 3 2, 1-byte samples), got more than 24 "
                           "from its zlib data")
        assert peak < BOMB // 4, peak
    (tmp_path / "cut.mha").write_bytes(header + b"CompressedDataSize = 5\nElementDataFile = LOCAL\n"
                                       + zlib.compress(bytes(24)))
    with pytest.raises(ValueError, match=r"^cut.mha: not a readable MetaImage file \(truncated or corrupt zlib data "
                                         r"after \d+ of 24 bytes: the compressed data end before the end of the zlib "
                                         r"stream; the header promises 24 bytes \(DimSize 4 3 2, 1-byte samples\)\)$"):
        read_file(tmp_path / "cut.mha")


def test30_metaimage_header_is_read_once_and_its_data_files_checked_first(tmp_path: Path, metaimageio,
                                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    """The header is parsed once (a LIST of many files is not reread with each question), and a
    missing data file is found before any is decompressed."""
    a = samples("int16")
    for k in range(SHAPE[0]):
        (tmp_path / f"s{k}.zraw").write_bytes(zlib.compress(a[k].tobytes()))
    header = tmp_path / "list.mhd"
    header.write_text("ObjectType = Image\nNDims = 3\nDimSize = 9 7 5\nElementType = MET_SHORT\nCompressedData = True\n"
                      "ElementDataFile = LIST\n" + "".join(f"s{k}.zraw\n" for k in range(SHAPE[0])))
    opened: list[Path] = []
    real_open = open

    def counting_open(file, *args, **kwargs):
        opened.append(Path(file))
        return real_open(file, *args, **kwargs)

    monkeypatch.setattr("builtins.open", counting_open)
    check(read_quietly(header), a, (1, 1, 1), (0, 0, 0))
    assert opened.count(header) == 1, opened
    (tmp_path / f"s{SHAPE[0] - 1}.zraw").unlink()

    def decompress_into(*args, **kwargs):
        raise AssertionError("a data file was decompressed")

    monkeypatch.setattr("waveiso.formats.decompress_into", decompress_into)
    with pytest.raises(ValueError, match=rf"^list.mhd: the header names the data file s{SHAPE[0] - 1}.zraw, which does "
                                         r"not exist$"):
        read_file(header)


class _FailingFile(io.BytesIO):
    """A data file whose reads fail as a disk's do."""

    name = "/data/scan.raw.gz"

    def read(self, size: int | None = -1) -> bytes:
        raise OSError(errno.EIO, "Input/output error")


@pytest.mark.parametrize("codec", ["gzip", "bzip2", "zlib"])
def test31_read_errors_are_no_corrupt_data(codec: str) -> None:
    """An error reading the file is an OSError naming it (as the CLI reports one), not "corrupt
    data"; data that do not decompress are (bz2 raises OSErrors of its own for them)."""
    with pytest.raises(OSError) as error:
        decompress_into("scan.nrrd", _FailingFile(), codec, np.empty(24, np.uint8), "promise", format_name="NRRD")
    assert not isinstance(error.value, ValueError)
    assert (error.value.errno, error.value.strerror, error.value.filename) == (errno.EIO, "Input/output error",
                                                                               "/data/scan.raw.gz")
    garbage = {"gzip": b"\x1f\x8b" + bytes(30), "bzip2": b"BZh9" + bytes(30), "zlib": b"x\x9c" + bytes(30)}[codec]
    with pytest.raises(ValueError, match=rf"^scan.nrrd: not a readable NRRD file \(truncated or corrupt {codec} data "
                                         r"after 0 of 24 bytes: .+; promise\)$"):
        decompress_into("scan.nrrd", io.BytesIO(garbage), codec, np.empty(24, np.uint8), "promise", format_name="NRRD")
