"""The integrator in the real world: wind, sensor errors, lossy links, observer, faults.

``DisturbedStepper`` extends ``Stepper`` (same Verlet lists, sub-steps and exact updates of
a piecewise-constant acceleration) with the models of ``showc.fly.disturbances``: each
step draws the gusts, the sensor errors and the broadcasts lost; the controller sees only
measured positions and velocities (its own, and its neighbours' last broadcasts, on the
current switching graph); the observer's estimate is subtracted with priority (the rest of
the command is clipped to the thrust the estimate leaves), the total clipped to the thrust
limit; failed drones' commands are replaced; the wind is added; drones stop at
the ground, and stay there (friction) until their thrust lifts them. The controller runs
once per control step (``Disturbances.max_substeps`` 1: a sampled controller holding its
command over the step, integrated exactly) unless more sub-steps are allowed.

The consensus graph is the circulant graph of ``Links.offsets`` (not the perfect world's
ring). The Verlet list is kept on the true positions whether or not avoidance is on, with
radius max(d, near) + skin, so every pair nearer than max(d, near) is listed; each step
measures from it the true flight: the nearest pair over the step (all drones, and healthy
ones only; a listed pair's distance along the straight chord between its step-start and
step-end offsets, so a fast crossing between two samples is not missed), the pairs nearer
than ``near`` per segment, the pairs nearer than ``min_separation``; and the healthy
drones' formation errors at keyframes. A reported distance is exact when it is below
max(d, near) (a listed pair), else an upper bound from the listed pairs. Arrays (N, 3); m,
s, m/s, m/s^2. No loop over drones or pairs: only over sub-steps.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from showc.fly.control import (
    ONES3,
    avoidance_measured,
    clip_norm,
    pair_state,
    pinning_term,
)
from showc.fly.disturbances import FAULT_MODES, Disturbances
from showc.fly.faults import FaultPlan, G
from showc.fly.gains import Gains, Graph, circulant_graph
from showc.fly.links import LinkState
from showc.fly.noise import Sensors
from showc.fly.observer import DisturbanceObserver
from showc.fly.spares import Spares
from showc.fly.stepper import Reference, Stepper, _half_range
from showc.fly.wind import WindField
from showc.model import FlightPlan


def _sat_rows(x: np.ndarray, level: float) -> np.ndarray:
    """Rows of x (M, 3) norm-saturated at ``level`` (in place; inf: unchanged)."""
    if math.isfinite(level):
        n2 = np.square(x) @ ONES3
        big = n2 > level * level
        if np.any(big):
            x[big] *= (level / np.sqrt(n2[big]))[:, None]
    return x


class Consensus:
    """The consensus term on a switching circulant graph, all offsets at once.

    ``src`` (K, N) the senders of the K offsets (i - o mod N). ``term(e, ev, e_b, ev_b, up)``
    = sum_o up_o[i] w [k1 sat(e_b[i - o] - e[i]) + k2 sat(ev_b[i - o] - ev[i])] (N, 3)
    m/s^2, the same sum as ``control.consensus_masked`` with one gather for all offsets.
    """

    def __init__(self, graph: Graph) -> None:
        n = graph.n
        ids = np.arange(n)
        self.k = len(graph.offsets or ())
        self.src = np.concatenate([(ids - o) % n for o in graph.offsets or ()])
        self.weight = graph.weight_value
        self.n = n

    def term(
        self,
        e: np.ndarray,
        ev: np.ndarray,
        e_b: np.ndarray,
        ev_b: np.ndarray,
        gains: Gains,
        up: np.ndarray,
    ) -> np.ndarray:
        """``up`` (K * N,) float edge masks, offset-major."""
        n, k = self.n, self.k
        if k == 0:
            return np.zeros_like(e)
        dp = np.take(e_b, self.src, axis=0).reshape(k, n, 3)
        dp -= e
        dv = np.take(ev_b, self.src, axis=0).reshape(k, n, 3)
        dv -= ev
        dp = _sat_rows(dp.reshape(k * n, 3), gains.sat_position)
        dv = _sat_rows(dv.reshape(k * n, 3), gains.sat_velocity)
        dp *= gains.k1
        dp += dv * gains.k2
        dp *= (up * self.weight)[:, None]
        return dp.reshape(k, n, 3).sum(axis=0)


def _clip_rows(u: np.ndarray, level: np.ndarray) -> np.ndarray:
    """Rows of u (N, 3) scaled down to norms <= level (N,) (negative levels: zero)."""
    n = np.sqrt(np.square(u).sum(axis=1))
    return u * np.clip(level / np.maximum(n, 1e-12), 0.0, 1.0)[:, None]


class DisturbedStepper(Stepper):
    """A ``Stepper`` flying under ``dist``; ``home`` (N, 3) m the landing slots, ``land`` s,
    ``near`` (m) the near-miss distance. Results: ``min_true`` (m, all pairs),
    ``min_healthy``, ``near_pairs`` {segment: pair codes i * N + j (int64 arrays)},
    ``collision_codes`` / ``healthy_codes`` (arrays of pair codes), ``first_collision`` (s),
    ``errors`` {keyframe: max healthy error, m}."""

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
        plan: FlightPlan | None = None,
        **kw: float,
    ) -> None:
        n = len(q)
        offs = tuple(dist.links.offsets) or (1,)
        graph = circulant_graph(max(n, 1), offs, graph.weight_value / len(offs))
        self.near = near
        self.list_radius = max(gains.d, near)
        super().__init__(q, v, graph, gains, *args, **kw)
        self.max_substeps = max(1, int(dist.max_substeps))
        seq = np.random.SeedSequence(int(dist.seed))
        rw, rn, rl, rf = (np.random.default_rng(s) for s in seq.spawn(4))
        self.dist = dist
        self.avoid = bool(dist.avoidance)
        self.wind = WindField(dist.wind, n, rw) if dist.wind.active else None
        self.sensors = Sensors(dist.noise, n, rn) if dist.noise.active else None
        self.links = LinkState(dist.links, self.graph, n, rl)
        self.consensus = Consensus(self.graph)
        self.faults = FaultPlan(dist.faults, n, land, home, rf)
        self.observer = (
            DisturbanceObserver(n, dist.observer.bandwidth) if dist.observer.enabled else None
        )
        lim = dist.actuators.max_acceleration
        self.limit = gains.max_acceleration if lim is None else float(lim)
        self.drops = bool(np.any(self.faults.modes == FAULT_MODES.index("drop")))
        self.min_sep = min_separation
        self.min_true = math.inf
        self.min_healthy = math.inf
        self.near_pairs: dict[int, list[np.ndarray]] = {}
        self.collision_codes: list[np.ndarray] = []
        self.healthy_codes: list[np.ndarray] = []
        self.first_collision: float | None = None
        self.errors: dict[int, float] = {}
        self.empty_slots: dict[int, int] = {}
        self.segment = 0
        f = dist.faults
        self.spares = Spares(plan, f.spares, f.spare_speed) if plan is not None else None
        self._was_failed = np.zeros(n, dtype=bool)

    def _list_radius(self) -> float:
        """The Verlet list on the true positions, radius max(d, near) (+ skin), kept for the
        measurements even when avoidance is off."""
        return self.list_radius

    def _check_list(self, vrel: float, h: float) -> None:
        avoidance = self.gains.avoidance
        if not avoidance:  # the list is the measurement's too
            self.gains = replace(self.gains, avoidance=True)
        super()._check_list(vrel, h)
        if not avoidance:
            self.gains = replace(self.gains, avoidance=False)

    def _substeps(self, h: float, vrel: float) -> int:
        return 1 if self.max_substeps <= 1 else super()._substeps(h, vrel)

    def _bound(self, wind: np.ndarray | None) -> None:
        """Acceleration bound for the Verlet and sub-step rules: thrust + wind (+ a fall)."""
        a = self.limit if math.isfinite(self.limit) else 0.0
        if wind is not None:
            a += math.sqrt(float(np.max(np.square(wind).sum(axis=1), initial=0.0)))
        if self.drops:
            a += G
        self.a_bound = a

    def step(self, t: float, h: float, reference: Reference) -> None:
        self._t = t
        fp, links = self.faults, self.links
        fp.update(t, self.q)
        sp = self.spares
        if sp is not None and sp.enabled and fp.drones.size:
            newly = np.flatnonzero(fp.failed & ~self._was_failed)
            if newly.size:
                sp.replace(t, newly, fp.faulty, self.q, reference(t, h)[0])
                self._was_failed = fp.failed.copy()
        links.switch(t, self.q, fp.failed)
        if self.wind is not None:
            self.wind.advance(h)
        if self.sensors is not None:
            self.sensors.advance(h)
        w0 = self.wind.acceleration(self.q) if self.wind is not None else None
        self._bound(w0)
        vrel = _half_range(self.v)
        self._check_list(vrel, h)
        nsub = self._substeps(h, vrel)
        hs = h / nsub
        self.steps += 1
        self.substeps += nsub - 1
        links.account(h)
        got = links.draw()
        any_active = False
        avoid = self.avoid and self.gains.avoidance
        for m in range(nsub):  # sub-steps of one time step (usually one)
            if m:
                self._check_list(_half_range(self.v), hs)
            r, rv, ra = reference(t, hs)
            if sp is not None:
                r, rv, ra = sp.apply(t, hs, r, rv, ra)
            q_m, v_m = self.q.copy(), self.v.copy()
            if self.sensors is not None:
                q_m += self.sensors.pos
                v_m += self.sensors.vel
            if fp.drones.size:
                q_m[fp.drones] += fp.measurement_offset(t)
            q_b, v_b = links.broadcast(q_m, v_m, got)
            e, ev = q_m - r, v_m - rv
            u = self.consensus.term(e, ev, q_b - r, v_b - rv, self.gains, links.mask)
            u += pinning_term(e, ev, self.gains)
            if ra is not None:
                u += ra
            na = 0
            if self.ps is not None and avoid:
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
                u += w0 if m == 0 else self.wind.acceleration(self.q)
            grounded = (self.q[:, 2] <= 0.0) & (u[:, 2] <= 0.0)  # on the ground, not lifting
            if np.any(grounded):
                u[grounded] = 0.0
                self.v[grounded] = 0.0
                if self.observer is not None:
                    self.observer.ground(grounded, v_m)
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
                dq0 = self.ps.dq if self.ps is not None else None
                self.ps = pair_state(self.q, self.pairs)
                self._measure(t, dq0)
        self.active_steps += int(any_active)

    def _measure(self, t: float, dq0: np.ndarray | None) -> None:
        """The listed pairs over the sub-step just flown: ``dq0`` (M, 3) their offsets at
        its start (None: end only), ``self.ps`` at its end. The distance of a pair over the
        sub-step is taken along the straight chord from dq0 to dq1 (its minimum in closed
        form), so a fast crossing between two samples is not missed."""
        ps = self.ps
        assert ps is not None
        rho = ps.rho
        if dq0 is not None and dq0.shape == ps.dq.shape:
            dd = ps.dq - dq0
            dd2 = np.square(dd) @ ONES3
            s = np.clip(-np.einsum("ij,ij->i", dq0, dd) / np.maximum(dd2, 1e-300), 0.0, 1.0)
            closest = dq0 + s[:, None] * dd
            rho = np.minimum(rho, np.sqrt(np.square(closest) @ ONES3))
        lo = float(rho.min())
        self.min_true = min(self.min_true, lo)
        self.min_distance = self.min_true
        faulty = self.faults.faulty
        any_faulty = bool(np.any(faulty))
        if not any_faulty:
            self.min_healthy = self.min_true
        elif lo < self.min_healthy:
            ok = ~(faulty[ps.i] | faulty[ps.j])
            if np.any(ok):
                self.min_healthy = min(self.min_healthy, float(rho[ok].min()))
        if lo >= self.near:
            return
        close = np.flatnonzero(rho < self.near)
        i, j = ps.i[close], ps.j[close]
        code = i * self.n + j
        seg = self.near_pairs.setdefault(self.segment, [])
        seg.append(code)
        if len(seg) > 256:  # bound the memory: keep the distinct codes only
            seg[:] = [np.unique(np.concatenate(seg))]
        bad = rho[close] < self.min_sep
        if np.any(bad):
            self.collision_codes.append(code[bad])
            if self.first_collision is None:
                self.first_collision = t
            both = bad & ~(faulty[i] | faulty[j]) if any_faulty else bad
            if np.any(both):
                self.healthy_codes.append(code[both])

    def formation_error(self, k: int, target: np.ndarray) -> None:
        """Record keyframe k's largest healthy-drone distance to its target (N, 3) m (a
        spare's: to the slot it refilled) and the slots left empty by failed drones."""
        healthy = ~self.faults.faulty
        if self.spares is not None:
            target = self.spares.targets(k, target)
            healthy[self.spares.moving(k)] = False
            if np.any(self.faults.faulty) and self.spares.formation[k]:
                self.empty_slots[k] = self.spares.empty(k, self.faults.faulty)
        err = np.sqrt(np.square(self.q - target).sum(axis=1))
        self.errors[k] = float(err[healthy].max()) if np.any(healthy) else 0.0


def distinct(codes: list[np.ndarray]) -> int:
    """The number of distinct pair codes in a list of code arrays."""
    return int(np.unique(np.concatenate(codes)).size) if codes else 0
