"""Planar helpers: evenly spaced points filling a 2D region (shapely geometry)."""

from __future__ import annotations

import numpy as np
import shapely

from showc.shapes.lattice import hex_lattice, lattice_fit
from showc.shapes.polyline import Polyline, curve_length
from showc.shapes.quality import min_spacing
from showc.shapes.relax import relax

INSET = 0.85  # the interior lattice keeps this many spacings away from the outline
MAX_OUTLINE_VERTICES = 50_000  # above this (after simplifying), fill with the plain lattice


def boundary_lines(region: shapely.Geometry) -> list[Polyline]:
    """The region's outline (every exterior and hole ring) as closed polylines."""
    polys = getattr(region, "geoms", [region])
    out = []
    for poly in polys:
        if not isinstance(poly, shapely.Polygon) or poly.is_empty:
            continue
        for ring in [poly.exterior, *poly.interiors]:
            c = np.asarray(ring.coords)[:-1]
            if len(c) >= 3:
                out.append(Polyline(c, True, 0))
    return out


def fill_region(region: shapely.Geometry, n: int, *, iterations: int = 30) -> np.ndarray:
    """Exactly ``n`` points (n, 2) filling ``region`` evenly, its outline included.

    Drones line the outline (so tips, thin strokes and curved rims are covered) and a
    hexagonal lattice fills the interior, inset by ``INSET`` spacings; the spacing is
    the largest for which outline + lattice hold ``n`` points, the outline absorbing
    the remainder. A short relaxation (points held inside the region) then evens out
    the seam between outline and lattice. Raises ValueError for an empty region.
    """
    if region.is_empty or region.area <= 0:
        raise ValueError("empty region")
    region = shapely.make_valid(region)
    if n == 1:
        c = region.centroid if region.centroid.within(region) else region.representative_point()
        return np.array([[c.x, c.y]])
    ideal = float(np.sqrt(2.0 * region.area / (np.sqrt(3.0) * n)))
    if shapely.get_num_coordinates(region) > MAX_OUTLINE_VERTICES // 4:
        # detail far below the drone spacing only costs time
        region = shapely.make_valid(region.simplify(0.02 * ideal, preserve_topology=True))
        if region.is_empty or region.area <= 0:
            raise ValueError("empty region")
    shapely.prepare(region)
    if shapely.get_num_coordinates(region) > MAX_OUTLINE_VERTICES:
        return lattice_only(region, n)
    lines = boundary_lines(region)
    perimeter = sum(curve_length(ln) for ln in lines)

    boundary = region.boundary
    shapely.prepare(boundary)
    parts = [g for g in shapely.get_parts(region) if not g.is_empty]

    def interior(a: float) -> np.ndarray:
        # the lattice inside the region and INSET * a clear of its outline: one point
        # query per lattice point (no buffering), lattices per part (not over the whole
        # bounding box), refused when larger than the budget
        p = _part_lattices(parts, a, n)
        if len(p) == 0:
            return p
        p = p[shapely.contains_xy(region, p[:, 0], p[:, 1])]
        return p[~shapely.dwithin(boundary, shapely.points(p), INSET * a)]

    def count(a: float) -> int:
        return len(interior(a)) + max(len(lines), int(round(perimeter / a)))

    lo, hi = ideal / 2.0, ideal * 2.0
    while count(lo) < n:
        lo /= 2.0
        if lo < ideal / 64.0:
            raise LatticeBudget("the region is too thin for a lattice")
    # With at least one drone per outline ring, count() never drops below len(lines): stop
    # growing once the spacing exceeds the whole outline (the lattice-only fallback follows).
    while count(hi) >= n and hi < 2.0 * perimeter + ideal:
        hi *= 2.0
    for _ in range(30):
        mid = np.sqrt(lo * hi)
        if count(mid) >= n:
            lo = mid
        else:
            hi = mid
        if hi / lo < 1.0 + 1e-4:
            break
    inner_pts = interior(lo)
    ring_n = n - len(inner_pts)
    if ring_n < max(1, len(lines)) or not lines:
        # too few points for an outline: the plain lattice, trimmed along the rim
        return lattice_only(region, n)
    from showc.shapes.pack import best_on_curves

    ring = best_on_curves(lines, ring_n)
    pts = np.vstack([ring, inner_pts])
    if iterations <= 0 or n < 3:
        return pts

    def project(p: np.ndarray) -> np.ndarray:
        out = ~shapely.contains_xy(region, p[:, 0], p[:, 1])
        if out.any():
            near = shapely.shortest_line(boundary, shapely.points(p[out]))
            p = p.copy()
            p[out] = shapely.get_coordinates(near).reshape(-1, 2, 2)[:, 0, :]
        return p

    return relax(pts, project, lo, iterations=iterations, target=1.0, omega=0.8)


class LatticeBudget(ValueError):
    """A lattice at the needed spacing would exceed its point budget (thin or scattered
    region): the caller samples the region by farthest points instead."""


LATTICE_BUDGET = 64  # lattice points per drone at most (over the parts' bounding boxes)


def _part_lattices(parts: list[shapely.Geometry], a: float, n: int) -> np.ndarray:
    """Hexagonal lattices of spacing ``a`` over each part's bounding box, stacked (M, 2).

    Raises LatticeBudget when they would hold more than ``LATTICE_BUDGET * n + 10**5``
    points (checked before allocating)."""
    bounds = np.array([g.bounds for g in parts], dtype=float).reshape(-1, 4)
    w = bounds[:, 2] - bounds[:, 0] + 2 * a
    h = bounds[:, 3] - bounds[:, 1] + 2 * a
    cells = float(np.sum((w / a + 5) * (h / (a * 0.866) + 5)))
    if not np.isfinite(cells) or cells > LATTICE_BUDGET * n + 10**5:
        raise LatticeBudget("lattice over budget")
    if len(bounds) == 1:
        return hex_lattice(tuple(bounds[0]), a)
    if len(bounds) == 0:
        return np.zeros((0, 2))
    # one lattice phase for all parts, so that lattices of overlapping boxes coincide
    ox, oy = bounds[:, 0].min(), bounds[:, 1].min()
    dy = a * np.sqrt(3.0) / 2.0
    out = []
    for xmin, ymin, xmax, ymax in bounds:
        j = np.arange(np.floor((ymin - oy) / dy) - 1, np.ceil((ymax - oy) / dy) + 2)
        i = np.arange(np.floor((xmin - ox) / a) - 2, np.ceil((xmax - ox) / a) + 2)
        ii, jj = np.meshgrid(i, j)
        out.append(np.column_stack([(ii + 0.5 * (jj % 2)).ravel(), jj.ravel()]))
    ij = np.unique(np.vstack(out), axis=0)
    return np.column_stack([ox + ij[:, 0] * a, oy + ij[:, 1] * dy])


def lattice_only(region: shapely.Geometry, n: int) -> np.ndarray:
    """Exactly ``n`` hexagonal-lattice points (n, 2) inside ``region`` (surplus dropped on the rim)."""
    shapely.prepare(region)
    boundary = region.boundary
    ideal = float(np.sqrt(2.0 * region.area / (np.sqrt(3.0) * n)))
    parts = [g for g in shapely.get_parts(region) if not g.is_empty]
    return lattice_fit(
        lambda a: _part_lattices(parts, a, n),
        lambda p: shapely.contains_xy(region, p[:, 0], p[:, 1]),
        n,
        ideal,
        boundary_distance=lambda p: shapely.distance(boundary, shapely.points(p)),
    )


__all__ = ["boundary_lines", "fill_region", "lattice_only", "min_spacing"]
