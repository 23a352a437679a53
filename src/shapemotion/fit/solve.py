"""The least-squares solves behind :func:`~shapemotion.fit.fit_motion`.

Unknowns: the free control poses (all but the two ends unless ``free_ends``) and the
log of every weight but the first when weights are fitted (only weight ratios change
the motion, and the log keeps them positive, bounded to the supported ratio). The
parameters s_i of the inner poses are eliminated by foot-point projection (see
:func:`_reduced_fns`); the end poses keep s = 0 and 1. scipy's ``least_squares``
(trust-region reflective) gets the control Jacobian exactly, by forward mode through
the recursion (:mod:`shapemotion.fit._jacobian`).
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import BSpline
from scipy.optimize import least_squares

from shapemotion import model
from shapemotion.fit._jacobian import pose_jacobian

__all__ = ["run"]

_BIG = 1e10  # residual where a trial step leaves the motion's domain (W vanishes)
_TOL = 1e-15  # least_squares tolerances: stop on the round-off floor, not before
_START_TOL = 1e-6  # ... but a fit that only starts the refinement can stop early


class _Layout:
    """Which control poses, weights and parameters are unknowns, and their packing."""

    def __init__(self, count: int, n: int, *, free_ends: bool, fit_weights: bool):
        inner = slice(None) if free_ends else slice(1, -1)
        self.free = np.arange(count)[inner]
        self.rows = np.arange(n)[inner]  # poses in the residual (fixed ends match exactly)
        # the end poses keep s = 0 and 1 even when free: the motion starts at the first
        self.moving = np.arange(n)[1:-1]
        self.wfree = np.arange(1, count) if fit_weights else np.arange(0)

    def pack(self, ctrl, w) -> np.ndarray:
        return np.concatenate([ctrl[self.free].ravel(), np.log(w[self.wfree])])

    def unpack(self, z, ctrl, w):
        ctrl, w = ctrl.copy(), w.copy()
        k = 3 * self.free.size
        ctrl[self.free] = z[:k].reshape(-1, 3)
        w[self.wfree] = np.exp(z[k:])
        return ctrl, w

    def bounds(self):
        half = 0.5 * np.log(model.LIMITS["weight_ratio"])  # with w_0 = 1: ratio <= limit
        lo = np.r_[np.full(3 * self.free.size, -np.inf), np.full(self.wfree.size, -half)]
        hi = np.r_[np.full(3 * self.free.size, np.inf), np.full(self.wfree.size, half)]
        return lo, hi


def _resid(prob, lay, ctrl, w, s) -> np.ndarray:
    """Residuals ``sqrt(ω_i)·ρ_i`` of the poses in the layout's rows, flattened (3K,)."""
    rows = lay.rows
    try:
        m = prob.spec.motion(ctrl, w, s[rows])
    except ValueError:  # a DenominatorError or a limit: outside the motion's domain
        return np.full(3 * rows.size, _BIG)
    return (prob.metric.rho(m, prob.poses[rows]) * np.sqrt(prob.omega[rows])[:, None]).ravel()


def _jac(prob, lay, ctrl, w, s) -> np.ndarray:
    """Exact Jacobian of :func:`_resid` w.r.t. the layout's unknowns, (3K, unknowns)."""
    spec, rows = prob.spec, lay.rows
    sq, sr = np.sqrt(prob.omega[rows]), s[rows]
    m, jm = pose_jacobian(
        ctrl, sr, e=spec.e, weights=w, degree=spec.degree, knots=spec.knots, frame=spec.frame
    )
    scale = np.stack([sq, sq, sq * prob.metric.dtheta(m, prob.poses[rows])], axis=1)  # dρ/dM
    jm *= scale[:, :, None, None]
    k = rows.size
    cols = [jm[:, :, lay.free, :3].reshape(3 * k, -1)]
    if lay.wfree.size:
        cols.append(jm[:, :, lay.wfree, 3].reshape(3 * k, -1) * w[lay.wfree])
    return np.nan_to_num(np.hstack(cols), nan=0.0, posinf=_BIG, neginf=-_BIG)


def _residual_fns(prob, lay, ctrl0, w0, s):
    # A trial point where a denominator vanishes (fitted weights can put one there) is
    # outside the motion's domain: a large residual turns the solver back from it.
    def fun(z):
        try:
            return _resid(prob, lay, *lay.unpack(z, ctrl0, w0), s)
        except ValueError:
            return np.full(3 * lay.rows.size, _BIG)

    def jac(z):
        try:
            return _jac(prob, lay, *lay.unpack(z, ctrl0, w0), s)
        except ValueError:
            return np.zeros((3 * lay.rows.size, z.size))

    return fun, jac


