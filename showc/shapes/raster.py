"""Painted areas of complex strokes, rasterised at a resolution tied to the drone spacing.

The exact painted area of many crossing strokes (hatching, scribbles) is the union of
their buffers: its cost and its vertex count grow with the number of crossings (400 x 400
hatching lines: 160,000 crossings, a region of 620,000 vertices and 160,000 holes, over
30 CPU s). The drones cannot show detail finer than their spacing, so the strokes are
painted instead onto a grid of cells ``spacing / RESOLUTION`` wide, the spacing being the
widest ``n`` points could have over the strokes' area (an upper bound), and the grid held
to ``CELL_BUDGET`` cells per drone: a cell is painted when its centre lies within half the
stroke width of a stroke's centre line (within half a cell for strokes thinner than a
cell), then gaps narrower than ``2 * CLOSE`` spacings are painted over. Cost: the strokes' length in cells plus the cells, never the crossings. Lengths
in drawing units.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import shapely

RESOLUTION = 8.0  # cells per drone spacing
CLOSE = 0.25  # gaps narrower than twice this many spacings are painted over (closing)
CELL_BUDGET = 64  # grid cells per drone at most (plus CELL_FLOOR)
CELL_FLOOR = 40_000
SAMPLE_CHUNK = 1_000_000  # centre-line samples marked at a time (bounds memory)
MAX_WIDTH_CLASSES = 16  # distinct stroke widths painted separately (wider ones binned)


@dataclass(frozen=True)
class Grid:
    """Cells ``h`` wide, ``shape`` (rows, columns), cell (0, 0)'s lower-left at ``origin``."""

    origin: tuple[float, float]
    h: float
    shape: tuple[int, int]

    @property
    def cells(self) -> int:
        return self.shape[0] * self.shape[1]


def segments_of(strokes: list[tuple[np.ndarray, bool]]) -> np.ndarray:
    """Every segment (S, 2, 2) of the polylines [(points (M, 2), closed)]."""
    out = []
    for p, closed in strokes:
        p = np.asarray(p, dtype=float)
        if len(p) < 2:
            continue
        q = np.vstack([p, p[:1]]) if closed else p
        out.append(np.stack([q[:-1], q[1:]], axis=1))
    return np.vstack(out) if out else np.zeros((0, 2, 2))


def spacing_estimate(seg: np.ndarray, half: np.ndarray, n: int, area: float | None = None) -> float:
    """The spacing of ``n`` points on a hexagonal lattice over the smaller of the
    segments' (S, 2, 2) bounding box (padded by the half-widths (S,)) and their summed
    area (length x width; or ``area`` when given): an upper bound of what ``n`` drones
    can reach on the strokes."""
    pts = seg.reshape(-1, 2)
    pad = float(half.max()) if len(half) else 0.0
    w, h = np.maximum(pts.max(axis=0) - pts.min(axis=0) + 2 * pad, 1e-12)
    if area is None:
        length = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1)
        area = float(np.sum(length * 2.0 * half + np.pi * half**2))
    area = max(min(float(w * h), area), float(w * h) * 1e-9)
    return float(np.sqrt(2.0 * area / (np.sqrt(3.0) * max(n, 1))))


def grid_for(seg: np.ndarray, half: np.ndarray, n: int, area: float | None = None) -> Grid:
    """The grid for segments (S, 2, 2) of half-widths (S,) and ``n`` drones: cells
    :func:`spacing_estimate` / ``RESOLUTION`` wide, coarsened to at most
    ``CELL_BUDGET * n + CELL_FLOOR`` cells."""
    pts = seg.reshape(-1, 2)
    pad = float(half.max()) if len(half) else 0.0
    lo = pts.min(axis=0) - pad
    hi = pts.max(axis=0) + pad
    w, h = np.maximum(hi - lo, 1e-12)
    cell = spacing_estimate(seg, half, n, area) / RESOLUTION
    margin = 2 * (int(np.ceil(CLOSE * RESOLUTION)) + 1)
    budget = CELL_BUDGET * max(n, 1) + CELL_FLOOR

    def shape_of(c: float) -> tuple[int, int]:
        return (int(np.ceil(h / c)) + 2, int(np.ceil(w / c)) + 2)

    def cells_of(c: float) -> float:
        r, k = shape_of(c)
        return float(r + margin) * float(k + margin)

    if cells_of(cell) > budget:
        cell = max(cell, float(np.sqrt(w * h / budget)))
        while cells_of(cell) > budget:
            cell *= 1.05
    margin = int(np.ceil(CLOSE * RESOLUTION)) + 1  # room for the closing at the rim
    rows, cols = shape_of(cell)
    shape = (rows + 2 * margin, cols + 2 * margin)
    origin = (float(lo[0] - (1 + margin) * cell), float(lo[1] - (1 + margin) * cell))
    return Grid(origin, cell, shape)


