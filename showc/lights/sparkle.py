"""``sparkle`` / ``twinkle: {color, density, rate, seed}``: random drones flash.

Time from ``start`` is cut into slots of 1/``rate`` s; in each slot each drone is lit with
probability ``density``, decided by a counter-based hash of (seed, drone id, slot), so the
pattern does not depend on which frames are asked for or in what chunks. ``sparkle`` lights
the whole slot in ``color``; ``twinkle`` rises and falls within it (a triangle, peak at
mid-slot), mixed in linear light over the colours below.
"""

from __future__ import annotations

import numpy as np

from showc.lights.color import linear, mix
from showc.lights.scene import Scene
from showc.model.show import LightEffect

_M = np.uint64(0xFFFFFFFFFFFFFFFF)


def uniform(seed: int, ids: np.ndarray, slots: np.ndarray) -> np.ndarray:
    """(T, N) float64 in [0, 1): splitmix64 of (seed, id, slot), slots (T,) x ids (N,)."""
    with np.errstate(over="ignore"):
        x = (
            np.uint64(seed & 0xFFFFFFFFFFFFFFFF) * np.uint64(0x9E3779B97F4A7C15)
            + ids.astype(np.uint64)[None, :] * np.uint64(0xBF58476D1CE4E5B9)
            + slots.astype(np.uint64)[:, None] * np.uint64(0x94D049BB133111EB)
        ) & _M
        x ^= x >> np.uint64(30)
        x *= np.uint64(0xBF58476D1CE4E5B9)
        x ^= x >> np.uint64(27)
        x *= np.uint64(0x94D049BB133111EB)
        x ^= x >> np.uint64(31)
    return (x >> np.uint64(11)).astype(np.float64) / float(1 << 53)


def apply(rgb: np.ndarray, times: np.ndarray, scene: Scene, e: LightEffect) -> np.ndarray:
    """``rgb`` (T, N, 3) linear light with the lit drones flashing ``color``."""
    phase = (np.asarray(times, dtype=float) - e.start) * e.params["rate"]
    slots = np.floor(phase)
    lit = uniform(e.params["seed"], scene.ids, np.maximum(slots, 0)) < e.params["density"]
    c = linear(e.params["color"])
    if e.kind == "twinkle":
        frac = phase - slots
        w = (1.0 - np.abs(2.0 * frac - 1.0)).astype(np.float32)[:, None, None]
        rgb[...] = np.where(lit[..., None], mix(rgb, c, w), rgb)
    else:
        rgb[lit] = c
    return rgb
