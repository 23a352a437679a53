"""``Motion``: one shape-dependent motion as a frozen, hashable value.

The motion functions (:func:`~shapemotion.motion.casteljau.casteljau`,
:func:`~shapemotion.motion.bspline.bspline`, :func:`~shapemotion.motion.through.through`)
stay pure functions on arrays; a :class:`Motion` holds their arguments, validated once
when it is made, and evaluates through the same code (the kind's row in
:mod:`shapemotion.motion.kinds`), so its poses equal the functions' bit for bit.
"""

from __future__ import annotations

from dataclasses import FrozenInstanceError

import numpy as np

from shapemotion.errors import InputError
from shapemotion.motion._checks import check_control, check_frame, check_order
from shapemotion.motion.interpolants import check_e, check_s
from shapemotion.motion.kinds import kind_row

__all__ = ["Motion"]

#: The array arguments a Motion stores (read-only copies), beside the int ``degree``.
_ARRAYS = ("weights", "knots", "tangents")


def _frozen_array(value) -> np.ndarray | None:
    if value is None:
        return None
    arr = np.array(value, dtype=np.float64)  # a copy: the caller's array may change
    arr.flags.writeable = False
    return arr


def _key_part(value):
    """A hashable, value-comparable stand-in for an argument (floats compare as numbers)."""
    if isinstance(value, np.ndarray):
        return (value.shape, tuple(float(v) for v in value.ravel()))
    return value


