"""World files as obstacles: ROS maps, GeoJSON and WKT, checked against shapely on exact cells."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
import shapely
from PIL import Image

import shapemotion as sm
from shapemotion.geometry import cell_corners, convex_parts
from shapemotion.model import CellBlock, PolygonWithHoles
from shapemotion.scenario import ScenarioError, scenario_from_dict, scenario_to_toml
from shapemotion.scenario.worlds import occupancy_values

ROOT = Path(__file__).resolve().parents[2]
MAP_DOOR = ROOT / "scenarios" / "map-door.toml"
ROOM_PGM = ROOT / "scenarios" / "maps" / "room.pgm"
BOX = {"type": "box", "size": [0.3, 0.2]}

# --------------------------------------------------------------------------- independent checks


def _box_at(pose, w=0.3, h=0.2):
    """The body box (centred on its own frame) at a pose, as shapely: written out by hand."""
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    pts = [(-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2)]
    return shapely.Polygon([(x + c * u - s * v, y + s * u + c * v) for u, v in pts])


def _room_cells(value_test, origin=(-1.0, -1.0), res=0.1):
    """Union of the room map's cells whose pixel passes ``value_test``, one box per cell."""
    img = np.asarray(Image.open(ROOM_PGM))
    h = img.shape[0]
    rows, cols = np.nonzero(value_test(img))
    j = h - 1 - rows  # image row 0 is the top row of the map
    boxes = shapely.box(
        origin[0] + cols * res,
        origin[1] + j * res,
        origin[0] + (cols + 1) * res,
        origin[1] + (j + 1) * res,
    )
    return shapely.union_all(boxes)


def _dense_first_hit(mover_result, geom, n=20_001, w=0.3, h=0.2):
    """The first s of a dense grid at which the body meets ``geom``; None if never."""
    s = np.linspace(0.0, 1.0, n)
    poses = mover_result.motion.body_poses_at(s)
    shapely.prepare(geom)
    hits = shapely.intersects(geom, [_box_at(p, w, h) for p in poses])
    return float(s[np.argmax(hits)]) if hits.any() else None


# --------------------------------------------------------------------------- the map scenario


@pytest.fixture(scope="module")
def map_run():
    sc = sm.load_scenario(MAP_DOOR)
    return sc, sm.run_scenario(sc)


def test_the_door_is_passed_clear(map_run):
    _, result = map_run
    door = result.movers[0]
    assert not door.collision.contacts
    # the door is 1.0 wide and the box 0.2 tall: at least 0.35 to spare on each side
    # (its corners, turned by up to 10 degrees, reach ~0.13 from the centre)
    assert door.collision.clearance.min > 0.3
    occupied = _room_cells(lambda v: v == 0)
    assert _dense_first_hit(door, occupied) is None


def test_the_one_cell_line_is_hit_where_a_dense_check_on_the_exact_cells_says(map_run):
    _, result = map_run
    crossing = result.movers[1]
    contact = crossing.collision.contacts[0]
    assert contact.with_ == "room[x 40..55, y 10..10]"
    occupied = _room_cells(lambda v: v == 0)
    s_dense = _dense_first_hit(crossing, occupied)
    # no contact deeper than tolerance × size is missed: with the box's speed towards the
    # line, that is within a few 1e-4 of s; the dense grid adds its step 5e-5
    assert s_dense is not None
    assert abs(crossing.collision.first_contact_s - s_dense) <= 1e-3
    assert crossing.collision.first_contact_s >= s_dense - 5e-5
    # the contact point lies on the block's top edge, y = -1 + 11 × 0.1
    assert contact.point[1] == pytest.approx(0.1, abs=1e-9)
    assert 3.0 <= contact.point[0] <= 4.6


def test_map_blocks_cover_exactly_the_occupied_and_unknown_cells():
    sc = sm.load_scenario(MAP_DOOR)
    blocks = shapely.union_all([shapely.Polygon(cell_corners(o.shape)) for o in sc.obstacles])
    cells = _room_cells(lambda v: (v == 0) | (v == 205))
    assert shapely.symmetric_difference(blocks, cells).area == pytest.approx(0.0, abs=1e-12)
    # disjoint: the areas add up to the union's
    total = sum(shapely.Polygon(cell_corners(o.shape)).area for o in sc.obstacles)
    assert total == pytest.approx(cells.area, rel=1e-12)


