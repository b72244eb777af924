"""Exactly ``n`` points filling a planar region, spaced at least as wide as FPS.

:func:`best_in_region` uses the outline-plus-lattice fill of
:func:`showc.shapes.planar.fill_region` when it beats greedy farthest-point sampling
(FPS) of the region, else FPS of dense candidates in the region polished by relaxation
(best iterate kept, so the spacing never drops below the FPS start). Candidates come from
the region's constrained Delaunay triangles, so the cost grows with the region's
vertices and ``n``, never with its bounding box.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import shapely

from showc.shapes.pack import _budget, _polish, best_fps
from showc.shapes.polyline import resample


def region_candidates(region: shapely.Geometry, n: int, seed: int = 0) -> np.ndarray:
    """Points (M, 2) spread over ``region``: area-weighted random points in its
    constrained Delaunay triangles plus its outline resampled at the same density.
    Cost grows with the region's vertices and ``n`` (not its bounding box)."""
    budget = _budget(n)
    tris = shapely.get_parts(shapely.constrained_delaunay_triangles(region))
    coords = shapely.get_coordinates(tris).reshape(len(tris), -1, 2)[:, :3, :]
    e1 = coords[:, 1] - coords[:, 0]
    e2 = coords[:, 2] - coords[:, 0]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    total = float(area.sum())
    if not total > 0:
        raise ValueError("empty region")
    h = float(np.sqrt(total / budget))
    perimeter = float(shapely.length(region.boundary))
    k_rim = int(min(budget, perimeter / h)) + 1
    k_in = budget
    rng = np.random.default_rng(seed)
    cdf = np.cumsum(area)
    face = np.minimum(np.searchsorted(cdf, rng.random(k_in) * cdf[-1], side="right"), len(area) - 1)
    r1, r2 = rng.random(k_in), rng.random(k_in)
    s1 = np.sqrt(r1)
    inner = (
        (1.0 - s1)[:, None] * coords[face, 0]
        + (s1 * (1.0 - r2))[:, None] * coords[face, 1]
        + (s1 * r2)[:, None] * coords[face, 2]
    )
    from showc.shapes.planar import boundary_lines

    step = perimeter / k_rim
    rim = [resample(ln.points, True, step) for ln in boundary_lines(region)]
    return np.vstack([inner, *rim])


def region_projector(region: shapely.Geometry) -> Callable[[np.ndarray], np.ndarray]:
    """``project(points (P, 2))``: points outside ``region`` moved to its nearest rim point."""
    shapely.prepare(region)
    boundary = region.boundary
    shapely.prepare(boundary)

    def project(p: np.ndarray) -> np.ndarray:
        out = ~shapely.contains_xy(region, p[:, 0], p[:, 1])
        if out.any():
            near = shapely.shortest_line(boundary, shapely.points(p[out]))
            p = p.copy()
            p[out] = shapely.get_coordinates(near).reshape(-1, 2, 2)[:, 0, :]
        return p

    return project


def spread_in_region(region: shapely.Geometry, n: int, *, iterations: int = 40) -> np.ndarray:
    """Exactly ``n`` points (n, 2) in ``region``, spaced at least as far apart as
    farthest-point sampling of it."""
    cand = region_candidates(region, n)
    pts = best_fps(cand, n)
    return _polish(pts, region_projector(region), None, iterations)


def best_in_region(region: shapely.Geometry, n: int) -> np.ndarray:
    """Exactly ``n`` points (n, 2) filling ``region``: the outline-plus-lattice fill
    (:func:`showc.shapes.planar.fill_region`) when it spaces them at least as wide as
    farthest-point sampling of the region and evenly (evenness >= 0.8), else whichever
    of it and :func:`spread_in_region` spaces them wider. Raises ValueError for an empty
    region."""
    from showc.shapes import planar
    from showc.shapes.quality import evenness, min_spacing

    region = shapely.make_valid(region)
    if region.is_empty or region.area <= 0:
        raise ValueError("empty region")
    try:
        lattice = planar.fill_region(region, n)
    except planar.LatticeBudget:
        lattice = None
    if n < 3:
        if lattice is not None:
            return lattice
        return spread_in_region(region, n)
    cand = region_candidates(region, n)
    fps = best_fps(cand, n)
    fps_min = float(min_spacing(fps))
    if lattice is not None:
        lat_min = float(min_spacing(lattice))
        if lat_min >= fps_min and evenness(lattice) >= 0.8:
            return lattice
    spread = _polish(fps, region_projector(region), None, 40)
    if lattice is not None and lat_min >= float(min_spacing(spread)):
        return lattice
    return spread
