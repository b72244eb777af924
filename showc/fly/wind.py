"""Wind: mean wind growing with height plus Dryden gusts, as an acceleration on each drone.

a_i = drag * (W (max(z_i, 1) / 10)^shear * dir + g_c(t) + g_i(t)): g_c the swarm's common
gust, g_i each drone's own. Each gust component is a first-order Gauss-Markov process
x_{k+1} = phi x_k + sigma sqrt(1 - phi^2) n_k, phi = exp(-h V / L) (the Dryden shaping
filter of the longitudinal gust, exact over a step), stationary from t = 0. Model and
parameters: ``showc.fly.disturbances.Wind``. Arrays (N, 3), m/s and m/s^2.
"""

from __future__ import annotations

import math

import numpy as np

from showc.fly.disturbances import Wind

_AXIS_SCALE = np.array([1.0, 1.0, 1.0 / 1.7])  # vertical gusts are weaker (Dryden)


class WindField:
    """Gust states of one trial: ``common`` (3,) and ``own`` (N, 3) m/s."""

    def __init__(self, wind: Wind, n: int, rng: np.random.Generator) -> None:
        self.wind = wind
        self.rng = rng
        a = math.radians(wind.direction)
        self.mean = wind.speed * np.array([math.cos(a), math.sin(a), 0.0])
        s = wind.sigma * _AXIS_SCALE
        self.s_common = s * math.sqrt(max(1.0 - wind.local**2, 0.0))
        self.s_own = s * wind.local
        self.common = rng.standard_normal(3) * self.s_common
        self.own = rng.standard_normal((n, 3)) * self.s_own
        self.speed = max(wind.speed, 1.0)  # m/s: the speed that carries frozen turbulence

    def advance(self, h: float) -> None:
        """Move the gust processes on by h s."""
        for state, scale, length in (
            (self.common, self.s_common, self.wind.length),
            (self.own, self.s_own, self.wind.local_length),
        ):
            phi = math.exp(-h * self.speed / length)
            state *= phi
            state += self.rng.standard_normal(state.shape) * (scale * math.sqrt(1 - phi * phi))

    def acceleration(self, q: np.ndarray) -> np.ndarray:
        """The wind's push on drones at q (N, 3) m: (N, 3) m/s^2."""
        w = self.wind
        z = np.maximum(q[:, 2], 1.0)
        grow = (z / 10.0) ** w.shear if w.shear else np.ones(len(q))
        a = grow[:, None] * self.mean
        a += self.own
        a += self.common
        a *= w.drag
        return a
