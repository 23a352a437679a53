"""Tests of shapemotion.measure.region: the chord region against a brute-force union."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from measure.cases import L_SHAPE, PLANK, polygon_disc, rect, spin, wavy, wiggle
from shapemotion.measure.region import region_geometry
from shapemotion.measure.swept import _body  # the validated body the region expects
from shapemotion.motion.poses import vertices_at

# --------------------------------------------------------------------------- the method


def brute_force(W: np.ndarray) -> shapely.Geometry:
    """Union of every sampled pose and every edge quad, bow-ties split at the crossing."""

    def cross(p, q):
        return p[..., 0] * q[..., 1] - p[..., 1] * q[..., 0]

    a0, a1 = W[:-1], W[1:]
    b0, b1 = np.roll(W, -1, axis=1)[:-1], np.roll(W, -1, axis=1)[1:]
    parts = list(shapely.polygons(W))
    with np.errstate(all="ignore"):
        den = cross(b0 - a0, b1 - a1)
        t = cross(a1 - a0, b1 - a1) / den
        u = cross(a1 - a0, b0 - a0) / den
    bow = (t > 0) & (t < 1) & (u > 0) & (u < 1)  # the edge's two positions cross
    x = a0 + t[..., None] * (b0 - a0)
    parts += list(shapely.polygons(np.stack([a0, b0, b1, a1], axis=2)[~bow]))
    parts += list(shapely.polygons(np.stack([a0[bow], x[bow], a1[bow]], axis=1)))
    parts += list(shapely.polygons(np.stack([b0[bow], x[bow], b1[bow]], axis=1)))
    return shapely.union_all(shapely.make_valid(np.asarray(parts, dtype=object)))


@pytest.mark.parametrize(
    ("vertices", "motion", "tol"),
    [
        (PLANK, spin(math.pi / 2), 1e-12),
        (rect(4, 0.4), wavy, 1e-12),
        # Where a fold leaves an edge through a vertex, the fold is a chord here
        # and a whole quad there; both are within the chords' own error, and
        # ours is the closer of the two to a 4097-sample reference.
        (polygon_disc(1.0, 16), wavy, 1e-5),
        (L_SHAPE, wiggle, 1e-5),
    ],
)
def test_agrees_with_the_brute_force_union(vertices, motion, tol):
    W = vertices_at(motion(np.linspace(0, 1, 201)), np.asarray(vertices, float))
    ours = region_geometry(W)
    ref = brute_force(W)
    assert ours.is_valid
    assert ours.area == pytest.approx(ref.area, rel=tol)
    assert shapely.symmetric_difference(ours, ref).area <= 10 * tol * ref.area


@pytest.mark.parametrize(
    ("vertices", "motion"),
    [(L_SHAPE, wiggle), (PLANK, spin(3 * math.pi)), (polygon_disc(1.0, 12), wavy)],
)
def test_intermediate_poses_are_redundant(vertices, motion):
    # First entry: the first pose and the outward sweeps already hold every
    # sampled pose (the union of everything goes through the slowest path).
    W = vertices_at(motion(np.linspace(0, 1, 201)), np.asarray(vertices, float))
    ours = region_geometry(W)
    everything = region_geometry(W, all_bodies=True)
    assert ours.area == pytest.approx(everything.area, rel=1e-12)


# A star polygon on 17 coarse samples of a random cubic motion (found by fuzzing).
# With GEOS 3.14.1 the plain union_all of its pieces is invalid (nested shells).
COARSE_BODY = [
    (0.4385058194994286, 0.44588034438527435),
    (-0.1972264240135647, 1.755954560079857),
    (-0.6242038154017747, 0.5473420977732892),
    (-1.849204109009981, -0.3302540451568793),
    (-1.233811030786367, -1.4091324616763077),
    (0.3489029995886887, -1.6028112150267284),
    (0.6740406685347888, -0.615808060825095),
    (1.7307919722243803, 0.22130725493281106),
]
COARSE_POSES = [
    (5.721078572894752, 1.0724013695069585, 0.05729774681490386),
    (6.1420216284806735, 0.8364256566741477, -0.003918731067209329),
    (6.331444023794254, 0.712777461644066, -0.059807438670777244),
    (6.311848466768523, 0.6846232829785348, -0.11157617983799918),
    (6.105737665336505, 0.7351296192393747, -0.16043275841107446),
    (5.735614327431227, 0.8474629689884071, -0.20758497823220237),
    (5.223981160985716, 1.004789830787453, -0.25424064314358225),
    (4.593340873932998, 1.1902767031983335, -0.3016075569874135),
    (3.8661961742061006, 1.3870900847828693, -0.3508935236058952),
    (3.065049769738049, 1.5783964741028822, -0.4033063468412269),
    (2.2124043684618706, 1.7473623697201925, -0.46005383053560783),
    (1.3307626783105928, 1.877154270196622, -0.5223437785312373),
    (0.442627407217241, 1.9509386740939911, -0.5913839946703146),
    (-0.4294987368851578, 1.9518820799741214, -0.668382282795039),
    (-1.2631130460635767, 1.8631509863988336, -0.75454644674761),
    (-2.0357128123849892, 1.667911891929949, -0.8510842903702266),
    (-2.724795327916369, 1.3493312951292884, -0.9592036175050884),
]


def test_coarse_steps_survive_a_faulty_overlay():
    W = vertices_at(COARSE_POSES, _body(COARSE_BODY))
    ours = region_geometry(W)
    assert ours.is_valid
    assert ours.area == pytest.approx(region_geometry(W, all_bodies=True).area, rel=1e-9)
    outside = shapely.difference(shapely.polygons(W), ours)
    assert np.sum(shapely.area(outside)) <= 1e-9 * ours.area  # every sampled pose is inside
