"""The motion kinds, one row each: everything the rest of the package asks of a kind.

As :mod:`shapemotion.geometry.shapes` keeps its shapes, this table keeps the motion
kinds. A row supplies the evaluation on validated arguments, the validation of the
kind's own arguments (which ones it takes, and their defaults), the degree rule, the
parameters where the velocity may jump, the factory of its proven enclosure and its
independent e = 1 reference. :func:`~shapemotion.motion.dispatch.motion_poses` and
:class:`~shapemotion.motion.value.Motion` read only this table, so a new kind is one
new row (:func:`register_kind`) and no other module changes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from shapemotion.errors import InputError
from shapemotion.motion.bspline import bspline_arguments, bspline_jets
from shapemotion.motion.casteljau import bezier_arguments, bezier_jets, rational_bezier
from shapemotion.motion.through import through_arguments, through_jets

__all__ = [
    "ARGUMENTS",
    "BUILTIN_KINDS",
    "Kind",
    "kind_names",
    "kind_row",
    "register_kind",
    "unregister_kind",
]

#: The keyword arguments a kind may take beyond ``e`` and ``frame``, with the value that
#: means "not given" (what motion_poses accepts for a kind that does not take it).
ARGUMENTS = {"weights": None, "degree": 3, "knots": None, "tangents": None}


@dataclass(frozen=True)
class Kind:
    """One motion kind.

    Attributes
    ----------
    name : str
        As a scenario names it.
    arguments : tuple of str
        The keys of :data:`ARGUMENTS` the kind takes (``"weights"``, ``"degree"``,
        ``"knots"``, ``"tangents"``); the others must be left at their "not given" value.
    resolve : callable
        ``resolve(control, *, e, frame, **given) -> dict``: the validated arguments (numpy
        arrays, ints or None) with their defaults, for ``evaluate``. Raises an
        :class:`~shapemotion.errors.InputError` naming the argument, with validated
        ``control (n+1, 3)``, ``e`` and ``frame``.
    evaluate : callable
        ``evaluate(control, s, *, e, frame, order, **resolved) -> (order+1, K, 3)`` for
        validated ``s`` of shape (K,): poses and their s-derivatives.
    degree : callable
        ``degree(control, resolved) -> int``: the polynomial degree of its pieces.
    breaks : callable
        ``breaks(control, resolved) -> tuple of float``: interior parameters where the
        velocity may jump (a chord-deviation bound must not straddle them).
    enclosure : callable
        ``enclosure(motion) -> object`` with ``bounds(a, b)``, ``poses_at(s)`` and
        ``breaks``: the proven enclosure (``motion.kind_enclosure``) of a
        :class:`~shapemotion.motion.value.Motion` of this kind.
    classical : callable or None
        ``classical(control, s, resolved) -> (K, 3)``: an independent evaluation of the
        e = 1 motion (the rational Bézier in Bernstein form); None: the kind's own
        evaluation at e = 1 is the reference.
    control_name : str
        What the kind calls its control poses in messages ("keyframes" for through).
    """

    name: str
    arguments: tuple[str, ...]
    resolve: Callable
    evaluate: Callable
    degree: Callable
    breaks: Callable
    enclosure: Callable
    classical: Callable | None = None
    control_name: str = "control"


def _builtin_enclosure(motion):
    # imported here: kind_enclosure imports the motion functions, which this table wraps
    from shapemotion.motion.kind_enclosure import motion_enclosure

    extra = {}
    if motion.kind == "bspline":
        extra = {"degree": motion.degree, "knots": motion.knots}
    elif motion.kind == "through":
        extra = {"tangents": motion.tangents}
    return motion_enclosure(
        motion.kind, motion.control, e=motion.e, weights=motion.weights, frame=motion.frame, **extra
    )


def _no_breaks(control, resolved) -> tuple[float, ...]:
    return ()


def _knot_breaks(control, resolved) -> tuple[float, ...]:
    p, t = resolved["degree"], resolved["knots"]
    return tuple(float(k) for k in np.unique(t[p + 1 : control.shape[0]]))


def _join_breaks(control, resolved) -> tuple[float, ...]:
    m = control.shape[0] - 1
    return tuple(float(j) for j in np.arange(1, m) / m)


def _bezier_reference(control, s, resolved) -> np.ndarray:
    return rational_bezier(control, s, resolved["weights"])


BEZIER = Kind(
    name="bezier",
    arguments=("weights",),
    resolve=bezier_arguments,
    evaluate=bezier_jets,
    degree=lambda control, resolved: control.shape[0] - 1,
    breaks=_no_breaks,
    enclosure=_builtin_enclosure,
    classical=_bezier_reference,
)
BSPLINE = Kind(
    name="bspline",
    arguments=("weights", "degree", "knots"),
    resolve=bspline_arguments,
    evaluate=bspline_jets,
    degree=lambda control, resolved: resolved["degree"],
    breaks=_knot_breaks,
    enclosure=_builtin_enclosure,
)
THROUGH = Kind(
    name="through",
    arguments=("tangents",),
    resolve=through_arguments,
    evaluate=through_jets,
    degree=lambda control, resolved: 3,
    breaks=_join_breaks,
    enclosure=_builtin_enclosure,
    control_name="keyframes",
)

#: The kinds shapemotion ships, in the order messages list them.
BUILTIN_KINDS = ("bezier", "bspline", "through")

_TABLE: dict[str, Kind] = {k.name: k for k in (BEZIER, BSPLINE, THROUGH)}


def kind_names() -> tuple[str, ...]:
    """Names of every kind in the table, the shipped ones first.

    Examples
    --------
    >>> kind_names()[:3]
    ('bezier', 'bspline', 'through')
    """
    return tuple(_TABLE)


def kind_row(kind) -> Kind:
    """The table's row of ``kind``; an InputError naming the known kinds otherwise.

    Examples
    --------
    >>> kind_row("bspline").arguments
    ('weights', 'degree', 'knots')
    """
    row = _TABLE.get(kind) if isinstance(kind, str) else None
    if row is None:
        names = ", ".join(map(repr, _TABLE))
        raise InputError(f"kind: must be one of {names}, got {kind!r}")
    return row


def register_kind(row: Kind) -> Kind:
    """Add a kind to the table (for a plug-in or a test); returns the row.

    Raises ValueError when the name is taken or an argument name is unknown.
    """
    if row.name in _TABLE:
        raise ValueError(f"motion kind {row.name!r} is already registered")
    unknown = [a for a in row.arguments if a not in ARGUMENTS]
    if unknown:
        raise ValueError(f"motion kind {row.name!r}: unknown arguments {unknown}")
    _TABLE[row.name] = row
    return row


def unregister_kind(name: str) -> None:
    """Remove a kind that :func:`register_kind` added (the shipped ones stay)."""
    if name in BUILTIN_KINDS:
        raise ValueError(f"motion kind {name!r} ships with shapemotion and cannot be removed")
    _TABLE.pop(name, None)
