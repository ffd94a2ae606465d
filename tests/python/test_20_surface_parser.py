"""The formula parser of waveiso.AlgebraicSurface (waveiso.polynomial): coefficients of known
formulas, random formulas against Python's own arithmetic on the same text, errors that name the
problem and its column, and nothing ever executed."""

from __future__ import annotations

import numpy as np
import pytest

from waveiso import PolynomialSyntaxError, parse_polynomial
from waveiso.polynomial import MAX_AXIS_DEGREE, MAX_NESTING, coefficient_array, format_polynomial


def dense(terms: dict[tuple[int, int, int], float]) -> np.ndarray:
    shape = tuple(max(m[a] for m in terms) + 1 for a in range(3))
    c = np.zeros(shape)
    for m, v in terms.items():
        c[m] = v
    return c


def evaluate(c: np.ndarray, x: float, y: float, z: float) -> float:
    return float(sum(c[i, j, k] * x**i * y**j * z**k for i, j, k in np.argwhere(c != 0)))


FIGURE4 = {
    "x + y + z + x*y*z - 1": {(1, 0, 0): 1, (0, 1, 0): 1, (0, 0, 1): 1, (1, 1, 1): 1, (0, 0, 0): -1},
    "4(x^2 + y^2 + z^2) + 16xyz + (xyz)^2 - 1": {(2, 0, 0): 4, (0, 2, 0): 4, (0, 0, 2): 4, (1, 1, 1): 16,
                                                 (2, 2, 2): 1, (0, 0, 0): -1},
    "x^2 + y^2 + z^2 - (x*y*z)^3 - x^2*y - 1": {(2, 0, 0): 1, (0, 2, 0): 1, (0, 0, 2): 1, (3, 3, 3): -1,
                                                (2, 1, 0): -1, (0, 0, 0): -1},
}


@pytest.mark.parametrize("text", FIGURE4)
def test01_figure4_formulas(text: str) -> None:
    got = parse_polynomial(text)
    assert got.dtype == np.float64
    np.testing.assert_array_equal(got, dense(FIGURE4[text]))


@pytest.mark.parametrize("text, same_as", [
    ("16xyz", "16*x*y*z"),
    ("4(x+1)", "4*x + 4"),
    ("(x+1)(y-1)", "x*y - x + y - 1"),
    ("2x^2y", "2*x^2*y"),
    ("-x^2", "-(x^2)"),
    ("x**3", "x^3"),
    ("x²+y³·z−1", "x^2 + y^3*z - 1"),
    ("x × y", "x*y"),
    ("(x+1)^2", "x^2 + 2x + 1"),
    ("x/4 + 2^3 y", "0.25x + 8y"),
    ("x^(2)", "x^2"),
    ("1e-3x + .5", "0.001*x + 0.5"),
    ("--x", "x"),
    ("x*-y", "-x*y"),
    ("  x   y  ", "x*y"),
    ("x^0", "1"),
])
def test02_notations(text: str, same_as: str) -> None:
    np.testing.assert_allclose(parse_polynomial(text), parse_polynomial(same_as), rtol=0, atol=1e-15)


def random_formula(rng: np.random.Generator, depth: int) -> str:
    """A random formula that Python reads too (with ^ as **): sums, products, small powers."""
    if depth == 0 or rng.random() < 0.25:
        return str(rng.choice(["x", "y", "z", f"{rng.uniform(-3, 3):.3f}", str(int(rng.integers(1, 5)))]))
    kind = rng.integers(0, 4)
    a, b = random_formula(rng, depth - 1), random_formula(rng, depth - 1)
    if kind == 0:
        return f"({a} + {b})"
    if kind == 1:
        return f"({a} - {b})"
    if kind == 2:
        return f"({a}) * ({b})"
    return f"({a})^{int(rng.integers(0, 3))}"


def test03_random_formulas_match_python_arithmetic() -> None:
    rng = np.random.default_rng(20)
    checked = 0
    for trial in range(300):
        text = random_formula(rng, 4)
        try:
            c = parse_polynomial(text)
        except PolynomialSyntaxError as e:  # only a degree beyond the limit may stop it
            assert "exceeds the largest supported" in str(e), (trial, text, e)
            continue
        for x, y, z in rng.uniform(-1.2, 1.2, size=(5, 3)):
            # The test's independent reference: Python's arithmetic on the very same text.
            ref = eval(text.replace("^", "**"), {"__builtins__": {}}, {"x": x, "y": y, "z": z})  # noqa: S307
            assert evaluate(c, x, y, z) == pytest.approx(ref, rel=1e-9, abs=1e-9), (trial, text)
        checked += 1
    assert checked > 200


def test04_format_round_trip() -> None:
    rng = np.random.default_rng(4)
    for _ in range(100):
        c = np.where(rng.random((4, 3, 5)) < 0.3, np.round(rng.uniform(-5, 5, (4, 3, 5)), 3), 0.0)
        c[0, 0, 0] = 1.0
        back = parse_polynomial(format_polynomial(c))  # trailing all-zero planes are dropped
        np.testing.assert_allclose(back, c[tuple(slice(0, n) for n in back.shape)], rtol=1e-12)
        assert np.count_nonzero(back) == np.count_nonzero(c)


