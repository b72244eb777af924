"""Staggered transitions: departure order, per-drone windows, and nominal paths that keep
``min_separation``.

Drone i flies its straight line x_i -> g_i in its own window [depart_i, arrive_i] with the
transition's velocity profile (``showc.model.plan.ease``); ``phase_i`` in [0, 1] from the
``order`` sets depart_i = t0 + phase_i * depart spread and arrive_i = t1 - (1 - phase_i) *
arrive spread. Lines of an optimal matching flown in lockstep keep their distance (the
pairwise 2-opt property); staggered, they need not. The planner therefore checks the
nominal paths pairwise in continuous time (:func:`conflicts`: the window cut into
``SAMPLES`` intervals, each pair's closest approach on the chord exactly, minus the
chord's deviation from the true path) and repairs by grouping: the two drones of a pair
that come nearer than ``min_separation`` are given the same (the earlier) phase, so they
fly in lockstep with each other and the pairwise property holds for them again. Phases
only merge, so this ends; in the worst case every drone shares one phase (lockstep).
Pairs that conflict even in lockstep (crowded targets) are returned for a finding.
Vectorised over drones and pairs; the loops run over time intervals and repair rounds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from showc.model import TransitionSpec
from showc.model.plan import Stagger, ease, ease_peaks

SAMPLES = 128  # time intervals of a transition window in the nominal check
MAX_ROUNDS = 64  # repair rounds before falling back to lockstep


@dataclass(frozen=True)
class Conflicts:
    """Pairs (i, j) (M,) whose nominal paths come nearer than the need: ``dist`` (M,) m
    (the chord's distance less both chord errors, a lower bound) at ``time`` (M,) s."""

    i: np.ndarray
    j: np.ndarray
    dist: np.ndarray
    time: np.ndarray

    def __len__(self) -> int:
        return int(self.i.size)


@dataclass(frozen=True)
class StaggerPlan:
    stagger: Stagger
    regrouped: int  # drones whose phase the repair changed
    unresolved: Conflicts  # pairs that conflict even in lockstep
    min_distance: float  # m, lower bound of the nominal paths' closest approach


def phases(spec: TransitionSpec, x: np.ndarray, g: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """phase_i in [0, 1] (N,) from the order: ``distance`` (travel, shortest first),
    ``height`` (goal height, top first), ``axis`` (start along ``axis``), ``wave`` (start's
    distance from ``origin``, default the formation's centre); ``reverse`` flips it."""
    if spec.order == "distance":
        v = np.linalg.norm(g - x, axis=1)
    elif spec.order == "height":
        v = -g[:, 2]
    elif spec.order == "axis":
        a = np.asarray(spec.axis, dtype=float)
        v = x @ (a / np.linalg.norm(a))
    else:
        o = np.asarray(spec.origin if spec.origin is not None else centre, dtype=float)
        v = np.linalg.norm(x - o, axis=1)
    if spec.reverse:
        v = -v
    span = float(v.max() - v.min()) if v.size else 0.0
    return (v - v.min()) / span if span > 1e-9 else np.zeros(len(v))


def windows(
    phase: np.ndarray, t0: float, t1: float, spec: TransitionSpec
) -> tuple[np.ndarray, np.ndarray]:
    """(depart, arrive) (N,) s from the phases."""
    return t0 + phase * spec.depart, t1 - (1.0 - phase) * spec.arrive


def conflicts(
    x: np.ndarray, g: np.ndarray, st: Stagger, t0: float, t1: float, need: float
) -> tuple[Conflicts, float]:
    """Pairs whose nominal paths come nearer than ``need`` m within [t0, t1], and a lower
    bound of the nominal closest approach over all pairs (m; inf when none is near)."""
    D = g - x
    T = np.maximum(st.arrive - st.depart, 1e-12)
    dt = (t1 - t0) / SAMPLES
    _, acc = ease_peaks(st.profile)
    err = np.linalg.norm(D, axis=1) * acc * (dt / T) ** 2 / 8.0  # chord deviation bound (N,)
    emax = float(err.max(initial=0.0))
    ts = np.linspace(t0, t1, SAMPLES + 1)
    prev = x + D * ease(st.profile, (ts[0] - st.depart) / T)[0][:, None]
    best: dict[tuple[int, int], tuple[float, float]] = {}
    lo = np.inf
    for m in range(SAMPLES):  # loop over time intervals, not drones
        nxt = x + D * ease(st.profile, (ts[m + 1] - st.depart) / T)[0][:, None]
        step = np.linalg.norm(nxt - prev, axis=1)
        moving = step > 0
        if moving.any():
            mid = 0.5 * (prev + nxt)
            radius = need + float(step.max()) + 2.0 * emax
            pairs = cKDTree(mid).query_pairs(radius, output_type="ndarray")
            if pairs.size:
                i, j = pairs[:, 0], pairs[:, 1]
                keep = moving[i] | moving[j]  # two waiting drones keep their distance
                i, j = i[keep], j[keep]
                r0 = prev[i] - prev[j]
                dr = (nxt[i] - nxt[j]) - r0
                a = np.einsum("ij,ij->i", dr, dr)
                b = np.einsum("ij,ij->i", r0, dr)
                s = np.clip(np.where(a > 0, -b / np.where(a > 0, a, 1.0), 0.0), 0.0, 1.0)
                c = r0 + s[:, None] * dr
                d = np.sqrt(np.einsum("ij,ij->i", c, c)) - err[i] - err[j]
                if d.size:
                    lo = min(lo, float(d.min()))
                bad = np.flatnonzero(d < need)
                for q in bad:  # conflicting pairs only (few)
                    key = (int(i[q]), int(j[q]))
                    if key not in best or d[q] < best[key][0]:
                        best[key] = (float(d[q]), float(ts[m] + s[q] * dt))
        prev = nxt
    if not best:
        e = np.zeros(0, dtype=np.int64)
        return Conflicts(e, e, np.zeros(0), np.zeros(0)), lo
    keys = np.asarray(list(best), dtype=np.int64)
    vals = np.asarray(list(best.values()))
    return Conflicts(keys[:, 0], keys[:, 1], vals[:, 0], vals[:, 1]), lo


def plan_stagger(
    k: int,
    x: np.ndarray,
    g: np.ndarray,
    t0: float,
    t1: float,
    spec: TransitionSpec,
    need: float,
    centre: np.ndarray,
) -> StaggerPlan:
    """The Stagger of segment ``k`` (lines x (N, 3) -> g (N, 3) in [t0, t1] s) whose nominal
    paths keep ``need`` m wherever lockstep does, repaired by grouping (module doc)."""
    phase = phases(spec, x, g, centre) if spec.style == "staggered" else np.zeros(len(x))
    start = phase.copy()
    unresolved = None
    lo = np.inf
    for _ in range(MAX_ROUNDS):  # repair rounds: phases only merge
        st = Stagger(k, *windows(phase, t0, t1, spec), spec.profile)
        found, lo = conflicts(x, g, st, t0, t1, need)
        fixable = phase[found.i] != phase[found.j]
        if not fixable.any():
            unresolved = found
            break
        n = len(x)
        graph = coo_matrix(
            (np.ones(int(fixable.sum())), (found.i[fixable], found.j[fixable])), shape=(n, n)
        )
        _, label = connected_components(graph, directed=False)
        low = np.full(n, np.inf)
        np.minimum.at(low, label, phase)
        phase = low[label]
    else:  # did not settle: lockstep, where the matching's guarantee holds
        phase = np.zeros(len(x))
        st = Stagger(k, *windows(phase, t0, t1, spec), spec.profile)
        unresolved, lo = conflicts(x, g, st, t0, t1, need)
    assert unresolved is not None
    return StaggerPlan(st, int(np.count_nonzero(phase != start)), unresolved, lo)
