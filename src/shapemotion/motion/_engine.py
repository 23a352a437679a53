"""The one blending engine behind casteljau, bspline, through and the fit (docs/math.md).

Every motion kind is a triangle of two-pose blends: de Casteljau blends neighbours at
the parameter ``s``, de Boor at a knot-dependent local parameter ``α``. This module writes
that triangle once — Eq. (25) in :func:`interpolants_of`, Eq. (30) in ``_components``, the
pair rule in ``_pair`` — over an abstract *number type*, and runs it, vectorised over
samples, on two of them:

- :class:`FloatJets` (the motion functions): each quantity is the list
  ``[value, d/ds, d²/ds²]`` truncated at the requested order, so the exact first and second
  derivatives come out of the same pass as the pose (docs/math.md, "Derivatives"). At
  order 0 a jet is a one-element list and the pass costs what the plain recursion costs;
- the fit's dual numbers (``fit._jacobian``): a value with its gradient over the control
  data.

The number-type protocol. A number type is an object ``alg`` with these callables, each
acting elementwise on numbers whose arrays have the control poses along the first axis
(shape ``(rows, ...)``); the local parameter α may be a plain operand of ``mul``:

- ``add(a, b)``, ``sub(a, b)``, ``mul(a, b)``, ``div(a, b)``, ``sqrt(a)``, ``cos(a)`` and
  ``cos_sin(a) -> (cos a, sin a)``;
- ``affine(a, k, c) = a·k + c``, ``plus(a, c) = c + a`` and ``minus_from(c, a) = c − a``
  for float constants;
- ``blend_theta(a, b, α)``: θ's homogeneous blend, ``(1 − α)·a + α·b`` for its value (the
  rounding of Eq. (30) that the plain recursion had, which the golden reports keep);
- ``rows(a, lo, hi)``: the rows ``lo:hi``; ``levels(a)``: the number of rows;
- ``value(a)``: the plain float values, for the denominator test.

An interval jet type (``motion.enclosure.Jet``) plugs in with ``div(a, b) = a·b.recip()``,
``cos_sin`` from its ``cos``/``sin``, ``rows`` as ``a[lo:hi]`` and ``value`` the lower
ends; its range facts (``meet``: f_x in [0, 1], the pair rule's convex ratios in [0, 1])
then come as an optional hook, which the float and dual types do not need.

Two blend rules:

- components (frames "start" and "world"): Eq. (30), homogeneous coordinates with a
  running weight per component, in one fixed frame;
- pair (frame "pair"): one running weight per pose; the pair's translation is split
  along the first pose's own principal axes, blended with f_x, f_y and mapped back.
"""

from __future__ import annotations

import numpy as np

from shapemotion.errors import DenominatorError
from shapemotion.motion._checks import check_finite

__all__ = [
    "CHUNK",
    "W_MIN_REL",
    "FloatJets",
    "assemble",
    "checked",
    "chunked",
    "finish",
    "interpolant_jets",
    "interpolants_of",
    "run",
    "shaped",
    "triangle",
]

#: A running weight at or below this fraction of the largest weight is taken as
#: vanished: the pose would be at (or numerically near) infinity.
W_MIN_REL = 1e-9


# Jets: lists [v, v', v''] of arrays (or floats), all of one length (order + 1). A
# derivative that is identically zero is None: control poses and α'' are constant, and
# skipping their products saves about a third of the work at order 1.


def _zs(u, v):
    return u if v is None else (-v if u is None else u - v)


def _za(u, v):
    return u if v is None else (v if u is None else u + v)


def _zm(u, v):
    return None if u is None or v is None else u * v


def _sub(a, b):
    return [_zs(u, v) for u, v in zip(a, b, strict=True)]


def _add(a, b):
    return [_za(u, v) for u, v in zip(a, b, strict=True)]


def _neg(a):
    return [None if v is None else -v for v in a]


def _mul(a, b):
    out = [a[0] * b[0]]
    if len(a) > 1:
        out.append(_za(_zm(a[1], b[0]), _zm(a[0], b[1])))
    if len(a) > 2:
        cross = _zm(a[1], b[1])
        out.append(
            _za(_za(_zm(a[2], b[0]), None if cross is None else 2.0 * cross), _zm(a[0], b[2]))
        )
    return out


def _div(a, b):
    q = [a[0] / b[0]]  # a true division: plain evaluation stays bit-identical to before
    if len(a) == 1:
        return q
    inv = 1.0 / b[0]
    if len(a) > 1:
        q.append(_zm(_zs(a[1], _zm(q[0], b[1])), inv))
    if len(a) > 2:
        cross = _zm(q[1], b[1])
        q.append(_zm(_zs(_zs(a[2], None if cross is None else 2.0 * cross), _zm(q[0], b[2])), inv))
    return q


