"""Spare drones: a dark, parked drone takes over the slot of a drone that failed.

With ``Faults.spares``, when a drone fails (any mode but ``drift``, which nobody notices)
before the landing begins, the nearest healthy drone that is dark (parked, see the
choreography's ``drones: K`` and ``parking:``) at every formation keyframe still to come
and not used yet takes over its slot. Its reference blends from its own, r_s, to the
failed drone's, r_f, with weight w(t):

    r = r_s + w (r_f - r_s),  r' = r_s' + w (r_f' - r_s') + w' (r_f - r_s),
    r'' = r_s'' + w (r_f'' - r_s'') + 2 w' (r_f' - r_s') + w'' (r_f - r_s)

w = S((t - t0) / T) (1 - S((t - t_back) / (land - t_back))): in over T = max(2 s,
distance / ``spare_speed``) from the failure t0, and back over the landing (from t_back,
the last formation's end), so the spare lands on its own home slot (the failed drone may
be on its own); S(x) = 10 x^3 - 15 x^4 + 6 x^5 on [0, 1], the quintic smoothstep, so the
reference stays smooth in acceleration. The slot counts as refilled at t0 + T (a spare still on its way is left out of the
formation errors, and its slot counted empty). A failed
drone that was itself a spare leaves no slot to refill. The spare's lights are not
simulated. Vectorised over the swaps (a handful); arrays (N, 3), m, s.
"""

from __future__ import annotations

import numpy as np

from showc.model import FlightPlan


def _smooth(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """S, dS/dx, d2S/dx2 of the quintic smoothstep at x clipped to [0, 1]."""
    x = np.clip(x, 0.0, 1.0)
    x2 = x * x
    s = x2 * x * (10.0 - 15.0 * x + 6.0 * x2)
    ds = 30.0 * x2 * (1.0 - 2.0 * x + x2)
    dds = 60.0 * x * (1.0 - 3.0 * x + 2.0 * x2)
    return s, ds, dds


class Spares:
    """The swaps of one flight: ``spare`` / ``failed`` drone ids (S,), start ``t0`` and
    duration ``T`` (S,) s. ``dark`` (K, N) bool: drone n parked (LEDs off) at keyframe k."""

    def __init__(self, plan: FlightPlan, enabled: bool, speed: float) -> None:
        times = np.asarray(plan.times, dtype=float)
        k = len(times)
        self.times = times
        self.dark = np.all(np.asarray(plan.colors)[:, :, :3] == 0, axis=2)
        self.formation = np.zeros(k, dtype=bool)  # keyframes of formations (not home / land)
        self.formation[1 : k - 1] = True
        self.enabled = enabled and k >= 3
        self.speed = float(speed)
        self.t_back = float(times[-2]) if k >= 3 else float(times[-1])
        self.land = float(times[-1])
        n = self.dark.shape[1]
        self.used = np.zeros(n, dtype=bool)
        self.spare = np.zeros(0, np.int64)
        self.failed = np.zeros(0, np.int64)
        self.t0 = np.zeros(0)
        self.T = np.zeros(0)

    def parked_from(self, t: float) -> np.ndarray:
        """(N,) bool: dark at every formation keyframe at or after t (spare candidates)."""
        ks = self.formation & (self.times >= t - 1e-9)
        if not np.any(ks):
            return np.zeros(self.dark.shape[1], dtype=bool)
        return np.all(self.dark[ks], axis=0)

    def replace(self, t: float, newly: np.ndarray, faulty: np.ndarray, q: np.ndarray, r) -> None:
        """Give each drone in ``newly`` (ids that failed at t) the nearest free spare; ``q``
        (N, 3) true positions, ``r`` (N, 3) the references at t."""
        if not self.enabled or t >= self.t_back or newly.size == 0:
            return
        pool = self.parked_from(t)
        for f in newly.tolist():  # the few drones failing at this step
            free = np.flatnonzero(pool & ~self.used & ~faulty)
            if pool[f] or free.size == 0:
                continue  # a parked drone failed (no slot), or no spare left
            s = int(free[np.argmin(np.square(q[free] - q[f]).sum(axis=1))])
            self.used[s] = True
            dist = float(np.sqrt(np.square(r[f] - r[s]).sum()))
            self.spare = np.append(self.spare, s)
            self.failed = np.append(self.failed, f)
            self.t0 = np.append(self.t0, t)
            self.T = np.append(self.T, max(2.0, dist / self.speed))

    def apply(self, t: float, h: float, r, rv, ra):
        """The references (r, r' at t; r'' over [t, t + h], None: zero) with the spares'
        blended in (new arrays when there are swaps)."""
        if self.spare.size == 0:
            return r, rv, ra
        s, f = self.spare, self.failed
        tm = t + 0.5 * h  # the feed-forward holds over the step: its middle
        lb = max(self.land - self.t_back, 1e-9)
        out = []
        for when in (t, tm):
            a, da, dda = _smooth((when - self.t0) / self.T)
            b, db, ddb = _smooth(np.full(s.size, (when - self.t_back) / lb))
            w = a * (1.0 - b)
            dw = da / self.T * (1.0 - b) - a * db / lb
            ddw = dda / self.T**2 * (1.0 - b) - 2.0 * da / self.T * db / lb - a * ddb / lb**2
            out.append((w[:, None], dw[:, None], ddw[:, None]))
        (w, dw, _), (wm, dwm, ddwm) = out
        dr, dv = r[f] - r[s], rv[f] - rv[s]
        r, rv = r.copy(), rv.copy()
        ra = np.zeros_like(r) if ra is None else ra.copy()
        da_ = ra[f] - ra[s]
        ra[s] += wm * da_ + 2.0 * dwm * dv + ddwm * dr
        r[s] += w * dr
        rv[s] += w * dv + dw * dr
        return r, rv, ra

    def targets(self, k: int, target: np.ndarray) -> np.ndarray:
        """Keyframe k's targets (N, 3) with each refilled slot's target given to its spare."""
        t = float(self.times[k])
        done = (self.t0 + self.T <= t + 1e-9) & (t <= self.t_back + 1e-9)
        if not np.any(done):
            return target
        target = np.array(target, dtype=float)
        target[self.spare[done]] = target[self.failed[done]]
        return target

    def swaps(self) -> tuple[tuple[int, int, float], ...]:
        """(spare, failed drone, time its slot counts as refilled s) per swap."""
        return tuple(
            (int(a), int(b), float(t + d))
            for a, b, t, d in zip(self.spare, self.failed, self.t0, self.T, strict=True)
        )

    def moving(self, k: int) -> np.ndarray:
        """Spare ids still on their way to a slot at keyframe k (neither parked nor there)."""
        t = float(self.times[k])
        return self.spare[(self.t0 <= t + 1e-9) & (t < self.t0 + self.T - 1e-9)]

    def empty(self, k: int, faulty: np.ndarray) -> int:
        """Formation slots at keyframe k whose drone failed and is not replaced (yet)."""
        t = float(self.times[k])
        holes = faulty & ~self.dark[k]
        done = self.failed[self.t0 + self.T <= t + 1e-9]
        holes[done] = False
        return int(np.count_nonzero(holes))