class Motion:
    """A motion of any kind: its control poses and the settings that shape it.

    Parameters
    ----------
    kind : str
        A kind of the table (``motion.kinds``): ``"bezier"``, ``"bspline"``,
        ``"through"`` or a registered one.
    control : array_like, shape (n+1, 3)
        Principal-frame control poses ``(x, y, theta)``, theta in radians (keyframes for
        ``"through"``); limits as for :func:`~shapemotion.motion.casteljau.casteljau`.
    e : float
        Shape ratio ``b/a`` of the inertia ellipse, in (0, 1].
    weights : array_like, shape (n+1,), optional
        Kinds that take weights: default all 1 (stored resolved); others: must be None.
    frame : {"start", "world", "pair"}
    degree : int, optional
        ``"bspline"``: default 3. Other kinds: None (or their own degree, which
        :attr:`degree` then reports: n for a Bézier motion, 3 for ``"through"``).
    knots : array_like, optional
        ``"bspline"``: default clamped uniform (stored resolved); others: None.
    tangents : array_like, shape (n+1, 3), optional
        ``"through"``: default None (Catmull–Rom); others: None.

    Raises
    ------
    InputError
        Naming the argument, with the motion functions' messages (validated once, here).

    Notes
    -----
    Equal motions (the same kind and numbers) compare and hash equal; the arrays it
    holds are read-only copies. ``degree``, ``knots`` and ``weights`` hold resolved
    values, so ``Motion("bspline", c, e=0.5)`` equals the motion with the clamped uniform
    knots and unit weights spelled out; ``tangents=None`` is kept as None.

    Examples
    --------
    >>> m = Motion("bezier", [[0, 0, 0], [1, 2, 0.5], [3, 0, 1.0]], e=0.3)
    >>> m.degree, m.breaks, m.weights.tolist()
    (2, (), [1.0, 1.0, 1.0])
    >>> m.poses([0.0, 1.0]).tolist()
    [[0.0, 0.0, 0.0], [3.0, 0.0, 1.0]]
    >>> m.derivatives([0.5], 1).shape
    (2, 1, 3)
    >>> m == Motion("bezier", m.control, e=0.3, weights=[1, 1, 1]), m.classical().e
    (True, 1.0)
    """

    __slots__ = (
        "_enc",
        "_key",
        "_resolved",
        "_row",
        "control",
        "degree",
        "e",
        "frame",
        "kind",
        "knots",
        "tangents",
        "weights",
    )

    def __init__(
        self,
        kind: str,
        control,
        *,
        e,
        weights=None,
        frame: str = "start",
        degree: int | None = None,
        knots=None,
        tangents=None,
    ):
        row = kind_row(kind)
        ctrl = check_control(control, row.control_name)
        e = check_e(e)
        frame = check_frame(frame)
        given = {"weights": weights, "degree": degree, "knots": knots, "tangents": tangents}
        for name, value in given.items():
            if name not in row.arguments and name != "degree" and value is not None:
                raise InputError(f"{name}: not used by motion kind {kind!r}, got {value!r}")
        taken = {a: given[a] for a in row.arguments if given[a] is not None}
        resolved = {
            name: _frozen_array(value) if name in _ARRAYS else value
            for name, value in row.resolve(ctrl, e=e, frame=frame, **taken).items()
        }
        own_degree = int(row.degree(ctrl, resolved))
        if "degree" not in row.arguments and degree is not None and degree != own_degree:
            raise InputError(
                f"degree: motion kind {kind!r} of these control poses has degree "
                f"{own_degree}; leave it out, got {degree!r}"
            )
        # a kind's resolve may leave a check to its evaluation (a registered kind): one
        # evaluation at s = 0, where no denominator can vanish, refuses it here, once
        row.evaluate(ctrl, np.zeros(1), e=e, frame=frame, order=0, **resolved)
        ctrl = _frozen_array(ctrl)
        self._set("_row", row)
        self._set("_resolved", resolved)
        self._set("kind", row.name)
        self._set("control", ctrl)
        self._set("e", e)
        self._set("frame", frame)
        self._set("degree", own_degree)
        for name in _ARRAYS:
            self._set(name, resolved.get(name))
        self._set("_enc", None)
        arrays = (ctrl, *(resolved.get(n) for n in _ARRAYS))
        key = (row.name, e, frame, own_degree, *(_key_part(v) for v in arrays))
        self._set("_key", key)

    def _set(self, name, value):
        object.__setattr__(self, name, value)

    def __setattr__(self, name, value):
        raise FrozenInstanceError(f"cannot assign to field {name!r}: a Motion is frozen")

    def __delattr__(self, name):
        raise FrozenInstanceError(f"cannot delete field {name!r}: a Motion is frozen")

    def __eq__(self, other):
        if not isinstance(other, Motion):
            return NotImplemented
        return self._key == other._key

    def __hash__(self):
        return hash(self._key)

    def __reduce__(self):
        return (_rebuild, (self.arguments(),))

    def __repr__(self):
        extra = "".join(
            f", {name}={getattr(self, name).tolist()!r}"
            for name in ("weights", "knots", "tangents")
            if getattr(self, name) is not None
        )
        return (
            f"Motion({self.kind!r}, {self.control.tolist()!r}, e={self.e!r}, "
            f"frame={self.frame!r}, degree={self.degree}{extra})"
        )

    # ---------------------------------------------------------------- arguments

    def arguments(self) -> dict:
        """The keyword arguments that rebuild this motion: ``Motion(**m.arguments())``."""
        args = {"kind": self.kind, "control": self.control, "e": self.e, "frame": self.frame}
        for name in self._row.arguments:
            args[name] = getattr(self, name)
        return args

    def replace(self, **changes) -> Motion:
        """A motion with some arguments changed (validated as a new one)."""
        return Motion(**{**self.arguments(), **changes})

    def classical(self) -> Motion:
        """The e = 1 motion of the same kind on the same control poses and settings."""
        return self.replace(e=1.0)

    # ---------------------------------------------------------------- evaluation

    def _jets(self, s, order):
        s_arr = check_s(s)
        out = self._row.evaluate(
            self.control, s_arr, e=self.e, frame=self.frame, order=order, **self._resolved
        )
        return out

    def poses(self, s) -> np.ndarray:
        """Principal-frame poses at s: shape (K, 3), or (3,) for a scalar s.

        Equal to the motion function of the kind (``casteljau`` …) on these arguments.
        """
        out = self._jets(s, 0)[0]
        return out[0] if np.ndim(s) == 0 else out

    def derivatives(self, s, order: int = 1) -> np.ndarray:
        """``[pose, dpose/ds, d²pose/ds²]`` up to ``order``: shape (order+1, K, 3).

        Exact (docs/math.md, "Derivatives"); at a knot or join those of the piece to the
        right. A scalar s gives (order+1, 3).
        """
        order = check_order(order)
        out = self._jets(s, order)
        return out[:, 0] if np.ndim(s) == 0 else out

    def classical_poses(self, s) -> np.ndarray:
        """Poses of :meth:`classical`, from the kind's independent e = 1 reference where it
        has one (the rational Bézier in Bernstein form); shape (K, 3)."""
        s_arr = check_s(s)
        if self._row.classical is not None:
            return self._row.classical(self.control, s_arr, self._resolved)
        return self.classical().poses(s_arr)

    @property
    def breaks(self) -> tuple[float, ...]:
        """Interior parameters where the velocity may jump (knots, keyframe joins)."""
        return self._row.breaks(self.control, self._resolved)

    # ---------------------------------------------------------------- proven bounds

    @property
    def enclosure(self):
        """The proven enclosure of this motion (``motion.kind_enclosure``), made once."""
        if self._enc is None:
            self._set("_enc", self._row.enclosure(self))
        return self._enc

    def bounds(self, a, b):
        """Proven bounds on the s-derivatives over the steps ``[a[k], b[k]]``
        (:class:`~shapemotion.motion.enclosure.DerivativeBounds`)."""
        return self.enclosure.bounds(a, b)

    def speed_bound(self, a, b, r_max: float) -> np.ndarray:
        """Proven ``sup |d'| + r_max·|θ'|`` over each step ``[a[k], b[k]]``, shape (M,).

        Steps whose denominators the enclosure cannot exclude are split
        (``motion.kind_enclosure.speed_bound``).

        Examples
        --------
        >>> m = Motion("bezier", [[0, 0, 0], [3, 4, 1]], e=1.0)
        >>> bool(np.allclose(m.speed_bound([0.0], [1.0], 2.0), 5.0 + 2.0 * 1.0))
        True
        """
        from shapemotion.motion.kind_enclosure import speed_bound

        return speed_bound(self.enclosure, a, b, float(r_max))


def _rebuild(arguments: dict) -> Motion:
    return Motion(**arguments)
