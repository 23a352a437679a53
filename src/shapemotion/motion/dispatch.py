"""One entry point for every motion kind, for callers that read the kind from data."""

from __future__ import annotations

from shapemotion.errors import InputError
from shapemotion.motion.bspline import bspline
from shapemotion.motion.casteljau import casteljau
from shapemotion.motion.through import through

__all__ = ["KINDS", "motion_poses"]

#: Motion kinds, as a scenario names them.
KINDS = ("bezier", "bspline", "through")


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
    """Poses (and derivatives) of a motion of any kind.

    Parameters
    ----------
    kind : {"bezier", "bspline", "through"}
        :func:`casteljau` (``weights``), :func:`bspline` (``weights``, ``degree``,
        ``knots``) or :func:`through` (``control`` are keyframes; ``tangents``).
        Arguments that a kind does not use must be left at their defaults.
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
    common = {"e": e, "frame": frame, "order": order}
    if kind == "bezier":
        _unused(kind, degree=(degree, 3), knots=(knots, None), tangents=(tangents, None))
        return casteljau(control, s, weights=weights, **common)
    if kind == "bspline":
        _unused(kind, tangents=(tangents, None))
        return bspline(control, s, weights=weights, degree=degree, knots=knots, **common)
    if kind == "through":
        _unused(kind, weights=(weights, None), degree=(degree, 3), knots=(knots, None))
        return through(control, s, tangents=tangents, **common)
    raise InputError(f"kind: must be one of {', '.join(map(repr, KINDS))}, got {kind!r}")


def _unused(kind, **given):
    for name, (value, default) in given.items():
        changed = value is not None if default is None else value != default
        if changed:
            raise InputError(f"{name}: not used by motion kind {kind!r}, got {value!r}")
