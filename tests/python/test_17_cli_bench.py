"""``waveiso bench``: the renderer benchmark through the installed package (issue 6's bench
subcommand): its tables and JSON, and its one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np


def run(*args: str | Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "waveiso", "bench", *map(str, args)], capture_output=True,
                          text=True, timeout=300)


def ball_file(tmp_path: Path) -> Path:
    z, y, x = np.mgrid[0:33, 0:33, 0:33].astype(np.float32)
    path = tmp_path / "ball_33x33x33_float32.raw"
    np.sqrt((x - 16.2) ** 2 + (y - 15.7) ** 2 + (z - 16.4) ** 2).astype(np.float32).tofile(path)
    return path


def test_tables_and_json(tmp_path: Path) -> None:
    path = ball_file(tmp_path)
    table = run(path, "--iso", "10", "--size", "64x48", "--repeat", "1", "--lod", "0,0.0625")
    assert table.returncode == 0, table.stderr
    assert "## ball_33x33x33_float32.raw (33x33x33, iso 10)" in table.stdout
    assert "| tri-cubic exact (SB2 + LR81) |" in table.stdout and "| 0.0625 |" in table.stdout
    report = json.loads(run(path, "--iso", "10", "--size", "64x48", "--repeat", "1", "--json").stdout)
    (volume,) = report["volumes"]
    assert [(r["degree"], r["method"]) for r in volume["rows"]] == [(1, "exact"), (2, "exact"), (3, "exact"),
                                                                    (3, "sampling")]
    assert all(r["hits"] > 150 and r["fps"] > 0 for r in volume["rows"])  # the ball covers ~7 % of the frame
    assert [r["lod"] for r in volume["lod_rows"]] == [0.0, 0.0125, 0.0375]
    assert volume["lod_rows"][0]["active_fraction"] == 1.0


def test_errors(tmp_path: Path) -> None:
    path = ball_file(tmp_path)
    missing = run(path)
    assert missing.returncode == 2 and "--iso: required when volume files are given" in missing.stderr
    bad = run(path, "--iso", "10", "--lod", "0,-1")
    assert bad.returncode == 2 and "expected comma-separated numbers >= 0" in bad.stderr
    assert bad.stderr.count("\n") == 1


def test_quick_takes_explicit_options_and_warnings_are_told(tmp_path: Path) -> None:
    """--quick sets what is not given; an isovalue outside the range is told once, as by render;
    a volume too small for wavelet levels says why it has no reconstruction rows."""
    path = ball_file(tmp_path)
    quick = run(path, "--iso", "10", "--quick", "--size", "40x30", "--json")
    assert quick.returncode == 0, quick.stderr
    assert json.loads(quick.stdout)["config"] == {"width": 40, "height": 30, "repeat": 1, "lods": [0.0, 0.0125, 0.0375],
                                                  "threads": 0}
    quick = run(path, "--iso", "10", "--quick", "--repeat", "2", "--lod", "0", "--json")
    assert quick.returncode == 0, quick.stderr
    assert json.loads(quick.stdout)["config"] == {"width": 256, "height": 192, "repeat": 2, "lods": [0.0],
                                                  "threads": 0}
    outside = run(path, "--iso", "1000", "--quick", "--size", "16x12")
    assert outside.returncode == 0, outside.stderr
    assert outside.stderr.count("waveiso: warning: iso 1000 is outside the volume's value range") == 1, outside.stderr
    small = tmp_path / "small_6x6x6_uint8.raw"
    np.arange(216, dtype=np.uint8).tofile(small)
    table = run(small, "--iso", "100.5", "--quick", "--size", "16x12")
    assert table.returncode == 0, table.stderr
    assert "No wavelet reconstruction rows: a 6x6x6 volume gets no wavelet levels" in table.stdout
