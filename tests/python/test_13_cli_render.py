"""``waveiso render`` end to end, through a real subprocess as a user runs it: outputs and their
contents, the default camera, every input error as one line on stderr with a non-zero exit code
(never a traceback), no partial or stray output files, and never an overwritten input."""

from __future__ import annotations

import gzip
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import BALL_CENTRE, BALL_SHAPE, ball, require_module

import waveiso
from waveiso.cli import main
from waveiso.image import composite

ISO = 40.0  # a sphere of radius ~6.3 (conftest.ball)


def waveiso_cli(*args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "waveiso", *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          timeout=120)


def test01_outputs_and_their_contents(tmp_path: Path, raw_file: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    run = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "64x48", "-o", out / "ball.png", "--depth",
                      out / "depth.npy", "--stats", out / "stats.json")
    assert run.returncode == 0 and run.stderr == "", run.stderr
    line, setup = run.stdout.splitlines()
    assert line.startswith("rendered 64x48 in ") and " ms (" in line and " hits" in line, line
    # the volume as read, and the time besides the frame's
    assert setup.startswith(f"  volume {'x'.join(map(str, BALL_SHAPE[::-1]))} uint8, values 0..") and \
        "loaded in " in setup and "octree " in setup and setup.endswith(" s in all"), setup
    assert sorted(p.name for p in out.iterdir()) == ["ball.png", "depth.npy", "stats.json"]

    depth = np.load(out / "depth.npy")
    assert depth.dtype == np.float32 and depth.shape == (48, 64)
    hit = np.isfinite(depth)
    assert hit.any() and (~hit).any() and np.all(np.isposinf(depth[~hit]))
    stats = json.loads((out / "stats.json").read_text())
    assert stats["rays"] == 64 * 48 and stats["hits"] == int(hit.sum()) and stats["render_ms"] > 0
    assert f"({stats['hits']} hits" in line
    assert (stats["degree"], stats["method"], stats["rootfinder"], stats["composition"]) == (3, "exact", "lr81", "sb2")
    assert stats["volume"]["shape"] == list(BALL_SHAPE) and stats["volume"]["dtype"] == "uint8"
    assert stats["camera"]["width"] == 64
    assert stats["outputs"] == {"image": str(out / "ball.png"), "depth": str(out / "depth.npy"),
                                "stats": str(out / "stats.json")}
    assert (out / "ball.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    pil = require_module("PIL.Image", "pillow")  # required under CI
    with pil.open(out / "ball.png") as im:
        assert im.size == (64, 48) and im.mode == "RGBA"
        np.testing.assert_array_equal(np.asarray(im)[..., 3] > 0, hit)

    # The default camera is Camera.framing, and the CLI renders what the Python API renders.
    volume = waveiso.Volume(ball())
    frame = waveiso.Renderer(volume).render(waveiso.Camera.framing(volume, width=64, height=48), iso=ISO)
    assert np.array_equal(frame.depth, depth)
    assert stats["camera"]["eye"] == pytest.approx(list(waveiso.Camera.framing(volume, 64, 48).eye))


def test02_input_formats(tmp_path: Path) -> None:
    """Named raw, gzipped raw, .npy, and raw with --dims/--dtype all give the same image."""
    samples = ball().astype(np.uint16) * 3
    (tmp_path / "v_28x24x20_uint16.raw").write_bytes(samples.astype("<u2").tobytes())
    (tmp_path / "v_28x24x20_uint16.raw.gz").write_bytes(gzip.compress(samples.astype("<u2").tobytes()))
    np.save(tmp_path / "v.npy", samples)
    (tmp_path / "anonymous.bin").write_bytes(samples.astype("<u2").tobytes())
    inputs = [["v_28x24x20_uint16.raw"], ["v_28x24x20_uint16.raw.gz"], ["v.npy"],
              ["anonymous.bin", "--dims", "28", "24", "20", "--dtype", "uint16"]]
    depths = []
    for k, args in enumerate(inputs):
        run = waveiso_cli("render", *args, "--iso", 3 * ISO, "--size", "40x30", "-o", f"o{k}.png", "--depth",
                          f"d{k}.npy", "-q", cwd=tmp_path)
        assert run.returncode == 0 and run.stdout == "" and run.stderr == "", (args, run.stderr)
        depths.append(np.load(tmp_path / f"d{k}.npy"))
    assert np.isfinite(depths[0]).sum() > 50
    for d in depths[1:]:
        assert np.array_equal(d, depths[0])


def test03_camera_and_method_options(tmp_path: Path, raw_file: Path) -> None:
    centre = " ".join(str(c) for c in BALL_CENTRE)
    run = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "50x40", "--eye", "40", "-30", "25", "--target",
                      *centre.split(), "--up", "0", "0", "1", "--fov", "25", "--degree", "2", "--method", "sampling",
                      "--step", "0.25", "--threads", "1", "-o", tmp_path / "a.png", "--stats", tmp_path / "a.json")
    assert run.returncode == 0, run.stderr
    stats = json.loads((tmp_path / "a.json").read_text())
    assert (stats["degree"], stats["method"], stats["sampling_step"], stats["threads"]) == (2, "sampling", 0.25, 1)
    assert stats["camera"]["eye"] == [40.0, -30.0, 25.0] and stats["camera"]["fov_y"] == 25.0
    assert stats["hits"] > 100
    # Only --eye: the target stays the centre of the box; looking straight down, up becomes y.
    run = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "50x40", "--eye", "13.5", "11.5", "60",
                      "--rootfinder", "STURM", "--composition", "pf", "-o", tmp_path / "b.png", "--stats",
                      tmp_path / "b.json")
    assert run.returncode == 0, run.stderr
    stats = json.loads((tmp_path / "b.json").read_text())
    assert stats["camera"]["target"] == [13.5, 11.5, 9.5] and stats["camera"]["up"] == [0.0, 1.0, 0.0]
    assert (stats["rootfinder"], stats["composition"]) == ("sturm", "pf") and stats["hits"] > 100