def _lsq(prob, lay, ctrl, w, s, tol=_TOL):
    """Minimise over the layout's unknowns; returns ctrl, w, s and the evaluations."""
    z0 = lay.pack(ctrl, w)
    if z0.size == 0:
        return ctrl, w, s, 0
    lo, hi = lay.bounds()
    z0 = np.clip(z0, lo, hi)
    fun, jac = _residual_fns(prob, lay, ctrl, w, s)
    res = _least_squares(prob, fun, jac, z0, lo, hi, tol)
    c, ww = lay.unpack(res.x, ctrl, w)
    return c, ww, s, int(res.nfev)


def objective(prob, ctrl, w, s) -> float:
    """``Σ ω_i |ρ_i|²``: Σ ω_i D_i² in the object metric."""
    m = prob.spec.motion(ctrl, w, s)
    r = prob.metric.rho(m, prob.poses)
    return float(np.sum(prob.omega * np.sum(r * r, axis=1)))


def initial_controls(prob, lay) -> np.ndarray:
    """The linear least-squares fit of (x, y, θ) with the e = 1 basis and unit weights.

    At e = 1 with equal weights every blend is linear, so the motion is the polynomial
    B-spline (or Bézier) ``Σ_j N_j(s) c_j`` in any frame; its (x, y, θ) fit is linear.
    """
    spec, p = prob.spec, prob.poses
    count = spec.knots.shape[0] - spec.degree - 1
    basis = BSpline.design_matrix(prob.s, spec.knots, spec.degree).toarray()
    ctrl = np.zeros((count, 3))
    fixed = np.setdiff1d(np.arange(count), lay.free)
    ctrl[0], ctrl[-1] = p[0], p[-1]
    sq = np.sqrt(prob.omega[lay.rows])[:, None]
    rhs = p[lay.rows] - basis[np.ix_(lay.rows, fixed)] @ ctrl[fixed]
    sol = np.linalg.lstsq(basis[np.ix_(lay.rows, lay.free)] * sq, rhs * sq, rcond=None)[0]
    ctrl[lay.free] = sol
    return ctrl


def _newton_terms(prob, ctrl, w, s, target):
    """``g = |ρ|²`` and its first two s-derivatives, from one order-2 motion evaluation."""
    r, r1, r2 = prob.metric.jets(prob.spec.motion(ctrl, w, s, order=2), target)
    return (
        np.sum(r * r, axis=1),
        2.0 * np.sum(r * r1, axis=1),
        2.0 * (np.sum(r1 * r1, axis=1) + np.sum(r * r2, axis=1)),
    )


def project(prob, ctrl, w, s, idx, iterations: int = 12) -> np.ndarray:
    """Foot points: Newton on each ``s_i`` (``i`` in ``idx``) for the nearest motion pose.

    ``g(s) = |ρ(s)|²`` with exact ρ', ρ'' from the motion's s-derivatives; a step is
    kept only where it lowers g (halved up to four times), s stays in [0, 1], and a pose
    drops out once no step lowers g or its step falls below 1e-9 (Newton converges
    quadratically: the next step would be below the round-off of s). Each trial is
    evaluated to second order, so an accepted trial also gives the next Newton step.
    """
    s = s.copy()
    idx = np.asarray(idx)
    target, si = prob.poses[idx], s[idx]
    g, g1, g2 = _newton_terms(prob, ctrl, w, si, target)
    active = np.ones(si.shape, dtype=bool)
    for _ in range(iterations):
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(g2 > 0, -g1 / g2, -0.05 * np.sign(g1))
        step = np.clip(np.nan_to_num(step), -0.1, 0.1)
        step = np.where(active, np.clip(si + step, 0.0, 1.0) - si, 0.0)
        # a Newton step under 1e-9 means converged: the step after it would be below
        # the round-off of s, so it is taken without a trial (which rounding could reject)
        small = active & (np.abs(step) <= 1e-9)
        si[small] += step[small]
        active &= ~small
        todo = active.copy()
        taken = np.zeros_like(step)
        for _half in range(5):
            if not todo.any():
                break
            where = np.flatnonzero(todo)
            trial = si[where] + step[where]
            gt, g1t, g2t = _newton_terms(prob, ctrl, w, trial, target[where])
            better = gt < g[where]
            k = where[better]
            si[k], g[k], g1[k], g2[k] = trial[better], gt[better], g1t[better], g2t[better]
            taken[k] = step[k]
            todo[k] = False
            step *= 0.5
        active &= np.abs(taken) > 1e-9
        if not active.any():
            break
    s[idx] = si
    return s


