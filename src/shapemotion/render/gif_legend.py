"""The GIF's legend: a band under the axes naming every kind of mark, drawn in
palette indices (like the rest of the moving layer) so its colours are exact."""

from __future__ import annotations

from dataclasses import dataclass

from shapemotion.render.palette import IDX, MOVER_KEYS, TRAIL_KEYS


@dataclass(frozen=True)
class Item:
    """One legend entry: a swatch of ``kind`` in palette index ``colour``, and a label.

    kind is "fill" (a filled box), "outline" (a box outline), "axes" (a mover
    box crossed by the yellow principal-axis lines) or "dot" (a contact point).
    """

    kind: str
    colour: int
    label: str


def items(scene) -> list[Item]:
    """The entries for a scene: movers, trails, control poses, axes, obstacles, contact, props."""
    out = []
    for i, m in enumerate(scene.movers):
        out.append(Item("fill", IDX[MOVER_KEYS[i % len(MOVER_KEYS)]], m.name))
    n = len(scene.movers)
    out.append(Item("fill", IDX[TRAIL_KEYS[0]], "swept so far" if n == 1 else "swept"))
    kinds = {getattr(m.motion, "kind", "bezier") == "through" for m in scene.movers}
    names = {frozenset({True}): "keyframes", frozenset({True, False}): "control poses, keyframes"}
    out.append(Item("outline", IDX["control"], names.get(frozenset(kinds), "control poses")))
    out.append(Item("axes", IDX[MOVER_KEYS[0]], "principal axes (a, b)"))
    if scene.obstacles:
        out.append(Item("fill", IDX["obstacle"], "obstacle"))
        out.append(Item("fill", IDX["contact"], "obstacle in contact"))
        out.append(Item("dot", IDX["contact"], "contact point"))
    if scene.props:
        out.append(Item("fill", IDX["prop"], "prop"))
    return out


@dataclass(frozen=True)
class Layout:
    """Where each entry goes: rows of (x, Item), the row height and the band height."""

    rows: tuple[tuple[tuple[float, Item], ...], ...]
    row_px: float
    swatch_px: float
    height: float


def layout(entries: list[Item], font, width: int, max_height: float) -> Layout | None:
    """Flow the entries into rows of at most ``width`` pixels; None if over ``max_height``."""
    size = font.size
    sw = round(0.8 * size)
    gap, pad = round(0.35 * size), round(0.9 * size)
    x, rows, row = 6.0, [], []
    for it in entries:
        wide = sw + gap + font.getlength(it.label)
        if row and x + wide > width - 6:
            rows.append(tuple(row))
            x, row = 6.0, []
        row.append((x, it))
        x += wide + pad
    if row:
        rows.append(tuple(row))
    row_px = 1.3 * size
    height = len(rows) * row_px + 0.3 * size
    if height > max_height:
        return None
    return Layout(tuple(rows), row_px, sw, height)


def draw(d, lay: Layout, top: float, font, line_w: int) -> None:
    """Draw the legend with its first row at pixel row ``top`` (PIL ImageDraw ``d``)."""
    sw = lay.swatch_px
    for r, row in enumerate(lay.rows):
        y = top + r * lay.row_px + 0.15 * font.size
        for x, it in row:
            box = (x, y + 0.1 * sw, x + sw, y + 1.1 * sw)
            if it.kind == "outline":
                d.rectangle(box, outline=it.colour, width=max(1, line_w))
            elif it.kind == "dot":
                d.ellipse(box, fill=it.colour, outline=IDX["text"])
            else:
                # Trails have no edge in the scene, so none in the legend either.
                edge = None if it.colour in _TRAILS else IDX["text"]
                d.rectangle(box, fill=it.colour, outline=edge)
            if it.kind == "axes":
                cx, cy = 0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3])
                d.line((box[0], cy, box[2], cy), fill=IDX["axes"], width=line_w)
                d.line((cx, box[1], cx, box[3]), fill=IDX["axes"], width=line_w)
            d.text((x + sw + 0.35 * font.size, y), it.label, fill=IDX["text"], font=font)


_TRAILS = {IDX[k] for k in TRAIL_KEYS}
