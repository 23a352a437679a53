"""Motion approximation in the object norm: fit a shape-dependent motion to given poses.

:func:`fit_motion` minimises the weighted sum of squared object-norm distances (Eq. 5)
between the motion at each pose's parameter and the pose (docs/fit.md).
"""

from shapemotion.fit.core import KINDS, METRICS, FitResult, fit_motion
from shapemotion.fit.params import PARAMETRIZATIONS, averaged_knots, parameters

__all__ = [
    "KINDS",
    "METRICS",
    "PARAMETRIZATIONS",
    "FitResult",
    "averaged_knots",
    "fit_motion",
    "parameters",
]
