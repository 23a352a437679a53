"""A C¹ shape-dependent motion through keyframes: one cubic casteljau segment per pair.

Segment j runs from keyframe j to keyframe j+1 over ``s ∈ [j/m, (j+1)/m]`` as a degree-3
:func:`casteljau` motion in the local parameter ``u = m·s − j``. Its two inner control
poses are solved in closed form so that its end derivatives ``dP/du`` equal the tangents
prescribed at its keyframes (docs/math.md, "Motion through keyframes"):

    P'(0) = 3·(κ_x Δx_01, κ_y Δy_01, Δθ_01),  P'(1) = 3·(λ_x Δx_23, λ_y Δy_23, Δθ_23)

with, for c = (1 − e²) sin²(Δθ/2), ``κ_x = e/√(e²+c)``, ``κ_y = 1/√(1−c)``,
``λ_x = (e²+2c)/(e²+c)``, ``λ_y = (1−2c)/(1−c)``, the Δ taken along the axes of the
blending frame. Equal tangents on both sides of a join make the motion C¹ in s.
"""

from __future__ import annotations

import numpy as np

from shapemotion import model
from shapemotion.errors import InputError
from shapemotion.motion import _engine
from shapemotion.motion._checks import check_control, check_frame, check_order, check_pose_limits
from shapemotion.motion.interpolants import check_e, check_s
from shapemotion.motion.poses import as_poses, relative

__all__ = [
    "catmull_rom_tangents",
    "segment_controls",
    "through",
    "through_arguments",
    "through_jets",
]

#: |λ_y| below this makes the end derivative's V component uncontrollable: the inner
#: control pose would go to infinity (c = 1/2, an end turn of 90°/√(1−e²) per third).
LAMBDA_Y_MIN = 1e-6


def catmull_rom_tangents(keyframes: np.ndarray) -> np.ndarray:
    """Catmull–Rom tangents ``dP/du`` per keyframe on the uniform parametrisation.

    ``(P_{i+1} − P_{i−1})/2`` inside, ``P_1 − P_0`` and ``P_m − P_{m−1}`` at the ends,
    in segment-local units (per unit of u, i.e. per keyframe step).

    Examples
    --------
    >>> catmull_rom_tangents(np.array([[0., 0, 0], [1, 2, 0], [4, 0, 1]])).tolist()
    [[1.0, 2.0, 0.0], [2.0, 0.0, 0.5], [3.0, -2.0, 1.0]]
    """
    k = np.asarray(keyframes, dtype=np.float64)
    tan = np.empty_like(k)
    tan[0] = k[1] - k[0]
    tan[-1] = k[-1] - k[-2]
    tan[1:-1] = 0.5 * (k[2:] - k[:-2])
    return tan


def _rot(phi, vec):
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([c * vec[..., 0] - s * vec[..., 1], s * vec[..., 0] + c * vec[..., 1]], -1)


def _inner_offset(tangent, phi, gains):
    """``R(φ)·diag(1/(3g_x), 1/(3g_y))·R(−φ)·T_xy``: the inner pose's offset, in world."""
    along = _rot(-phi, tangent[..., :2])
    return _rot(phi, along / (3.0 * gains))


def segment_controls(keyframes, tangents, e, frame):
    """The four control poses of every segment, shape (m, 4, 3), in world coordinates.

    Solves the end-derivative equations of the module docstring: θ first (the θ
    derivative needs no frame), then x and y along the blending frame's axes.
    """
    k0, k1 = keyframes[:-1], keyframes[1:]
    t0, t1 = tangents[:-1], tangents[1:]
    e2 = e * e
    q = 1.0 - e2
    th1 = k0[:, 2] + t0[:, 2] / 3.0
    th2 = k1[:, 2] - t1[:, 2] / 3.0
    c_start = q * np.sin(0.5 * (th1 - k0[:, 2])) ** 2
    c_end = q * np.sin(0.5 * (k1[:, 2] - th2)) ** 2
    kappa = np.stack([np.sqrt(e2 / (e2 + c_start)), np.sqrt(1.0 / (1.0 - c_start))], -1)
    lam = np.stack([(e2 + 2 * c_end) / (e2 + c_end), (1 - 2 * c_end) / (1 - c_end)], -1)
    bad = np.abs(lam[:, 1]) < LAMBDA_Y_MIN
    if bad.any():
        j = int(np.argmax(bad))
        raise InputError(
            f"tangents[{j + 1}]: the turn {np.rad2deg(t1[j, 2]):.6g} deg/step at the end of "
            f"segment {j} makes f_y'(1) vanish (c = 1/2), so no inner pose gives that "
            f"tangent; change the tangent's angle or e"
        )
    if frame == "world":
        phi0 = phi1 = np.zeros(len(k0))
    elif frame == "start":
        phi0 = phi1 = k0[:, 2]  # casteljau's "start": the segment's first control pose
    else:
        # "pair": at u = 0 the blend is in the first pose's frame, at u = 1 in the
        # frame of the last-but-one control pose (docs/math.md).
        phi0, phi1 = k0[:, 2], th2
    q1 = k0[:, :2] + _inner_offset(t0, phi0, kappa)
    q2 = k1[:, :2] - _inner_offset(t1, phi1, lam)
    ctrl = np.stack([k0, np.column_stack([q1, th1]), np.column_stack([q2, th2]), k1], axis=1)
    return ctrl


