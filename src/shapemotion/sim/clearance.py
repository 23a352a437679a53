"""The clearance: the smallest signed distance of a mover to anything else, over all s.

A branch and bound on the same lower bound as detection. Its own points are a
sparse grid, the exact distances detection already found, and the subdivisions
of every step whose lower bound ``(v(a) + v(b) − δ)/2`` is below the best value
``U`` minus the tolerance. A point where only a bound ``v >= R`` is known (it
hit nothing within R) is queried again with a larger radius instead. The best
value ends in the mover's :attr:`Probe.best <shapemotion.sim.points.Probe>`,
which every evaluation updates.
"""

from __future__ import annotations

import math

import numpy as np

from shapemotion.sim.bound import MIN_STEP, subdivide
from shapemotion.sim.refine import MoverSearch

__all__ = ["search_clearance"]

#: Parameters of the coarse grid that starts the search (besides the seeds).
_GRID = 17


def _value(found, R: float) -> tuple[float, bool]:
    """(distance, exact): the nearest hit, or only the lower bound R."""
    if found:
        return min(rec[0] for rec in found.values()), True
    return R, False


def _seeds(ms: MoverSearch) -> tuple[np.ndarray, np.ndarray]:
    """Parameters and exact distances already known from detection."""
    pts = ms.points
    n = pts.count
    known = np.isfinite(pts.nearest[:n])
    seed_s = pts.s[:n][known]
    seed_v = np.minimum(pts.nearest[:n], pts.radius[:n])[known]
    if ms.probe.seeds:  # the contact search's exact distances (deepest points)
        es, ev = np.array(ms.probe.seeds, dtype=np.float64).T
        seed_s = np.concatenate([seed_s, es])
        seed_v = np.concatenate([seed_v, ev])
        seed_s, first = np.unique(seed_s, return_index=True)
        seed_v = seed_v[first]
    return seed_s, seed_v


def _first_sighting(ms: MoverSearch) -> float | None:
    """Nothing seen yet: grow one query at s = 0.5 until it finds something."""
    probe = ms.probe
    R = 0.25 * ms.detector.r_max[ms.index]
    while ms.detector.r_cap >= R:
        found = probe.evaluate([0.5], [R])[0]
        probe.note(found, 0.5)
        if found:
            return _value(found, R)[0]
        R *= 2.0
    return None  # pragma: no cover - nothing anywhere


def _scale(U: float, r_max: float) -> float:
    """Radius margin beyond U: a quarter to twice the body's reach."""
    return min(max(U, 0.25 * r_max), 2.0 * r_max)


def search_clearance(ms: MoverSearch) -> None:
    """Branch and bound on the smallest distance to anything else, to the tolerance."""
    if not ms.has_others:
        return
    r_max = ms.detector.r_max[ms.index]
    seed_s, seed_v = _seeds(ms)
    U = float(seed_v.min()) if seed_v.size else math.inf
    if not math.isfinite(U):
        first = _first_sighting(ms)
        if first is None:  # pragma: no cover - nothing anywhere
            ms.has_others = False
            return
        U = first
        seed_s = np.append(seed_s, 0.5)
        seed_v = np.append(seed_v, U)
    grid = np.setdiff1d(np.linspace(0.0, 1.0, _GRID), seed_s)
    R0 = max(U, 0.0) + _scale(U, r_max)
    values = []
    for sv, f in zip(grid.tolist(), ms.probe.evaluate(grid, [R0] * len(grid)), strict=True):
        ms.probe.note(f, sv)
        values.append(_value(f, R0))
    s = np.concatenate([seed_s, grid])
    v = np.concatenate([seed_v, np.array([x for x, _ in values], dtype=np.float64)])
    exact = np.concatenate(
        [np.ones(seed_s.size, dtype=bool), np.array([e for _, e in values], dtype=bool)]
    )
    o = np.argsort(s, kind="stable")
    s, v, exact = s[o], v[o], exact[o]
    bounds = ms.bound_to_any(s[:-1], s[1:])
    while True:
        step = _tighten(ms, s, v, exact, bounds)
        if step is None:
            return
        s, v, exact, bounds = step


def _tighten(ms: MoverSearch, s, v, exact, bounds):
    """One round: query again or subdivide every failing step; None when all pass.

    ``v`` and ``exact`` are updated in place for points queried again; the
    returned arrays include the new points.
    """
    probe = ms.probe
    tol = ms.tolerance
    U = float(v[exact].min())
    scale = _scale(U, ms.detector.r_max[ms.index])
    lower = 0.5 * (v[:-1] + v[1:] - bounds)
    fail = (lower < U - tol) & (np.diff(s) > MIN_STEP)
    if not fail.any():
        return None
    # A failing step whose end only knows a weak bound: query that end again
    weak = U - tol + 0.5 * bounds
    again_a = fail & ~exact[:-1] & (v[:-1] < weak)
    again_b = fail & ~exact[1:] & (v[1:] < weak)
    adjacent = np.zeros(len(s))
    adjacent[:-1] = bounds
    adjacent[1:] = np.maximum(adjacent[1:], bounds)
    again = np.zeros(len(s), dtype=bool)
    again[:-1] |= again_a
    again[1:] |= again_b
    cut = np.flatnonzero(fail & ~again_a & ~again_b)
    # Split a failing step in m: as many as a flat minimum near U needs
    # (sub-steps of 2·(min(v) − U + tol)), 2 to 16 of them. Bisection alone
    # would pay for every inner node of the tree on a flat stretch.
    near = np.maximum(np.minimum(v[cut], v[cut + 1]) - U, 0.0) + tol
    parts = np.clip(np.ceil(bounds[cut] / (2.0 * near)), 2, 16).astype(np.intp)
    # radii beyond U + δ: a miss then proves the step on its own
    requery = np.flatnonzero(again)
    R_again = np.maximum(max(U, 0.0) + np.maximum(scale, 2.0 * adjacent[requery]), 2.0 * v[requery])
    counts = np.ones(len(s) - 1, dtype=np.intp)
    counts[cut] = parts
    s_new, inner, split = subdivide(s, counts)
    owner = np.repeat(np.arange(len(s) - 1), counts)[inner]
    R_new = max(U, 0.0) + np.maximum(scale, bounds[owner] / counts[owner])
    found = probe.evaluate(
        np.concatenate([s[requery], s_new[inner]]), np.concatenate([R_again, R_new])
    )
    for k, (idx, Rk) in enumerate(zip(requery.tolist(), R_again.tolist(), strict=True)):
        probe.note(found[k], float(s[idx]), keep=False)
        v[idx], exact[idx] = _value(found[k], Rk)
    if not inner.size:
        return s, v, exact, bounds
    v_new = np.append(np.repeat(v[:-1], counts), v[-1])
    exact_new = np.append(np.repeat(exact[:-1], counts), exact[-1])
    for q, (k, Rk) in enumerate(zip(inner.tolist(), R_new.tolist(), strict=True)):
        f = found[requery.size + q]
        probe.note(f, float(s_new[k]), keep=False)
        v_new[k], exact_new[k] = _value(f, Rk)
    bounds_new = np.repeat(bounds, counts)
    lo = np.flatnonzero(split)
    bounds_new[lo] = ms.bound_to_any(s_new[lo], s_new[lo + 1])
    return s_new, v_new, exact_new, bounds_new
