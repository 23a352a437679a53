"""The field toolkit of the scenario loader: typed reads of one value at one scoped path.

Each function takes a raw value (what ``tomllib`` gives) and the field's path in the
file (``movers[0].body.size[1]``), and returns the checked value or raises
:class:`Bad` with that path and a message that quotes the value. The loader turns a
``Bad`` into a :class:`~shapemotion.errors.ScenarioError` naming the file.

Limits are read from :data:`shapemotion.model.LIMITS` at call time.
"""

from __future__ import annotations

import datetime as _dt
import difflib
import math
import re
import unicodedata

from shapemotion.model import LIMITS

__all__ = [
    "BARE_KEY_RE",
    "VARY_POSE_RE",
    "Bad",
    "angle",
    "array",
    "as_table",
    "check_finite",
    "check_keys",
    "choice",
    "got",
    "integer",
    "name_text",
    "nonneg",
    "num",
    "num_range",
    "point",
    "positive",
    "quoted",
    "scoped",
    "string",
    "suggest",
]

VARY_POSE_RE = re.compile(r"poses\[(0|[1-9][0-9]{0,5})\]")
BARE_KEY_RE = re.compile(r"[A-Za-z0-9_-]+")


class Bad(Exception):
    """Internal: a problem at one field; becomes a ScenarioError with the file."""

    def __init__(self, field: str | None, message: str):
        super().__init__(field, message)
        self.field = field
        self.message = message


def scoped(path: str, key: str) -> str:
    if not BARE_KEY_RE.fullmatch(key) and not VARY_POSE_RE.fullmatch(key):
        key = quoted(key)
    return f"{path}.{key}" if path else key


