"""Polygons with holes: validity, convex pieces (for pymunk) and a drawable outline.

A polygon with holes cannot be one ``pymunk.Poly`` nor one simple outline. Its convex
pieces come from GEOS's constrained Delaunay triangulation of the polygon with its
holes (every ring edge kept, no vertex added), merged across diagonals while the
union stays convex (Hertel–Mehlhorn, as for simple polygons in
:mod:`~shapemotion.geometry.convex`): they tile the polygon and leave every hole empty.
"""

from __future__ import annotations

import numpy as np
import shapely

from shapemotion.errors import InputError
from shapemotion.geometry.convex import merged_pieces, triangle_indices
from shapemotion.geometry.validity import points, shoelace

__all__ = ["holed_pieces", "holed_polygon", "keyhole_ring"]


def _ring(ring, name: str, ccw: bool) -> np.ndarray:
    v = points(ring, name)
    if len(v) < 3:
        raise InputError(f"{name}: a ring needs at least 3 vertices, got {len(v)}")
    area = shoelace(v)
    if area == 0.0:
        raise InputError(f"{name}: the ring has zero area")
    return v if (area > 0) == ccw else v[::-1]


def holed_polygon(shell, holes, name: str = "polygon"):
    """The valid shapely polygon of ``shell`` and ``holes``, shell CCW and holes CW.

    Parameters
    ----------
    shell : array_like, shape (M, 2)
    holes : sequence of array_like, shape (K_h, 2)
        Without closing vertices (a closing copy is dropped); either winding.

    Returns
    -------
    shapely.Polygon

    Raises
    ------
    InputError
        Naming the ring and GEOS's reason (for example ``Self-intersection[1 1]``,
        ``Hole lies outside shell``) when the polygon is not valid.

    Examples
    --------
    >>> holed_polygon([(0, 0), (4, 0), (4, 4), (0, 4)], [[(1, 1), (2, 1), (2, 2)]]).area
    15.5
    """
    s = _ring(shell, f"{name}.shell", ccw=True)
    hs = [_ring(h, f"{name}.holes[{k}]", ccw=False) for k, h in enumerate(holes)]
    poly = shapely.Polygon(s, hs)
    if not shapely.is_valid(poly):
        raise InputError(f"{name}: not a valid polygon: {shapely.is_valid_reason(poly)}")
    return poly


def holed_pieces(shell, holes, name: str = "polygon") -> list[np.ndarray]:
    """Convex counter-clockwise pieces that tile a polygon with holes exactly.

    Parameters
    ----------
    shell, holes
        As for :func:`holed_polygon`.

    Returns
    -------
    list of ndarray, shape (K, 2)
        Strictly convex, counter-clockwise, no collinear vertices; their vertices are
        ring vertices, their union is the polygon and no two overlap.

    Examples
    --------
    >>> sq = [(0, 0), (3, 0), (3, 3), (0, 3)]
    >>> pieces = holed_pieces(sq, [[(1, 1), (2, 1), (2, 2), (1, 2)]])
    >>> len(pieces), sum(shapely.Polygon(p).area for p in pieces)
    (4, 8.0)
    """
    poly = holed_polygon(shell, holes, name)
    rings = [poly.exterior, *poly.interiors]
    v = np.concatenate([np.asarray(r.coords, dtype=np.float64)[:-1] for r in rings])
    return merged_pieces(v, triangle_indices(poly, v))


def keyhole_ring(shell, holes) -> np.ndarray:
    """One closed path around the shell and, by a bridge out and back, every hole.

    The path runs the shell counter-clockwise back to its first vertex, then for each
    hole goes by the shell vertex nearest to it round the hole clockwise and back.
    Each bridge is run once each way, so it adds nothing to the winding number: filled
    by the nonzero or the even-odd rule, the path covers the polygon and leaves the
    holes empty. For
    drawing only (it is weakly simple, not simple).

    Returns
    -------
    ndarray, shape (M, 2)
    """
    s = _ring(shell, "shell", ccw=True)
    path = [s, s[:1]]
    for k, h in enumerate(holes):
        hv = _ring(h, f"holes[{k}]", ccw=False)
        near = int(np.argmin(np.hypot(s[:, 0] - hv[0, 0], s[:, 1] - hv[0, 1])))
        path += [s[near : near + 1], hv, hv[:1], s[near : near + 1], s[:1]]
    return np.concatenate(path)
