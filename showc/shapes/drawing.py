"""2D drawings (from SVG or text): items with subpaths, fill and stroke -> targets.

Coordinates are the drawing's local ``(u, v)`` with ``v`` up (callers flip SVG's y).
``outline`` spreads drones by arc length along every visible stroke and outline
(overlapping curves merged first, so duplicated geometry does not double up drones);
``fill`` lines each filled region's outline with drones and fills its inside with a
hexagonal lattice, honouring each item's fill rule (``nonzero`` or ``evenodd``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from showc.shapes import pack, spread
from showc.shapes.polyline import Polyline, nearest_owner

WHITE = (255, 255, 255, 255)


@dataclass(frozen=True)
class Item:
    """One drawn element: ``subpaths`` [(points (M, 2), closed)], colours as RGBA tuples
    (None when not painted), ``stroke_width`` in drawing units, ``fill_rule``."""

    subpaths: tuple[tuple[np.ndarray, bool], ...]
    fill: tuple[int, int, int, int] | None
    stroke: tuple[int, int, int, int] | None
    stroke_width: float = 1.0
    fill_rule: str = "nonzero"


class DrawingError(ValueError):
    """The drawing has nothing to sample in the asked mode (message is user-facing)."""


class TooComplex(DrawingError):
    """A filled shape crosses itself too often to split into faces (sample_fill then
    rasterises it under its fill rule, showc.shapes.raster.fill_region)."""


def outline_lines(items: list[Item]) -> list[Polyline]:
    """Every visible outline as polylines; ``owner`` = item index (draw order)."""
    out = []
    for k, it in enumerate(items):
        if it.fill is None and it.stroke is None:
            continue
        for pts, closed in it.subpaths:
            if len(pts) < 2:
                continue
            is_closed = closed or (it.fill is not None and it.stroke is None)
            out.append(Polyline(np.asarray(pts, dtype=float), is_closed, k))
    return out


MERGE_MAX_VERTICES = 200_000
MAX_FILL_VERTICES = 200_000
MERGE_MAX_PAIRS = 20_000
MERGE_MAX_CROSSINGS = 5_000
"""Edge crossings above which the outline is not noded: each crossing splits the curves
into more pieces, and the sampler's work grows with the pieces (a 20,000-vertex scribble
with ~29,000 crossings noded into 58,000 pieces took 21 CPU s), while it needs no
topology (points too close on crossing or doubled curves are dropped by the packing)."""


def _dedupe(lines: list[Polyline]) -> list[Polyline]:
    """Drop exact repeats of a curve (either direction), keeping the last drawn."""
    seen: dict[bytes, int] = {}
    for k, ln in enumerate(lines):
        q = np.round(ln.points, 9)
        key = min(q.tobytes(), q[::-1].tobytes()) + bytes([ln.closed])
        seen[key] = k
    keep = sorted(seen.values())
    return [lines[k] for k in keep]


def _merge(lines: list[Polyline]) -> list[Polyline]:
    """Union the curves (dissolving overlaps, noding crossings), then merge chains.

    Exact repeats are always dropped; the full union runs only for drawings of modest
    size (vertices and pairs of curves whose boxes touch), since noding many long
    crossing curves costs time and memory quadratic in the crossings.
    """
    lines = _dedupe(lines)
    geoms = []
    for ln in lines:
        p = ln.points
        if ln.closed:
            p = np.vstack([p, p[:1]])
        geoms.append(shapely.LineString(p))
    total_vertices = sum(len(ln.points) for ln in lines)
    if total_vertices > MERGE_MAX_VERTICES:
        return lines
    pairs = shapely.STRtree(geoms).query(geoms, predicate="intersects")
    if pairs.shape[1] > MERGE_MAX_PAIRS:
        return lines
    if _crossings_over(shapely.MultiLineString(geoms), MERGE_MAX_CROSSINGS):
        return lines
    try:
        merged = shapely.line_merge(shapely.union_all(geoms))
    except shapely.errors.GEOSException:
        return lines
    parts = getattr(merged, "geoms", [merged])
    out = []
    for g in parts:
        c = np.asarray(g.coords)
        if len(c) < 2:
            continue
        closed = bool(g.is_closed) and len(c) >= 4
        out.append(Polyline(c[:-1] if closed else c, closed, 0))
    return out or lines


def sample_outline(items: list[Item], n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` points (n, 2) along the visible outlines and their RGBA colours (n, 4) uint8."""
    lines = outline_lines(items)
    if not lines:
        raise DrawingError("no visible strokes or filled shapes to outline")
    merged = _merge(lines)
    pts = pack.best_on_curves(merged, n)
    owner = nearest_owner(pts, lines)
    colors = np.array(
        [(items[k].stroke or items[k].fill or WHITE) for k in range(len(items))], dtype=np.uint8
    )
    return pts, colors[owner]


