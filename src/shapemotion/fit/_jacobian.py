"""Exact derivatives of a motion's poses with respect to its control data.

The motion package carries derivatives with respect to ``s`` (its jets); a fit needs
them with respect to the control poses and weights. This module runs the motion engine's
own blend triangle (:func:`shapemotion.motion._engine.triangle`: Eq. 25 inside de Boor's
recursion, Eq. 30 weights, the three frames of docs/math.md) on *dual numbers* over many
directions at once: every quantity is a value with a gradient row over the local seeds,
``4·(p+1)`` (x, y, θ, w of the ``p+1`` control poses a sample depends on) plus 3 for the
pose of the "start" frame. A sample depends on at most those, so the cost per sample
grows with the degree, not with the number of control poses.

Why not finite differences: they lose half the digits and cost one motion evaluation per
unknown (benchmarks/fit.py measures both).
"""

from __future__ import annotations

import operator

import numpy as np

from shapemotion.motion._engine import triangle
from shapemotion.motion.bspline import knot_span, span_alpha, span_tables

__all__ = ["DualNumbers", "pose_jacobian"]

#: Samples per block: keeps the gradients of one level, (p+1, block, 4(p+1)+3), in cache.
_CHUNK = 256


class _Dual:
    """A value ``v`` of shape S with its gradient ``g`` of shape S + (G,).

    The other operand of an operation may be a plain array or float (no gradient).
    """

    __slots__ = ("g", "v")
    # numpy must hand ``array * dual`` to __rmul__ instead of looping over the array
    __array_ufunc__ = None

    def __init__(self, v, g):
        self.v, self.g = v, g

    def __getitem__(self, k):
        return _Dual(self.v[k], self.g[k])

    def __add__(self, o):
        if isinstance(o, _Dual):
            return _Dual(self.v + o.v, self.g + o.g)
        return _Dual(self.v + o, self.g)

    __radd__ = __add__

    def __sub__(self, o):
        if isinstance(o, _Dual):
            return _Dual(self.v - o.v, self.g - o.g)
        return _Dual(self.v - o, self.g)

    def __rsub__(self, o):
        return _Dual(o - self.v, -self.g)

    def __neg__(self):
        return _Dual(-self.v, -self.g)

    def __mul__(self, o):
        if isinstance(o, _Dual):
            return _Dual(self.v * o.v, self.g * o.v[..., None] + o.g * self.v[..., None])
        o = np.asarray(o)
        return _Dual(self.v * o, self.g * o[..., None])

    __rmul__ = __mul__

    def __truediv__(self, o):
        if isinstance(o, _Dual):
            q = self.v / o.v
            return _Dual(q, (self.g - o.g * q[..., None]) / o.v[..., None])
        o = np.asarray(o)
        return _Dual(self.v / o, self.g / o[..., None])

    def chain(self, f, df):
        """``f(self)`` given the values ``f`` and ``df`` of a scalar function's derivative."""
        return _Dual(f, self.g * df[..., None])


def _sqrt(d: _Dual) -> _Dual:
    r = np.sqrt(d.v)
    return d.chain(r, 0.5 / r)


def _cos(d: _Dual) -> _Dual:
    return d.chain(np.cos(d.v), -np.sin(d.v))


def _cos_sin(d: _Dual) -> tuple[_Dual, _Dual]:
    c, s = np.cos(d.v), np.sin(d.v)
    return d.chain(c, -s), d.chain(s, c)


class DualNumbers:
    """Dual numbers as a number type of the engine's protocol (``motion._engine``).

    Operations are those of the values, so the values run through the triangle round
    exactly as the float engine's; the gradients follow by the chain rule.
    """

    add = staticmethod(operator.add)
    sub = staticmethod(operator.sub)
    mul = staticmethod(operator.mul)
    div = staticmethod(operator.truediv)
    sqrt = staticmethod(_sqrt)
    cos = staticmethod(_cos)
    cos_sin = staticmethod(_cos_sin)

    @staticmethod
    def affine(a, scale, offset):
        return a * scale + offset

    @staticmethod
    def plus(a, k):
        return k + a

    @staticmethod
    def minus_from(k, a):
        return k - a

    @staticmethod
    def blend_theta(a, b, alpha):
        return a * (1.0 - alpha) + b * alpha

    @staticmethod
    def rows(a, lo, hi):
        return a[lo:hi]

    @staticmethod
    def levels(a):
        return a.v.shape[0]

    @staticmethod
    def value(a):
        return a.v


