"""Obstacles read from world files: ROS map_server maps, GeoJSON and WKT.

An ``[[obstacles]]`` table of type ``map``, ``geojson`` or ``wkt`` names a file
(relative to the scenario file) and becomes many obstacles: blocks of occupied map
cells (:class:`~shapemotion.model.CellBlock`), polygons (with holes:
:class:`~shapemotion.model.PolygonWithHoles`) and segments. Each keeps the table it
came from (:class:`~shapemotion.model.WorldFile`), so a written scenario names the
file again rather than thousands of shapes. docs/scenarios.md, "World files", says
what is read and how.

Every problem is a :class:`~shapemotion.scenario.fields.Bad` at ``obstacles[i].file``
(or ``.wkt``) whose message starts with the world file and the place in it.
"""

from __future__ import annotations

import contextlib
import json
import math
from pathlib import Path

import numpy as np

from shapemotion import geometry
from shapemotion.errors import InputError
from shapemotion.geometry.cells import cell_blocks
from shapemotion.model import LIMITS, CellBlock, Obstacle, PolygonShape, PolygonWithHoles, Segment
from shapemotion.model import WorldFile as _World
from shapemotion.scenario import keys
from shapemotion.scenario.fields import (
    Bad,
    as_table,
    check_keys,
    choice,
    got,
    nonneg,
    num,
    positive,
    string,
)

__all__ = ["MAP_KEYS", "MAP_MODES", "occupancy_values", "world_obstacles"]

#: Keys of a map_server YAML and whether each is required (as ROS 1 map_server reads it).
MAP_KEYS = {
    "image": True,
    "resolution": True,
    "origin": True,
    "negate": True,
    "occupied_thresh": True,
    "free_thresh": True,
    "mode": False,
}
MAP_MODES = ("trinary", "scale", "raw")
_LINES = ("LineString", "MultiLineString")
_AREAS = ("Polygon", "MultiPolygon")
_ALLOWED = ", ".join((*_AREAS, *_LINES))


def world_obstacles(t: dict, path: str, name: str, base: Path) -> list[Obstacle]:
    """The obstacles of one world-file table ``t`` at ``path`` (its keys checked here)."""
    typ = t["type"]
    spec = keys.SHAPES[typ]
    check_keys(
        t, path, ("type", "name", *keys.names(spec)), keys.required(spec), what=f"a {typ} obstacle"
    )
    options = tuple(sorted((k, v) for k, v in t.items() if k not in ("type", "name", "file")))
    if typ == "map":
        file, parts = _map(t, path, base)
    else:
        file, parts = _shapes_file(t, path, base, typ)
    world = _World(typ, name, None if file is None else str(file), options)
    return [Obstacle(f"{name}{suffix}" if suffix else name, s, world) for suffix, s in parts]


# --------------------------------------------------------------------------- files


def _resolve(value, fpath: str, base: Path) -> Path:
    p = Path(string(value, fpath))
    try:
        p = (p if p.is_absolute() else base / p).resolve()
        if not p.is_file():
            raise Bad(fpath, f"{p}: no such file")
        size = p.stat().st_size
    except (OSError, ValueError) as exc:  # e.g. an embedded NUL character
        raise Bad(fpath, f"{value!r}: not a usable path ({exc})") from None
    if size > LIMITS["file_bytes"]:
        raise Bad(fpath, f"{p}: {size} bytes; the limit is {LIMITS['file_bytes']} (file_bytes)")
    return p


