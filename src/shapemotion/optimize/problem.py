"""The optimisation problem: what varies, in which range, and what is measured.

:func:`problem_from` merges a scenario's ``[optimize]`` table with command-line
values (:func:`parse_vary` for ``--vary`` strings) into a :class:`Problem` of
:class:`Variable` s. A weight range is refused when it allows weights further
apart than ``model.LIMITS["weight_ratio"]`` (the first weight is held at 1), so
no evaluation fails on that limit later.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace

import numpy as np

from shapemotion.errors import InputError
from shapemotion.model import DEFAULTS, LIMITS, OBJECTIVES, Optimize, Scenario, VaryPose
from shapemotion.scenario.fields import VARY_POSE_RE

__all__ = ["Problem", "Variable", "check_weight_range", "parse_vary", "problem_from"]

# the file format's poses[i] grammar, with the component: one definition of an index
_POSE_KEY = re.compile(VARY_POSE_RE.pattern + r"\.(x|y|theta)")
_COMPONENT = {"x": 0, "y": 1, "theta": 2}


@dataclass(frozen=True)
class Variable:
    """One free number of the problem.

    ``kind`` is ``"weight"`` (``index`` is the weight's index, searched as
    log10 w), ``"e"`` or ``"x"``, ``"y"``, ``"theta"`` (``index`` is the control
    pose; theta in radians). ``lo`` and ``hi`` are in natural units.
    """

    name: str
    kind: str
    index: int
    lo: float
    hi: float

    @property
    def log(self) -> bool:
        return self.kind == "weight"

    @property
    def search_bounds(self) -> tuple[float, float]:
        if self.log:
            return (math.log10(self.lo), math.log10(self.hi))
        return (self.lo, self.hi)

    def to_search(self, value: float) -> float:
        return math.log10(value) if self.log else float(value)

    def from_search(self, u: float) -> float:
        v = 10.0 ** float(u) if self.log else float(u)
        return min(max(v, self.lo), self.hi)

    def display(self, value: float) -> float:
        """The value as files and reports write it (theta in degrees)."""
        return math.degrees(value) if self.kind == "theta" else float(value)


@dataclass(frozen=True)
class Problem:
    """A motion-design problem: what varies, what is measured, the budget.

    ``scenario`` is the base scenario, with ``optimize`` set to the merged
    settings (:attr:`settings`), so ``best.toml`` can be optimised again.
    """

    scenario: Scenario
    mover: str
    variables: tuple[Variable, ...]
    objective: str = "swept_area"
    clearance: float = 0.0
    budget: int = 200
    seed: int = 0

    @property
    def settings(self) -> Optimize:
        return self.scenario.optimize

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables)

    def baseline_x(self) -> np.ndarray:
        """The variables' values in the scenario as given (natural units).

        Weights are divided by the first weight (the motion depends only on
        their ratios); e is the mover's, or its body's when the mover has none.
        """
        from shapemotion.pipeline import prepare_mover

        m = self.scenario.mover(self.mover)
        out = []
        for v in self.variables:
            if v.kind == "weight":
                out.append(m.weights[v.index] / m.weights[0])
            elif v.kind == "e":
                out.append(prepare_mover(m).motion.e)
            else:
                out.append(m.poses[v.index][_COMPONENT[v.kind]])
        return np.asarray(out, dtype=np.float64)

    def search_bounds(self) -> list[tuple[float, float]]:
        return [v.search_bounds for v in self.variables]

    def to_search(self, x) -> np.ndarray:
        """Natural values -> search space, clipped into the bounds."""
        u = [
            v.to_search(min(max(float(xi), v.lo), v.hi))
            for v, xi in zip(self.variables, x, strict=True)
        ]
        return np.asarray(u, dtype=np.float64)

    def from_search(self, u) -> np.ndarray:
        return np.asarray(
            [v.from_search(ui) for v, ui in zip(self.variables, u, strict=True)], dtype=np.float64
        )

    def apply(self, x) -> Scenario:
        """The base scenario with the values ``x`` (natural units) written in."""
        sc = self.scenario
        m = sc.mover(self.mover)
        weights = list(m.weights)
        if any(v.kind == "weight" for v in self.variables):
            weights = [w / m.weights[0] for w in weights]
        poses = [list(p) for p in m.poses]
        e = m.e
        for v, xi in zip(self.variables, x, strict=True):
            xi = float(xi)
            if v.kind == "weight":
                weights[v.index] = xi
            elif v.kind == "e":
                e = xi
            else:
                poses[v.index][_COMPONENT[v.kind]] = xi
        new = replace(
            m,
            weights=tuple(float(w) for w in weights),
            e=e,
            poses=tuple(tuple(float(c) for c in p) for p in poses),
        )
        movers = tuple(new if mm.name == self.mover else mm for mm in sc.movers)
        return replace(sc, movers=movers)


def check_weight_range(lo: float, hi: float, option: str = "vary") -> None:
    """Refuse a weight range whose weights may differ by more than the supported ratio.

    The first weight is held at 1 and the others move in ``[lo, hi]``, so two
    weights of one candidate differ by up to ``max(hi, 1) / min(lo, 1)``.

    Raises
    ------
    LimitError
        Naming ``option``, the range, the ratio it allows and the limit.
    """
    from shapemotion.errors import LimitError

    limit = LIMITS["weight_ratio"]
    ratio = max(hi, 1.0) / min(lo, 1.0)
    if ratio > limit:
        raise LimitError(
            f"{option}: weights={lo:g}:{hi:g} lets weights differ by a factor of {ratio:.3g} "
            f"(the first is held at 1), more than the supported ratio of {limit:g}; "
            f"narrow the range, e.g. weights={1 / math.sqrt(limit):g}:{math.sqrt(limit):g}"
        )


def _parse_range(text: str, option: str, whole: str) -> tuple[float, float]:
    parts = text.split(":")
    if len(parts) != 2:
        raise InputError(f"{option}: expected a range LO:HI, got {whole!r}")
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        raise InputError(f"{option}: expected numbers in LO:HI, got {whole!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise InputError(f"{option}: the range must be finite, got {whole!r}")
    if not lo < hi:
        raise InputError(f"{option}: need LO < HI, got {whole!r}")
    return lo, hi


def parse_vary(items, option: str = "vary") -> Optimize:
    """Parse ``--vary`` strings into the ``vary`` part of an :class:`Optimize`.

    Accepted forms (one per string; repeat the option for more):
    ``weights`` (every weight but the first in [0.1, 10]), ``weights=LO:HI``,
    ``e=LO:HI`` (inside (0, 1]) and ``poses[i].x=LO:HI``, ``poses[i].y=LO:HI``,
    ``poses[i].theta=LO:HI`` (degrees).

    Returns
    -------
    Optimize
        Only ``weights``, ``e`` and ``poses`` are set. Pose indices are not
        checked against a mover here (:func:`problem_from` does).

    Raises
    ------
    ValueError
        One line naming the option and the offending string.
    """
    if isinstance(items, str):
        items = [items]
    found: dict = {"weights": None, "e": None}
    poses: dict[int, dict[str, tuple[float, float]]] = {}
    for raw in items:
        if not isinstance(raw, str):
            raise InputError(f"{option}: expected a string, got {raw!r}")
        key, eq, value = raw.strip().replace(" ", "").partition("=")
        if (key in found and found[key] is not None) or key in _pose_keys(poses):
            raise InputError(f"{option}: {key!r} is given twice (last: {raw!r})")
        if key == "weights":
            found["weights"] = (
                _weights_range(value, option, raw) if eq else DEFAULTS["weight_range"]
            )
        elif key == "e":
            found["e"] = _e_range(value if eq else None, option, raw)
        elif m := _POSE_KEY.fullmatch(key):
            if not eq:
                raise InputError(f"{option}: {key} needs a range, e.g. {key}=LO:HI, got {raw!r}")
            lo, hi = _parse_range(value, option, raw)
            if m.group(2) == "theta":
                lo, hi = math.radians(lo), math.radians(hi)
            poses.setdefault(int(m.group(1)), {})[m.group(2)] = (lo, hi)
        else:
            raise InputError(
                f"{option}: unknown variable {raw!r}; use weights, weights=LO:HI, e=LO:HI or "
                f"poses[i].x|y|theta=LO:HI (theta in degrees)"
            )
    if found["weights"] is None and found["e"] is None and not poses:
        raise InputError(f"{option}: nothing to vary")
    vps = tuple(
        VaryPose(i, c.get("x"), c.get("y"), c.get("theta")) for i, c in sorted(poses.items())
    )
    return Optimize(weights=found["weights"], e=found["e"], poses=vps)


def _pose_keys(poses: dict) -> set[str]:
    """``poses[i].c`` keys already given."""
    return {f"poses[{i}].{c}" for i, comps in poses.items() for c in comps}


def _weights_range(value: str, option: str, raw: str) -> tuple[float, float]:
    weights = _parse_range(value, option, raw)
    if not weights[0] > 0:
        raise InputError(f"{option}: weights must be > 0, got {raw!r}")
    check_weight_range(*weights, option)
    return weights


def _e_range(value: str | None, option: str, raw: str) -> tuple[float, float]:
    if value is None:
        raise InputError(f"{option}: e needs a range inside (0, 1], e.g. e=0.05:1, got {raw!r}")
    e = _parse_range(value, option, raw)
    if not (e[0] > 0 and e[1] <= 1):
        raise InputError(f"{option}: e must lie in (0, 1] (e > 1 swaps the axes), got {raw!r}")
    return e


def _number(value, option: str, *, integer: bool = False):
    if isinstance(value, bool):
        raise InputError(f"{option}: expected a number, got {value!r}")
    if isinstance(value, str):
        try:
            value = int(value, 10) if integer else float(value)
        except ValueError:
            what = "an integer" if integer else "a number"
            raise InputError(f"{option}: expected {what}, got {value!r}") from None
    if integer:
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if not isinstance(value, int | np.integer):
            raise InputError(f"{option}: expected an integer, got {value!r}")
        return int(value)
    if not isinstance(value, int | float | np.integer | np.floating):
        raise InputError(f"{option}: expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise InputError(f"{option}: must be finite, got {value!r}")
    return value


def _merge(base: Optimize, vary, objective, clearance, budget, seed) -> Optimize:
    """The table's settings with the command-line values written over them."""
    settings = base
    if vary:
        v = parse_vary(vary)
        settings = replace(settings, weights=v.weights, e=v.e, poses=v.poses)
    if objective is not None:
        if objective not in OBJECTIVES:
            raise InputError(
                f"objective: unknown objective {objective!r}; must be one of "
                f"{', '.join(OBJECTIVES)}"
            )
        settings = replace(settings, objective=objective)
    if clearance is not None:
        c = _number(clearance, "clearance")
        if c < 0:
            raise InputError(f"clearance: must be >= 0, got {clearance!r}")
        settings = replace(settings, clearance=c + 0.0)
    if budget is not None:
        b = _number(budget, "budget", integer=True)
        if not 1 <= b <= LIMITS["budget"]:
            raise InputError(f"budget: must be in [1, {LIMITS['budget']}], got {budget!r}")
        settings = replace(settings, budget=b)
    if seed is not None:
        s = _number(seed, "seed", integer=True)
        if not 0 <= s < 2**63:
            raise InputError(f"seed: must be in [0, 2**63), got {seed!r}")
        settings = replace(settings, seed=s)
    return settings


