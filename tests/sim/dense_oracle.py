"""An independent check of detection: the continuous motion sampled densely, with shapely.

No part of the proven machinery is used: the body polygon (principal frame) is placed at
``n`` evenly spaced parameters by the motion function and intersected with each
obstacle's geometry. Two facts make it an oracle for the claims of detection:

- if the body *eroded* by ``tol`` meets an obstacle at s, the penetration depth there
  exceeds ``tol`` (a translation t that separates them must move a point whose
  ``tol``-disk lies in the body out of the obstacle, so ``|t| > tol``): detection must
  report a contact with that obstacle whose interval holds s;
- a reported contact must be real: at its deepest s the body *grown* by ``tol`` (plus
  the polygonisation error of round obstacles) meets the obstacle.
"""

from __future__ import annotations

import numpy as np
import shapely

from shapemotion import model
from shapemotion.geometry import shapely_geometry

#: Segments per quarter circle of a round obstacle's polygon (inscribed: its vertices
#: lie on the circle, so the polygon is inside by at most r·(1 − cos(π/(4·QUAD)))).
QUAD = 64


def obstacle_geometry(shape):
    """Shapely geometry of a model obstacle, and how far inside the true shape it may lie."""
    if isinstance(shape, model.Circle):
        r = float(shape.radius)
        return shapely.Point(shape.center).buffer(r, quad_segs=QUAD), r * _inset()
    if isinstance(shape, model.Segment):
        line = shapely.LineString([shape.a, shape.b])
        r = float(shape.radius)
        if r == 0.0:
            return line, 0.0
        return line.buffer(r, quad_segs=QUAD), r * _inset()
    if isinstance(shape, (model.Box, model.PolygonShape)):
        return shapely_geometry(shape), 0.0  # an exact polygon
    raise TypeError(f"oracle: no geometry for {type(shape).__name__}")


def _inset() -> float:
    return 1.0 - np.cos(np.pi / (4 * QUAD))


def placed_bodies(outline: np.ndarray, poses: np.ndarray, grow: float = 0.0):
    """Shapely polygons of the outline (M, 2) at each pose (K, 3), grown by ``grow``."""
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    x = poses[:, 0:1] + c * outline[None, :, 0] - s * outline[None, :, 1]
    y = poses[:, 1:2] + s * outline[None, :, 0] + c * outline[None, :, 1]
    polys = shapely.polygons(np.stack([x, y], axis=-1))
    return shapely.buffer(polys, grow, quad_segs=8) if grow else polys


def deep_hits(outline, poses_at, obstacles, tol: float, n: int) -> dict[str, np.ndarray]:
    """Per obstacle name, the dense parameters where the penetration exceeds ``tol``."""
    s = np.linspace(0.0, 1.0, n)
    eroded = shapely.Polygon(outline).buffer(-tol, quad_segs=8)
    if eroded.is_empty:
        return {}
    inner = np.asarray(shapely.get_exterior_ring(eroded).coords)[:-1]
    bodies = placed_bodies(inner, np.asarray(poses_at(s)))
    out = {}
    for o in obstacles:
        geom, _ = obstacle_geometry(o.shape)
        hit = shapely.intersects(bodies, geom)
        if hit.any():
            out[o.name] = s[hit]
    return out


def check_detection(outline, poses_at, obstacles, collision, tol: float, n: int = 20001):
    """``(missed, false)``: dense deep hits outside every reported interval, bad contacts.

    ``missed`` maps an obstacle name to the dense parameters detection left uncovered
    (more than one dense step from any reported contact with it); ``false`` lists the
    reported contacts whose body, grown by the tolerance, does not meet the obstacle at
    the contact's deepest parameter.
    """
    by_name = {o.name: o for o in obstacles}
    slack = 1.0 / (n - 1)
    missed = {}
    for name, where in deep_hits(outline, poses_at, obstacles, tol, n).items():
        spans = [(c.s_start, c.s_end) for c in collision.contacts if c.with_ == name]
        covered = np.zeros(len(where), dtype=bool)
        for a, b in spans:
            covered |= (where >= a - slack) & (where <= b + slack)
        if not covered.all():
            missed[name] = where[~covered]
    false = []
    for c in collision.contacts:
        if c.with_ not in by_name:
            continue
        geom, inset = obstacle_geometry(by_name[c.with_].shape)
        pose = np.asarray(poses_at(np.array([c.s_max_depth])))
        body = placed_bodies(outline, pose, tol + inset + 1e-12)[0]
        if not shapely.intersects(body, geom):
            false.append(c)
    return missed, false
