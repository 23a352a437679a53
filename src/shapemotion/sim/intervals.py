"""Contact intervals of one mover: where each run of sampled contacts begins, ends and peaks.

After refinement, consecutive points in contact with the same target form a
run. Its ends are located by bisection in s (to :data:`S_TOL`) between the
run's outer points and their clear neighbours; its deepest point by a branch
and bound over the run, then a one-dimensional polish around the best point.
"""

from __future__ import annotations

import math

import numpy as np

from shapemotion._bounded_min import bounded_minimum
from shapemotion.sim.bound import MIN_STEP, subdivide
from shapemotion.sim.refine import MoverSearch

__all__ = ["GOLDEN_TOL", "S_TOL", "contact_runs"]

#: Contact boundaries are located to this width in s (well within 1e-6).
S_TOL = 2.5e-7
#: The deepest point of a contact is located to about this width in s.
GOLDEN_TOL = 1e-7


def contact_runs(ms: MoverSearch) -> list:
    """Runs of sampled contact per target: located, deepest point found.

    Returns
    -------
    list of tuple
        ``(other id, s_start, s_end, d, s_deepest, record)`` per run, with ``d``
        the (negative) signed distance at ``s_deepest`` and ``record`` the
        querier's ``(d, px, py, nx, ny)`` there.
    """
    det = ms.detector
    pts = ms.points
    n = pts.count
    order, rank = pts.sorted_order()
    point, other, dist = pts.hit_table()
    keep = ms.is_target(other) & (dist <= 0.0)
    point, other, dist = point[keep], other[keep], dist[keep]
    if point.size == 0:
        return []
    r = rank[point]
    srt = np.lexsort((r, other))
    r, other, dist = r[srt], other[srt], dist[srt]
    brk = np.flatnonzero((np.diff(other) != 0) | (np.diff(r) != 1)) + 1
    starts = np.concatenate([[0], brk])
    ends = np.concatenate([brk, [len(r)]]) - 1
    s_sorted = pts.s[:n][order]
    bounds_sorted = pts.step_bound[:, order[:-1]]
    out = []
    for a0, b0 in zip(starts.tolist(), ends.tolist(), strict=True):
        x_id = int(other[a0])
        r0, r1 = int(r[a0]), int(r[b0])
        tol = ms.tolerance if x_id < det.n_obs else min(ms.tolerance, det.tol[x_id - det.n_obs])
        s_lo = (
            float(s_sorted[r0])
            if r0 == 0
            else _boundary(ms, x_id, float(s_sorted[r0 - 1]), float(s_sorted[r0]), tol)
        )
        s_hi = (
            float(s_sorted[r1])
            if r1 == n - 1
            else _boundary(ms, x_id, float(s_sorted[r1 + 1]), float(s_sorted[r1]), tol)
        )
        run = [(float(s_sorted[t]), float(dist[a0 + t - r0])) for t in range(r0, r1 + 1)]
        steps = [ms.pair_bound(bounds_sorted[:, t], x_id) for t in range(r0, r1)]
        d, sd, rec = _deepest(ms, x_id, run, steps, s_lo, s_hi, tol)
        out.append((x_id, s_lo, s_hi, d, sd, rec))
    return out


def _distance_at(ms: MoverSearch, x_id: int, s: float, R: float):
    """(d or None, record) for one other at s; None means farther than R."""
    found = ms.probe.evaluate([s], [R])[0]
    ms.probe.note(found, s)
    rec = found.get(x_id) if found else None
    return (None, None) if rec is None else (rec[0], rec)


def _boundary(ms: MoverSearch, x_id: int, s_clear: float, s_in: float, tol: float) -> float:
    """Bisect between a clear and a contact parameter; return the contact side."""
    while abs(s_in - s_clear) > S_TOL:
        sm = 0.5 * (s_clear + s_in)
        d, _ = _distance_at(ms, x_id, sm, tol)
        if d is not None and d <= 0.0:
            s_in = sm
        else:
            s_clear = sm
    return s_in


def _pair_path_bound(ms: MoverSearch, x_id: int, lo: np.ndarray, hi: np.ndarray):
    """Motion bound of the pair (mover, x_id) over each step ``[lo, hi]``."""
    det = ms.detector
    i = ms.index
    bound = det.travel[i](lo, hi)
    if x_id >= det.n_obs:
        bound = bound + det.travel[x_id - det.n_obs](lo, hi)
    return bound


def _deepest(ms: MoverSearch, x_id, run, steps, s_lo, s_hi, tol):
    """Branch and bound on the sampled run, then a 1-D polish around the best point.

    ``run`` are ``(s, d)`` of the run's points, ``steps`` the pair's motion
    bounds between them. Returns ``(d, s, record)`` of the deepest evaluation.
    """
    R = max(tol, 1e-12)
    best = [math.inf, None, None]

    def depth(sv: float) -> float:
        d, rec = _distance_at(ms, x_id, sv, R)
        if d is None:
            return R  # farther than R: only a lower bound, never the deepest
        if d < best[0]:
            best[:] = [d, sv, rec]
        return d

    ss = np.array([p[0] for p in run], dtype=np.float64)
    dd = np.array([p[1] for p in run], dtype=np.float64)
    dl = np.array(steps, dtype=np.float64)
    # The run's points are contacts; refine where a deeper one could hide.
    while len(ss) > 1:
        top = float(dd.min())
        fail = (0.5 * (dd[:-1] + dd[1:] - dl) < top - tol) & (np.diff(ss) > MIN_STEP)
        if not fail.any():
            break
        counts = np.ones(len(dl), dtype=np.intp)
        near = np.maximum(np.minimum(dd[:-1], dd[1:])[fail] - top, 0.0) + tol
        counts[fail] = np.clip(np.ceil(dl[fail] / (2.0 * near)), 2, 16)
        s_new, inner, split = subdivide(ss, counts)
        d_new = np.append(np.repeat(dd[:-1], counts), dd[-1])
        found = ms.probe.evaluate(s_new[inner], [R] * inner.size)
        for k, fk in zip(inner.tolist(), found, strict=True):
            sv = float(s_new[k])
            ms.probe.note(fk, sv)
            rec = fk.get(x_id) if fk else None
            # farther than R: only a lower bound, never the deepest
            d_new[k] = R if rec is None else rec[0]
            if rec is not None and rec[0] < best[0]:
                best[:] = [rec[0], sv, rec]
        dl_new = np.repeat(dl, counts)
        lo = np.flatnonzero(split)
        dl_new[lo] = _pair_path_bound(ms, x_id, s_new[lo], s_new[lo + 1])
        ss, dd, dl = s_new, d_new, dl_new
    k = int(np.argmin(dd))
    depth(ss[k])  # its record (point, normal)
    a = max(ss[k - 1] if k > 0 else ss[k], s_lo)
    b = min(ss[k + 1] if k + 1 < len(ss) else ss[k], s_hi)
    _polish(depth, a, b)
    if best[1] is None:  # pragma: no cover - the run's own points are contacts
        best[:] = [dd[k], ss[k], None]
    return best[0], best[1], best[2]


def _polish(f, a: float, b: float) -> None:
    """Minimise f on [a, b] to about GOLDEN_TOL in s (f records its own best).

    A bounded Brent search (``_bounded_min``: golden sections with parabolic steps) needs
    fewer evaluations than plain golden sections for the smooth depth near its
    peak; each evaluation is a pymunk query, so that is what counts.
    """
    if b - a <= GOLDEN_TOL:
        return
    bounded_minimum(f, a, b, xatol=0.5 * GOLDEN_TOL)
