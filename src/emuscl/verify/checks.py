"""Pass/fail checks, the report's sections and the formatting of their numbers.

A study turns each result into a :class:`Check` by :func:`check` (a measured value, a
relation and a bound, with the expectation in words) and collects them, with its
Markdown lines and figures, in a :class:`Section`.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Check:
    """One pass/fail verdict: ``measured`` against ``expectation``."""

    section: str
    name: str
    expectation: str
    measured: str
    passed: bool


_RELATIONS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}
_RELATION_TEXT = {"<": "<", "<=": "≤", ">": ">", ">=": "≥"}


def format_value(value, digits: int = 3) -> str:
    """A number for the report: ``%.{digits}g``, with None/NaN spelled out."""
    if value is None:
        return "none"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    try:
        value = float(value)
    except (TypeError, ValueError):
        return str(value)
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value:.{digits}g}"


def check(section: str, name: str, value, relation: str, bound, *, unit: str = "",
          digits: int = 3, expectation: str | None = None, measured: str | None = None) -> Check:
    """Judge ``value relation bound`` and return the :class:`Check`.

    ``relation`` is one of ``<``, ``<=``, ``>``, ``>=`` (``bound`` a number), ``within``
    (``bound = (target, tolerance)``: ``|value - target| <= tolerance``), ``between``
    (``bound = (lo, hi)``: ``lo <= value <= hi``) or ``is`` (``bound`` a bool: the value's
    truth must equal it). A value that is None, NaN or infinite fails every numeric
    relation. ``expectation`` / ``measured`` replace the generated texts.

    >>> check("demo", "order", 1.95, ">=", 1.8).passed
    True
    >>> check("demo", "deliberately failing", 2.0, "<=", 1.0).passed
    False
    """
    u = f" {unit}" if unit else ""
    if relation == "is":
        passed = bool(value) == bool(bound)
        text = f"{'yes' if bound else 'no'}"
        shown = format_value(bool(value))
    else:
        number = None
        try:
            number = float(value)
        except (TypeError, ValueError):
            pass
        finite = number is not None and math.isfinite(number)
        if relation in _RELATIONS:
            passed = finite and bool(_RELATIONS[relation](number, float(bound)))
            text = f"{_RELATION_TEXT[relation]} {format_value(bound, digits)}{u}"
        elif relation == "within":
            target, tol = bound
            passed = finite and abs(number - float(target)) <= float(tol)
            text = f"{format_value(target, max(digits, 6))} ± {format_value(tol, 2)}{u}"
        elif relation == "between":
            lo, hi = bound
            passed = finite and float(lo) <= number <= float(hi)
            text = f"in [{format_value(lo, digits)}, {format_value(hi, digits)}]{u}"
        else:
            raise ValueError(f"unknown relation {relation!r}")
        shown = f"{format_value(value, digits)}{u}"
    return Check(section, name, expectation if expectation is not None else text,
                 measured if measured is not None else shown, bool(passed))


def exit_code(checks) -> int:
    """0 when every check passed, 1 otherwise (also 1 for no checks at all)."""
    checks = list(checks)
    return 0 if checks and all(c.passed for c in checks) else 1


@dataclass
class Figure:
    """A figure of the report: a PNG inside the report directory and its caption."""

    file: str  # name inside the report directory
    caption: str


@dataclass
class Section:
    """One part of the report: its checks, Markdown body and figures."""

    key: str
    title: str
    checks: list = field(default_factory=list)
    body: list = field(default_factory=list)  # Markdown lines
    figures: list = field(default_factory=list)
    seconds: float = 0.0
    data: dict = field(default_factory=dict)

    def add(self, c: Check) -> Check:
        self.checks.append(c)
        return c


def markdown_table(header, rows) -> list[str]:
    """The Markdown lines of a table (``|`` inside a cell escaped)."""
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |" for row in rows]
    return out
