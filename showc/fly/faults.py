"""Failed drones: who fails, when, how, and what a failed drone then does.

``FaultPlan`` draws ``count`` distinct drones, a time uniform in ``window`` (fractions of
the show) and a mode each (``showc.fly.disturbances.Faults``). From its time on, a failed
drone's command is replaced (vectorised over the failed drones of each mode):

- ``drop``: no thrust, u = (0, 0, -9.81); it stops on the ground (z = 0);
- ``freeze``: holds the point where it failed (a critically damped position loop on its
  measured position, gain ``hold_gain``), deaf to the show;
- ``land``: the same loop to a point descending at ``descent`` m/s to the ground;
- ``home``: the same loop to a point moving straight to its home slot at ``home_speed``;
- ``drift``: its position estimate runs off at ``drift_speed`` m/s in a random horizontal
  direction; it keeps flying the show with that estimate (so it drifts the other way).

Failed drones but drifting ones leave the consensus (their edges go down) and their own
avoidance is off; they still broadcast their measured positions, which healthy drones avoid.
"""

from __future__ import annotations

import math

import numpy as np

from showc.fly.disturbances import FAULT_MODES, Faults

G = 9.81


class FaultPlan:
    """``drones`` (F,), ``times`` (F,) s, ``modes`` (F,) index into FAULT_MODES."""

    def __init__(
        self, faults: Faults, n: int, land: float, home: np.ndarray, rng: np.random.Generator
    ) -> None:
        self.faults = faults
        k = min(int(faults.count), n)
        self.drones = rng.choice(n, size=k, replace=False) if k else np.zeros(0, np.int64)
        lo, hi = faults.window
        self.times = rng.uniform(lo * land, hi * land, size=k)
        names = [m for m in faults.modes if m in FAULT_MODES] or list(FAULT_MODES)
        self.modes = np.array(
            [FAULT_MODES.index(names[i]) for i in rng.integers(len(names), size=k)]
        )
        a = rng.uniform(0, 2 * math.pi, size=k)
        self.drift_dir = np.stack([np.cos(a), np.sin(a), np.zeros(k)], axis=1)
        self.home = home[self.drones] if k else np.zeros((0, 3))
        self.where = np.zeros((k, 3))  # position at failure (the freeze/land/home start)
        self.started = np.zeros(k, dtype=bool)
        self.n = n
        self.failed = np.zeros(n, dtype=bool)  # out of consensus and avoidance
        self.faulty = np.zeros(n, dtype=bool)  # any fault, drift included

    def update(self, t: float, q: np.ndarray) -> None:
        """Start the faults due by t at the true positions q (N, 3)."""
        due = (~self.started) & (self.times <= t + 1e-12)
        if np.any(due):
            self.where[due] = q[self.drones[due]]
            self.started |= due
            self.faulty[self.drones[due]] = True
            out = due & (self.modes != FAULT_MODES.index("drift"))
            self.failed[self.drones[out]] = True

    def measurement_offset(self, t: float) -> np.ndarray:
        """(F, 3) m added to the failed drones' position estimates (drift faults)."""
        run = np.maximum(t - self.times, 0.0) * self.started
        drift = self.modes == FAULT_MODES.index("drift")
        return (run * drift * self.faults.drift_speed)[:, None] * self.drift_dir

    def command(
        self, t: float, u: np.ndarray, q_m: np.ndarray, v_m: np.ndarray, limit: float
    ) -> None:
        """Overwrite the rows of u (N, 3) m/s^2 of drones whose fault replaces the command."""
        act = self.started & (self.modes != FAULT_MODES.index("drift"))
        if not np.any(act):
            return
        f, dt = self.faults, np.maximum(t - self.times, 0.0)
        target = self.where.copy()
        tv = np.zeros_like(target)
        land = self.modes == FAULT_MODES.index("land")
        z = self.where[:, 2] - f.descent * dt
        target[land, 2] = np.maximum(z[land], 0.0)
        tv[land & (z > 0), 2] = -f.descent
        home = self.modes == FAULT_MODES.index("home")
        leg = self.home - self.where
        dist = np.sqrt(np.square(leg).sum(axis=1))
        s = np.minimum(f.home_speed * dt, dist)
        unit = leg / np.maximum(dist, 1e-9)[:, None]
        target[home] = self.where[home] + s[home, None] * unit[home]
        moving = home & (s < dist)
        tv[moving] = f.home_speed * unit[moving]
        kp = f.hold_gain
        idx = self.drones[act]
        cmd = kp * (target[act] - q_m[idx]) + 2.0 * math.sqrt(kp) * (tv[act] - v_m[idx])
        norm = np.sqrt(np.square(cmd).sum(axis=1))
        cmd *= np.minimum(1.0, limit / np.maximum(norm, 1e-12))[:, None]
        drop = (self.modes == FAULT_MODES.index("drop"))[act]
        cmd[drop] = (0.0, 0.0, -G)
        u[idx] = cmd