def test03b_azimuth_elevation_zoom(tmp_path: Path, raw_file: Path) -> None:
    """--azimuth/--elevation turn the default view's eye about the up axis, --zoom brings it
    closer; with --up alone the default view is taken about that axis (from above it, not from
    world +z)."""
    def camera(*args: str) -> dict:
        run = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "40x30", *args, "-o", tmp_path / "c.png",
                          "--json")
        assert run.returncode == 0, run.stderr
        return json.loads(run.stdout)["camera"]

    default = camera()
    target = np.array(default["target"])
    distance = np.linalg.norm(np.array(default["eye"]) - target)
    front = camera("--azimuth", "-90", "--elevation", "0")
    np.testing.assert_allclose(np.array(front["eye"]) - target, [0, -distance, 0], atol=1e-9 * distance)
    top = camera("--elevation", "90", "--zoom", "2")
    np.testing.assert_allclose(np.array(top["eye"]) - target, [0, 0, distance / 2], atol=1e-9 * distance)
    assert top["up"] == [0.0, 1.0, 0.0]  # looking down z
    np.testing.assert_allclose(np.array(camera("--zoom", "0.5")["eye"]) - target,
                               2 * (np.array(default["eye"]) - target))
    below = camera("--up", "0", "0", "-1")
    np.testing.assert_allclose(np.array(below["eye"]) - target,
                               np.array(waveiso.view_direction(-55, 30, (0, 0, -1))) * distance)
    assert below["eye"][2] < target[2] and below["up"] == [0.0, 0.0, -1.0]
    # looking along the up given: framing's stand-in up, with a zoom or a target as well
    for extra in (["--zoom", "2"], ["--target", *map(str, target)]):
        assert camera("--up", "0", "0", "1", "--elevation", "90", *extra)["up"] == [0.0, 1.0, 0.0]

    for args, message in ((["--azimuth", "10", "--eye", "1", "2", "3"], "--azimuth/--elevation place the eye"),
                          (["--elevation", "91"], "--elevation: expected an elevation in [-90, 90] degrees, got 91"),
                          (["--zoom", "0"], "--zoom: expected a zoom factor > 0, got 0")):
        run = waveiso_cli("render", raw_file, "--iso", ISO, *args, "-o", tmp_path / "e.png")
        assert run.returncode == 2 and message in run.stderr and not (tmp_path / "e.png").exists(), (args, run.stderr)


def test04_shared_bucky(tmp_path: Path, shared_data: Path) -> None:
    run = waveiso_cli("render", shared_data / "bucky_32x32x32_uint8.raw", "--iso", "51", "--size", "96x72", "-o",
                      tmp_path / "bucky.png")
    assert run.returncode == 0 and "rendered 96x72 in" in run.stdout, run.stderr
    assert (tmp_path / "bucky.png").stat().st_size > 1000


def test05_isovalue_outside_the_range_is_a_warning(tmp_path: Path, raw_file: Path) -> None:
    run = waveiso_cli("render", raw_file, "--iso", "300", "--size", "32x24", "-o", tmp_path / "e.png", "--depth",
                      tmp_path / "e.npy")
    assert run.returncode == 0, run.stderr
    assert run.stderr.count("\n") == 1 and run.stderr.startswith("waveiso: warning: iso 300 is outside"), run.stderr
    assert "(0 hits" in run.stdout
    assert np.all(np.isposinf(np.load(tmp_path / "e.npy")))


# ---- errors ---------------------------------------------------------------------------------------

def _write(tmp_path: Path, name: str, data: bytes) -> Path:
    path = tmp_path / name
    path.write_bytes(data)
    return path


NAN_VOLUME = np.zeros((4, 4, 4), np.float32)
NAN_VOLUME[1, 2, 3] = np.nan

