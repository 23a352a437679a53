"""crates.toml: the pusher's touches of the crates are collisions, through the CLI too."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely

from conftest import SCENARIOS
from shapemotion.cli import main
from shapemotion.pipeline import run_scenario
from shapemotion.scenario import load_scenario
from shapemotion.sim.contact import placed


@pytest.fixture(scope="module")
def crates():
    return run_scenario(load_scenario(SCENARIOS / "crates.toml"), measures=False)


def test_crates_collide_with_both_crates(crates):
    (m,) = crates.movers
    assert crates.collided and m.collision.collided
    kinds = {(c.kind, c.with_) for c in m.collision.contacts}
    assert kinds == {("prop", "lower-crate"), ("prop", "upper-crate")}
    assert all(p.touched_by_mover for p in crates.props)
    # the crates stand still until touched: at the first contact's start the bar, at its
    # exact pose, just reaches that crate where the file puts it (shapely, independently)
    first = min(m.collision.contacts, key=lambda c: c.s_start)
    crate = next(p for p in load_scenario(SCENARIOS / "crates.toml").props if p.name == first.with_)
    box = shapely.box(*(np.subtract(crate.shape.center, 0.5)), *(np.add(crate.shape.center, 0.5)))

    def gap(s):
        pose = m.motion.poses_at(np.array([s]))[0]
        return shapely.Polygon(placed(m.body.pieces[0], pose)).distance(box)

    assert gap(first.s_start) <= 1e-6 < gap(first.s_start - 1e-3)
    assert first.normal[0] > 0.99  # pushing along +x


def test_crates_clearance_is_minus_the_deepest_prop_contact(crates):
    c = crates.movers[0].collision
    assert c.clearance.min is not None
    assert c.clearance.min == -c.max_depth < 0.0
    assert c.clearance.with_ in ("lower-crate", "upper-crate")


def test_fail_on_collision_exits_1_on_crates(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["run", str(SCENARIOS / "crates.toml"), "--out", str(out), "--fail-on-collision"])
    assert code == 1
    report = json.loads((out / "report.json").read_text())
    assert report["collided"] is True
    contacts = report["movers"][0]["collision"]["contacts"]
    assert contacts and {c["kind"] for c in contacts} == {"prop"}
    assert report["movers"][0]["clearance"]["min"] is not None
