"""Outward pieces of the chord motion: Jacobians, pieces per edge and step, rings.

See :mod:`shapemotion.measure.region` for the method.
"""

from __future__ import annotations

import numpy as np
import shapely


def _cross(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    return p[..., 0] * q[..., 1] - p[..., 1] * q[..., 0]


def _jacobians(W: np.ndarray) -> np.ndarray:
    """Corner values of J for every edge and step.

    Parameters
    ----------
    W : ndarray, shape (N, M, 2)
        World vertices (counter-clockwise body) at N >= 2 samples; edge j runs
        from vertex j (``a``) to vertex j+1 (``b``).

    Returns
    -------
    ndarray, shape (4, N-1, M)
        ``J`` at ``(t, u) = (0, 0), (0, 1), (1, 0), (1, 1)``; values at rounding
        level are set to 0.
    """
    a0, a1 = W[:-1], W[1:]
    Wb = np.roll(W, -1, axis=1)
    b0, b1 = Wb[:-1], Wb[1:]
    da, db = a1 - a0, b1 - b0
    e0, e1 = b0 - a0, b1 - a1
    J = np.stack([_cross(da, e0), _cross(db, e0), _cross(da, e1), _cross(db, e1)])
    # An edge sliding along itself sweeps nothing and must not become a sliver.
    # The differences da, db carry about eps·|coordinates| of noise each.
    elen = np.hypot(e0[..., 0], e0[..., 1])
    disp = np.hypot(da[..., 0], da[..., 1]) + np.hypot(db[..., 0], db[..., 1])
    coord = float(np.max(np.abs(W)))
    tau = elen * (1e-12 * disp + 64 * np.finfo(float).eps * (coord + elen))
    return np.where(np.abs(J) <= tau, 0.0, J)


def _nonneg(f0: np.ndarray, f1: np.ndarray):
    """Where ``f0 + x·(f1 − f0) >= 0`` on ``[0, 1]``: ``(lo, hi, zero)``; empty if ``hi <= lo``."""
    with np.errstate(invalid="ignore", divide="ignore"):
        z = f0 / (f0 - f1)
    lo = np.where(f0 >= 0, 0.0, np.where(f1 >= 0, z, 1.0))
    hi = np.where(f1 >= 0, 1.0, np.where(f0 >= 0, z, 0.0))
    return lo, hi, z


def _pieces(W: np.ndarray, J: np.ndarray):
    """Boundaries of the outward pieces ``{J >= 0}``, edge by edge, step by step.

    Returns
    -------
    lower, upper : ndarray, shape (P, 4, 2)
        World points of each piece's lower chain (``t`` increasing) and upper
        chain (``t`` decreasing) in the ``(t, u)`` square; P pieces in
        edge-major order.
    lower_ok, upper_ok : ndarray of bool, shape (P, 4)
        Which chain points exist.
    link : ndarray of bool, shape (P-1,)
        Piece p continues into piece p+1 (same edge, next step, overlapping
        intervals of u on the shared edge position), so they share a ring.
    step : ndarray of int, shape (P,)
        The step of each piece.
    """
    m = J.shape[2]
    jj, kk = np.nonzero((J.max(axis=0) > 0).T)  # edge-major order
    Jp = J[:, kk, jj]
    jb = (jj + 1) % m
    a0, a1, b0, b1 = W[kk, jj], W[kk + 1, jj], W[kk, jb], W[kk + 1, jb]
    p = len(jj)
    lower = np.zeros((p, 4, 2))
    upper = np.zeros((p, 4, 2))
    lower_ok = np.zeros((p, 4), dtype=bool)
    upper_ok = np.zeros((p, 4), dtype=bool)
    # The interval of u swept on the sides t = 0 and t = 1 (empty: lo > hi).
    lo0, hi0 = np.zeros(p), np.ones(p)
    lo1, hi1 = np.zeros(p), np.ones(p)

    # Whole quads (the common case): corners only.
    full = np.all(Jp >= 0, axis=0)
    lower[full, 0], lower[full, 1] = a0[full], a1[full]
    upper[full, 0], upper[full, 1] = b1[full], b0[full]
    lower_ok[full, :2] = upper_ok[full, :2] = True

    # A bow-tie: J changes sign along both t = 0 and t = 1, so the edge turns
    # about a point inside it. The exact outward piece is bounded by the
    # envelope of the moving edge, a parabola from P(0, u0) to P(1, u1) whose
    # tangent lines there, the edge's two positions, meet at the crossing
    # c = P(0, u1) = P(1, u0). Cutting the bow-tie at c (keeping the outward
    # triangle) makes the fold of consecutive steps the polygon of tangents
    # around the envelope, which is simple; the chord P(0, u0)-P(1, u1) would
    # zigzag across it (the chords of steps k and k+1 overlap) and break the
    # ring. The difference, the cap between parabola and c, is O(h³) per step
    # and lies inside the body at that moment.
    with np.errstate(invalid="ignore", divide="ignore"):
        J00, J01, J10, J11 = Jp
        bow = ~full & (J00 * J01 < 0) & (J10 * J11 < 0)
        u0 = np.where(bow, J00 / (J00 - J01), 0.0)  # fold on t = 0; c on t = 1
        u1 = np.where(bow, J10 / (J10 - J11), 0.0)  # fold on t = 1; c on t = 0
    c = (1 - u0)[:, None] * a1 + u0[:, None] * b1
    near_a = bow & (J00 > 0)  # outward towards a: the triangle a_k, a_k+1, c
    lower[near_a, 0], lower[near_a, 1] = a0[near_a], a1[near_a]
    upper[near_a, 0] = c[near_a]
    lower_ok[near_a, :2] = upper_ok[near_a, 0] = True
    hi0[near_a], hi1[near_a] = u1[near_a], u0[near_a]
    near_b = bow & (J00 < 0)  # outward towards b: the triangle c, b_k+1, b_k
    lower[near_b, 0] = c[near_b]
    upper[near_b, 0], upper[near_b, 1] = b1[near_b], b0[near_b]
    lower_ok[near_b, 0] = upper_ok[near_b, :2] = True
    lo0[near_b], lo1[near_b] = u1[near_b], u0[near_b]

    cut = ~full & ~bow
    if cut.any():
        out = _cut_pieces(Jp[:, cut], a0[cut], a1[cut], b0[cut], b1[cut])
        lower[cut], upper[cut], lower_ok[cut], upper_ok[cut] = out[:4]
        lo0[cut], hi0[cut], lo1[cut], hi1[cut] = out[4:]

    same = (jj[1:] == jj[:-1]) & (kk[1:] == kk[:-1] + 1)
    overlap = np.minimum(hi1[:-1], hi0[1:]) - np.maximum(lo1[:-1], lo0[1:])
    return lower, upper, lower_ok, upper_ok, same & (overlap > 1e-9), kk


def _cut_pieces(Jc, a0, a1, b0, b1):
    """Chains of the pieces whose fold leaves through a vertex path (see :func:`_pieces`).

    Returns the rows of ``lower, upper, lower_ok, upper_ok`` for these pieces and
    the swept intervals ``lo0, hi0, lo1, hi1`` of u on the sides t = 0 and t = 1.
    """
    # The fold leaves through a vertex path (or the piece is a corner):
    # clip the square by J >= 0 and take the fold as a chord.
    J00, J01, J10, J11 = Jc
    # Candidate t: the ends and where J changes sign along u = 0 and u = 1.
    # Between them the bounds of {u : J(t, u) >= 0} are linear in t.
    with np.errstate(invalid="ignore", divide="ignore"):
        tz0 = np.where(J00 * J10 < 0, J00 / (J00 - J10), np.nan)
        tz1 = np.where(J01 * J11 < 0, J01 / (J01 - J11), np.nan)
        zero, one = np.zeros_like(J00), np.ones_like(J00)
        t = np.stack([zero, tz0, tz1, one], axis=-1)
        # J along u = 0 and u = 1 at each candidate; exactly 0 at its own zero.
        j0 = np.stack([J00, zero, J00 + tz1 * (J10 - J00), J10], axis=-1)
        j1 = np.stack([J01, J01 + tz0 * (J11 - J01), zero, J11], axis=-1)
        ok = np.isfinite(t) & (np.maximum(j0, j1) >= 0)
        mid = np.clip(j0 / (j0 - j1), 0.0, 1.0)  # J = 0 on the segment t = const
    lo = np.where(j0 >= 0, 0.0, mid)
    hi = np.where(j1 >= 0, 1.0, mid)
    order = np.argsort(np.where(ok, t, 2.0), axis=-1, kind="stable")
    t, lo, hi, ok = (np.take_along_axis(x, order, -1) for x in (t, lo, hi, ok))
    t, lo, hi = (np.where(ok, x, 0.0) for x in (t, lo, hi))

    # The convex-combination form is exact at t, u in {0, 1}, so that
    # neighbouring pieces share their corners bit for bit.
    tt = t[..., None]
    A0, A1, B0, B1 = (x[:, None] for x in (a0, a1, b0, b1))

    def at(u):
        u = u[..., None]
        return (1 - tt) * ((1 - u) * A0 + u * B0) + tt * ((1 - u) * A1 + u * B1)

    first, last = ok & (t == 0.0), ok & (t == 1.0)
    return (
        at(lo),
        at(hi)[:, ::-1],
        ok,
        ok[:, ::-1],
        np.where(first, lo, np.inf).min(-1),
        np.where(first, hi, -np.inf).max(-1),
        np.where(last, lo, np.inf).min(-1),
        np.where(last, hi, -np.inf).max(-1),
    )


def _rings(lower, upper, lower_ok, upper_ok, start, count) -> np.ndarray:
    """Polygons of the chains of pieces ``start .. start+count-1`` (arrays (C,)).

    Each ring runs along the lower chains forward, then the upper chains
    backward. Entries are None where fewer than three distinct points remain.
    """
    n4 = 4 * count
    size = 2 * n4
    comp = np.repeat(np.arange(len(count)), size)
    r = np.arange(int(size.sum())) - np.repeat(np.cumsum(size) - size, size)
    c_n4 = n4[comp]
    in_lower = r < c_n4
    q = np.where(in_lower, r, r - c_n4)
    piece = np.where(in_lower, start[comp] + q // 4, start[comp] + count[comp] - 1 - q // 4)
    flat = 4 * piece + q % 4
    pts = np.where(in_lower[:, None], lower.reshape(-1, 2)[flat], upper.reshape(-1, 2)[flat])
    keep = np.where(in_lower, lower_ok.ravel()[flat], upper_ok.ravel()[flat])
    pts, comp = pts[keep], comp[keep]
    # Drop repeats (the corners neighbouring pieces share).
    rep = np.r_[False, np.all(pts[1:] == pts[:-1], axis=1) & (comp[1:] == comp[:-1])]
    pts, comp = pts[~rep], comp[~rep]
    good = np.bincount(comp, minlength=len(count)) >= 3
    out = np.full(len(count), None, dtype=object)
    if good.any():
        sel = good[comp]
        ids = (np.cumsum(good) - 1)[comp[sel]]
        out[good] = shapely.polygons(shapely.linearrings(pts[sel], indices=ids))
    return out