def _through_unknown(unknown: str | None):
    # into the grey patch x 3.5..4.6, y 2.0..2.6
    mover = {"name": "probe", "body": BOX, "poses": [[3.0, 2.3, 0], [4.6, 2.3, 0]]}
    room = {"name": "room", "type": "map", "file": "maps/room.yaml"}
    if unknown is not None:
        room["unknown"] = unknown
    data = {"movers": [mover], "obstacles": [room]}
    return scenario_from_dict(data, source=str(ROOT / "scenarios" / "probe.toml"))


@pytest.mark.parametrize(("unknown", "hits"), [(None, True), ("obstacle", True), ("free", False)])
def test_unknown_cells_follow_the_unknown_key(unknown, hits):
    sc = _through_unknown(unknown)
    names = {o.name for o in sc.obstacles}
    assert ("room[x 45..55, y 30..35]" in names) == hits
    result = sm.run_scenario(sc)
    got = {c.with_ for c in result.movers[0].collision.contacts}
    assert got == ({"room[x 45..55, y 30..35]"} if hits else set())


def test_the_map_round_trips_through_a_written_file(tmp_path):
    sc = sm.load_scenario(MAP_DOOR)
    text = scenario_to_toml(sc)
    written = [o for o in tomllib.loads(text)["obstacles"] if o.get("type") == "map"]
    assert written == [{"name": "room", "type": "map", "file": str(ROOM_PGM.parent / "room.yaml")}]
    path = tmp_path / "again.toml"
    path.write_text(text, encoding="utf-8")
    again = sm.load_scenario(path)
    assert again.obstacles == sc.obstacles


# --------------------------------------------------------------------------- maps: details


