"""Exact area moments of polygons and their inertia ellipse (paper, Section 2 and Fig. 1).

The inertia ellipse has the same second area moments as the polygon: with
``λmax ≥ λmin`` the eigenvalues of the central second-moment matrix divided by
the area, ``a = 2·sqrt(λmax)`` and ``b = 2·sqrt(λmin)``, so Eq. (4) holds and
Eq. (5) applies to the polygon.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shapemotion.errors import InputError
from shapemotion.geometry.validity import AREA_RTOL, as_point, points, validate_polygon
from shapemotion.motion.poses import as_points

__all__ = [
    "ISOTROPY_RTOL",
    "InertiaEllipse",
    "inertia_ellipse",
    "polygon_moments",
    "radius_max",
    "to_principal",
]

#: Eigenvalues closer than this (relative) make the ellipse a disc: angle 0.
ISOTROPY_RTOL = 1e-9


def _raw_moments(d: np.ndarray) -> tuple[float, float, float, float, float, float]:
    """Signed ∫1, ∫x, ∫y, ∫x², ∫xy, ∫y² over the polygon by Green's theorem."""
    x0, y0 = d[:, 0], d[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    c = x0 * y1 - x1 * y0
    return (
        float(np.sum(c)) / 2.0,
        float(np.sum((x0 + x1) * c)) / 6.0,
        float(np.sum((y0 + y1) * c)) / 6.0,
        float(np.sum((x0 * x0 + x0 * x1 + x1 * x1) * c)) / 12.0,
        float(np.sum((x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0) * c)) / 24.0,
        float(np.sum((y0 * y0 + y0 * y1 + y1 * y1) * c)) / 12.0,
    )


def polygon_moments(vertices) -> tuple[float, np.ndarray, np.ndarray]:
    """Area, centroid and central second-moment matrix per unit area of a polygon.

    Exact closed forms from Green's theorem, for either winding. The polygon is
    not checked for self-intersection (use :func:`validate_polygon` for that).

    Parameters
    ----------
    vertices : array_like, shape (M, 2)

    Returns
    -------
    area : float
        ``> 0`` whatever the winding.
    centroid : ndarray, shape (2,)
    cov : ndarray, shape (2, 2)
        ``[[mean x², mean xy], [mean xy, mean y²]]`` about the centroid: the
        central second area moments divided by the area. Its eigenvalues are
        ``a²/4`` and ``b²/4`` of the inertia ellipse (Eq. 4).

    Raises
    ------
    ValueError
        For a wrong shape, NaN/inf, fewer than 3 vertices or zero area.

    Examples
    --------
    >>> area, c, cov = polygon_moments([(0, 0), (2, 0), (2, 1), (0, 1)])
    >>> area, c.tolist(), (cov * 12).round(12).tolist()  # mean x² = w²/12
    (2.0, [1.0, 0.5], [[4.0, 0.0], [0.0, 1.0]])
    """
    v = points(vertices, "vertices")
    if len(v) < 3:
        raise InputError(f"vertices: a polygon needs at least 3 vertices, got {len(v)}")
    # Pass 1 about the vertex mean finds the centroid; pass 2 about the centroid
    # gets the second moments without the cancellation of ∫x²/A − cx².
    origin = v.mean(axis=0)
    s, sx, sy, *_ = _raw_moments(v - origin)
    size = float(np.max(np.ptp(v, axis=0)))
    if not abs(s) > AREA_RTOL * size * size:
        raise InputError("vertices: zero area")
    centroid = origin + np.array([sx, sy]) / s
    s, sx, sy, sxx, sxy, syy = _raw_moments(v - centroid)
    # Dividing by the signed area makes the winding irrelevant.
    mx, my = sx / s, sy / s  # ~0: the residual of pass 1
    cov = np.array([[sxx / s - mx * mx, sxy / s - mx * my], [sxy / s - mx * my, syy / s - my * my]])
    return abs(s), centroid + np.array([mx, my]), cov


# --------------------------------------------------------------------------- inertia ellipse


@dataclass(frozen=True)
class InertiaEllipse:
    """The inertia ellipse of a polygon and its principal frame (paper, Fig. 1).

    Attributes
    ----------
    area : float
        Area of the polygon (> 0); it equals ``π a b`` only for an ellipse.
    centroid : tuple of float
        Area centroid, in the vertex frame.
    a, b : float
        Semi-axes, ``a = 2·sqrt(λmax) ≥ b = 2·sqrt(λmin) > 0`` (Eq. 4).
    e : float
        ``b / a`` in (0, 1].
    angle : float
        Direction of the major axis in the vertex frame, radians in (−π/2, π/2];
        exactly 0.0 when the eigenvalues agree to a relative 1e-9 (disc, square).
    """

    area: float
    centroid: tuple[float, float]
    a: float
    b: float
    e: float
    angle: float

    @property
    def offset(self) -> np.ndarray:
        """The principal frame as a pose in the vertex frame, ``(cx, cy, angle)``, shape (3,).

        A principal pose ``P`` corresponds to the vertex-frame pose
        ``compose(P, inverse(offset))``, and a vertex-frame pose ``V`` to the
        principal pose ``compose(V, offset)``.
        """
        return np.array([self.centroid[0], self.centroid[1], self.angle])

    def principal_vertices(self, vertices) -> np.ndarray:
        """``vertices`` in the principal frame; see :func:`to_principal`."""
        return to_principal(vertices, self)


def to_principal(vertices, ellipse: InertiaEllipse) -> np.ndarray:
    """Express vertex-frame points in the principal frame of ``ellipse``.

    Parameters
    ----------
    vertices : array_like, shape (M, 2)
        Points in the vertex frame (any points, not only the polygon's).
    ellipse : InertiaEllipse

    Returns
    -------
    ndarray, shape (M, 2)
        ``R(−angle) (p − centroid)``: centroid at the origin, major axis along +x.

    Examples
    --------
    >>> from shapemotion.geometry import box_vertices
    >>> ell = inertia_ellipse(box_vertices(2.0, 4.0))  # tall box: major axis along y
    >>> ell.angle == np.pi / 2, to_principal([(0.0, 2.0)], ell).round(12).tolist()
    (True, [[2.0, 0.0]])
    """
    p = as_points(vertices, "vertices")
    c, s = math.cos(ellipse.angle), math.sin(ellipse.angle)
    dx = p[:, 0] - ellipse.centroid[0]
    dy = p[:, 1] - ellipse.centroid[1]
    return np.column_stack([c * dx + s * dy, -s * dx + c * dy])


def inertia_ellipse(vertices) -> InertiaEllipse:
    """The inertia ellipse of a simple polygon, concave or convex, either winding.

    Parameters
    ----------
    vertices : array_like, shape (M, 2)
        Validated with :func:`validate_polygon`.

    Returns
    -------
    InertiaEllipse
        ``a = 2·sqrt(λmax)``, ``b = 2·sqrt(λmin)`` with λ the eigenvalues of the
        central second-moment matrix per unit area, so that Eq. (5) gives the mean
        squared displacement of the polygon's points for any shape.

    Examples
    --------
    >>> from shapemotion.geometry import box_vertices
    >>> ell = inertia_ellipse(box_vertices(4.0, 0.4, angle=0.3))
    >>> bool(np.isclose(ell.a, 2 * np.sqrt(16 / 12))), round(ell.angle, 12)
    (True, 0.3)
    """
    v = validate_polygon(vertices)
    area, centroid, cov = polygon_moments(v)
    p, q, r = cov[0, 0], cov[0, 1], cov[1, 1]
    if abs(q) <= 1e-14 * (p + r):
        q = 0.0  # rounding noise: axis-aligned shapes get exactly 0 or π/2
    mean, half_gap = 0.5 * (p + r), math.hypot(0.5 * (p - r), q)
    lmax, lmin = mean + half_gap, mean - half_gap
    c = (float(centroid[0]), float(centroid[1]))
    if 2.0 * half_gap <= ISOTROPY_RTOL * lmax:
        angle = 0.0  # no preferred axis: pick one deterministically
    else:
        angle = 0.5 * math.atan2(2.0 * q, p - r)
        if angle <= -0.5 * math.pi:  # atan2(-0.0, x < 0) is -π
            angle += math.pi
        # mean - half_gap loses ~(a/b)² relative digits in λmin for thin shapes;
        # the moments recomputed in the principal frame lose only ~a/b.
        frame = InertiaEllipse(area, c, 1.0, 1.0, 1.0, angle)
        pcov = polygon_moments(to_principal(v, frame))[2]
        lmax, lmin = float(pcov[0, 0]), float(pcov[1, 1])
    if not lmin > 0:
        raise InputError(f"vertices: degenerate second moments (λmin = {lmin})")
    a, b = 2.0 * math.sqrt(lmax), 2.0 * math.sqrt(lmin)
    return InertiaEllipse(area, c, a, b, b / a, angle)


def radius_max(vertices, center=(0.0, 0.0)) -> float:
    """Largest distance of a vertex from ``center``.

    Parameters
    ----------
    vertices : array_like, shape (M, 2)
    center : array_like, shape (2,)

    Returns
    -------
    float

    Examples
    --------
    >>> radius_max([(3, 4), (1, 0)])
    5.0
    """
    p = as_points(vertices, "vertices")
    if len(p) == 0:
        raise InputError("vertices: expected at least one point, got none")
    c = as_point(center)
    return float(np.max(np.hypot(p[:, 0] - c[0], p[:, 1] - c[1])))
