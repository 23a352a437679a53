"""One path from a scenario to its results: motion, playback and measures.

``run_scenario(scenario, overrides) -> RunResult`` is what ``shapemotion run``,
the studies, the optimiser and the renderer all call, so a number is computed
in one place only.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from shapemotion import geometry
from shapemotion.errors import InputError, ScenarioError
from shapemotion.model import FRAMES, LIMITS, MIN_TOLERANCE, Mover, Overrides, Scenario
from shapemotion.motion.casteljau import DenominatorError, check_weights
from shapemotion.motion.distance import converged_lengths, object_norm_length, path_length
from shapemotion.motion.interpolants import check_e
from shapemotion.motion.poses import compose
from shapemotion.pipeline.measures import (
    _deviation_from_bezier,
    _overlap,
    _prop_paths,
    _speed_bound,
    _swept,
    peak_speeds,
)
from shapemotion.pipeline.records import (
    BodyInfo,
    MotionSpec,
    MoverResult,
    Peaks,
    PreparedMover,
    RunResult,
    body_info,
)

#: Tightest relative width of the proven swept-area bracket a run may ask for.
SWEPT_RTOL_MIN = 1e-6

__all__ = [
    "BodyInfo",
    "MotionSpec",
    "MoverResult",
    "Peaks",
    "PreparedMover",
    "RunResult",
    "apply_overrides",
    "body_info",
    "peak_speeds",
    "prepare_mover",
    "run_scenario",
]


def apply_overrides(scenario: Scenario, overrides: Overrides | None) -> Scenario:
    """Return the scenario with command-line overrides written into its movers.

    Raises
    ------
    InputError
        Naming the field of ``overrides``: an unknown ``mover``, a weight count that
        does not match a mover's poses, or a value out of range.
    """
    if overrides is None:
        return scenario
    o = overrides
    _check_overrides(scenario, o)
    movers = tuple(_override_mover(m, o) for m in scenario.movers)
    playback = scenario.playback
    if o.tolerance is not None:
        playback = replace(playback, tolerance=float(o.tolerance))
    return replace(scenario, movers=movers, playback=playback)


def _check_overrides(scenario: Scenario, o: Overrides) -> None:
    """The overrides' own values (the per-mover checks are in :func:`_override_mover`)."""
    if o.mover is not None and o.mover not in {m.name for m in scenario.movers}:
        names = ", ".join(m.name for m in scenario.movers)
        raise InputError(f"overrides.mover: no mover named {o.mover!r} (movers: {names})")
    if o.e is not None:
        check_e(o.e, "overrides.e")
    if o.frame is not None and o.frame not in FRAMES:
        raise InputError(f"overrides.frame: must be one of {', '.join(FRAMES)}, got {o.frame!r}")
    if o.samples is not None and not 2 <= o.samples <= LIMITS["samples"]:
        raise InputError(f"overrides.samples: must be in [2, {LIMITS['samples']}], got {o.samples}")
    if o.tolerance is not None and not (
        np.isfinite(o.tolerance) and MIN_TOLERANCE <= o.tolerance < 1
    ):
        raise InputError(
            f"overrides.tolerance: must be in [{MIN_TOLERANCE:g}, 1) (relative "
            f"to the mover's size), got {o.tolerance}"
        )


def _override_mover(m: Mover, o: Overrides) -> Mover:
    """``m`` with the overrides that apply to it written in."""
    changes = {}
    if o.samples is not None:
        changes["samples"] = int(o.samples)
    if o.mover is not None and o.mover != m.name:
        return replace(m, **changes)
    if o.e is not None:
        changes["e"] = float(o.e)
    if o.frame is not None:
        changes["frame"] = o.frame
    if o.weights is not None:
        if m.motion == "through":
            raise InputError(
                f'overrides.weights: mover {m.name!r} has motion "through", '
                f"which has no weights (its poses are keyframes)"
            )
        if len(o.weights) != len(m.poses):
            raise InputError(
                f"overrides.weights: mover {m.name!r} has {len(m.poses)} "
                f"control poses, got {len(o.weights)} weights"
            )
        check_weights(o.weights, len(m.poses), "overrides.weights")
        changes["weights"] = tuple(float(w) for w in o.weights)
    return replace(m, **changes)


def prepare_mover(mover: Mover, e_source: str | None = None) -> PreparedMover:
    """Resolve a mover's body and motion (principal control poses, e, weights).

    ``e_source`` says where a set ``mover.e`` came from: ``"file"`` (the default) or
    ``"override"``; an unset e is the body's own, ``"body"``.
    """
    body = body_info(mover.body)
    control = compose(mover.poses_array, np.asarray(body.offset))
    e, source = (body.e, "body") if mover.e is None else (float(mover.e), e_source or "file")
    motion = MotionSpec(
        control=control,
        e=e,
        e_source=source,
        weights=tuple(mover.weights),
        frame=mover.frame,
        samples=int(mover.samples),
        offset=body.offset,
        kind=mover.motion,
        spline_degree=mover.degree,
        knots=mover.knots,
    )
    return PreparedMover(name=mover.name, body=body, motion=motion)


