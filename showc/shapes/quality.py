"""How evenly a shape's targets are spread: the nearest-neighbour spacing (the one query
in :mod:`showc.model.spacing`) and the evenness it gives."""

from __future__ import annotations

import numpy as np

from showc.model.spacing import min_spacing
from showc.model.spacing import nearest_spacing as nn_distances

__all__ = ["evenness", "min_spacing", "nn_distances"]


def evenness(points: np.ndarray) -> float:
    """(minimum nearest-neighbour distance) / (mean nearest-neighbour distance); 1 is perfect."""
    d = nn_distances(points)
    if len(d) < 2 or not np.isfinite(d).all() or d.mean() == 0:
        return 1.0
    return float(d.min() / d.mean())