def _chunks(counts: np.ndarray) -> Iterator[tuple[int, int]]:
    """(start, stop) ranges over ``counts`` (K,) int, in order: as many items as keep a
    chunk's summed count under ``SAMPLE_CHUNK`` (at least one item each), which bounds the
    memory of the samples expanded per chunk."""
    start = 0
    while start < len(counts):
        csum = np.cumsum(counts[start:])
        stop = start + max(1, int(np.searchsorted(csum, SAMPLE_CHUNK, side="right")))
        yield start, stop
        start = stop


def _centre_cells(seg: np.ndarray, grid: Grid) -> np.ndarray:
    """Boolean grid (rows, cols): the cells a segment's centre line passes through
    (sampled every half cell, in chunks of ``SAMPLE_CHUNK`` samples)."""
    mark = np.zeros(grid.shape, dtype=bool)
    if len(seg) == 0:
        return mark
    a, b = seg[:, 0], seg[:, 1]
    k = np.ceil(np.linalg.norm(b - a, axis=1) / (0.5 * grid.h)).astype(np.int64) + 1
    ox, oy = grid.origin
    for start, stop in _chunks(k):
        kk = k[start:stop]
        owner = np.repeat(np.arange(start, stop), kk)
        first = np.repeat(np.cumsum(kk) - kk, kk)
        t = (np.arange(len(owner)) - first) / np.maximum(kk[owner - start] - 1, 1)
        p = a[owner] + t[:, None] * (b[owner] - a[owner])
        col = np.clip(((p[:, 0] - ox) / grid.h).astype(np.int64), 0, grid.shape[1] - 1)
        row = np.clip(((p[:, 1] - oy) / grid.h).astype(np.int64), 0, grid.shape[0] - 1)
        mark[row, col] = True
    return mark


def paint_strokes(seg: np.ndarray, half: np.ndarray, grid: Grid) -> np.ndarray:
    """Boolean grid (rows, cols) of the cells painted by segments (S, 2, 2) of
    half-widths (S,): the centre-line cells and every cell whose centre lies within
    the half-width of a centre-line cell's centre (one distance transform per width
    class)."""
    from scipy.ndimage import distance_transform_edt

    paint = np.zeros(grid.shape, dtype=bool)
    if len(seg) == 0:
        return paint
    widths = np.unique(half)
    if len(widths) > MAX_WIDTH_CLASSES:  # bin widths (log scale), each bin at its widest
        edges = np.geomspace(widths[0] * 0.999, widths[-1] * 1.001, MAX_WIDTH_CLASSES + 1)
        bins = np.clip(np.searchsorted(edges, half, side="right") - 1, 0, MAX_WIDTH_CLASSES - 1)
        top = np.zeros(MAX_WIDTH_CLASSES)
        np.maximum.at(top, bins, half)
        half = top[bins]
        widths = np.unique(half)
    for r in widths:
        centre = _centre_cells(seg[half == r], grid)
        paint |= centre
        if r > 0.5 * grid.h:
            dist = distance_transform_edt(~centre) * grid.h
            paint |= dist <= r
    return paint


def close_gaps(paint: np.ndarray, radius: float) -> np.ndarray:
    """Morphological closing of the boolean grid by ``radius`` cells: gaps (hatching's
    holes, parallel strokes' strips) narrower than about ``2 * radius`` cells painted over,
    the outer shape kept. Two distance transforms, O(cells)."""
    from scipy.ndimage import distance_transform_edt

    if radius <= 0 or not paint.any():
        return paint
    grown = distance_transform_edt(~paint) <= radius
    return paint | (distance_transform_edt(grown) > radius)


