"""waveiso.load / waveiso.read_file on Zarr stores and HDF5 files, written here by zarr and h5py
themselves: round trips of samples, spacing and origin (exact); OME-Zarr v0.4 (Zarr format 2)
and v0.5 (format 3) with transformations at both levels, permuted axes and t/c axes of size 1;
plain arrays and groups; dataset=; sample-type conversion; every refusal as a one-line
ValueError that starts with the file name; and the CLI (info, render, --dataset, outputs that
would land in the input store)."""

from __future__ import annotations

import json
import subprocess
import sys
import types
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import ball, cli, require_module

import waveiso
from waveiso.formats import FormatWarning, read_file, source_files

SHAPE = (5, 7, 9)  # (nz, ny, nx), all different
SPACING = (0.5, 0.75, 2.0)  # (x, y, z)
ORIGIN = (1.0, -2.0, 3.5)
# OME-Zarr transformations at both levels, (x, y, z): world = MS_SCALE * (DS_SCALE * i + DS_SHIFT) + MS_SHIFT.
DS_SCALE, DS_SHIFT = (0.5, 0.75, 2.0), (1.0, -2.0, 3.5)
MS_SCALE, MS_SHIFT = (2.0, 4.0, 0.25), (-1.5, 0.5, 10.0)
OME_SPACING = tuple(m * d for m, d in zip(MS_SCALE, DS_SCALE))
OME_ORIGIN = tuple(m * d + t for m, d, t in zip(MS_SCALE, DS_SHIFT, MS_SHIFT))
ISO = 40.0  # conftest.ball: a sphere


@pytest.fixture
def zarr():
    zarr = require_module("zarr")
    if int(zarr.__version__.split(".")[0]) < 3:
        pytest.skip(f"zarr {zarr.__version__}: these tests need zarr 3 (pinned in requirements-dev.txt)")
    return zarr


@pytest.fixture
def h5py():
    return require_module("h5py")


def samples(dtype: str = "uint16", seed: int = 14) -> np.ndarray:
    """(nz, ny, nx) with a distinct value per sample where the type allows it."""
    return np.random.default_rng(seed).permutation(np.prod(SHAPE)).reshape(SHAPE).astype(dtype)


def check(file, array: np.ndarray, spacing=SPACING, origin=ORIGIN) -> None:
    assert file.array.shape == SHAPE and file.dims == SHAPE[::-1]
    np.testing.assert_array_equal(file.array, array)
    assert file.spacing == spacing and file.origin == origin  # exact: every number is a binary fraction


def axis(name: str) -> dict:
    return {"name": name, "type": {"t": "time", "c": "channel"}.get(name, "space")}


def per_axis(axes: str, xyz: tuple[float, float, float], other: float) -> list[float]:
    """An OME-Zarr vector over ``axes`` (e.g. "tczyx") from its (x, y, z) values."""
    return [xyz["xyz".index(a)] if a in "xyz" else other for a in axes]


def write_ome(zarr, path: Path, a: np.ndarray, axes: str, zarr_format: int) -> None:
    """``a`` (nz, ny, nx) as an OME-Zarr image of two levels with the given axis order; v0.4
    metadata for format 2, v0.5 (under "ome") for format 3."""
    group = zarr.open_group(str(path), mode="w", zarr_format=zarr_format)
    space = [n for n in axes if n in "xyz"]
    datasets = []
    for k, level in enumerate([a, a[::2, ::2, ::2]]):
        data = level.transpose(["zyx".index(n) for n in space])  # the file's order of x, y and z
        data = data.reshape([1 if n in "tc" else data.shape[space.index(n)] for n in axes])  # t and c of size 1
        group.create_array(str(k), shape=data.shape, dtype=data.dtype)[...] = data
        scale = tuple(s * 2**k for s in DS_SCALE)
        datasets.append({"path": str(k), "coordinateTransformations": [
            {"type": "scale", "scale": per_axis(axes, scale, 1.0)},
            {"type": "translation", "translation": per_axis(axes, DS_SHIFT, 0.0)}]})
    multiscale = {"name": "image", "axes": [axis(n) for n in axes], "datasets": datasets,
                  "coordinateTransformations": [{"type": "scale", "scale": per_axis(axes, MS_SCALE, 1.0)},
                                                {"type": "translation", "translation": per_axis(axes, MS_SHIFT, 0.0)}]}
    if zarr_format == 2:
        group.attrs["multiscales"] = [{"version": "0.4", **multiscale}]
    else:
        group.attrs["ome"] = {"version": "0.5", "multiscales": [multiscale]}


def write_h5(h5py, path: Path, datasets: dict[str, np.ndarray], attrs: dict | None = None) -> Path:
    with h5py.File(path, "w") as f:
        for name, data in datasets.items():
            f[name] = data
            for key, value in (attrs or {}).items():
                f[name].attrs[key] = value
    return path


# ---- Zarr -----------------------------------------------------------------------------------------

