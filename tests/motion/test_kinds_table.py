"""The table of motion kinds: a new kind is one registered row, read by Motion and
motion_poses without any other module knowing it."""

from __future__ import annotations

import numpy as np
import pytest

from motion._motion_helpers import FRAMES, random_control
from motion._toy_kind import HOPS, NAME, hops_registered
from shapemotion.errors import InputError
from shapemotion.motion import Motion, interpolants, kind_names, kind_row, motion_poses
from shapemotion.motion.kinds import BUILTIN_KINDS, register_kind, unregister_kind


def _hop_by_hand(control, s, e, frame):
    """Two-pose blends written out from Eq. (25) (unit weights): the translation split
    along the hop's frame, f_x, f_y from ``interpolants``, θ linear in u."""
    m = control.shape[0] - 1
    seg = np.minimum((s * m).astype(int), m - 1)
    u = s * m - seg
    p0, p1 = control[seg], control[seg + 1]
    phi = np.zeros_like(u) if frame == "world" else p0[:, 2]
    c, si = np.cos(phi), np.sin(phi)
    dx, dy = p1[:, 0] - p0[:, 0], p1[:, 1] - p0[:, 1]
    du, dv = c * dx + si * dy, -si * dx + c * dy
    fx, fy = interpolants(u, p1[:, 2] - p0[:, 2], e)
    a, b = fx * du, fy * dv
    return np.column_stack(
        [p0[:, 0] + c * a - si * b, p0[:, 1] + si * a + c * b, p0[:, 2] + u * (p1[:, 2] - p0[:, 2])]
    )


@pytest.mark.parametrize("frame", FRAMES)
def test_a_registered_toy_kind_runs_through_motion_and_motion_poses(frame):
    rng = np.random.default_rng(FRAMES.index(frame))
    ctrl = random_control(rng, 5)
    s = np.r_[rng.uniform(0, 1, 200), np.arange(5) / 4]
    with hops_registered():
        assert NAME in kind_names()
        motion = Motion(NAME, ctrl, e=0.2, frame=frame)
        want = _hop_by_hand(ctrl, s, 0.2, frame)
        np.testing.assert_allclose(motion.poses(s), want, rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            motion_poses(NAME, ctrl, s, e=0.2, frame=frame), want, rtol=0, atol=1e-12
        )
        assert motion.degree == 1
        assert motion.breaks == (0.25, 0.5, 0.75)
        # velocity: one-sided differences inside each hop, m·du/ds scaling included
        h = 1e-6
        inner = np.array([0.1, 0.35, 0.6, 0.85])
        fd = (
            _hop_by_hand(ctrl, inner + h, 0.2, frame) - _hop_by_hand(ctrl, inner - h, 0.2, frame)
        ) / (2 * h)
        np.testing.assert_allclose(motion.derivatives(inner, 1)[1], fd, rtol=1e-6, atol=1e-6)
        # the row's enclosure factory: a proven speed is at least every sampled speed
        r_max = 0.7
        grid = np.linspace(0, 1, 41)
        bound = motion.speed_bound(grid[:-1], grid[1:], r_max)
        mid = 0.5 * (grid[:-1] + grid[1:])
        d = motion.derivatives(mid, 1)[1]
        speed = np.hypot(d[:, 0], d[:, 1]) + r_max * np.abs(d[:, 2])
        assert np.all(bound >= speed * (1 - 1e-12))
    assert NAME not in kind_names()
    with pytest.raises(InputError, match="kind: must be one of"):
        Motion(NAME, ctrl, e=0.2)


def test_toy_kind_refuses_arguments_it_does_not_take():
    ctrl = random_control(np.random.default_rng(1), 3)
    with hops_registered():
        with pytest.raises(InputError, match=r"^weights: not used by motion kind 'hops'"):
            Motion(NAME, ctrl, e=0.5, weights=[1, 2, 1])
        with pytest.raises(InputError, match=r"^knots: not used by motion kind 'hops'"):
            motion_poses(NAME, ctrl, 0.5, e=0.5, knots=[0, 0, 1, 1])
        with pytest.raises(InputError, match=r"^degree: motion kind 'hops' .* has degree 1"):
            Motion(NAME, ctrl, e=0.5, degree=2)


def test_registration_is_checked_and_the_shipped_kinds_stay():
    with hops_registered(), pytest.raises(ValueError, match="already registered"):
        register_kind(HOPS)
    with pytest.raises(ValueError, match="unknown arguments"):
        register_kind(type(HOPS)(**{**HOPS.__dict__, "name": "odd", "arguments": ("speed",)}))
    for name in BUILTIN_KINDS:
        with pytest.raises(ValueError, match="cannot be removed"):
            unregister_kind(name)
    assert kind_names() == BUILTIN_KINDS


def test_kind_rows_say_what_each_kind_takes():
    assert kind_row("bezier").arguments == ("weights",)
    assert kind_row("bspline").arguments == ("weights", "degree", "knots")
    assert kind_row("through").arguments == ("tangents",)
    assert kind_row("through").control_name == "keyframes"
    with pytest.raises(
        InputError, match=r"^kind: must be one of 'bezier', 'bspline', 'through', got 'nurbs'"
    ):
        kind_row("nurbs")
