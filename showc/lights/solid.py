"""``solid: {color}``: every drone one colour."""

from __future__ import annotations

import numpy as np

from showc.lights.color import linear
from showc.lights.scene import Scene
from showc.model.show import LightEffect


def apply(rgb: np.ndarray, times: np.ndarray, scene: Scene, e: LightEffect) -> np.ndarray:
    """``rgb`` (T, N, 3) linear light -> the effect's colour everywhere."""
    rgb[...] = linear(e.params["color"])
    return rgb
