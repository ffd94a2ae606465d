"""One-line TypeErrors where nanobind cannot convert an argument of a core function.

nanobind answers a wrong argument type with a multi-line list of the function's signatures. The
wrappers of ``waveiso.field`` and ``waveiso.algebra`` call the core through ``call`` instead,
which says which argument was refused, what it takes and what it got. The core's own checks (of
dtype, shape and values) already give one-line errors and pass through unchanged.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["call"]


# Each test returns None where nanobind takes the value, else what was found, for the message.

def _array(value: Any) -> str | None:
    """numpy arrays of numbers in native byte order; other objects with the buffer protocol or
    DLPack (whose dtype the core then checks)."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biufc":
            return f"an array of dtype {value.dtype}"
        if not value.dtype.isnative:
            return f"an array of dtype {value.dtype.str} (not in this machine's byte order: convert it with .astype)"
        return None
    if hasattr(value, "__dlpack__"):
        return None
    try:
        memoryview(value)
    except TypeError:
        return type(value).__name__
    return None


def _integer(value: Any) -> str | None:  # a C int
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return None if -2**31 <= int(value) < 2**31 else f"{int(value)} (beyond a 32-bit integer)"
    return repr(value)


def _number(value: Any) -> str | None:  # a C double
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        try:
            float(value)
        except OverflowError:
            return f"{value} (beyond a double)"
        return None
    return repr(value)


def _text(value: Any) -> str | None:
    return None if isinstance(value, str) else repr(value)


def _given(value: Any) -> str | None:
    return None if value is not None else "None"


# What each argument of the core functions takes: (test returning what was found if refused, or
# None, and the description of what is expected). The core's argument names are consistent.
_ARRAY = (_array, "a float32 or float64 numpy array")
_EXPECTED: dict[str, tuple[Callable[[Any], str | None], str]] = {
    "volume": _ARRAY, "points": _ARRAY, "cells": _ARRAY, "u0": _ARRAY, "u1": _ARRAY, "coeffs": _ARRAY,
    "degree": (_integer, "1, 2 or 3"),
    "iterations": (_integer, "an integer"),
    "iso": (_number, "a number"),
    "tolerance": (_number, "a number"),
    "composition": (_text, "a name such as 'sb2'"),
    "rootfinder": (_text, "a name such as 'lr81'"),
    "dtype": (_given, "float32 or float64"),
}


def _refused(function: str, arguments: dict[str, Any]) -> str:
    """The first argument that nanobind could not convert, named in one line."""
    for name, value in arguments.items():
        if name in _EXPECTED:
            test, expected = _EXPECTED[name]
            found = test(value)
            if found is not None:
                return f"{name}: expected {expected} for {function}(), got {found}"
    return f"{function}(): cannot convert the arguments (" + ", ".join(
        f"{name}: {type(value).__name__}" for name, value in arguments.items()) + ")"


def call(core_function: Callable[..., Any], **arguments: Any) -> Any:
    """core_function(**arguments), with nanobind's conversion errors as one-line TypeErrors, and
    True and False refused where an integer is due (nanobind would take them as 1 and 0)."""
    for name in ("degree", "iterations"):
        if isinstance(arguments.get(name), bool):
            raise TypeError(_refused(core_function.__name__, {name: arguments[name]}))
    try:
        return core_function(**arguments)
    except TypeError as e:
        if "incompatible function arguments" not in str(e):  # the core's own one-line errors
            raise
        raise TypeError(_refused(core_function.__name__, arguments)) from None
