"""Checks of scalar arguments at the library's boundary, with messages that name them."""

from __future__ import annotations

import math

from shapemotion.errors import InputError

__all__ = ["number"]


def number(value, name: str, *, positive: bool = False, hi: float = math.inf) -> float:
    """``value`` as a finite float, or a ValueError naming ``name`` and the value.

    With ``positive`` it must be > 0; with ``hi`` also <= hi.
    """
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: must be a number, got {value!r}") from exc
    if not math.isfinite(x):
        need = "a finite number > 0" if positive else "finite"
        raise InputError(f"{name}: must be {need}, got {value!r}")
    if positive and not x > 0:
        raise InputError(f"{name}: must be a finite number > 0, got {value!r}")
    if x > hi:
        raise InputError(f"{name}: must be <= {hi:g}, got {value!r}")
    return x