def winding_numbers(points: np.ndarray, rings: list[np.ndarray]) -> np.ndarray:
    """Winding number (P,) int of each point (P, 2) around the closed ``rings`` [(M, 2)]."""
    a = np.vstack([r for r in rings])
    b = np.vstack([np.roll(r, -1, axis=0) for r in rings])
    w = np.zeros(len(points), dtype=np.int64)
    chunk = max(1, 4_000_000 // max(len(a), 1))
    for s in range(0, len(points), chunk):
        p = points[s : s + chunk]
        px, py = p[:, :1], p[:, 1:2]
        ax, ay, bx, by = a[:, 0], a[:, 1], b[:, 0], b[:, 1]
        left = (bx - ax) * (py - ay) - (px - ax) * (by - ay)
        up = (ay <= py) & (by > py) & (left > 0)
        down = (ay > py) & (by <= py) & (left < 0)
        w[s : s + chunk] = up.sum(axis=1) - down.sum(axis=1)
    return w


MAX_CROSSINGS = 20_000  # pairs of crossing edges in one filled shape (each makes faces)
MAX_WINDING_WORK = 400_000_000  # faces x edges for the fill-rule test


def _simplified_rings(it: Item, tolerance: float) -> list[np.ndarray]:
    rings = [np.asarray(p, dtype=float) for p, _ in it.subpaths if len(p) >= 3]
    if tolerance > 0 and rings:
        simple = shapely.simplify(
            [shapely.LineString(np.vstack([r, r[:1]])) for r in rings], tolerance
        )
        rings = [c[:-1] for c in (shapely.get_coordinates(g) for g in simple) if len(c) >= 4]
    return rings


def _crossings_over(lines: shapely.Geometry, limit: int) -> bool:
    """True when the edges of ``lines`` cross more than ``limit`` times (counted in
    chunks, so that the count itself stays bounded)."""
    segs = []
    for g in shapely.get_parts(lines):
        c = shapely.get_coordinates(g)
        segs.append(np.stack([c[:-1], c[1:]], axis=1))
    seg = np.vstack(segs)
    geoms = shapely.linestrings(seg)
    tree = shapely.STRtree(geoms)
    found = 0
    step = max(1, 2_000_000 // max(len(seg), 1))
    for s in range(0, len(seg), step):
        a, b = tree.query(geoms[s : s + step], predicate="intersects")
        a = a + s
        # neighbours along a ring share an end point: not crossings
        shared = (np.abs(seg[a, 0] - seg[b, 1]).max(axis=1) == 0) | (
            np.abs(seg[a, 1] - seg[b, 0]).max(axis=1) == 0
        )
        found += int(np.count_nonzero((a < b) & ~shared))
        if found > limit:
            return True
    return False


def item_region(it: Item, tolerance: float = 0.0) -> shapely.Geometry:
    """The filled region of ``it`` under its fill rule (shapely geometry, maybe empty).

    The outline is simplified to ``tolerance`` (drawing units) first. Raises
    DrawingError for a shape whose edges cross too often to split into faces quickly.
    """
    rings = _simplified_rings(it, tolerance)
    if not rings:
        return shapely.Polygon()
    vertices = sum(len(r) for r in rings)
    if vertices > MAX_FILL_VERTICES:
        raise DrawingError(
            f"a filled shape has over {MAX_FILL_VERTICES} vertices; simplify it or use mode: outline"
        )
    lines = shapely.MultiLineString([np.vstack([r, r[:1]]) for r in rings])
    if not shapely.is_simple(lines) and (
        _crossings_over(lines, MAX_CROSSINGS)
        or _crossings_over(lines, MAX_WINDING_WORK // max(vertices, 1))
    ):
        raise TooComplex(
            f"a filled shape crosses itself over {MAX_CROSSINGS} times (or too often for its "
            f"{vertices} vertices); simplify it or use mode: outline"
        )
    faces = shapely.polygonize(list(shapely.node(lines).geoms))
    polys = [g for g in faces.geoms if g.area > 0]
    if not polys:
        return shapely.Polygon()
    reps = np.array([[q.x, q.y] for q in (p.representative_point() for p in polys)])
    w = winding_numbers(reps, rings)
    keep = (w % 2 != 0) if it.fill_rule == "evenodd" else (w != 0)
    chosen = [p for p, k in zip(polys, keep, strict=True) if k]
    return shapely.union_all(chosen) if chosen else shapely.Polygon()


def _fill_region(it: Item, tolerance: float, n: int) -> shapely.Geometry:
    """:func:`item_region`, or for a shape crossing itself too often to split into faces
    (or whose noding GEOS cannot finish: a denormal corner radius) its area under the fill
    rule on a grid tied to ``n`` drones' spacing."""
    try:
        return item_region(it, tolerance)
    except (TooComplex, shapely.errors.GEOSException):
        from showc.shapes import raster

        rings = [np.asarray(p, dtype=float) for p, _ in it.subpaths if len(p) >= 3]
        return raster.fill_region(rings, it.fill_rule, n)


def _stroke_region(it: Item, tolerance: float = 0.0) -> shapely.Geometry:
    """The painted area of ``it``'s strokes (curves simplified to ``tolerance`` first)."""
    parts = []
    for p, closed in it.subpaths:
        if len(p) < 2:
            continue
        q = np.vstack([p, p[:1]]) if closed else p
        line = shapely.LineString(q)
        if tolerance > 0:
            line = shapely.simplify(line, tolerance)
        half = max(it.stroke_width, 1e-9) / 2.0
        c = shapely.get_coordinates(line)
        if len(c) > STROKE_CHUNK * 16:  # buffering one long self-crossing line is superlinear
            ends = list(range(0, len(c) - 1, STROKE_CHUNK)) + [len(c) - 1]
            pieces = [
                shapely.LineString(c[a : b + 1]) for a, b in zip(ends, ends[1:], strict=False)
            ]
            parts.extend(shapely.buffer(pieces, half, quad_segs=4))  # round caps = round joins
        else:
            parts.append(line.buffer(half, quad_segs=4))
    return shapely.union_all(parts) if parts else shapely.Polygon()


STROKE_MAX_CROSSINGS = 5_000
"""Crossings of the strokes' centre lines above which fill mode paints the strokes on a
grid (showc.shapes.raster) instead of uniting their buffers, whose cost and vertices grow
with the crossings (400 x 400 hatching: 160,000 crossings, 620,000 vertices, refused
after 7 CPU s)."""


def _strokes_cross_often(stroked: list[Item], n: int) -> bool:
    """True when the stroked items' centre lines cross over ``STROKE_MAX_CROSSINGS``
    times, or over ``STROKE_MAX_CROSSINGS`` pairs of distinct strokes come closer than the
    gap the grid would close for ``n`` drones (parallel hatching: 2,000 strokes 0.5 apart,
    12 CPU s as buffers), both counted in bounded chunks; or they hold over
    ``MAX_FILL_VERTICES`` vertices."""
    from showc.shapes import raster

    rings = [
        np.vstack([p, p[:1]]) if closed else np.asarray(p, dtype=float)
        for it in stroked
        for p, closed in it.subpaths
        if len(p) >= 2
    ]
    if not rings:
        return False
    if sum(len(r) for r in rings) > MAX_FILL_VERTICES:
        return True
    if _crossings_over(shapely.MultiLineString(rings), STROKE_MAX_CROSSINGS):
        return True
    widths = [it.stroke_width for it in stroked for p, _ in it.subpaths if len(p) >= 2]
    seg = raster.segments_of([(r, False) for r in rings])
    half = np.repeat(np.asarray(widths, dtype=float) / 2.0, [len(r) - 1 for r in rings])
    gap = raster.CLOSE * raster.spacing_estimate(seg, half, n)
    return _near_pairs_over(shapely.linestrings(rings), gap, STROKE_MAX_CROSSINGS)


def _near_pairs_over(geoms: np.ndarray, gap: float, limit: int) -> bool:
    """True when over ``limit`` pairs of distinct ``geoms`` lie within ``gap`` (counted
    in chunks, so that the count stays bounded)."""
    tree = shapely.STRtree(geoms)
    found = 0
    step = max(1, 2_000_000 // max(len(geoms), 1))
    for s in range(0, len(geoms), step):
        a, b = tree.query(geoms[s : s + step], predicate="dwithin", distance=gap)
        found += int(np.count_nonzero(a + s < b))
        if found > limit:
            return True
    return False


def _sample_raster_strokes(
    items: list[Item], stroked: list[int], n: int
) -> tuple[np.ndarray, np.ndarray]:
    """Fill mode on strokes that cross too often: their painted area rasterised at the
    resolution ``n`` drones can show, each point coloured by the nearest stroke (the
    topmost on ties)."""
    from showc.shapes import raster

    strokes = [
        (np.asarray(p, dtype=float), closed, items[k].stroke_width)
        for k in stroked
        for p, closed in items[k].subpaths
        if len(p) >= 2
    ]
    region = raster.stroke_region(strokes, n)
    try:
        pts = spread.best_in_region(region, n)
    except ValueError:
        raise DrawingError("the filled regions have no area") from None
    lines = [
        Polyline(np.asarray(p, dtype=float), closed, k)
        for k in stroked
        for p, closed in items[k].subpaths
        if len(p) >= 2
    ]
    owner = nearest_owner(pts, lines)
    colors = np.array([items[k].stroke or WHITE for k in range(len(items))], dtype=np.uint8)
    return pts, colors[owner]


STROKE_CHUNK = 64
"""Segments per piece when a long stroke is buffered piecewise: a 20,000-vertex scribble
stroked wide took over 30 CPU s in fill mode as one buffer, 0.5 s in pieces (same area to
1e-5); strokes of at most 16 pieces are buffered whole, as before."""


SIMPLIFY_ABOVE = 20_000  # vertices; smaller drawings are filled exactly
DETAIL = 0.003  # simplify away detail below this fraction of the widest spacing n allows


def detail_tolerance(items: list[Item], n: int) -> float:
    """Simplification tolerance (drawing units) for ``n`` drones: ``DETAIL`` times the
    spacing ``n`` points would have over the drawing's whole bounding box (an upper bound
    of any spacing they can reach, so the detail removed is far below the drones' spacing);
    0 for drawings of at most ``SIMPLIFY_ABOVE`` vertices."""
    pts = [p for it in items for p, _ in it.subpaths if len(p)]
    if not pts or sum(len(p) for p in pts) <= SIMPLIFY_ABOVE:
        return 0.0  # a drawing of modest size is used exactly
    a = np.vstack(pts)
    w, h = np.ptp(a, axis=0)
    area = max(float(w) * float(h), float(max(w, h)) ** 2 * 1e-6)
    return DETAIL * float(np.sqrt(area / max(n, 1)))


def sample_fill(items: list[Item], n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` points (n, 2) filling the painted regions and their colours (n, 4) uint8.

    Items with a fill are used; when none has one, the strokes' painted areas are
    filled instead. A point takes the colour of the topmost item covering it.
    """
    tol = detail_tolerance(items, n)
    painted = [(it, it.fill) for it in items if it.fill is not None]
    regions = [_fill_region(it, tol, n) for it, _ in painted]
    if not any(not r.is_empty for r in regions):
        painted = [(it, it.stroke) for it in items if it.stroke is not None]
        if _strokes_cross_often([it for it, _ in painted], n):
            return _sample_raster_strokes(items, [k for k, it in enumerate(items) if it.stroke], n)
        regions = [_stroke_region(it, tol) for it, _ in painted]
    pairs = [(r, c) for r, (_, c) in zip(regions, painted, strict=True) if not r.is_empty]
    if not pairs:
        raise DrawingError("no filled regions to fill (use mode: outline)")
    vertices = sum(shapely.get_num_coordinates(r) for r, _ in pairs)
    if vertices > MAX_FILL_VERTICES:
        raise DrawingError(
            f"the filled regions have {vertices} vertices, over the {MAX_FILL_VERTICES} "
            "that fill mode handles; simplify the drawing or use mode: outline"
        )
    union = shapely.union_all([r for r, _ in pairs])
    try:
        pts = spread.best_in_region(union, n)
    except ValueError:
        raise DrawingError("the filled regions have no area") from None
    colors = np.tile(np.array(pairs[0][1], dtype=np.uint8), (n, 1))
    done = np.zeros(n, dtype=bool)
    for region, c in reversed(pairs):
        shapely.prepare(region)
        hit = ~done & shapely.contains_xy(region, pts[:, 0], pts[:, 1])
        colors[hit] = c
        done |= hit
    return pts, colors
