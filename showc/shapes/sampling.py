"""Evenly spaced point sets on curves, surfaces, regions and volumes (moved).

The code now lives one idea per module; this module keeps the old import path:

- :mod:`showc.shapes.polyline`: :class:`Polyline`, length, resampling, projection;
- :mod:`showc.shapes.fps`: farthest-point selection (outlines and fills are sampled by
  :mod:`showc.shapes.drawing`);
- :mod:`showc.shapes.lattice`: :func:`hex_lattice`, :func:`fcc_lattice`, :func:`lattice_fit`;
- :mod:`showc.shapes.relax`: :func:`relax`;
- :mod:`showc.shapes.quality`: :func:`nn_distances`, :func:`min_spacing`, :func:`evenness`
  (the spacing query itself is :mod:`showc.model.spacing`).
"""

from showc.shapes.fps import farthest_point_indices
from showc.shapes.lattice import fcc_lattice, hex_lattice, lattice_fit
from showc.shapes.polyline import Polyline, curve_length, curve_projector, nearest_owner
from showc.shapes.quality import evenness, min_spacing, nn_distances
from showc.shapes.relax import relax

__all__ = [
    "Polyline",
    "curve_length",
    "curve_projector",
    "evenness",
    "farthest_point_indices",
    "fcc_lattice",
    "hex_lattice",
    "lattice_fit",
    "min_spacing",
    "nearest_owner",
    "nn_distances",
    "relax",
]
