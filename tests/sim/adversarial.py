"""Seeded adversarial scenes: thin walls and thin posts placed inside a body's path.

Each scene has one mover (a random polygon body, 3 to 5 samples, a ``bspline``,
``through`` or Bézier motion of up to degree 6 with turns of up to ~150°, frame
start/world/pair, e in [0.02, 0.7], weights within a factor of 25) and a few
obstacles placed where the body passes between its samples: walls 0.001–0.01 thick
and posts of radius 0.001–0.01, centred on points the body covers at random s. These
are the scenes that a loose motion bound turned into stalls, and that few samples
would step over.
"""

from __future__ import annotations

import numpy as np

import shapemotion as sm
from shapemotion.pipeline import prepare_mover


def _body(rng) -> list[list[float]]:
    """A star-shaped polygon of 4–7 vertices, about 0.5–2.5 across."""
    k = int(rng.integers(4, 8))
    ang = np.sort(rng.uniform(0.0, 2 * np.pi, k))
    ang += np.linspace(0, 0.4, k)  # keep vertices apart
    rad = rng.uniform(0.3, 1.2, k)
    xy = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
    return xy.round(6).tolist()


def _mover(rng, kind: str) -> dict:
    n = int(rng.integers(3, 8)) if kind == "bezier" else int(rng.integers(3, 6))
    if kind == "bspline":
        n = max(n, 6)  # degree 5 needs six control poses
    steps = rng.normal(0.0, 3.0, (n, 2))
    xy = np.cumsum(steps, axis=0)
    theta = np.cumsum(rng.uniform(-150.0, 150.0, n))
    poses = np.column_stack([xy, theta]).round(6).tolist()
    m = {
        "name": "body",
        "body": {"type": "polygon", "vertices": _body(rng)},
        "poses": poses,
        "motion": kind,
        "samples": int(rng.integers(3, 6)),
        "e": float(np.round(rng.uniform(0.02, 0.7), 4)),
        "frame": str(rng.choice(["start", "world", "pair"])),
    }
    if kind != "through":
        w = np.exp(rng.uniform(0.0, np.log(25.0), n))
        m["weights"] = (w / w.min()).round(6).tolist()
    if kind == "bspline":
        m["degree"] = int(rng.choice([3, 5]))
    return m


def _obstacles(rng, outline, poses_at) -> list[dict]:
    """Walls and posts centred on body points at random s (inside the path)."""
    out = []
    for j in range(int(rng.integers(1, 5))):
        s = float(rng.uniform(0.0, 1.0))
        x, y, th = np.asarray(poses_at(np.array([s])))[0]
        # a point inside the body: a random convex combination of a vertex and the centroid
        v = outline[int(rng.integers(len(outline)))] * rng.uniform(0.0, 1.0)
        c = np.array(
            [x + np.cos(th) * v[0] - np.sin(th) * v[1], y + np.sin(th) * v[0] + np.cos(th) * v[1]]
        )
        if rng.uniform() < 0.5:
            out.append(
                {
                    "name": f"post{j}",
                    "type": "circle",
                    "center": c.round(6).tolist(),
                    "radius": float(np.round(rng.uniform(0.001, 0.01), 6)),
                }
            )
        else:
            out.append(
                {
                    "name": f"wall{j}",
                    "type": "box",
                    "center": c.round(6).tolist(),
                    "size": [
                        float(np.round(rng.uniform(0.5, 3.0), 4)),
                        float(np.round(rng.uniform(0.001, 0.01), 6)),
                    ],
                    "angle": float(np.round(rng.uniform(-90.0, 90.0), 3)),
                }
            )
    return out


def scene(seed: int):
    """``(scenario dict, kind)`` of scene ``seed``; None if the motion is refused."""
    rng = np.random.default_rng(seed)
    kind = ("bspline", "through", "bezier")[seed % 3]
    mover = _mover(rng, kind)
    try:
        sc = sm.scenario_from_dict({"name": f"adv{seed}", "movers": [mover]})
    except sm.ShapemotionError:  # the loader refuses it (a vanishing denominator)
        return None
    p = prepare_mover(sc.movers[0])
    data = {
        "name": f"adv{seed}",
        "movers": [mover],
        "obstacles": _obstacles(rng, p.body.outline, p.motion.poses_at),
        "playback": {"tolerance": float(np.round(10 ** rng.uniform(-4, -2.5), 8))},
    }
    return data
