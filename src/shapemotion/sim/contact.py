"""Contact geometry: where two convex pieces touch or overlap, exactly, at one pose.

Every shape here is a convex **core** thickened by a radius: a polygon (radius 0
for the movers, boxes, polygons and ellipses), a segment (a capsule) or a point
(a circle). For a mover piece ``P`` and another piece ``Q ⊕ disk(r)``:

* the **signed distance** is the distance between the two when they are apart,
  and minus the penetration depth when they overlap: the length of the
  shortest translation of the mover that separates them;
* ``normal`` is the unit vector from the mover into the other along which it is
  measured (moving the mover by ``−depth·normal`` makes them just touch);
* ``mover_point`` lies on the boundary of ``P`` and ``point`` on the boundary of
  the other, with ``point − mover_point = signed distance · normal``, so their
  distance is the depth (or the gap).

In an overlap, ``normal`` is the face normal of the Minkowski difference
``P − Q`` nearest the origin (found over the edge normals of both, as in the
separating axis test) and the two points are the middle of the stretch where
the two supporting features face each other along it. Written here rather than
taken from pymunk because pymunk's contact points are the midpoint of clipped
edges of nudged copies (see :mod:`shapemotion.sim.query`), which lie on
neither body; shapely has no penetration depth.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pymunk

__all__ = ["ContactGeometry", "convex_contact", "deepest_pair", "placed", "shape_core"]

#: Vertices within this fraction of the pair's size of the extreme projection
#: belong to the supporting feature (a face seen edge-on, up to rounding).
_SUPPORT_RTOL = 1e-12


class ContactGeometry(NamedTuple):
    """Geometry of one pair at one pose (see the module docstring)."""

    signed_distance: float
    point: tuple[float, float]
    mover_point: tuple[float, float]
    normal: tuple[float, float]


def _ccw(v: np.ndarray) -> np.ndarray:
    """Vertices counter-clockwise (a polygon of >= 3 vertices given either way)."""
    if len(v) < 3:
        return v
    x, y = v[:, 0], v[:, 1]
    area2 = float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
    return v if area2 >= 0.0 else v[::-1]


def _edge_normals(v: np.ndarray) -> np.ndarray:
    """Outward unit normals (E, 2) of a counter-clockwise core; a segment has two."""
    if len(v) == 1:
        return np.zeros((0, 2))
    e = (np.roll(v, -1, axis=0) - v) if len(v) >= 3 else (v[1:] - v[:1])
    length = np.hypot(e[:, 0], e[:, 1])
    keep = length > _SUPPORT_RTOL * (float(np.abs(v).max()) + 1.0)  # repeated vertices
    n = np.column_stack([e[keep, 1], -e[keep, 0]]) / length[keep, None]
    return n if len(v) >= 3 else np.concatenate([n, -n])


def _support_span(v: np.ndarray, u: np.ndarray, tangent: np.ndarray, top: bool, tol: float):
    """The supporting feature of ``v`` in direction u (top) or −u: its two tangent ends."""
    proj = v @ u
    extreme = proj.max() if top else proj.min()
    feature = v[np.abs(proj - extreme) <= tol]
    t = feature @ tangent
    return feature[int(np.argmin(t))], feature[int(np.argmax(t))]


def _at_tangent(a: np.ndarray, b: np.ndarray, tangent: np.ndarray, tc: float) -> np.ndarray:
    """The point of segment [a, b] at tangent coordinate tc (a when it is a point)."""
    ta, tb = float(a @ tangent), float(b @ tangent)
    if tb - ta <= 0.0:
        return a
    f = min(max((tc - ta) / (tb - ta), 0.0), 1.0)
    return a + f * (b - a)


def _overlap_witness(P, Q, u, scale):
    """Witness points of cores overlapping along the separating-axis minimum u."""
    tangent = np.array([-u[1], u[0]])
    tol = _SUPPORT_RTOL * scale
    pa, pb = _support_span(P, u, tangent, True, tol)
    qa, qb = _support_span(Q, u, tangent, False, tol)
    lo = max(float(pa @ tangent), float(qa @ tangent))
    hi = min(float(pb @ tangent), float(qb @ tangent))
    tc = 0.5 * (lo + hi)
    return _at_tangent(pa, pb, tangent, tc), _at_tangent(qa, qb, tangent, tc)


def _closest_on_segments(points: np.ndarray, a: np.ndarray, b: np.ndarray):
    """For every point (N, 2) and segment (E, 2)->(E, 2): closest points (N, E, 2)."""
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    rel = points[:, None, :] - a[None, :, :]
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(dd > 0.0, np.einsum("nej,ej->ne", rel, d) / np.where(dd > 0, dd, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    return a[None, :, :] + t[..., None] * d[None, :, :]


def _edges(v: np.ndarray):
    """Edges (start, end) of a core: a polygon's sides, a segment, or a point."""
    if len(v) >= 3:
        return v, np.roll(v, -1, axis=0)
    return v[:1], v[-1:]


