"""Proven derivative bounds for every motion kind and frame, behind one dispatcher.

:class:`~shapemotion.motion.enclosure.CasteljauEnclosure` bounds a Bézier-like motion
in frames "start" and "world". :class:`MotionEnclosure` runs the same interval jets
(docs/math.md, "Guarantees between samples") through the other triangles of the
engine (:mod:`shapemotion.motion._engine`):

- ``kind="bspline"``: de Boor's triangle on one knot span, the blends at the local
  parameters ``α = (s − t_i)/(t_j − t_i)`` (affine in s, enclosed in intervals);
- ``kind="through"``: one cubic de Casteljau segment per keyframe pair in
  ``u = m·s − j`` (so ``d/ds = m·d/du``);
- ``frame="pair"`` for any kind: one running weight per pose, each blend in its
  first pose's principal frame (:func:`pair_blend`).

A step that meets several knot spans or segments is cut at the knots; the bound of the
step is the largest of its pieces' (the speed may jump at a knot, the path length is
still the integral of a speed below that bound). :func:`motion_enclosure` picks the
class from a kind, as :func:`~shapemotion.motion.dispatch.motion_poses` picks the
function.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shapemotion.errors import InputError
from shapemotion.motion.bspline import bspline, check_knots
from shapemotion.motion.casteljau import blend_frame, casteljau
from shapemotion.motion.dispatch import KINDS, motion_poses
from shapemotion.motion.enclosure import (
    CasteljauEnclosure,
    DerivativeBounds,
    HomPoses,
    Iv,
    Jet,
    _down,
    _steps,
    _up,
    blend,
    interpolants,
    magnitudes,
)
from shapemotion.motion.interpolants import check_e
from shapemotion.motion.poses import relative
from shapemotion.motion.through import catmull_rom_tangents, segment_controls, through

# the proven speed of steps, tight on wide ones: defined in motion.tight, offered here
# beside the enclosures it runs on
from shapemotion.motion.tight import curvature_bound, speed_bound, speed_pieces, tight_pieces

__all__ = [
    "MotionEnclosure",
    "PairPoses",
    "curvature_bound",
    "motion_enclosure",
    "pair_blend",
    "speed_bound",
    "speed_pieces",
    "tight_pieces",
]


@dataclass(frozen=True)
class PairPoses:
    """Poses of one level of the "pair" triangle as jets: position, angle, one weight."""

    x: Jet
    y: Jet
    t: Jet
    w: Jet

    def rows(self, lo, hi) -> PairPoses:
        k = slice(lo, hi)
        return PairPoses(self.x[k], self.y[k], self.t[k], self.w[k])


def pair_blend(p: PairPoses, alpha: Jet, e2: Iv, q: Iv) -> tuple[PairPoses, list[Iv]]:
    """One level of the "pair" rule (``_engine._pair``) in intervals.

    Returns the blended poses and the enclosures of the level's three running weights
    (``w_u``, ``w_v``, ``w``): where one holds zero the step must be split.
    """
    a, b = p.rows(0, -1), p.rows(1, None)
    t12 = b.t - a.t
    fx, fy = interpolants(alpha, t12, e2, q)
    co, si = a.t.cos(), a.t.sin()
    dx, dy = b.x - a.x, b.y - a.y
    du = co * dx + si * dy  # the pair's offset along U of pose a
    dv = co * dy - si * dx  # ... and along V
    dw = b.w - a.w
    wu, wv, wj = a.w + dw * fx, a.w + dw * fy, a.w + dw * alpha
    # w_b·f/(w_a + (w_b − w_a)·f) lies in [0, 1] for f in [0, 1] (f_x and α): a
    # convex-combination ratio; the meet only removes what interval dependency adds.
    gu = (b.w * fx * wu.recip()).meet(0.0, 1.0)
    gv = b.w * fy * wv.recip()
    ga = (b.w * alpha * wj.recip()).meet(0.0, 1.0)
    u, v = gu * du, gv * dv
    out = PairPoses(a.x + (co * u - si * v), a.y + (si * u + co * v), a.t + ga * t12, wj)
    return out, [wu.v, wv.v, wj.v]


def _const(v: Iv) -> Jet:
    return Jet(v)


def _shifted(col: np.ndarray) -> Iv:
    """Coordinates less the first row's, enclosed (a translation: speeds do not change)."""
    d = col - col[:1]
    return Iv(_down(d), _up(d))