def _text(p: Path, fpath: str) -> str:
    try:
        return p.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise Bad(fpath, f"{p}: not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise Bad(fpath, f"{p}: cannot read: {exc.strerror}") from None


@contextlib.contextmanager
def _inside(fpath: str, file: Path):
    """Problems found inside a world file name it and the place in it."""
    try:
        yield
    except Bad as bad:
        where = f"{bad.field}: " if bad.field else ""
        raise Bad(fpath, f"{file}: {where}{bad.message}") from None


# --------------------------------------------------------------------------- maps


def occupancy_values(pixels, negate: bool, occupied_thresh, free_thresh, mode: str) -> np.ndarray:
    """Cell values of an image, as ROS 1 map_server computes them.

    ``color_avg`` is the mean of a pixel's channels (without the alpha channel but in
    ``trinary`` mode), ``255 − color_avg`` if ``negate``. In ``raw`` mode the value is
    ``color_avg`` truncated (255 stands for unknown, −1). Otherwise ``p = (255 −
    color_avg) / 255``: above ``occupied_thresh`` 100, below ``free_thresh`` 0, else
    unknown (−1) in ``trinary`` mode or for a transparent pixel, else ``1 + 98 r``
    truncated, ``r = (p − free) / (occupied − free)``.

    Parameters
    ----------
    pixels : ndarray of uint8, shape (H, W, C)
        C = 1 (grey), 2 (grey, alpha), 3 (RGB) or 4 (RGBA); row 0 is the image's top.

    Returns
    -------
    ndarray of int16, shape (H, W)
        In image order (row 0 at the top); −1 for unknown.

    Examples
    --------
    >>> px = np.array([[[0], [254], [128]]], dtype=np.uint8)
    >>> occupancy_values(px, False, 0.65, 0.196, "trinary").tolist()
    [[100, 0, -1]]
    """
    px = np.asarray(pixels, dtype=np.float64)
    c = px.shape[2]
    has_alpha = c in (2, 4)
    n_avg = c - 1 if has_alpha and mode != "trinary" else c
    avg = px[:, :, :n_avg].sum(axis=2) / n_avg
    if negate:
        avg = 255.0 - avg
    if mode == "raw":
        v = np.trunc(avg).astype(np.int16)
        v[v == 255] = -1
        return v
    p = (255.0 - avg) / 255.0
    v = np.full(p.shape, -1, dtype=np.int16)
    if mode == "scale":
        transparent = px[:, :, -1] < 1.0 if has_alpha else np.zeros(p.shape, dtype=bool)
        mid = ~transparent
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = (p - free_thresh) / (occupied_thresh - free_thresh)
        v[mid] = np.trunc(1.0 + 98.0 * np.nan_to_num(ratio[mid])).astype(np.int16)
    v[p < free_thresh] = 0
    v[p > occupied_thresh] = 100
    return v


def _map_meta(doc, fpath: str, yfile: Path) -> dict:
    with _inside(fpath, yfile):
        doc = as_table(doc, "")
        check_keys(
            doc, "", tuple(MAP_KEYS), [k for k, r in MAP_KEYS.items() if r], what="a map YAML"
        )
        origin = doc["origin"]
        if not isinstance(origin, list) or len(origin) != 3:
            raise Bad("origin", f"must be [x, y, yaw] (yaw in radians), got {got(origin)}")
        negate = doc["negate"]
        if negate not in (0, 1) or isinstance(negate, float):
            raise Bad("negate", f"must be 0, 1, true or false, got {got(negate)}")
        meta = {
            "image": string(doc["image"], "image"),
            "resolution": positive(doc["resolution"], "resolution"),
            "origin": tuple(num(v, f"origin[{k}]") for k, v in enumerate(origin)),
            "negate": bool(negate),
            "mode": choice(doc.get("mode", "trinary"), "mode", MAP_MODES, "mode"),
        }
        for key in ("occupied_thresh", "free_thresh"):
            meta[key] = nonneg(doc[key], key)
            if meta[key] > 1:
                raise Bad(key, f"must be in [0, 1], got {got(doc[key])}")
        if meta["free_thresh"] > meta["occupied_thresh"]:
            raise Bad("free_thresh", "must be at most occupied_thresh")
        if abs(meta["origin"][2]) > LIMITS["abs_angle_deg"] * math.pi / 180.0:
            raise Bad("origin[2]", f"yaw too large, got {got(origin[2])}")
    return meta


def _pixels(ifile: Path, fpath: str, yfile: Path) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    where = f"{yfile}: image: {ifile}"
    try:
        with Image.open(ifile) as img:
            w, h = img.size
            if w * h > LIMITS["map_cells"]:
                raise Bad(fpath, f"{where}: {w} × {h} cells; the limit is {LIMITS['map_cells']}")
            if img.mode in ("I", "I;16", "I;16B", "I;16L", "F"):
                msg = f"an image in mode {img.mode}; map_server reads 8-bit images"
                raise Bad(fpath, f"{where}: {msg}")
            if img.mode not in ("L", "LA", "RGB", "RGBA"):
                has_alpha = "transparency" in img.info or img.mode in ("PA", "RGBa", "La")
                img = img.convert("RGBA" if has_alpha else ("L" if img.mode == "1" else "RGB"))
            arr = np.asarray(img, dtype=np.uint8)
    except (UnidentifiedImageError, Image.DecompressionBombError):
        raise Bad(fpath, f"{where}: not an image Pillow can read (PGM or PNG)") from None
    except FileNotFoundError:
        raise Bad(fpath, f"{where}: no such file") from None
    except (OSError, ValueError, SyntaxError) as exc:
        raise Bad(fpath, f"{where}: cannot read the image: {exc}") from None
    return arr[:, :, None] if arr.ndim == 2 else arr


def _map(t: dict, path: str, base: Path):
    fpath = f"{path}.file"
    yfile = _resolve(t["file"], fpath, base)
    import yaml

    try:
        doc = yaml.safe_load(_text(yfile, fpath))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise Bad(fpath, f"{yfile}: not valid YAML{at}") from None
    meta = _map_meta(doc, fpath, yfile)
    ifile = Path(meta["image"])
    ifile = ifile if ifile.is_absolute() else yfile.parent / ifile
    values = occupancy_values(
        _pixels(ifile, fpath, yfile),
        meta["negate"],
        meta["occupied_thresh"],
        meta["free_thresh"],
        meta["mode"],
    )
    # costmap_2d's static layer: a value of 100 or more is lethal, -1 unknown, the rest free
    blocked = values >= 100
    unknown = t.get("unknown", keys.MAP_UNKNOWN_DEFAULT)
    if choice(unknown, f"{path}.unknown", ("obstacle", "free"), "unknown") == "obstacle":
        blocked |= values == -1
    ox, oy, yaw = meta["origin"]
    res = meta["resolution"]
    parts = [
        (f"[x {i0}..{i1 - 1}, y {j0}..{j1 - 1}]", CellBlock((i0, j0, i1, j1), (ox, oy), yaw, res))
        for i0, j0, i1, j1 in cell_blocks(blocked[::-1]).tolist()  # image row 0 is the top
    ]
    return yfile, parts


# --------------------------------------------------------------------------- GeoJSON, WKT


def _shapes_file(t: dict, path: str, base: Path, typ: str):
    radius = nonneg(t["radius"], f"{path}.radius") if "radius" in t else 0.0
    if typ == "wkt":
        if ("file" in t) == ("wkt" in t):
            raise Bad(f"{path}.file", "give the WKT as file or as an inline wkt (one of them)")
        if "wkt" in t:
            geom = _from_wkt(string(t["wkt"], f"{path}.wkt"), f"{path}.wkt", None)
            return None, _geometry_parts(geom, radius, f"{path}.wkt", None, "")
    fpath = f"{path}.file"
    file = _resolve(t["file"], fpath, base)
    text = _text(file, fpath)
    if typ == "wkt":
        return file, _geometry_parts(_from_wkt(text, fpath, file), radius, fpath, file, "")
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise Bad(fpath, f"{file}: not JSON: {exc.msg} at line {exc.lineno}") from None
    parts = []
    for label, geom, r, place in _features(doc, radius, fpath, file):
        for suffix, s in _geometry_parts(geom, r, fpath, file, place):
            parts.append((f"{label}{suffix}", s))
    return file, parts


def _from_wkt(text: str, fpath: str, file: Path | None):
    import shapely

    try:
        return shapely.from_wkt(text.strip())
    except (shapely.errors.GEOSException, ValueError) as exc:
        where = f"{file}: " if file else ""
        raise Bad(fpath, f"{where}not WKT: {str(exc).splitlines()[0]}") from None


def _features(doc, radius: float, fpath: str, file: Path):
    """(name suffix, shapely geometry, radius, place) per GeoJSON feature."""
    import shapely.geometry

    with _inside(fpath, file):
        doc = as_table(doc, "")
        kind = doc.get("type")
        if kind == "FeatureCollection":
            items = doc.get("features")
            if not isinstance(items, list):
                raise Bad("features", f"must be an array of features, got {got(items)}")
            feats = [(as_table(f, f"features[{k}]"), f"features[{k}]") for k, f in enumerate(items)]
        elif kind == "Feature":
            feats = [(doc, "")]
        else:
            feats = [({"type": "Feature", "geometry": doc, "properties": None}, "")]
        out = []
        many = len(feats) > 1
        for k, (f, place) in enumerate(feats):
            if f.get("type") != "Feature":
                raise Bad(place or "type", f"expected a Feature, got type {got(f.get('type'))}")
            props = f.get("properties") or {}
            props = as_table(props, f"{place}.properties")
            label = props.get("name")
            label = f"/{label}" if isinstance(label, str) and label.strip() else ""
            label = f"{label}#{k}" if many else label
            r = radius
            if "radius" in props:
                r = nonneg(props["radius"], f"{place}.properties.radius")
            gplace = f"{place}.geometry" if place else "geometry"
            g = f.get("geometry")
            g = as_table(g, gplace)
            if g.get("type") not in (*_AREAS, *_LINES):
                raise Bad(gplace, f"a {g.get('type')} is not an obstacle; allowed: {_ALLOWED}")
            try:
                geom = shapely.geometry.shape(g)
            except (ValueError, TypeError, KeyError, IndexError, AttributeError) as exc:
                raise Bad(gplace, f"bad coordinates: {exc}") from None
            except shapely.errors.GEOSException as exc:
                raise Bad(gplace, f"bad coordinates: {exc}") from None
            out.append((label, geom, r, gplace))
    return out


def _geometry_parts(geom, radius: float, fpath: str, file: Path | None, place: str):
    """(name suffix, model shape) of a shapely geometry's polygons and segments."""
    import shapely

    where = f"{file}: " if file else ""
    at = f"{place}: " if place else ""
    multi = ("GeometryCollection", "MultiPolygon", "MultiLineString")
    subs = list(geom.geoms) if geom.geom_type in multi and not geom.is_empty else [geom]
    out = []
    for k, g in enumerate(subs):
        tag = f"[{k}]" if len(subs) > 1 else ""
        empty = "an empty " if g.is_empty else "a "
        if g.geom_type not in ("Polygon", "LineString") or g.is_empty:
            raise Bad(
                fpath, f"{where}{at}{empty}{g.geom_type} is not an obstacle; allowed: {_ALLOWED}"
            )
        g = shapely.force_2d(g)  # a z coordinate, if any, plays no part
        xy = shapely.get_coordinates(g)
        if not np.all(np.isfinite(xy)) or np.abs(xy).max() > LIMITS["abs_value"]:
            raise Bad(fpath, f"{where}{at}coordinates must be finite and at most 1e9 in size")
        try:
            out.extend((f"{tag}{s}", sh) for s, sh in _model_shapes(g, radius))
        except InputError as exc:
            raise Bad(fpath, f"{where}{at}{tag and tag + ' '}{exc}") from None
    return out


def _model_shapes(g, radius: float):
    import shapely

    if g.geom_type == "LineString":
        xy = np.asarray(g.coords, dtype=np.float64)
        keep = np.r_[True, np.any(np.diff(xy, axis=0) != 0, axis=1)]
        xy = [tuple(p) for p in xy[keep].tolist()]
        if len(xy) < 2 and radius == 0:
            raise InputError("a line of one point has no extent (give it a radius)")
        if len(xy) < 2:
            return [("", Segment(xy[0], xy[0], radius))]
        n = len(xy) - 1
        return [(f" seg {k}" if n > 1 else "", Segment(xy[k], xy[k + 1], radius)) for k in range(n)]
    if not shapely.is_valid(g):
        raise InputError(f"not a valid polygon: {shapely.is_valid_reason(g)}")
    shell = tuple(tuple(p) for p in np.asarray(g.exterior.coords)[:-1].tolist())
    holes = tuple(tuple(tuple(p) for p in np.asarray(r.coords)[:-1].tolist()) for r in g.interiors)
    n = len(shell) + sum(len(h) for h in holes)
    if n > LIMITS["vertices"]:
        raise InputError(f"a polygon of {n} vertices; the limit is {LIMITS['vertices']}")
    shape = PolygonWithHoles(shell, holes) if holes else PolygonShape(shell)
    geometry.convex_parts(shape)  # validated (and split) once, here; cached for the run
    return [("", shape)]