@pytest.mark.parametrize("zarr_format", [2, 3])
def test01_zarr_array_store(tmp_path: Path, zarr, zarr_format: int) -> None:
    a = samples("uint16")
    zarr.create_array(str(tmp_path / "v.zarr"), shape=SHAPE, dtype=a.dtype, chunks=(2, 3, 4),
                      zarr_format=zarr_format)[...] = a
    f = read_file(tmp_path / "v.zarr")
    assert f.format == "zarr" and f.array.dtype == np.uint16 and f.stored_dtype == "uint16"
    assert f.dataset is None  # the store is the array: no dataset= names it
    check(f, a, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0))
    check(read_file(tmp_path / "v.zarr", spacing=SPACING, origin=ORIGIN), a)
    volume = waveiso.load(tmp_path / "v.zarr", spacing=SPACING, origin=ORIGIN)
    assert volume.shape == SHAPE and volume.spacing == SPACING and volume.origin == ORIGIN
    assert source_files(tmp_path / "v.zarr") == [tmp_path / "v.zarr"]  # the store as a whole


@pytest.mark.parametrize("zarr_format", [2, 3])
def test02_zarr_group_with_one_3d_array(tmp_path: Path, zarr, zarr_format: int) -> None:
    a = samples("float32")
    group = zarr.open_group(str(tmp_path / "g.zarr"), mode="w", zarr_format=zarr_format)
    group.create_array("scan/volume", shape=SHAPE, dtype=a.dtype)[...] = a
    group.create_array("thumbnail", shape=(7, 9), dtype="uint8")  # not 3-D: not a candidate
    f = read_file(tmp_path / "g.zarr")
    check(f, a, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0))
    assert f.dataset == "scan/volume"  # the one it chose, as dataset= names it
    for name in ("scan/volume", "/scan/volume", "scan"):  # an array, with a leading slash, its group
        named = read_file(tmp_path / "g.zarr", dataset=name)
        np.testing.assert_array_equal(named.array, a)
        assert named.dataset == "scan/volume"
    # A folder holding Zarr metadata is a store whatever its name (here: a group inside one).
    np.testing.assert_array_equal(read_file(tmp_path / "g.zarr" / "scan").array, a)


@pytest.mark.parametrize("version", ["0.4", "0.5"])
def test03_ome_zarr(tmp_path: Path, zarr, version: str) -> None:
    """v0.4 in .zattrs of a format 2 store, axes t c z y x; v0.5 under "ome" in zarr.json of a
    format 3 store, axes c z x y (x and y swapped in the file)."""
    a = samples("uint16")
    zarr_format, axes = (2, "tczyx") if version == "0.4" else (3, "czxy")
    write_ome(zarr, tmp_path / "img.zarr", a, axes, zarr_format)
    metadata = tmp_path / "img.zarr" / (".zattrs" if version == "0.4" else "zarr.json")
    attrs = json.loads(metadata.read_text())
    assert ("multiscales" in attrs) if version == "0.4" else ("ome" in attrs["attributes"])
    f = read_file(tmp_path / "img.zarr")
    assert f.format == "zarr" and f.array.dtype == np.uint16 and f.dataset == "0"  # the full resolution
    check(f, a, OME_SPACING, OME_ORIGIN)
    # The coarser level, named by dataset=, with its own scale (twice the first) and the same shifts.
    coarse = read_file(tmp_path / "img.zarr", dataset="1")
    assert coarse.dataset == "1"
    np.testing.assert_array_equal(coarse.array, a[::2, ::2, ::2])
    assert coarse.spacing == tuple(2 * s for s in OME_SPACING) and coarse.origin == OME_ORIGIN
    volume = waveiso.load(tmp_path / "img.zarr")
    assert volume.spacing == OME_SPACING and volume.origin == OME_ORIGIN


def test03b_ome_zarr_level_found_otherwise_keeps_its_geometry(tmp_path: Path, zarr) -> None:
    """A level of an image is read with its geometry however it is reached: as the only array
    beneath a plain group (an image nested in one, with a single level), or as a store of its
    own in the image's folder (bioformats2raw's layout, image.zarr/0)."""
    a = samples("uint16")
    root = tmp_path / "plate.zarr"
    zarr.open_group(str(root), mode="w", zarr_format=2)
    image = zarr.open_group(str(root / "img"), mode="w", zarr_format=2)
    image.create_array("0", shape=SHAPE, dtype=a.dtype)[...] = a
    image.attrs["multiscales"] = [{"version": "0.4", "axes": [axis(n) for n in "zyx"], "datasets": [
        {"path": "0", "coordinateTransformations": [{"type": "scale", "scale": list(SPACING[::-1])},
                                                    {"type": "translation", "translation": list(ORIGIN[::-1])}]}]}]
    for path, dataset in ((root, None), (root, "img"), (root, "img/0"), (root / "img", None), (root / "img/0", None)):
        check(read_file(path, dataset=dataset), a)
    write_ome(zarr, tmp_path / "two.zarr", a, "tczyx", 2)
    coarse = read_file(tmp_path / "two.zarr" / "1")
    assert coarse.spacing == tuple(2 * s for s in OME_SPACING) and coarse.origin == OME_ORIGIN
    # an array store with no image above it: a plain array
    zarr.create_array(str(tmp_path / "plain.zarr"), shape=SHAPE, dtype=a.dtype, zarr_format=3)[...] = a
    check(read_file(tmp_path / "plain.zarr"), a, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0))


