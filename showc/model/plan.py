"""The flight plan: keyframes every drone must pass through, after assignment."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FlightPlan:
    """Keyframes every drone must pass through, after assignment.

    ``times`` (K,) s, strictly non-decreasing, first 0 and last the landing time.
    ``positions`` (K, N, 3) float64 m: drone i must be at ``positions[k, i]`` at
    ``times[k]``; consecutive equal rows are holds. ``colors`` (K, N, 4) uint8 RGBA at
    each keyframe. ``labels`` (K,) names each keyframe ("home", a formation name,
    or "land"). Segment k runs from keyframe k to k + 1.
    """

    times: np.ndarray
    positions: np.ndarray
    colors: np.ndarray
    labels: tuple[str, ...]

    @property
    def n_drones(self) -> int:
        return int(self.positions.shape[1])

    def segment_label(self, k: int) -> str:
        """Name of segment k (keyframe k to k + 1): ``"a -> b"``, or ``"a"`` when both
        keyframes carry the same label (a hold)."""
        a, b = self.labels[k], self.labels[k + 1]
        return a if a == b else f"{a} -> {b}"

    def segments(self) -> list[tuple[int, float, float, bool]]:
        """(k, t0, t1, is_hold) for every segment k with t1 > t0."""
        out = []
        for k in range(len(self.times) - 1):
            t0, t1 = float(self.times[k]), float(self.times[k + 1])
            if t1 > t0:
                hold = bool(np.array_equal(self.positions[k], self.positions[k + 1]))
                out.append((k, t0, t1, hold))
        return out
