"""LED colours over time: keyframe colours blended linearly through each transition."""

from __future__ import annotations

import numpy as np

from showc.model import FlightPlan


def colors_at(plan: FlightPlan, times: np.ndarray) -> np.ndarray:
    """RGBA colour of every drone at every time.

    ``times`` (T,) s -> (T, N, 4) uint8. Between keyframes k and k + 1 the colour fades
    linearly from ``plan.colors[k]`` to ``plan.colors[k + 1]``; before the first and after
    the last keyframe it is held. The loop runs over keyframe segments, never over drones.
    """
    times = np.asarray(times, dtype=float)
    kt = np.asarray(plan.times, dtype=float)
    keycols = np.asarray(plan.colors, dtype=np.float32)
    out = np.empty((len(times), plan.n_drones, 4), dtype=np.uint8)
    seg = np.clip(np.searchsorted(kt, times, side="right") - 1, 0, len(kt) - 1)
    for k in np.unique(seg):
        idx = np.flatnonzero(seg == k)
        if k == len(kt) - 1 or kt[k + 1] <= kt[k]:
            out[idx] = plan.colors[k]
            continue
        w = np.clip((times[idx] - kt[k]) / (kt[k + 1] - kt[k]), 0.0, 1.0)
        w = w.astype(np.float32)[:, None, None]
        c0, c1 = keycols[k][None], keycols[k + 1][None]
        out[idx] = np.rint(c0 + w * (c1 - c0)).astype(np.uint8)
    return out
