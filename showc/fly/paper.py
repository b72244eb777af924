"""The design paper's setting, reproduced: leaderless consensus on constant offsets.

``simulate_consensus`` flies a handful of drones with the same stepper as ``simulate``
(Verlet list, sub-steps) but without a plan, a virtual leader or limits: each drone
converges to a constant offset h_i from the swarm's common centre, with or without the
switched avoidance term. ``benchmarks/paper_tables.py`` uses it to reproduce Tables 1 and 2
of the design paper. Arrays are (N, 3) and (S+1, N, 3); units m, s.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass

import numpy as np

from showc.fly.gains import Gains, Graph
from showc.fly.stepper import Stepper


@dataclass(frozen=True)
class ConsensusRun:
    """Result of ``simulate_consensus``: ``times`` (S+1,) s, ``positions`` (S+1, N, 3) m,
    ``min_distance`` (S+1,) m (nearest pair at each time; inf for one drone),
    ``formation_error`` (S+1,) m (mean |(q_i - h_i) - mean_j (q_j - h_j)|), run stats."""

    times: np.ndarray
    positions: np.ndarray
    min_distance: np.ndarray
    formation_error: np.ndarray
    stats: dict[str, float]


def simulate_consensus(
    q0: np.ndarray,
    offsets: np.ndarray,
    graph: Graph,
    gains: Gains,
    *,
    duration: float,
    timestep: float,
    v0: np.ndarray | None = None,
    skin: float = 1.0,
) -> ConsensusRun:
    """The design paper's setting: leaderless consensus on constant offsets h (N, 3) from
    q0 (N, 3) (m), with (``gains.avoidance``) or without the switched avoidance term, for
    ``duration`` s in steps of at most ``timestep`` s. Same stepper as ``simulate`` (Verlet
    list, sub-steps); the reported pairwise distances are computed densely (O(N^2) per
    step), so this is for the design's handful of drones, not for shows."""
    n = len(q0)
    v0 = np.zeros((n, 3)) if v0 is None else v0
    h = np.asarray(offsets, dtype=float)
    zero = np.zeros((n, 3))
    stepper = Stepper(q0, v0, graph, gains, skin, 64, 0.5)
    nsteps = max(1, math.ceil(duration / timestep - 1e-9))
    times = np.arange(nsteps + 1) * (duration / nsteps)
    pos = np.empty((nsteps + 1, n, 3))
    pos[0] = q0
    ref = lambda t, hs: (h, zero, None)  # noqa: E731
    wall = 0.0
    for s in range(nsteps):  # loop over time steps
        w0 = _time.perf_counter()
        stepper.step(float(times[s]), float(times[s + 1] - times[s]), ref)
        wall += _time.perf_counter() - w0
        pos[s + 1] = stepper.q
    md = np.full(nsteps + 1, math.inf)
    if n > 1:
        iu = np.triu_indices(n, 1)
        diff = pos[:, iu[0]] - pos[:, iu[1]]
        md = np.linalg.norm(diff, axis=2).min(axis=1)
    c = pos - h[None]
    err = np.linalg.norm(c - c.mean(axis=1, keepdims=True), axis=2).mean(axis=1)
    stats = {
        "seconds_per_step": wall / nsteps,
        "steps": float(nsteps),
        "substeps": float(stepper.substeps),
        "min_distance": float(md.min()),
    }
    return ConsensusRun(times, pos, md, err, stats)
