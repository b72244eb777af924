"""``image: {file}``: an image's colours projected onto the formation in its own plane.

The image (decoded and bounded by the parser, ``params["pixels"]`` (H, W, 3) uint8 sRGB)
is centred on the formation and scaled, aspect kept, to cover the bounding box of the
drones' targets in the formation's plane (``Scene.uv``: right, up); each drone takes the
pixel under it (nearest), row 0 at the top.
"""

from __future__ import annotations

import numpy as np

from showc.lights.color import to_linear
from showc.lights.scene import Scene
from showc.model.show import LightEffect


def pixel_of(uv: np.ndarray, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """(N, 2) plane coordinates -> (rows, cols) (N,) int64 of the pixel each drone takes."""
    if len(uv) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    lo, hi = uv.min(axis=0), uv.max(axis=0)
    mid, span = (lo + hi) / 2.0, hi - lo
    scale = max(span[0] / width, span[1] / height)  # m per pixel, covering the box
    if scale <= 0:
        return np.full(len(uv), height // 2), np.full(len(uv), width // 2)
    col = np.floor((uv[:, 0] - mid[0]) / scale + width / 2.0)
    row = np.floor(height / 2.0 - (uv[:, 1] - mid[1]) / scale)
    return (
        np.clip(row, 0, height - 1).astype(np.int64),
        np.clip(col, 0, width - 1).astype(np.int64),
    )


def apply(rgb: np.ndarray, times: np.ndarray, scene: Scene, e: LightEffect) -> np.ndarray:
    """``rgb`` (T, N, 3) linear light -> each drone's pixel colour."""
    px = e.params["pixels"]
    rows, cols = pixel_of(scene.uv, px.shape[1], px.shape[0])
    rgb[...] = to_linear(px[rows, cols])[None]
    return rgb
