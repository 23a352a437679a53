"""Signed distance of a convex polygon and a convex core at many poses at once.

The same quantity as :func:`shapemotion.sim.contact.convex_contact` (its module
docstring defines it), without the witness points, for a batch of B pose pairs in
one pass of numpy: the bisection over the props' path needs thousands of distances,
and the witness points only at a contact's deepest point.

* Overlapping cores: the separating-axis minimum over the edge normals of both
  (the face normals of their Minkowski difference), minus the core's radius.
* Separate cores: the smallest vertex-to-edge distance either way, minus the radius.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ccw", "placed_batch", "signed_distances"]

#: As in :mod:`shapemotion.sim.contact`: cores touching to rounding count as touching.
_SUPPORT_RTOL = 1e-12


def ccw(v: np.ndarray) -> np.ndarray:
    """Vertices (N, 2) counter-clockwise; a segment or point unchanged.

    >>> ccw(np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])).tolist()
    [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]
    """
    v = np.asarray(v, dtype=np.float64)
    if len(v) < 3:
        return v
    area2 = float(np.dot(v[:, 0], np.roll(v[:, 1], -1)) - np.dot(np.roll(v[:, 0], -1), v[:, 1]))
    return v if area2 >= 0.0 else v[::-1]


def placed_batch(v: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """Local vertices (N, 2) carried to each pose (B, 3): world vertices (B, N, 2)."""
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    x = poses[:, 0:1] + c * v[None, :, 0] - s * v[None, :, 1]
    y = poses[:, 1:2] + s * v[None, :, 0] + c * v[None, :, 1]
    return np.stack([x, y], axis=-1)


def _normals(w: np.ndarray) -> np.ndarray:
    """Outward unit edge normals (B, E, 2) of ccw polygons (B, N, 2); ± for a segment."""
    n = w.shape[1]
    if n == 1:
        return np.zeros((w.shape[0], 0, 2))
    e = (np.roll(w, -1, axis=1) - w) if n >= 3 else (w[:, 1:] - w[:, :1])
    length = np.hypot(e[..., 0], e[..., 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        nrm = np.stack([e[..., 1], -e[..., 0]], axis=-1) / length[..., None]
    nrm = np.where(length[..., None] > 0.0, nrm, 0.0)  # a repeated vertex: no axis
    return nrm if n >= 3 else np.concatenate([nrm, -nrm], axis=1)


def _vertex_edge(points: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Smallest distance (B,) from any of the points (B, K, 2) to the edges of w (B, N, 2)."""
    if w.shape[1] >= 3:
        a, b = w, np.roll(w, -1, axis=1)
    else:
        a, b = w[:, :1], w[:, -1:]
    d = b - a  # (B, E, 2)
    dd = np.einsum("bej,bej->be", d, d)
    rel = points[:, :, None, :] - a[:, None, :, :]  # (B, K, E, 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.einsum("bkej,bej->bke", rel, d) / dd[:, None, :]
    t = np.clip(np.where(dd[:, None, :] > 0.0, t, 0.0), 0.0, 1.0)
    gap = rel - t[..., None] * d[:, None, :, :]
    return np.hypot(gap[..., 0], gap[..., 1]).min(axis=(1, 2))


def signed_distances(mover: np.ndarray, other: np.ndarray, radius: float = 0.0) -> np.ndarray:
    """Signed distances (B,) of placed mover polygons and placed cores.

    Parameters
    ----------
    mover : ndarray, shape (B, K, 2)
        Counter-clockwise convex polygons (K >= 3), world coordinates.
    other : ndarray, shape (B, M, 2)
        Counter-clockwise convex polygons (M >= 3), segments (M = 2) or points (M = 1).
    radius : float
        The cores' radius (a capsule or circle); 0 for a polygon.

    Examples
    --------
    A unit square 0.1 into a circle of radius 0.5 at (0, 0.9), and 0.4 below it:

    >>> sq = np.array([(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)])
    >>> pts = np.array([[[0.0, 0.9]], [[0.0, 1.4]]])
    >>> signed_distances(np.stack([sq, sq]), pts, 0.5).round(12).tolist()
    [-0.1, 0.4]
    """
    axes = np.concatenate([_normals(mover), -_normals(other)], axis=1)  # (B, A, 2)
    top = np.einsum("bkj,baj->bka", mover, axes).max(axis=1)
    bottom = np.einsum("bmj,baj->bma", other, axes).min(axis=1)
    support = np.where(np.any(axes != 0.0, axis=-1), top - bottom, np.inf).min(axis=1)
    scale = np.abs(np.concatenate([mover, other], axis=1)).max(axis=(1, 2)) + 1.0
    overlap = support >= -_SUPPORT_RTOL * scale
    apart = np.minimum(_vertex_edge(mover, other), _vertex_edge(other, mover))
    return np.where(overlap, -support, apart) - radius
