"""World-space geometry of a run, in the form every renderer needs."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def place(outline: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """World vertices (K, M, 2) of a principal-frame outline (M, 2) at poses (K, 3)."""
    from shapemotion.motion.poses import vertices_at

    return vertices_at(np.atleast_2d(poses), outline)


def transform_points(tr: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Points (M, 2) under rigid transforms (K, 3): shape (K, M, 2)."""
    from shapemotion.motion.poses import transform_points as tp

    return tp(np.atleast_2d(tr), pts)


def fmt_weights(weights) -> str:
    """``"1, 0.25, 1"`` for weights (1, 0.25, 1)."""
    return ", ".join(f"{float(w):g}" for w in weights)


def control_words(motion) -> str:
    """What a motion's poses are called in a legend: a ``through`` motion passes through
    its keyframes; the others are pulled by a control polygon."""
    return "keyframes" if getattr(motion, "kind", "bezier") == "through" else "control polygon"


def motion_label(name: str, motion) -> str:
    """``"plank: e = 0.1, weights (1, 1, 1), frame start"``; no weights for a ``through``
    motion, which has none (it passes through its keyframes)."""
    weights = (
        "" if control_words(motion) == "keyframes" else f"weights ({fmt_weights(motion.weights)}), "
    )
    return f"{name}: e = {float(motion.e):.3g}, {weights}frame {motion.frame}"


def shape_geometry(shape) -> tuple[str, np.ndarray]:
    """("polygon", (M, 2)) or ("line", (2, 2)) world geometry of a model shape."""
    from shapemotion import geometry
    from shapemotion.model import Segment

    if isinstance(shape, Segment) and not float(shape.radius) > 0:
        return "line", np.array([shape.a, shape.b], dtype=np.float64)
    return "polygon", geometry.outline(shape)


def contacts(mover) -> tuple:
    """The contacts (``sim.Contact``) of a ``pipeline.MoverResult``."""
    return tuple(mover.collision.contacts)


def prop_path(result, i: int):
    """(s (K,), transforms (K, 3)) recorded for prop i, or None."""
    paths = result.prop_paths
    if i < len(paths) and paths[i] is not None:
        s, tr = paths[i]
        s, tr = np.asarray(s, dtype=np.float64), np.asarray(tr, dtype=np.float64)
        if s.size and tr.shape == (s.size, 3):
            return s, tr
    return None


def prop_transforms(path, s: np.ndarray) -> np.ndarray:
    """Rigid transforms (K, 3) of a prop at s (K,), interpolated in its recorded path."""
    if path is None:
        return np.zeros((s.size, 3))
    ps, tr = path
    order = np.argsort(ps, kind="stable")
    ps, tr = ps[order], tr[order]
    return np.column_stack([np.interp(s, ps, tr[:, k]) for k in range(3)])


def final_transform(geom: np.ndarray, prop_result) -> np.ndarray:
    """The rigid transform (3,) carrying a prop's initial outline to its final one.

    From ``PropResult.final_pose``, the pose of the prop's centroid frame, which
    starts at ``(cx, cy, 0)``; the identity when there is no result.
    """
    from shapemotion import geometry
    from shapemotion.motion.poses import compose

    if prop_result is None:
        return np.zeros(3)
    _, c, _ = geometry.polygon_moments(geom)
    return compose(
        np.asarray(prop_result.final_pose, dtype=np.float64), np.array([-c[0], -c[1], 0.0])
    )


class Scene:
    """World-space geometry of a ``pipeline.RunResult``.

    Attributes
    ----------
    name : str
    duration : float
        Playback seconds for s from 0 to 1.
    obstacles : list of (name, kind, (M, 2) array)
        kind "polygon" or "line" (a segment without radius).
    movers : list of MoverResult
    props : list of (name, initial world outline (M, 2), recorded path or None,
        transform (3,) at s = 1)
    """

    def __init__(self, result):
        sc = result.scenario
        self.name = str(sc.name or "")
        self.duration = float(sc.playback.duration) if sc.playback is not None else 1.0
        self.obstacles = [(o.name, *shape_geometry(o.shape)) for o in sc.obstacles]
        self.movers = list(result.movers)
        self.props = []
        results = list(result.props)
        for i, p in enumerate(sc.props):
            _, geom = shape_geometry(p.shape)
            path = prop_path(result, i)
            if path is not None:
                final = prop_transforms(path, np.ones(1))[0]
            else:
                final = final_transform(geom, results[i] if i < len(results) else None)
            self.props.append((p.name, geom, path, final))

    def bounds(self, extra: Sequence[np.ndarray] = ()) -> tuple[float, float, float, float]:
        """(x0, x1, y0, y1) around everything drawn, padded by 4 % of the larger span."""
        pts = [g for _, _, g in self.obstacles]
        s = np.linspace(0.0, 1.0, 257)
        for m in self.movers:
            pts.append(place(m.body.outline, m.motion.poses_at(s)).reshape(-1, 2))
            pts.append(place(m.body.outline, m.motion.control).reshape(-1, 2))
            pts.extend(
                np.asarray(c.point, dtype=np.float64)[None, :]
                for c in contacts(m)
                if c.point is not None
            )
        for _, geom, path, final in self.props:
            pts.append(transform_points(final, geom).reshape(-1, 2))
            if path is None:
                pts.append(geom)
            else:
                pts.append(transform_points(prop_transforms(path, s), geom).reshape(-1, 2))
        pts.extend(extra)
        allp = np.concatenate([np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in pts])
        allp = allp[np.all(np.isfinite(allp), axis=1)]
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        span = max(float(np.max(hi - lo)), 1e-9)
        pad = 0.04 * span
        return lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad

    def touched(self) -> set[int]:
        """Indices of the obstacles that some mover touches."""
        index = {name: j for j, (name, _, _) in enumerate(self.obstacles)}
        return {index[c.with_] for m in self.movers for c in contacts(m) if c.with_ in index}


def frame_contacts(movers, s: np.ndarray, obstacle_names) -> tuple[list, list]:
    """Per frame: obstacle indices in contact, and contact points to draw.

    Frame k stands for the s range (s[k-1], s[k]] that its trail stamps cover
    (frame 0 for s = 0 alone), so a contact shorter than a frame is still shown.
    """
    index = {name: i for i, name in enumerate(obstacle_names)}
    lo = np.concatenate([[s[0]], s[:-1]])
    hi = s
    first = np.zeros(s.size, dtype=bool)
    first[0] = True
    hit = [set() for _ in s]
    points = [[] for _ in s]
    for m in movers:
        for c in contacts(m):
            a, b = float(c.s_start), float(c.s_end)
            on = (a <= hi) & ((b > lo) | (first & (b >= lo)))
            j = index.get(c.with_)
            pt = None if c.point is None else (float(c.point[0]), float(c.point[1]))
            for k in np.flatnonzero(on):
                if j is not None:
                    hit[k].add(j)
                if pt is not None:
                    points[k].append(pt)
    return hit, points
