"""``waveiso info`` (text and --json) and ``waveiso render`` on header formats: sizes, type,
geometry from the header, value range, histogram, suggested isovalues, and user errors as one
line on stderr with the exit codes of ``render`` (2 bad arguments, 1 bad files), never a
traceback. Most cases call the CLI in-process (fast); one runs the real console entry point."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import cli, require_module

import waveiso
from waveiso.info import otsu_thresholds


# The libraries that write (and read) the NRRD and NIfTI files, per test, not at module level: the
# tests of raw and .npy files need neither. Missing, they skip a test on a user's machine and fail
# it under CI, which installs both (requirements-dev.txt; conftest.require_module).
@pytest.fixture
def nrrd():
    return require_module("nrrd", "pynrrd")


@pytest.fixture
def nib():
    return require_module("nibabel")


SHAPE = (6, 10, 14)  # (nz, ny, nx)
SPACING = (0.5, 0.75, 2.0)
ORIGIN = (1.0, -2.0, 3.5)


def two_populations() -> np.ndarray:
    """A background of ~20 and a block of ~200 (uint8, (nz, ny, nx)): one obvious threshold."""
    rng = np.random.default_rng(15)
    a = rng.integers(10, 31, size=SHAPE)
    a[1:5, 2:8, 3:11] = rng.integers(190, 211, size=(4, 6, 8))
    return a.astype(np.uint8)


@pytest.fixture
def nrrd_file(tmp_path: Path, nrrd) -> Path:
    path = tmp_path / "block.nrrd"
    nrrd.write(str(path), two_populations(), {"space": "left-posterior-superior", "space directions": np.diag(SPACING),
                                              "space origin": list(ORIGIN)}, index_order="C")
    return path


def test01_text_report(capsys: pytest.CaptureFixture, nrrd_file: Path) -> None:
    code, out, err = cli(capsys, "info", nrrd_file)
    assert code == 0 and err == "", err
    lines = out.splitlines()
    assert lines[0] == f"file      {nrrd_file} (nrrd)"
    assert lines[1].startswith("dims      14x10x6 (x y z; array shape (nz, ny, nx) = (6, 10, 14))")
    assert "dtype     uint8" in lines and "spacing   0.5 0.75 2" in lines and "origin    1 -2 3.5" in lines
    a = two_populations()
    assert f"range     {a.min()} .. {a.max()} (mean {a.mean():.6g})" in lines
    bins = [line for line in lines if line.startswith("  [")]
    assert len(bins) == 16 and sum(int(b.split("]")[-1].split(")")[-1].split()[0]) for b in bins) == a.size
    suggested = [line for line in lines if line.startswith("suggested isovalues")]
    assert len(suggested) == 1 and "Otsu" in suggested[0]


def test02_json_report_and_suggested_isovalues(capsys: pytest.CaptureFixture, nrrd_file: Path) -> None:
    code, out, err = cli(capsys, "info", nrrd_file, "--json")
    assert code == 0 and err == ""
    report = json.loads(out)
    a = two_populations()
    assert report["format"] == "nrrd" and report["dims"] == [14, 10, 6] and report["shape"] == list(SHAPE)
    assert report["dtype"] == report["stored_dtype"] == "uint8"
    assert report["spacing"] == list(SPACING) and report["origin"] == list(ORIGIN)
    assert report["extent"] == [13 * 0.5, 9 * 0.75, 5 * 2.0]
    assert report["value_range"] == [float(a.min()), float(a.max())] and report["nonfinite_samples"] == 0
    assert sum(report["histogram"]["counts"]) == a.size and len(report["histogram"]["edges"]) == 17
    isos = report["suggested_isovalues"]
    assert isos == sorted(isos) and len(isos) >= 1
    # The two-class threshold lies in the gap between the background (<= 30) and the block (>= 190).
    assert any(30 < v < 190 for v in isos), isos
    # Every suggestion separates samples: some below, some above.
    assert all(a.min() < v < a.max() for v in isos)


def test02b_suggest_isovalues_is_what_info_suggests(capsys: pytest.CaptureFixture, nrrd_file: Path) -> None:
    """waveiso.suggest_isovalues: the report's suggestions, from the array or the VolumeFile;
    NaN samples are left out, a constant volume has none, and non-numbers are a TypeError."""
    code, out, _ = cli(capsys, "info", nrrd_file, "--json")
    want = json.loads(out)["suggested_isovalues"]
    assert code == 0 and want
    assert waveiso.suggest_isovalues(two_populations()) == want
    assert waveiso.suggest_isovalues(waveiso.read_file(nrrd_file)) == want
    with_nan = two_populations().astype(np.float32)
    with_nan[0, 0, 0] = np.nan
    assert waveiso.suggest_isovalues(with_nan) == want
    assert waveiso.suggest_isovalues(np.full((3, 3, 3), 7.0)) == []
    with pytest.raises(TypeError, match="samples: expected numbers"):
        waveiso.suggest_isovalues(np.array([["a"]]))


def test03_otsu_on_three_populations() -> None:
    values = np.concatenate([np.full(1000, 0.0), np.full(500, 50.0), np.full(300, 100.0)])
    counts, edges = np.histogram(values, bins=256, range=(0, 100))
    (t,) = otsu_thresholds(counts, edges, 2)
    t1, t2 = otsu_thresholds(counts, edges, 3)
    assert 0 < t <= 100 and 0 < t1 <= 50 < t2 <= 100


@pytest.mark.parametrize("levels, two, three", [((0, 1), [0.5], []), ((0, 255), [127.5], []),
                                                ((0, 100, 200), [50.390625], [50.390625, 150.0])])
def test03b_otsu_thresholds_lie_mid_gap(levels: tuple, two: list, three: list) -> None:
    """Labels and masks: every cut across the empty bins between two labels splits alike; the
    threshold is the middle of those cuts (bin edges 1/256 of the range apart), not the first."""
    a = np.zeros((20, 20, 20))
    a[5:15, 5:15, 5:15] = levels[1]
    if len(levels) == 3:
        a[8:12, 8:12, 8:12] = levels[2]
    counts, edges = np.histogram(a, bins=256, range=(a.min(), a.max()))
    assert otsu_thresholds(counts, edges, 2) == two and otsu_thresholds(counts, edges, 3) == three


def test03c_a_range_far_below_the_values_magnitude(capsys: pytest.CaptureFixture, tmp_path: Path) -> None:
    """numpy finds no bins in [1e5, 1e5 + 1e-9] by itself; offsets from the smallest value have
    them. float32 0 and its smallest subnormal have no value between them to suggest."""
    a = np.full((4, 4, 4), 1e5)
    a[0, 0, 0] = 1e5 + 1e-9
    np.save(tmp_path / "narrow.npy", a)
    code, out, err = cli(capsys, "info", tmp_path / "narrow.npy", "--json")
    report = json.loads(out)
    assert code == 0 and err == "" and sum(report["histogram"]["counts"]) == 64
    assert len(report["suggested_isovalues"]) == 1 and 1e5 < report["suggested_isovalues"][0] < 1e5 + 1e-9
    b = np.zeros((4, 4, 4), np.float32)
    b[0, 0, 0] = np.float32(1e-45)
    np.save(tmp_path / "subnormal.npy", b)
    code, out, err = cli(capsys, "info", tmp_path / "subnormal.npy")
    assert code == 0 and err == ""
    assert out.splitlines()[-1] == "suggested isovalues  (none: float32 has no value between the samples')"


def test04_overrides_raw_options_and_nonfinite(capsys: pytest.CaptureFixture, tmp_path: Path,
                                               nrrd_file: Path) -> None:
    code, out, _ = cli(capsys, "info", nrrd_file, "--json", "--spacing", "1", "2", "3", "--origin", "0", "0", "0")
    report = json.loads(out)
    assert code == 0 and report["spacing"] == [1, 2, 3] and report["origin"] == [0, 0, 0]
    raw = tmp_path / "anon.bin"
    raw.write_bytes(two_populations().astype(">u2").tobytes())
    code, out, err = cli(capsys, "info", raw, "--dims", "14", "10", "6", "--dtype", "uint16", "--byte-order", "big",
                         "--json")
    assert code == 0, err
    assert json.loads(out)["value_range"] == [float(two_populations().min()), float(two_populations().max())]
    a = two_populations().astype(np.float32)
    a[0, 0, 0] = np.nan
    np.save(tmp_path / "nan.npy", a)
    code, out, _ = cli(capsys, "info", tmp_path / "nan.npy")
    assert code == 0 and "1 samples are NaN or infinite" in out
    np.save(tmp_path / "flat.npy", np.full((2, 3, 4), 7.0))
    code, out, _ = cli(capsys, "info", tmp_path / "flat.npy", "--json")
    report = json.loads(out)
    assert report["value_range"] == [7.0, 7.0] and report["suggested_isovalues"] == []


def test05_render_takes_the_header_geometry(capsys: pytest.CaptureFixture, tmp_path: Path, nrrd_file: Path,
                                            nib) -> None:
    image = nib.Nifti1Image(two_populations().transpose(2, 1, 0), np.diag([*SPACING, 1.0]))
    nib.save(image, str(tmp_path / "block.nii.gz"))
    for source in (nrrd_file, tmp_path / "block.nii.gz"):
        code, out, err = cli(capsys, "render", source, "--iso", "100", "--size", "24x18", "-o", tmp_path / "o.png",
                             "--stats", tmp_path / "s.json", "-q")
        assert code == 0 and out == "" and err == "", err
        stats = json.loads((tmp_path / "s.json").read_text())
        assert stats["volume"]["spacing"] == list(SPACING) and stats["volume"]["shape"] == list(SHAPE)
        assert stats["hits"] > 0
    code, _, _ = cli(capsys, "render", nrrd_file, "--iso", "100", "--size", "24x18", "-o", tmp_path / "o.png",
                     "--stats", tmp_path / "s.json", "--spacing", "1", "1", "1")
    assert code == 0 and json.loads((tmp_path / "s.json").read_text())["volume"]["spacing"] == [1, 1, 1]


def test06_rotated_grid_is_a_warning_line(capsys: pytest.CaptureFixture, tmp_path: Path, nib) -> None:
    c, s = np.cos(0.4), np.sin(0.4)
    affine = np.eye(4)
    affine[:3, :3] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    nib.save(nib.Nifti1Image(two_populations().transpose(2, 1, 0), affine), str(tmp_path / "rot.nii"))
    code, out, err = cli(capsys, "info", tmp_path / "rot.nii")
    assert code == 0 and err.count("\n") == 1 and err.startswith("waveiso: warning: rot.nii: the header places")
    assert "ignores the rotation" in out


ERRORS = {
    "unknown extension": ({"v.xyz": b"\0" * 10}, ["v.xyz"], 1, "unknown volume format '.xyz' (supported:"),
    "missing file": ({}, ["nothere.nii"], 1, "nothere.nii: no such file"),
    "truncated gzip nrrd": ({"t.nrrd": "truncate"}, ["t.nrrd"], 1, "t.nrrd: not a readable NRRD file"),
    "garbage nifti": ({"g.nii": b"not a nifti file at all" * 20}, ["g.nii"], 1, "not a readable NIfTI file"),
    "dims on a header format": ({}, ["block.nrrd", "--dims", "1", "2", "3"], 1,
                                "dims= (--dims) is for raw files; a NRRD file knows its shape and dtype"),
    "raw without a size": ({"a.bin": b"\0" * 64}, ["a.bin"], 1, "pass --dims X Y Z and --dtype T"),
    "bad --byte-order": ({}, ["block.nrrd", "--byte-order", "middle"], 2, "--byte-order"),
    "bad --dtype": ({}, ["block.nrrd", "--dtype", "complex64"], 2, "--dtype"),
    "zero spacing": ({}, ["block.nrrd", "--spacing", "0", "1", "1"], 2,  # a bad argument value (guide §8)
                     "argument --spacing: expected a positive sample spacing, got 0"),
}


@pytest.mark.parametrize("name", list(ERRORS))
def test07_errors_are_one_line(capsys: pytest.CaptureFixture, tmp_path: Path, request: pytest.FixtureRequest,
                               name: str) -> None:
    files, args, code, fragment = ERRORS[name]
    if args[0].endswith(".nrrd"):  # block.nrrd, or a truncated copy of it
        nrrd_file = request.getfixturevalue("nrrd_file")
    if name == "garbage nifti":
        require_module("nibabel")  # else the error would be the missing library, not the bad file
    for file_name, content in files.items():
        if content == "truncate":
            content = nrrd_file.read_bytes()[:-100]
        (tmp_path / file_name).write_bytes(content)
    args = [str(tmp_path / args[0]), *args[1:]]
    got, out, err = cli(capsys, "info", *args)
    assert got == code, (name, got, err)
    assert out == "" and err.count("\n") == 1 and err.startswith("waveiso"), (name, err)
    assert fragment in err, (name, err)


def test08_console_entry_point(tmp_path: Path, nrrd_file: Path, nib) -> None:
    """The real command: exit codes, one-line errors and no traceback, as a user sees them."""
    cli = [sys.executable, "-m", "waveiso", "info"]
    ok = subprocess.run([*cli, nrrd_file, "--json"], capture_output=True, text=True, timeout=60)
    assert ok.returncode == 0 and json.loads(ok.stdout)["dims"] == [14, 10, 6], ok.stderr
    (tmp_path / "t.nii").write_bytes(b"\x5c\x01" + b"\0" * 400)
    bad = subprocess.run([*cli, tmp_path / "t.nii"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 1 and bad.stderr.startswith("waveiso: error: t.nii: "), bad.stderr
    assert "Traceback" not in bad.stderr and bad.stderr.count("\n") == 1
    # a reader that goes away (| head): a quiet stop with SIGPIPE's status, no error
    with subprocess.Popen([*cli, nrrd_file], stdout=subprocess.PIPE, stderr=subprocess.PIPE) as closed:
        closed.stdout.close()  # before the command writes a line: its first write fails
        err = closed.stderr.read()
    assert closed.returncode == 141 and err == b"", err


def test09_extreme_float_data(tmp_path: Path) -> None:
    """Values near each other print with the digits that tell them apart; values near float64's
    limit give finite suggestions and no RuntimeWarning (run as a user does, warnings visible)."""
    block = two_populations().astype(np.float64)
    cases = {"offset": 1e5 + block / 1000, "huge": block * 1e300, "limit": np.where(block > 100, 1.7e308, -1.7e308),
             "tiny": block * 1e-300}
    cli = [sys.executable, "-W", "default", "-m", "waveiso", "info"]
    for name, data in cases.items():
        np.save(tmp_path / f"{name}.npy", data)
        run = subprocess.run([*cli, tmp_path / f"{name}.npy"], capture_output=True, text=True, timeout=60)
        assert run.returncode == 0 and run.stderr == "", (name, run.stderr)
        report = json.loads(subprocess.run([*cli, tmp_path / f"{name}.npy", "--json"], capture_output=True, text=True,
                                           timeout=60).stdout)
        isos = report["suggested_isovalues"]
        assert isos and all(np.isfinite(isos)) and all(data.min() < v < data.max() for v in isos), (name, isos)
        assert np.isfinite(report["mean"]), name
        lines = run.stdout.splitlines()
        lo, hi = (float(v) for v in next(line for line in lines if line.startswith("range")).split()[1:4:2])
        assert lo == pytest.approx(data.min(), rel=1e-9) and hi == pytest.approx(data.max(), rel=1e-9), name
        printed = next(line for line in lines if line.startswith("suggested")).split()[2:2 + len(isos)]
        assert len(set(printed)) == len(isos), (name, printed)
    offset = json.loads(subprocess.run([*cli, tmp_path / "offset.npy", "--json"], capture_output=True, text=True,
                                       timeout=60).stdout)
    assert offset["suggested_isovalues"][0] != float(np.float32(offset["suggested_isovalues"][0]))  # float64 kept