def _reduced_fns(prob, lay, ctrl0, w0, s0):
    """Residuals of the controls alone, each pose at its foot point (variable projection).

    Every evaluation projects the inner poses onto the trial motion (:func:`project`,
    warm-started from the parameters of the best evaluation so far), so the parameters
    are eliminated: the Gauss–Newton problem keeps 3 unknowns per free control pose
    instead of one more per given pose. Its Jacobian is the control Jacobian with each
    pose's 3 rows projected orthogonally to that pose's tangent ρ'_i: at a foot point
    ``ρ_i·ρ'_i = 0``, and ``ds_i/dc`` is ``−ρ'_iᵀ J_i / |ρ'_i|²`` up to a term in
    ``ρ_i·∂ρ'_i/∂c`` that vanishes with the residual (Kaufman's approximation, so the
    iteration converges quadratically to an exact fit and linearly otherwise).
    """
    rows = lay.rows
    best = {"cost": np.inf, "s": s0.copy()}
    last = {"z": None}

    def at(z):  # jac(z) follows fun(z) at the same z: project once
        if last["z"] is not None and np.array_equal(z, last["z"]):
            return last["value"]
        ctrl, w = lay.unpack(z, ctrl0, w0)
        value = ctrl, w, project(prob, ctrl, w, best["s"], lay.moving)
        last.update(z=z.copy(), value=value)
        return value

    def fun(z):
        try:
            ctrl, w, s = at(z)
        except ValueError:  # outside the motion's domain
            return np.full(3 * rows.size, _BIG)
        r = _resid(prob, lay, ctrl, w, s)
        cost = float(r @ r)
        if cost < best["cost"]:
            best.update(cost=cost, s=s)
        return r

    def jac(z):
        try:
            ctrl, w, s = at(z)
        except ValueError:  # outside the motion's domain, as in fun
            return np.zeros((3 * rows.size, z.size))
        jc = _jac(prob, lay, ctrl, w, s).reshape(rows.size, 3, -1)
        sq = np.sqrt(prob.omega[rows])
        m, d1 = prob.spec.motion(ctrl, w, s[rows], order=1)
        tangent = d1 * np.stack([sq, sq, sq * prob.metric.dtheta(m, prob.poses[rows])], 1)
        tangent[(rows == 0) | (rows == prob.poses.shape[0] - 1)] = 0.0  # ends keep 0 and 1
        tt = np.maximum(np.sum(tangent * tangent, axis=1), 1e-300)
        proj = np.einsum("kc,kcj->kj", tangent, jc) / tt[:, None]
        return (jc - tangent[:, :, None] * proj[:, None, :]).reshape(3 * rows.size, -1)

    return fun, jac, best


def run(prob, *, fit_weights: bool, free_ends: bool, refine: bool, start=None):
    """Fit the controls at the initial parameters, then (``refine``) with every pose at
    its foot point. ``start = (ctrl, w, s)`` replaces the linear start fit (a second
    start, e.g. another metric's solution). Returns ``ctrl, w, s, evaluations``."""
    count = prob.spec.knots.shape[0] - prob.spec.degree - 1
    n = prob.poses.shape[0]
    lay = _Layout(count, n, free_ends=free_ends, fit_weights=fit_weights)
    # only a start when the parameters are refined next: no need to converge to round-off
    first_tol = _START_TOL if refine and count < n else _TOL
    if start is None:
        ctrl, w, s = initial_controls(prob, lay), prob.weights / prob.weights[0], prob.s
    else:
        ctrl, w, s = (np.array(v, dtype=np.float64) for v in start)
    ctrl, w, s, nfev = _lsq(prob, lay, ctrl, w / w[0], s.copy(), first_tol)
    obj = objective(prob, ctrl, w, s)
    scale = float(np.sum(prob.omega)) * max(1.0, float(np.abs(prob.poses[:, :2]).max())) ** 2
    if not refine or count == n or obj <= 1e-30 * scale:
        return ctrl, w, s, nfev
    fun, jac, best = _reduced_fns(prob, lay, ctrl, w, s)
    z0 = lay.pack(ctrl, w)
    lo, hi = lay.bounds()
    res = _least_squares(prob, fun, jac, z0, lo, hi, _TOL)
    c2, w2 = lay.unpack(res.x, ctrl, w)
    try:
        s2 = project(prob, c2, w2, best["s"], lay.moving)
        better = objective(prob, c2, w2, s2) <= obj
    except ValueError:  # the refined weights left the motion's domain: keep the start
        better = False
    if better:
        ctrl, w, s = c2, w2, s2
    return ctrl, w, s, nfev + int(res.nfev)


def _least_squares(prob, fun, jac, z0, lo, hi, tol):
    """scipy's trust-region least squares as every fit here calls it: the exact
    Jacobian unless the problem asks for scipy's 2-point differences."""
    return least_squares(
        fun,
        z0,
        jac=jac if prob.jacobian == "exact" else "2-point",
        bounds=(lo, hi),
        method="trf",
        x_scale="jac",
        ftol=tol,
        xtol=tol,
        gtol=tol,
        max_nfev=100 + 10 * z0.size,
    )
