"""A formation's targets: its shape sampled for the drones it uses, or its parts together.

A composite formation (``parts:``) samples each part for its own ``drones`` with its own
placement and concatenates them in part order: targets ``offsets[j]:offsets[j + 1]``
belong to part j (:func:`part_offsets`). Part 0 uses the formation's random stream, so a
one-part formation samples exactly as the plain shape does.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from showc.model import Formation, Show
from showc.model.spacing import nearest_neighbours
from showc.shapes import Targets, sample_formation

PART_STREAM = 1_000_003  # rng stream offset between the parts of one formation


def formation_size(show: Show, f: Formation) -> int:
    """How many drones formation ``f`` uses (K <= N)."""
    if f.parts:
        return sum(p.drones for p in f.parts)
    return f.drones if f.drones is not None else show.drones


def part_offsets(f: Formation) -> np.ndarray:
    """(P + 1,) int64: target index where each part starts, then the total."""
    return np.concatenate([[0], np.cumsum([p.drones for p in f.parts])]).astype(np.int64)


def formation_targets(show: Show, i: int, f: Formation) -> Targets:
    """Formation ``f`` (index ``i``) sampled: (K, 3) points, (K, 4) colours, K its size."""
    if not f.parts:
        return sample_formation(f, formation_size(show, f), limits=show.limits, rng=show.rng(i + 1))
    pts, cols, warns = [], [], []
    for j, p in enumerate(f.parts):
        sub = replace(
            f,
            shape=p.shape,
            center=p.center,
            size=p.size,
            rotate=p.rotate,
            color=p.color,
            parts=(),
            drones=p.drones,
        )
        t = sample_formation(
            sub, p.drones, limits=show.limits, rng=show.rng(i + 1 + PART_STREAM * j)
        )
        pts.append(t.points)
        cols.append(t.colors)
        warns += [f"{p.name}: {w}" for w in t.warnings]
    points = np.concatenate(pts)
    dist, _ = nearest_neighbours(points)
    spacing = float(dist.min()) if len(points) > 1 else float("inf")
    return Targets(points, np.concatenate(cols), spacing, tuple(warns))
