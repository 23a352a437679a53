"""``shapemotion compare``: the grid run and written as compare.csv, .json, .md, .png."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path

from shapemotion import executors
from shapemotion._version import __version__
from shapemotion.errors import InputError
from shapemotion.model import Scenario
from shapemotion.study.formats import (
    COLUMNS,
    RANKING,
    failed,
    rank_rows,
    rows_from_csv,
    rows_to_csv,
    rows_to_markdown,
)
from shapemotion.study.grid import GridPoint, grid_points, point_movers
from shapemotion.study.run import StudyResult, run_study

__all__ = [
    "CSV_NAME",
    "JSON_NAME",
    "MD_NAME",
    "PNG_NAME",
    "compare",
    "compare_outputs",
    "fingerprint",
    "length_tolerances",
]

CSV_NAME, JSON_NAME, MD_NAME, PNG_NAME = "compare.csv", "compare.json", "compare.md", "compare.png"


def fingerprint(scenario: Scenario) -> str:
    """Identifies the scenario's content and the shapemotion version (for ``--resume``)."""
    text = f"{__version__}\n{scenario.replace(source=None)!r}"
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def length_tolerances(scenario: Scenario) -> dict[str, float]:
    """Per mover, the collision tolerance in length units (depths are found to it)."""
    from shapemotion.pipeline import prepare_mover

    tol = scenario.playback.tolerance
    return {m.name: tol * prepare_mover(m).body.size for m in scenario.movers}


def _json_row(r: dict) -> dict:
    return {**r, "weights": list(r["weights"])}


def _axes(points: Sequence[GridPoint]) -> dict:
    def uniq(values):
        out = []
        for v in values:
            if v is not None and v not in out:
                out.append(v)
        return out

    return {
        "mover": points[0].mover if points else None,
        "e": uniq(p.e for p in points),
        "weights": [list(w) for w in uniq(p.weights for p in points)],
        "frames": uniq(p.frame for p in points),
    }


