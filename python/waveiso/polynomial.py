"""Trivariate polynomials for ``waveiso.AlgebraicSurface``: a safe parser for formulas and a checker
for coefficient arrays, both producing the dense array ``c[i][j][k]`` of ``x^i y^j z^k``.

    parse_polynomial("x^2 + y^2 + z^2 - (x*y*z)^3 - x^2*y - 1")   # float64 array (4, 4, 4)
    coefficient_array([[[-1, 0, 1]]])                              # z^2 - 1, shape (1, 1, 3)

The parser never evaluates code: a tokenizer and a recursive-descent parser accept only numbers,
the variables x, y, z, the operators + - * / ^ ** (division by a number only), parentheses and
whole-number exponents, and build the coefficients by polynomial arithmetic. Implicit
multiplication is read as in the paper's formulas: ``16xyz``, ``4(x^2 + y^2)``, ``(x+1)(y-1)``;
``-x^2`` is ``-(x^2)``. The Unicode minus, ``·`` and ``×``, and superscript exponents (``x²``) are
accepted too. Grammar (``implicit`` is a product without an operator, before a variable or a
parenthesis):

    expression := term (('+' | '-') term)*
    term       := signed (('*' | '/' | implicit) signed)*
    signed     := ('+' | '-') signed | power
    power      := atom (('^' | '**') exponent | superscript)?
    atom       := number | 'x' | 'y' | 'z' | '(' expression ')'
    exponent   := integer | '(' integer ')'

Every error is a ``PolynomialSyntaxError`` (a ``ValueError``) whose one-line message names the
problem and its column, e.g. ``expected ')' to close the '(' at column 3, found end of expression
at column 9 in 'x*(y + 1'``. A degree above
``MAX_AXIS_DEGREE`` in any variable is refused as soon as a power or product would exceed it, so
no input can make the expansion large; parentheses nested deeper than ``MAX_NESTING`` (100)
levels are refused too, so no input can exhaust Python's recursion limit.
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np

from waveiso import _core

__all__ = ["MAX_AXIS_DEGREE", "MAX_NESTING", "PolynomialSyntaxError", "coefficient_array", "format_polynomial",
           "parse_polynomial"]

MAX_AXIS_DEGREE: int = _core.MAX_AXIS_DEGREE
_MAX_LENGTH = 10_000  # characters: far more than any formula, bounded so that parsing is too
# Parentheses recurse in the parser (about 5 Python frames a level); 100 levels stay far below
# Python's recursion limit wherever parse_polynomial is called from.
MAX_NESTING = 100
_VARIABLES = "xyz"
_SUPERSCRIPTS = {c: str(d) for d, c in enumerate("⁰¹²³⁴⁵⁶⁷⁸⁹")}
_NUMBER = re.compile(r"(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")

Monomial = tuple[int, int, int]
Poly = dict[Monomial, float]


class PolynomialSyntaxError(ValueError):
    """A formula that is not a polynomial in x, y, z that waveiso can render; ``column`` is where."""

    def __init__(self, problem: str, text: str, column: int) -> None:
        shown = text if len(text) <= 80 else text[:77] + "..."
        super().__init__(f"{problem} at column {column} in {shown!r}")
        self.problem, self.text, self.column = problem, text, column


# ---- tokens -------------------------------------------------------------------------------------

class _Token:
    __slots__ = ("column", "kind", "literal", "value")

    def __init__(self, kind: str, value: Any, column: int, literal: str = "") -> None:
        self.kind, self.value, self.column, self.literal = kind, value, column, literal  # column: 1-based


def _tokens(text: str) -> list[_Token]:
    out: list[_Token] = []
    i = 0
    while i < len(text):
        c = text[i]
        if c.isspace():
            i += 1
            continue
        column = i + 1
        number = _NUMBER.match(text, i)
        if number:
            out.append(_Token("number", float(number.group(0)), column, number.group(0)))
            i = number.end()
        elif c in _VARIABLES:
            out.append(_Token("var", _VARIABLES.index(c), column))
            i += 1
        elif text.startswith("**", i):
            out.append(_Token("^", None, column))
            i += 2
        elif c in "+-*/^()":
            out.append(_Token(c, None, column))
            i += 1
        elif c == "−":
            out.append(_Token("-", None, column))
            i += 1
        elif c in "·×":
            out.append(_Token("*", None, column))
            i += 1
        elif c in _SUPERSCRIPTS:
            j = i
            while j < len(text) and text[j] in _SUPERSCRIPTS:
                j += 1
            out.append(_Token("sup", int("".join(_SUPERSCRIPTS[d] for d in text[i:j])), column))
            i = j
        elif c.isalpha() or c == "_":
            j = i
            while j < len(text) and (text[j].isalnum() or text[j] == "_"):
                j += 1
            name = text[i:j]
            hint = ": they are lower case" if all(ch in _VARIABLES for ch in name.lower()) else ""
            raise PolynomialSyntaxError(f"unknown name {name!r} (the variables are x, y, z{hint})", text, column)
        else:
            raise PolynomialSyntaxError(f"unexpected character {c!r}", text, column)
    out.append(_Token("end", None, len(text) + 1))
    return out


# ---- polynomial arithmetic ----------------------------------------------------------------------

def _degrees(p: Poly) -> tuple[int, int, int]:
    return tuple(max((m[a] for m in p), default=0) for a in range(3))  # type: ignore[return-value]


def _add(p: Poly, q: Poly, sign: float = 1.0) -> Poly:
    r = dict(p)
    for m, c in q.items():
        r[m] = r.get(m, 0.0) + sign * c
    return r


def _mul(p: Poly, q: Poly) -> Poly:
    r: Poly = {}
    for (a, b, c), u in p.items():
        for (d, e, f), v in q.items():
            m = (a + d, b + e, c + f)
            r[m] = r.get(m, 0.0) + u * v
    return r


# ---- parser -------------------------------------------------------------------------------------

class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens = _tokens(text)
        self.at = 0
        self.depth = 0  # parentheses open around the current token

    def peek(self) -> _Token:
        return self.tokens[self.at]

    def take(self) -> _Token:
        token = self.tokens[self.at]
        self.at += 1
        return token

    def fail(self, problem: str, token: _Token | None = None) -> PolynomialSyntaxError:
        return PolynomialSyntaxError(problem, self.text, (token or self.peek()).column)

    def describe(self, token: _Token) -> str:
        if token.kind == "end":
            return "end of expression"
        if token.kind == "number":
            return f"number {token.value:g}"
        if token.kind == "var":
            return f"'{_VARIABLES[token.value]}'"
        if token.kind == "sup":
            return "superscript exponent"
        return f"'{token.kind}'"

    def check_degree(self, p: Poly, token: _Token) -> Poly:
        for axis, degree in zip(_VARIABLES, _degrees(p)):
            if degree > MAX_AXIS_DEGREE:
                raise self.fail(f"degree {degree} in {axis} exceeds the largest supported, {MAX_AXIS_DEGREE}", token)
        if any(not math.isfinite(c) for c in p.values()):
            raise self.fail("a coefficient overflows (not a finite number)", token)
        return p

    def expression(self) -> Poly:
        p = self.term()
        while self.peek().kind in "+-":
            sign = 1.0 if self.take().kind == "+" else -1.0
            p = _add(p, self.term(), sign)
        return p

    def term(self) -> Poly:
        start = self.peek()
        p = self.signed()
        while True:
            token = self.peek()
            if token.kind == "*":
                self.take()
                p = self.check_degree(_mul(p, self.signed()), start)
            elif token.kind == "/":
                self.take()
                divisor = self.signed()
                if set(divisor) - {(0, 0, 0)}:
                    raise self.fail("division by a polynomial (only by a number) is not a polynomial", token)
                value = divisor.get((0, 0, 0), 0.0)
                if value == 0.0:
                    raise self.fail("division by zero", token)
                p = self.check_degree({m: c / value for m, c in p.items()}, start)
            elif token.kind in ("var", "("):  # implicit multiplication: 2x, xy, 4(x+1), (x)(y)
                p = self.check_degree(_mul(p, self.power()), start)
            elif token.kind == "number":
                raise self.fail(f"missing operator before {self.describe(token)}")
            else:
                return p

    def signed(self) -> Poly:
        negative = False
        while self.peek().kind in "+-":  # a loop, not recursion: "--...-x" has no depth limit
            negative ^= self.take().kind == "-"
        p = self.power()
        return {m: -c for m, c in p.items()} if negative else p

    def open_parenthesis(self) -> _Token:
        token = self.take()
        self.depth += 1
        if self.depth > MAX_NESTING:
            raise self.fail(f"parentheses nested deeper than {MAX_NESTING} levels", token)
        return token

    def close_parenthesis(self, why: str) -> None:
        self.expect(")", why)
        self.depth -= 1

    def power(self) -> Poly:
        start = self.peek()
        base = self.atom()
        token = self.peek()
        if token.kind == "sup":
            exponent = self.take().value
        elif token.kind == "^":
            self.take()
            exponent = self.exponent()
        else:
            return base
        if self.peek().kind in ("^", "sup"):
            raise self.fail("chained exponents are ambiguous: add parentheses, e.g. (x^2)^3")
        return self.raise_to(base, exponent, start)

    def exponent(self) -> int:
        token = self.peek()
        if token.kind == "(":
            self.open_parenthesis()
            value = self.exponent()
            self.close_parenthesis("to close the exponent")
            return value
        if token.kind == "-":
            raise self.fail("negative exponents do not make a polynomial")
        if token.kind != "number":
            raise self.fail(f"expected a whole-number exponent, found {self.describe(token)}")
        self.take()
        if not token.literal.isdigit():
            raise self.fail(f"exponent {token.literal} is not a whole number", token)
        return int(token.literal)

    def raise_to(self, base: Poly, exponent: int, start: _Token) -> Poly:
        top = max(_degrees(base))
        if top > 0 and top * exponent > MAX_AXIS_DEGREE:
            axis = _VARIABLES[_degrees(base).index(top)]
            raise self.fail(f"degree {top * exponent} in {axis} exceeds the largest supported, {MAX_AXIS_DEGREE}",
                            start)
        if top == 0 and exponent > 1024:
            raise self.fail(f"exponent {exponent} of a constant is too large", start)
        result: Poly = {(0, 0, 0): 1.0}
        for _ in range(exponent):
            result = _mul(result, base)
        return self.check_degree(result, start)

    def atom(self) -> Poly:
        token = self.open_parenthesis() if self.peek().kind == "(" else self.take()
        if token.kind == "number":
            return {(0, 0, 0): token.value}
        if token.kind == "var":
            m = [0, 0, 0]
            m[token.value] = 1
            return {tuple(m): 1.0}  # type: ignore[dict-item]
        if token.kind == "(":
            if self.peek().kind == ")":
                raise self.fail("empty parentheses")
            p = self.expression()
            self.close_parenthesis(f"to close the '(' at column {token.column}")
            return p
        raise self.fail(f"expected a number, x, y, z or '(', found {self.describe(token)}", token)

    def expect(self, kind: str, why: str) -> None:
        token = self.peek()
        if token.kind != kind:
            raise self.fail(f"expected '{kind}' {why}, found {self.describe(token)}")
        self.take()


def _dense(p: Poly) -> np.ndarray:
    degrees = _degrees(p)
    c = np.zeros(tuple(d + 1 for d in degrees), dtype=np.float64)
    for m, v in p.items():
        c[m] += v
    return c


def parse_polynomial(text: str) -> np.ndarray:
    """The dense coefficient array c[i][j][k] (of x^i y^j z^k, float64) of a formula in x, y, z;
    PolynomialSyntaxError (a ValueError) for anything else."""
    if not isinstance(text, str):
        raise TypeError(f"polynomial: expected a formula string, got {type(text).__name__}")
    if len(text) > _MAX_LENGTH:
        raise PolynomialSyntaxError(f"formula longer than {_MAX_LENGTH} characters", text, _MAX_LENGTH + 1)
    if not text.strip():
        raise PolynomialSyntaxError("empty formula", text, 1)
    parser = _Parser(text)
    p = parser.expression()
    token = parser.peek()
    if token.kind != "end":
        problem = "unmatched ')'" if token.kind == ")" else f"unexpected {parser.describe(token)}"
        raise parser.fail(problem)
    return _dense(p)


def coefficient_array(value: Any) -> np.ndarray:
    """A coefficient array c[i][j][k] (of x^i y^j z^k) given directly: anything numpy reads as a
    3-D array of real numbers, 1..MAX_AXIS_DEGREE+1 entries per axis, every entry finite."""
    try:
        c = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"coefficients: expected a 3-D array of numbers c[i][j][k], got {value!r}") from None
    if c.ndim != 3:
        raise ValueError(f"coefficients: expected a 3-D array c[i][j][k] (x, y, z exponents), got shape {c.shape}")
    if any(n < 1 or n > MAX_AXIS_DEGREE + 1 for n in c.shape):
        raise ValueError(f"coefficients: expected 1..{MAX_AXIS_DEGREE + 1} entries per axis "
                         f"(degree 0..{MAX_AXIS_DEGREE}), got shape {c.shape}")
    bad = np.argwhere(~np.isfinite(c))
    if len(bad):
        i, j, k = (int(v) for v in bad[0])
        raise ValueError(f"coefficients: the coefficient of x^{i} y^{j} z^{k} is not finite ({c[i, j, k]})")
    return c


def format_polynomial(c: np.ndarray) -> str:
    """A formula for a coefficient array, highest total degree first, x before y before z:
    'x^2 + y^2 - 1'."""
    c = np.asarray(c, dtype=np.float64)
    terms = sorted(((int(i + j + k), (int(i), int(j), int(k))) for i, j, k in np.argwhere(c != 0)),
                   key=lambda t: (-t[0], tuple(-e for e in t[1])))
    out = ""
    for _, (i, j, k) in terms:
        a = float(c[i, j, k])
        names = "*".join(f"{v}^{e}" if e > 1 else v for v, e in zip(_VARIABLES, (i, j, k)) if e > 0)
        magnitude = f"{abs(a):g}"
        body = names if names and magnitude == "1" else (f"{magnitude}*{names}" if names else magnitude)
        out += (" - " if a < 0 else " + ") + body if out else ("-" if a < 0 else "") + body
    return out or "0"