# (files to create: name -> bytes or array), arguments after "render", exit code, message fragment
ERRORS = {
    "wrong dims for the file": ({}, ["ball_28x24x20_uint8.raw", "--dims", "10", "10", "10", "--iso", "1"], 1,
                                "expected 1000 bytes for shape (10, 10, 10) uint8, got 13440"),
    "truncated raw": ({"short_28x24x20_uint8.raw": b"\0" * 100}, ["short_28x24x20_uint8.raw", "--iso", "1"], 1,
                      "expected 13440 bytes"),
    "truncated gzip": ({"t_28x24x20_uint8.raw.gz": gzip.compress(b"\1" * 13440)[:-20]},
                       ["t_28x24x20_uint8.raw.gz", "--iso", "1"], 1, "truncated or corrupt gzip data"),
    "not gzip": ({"n_4x4x4_uint8.raw.gz": b"\0" * 64}, ["n_4x4x4_uint8.raw.gz", "--iso", "1"], 1, "gzip"),
    "short gzip": ({"s_4x4x4_uint8.raw.gz": gzip.compress(b"\0" * 60)}, ["s_4x4x4_uint8.raw.gz", "--iso", "1"], 1,
                   "expected 64 bytes for shape (4, 4, 4) uint8, got 60"),
    "unsupported dtype in the name": ({"c_4x4x4_complex64.raw": b"\0" * 512}, ["c_4x4x4_complex64.raw", "--iso", "1"],
                                      1, "dtype complex64 is not supported (expected uint8, uint16, int16, float32"),
    "unknown dtype in the name": ({"f_4x4x4_foo32.raw": b"\0" * 256}, ["f_4x4x4_foo32.raw", "--iso", "1"], 1,
                                  "unknown dtype 'foo32'"),
    # numpy reads 'u8' as uint64 (and would take these 512 bytes), 'f16' as float128: names only
    "a numpy code in the name": ({"u_4x4x4_u8.raw": b"\0" * 512}, ["u_4x4x4_u8.raw", "--iso", "1"], 1,
                                 "u_4x4x4_u8.raw: unknown dtype 'u8' in the file name (expected uint8, uint16"),
    "float16 as f16": ({"h_4x4x4_f16.raw": b"\0" * 1024}, ["h_4x4x4_f16.raw", "--iso", "1"], 1,
                       "unknown dtype 'f16' in the file name"),
    "unsupported --dtype": ({"a.bin": b"\0" * 64}, ["a.bin", "--dims", "4", "4", "4", "--dtype", "complex64", "--iso",
                                                     "1"], 2, "--dtype"),
    "no size in the name": ({"a.bin": b"\0" * 64}, ["a.bin", "--iso", "1"], 1, "pass --dims X Y Z and --dtype T"),
    "unsupported npy dtype": ({"c.npy": np.zeros((4, 4, 4), np.complex64)}, ["c.npy", "--iso", "1"], 1,
                              "dtype complex64 is not supported"),
    "2-D npy": ({"flat.npy": np.zeros((4, 4), np.float32)}, ["flat.npy", "--iso", "1"], 1, "shape (nz, ny, nx)"),
    "not an npy": ({"bad.npy": b"garbage"}, ["bad.npy", "--iso", "1"], 1,
                   "bad.npy: not a .npy file (it does not start with numpy's magic bytes"),
    "NaN sample": ({"nan.npy": NAN_VOLUME}, ["nan.npy", "--iso", "1"], 1,
                   "nan.npy: volume sample (x=3, y=2, z=1) is not finite"),
    "zero-size axis": ({"z_4x0x4_uint8.raw": b""}, ["z_4x0x4_uint8.raw", "--iso", "1"], 1, "at least 2 samples"),
    "1-voxel axis": ({"o_4x4x1_uint8.raw": b"\0" * 16}, ["o_4x4x1_uint8.raw", "--iso", "1"], 1,
                     "at least 2 samples along every axis of (nz, ny, nx), got (1, 4, 4)"),
    "missing file": ({}, ["nothere_4x4x4_uint8.raw", "--iso", "1"], 1, "no such file"),
    "eye = target": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--eye", "1", "2", "3", "--target", "1", "2", "3"],
                     1, "eye and target coincide"),
    "up parallel to the view": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--eye", "13.5", "11.5", "60",
                                     "--up", "0", "0", "-1"], 1, "up is parallel to the view direction"),
    "fov 180": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--fov", "180"], 2, "--fov"),
    "zero spacing": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--spacing", "1", "0", "1"], 2,
                     "argument --spacing: expected a positive sample spacing, got 0"),
    "depth not .npy": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "-o", "o.png", "--depth", "d.txt"], 2,
                       "--depth: expected a .npy file name, got d.txt"),
    "stats not .json": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "-o", "o.png", "--stats", "s"], 2,
                        "--stats: expected a .json file name, got s"),
    "too many orbit frames": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--orbit", "100000", "-o", "o.gif"], 2,
                              "argument --orbit: expected a frame count in 1..3600, got '100000'"),
    "absurd size": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--size", "20000x100"], 2, "1..16384 pixels"),
    "zero size": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--size", "0x100"], 2, "--size"),
    "malformed size": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--size", "640*480"], 2, "WIDTHxHEIGHT"),
    "unknown root finder": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--rootfinder", "newton"], 2,
                            "invalid choice: 'newton'"),
    "unknown composition": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--composition", "sb9"], 2, "sb9"),
    "unknown method": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--method", "marching"], 2, "marching"),
    "degree 4": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--degree", "4"], 2, "--degree"),
    "NaN iso": ({}, ["ball_28x24x20_uint8.raw", "--iso", "nan"], 2, "--iso: expected a finite number"),
    "missing iso": ({}, ["ball_28x24x20_uint8.raw"], 2, "--iso"),
    "bad step": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--method", "sampling", "--step", "0"], 2,
                 "--step: expected a finite step"),
    "bad iterations": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--iterations", "100"], 2, "--iterations"),
    "leaf size 0": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--leaf-cells", "0"], 2, "--leaf-cells"),
    "negative threads": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--threads", "-3"], 2, "--threads"),
    "bad background": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--background", "2", "0", "0"], 2,
                       "--background"),
    # Every invalid option value is a bad argument (exit 2), whether argparse or the renderer finds it.
    "fov 0": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--fov", "0"], 2, "--fov: expected a field of view"),
    "negative lod": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--lod", "-1"], 2, "--lod: expected"),
    "negative iterations": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--iterations", "-3"], 2, "--iterations"),
    "bisections 99": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--method", "sampling", "--bisections", "99"], 2,
                      "--bisections: expected 0..40"),
    "negative tolerance": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--tolerance", "-1"], 2, "--tolerance"),
    "too many levels": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--lod", "0.1", "--levels", "9"], 2,
                        "--levels: expected 0..4"),
    "lod on a volume too small": ({"t_2x2x2_uint8.raw": b"\0" * 8}, ["t_2x2x2_uint8.raw", "--iso", "0", "--lod", "0"],
                                  2, "--lod: a 2x2x2 volume is too small for a wavelet hierarchy"),
    "lod with no levels by default": ({"n_9x9x9_uint8.raw": b"\0" * 729},
                                      ["n_9x9x9_uint8.raw", "--iso", "0", "--lod", "0"], 2, "pass --levels 1..3"),
    "jpg output": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "-o", "x.jpg"], 2, "-o: expected a .png file name"),
    "negative exponent number": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--eye", "-inf", "0", "0"], 2,
                                 "--eye: expected a finite number, got '-inf'"),
    "huge float64 samples": ({"huge.npy": np.full((4, 4, 4), 1e300)}, ["huge.npy", "--iso", "1"], 1,
                             "huge.npy: volume sample (x=0, y=0, z=0) = 1e+300 lies beyond float32's range"),
    "tiny float64 samples": ({"tiny.npy": np.arange(64.0).reshape(4, 4, 4) * 1e-300}, ["tiny.npy", "--iso", "1e-299"],
                             1, "all round to 0 in float32, in which waveiso computes: rescale the samples"),
}