def cells_region(paint: np.ndarray, grid: Grid) -> shapely.Geometry:
    """The union of the painted cells (boolean (rows, cols)) as a shapely geometry, its
    staircase simplified to half a cell."""
    rows, cols = np.nonzero(paint)
    if len(rows) == 0:
        return shapely.Polygon()
    ox, oy = grid.origin
    x0 = ox + cols * grid.h
    y0 = oy + rows * grid.h
    boxes = shapely.box(x0, y0, ox + (cols + 1) * grid.h, oy + (rows + 1) * grid.h)
    region = shapely.coverage_union_all(boxes)
    return shapely.make_valid(shapely.simplify(region, 0.5 * grid.h, preserve_topology=True))


def stroke_region(strokes: list[tuple[np.ndarray, bool, float]], n: int) -> shapely.Geometry:
    """The painted area of strokes [(points (M, 2), closed, width)] at the resolution
    ``n`` drones can show (see the module docstring); cost grows with the strokes' length
    in cells and ``n``, not with their crossings."""
    segs, halves = [], []
    for p, closed, width in strokes:
        s = segments_of([(p, closed)])
        segs.append(s)
        halves.append(np.full(len(s), max(float(width), 1e-9) / 2.0))
    seg = np.vstack(segs) if segs else np.zeros((0, 2, 2))
    if len(seg) == 0:
        return shapely.Polygon()
    half = np.concatenate(halves)
    grid = grid_for(seg, half, n)
    paint = close_gaps(paint_strokes(seg, half, grid), CLOSE * RESOLUTION)
    return cells_region(paint, grid)


def _ring_edges(rings: list[np.ndarray]) -> np.ndarray:
    return np.vstack([np.stack([r, np.roll(r, -1, axis=0)], axis=1) for r in rings])


def winding_cells(rings: list[np.ndarray], grid: Grid) -> np.ndarray:
    """Winding number (rows, cols) int of every cell centre around the closed ``rings``
    [(M, 2)]: each edge adds its direction (+1 up, -1 down) to the cells right of where it
    crosses a row of centres, then a running sum along each row. Cost: the edges times
    the rows they span (in chunks of ``SAMPLE_CHUNK``) plus the cells, never the
    crossings between edges."""
    edges = _ring_edges(rings)
    rows, cols = grid.shape
    ox, oy = grid.origin
    delta = np.zeros((rows, cols + 1), dtype=np.int64)
    a, b = edges[:, 0], edges[:, 1]
    up = b[:, 1] > a[:, 1]
    ylo = np.minimum(a[:, 1], b[:, 1])
    yhi = np.maximum(a[:, 1], b[:, 1])
    # rows whose centre y = oy + (j + 0.5) h satisfies ylo <= y < yhi
    j0 = np.clip(np.ceil((ylo - oy) / grid.h - 0.5), 0, rows).astype(np.int64)
    j1 = np.clip(np.ceil((yhi - oy) / grid.h - 0.5), 0, rows).astype(np.int64)
    span = np.maximum(j1 - j0, 0)
    for start, stop in _chunks(span):
        k = span[start:stop]
        e = np.repeat(np.arange(start, stop), k)
        j = j0[e] + (np.arange(len(e)) - np.repeat(np.cumsum(k) - k, k))
        y = oy + (j + 0.5) * grid.h
        t = (y - a[e, 1]) / (b[e, 1] - a[e, 1])
        x = a[e, 0] + t * (b[e, 0] - a[e, 0])
        c = np.clip(np.ceil((x - ox) / grid.h - 0.5), 0, cols).astype(np.int64)
        np.add.at(delta, (j, c), np.where(up[e], 1, -1))
    return np.cumsum(delta, axis=1)[:, :cols]


def fill_region(rings: list[np.ndarray], rule: str, n: int) -> shapely.Geometry:
    """The area ``rings`` [(M, 2)] enclose under ``rule`` (``nonzero`` or ``evenodd``)
    on a grid tied to ``n`` drones' spacing (:func:`grid_for` over the rings' box): for a
    shape crossing itself too often to split into faces; cost grows with its edges times
    the grid's rows and the cells, not its crossings."""
    edges = _ring_edges(rings)
    pts = edges.reshape(-1, 2)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    box = np.array([[lo, hi]])
    grid = grid_for(box, np.zeros(1), n, area=float(np.prod(hi - lo)))
    w = winding_cells(rings, grid)
    paint = (w % 2 != 0) if rule == "evenodd" else (w != 0)
    return cells_region(paint, grid)
