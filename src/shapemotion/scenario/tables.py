"""The ``[playback]``, ``[study]`` and ``[optimize]`` tables of a scenario file."""

from __future__ import annotations

from shapemotion._digits import known
from shapemotion.model import (
    DEFAULTS,
    LIMITS,
    OBJECTIVES,
    Mover,
    Optimize,
    Playback,
    Study,
    VaryPose,
)
from shapemotion.motion.interpolants import check_e
from shapemotion.scenario import keys
from shapemotion.scenario.fields import (
    VARY_POSE_RE,
    Bad,
    angle,
    array,
    as_table,
    check_keys,
    choice,
    got,
    integer,
    nonneg,
    num,
    num_range,
    point,
    positive,
    scoped,
    string,
    suggest,
)
from shapemotion.scenario.preflight import motion_problem, principal_control

__all__ = ["e_value", "optimize_table", "playback_table", "study_table", "which_mover"]


def e_value(value, path: str) -> float:
    """A shape ratio e = b/a in (0, 1], with a hint when the axes look swapped."""
    x = num(value, path)
    if x > 1:
        raise Bad(
            path,
            f"must be in (0, 1], got {got(value)}; e = b/a > 1 means the axes "
            f"are swapped (use e = {1 / x:.6g} with the major axis as U)",
        )
    if not x > 0:
        raise Bad(path, f"must be in (0, 1], got {got(value)}")
    return check_e(x)


def playback_table(value) -> Playback:
    """The ``[playback]`` table."""
    t = as_table(value, "playback")
    check_keys(t, "playback", keys.names(keys.PLAYBACK), what="[playback]")
    pb = Playback()
    duration = positive(t["duration"], "playback.duration") if "duration" in t else pb.duration
    steps = None
    if "steps" in t:
        steps = integer(t["steps"], "playback.steps", 1, LIMITS["steps"], "the steps limit")
    tolerance = pb.tolerance
    if "tolerance" in t:
        tolerance = num(t["tolerance"], "playback.tolerance")
        if not 0 < tolerance < 1:
            raise Bad(
                "playback.tolerance",
                f"must be > 0 and < 1 (relative to the mover's size), got {got(t['tolerance'])}",
            )
        if tolerance < LIMITS["min_tolerance"]:
            raise Bad(
                "playback.tolerance",
                f"must be at least {LIMITS['min_tolerance']:g} (relative to the mover's "
                f"size), "
                f"got {got(t['tolerance'])}",
            )
    gravity = point(t["gravity"], "playback.gravity") if "gravity" in t else pb.gravity
    return Playback(duration, steps, tolerance, gravity)


def which_mover(t: dict, path: str, movers) -> Mover:
    names = [m.name for m in movers]
    if "mover" in t:
        nm = string(t["mover"], f"{path}.mover")
        if nm not in names:
            raise Bad(
                f"{path}.mover",
                f"no mover named {nm!r}; movers: {', '.join(names)}{suggest(nm, names)}",
            )
        return movers[names.index(nm)]
    if len(movers) > 1:
        raise Bad(
            f"{path}.mover", f"missing: required when there are several movers ({', '.join(names)})"
        )
    return movers[0]


def study_table(value, movers) -> Study:
    """The ``[study]`` table: a grid of motions of one mover, each checked by the preflight."""
    t = as_table(value, "study")
    check_keys(t, "study", keys.names(keys.STUDY), what="[study]")
    mover = which_mover(t, "study", movers)
    es: tuple[float, ...] = ()
    if "e" in t:
        raw = array(t["e"], "study.e", 1, LIMITS["study_values"], item="values")
        es = tuple(e_value(v, f"study.e[{k}]") for k, v in enumerate(raw))
    weights = _study_weights(t["weights"], mover) if "weights" in t else ()
    frames = _study_frames(t)
    if not (es or weights or frames):
        raise Bad("study", "nothing to study: give e, weights or frame(s)")
    count = max(len(es), 1) * max(len(weights), 1) * max(len(frames), 1)
    limit = LIMITS["study_points"]
    if count > limit:
        raise Bad(
            "study",
            f"describes {count} motions, more than the limit of {limit} "
            f"motions per study (the study-points limit); list fewer values",
        )

    _check_grid(mover, es, weights, frames)
    return Study(es, weights, frames, t.get("mover"))


def _study_weights(value, mover: Mover) -> tuple[tuple[float, ...], ...]:
    """``[study] weights``: weight lists, one weight per control pose of ``mover``."""
    n = len(mover.poses)
    raw = array(value, "study.weights", 1, LIMITS["study_values"], item="weight lists")
    rows = []
    for j, row in enumerate(raw):
        rp = f"study.weights[{j}]"
        if not isinstance(row, list | tuple):
            raise Bad(rp, f"must be an array of {n} weights, got {got(row)}")
        if len(row) != n:
            raise Bad(
                rp,
                f"expected {n} weights (mover {mover.name!r} has {n} control "
                f"poses), got {len(row)}",
            )
        rows.append(tuple(positive(v, f"{rp}[{k}]") for k, v in enumerate(row)))
    if mover.motion == "through":
        raise Bad(
            "study.weights",
            f'mover {mover.name!r} has motion "through", which has '
            f"no weights (its poses are keyframes)",
        )
    return tuple(rows)


