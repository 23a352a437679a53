"""Proven bounds on steps, tight on wide ones: cut a step until its pieces are tight.

An enclosure (:mod:`shapemotion.motion.enclosure`, :mod:`~shapemotion.motion.
kind_enclosure`) overestimates a bound on a wide step, by interval dependency through
the recursion: on the first grid of a degree-6 Bézier with e = 0.05 by factors of 1e7
and more. A bound over a step is the largest of the bounds over pieces that cover it,
each proven, so cutting a step only tightens it; :func:`tight_pieces` cuts where a
piece's bound is far above the value at the midpoint of its step's pieces (a lower
bound on the step's supremum), and where a running weight's enclosure holds zero
(docs/math.md, "Tight bounds on wide steps").
"""

from __future__ import annotations

import contextlib

import numpy as np

from shapemotion.errors import DenominatorError
from shapemotion.motion._engine import W_MIN_REL
from shapemotion.motion.enclosure import _steps

__all__ = [
    "MAX_PARTS",
    "TIGHT_MAX_PIECES",
    "TIGHT_MIN_WIDTH",
    "TIGHT_RATIO",
    "curvature_bound",
    "speed_bound",
    "speed_pieces",
    "tight_pieces",
]


#: A piece is tight when its proven speed is at most this many times the speed at its
#: midpoint (a lower bound on its supremum): looser pieces are cut (docs/math.md,
#: "Tight bounds on wide steps").
TIGHT_RATIO = 1.25
#: Pieces narrower than this are not cut for tightness (only for a denominator).
TIGHT_MIN_WIDTH = 2.0**-24
#: At most this many pieces per step are made for tightness (denominators aside).
TIGHT_MAX_PIECES = 4096
#: A piece is cut into at most this many parts per round: before the step's fastest
#: point is found every piece looks loose, and cutting them all finely would waste work.
MAX_PARTS = 8


def speed_pieces(
    enc,
    a,
    b,
    r_max: float,
    *,
    ratio: float = TIGHT_RATIO,
    min_step: float = 2.0**-30,
    max_pieces: int = TIGHT_MAX_PIECES,
):
    """Pieces of the steps ``[a[k], b[k]]``, each with its proven speed bound.

    Each step is cut until every piece's bound ``sup |d'| + r_max·|θ'|`` is finite and
    within ``ratio`` of the largest speed at the midpoint of any piece of its step (so
    the step's bound, the largest of its pieces', is within ``ratio`` of the step's
    supremum), or the piece is narrower than :data:`TIGHT_MIN_WIDTH`, or the step has
    ``max_pieces`` pieces. The bound of a piece is proven whatever its width, so the
    largest over a step's pieces is a proven bound of the step (docs/math.md, "Tight
    bounds on wide steps"). A piece is cut into as many parts as the overshoot asks for:
    the interval blowup of an enclosure shrinks about linearly with its width, so a piece
    ``U/u`` times its midpoint speed ``u`` (or whose running weight's enclosure reaches
    ``w_mid − low`` below the midpoint's weight ``w_mid``) gets that many times more parts.

    Parameters
    ----------
    enc : MotionEnclosure or CasteljauEnclosure
    a, b : array_like, shape (M,)
        Step ends, ``0 <= a <= b <= 1``.
    r_max : float
        Largest distance of a body point from the centroid.

    Returns
    -------
    step : ndarray of int, shape (P,)
        Step of each piece; pieces are sorted by step, then by s.
    lo, hi : ndarray, shape (P,)
        Piece ends; a step's pieces cover it exactly.
    speed : ndarray, shape (P,)
        Proven speed bound per piece (finite).

    Raises
    ------
    DenominatorError
        Where a running weight cannot be excluded from zero on a piece no wider than
        ``min_step``, or vanishes (as the motion function judges it) at a piece's midpoint;
        its ``s_interval`` is the piece.

    Examples
    --------
    >>> from shapemotion.motion.kind_enclosure import motion_enclosure
    >>> enc = motion_enclosure("bezier", [[0, 0, 0], [4, 0, 3], [8, 0, 0]], e=0.2)
    >>> step, lo, hi, sp = speed_pieces(enc, [0.0], [1.0], 1.0)
    >>> bool(lo[0] == 0.0 and hi[-1] == 1.0 and np.all(hi[:-1] == lo[1:]))
    True
    """
    return tight_pieces(
        enc,
        a,
        b,
        lambda bd: bd.speed(r_max),
        ratio=ratio,
        min_step=min_step,
        max_pieces=max_pieces,
    )


