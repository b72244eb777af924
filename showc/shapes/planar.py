"""Planar helpers: a hexagonal lattice inside a 2D region (shapely geometry)."""

from __future__ import annotations

import numpy as np
import shapely

from showc.shapes.sampling import hex_lattice, lattice_fit


def fill_region(region: shapely.Geometry, n: int) -> np.ndarray:
    """Exactly ``n`` points (n, 2) on a hexagonal lattice inside ``region``.

    The lattice spacing is the largest that still fits ``n`` points; the few surplus
    lattice points are dropped along the rim. Raises ValueError for an empty region.
    """
    if region.is_empty or region.area <= 0:
        raise ValueError("empty region")
    shapely.prepare(region)
    bounds = region.bounds
    boundary = region.boundary
    shapely.prepare(boundary)
    a0 = float(np.sqrt(2.0 * region.area / (np.sqrt(3.0) * n)))

    def inside(p: np.ndarray) -> np.ndarray:
        return shapely.contains_xy(region, p[:, 0], p[:, 1])

    def rim(p: np.ndarray) -> np.ndarray:
        return shapely.distance(boundary, shapely.points(p))

    if n == 1:
        c = region.representative_point() if not region.centroid.within(region) else region.centroid
        return np.array([[c.x, c.y]])
    return lattice_fit(lambda a: hex_lattice(bounds, a), inside, n, a0, boundary_distance=rim)