@pytest.mark.parametrize("text, fragment, column", [
    ("x +", "expected a number, x, y, z or '(', found end of expression", 4),
    ("x^-1", "negative exponents", 3),
    ("x^1.5", "exponent 1.5 is not a whole number", 3),
    ("x^y", "expected a whole-number exponent, found 'y'", 3),
    ("x*(y + 1", "expected ')' to close the '(' at column 3", 9),
    ("x)", "unmatched ')'", 2),
    ("a*x", "unknown name 'a' (the variables are x, y, z)", 1),
    ("X + 1", "unknown name 'X' (the variables are x, y, z: they are lower case)", 1),
    ("sin(x)", "unknown name 'sin'", 1),
    ("x^7", f"degree 7 in x exceeds the largest supported, {MAX_AXIS_DEGREE}", 1),
    ("y^4 * y^3", "degree 7 in y exceeds", 1),
    ("(x+y+z)^100000", "degree 100000 in x exceeds", 1),
    ("2^100000", "exponent 100000 of a constant is too large", 1),
    ("x^2^3", "chained exponents are ambiguous", 4),
    ("2 3", "missing operator before number 3", 3),
    ("x 2", "missing operator before number 2", 3),
    ("x/y", "division by a polynomial", 2),
    ("x/(1-1)", "division by zero", 2),
    ("", "empty formula", 1),
    ("   ", "empty formula", 1),
    ("x $ y", "unexpected character '$'", 3),
    ("()", "empty parentheses", 2),
    ("x.y", "unexpected character '.'", 2),
    ("10^400 * x", "a coefficient overflows", 1),
])
def test05_errors_name_the_problem_and_the_column(text: str, fragment: str, column: int) -> None:
    with pytest.raises(PolynomialSyntaxError) as info:
        parse_polynomial(text)
    message = str(info.value)
    assert fragment in message and "\n" not in message, message
    assert f"at column {column} in {text!r}" in message, message
    assert info.value.column == column and isinstance(info.value, ValueError)


@pytest.mark.parametrize("text, column", [
    ("(" * 101 + "x" + ")" * 101, 101),
    ("(" * 200 + "x" + ")" * 200 + " - y", 101),
    ("x^" + "(" * 101 + "2" + ")" * 101, 103),
])
def test05b_deep_nesting_is_a_syntax_error(text: str, column: int) -> None:
    # Never Python's RecursionError: the documented error, naming the depth and where it is exceeded.
    with pytest.raises(PolynomialSyntaxError) as info:
        parse_polynomial(text)
    message = str(info.value)
    assert f"parentheses nested deeper than 100 levels at column {column} in " in message, message
    assert "\n" not in message and info.value.column == column


def test05c_nesting_up_to_the_limit_and_long_sign_chains_parse() -> None:
    assert MAX_NESTING == 100
    np.testing.assert_array_equal(parse_polynomial("(" * 100 + "x" + ")" * 100 + " - y"), parse_polynomial("x - y"))
    np.testing.assert_array_equal(parse_polynomial("x^" + "(" * 100 + "2" + ")" * 100), parse_polynomial("x^2"))
    np.testing.assert_array_equal(parse_polynomial("-" * 1000 + "x - y"), parse_polynomial("x - y"))
    np.testing.assert_array_equal(parse_polynomial("-" * 999 + "x - y"), parse_polynomial("-x - y"))
    np.testing.assert_array_equal(parse_polynomial("+-+x*-(y)"), parse_polynomial("x*y"))


def test06_nothing_is_executed(tmp_path) -> None:
    canary = tmp_path / "canary"
    for text in (f"__import__('pathlib').Path('{canary}').touch()", "x.__class__", "[x for x in y]", "lambda: 0",
                 "exec('1')", "x; y"):
        with pytest.raises(PolynomialSyntaxError):
            parse_polynomial(text)
    assert not canary.exists()
    with pytest.raises(TypeError, match="expected a formula string"):
        parse_polynomial(b"x + 1")  # type: ignore[arg-type]


def test07_coefficient_arrays() -> None:
    c = coefficient_array([[[-1, 0, 1]]])
    assert c.dtype == np.float64 and c.shape == (1, 1, 3)
    for bad, error, fragment in [
        ([[1, 2]], ValueError, "expected a 3-D array"),
        (np.zeros((8, 1, 1)), ValueError, f"expected 1..{MAX_AXIS_DEGREE + 1} entries per axis"),
        (np.zeros((2, 0, 1)), ValueError, "entries per axis"),
        ([[[1.0, float("nan")]]], ValueError, "the coefficient of x^0 y^0 z^1 is not finite"),
        ([[["a"]]], TypeError, "expected a 3-D array of numbers"),
    ]:
        with pytest.raises(error, match=fragment.replace("^", r"\^").replace(".", r"\.")):
            coefficient_array(bad)