def _json_text(scenario, result, points, expected, order) -> str:
    report = {
        "scenario": scenario.name,
        "source": scenario.source,
        "version": __version__,
        "fingerprint": fingerprint(scenario),
        "interrupted": bool(result.interrupted),
        "grid": _axes(points) if points is not None else None,
        "expected_rows": expected,
        "columns": list(COLUMNS),
        "rows": [_json_row(r) for r in result.rows],
        "ranking": order,
        "ranking_key": RANKING,
    }
    return json.dumps(report, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def _markdown(scenario, result, expected, tolerance) -> str:
    rows = result.rows
    ok = [r for r in rows if not failed(r)]
    clear = sum(1 for r in ok if not r["collided"])
    head = [f"# Comparison: {scenario.name}", ""]
    if scenario.description:
        head += [scenario.description, ""]
    head += [
        f"{len(rows)} rows: {clear} collision-free, {len(ok) - clear} colliding, "
        f"{len(rows) - len(ok)} failed. shapemotion {__version__}, source "
        f"`{scenario.source}`.",
        "",
    ]
    if result.interrupted:
        missing = f" ({expected - len(rows)} of {expected} rows missing)" if expected else ""
        head += [
            f"**Interrupted**: only the finished rows are listed{missing}; "
            "run again with `--resume` to complete them.",
            "",
        ]
    head += [f"Ranked: {RANKING}.", ""]
    return "\n".join(head) + "\n" + rows_to_markdown(rows, tolerance=tolerance)


def compare_outputs(
    scenario: Scenario,
    result: StudyResult,
    *,
    out,
    points: Sequence[GridPoint] | None = None,
    png: bool = True,
) -> dict[Path, str | bytes]:
    """``{path: data}`` for compare.csv, compare.json, compare.md and compare.png in ``out``.

    ``png=False`` leaves the plot out (it needs :mod:`shapemotion.render`).
    """
    out = Path(out)
    rows = list(result.rows)
    tolerance = length_tolerances(scenario)
    ranked = rank_rows(rows, tolerance=tolerance)
    ids = {id(r): i for i, r in enumerate(rows)}
    order = [ids[id(r)] for r in ranked]
    expected = None
    if points is not None:
        expected = sum(len(point_movers(scenario, p)) for p in points)
    outputs: dict[Path, str | bytes] = {
        out / CSV_NAME: rows_to_csv(rows),
        out / JSON_NAME: _json_text(scenario, result, points, expected, order),
        out / MD_NAME: _markdown(scenario, result, expected, tolerance),
    }
    if png:
        outputs[out / PNG_NAME] = _compare_png(scenario, result)
    return outputs


def _refuse_other_study(scenario: Scenario, json_path: Path, csv_path: Path, mover) -> None:
    try:
        old = json.loads(json_path.read_text(encoding="utf-8"))
        old_print = old.get("fingerprint")
        old_mover = (old.get("grid") or {}).get("mover")
    except (OSError, ValueError, AttributeError):
        return
    if old_print is not None and old_print != fingerprint(scenario):
        raise InputError(
            f"resume: {csv_path} was written for another version of this scenario "
            "(or of shapemotion); remove it or leave out --resume"
        )
    if len(scenario.movers) > 1 and old_print is not None and old_mover != mover:

        def said(m):
            return "every mover" if m is None else f"mover {m}"

        raise InputError(
            f"resume: {csv_path} was written varying {said(old_mover)}, this study "
            f"varies {said(mover)}; give the same --mover, or leave out --resume"
        )


def _resume_rows(scenario: Scenario, out: Path, mover: str | None) -> list[dict]:
    """Rows of an earlier compare in ``out`` that this one may reuse.

    Refused when compare.json says they were made for other scenario content
    (or shapemotion version), or, with several movers, varying another mover
    (the other movers' motions differ, so equal rows would not be equal runs).
    """
    csv_path, json_path = out / CSV_NAME, out / JSON_NAME
    if not csv_path.exists():
        return []
    if json_path.exists():
        _refuse_other_study(scenario, json_path, csv_path, mover)
    try:
        return rows_from_csv(csv_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"resume: cannot read {csv_path}: {exc}") from exc
    except ValueError as exc:
        raise InputError(f"resume: {csv_path}: {exc}") from exc


def compare(
    scenario: Scenario,
    *,
    out,
    e=None,
    weights=None,
    frames=None,
    mover: str | None = None,
    workers: int | None = None,
    dask=None,
    resume: bool = False,
    progress: bool | None = None,
    png: bool = True,
) -> StudyResult:
    """Build the grid, run it (resuming from ``out/compare.csv`` if asked) and write
    compare.csv, .json, .md and .png to ``out`` as one set.

    Ctrl-C or SIGTERM stops the work: the files are written with the finished
    rows (a later ``resume=True`` run computes only the missing ones) and the
    result's ``signal`` says which signal it was (exit ``128 + signal``). A
    signal while the files are written is held until they are. Arguments as in
    :func:`~shapemotion.study.grid_points` and :func:`~shapemotion.study.run_study`.

    Examples
    --------
    >>> res = compare(scenario, out="o", e=(0.1, 1.0), workers=1)  # doctest: +SKIP
    >>> len(res.rows), res.interrupted  # doctest: +SKIP
    (2, False)
    """
    from shapemotion._io import check_out_dir, write_outputs

    out = check_out_dir(out)
    points = grid_points(scenario, e=e, weights=weights, frames=frames, mover=mover)
    if dask is None:
        executors.check_workers(workers)
    varied = points[0].mover if points else mover
    done = _resume_rows(scenario, out, varied) if resume else []
    with executors.stop_signals() as guard:
        result = run_study(
            scenario, points, workers=workers, dask=dask, progress=progress, skip=done
        )
        with guard.deferred():
            write_outputs(compare_outputs(scenario, result, out=out, points=points, png=png))
    if result.signal is None and guard.signum is not None:
        result.signal = guard.signum  # arrived while writing: the set is complete
    return result


# ---------------------------------------------------------------- the figure (render's call)


def _compare_png(scenario: Scenario, result: StudyResult) -> bytes:
    from shapemotion import render

    def label(weights) -> str:  # the weight set as compare.png labels it
        return ",".join(f"{float(w):g}" for w in weights)

    points = [
        render.StudyPoint(
            r["mover"],
            float(r["e"]),
            label(r["weights"]),
            str(r["frame"]),
            r["collided"],
            r["min_clearance"],
            r["swept_area"],
        )
        for r in result.rows
    ]
    traces = [
        render.MotionTrace(
            p["mover"],
            float(p["e"]),
            label(p["weights"]),
            bool(p["collided"]),
            p["xy"],
            frame=str(p["frame"]),
        )
        for p in result.paths
    ]
    return render.compare_png(points, traces, scenario)
