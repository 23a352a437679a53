"""Playback in pymunk: collision detection between samples, and a physics pass for props.

Movers are **kinematic** bodies made of their convex pieces; obstacles are static
shapes; props are dynamic bodies that the movers push. Every mover moves on the
common parameter ``s ∈ [0, 1]`` (simulated time is ``s × duration``).

Detection (:func:`detect_contacts`) misses no contact deeper than the tolerance,
whatever the sample count, *proven* for tracks that carry a ``speed_bound`` (the
pipeline's movers) under the assumptions of docs/math.md ("Guarantees between
samples": IEEE 754 doubles, the libm's cos/sin accuracy, pymunk's query distances up
to its nudges); for a track without one it rests on an estimate:

* Between two parameters ``a < b`` every point of a body travels at most ``δ``
  (:mod:`.bound`: proven from the track's ``speed_bound``, else the chord-sum
  estimate :func:`path_bound`). A signed distance ``d`` to anything
  else then changes by at most ``δ`` (by ``δ_i + δ_j`` between two movers), so
  on ``[a, b]`` it stays above ``(d(a) + d(b) − δ) / 2``.
* One ``Space.shape_query`` per sample and convex piece, with the pieces grown by
  ``R ≥ δ/2`` (:mod:`.query`, with pymunk's traps), proves both neighbouring
  steps clear when it finds nothing; whatever it does find comes with its exact
  distance. Only steps where the bound fails are bisected (:mod:`.refine`).
* Contact intervals are located by bisection in ``s`` and the deepest point of
  each by branch and bound plus a polish (:mod:`.intervals`).
* The clearance, the minimum of the signed distance over the whole motion, has
  its own branch and bound on the same lower bound (:mod:`.clearance`).

The physics pass (:func:`simulate_props`, :mod:`.props`) steps the space with the
props added. The modules: :mod:`.records` (Track and the results), :mod:`.checks`,
:mod:`.bound`, :mod:`.space`, :mod:`.query`, :mod:`.points`, :mod:`.refine`,
:mod:`.intervals`, :mod:`.clearance`, :mod:`.detect`, :mod:`.props`, :mod:`.culling`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from shapemotion import model
from shapemotion.sim.bound import path_bound
from shapemotion.sim.checks import check_limits, check_track
from shapemotion.sim.culling import CULL_MIN, near_obstacles
from shapemotion.sim.detect import detect_contacts, run_detection
from shapemotion.sim.props import physics_steps, simulate, simulate_props
from shapemotion.sim.records import (
    Clearance,
    Contact,
    MoverCollision,
    PlaybackResult,
    PropResult,
    Scene,
    Track,
)
from shapemotion.sim.space import build, build_space

__all__ = [
    "Clearance",
    "Contact",
    "MoverCollision",
    "PlaybackResult",
    "PropResult",
    "Scene",
    "Track",
    "build_space",
    "check_limits",
    "detect_contacts",
    "path_bound",
    "physics_steps",
    "play",
    "simulate_props",
]


def play(
    tracks: Sequence[Track],
    obstacles: Sequence[model.Obstacle] = (),
    props: Sequence[model.Prop] = (),
    playback: model.Playback | None = None,
    *,
    observer: Callable[[int, float, Scene], None] | None = None,
) -> PlaybackResult:
    """Detect every mover's contacts, then push the props in a physics pass.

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
    prop_results, steps = simulate(tracks, checked, obstacles, props, playback, observer, scene)
    return PlaybackResult(movers=movers, props=prop_results, steps=steps)
