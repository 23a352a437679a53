"""Shape-dependent B-spline motions: de Boor's recursion with the blends of Eq. (25).

On the knot span ``[t_k, t_{k+1})`` holding s, de Boor's triangle blends the degree+1
control poses ``k−p … k``; each blend ``(1 − α)·A + α·B`` becomes the two-pose
shape-dependent interpolation at the local parameter ``α = (s − t_i)/(t_{i+p+1−r} − t_i)``,
exactly as :func:`casteljau` blends at s. With Bézier knots the two coincide. The motion
is continuous at every knot; for e < 1 its velocity jumps there (docs/math.md,
"B-spline motions", with the measured size of the jump).
"""

from __future__ import annotations

import numpy as np

from shapemotion.errors import InputError
from shapemotion.motion import _engine
from shapemotion.motion._checks import check_control, check_frame, check_order, check_weights
from shapemotion.motion.casteljau import blend_frame
from shapemotion.motion.interpolants import check_e, check_s

__all__ = [
    "bspline",
    "bspline_arguments",
    "bspline_jets",
    "check_degree",
    "check_knots",
    "clamped_uniform_knots",
    "knot_span",
    "span_alpha",
    "span_tables",
]


def clamped_uniform_knots(count: int, degree: int) -> np.ndarray:
    """Clamped uniform knots on [0, 1] for ``count`` control poses: ``count + degree + 1``.

    Examples
    --------
    >>> clamped_uniform_knots(5, 2).tolist()
    [0.0, 0.0, 0.0, 0.3333333333333333, 0.6666666666666666, 1.0, 1.0, 1.0]
    """
    inner = np.linspace(0.0, 1.0, count - degree + 1)
    return np.concatenate([np.zeros(degree), inner, np.ones(degree)])


