"""The installed package: public names, version, typing stub, and the names of the methods."""

from __future__ import annotations

import ast
import re
from pathlib import Path

from conftest import REPO_ROOT

import waveiso
from waveiso import _core

PUBLIC_FUNCTIONS = ["evaluate", "compose", "first_root", "solve_cells", "build_info"]


RENDERER_NAMES = {"Volume", "Camera", "Renderer", "Frame", "backends", "render_defaults", "BackendUnavailableError",
                  "IsoValueWarning", "IsoOutsideRangeWarning", "IsoAtRangeEndWarning", "MAX_IMAGE_SIDE", "METHODS",
                  "view_direction"}
FORMAT_NAMES = {"load", "read_file", "VolumeFile", "FormatWarning"}
SURFACE_NAMES = {"AlgebraicSurface", "SURFACE_METHODS", "SURFACE_COMPOSITIONS"}
POLYNOMIAL_NAMES = {"PolynomialSyntaxError", "parse_polynomial"}
INFO_NAMES = {"suggest_isovalues"}
# The core's, with one-line errors where nanobind cannot convert an argument:
FIELD_NAMES = {"evaluate"}
ALGEBRA_NAMES = {"compose", "first_root", "solve_cells"}


def test01_public_api() -> None:
    from waveiso import algebra, field, formats, info, polynomial, render, surface

    sources = [(RENDERER_NAMES, render), (FORMAT_NAMES, formats), (SURFACE_NAMES, surface),
               (POLYNOMIAL_NAMES, polynomial), (FIELD_NAMES, field), (ALGEBRA_NAMES, algebra), (INFO_NAMES, info)]
    for name in waveiso.__all__:
        source = next((module for names, module in sources if name in names), _core)
        assert getattr(waveiso, name) is getattr(source, name), name
    for names, _ in sources:
        assert names <= set(waveiso.__all__)
    assert waveiso.Volume is _core.Volume and waveiso.METHODS == ("exact", "sampling")
    for name in PUBLIC_FUNCTIONS:
        assert callable(getattr(waveiso, name)) and len(getattr(waveiso, name).__doc__) > 50
    for name in FIELD_NAMES | ALGEBRA_NAMES:  # the wrappers carry the core's documentation
        assert getattr(waveiso, name).__doc__ == getattr(_core, name).__doc__.partition("\n\n")[2]
    assert waveiso.COMPOSITIONS == ("naive", "pf", "sb0", "sb1", "sb2")
    assert waveiso.ROOT_FINDERS == ("lr81", "mr07", "rf", "sturm")
    assert waveiso.DEGREES == (1, 2, 3)
    assert (waveiso.MISS, waveiso.HIT, waveiso.INVALID) == (0, 1, 2)


def test02_version_comes_from_cmake() -> None:
    cmake = (REPO_ROOT / "CMakeLists.txt").read_text()
    assert waveiso.__version__ == re.search(r"project\(waveiso VERSION ([0-9.]+)", cmake).group(1)
    assert waveiso.build_info()["version"] == waveiso.__version__


def test03_typing_stub_is_installed() -> None:
    folder = Path(_core.__file__).parent
    stub = (folder / "_core.pyi").read_text()
    assert (folder / "py.typed").exists()
    for name in PUBLIC_FUNCTIONS + ["render_defaults", "camera_problem"]:
        assert f"def {name}(" in stub
    assert "class Volume" in stub and "class Renderer" in stub
    assert "dtype: numpy.typing.DTypeLike = 'float64'" in stub
    ast.parse(stub)  # valid Python


def test04_build_info() -> None:
    info = waveiso.build_info()
    assert set(info) == {"version", "compiler", "assertions", "cxx_standard"}
    assert info["cxx_standard"] >= 202002