@pytest.mark.parametrize("zarr_format", [2, 3])
def test03b2_plain_zarr_geometry_from_attributes(tmp_path: Path, zarr, zarr_format: int) -> None:
    """A plain array's attributes spacing and origin (x, y, z), or element_size_um (z, y, x), as
    for an HDF5 dataset: in an array store, and in a group named by dataset=."""
    a = samples("float32")
    store = zarr.create_array(str(tmp_path / "s.zarr"), shape=SHAPE, dtype=a.dtype, zarr_format=zarr_format)
    store[...] = a
    store.attrs.update({"spacing": list(SPACING), "origin": list(ORIGIN)})
    check(read_file(tmp_path / "s.zarr"), a)
    group = zarr.open_group(str(tmp_path / "g.zarr"), mode="w", zarr_format=zarr_format)
    um = group.create_array("raw", shape=SHAPE, dtype=a.dtype)
    um[...] = a
    um.attrs["element_size_um"] = list(SPACING[::-1])
    check(read_file(tmp_path / "g.zarr"), a, SPACING, (0.0, 0.0, 0.0))
    check(read_file(tmp_path / "g.zarr", dataset="raw"), a, SPACING, (0.0, 0.0, 0.0))
    store.attrs["spacing"] = [1.0, -2.0, 1.0]
    with pytest.raises(ValueError, match=r"^s\.zarr: expected a positive finite spacing, got 1 -2 1 in the header"):
        read_file(tmp_path / "s.zarr")


def test03c_zarr_dimension_names_order_a_plain_array(tmp_path: Path, zarr) -> None:
    a = samples("uint16")
    for names, data in ((("x", "y", "z"), a.transpose()), (("C", "Z", "Y", "X"), a[None]),
                        (("y", "z", "x", "t"), a.transpose(1, 0, 2)[..., None])):
        path = tmp_path / f"{''.join(names)}.zarr"
        zarr.create_array(str(path), shape=data.shape, dtype=data.dtype, dimension_names=names)[...] = data
        check(read_file(path), a, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0))
    # names that are not x, y and z leave the array as it is, (nz, ny, nx)
    zarr.create_array(str(tmp_path / "abc.zarr"), shape=SHAPE, dtype=a.dtype, dimension_names=("a", "b", "c"))[...] = a
    check(read_file(tmp_path / "abc.zarr"), a, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0))
    zarr.create_array(str(tmp_path / "c3.zarr"), shape=(2,) + SHAPE, dtype=a.dtype, dimension_names=("c", "z", "y", "x"))
    with pytest.raises(ValueError, match=r"^c3\.zarr: expected size 1 along axis 'c', found 2 .*open_array\('c3\.zarr', "
                                         r"mode='r'\)\[0\]\) for c = 0$"):
        read_file(tmp_path / "c3.zarr")


def test04_ome_zarr_identity_and_no_multiscale_transform(tmp_path: Path, zarr) -> None:
    a = samples("uint8")
    group = zarr.open_group(str(tmp_path / "i.zarr"), mode="w", zarr_format=2)
    group.create_array("0", shape=SHAPE, dtype=a.dtype)[...] = a
    group.attrs["multiscales"] = [{"version": "0.4", "axes": [axis(n) for n in "zyx"], "datasets": [
        {"path": "0", "coordinateTransformations": [{"type": "scale", "scale": list(SPACING[::-1])},
                                                    {"type": "identity"}]}]}]
    check(read_file(tmp_path / "i.zarr"), a, SPACING, (0.0, 0.0, 0.0))


# ---- HDF5 -----------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["v.h5", "v.hdf5", "v.HE5"])
def test05_hdf5_round_trip(tmp_path: Path, h5py, name: str) -> None:
    a = samples("int16")
    write_h5(h5py, tmp_path / name, {"data/volume": a, "labels": a[0]},
             {"spacing": SPACING, "origin": ORIGIN})  # labels is 2-D: not a candidate
    f = read_file(tmp_path / name)
    assert f.format == "hdf5" and f.array.dtype == np.int16 and f.dataset == "data/volume"
    check(f, a)
    for dataset in ("data/volume", "/data/volume", "data"):
        named = read_file(tmp_path / name, dataset=dataset)
        check(named, a)
        assert named.dataset == "data/volume"
    assert source_files(tmp_path / name) == [tmp_path / name]


