"""The numpy-side modules: cell lookup and gathering, synthetic volumes, raw files."""

from __future__ import annotations

import gzip
import itertools
from pathlib import Path

import numpy as np
import pytest
from conftest import extents, random_volume, special_points

import waveiso
from waveiso.cells import cells_containing, gather, locate, to_index_space
from waveiso.raw import read_raw
from waveiso.volumes import marschner_lobb

DEGREES = (1, 2, 3)


@pytest.mark.parametrize("degree", DEGREES)
def test01_locate_inverts_to_index_space(degree: int) -> None:
    seed = 5000 + degree
    volume = random_volume(seed)
    points = special_points(np.random.default_rng(seed), volume.shape)
    index, u = locate(points, volume.shape, degree)
    assert np.all((u >= 0) & (u <= 1)), f"seed={seed}"
    np.testing.assert_array_equal(to_index_space(index, u, degree), points)
    if degree % 2 == 1:  # the upper face belongs to the last cell inside, at u = 1
        assert np.all(index <= extents(volume.shape) - 1)


@pytest.mark.parametrize("degree", DEGREES)
def test02_gather_clamps_like_the_field(degree: int) -> None:
    """gather reads volume[z, y, x] into [cell, x, y, z], indices clamped to the volume."""
    seed = 5100 + degree
    rng = np.random.default_rng(seed)
    volume = random_volume(seed)
    hi = extents(volume.shape).astype(int)
    index = np.array(list(itertools.product(*[range(0, h + 1) for h in hi])))
    cells = gather(volume, index, degree)
    first = index - degree // 2
    for n in rng.integers(0, len(index), 20):
        for a, b, c in itertools.product(range(degree + 1), repeat=3):
            x, y, z = np.clip(first[n] + (a, b, c), 0, hi)
            assert cells[n, a, b, c] == volume[z, y, x], f"seed={seed} cell {index[n]}"


def test03_cells_containing_is_the_range_test() -> None:
    seed = 5200
    volume = random_volume(seed)
    for degree in DEGREES:
        found = cells_containing(volume, degree, 0.3)
        ranges = gather(volume, found, degree).reshape(len(found), -1)
        assert np.all((ranges.min(axis=1) <= 0.3) & (ranges.max(axis=1) >= 0.3)), f"seed={seed}"
        low = 0 if degree % 2 == 1 else 1
        n_all = np.prod([n - 1 - low for n in volume.shape])
        assert 0 < len(found) <= n_all


def test04_marschner_lobb() -> None:
    volume = marschner_lobb(21)
    assert volume.shape == (21, 21, 21) and volume.dtype == np.float64
    assert 0.0 <= volume.min() and volume.max() <= 1.0
    # z = -1 at index 0: 1 - sin(-pi/2) = 2 dominates; z = +1 at the top: small values
    assert volume[0].mean() > volume[-1].mean()
    with pytest.raises(ValueError, match="at least 2"):
        marschner_lobb(1)


@pytest.mark.parametrize("compressed", [False, True])
def test05_read_raw(tmp_path: Path, compressed: bool) -> None:
    data = np.arange(2 * 3 * 4, dtype="<u2").reshape(2, 3, 4)  # (z, y, x) = 2, 3, 4
    path = tmp_path / ("tiny_4x3x2_uint16.raw" + (".gz" if compressed else ""))
    path.write_bytes(gzip.compress(data.tobytes()) if compressed else data.tobytes())
    got = read_raw(path)
    assert got.shape == (2, 3, 4) and got.dtype == np.uint16
    np.testing.assert_array_equal(got, data)
    values, _ = waveiso.evaluate(got.astype(np.float64), np.array([[3.0, 2.0, 1.0]]), 1)
    assert values[0] == data[1, 2, 3]


def test06_read_raw_errors(tmp_path: Path) -> None:
    path = tmp_path / "short_4x4x4_uint8.raw"
    path.write_bytes(b"\0" * 10)
    with pytest.raises(ValueError, match="expected 64 bytes .* got 10"):
        read_raw(path)
    odd = tmp_path / "volume.bin"
    odd.write_bytes(b"\0" * 8)
    with pytest.raises(ValueError, match="NAME_64x64x32_uint8"):
        read_raw(odd)
    assert read_raw(odd, shape=(1, 2, 4), dtype="uint8").shape == (1, 2, 4)
    assert read_raw(odd, shape=(1, 1, 4), dtype=np.uint16).dtype == np.uint16
    # numpy's codes are refused: 'u8' is uint64 to numpy, uint8 to many a reader
    code = tmp_path / "v_1x1x1_u8.raw"
    code.write_bytes(b"\0" * 8)
    with pytest.raises(ValueError, match=r"v_1x1x1_u8\.raw: expected a dtype name such as uint8, int16 or float32, "
                                         r"got 'u8' \(numpy reads it as uint64\)"):
        read_raw(code)


def test07_raw_names_in_any_case(tmp_path: Path) -> None:
    from waveiso.raw import parse_raw_name

    assert parse_raw_name("a_4x3x2_UINT16.RAW") == parse_raw_name("A_4X3X2_uint16.Raw.Gz") == ((2, 3, 4), "uint16")
    data = np.arange(24, dtype="<u2").reshape(2, 3, 4)
    with gzip.open(tmp_path / "v_4x3x2_uint16.RAW.GZ", "wb") as f:
        f.write(data.tobytes())
    np.testing.assert_array_equal(read_raw(tmp_path / "v_4x3x2_uint16.RAW.GZ"), data)