class MotionEnclosure:
    """Interval version of one motion of any kind and frame (arguments of motion_poses).

    The motion bounded is the exact recursion on the control poses as the motion
    function expresses them in its blending frame (for "through", the inner control
    poses it computes), mapped back by an exact rigid motion; e, weights and knots
    are exactly the given floats.

    Examples
    --------
    >>> enc = MotionEnclosure("bspline", [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]],
    ...                       e=1.0, degree=1)
    >>> b = enc.bounds([0.0], [1.0])  # three unit moves in s-thirds: speed 3
    >>> bool(3.0 <= b.d1[0] < 3.0 + 1e-9)
    True
    """

    def __init__(
        self,
        kind: str,
        control,
        *,
        e,
        weights=None,
        frame: str = "start",
        degree: int = 3,
        knots=None,
        tangents=None,
    ):
        _check_arguments(kind, control, e, weights, frame, degree, knots, tangents)
        self.kind, self.frame, self.e = kind, frame, check_e(e)
        self.control = np.asarray(control, dtype=np.float64)
        self.tangents, self.knots_given = tangents, knots
        n = self.control.shape[0]
        self.p = degree if kind == "bspline" else 3 if kind == "through" else n - 1
        self.weights = np.ones(n) if weights is None else np.asarray(weights, float)
        ee = self.e * self.e
        self._e2 = Iv(_down(ee), _up(ee))
        self._q = Iv(_down(1.0 - self._e2.hi), _up(1.0 - self._e2.lo))
        if kind == "through":
            tan = (
                catmull_rom_tangents(self.control)
                if tangents is None
                else np.asarray(tangents, dtype=np.float64)
            )
            with np.errstate(all="ignore"):
                ctrl = segment_controls(self.control, tan, self.e, frame)  # (m, 4, 3)
            local = relative(ctrl[:, :1], ctrl) if frame == "start" else ctrl
            self._cols = [local[:, :, c].T for c in range(3)]  # (4, m) each
            self._w = np.ones((4, 1))
            self.m = ctrl.shape[0]
            self.breaks = np.arange(1, self.m) / self.m
        else:
            local, _ = blend_frame(self.control, frame)
            self._cols = [local[:, c] for c in range(3)]
            self._w = self.weights
            self.m = 1
            self.breaks = np.zeros(0)
        if kind == "bspline":
            self.t = check_knots(knots, n, degree)
            inner = self.t[degree + 1 : n]
            self.breaks = np.unique(inner)

    @property
    def degree(self) -> int:
        return self.p

    def poses_at(self, s) -> np.ndarray:
        """Poses of the motion bounded."""
        s = np.atleast_1d(s)
        if self.kind == "bezier":
            return casteljau(self.control, s, e=self.e, weights=self.weights, frame=self.frame)
        if self.kind == "bspline":
            return bspline(
                self.control,
                s,
                e=self.e,
                weights=self.weights,
                degree=self.p,
                knots=self.knots_given,
                frame=self.frame,
            )
        return through(self.control, s, e=self.e, frame=self.frame, tangents=self.tangents)

    # -- pieces: (step, context, parameter range); the parameter is s, or u for "through"
    def _pieces(self, a, b):
        if self.kind == "bezier":
            return np.arange(len(a)), np.zeros(len(a), dtype=np.intp), a, b
        if self.kind == "bspline":
            t, p, n = self.t, self.p, self.control.shape[0] - 1
            ka = np.clip(np.searchsorted(t, a, side="right") - 1, p, n)
            kb = np.clip(np.searchsorted(t, b, side="left") - 1, p, n)
            step, k = _expand(ka, np.maximum(kb, ka))
            keep = t[k] < t[k + 1]  # empty spans (repeated knots) hold no s
            step, k = step[keep], k[keep]
            return step, k, np.maximum(a[step], t[k]), np.minimum(b[step], t[k + 1])
        # through: every segment j whose [j, j+1] meets the enclosure of [m·a, m·b], so
        # that a rounded join j/m cannot leave a sliver of s to the wrong segment
        m = self.m
        ma, mb = _down(m * a), _up(m * b)
        j0 = np.clip(np.floor(ma), 0, m - 1).astype(np.intp)
        j1 = np.clip(np.ceil(mb) - 1, 0, m - 1).astype(np.intp)
        step, j = _expand(j0, np.maximum(j1, j0))
        lo = np.clip(_down(ma[step] - j), 0.0, 1.0)
        hi = np.clip(_up(mb[step] - j), 0.0, 1.0)
        return step, j, lo, np.maximum(hi, lo)

    def _local(self, ctx):
        """Control coordinates (rows, P) and weights of each piece's triangle."""
        if self.kind == "bezier":
            cols = [c[:, None] for c in self._cols]
            w = self._w[:, None]
        elif self.kind == "bspline":
            idx = ctx + np.arange(-self.p, 1)[:, None]
            cols = [np.take(c, idx) for c in self._cols]
            w = np.take(self._w, idx)
        else:
            cols = [np.take(c, ctx, axis=1) for c in self._cols]
            w = self._w
        x, y = _shifted(cols[0]), _shifted(cols[1])
        return x, y, Iv(cols[2]), np.asarray(w, dtype=np.float64)

    def _alpha(self, level: int, ctx, s: Jet) -> Jet:
        if self.kind != "bspline":
            return s
        t, p = self.t, self.p
        rows = np.arange(p + 1 - level)[:, None]
        lo = t[np.clip(ctx + rows - p + level, 0, None)]
        hi = t[np.clip(ctx + rows + 1, None, len(t) - 1)]
        span = Iv(_down(hi - lo), _up(hi - lo))
        return (s - Jet.const(lo)) * _const(span.recip())

    def _run(self, ctx, s: Jet):
        x, y, t, w = self._local(ctx)
        m = s.v.lo.shape[0]
        wiv = Iv(w)
        lows = []
        if self.frame == "pair":
            wj = Jet(Iv(np.broadcast_to(w, x.lo.shape)))
            pp = PairPoses(Jet(x), Jet(y), Jet(t), wj)
            for level in range(1, self.p + 1):
                pp, ws = pair_blend(pp, self._alpha(level, ctx, s), self._e2, self._q)
                lows.append(np.min([_low(v) for v in ws], axis=0))
            out = (pp.x[0], pp.y[0], pp.t[0])
        else:

            def hom(v: Iv) -> Jet:
                return Jet(v * wiv)

            wc = Jet(wiv)
            hp = HomPoses(hom(x), wc, hom(y), wc, hom(t), wc)
            for level in range(1, self.p + 1):
                hp = blend(hp, self._alpha(level, ctx, s), self._e2, self._q)
                lows.append(_low(hp.wy.v))
            out = tuple(
                (h * wv.recip())[0] for h, wv in ((hp.hx, hp.wx), (hp.hy, hp.wy), (hp.ht, hp.wt))
            )
        # lowest weight per piece over the levels, and where (level, pair) it sits
        level = np.zeros(m, dtype=int)
        pair = np.zeros(m, dtype=int)
        low = np.full(m, np.inf)
        for r, wl in enumerate(lows, start=1):
            wl = np.broadcast_to(wl, (wl.shape[0], m))
            i = np.argmin(wl, axis=0)
            here = wl[i, np.arange(m)]
            worse = here < low
            low = np.where(worse, here, low)
            level, pair = np.where(worse, r, level), np.where(worse, i, pair)
        return out, low, level, pair

    def bounds(self, a, b, *, mean_value: bool = True) -> DerivativeBounds:
        """Proven bounds on the s-derivatives over the steps ``[a[k], b[k]]``.

        As :meth:`CasteljauEnclosure.bounds <shapemotion.motion.enclosure.
        CasteljauEnclosure.bounds>`; a step over a knot (or keyframe) gets the
        largest bound of its pieces. ``inf``: a denominator not excluded.
        """
        a, b = _steps(a, b)
        step, ctx, lo, hi = self._pieces(a, b)
        scale = float(self.m)  # d(parameter)/ds
        jets, low, level, pair = self._run(ctx, Jet(Iv(lo, hi), Iv(np.full(lo.shape, scale))))
        mid_jets, off = None, None
        if mean_value:
            mid = np.clip(0.5 * (lo + hi), lo, hi)
            mid_jets = self._run(ctx, Jet(Iv(mid), Iv(np.full(lo.shape, scale))))[0]
            inv = Iv(_down(1.0 / scale), _up(1.0 / scale))
            off = Iv(_down(lo - mid), _up(hi - mid)) * inv  # s − m, from the parameter's
        vals = magnitudes(jets, mid_jets, off, low)
        starts = np.flatnonzero(np.r_[True, step[1:] != step[:-1]])
        per = [np.maximum.reduceat(v, starts) for v in vals]
        worst = np.lexsort((low, step))[starts]  # the piece of lowest weight per step
        return DerivativeBounds(
            a, b, *per, weight_low=low[worst], level=level[worst], pair=pair[worst]
        )

    def speed_bound(self, a, b, r_max: float) -> np.ndarray:
        """``sup |d'| + r_max·|θ'|`` over each step (``inf``: split the step)."""
        return self.bounds(a, b).speed(r_max)


