"""The grid of a study: which motions to run, and the identity of each row.

A grid is the cartesian product of e values, weight sets and frames, from the
arguments or the scenario's ``[study]`` table, applied to **one** mover: with
several movers the varied mover must be named (``mover=``/``--mover`` or
``[study].mover``), exactly as the ``[study]`` table and ``optimize`` require,
so a study never silently varies movers the user did not name. The other
movers keep their own motions (and still collide with the varied one).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from shapemotion._digits import known
from shapemotion.errors import InputError, LimitError
from shapemotion.model import FRAMES, LIMITS, Overrides, Scenario
from shapemotion.motion.casteljau import check_weights
from shapemotion.motion.interpolants import check_e

__all__ = ["GridPoint", "grid_points", "point_movers", "row_key"]


@dataclass(frozen=True)
class GridPoint:
    """One combination of a study: the overrides of one run.

    ``mover`` names the varied mover (the only row of the point); ``e``,
    ``weights`` or ``frame`` None keeps the mover's own value.
    """

    mover: str | None
    e: float | None
    weights: tuple[float, ...] | None
    frame: str | None

    def overrides(self) -> Overrides:
        return Overrides(e=self.e, weights=self.weights, frame=self.frame, mover=self.mover)


def _as_tuple(value):
    if value is None:
        return None
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, str | float | int):
        return (value,)
    out = tuple(value)
    return out or None


def _no_duplicates(values, what: str) -> None:
    seen = []
    for v in values:
        if v in seen:
            raise InputError(f"{what}: lists {list(v) if isinstance(v, tuple) else v!r} twice")
        seen.append(v)


def _axes_from(scenario: Scenario, e, weights, frames, mover):
    """Each axis and the name it came by: the argument, else the ``[study]`` table."""
    axes = {
        "e": (_as_tuple(e), "e"),
        "weights": (_as_tuple(weights), "weights"),
        "frames": (_as_tuple(frames), "frames"),
        "mover": (mover, "mover"),
    }
    ws = axes["weights"][0]
    if ws is not None and ws and not isinstance(ws[0], Sequence):
        axes["weights"] = ((ws,), "weights")  # one weight set given flat
    st = scenario.study
    if st is not None:
        for key, value in (("e", st.e), ("weights", st.weights), ("frames", st.frames)):
            if axes[key][0] is None and value:
                axes[key] = (tuple(value), f"study.{key}")
        if axes["mover"][0] is None and st.mover is not None:
            axes["mover"] = (st.mover, "study.mover")
    return axes


def _varied_mover(scenario: Scenario, mv: str | None, m_src: str):
    names = [m.name for m in scenario.movers]
    if mv is None:
        if len(names) > 1:
            raise InputError(
                f"mover: required: the scenario has several movers "
                f"({', '.join(names)}); name the one to vary (as [study].mover "
                "does)"
            )
        return scenario.movers[0]
    if mv not in names:
        raise InputError(f"{m_src}: no mover named {mv!r} (movers: {', '.join(names)})")
    return scenario.mover(mv)


def _check_weight_sets(ws, w_src: str, mover) -> tuple:
    if mover.motion == "through":  # as run, optimize and the [study] loader refuse it
        raise InputError(
            f'{w_src}: mover {mover.name!r} has motion "through", which has no weights '
            "(its poses are keyframes); vary e or frames instead"
        )
    rows = []
    for j, w in enumerate(ws):
        path = f"{w_src}[{j}]"
        if isinstance(w, str | bytes) or not isinstance(w, Sequence):
            raise InputError(f"{path}: must be a list of weights, got {w!r}")
        if len(w) != len(mover.poses):
            raise InputError(
                f"{path}: mover {mover.name!r} has {len(mover.poses)} control "
                f"poses, got {len(w)} weights"
            )
        rows.append(tuple(float(x) for x in check_weights(w, len(w), path)))
    out = tuple(rows)
    _no_duplicates(out, w_src)
    return out


def grid_points(
    scenario: Scenario, *, e=None, weights=None, frames=None, mover: str | None = None
) -> list[GridPoint]:
    """The cartesian product of the study's e values, weight sets and frames.

    Each argument left as None (or empty) comes from the scenario's ``[study]``
    table; given values win. An axis given nowhere keeps the mover's own value.
    Order: e outermost, then weights, then frames, as listed. At most
    ``model.LIMITS["study_points"]`` points, the limit of a ``[study]`` table too.

    Parameters
    ----------
    scenario : Scenario
    e : sequence of float, optional
        Shape ratios in (0, 1].
    weights : sequence of sequences of float, optional
        Weight sets, one weight per control pose of the varied mover.
    frames : sequence of str, optional
        ``"start"`` and/or ``"world"`` (a single string is one frame).
    mover : str, optional
        The mover to vary; None: ``[study] mover``, else the only mover. Required
        with several movers.

    Raises
    ------
    ValueError
        Naming the option (``--e``, ``--weights``, ``--frame``, ``--mover``,
        or ``study.*`` for values from the file): no grid at all, no mover named
        among several, an unknown mover, a value out of range, a value listed
        twice, a weight set whose length differs from the mover's number of
        control poses. :class:`~shapemotion.errors.LimitError` for too many points.

    Examples
    --------
    >>> pts = grid_points(scenario, e=(0.1, 1.0), frames=("start", "world"))  # doctest: +SKIP
    >>> [(p.e, p.frame) for p in pts]  # doctest: +SKIP
    [(0.1, 'start'), (0.1, 'world'), (1.0, 'start'), (1.0, 'world')]
    """
    axes = _axes_from(scenario, e, weights, frames, mover)
    (es, e_src), (ws, w_src), (fs, f_src) = axes["e"], axes["weights"], axes["frames"]
    if es is None and ws is None and fs is None:
        raise InputError(
            "nothing to compare: give e values, weight sets or frames (on the command line "
            f"--e, --weights, --frame), or a [study] table in the scenario "
            f"({scenario.source or scenario.name})"
        )
    varied = _varied_mover(scenario, *axes["mover"])
    if es is not None:
        es = tuple(check_e(v, f"{e_src}[{k}]") for k, v in enumerate(es))
        _no_duplicates(es, e_src)
    if ws is not None:
        ws = _check_weight_sets(ws, w_src, varied)
    if fs is not None:
        for k, f in enumerate(fs):
            if f not in FRAMES:
                raise InputError(f"{f_src}[{k}]: must be one of {', '.join(FRAMES)}, got {f!r}")
        _no_duplicates(fs, f_src)

    count = len(es or (None,)) * len(ws or (None,)) * len(fs or (None,))
    limit = LIMITS["study_points"]
    if count > limit:
        parts = ", ".join(
            f"{len(v)} {what} from {src if src.startswith('study.') else 'the arguments'}"
            for v, what, src in (
                (es, "e values", e_src),
                (ws, "weight sets", w_src),
                (fs, "frames", f_src),
            )
            if v
        )
        where = scenario.source or scenario.name
        raise LimitError(
            f"{e_src}: the grid of {where} has {count} points ({parts}), more than the "
            f"limit of {limit} points per study; give fewer values"
        )
    return [
        GridPoint(mover=varied.name, e=ev, weights=wv, frame=fv)
        for ev, wv, fv in itertools.product(es or (None,), ws or (None,), fs or (None,))
    ]


def point_movers(scenario: Scenario, point: GridPoint) -> list[str]:
    """Names of the movers that get a row for ``point``, in scenario order."""
    return [m.name for m in scenario.movers if point.mover in (None, m.name)]


def base_e(scenario: Scenario) -> dict[str, float]:
    """Each mover's e without overrides (its own, else its body's)."""
    from shapemotion.pipeline import prepare_mover

    return {
        m.name: float(prepare_mover(m).motion.e) if m.e is None else float(m.e)
        for m in scenario.movers
    }


def point_keys(scenario: Scenario, point: GridPoint, e_of) -> list[tuple]:
    """The (mover, e, weights, frame) identities of the rows of ``point``.

    ``e_of()`` gives :func:`base_e` (called only when the point keeps an own e).
    """
    keys = []
    for m in scenario.movers:
        if point.mover not in (None, m.name):
            continue
        e = point.e if point.e is not None else e_of()[m.name]
        w = point.weights if point.weights is not None else m.weights
        f = point.frame if point.frame is not None else m.frame
        # to 15 digits, as the rows hold them (run.row_from_result): 0.2, not 0.20000000000000004
        keys.append((m.name, known(e), tuple(known(x) for x in w), f))
    return keys


def row_key(row: dict) -> tuple:
    """A row's identity in its study: (mover, e, weights, frame)."""
    return (row["mover"], known(row["e"]), tuple(known(x) for x in row["weights"]), row["frame"])


class Lazy:
    """A value computed on first call (the bodies' e, needed only for some rows)."""

    def __init__(self, fn):
        self._fn, self._done, self._value = fn, False, None

    def __call__(self):
        if not self._done:
            self._value, self._done = self._fn(), True
        return self._value