def test06_hdf5_element_size_um_and_no_geometry(tmp_path: Path, h5py) -> None:
    a = samples("uint8")
    # ilastik / Fiji: the sample size in micrometres, (z, y, x).
    write_h5(h5py, tmp_path / "um.h5", {"exported_data": a}, {"element_size_um": SPACING[::-1]})
    check(read_file(tmp_path / "um.h5"), a, SPACING, (0.0, 0.0, 0.0))
    # "spacing" (x, y, z) wins over element_size_um.
    write_h5(h5py, tmp_path / "both.h5", {"v": a}, {"spacing": SPACING, "element_size_um": (9.0, 9.0, 9.0)})
    check(read_file(tmp_path / "both.h5"), a, SPACING, (0.0, 0.0, 0.0))
    # with a channel axis of size 1, one size per axis of the dataset
    write_h5(h5py, tmp_path / "c.h5", {"v": a[..., None]}, {"element_size_um": (*SPACING[::-1], 1.0)})
    check(read_file(tmp_path / "c.h5"), a, SPACING, (0.0, 0.0, 0.0))
    write_h5(h5py, tmp_path / "plain.h5", {"v": a})
    check(read_file(tmp_path / "plain.h5"), a, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0))
    check(read_file(tmp_path / "plain.h5", spacing=SPACING, origin=ORIGIN), a)


# ---- sample types ---------------------------------------------------------------------------------

def write_samples(request: pytest.FixtureRequest, path: Path, a: np.ndarray) -> Path:
    """``a`` as a Zarr array store (format 2, which keeps a byte order) or an HDF5 dataset, by
    the extension of ``path``."""
    if path.suffix == ".zarr":
        zarr = request.getfixturevalue("zarr")
        zarr.create_array(str(path), shape=a.shape, dtype=a.dtype, zarr_format=2)[...] = a
        return path
    return write_h5(request.getfixturevalue("h5py"), path, {"v": a})


@pytest.mark.parametrize("name", ["v.zarr", "v.h5"])
@pytest.mark.parametrize("stored, converted", [("int32", "float64"), ("int8", "int16"), ("float16", "float32"),
                                               ("bool", "uint8"), (">u2", "uint16")])
def test07_conversions(tmp_path: Path, request: pytest.FixtureRequest, name: str, stored: str,
                       converted: str) -> None:
    a = (samples("uint8") % 2).astype(bool) if stored == "bool" else samples(stored)
    path = write_samples(request, tmp_path / name, a)
    with warnings.catch_warnings():
        warnings.simplefilter("error", FormatWarning)  # exact conversions: no warning
        f = read_file(path)
    assert f.stored_dtype == np.dtype(stored).name and f.array.dtype == converted and f.array.dtype.isnative
    np.testing.assert_array_equal(f.array, a.astype(converted))
    f.volume()


@pytest.mark.parametrize("name", ["odd.zarr", "odd.h5"])
def test08_64_bit_integers_beyond_2_53_are_a_warning(tmp_path: Path, request: pytest.FixtureRequest,
                                                     name: str) -> None:
    path = write_samples(request, tmp_path / name, samples("uint64") + np.uint64(2**60 + 1))
    with pytest.warns(FormatWarning, match=rf"{name}: \d+ uint64 samples beyond 2\^53 .* rounded in float64"):
        assert read_file(path).array.dtype == np.float64


# ---- bad files --------------------------------------------------------------------------------------

def _ome_group(zarr, path: Path, shape: tuple[int, ...], axes: str, transforms: list | None = None) -> None:
    group = zarr.open_group(str(path), mode="w", zarr_format=3)
    group.create_array("0", shape=shape, dtype="uint8")
    scale = [{"type": "scale", "scale": [1.0] * len(axes)}] if transforms is None else transforms
    group.attrs["ome"] = {"version": "0.5", "multiscales": [
        {"axes": [axis(n) for n in axes], "datasets": [{"path": "0", "coordinateTransformations": scale}]}]}