@pytest.mark.parametrize("name", list(ERRORS))
def test06_errors_are_one_line_and_leave_no_files(tmp_path: Path, raw_file: Path, name: str) -> None:
    files, args, code, fragment = ERRORS[name]
    for file_name, content in files.items():
        if isinstance(content, np.ndarray):
            np.save(tmp_path / file_name, content)
        else:
            _write(tmp_path, file_name, content)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    outputs = ["-o", "out.png", "--depth", "out.npy", "--stats", "out.json"] if "-o" not in args else []
    run = waveiso_cli("render", *args, *outputs, cwd=tmp_path)
    assert run.returncode == code, f"{name}: exit {run.returncode}, stderr {run.stderr!r}"
    assert "Traceback" not in run.stderr and run.stderr.count("\n") == 1, f"{name}: {run.stderr!r}"
    assert run.stderr.startswith("waveiso"), run.stderr
    assert fragment in run.stderr, f"{name}: {fragment!r} not in {run.stderr!r}"
    assert run.stdout == ""
    after = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert after == before, f"{name}: files changed: {set(after) ^ set(before)}"


@pytest.mark.parametrize("option", ["-o", "--depth", "--stats"])
def test07_never_overwrites_the_input(tmp_path: Path, option: str) -> None:
    """Whichever output names the input — directly, through another path, a symlink or a hard
    link — the command refuses before writing anything."""
    samples = ball()
    source = tmp_path / "scan.png"  # a raw file that happens to end in .png, so -o can name it
    source.write_bytes(samples.tobytes())
    sub = tmp_path / "sub"
    sub.mkdir()
    (tmp_path / "link.png").symlink_to(source)
    os.link(source, tmp_path / "hard.png")
    base = ["render", source, "--dims", "28", "24", "20", "--dtype", "uint8", "--iso", "40", "--size", "16x12"]
    others = {"-o": tmp_path / "o.png", "--depth": tmp_path / "d.npy", "--stats": tmp_path / "s.json"}
    for alias in (source, sub / ".." / "scan.png", tmp_path / "link.png", tmp_path / "hard.png"):
        args = list(base)
        for opt, path in others.items():
            args += [opt, alias if opt == option else path]
        run = waveiso_cli(*args)
        assert run.returncode == 1 and f"{option}: refusing to overwrite the input file" in run.stderr, (alias,
                                                                                                         run.stderr)
        assert source.read_bytes() == samples.tobytes()
        assert not any(p.exists() for p in others.values()), alias


def test08_outputs_must_differ_and_have_a_folder(tmp_path: Path, raw_file: Path) -> None:
    run = waveiso_cli("render", raw_file, "--iso", ISO, "-o", tmp_path / "x.png", "--depth", tmp_path / "x.png")
    assert run.returncode == 1 and "--depth" in run.stderr and "also the -o file" in run.stderr, run.stderr
    run = waveiso_cli("render", raw_file, "--iso", ISO, "-o", tmp_path / "x.png", "--stats", raw_file / "no" / "s.json")
    assert run.returncode == 1 and run.stderr == (f"waveiso: error: --stats: cannot create folder {raw_file / 'no'}: "
                                                  f"{raw_file} is a file\n"), run.stderr
    run = waveiso_cli("render", raw_file, "--iso", ISO, "-o", tmp_path / "x.jpg")
    assert run.returncode == 2 and "-o: expected a .png file name" in run.stderr, run.stderr
    run = waveiso_cli("render", raw_file, "--iso", ISO, "-o", tmp_path)
    assert run.returncode == 1 and "is a folder" in run.stderr, run.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [raw_file.name]


def test09_existing_outputs_are_replaced_whole(tmp_path: Path, raw_file: Path) -> None:
    """An existing output file is replaced in one step (never truncated in place: a reader of the
    old file, or a hard link to it, keeps the old content), and no temporary file stays."""
    target = tmp_path / "img.png"
    target.write_bytes(b"old image")
    os.link(target, tmp_path / "old-link.png")
    run = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "16x12", "-o", target)
    assert run.returncode == 0, run.stderr
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "old-link.png").read_bytes() == b"old image"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([raw_file.name, "img.png", "old-link.png"])


def test10_never_overwrites_a_file_the_input_is_read_from(tmp_path: Path) -> None:
    """The data file of a detached NRRD or MetaImage header and the slices of a TIFF folder are
    input files too: no output may replace one of them."""
    nrrd = require_module("nrrd", "pynrrd")  # each required under CI
    metaimageio = require_module("metaimageio")
    tifffile = require_module("tifffile")
    samples = ball()
    nrrd.write(str(tmp_path / "vol.nhdr"), samples.T.copy(), {"encoding": "raw"}, detached_header=True)
    metaimageio.write(str(tmp_path / "meta.mhd"), samples)
    (tmp_path / "slices").mkdir()
    for k, image in enumerate(samples):
        tifffile.imwrite(tmp_path / "slices" / f"s{k}.tif", image)
    cases = [("vol.nhdr", "--depth", "vol.raw"), ("vol.nhdr", "--stats", "sub/../vol.raw"),
             ("meta.mhd", "--depth", "meta.raw"), ("slices", "--depth", "slices/s0.tif"),
             ("slices", "--stats", "slices/s19.tif")]
    (tmp_path / "sub").mkdir()
    before = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    for volume, option, data in cases:
        run = waveiso_cli("render", volume, "--iso", ISO, "--size", "16x12", "-o", "o.png", option, data, cwd=tmp_path)
        assert run.returncode == 1 and run.stderr.count("\n") == 1, (volume, run.stderr)
        assert f"{option}: refusing to overwrite the input file" in run.stderr and f"(read for {volume})" in run.stderr
        assert {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()} == before, (volume, option)