def _check_tangents(tangents, count):
    tan = as_poses(tangents, "tangents", allow_single=False)
    if tan.shape[0] != count:
        raise InputError(f"tangents: expected {count} rows (one per keyframe), got {tan.shape}")
    check_pose_limits(tan, "tangents")
    return tan


def through(keyframes, s, *, e, frame: str = "start", tangents=None, order: int = 0):
    """A C¹ shape-dependent motion through keyframes (piecewise cubic casteljau).

    Parameters
    ----------
    keyframes : array_like, shape (m+1, 3)
        Poses ``(x, y, theta)`` of the principal frame that the motion passes through,
        keyframe i at ``s = i/m``; m+1 ≥ 2. Limits as for :func:`casteljau`.
    s : float or array_like, shape (K,)
        Motion parameter(s) in [0, 1].
    e : float
        Shape ratio ``b/a``, in (0, 1].
    frame : {"start", "world", "pair"}
        The blending frame of every segment's casteljau (for "start": the segment's
        first keyframe).
    tangents : array_like, shape (m+1, 3), optional
        ``dP/du`` at each keyframe in segment-local units (``dP/ds = m·dP/du``).
        Default :func:`catmull_rom_tangents`.
    order : {0, 1, 2}
        Also return exact derivatives w.r.t. s. The first is continuous at every join;
        at a join the second is that of the segment to the right (of the last at s = 1).

    Returns
    -------
    ndarray, shape (K, 3) or (3,) for order 0; (order+1, K, 3) or (order+1, 3) otherwise.

    Examples
    --------
    >>> keys = [[0, 0, 0], [4, 1, 0.5], [8, 0, 1.0]]
    >>> through(keys, [0.0, 0.5, 1.0], e=0.2).round(6).tolist()
    [[0.0, 0.0, 0.0], [4.0, 1.0, 0.5], [8.0, 0.0, 1.0]]
    """
    keys = check_control(keyframes, "keyframes")
    e = check_e(e)
    frame = check_frame(frame)
    order = check_order(order)
    args = through_arguments(keys, e=e, frame=frame, tangents=tangents)
    scalar = np.ndim(s) == 0
    s_arr = check_s(s)
    out = through_jets(keys, s_arr, e=e, frame=frame, order=order, **args)
    return _engine.shaped(out, scalar, order)


def through_arguments(keys: np.ndarray, *, e: float, frame: str, tangents=None) -> dict:
    """The validated keyword arguments of :func:`through_jets` (tangents: None stays None,
    for :func:`catmull_rom_tangents`); refuses tangents that no inner pose can give."""
    tan = None if tangents is None else _check_tangents(tangents, keys.shape[0])
    _segments(keys, tan, e, frame)
    return {"tangents": tan}


def _segments(keys, tan, e, frame):
    """Every segment's four control poses (m, 4, 3), their limits checked."""
    if tan is None:
        tan = catmull_rom_tangents(keys)
    with np.errstate(all="ignore"):
        ctrl = segment_controls(keys, tan, e, frame)
    # The inner poses are control poses like any other: the same limits apply to them.
    far = ~(np.abs(ctrl[..., :2]) <= model.LIMITS["abs_value"]).all(axis=(1, 2))
    if far.any():
        j = int(np.argmax(far))
        raise InputError(
            f"tangents[{j}]: segment {j} needs inner control poses beyond "
            f"{model.LIMITS['abs_value']:g} in magnitude for these tangents and e = {e:g}"
        )
    return ctrl


def through_jets(keys, s, *, e, frame, order, tangents) -> np.ndarray:
    """:func:`through` on validated arguments: shape ``(order+1, K, 3)`` for s of (K,)."""
    m = keys.shape[0] - 1
    ctrl = _segments(keys, tangents, e, frame)
    local = relative(ctrl[:, :1], ctrl) if frame == "start" else ctrl
    comps = [np.ascontiguousarray(local[:, :, c].T) for c in range(3)]  # (4, m) each
    ones = np.ones((4, 1))

    def block(sb, lo):
        seg = np.minimum((sb * m).astype(np.intp), m - 1)
        alpha = [sb * m - seg, float(m), None][: order + 1]
        x, y, th = (np.take(c, seg, axis=1) for c in comps)
        jets = _engine.run(
            x,
            y,
            th,
            ones,
            lambda level: alpha,
            e * e,
            pair_frame=frame == "pair",
            order=order,
            where=lambda r, i, j: ((i, i + 1), None),
            s=sb,
        )
        base = keys[seg] if frame == "start" else None
        return _engine.assemble(jets, base, order)

    out = _engine.chunked(s, order, block)
    return _engine.checked(out, s, (keys[0], keys[-1]), "through")