def _closest_pair(P: np.ndarray, Q: np.ndarray):
    """Closest points (p on P, q on Q) of two disjoint convex cores."""
    best = (np.inf, None, None)
    for verts, (a, b), flip in ((P, _edges(Q), False), (Q, _edges(P), True)):
        c = _closest_on_segments(verts, a, b)
        dist = np.hypot(*(c - verts[:, None, :]).transpose(2, 0, 1))
        k, e = np.unravel_index(int(np.argmin(dist)), dist.shape)
        if dist[k, e] < best[0]:
            p, q = (c[k, e], verts[k]) if flip else (verts[k], c[k, e])
            best = (float(dist[k, e]), p, q)
    return best


def convex_contact(mover: np.ndarray, other: np.ndarray, radius: float = 0.0) -> ContactGeometry:
    """Signed distance, witness points and normal of a mover piece and another piece.

    Parameters
    ----------
    mover : ndarray, shape (K, 2)
        Convex polygon (K >= 3) in world coordinates, either orientation.
    other : ndarray, shape (M, 2)
        The other piece's convex core: a polygon (M >= 3), a segment (M = 2) or
        a point (M = 1).
    radius : float
        The other piece's radius (a capsule or circle); 0 for a polygon.

    Returns
    -------
    ContactGeometry
        ``point`` on the other's boundary, ``mover_point`` on the mover's,
        ``normal`` from the mover into the other, and ``point − mover_point =
        signed_distance · normal``.

    Examples
    --------
    A unit square whose top (y = 0.5) is 0.1 into a circle of radius 0.5 at (0, 0.9):

    >>> sq = np.array([(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)])
    >>> g = convex_contact(sq, np.array([(0.0, 0.9)]), 0.5)
    >>> round(g.signed_distance, 12), g.mover_point, g.normal
    (-0.1, (0.0, 0.5), (0.0, 1.0))
    """
    P = _ccw(np.asarray(mover, dtype=np.float64))
    Q = _ccw(np.asarray(other, dtype=np.float64))
    if len(Q) == 2 and np.array_equal(Q[0], Q[1]):
        Q = Q[:1]  # a segment of length 0 is a point (a circle's core)
    # Face normals of P − Q: P's outward normals and the reverse of Q's.
    axes = np.concatenate([_edge_normals(P), -_edge_normals(Q)])
    support = (P @ axes.T).max(axis=0) - (Q @ axes.T).min(axis=0)
    k = int(np.argmin(support))
    scale = float(np.abs(np.concatenate([P, Q])).max()) + 1.0
    # Cores that touch to rounding count as touching: the direction between two
    # closest points 1e-97 apart is noise, the separating axis is not.
    if support[k] >= -_SUPPORT_RTOL * scale:  # overlap (or touch) by support[k] along axes[k]
        u = axes[k]
        p, q = _overlap_witness(P, Q, u, scale)
    else:
        _, p, q = _closest_pair(P, Q)
        u = (q - p) / float(np.hypot(*(q - p)))
    point = q - radius * u
    signed = float((point - p) @ u)
    return ContactGeometry(
        signed,
        (float(point[0]), float(point[1])),
        (float(p[0]), float(p[1])),
        (float(u[0]) + 0.0, float(u[1]) + 0.0),
    )


def placed(vertices: np.ndarray, pose) -> np.ndarray:
    """Vertices (K, 2) of the body frame carried to pose ``(x, y, θ)`` (world)."""
    x, y, th = (float(v) for v in pose)
    c, s = np.cos(th), np.sin(th)
    v = np.asarray(vertices, dtype=np.float64)
    return np.column_stack([x + c * v[:, 0] - s * v[:, 1], y + s * v[:, 0] + c * v[:, 1]])


def shape_core(shape: pymunk.Shape) -> tuple[np.ndarray, float]:
    """The convex core (world coordinates) and radius of a static pymunk shape."""
    if isinstance(shape, pymunk.Circle):
        o = shape.body.local_to_world(shape.offset)
        return np.array([(o.x, o.y)]), float(shape.radius)
    if isinstance(shape, pymunk.Segment):
        a, b = shape.body.local_to_world(shape.a), shape.body.local_to_world(shape.b)
        return np.array([(a.x, a.y), (b.x, b.y)]), float(shape.radius)
    verts = [shape.body.local_to_world(v) for v in shape.get_vertices()]
    return np.array([(v.x, v.y) for v in verts]), float(shape.radius)


def deepest_pair(mover_pieces, other_pieces) -> ContactGeometry:
    """The pair of pieces with the smallest signed distance, and its geometry.

    Parameters
    ----------
    mover_pieces : sequence of ndarray (K, 2)
        The mover's convex pieces, placed (world coordinates).
    other_pieces : sequence of (core, radius)
        The other's pieces: polygon, segment or point cores with their radii.
    """
    best = None
    for P in mover_pieces:
        for core, radius in other_pieces:
            g = convex_contact(P, core, radius)
            if best is None or g.signed_distance < best.signed_distance:
                best = g
    return best
