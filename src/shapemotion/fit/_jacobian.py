"""Exact derivatives of a motion's poses with respect to its control data.

The motion package carries derivatives with respect to ``s`` (its jets); a fit needs
them with respect to the control poses and weights. This module runs the same de Boor
triangle of two-pose blends (Eq. 25 inside de Boor's recursion, Eq. 30 weights, the
three frames of docs/math.md) in forward mode over *many* directions at once: every
quantity is a value with a gradient row over the local seeds, ``4·(p+1)`` (x, y, θ, w of
the ``p+1`` control poses a sample depends on) plus 3 for the pose of the "start" frame.
A sample depends on at most those, so the cost per sample grows with the degree, not
with the number of control poses.

Why not reuse the motion engine: its jets seed only ``s``, and it is private to the
motion package; why not finite differences: they lose half the digits and cost one
motion evaluation per unknown (benchmarks/fit.py measures both).
"""

from __future__ import annotations

import numpy as np

__all__ = ["pose_jacobian"]


class _Dual:
    """A value ``v`` of shape (K,) with its gradient ``g`` of shape (K, G)."""

    __slots__ = ("g", "v")

    def __init__(self, v, g):
        self.v, self.g = v, g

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
            return _Dual(self.v * o.v, self.g * o.v[:, None] + o.g * self.v[:, None])
        o = np.asarray(o)
        return _Dual(self.v * o, self.g * o[..., None])

    __rmul__ = __mul__

    def __truediv__(self, o):
        if isinstance(o, _Dual):
            q = self.v / o.v
            return _Dual(q, (self.g - o.g * q[:, None]) / o.v[:, None])
        o = np.asarray(o)
        return _Dual(self.v / o, self.g / o[..., None])

    def chain(self, f, df):
        """``f(self)`` given the values ``f`` and ``df`` of a scalar function's derivative."""
        return _Dual(f, self.g * df[:, None])


def _sqrt(d: _Dual) -> _Dual:
    r = np.sqrt(d.v)
    return d.chain(r, 0.5 / r)


def _cos_sin(d: _Dual) -> tuple[_Dual, _Dual]:
    c, s = np.cos(d.v), np.sin(d.v)
    return d.chain(c, -s), d.chain(s, c)


def _f_xy(alpha, theta12: _Dual, e2: float) -> tuple[_Dual, _Dual]:
    """``f_x(α), f_y(α)`` of Eq. (25) with ``c = (1 − e²) sin²(θ12/2)`` (α has no gradient)."""
    co, _ = _cos_sin(theta12)
    c = (1.0 - co) * (0.5 * (1.0 - e2))
    m = c * (alpha * alpha)
    fx = _sqrt((m + e2) / (c + e2)) * alpha
    fy = _sqrt((1.0 - m) / (1.0 - c)) * alpha
    return fx, fy


def _lerp(a: _Dual, b: _Dual, f) -> _Dual:
    return a + (b - a) * f


def _components(xs, ys, ts, ws, alphas, e2):
    """Eq. (30): homogeneous x, y, θ with a running weight each, in one fixed frame."""
    hx = [w * x for w, x in zip(ws, xs, strict=True)]
    hy = [w * y for w, y in zip(ws, ys, strict=True)]
    ht = [w * t for w, t in zip(ws, ts, strict=True)]
    wx, wy, wt = list(ws), list(ws), list(ws)
    theta = list(ts)
    for alpha in alphas:
        new = {k: [] for k in ("hx", "wx", "hy", "wy", "ht", "wt")}
        for i, a in enumerate(alpha):
            fx, fy = _f_xy(a, theta[i + 1] - theta[i], e2)
            for key, h, f in (
                ("hx", hx, fx),
                ("wx", wx, fx),
                ("hy", hy, fy),
                ("wy", wy, fy),
                ("ht", ht, a),
                ("wt", wt, a),
            ):
                new[key].append(_lerp(h[i], h[i + 1], f))
        hx, wx, hy, wy, ht, wt = (new[k] for k in ("hx", "wx", "hy", "wy", "ht", "wt"))
        theta = [h / w for h, w in zip(ht, wt, strict=True)]
    return hx[0] / wx[0], hy[0] / wy[0], theta[0]


