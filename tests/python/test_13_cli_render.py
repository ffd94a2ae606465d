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
from conftest import BALL_CENTRE, BALL_SHAPE, ball

import waveiso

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
    line = run.stdout.strip()
    assert line.startswith("rendered 64x48 in ") and " ms (" in line and " hits" in line, line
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
    pil = pytest.importorskip("PIL.Image")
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
    "unsupported dtype in the name": ({"i_4x4x4_int32.raw": b"\0" * 256}, ["i_4x4x4_int32.raw", "--iso", "1"], 1,
                                      "dtype int32 is not supported (expected uint8, uint16, int16, float32, float64)"),
    "unknown dtype in the name": ({"f_4x4x4_foo32.raw": b"\0" * 256}, ["f_4x4x4_foo32.raw", "--iso", "1"], 1,
                                  "unknown dtype 'foo32'"),
    "unsupported --dtype": ({"a.bin": b"\0" * 64}, ["a.bin", "--dims", "4", "4", "4", "--dtype", "int32", "--iso", "1"],
                            2, "--dtype"),
    "no size in the name": ({"a.bin": b"\0" * 64}, ["a.bin", "--iso", "1"], 1, "pass --dims X Y Z and --dtype T"),
    "unsupported npy dtype": ({"i.npy": np.zeros((4, 4, 4), np.int64)}, ["i.npy", "--iso", "1"], 1,
                              "dtype int64 is not supported"),
    "2-D npy": ({"flat.npy": np.zeros((4, 4), np.float32)}, ["flat.npy", "--iso", "1"], 1, "shape (nz, ny, nx)"),
    "not an npy": ({"bad.npy": b"garbage"}, ["bad.npy", "--iso", "1"], 1, "not a readable .npy file"),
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
    "fov 180": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--fov", "180"], 1, "--fov"),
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
    "bad step": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--method", "sampling", "--step", "0"], 1,
                 "sampling_step"),
    "bad iterations": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--iterations", "100"], 1, "iterations"),
    "leaf size 0": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--leaf-cells", "0"], 2, "--leaf-cells"),
    "negative threads": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--threads", "-3"], 1, "threads"),
    "bad background": ({}, ["ball_28x24x20_uint8.raw", "--iso", "40", "--background", "2", "0", "0"], 1,
                       "--background"),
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
    run = waveiso_cli("render", raw_file, "--iso", ISO, "-o", tmp_path / "x.png", "--stats", tmp_path / "no" / "s.json")
    assert run.returncode == 1 and "--stats: folder" in run.stderr and "does not exist" in run.stderr, run.stderr
    run = waveiso_cli("render", raw_file, "--iso", ISO, "-o", tmp_path / "x.jpg")
    assert run.returncode == 1 and "-o: expected a .png file name" in run.stderr, run.stderr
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
