"""Checks at the boundary of playback: tracks, their poses, and the scene's size limits."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from shapemotion import model
from shapemotion._validate import number
from shapemotion.errors import InputError, LimitError
from shapemotion.sim.records import Track

__all__ = ["check_limits", "check_track", "track_poses"]


def check_track(t: Track) -> tuple[tuple[np.ndarray, ...], float]:
    """Validated pieces (float64) and the r_max actually used.

    Raises
    ------
    TypeError, ValueError
        Naming the mover and the field (pieces, r_max, samples, tolerance, poses_at).
    """
    if not isinstance(t, Track):
        raise TypeError(f"tracks: expected Track, got {type(t).__name__}")
    if not t.pieces:
        raise InputError(f"mover {t.name!r}: no convex pieces")
    pieces = []
    for k, p in enumerate(t.pieces):
        a = np.asarray(p, dtype=np.float64)
        if a.ndim != 2 or a.shape[1] != 2 or len(a) < 3 or not np.all(np.isfinite(a)):
            raise InputError(
                f"mover {t.name!r}: piece {k} must be (K >= 3, 2) finite, got shape {a.shape}"
            )
        pieces.append(a)
    r = number(t.r_max, f"mover {t.name!r}: r_max", positive=True)
    # A too small r_max would break the motion bound: trust the vertices.
    r = max(r, max(float(np.hypot(p[:, 0], p[:, 1]).max()) for p in pieces))
    if isinstance(t.samples, bool) or not isinstance(t.samples, int | np.integer):
        raise InputError(f"mover {t.name!r}: samples must be an integer, got {t.samples!r}")
    if not 2 <= t.samples <= model.LIMITS["samples"]:
        raise InputError(
            f"mover {t.name!r} has {t.samples} samples; it needs at least 2 "
            f"and the limit is {model.LIMITS['samples']}"
        )
    number(t.tolerance, f"mover {t.name!r}: tolerance", positive=True)
    if not callable(t.poses_at):
        raise TypeError(f"mover {t.name!r}: poses_at must be callable")
    return tuple(pieces), r


def track_poses(t: Track, s: np.ndarray) -> np.ndarray:
    """``t.poses_at(s)`` checked: (K, 3) float64, finite.

    Every pose playback uses goes through here, so a motion that breaks down
    mid-run is reported with the mover's name and the parameter.
    """
    s = np.asarray(s, dtype=np.float64)
    p = np.asarray(t.poses_at(s), dtype=np.float64)
    if p.shape != (len(s), 3):
        raise InputError(
            f"mover {t.name!r}: poses_at returned shape {p.shape} "
            f"for {len(s)} parameters; expected ({len(s)}, 3)"
        )
    if not np.all(np.isfinite(p)):
        k = int(np.flatnonzero(~np.all(np.isfinite(p), axis=1))[0])
        raise InputError(
            f"mover {t.name!r}: poses_at gave a non-finite pose {p[k].tolist()} at s = {s[k]!r}"
        )
    return p


def _shape_vertices(shape) -> int:
    if isinstance(shape, model.PolygonShape):
        return len(shape.vertices)
    if isinstance(shape, model.Ellipse):
        return int(shape.segments)
    return 0


def check_limits(
    tracks: Sequence[Track],
    obstacles: Sequence[model.Obstacle] = (),
    props: Sequence[model.Prop] = (),
    playback: model.Playback | None = None,
) -> None:
    """Refuse a scene beyond :data:`shapemotion.model.LIMITS`, cheaply (counts only).

    Raises
    ------
    ValueError
        Naming the count and the limit. Static convex pieces are counted later,
        by :func:`~shapemotion.sim.build_space`, as they are made.
    """
    lim = model.LIMITS
    if len(obstacles) > lim["obstacles"]:
        raise LimitError(
            f"scenario has {len(obstacles)} obstacles; the limit is "
            f"{lim['obstacles']} (pymunk becomes unstable with very many "
            f"static shapes)"
        )
    if len(tracks) > lim["movers"]:
        raise LimitError(f"scenario has {len(tracks)} movers; the limit is {lim['movers']}")
    if len(props) > lim["props"]:
        raise LimitError(f"scenario has {len(props)} props; the limit is {lim['props']}")
    for kind, items in (("obstacle", obstacles), ("prop", props)):
        for it in items:
            n = _shape_vertices(it.shape)
            key = "segments" if isinstance(it.shape, model.Ellipse) else "vertices"
            if n > lim[key]:
                raise LimitError(f"{kind} {it.name!r} has {n} {key}; the limit is {lim[key]}")
    if playback is not None:
        number(playback.duration, "playback.duration", positive=True)
        if playback.steps is not None:
            st = playback.steps
            if isinstance(st, bool) or not isinstance(st, int | np.integer) or st < 1:
                raise InputError(f"playback.steps: must be an integer >= 1, got {st!r}")
            if st > lim["steps"]:
                raise LimitError(f"playback has {st} steps; the limit is {lim['steps']}")