def _sqrt(a):
    h = [np.sqrt(a[0])]
    if len(a) > 1:
        half_inv = 0.5 / h[0]
        h.append(_zm(a[1], half_inv))
    if len(a) > 2:
        h.append(_zm(_zs(a[2], _zm(2.0 * h[1], h[1]) if h[1] is not None else None), half_inv))
    return h


def _lerp(a, b, f):
    """``a + (b − a)·f``: one rational-linear blend of homogeneous values."""
    return _add(a, _mul(_sub(b, a), f))


def _cos_jet(t):
    """Jet of cos t (sin is needed only for non-zero derivatives)."""
    co = np.cos(t[0])
    if all(v is None for v in t[1:]):
        return [co] + [None] * (len(t) - 1)
    si = np.sin(t[0])
    out = [co, _zm(-si, t[1])]
    if len(t) > 2:
        out.append(_zs(_zm(-co, _zm(t[1], t[1])), _zm(si, t[2])))
    return out


def _cos_sin(t):
    """Jets of cos t and sin t."""
    co, si = np.cos(t[0]), np.sin(t[0])
    c, s = [co], [si]
    if len(t) > 1:
        c.append(_zm(-si, t[1]))
        s.append(_zm(co, t[1]))
    if len(t) > 2:
        t1sq = _zm(t[1], t[1])
        c.append(_zs(_zm(-co, t1sq), _zm(si, t[2])))
        s.append(_za(_zm(-si, t1sq), _zm(co, t[2])))
    return c, s


def _rows(jet, lo, hi):
    return [None if v is None else v[lo:hi] for v in jet]


def _blend_theta(a, b, alpha):
    """θ's blend: the value as (1 − α)·a + α·b, the form (and rounding) of Eq. (30)'s
    third line in the plain recursion; the derivatives from the cheaper a + (b − a)·α."""
    value = a[0] * (1.0 - alpha[0]) + b[0] * alpha[0]
    if len(a) == 1:
        return [value]
    return [value, *_lerp(a, b, alpha)[1:]]


class FloatJets:
    """The number type of the motion functions: jets ``[v, v', v'']`` of float arrays.

    One instance of the protocol :func:`triangle` runs on (see the module docstring).
    A derivative that is identically zero is None, and the operations skip it.
    """

    add = staticmethod(_add)
    sub = staticmethod(_sub)
    mul = staticmethod(_mul)
    div = staticmethod(_div)
    sqrt = staticmethod(_sqrt)
    cos = staticmethod(_cos_jet)
    cos_sin = staticmethod(_cos_sin)
    rows = staticmethod(_rows)
    blend_theta = staticmethod(_blend_theta)

    @staticmethod
    def affine(a, scale, offset):
        """``a·scale + offset`` for float constants (a derivative only scales)."""
        return [a[0] * scale + offset, *(None if v is None else v * scale for v in a[1:])]

    @staticmethod
    def plus(a, k):
        """``a + k`` for a float constant k."""
        return [k + a[0], *a[1:]]

    @staticmethod
    def minus_from(k, a):
        """``k − a`` for a float constant k."""
        return [k - a[0], *_neg(a[1:])]

    @staticmethod
    def value(a):
        """The plain value (float array), for the denominator test."""
        return a[0]

    @staticmethod
    def levels(a):
        """The triangle's height: the number of control poses along the first axis."""
        return a[0].shape[0]


def interpolants_of(alg, alpha, theta12, e2):
    """``f_x(α)``, ``f_y(α)`` of Eq. (25) in the number type ``alg``, for one level.

    ``c = (1 − e²) sin²(θ12/2) = (1 − e²)(1 − cos θ12)/2`` carries the s-dependence of
    θ12 at levels ≥ 2; both square-root arguments stay ≥ e²/(e² + c) > 0 for α in [0, 1],
    so the derivatives have no singularity (docs/math.md, "Derivatives").
    """
    hq = 0.5 * (1.0 - e2)
    c = alg.affine(alg.cos(theta12), -hq, hq)
    m = alg.mul(alg.mul(alpha, alpha), c)
    fx = alg.mul(alpha, alg.sqrt(alg.div(alg.plus(m, e2), alg.plus(c, e2))))
    fy = alg.mul(alpha, alg.sqrt(alg.div(alg.minus_from(1.0, m), alg.minus_from(1.0, c))))
    return fx, fy


