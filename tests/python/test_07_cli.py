"""The command line's core benchmark (``waveiso bench-core``, ``waveiso demo --core``) and the
image demo (``waveiso demo``): they do real work and report it; errors are one line. The
``render`` subcommand is test_13_cli_render.py."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import require_module

import waveiso
from waveiso.cli import main

SMALL = ["bench-core", "--quick", "--cells", "400", "--degrees", "1,3", "--size", "17"]


def test01_bench_core_prints_a_table_and_writes_json(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "demo.json"
    assert main(SMALL + ["--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "Mcells/s" in text and "total" in text and f"wrote {out}" in text
    report = json.loads(out.read_text())
    rows = report["results"]
    pairs = len(waveiso.COMPOSITIONS) * len(waveiso.ROOT_FINDERS)
    assert len(rows) == 2 * pairs and {r["degree"] for r in rows} == {1, 3}
    for r in rows:
        assert r["mcells_per_s"] is None or r["mcells_per_s"] > 0
        assert 0 <= r["hits"] <= 400 and r["invalid"] == 0 and r["reference_hits"] > 0
        assert 0 <= r["max_abs_ds"] <= 1
        assert f"{r['degree']:>2}  {r['composition']:<11}  {r['rootfinder']:<6}" in text
    assert report["config"]["cells"] == 400 and report["config"]["repeat"] == 1
    assert report["context"]["waveiso"] == waveiso.__version__
    assert report["total_s"] > 0


def test02_tolerance_mode_agrees_with_the_reference(capsys: pytest.CaptureFixture, tmp_path: Path) -> None:
    """With a tight tolerance every bracketing finder lands within float32 accuracy of the
    reference: the disagreement column measures the finders, not the benchmark."""
    out = tmp_path / "tol.json"
    assert main(SMALL + ["--tolerance", "1e-6", "--json", str(out)]) == 0
    capsys.readouterr()
    for r in json.loads(out.read_text())["results"]:
        if r["rootfinder"] in ("lr81", "rf"):
            assert r["hit_mismatches"] <= 2 and r["max_abs_ds"] < 1e-3, r


@pytest.mark.parametrize(("args", "code", "fragment"), [
    ([], 2, "required"),
    (["paint"], 2, "invalid choice"),
    (["bench-core", "--degrees", "4"], 2, "--degrees"),
    (["bench-core", "--cells", "many"], 2, "--cells"),
    (["bench-core", "--cells", "0"], 2, "--cells: expected at least 1, got 0"),
    (["bench-core", "--iterations", "99"], 2, "--iterations: expected 0..64, got 99"),
    (["bench-core", "--tolerance", "-1"], 2, "--tolerance: expected a finite number >= 0, got -1"),
    (["bench-core", "--quick", "--iso", "7"], 2, "--iso: no cell of the volume contains the isovalue 7"),
    (["bench-core", "--iso", "nan"], 2, "--iso: expected a finite number, got 'nan'"),
    (["bench-core", "--seed", "-1"], 2, "--seed: expected an integer >= 0, got '-1'"),
    (["bench-core", "--json", "/nonexistent-folder/x.json"], 1, "--json: folder /nonexistent-folder does not exist"),
    (["demo", "--size", "0x10"], 2, "--size"),
    (["demo", "--size", "huge"], 2, "WIDTHxHEIGHT"),
    (["demo", "--degree", "5"], 2, "--degree"),
    (["demo", "--threads", "-1"], 2, "--threads: expected 0 (all cores) or a count up to 1024, got '-1'"),
    (["bench", "--threads", "many"], 2, "--threads: expected 0 (all cores) or a count up to 1024, got 'many'"),
    (["view", "x.raw", "--threads", "1025"], 2, "--threads: expected 0 (all cores)"),
    (["surface", "x^2+y^2+z^2-1", "-o", "x.png", "--threads", "-2"], 2, "--threads: expected 0"),
])
def test03_errors_are_one_line(args: list[str], code: int, fragment: str, capsys: pytest.CaptureFixture) -> None:
    try:
        result = main(args)
    except SystemExit as e:  # argparse's own exit
        result = e.code
    err = capsys.readouterr().err
    assert result == code, err
    assert err.count("\n") == 1 and fragment in err, err


def test04_module_and_console_script() -> None:
    run = subprocess.run([sys.executable, "-m", "waveiso", "--version"], capture_output=True, text=True, check=True)
    assert run.stdout.strip() == f"waveiso {waveiso.__version__}"
    script = shutil.which("waveiso", path=str(Path(sys.executable).parent))
    assert script is not None, "the waveiso console script is not installed beside the interpreter"
    run = subprocess.run([script, "demo", "--core", "--quick"], capture_output=True, text=True)
    assert run.returncode == 0 and "Mcells/s" in run.stdout and "total" in run.stdout, run.stderr


def test05_demo_renders_both_volumes(tmp_path: Path) -> None:
    """The README's main job: two PNGs, each with its render time and where it went."""
    out = tmp_path / "new" / "folder"  # created on demand
    run = subprocess.run([sys.executable, "-m", "waveiso", "demo", "--quick", "--out", str(out)],
                         capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.strip().splitlines()
    assert len(lines) == 3 and lines[-1].startswith("total"), run.stdout
    for name, line in zip(("bucky", "marschner-lobb"), lines):
        path = out / f"waveiso-demo-{name}.png"
        assert line.startswith(f"{name}:") and "rendered 320x240 in" in line and " ms (" in line, line
        assert str(path) in line and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in out.iterdir()) == ["waveiso-demo-bucky.png", "waveiso-demo-marschner-lobb.png"]


def test06_demo_images_show_their_objects(tmp_path: Path) -> None:
    """Each demo object is in view, whole and well sized: hits cover a good part of the image but
    never touch its border."""
    from waveiso.demo import run_demo

    for result in run_demo(tmp_path, 96, 72):
        s = result.stats
        assert 0.15 < s["hits"] / s["rays"] < 0.9, (result.scene.name, s["hits"])
    pil = require_module("PIL.Image", "pillow")
    from waveiso.demo import BACKGROUND

    for name in ("bucky", "marschner-lobb"):
        with pil.open(tmp_path / f"waveiso-demo-{name}.png") as im:
            assert im.size == (96, 72) and im.mode == "RGB"  # composited onto the demo's background
            rgb = np.asarray(im)
        border = np.concatenate([rgb[0], rgb[-1], rgb[:, 0], rgb[:, -1]])
        assert np.all(border == np.round(np.array(BACKGROUND) * 255)), name


def test07_demo_out_must_be_a_folder_or_one_it_can_create(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """The same rule and message as render's outputs, before anything is generated."""
    blocker = tmp_path / "notes.txt"
    blocker.write_text("kept")
    for out in (blocker, blocker / "sub"):
        assert main(["demo", "--quick", "--out", str(out)]) == 1
        assert capsys.readouterr().err == f"waveiso: error: --out: cannot create folder {out}: {blocker} is a file\n"
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"] and blocker.read_text() == "kept"
