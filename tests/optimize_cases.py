"""Small optimisation problems shared by the tests of shapemotion.optimize (tests/optimize/)."""

from __future__ import annotations

from shapemotion import optimize as opt
from shapemotion.scenario import scenario_from_dict

PLANK = {"type": "box", "size": [4.0, 0.4]}


def scenario(
    poses,
    *,
    obstacles=(),
    vary=None,
    budget=40,
    seed=0,
    clearance=None,
    objective=None,
    weights=None,
    e=None,
):
    mover = {"name": "plank", "body": PLANK, "poses": [list(p) for p in poses]}
    if weights is not None:
        mover["weights"] = list(weights)
    if e is not None:
        mover["e"] = e
    data = {"name": "t", "movers": [mover], "obstacles": list(obstacles)}
    if vary is not None:
        table = {"budget": budget, "seed": seed, "vary": vary}
        if clearance is not None:
            table["clearance"] = clearance
        if objective is not None:
            table["objective"] = objective
        data["optimize"] = table
    return scenario_from_dict(data)


def post(name, x, y, r=0.5):
    return {"name": name, "type": "circle", "center": [x, y], "radius": r}


# A 4 x 0.4 plank from (0, 0) to (20, 0), its middle pose (10, y0): the path peaks
# at y0 / 2 (weights 1). The posts leave the gap y in [0.65, 1.35] at x = 10.
GAP = (post("upper", 10.0, 1.85), post("lower", 10.0, 0.15))


def run(sc, tmp_path, name="out", **kw):
    problem = opt.problem_from(sc)
    return opt.optimize(sc, out=tmp_path / name, problem=problem, progress=False, **kw)