def test11_orbit_frames_and_other_outputs_must_differ(tmp_path: Path, raw_file: Path) -> None:
    run = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "16x12", "--orbit", "2", "-o", "fr_%03d.png",
                      "--depth", "fr_001.png", cwd=tmp_path)
    assert run.returncode == 1 and "--depth: fr_001.png is also the -o file" in run.stderr, run.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [raw_file.name]


def test12_write_errors_name_the_output(tmp_path: Path, raw_file: Path) -> None:
    """A folder where no file can be created (Linux's /proc, even for root): the error names the
    output asked for, not the temporary file it is written to first; nor can a folder be created
    there, which the error says."""
    if not Path("/proc/self").is_dir():
        pytest.skip("needs Linux's /proc")
    for outputs in (["-o", "/proc/x.png"], ["-o", tmp_path / "o.png", "--depth", "/proc/d.npy"]):
        run = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "16x12", *outputs)
        assert run.returncode == 1 and run.stderr == f"waveiso: error: {outputs[-1]}: No such file or directory\n", \
            run.stderr
    run = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "16x12", "-o", "/proc/new/x.png")
    assert run.returncode == 1 and run.stderr.startswith("waveiso: error: ") and "cannot create folder" in run.stderr \
        and "/proc" in run.stderr and run.stderr.count("\n") == 1, run.stderr  # as root, by mkdir; else, foreseen
    assert sorted(p.name for p in tmp_path.iterdir()) == [raw_file.name]


def test13_negative_numbers_in_any_notation(tmp_path: Path, raw_file: Path) -> None:
    """-1e2 and -2. are numbers, not option names, for every option that takes numbers."""
    plain = waveiso_cli("render", raw_file, "--iso", "-10", "--size", "16x12", "--eye", "-100", "50", "50",
                        "--origin", "-1000", "0", "0", "-o", tmp_path / "a.png", "--stats", tmp_path / "a.json")
    forms = waveiso_cli("render", raw_file, "--iso", "-1e1", "--size", "16x12", "--eye", "-1e2", "50.", "5e1",
                        "--origin", "-1e3", "-0.", "-.0", "-o", tmp_path / "b.png", "--stats", tmp_path / "b.json")
    assert plain.returncode == forms.returncode == 0, forms.stderr
    a, b = (json.loads((tmp_path / f"{n}.json").read_text()) for n in "ab")
    assert a["camera"] == b["camera"] and a["volume"]["origin"] == b["volume"]["origin"] == [-1000, 0, 0]
    assert a["iso"] == b["iso"] == -10


def test14_options_without_effect_are_warnings(tmp_path: Path, raw_file: Path) -> None:
    cases = [(["--fps", "10"], "--fps has no effect without --orbit"),
             (["--step", "0.25"], "--step has no effect without --method sampling"),
             (["--bisections", "4"], "--bisections has no effect without --method sampling"),
             (["--levels", "2"], "--levels has no effect without --lod"),
             (["--level-image", tmp_path / "l.png"], "--level-image without --lod: every pixel is at level 0"),
             (["--orbit", "2", "-o", tmp_path / "f_%d.png", "--fps", "10"], "--fps has no effect on PNG frames"),
             (["--iterations", "3"], "--iterations has no effect unless --tolerance is 0"),
             (["--iterations", "3", "--tolerance", "1e-4"], "--iterations has no effect unless --tolerance is 0"),
             (["--method", "sampling", "--tolerance", "0"], "--tolerance has no effect with --method sampling"),
             (["--method", "sampling", "--iterations", "3"], "--iterations has no effect with --method sampling")]
    for extra, warning in cases:
        output = [] if "-o" in extra else ["-o", tmp_path / "o.png"]
        run = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "16x12", *output, *extra)
        assert run.returncode == 0 and run.stderr.startswith(f"waveiso: warning: {warning}"), (extra, run.stderr)
        assert run.stderr.count("\n") == 1
    quiet = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "16x12", "--method", "sampling", "--step", "0.25",
                        "--bisections", "4", "-o", tmp_path / "o.png")
    assert quiet.returncode == 0 and quiet.stderr == "", quiet.stderr
    fixed = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "16x12", "--iterations", "3", "--tolerance", "0",
                        "-o", tmp_path / "o.png")
    assert fixed.returncode == 0 and fixed.stderr == "", fixed.stderr


def test15_float64_precision_loss_is_a_warning(tmp_path: Path) -> None:
    """A constant offset that float32 cannot resolve is told, with the fix; the same volume without
    the offset renders quietly."""
    np.save(tmp_path / "offset.npy", 1e5 + ball().astype(np.float64) / 1000)
    np.save(tmp_path / "plain.npy", ball().astype(np.float64) / 1000)
    run = waveiso_cli("render", tmp_path / "offset.npy", "--iso", "100000.04", "--size", "16x12", "-o",
                      tmp_path / "o.png")
    assert run.returncode == 0 and run.stderr.count("\n") == 1, run.stderr
    assert run.stderr.startswith("waveiso: warning: float64 samples in [100000, 100000.25")
    assert "lose precision in float32" in run.stderr and "subtract an offset such as 100000" in run.stderr
    run = waveiso_cli("render", tmp_path / "plain.npy", "--iso", "0.04", "--size", "16x12", "-o", tmp_path / "o.png")
    assert run.returncode == 0 and run.stderr == "", run.stderr