def _mover_name(scenario: Scenario, settings: Optimize, mover) -> str:
    names = [m.name for m in scenario.movers]
    name = settings.mover if mover is None else mover
    if name is None:
        if len(names) > 1:
            raise InputError(
                f"mover: required: the scenario has several movers ({', '.join(names)})"
            )
        return names[0]
    if name not in names:
        raise InputError(f"mover: no mover named {name!r} (movers: {', '.join(names)})")
    return name


def _pose_variables(settings: Optimize, name: str, n: int) -> list[Variable]:
    out: list[Variable] = []
    seen = set()
    for vp in settings.poses:
        if not 0 <= vp.index < n:
            raise InputError(
                f"vary: poses[{vp.index}]: no such control pose; mover "
                f"{name!r} has poses 0..{n - 1}"
            )
        if vp.index in seen:
            raise InputError(f"vary: poses[{vp.index}] is given twice")
        seen.add(vp.index)
        for comp in ("x", "y", "theta"):
            r = getattr(vp, comp)
            if r is None:
                continue
            lo, hi = r
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise InputError(
                    f"vary: poses[{vp.index}].{comp}: need finite lo < hi, got {lo!r}:{hi!r}"
                )
            out.append(Variable(f"poses[{vp.index}].{comp}", comp, vp.index, float(lo), float(hi)))
    return out


