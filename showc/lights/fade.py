"""``fade: {to, from, duration}``: a linear-light ramp from one colour (or the colours
below) to another over ``duration`` s from ``start``, then held until ``end``."""

from __future__ import annotations

import numpy as np

from showc.lights.color import linear, mix
from showc.lights.scene import Scene
from showc.model.show import LightEffect


def weight(times: np.ndarray, e: LightEffect) -> np.ndarray:
    """(T,) float32 in [0, 1]: how far the fade has gone at each time."""
    d = e.params["duration"]
    if d <= 0:
        return np.ones(len(times), dtype=np.float32)
    return np.clip((np.asarray(times) - e.start) / d, 0.0, 1.0).astype(np.float32)


def apply(rgb: np.ndarray, times: np.ndarray, scene: Scene, e: LightEffect) -> np.ndarray:
    """``rgb`` (T, N, 3) linear light: ``from`` (or the colours below) -> ``to`` (or the
    colours below)."""
    w = weight(times, e)[:, None, None]
    a = rgb if e.params.get("from") is None else linear(e.params["from"])
    b = rgb if e.params.get("to") is None else linear(e.params["to"])
    rgb[...] = mix(a, b, w)
    return rgb