def test08_write_errors_name_the_file_asked_for(tmp_path: Path) -> None:
    from waveiso.image import write_files

    missing = tmp_path / "missing" / "x.png"
    with pytest.raises(OSError) as error:
        write_files({tmp_path / "ok.png": b"1", missing: b"2"})
    assert error.value.filename == str(missing) and ".part" not in str(error.value)
    assert list(tmp_path.iterdir()) == []  # nothing written, no temporary file left


def test09_cells_containing_is_every_cell_a_brute_force_loop_finds() -> None:
    """cells_containing finds exactly the cells, no more and no fewer, that a plain loop over every
    cell of the docstring's range finds (odd d: i = 0..n-2; even d: i = 1..n-2 per axis), each
    cell's coefficients read sample by sample (indices i - d//2 .. i - d//2 + d, clamped). The
    isovalues include a sample value itself (the range test is inclusive at both ends) and values
    outside the volume's range (no cell)."""
    seed = 5300
    volume = random_volume(seed, (4, 5, 6))
    nz, ny, nx = volume.shape
    for degree in DEGREES:
        low = 0 if degree % 2 == 1 else 1
        for iso in (0.3, -0.55, float(volume[2, 3, 1]), float(volume.max()), -1.5, 1.5):
            expected = []
            for i, j, k in itertools.product(range(low, nx - 1), range(low, ny - 1), range(low, nz - 1)):
                values = [volume[min(max(k - degree // 2 + c, 0), nz - 1), min(max(j - degree // 2 + b, 0), ny - 1),
                                 min(max(i - degree // 2 + a, 0), nx - 1)]
                          for a, b, c in itertools.product(range(degree + 1), repeat=3)]
                if min(values) <= iso <= max(values):
                    expected.append((i, j, k))
            found = cells_containing(volume, degree, iso)
            assert found.shape == (len(found), 3), f"seed={seed} degree={degree} iso={iso}"
            found_set = {tuple(int(v) for v in row) for row in found}
            assert len(found_set) == len(found), f"seed={seed} degree={degree} iso={iso}: a cell twice"
            assert found_set == set(expected), (f"seed={seed} degree={degree} iso={iso}: missing "
                                                f"{sorted(set(expected) - found_set)}, extra "
                                                f"{sorted(found_set - set(expected))}")
            if abs(iso) > 1:
                assert not expected, f"seed={seed}: iso {iso} is outside the samples' range [-1, 1]"
            elif iso == float(volume[2, 3, 1]) or iso == float(volume.max()):
                assert expected, f"seed={seed}: a sample's own value is in the range of the cells that read it"


def test10_read_volume_axis_order(tmp_path: Path) -> None:
    """read_volume returns (nz, ny, nx) with sample (x, y, z) at [z, y, x], for raw files stored x
    fastest (the name says X x Y x Z) and for .npy files (C and Fortran order alike). Every
    extent differs and every sample is distinct, so any permutation of the axes shows."""
    from waveiso.files import read_volume

    nx, ny, nz = 7, 5, 3
    a = np.arange(nx * ny * nz, dtype="<u2").reshape(nz, ny, nx) * 3 + 1
    # the raw bytes written sample by sample, x fastest, then y, then z: independent of numpy's order
    stream = np.array([a[z, y, x] for z in range(nz) for y in range(ny) for x in range(nx)], dtype="<u2")
    named = tmp_path / f"v_{nx}x{ny}x{nz}_uint16.raw"
    named.write_bytes(stream.tobytes())
    anonymous = tmp_path / "v.bin"
    anonymous.write_bytes(stream.tobytes())
    np.save(tmp_path / "c.npy", a)
    np.save(tmp_path / "f.npy", np.asfortranarray(a))
    for label, got in (("raw by name", read_volume(named)),
                       ("raw with shape", read_volume(anonymous, shape=(nz, ny, nx), dtype="uint16")),
                       ("npy", read_volume(tmp_path / "c.npy")), ("Fortran npy", read_volume(tmp_path / "f.npy"))):
        assert got.shape == (nz, ny, nx) and got.dtype == np.uint16, (label, got.shape, got.dtype)
        np.testing.assert_array_equal(got, a, err_msg=label)
        for x, y, z in ((6, 0, 0), (0, 4, 0), (0, 0, 2), (5, 3, 1)):
            assert got[z, y, x] == stream[x + nx * (y + ny * z)], (label, x, y, z)
            # and the renderer's field at index point (x, y, z) is that sample (tri-linear, on the grid)
            values, _ = waveiso.evaluate(got.astype(np.float64), np.array([[x, y, z]], dtype=np.float64), 1)
            assert values[0] == stream[x + nx * (y + ny * z)], (label, x, y, z)
    # the shape is (nz, ny, nx): given the other way round, the same bytes read as another array
    swapped = read_volume(anonymous, shape=(nx, ny, nz), dtype="uint16")
    assert swapped.shape == (nx, ny, nz) and not np.array_equal(swapped.transpose(2, 1, 0), a)