def _low(v: Iv) -> np.ndarray:
    return np.where(np.isnan(v.lo), -np.inf, v.lo)


def _expand(first: np.ndarray, last: np.ndarray):
    """``(step, k)`` for every k in ``first[step] .. last[step]``, steps in order."""
    counts = last - first + 1
    step = np.repeat(np.arange(len(first)), counts)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    k = np.repeat(first, counts) + np.arange(int(counts.sum())) - np.repeat(start, counts)
    return step, k


def _check_arguments(kind, control, e, weights, frame, degree, knots, tangents) -> None:
    """Refuse what the motion function of ``kind`` refuses, with its messages."""
    motion_poses(
        kind,
        control,
        [0.0],
        e=e,
        weights=weights,
        frame=frame,
        degree=degree,
        knots=knots,
        tangents=tangents,
    )


def motion_enclosure(
    kind: str,
    control,
    *,
    e,
    weights=None,
    frame: str = "start",
    degree: int = 3,
    knots=None,
    tangents=None,
):
    """The proven enclosure of a motion of any kind (arguments of ``motion_poses``).

    Returns a :class:`CasteljauEnclosure` for Bézier motions in frames "start" and
    "world", a :class:`MotionEnclosure` otherwise; both have ``bounds(a, b)``,
    ``poses_at(s)``, ``weights`` and ``breaks`` (parameters where the velocity may
    jump, which a chord-deviation bound must not straddle).

    Examples
    --------
    >>> enc = motion_enclosure("through", [[0, 0, 0], [4, 0, 0], [8, 0, 0]], e=0.5)
    >>> bd = enc.bounds([0.2], [0.201])  # straight keyframes at speed 8 per unit s
    >>> bool(8.0 <= bd.d1[0] < 8.0 * 1.001)
    True
    """
    if kind not in KINDS:
        raise InputError(f"kind: must be one of {', '.join(map(repr, KINDS))}, got {kind!r}")
    if kind == "bezier" and frame in ("start", "world"):
        if degree != 3 or knots is not None or tangents is not None:
            _check_arguments(kind, control, e, weights, frame, degree, knots, tangents)
        enc = CasteljauEnclosure(control, e=e, weights=weights, frame=frame)
        enc.breaks = np.zeros(0)
        return enc
    return MotionEnclosure(
        kind,
        control,
        e=e,
        weights=weights,
        frame=frame,
        degree=degree,
        knots=knots,
        tangents=tangents,
    )
