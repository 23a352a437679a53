"""Study rows as CSV and Markdown, and their ranking.

Rows are plain dicts with the :data:`COLUMNS` keys; the CSV writes floats with
``repr`` so they survive a round trip exactly (:func:`rows_to_csv`,
:func:`rows_from_csv`).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping

from shapemotion.errors import InputError

__all__ = [
    "COLUMNS",
    "NUMBERS",
    "RANK_RTOL",
    "rank_rows",
    "rows_from_csv",
    "rows_to_csv",
    "rows_to_markdown",
]

#: The columns of a row and of ``compare.csv``, in order.
COLUMNS = (
    "mover",
    "e",
    "weights",
    "frame",
    "collided",
    "first_contact_s",
    "contact_fraction",
    "max_depth",
    "min_clearance",
    "swept_area",
    "swept_overlap_area",
    "path_length",
    "object_norm_length",
    "error",
)
#: The measured columns: None in a failed row.
NUMBERS = COLUMNS[5:-1]
#: Relative tolerance under which two areas, lengths or fractions rank as equal:
#: far above the rounding of one computation (~1e-15), far below any real difference
#: between two motions.
RANK_RTOL = 1e-9

#: The ranking keys after the class: (column, direction, tolerance kind). "length"
#: keys are known to the collision tolerance (the depth refinement stops there).
_CLEAR_KEYS = (("swept_area", 1, "rel"), ("min_clearance", -1, "length"), ("path_length", 1, "rel"))
_HIT_KEYS = (("max_depth", 1, "length"), ("contact_fraction", 1, "rel"), ("swept_area", 1, "rel"))

RANKING = (
    "collision-free rows by swept area (ties: larger min clearance, then shorter path), "
    "then colliding rows by max depth (ties: smaller contact fraction, then smaller "
    "swept area), then failed rows; values within the tolerance rank as equal "
    "(lengths within the collision tolerance, other values within a relative 1e-9) "
    "and go to the next key; full ties keep their grid order"
)


def _csv_float(x) -> str:
    return "" if x is None else repr(float(x))


def rows_to_csv(rows: Iterable[dict]) -> str:
    """CSV with the :data:`COLUMNS` header; floats as ``repr`` (exact round trip).

    Weights are one field ``"1.0,0.25,1.0"``; ``collided`` is ``true``/``false``;
    a missing number is an empty field.
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        collided = r["collided"]
        w.writerow(
            [
                r["mover"],
                _csv_float(r["e"]),
                ",".join(_csv_float(x) for x in r["weights"]),
                r["frame"],
                "" if collided is None else ("true" if collided else "false"),
                *(_csv_float(r[c]) for c in NUMBERS),
                r["error"] or "",
            ]
        )
    return buf.getvalue()


def _parse_row(d: dict) -> dict:
    row = {
        "mover": d["mover"],
        "e": float(d["e"]),
        "weights": tuple(float(x) for x in d["weights"].split(",")),
        "frame": d["frame"],
    }
    if d["collided"] not in ("true", "false", ""):
        raise InputError(f"collided: expected true, false or nothing, got {d['collided']!r}")
    row["collided"] = None if d["collided"] == "" else d["collided"] == "true"
    for c in NUMBERS:
        row[c] = None if d[c] == "" else float(d[c])
    row["error"] = d["error"]
    return row


def rows_from_csv(text: str) -> list[dict]:
    """Rows back from :func:`rows_to_csv` text, equal to the rows written.

    Raises
    ------
    ValueError
        For another header or a field that does not parse (with its line).
    """
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if header is None or tuple(header) != COLUMNS:
        raise InputError(
            f"expected the header {','.join(COLUMNS)}, got "
            f"{','.join(header) if header else 'nothing'}"
        )
    rows = []
    for line, rec in enumerate(reader, start=2):
        if not rec:
            continue
        if len(rec) != len(COLUMNS):
            raise InputError(f"line {line}: expected {len(COLUMNS)} fields, got {len(rec)}")
        try:
            rows.append(_parse_row(dict(zip(COLUMNS, rec, strict=True))))
        except ValueError as exc:
            raise InputError(f"line {line}: {exc}") from None
    return rows


def failed(row: dict) -> bool:
    """A row that could not be run (an error, no numbers)."""
    return bool(row["error"]) or row["collided"] is None


def _value(row: dict, column: str, sign: int) -> float:
    x = row[column]
    return math.inf if x is None else sign * float(x)


