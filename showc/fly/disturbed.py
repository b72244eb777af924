"""The integrator in the real world: wind, sensor errors, lossy links, observer, faults.

``DisturbedStepper`` extends ``Stepper`` (same Verlet lists, sub-steps and exact updates of
a piecewise-constant acceleration) with the models of ``showc.fly.disturbances``: each
step draws the gusts, the sensor errors and the broadcasts lost; the controller sees only
measured positions and velocities (its own, and its neighbours' last broadcasts, on the
current switching graph); the observer's estimate is subtracted with priority (the rest of
the command is clipped to the thrust the estimate leaves), the total clipped to the thrust
limit; failed drones' commands are replaced; the wind is added; drones stop at
the ground, and stay there (friction) until their thrust lifts them. After each step it measures the true flight: the nearest pair (all drones and
healthy ones only, a k-d tree query), the pairs nearer than ``near`` per segment, and the
healthy drones' formation errors at keyframes. Arrays (N, 3); m, s, m/s, m/s^2. No loop
over drones or pairs: only over sub-steps.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from showc.fly.control import (
    avoidance_measured,
    clip_norm,
    consensus_masked,
    pair_state,
    pinning_term,
)
from showc.fly.disturbances import FAULT_MODES, Disturbances
from showc.fly.faults import FaultPlan, G
from showc.fly.gains import Gains, Graph
from showc.fly.links import LinkState
from showc.fly.noise import Sensors
from showc.fly.observer import DisturbanceObserver
from showc.fly.stepper import Reference, Stepper, _half_range
from showc.fly.wind import WindField


def _clip_rows(u: np.ndarray, level: np.ndarray) -> np.ndarray:
    """Rows of u (N, 3) scaled down to norms <= level (N,) (negative levels: zero)."""
    n = np.sqrt(np.square(u).sum(axis=1))
    return u * np.clip(level / np.maximum(n, 1e-12), 0.0, 1.0)[:, None]


class DisturbedStepper(Stepper):
    """A ``Stepper`` flying under ``dist``; ``home`` (N, 3) m the landing slots, ``land`` s,
    ``near`` (m) the near-miss distance. Results: ``min_true`` (m, all pairs),
    ``min_healthy``, ``near_pairs`` {segment: set of pair codes i * N + j},
    ``collisions`` {pair code: first time}, ``errors`` {keyframe: max healthy error, m}."""

    def __init__(
        self,
        q: np.ndarray,
        v: np.ndarray,
        graph: Graph,
        gains: Gains,
        *args: float,
        dist: Disturbances,
        home: np.ndarray,
        land: float,
        near: float,
        min_separation: float,
        **kw: float,
    ) -> None:
        if not dist.avoidance:
            from dataclasses import replace

            gains = replace(gains, avoidance=False)
        super().__init__(q, v, graph, gains, *args, **kw)
        n = self.n
        seq = np.random.SeedSequence(int(dist.seed))
        rw, rn, rl, rf = (np.random.default_rng(s) for s in seq.spawn(4))
        self.dist = dist
        self.wind = WindField(dist.wind, n, rw) if dist.wind.active else None
        self.sensors = Sensors(dist.noise, n, rn) if dist.noise.active else None
        self.links = LinkState(dist.links, graph, n, rl)
        self.faults = FaultPlan(dist.faults, n, land, home, rf)
        self.observer = (
            DisturbanceObserver(n, dist.observer.bandwidth) if dist.observer.enabled else None
        )
        lim = dist.actuators.max_acceleration
        self.limit = gains.max_acceleration if lim is None else float(lim)
        self.drops = bool(np.any(self.faults.modes == FAULT_MODES.index("drop")))
        self.near = near
        self.min_sep = min_separation
        self.min_true = math.inf
        self.min_healthy = math.inf
        self.near_pairs: dict[int, set[int]] = {}
        self.collisions: dict[int, float] = {}
        self.healthy_collisions: set[int] = set()
        self.errors: dict[int, float] = {}
        self.segment = 0

    def _bound(self, q: np.ndarray) -> None:
        """Acceleration bound for the Verlet and sub-step rules: thrust + wind (+ a fall)."""
        a = self.limit if math.isfinite(self.limit) else 0.0
        if self.wind is not None:
            w = self.wind.acceleration(q)
            a += math.sqrt(float(np.max(np.square(w).sum(axis=1), initial=0.0)))
        if self.drops:
            a += G
        self.a_bound = a

    def step(self, t: float, h: float, reference: Reference) -> None:
        self._t = t
        fp, links = self.faults, self.links
        fp.update(t, self.q)
        links.switch(t, self.q, fp.failed)
        if self.wind is not None:
            self.wind.advance(h)
        if self.sensors is not None:
            self.sensors.advance(h)
        self._bound(self.q)
        vrel = _half_range(self.v)
        self._check_list(vrel, h)
        nsub = self._substeps(h, vrel)
        hs = h / nsub
        self.steps += 1
        self.substeps += nsub - 1
        links.account(h)
        got = links.draw()
        any_active = False
        for m in range(nsub):  # sub-steps of one time step (usually one)
            if m:
                self._check_list(_half_range(self.v), hs)
            r, rv, ra = reference(t, hs)
            q_m, v_m = self.q.copy(), self.v.copy()
            if self.sensors is not None:
                q_m += self.sensors.pos
                v_m += self.sensors.vel
            if fp.drones.size:
                q_m[fp.drones] += fp.measurement_offset(t)
            q_b, v_b = links.broadcast(q_m, v_m, got)
            e, ev = q_m - r, v_m - rv
            u = consensus_masked(e, ev, q_b - r, v_b - rv, self.graph, self.gains, links.up)
            u += pinning_term(e, ev, self.gains)
            if ra is not None:
                u += ra
            na = 0
            if self.ps is not None and self.gains.avoidance:
                ua, active = avoidance_measured(v_m, self.ps, q_m, q_b, self.gains, fp.failed)
                u += ua
                na = int(np.count_nonzero(active))
            if self.observer is not None:  # rejecting the disturbance comes first
                dh = self.observer.estimate(v_m)
                u = _clip_rows(u, self.limit - np.sqrt(np.square(dh).sum(axis=1)))
                u -= dh
            u = clip_norm(u, self.limit)
            fp.command(t, u, q_m, v_m, self.limit)
            if self.observer is not None:
                self.observer.update(v_m, u, hs)
            if self.wind is not None:
                u += self.wind.acceleration(self.q)
            grounded = (self.q[:, 2] <= 0.0) & (u[:, 2] <= 0.0)  # on the ground, not lifting
            if np.any(grounded):
                u[grounded] = 0.0
                self.v[grounded] = 0.0
            self.q += self.v * hs
            self.q += u * (0.5 * hs * hs)
            self.v += u * hs
            below = self.q[:, 2] < 0.0  # the ground stops every drone
            if np.any(below):
                self.q[below, 2] = 0.0
                self.v[below] = 0.0
            t += hs
            any_active |= na > 0
            self.active_drone_steps += na
            if self.pairs[0].size:
                self.ps = pair_state(self.q, self.pairs)
                self.min_distance = min(self.min_distance, float(self.ps.rho.min()))
                hit = self.ps.rho <= self.gains.rho_min
                if np.any(hit):
                    self.crossings.append(
                        (t, self.ps.i[hit].copy(), self.ps.j[hit].copy(), self.ps.rho[hit].copy())
                    )
        self.active_steps += int(any_active)
        self._measure(t)

    def _measure(self, t: float) -> None:
        """Nearest pairs of the true positions at the end of a step."""
        q, n = self.q, self.n
        if n < 2:
            return
        tree = cKDTree(q)
        d, _ = tree.query(q, k=2)
        self.min_true = min(self.min_true, float(d[:, 1].min()))
        healthy = ~self.faults.faulty
        if not np.any(self.faults.faulty):
            self.min_healthy = self.min_true
        elif np.count_nonzero(healthy) >= 2:
            hq = q[healthy]
            dh, _ = cKDTree(hq).query(hq, k=2)
            self.min_healthy = min(self.min_healthy, float(dh[:, 1].min()))
        if float(d[:, 1].min()) >= self.near:
            return
        pairs = tree.query_pairs(self.near, output_type="ndarray")
        code = pairs[:, 0] * n + pairs[:, 1]
        self.near_pairs.setdefault(self.segment, set()).update(code.tolist())
        rho = np.sqrt(np.square(q[pairs[:, 0]] - q[pairs[:, 1]]).sum(axis=1))
        bad = rho < self.min_sep
        for c in code[bad].tolist():  # the few pairs in contact
            self.collisions.setdefault(c, t)
        both = bad & healthy[pairs[:, 0]] & healthy[pairs[:, 1]]
        self.healthy_collisions.update(code[both].tolist())

    def formation_error(self, k: int, target: np.ndarray) -> None:
        """Record keyframe k's largest healthy-drone distance to its target (N, 3) m."""
        healthy = ~self.faults.faulty
        err = np.sqrt(np.square(self.q - target).sum(axis=1))
        self.errors[k] = float(err[healthy].max()) if np.any(healthy) else 0.0
