"""Lossy links: a switching consensus graph with a dwell time, and stale broadcasts.

The consensus graph (circulant, offsets o: drone i receives from i - o) switches only at
multiples of ``dwell`` s; then edge (i - o -> i) is up with probability 1 - ``loss`` and
only if both drones are within ``range`` m (the switching signal of the design's
switching-topology analysis, which asks for a dwell time); without ``switching`` every
edge stays up. Edges from failed drones are down. Strong connectivity of each graph among
the drones that have not failed is checked with scipy's csgraph and its share of the
flight time reported (with the largest strongly connected component's share). Broadcasts (a drone's measured position and velocity, what its
neighbours' avoidance and consensus see) are lost per sender and step with probability
``loss``; the last one received is then used. Model: ``showc.fly.disturbances.Links``.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from showc.fly.disturbances import Links
from showc.fly.gains import Graph


class LinkState:
    """Edge masks ``up`` (one (N,) bool per offset) and broadcast ``q_b``, ``v_b`` (N, 3)."""

    def __init__(self, links: Links, graph: Graph, n: int, rng: np.random.Generator) -> None:
        self.links = links
        self.graph = graph
        self.n = n
        self.rng = rng
        self.offsets = graph.offsets or ()
        self.up = [np.ones(n, dtype=bool) for _ in self.offsets]
        self.mask = np.ones(n * len(self.offsets))  # the masks as one (K * N,) float array
        self.next_switch = 0.0
        self.switches = 0
        self.connected_time = 0.0
        self.total_time = 0.0
        self.connected = True
        self.largest_share_time = 0.0
        self.largest = 1.0
        self.edge_up_time = 0.0
        self.edge_share = 1.0
        self._failed = np.zeros(n, dtype=bool)
        self.q_b: np.ndarray | None = None
        self.v_b: np.ndarray | None = None

    def switch(self, t: float, q: np.ndarray, failed: np.ndarray) -> None:
        """At a switching instant (t >= next_switch): draw the new graph from true q (N, 3)."""
        if t + 1e-12 < self.next_switch:
            return
        lk = self.links
        fixed = not lk.switching
        self.next_switch = t + lk.dwell
        if fixed and self.switches and not np.any(failed ^ self._failed):
            return  # a fixed graph changes only when a drone fails
        self._failed = failed.copy()
        self.switches += 1
        ids = np.arange(self.n)
        rows, cols = [], []
        for k, o in enumerate(self.offsets):  # a handful of offsets, vectorised over drones
            src = (ids - o) % self.n
            m = np.ones(self.n, dtype=bool)
            if lk.loss > 0 and not fixed:
                m &= self.rng.random(self.n) >= lk.loss
            if math.isfinite(lk.range) and not fixed:
                d2 = np.square(q - q[src]).sum(axis=1)
                m &= d2 <= lk.range**2
            m &= ~failed[src]
            self.up[k] = m
            rows.append(ids[m])
            cols.append(src[m])
        r = np.concatenate(rows) if rows else np.zeros(0, np.int64)
        c = np.concatenate(cols) if cols else np.zeros(0, np.int64)
        alive = np.flatnonzero(~failed)
        adj = sp.csr_matrix((np.ones(r.size), (r, c)), shape=(self.n, self.n))
        adj = adj[alive][:, alive]  # the graph among the drones still flying the show
        ncomp, lab = connected_components(adj, directed=True, connection="strong")
        self.connected = ncomp == 1
        self.largest = float(np.bincount(lab).max()) / max(alive.size, 1) if alive.size else 0.0
        self.edge_share = r.size / max(self.n * len(self.offsets), 1)
        self.mask = np.concatenate(self.up).astype(float) if self.up else np.zeros(0)

    def account(self, h: float) -> None:
        """Add h s of flight under the current graph to the shares."""
        self.total_time += h
        self.connected_time += h * self.connected
        self.largest_share_time += h * self.largest
        self.edge_up_time += h * self.edge_share

    def draw(self) -> np.ndarray | None:
        """This step's received senders (N,) bool (None: no loss)."""
        if self.links.loss <= 0:
            return None
        return self.rng.random(self.n) >= self.links.loss

    def broadcast(
        self, q_m: np.ndarray, v_m: np.ndarray, got: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The broadcasts received: fresh from the senders in ``got`` (all when None), the
        last received from the others."""
        if self.q_b is None or self.v_b is None or got is None:
            self.q_b, self.v_b = q_m.copy(), v_m.copy()
        else:
            np.copyto(self.q_b, q_m, where=got[:, None])
            np.copyto(self.v_b, v_m, where=got[:, None])
        return self.q_b, self.v_b

    def stats(self) -> dict[str, float]:
        tt = max(self.total_time, 1e-12)
        return {
            "strongly_connected_share": self.connected_time / tt,
            "largest_component_share": self.largest_share_time / tt,
            "edges_up_share": self.edge_up_time / tt,
            "graph_switches": float(self.switches),
        }
