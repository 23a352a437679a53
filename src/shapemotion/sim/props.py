"""The physics pass: step the space and let the kinematic movers push the props.

Each physics step ``s_k -> s_{k+1}`` (``dt = duration / steps``) is cut into
sub-steps so that no mover point moves more than a tenth of the thinnest prop
or mover piece per sub-step (at most 256): a fast mover cannot jump over a
crate, and a crate it hits overlaps it by little.

A mover's velocity in a sub-step ``s_u -> s_{u+1}``: with ``Track.velocity_at`` (the
pipeline gives it) the exact one at ``s_{u+1}``, ``d pose/ds · ds/dt`` with
``ds/dt = 1/duration``; without it the chord of the exact poses over the sub-step.
Chipmunk first moves every body by its velocity, then finds contacts and solves
their impulses, so the body is placed where that move lands exactly on the pose at
``s_{u+1}``: the props meet the mover at its exact pose *and* its exact velocity.
After ``space.step`` the pose is reset to the exact pose, so nothing drifts.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from shapemotion import geometry, model
from shapemotion.errors import InputError, LimitError
from shapemotion.sim.bound import chord_bound
from shapemotion.sim.checks import check_limits, check_track, track_poses
from shapemotion.sim.prop_contacts import prop_touches
from shapemotion.sim.records import PropResult, Scene, Track
from shapemotion.sim.space import (
    MOVER,
    PROP,
    add_props,
    build,
    min_width,
    place_at_start,
    prop_body,
)

__all__ = ["MAX_SUBSTEPS", "SUBSTEP_FRACTION", "physics_steps", "simulate", "simulate_props"]

#: A mover may move at most this fraction of the thinnest body per sub-step ...
SUBSTEP_FRACTION = 0.1
#: ... and never more than this many sub-steps per step.
MAX_SUBSTEPS = 256


def physics_steps(tracks: Sequence[Track], playback: model.Playback) -> int:
    """``playback.steps``, or ``max(max samples − 1, 200)``.

    >>> physics_steps([], model.Playback(steps=20))
    20
    """
    if playback.steps is not None:
        return int(playback.steps)
    return max(max((int(t.samples) for t in tracks), default=2) - 1, 200)


def simulate_props(
    tracks: Sequence[Track],
    obstacles: Sequence[model.Obstacle] = (),
    props: Sequence[model.Prop] = (),
    playback: model.Playback | None = None,
    *,
    observer: Callable[[int, float, Scene], None] | None = None,
) -> tuple[tuple[PropResult, ...], int]:
    """Step the physics and let the movers push the props.

    Sub-steps as in the module docstring. ``collision_slop`` is 1 % of the
    thinnest body (pymunk's default 0.1 ignores the scene's scale) and the
    solver runs 30 iterations.

    Parameters
    ----------
    tracks, obstacles, props : sequences
    playback : model.Playback, optional
        ``duration``, ``steps`` and ``gravity``.
    observer : callable, optional
        ``observer(k, s_k, scene)`` before the first step (k = 0) and after each
        step k = 1 .. steps.

    Returns
    -------
    props : tuple of PropResult
    steps : int

    Examples
    --------
    >>> from shapemotion.geometry import box_vertices
    >>> go = lambda s: np.outer(s, [4.0, 0.0, 0.0]) - [2.0, 0.0, 0.0]  # x from -2 to 2
    >>> t = Track("pusher", (box_vertices(0.5, 0.5),), 0.36, go, 101, 1e-3)
    >>> (crate,), steps = simulate_props([t], [], [model.Prop("c", model.Box((0.4, 0.4)))])
    >>> crate.touched_by_mover, crate.moved, steps
    (True, True, 200)
    """
    tracks = list(tracks)
    playback = model.Playback() if playback is None else playback
    check_limits(tracks, obstacles, props, playback)
    checked = [check_track(t) for t in tracks]
    results, steps, _ = simulate(tracks, checked, obstacles, props, playback, observer)
    return results, steps


def _substeps(tracks, checked, steps: int, h: float):
    """Sub-step parameters ``s_sub`` (T + 1,), durations (T,) of dt = 1 and step ends."""
    sk = np.linspace(0.0, 1.0, steps + 1)
    n_sub = np.ones(steps, dtype=np.intp)
    for t, (_, r) in zip(tracks, checked, strict=True):
        move = chord_bound(track_poses(t, sk), r)
        n_sub = np.maximum(n_sub, np.ceil(move / (SUBSTEP_FRACTION * h)).astype(np.intp))
    n_sub = np.minimum(n_sub, MAX_SUBSTEPS)
    first = np.concatenate([[0], np.cumsum(n_sub)[:-1]])
    total = int(n_sub.sum())
    within = np.arange(total) - np.repeat(first, n_sub)
    s_sub = np.append(
        np.repeat(sk[:-1], n_sub) + np.repeat(np.diff(sk) / n_sub, n_sub) * within, 1.0
    )
    ends = set((first + n_sub).tolist())  # sub-step indices that finish a step
    return sk, s_sub, n_sub, ends


def _touch_watch(scene: Scene, n_mov: int, n_props: int) -> list[bool]:
    """Flags, one per prop, set when a mover begins touching it."""
    touched = [False] * n_props
    n_obs = scene.n_obstacles

    def begin(arbiter, _space, _data):
        for sh in arbiter.shapes:
            k = scene.owner.get(sh, -1) - n_obs - n_mov
            if k >= 0:
                touched[k] = True

    scene.space.on_collision(MOVER, PROP, begin=begin)
    return touched


def _prepare(tracks, checked, obstacles, props, playback, scene) -> Scene:
    if scene is None:
        return build(tracks, checked, obstacles, props, playback.gravity)
    # the detection scene: add the props, put the movers back at s = 0
    scene = add_props(scene, tracks, props)
    scene.space.gravity = (float(playback.gravity[0]), float(playback.gravity[1]))
    place_at_start(scene, tracks)
    return scene


def simulate(tracks, checked, obstacles, props, playback, observer, scene=None):
    """:func:`simulate_props` for tracks already checked, in the detection ``scene`` if given.

    Returns
    -------
    props : tuple of PropResult
    steps : int
    touches : list of PropTouch
        Per track, its contacts with the props and its closest approach to one, on
        the props' sub-step poses (:mod:`shapemotion.sim.prop_contacts`); empty
        without props.
    """
    steps = physics_steps(tracks, playback)
    if steps > model.LIMITS["steps"]:
        raise LimitError(f"playback has {steps} steps; the limit is {model.LIMITS['steps']}")
    if not props:
        return (), steps, []
    scene = _prepare(tracks, checked, obstacles, props, playback, scene)
    space = scene.space
    widths = [prop_body(p)[2] for p in props]
    widths += [min_width(p) for pieces, _ in checked for p in pieces]
    h = min(widths)
    space.iterations = 30
    space.collision_slop = 0.01 * h
    touched = _touch_watch(scene, len(tracks), len(props))
    dt = float(playback.duration) / steps
    sk, s_sub, n_sub, ends = _substeps(tracks, checked, steps, h)
    dt_sub = np.repeat(dt / n_sub, n_sub).tolist()
    mover_poses = [track_poses(t, s_sub).tolist() for t in tracks]
    rates = [_rates(t, s_sub[1:], 1.0 / float(playback.duration)) for t in tracks]
    start = [(b.position.x, b.position.y, b.angle) for b in scene.props]
    prop_poses = np.empty((len(s_sub), len(props), 3))
    prop_poses[0] = start
    bodies = scene.movers
    prop_bodies = scene.props
    k_step = 0
    if observer is not None:
        observer(0, 0.0, scene)
    for u, h_dt in enumerate(dt_sub):
        for j, body in enumerate(bodies):
            x1, y1, a1 = mover_poses[j][u + 1]
            if rates[j] is None:
                x0, y0, a0 = mover_poses[j][u]
                body.velocity = ((x1 - x0) / h_dt, (y1 - y0) / h_dt)
                body.angular_velocity = (a1 - a0) / h_dt
            else:
                vx, vy, w = rates[j][u]
                # placed so that chipmunk's move by v·dt ends on the exact pose (above)
                body.position = (x1 - vx * h_dt, y1 - vy * h_dt)
                body.angle = a1 - w * h_dt
                body.velocity = (vx, vy)
                body.angular_velocity = w
        space.step(h_dt)
        for j, body in enumerate(bodies):
            x1, y1, a1 = mover_poses[j][u + 1]
            body.position = (x1, y1)
            body.angle = a1
            space.reindex_shapes_for_body(body)
        prop_poses[u + 1] = [(*b.position, b.angle) for b in prop_bodies]  # one read of each
        if u + 1 in ends:
            k_step += 1
            if observer is not None:
                observer(k_step, float(sk[k_step]), scene)
    for body in bodies:
        body.velocity = (0.0, 0.0)
        body.angular_velocity = 0.0
    touches = prop_touches(
        tracks, checked, props, s_sub, np.asarray(mover_poses, dtype=np.float64), prop_poses
    )
    return _prop_results(props, scene, start, touched), steps, touches


def _rates(t: Track, s: np.ndarray, ds_dt: float) -> list | None:
    """``t.velocity_at(s) · ds_dt`` as rows ``(vx, vy, ω)``, checked; None without it.

    The kinematic body is the principal frame itself (pieces in that frame, centre of
    gravity at its origin: chipmunk gives a kinematic body no mass to move it), so
    its velocity is the principal pose's: ``d(x, y)/dt`` and ``dθ/dt``, no mapping.
    """
    if t.velocity_at is None:
        return None
    if not callable(t.velocity_at):
        raise TypeError(f"mover {t.name!r}: velocity_at must be callable or None")
    d = np.asarray(t.velocity_at(s), dtype=np.float64)
    if d.shape != (len(s), 3) or not np.all(np.isfinite(d)):
        raise InputError(
            f"mover {t.name!r}: velocity_at must return finite rates of shape "
            f"({len(s)}, 3) for {len(s)} parameters; got shape {d.shape}"
            f"{'' if d.shape != (len(s), 3) else ' with inf or NaN'}"
        )
    return (d * ds_dt).tolist()


#: A prop "moved" when it ends more than this share of its size away (or turns by more
#: than this many radians): below it, the change is the solver's rounding.
MOVED_RTOL = 1e-9


def _prop_results(props, scene: Scene, start, touched) -> tuple[PropResult, ...]:
    results = []
    for pr, body, (x0, y0, a0), hit in zip(props, scene.props, start, touched, strict=True):
        x, y, a = body.position.x, body.position.y, body.angle
        moved_by = math.hypot(x - x0, y - y0)
        size = 2.0 * float(np.hypot(*geometry.outline(pr.shape).T).max())
        moved = moved_by > MOVED_RTOL * size or abs(a - a0) > MOVED_RTOL
        results.append(
            PropResult(
                name=pr.name,
                touched_by_mover=bool(hit),
                moved=bool(moved),
                displacement=float(moved_by),
                rotation_deg=float(math.degrees(a - a0)),
                final_pose=(float(x), float(y), float(a)),
            )
        )
    return tuple(results)
