"""``waveiso surface`` end to end, through a real subprocess: outputs and their contents, the
built-in Figure 4 examples, the same image as the Python API, and every input error as one line
on stderr with a non-zero exit code and no file written."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import waveiso
from waveiso.surface_examples import EXAMPLES

SPHERE = "x^2 + y^2 + z^2 - 0.64"


def waveiso_cli(*args: str | Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "waveiso", "surface", *map(str, args)], capture_output=True, text=True,
                          timeout=120)


def test01_outputs_and_their_contents(tmp_path: Path) -> None:
    run = waveiso_cli(SPHERE, "--size", "64x48", "-o", tmp_path / "s.png", "--depth", tmp_path / "d.npy", "--stats",
                      tmp_path / "s.json")
    assert run.returncode == 0 and run.stderr == "", run.stderr
    line = run.stdout.strip()
    assert line.startswith("rendered 64x48 in ") and "degree 2, exact homogeneous, lr81" in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.npy", "s.json", "s.png"]
    assert (tmp_path / "s.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    depth = np.load(tmp_path / "d.npy")
    assert depth.dtype == np.float32 and depth.shape == (48, 64)
    hit = np.isfinite(depth)
    assert hit.any() and (~hit).any()
    stats = json.loads((tmp_path / "s.json").read_text())
    assert stats["hits"] == int(hit.sum()) and stats["rays"] == 64 * 48 and stats["expression"] == SPHERE
    assert stats["box"] == [[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]] and stats["camera"]["width"] == 64
    assert stats["outputs"]["image"] == str(tmp_path / "s.png") and stats["example"] is None


def test02_the_cli_renders_what_the_api_renders(tmp_path: Path) -> None:
    for method in ("exact", "frustum"):
        out = tmp_path / method
        out.mkdir()
        run = waveiso_cli("--example", "fig4c", "--method", method, "--size", "48x40", "-o", out / "c.png",
                          "--depth", out / "c.npy", "-q")
        assert run.returncode == 0 and run.stdout == "" and run.stderr == "", run.stderr
        surface = waveiso.AlgebraicSurface.example("fig4c")
        camera = waveiso.Camera.framing(surface, width=48, height=40, direction=EXAMPLES["fig4c"].direction)
        np.testing.assert_array_equal(np.load(out / "c.npy"), surface.render(camera, method=method).depth)


def test03_every_example_and_the_list(tmp_path: Path) -> None:
    run = waveiso_cli("--list-examples")
    assert run.returncode == 0
    for name, e in EXAMPLES.items():
        assert name in run.stdout and e.polynomial in run.stdout
        render = waveiso_cli("--example", name.upper(), "--size", "32x24", "-o", tmp_path / f"{name}.png")
        assert render.returncode == 0, render.stderr
        assert f"degree {waveiso.AlgebraicSurface.example(name).degree}" in render.stdout


def test04_camera_box_and_method_options(tmp_path: Path) -> None:
    run = waveiso_cli("x*y - z", "--box", "-2", "-1", "-1", "2", "1", "1", "--eye", "5", "-4", "3", "--target", "0",
                      "0", "0", "--up", "0", "0", "1", "--fov", "35", "--size", "40x30", "--rootfinder", "sturm",
                      "--composition", "tensor", "--tolerance", "1e-6", "--threads", "1", "--background", "1", "1", "1",
                      "-o", tmp_path / "o.png", "--stats", tmp_path / "o.json")
    assert run.returncode == 0, run.stderr
    stats = json.loads((tmp_path / "o.json").read_text())
    assert (stats["rootfinder"], stats["composition"], stats["degree"], stats["threads"]) == ("sturm", "tensor", 3, 1)
    assert stats["camera"]["eye"] == [5.0, -4.0, 3.0] and stats["camera"]["fov_y"] == 35.0
    assert stats["box"] == [[-2.0, -1.0, -1.0], [2.0, 1.0, 1.0]] and stats["tolerance"] == pytest.approx(1e-6)
    assert run.stderr == "" and ", 1 thread) -> " in run.stdout, run.stdout
    # the frustum form composes nothing of ours: --composition is accepted, and said to do nothing
    run = waveiso_cli("x*y - z", "--method", "frustum", "--composition", "tensor", "--size", "16x12",
                      "-o", tmp_path / "f.png")
    assert run.returncode == 0 and run.stderr == ("waveiso: warning: --composition has no effect with --method "
                                                  "frustum (the frustum form [RS08] composes no polynomial of ours)\n")
    # --iterations counts only with --tolerance 0: said so, and the frame is the default one
    fixed = waveiso_cli("x*y - z", "--iterations", "1", "--size", "16x12", "-o", tmp_path / "i.png",
                        "--depth", tmp_path / "i.npy")
    assert fixed.returncode == 0 and fixed.stderr == ("waveiso: warning: --iterations has no effect unless "
                                                      "--tolerance is 0 (a tolerance > 0, as by default, iterates "
                                                      "until the root finder's error estimate is below it)\n")
    plain = waveiso_cli("x*y - z", "--size", "16x12", "-o", tmp_path / "p.png", "--depth", tmp_path / "p.npy")
    assert plain.returncode == 0 and plain.stderr == ""
    np.testing.assert_array_equal(np.load(tmp_path / "i.npy"), np.load(tmp_path / "p.npy"))
    used = waveiso_cli("x*y - z", "--iterations", "1", "--tolerance", "0", "--size", "16x12", "-o", tmp_path / "u.png")
    assert used.returncode == 0 and used.stderr == "", used.stderr


@pytest.mark.parametrize("args, fragments, code", [
    (["x +* y", "-o", "{d}/o.png"], ["expected a number, x, y, z or '('", "column 4"], 1),
    (["x^7", "-o", "{d}/o.png"], ["degree 7 in x exceeds"], 1),
    (["(" * 200 + "x" + ")" * 200 + " - y", "-o", "{d}/o.png"], ["parentheses nested deeper than 100 levels"], 1),
    (["3", "-o", "{d}/o.png"], ["constant", "no surface"], 1),
    (["x", "--example", "fig4a", "-o", "{d}/o.png"], ["either a formula EXPR or --example NAME"], 2),
    (["-o", "{d}/o.png"], ["either a formula EXPR or --example NAME"], 2),
    (["x"], ["-o: an output image OUT.png is required"], 2),
    (["x", "-o", "{d}/o.jpg"], ["expected a .png file name"], 2),
    (["3", "-o", "{d}/new/o.png"], ["constant", "no surface"], 1),  # the folder made is removed again
    (["x", "-o", "{d}/o.png", "--depth", "{d}/o.png"], ["is also the -o file"], 1),
    (["x", "--box", "0", "0", "0", "1", "-1", "1", "-o", "{d}/o.png"], ["--box: expected x0 < x1"], 2),
    (["x", "--fov", "190", "-o", "{d}/o.png"], ["--fov", "(0, 180)"], 2),
    (["x", "--eye", "0", "0", "0", "--target", "0", "0", "0", "-o", "{d}/o.png"], ["eye and target coincide"], 1),
    (["x", "--iterations", "100", "-o", "{d}/o.png"], ["--iterations", "0..64"], 2),
    (["x", "--threads", "-1", "-o", "{d}/o.png"], ["--threads: expected 0"], 2),
    (["x", "--background", "2", "0", "0", "-o", "{d}/o.png"], ["--background"], 2),
    (["--example", "fig9", "-o", "{d}/o.png"], ["invalid choice", "fig9"], 2),
    (["x", "--method", "ff", "-o", "{d}/o.png"], ["invalid choice", "'ff'"], 2),
    (["x", "--size", "0x10", "-o", "{d}/o.png"], ["1..16384 pixels per side"], 2),
])
def test05_errors_are_one_line_and_leave_no_file(tmp_path: Path, args: list[str], fragments: list[str],
                                                 code: int) -> None:
    run = waveiso_cli(*[a.replace("{d}", str(tmp_path)) for a in args])
    assert run.returncode == code, (run.returncode, run.stderr)
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(("waveiso: error: ", "waveiso surface: error: ")), run.stderr
    assert all(f in lines[0] for f in fragments), lines[0]
    assert "Traceback" not in run.stderr and run.stdout == ""
    assert list(tmp_path.iterdir()) == []


def test05b_missing_folders_are_created_where_they_can_be(tmp_path: Path) -> None:
    run = waveiso_cli("x^2+y^2+z^2-1", "--size", "16x12", "-o", tmp_path / "a" / "b" / "s.png")
    assert run.returncode == 0 and (tmp_path / "a" / "b" / "s.png").is_file(), run.stderr
    (tmp_path / "f").write_text("in the way")
    run = waveiso_cli("x^2+y^2+z^2-1", "-o", tmp_path / "f" / "s.png")
    assert run.returncode == 1 and f"-o: cannot create folder {tmp_path / 'f'}: {tmp_path / 'f'} is a file" in \
        run.stderr, run.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "f"]


def test06_box_with_negative_numbers_in_any_notation(tmp_path: Path) -> None:
    run = waveiso_cli("x^2+y^2+z^2-1", "--box", "-2.", "-2e0", "-.2e1", "2", "2", "2", "--size", "16x12", "-o",
                      tmp_path / "s.png", "--stats", tmp_path / "s.json")
    assert run.returncode == 0, run.stderr
    assert json.loads((tmp_path / "s.json").read_text())["box"] == [[-2.0, -2.0, -2.0], [2.0, 2.0, 2.0]]