def interpolant_jets(alpha, theta12, e2):
    """Jets of ``f_x(α)`` and ``f_y(α)`` of Eq. (25): :func:`interpolants_of` on floats."""
    return interpolants_of(FloatJets, alpha, theta12, e2)


def _check_denominator(wy, w_min, level, where, s):
    low = wy <= w_min
    if low.any():
        i, j = np.unravel_index(int(np.argmax(low)), low.shape)
        pair, span = where(level, int(i), int(j))
        raise DenominatorError("y", level, pair, float(s[j]), float(wy[i, j]), span=span)


def _components(alg, x, y, t, w, alpha_of, e2, check):
    """Eq. (30): per-component running weights in one fixed frame."""
    mul, rows = alg.mul, alg.rows
    wx = wy = wt = w
    hx, hy, ht = mul(w, x), mul(w, y), mul(w, t)
    theta = t
    for level in range(1, alg.levels(x)):
        alpha = alpha_of(level)
        theta12 = alg.sub(rows(theta, 1, None), rows(theta, 0, -1))
        fx, fy = interpolants_of(alg, alpha, theta12, e2)
        hx, wx = _blend_pair(alg, hx, fx), _blend_pair(alg, wx, fx)
        hy, wy = _blend_pair(alg, hy, fy), _blend_pair(alg, wy, fy)
        ht = alg.blend_theta(rows(ht, 0, -1), rows(ht, 1, None), alpha)
        wt = alg.blend_theta(rows(wt, 0, -1), rows(wt, 1, None), alpha)
        if check is not None:
            check(level, alg.value(wy))
        theta = alg.div(ht, wt)
    return alg.div(hx, wx), alg.div(hy, wy), theta


def _blend_pair(alg, h, f):
    a, b = alg.rows(h, 0, -1), alg.rows(h, 1, None)
    return alg.add(a, alg.mul(alg.sub(b, a), f))


def _pair(alg, x, y, t, w, alpha_of, e2, check):
    """Frame "pair": one weight per pose, each blend in its first pose's principal frame."""
    add, sub, mul, div, rows = alg.add, alg.sub, alg.mul, alg.div, alg.rows
    px, py, th, wj = x, y, t, w
    for level in range(1, alg.levels(x)):
        alpha = alpha_of(level)
        ax, ay, ta, wa = (rows(v, 0, -1) for v in (px, py, th, wj))
        bx, by, tb, wb = (rows(v, 1, None) for v in (px, py, th, wj))
        t12 = sub(tb, ta)
        fx, fy = interpolants_of(alg, alpha, t12, e2)
        co, si = alg.cos_sin(ta)
        dx, dy = sub(bx, ax), sub(by, ay)
        du = add(mul(co, dx), mul(si, dy))  # the pair's offset along U of pose a
        dv = sub(mul(co, dy), mul(si, dx))  # ... and along V
        dw = sub(wb, wa)
        wu, wv = add(wa, mul(dw, fx)), add(wa, mul(dw, fy))
        if check is not None:
            check(level, alg.value(wv))
        u = div(mul(mul(wb, fx), du), wu)
        v = div(mul(mul(wb, fy), dv), wv)
        wj = add(wa, mul(dw, alpha))  # third line of Eq. (30), one weight per pose
        th = add(ta, div(mul(mul(wb, alpha), t12), wj))
        px = add(ax, sub(mul(co, u), mul(si, v)))
        py = add(ay, add(mul(si, u), mul(co, v)))
    return px, py, th


def triangle(alg, x, y, t, w, alpha_of, e2, *, pair_frame, check=None):
    """The blend triangle (Eqs. 25, 27–30, or the pair rule) in any number type.

    Parameters
    ----------
    alg : number-type protocol
        The operations of the module docstring (:class:`FloatJets`, the fit's duals).
    x, y, t, w : numbers of ``alg`` over arrays of shape (p+1, ...)
        Level 0: control coordinates in the blending frame, angles and weights; the first
        axis indexes the control poses of the triangle.
    alpha_of : callable
        ``alpha_of(level)`` gives that level's local parameters, shape (p+1−level, ...),
        as numbers ``alg.mul`` accepts.
    e2 : float
        ``e²``.
    pair_frame : bool
        Use the "pair" rule instead of per-component weights.
    check : callable, optional
        ``check(level, w)`` with the plain values of the level's y (or v) running
        weights, shape (p+1−level, ...): raises where a denominator vanished.

    Returns
    -------
    x, y, theta : numbers of ``alg`` over arrays of shape (1, ...)
    """
    rule = _pair if pair_frame else _components
    return rule(alg, x, y, t, w, alpha_of, e2, check)


