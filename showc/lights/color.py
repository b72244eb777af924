"""sRGB (0-255, what every export holds) <-> linear-light RGB (0-1, where effects mix).

Effects blend, fade and scale brightness in linear-light RGB: the sRGB transfer function
is undone, the light is mixed, and the result is encoded back and rounded to 0-255. (The
``blend`` transition between two formations without effects keeps its sRGB-component
interpolation, so shows without effects keep their bytes.)
"""

from __future__ import annotations

import numpy as np


def _decode(c: np.ndarray) -> np.ndarray:
    c = np.asarray(c, dtype=np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


_LUT = _decode(np.arange(256)).astype(np.float32)


def to_linear(rgb: np.ndarray) -> np.ndarray:
    """uint8 sRGB (..., 3) -> float32 linear light in [0, 1], same shape (a table lookup)."""
    return _LUT[np.asarray(rgb, dtype=np.uint8)]


def linear(color: tuple[int, int, int]) -> np.ndarray:
    """One (r, g, b) sRGB 0-255 colour -> (3,) float32 linear light."""
    return _LUT[np.asarray(color, dtype=np.uint8)]


def to_srgb(lin: np.ndarray) -> np.ndarray:
    """float linear light (..., 3), clipped to [0, 1] -> uint8 sRGB 0-255 (rounded)."""
    x = np.clip(np.asarray(lin, dtype=np.float32), 0.0, 1.0)
    s = np.where(x <= 0.0031308, x * 12.92, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return np.rint(s * 255.0).astype(np.uint8)


def mix(a: np.ndarray, b: np.ndarray, w: np.ndarray | float) -> np.ndarray:
    """``a + w (b - a)`` in linear light (broadcast); w = 0 gives a, w = 1 gives b."""
    return a + np.asarray(w, dtype=np.float32) * (b - a)