def _make_bad(tmp_path: Path, request: pytest.FixtureRequest, case: str) -> tuple[Path, dict]:
    """The file of a BAD case and the arguments of read_file. Cases named "zarr: ..." and
    "h5: ..." are written by zarr or h5py and skip without it."""
    a = samples("uint16")
    zarr = request.getfixturevalue("zarr") if case.startswith("zarr") else None
    h5py = request.getfixturevalue("h5py") if case.startswith("h5") else None
    if case in ("zarr: two 3-D arrays", "zarr: no 3-D array", "zarr: no such dataset", "zarr: dataset not 3-D",
                "zarr: a dataset path zarr refuses"):
        group = zarr.open_group(str(tmp_path / "g.zarr"), mode="w")
        group.create_array("flat", shape=(7, 9), dtype="uint8")
        if case in ("zarr: two 3-D arrays", "zarr: no such dataset", "zarr: a dataset path zarr refuses"):
            group.create_array("a", shape=SHAPE, dtype="uint16")
            group.create_array("sub/b", shape=SHAPE, dtype="float32")
        return tmp_path / "g.zarr", {"zarr: no such dataset": {"dataset": "c"},
                                     "zarr: dataset not 3-D": {"dataset": "flat"},
                                     "zarr: a dataset path zarr refuses": {"dataset": "sub/../a"}}.get(case, {})
    if case == "zarr: array store not 3-D":
        zarr.create_array(str(tmp_path / "flat.zarr"), shape=(7, 9), dtype="uint8")
        return tmp_path / "flat.zarr", {}
    if case in ("zarr: dataset= on an array store", "zarr: dims on a store"):
        zarr.create_array(str(tmp_path / "v.zarr"), shape=SHAPE, dtype="uint8")
        return tmp_path / "v.zarr", {"dataset": "0"} if "dataset" in case else {"dims": (9, 7, 5)}
    if case == "zarr: damaged chunk":
        zarr.create_array(str(tmp_path / "d.zarr"), shape=SHAPE, dtype="uint16", chunks=SHAPE)[...] = a
        chunk = tmp_path / "d.zarr" / "c" / "0" / "0" / "0"
        chunk.write_bytes(chunk.read_bytes()[:10])
        return tmp_path / "d.zarr", {}
    if case == "zarr: corrupt metadata":
        zarr.create_array(str(tmp_path / "j.zarr"), shape=SHAPE, dtype="uint16")
        (tmp_path / "j.zarr" / "zarr.json").write_text("{not json")
        return tmp_path / "j.zarr", {}
    ome = {"zarr ome: 3 channels": ((1, 3) + SHAPE, "tczyx", None),
           "zarr ome: 4 time points": ((4,) + SHAPE, "tzyx", None),
           "zarr ome: a 2-D image": ((1, 7, 9), "cyx", None),
           "zarr ome: fewer axes than dimensions": (SHAPE, "yx", None),
           "zarr ome: a transformation in a file": (SHAPE, "zyx", [{"type": "scale", "path": "scale.bin"}]),
           "zarr ome: zero scale": (SHAPE, "zyx", [{"type": "scale", "scale": [1.0, 0.0, 1.0]}])}
    if case in ome:
        _ome_group(zarr, tmp_path / "i.zarr", *ome[case])
        return tmp_path / "i.zarr", {}
    if case in ("zarr ome: a dataset without a path", "zarr ome: transformations not a list"):
        _ome_group(zarr, tmp_path / "m.zarr", SHAPE, "zyx")
        dataset = ({"coordinateTransformations": []} if "path" in case else
                   {"path": "0", "coordinateTransformations": {"type": "scale", "scale": [1.0, 1.0, 1.0]}})
        zarr.open_group(str(tmp_path / "m.zarr"), mode="a").attrs["ome"] = {"version": "0.5", "multiscales": [
            {"axes": [axis(n) for n in "zyx"], "datasets": [dataset]}]}
        return tmp_path / "m.zarr", {}
    if case == "h5: element_size_um of two sizes":
        return write_h5(h5py, tmp_path / "e.h5", {"v": a}, {"element_size_um": (1.0, 2.0)}), {}
    if case == "zarr ome: missing dataset":
        _ome_group(zarr, tmp_path / "m.zarr", SHAPE, "zyx")
        zarr.open_group(str(tmp_path / "m.zarr"), mode="a").attrs["ome"] = {"version": "0.5", "multiscales": [
            {"axes": [axis(n) for n in "zyx"], "datasets": [{"path": "s0"}]}]}
        return tmp_path / "m.zarr", {}
    if case == "a .zarr folder without metadata":
        (tmp_path / "e.zarr").mkdir()
        (tmp_path / "e.zarr" / "notes.txt").write_text("no metadata")
        return tmp_path / "e.zarr", {}
    if case == "a file named .zarr":
        (tmp_path / "f.zarr").write_bytes(b"PK\x03\x04")
        return tmp_path / "f.zarr", {}
    if case in ("h5: two 3-D datasets", "h5: no 3-D dataset", "h5: no such dataset", "h5: dataset not 3-D",
                "h5: dataset='/', the root"):
        datasets = {"flat": a[0]}
        if case in ("h5: two 3-D datasets", "h5: no such dataset"):
            datasets.update({"a": a, "g/b": a})
        write_h5(h5py, tmp_path / "v.h5", datasets)
        return tmp_path / "v.h5", {"h5: no such dataset": {"dataset": "c"}, "h5: dataset not 3-D": {"dataset": "flat"},
                                   "h5: dataset='/', the root": {"dataset": "/"}}.get(case, {})
    if case in ("h5: a soft link to nothing", "h5: an external link to a missing file"):
        path = write_h5(h5py, tmp_path / "l.h5", {"v": a})
        with h5py.File(path, "a") as f:
            f["soft"] = h5py.SoftLink("/gone")
            f["ext"] = h5py.ExternalLink("missing.h5", "/v")
        return path, {"dataset": "soft" if "soft" in case else "ext"}
    if case == "h5: not an HDF5 file":
        (tmp_path / "g.h5").write_bytes(b"garbage " * 100)
        return tmp_path / "g.h5", {}
    if case == "h5: truncated":
        write_h5(h5py, tmp_path / "ok.h5", {"v": samples("float64")})
        (tmp_path / "t.h5").write_bytes((tmp_path / "ok.h5").read_bytes()[:1500])
        return tmp_path / "t.h5", {}
    if case == "dataset= not a path":
        (tmp_path / "v.h5").write_bytes(b"")  # refused before the file is opened
        return tmp_path / "v.h5", {"dataset": 0}
    if case == "dataset= on a raw file":
        (tmp_path / "v_9x7x5_uint8.raw").write_bytes(bytes(315))
        return tmp_path / "v_9x7x5_uint8.raw", {"dataset": "v"}
    if case == "dataset= on .npy":
        np.save(tmp_path / "v.npy", a)
        return tmp_path / "v.npy", {"dataset": "v"}
    raise AssertionError(case)


