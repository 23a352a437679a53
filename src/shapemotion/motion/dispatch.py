"""One entry point for every motion kind, for callers that read the kind from data."""

from __future__ import annotations

import numpy as np

from shapemotion.errors import InputError
from shapemotion.motion import _engine
from shapemotion.motion._checks import check_control, check_frame, check_order
from shapemotion.motion.interpolants import check_e, check_s
from shapemotion.motion.kinds import ARGUMENTS, BUILTIN_KINDS, kind_row

__all__ = ["KINDS", "motion_poses"]

#: Motion kinds that ship with shapemotion, as a scenario names them (the table,
#: ``motion.kinds``, also holds registered ones).
KINDS = BUILTIN_KINDS


def motion_poses(
    kind: str,
    control,
    s,
    *,
    e,
    weights=None,
    frame: str = "start",
    degree: int = 3,
    knots=None,
    tangents=None,
    order: int = 0,
):
    """Poses (and derivatives) of a motion of any kind in the table (``motion.kinds``).

    Parameters
    ----------
    kind : str
        ``"bezier"``: :func:`casteljau` (``weights``), ``"bspline"``: :func:`bspline`
        (``weights``, ``degree``, ``knots``), ``"through"``: :func:`through` (``control``
        are keyframes; ``tangents``), or a registered kind. Arguments that a kind does
        not use must be left at their defaults.
    control, s, e, frame, order
        As for the function of that kind.

    Returns
    -------
    ndarray
        What the function of that kind returns.

    Examples
    --------
    >>> motion_poses("bezier", [[0, 0, 0], [2, 0, 0]], 0.5, e=0.5).tolist()
    [1.0, 0.0, 0.0]
    """
    row = kind_row(kind)
    given = {"weights": weights, "degree": degree, "knots": knots, "tangents": tangents}
    for name, value in given.items():
        if name not in row.arguments and _given(value, ARGUMENTS[name]):
            raise InputError(f"{name}: not used by motion kind {kind!r}, got {value!r}")
    ctrl = check_control(control, row.control_name)
    e = check_e(e)
    frame = check_frame(frame)
    resolved = row.resolve(ctrl, e=e, frame=frame, **{a: given[a] for a in row.arguments})
    order = check_order(order)
    scalar = np.ndim(s) == 0
    s_arr = check_s(s)
    out = row.evaluate(ctrl, s_arr, e=e, frame=frame, order=order, **resolved)
    return _engine.shaped(out, scalar, order)


def _given(value, default) -> bool:
    return value is not None if default is None else value != default