def tight_pieces(
    enc,
    a,
    b,
    value,
    *,
    mean_value: bool = True,
    ratio: float = TIGHT_RATIO,
    min_step: float = 2.0**-30,
    max_pieces: int = TIGHT_MAX_PIECES,
):
    """:func:`speed_pieces` for any bound ``value(DerivativeBounds) -> (P,)`` that is
    monotone under narrowing (speed, curvature); ``mean_value`` as in ``enc.bounds``."""
    a, b = _steps(a, b)
    w_max = float(np.max(enc.weights))
    done = []
    step, lo, hi = _known_cuts(enc, a, b)
    count = np.bincount(step, minlength=len(a)).astype(np.intp)
    step_ref = np.zeros(len(a))
    while step.size:
        bd = enc.bounds(lo, hi, mean_value=mean_value)
        upper = value(bd)
        mid = 0.5 * (lo + hi)
        at = enc.bounds(mid, mid, mean_value=False)
        ref = value(at)
        width = hi - lo
        finite = np.isfinite(upper)
        _refuse(enc, ~finite, width, at.weight_low, bd, lo, hi, mid, min_step, w_max)
        # the step's bound is the largest of its pieces', so a piece only needs to be
        # tight against the fastest speed seen anywhere on its step (a lower bound on
        # the step's supremum), not against its own
        np.maximum.at(step_ref, step, np.where(np.isfinite(ref), ref, 0.0))
        ref = step_ref[step]
        loose = upper > ratio * ref
        cut = ~finite | (loose & (width > TIGHT_MIN_WIDTH) & (count[step] < max_pieces))
        done.append((step[~cut], lo[~cut], hi[~cut], upper[~cut]))
        if not cut.any():
            break
        # parts per cut piece: the overshoot of its speed, or of its weight's enclosure
        with np.errstate(divide="ignore", invalid="ignore"):
            over = np.where(finite, (upper / ref - 1.0) / (ratio - 1.0), 0.0)
            w_mid = at.weight_low
            over_w = np.where(finite, 0.0, 4.0 * (w_mid - bd.weight_low) / w_mid)
        parts = np.nan_to_num(np.ceil(np.maximum(over, over_w)), nan=2.0, posinf=64.0)
        parts = np.clip(parts, 2, MAX_PARTS).astype(np.intp)[cut]
        count += np.bincount(step[cut], weights=parts - 1, minlength=len(a)).astype(np.intp)
        step, lo, hi = _cut(step[cut], lo[cut], hi[cut], parts)
    out = [np.concatenate(x) for x in zip(*done, strict=True)]
    order = np.lexsort((out[1], out[0]))
    out = tuple(v[order] for v in out)
    _remember_cuts(enc, out[1])
    return out


#: Cut points remembered per enclosure (beyond this many, no more are added).
MAX_KNOWN_CUTS = 200_000


def _known_cuts(enc, a, b):
    """The steps cut at the points where earlier calls on ``enc`` cut (pieces as _cut's).

    Detection asks for the speed of a step and then of its parts; starting the parts
    from the cuts the step needed saves finding them again. Any cuts give proven
    bounds: this only changes the work.
    """
    cuts = getattr(enc, "_speed_cuts", None)
    if cuts is None or not cuts.size:
        return np.arange(len(a)), a, b
    i0 = np.searchsorted(cuts, a, side="right")
    i1 = np.searchsorted(cuts, b, side="left")
    inner = np.maximum(i1 - i0, 0)
    step = np.repeat(np.arange(len(a)), inner + 1)
    first = np.concatenate([[0], np.cumsum(inner + 1)[:-1]])
    j = np.arange(len(step)) - np.repeat(first, inner + 1)  # 0 .. inner per step
    idx = np.repeat(i0, inner + 1) + j  # cut index of each piece's right end (if inner)
    last = j == np.repeat(inner, inner + 1)
    hi = np.where(last, np.repeat(b, inner + 1), cuts[np.minimum(idx, len(cuts) - 1)])
    lo = np.where(j == 0, np.repeat(a, inner + 1), cuts[np.maximum(idx - 1, 0)])
    return step, lo, np.maximum(hi, lo)


