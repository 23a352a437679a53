"""Drawing scene k of a family: random obstacles and jittered poses from ``(seed, k)`` alone.

Scene k uses its own generator, ``numpy.random.default_rng(SeedSequence([seed, k]))``,
so it does not depend on which worker draws it, in which order, or on a resume. The
draws come in a fixed order: for each ``[[family.obstacles]]`` entry in file order,
its count and then, per obstacle, the centre (x, y) and its type's values (below);
then the jitter of each inner control pose in order, (dx, dy, dθ). A scene is a plain
:class:`~shapemotion.model.Scenario` (the file's obstacles first, the generated ones
after, named ``family-I-J``), so ``scenario_to_toml`` writes it as a file that loads
back to an equal scenario and ``shapemotion run`` reproduces its rows.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from shapemotion.model import Box, Circle, Obstacle, PolygonShape, Scenario
from shapemotion.scenario.family import Family, ObstacleGenerator, Setting, setting_mover
from shapemotion.scenario.write import _degrees

__all__ = ["scene", "scene_rng", "setting_scenario"]

#: A convex polygon's vertex angles move by at most this share of their even spacing:
#: below 1/2 the angles stay in order, so the polygon stays convex and simple.
_ANGLE_JITTER = 0.35


def scene_rng(seed: int, k: int) -> np.random.Generator:
    """The generator of scene ``k``: from ``(seed, k)`` alone.

    >>> float(scene_rng(11, 3).uniform()) == float(scene_rng(11, 3).uniform())
    True
    """
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(k)]))


def _uniform(rng, span) -> float:
    return float(rng.uniform(span[0], span[1]))


def _centre(rng, g: ObstacleGenerator) -> tuple[float, float]:
    x0, y0, x1, y1 = g.region
    return (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)))


def _polygon(rng, g: ObstacleGenerator, c) -> PolygonShape:
    """A convex polygon (vertices on a circle at jittered even angles) or a star."""
    r = _uniform(rng, g.radius)
    turn = math.radians(_uniform(rng, g.angle))
    n = int(rng.integers(g.vertices[0], g.vertices[1] + 1))
    if g.shape == "star":
        ratio = _uniform(rng, g.inner)
        # 2n vertices at even angles, alternately at r and ratio·r: star-shaped about the
        # centre with strictly increasing angles, hence simple.
        phi = turn + np.pi * np.arange(2 * n) / n
        rho = np.where(np.arange(2 * n) % 2 == 0, r, ratio * r)
    else:
        phi = turn + 2 * np.pi * (np.arange(n) + rng.uniform(-_ANGLE_JITTER, _ANGLE_JITTER, n)) / n
        rho = np.full(n, r)
    xs, ys = c[0] + rho * np.cos(phi), c[1] + rho * np.sin(phi)
    return PolygonShape(tuple((float(x), float(y)) for x, y in zip(xs, ys, strict=True)))


def _shape(rng, g: ObstacleGenerator):
    c = _centre(rng, g)
    if g.type == "circle":
        return Circle(c, _uniform(rng, g.radius))
    if g.type == "box":
        w, h = _uniform(rng, g.width), _uniform(rng, g.height)
        return Box((w, h), c, math.radians(_uniform(rng, g.angle)))
    return _polygon(rng, g, c)


def _jittered(poses, jitter, rng) -> tuple:
    """Inner poses moved by uniform ±dx, ±dy, ±dθ (the first and last stay)."""
    dx, dy, dth = jitter
    out = list(poses)
    for i in range(1, len(poses) - 1):
        u = rng.uniform(-1.0, 1.0, 3)
        x, y, th = poses[i]
        # moved in degrees, from the degrees the file holds: then the scene file written
        # by scenario_to_toml holds exactly this angle, and loads back to the same radians
        deg = _degrees(th) + float(u[2]) * dth
        out[i] = (x + float(u[0]) * dx, y + float(u[1]) * dy, math.radians(deg))
    return tuple(out)


def scene(base: Scenario, family: Family, k: int) -> Scenario:
    """Scene ``k`` (0 ≤ k < ``family.scenes``) of a family around ``base``.

    Examples
    --------
    >>> from shapemotion.model import Box, Mover
    >>> from shapemotion.scenario.family import Family, ObstacleGenerator, Setting
    >>> plank = Mover("plank", Box((4.0, 0.4)), ((0, 0, 0), (5, 5, 0), (10, 0, 0)), (1, 1, 1))
    >>> posts = ObstacleGenerator("circle", (2, 2), (0, 0, 10, 10), radius=(0.2, 0.5))
    >>> fam = Family(10, 7, 0, (posts,), (0.5, 0.5, 5.0), (Setting(),), ())
    >>> sc = scene(Scenario("s", (plank,)), fam, 3)
    >>> [o.name for o in sc.obstacles], sc == scene(Scenario("s", (plank,)), fam, 3)
    (['family-0-0', 'family-0-1'], True)
    """
    rng = scene_rng(family.seed, k)
    obstacles = list(base.obstacles)
    for i, g in enumerate(family.obstacles):
        n = int(rng.integers(g.count[0], g.count[1] + 1))
        obstacles += [Obstacle(f"family-{i}-{j}", _shape(rng, g)) for j in range(n)]
    movers = list(base.movers)
    m = movers[family.mover]
    if any(family.jitter) and len(m.poses) > 2:
        movers[family.mover] = replace(m, poses=_jittered(m.poses, family.jitter, rng))
    # a plain scene: the [study] and [optimize] of the family file are not the scene's
    return replace(
        base, obstacles=tuple(obstacles), movers=tuple(movers), study=None, optimize=None
    )


def setting_scenario(sc: Scenario, family: Family, setting: Setting) -> Scenario:
    """``sc`` with ``setting`` written into the family's mover."""
    movers = list(sc.movers)
    movers[family.mover] = setting_mover(movers[family.mover], setting)
    return replace(sc, movers=tuple(movers))