def test16_raw_names_in_any_case(tmp_path: Path, raw_file: Path) -> None:
    for name in ("b_28x24x20_uint8.RAW", "B_28X24X20_UINT8.raw"):
        (tmp_path / name).write_bytes(raw_file.read_bytes())
        run = waveiso_cli("render", tmp_path / name, "--iso", ISO, "--size", "16x12", "-o", tmp_path / "o.png")
        assert run.returncode == 0 and run.stderr == "", (name, run.stderr)
    with gzip.open(tmp_path / "g_28x24x20_uint8.Raw.GZ", "wb") as f:
        f.write(raw_file.read_bytes())
    run = waveiso_cli("render", tmp_path / "g_28x24x20_uint8.Raw.GZ", "--iso", ISO, "--size", "16x12", "-o",
                      tmp_path / "o.png")
    assert run.returncode == 0 and run.stderr == "", run.stderr


def test17_converted_types_in_raw_and_npy_files(tmp_path: Path, raw_file: Path) -> None:
    """The conversions of the guide apply to raw and .npy files as to the header formats."""
    (tmp_path / "s_28x24x20_int8.raw").write_bytes((ball() // 2).astype(np.int8).tobytes())
    np.save(tmp_path / "h.npy", ball().astype(np.float16))
    for source, iso in ((tmp_path / "s_28x24x20_int8.raw", "20"), (tmp_path / "h.npy", ISO)):
        run = waveiso_cli("render", source, "--iso", iso, "--size", "16x12", "-o", tmp_path / "o.png", "--stats",
                          tmp_path / "s.json")
        assert run.returncode == 0 and run.stderr == "", run.stderr
        report = json.loads((tmp_path / "s.json").read_text())
        assert report["volume"]["dtype"] == ("int16" if source.suffix == ".raw" else "float32") and report["hits"] > 0


# ---- the method, geometry and background options take effect ------------------------------------
# Each is checked in what the command writes (depth, image), against the Python API given the same
# setting, and the setting against the default where it changes the frame: echoing an option in
# --stats alone would not show that it reached the renderer.

SMALL = ("--size", "64x48")


def render_outputs(tmp_path: Path, source: Path, name: str, *options: str | Path) -> tuple[np.ndarray, dict]:
    """``waveiso render SOURCE --iso ISO 64x48 OPTIONS``: its depth map and its --stats report (no
    warning, no error)."""
    depth, stats = tmp_path / f"{name}.npy", tmp_path / f"{name}.json"
    run = waveiso_cli("render", source, "--iso", ISO, *SMALL, *options, "-o", tmp_path / f"{name}.png", "--depth",
                      depth, "--stats", stats, "-q")
    assert run.returncode == 0 and run.stdout == "" and run.stderr == "", (options, run.stderr)
    return np.load(depth), json.loads(stats.read_text())


def api_depth(volume: waveiso.Volume, camera: waveiso.Camera | None = None, *, leaf_cells: int | None = None,
              **render_options) -> np.ndarray:
    camera = camera or waveiso.Camera.framing(volume, width=64, height=48)
    return waveiso.Renderer(volume, leaf_cells=leaf_cells).render(camera, iso=ISO, **render_options).depth


def test18_tolerance_takes_effect(tmp_path: Path, raw_file: Path) -> None:
    volume = waveiso.Volume(ball())
    default, default_stats = render_outputs(tmp_path, raw_file, "default")
    assert default_stats["tolerance"] == waveiso.render_defaults()["tolerance"] > 0
    coarse, stats = render_outputs(tmp_path, raw_file, "coarse", "--tolerance", "0.3")
    assert stats["tolerance"] == float(np.float32(0.3))  # the value used, in float32 like every setting
    assert np.array_equal(coarse, api_depth(volume, tolerance=0.3))
    assert np.array_equal(np.isfinite(coarse), np.isfinite(default))  # the same surface, hit ...
    assert not np.array_equal(coarse, default)  # ... to a looser tolerance


def test19_iterations_take_effect_with_tolerance_0(tmp_path: Path, raw_file: Path) -> None:
    """--iterations sets the root finder's fixed step count, which it runs where --tolerance is 0
    (a tolerance > 0, the default, iterates to it instead)."""
    volume = waveiso.Volume(ball())
    fixed, stats = render_outputs(tmp_path, raw_file, "fixed", "--tolerance", "0")
    assert (stats["tolerance"], stats["iterations"]) == (0.0, waveiso.render_defaults()["iterations"])
    assert np.array_equal(fixed, api_depth(volume, tolerance=0))
    one, stats = render_outputs(tmp_path, raw_file, "one", "--tolerance", "0", "--iterations", "1")
    assert (stats["tolerance"], stats["iterations"]) == (0.0, 1)
    assert np.array_equal(one, api_depth(volume, tolerance=0, iterations=1))
    assert np.array_equal(np.isfinite(one), np.isfinite(fixed)) and not np.array_equal(one, fixed)


def test20_leaf_cells_takes_effect(tmp_path: Path, raw_file: Path) -> None:
    """--leaf-cells sets the octree's leaf size: another octree (its size shows it), the same image."""
    volume = waveiso.Volume(ball())
    default, default_stats = render_outputs(tmp_path, raw_file, "default")
    assert default_stats["leaf_cells"] == waveiso.render_defaults()["leaf_cells"] != 8
    coarse, stats = render_outputs(tmp_path, raw_file, "leaf8", "--leaf-cells", "8")
    built = waveiso.Renderer(volume, leaf_cells=8).build()
    assert stats["leaf_cells"] == 8 and stats["octree_bytes"] == built["octree_bytes"]
    assert stats["octree_bytes"] < default_stats["octree_bytes"]  # 64x fewer leaves than at 2 cells
    assert np.array_equal(coarse, default) and np.array_equal(coarse, api_depth(volume, leaf_cells=8))


def test21_background_fills_the_misses(tmp_path: Path, raw_file: Path) -> None:
    """--background: an opaque RGB image, the colour where rays miss, the surface composited over
    it (as Frame.png(background)); for the PNG frames of --orbit too."""
    pil = require_module("PIL.Image", "pillow")  # required under CI
    background = (0.2, 0.4, 0.6)
    colour = (51, 102, 153)  # round(255 x background)
    volume = waveiso.Volume(ball())
    frame = waveiso.Renderer(volume).render(waveiso.Camera.framing(volume, width=64, height=48), iso=ISO)
    run = waveiso_cli("render", raw_file, "--iso", ISO, *SMALL, "--background", *map(str, background), "-o",
                      tmp_path / "bg.png", "-q")
    assert run.returncode == 0 and run.stderr == "", run.stderr
    with pil.open(tmp_path / "bg.png") as im:
        assert im.mode == "RGB" and im.size == (64, 48)
        rgb = np.asarray(im)
    assert frame.mask.any() and (~frame.mask).any()
    assert np.all(rgb[~frame.mask] == colour)
    np.testing.assert_array_equal(rgb, composite(frame.image, background))

    run = waveiso_cli("render", raw_file, "--iso", ISO, *SMALL, "--background", *map(str, background), "--orbit", "2",
                      "-o", tmp_path / "f_%d.png", "--depth", tmp_path / "orbit.npy", "-q")
    assert run.returncode == 0 and run.stderr == "", run.stderr
    depths = np.load(tmp_path / "orbit.npy")
    for k in range(2):
        with pil.open(tmp_path / f"f_{k}.png") as im:
            assert im.mode == "RGB", k
            rgb = np.asarray(im)
        miss = ~np.isfinite(depths[k])
        assert miss.any() and np.all(rgb[miss] == colour), k


def test22_spacing_and_origin_render_the_api_geometry(tmp_path: Path, raw_file: Path) -> None:
    """--spacing and --origin place the samples in the world: the depth map is the API's render of
    the Volume with that geometry, from a camera given in world coordinates (where a wrong spacing
    or origin moves the surface) and from the default camera (which frames the placed box)."""
    spacing, origin = (0.5, 1.25, 2.0), (3.0, -4.0, 5.0)
    placed = waveiso.Volume(ball(), spacing=spacing, origin=origin)
    geometry = ["--spacing", *map(str, spacing), "--origin", *map(str, origin)]
    target = np.array(origin) + np.array(spacing) * np.array(BALL_CENTRE)  # the ball's centre in the world
    eye = target + np.array([40.0, -30.0, 25.0])
    camera = waveiso.Camera(eye=tuple(eye), target=tuple(target), up=(0, 0, 1), fov_y=30, width=64, height=48)
    view = ["--eye", *(repr(float(v)) for v in eye), "--target", *(repr(float(v)) for v in target)]
    depth, stats = render_outputs(tmp_path, raw_file, "placed", *geometry, *view)
    assert stats["volume"]["spacing"] == list(spacing) and stats["volume"]["origin"] == list(origin)
    assert np.isfinite(depth).sum() > 100
    assert np.array_equal(depth, api_depth(placed, camera))
    # Either setting alone would give another image from that camera.
    for other in (waveiso.Volume(ball(), spacing=spacing), waveiso.Volume(ball(), origin=origin)):
        assert not np.array_equal(depth, api_depth(other, camera))

    framed, stats = render_outputs(tmp_path, raw_file, "framed", *geometry)
    lo, hi = (np.array(corner) for corner in placed.bounds)
    assert stats["camera"]["target"] == pytest.approx(list((lo + hi) / 2))
    assert np.array_equal(framed, api_depth(placed))


def test23_missing_output_folders_are_created(tmp_path: Path, raw_file: Path) -> None:
    """As demo --out does, render makes the missing folders of its outputs (orbit frames too);
    where the run then fails, it removes them again."""
    work = tmp_path / "work"
    run = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "16x12", "-o", work / "a" / "b" / "x.png",
                      "--depth", work / "a" / "d.npy", "--stats", work / "c" / "s.json", "-q")
    assert run.returncode == 0 and run.stderr == "", run.stderr
    run = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "16x12", "--orbit", "2", "-o",
                      work / "frames" / "f_%d.png", "-q")
    assert run.returncode == 0 and run.stderr == "", run.stderr
    assert sorted(str(p.relative_to(work)) for p in work.rglob("*")) == [
        "a", "a/b", "a/b/x.png", "a/d.npy", "c", "c/s.json", "frames", "frames/f_0.png", "frames/f_1.png"]
    # A camera that cannot be: the error comes after the folders were made, and they go again.
    run = waveiso_cli("render", raw_file, "--iso", ISO, "--size", "16x12", "--eye", "1", "2", "3", "--target", "1",
                      "2", "3", "-o", tmp_path / "gone" / "x.png", "--depth", work / "new" / "deeper" / "d.npy")
    assert run.returncode == 1 and "eye and target coincide" in run.stderr, run.stderr
    assert not (tmp_path / "gone").exists() and sorted(p.name for p in work.iterdir()) == ["a", "c", "frames"]


