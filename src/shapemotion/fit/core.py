"""Fit a shape-dependent motion to given poses in the object norm (Eq. 5).

The objective is ``Σ_i ω_i D²(M(s_i), P_i)`` over the given poses ``P_i`` with weights
``ω_i``, where ``D² = d² + (a² + b²) sin²(Δθ/2)`` is the mean squared displacement of the
body's points (Eq. 5) and ``M`` the motion (:func:`~shapemotion.motion.bspline` or
:func:`~shapemotion.motion.casteljau`). Written as a least-squares problem, pose i
contributes the three residuals ``sqrt(ω_i)·(dx, dy, k2·sin(Δθ/2))`` with
``k2 = sqrt(a² + b²)``, whose squares sum to ``ω_i D²``. docs/fit.md has the details.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from shapemotion import model
from shapemotion.errors import InputError
from shapemotion.fit import solve
from shapemotion.fit.params import averaged_knots, parameters
from shapemotion.model import DEFAULTS
from shapemotion.motion import bspline, casteljau, shape_distance
from shapemotion.motion.bspline import check_knots
from shapemotion.motion.interpolants import check_e
from shapemotion.motion.poses import as_poses

__all__ = ["KINDS", "METRICS", "FitResult", "fit_motion"]

KINDS = ("bezier", "bspline")
#: "object": Eq. (5); "xytheta": plain ``dx² + dy² + (angle_scale·dθ)²``.
METRICS = ("object", "xytheta")


def _max(v) -> float:
    return float(np.max(v))


def _rms(v) -> float:
    return float(np.sqrt(np.mean(np.square(v))))


@dataclass(frozen=True, eq=False)
class FitResult:
    """A fitted motion and how well it matches the given poses.

    Arrays: ``control`` (n+1, 3) principal-frame control poses (radians); ``weights``
    (n+1,); ``knots`` (n+p+2,) for both kinds (Bézier: n+1 zeros and n+1 ones);
    ``params`` (N,) the parameters s_i of the given poses; ``fitted`` (N, 3) the motion
    at them; ``residual_norm`` (N,) the object-norm distance D_i (Eq. 5, whatever
    metric was fitted), ``residual_position`` (N,) the centroid distance,
    ``residual_deg`` (N,) the angle error in degrees. ``baseline`` is the same fit in
    the unit-weight (x, y, θ) metric, for comparison (None if not computed).
    """

    kind: str
    degree: int
    control: np.ndarray
    weights: np.ndarray
    knots: np.ndarray
    e: float
    frame: str
    a: float
    b: float
    metric: str
    params: np.ndarray
    fitted: np.ndarray
    residual_norm: np.ndarray
    residual_position: np.ndarray
    residual_deg: np.ndarray
    objective: float
    evaluations: int
    baseline: FitResult | None = None
    #: what the fit had to give up, in words (e.g. weights kept because fitted ones
    #: made a denominator vanish between the given poses)
    notes: tuple[str, ...] = ()

    # max and RMS of each residual: max_norm, rms_norm, max_position, ... (floats)
    max_norm = property(lambda self: _max(self.residual_norm))
    rms_norm = property(lambda self: _rms(self.residual_norm))
    max_position = property(lambda self: _max(self.residual_position))
    rms_position = property(lambda self: _rms(self.residual_position))
    max_deg = property(lambda self: _max(self.residual_deg))
    rms_deg = property(lambda self: _rms(self.residual_deg))

    def poses_at(self, s, order: int = 0) -> np.ndarray:
        """The fitted motion at s (shape as :func:`~shapemotion.motion.bspline`)."""
        return _Spec.of(self).motion(self.control, self.weights, s, order)


@dataclass(frozen=True)
class _Spec:
    """What stays fixed during a fit."""

    kind: str
    degree: int
    knots: np.ndarray = field(repr=False)
    e: float
    frame: str

    @staticmethod
    def of(res: FitResult) -> _Spec:
        return _Spec(res.kind, res.degree, res.knots, res.e, res.frame)

    def motion(self, ctrl, w, s, order=0):
        if self.kind == "bezier":
            return casteljau(ctrl, s, e=self.e, weights=w, frame=self.frame, order=order)
        return bspline(
            ctrl,
            s,
            e=self.e,
            weights=w,
            degree=self.degree,
            knots=self.knots,
            frame=self.frame,
            order=order,
        )


@dataclass(frozen=True)
class _Metric:
    """Per-pose residual vectors ρ and their s-derivatives for one metric."""

    name: str
    angle: float  # k2 = sqrt(a² + b²) for "object", angle_scale for "xytheta"

    def rho(self, m, p):
        d = m[..., 2] - p[:, 2]
        third = self.angle * (np.sin(0.5 * d) if self.name == "object" else d)
        return np.stack([m[..., 0] - p[:, 0], m[..., 1] - p[:, 1], third], axis=-1)

    def dtheta(self, m, p):
        """d ρ_θ / d θ_motion."""
        if self.name == "object":
            return 0.5 * self.angle * np.cos(0.5 * (m[:, 2] - p[:, 2]))
        return np.full(m.shape[0], self.angle)

    def jets(self, jet, p):
        """ρ, ρ', ρ'' from the motion's jet ``(3, K, 3)``."""
        m, d1, d2 = jet
        r = self.rho(m, p)
        r1, r2 = d1.copy(), d2.copy()
        if self.name == "object":
            half = 0.5 * (m[:, 2] - p[:, 2])
            c, s = np.cos(half), np.sin(half)
            r1[:, 2] = self.angle * 0.5 * c * d1[:, 2]
            r2[:, 2] = self.angle * (0.5 * c * d2[:, 2] - 0.25 * s * d1[:, 2] ** 2)
        else:
            r1[:, 2] *= self.angle
            r2[:, 2] *= self.angle
        return r, r1, r2


def fit_motion(
    poses,
    *,
    a,
    b,
    kind: str = "bspline",
    degree: int = 3,
    controls=None,
    e=None,
    frame: str = "start",
    fit_weights: bool = False,
    parametrize: str = "objectnorm",
    params=None,
    pose_weights=None,
    free_ends: bool = False,
    knots=None,
    weights=None,
    metric: str = "object",
    angle_scale: float = 1.0,
    refine=None,
    compare: bool = True,
    jacobian: str = "exact",
) -> FitResult:
    """Fit a shape-dependent motion through or near given poses in the object norm.

    Parameters
    ----------
    poses : array_like, shape (N, 3)
        Given principal-frame poses ``(x, y, theta)``, radians, in order.
    a, b : float
        Semi-axes of the body's inertia ellipse, ``a ≥ b > 0`` (they define Eq. 5).
    kind, degree : {"bspline", "bezier"}, int
        The motion; a Bézier motion's degree is ``controls − 1``.
    controls : int, optional
        Control poses, ``degree + 1 ≤ controls ≤ N``. Default: N for a B-spline (it
        interpolates), ``degree + 1`` for a Bézier motion.
    e, frame
        As for :func:`~shapemotion.motion.bspline`; e defaults to ``b / a``.
    fit_weights : bool
        Also fit the weights (``weights[0]`` stays 1: only ratios matter).
    parametrize : {"objectnorm", "chord", "uniform", "given"}
        Initial parameters: cumulative object-norm distance (Eq. 5), cumulative
        ``sqrt(dx² + dy² + dθ²)``, even, or ``params``.
    params : array_like, shape (N,), optional
        Strictly increasing parameters in [0, 1], for "given".
    pose_weights : array_like, shape (N,), optional
        Positive weights ω_i of the given poses (default 1).
    free_ends : bool
        Fit the first and last poses like the others instead of matching them exactly.
    knots : array_like, optional
        Fixed B-spline knots; default placed from the initial parameters
        (:func:`~shapemotion.fit.params.averaged_knots`).
    weights : array_like, shape (controls,), optional
        Motion weights (fixed, or the start for ``fit_weights``); default 1.
    metric, angle_scale : {"object", "xytheta"}, float
        Eq. (5), or ``dx² + dy² + (angle_scale·dθ)²`` (angle_scale 1: unit weights).
    refine : bool, optional
        After a fit at the initial parameters, fit again with every pose at its foot
        point on the trial motion (Newton on s_i with the motion's exact s-derivatives,
        at every evaluation) while the objective falls. Default: unless "given".
    compare : bool
        Also fit in the unit-weight (x, y, θ) metric (``baseline``, chord parameters),
        and use its solution as a second start of this fit (keeping the better).
    jacobian : {"exact", "2-point"}
        Forward mode through the recursion, or scipy's finite differences (to measure).

    Returns
    -------
    FitResult

    Raises
    ------
    ValueError
        Bad arguments, naming the argument and value (``poses[i]`` for a duplicate).

    Examples
    --------
    >>> th = np.linspace(0, 1, 9)
    >>> poses = np.stack([4 * th, np.sin(3 * th), 0.8 * th], axis=1)
    >>> res = fit_motion(poses, a=2.0, b=0.2, controls=5, compare=False)
    >>> res.control.shape, bool(res.rms_norm < 0.01)
    ((5, 3), True)
    """
    same = {
        "kind": kind,
        "degree": degree,
        "controls": controls,
        "e": e,
        "frame": frame,
        "params": params,
        "pose_weights": pose_weights,
        "knots": knots,
        "weights": weights,
        "jacobian": jacobian,
    }
    prob = _setup(
        poses, a=a, b=b, parametrize=parametrize, metric=metric, angle_scale=angle_scale, **same
    )
    if not free_ends and (prob.s[0] != 0.0 or prob.s[-1] != 1.0):
        i = 0 if prob.s[0] != 0.0 else prob.s.shape[0] - 1
        raise InputError(
            f"params[{i}]: must be {0 if i == 0 else 1} when the end poses are "
            f"matched exactly (free_ends=False), got {prob.s[i]:g}"
        )
    refine = parametrize != "given" if refine is None else bool(refine)
    flags = {"fit_weights": bool(fit_weights), "free_ends": bool(free_ends), "refine": refine}
    res = _solve(prob, **flags)
    return _with_baseline(res, prob, flags, poses, a, b, parametrize, same) if compare else res


def _with_baseline(res, prob, flags, poses, a, b, parametrize, same) -> FitResult:
    """Add the unit-weight x, y, θ fit (chord parameters, "xytheta") as ``baseline``.

    The problem is not convex: the baseline's solution is also a second start of the
    object-norm fit, so the result never has a larger object-norm objective than it.
    """
    base = fit_motion(
        poses,
        a=a,
        b=b,
        fit_weights=flags["fit_weights"],
        free_ends=flags["free_ends"],
        parametrize="chord" if parametrize == "objectnorm" else parametrize,
        metric="xytheta",
        angle_scale=1.0,
        refine=flags["refine"],
        compare=False,
        **same,
    )
    alt = _solve(prob, **flags, start=(base.control, base.weights, base.params))
    best = alt if alt.objective < res.objective else res
    return replace(best, baseline=base, evaluations=res.evaluations + alt.evaluations)


@dataclass(frozen=True, eq=False)
class _Problem:
    poses: np.ndarray
    a: float
    b: float
    spec: _Spec
    s: np.ndarray
    omega: np.ndarray
    weights: np.ndarray
    metric: _Metric
    jacobian: str


def _setup(
    poses,
    *,
    a,
    b,
    kind,
    degree,
    controls,
    e,
    frame,
    parametrize,
    params,
    pose_weights,
    knots,
    weights,
    metric,
    angle_scale,
    jacobian,
) -> _Problem:
    p = as_poses(poses, "poses", allow_single=False)
    a, b = _axes(a, b)
    if kind not in KINDS:
        raise InputError(f"kind: must be one of {', '.join(KINDS)}, got {kind!r}")
    if metric not in METRICS:
        raise InputError(f"metric: must be one of {', '.join(METRICS)}, got {metric!r}")
    if jacobian not in ("exact", "2-point"):
        raise InputError(f"jacobian: must be 'exact' or '2-point', got {jacobian!r}")
    count, deg = _count_degree(kind, degree, controls, p.shape[0])
    e = b / a if e is None else check_e(e)
    s = parameters(p, parametrize, a=a, b=b, given=params)
    if kind == "bezier":
        t = np.concatenate([np.zeros(count), np.ones(count)])
    else:
        t = averaged_knots(s, count, deg) if knots is None else check_knots(knots, count, deg)
    omega = _positive(pose_weights, p.shape[0], "pose_weights")
    w = _positive(weights, count, "weights")
    angle = np.hypot(a, b) if metric == "object" else float(angle_scale)
    spec = _Spec(kind, deg, t, e, frame)
    spec.motion(np.zeros((count, 3)), w, 0.0)  # validates frame and weights up front
    return _Problem(p, a, b, spec, s, omega, w, _Metric(metric, angle), jacobian)


def _axes(a, b) -> tuple[float, float]:
    a, b = float(a), float(b)
    if not (np.isfinite(a) and np.isfinite(b) and 0 < b <= a):
        raise InputError(f"a, b: need finite a >= b > 0 (semi-axes), got a = {a}, b = {b}")
    return a, b


def _count_degree(kind, degree, controls, n) -> tuple[int, int]:
    if isinstance(degree, bool) or not isinstance(degree, int | np.integer) or degree < 1:
        raise InputError(f"degree: must be an integer >= 1, got {degree!r}")
    limit = model.LIMITS["control_poses"]
    if controls is None:
        count = n if kind == "bspline" else int(degree) + 1
    elif isinstance(controls, bool) or not isinstance(controls, int | np.integer):
        raise InputError(f"controls: must be an integer, got {controls!r}")
    else:
        count = int(controls)
    deg = count - 1 if kind == "bezier" else int(degree)
    if count < deg + 1 or count < 2:
        raise InputError(
            f"controls: degree {deg} needs at least {deg + 1} control poses, got {count}"
        )
    if n < count:
        raise InputError(f"poses: {count} control poses need at least {count} given poses, got {n}")
    if count > limit:
        raise InputError(
            f"controls: at most {limit} control poses (the scenario limit), "
            f"got {count}; give fewer controls"
        )
    return count, deg


def _positive(values, n: int, name: str) -> np.ndarray:
    if values is None:
        return np.ones(n)
    v = np.asarray(values, dtype=np.float64)
    if v.shape != (n,):
        raise InputError(f"{name}: expected {n} values, got shape {v.shape}")
    bad = ~(np.isfinite(v) & (v > 0))
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(f"{name}[{i}]: must be a finite number > 0, got {v[i]}")
    return v


def _evaluable(spec, ctrl, w) -> bool:
    """Whether the motion can be evaluated on the loader's denominator grid (so that
    its fit.toml loads and runs), not only at the given poses' parameters."""
    n = DEFAULTS["denominator_samples"]
    try:
        spec.motion(ctrl, w, np.arange(n) / (n - 1))
    except ValueError:  # a DenominatorError: a pole between the given poses
        return False
    return True