def _variables(
    settings: Optimize, name: str, n: int, motion: str = "bezier"
) -> tuple[Variable, ...]:
    variables: list[Variable] = []
    if settings.weights is not None and motion == "through":
        raise InputError(
            f'vary: weights: mover {name!r} has motion "through", which has no '
            f"weights (its poses are keyframes); vary e or poses[i]"
        )
    if settings.weights is not None:
        lo, hi = settings.weights
        if not (0 < lo < hi and math.isfinite(hi)):
            raise InputError(f"vary: weights range must satisfy 0 < lo < hi, got {lo!r}:{hi!r}")
        check_weight_range(lo, hi)
        variables += [
            Variable(f"weights[{i}]", "weight", i, float(lo), float(hi)) for i in range(1, n)
        ]
    if settings.e is not None:
        lo, hi = settings.e
        if not (0 < lo < hi <= 1):
            raise InputError(f"vary: e range must lie in (0, 1], got {lo!r}:{hi!r}")
        variables.append(Variable("e", "e", -1, float(lo), float(hi)))
    variables += _pose_variables(settings, name, n)
    if not variables:
        what = (
            "the mover has a single weight to vary and it is held at 1"
            if settings.weights is not None
            else "give weights, e or poses[i]"
        )
        raise InputError(f"vary: nothing to vary: {what}")
    return tuple(variables)


