"""Progress bars (waveiso.progress): when they show (never with --quiet, only on a terminal
unless --progress), that they go to stderr only, appear only for steps that outlast DELAY_S, and
leave one line per step; and the same rules through the command line."""

from __future__ import annotations

import io
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import require_module

import waveiso.progress as progress_module
from waveiso.cli import main
from waveiso.progress import Progress


@pytest.fixture
def tqdm():
    """Every test but test02 (which replaces tqdm) draws bars: skipped without tqdm on a user's
    machine, failed under CI, which installs it (requirements-dev.txt; conftest.require_module)."""
    return require_module("tqdm")


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test01_when_bars_show(tqdm) -> None:
    assert Progress.choose(stream=Terminal()).enabled
    assert not Progress.choose(stream=io.StringIO()).enabled  # redirected: never, unless forced
    assert Progress.choose(force=True, stream=io.StringIO()).enabled
    assert not Progress.choose(quiet=True, force=True, stream=Terminal()).enabled  # quiet wins
    assert not Progress.choose(quiet=True, stream=Terminal()).enabled


def test02_without_tqdm(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(progress_module, "_tqdm", lambda: None)
    assert not Progress.choose(stream=Terminal()).enabled
    with pytest.raises(ValueError, match=r"need tqdm \(pip install 'waveiso\[progress\]'\)"):
        Progress.choose(force=True, stream=io.StringIO())


def test03_steps_show_only_after_the_delay(monkeypatch: pytest.MonkeyPatch, tqdm) -> None:
    monkeypatch.setattr(progress_module, "DELAY_S", 0.2)
    stream = Terminal()
    progress = Progress(True, stream)
    with progress.step("quick"):
        pass
    assert stream.getvalue() == ""
    with progress.step("slow"):
        time.sleep(0.6)
    lines = [line for line in stream.getvalue().replace("\r", "\n").split("\n") if line.strip()]
    assert lines and all(line.startswith("waveiso: slow (00:0") for line in lines), lines
    assert stream.getvalue().endswith("\n")  # the finished step leaves its line


def test04_failed_step_leaves_no_done_line(monkeypatch: pytest.MonkeyPatch, tqdm) -> None:
    monkeypatch.setattr(progress_module, "DELAY_S", 0.0)
    stream = Terminal()
    with pytest.raises(RuntimeError), Progress(True, stream).step("doomed"):
        time.sleep(0.3)
        raise RuntimeError("x")
    assert not stream.getvalue().endswith("\n")  # cleared; the error message follows on the line


def test05_items_count(monkeypatch: pytest.MonkeyPatch, tqdm) -> None:
    monkeypatch.setattr(progress_module, "DELAY_S", 0.0)
    stream = Terminal()
    assert list(Progress(True, stream).items(range(3), "frames", total=3, unit="frame")) == [0, 1, 2]
    assert "waveiso: frames: 100%" in stream.getvalue() and "3/3" in stream.getvalue()
    assert list(Progress(False, stream).items(iter("ab"), "x")) == ["a", "b"]


def test06_cli_render_progress_on_stderr_only(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                              capsys: pytest.CaptureFixture, tqdm) -> None:
    monkeypatch.setattr(progress_module, "DELAY_S", 0.0)  # every step shows, however quick
    raw = tmp_path / "ramp_12x10x8_uint8.raw"
    raw.write_bytes(np.arange(12 * 10 * 8, dtype=np.uint64).astype(np.uint8).tobytes())
    common = ["render", str(raw), "--iso", "100", "--size", "32x24", "-o", str(tmp_path / "a.png")]

    assert main(common) == 0  # capsys's stderr is not a terminal: no bars
    out, err = capsys.readouterr()
    assert err == "" and out.startswith("rendered 32x24")

    assert main([*common, "--progress"]) == 0
    out, err = capsys.readouterr()
    assert "waveiso: loading ramp_12x10x8_uint8.raw" in err and "waveiso: rendering" in err
    assert "waveiso:" not in out and out.startswith("rendered 32x24")

    assert main([*common, "--progress", "--quiet"]) == 0
    assert capsys.readouterr() == ("", "")

    assert main(["info", str(raw), "--progress"]) == 0
    out, err = capsys.readouterr()
    assert "waveiso: reading ramp_12x10x8_uint8.raw" in err and out.startswith("file ")
