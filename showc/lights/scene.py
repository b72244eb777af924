"""What an effect sees of the formation it lights: the drones' targets and the beat grid."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Scene:
    """The lit drones, in drone order.

    ``points`` (N, 3) float64 m: each drone's target in the formation (its keyframe
    position, so the pattern holds still while drones settle). ``uv`` (N, 2) float64 m:
    the same in the formation's own plane (right, up), centred on its centre. ``ids`` (N,)
    int64 drone ids (sparkle hashes them). ``beats`` (B,) float64 show seconds, increasing
    (empty without music).
    """

    points: np.ndarray
    uv: np.ndarray
    ids: np.ndarray
    beats: np.ndarray
    center: np.ndarray  # (3,) float64 m, the formation's centre


def beat_phase(times: np.ndarray, beats: np.ndarray, every: int = 1) -> np.ndarray:
    """(T,) beats elapsed since the last beat of ``beats[::every]``, as a fraction in [0, 1)
    of that beat's period (the last period repeats after the last beat); NaN before the
    first beat or without beats."""
    b = np.asarray(beats, dtype=float)[::every]
    t = np.asarray(times, dtype=float)
    if len(b) < 2:
        return np.full(t.shape, np.nan)
    i = np.searchsorted(b, t, side="right") - 1
    period = np.diff(b)
    k = np.clip(i, 0, len(period) - 1)
    frac = (t - b[np.clip(i, 0, len(b) - 1)]) / period[k]
    frac = np.where(i >= len(period), ((t - b[-1]) / period[-1]) % 1.0, frac)
    return np.where(i < 0, np.nan, frac)
