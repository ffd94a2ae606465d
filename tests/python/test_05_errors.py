"""Bad input raises ValueError or TypeError with a message that names the argument, what was
expected and what was found (STYLE B6). Each row: call, exception type, message fragments."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import check_named_error
from waveiso import compose, evaluate, first_root, solve_cells

VOLUME = np.zeros((4, 5, 6))
POINTS = np.ones((3, 3))
CELLS3 = np.zeros((2, 4, 4, 4))
U = np.full((2, 3), 0.5)
COEFFS = np.array([[1.0, -1.0, 1.0, 1.0]])

CASES = {
    # evaluate
    "degree 0": (lambda: evaluate(VOLUME, POINTS, 0), ValueError, ["degree", "1, 2 or 3", "got 0"]),
    "degree 4": (lambda: evaluate(VOLUME, POINTS, 4), ValueError, ["degree", "got 4"]),
    "2-D volume": (lambda: evaluate(VOLUME[0], POINTS, 1),
                   ValueError, ["volume", "(n, n, n)", "(nz, ny, nx)", "got (5, 6)"]),
    "empty volume": (lambda: evaluate(np.zeros((0, 2, 2)), POINTS, 1),
                     ValueError, ["volume", "at least one", "(0, 2, 2)"]),
    "integer volume": (lambda: evaluate(VOLUME.astype(np.uint8), POINTS, 1),
                       TypeError, ["volume", "float32 or float64", "uint8"]),
    "complex volume": (lambda: evaluate(VOLUME.astype(np.complex128), POINTS, 1), TypeError, ["volume", "complex128"]),
    "float16 points": (lambda: evaluate(VOLUME, POINTS.astype(np.float16), 1), TypeError, ["points", "float16"]),
    "points (n, 2)": (lambda: evaluate(VOLUME, POINTS[:, :2], 1), ValueError, ["points", "(n, 3)", "got (3, 2)"]),
    "points 1-D": (lambda: evaluate(VOLUME, POINTS[0], 1), ValueError, ["points", "(n, 3)", "got (3,)"]),
    "NaN point": (lambda: evaluate(VOLUME, np.array([[1.0, np.nan, 1.0]]), 1),
                  ValueError, ["points", "finite", "points[0]", "nan"]),
    "point outside": (lambda: evaluate(VOLUME, np.array([[1.0, 1.0, 1.0], [5.5, 1.0, 1.0]]), 2),
                      ValueError, ["points", "[0, 5] x [0, 4] x [0, 3]", "points[1] = (5.5, 1, 1)"]),
    "negative point": (lambda: evaluate(VOLUME, np.array([[0.0, -1e-9, 0.0]]), 3),
                       ValueError, ["points[0]", "-1e-09"]),
    "list volume": (lambda: evaluate([[[1.0]]], POINTS, 1), TypeError, ["evaluate", "volume"]),
    "list points": (lambda: evaluate(VOLUME, [[1, 2, 3]], 3), TypeError, ["points", "numpy array", "got list"]),
    "float degree": (lambda: evaluate(VOLUME, POINTS, 3.0), TypeError, ["degree", "1, 2 or 3", "got 3.0"]),
    "no degree": (lambda: evaluate(VOLUME, POINTS, None), TypeError, ["degree", "got None"]),
    # compose
    "cells for another degree": (lambda: compose(CELLS3, U, U, 0.0, 2),
                                 ValueError, ["cells", "(n, 3, 3, 3)", "degree 2", "got (2, 4, 4, 4)"]),
    "integer cells": (lambda: compose(CELLS3.astype(np.int64), U, U, 0.0, 3), TypeError, ["cells", "int64"]),
    "u0 rows": (lambda: compose(CELLS3, U[:1], U, 0.0, 3), ValueError, ["u0", "(2, 3)", "got (1, 3)"]),
    "u1 columns": (lambda: compose(CELLS3, U, np.zeros((2, 2)), 0.0, 3), ValueError, ["u1", "(2, 3)", "got (2, 2)"]),
    "infinite u1": (lambda: compose(CELLS3, U, np.array([[0.0, 0, 0], [0, np.inf, 0]]), 0.0, 3),
                    ValueError, ["u1", "finite", "u1[1]", "inf"]),
    "NaN iso": (lambda: compose(CELLS3, U, U, np.nan, 3), ValueError, ["iso", "finite", "nan"]),
    "unknown composition": (lambda: compose(CELLS3, U, U, 0.0, 3, "sb3"),
                            ValueError, ["composition", "'naive', 'pf', 'sb0', 'sb1', 'sb2'", "got 'sb3'"]),
    "integer dtype": (lambda: compose(CELLS3, U, U, 0.0, 3, dtype=np.int32),
                      TypeError, ["dtype", "float32 or float64", "int32"]),
    "nonsense dtype": (lambda: compose(CELLS3, U, U, 0.0, 3, dtype="float33"), TypeError, ["dtype", "'float33'"]),
    # first_root
    "coefficient count": (lambda: first_root(np.zeros((1, 5))),
                          ValueError, ["coeffs", "(n, 4), (n, 7) or (n, 10)", "got (1, 5)"]),
    "1-D coefficients": (lambda: first_root(COEFFS[0]), ValueError, ["coeffs", "got (4,)"]),
    "integer coefficients": (lambda: first_root(COEFFS.astype(np.int16)), TypeError, ["coeffs", "int16"]),
    "unknown root finder": (lambda: first_root(COEFFS, "newton"),
                            ValueError, ["rootfinder", "'lr81', 'mr07', 'rf', 'sturm'", "got 'newton'"]),
    "negative iterations": (lambda: first_root(COEFFS, iterations=-1), ValueError, ["iterations", "0..64", "got -1"]),
    "too many iterations": (lambda: first_root(COEFFS, iterations=65), ValueError, ["iterations", "got 65"]),
    "negative tolerance": (lambda: first_root(COEFFS, tolerance=-1e-3), ValueError, ["tolerance", ">= 0", "-0.001"]),
    "NaN tolerance": (lambda: first_root(COEFFS, tolerance=np.nan), ValueError, ["tolerance", "nan"]),
    "infinite tolerance": (lambda: first_root(COEFFS, tolerance=np.inf), ValueError, ["tolerance", "inf"]),
    # solve_cells: the same checks as compose and first_root
    "solve: unknown finder": (lambda: solve_cells(CELLS3, U, U, 0.0, 3, rootfinder="LR82"),
                              ValueError, ["rootfinder", "got 'LR82'"]),
    "solve: degree": (lambda: solve_cells(CELLS3, U, U, 0.0, 5), ValueError, ["degree", "got 5"]),
    "solve: cells shape": (lambda: solve_cells(CELLS3[:, :3], U, U, 0.0, 3), ValueError, ["cells", "got (2, 3, 4, 4)"]),
    "solve: NaN u0": (lambda: solve_cells(CELLS3, np.full((2, 3), np.nan), U, 0.0, 3), ValueError, ["u0[0]"]),
    "solve: iterations": (lambda: solve_cells(CELLS3, U, U, 0.0, 3, iterations=100),
                          ValueError, ["iterations", "got 100"]),
    # arguments nanobind cannot convert: named in one line, not as its list of signatures
    "list cells": (lambda: compose([[0.0]], U, U, 0.0, 3), TypeError, ["cells", "compose()", "numpy array", "got list"]),
    "object u1": (lambda: compose(CELLS3, U, U.astype(object), 0.0, 3),
                  TypeError, ["u1", "numpy array", "dtype object"]),
    "text iso": (lambda: compose(CELLS3, U, U, "0.5", 3), TypeError, ["iso", "a number", "got '0.5'"]),
    "composition None": (lambda: compose(CELLS3, U, U, 0.0, 3, None), TypeError, ["composition", "got None"]),
    "tuple coefficients": (lambda: first_root((1.0, -1.0)), TypeError, ["coeffs", "first_root()", "got tuple"]),
    "float iterations": (lambda: first_root(COEFFS, iterations=2.5), TypeError, ["iterations", "integer", "2.5"]),
    "finder number": (lambda: first_root(COEFFS, 3), TypeError, ["rootfinder", "'lr81'", "got 3"]),
    "text tolerance": (lambda: first_root(COEFFS, tolerance="1e-3"), TypeError, ["tolerance", "got '1e-3'"]),
    "solve: float degree": (lambda: solve_cells(CELLS3, U, U, 0.0, 3.0),
                            TypeError, ["degree", "solve_cells()", "got 3.0"]),
    "solve: list u0": (lambda: solve_cells(CELLS3, [0.5, 0.5, 0.5], U, 0.0, 3), TypeError, ["u0", "got list"]),
    # the argument at fault, not one before it that the core takes (a buffer, a DLPack array)
    "memoryview cells, text iso": (lambda: compose(memoryview(CELLS3), U, U, "x", 3), TypeError, ["iso", "got 'x'"]),
    "big-endian cells": (lambda: compose(CELLS3.astype(">f8"), U, U, 0.0, 3),
                         TypeError, ["cells", "dtype >f8", "byte order"]),
    "huge iterations": (lambda: first_root(COEFFS, iterations=2**40), TypeError, ["iterations", "32-bit"]),
    "huge iso": (lambda: compose(CELLS3, U, U, 10**400, 3), TypeError, ["iso", "beyond a double"]),
    "dtype None": (lambda: compose(CELLS3, U, U, 0.0, 3, dtype=None), TypeError, ["dtype", "float32 or float64",
                                                                                  "got None"]),
    "bool degree": (lambda: compose(CELLS3, U, U, 0.0, True), TypeError, ["degree", "1, 2 or 3", "got True"]),
    "bool iterations": (lambda: first_root(COEFFS, iterations=False), TypeError, ["iterations", "got False"]),
}


@pytest.mark.parametrize("name", list(CASES))
def test01_bad_input_is_named(name: str) -> None:
    check_named_error(name, CASES[name])


_CONVERSIONS = ["list volume", "list points", "float degree", "no degree", "list cells", "object u1", "text iso",
                "composition None", "tuple coefficients", "float iterations", "finder number", "text tolerance",
                "solve: float degree", "solve: list u0", "memoryview cells, text iso", "big-endian cells",
                "huge iterations", "huge iso", "dtype None", "bool degree", "bool iterations"]


@pytest.mark.parametrize("name", _CONVERSIONS)
def test01b_conversion_errors_are_one_line(name: str) -> None:
    # Not nanobind's list of supported signatures: one line naming the argument.
    check_named_error(name, CASES[name], one_line=True)


def test02_errors_leave_the_module_usable() -> None:
    with pytest.raises(ValueError):
        compose(CELLS3, U, U, 0.0, 3, "bogus")
    assert compose(CELLS3, U, U, 0.0, 3).shape == (2, 10)


def test03_read_only_inputs_are_accepted() -> None:
    """Inputs are only read: read-only arrays (np.frombuffer, broadcast views) are fine."""
    volume = np.frombuffer(np.arange(120, dtype=np.float64).tobytes()).reshape(4, 5, 6)
    points = np.broadcast_to(np.array([1.0, 2.0, 3.0]), (5, 3))
    assert not volume.flags.writeable and not points.flags.writeable
    values, _ = evaluate(volume, points, 1)
    np.testing.assert_array_equal(values, np.full(5, volume[3, 2, 1]))
