"""The command line: ``waveiso demo`` does real work and reports it; errors are one line."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import waveiso
from waveiso.cli import main

SMALL = ["demo", "--quick", "--cells", "400", "--degrees", "1,3", "--size", "17"]


def test01_demo_prints_a_table_and_writes_json(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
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
    reference: the disagreement column measures the finders, not the demo."""
    out = tmp_path / "tol.json"
    assert main(SMALL + ["--tolerance", "1e-6", "--json", str(out)]) == 0
    capsys.readouterr()
    for r in json.loads(out.read_text())["results"]:
        if r["rootfinder"] in ("lr81", "rf"):
            assert r["hit_mismatches"] <= 2 and r["max_abs_ds"] < 1e-3, r


@pytest.mark.parametrize(("args", "code", "fragment"), [
    ([], 2, "required"),
    (["render"], 2, "invalid choice"),
    (["demo", "--degrees", "4"], 2, "--degrees"),
    (["demo", "--cells", "many"], 2, "--cells"),
    (["demo", "--cells", "0"], 1, "cells: expected at least 1, got 0"),
    (["demo", "--iterations", "99"], 1, "iterations: expected 0..64, got 99"),
    (["demo", "--quick", "--iso", "7"], 1, "no cell of the volume contains the isovalue 7"),
    (["demo", "--json", "/nonexistent-folder/x.json"], 1, "--json: folder /nonexistent-folder does not exist"),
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
    run = subprocess.run([script, "demo", "--quick", "--cells", "50", "--degrees", "2"], capture_output=True, text=True)
    assert run.returncode == 0 and "total" in run.stdout, run.stderr