def _solve(prob: _Problem, *, fit_weights, free_ends, refine, start=None) -> FitResult:
    ctrl, w, s, nfev = solve.run(
        prob, fit_weights=fit_weights, free_ends=free_ends, refine=refine, start=start
    )
    notes: tuple[str, ...] = ()
    if fit_weights and not _evaluable(prob.spec, ctrl, w):
        # The fitted weights put a pole between the poses (f_y > 1 lets W cross zero):
        # fit again with the weights held, and say so.
        ctrl, w, s, more = solve.run(
            prob, fit_weights=False, free_ends=free_ends, refine=refine, start=start
        )
        nfev += more
        notes = (
            "the fitted weights made a rational denominator vanish between the given "
            "poses, so the weights were held at their start values",
        )
    spec = prob.spec
    m = spec.motion(ctrl, w, s)
    return FitResult(
        kind=spec.kind,
        degree=spec.degree,
        control=ctrl,
        weights=w,
        knots=spec.knots,
        e=spec.e,
        frame=spec.frame,
        a=prob.a,
        b=prob.b,
        metric=prob.metric.name,
        params=s,
        fitted=m,
        residual_norm=shape_distance(m, prob.poses, prob.a, prob.b),
        residual_position=np.hypot(*(m[:, :2] - prob.poses[:, :2]).T),
        residual_deg=np.abs(np.rad2deg(m[:, 2] - prob.poses[:, 2])),
        objective=solve.objective(prob, ctrl, w, s),
        evaluations=nfev,
        notes=notes,
    )
