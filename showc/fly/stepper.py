"""The integrator: Verlet neighbour lists, barrier-aware sub-steps, exact double-integrator
updates.

Integration is exact for a piecewise-constant command (q += v h + u h^2 / 2, v += u h).
Neighbours come from a Verlet list: pairs within ``d + skin`` found with a cKDTree,
rebuilt only when some drone may have moved more than half the skin since the last build
(measured relative to the swarm's common shift, since distances do not change when
everyone translates together, and looking one step ahead), so every pair that can come
nearer than ``d`` during a step is in the list at its start. A step is split into
sub-steps whenever a listed pair could close more than half of its remaining gap to
``rho_min`` within it, so the integrator does not step through the barrier singularity;
pairs that still reach ``rho_min`` and the steps where the sub-step cap bound are recorded
(``crossings``, ``capped``) for the simulator to report. Arrays are (N, 3); units m, s,
m/s, m/s^2. No loop over drones or pairs: only over the (usually one) sub-steps.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable

import numpy as np
from scipy.spatial import cKDTree

from showc.fly.control import PairState, control, pair_state, row_norms2
from showc.fly.gains import Gains, Graph

Reference = Callable[[float, float], tuple[np.ndarray, np.ndarray, np.ndarray | None]]
"""``reference(t, h)`` -> r (N, 3) m and r' (N, 3) m/s at t, r'' (N, 3) m/s^2 over
[t, t + h] (None: no feed-forward)."""


def _half_range(v: np.ndarray) -> float:
    """Norm of the per-component half range of rows v (N, 3): every |v_i - c| <= it for
    c the mid-range, hence |v_i - v_j| <= 2 * it (m/s for velocities)."""
    if v.size == 0:
        return 0.0
    # Column by column: numpy's axis-0 reduction of a narrow (N, 3) array is ~8x slower.
    r2 = 0.0
    for c in range(v.shape[1]):  # three components
        col = v[:, c]
        r2 += (0.5 * (float(col.max()) - float(col.min()))) ** 2
    return math.sqrt(r2)


class Stepper:
    """Mutable integration state for one run: q, v (N, 3) m, m/s and the run's counters.

    ``skin`` (m) Verlet skin, or, when ``skin_steps`` > 0, chosen at each rebuild as
    ``skin_steps`` steps of ``h`` s at the current relative speed within ``skin_range``;
    ``max_substeps`` per step; ``gap_fraction`` of a pair's gap to rho_min one sub-step
    may close.
    """

    def __init__(
        self,
        q: np.ndarray,
        v: np.ndarray,
        graph: Graph,
        gains: Gains,
        skin: float,
        max_substeps: int,
        gap_fraction: float,
        skin_steps: float = 0.0,
        skin_range: tuple[float, float] = (0.5, 3.0),
        h: float = 0.05,
    ) -> None:
        self.q = np.array(q, dtype=float)
        self.v = np.array(v, dtype=float)
        self.n = len(self.q)
        self.graph = graph
        self.gains = gains
        self.skin = skin
        self.max_substeps = max_substeps
        self.gap_fraction = gap_fraction
        self.skin_min, self.skin_max = skin_range
        self.skin_steps = skin_steps
        self.h = h
        self.rebuilds = 0
        self.rebuild_cpu = 0.0
        self.skin_sum = 0.0
        self.pair_count = 0
        self.steps = 0
        self.substeps = 0
        self.active_steps = 0
        self.active_drone_steps = 0
        self.min_distance = math.inf
        self.crossings: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []
        self.capped: list[float] = []  # step start times where the sub-step cap bound
        self._t = 0.0
        self.a_bound = gains.max_acceleration if math.isfinite(gains.max_acceleration) else 0.0
        self.pairs = (np.zeros(0, np.int64), np.zeros(0, np.int64))
        self._rebuild()
        self.ps = self._pairs_now()

    def set_gains(self, gains: Gains) -> None:
        """Switch gains between steps (same d and rho_min: the neighbour list stays valid)."""
        self.gains = gains
        if math.isfinite(gains.max_acceleration):
            self.a_bound = gains.max_acceleration

    def _list_radius(self) -> float | None:
        """Radius (m, before the skin) of the Verlet list; None: no list (avoidance off)."""
        return self.gains.d if self.gains.avoidance else None

    def _rebuild(self) -> None:
        c0 = _time.process_time()
        radius = self._list_radius()
        if self.n < 2 or radius is None:
            pairs = np.zeros((0, 2), dtype=np.int64)
        else:
            if self.skin_steps > 0:  # adaptive: about skin_steps steps at the current speed
                vrel = _half_range(self.v)
                self.skin = min(max(self.skin_steps * vrel * self.h, self.skin_min), self.skin_max)
            tree = cKDTree(self.q, balanced_tree=False, compact_nodes=False)
            pairs = tree.query_pairs(radius + self.skin, output_type="ndarray")
        self.pairs = (np.ascontiguousarray(pairs[:, 0]), np.ascontiguousarray(pairs[:, 1]))
        self.q_build = self.q.copy()
        self.moved_bound = 0.0
        self.rebuilds += 1
        self.skin_sum += self.skin
        self.pair_count += len(pairs)
        self.rebuild_cpu += _time.process_time() - c0

    def _pairs_now(self) -> PairState | None:
        if self.pairs[0].size == 0:
            return None
        ps = pair_state(self.q, self.pairs)
        self.min_distance = min(self.min_distance, float(ps.rho.min()))
        return ps

    def _check_list(self, vrel: float, h: float) -> None:
        """Rebuild the list unless it still holds, at the end of the coming step of h s,
        every pair nearer than d + the pairs' possible closing during that step.

        Distances are translation invariant, so what counts is each drone's displacement
        since the build relative to a common shift c (the mid-range of all displacements):
        |dq_i - dq_j| <= 2 max_i |dq_i - c|. A formation climbing or translating together
        then never triggers a rebuild. The list stays valid while that bound, plus the
        coming step's relative motion (vrel h + a h^2 / 2 per drone), is within half the
        skin; so any pair that can come nearer than d during the step is listed at its
        start, where the sub-step rule sees it. A running bound spares the exact check
        until it could matter."""
        if not self.gains.avoidance or self.n < 2:
            return
        ahead = vrel * h + 0.5 * self.a_bound * h * h
        if self.moved_bound + ahead <= 0.5 * self.skin:
            self.moved_bound += ahead
            return
        dq = self.q - self.q_build
        for c in range(3):  # remove the common shift (mid-range), component by component
            col = dq[:, c]
            col -= 0.5 * (float(col.max()) + float(col.min()))
        moved = math.sqrt(float(np.max(row_norms2(dq))))
        if moved + ahead > 0.5 * self.skin:
            self._rebuild()
            self.ps = self._pairs_now()
            moved = 0.0
        self.moved_bound = moved + ahead

    def _substeps(self, h: float, vrel: float) -> int:
        """Sub-steps so that no listed pair closes more than ``gap_fraction`` of its gap
        to rho_min within one: worst closing = current closing speed + 2 a h (both drones
        accelerating at the bound a toward each other)."""
        ps = self.ps
        if ps is None:
            return 1
        gap = ps.rho - self.gains.rho_min
        grow = 2.0 * self.a_bound * h
        # Cheap screen: no pair closes faster than |v_i - v_j| <= 2 vrel.
        risky = np.flatnonzero(gap * self.gap_fraction < (2.0 * vrel + grow) * h)
        if risky.size == 0:
            return 1
        g = gap[risky]
        if np.any(g <= 0):
            g = np.maximum(g, 1e-9 * self.gains.rho_min)
        i, j = ps.i[risky], ps.j[risky]
        dv = np.take(self.v, i, axis=0) - np.take(self.v, j, axis=0)
        dq = ps.dq[risky]
        closing = -np.einsum("ij,ij->i", dq, dv)
        closing /= np.maximum(ps.rho[risky], 1e-12)
        worst = np.maximum(closing, 0.0) + grow
        need = math.ceil(float(np.max(worst * h / (self.gap_fraction * g))))
        if need > self.max_substeps:
            self.capped.append(self._t)
        return int(min(self.max_substeps, max(1, need)))

    def step(
        self,
        t: float,
        h: float,
        reference: Reference,
    ) -> None:
        """Advance from t by h (s). ``reference(t, h)`` -> r, rv at t and ra over [t, t+h]."""
        self._t = t
        vrel = _half_range(self.v)  # bounds |v_i - c| for a common c: |v_i - v_j| <= 2 vrel
        self._check_list(vrel, h)
        nsub = self._substeps(h, vrel)
        hs = h / nsub
        self.steps += 1
        self.substeps += nsub - 1
        any_active = False
        for m in range(nsub):  # sub-steps of one time step (usually one)
            if m:
                self._check_list(_half_range(self.v), hs)
            r, rv, ra = reference(t, hs)
            u, active = control(self.q, self.v, r, rv, ra, self.graph, self.gains, self.ps)
            if not math.isfinite(self.gains.max_acceleration):
                self.a_bound = math.sqrt(float(np.max(row_norms2(u), initial=0.0)))
            self.q += self.v * hs
            u *= hs
            self.v += u
            u *= 0.5 * hs
            self.q += u
            t += hs
            na = int(np.count_nonzero(active))
            any_active |= na > 0
            self.active_drone_steps += na
            self.ps = self._pairs_now()
            if self.ps is not None:
                hit = self.ps.rho <= self.gains.rho_min
                if np.any(hit):
                    self.crossings.append(
                        (t, self.ps.i[hit].copy(), self.ps.j[hit].copy(), self.ps.rho[hit].copy())
                    )
        self.active_steps += int(any_active)
