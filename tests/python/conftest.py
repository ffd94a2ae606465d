"""Shared fixtures of the Python tests.

Every randomised test draws from numpy's default_rng with a fixed seed and names the seed in its
failure messages, so that a failure can be replayed exactly.
"""

from __future__ import annotations

import importlib
import itertools
import os
from types import ModuleType
from pathlib import Path

import numpy as np
import pytest
from render_reference import r2_field
from scipy.ndimage import map_coordinates

REPO_ROOT = Path(__file__).resolve().parents[2]

# An anisotropic shape (nz, ny, nx), all extents different, to catch any axis-order mistake.
ANISOTROPIC_SHAPE = (5, 8, 11)


def shared_data_dir() -> Path:
    """The project's shared real volumes: $WAVEISO_SHARED_DATA, else ../shared/data beside the
    repository (where CI puts them)."""
    override = os.environ.get("WAVEISO_SHARED_DATA")
    return Path(override) if override else REPO_ROOT.parent / "shared" / "data"


@pytest.fixture
def shared_data() -> Path:
    """Skips where the shared volumes are absent (a user's fresh clone), but fails under CI
    (.ci/run sets WAVEISO_REQUIRE_SHARED_DATA=1), so real-data tests never skip silently there."""
    path = shared_data_dir()
    if not path.is_dir():
        message = f"shared data not found at {path} (set WAVEISO_SHARED_DATA to its folder)"
        if os.environ.get("WAVEISO_REQUIRE_SHARED_DATA") == "1":
            pytest.fail(message)
        pytest.skip(message)
    return path


def required_in_ci() -> bool:
    """True under CI: .ci/run sets WAVEISO_REQUIRE_SHARED_DATA=1 (the switch of shared_data), and
    CI services set CI=true (the browser test's rule too). There a missing library of
    requirements-dev.txt is a failure, never a skip."""
    return os.environ.get("WAVEISO_REQUIRE_SHARED_DATA") == "1" or os.environ.get("CI") == "true"


def require_module(name: str, package: str | None = None) -> ModuleType:
    """The module `name` (e.g. "nrrd", "PIL.Image"), imported. Where it cannot be imported, the
    calling test skips on a user's machine but fails under CI (required_in_ci), which installs
    every library of requirements-dev.txt: a broken install must not skip tests silently there.
    `package`: what pip installs it as, for the message (default: `name`'s top-level part).
    Call it in the tests (or fixtures) that need the module, not at module level, so that the
    tests of a file that do not need it still run."""
    try:
        return importlib.import_module(name)
    except ImportError as e:
        package = package or name.split(".")[0]
        message = (f"optional library {name!r} cannot be imported ({e}); pip install {package} "
                   f"(pinned in requirements-dev.txt)")
        if required_in_ci():
            pytest.fail(message + " — required under CI (WAVEISO_REQUIRE_SHARED_DATA=1 or CI=true)")
        pytest.skip(message)


# The command-line tests' volume (test_13_cli_render, test_30_orbit): r² around BALL_CENTRE
# (x, y, z) clipped to uint8, so that isovalue 40 is a sphere of radius ~6.3.
BALL_SHAPE = (20, 24, 28)  # (nz, ny, nx): the raw file's name says 28x24x20
BALL_CENTRE = (13.5, 11.5, 9.5)


def ball() -> np.ndarray:
    return np.minimum(r2_field(BALL_SHAPE, BALL_CENTRE), 255).astype(np.uint8)


@pytest.fixture
def raw_file(tmp_path: Path) -> Path:
    """The ball as a raw file whose name gives its geometry (no --dims/--dtype needed)."""
    path = tmp_path / "ball_28x24x20_uint8.raw"
    path.write_bytes(ball().tobytes())
    return path


def random_volume(seed: int, shape: tuple[int, int, int] = ANISOTROPIC_SHAPE) -> np.ndarray:
    """float64 volume of shape (nz, ny, nx) with values in [-1, 1]."""
    return np.random.default_rng(seed).uniform(-1.0, 1.0, size=shape)


def scipy_field(volume: np.ndarray, points: np.ndarray, degree: int) -> np.ndarray:
    """The independent reference of DESIGN §1: scipy on (z, y, x)-ordered coordinates."""
    return map_coordinates(volume, points[:, ::-1].T, order=degree, prefilter=False, mode="nearest")


def extents(shape: tuple[int, int, int]) -> np.ndarray:
    """Upper corner of the index box of a volume of shape (nz, ny, nx), as (x, y, z)."""
    return np.array(shape[::-1], dtype=np.float64) - 1.0  # (nx-1, ny-1, nz-1)


def random_points(rng: np.random.Generator, shape: tuple[int, int, int], n: int) -> np.ndarray:
    """n uniform index-space points (x, y, z) in the box."""
    return rng.uniform(size=(n, 3)) * extents(shape)


def special_points(rng: np.random.Generator, shape: tuple[int, int, int], n: int = 600) -> np.ndarray:
    """Points on the box faces, on sample and half-integer planes, and all grid corners."""
    hi = extents(shape)
    rows = np.arange(n)
    faces = random_points(rng, shape, n)
    axis = rng.integers(0, 3, n)
    faces[rows, axis] = np.where(rng.random(n) < 0.5, 0.0, hi[axis])
    planes = random_points(rng, shape, n)
    axis = rng.integers(0, 3, n)
    planes[rows, axis] = np.minimum(rng.integers(0, 2 * hi[axis] + 1) / 2.0, hi[axis])  # k/2
    grid = [np.arange(0.0, h + 0.25, 0.5) for h in hi]  # every integer and half-integer
    corners = np.array(list(itertools.product(*grid)))
    return np.concatenate([faces, planes, corners])


def check_named_error(name: str, case: tuple, one_line: bool = False) -> None:
    """A bad-input case (call, exception type, fragments the message must contain) raises that
    exception with every fragment in its message (and, with one_line, no line break)."""
    call, kind, fragments = case
    with pytest.raises(kind) as info:
        call()
    message = str(info.value)
    missing = [f for f in fragments if f not in message]
    assert not missing, f"{name}: {missing} not in message {message!r}"
    if one_line:
        assert "\n" not in message, f"{name}: message spans lines: {message!r}"


def cli(capsys: pytest.CaptureFixture, *args: str | Path) -> tuple[int, str, str]:
    """``waveiso ARGS`` in this process: (exit status, stdout, stderr)."""
    from waveiso.cli import main

    try:
        code = main([str(a) for a in args])
    except SystemExit as e:  # argparse errors
        code = e.code
    out, err = capsys.readouterr()
    return code, out, err
