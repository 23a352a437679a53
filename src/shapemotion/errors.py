"""One hierarchy for every error shapemotion raises on purpose.

::

    ShapemotionError
    └── InputError (also a ValueError)      bad input: the CLI prints one line, exit 2
        ├── ScenarioError                   a scenario file or dict that cannot be used
        ├── DenominatorError                a motion whose rational denominator vanishes
        ├── LimitError                      a size beyond what shapemotion supports
        ├── OutputError                     an output path that cannot be written
        └── UsageError                      a bad command-line value

Anything else that escapes is a bug in shapemotion: the CLI reports it as an internal
error and exits 3. Library messages name library arguments (``weights``, ``e``); the
CLI maps them to its option names in one place (``cli._option_names``).
"""

from __future__ import annotations

__all__ = [
    "DenominatorError",
    "InputError",
    "LimitError",
    "OutputError",
    "ScenarioError",
    "ShapemotionError",
    "UsageError",
]


class ShapemotionError(Exception):
    """Base of every error that shapemotion raises on purpose."""


class InputError(ShapemotionError, ValueError):
    """Bad input: a value, file or option that the caller can correct.

    A ``ValueError`` so that code handling bad arguments in general catches it too.
    """


class LimitError(InputError):
    """A size (samples, obstacles, vertices, pixels, ...) beyond a supported limit."""


class OutputError(InputError):
    """An output the caller named cannot be written (a directory in its place, no
    permission, a full disk). Nothing of the output set was published."""


class UsageError(InputError):
    """A bad command-line value."""


class ScenarioError(InputError):
    """A scenario that cannot be loaded (or, found while running, a motion it cannot make).

    Attributes
    ----------
    file : str
        The file (or the ``source`` given to :func:`shapemotion.scenario_from_dict`).
    field : str or None
        Where in the file, e.g. ``movers[0].body.size[1]``; None for problems
        with the file as a whole (missing, not UTF-8, not TOML).
    message : str
        What is wrong, with the offending value.

    ``str(exc)`` is ``"{file}: {field}: {message}"``, without the field when
    there is none.
    """

    def __init__(self, file, field: str | None, message: str):
        self.file = str(file)
        self.field = field
        self.message = message
        super().__init__(self.file, field, message)

    def __str__(self) -> str:
        if self.field:
            return f"{self.file}: {self.field}: {self.message}"
        return f"{self.file}: {self.message}"


class DenominatorError(InputError):
    """A rational denominator (running weight) reached zero or below.

    Attributes
    ----------
    component : str
        ``"x"``, ``"y"``, ``"theta"`` (or ``"pose"`` where one weight is carried).
    level : int
        Recursion level ``r`` (1-based) whose denominator vanished.
    pair : tuple of int
        Indices ``(i, i + 1)`` of the level ``r − 1`` poses being blended; at
        level 1 these are control poses.
    s : float
        The motion parameter where it happened.
    weight : float
        The running weight found there.
    span : int or None
        For B-spline motions, the knot span holding s.
    s_interval : tuple of float or None
        The interval of s where a proven bound could not exclude the zero (a piece no
        finer split resolves); None when the weight was found vanishing at ``s`` itself.
    mover : str or None
        The mover whose motion it is, once a caller that knows it has said so.
    """

    def __init__(
        self,
        component: str,
        level: int,
        pair: tuple[int, int],
        s: float,
        weight: float,
        span: int | None = None,
        *,
        s_interval: tuple[float, float] | None = None,
        mover: str | None = None,
    ):
        self.component, self.level, self.pair, self.s, self.weight = (
            component,
            level,
            pair,
            s,
            weight,
        )
        self.span = span
        self.s_interval = s_interval
        self.mover = mover
        super().__init__(component, level, pair, s, weight)

    def __reduce__(self):
        # every attribute survives a trip to a worker process and back
        kw = {"s_interval": self.s_interval, "mover": self.mover}
        args = (self.component, self.level, self.pair, self.s, self.weight, self.span)
        return (_denominator_error, (args, kw))

    def __str__(self) -> str:
        pair, level = self.pair, self.level
        where = (
            f"control poses {pair[0]} and {pair[1]}"
            if level == 1
            else f"level-{level - 1} poses {pair[0]} and {pair[1]}"
        )
        in_span = "" if self.span is None else f" in knot span {self.span}"
        at = f"s = {self.s:.6g}"
        if self.s_interval is not None:
            lo, hi = self.s_interval
            at = f"s in [{lo:.9g}, {hi:.9g}] (not excluded down to that width)"
        mover = "" if self.mover is None else f"mover {self.mover!r}: "
        return (
            f"weights: {mover}the rational denominator of the {self.component} component "
            f"vanishes (W = {self.weight:.3g}) when blending {where} at level {level}{in_span}, "
            f"{at}; f_y exceeds 1 for large turns and small e, so unequal weights "
            f"can make W cross zero: bring the weights closer together, raise e or split "
            f"the turn"
        )

    @property
    def message(self) -> str:
        """The message without its leading argument name (for scoped reports)."""
        return str(self).removeprefix("weights: ")


def _denominator_error(args, kw) -> DenominatorError:
    return DenominatorError(*args, **kw)