def _pair(xs, ys, ts, ws, alphas, e2):
    """Frame "pair": one weight per pose, each blend along its first pose's own axes."""
    px, py, th, wj = list(xs), list(ys), list(ts), list(ws)
    for alpha in alphas:
        nx, ny, nt, nw = [], [], [], []
        for i, a in enumerate(alpha):
            t12 = th[i + 1] - th[i]
            fx, fy = _f_xy(a, t12, e2)
            co, si = _cos_sin(th[i])
            dx, dy = px[i + 1] - px[i], py[i + 1] - py[i]
            du, dv = co * dx + si * dy, co * dy - si * dx
            dw = wj[i + 1] - wj[i]
            u = wj[i + 1] * fx * du / (wj[i] + dw * fx)
            v = wj[i + 1] * fy * dv / (wj[i] + dw * fy)
            w_new = wj[i] + dw * a
            nt.append(th[i] + wj[i + 1] * a * t12 / w_new)
            nx.append(px[i] + co * u - si * v)
            ny.append(py[i] + si * u + co * v)
            nw.append(w_new)
        px, py, th, wj = nx, ny, nt, nw
    return px[0], py[0], th[0]


def _alphas(s, t, span, p):
    """De Boor's local parameters per level: ``alphas[r−1][i]`` of shape (K,)."""
    out = []
    for r in range(1, p + 1):
        level = []
        for i in range(p + 1 - r):
            j = span - p + r + i  # the knot index of this blend's left end
            lo, hi = t[j], t[j + p + 1 - r]
            width = np.where(hi > lo, hi - lo, 1.0)
            level.append(np.where(hi > lo, (s - lo) / width, 0.0))
        out.append(level)
    return out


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
    p, count, k = int(degree), control.shape[0], s.shape[0]
    span = np.clip(np.searchsorted(knots, s, side="right") - 1, p, count - 1)
    start = frame == "start"
    g = 4 * (p + 1) + (3 if start else 0)
    eye = np.eye(g)

    def seed(value, col):
        return _Dual(np.broadcast_to(value, (k,)).astype(np.float64), np.tile(eye[col], (k, 1)))

    idx = [span - p + l for l in range(p + 1)]
    xs = [seed(control[j, 0], 4 * l) for l, j in enumerate(idx)]
    ys = [seed(control[j, 1], 4 * l + 1) for l, j in enumerate(idx)]
    ts = [seed(control[j, 2], 4 * l + 2) for l, j in enumerate(idx)]
    ws = [seed(weights[j], 4 * l + 3) for l, j in enumerate(idx)]
    if start:  # blend in the frame of control pose 0, seeded on its own columns
        bx, by, bt = (seed(control[0, c], 4 * (p + 1) + c) for c in range(3))
        cb, sb = _cos_sin(bt)
        rel = [((x - bx), (y - by)) for x, y in zip(xs, ys, strict=True)]
        xs = [cb * dx + sb * dy for dx, dy in rel]
        ys = [cb * dy - sb * dx for dx, dy in rel]
        ts = [t - bt for t in ts]
    rule = _pair if frame == "pair" else _components
    x, y, th = rule(xs, ys, ts, ws, _alphas(s, knots, span, p), float(e) ** 2)
    if start:
        x, y, th = bx + cb * x - sb * y, by + sb * x + cb * y, th + bt
    poses = np.stack([x.v, y.v, th.v], axis=1)
    grads = np.stack([x.g, y.g, th.g], axis=1)  # (K, 3, G)
    jac = np.zeros((k, 3, count, 4))
    rows = np.arange(k)
    for l, j in enumerate(idx):
        jac[rows, :, j, :] += grads[:, :, 4 * l : 4 * l + 4]
    if start:
        jac[:, :, 0, :3] += grads[:, :, 4 * (p + 1) :]
    return poses, jac
