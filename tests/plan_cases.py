"""Planning problems for the tests and the benchmark, and an independent dense check."""

from __future__ import annotations

import numpy as np
import shapely
from shapely import affinity

from shapemotion.model import Box, Circle, Mover, Obstacle, Plan, Scenario


def circle_field(seed: int, n: int = 8, *, clearance: float = 0.05, time: float = 60.0):
    """A 1.6 × 0.3 plank crossing a 12 × 8 field of ``n`` random posts, left to right."""
    rng = np.random.default_rng(seed)
    start, goal = (1.0, 4.0, 0.0), (11.0, 4.0, np.pi / 2)
    posts = []
    while len(posts) < n:
        c = rng.uniform([2.5, 0.5], [9.5, 7.5])
        r = float(rng.uniform(0.3, 0.7))
        if all(np.hypot(*(c - q.shape.center)) > r + q.shape.radius + 0.9 for q in posts):
            posts.append(Obstacle(f"post{len(posts)}", Circle((float(c[0]), float(c[1])), r)))
    mover = Mover("plank", Box((1.6, 0.3)), (start, goal), (1.0, 1.0), motion="through")
    plan = Plan(bounds=(0.0, 0.0, 12.0, 8.0), seed=seed, clearance=clearance, time=time)
    return Scenario(f"field{seed}", (mover,), tuple(posts), plan=plan)


def body_polygon(shape) -> shapely.Geometry:
    """The body in its own frame, built from its size alone (boxes only here)."""
    w, h = shape.size
    return affinity.translate(shapely.box(-w / 2, -h / 2, w / 2, h / 2), *shape.center)


def obstacle_parts(scenario: Scenario):
    """(geometry, radius) per obstacle: circles exact (a point and a radius)."""
    parts = []
    for o in scenario.obstacles:
        s = o.shape
        if isinstance(s, Circle):
            parts.append((shapely.Point(s.center), s.radius))
        else:
            assert isinstance(s, Box)
            g = shapely.box(-s.size[0] / 2, -s.size[1] / 2, s.size[0] / 2, s.size[1] / 2)
            g = affinity.rotate(g, s.angle, origin=(0, 0), use_radians=True)
            parts.append((affinity.translate(g, *s.center), 0.0))
    return parts


def dense_clearance(scenario: Scenario, samples: int = 20_001) -> tuple[float, float]:
    """Smallest distance of the mover to any obstacle over ``samples`` poses, and the
    largest distance a body point moves between two of them (the check's resolution).

    Independent of shapemotion's playback: shapely distances of the body placed by
    shapely's affine transforms at the motion's own-frame poses.
    """
    from shapemotion.pipeline import prepare_mover

    m = scenario.movers[0]
    motion = prepare_mover(m).motion
    s = np.linspace(0.0, 1.0, samples)
    poses = motion.body_poses_at(s)
    body = body_polygon(m.body)
    r = max(np.hypot(*np.asarray(body.exterior.coords).T))
    step = np.hypot(*np.diff(poses[:, :2], axis=0).T) + r * np.abs(np.diff(poses[:, 2]))
    c, sn = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    placed = np.array(
        [
            affinity.affine_transform(body, [ci, -si, si, ci, x, y])
            for ci, si, x, y in zip(c, sn, poses[:, 0], poses[:, 1], strict=True)
        ]
    )
    d = np.full(samples, np.inf)
    for g, radius in obstacle_parts(scenario):
        d = np.minimum(d, shapely.distance(placed, g) - radius)
    return float(d.min()), float(step.max())
