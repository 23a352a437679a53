"""A toy motion kind for the tests that a kind is one row of ``motion.kinds``.

``"hops"``: piecewise two-pose shape-dependent motions through its control poses, pose
j at s = j/m, each hop the two-pose blend of Eq. (25) in the local parameter u = m·s − j.
It is written with public names only (``Kind``, ``register_kind``, ``casteljau``,
``MotionEnclosure``), as a plug-in would be, so the same row can be registered for the
pipeline, report and CLI tests once those read the table.
"""

from __future__ import annotations

import contextlib

import numpy as np

from shapemotion.motion import Kind, casteljau, register_kind, unregister_kind

NAME = "hops"


def _resolve(control, *, e, frame):
    return {}


def _evaluate(control, s, *, e, frame, order):
    m = control.shape[0] - 1
    seg = np.minimum((s * m).astype(np.intp), m - 1)
    out = np.empty((order + 1, s.shape[0], 3))
    for j in np.unique(seg).tolist():
        here = seg == j
        u = np.clip(s[here] * m - j, 0.0, 1.0)
        jets = casteljau(control[j : j + 2], u, e=e, frame=frame, order=order)
        jets = jets[None] if order == 0 else jets
        out[:, here] = jets * (float(m) ** np.arange(order + 1))[:, None, None]  # d/ds = m·d/du
    return out


def _breaks(control, resolved):
    m = control.shape[0] - 1
    return tuple(float(j) / m for j in range(1, m))


def _enclosure(motion):
    # Degree-1 B-spline on clamped uniform knots: the same hops (frame "start" of a
    # two-pose blend is its own first pose's frame, which B-spline frame "pair" uses).
    from shapemotion.motion.kind_enclosure import MotionEnclosure

    frame = "world" if motion.frame == "world" else "pair"
    return MotionEnclosure("bspline", motion.control, e=motion.e, frame=frame, degree=1)


HOPS = Kind(
    name=NAME,
    arguments=(),
    resolve=_resolve,
    evaluate=_evaluate,
    degree=lambda control, resolved: 1,
    breaks=_breaks,
    enclosure=_enclosure,
)


@contextlib.contextmanager
def hops_registered():
    """Register :data:`HOPS` for the duration of a ``with`` block."""
    register_kind(HOPS)
    try:
        yield HOPS
    finally:
        unregister_kind(NAME)
