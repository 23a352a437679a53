"""Derived numbers as shapemotion prints them: to the 15 significant digits a double holds.

A value computed from the user's numbers carries rounding in its last bits (0.4 / 2 is
0.20000000000000004; -60° through radians is -59.99999999999999). Every printed file and
message (compare.csv/.json/.md, fit.json, best.toml's descriptions, error messages) shows
such values through :func:`known`, and values the user gave as they were given.
"""

from __future__ import annotations

__all__ = ["known"]


def known(x: float) -> float:
    """``x`` rounded to 15 significant digits, the digits a double carries exactly.

    >>> known(0.4 / 2), known(0.1 + 0.2), known(-59.99999999999999), known(1 / 3)
    (0.2, 0.3, -60.0, 0.333333333333333)
    """
    return float(f"{float(x):.15g}")
