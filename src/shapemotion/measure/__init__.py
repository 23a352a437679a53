"""Measures of a motion: the swept region, its area and its overlap with obstacles.

Modules: :mod:`~shapemotion.measure.swept` (sampling, the public ``swept_region``),
:mod:`~shapemotion.measure.region` with :mod:`~shapemotion.measure.pieces` and
:mod:`~shapemotion.measure.loops` (the region of the chord motion through samples),
:mod:`~shapemotion.measure.overlap` (obstacles as geometry, overlap areas).
"""

from shapemotion.measure.overlap import ROUND_SEGMENTS, obstacle_geometry, swept_overlap_area
from shapemotion.measure.swept import MAX_SAMPLES, SweptRegion, swept_area, swept_region

__all__ = [
    "MAX_SAMPLES",
    "ROUND_SEGMENTS",
    "SweptRegion",
    "obstacle_geometry",
    "swept_area",
    "swept_overlap_area",
    "swept_region",
]
