"""``pulse`` / ``strobe: {hz | beats, duty, color, low}``: light on a rhythm.

The rhythm's phase is ``(t - start) * hz`` (fractional part) or, with ``beats: n``, the
fraction of the beat period elapsed since the last of every n-th beat of the music (before
the first beat the effect does nothing). ``pulse``: an envelope that jumps to 1 on each
period and falls linearly to 0 over ``duty`` of it; with ``color`` the colours below are
mixed toward that colour by the envelope (linear light), without it their brightness is
scaled between ``low`` and 1. ``strobe``: ``color`` (default white) for the first ``duty``
of each period, black for the rest.
"""

from __future__ import annotations

import numpy as np

from showc.lights.color import linear, mix
from showc.lights.scene import Scene, beat_phase
from showc.model.show import LightEffect


def phase(times: np.ndarray, scene: Scene, e: LightEffect) -> np.ndarray:
    """(T,) fraction in [0, 1) of the current period, NaN where there is no rhythm yet."""
    t = np.asarray(times, dtype=float)
    if e.params.get("beats"):
        return beat_phase(t, scene.beats, int(e.params["beats"]))
    return ((t - e.start) * e.params["hz"]) % 1.0


def apply(rgb: np.ndarray, times: np.ndarray, scene: Scene, e: LightEffect) -> np.ndarray:
    """``rgb`` (T, N, 3) linear light on the rhythm."""
    f = phase(times, scene, e)
    on = ~np.isnan(f)
    duty = e.params["duty"]
    if e.kind == "strobe":
        flash = on & (np.nan_to_num(f, nan=1.0) < duty)
        c = linear(e.params.get("color") or (255, 255, 255))
        rgb[flash] = c
        rgb[on & ~flash] = 0.0
        return rgb
    env = np.where(on, np.clip(1.0 - np.nan_to_num(f) / duty, 0.0, 1.0), 0.0)
    env = env.astype(np.float32)[:, None, None]
    if e.params.get("color") is not None:
        rgb[...] = mix(rgb, linear(e.params["color"]), env)
    else:
        low = np.float32(e.params["low"])
        rgb[...] = rgb * (low + (1 - low) * env) * on[:, None, None] + rgb * ~on[:, None, None]
    return rgb