def test24_an_output_folder_that_cannot_be_created(tmp_path: Path, raw_file: Path, monkeypatch: pytest.MonkeyPatch,
                                                   capsys: pytest.CaptureFixture) -> None:
    """Refused before the volume is read, naming the option, the folder and why."""
    base = ["render", str(raw_file), "--iso", str(ISO), "--size", "16x12"]
    assert main([*base, "-o", str(raw_file / "sub" / "x.png")]) == 1
    assert capsys.readouterr().err == (f"waveiso: error: -o: cannot create folder {raw_file / 'sub'}: {raw_file} is a "
                                       f"file\n")
    assert main([*base, "--orbit", "2", "-o", str(raw_file / "f_%d.png")]) == 1
    assert capsys.readouterr().err == f"waveiso: error: -o: cannot create folder {raw_file}: {raw_file} is a file\n"
    # one output where another's folder would be made: it would be written into it, then fail
    assert main([*base, "-o", str(tmp_path / "x.png"), "--stats", str(tmp_path / "a.json"), "--depth",
                 str(tmp_path / "a.json" / "d.npy")]) == 1
    assert capsys.readouterr().err == (f"waveiso: error: --depth: {tmp_path / 'a.json' / 'd.npy'} would be inside "
                                       f"the --stats file {tmp_path / 'a.json'}\n")
    link = tmp_path / "gone"
    link.symlink_to(tmp_path / "nowhere")
    assert main([*base, "-o", str(link / "x.png")]) == 1
    assert capsys.readouterr().err == f"waveiso: error: -o: cannot create folder {link}: {link} is a broken link\n"
    link.unlink()
    monkeypatch.setattr(os, "access", lambda path, mode: False)  # as for a user without write access (root has it)
    assert main([*base, "-o", str(tmp_path / "x.png"), "--depth", str(tmp_path / "new" / "d.npy")]) == 1
    assert capsys.readouterr().err == (f"waveiso: error: --depth: cannot create folder {tmp_path / 'new'}: no "
                                       f"permission to write in {tmp_path}\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == [raw_file.name]


def test25_a_percent_sign_in_a_still_name(tmp_path: Path, raw_file: Path, capsys: pytest.CaptureFixture) -> None:
    """Without --orbit, only a frame number's conversion that --orbit would take (%d, %03d, not
    running on into a word) makes -o a frame pattern; any other '%' is part of the name."""
    base = ["render", str(raw_file), "--iso", str(ISO), "--size", "16x12", "-q"]
    names = ["50%done.png", "50%.png", "100%%d.png", "%dpi.png"]
    for name in names:
        assert main([*base, "-o", str(tmp_path / name)]) == 0, capsys.readouterr().err
    for name in ("f_%03d.png", "f_%d_left.png", "f%5d.png"):
        assert main([*base, "-o", str(tmp_path / name)]) == 2, name
        assert f"-o: {name} names a frame pattern: add --orbit N" in capsys.readouterr().err
    assert main([*base, "--orbit", "2", "-o", str(tmp_path / "x%done.png")]) == 2  # no pattern for --orbit either
    assert "expected OUT.gif, OUT.mp4 or a PNG pattern" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([raw_file.name, *names])


def test26_strict_makes_an_empty_image_an_error(tmp_path: Path, raw_file: Path, monkeypatch: pytest.MonkeyPatch,
                                               capsys: pytest.CaptureFixture) -> None:
    """--strict: an isovalue outside the volume's range is an error with the warning's message
    (exit status 2, found before rendering), a frame without hits one too (1); nothing is written."""
    base = ["render", str(raw_file), "--size", "16x12", "--strict"]
    away = ["--iso", str(ISO), "--eye", "100", "100", "100", "--target", "200", "200", "200"]  # sees no surface
    assert main([*base[:-1], "--iso", "300", "-o", str(tmp_path / "warned.png"), "-q"]) == 0
    warning = capsys.readouterr().err
    assert warning.startswith("waveiso: warning: iso 300 is outside the volume's value range"), warning
    assert main([*base[:-1], *away, "-o", str(tmp_path / "empty.png"), "-q"]) == 0  # an empty image, as ever
    assert capsys.readouterr().err == ""
    assert main([*base, "--iso", str(ISO), "-o", str(tmp_path / "good.png"), "-q"]) == 0
    assert capsys.readouterr().err == ""
    kept = sorted(p.name for p in tmp_path.iterdir())
    monkeypatch.setattr(waveiso.Renderer, "render", lambda *args, **kwargs: pytest.fail("rendered"))
    assert main([*base, "--iso", "300", "-o", str(tmp_path / "new" / "x.png"), "--depth", str(tmp_path / "x.npy")]) == 2
    assert capsys.readouterr().err == warning.replace("warning", "error")
    monkeypatch.undo()
    assert main([*base, *away, "-o", str(tmp_path / "new" / "x.png"), "--stats", str(tmp_path / "x.json")]) == 1
    assert capsys.readouterr().err == "waveiso: error: the image is empty: no ray hits the isosurface at iso 40\n"
    assert main([*base, *away, "--orbit", "3", "-o", str(tmp_path / "new" / "f_%d.png")]) == 1
    assert capsys.readouterr().err == ("waveiso: error: frame 0 of the orbit is empty: no ray hits the isosurface at "
                                       "iso 40\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == kept


def test27_bad_arguments_come_before_the_frame_memory(tmp_path: Path, raw_file: Path, monkeypatch: pytest.MonkeyPatch,
                                                      capsys: pytest.CaptureFixture) -> None:
    monkeypatch.setattr(waveiso._memory, "available", lambda: 0)  # no frame fits
    base = ["render", str(raw_file), "--iso", str(ISO), "--size", "16x12", "-o", str(tmp_path / "x.png")]
    for options, message in ((["--tolerance", "0", "--iterations", "100"], "--iterations: expected 0..64, got 100"),
                             (["--method", "sampling", "--bisections", "99"], "--bisections: expected 0..40, got 99"),
                             (["--lod", "-1"], "--lod: expected a finite threshold ε >= 0 (0: full resolution), "
                                               "got -1")):
        assert main([*base, *options]) == 2, options
        assert capsys.readouterr().err == f"waveiso: error: {message}\n"
    assert main(base) == 1
    assert capsys.readouterr().err.startswith("waveiso: error: out of memory (a 16x12 frame needs ")
    assert sorted(p.name for p in tmp_path.iterdir()) == [raw_file.name]
