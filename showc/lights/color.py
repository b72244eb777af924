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


def _encode(x: np.ndarray) -> np.ndarray:
    x = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)
    return np.where(x <= 0.0031308, x * 12.92, 1.055 * np.power(x, 1 / 2.4) - 0.055)


# Exact encoding by table: _EDGE[k] is the linear light at which the rounded sRGB value
# steps from k to k + 1; a bin of _BINS is narrower than one sRGB step (the steepest slope
# is 12.92 x 255 per unit, 0.05 steps a bin), so the value at a bin's start plus one
# comparison with the next edge is the rounded encoding.
_BINS = 1 << 16


def _edges() -> np.ndarray:
    """(256,) float32: the least float32 whose rounded encoding exceeds k, for each k."""
    e = _decode(np.arange(256) + 0.5).astype(np.float32)[:255]
    k = np.arange(255)
    for _ in range(4):  # float32 rounding of the edge: step to the exact float32 boundary
        below = np.rint(_encode(e) * 255.0) <= k
        e = np.where(below, np.nextafter(e, np.float32(2)), e)
        prev = np.nextafter(e, np.float32(-1))
        e = np.where(np.rint(_encode(prev) * 255.0) > k, prev, e)
    return np.append(e, np.float32(np.inf))


_EDGE = _edges()
_START = np.rint(_encode(np.arange(_BINS) / _BINS) * 255.0).astype(np.uint8)


def to_srgb(lin: np.ndarray) -> np.ndarray:
    """float linear light (..., 3), clipped to [0, 1] -> uint8 sRGB 0-255 (rounded)."""
    x = np.clip(np.asarray(lin, dtype=np.float32), 0.0, 1.0)
    k = _START[np.minimum((x * _BINS).astype(np.int32), _BINS - 1)]
    return k + (x >= _EDGE[k])


def mix(a: np.ndarray, b: np.ndarray, w: np.ndarray | float) -> np.ndarray:
    """``a + w (b - a)`` in linear light (broadcast); w = 0 gives a, w = 1 gives b."""
    return a + np.asarray(w, dtype=np.float32) * (b - a)
