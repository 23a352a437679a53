"""The one blending engine behind casteljau, bspline and through (docs/math.md).

Every motion kind is a triangle of two-pose blends: de Casteljau blends neighbours at
the parameter ``s``, de Boor at a knot-dependent local parameter ``α``. This module runs
that triangle, vectorised over samples, in forward mode: each quantity is a *jet*, the
list ``[value, d/ds, d²/ds²]`` truncated at the requested order, so the exact first and
second derivatives come out of the same pass as the pose (docs/math.md, "Derivatives").
At order 0 a jet is a one-element list and the pass costs what the plain recursion costs.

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

__all__ = ["CHUNK", "W_MIN_REL", "assemble", "chunked", "finish", "interpolant_jets", "run"]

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


def interpolant_jets(alpha, theta12, e2):
    """Jets of ``f_x(α)`` and ``f_y(α)`` of Eq. (25) for one level of blends.

    ``c = (1 − e²) sin²(θ12/2) = (1 − e²)(1 − cos θ12)/2`` carries the s-dependence of
    θ12 at levels ≥ 2; both square-root arguments stay ≥ e²/(e² + c) > 0 for α in [0, 1],
    so the derivatives have no singularity (docs/math.md, "Derivatives").
    """
    hq = 0.5 * (1.0 - e2)
    co = _cos_jet(theta12)
    c = [co[0] * -hq + hq] + [_zm(-hq, v) for v in co[1:]]
    m = _mul(_mul(alpha, alpha), c)
    fx = _mul(alpha, _sqrt(_div([e2 + m[0], *m[1:]], [e2 + c[0], *c[1:]])))
    fy = _mul(alpha, _sqrt(_div([1.0 - m[0], *_neg(m[1:])], [1.0 - c[0], *_neg(c[1:])])))
    return fx, fy


def _check_denominator(wy, w_min, level, where, s):
    low = wy <= w_min
    if low.any():
        i, j = np.unravel_index(int(np.argmax(low)), low.shape)
        pair, span = where(level, int(i), int(j))
        raise DenominatorError("y", level, pair, float(s[j]), float(wy[i, j]), span=span)


def _components(x, y, t, w, alpha_of, e2, order, where, s):
    """Eq. (30): per-component running weights in one fixed frame."""
    zero = [None] * order
    wx = [w, *zero]
    wy, wt = wx, wx
    hx, hy, ht = [w * x, *zero], [w * y, *zero], [w * t, *zero]
    theta = [t, *zero]
    w_min = W_MIN_REL * float(np.max(w))
    for level in range(1, x.shape[0]):
        alpha = alpha_of(level)
        fx, fy = interpolant_jets(alpha, _sub(_rows(theta, 1, None), _rows(theta, 0, -1)), e2)
        hx, wx = _blend_pair(hx, fx), _blend_pair(wx, fx)
        hy, wy = _blend_pair(hy, fy), _blend_pair(wy, fy)
        ht, wt = _blend_theta(ht, alpha), _blend_theta(wt, alpha)
        _check_denominator(wy[0], w_min, level, where, s)
        theta = _div(ht, wt)
    return _div(hx, wx), _div(hy, wy), theta


def _blend_pair(h, f):
    return _lerp(_rows(h, 0, -1), _rows(h, 1, None), f)


def _blend_theta(h, alpha):
    """θ's blend: the value as (1 − α)·a + α·b, the form (and rounding) of Eq. (30)'s
    third line in the plain recursion; the derivatives from the cheaper a + (b − a)·α."""
    a, b = _rows(h, 0, -1), _rows(h, 1, None)
    value = a[0] * (1.0 - alpha[0]) + b[0] * alpha[0]
    if len(h) == 1:
        return [value]
    return [value, *_lerp(a, b, alpha)[1:]]


def _pair(x, y, t, w, alpha_of, e2, order, where, s):
    """Frame "pair": one weight per pose, each blend in its first pose's principal frame."""
    zero = [None] * order
    px, py, th, wj = [x, *zero], [y, *zero], [t, *zero], [w, *zero]
    w_min = W_MIN_REL * float(np.max(w))
    for level in range(1, x.shape[0]):
        alpha = alpha_of(level)
        ax, ay, ta, wa = (_rows(v, 0, -1) for v in (px, py, th, wj))
        bx, by, tb, wb = (_rows(v, 1, None) for v in (px, py, th, wj))
        t12 = _sub(tb, ta)
        fx, fy = interpolant_jets(alpha, t12, e2)
        co, si = _cos_sin(ta)
        dx, dy = _sub(bx, ax), _sub(by, ay)
        du = _add(_mul(co, dx), _mul(si, dy))  # the pair's offset along U of pose a
        dv = _sub(_mul(co, dy), _mul(si, dx))  # ... and along V
        dw = _sub(wb, wa)
        wu, wv = _add(wa, _mul(dw, fx)), _add(wa, _mul(dw, fy))
        _check_denominator(wv[0], w_min, level, where, s)
        u = _div(_mul(_mul(wb, fx), du), wu)
        v = _div(_mul(_mul(wb, fy), dv), wv)
        wj = _add(wa, _mul(dw, alpha))  # third line of Eq. (30), one weight per pose
        th = _add(ta, _div(_mul(_mul(wb, alpha), t12), wj))
        px = _add(ax, _sub(_mul(co, u), _mul(si, v)))
        py = _add(ay, _add(_mul(si, u), _mul(co, v)))
    return px, py, th


def run(x, y, t, w, alpha_of, e2, *, pair_frame, order, where, s):
    """Run the blend triangle on one block of samples.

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
    rule = _pair if pair_frame else _components
    out = rule(x, y, t, w, alpha_of, e2, order, where, s)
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
    if ends is not None:
        # s = 0 and s = 1 return the end poses bit for bit.
        out[0, s == 0.0] = ends[0]
        out[0, s == 1.0] = ends[1]
    check_finite(out, what)
    if order == 0:
        out = out[0]
        return out[0] if scalar else out
    return out[:, 0] if scalar else out