BAD = {
    "zarr: two 3-D arrays": ("expected one 3-D array, found 2 (3-D arrays: a (5, 7, 9) uint16, sub/b (5, 7, 9) "
                             "float32); choose one with dataset= or --dataset NAME",),
    "zarr: no 3-D array": ("expected a 3-D array (nz, ny, nx), found none (arrays: flat (7, 9) uint8)",),
    "zarr: no such dataset": ("expected an array or group named 'c', found none (3-D arrays: a (5, 7, 9) uint16, "
                              "sub/b (5, 7, 9) float32)",),
    "zarr: dataset not 3-D": ("expected a 3-D array (nz, ny, nx), found 'flat' of shape (7, 9) (no 3-D arrays)",),
    "zarr: array store not 3-D": ("expected a 3-D volume of shape (nz, ny, nx), got shape (7, 9)",),
    "zarr: dataset= on an array store": ("expected a Zarr group holding '0', found a single array of shape "
                                         "(5, 7, 9)",),
    "zarr: dims on a store": ("dims= (--dims) is for raw files; a Zarr file knows its shape and dtype",),
    "zarr: damaged chunk": ("not a readable Zarr file (",),
    "zarr: corrupt metadata": ("not a readable Zarr file (",),
    "zarr ome: 3 channels": ("expected size 1 along axis 'c', found 3 (axes t, c, z, y, x, shape (1, 3, 5, 7, 9))",
                             "pick one by slicing in numpy, e.g. waveiso.Volume(zarr.open_array('i.zarr/0', "
                             "mode='r')[0, 0]) for c = 0"),
    "zarr ome: 4 time points": ("expected size 1 along axis 't', found 4", "[0]) for t = 0"),
    "zarr ome: a 2-D image": ("expected OME-Zarr axes x, y and z (once each), found c, y, x",),
    "zarr ome: fewer axes than dimensions": ("expected 3 OME-Zarr axes for dataset '0' of shape (5, 7, 9), found 2 "
                                             "(y, x)",),
    "zarr ome: a transformation in a file": ("expected OME-Zarr coordinateTransformations of type scale or "
                                             "translation with 3 numbers (one per axis), found {'type': 'scale', "
                                             "'path': 'scale.bin'}",),
    "zarr ome: zero scale": ("expected a positive finite spacing, got 1 0 1 in the header",),
    "zarr ome: missing dataset": ("expected the array 's0' that the OME-Zarr multiscales list, found none in group "
                                  "'/'",),
    "zarr: a dataset path zarr refuses": ("expected an array or group named 'sub/../a', found none",),
    "zarr ome: a dataset without a path": ("expected OME-Zarr multiscales listing their datasets by path",),
    "zarr ome: transformations not a list": ("expected OME-Zarr coordinateTransformations as a list, found {'type': "
                                             "'scale'",),
    "h5: element_size_um of two sizes": ("expected element_size_um to give 3 sizes (z, y, x), or one per axis of the "
                                         "dataset's shape (5, 7, 9), found array([1., 2.])",),
    "a .zarr folder without metadata": ("expected a Zarr store (a folder holding zarr.json, .zgroup or .zarray), "
                                        "found none",),
    "a file named .zarr": ("expected a Zarr store (a folder), found a file",),
    "h5: two 3-D datasets": ("expected one 3-D dataset, found 2 (3-D datasets: a (5, 7, 9) uint16, g/b (5, 7, 9) "
                             "uint16); choose one with dataset= or --dataset NAME",),
    "h5: no 3-D dataset": ("expected a 3-D dataset (nz, ny, nx), found none (datasets: flat (7, 9) uint16)",),
    "h5: no such dataset": ("expected a dataset or group named 'c', found none (3-D datasets: a (5, 7, 9) uint16, "
                            "g/b (5, 7, 9) uint16)",),
    "h5: a soft link to nothing": ("expected a dataset or group named 'soft', found a link to '/gone', whose target "
                                   "does not exist (3-D datasets: v (5, 7, 9) uint16)",),
    "h5: an external link to a missing file": ("found a link to '/v' in file 'missing.h5', whose target does not "
                                               "exist",),
    "h5: dataset not 3-D": ("expected a 3-D dataset (nz, ny, nx), found 'flat' of shape (7, 9) (no 3-D datasets)",),
    "h5: dataset='/', the root": ("expected a 3-D dataset (nz, ny, nx), found none",),
    "h5: not an HDF5 file": ("not a readable HDF5 file (",),
    "h5: truncated": ("not a readable HDF5 file (",),
    "dataset= not a path": ("expected the dataset as a path inside the file like 'images/raw', got 0",),
    "dataset= on a raw file": ("dataset= (--dataset) is for Zarr stores, HDF5 files and DICOM folders, which hold "
                               "several arrays or series; a raw file is read as one volume",),
    "dataset= on .npy": ("(--dataset) is for Zarr stores, HDF5 files and DICOM folders",
                         "a .npy file is read as one volume"),
}