def _write_map(tmp_path, pixels, **meta) -> Path:
    Image.fromarray(np.asarray(pixels, dtype=np.uint8)).save(tmp_path / "m.png")
    doc = {
        "image": "m.png",
        "resolution": 0.5,
        "origin": [1.0, 2.0, 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    } | meta
    lines = [f"{k}: {json.dumps(v)}" for k, v in doc.items() if v is not None]
    (tmp_path / "m.yaml").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return tmp_path / "m.yaml"


def _map_obstacles(tmp_path, **table):
    data = {
        "movers": [{"name": "far", "body": BOX, "poses": [[-50, -50, 0], [-49, -50, 0]]}],
        "obstacles": [{"name": "m", "type": "map", "file": "m.yaml", **table}],
    }
    return scenario_from_dict(data, source=str(tmp_path / "s.toml")).obstacles


def test_yaw_is_honoured_a_hand_worked_corner(tmp_path):
    # one black pixel at image row 0 (the top) and column 2 of a 3 × 2 image: cell (2, 1)
    px = np.full((2, 3), 254)
    px[0, 2] = 0
    _write_map(tmp_path, px, origin=[1.0, 2.0, math.pi / 6])
    (ob,) = _map_obstacles(tmp_path)
    assert ob.name == "m[x 2..2, y 1..1]"
    assert ob.shape == CellBlock((2, 1, 3, 2), (1.0, 2.0), math.pi / 6, 0.5)
    # its lower-left corner: origin + R(30°) · (2, 1) · 0.5 = (1, 2) + R(30°) · (1, 0.5)
    c, s = math.sqrt(3) / 2, 0.5
    expected = (1.0 + c * 1.0 - s * 0.5, 2.0 + s * 1.0 + c * 0.5)
    assert cell_corners(ob.shape)[0] == pytest.approx(expected, abs=1e-15)
    assert expected == pytest.approx((1.6160254037844386, 2.9330127018922196), abs=1e-15)


def test_occupancy_values_as_map_server_computes_them():
    px = np.array([[[0], [254], [205], [100], [255]]], dtype=np.uint8)
    # p = (255 - v) / 255 = 1, 0.0039, 0.196 (not < free), 0.608, 0
    assert occupancy_values(px, False, 0.65, 0.196, "trinary").tolist() == [[100, 0, -1, -1, 0]]
    # scale: 1 + 98 (p - free) / (occ - free), truncated: p = 0.608 -> 1 + 98 × 0.9071 = 89.9
    assert occupancy_values(px, False, 0.65, 0.196, "scale")[0, 3] == 89
    # negate: v -> 255 - v, so 100 -> 155, p = 100/255 = 0.392 -> 1 + 98 × 0.4319 = 43.3
    assert occupancy_values(px, True, 0.65, 0.196, "scale")[0, 3] == 43
    # negated 0, 254, 205, 100, 255 read as 255, 1, 50, 155, 0: p = 0, 0.996, 0.804, 0.392, 1
    assert occupancy_values(px, True, 0.65, 0.196, "trinary")[0].tolist() == [0, 100, 100, -1, 100]
    # raw: the value itself; 255 is unknown
    assert occupancy_values(px, False, 0.65, 0.196, "raw").tolist() == [[0, 254, 205, 100, -1]]
    # RGB: the mean of the channels, 85 -> p = 170/255 = 0.667 > 0.65
    rgb = np.array([[[0, 0, 255]]], dtype=np.uint8)
    assert occupancy_values(rgb, False, 0.65, 0.196, "trinary").tolist() == [[100]]
    # RGBA: scale mode leaves alpha out (mean 125, p = 0.51, between) and alpha 0 is
    # unknown; trinary averages alpha in (mean 93.75, p = 0.632, between: unknown)
    rgba = np.array([[[120, 130, 125, 0]]], dtype=np.uint8)
    assert occupancy_values(rgba, False, 0.65, 0.196, "scale").tolist() == [[-1]]
    assert occupancy_values(rgba, False, 0.65, 0.196, "trinary").tolist() == [[-1]]
    opaque = np.array([[[120, 130, 125, 255]]], dtype=np.uint8)
    # 1 + 98 × (0.5098 - 0.196) / 0.454 = 68.7
    assert occupancy_values(opaque, False, 0.65, 0.196, "scale").tolist() == [[68]]


def test_modes_choose_the_occupied_cells(tmp_path):
    px = np.array([[0, 100, 254, 205]])
    _write_map(tmp_path, px, mode="raw")
    # raw values 0, 100, 254, 205: >= 100 is an obstacle (costmap_2d's lethal threshold)
    assert [o.name for o in _map_obstacles(tmp_path)] == ["m[x 1..3, y 0..0]"]
    _write_map(tmp_path, px, mode="trinary")
    names = [o.name for o in _map_obstacles(tmp_path, unknown="free")]
    assert names == ["m[x 0..0, y 0..0]"]  # 100 and 205 are unknown in trinary
    assert [o.name for o in _map_obstacles(tmp_path)] == ["m[x 0..1, y 0..0]", "m[x 3..3, y 0..0]"]


def test_blocks_share_their_edges_exactly(tmp_path):
    # two blocks one above the other with different widths share the line y = 2 + 0.1 × 1
    px = np.full((2, 4), 254)
    px[1, 0:3] = 0  # bottom row, cells 0..2
    px[0, 0:2] = 0  # top row, cells 0..1
    _write_map(tmp_path, px, resolution=0.1, origin=[0.3, 0.7, 0.0])
    a, b = _map_obstacles(tmp_path)
    top_of_a = cell_corners(a.shape)[2:, 1]
    bottom_of_b = cell_corners(b.shape)[:2, 1]
    assert set(top_of_a.tolist()) == set(bottom_of_b.tolist()) == {0.7 + 1 * 0.1}


# --------------------------------------------------------------------------- GeoJSON and WKT

RING = [[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]
HOLE = [[3, 3], [3, 7], [7, 7], [7, 3], [3, 3]]


def _geojson_scenario(tmp_path, movers, features=None, **table):
    features = features or [
        {
            "type": "Feature",
            "properties": {"name": "ring"},
            "geometry": {"type": "Polygon", "coordinates": [RING, HOLE]},
        }
    ]
    (tmp_path / "w.geojson").write_text(
        json.dumps({"type": "FeatureCollection", "features": features}), encoding="utf-8"
    )
    data = {
        "movers": movers,
        "obstacles": [{"name": "w", "type": "geojson", "file": "w.geojson", **table}],
    }
    return scenario_from_dict(data, source=str(tmp_path / "s.toml"))


def test_a_mover_inside_the_hole_is_clear(tmp_path):
    inside = {"name": "in", "body": BOX, "poses": [[4, 4, 0], [5, 6, 90], [6, 4, 180]]}
    sc = _geojson_scenario(tmp_path, [inside])
    (ob,) = sc.obstacles
    assert ob.name == "w/ring" and isinstance(ob.shape, PolygonWithHoles)
    result = sm.run_scenario(sc)
    m = result.movers[0]
    assert not m.collision.contacts
    assert m.swept_overlap_area == 0.0
    # clearance: the body stays in the hole [3, 7]²; the dense check gives its distance
    hole = shapely.Polygon(HOLE)
    poses = m.motion.body_poses_at(np.linspace(0, 1, 4001))
    dense = min(hole.exterior.distance(_box_at(p)) for p in poses)
    assert m.collision.clearance.min == pytest.approx(dense, abs=2e-3)
    assert m.collision.clearance.min <= dense + 1e-9


def test_a_mover_crossing_the_ring_hits_where_a_dense_check_says(tmp_path):
    out = {"name": "out", "body": BOX, "poses": [[5, 5, 0], [8.5, 5.5, 30], [12, 5, 0]]}
    sc = _geojson_scenario(tmp_path, [out])
    m = sm.run_scenario(sc).movers[0]
    ring = shapely.Polygon(RING, [HOLE])
    s_dense = _dense_first_hit(m, ring)
    assert s_dense is not None
    assert abs(m.collision.first_contact_s - s_dense) <= 1e-3
    # the point (at the deepest s) lies on the ring, not in the hole
    point = shapely.Point(m.collision.contacts[0].point)
    assert ring.distance(point) <= 1e-9 and not shapely.Polygon(HOLE).contains(point)


def test_lines_become_segments_with_a_radius(tmp_path):
    feats = [
        {
            "type": "Feature",
            "properties": {"name": "fence", "radius": 0.25},
            "geometry": {"type": "LineString", "coordinates": [[0, 0], [4, 0], [4, 3]]},
        },
        {
            "type": "Feature",
            "properties": None,
            "geometry": {
                "type": "MultiLineString",
                "coordinates": [[[9, 0], [9, 1]], [[8, 0], [8, 1]]],
            },
        },
    ]
    mover = {"name": "m", "body": BOX, "poses": [[2, 2, 0], [2, 0.5, 0]]}
    sc = _geojson_scenario(tmp_path, [mover], feats, radius=0.1)
    names = [(o.name, o.shape.radius) for o in sc.obstacles]
    assert names == [
        ("w/fence#0 seg 0", 0.25),
        ("w/fence#0 seg 1", 0.25),
        ("w#1[0]", 0.1),
        ("w#1[1]", 0.1),
    ]
    # the box bottom reaches y = 0.4 at the end, the capsule top is at 0.25: clear by 0.15
    m = sm.run_scenario(sc).movers[0]
    assert m.collision.clearance.min == pytest.approx(0.15, abs=1e-6)


def test_wkt_inline_and_from_a_file_give_the_same_obstacles(tmp_path):
    wkt = "POLYGON ((0 0, 10 0, 10 10, 0 10, 0 0), (3 3, 3 7, 7 7, 7 3, 3 3))"
    (tmp_path / "w.wkt").write_text(wkt + "\n", encoding="utf-8")
    mover = [{"name": "m", "body": BOX, "poses": [[5, 5, 0], [5, 6, 0]]}]
    inline = scenario_from_dict(
        {"movers": mover, "obstacles": [{"name": "w", "type": "wkt", "wkt": wkt}]},
        source=str(tmp_path / "s.toml"),
    )
    filed = scenario_from_dict(
        {"movers": mover, "obstacles": [{"name": "w", "type": "wkt", "file": "w.wkt"}]},
        source=str(tmp_path / "s.toml"),
    )
    assert [o.shape for o in inline.obstacles] == [o.shape for o in filed.obstacles]
    shape = inline.obstacles[0].shape
    area = sum(shapely.Polygon(p).area for p in convex_parts(shape))
    assert area == pytest.approx(100 - 16, rel=1e-12)
    for sc in (inline, filed):  # written back as the world table, loaded back equal
        text = scenario_to_toml(sc)
        path = tmp_path / "again.toml"
        path.write_text(text, encoding="utf-8")
        assert sm.load_scenario(path).obstacles == sc.obstacles


# --------------------------------------------------------------------------- bad inputs


def _bad_case(tmp_path, case: str) -> Path:
    table = {"name": "w", "type": "map", "file": "m.yaml"}
    if case == "yaml-without-resolution":
        _write_map(tmp_path, np.zeros((2, 2)), resolution=None)
    elif case == "image-missing":
        _write_map(tmp_path, np.zeros((2, 2)), image="nowhere.pgm")
    elif case == "image-not-an-image":
        _write_map(tmp_path, np.zeros((2, 2)), image="text.pgm")
        (tmp_path / "text.pgm").write_text("this is not a picture\n", encoding="utf-8")
    elif case in ("geojson-point", "geojson-bowtie"):
        geom = (
            {"type": "Point", "coordinates": [1, 2]}
            if case == "geojson-point"
            else {"type": "Polygon", "coordinates": [[[0, 0], [2, 2], [2, 0], [0, 2], [0, 0]]]}
        )
        doc = {"type": "FeatureCollection", "features": [{"type": "Feature", "geometry": geom}]}
        (tmp_path / "w.geojson").write_text(json.dumps(doc), encoding="utf-8")
        table = {"name": "w", "type": "geojson", "file": "w.geojson"}
    elif case == "wkt-unparsable":
        table = {"name": "w", "type": "wkt", "wkt": "POLYGON ((0 0, 1 0, 1 1"}
    mover = '[[movers]]\nname = "m"\nbody = { type = "box", size = [0.3, 0.2] }\n'
    mover += "poses = [[-50, -50, 0], [-49, -50, 0]]\n"
    ob = "[[obstacles]]\n" + "".join(f"{k} = {json.dumps(v)}\n" for k, v in table.items())
    path = tmp_path / "s.toml"
    path.write_text(mover + ob, encoding="utf-8")
    return path


BAD = {
    "yaml-without-resolution": ("obstacles[0].file: ", "m.yaml: resolution: missing (required)"),
    "image-missing": ("obstacles[0].file: ", "image: ", "nowhere.pgm: no such file"),
    "image-not-an-image": ("obstacles[0].file: ", "text.pgm: not an image Pillow can read"),
    "geojson-point": ("obstacles[0].file: ", "features[0].geometry: a Point is not an obstacle"),
    "geojson-bowtie": ("w.geojson: ", "features[0].geometry: ", "not a valid polygon: Self-int"),
    "wkt-unparsable": ("obstacles[0].wkt: not WKT",),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_world_files_are_one_line_exit_2_and_nothing_written(case, tmp_path, capsys):
    from shapemotion.cli import main

    path = _bad_case(tmp_path, case)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {path}: ") and err.count("\n") == 1, err
    for fragment in BAD[case]:
        assert fragment in err, err
    assert not out.exists()
    with pytest.raises(ScenarioError):
        sm.load_scenario(path)


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        ({"origin": [0, 0]}, "m.yaml: origin: must be [x, y, yaw]"),
        ({"negate": 2}, "m.yaml: negate: must be 0, 1, true or false, got 2"),
        ({"free_thresh": 0.9}, "m.yaml: free_thresh: must be at most occupied_thresh"),
        ({"mode": "foo"}, "m.yaml: mode: unknown mode 'foo'"),
        ({"frame": "map"}, "m.yaml: frame: unknown key for a map YAML"),
        ({"resolution": 0}, "m.yaml: resolution: must be > 0, got 0"),
    ],
)
def test_bad_map_yaml_values_name_the_key(tmp_path, change, fragment):
    _write_map(tmp_path, np.zeros((2, 2)), **change)
    with pytest.raises(ScenarioError) as info:
        _map_obstacles(tmp_path)
    assert f"obstacles[0].file: {tmp_path / 'm.yaml'}: " in str(info.value)
    assert fragment in str(info.value)


def test_a_16_bit_image_is_refused(tmp_path):
    _write_map(tmp_path, np.zeros((2, 2)))
    Image.fromarray(np.array([[0, 65535]], dtype=np.uint16)).save(tmp_path / "m.png")
    with pytest.raises(ScenarioError, match=r"in mode I;16; map_server reads 8-bit images"):
        _map_obstacles(tmp_path)


def test_a_holed_polygon_made_in_code_cannot_be_written_inline():
    from shapemotion.errors import InputError
    from shapemotion.model import Obstacle

    sc = scenario_from_dict(
        {"movers": [{"name": "m", "body": BOX, "poses": [[0, 0, 0], [1, 0, 0]]}]}
    )
    ring = PolygonWithHoles(((0, 0), (4, 0), (4, 4), (0, 4)), (((1, 1), (2, 1), (2, 2)),))
    with pytest.raises(InputError, match="no inline form"):
        scenario_to_toml(sc.replace(obstacles=(Obstacle("r", ring),)))