def _remember_cuts(enc, lo: np.ndarray) -> None:
    cuts = getattr(enc, "_speed_cuts", None)
    cuts = np.zeros(0) if cuts is None else cuts
    if cuts.size < MAX_KNOWN_CUTS:
        # an enclosure that takes no attributes just has no memory
        with contextlib.suppress(AttributeError):
            enc._speed_cuts = np.union1d(cuts, lo)


def _cut(step, lo, hi, parts):
    """Cut piece k into ``parts[k]`` equal parts; the ends stay exact."""
    first = np.concatenate([[0], np.cumsum(parts)[:-1]])
    j = np.arange(int(parts.sum())) - np.repeat(first, parts)
    s = np.repeat(step, parts)
    a, b, n = np.repeat(lo, parts), np.repeat(hi, parts), np.repeat(parts, parts)
    left = np.where(j == 0, a, a + (b - a) * (j / n))
    right = np.where(j == n - 1, b, a + (b - a) * ((j + 1) / n))
    return s, left, np.maximum(right, left)


def _refuse(enc, bad, width, w_mid, bd, lo, hi, mid, min_step, w_max) -> None:
    """Raise DenominatorError for the first unbounded piece that cannot be cut further."""
    stop = bad & ((width <= min_step) | (w_mid <= W_MIN_REL * w_max))
    if not stop.any():
        return
    k = int(np.argmax(stop))
    i = int(bd.pair[k])
    raise DenominatorError(
        "y",
        int(bd.level[k]) or 1,
        (i, i + 1),
        float(mid[k]),
        float(min(w_mid[k], bd.weight_low[k])),
        s_interval=(float(lo[k]), float(hi[k])),
    )


def speed_bound(enc, a, b, r_max: float, *, min_step: float = 2.0**-30, **tight) -> np.ndarray:
    """Proven ``sup |d'| + r_max·|θ'|`` over each step ``[a[k], b[k]]``, shape (M,).

    The largest bound over the step's pieces (:func:`speed_pieces`, which cuts a step
    until the bound of each piece is within ``TIGHT_RATIO`` of its supremum, and where
    a denominator is not excluded); ``tight`` passes ``ratio`` and ``max_pieces`` on.

    Raises
    ------
    DenominatorError
        Where a denominator cannot be excluded down to ``min_step``; its
        ``s_interval`` is the piece.

    Examples
    --------
    >>> from shapemotion.motion.kind_enclosure import motion_enclosure
    >>> enc = motion_enclosure("bezier", [[0, 0, 0], [3, 4, 1]], e=1.0)
    >>> bool(np.allclose(speed_bound(enc, [0.0], [1.0], 2.0), 5.0 + 2.0 * 1.0))
    True
    """
    a, b = _steps(a, b)
    step, _lo, _hi, speed = speed_pieces(enc, a, b, r_max, min_step=min_step, **tight)
    out = np.zeros(len(a))
    np.maximum.at(out, step, speed)
    return out


def curvature_bound(enc, a, b, r_max: float, **tight) -> np.ndarray:
    """Proven ``sup |p''|`` (``D2 + r_max·(T2 + T1²)``) over each step, shape (M,).

    As :func:`speed_bound`, the largest over pieces each within ``TIGHT_RATIO`` of the
    step's largest midpoint value (:func:`tight_pieces`): the swept-area bracket's
    chord deviation is this times ``(b − a)²/8``.

    Examples
    --------
    >>> from shapemotion.motion.kind_enclosure import motion_enclosure
    >>> enc = motion_enclosure("bezier", [[0, 0, 0], [2, 0, 0]], e=1.0)  # a straight line
    >>> bool(curvature_bound(enc, [0.0], [1.0], 1.0)[0] < 1e-9)
    True
    """
    a, b = _steps(a, b)
    step, _lo, _hi, value = tight_pieces(
        enc, a, b, lambda bd: bd.curvature(r_max), mean_value=False, **tight
    )
    out = np.zeros(len(a))
    np.maximum.at(out, step, value)
    return out