def run(x, y, t, w, alpha_of, e2, *, pair_frame, order, where, s):
    """Run the blend triangle on one block of samples, in float jets.

    Parameters
    ----------
    x, y, t, w : ndarray, shape (p+1, K) or (p+1, 1)
        Control coordinates (in the blending frame), angles and weights per sample.
    alpha_of : callable
        ``alpha_of(level)`` gives the jet ``[α, α', α'']`` (truncated at ``order``) of the
        local parameters of that level's blends, arrays or floats broadcastable to
        ``(p+1−level, K)``; α'' is None (identically zero) for every motion kind.
    e2 : float
        ``e²``.
    pair_frame : bool
        Use the "pair" rule instead of per-component weights.
    order : {0, 1, 2}
    where : callable
        ``where(level, row, sample) -> (pair, span)`` names a vanished denominator.
    s : ndarray, shape (K,)
        The samples' motion parameters (for error messages).

    Returns
    -------
    x, y, theta : jets of arrays of shape (K,)
    """
    zero = [None] * order
    w_min = W_MIN_REL * float(np.max(w))

    def check(level, wy):
        _check_denominator(wy, w_min, level, where, s)

    out = triangle(
        FloatJets,
        [x, *zero],
        [y, *zero],
        [t, *zero],
        [w, *zero],
        alpha_of,
        e2,
        pair_frame=pair_frame,
        check=check,
    )
    return tuple(
        [np.zeros(s.shape) if v is None else np.broadcast_to(v[0], s.shape) for v in jet]
        for jet in out
    )


def assemble(jets, base, order):
    """Stack engine output as ``(order+1, K, 3)``, mapped from the blending frame to world.

    ``base`` is the pose of the blending frame (None: world). Per sample bases
    ``(K, 3)`` are allowed. Derivatives rotate with the frame but do not translate.
    """
    x, y, t = jets
    out = np.empty((order + 1, x[0].shape[0], 3))
    for k in range(order + 1):
        out[k, :, 0], out[k, :, 1], out[k, :, 2] = x[k], y[k], t[k]
    if base is None:
        return out
    base = np.asarray(base, dtype=np.float64)
    c, si = np.cos(base[..., 2]), np.sin(base[..., 2])
    u, v = out[:, :, 0].copy(), out[:, :, 1].copy()
    # the operand order of poses.compose, so that "start" rounds exactly as it does
    out[0, :, 0] = base[..., 0] + c * u[0] - si * v[0]
    out[0, :, 1] = base[..., 1] + si * u[0] + c * v[0]
    out[0, :, 2] = base[..., 2] + out[0, :, 2]
    out[1:, :, 0] = c * u[1:] - si * v[1:]
    out[1:, :, 1] = si * u[1:] + c * v[1:]
    return out


#: Samples per block: keeps the per-level arrays in cache. Measured on the benchmark
#: machine, 8192 beat 16384 by 10-30 % for bspline and casteljau, plain and order 1.
CHUNK = 1 << 13


def chunked(s, order, block):
    """Evaluate ``block(s_chunk, lo) -> (order+1, k, 3)`` over cache-sized chunks of s.

    numpy warnings are silenced inside and replaced by a check: a non-finite result
    raises, so neither a RuntimeWarning nor an inf or NaN reaches the caller.
    """
    out = np.empty((order + 1, s.shape[0], 3))
    with np.errstate(all="ignore"):
        for lo in range(0, s.shape[0], CHUNK):
            part = s[lo : lo + CHUNK]
            out[:, lo : lo + part.shape[0]] = block(part, lo)
    return out


def finish(out, s, scalar, order, ends, what):
    """Exact end poses, the finiteness check and the documented return shape."""
    return shaped(checked(out, s, ends, what), scalar, order)


def checked(out, s, ends, what):
    """Exact end poses and the finiteness check, on ``(order+1, K, 3)``."""
    if ends is not None:
        # s = 0 and s = 1 return the end poses bit for bit.
        out[0, s == 0.0] = ends[0]
        out[0, s == 1.0] = ends[1]
    return check_finite(out, what)


def shaped(out, scalar, order):
    """The motion functions' return shape: ``(K, 3)`` or (3,) at order 0, else
    ``(order+1, K, 3)`` or ``(order+1, 3)``."""
    if order == 0:
        out = out[0]
        return out[0] if scalar else out
    return out[:, 0] if scalar else out