@pytest.mark.parametrize("case", list(BAD))
def test09_bad_files_are_one_line_errors(tmp_path: Path, request: pytest.FixtureRequest, case: str) -> None:
    path, kwargs = _make_bad(tmp_path, request, case)
    with pytest.raises(ValueError) as error:
        read_file(path, **kwargs)
    message = str(error.value)
    assert "\n" not in message and message.startswith(f"{path.name}: "), message
    for fragment in BAD[case]:
        assert fragment in message, (case, message)


def test10_missing_or_old_library_names_the_package(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # The library is imported before the file is opened: these need not be valid.
    (tmp_path / "v.zarr").mkdir()
    (tmp_path / "v.zarr" / "zarr.json").write_text("{}")
    (tmp_path / "v.h5").write_bytes(b"")
    monkeypatch.setitem(sys.modules, "zarr", None)  # import zarr now raises ImportError
    monkeypatch.setitem(sys.modules, "h5py", None)
    with pytest.raises(ValueError, match=r"^v\.zarr: reading Zarr files needs the Python package 'zarr' "
                                         r"\(pip install zarr, or pip install 'waveiso\[formats\]'\)$"):
        read_file(tmp_path / "v.zarr")
    with pytest.raises(ValueError, match=r"^v\.h5: reading HDF5 files needs the Python package 'h5py' "
                                         r"\(pip install h5py, or pip install 'waveiso\[formats\]'\)$"):
        read_file(tmp_path / "v.h5")
    # zarr 2 (an older install) has another API.
    monkeypatch.setitem(sys.modules, "zarr", types.SimpleNamespace(__version__="2.18.3"))
    with pytest.raises(ValueError, match=r"^v\.zarr: reading Zarr stores needs zarr 3 or later, found zarr 2\.18\.3 "
                                         r"\(pip install 'zarr>=3'\)$"):
        read_file(tmp_path / "v.zarr")


def test11_import_waveiso_imports_neither_library() -> None:
    code = "import sys, waveiso; print(sorted(m for m in ('zarr', 'h5py') if m in sys.modules))"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0 and run.stdout.strip() == "[]", run.stdout + run.stderr


# ---- the command line -------------------------------------------------------------------------------

@pytest.fixture
def ball_zarr(tmp_path: Path, zarr) -> Path:
    """conftest's ball as an OME-Zarr image (v0.5) of two levels."""
    write_ome(zarr, tmp_path / "ball.zarr", ball(), "zyx", 3)
    return tmp_path / "ball.zarr"


@pytest.fixture
def ball_h5(tmp_path: Path, h5py) -> Path:
    """conftest's ball in an HDF5 file, beside a second volume."""
    return write_h5(h5py, tmp_path / "ball.h5", {"ball": ball(), "noise": np.zeros_like(ball())}, {"spacing": SPACING})


def test12_cli_info_zarr(capsys: pytest.CaptureFixture, ball_zarr: Path) -> None:
    code, out, err = cli(capsys, "info", ball_zarr, "--json")
    assert code == 0 and err == "", err
    report = json.loads(out)
    assert report["format"] == "zarr" and report["shape"] == list(ball().shape)
    assert report["spacing"] == list(OME_SPACING) and report["origin"] == list(OME_ORIGIN)
    code, out, err = cli(capsys, "info", ball_zarr, "--dataset", "1", "--json")
    assert code == 0 and json.loads(out)["shape"] == list(ball()[::2, ::2, ::2].shape), err


def test13_cli_info_hdf5_needs_dataset(capsys: pytest.CaptureFixture, ball_h5: Path) -> None:
    code, out, err = cli(capsys, "info", ball_h5)
    assert code == 1 and out == "" and err.count("\n") == 1, err
    assert err.startswith("waveiso: error: ball.h5: expected one 3-D dataset, found 2 (3-D datasets: ball "), err
    assert err.endswith("; choose one with dataset= or --dataset NAME\n"), err
    code, out, err = cli(capsys, "info", ball_h5, "--dataset", "ball", "--json")
    assert code == 0 and err == "", err
    report = json.loads(out)
    assert report["format"] == "hdf5" and report["spacing"] == list(SPACING)
    assert report["value_range"] == [float(ball().min()), float(ball().max())]


@pytest.mark.parametrize("kind", ["zarr", "h5"])
def test14_cli_render(capsys: pytest.CaptureFixture, request: pytest.FixtureRequest, tmp_path: Path,
                      kind: str) -> None:
    args = [request.getfixturevalue("ball_zarr")] if kind == "zarr" else [request.getfixturevalue("ball_h5"),
                                                                          "--dataset", "/ball"]
    code, out, err = cli(capsys, "render", *args, "--iso", ISO, "--size", "16x12", "-o", tmp_path / "out.png",
                         "--stats", tmp_path / "s.json")
    assert code == 0 and err == "", err
    assert (tmp_path / "out.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    stats = json.loads((tmp_path / "s.json").read_text())
    assert stats["hits"] > 0 and stats["volume"]["format"] == {"zarr": "zarr", "h5": "hdf5"}[kind]


def test15_cli_dataset_on_a_raw_file(capsys: pytest.CaptureFixture, tmp_path: Path, raw_file: Path) -> None:
    code, out, err = cli(capsys, "render", raw_file, "--dataset", "x", "--iso", ISO, "-o", tmp_path / "o.png")
    assert code == 1 and err == (f"waveiso: error: {raw_file.name}: dataset= (--dataset) is for Zarr stores, HDF5 "
                                 "files and DICOM folders, which hold several arrays or series; a raw file is read "
                                 "as one volume\n"), err
    assert not (tmp_path / "o.png").exists()


def test16_cli_never_writes_into_the_input_store(capsys: pytest.CaptureFixture, tmp_path: Path,
                                                ball_zarr: Path) -> None:
    before = {p: p.read_bytes() for p in ball_zarr.rglob("*") if p.is_file()}
    cases = [("-o", ball_zarr, "refusing to overwrite the input folder"),
             ("-o", ball_zarr / "out.png", "refusing to write into the input folder"),
             ("--depth", ball_zarr / "0" / "d.npy", "refusing to write into the input folder"),
             ("--stats", ball_zarr / "zarr.json", "refusing to write into the input folder")]
    for option, target, message in cases:
        args = ["-o", tmp_path / "o.png"] if option != "-o" else []
        code, out, err = cli(capsys, "render", ball_zarr, "--iso", ISO, "--size", "16x12", *args, option, target)
        assert code == 1 and err == f"waveiso: error: {option}: {message} {ball_zarr}\n", (target, err)
        assert {p: p.read_bytes() for p in ball_zarr.rglob("*") if p.is_file()} == before, target
    assert not (tmp_path / "o.png").exists()


def test17_hdf5_source_files_are_the_files_its_data_comes_from(capsys: pytest.CaptureFixture, tmp_path: Path,
                                                               monkeypatch: pytest.MonkeyPatch, h5py) -> None:
    """External links, virtual datasets' sources and external raw storage, at any depth, found
    beside the file or in the working directory; the CLI refuses to overwrite any of them."""
    a = samples("float32")
    beside, elsewhere = tmp_path / "data", tmp_path / "cwd"
    beside.mkdir(), elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    a.tofile(elsewhere / "ext.npy")  # external raw storage (a name --depth may take), relative to the working directory
    write_h5(h5py, beside / "deep.h5", {"d": a})
    with h5py.File(beside / "src.h5", "w") as f:  # a virtual source that links on to deep.h5
        f["s"] = a
        f["to_deep"] = h5py.ExternalLink("deep.h5", "/d")
    with h5py.File(beside / "main.h5", "w") as f:
        f.create_dataset("e", shape=SHAPE, dtype="f4", external=[("ext.npy", 0, a.nbytes)])
        layout = h5py.VirtualLayout(shape=SHAPE, dtype="f4")
        layout[:] = h5py.VirtualSource("src.h5", "s", shape=SHAPE)
        f.create_virtual_dataset("vds", layout)
        f["linked"] = h5py.ExternalLink(str(beside / "src.h5"), "/s")  # absolute, listed once
        f["gone"] = h5py.ExternalLink("missing.h5", "/v")
    main = beside / "main.h5"
    assert source_files(main) == [main, beside / "src.h5", Path("ext.npy"), beside / "deep.h5"]
    check(read_file(main, dataset="e"), a, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0))
    before = (elsewhere / "ext.npy").read_bytes()
    code, _, err = cli(capsys, "render", main, "--dataset", "e", "--iso", 0.5, "--size", "16x12",
                       "-o", tmp_path / "o.png", "--depth", elsewhere / "ext.npy")
    assert code == 1 and "--depth: refusing to overwrite the input file ext.npy (read for " in err, err
    assert (elsewhere / "ext.npy").read_bytes() == before and not (tmp_path / "o.png").exists()


def test18_arrays_larger_than_the_memory_are_refused_before_they_are_read(tmp_path: Path, zarr, h5py,
                                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    """Unwritten chunks take no room: files of kilobytes that declare a petabyte."""
    monkeypatch.setattr("waveiso._memory.available", lambda: 2**30)
    huge = (100000, 100000, 100000)
    with h5py.File(tmp_path / "v.h5", "w") as f:
        f.create_dataset("g/v", shape=huge, dtype="u1", chunks=(64, 64, 64))
    zarr.create_array(str(tmp_path / "plain.zarr"), shape=huge, chunks=(64, 64, 64), dtype="u1")
    zarr.create_array(str(tmp_path / "named.zarr"), shape=(1,) + huge, chunks=(1, 64, 64, 64), dtype="u2",
                      dimension_names=("c", "z", "y", "x"))
    for name, where, dtype, needed in (("v.h5", "g/v", "uint8", 10**15), ("plain.zarr", "/", "uint8", 10**15),
                                       ("named.zarr", "/", "uint16", 2 * 10**15)):
        with pytest.raises(ValueError, match=rf"^{name}: the array '{where}' of shape \(100000, 100000, 100000\) "
                                             rf"{dtype} needs {needed} bytes, but only 1073741824 bytes of memory "
                                             r"are available$"):
            read_file(tmp_path / name)