def quoted(s: str) -> str:
    out = ['"']
    for ch in s:
        code = ord(ch)
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif ch in "\b\t\n\f\r":
            out.append({"\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}[ch])
        elif code < 0x20 or code == 0x7F:
            out.append(f"\\u{code:04x}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def got(value) -> str:
    """A short description of a value for messages: ``-1``, ``'abc' (a string)``."""
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, int | float):
        text = repr(value)
        return text if len(text) <= 40 else f"{text[:20]}…({len(text)} digits)"
    if isinstance(value, str):
        text = repr(value)
        return f"{text if len(text) <= 40 else text[:37] + '…'} (a string)"
    if isinstance(value, list | tuple):
        n = len(value)
        return f"an array of {n} item{'' if n == 1 else 's'}"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, _dt.datetime | _dt.date | _dt.time):
        return f"{value.isoformat()} (a date/time)"
    return f"a {type(value).__name__}"


def suggest(word: str, options) -> str:
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def as_table(value, path: str) -> dict:
    if not isinstance(value, dict):
        raise Bad(path or None, f"must be a table, got {got(value)}")
    for k in value:
        if not isinstance(k, str):
            raise Bad(path or None, f"keys must be strings, got {k!r}")
    return value


def check_keys(table: dict, path: str, allowed, required=(), what: str = "") -> None:
    for k in table:
        if k not in allowed:
            close = difflib.get_close_matches(k, list(allowed), n=1, cutoff=0.6)
            where = f" for {what}" if what else ""
            if close:
                msg = f"unknown key{where}; did you mean {close[0]!r}?"
            else:
                msg = f"unknown key{where}; allowed keys: {', '.join(allowed)}"
            raise Bad(scoped(path, k), msg)
    for k in required:
        if k not in table:
            raise Bad(scoped(path, k), "missing (required)")


def num(value, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise Bad(path, f"must be a number, got {got(value)}")
    if isinstance(value, float) and not math.isfinite(value):
        raise Bad(path, f"must be finite, got {value}")
    limit = LIMITS["abs_value"]
    if abs(value) > limit:
        raise Bad(path, f"must be at most {limit:g} in magnitude, got {got(value)}")
    return float(value)


def positive(value, path: str) -> float:
    x = num(value, path)
    if not x > 0:
        raise Bad(path, f"must be > 0, got {got(value)}")
    return x


def nonneg(value, path: str) -> float:
    x = num(value, path)
    if x < 0:
        raise Bad(path, f"must be >= 0, got {got(value)}")
    return x + 0.0  # -0.0 -> 0.0


def integer(value, path: str, lo: int, hi: int | None = None, limit: str = "") -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        hint = ""
        if isinstance(value, float) and math.isfinite(value) and value.is_integer():
            hint = "; write it without a decimal point"
        raise Bad(path, f"must be an integer, got {got(value)}{hint}")
    if value < lo:
        raise Bad(path, f"must be >= {lo}, got {got(value)}")
    if hi is not None and value > hi:
        what = f" ({limit})" if limit else ""
        raise Bad(path, f"must be at most {hi}{what}, got {got(value)}")
    return int(value)


def array(
    value, path: str, lo: int = 0, hi: int | None = None, *, item: str = "items", limit: str = ""
) -> list:
    if not isinstance(value, list | tuple):
        hint = ""
        if isinstance(value, dict) and path in ("movers", "obstacles", "props"):
            hint = f"; write each entry as a [[{path}]] table"
        raise Bad(path, f"must be an array, got {got(value)}{hint}")
    if len(value) < lo:
        raise Bad(path, f"need at least {lo} {item}, got {len(value)}")
    if hi is not None and len(value) > hi:
        what = f" ({limit})" if limit else ""
        raise Bad(path, f"at most {hi} {item} allowed{what}, got {len(value)}")
    return list(value)


def point(value, path: str) -> tuple[float, float]:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise Bad(path, f"must be [x, y] (2 numbers), got {got(value)}")
    return (num(value[0], f"{path}[0]"), num(value[1], f"{path}[1]"))


def num_range(
    value,
    path: str,
    *,
    lo_min: float | None = None,
    hi_max: float | None = None,
    open_lo: bool = False,
) -> tuple[float, float]:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise Bad(path, f"must be a range [lo, hi] (2 numbers), got {got(value)}")
    lo, hi = num(value[0], f"{path}[0]"), num(value[1], f"{path}[1]")
    if lo_min is not None and (lo <= lo_min if open_lo else lo < lo_min):
        rel = ">" if open_lo else ">="
        raise Bad(f"{path}[0]", f"must be {rel} {lo_min:g}, got {got(value[0])}")
    if hi_max is not None and hi > hi_max:
        raise Bad(f"{path}[1]", f"must be <= {hi_max:g}, got {got(value[1])}")
    if not lo < hi:
        raise Bad(path, f"need lo < hi, got [{got(value[0])}, {got(value[1])}]")
    return (lo, hi)


def string(value, path: str) -> str:
    if not isinstance(value, str):
        raise Bad(path, f"must be a string, got {got(value)}")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        raise Bad(path, "must be valid Unicode text (it contains a lone surrogate)") from None
    return value


def name_text(value, path: str) -> str:
    s = string(value, path)
    if not s.strip():
        raise Bad(path, f"must be a non-empty string, got {got(value)}")
    limit = LIMITS["name_chars"]
    if len(s) > limit:
        raise Bad(path, f"must be at most {limit} characters, got {len(s)}")
    if any(unicodedata.category(ch) in ("Cc", "Cf", "Zl", "Zp") for ch in s):
        raise Bad(path, f"must not contain control characters, got {s!r}")
    return s


def choice(value, path: str, allowed, what: str = "value") -> str:
    s = string(value, path)
    if s not in allowed:
        options = ", ".join(repr(a) for a in allowed)
        raise Bad(path, f"unknown {what} {s!r}; must be one of {options}{suggest(s, allowed)}")
    return s


def check_finite(value, path: str) -> None:
    """Report the first NaN or infinity anywhere, before anything else is read."""
    stack = [(path, value)]
    while stack:
        p, v = stack.pop()
        if isinstance(v, float) and not math.isfinite(v):
            raise Bad(p or None, f"must be finite, got {v}")
        if isinstance(v, dict):
            items = [
                (scoped(p, k) if isinstance(k, str) else f"{p}[{k!r}]", x) for k, x in v.items()
            ]
            stack.extend(reversed(items))
        elif isinstance(v, list | tuple):
            stack.extend(reversed([(f"{p}[{i}]", x) for i, x in enumerate(v)]))


def angle(value, path: str) -> float:
    """An angle written in degrees, within the angle limit, in radians."""
    x = num(value, path)
    limit = LIMITS["abs_angle_deg"]
    if abs(x) > limit:
        raise Bad(
            path,
            f"must be at most {limit:g} degrees in magnitude (the angle limit), got {got(value)}",
        )
    return math.radians(x)