def problem_from(
    scenario: Scenario,
    *,
    vary=None,
    objective=None,
    clearance=None,
    budget=None,
    seed=None,
    mover=None,
) -> Problem:
    """Merge a scenario's ``[optimize]`` table with command-line values into a problem.

    Every keyword is optional and may be a string as given on a command line.
    ``vary`` (one string or a list of ``--vary`` strings, see :func:`parse_vary`)
    **replaces** the table's ``[optimize.vary]`` as a whole; the other values
    replace single keys. A scenario without ``[optimize]`` needs ``vary``.

    Raises
    ------
    ValueError
        One line naming the option (``--vary``, ``--objective``, ``--clearance``,
        ``--budget``, ``--seed``, ``--mover``) and the value.

    Examples
    --------
    >>> p = problem_from(scenario, vary=["weights", "e=0.05:1"], budget=60)  # doctest: +SKIP
    >>> p.names  # doctest: +SKIP
    ('weights[1]', 'weights[2]', 'e')
    """
    base = scenario.optimize
    if base is None:
        if not vary:
            raise InputError(
                "vary: nothing to vary: the scenario has no [optimize] table; "
                "give --vary (e.g. --vary weights)"
            )
        base = Optimize()
    settings = _merge(base, vary, objective, clearance, budget, seed)
    name = _mover_name(scenario, settings, mover)
    if mover is not None:
        settings = replace(settings, mover=mover)
    target = scenario.mover(name)
    variables = _variables(settings, name, len(target.poses), target.motion)
    return Problem(
        scenario=replace(scenario, optimize=settings),
        mover=name,
        variables=variables,
        objective=settings.objective,
        clearance=float(settings.clearance),
        budget=int(settings.budget),
        seed=int(settings.seed),
    )