def _motion_error(sc: Scenario, exc: DenominatorError):
    # the failing motion is the one that raises at that s
    for i, m in enumerate(sc.movers):
        try:
            prepare_mover(m).motion.poses_at(np.array([exc.s]))
        except DenominatorError:
            field = "poses" if m.motion == "through" else "weights"
            return ScenarioError(sc.source or "<scenario>", f"movers[{i}].{field}", exc.message)
    return exc


def run_scenario(
    scenario: Scenario,
    overrides: Overrides | None = None,
    *,
    measures: bool = True,
    swept_rtol: float = 1e-3,
) -> RunResult:
    """Play a scenario back and measure it.

    Parameters
    ----------
    scenario : Scenario
        As returned by :func:`shapemotion.load_scenario`.
    overrides : Overrides, optional
        Command-line changes (``e``, ``weights``, ``frame`` for one mover or all,
        ``samples``, ``tolerance``).
    measures : bool
        Compute the swept region and overlap (the slowest measure); the
        collision results and lengths are always computed.
    swept_rtol : float
        Relative width ``(upper − lower)/lower`` to which the proven bracket on each
        swept area (``SweptRegion.area_bounds``) is refined.

    Returns
    -------
    RunResult
    """
    if not (
        isinstance(swept_rtol, (int, float))
        and math.isfinite(swept_rtol)
        and SWEPT_RTOL_MIN <= swept_rtol < 1
    ):
        raise InputError(
            f"swept_rtol: must be in [{SWEPT_RTOL_MIN:g}, 1) (relative width of the proven "
            f"bracket; tighter costs more refinement than a run affords), got {swept_rtol!r}"
        )
    overrides = overrides or Overrides()
    sc = apply_overrides(scenario, overrides)
    overridden = overrides.e is not None
    prepared = [
        prepare_mover(m, "override" if overridden and overrides.mover in (None, m.name) else None)
        for m in sc.movers
    ]
    try:
        return _run(sc, overrides, prepared, measures, swept_rtol)
    except DenominatorError as exc:
        # refinement reached an s between the loader's check points: name the mover
        raise _motion_error(sc, exc) from None


def _run(
    sc: Scenario, overrides: Overrides, prepared, measures: bool, swept_rtol: float = 1e-3
) -> RunResult:
    from shapemotion import measure as swept
    from shapemotion import sim as playback

    encs = [p.motion.enclosure for p in prepared]
    tracks = [
        playback.Track(
            name=p.name,
            pieces=p.body.pieces,
            r_max=p.body.r_max,
            poses_at=p.motion.poses_at,
            samples=p.motion.samples,
            tolerance=sc.playback.tolerance * p.body.size,
            speed_bound=_speed_bound(enc),
            velocity_at=p.motion.velocity_at,
        )
        for p, enc in zip(prepared, encs, strict=True)
    ]
    prop_s: list[float] = []
    prop_poses: list[list[tuple[float, float, float]]] = []

    def record(_k, s_k, scene):
        prop_s.append(s_k)
        prop_poses.append([(b.position.x, b.position.y, b.angle) for b in scene.props])

    played = playback.play(
        tracks, sc.obstacles, sc.props, sc.playback, observer=record if sc.props else None
    )
    prop_paths = _prop_paths(prop_s, prop_poses)
    bounds = (
        np.array([geometry.shape_bounds(o.shape)[:4] for o in sc.obstacles])
        if sc.obstacles
        else np.zeros((0, 4))
    )
    results = []
    for p, coll, enc in zip(prepared, played.movers, encs, strict=True):
        m = p.motion
        s = np.linspace(0.0, 1.0, m.samples)
        region = overlap = None
        if measures:
            region = _swept(swept, p, enc, swept_rtol)
            overlap = _overlap(swept, region, sc.obstacles, bounds)
        a, b = p.body.a, p.body.b
        (plen, _, _), (olen, _, _) = converged_lengths(
            m.poses_at, [path_length, lambda q, a=a, b=b: object_norm_length(q, a, b)]
        )
        dev, dev_s = _deviation_from_bezier(m)
        peaks = peak_speeds(m, p.body.outline, sc.playback.duration)
        results.append(
            MoverResult(
                name=p.name,
                body=p.body,
                motion=m,
                s=s,
                poses=m.body_poses_at(s),
                collision=coll,
                swept=region,
                swept_overlap_area=overlap,
                path_length=plen,
                object_norm_length=olen,
                deviation_from_bezier=dev,
                deviation_s=dev_s,
                peaks=peaks,
            )
        )
    return RunResult(
        scenario=sc,
        overrides=overrides,
        movers=tuple(results),
        props=tuple(played.props),
        steps=played.steps,
        prop_paths=prop_paths,
    )
