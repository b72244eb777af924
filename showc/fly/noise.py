"""Position and velocity measurement errors: bias, Gauss-Markov wander, white noise.

error_i(t) = b_i + w_i(t) + n_i(t) per axis (vertical x ``vertical``): b_i constant per drone
and trial, w_i a first-order Gauss-Markov process (std ``drift``, time constant
``drift_time``), n_i the receiver's white noise, redrawn each step and seen through the
navigation filter: f <- phi f + (1 - phi) n, phi = exp(-h / filter_time) (stationary std
white sqrt((1 - phi) / (1 + phi)), about white sqrt(h / (2 filter_time)); the raw n when
filter_time is 0). Model and parameters: ``showc.fly.disturbances.Noise``. Arrays (N, 3),
m and m/s.
"""

from __future__ import annotations

import math

import numpy as np

from showc.fly.disturbances import Noise


class Sensors:
    """The current measurement errors: ``pos`` (N, 3) m and ``vel`` (N, 3) m/s."""

    def __init__(self, noise: Noise, n: int, rng: np.random.Generator) -> None:
        self.noise = noise
        self.rng = rng
        self.axis = np.array([1.0, 1.0, noise.vertical])
        self.bias = rng.standard_normal((n, 3)) * (noise.bias * self.axis)
        self.wander = rng.standard_normal((n, 3)) * (noise.drift * self.axis)
        self.pos = np.zeros((n, 3))
        self.vel = np.zeros((n, 3))
        self.white = np.zeros((n, 3))  # the filtered white noise
        self.started = False
        self.advance(0.0)

    def advance(self, h: float) -> None:
        """Move the wander on by h s and draw this step's white noise."""
        nz, shape = self.noise, self.bias.shape
        if nz.drift > 0 and h > 0:
            phi = math.exp(-h / nz.drift_time)
            self.wander *= phi
            self.wander += self.rng.standard_normal(shape) * (
                nz.drift * math.sqrt(1 - phi * phi) * self.axis
            )
        self.pos = self.bias + self.wander
        if nz.white > 0:
            n = self.rng.standard_normal(shape) * (nz.white * self.axis)
            if nz.filter_time <= 0:
                self.white = n
            elif not self.started:  # the filter's stationary state at the first fix
                if h > 0:
                    phi = math.exp(-h / nz.filter_time)
                    self.white = n * math.sqrt((1 - phi) / (1 + phi))
                    self.started = True
            else:
                phi = math.exp(-h / nz.filter_time)
                self.white *= phi
                self.white += n * (1 - phi)
            self.pos += self.white
        if nz.velocity > 0:
            self.vel = self.rng.standard_normal(shape) * (nz.velocity * self.axis)