def _seeded(values, cols, size):
    """Duals of ``values`` (shape (R, K)) seeded on gradient column ``cols[r]`` per row."""
    g = np.zeros((*values.shape, size))
    g[np.arange(values.shape[0]), :, cols] = 1.0
    return _Dual(np.ascontiguousarray(values, dtype=np.float64), g)


def _relative(bx, by, bt, cb, sb, xs, ys, ts):
    """Poses in the base's frame, as ``poses.relative`` computes them (``inverse`` then
    ``compose``), so that the values round as the motion functions' do."""
    ix, iy = -(cb * bx + sb * by), -(-sb * bx + cb * by)
    ci, si = _cos_sin(-bt)
    return ix + ci * xs - si * ys, iy + si * xs + ci * ys, -bt + ts


def pose_jacobian(control, s, *, e, weights, degree, knots, frame):
    """Poses of a B-spline motion and their exact derivatives w.r.t. the control data.

    Parameters
    ----------
    control : ndarray, shape (n+1, 3)
        Principal-frame control poses (radians), already validated.
    s : ndarray, shape (K,)
        Parameters in [0, 1].
    e : float
    weights : ndarray, shape (n+1,)
    degree : int
        p; a Bézier motion of degree n is the B-spline with ``degree = n`` and knots
        ``n+1`` zeros, ``n+1`` ones (de Boor then blends at α = s, as de Casteljau).
    knots : ndarray, shape (n+p+2,)
    frame : {"start", "world", "pair"}

    Returns
    -------
    poses : ndarray, shape (K, 3)
        The motion at s (equal to :func:`shapemotion.motion.bspline` to rounding).
    jac : ndarray, shape (K, 3, n+1, 4)
        ``jac[k, c, j, q]``: derivative of component c (x, y, θ) at ``s[k]`` w.r.t.
        component q (x, y, θ, w) of control pose j.

    Examples
    --------
    >>> ctrl = np.array([[0.0, 0, 0], [1, 1, 0.5], [2, 0, 1.0]])
    >>> t = np.array([0.0, 0, 0, 1, 1, 1])
    >>> P, J = pose_jacobian(ctrl, np.array([0.0]), e=0.5, weights=np.ones(3), degree=2,
    ...                      knots=t, frame="start")
    >>> J[0, :, 0, :3].round(12).tolist()  # at s = 0 the pose is control pose 0
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    if s.shape[0] > _CHUNK:
        parts = [
            pose_jacobian(
                control,
                s[lo : lo + _CHUNK],
                e=e,
                weights=weights,
                degree=degree,
                knots=knots,
                frame=frame,
            )
            for lo in range(0, s.shape[0], _CHUNK)
        ]
        return np.concatenate([q for q, _ in parts]), np.concatenate([j for _, j in parts])
    p, count, k = int(degree), control.shape[0], s.shape[0]
    knots = np.asarray(knots, dtype=np.float64)
    span = knot_span(knots, s, count, p)
    start = frame == "start"
    size = 4 * (p + 1) + (3 if start else 0)
    idx = span + np.arange(-p, 1)[:, None]  # (p+1, K): the poses each sample blends
    lanes = 4 * np.arange(p + 1)
    xs, ys, ts = (_seeded(control[idx, c], lanes + c, size) for c in range(3))
    ws = _seeded(np.asarray(weights, dtype=np.float64)[idx], lanes + 3, size)
    if start:  # blend in the frame of control pose 0, seeded on its own columns
        bx, by, bt = (
            _seeded(np.full((1, k), control[0, c]), [4 * (p + 1) + c], size) for c in range(3)
        )
        cb, sb = _cos_sin(bt)
        xs, ys, ts = _relative(bx, by, bt, cb, sb, xs, ys, ts)
    tables = span_tables(knots, count, p)
    x, y, th = triangle(
        DualNumbers,
        xs,
        ys,
        ts,
        ws,
        lambda level: span_alpha(tables, span, s, level)[0],
        float(e) ** 2,
        pair_frame=frame == "pair",
    )
    if start:
        x, y, th = bx + cb * x - sb * y, by + sb * x + cb * y, th + bt
    poses = np.stack([x.v[0], y.v[0], th.v[0]], axis=1)
    grads = np.stack([x.g[0], y.g[0], th.g[0]], axis=1)  # (K, 3, G)
    jac = np.zeros((k, 3, count, 4))
    rows = np.arange(k)
    for lane in range(p + 1):
        jac[rows, :, idx[lane], :] += grads[:, :, 4 * lane : 4 * lane + 4]
    if start:
        jac[:, :, 0, :3] += grads[:, :, 4 * (p + 1) :]
    return poses, jac