def _study_frames(t: dict) -> tuple[str, ...]:
    """``[study] frame`` (one) or ``frames`` (a list, no repeats)."""
    if "frame" in t and "frames" in t:
        raise Bad("study.frames", "give either frame or frames, not both")
    if "frame" in t:
        return (choice(t["frame"], "study.frame", keys.FRAME["enum"], "frame"),)
    if "frames" not in t:
        return ()
    raw = array(t["frames"], "study.frames", 1, len(keys.FRAME["enum"]), item="frames")
    frames = tuple(
        choice(v, f"study.frames[{k}]", keys.FRAME["enum"], "frame") for k, v in enumerate(raw)
    )
    if len(set(frames)) != len(frames):
        raise Bad("study.frames", f"lists a frame twice: {list(frames)}")
    return frames


def _check_grid(mover: Mover, es, weights, frames) -> None:
    """Every motion of the grid must be evaluable (the loader has checked the mover's own)."""
    control, e_body = principal_control(mover)  # the body's frame is cached: computed once
    e_default = e_body if mover.e is None else mover.e
    for k, e in enumerate(es or (e_default,)):
        for j, w in enumerate(weights or (mover.weights,)):
            for f in frames or (mover.frame,):
                problem = motion_problem(
                    control,
                    e=e,
                    weights=w,
                    frame=f,
                    samples=mover.samples,
                    kind=mover.motion,
                    degree=mover.degree,
                    knots=mover.knots,
                )
                if problem:
                    field = (
                        f"study.weights[{j}]"
                        if weights
                        else f"study.e[{k}]"
                        if es
                        else "study.frames"
                    )
                    said = f"e = {known(e)!r}, weights = {[known(x) for x in w]}, frame = {f!r}"
                    raise Bad(field, f"with {said}: {problem}")


def optimize_table(value, movers) -> Optimize:
    """The ``[optimize]`` table and its ``[optimize.vary]``."""
    t = as_table(value, "optimize")
    check_keys(
        t, "optimize", keys.names(keys.OPTIMIZE), keys.required(keys.OPTIMIZE), what="[optimize]"
    )
    mover = which_mover(t, "optimize", movers)
    opt = Optimize()
    objective = opt.objective
    if "objective" in t:
        objective = choice(t["objective"], "optimize.objective", OBJECTIVES, "objective")
    clearance = nonneg(t["clearance"], "optimize.clearance") if "clearance" in t else 0.0
    budget = opt.budget
    if "budget" in t:
        budget = integer(t["budget"], "optimize.budget", 1, LIMITS["budget"], "the budget limit")
    seed = integer(t["seed"], "optimize.seed", 0, 2**63 - 1) if "seed" in t else opt.seed

    weights, e, poses = _vary(as_table(t["vary"], "optimize.vary"), mover)
    return Optimize(
        mover=t.get("mover"),
        weights=weights,
        e=e,
        poses=poses,
        objective=objective,
        clearance=clearance,
        budget=budget,
        seed=seed,
    )


def _vary(vary: dict, mover: Mover):
    """``[optimize.vary]``: the weights range, the e range and the varied poses."""
    vpath = "optimize.vary"
    n = len(mover.poses)
    weights = e = None
    poses = []
    for k, v in vary.items():
        kp = scoped(vpath, k)
        if k == "weights":
            if isinstance(v, bool):
                weights = DEFAULTS["weight_range"] if v else None
            else:
                weights = num_range(v, kp, lo_min=0.0, open_lo=True, hi_max=LIMITS["abs_value"])
            if weights is not None and mover.motion == "through":
                raise Bad(
                    kp,
                    f'mover {mover.name!r} has motion "through", which has no '
                    f"weights to vary (its poses are keyframes)",
                )
        elif k == "e":
            e = num_range(v, kp, lo_min=0.0, open_lo=True, hi_max=1.0)
        elif m := VARY_POSE_RE.fullmatch(k):
            idx = int(m.group(1))
            if idx >= n:
                raise Bad(kp, f"no control pose {idx}: mover {mover.name!r} has poses 0..{n - 1}")
            pt = as_table(v, kp)
            check_keys(pt, kp, keys.names(keys.VARY_POSE), what="a varied pose")
            if not pt:
                raise Bad(kp, "give at least one of x, y, theta")
            x = num_range(pt["x"], f"{kp}.x") if "x" in pt else None
            y = num_range(pt["y"], f"{kp}.y") if "y" in pt else None
            th = None
            if "theta" in pt:
                lo, hi = num_range(pt["theta"], f"{kp}.theta")
                th = (angle(lo, f"{kp}.theta[0]"), angle(hi, f"{kp}.theta[1]"))
            poses.append(VaryPose(idx, x, y, th))
        else:
            msg = 'unknown key; allowed: weights, e, "poses[i]" (quoted, i a control index)'
            if k.startswith(("pose", "Pose")) or suggest(k, ("poses[0]",)):
                msg += '; write it as "poses[1]" = { x = [lo, hi] }'
            else:
                msg += suggest(k, ("weights", "e"))
            raise Bad(kp, msg)
    if weights is None and e is None and not poses:
        raise Bad(vpath, 'nothing to vary: give weights, e or "poses[i]"')
    poses.sort(key=lambda vp: vp.index)
    return weights, e, tuple(poses)
