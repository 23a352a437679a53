"""The denominator preflight: can a motion be evaluated everywhere on [0, 1]?

One check for every motion kind (Bézier, B-spline, through keyframes), used by the
loader (every mover and every ``[study]`` grid point), by
``shapemotion check`` / ``motion`` and by the optimiser before a candidate is run.

The rational denominators (running weights) of the weighted de Casteljau recursion
can cross zero between the reported samples: f_y exceeds 1 for large turns and
small e, so unequal weights can drive a running weight through zero (see the
paper, Eq. 25, and docs/math.md). A sign change is caught by evaluating on a grid
finer than the samples: at least ``DEFAULTS["denominator_samples"]`` evenly spaced
s, more where the mover has more samples.
"""

from __future__ import annotations

import numpy as np

from shapemotion.errors import DenominatorError, InputError
from shapemotion.geometry.shapes import body_frame
from shapemotion.model import DEFAULTS, Mover
from shapemotion.motion.dispatch import motion_poses
from shapemotion.motion.poses import compose

__all__ = ["motion_problem", "motion_settings", "mover_problem", "principal_control"]


def motion_settings(kind: str, weights, degree: int | None, knots) -> dict:
    """The keyword arguments of :func:`~shapemotion.motion.motion_poses` for a motion kind.

    ``"through"`` takes no weights: all-one weights (what a through mover carries in the
    model) are passed as None, any other weights raise ValueError. ``degree`` None is 3.

    >>> motion_settings("through", (1.0, 1.0), None, None)
    {'weights': None}
    >>> motion_settings("bspline", None, None, (0, 0, 0, 0, 1, 1, 1, 1))["degree"]
    3
    """
    if kind == "through":
        if weights is not None and any(float(w) != 1.0 for w in weights):
            raise InputError(
                f'motion "through" has no weights (its poses are keyframes); '
                f"leave them out or all 1, got {list(weights)}"
            )
        return {"weights": None}
    if kind == "bspline":
        return {
            "weights": weights,
            "degree": 3 if degree is None else int(degree),
            "knots": None if knots is None else tuple(knots),
        }
    return {"weights": weights}


def motion_problem(
    control,
    *,
    e: float,
    weights=None,
    frame: str = DEFAULTS["frame"],
    samples: int = 0,
    kind: str = "bezier",
    degree: int | None = None,
    knots=None,
) -> str | None:
    """What goes wrong evaluating a motion anywhere on [0, 1], or None if nothing does.

    Parameters
    ----------
    control : array_like, shape (n + 1, 3)
        Control poses in the body's **principal** frame, theta in radians
        (:func:`principal_control` gives them for a mover).
    e : float
        Shape ratio b/a in (0, 1].
    weights : sequence of float or None
        One per control pose; None means all 1.
    frame : str
        ``"start"``, ``"world"`` or ``"pair"``.
    samples : int
        The mover's sample count; the check uses ``max(samples,
        DEFAULTS["denominator_samples"])`` evenly spaced s.
    kind, degree, knots
        The motion kind (``"bezier"``, ``"bspline"``, ``"through"``) and, for a
        B-spline, its degree (None: 3) and knots (None: clamped uniform); see
        :func:`motion_settings`.

    Returns
    -------
    str or None
        A message without a field name, e.g. "the rational denominator of the y
        component vanishes (W = -0.2) when blending ...", "the motion is not finite
        everywhere (...)" or "cannot evaluate the motion: ..." for a bad argument.

    Examples
    --------
    >>> import numpy as np
    >>> ctrl = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, np.pi / 2]])
    >>> motion_problem(ctrl, e=0.5) is None
    True
    >>> motion_problem(ctrl, e=0.5, weights=[1, -1])[:30]
    'cannot evaluate the motion: we'
    """
    s = np.linspace(0.0, 1.0, max(int(samples), DEFAULTS["denominator_samples"]))
    try:
        with np.errstate(all="ignore"):
            out = motion_poses(
                kind, control, s, e=e, frame=frame, **motion_settings(kind, weights, degree, knots)
            )
    except DenominatorError as exc:
        return exc.message
    except ValueError as exc:
        return f"cannot evaluate the motion: {exc}"
    if not np.all(np.isfinite(out)):
        return "the motion is not finite everywhere (numbers too large or too small)"
    return None


def principal_control(mover: Mover) -> tuple[np.ndarray, float]:
    """A mover's control poses in its body's principal frame, and the body's own e.

    Raises
    ------
    ValueError
        For a degenerate body (from :func:`shapemotion.geometry.body_frame`).
    """
    bf = body_frame(mover.body)
    return compose(mover.poses_array, bf.ellipse.offset), float(bf.ellipse.e)


def mover_problem(
    mover: Mover, *, e: float | None = None, weights=None, frame: str | None = None
) -> str | None:
    """:func:`motion_problem` for a mover, with e, weights or frame changed if given.

    e defaults to the mover's own, else its body's (the inertia ellipse's b/a).

    Examples
    --------
    >>> from shapemotion.model import Box, Mover
    >>> plank = Mover("plank", Box((4.0, 0.4)), ((2, 4, 0), (20, 10, -1.0472)), (1.0, 1.0))
    >>> mover_problem(plank) is None
    True
    """
    control, e_body = principal_control(mover)
    if e is None:
        e = e_body if mover.e is None else mover.e
    return motion_problem(
        control,
        e=e,
        weights=mover.weights if weights is None else weights,
        frame=mover.frame if frame is None else frame,
        samples=mover.samples,
        kind=mover.motion,
        degree=mover.degree,
        knots=mover.knots,
    )