def check_knots(knots, count: int, degree: int, name: str = "knots") -> np.ndarray:
    """Validate a clamped knot vector on [0, 1] for ``count`` poses of ``degree``.

    ``count + degree + 1`` non-decreasing values, ``degree + 1`` zeros first and
    ``degree + 1`` ones last (no more), interior multiplicities at most ``degree``.
    None gives :func:`clamped_uniform_knots`.
    """
    if knots is None:
        return clamped_uniform_knots(count, degree)
    try:
        t = np.asarray(knots, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: must be numbers, got {knots!r}") from exc
    need = count + degree + 1
    if t.ndim != 1 or t.shape[0] != need:
        raise InputError(
            f"{name}: expected {need} knots ({count} control poses + degree {degree} + 1), "
            f"got shape {t.shape}"
        )
    p = degree
    for i, v in enumerate(t):
        if not np.isfinite(v):
            raise InputError(f"{name}[{i}]: must be finite, got {v}")
        if i and v < t[i - 1]:
            raise InputError(f"{name}[{i}]: knots must not decrease, got {v:g} after {t[i - 1]:g}")
        if (i <= p and v != 0.0) or (i >= need - 1 - p and v != 1.0):
            raise InputError(
                f"{name}[{i}]: the first and last {p + 1} knots must be 0 and 1 (clamped, "
                f"s in [0, 1]), got {v:g}"
            )
        if p < i < need - 1 - p and not 0.0 < v < 1.0:
            raise InputError(
                f"{name}[{i}]: interior knots must lie strictly inside (0, 1) (end knots "
                f"have multiplicity exactly {p + 1}), got {v:g}"
            )
        if p < i < need - 1 - p and np.count_nonzero(t[p + 1 : i + 1] == v) > p:
            raise InputError(
                f"{name}[{i}]: the knot {v:g} is repeated more than degree = {p} times"
            )
    return t


def span_tables(t: np.ndarray, count: int, p: int) -> dict:
    """Per span k and level r: the blends' knot origins and 1/lengths, shape (p+1−r, n+1).

    Precomputing per span (not per sample) leaves two small gathers per level
    (:func:`span_alpha`). An empty span (a repeated knot) gets 1/length 0.
    """
    k = np.arange(count)
    tables = {}
    for r in range(1, p + 1):
        rows = np.arange(p + 1 - r)[:, None]
        lo = t[np.clip(k + rows - p + r, 0, None)]
        hi = t[np.clip(k + rows + 1, None, t.shape[0] - 1)]
        with np.errstate(divide="ignore"):
            inv = np.where(hi > lo, 1.0 / np.where(hi > lo, hi - lo, 1.0), 0.0)
        tables[r] = (lo, inv)
    return tables


def span_alpha(tables: dict, span: np.ndarray, s: np.ndarray, level: int):
    """De Boor's local parameters ``α = (s − t_i)/(t_{i+p+1−r} − t_i)`` of one level.

    Parameters
    ----------
    tables : dict
        :func:`span_tables` of the knots.
    span : ndarray of int, shape (K,)
        The knot span of each sample.
    s : ndarray, shape (K,)
    level : int
        r, from 1 to p.

    Returns
    -------
    alpha, dalpha_ds : ndarray, shape (p+1−r, K)
    """
    lo_r, inv_r = tables[level]
    inv = np.take(inv_r, span, axis=1)
    return (s - np.take(lo_r, span, axis=1)) * inv, inv


def knot_span(t: np.ndarray, s: np.ndarray, count: int, p: int) -> np.ndarray:
    """The span ``k`` with ``t_k <= s < t_{k+1}`` (the last non-empty one at s = 1)."""
    return np.clip(np.searchsorted(t, s, side="right") - 1, p, count - 1)


def bspline(
    control,
    s,
    *,
    e,
    weights=None,
    degree: int = 3,
    knots=None,
    frame: str = "start",
    order: int = 0,
):
    """Poses of a shape-dependent (rational) B-spline motion.

    Parameters
    ----------
    control : array_like, shape (n+1, 3)
        Control poses ``(x, y, theta)`` of the principal frame, theta in radians,
        ``n + 1 ≥ degree + 1``; limits as for :func:`casteljau`.
    s : float or array_like, shape (K,)
        Motion parameter(s) in [0, 1].
    e : float
        Shape ratio ``b/a``, in (0, 1].
    weights : array_like, shape (n+1,), optional
        Positive weights, default all 1; per-component running weights as Eq. (30)
        (one per pose in frame "pair").
    degree : int
        Degree p ≥ 1.
    knots : array_like, shape (n+p+2,), optional
        Clamped knots: p+1 zeros, non-decreasing interior values in (0, 1), each
        repeated at most p times, p+1 ones. Default clamped uniform.
    frame : {"start", "world", "pair"}
        As for :func:`casteljau`; "start" is the frame of ``control[0]``.
    order : {0, 1, 2}
        Also return exact derivatives w.r.t. s. At an interior knot they are those of
        the span to the right (for e < 1 the velocity jumps there), at s = 1 those of
        the last span.

    Returns
    -------
    ndarray, shape (K, 3) or (3,) for order 0; (order+1, K, 3) or (order+1, 3) otherwise.

    Raises
    ------
    ValueError
        Bad arguments (knot errors name the index and value);
        :class:`~shapemotion.errors.DenominatorError` naming span, level and pair
        when a running weight vanishes.

    Examples
    --------
    >>> ctrl = [[0, 0, 0], [1, 2, 0.2], [3, 2, 0.4], [4, 0, 0.6], [6, 1, 0.8]]
    >>> bspline(ctrl, [0.0, 1.0], e=0.3).round(6).tolist()
    [[0.0, 0.0, 0.0], [6.0, 1.0, 0.8]]
    """
    ctrl = check_control(control)
    e = check_e(e)
    frame = check_frame(frame)
    args = bspline_arguments(ctrl, e=e, frame=frame, weights=weights, degree=degree, knots=knots)
    order = check_order(order)
    scalar = np.ndim(s) == 0
    s_arr = check_s(s)
    out = bspline_jets(ctrl, s_arr, e=e, frame=frame, order=order, **args)
    return _engine.shaped(out, scalar, order)


def bspline_arguments(ctrl: np.ndarray, *, e, frame, weights=None, degree=3, knots=None) -> dict:
    """The validated keyword arguments of :func:`bspline_jets`, with their defaults
    (weights ones, degree 3, clamped uniform knots)."""
    p = check_degree(degree)
    count = ctrl.shape[0]
    if count < p + 1:
        raise InputError(f"control: degree {p} needs at least {p + 1} control poses, got {count}")
    w = check_weights(weights, count)
    return {"weights": w, "degree": p, "knots": check_knots(knots, count, p)}


def bspline_jets(ctrl, s, *, e, frame, order, weights, degree, knots) -> np.ndarray:
    """:func:`bspline` on validated arguments: shape ``(order+1, K, 3)`` for s of (K,)."""
    local, base = blend_frame(ctrl, frame)
    w = np.asarray(weights, dtype=np.float64)
    t = np.asarray(knots, dtype=np.float64)
    blocks = _Blocks(local, w, t, int(degree), e, frame, order, base)
    out = _engine.chunked(s, order, blocks)
    return _engine.checked(out, s, (ctrl[0], ctrl[-1]), "bspline")


def check_degree(degree) -> int:
    """Validate a B-spline degree: an integer >= 1."""
    if isinstance(degree, bool) or not isinstance(degree, (int, np.integer)) or degree < 1:
        raise InputError(f"degree: must be an integer >= 1, got {degree!r}")
    return int(degree)


class _Blocks:
    """Evaluates one chunk of samples: gathers each sample's span, runs the engine."""

    def __init__(self, local, w, t, p, e, frame, order, base):
        self.cols = [np.ascontiguousarray(local[:, c]) for c in range(3)]
        self.w, self.t, self.p, self.e2, self.order, self.base = w, t, p, e * e, order, base
        self.pair = frame == "pair"
        self.tables = span_tables(t, local.shape[0], p)
        self.offsets = np.arange(-p, 1)[:, None]

    def __call__(self, sb, lo):
        p, order, tables = self.p, self.order, self.tables
        span = knot_span(self.t, sb, len(self.w), p)
        idx = span + self.offsets
        # np.take rather than fancy indexing: the same gather, several times faster
        x, y, th = (np.take(col, idx) for col in self.cols)

        def alpha_of(r):
            return [*span_alpha(tables, span, sb, r), None][: order + 1]

        def where(r, i, j):
            first = int(span[j]) - p + r - 1 + i
            return (first, first + 1), int(span[j])

        jets = _engine.run(
            x,
            y,
            th,
            np.take(self.w, idx),
            alpha_of,
            self.e2,
            pair_frame=self.pair,
            order=order,
            where=where,
            s=sb,
        )
        return _engine.assemble(jets, self.base, order)
