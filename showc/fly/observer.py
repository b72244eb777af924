"""The design's disturbance observer, one per drone, vectorised.

For v' = u + d (d the unknown disturbance: wind, model error), with auxiliary state z:
d_hat = z + l v_m, z' = -l (z + l v_m) - l u, so that d_hat' = l (d - d_hat): a first-order
estimate of d with bandwidth l (1/s) from the measured velocity v_m and the applied command
u. The controller then commands u_nominal - d_hat. A drone standing on the ground holds its
estimate at zero (``ground``): the ground's reaction is not a disturbance to reject, and
estimating it would wind the observer up against the ground (a drone commanding down,
measuring no motion, would learn an upward push and press ever harder). Arrays (N, 3)
m/s, m/s^2.
"""

from __future__ import annotations

import numpy as np


class DisturbanceObserver:
    """State ``z`` (N, 3); ``estimate(v_m)`` -> d_hat (N, 3) m/s^2."""

    def __init__(self, n: int, bandwidth: float) -> None:
        self.l = float(bandwidth)
        self.z = np.zeros((n, 3))
        self.started = False

    def estimate(self, v_m: np.ndarray) -> np.ndarray:
        if not self.started:  # start with d_hat = 0
            self.z = -self.l * v_m
            self.started = True
        return self.z + self.l * v_m

    def update(self, v_m: np.ndarray, u: np.ndarray, h: float) -> None:
        """Integrate z over h s (exact for constant v_m and u: a first-order lag)."""
        lh = self.l * h
        # z' = -l z - l (l v_m + u): z -> target + (z - target) e^{-lh}, target = -(l v_m + u)
        target = -(self.l * v_m + u)
        self.z = target + (self.z - target) * np.exp(-lh)

    def ground(self, mask: np.ndarray, v_m: np.ndarray) -> None:
        """Reset the estimate of the drones in ``mask`` (N,) bool to zero."""
        self.z[mask] = -self.l * v_m[mask]
