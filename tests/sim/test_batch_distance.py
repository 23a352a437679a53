"""sim.batch_distance agrees with sim.contact.convex_contact, pose by pose."""

from __future__ import annotations

import numpy as np
import pytest

from shapemotion.geometry import box_vertices
from shapemotion.sim.batch_distance import ccw, placed_batch, signed_distances
from shapemotion.sim.contact import convex_contact, placed

TRIANGLE = np.array([[0.0, 0.0], [1.2, 0.1], [0.3, 0.9]])
HEXAGON = np.array([[np.cos(a), np.sin(a)] for a in np.linspace(0, 2 * np.pi, 7)[:-1]]) * 0.7


@pytest.mark.parametrize(
    ("other", "radius"),
    [
        (box_vertices(0.4, 1.0), 0.0),
        (HEXAGON, 0.0),
        (np.zeros((1, 2)), 0.35),  # a circle
        (np.array([[-0.5, 0.0], [0.5, 0.0]]), 0.1),  # a capsule
    ],
)
@pytest.mark.parametrize("mover", [box_vertices(0.2, 2.0), TRIANGLE])
def test_batch_equals_convex_contact_at_random_poses(mover, other, radius):
    # an independent second method: the per-pose routine with witness points
    rng = np.random.default_rng(7)
    n = 400
    mp = np.column_stack([rng.uniform(-1.5, 1.5, (n, 2)), rng.uniform(-4, 4, n)])
    op = np.column_stack([rng.uniform(-0.3, 0.3, (n, 2)), rng.uniform(-4, 4, n)])
    got = signed_distances(placed_batch(ccw(mover), mp), placed_batch(ccw(other), op), radius)
    want = [
        convex_contact(placed(mover, a), placed(other, b), radius).signed_distance
        for a, b in zip(mp, op, strict=True)
    ]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    assert (got < 0).any() and (got > 0).any()  # both branches were taken


def test_placed_batch_equals_placed():
    poses = np.array([[1.0, -2.0, 0.3], [0.0, 0.5, -2.0]])
    got = placed_batch(TRIANGLE, poses)
    for g, p in zip(got, poses, strict=True):
        np.testing.assert_allclose(g, placed(TRIANGLE, p), atol=1e-15)
