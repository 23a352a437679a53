import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from shapemotion.motion.poses import as_poses, compose, inverse, relative, vertices_at

coord = st.floats(-50, 50)
angle = st.floats(-10, 10)
pose = st.tuples(coord, coord, angle)


@given(pose, pose)
def test_relative_undoes_compose(a, b):
    np.testing.assert_allclose(relative(a, compose(a, b)), b, atol=1e-9)


@given(pose)
def test_inverse_is_identity(a):
    np.testing.assert_allclose(compose(a, inverse(a)), [0, 0, 0], atol=1e-9)


@given(pose, pose, st.tuples(coord, coord))
def test_vertices_at_composes(a, b, pt):
    # Placing a point with b, then with a, equals placing it with a∘b.
    via_b = vertices_at([b], [pt])[0]
    twice = vertices_at([a], via_b)[0]
    once = vertices_at([compose(a, b)], [pt])[0]
    np.testing.assert_allclose(twice, once, atol=1e-8)


def test_vertices_at_quarter_turn():
    # (1, 0) turned by 90° about the origin, then moved by (2, 3): (2, 4).
    out = vertices_at([[2, 3, np.pi / 2]], [[1, 0]])
    np.testing.assert_allclose(out, [[[2, 4]]], atol=1e-12)


@pytest.mark.parametrize(
    "bad, match",
    [
        ([1, 2], r"shape \(N, 3\)"),
        ([[1, 2, np.nan]], r"poses\[0\]\[2\]: must be finite"),
        ("abc", "expected"),
    ],
)
def test_as_poses_rejects(bad, match):
    with pytest.raises(ValueError, match=match):
        as_poses(bad)
