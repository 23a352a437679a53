"""Culling: drop obstacles that provably cannot touch a mover or hold its clearance."""

from __future__ import annotations

import numpy as np

from shapemotion.geometry import shape_bounds
from shapemotion.sim.bound import path_bound
from shapemotion.sim.checks import track_poses

__all__ = ["CULL_MIN", "near_obstacles"]

#: Below this many obstacles, culling costs more than it saves.
CULL_MIN = 64


def near_obstacles(tracks, checked, obstacles):
    """The obstacles that could touch a mover or hold its smallest clearance.

    Every body point stays within ``r_max + δ`` of the sampled centroids, with δ
    the motion bound of one grid step, so an obstacle whose box is farther than
    that from the sampled box cannot be touched. The clearance is at most the
    distance ``U`` from a body vertex at some s to a point of any obstacle, so
    an obstacle farther than ``U`` from the motion's box cannot hold the minimum
    either. Dropping the rest leaves contacts and clearance unchanged, and spares
    pymunk thousands of far shapes.

    Parameters
    ----------
    tracks : list of Track
    checked : list of (pieces, r_max)
        From :func:`~shapemotion.sim.checks.check_track`.
    obstacles : list of model.Obstacle

    Returns
    -------
    list of model.Obstacle
        The kept ones, in their order.
    """
    boxes = np.array([shape_bounds(ob.shape) for ob in obstacles], dtype=np.float64)
    keep = np.zeros(len(obstacles), dtype=bool)
    for t, (pieces, r) in zip(tracks, checked, strict=True):
        s = np.linspace(0.0, 1.0, 257)
        p = track_poses(t, s)
        reach = r + float(path_bound(t, s[:-1], s[1:], r).max())
        lo = p[:, :2].min(axis=0) - reach
        hi = p[:, :2].max(axis=0) + reach
        # U from the first piece's vertices at every 32nd sample: any body point to any
        # obstacle point bounds the clearance from above
        q = p[::32]
        c, sn = np.cos(q[:, 2])[:, None], np.sin(q[:, 2])[:, None]
        v = pieces[0]
        qx = (q[:, 0:1] + c * v[:, 0] - sn * v[:, 1]).ravel()
        qy = (q[:, 1:2] + sn * v[:, 0] + c * v[:, 1]).ravel()
        upper = float(np.hypot(boxes[:, 4, None] - qx, boxes[:, 5, None] - qy).min())
        gap_x = np.maximum(0.0, np.maximum(boxes[:, 0] - hi[0], lo[0] - boxes[:, 2]))
        gap_y = np.maximum(0.0, np.maximum(boxes[:, 1] - hi[1], lo[1] - boxes[:, 3]))
        # a small slack on U: the bounds must not drop the obstacle that attains it
        keep |= np.hypot(gap_x, gap_y) <= upper * (1.0 + 1e-9) + 1e-12
    return [ob for ob, k in zip(obstacles, keep, strict=True) if k]
