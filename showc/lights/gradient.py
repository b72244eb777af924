"""``gradient: {stops, axis | center, radius, speed}``: colours laid across the formation.

Linear: each drone's target is projected on ``axis`` (x, y, z or a vector) and scaled so
the formation's extent along it runs 0 -> 1. Radial: the distance from ``center`` (a point,
default the formation's centre) over ``radius`` (default the farthest drone). ``stops`` are
(position, colour) pairs, interpolated in linear light; ``speed`` (cycles/s) scrolls the
pattern (positions wrap).
"""

from __future__ import annotations

import numpy as np

from showc.lights.color import linear
from showc.lights.scene import Scene
from showc.model.show import LightEffect

AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def coordinate(scene: Scene, e: LightEffect) -> np.ndarray:
    """(N,) float64: each drone's place along the gradient, 0 -> 1 over the formation."""
    p = scene.points
    if e.params.get("center") is not None or e.params.get("radial"):
        c = e.params.get("center")
        c = scene.center if c is None else np.asarray(c, dtype=float)
        d = np.linalg.norm(p - c, axis=1)
        r = e.params.get("radius") or (float(d.max()) if len(d) else 1.0)
        return d / r if r > 0 else np.zeros(len(p))
    axis = np.asarray(AXES.get(e.params.get("axis", "x"), e.params.get("axis")), dtype=float)
    s = p @ (axis / np.linalg.norm(axis))
    lo, hi = (float(s.min()), float(s.max())) if len(s) else (0.0, 1.0)
    return (s - lo) / (hi - lo) if hi > lo else np.zeros(len(p))


def colors(u: np.ndarray, stops: tuple[tuple[float, tuple[int, int, int]], ...]) -> np.ndarray:
    """(..., ) positions -> (..., 3) float32 linear light, stops interpolated per channel
    (held beyond the first and last stop)."""
    at = np.array([s[0] for s in stops], dtype=float)
    lin = np.stack([linear(s[1]) for s in stops]).astype(np.float64)
    out = np.stack([np.interp(u, at, lin[:, c]) for c in range(3)], axis=-1)
    return out.astype(np.float32)


def apply(rgb: np.ndarray, times: np.ndarray, scene: Scene, e: LightEffect) -> np.ndarray:
    """``rgb`` (T, N, 3) linear light -> the gradient's colours."""
    u = coordinate(scene, e)
    speed = e.params.get("speed", 0.0)
    if speed:
        shift = (np.asarray(times, dtype=float) - e.start) * speed
        rgb[...] = colors((u[None, :] - shift[:, None]) % 1.0, e.params["stops"])
    else:
        rgb[...] = colors(u, e.params["stops"])[None]
    return rgb
