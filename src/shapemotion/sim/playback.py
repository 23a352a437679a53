"""One playback: detection among the obstacles and movers, then the props pass."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace

from shapemotion import model
from shapemotion.sim.checks import check_limits, check_track
from shapemotion.sim.culling import CULL_MIN, near_obstacles
from shapemotion.sim.detect import run_detection, union_length
from shapemotion.sim.prop_contacts import PropTouch, merged_clearance
from shapemotion.sim.props import simulate
from shapemotion.sim.records import MoverCollision, PlaybackResult, Scene, Track
from shapemotion.sim.space import build

__all__ = ["play", "with_props"]


def play(
    tracks: Sequence[Track],
    obstacles: Sequence[model.Obstacle] = (),
    props: Sequence[model.Prop] = (),
    playback: model.Playback | None = None,
    *,
    observer: Callable[[int, float, Scene], None] | None = None,
) -> PlaybackResult:
    """Detect every mover's contacts, then push the props in a physics pass.

    A mover's contacts with the props (kind ``"prop"``) and its closest approach
    to one come from the physics pass (:mod:`.prop_contacts`) and join those of
    detection in its :class:`MoverCollision`.

    Parameters
    ----------
    tracks : sequence of Track
    obstacles : sequence of model.Obstacle
    props : sequence of model.Prop
    playback : model.Playback
        ``duration``, ``steps`` and ``gravity`` are used here; its relative
        ``tolerance`` is already in each Track's absolute tolerance.
    observer : callable, optional
        ``observer(k, s_k, scene)`` at k = 0 and after each physics step (only run
        with props).

    Returns
    -------
    PlaybackResult

    Raises
    ------
    ValueError
        Beyond :data:`shapemotion.model.LIMITS` (counted before any space is
        built), or for invalid tracks, shapes or settings.

    Examples
    --------
    >>> import numpy as np
    >>> from shapemotion.geometry import box_vertices
    >>> go = lambda s: np.outer(s, [2.0, 0.0, 0.0]) - [1.0, 0.0, 0.0]  # x from -1 to 1
    >>> t = Track("sq", (box_vertices(0.5, 0.5),), 0.36, go, 3, 1e-3)
    >>> r = play([t], [model.Obstacle("post", model.Circle((0.0, 1.0), 0.3))])
    >>> round(r.movers[0].clearance.min, 3)  # 1 − 0.25 − 0.3
    0.45
    """
    tracks = list(tracks)
    playback = model.Playback() if playback is None else playback
    check_limits(tracks, obstacles, props, playback)
    checked = [check_track(t) for t in tracks]
    if not props and len(obstacles) >= CULL_MIN and tracks:
        # props can be pushed anywhere, so only a scene without them is culled
        obstacles = near_obstacles(tracks, checked, list(obstacles))
    # one space for both passes: building 10,000 static shapes costs more than
    # detecting among them
    scene = build(tracks, checked, obstacles, (), (0.0, 0.0))
    movers = run_detection(tracks, checked, obstacles, scene)
    prop_results, steps, touches = simulate(
        tracks, checked, obstacles, props, playback, observer, scene
    )
    if touches:
        movers = tuple(with_props(m, t) for m, t in zip(movers, touches, strict=True))
    return PlaybackResult(movers=movers, props=prop_results, steps=steps)


def with_props(m: MoverCollision, touch: PropTouch) -> MoverCollision:
    """A mover's detection results with its prop contacts and clearance joined in."""
    cs = tuple(
        sorted(m.contacts + touch.contacts, key=lambda c: (c.s_start, c.s_end, c.kind, c.with_))
    )
    return replace(
        m,
        collided=bool(cs),
        first_contact_s=min(c.s_start for c in cs) if cs else None,
        contact_fraction=union_length([(c.s_start, c.s_end) for c in cs]),
        max_depth=max((c.max_depth for c in cs), default=0.0),
        contacts=cs,
        clearance=merged_clearance(m.clearance, touch),
    )