def _tolerance(row: dict, kind: str, value: float, length_tol) -> float:
    if kind == "length":
        tol = (
            length_tol.get(row["mover"], 0.0)
            if isinstance(length_tol, Mapping)
            else float(length_tol)
        )
        return max(tol, RANK_RTOL * abs(value))
    return RANK_RTOL * abs(value)


def _rank(items: list, keys, length_tol) -> list:
    """Sort (grid index, row) pairs by ``keys[0]``; runs within tolerance go to ``keys[1:]``.

    A run starts at its smallest value and takes every following value within
    that value's tolerance (chained from the start, so a run never drifts).
    """
    if not keys or len(items) < 2:
        return sorted(items, key=lambda it: it[0])
    column, sign, kind = keys[0]
    ordered = sorted(items, key=lambda it: (_value(it[1], column, sign), it[0]))
    out, k = [], 0
    while k < len(ordered):
        start = _value(ordered[k][1], column, sign)
        tol = _tolerance(ordered[k][1], kind, start, length_tol) if math.isfinite(start) else 0.0
        j = k + 1
        while j < len(ordered) and (
            _value(ordered[j][1], column, sign) - start <= tol
            or _value(ordered[j][1], column, sign) == start
        ):
            j += 1
        out += _rank(ordered[k:j], keys[1:], length_tol)
        k = j
    return out


def rank_rows(rows: Iterable[dict], *, tolerance: float | Mapping[str, float] = 0.0) -> list[dict]:
    """Rows ranked best first (the ranking of ``compare.md`` and ``compare.json``).

    Collision-free rows by swept area (ascending; ties: larger min clearance,
    then shorter path length), then colliding rows by max depth (ascending;
    ties: smaller contact fraction, then smaller swept area), then failed rows.
    Two values within the tolerance rank as equal and the next key decides, so
    differences at the level of numerical noise never order rows; rows equal
    in every key keep their grid order.

    Parameters
    ----------
    rows : iterable of dict
    tolerance : float or mapping of mover name to float
        Absolute tolerance of the length keys (max depth, min clearance): the
        collision tolerance of each mover (``playback.tolerance`` times its size),
        to which depths are found. Other keys use a relative :data:`RANK_RTOL`.

    Examples
    --------
    >>> a = {"error": "", "collided": False, "swept_area": 2.0, "min_clearance": 0.1,
    ...      "path_length": 5.0, "mover": "m"}
    >>> b = {**a, "swept_area": 2.0 + 1e-12, "min_clearance": 0.3}
    >>> [r["min_clearance"] for r in rank_rows([a, b])]  # equal areas: clearance decides
    [0.3, 0.1]
    """
    rows = list(rows)
    groups: dict[int, list] = {0: [], 1: [], 2: []}
    for i, r in enumerate(rows):
        groups[2 if failed(r) else (1 if r["collided"] else 0)].append((i, r))
    ranked = (
        _rank(groups[0], _CLEAR_KEYS, tolerance)
        + _rank(groups[1], _HIT_KEYS, tolerance)
        + sorted(groups[2], key=lambda it: it[0])
    )
    return [r for _, r in ranked]


def _md(x, digits: int = 6) -> str:
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, str):
        return x.replace("|", "\\|")
    return f"{float(x):.{digits}g}"


def rows_to_markdown(rows: Iterable[dict], *, tolerance: float | Mapping[str, float] = 0.0) -> str:
    """A ranked Markdown table (see :func:`rank_rows`), then the failed rows' errors."""
    ranked = rank_rows(rows, tolerance=tolerance)
    lines = [
        "| rank | mover | e | weights | frame | collided | swept area | max depth | "
        "min clearance | first contact s | path length | object-norm length |",
        "|---:|---|---:|---|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    errors = []
    for k, r in enumerate(ranked, start=1):
        weights = ", ".join(_md(w, 4) for w in r["weights"])
        if failed(r):
            errors.append((k, r))
            collided = "failed"
        else:
            collided = _md(r["collided"])
        lines.append(
            f"| {k} | {_md(r['mover'])} | {_md(r['e'], 4)} | {weights} | {_md(r['frame'])} | "
            f"{collided} | {_md(r['swept_area'])} | {_md(r['max_depth'])} | "
            f"{_md(r['min_clearance'])} | {_md(r['first_contact_s'])} | "
            f"{_md(r['path_length'])} | {_md(r['object_norm_length'])} |"
        )
    if errors:
        lines += ["", "Failed rows:", ""]
        lines += [f"- rank {k}: {_md(r['error'] or 'failed')}" for k, r in errors]
    return "\n".join(lines) + "\n"
