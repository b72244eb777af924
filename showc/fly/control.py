"""The switched consensus + collision-avoidance controller (see DEVELOPERS.md).

Drones are double integrators q' = v, v' = u in 3D. With formation errors
``e_i = q_i - r_i(t)`` (``r_i`` the timed reference, or a constant offset ``h_i`` in the
design's setting) the control of drone i is

    u_i = r_i'' + sum_j a_ij [k1 sat(e_j - e_i) + k2 sat(e'_j - e'_i)]      (consensus)
               - g [k1 sat(e_i) + k2 sat(e'_i)]                              (virtual leader)
               + [sum_{j: rho_ij < d} b (q_i - q_j) / (rho_ij (rho_ij - rho_min)^2)
                  + delta (v_iy, -v_ix, 0)]   only while some rho_ij < d     (avoidance)

clipped to the acceleration limit. The graph and the gains come from ``showc.fly.gains``;
every term is vectorised over drones (circulant graphs with rolls, others with sparse
gathers) and over candidate pairs (the avoidance). Arrays are (N, 3); units m, m/s, m/s^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from showc.fly.gains import Gains, Graph

SQRT3 = math.sqrt(3.0)
ONES3 = np.ones(3)


# --------------------------------------------------------------------------- terms
def row_norms(x: np.ndarray) -> np.ndarray:
    """|x_m| for the rows of x (M, 3)."""
    return np.sqrt(row_norms2(x))


def row_norms2(x: np.ndarray) -> np.ndarray:
    """|x_m|^2 for the rows of x (M, 3) (a gemv: faster than strided column sums)."""
    return np.square(x) @ ONES3


def max_abs(x: np.ndarray) -> float:
    """max |x| over all entries (two reductions, no temporary array)."""
    return max(float(x.max()), -float(x.min())) if x.size else 0.0


def sat(x: np.ndarray, level: float) -> np.ndarray:
    """Norm saturation of the rows of x (M, 3): x * min(1, level / |x|)."""
    if math.isinf(level) or x.size == 0:
        return x
    if max_abs(x) * SQRT3 <= level:  # cheap screen: no row can exceed the level
        return x
    n = row_norms(x)
    if float(n.max()) <= level:
        return x
    scale = np.minimum(1.0, level / np.maximum(n, 1e-300))
    return x * scale[:, None]


def consensus_term(e: np.ndarray, ev: np.ndarray, graph: Graph, gains: Gains) -> np.ndarray:
    """sum_j a_ij [k1 sat(e_j - e_i) + k2 sat(ev_j - ev_i)], (N, 3) m/s^2.

    ``e``/``ev`` (N, 3): formation position (m) and velocity (m/s) errors.
    """
    if graph.src.size == 0:
        return np.zeros_like(e)
    if graph.offsets is not None:  # circulant: edge (i - o -> i) is a roll by o
        u: np.ndarray | None = None
        for o in graph.offsets:  # a handful of offsets, vectorised over drones
            dp = np.roll(e, o, axis=0)
            dp -= e
            dp = sat(dp, gains.sat_position)
            dp *= gains.k1
            dv = np.roll(ev, o, axis=0)
            dv -= ev
            dv = sat(dv, gains.sat_velocity)
            dv *= gains.k2
            dp += dv
            if u is None:
                u = dp
            else:
                u += dp
        assert u is not None
        if graph.weight_value != 1.0:
            u *= graph.weight_value
        return u
    dp = np.take(e, graph.src, axis=0) - np.take(e, graph.dst, axis=0)
    dv = np.take(ev, graph.src, axis=0) - np.take(ev, graph.dst, axis=0)
    edge = gains.k1 * sat(dp, gains.sat_position) + gains.k2 * sat(dv, gains.sat_velocity)
    return graph.gather @ edge


def pinning_term(e: np.ndarray, ev: np.ndarray, gains: Gains) -> np.ndarray:
    """-g [k1 sat(e_i) + k2 sat(ev_i)]: the virtual leader's pull, (N, 3) m/s^2."""
    if gains.pinning == 0.0:
        return np.zeros_like(e)
    u = sat(e, gains.sat_position) * (-gains.pinning * gains.k1)
    u -= sat(ev, gains.sat_velocity) * (gains.pinning * gains.k2)
    return u


def lateral(v: np.ndarray) -> np.ndarray:
    """(v_y, -v_x, 0) for v (N, 3): perpendicular, to the right of the horizontal velocity."""
    out = np.zeros_like(v)
    out[:, 0] = v[:, 1]
    out[:, 1] = -v[:, 0]
    return out


@dataclass(frozen=True)
class PairState:
    """Geometry of candidate pairs (i, j), M of them: ``dq`` = q_i - q_j (M, 3), ``rho`` (M,)."""

    i: np.ndarray
    j: np.ndarray
    dq: np.ndarray
    rho: np.ndarray


def pair_state(q: np.ndarray, pairs: np.ndarray | tuple[np.ndarray, np.ndarray]) -> PairState:
    """Distances of the candidate ``pairs`` ((M, 2) int, or contiguous (i, j)) at q (N, 3)."""
    i, j = (pairs[:, 0], pairs[:, 1]) if isinstance(pairs, np.ndarray) else pairs
    dq = np.take(q, i, axis=0)
    dq -= np.take(q, j, axis=0)
    return PairState(i, j, dq, row_norms(dq))


def avoidance_term(
    v: np.ndarray, ps: PairState, gains: Gains, n: int
) -> tuple[np.ndarray, np.ndarray]:
    """Repulsion + lateral term (N, 3) m/s^2 and the switch state ``active`` (N,) bool.

    Pair (i, j) with rho < d pushes i by b (q_i - q_j) / (rho (rho - rho_min)^2) and j by
    the opposite. A pair already at rho <= rho_min (a barrier crossing, which the
    simulator reports) is pushed apart with the force at rho_min + 1 % instead of the
    attraction the formula would give there.
    """
    u = np.zeros((n, 3))
    active = np.zeros(n, dtype=bool)
    if not gains.avoidance or ps.rho.size == 0:
        return u, active
    near = ps.rho < gains.d
    if not np.any(near):
        return u, active
    i, j, dq, rho = ps.i[near], ps.j[near], ps.dq[near], ps.rho[near]
    gap = np.maximum(rho - gains.rho_min, 0.01 * gains.rho_min)
    safe_rho = np.maximum(rho, 1e-9)
    f = (gains.b / (safe_rho * gap * gap))[:, None] * dq
    # Coincident drones: push along x, deterministically by id order.
    coincident = rho < 1e-9
    if np.any(coincident):
        f[coincident] = 0.0
        f[coincident, 0] = gains.b / gap[coincident] ** 2
    for c in range(3):  # three components, vectorised over pairs
        u[:, c] += np.bincount(i, f[:, c], minlength=n) - np.bincount(j, f[:, c], minlength=n)
    active[i] = True
    active[j] = True
    u[active] += gains.delta * lateral(v[active])
    return u, active


def clip_norm(u: np.ndarray, limit: float) -> np.ndarray:
    """Rows of u (N, 3) scaled down to norm <= limit (no-op for inf)."""
    return sat(u, limit)


def control(
    q: np.ndarray,
    v: np.ndarray,
    r: np.ndarray,
    rv: np.ndarray,
    ra: np.ndarray | None,
    graph: Graph,
    gains: Gains,
    ps: PairState | None,
) -> tuple[np.ndarray, np.ndarray]:
    """The switched control law: (u (N, 3) m/s^2, avoidance active (N,) bool).

    q, v (N, 3): positions (m) and velocities (m/s); r, rv, ra (N, 3): reference position,
    velocity and acceleration (``ra`` None for zero feed-forward); ``ps`` candidate pairs.
    """
    e = q - r
    ev = v - rv
    u = consensus_term(e, ev, graph, gains)
    u += pinning_term(e, ev, gains)
    if ra is not None:
        u += ra
    if ps is not None:
        ua, active = avoidance_term(v, ps, gains, len(q))
        u += ua
    else:
        active = np.zeros(len(q), dtype=bool)
    return clip_norm(u, gains.max_acceleration), active


# --------------------------------------------------------------------------- measured world
def consensus_masked(
    e: np.ndarray,
    ev: np.ndarray,
    e_b: np.ndarray,
    ev_b: np.ndarray,
    graph: Graph,
    gains: Gains,
    up: list[np.ndarray],
) -> np.ndarray:
    """The consensus term of a circulant graph whose edges switch: sum over offsets o of
    up_o[i] [k1 sat(e_b[i-o] - e[i]) + k2 sat(ev_b[i-o] - ev[i])], (N, 3) m/s^2.

    ``e``, ``ev`` (N, 3): each drone's own (measured) errors; ``e_b``, ``ev_b``: the errors
    its neighbours broadcast (possibly stale); ``up`` one (N,) bool edge mask per offset.
    """
    u = np.zeros_like(e)
    for k, o in enumerate(graph.offsets or ()):  # a handful of offsets, vectorised
        dp = sat(np.roll(e_b, o, axis=0) - e, gains.sat_position) * gains.k1
        dp += sat(np.roll(ev_b, o, axis=0) - ev, gains.sat_velocity) * gains.k2
        dp *= up[k][:, None]
        u += dp
    if graph.weight_value != 1.0:
        u *= graph.weight_value
    return u


def avoidance_measured(
    v_m: np.ndarray,
    ps: PairState,
    q_m: np.ndarray,
    q_b: np.ndarray,
    gains: Gains,
    deaf: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Avoidance on what each drone knows: (u (N, 3) m/s^2, active (N,) bool).

    For each candidate pair (i, j) (listed from the true positions: who is near), drone i
    is pushed by b dq / (rho (rho - rho_min)^2) with dq = q_m[i] - q_b[j], its own measured
    position minus the neighbour's last broadcast one, while rho = |dq| < d; j likewise
    with its own view. ``deaf`` (N,) bool: drones whose avoidance is off (failed ones).
    """
    n = len(q_m)
    u = np.zeros((n, 3))
    active = np.zeros(n, dtype=bool)
    for a, c in ((ps.i, ps.j), (ps.j, ps.i)):  # each side's own view of the pair
        dq = np.take(q_m, a, axis=0) - np.take(q_b, c, axis=0)
        rho = row_norms(dq)
        near = (rho < gains.d) & ~deaf[a]
        if not np.any(near):
            continue
        a, dq, rho = a[near], dq[near], rho[near]
        gap = np.maximum(rho - gains.rho_min, 0.01 * gains.rho_min)
        f = (gains.b / (np.maximum(rho, 1e-9) * gap * gap))[:, None] * dq
        coincident = rho < 1e-9
        if np.any(coincident):  # push the lower id along +x, the higher along -x
            f[coincident] = 0.0
            f[coincident, 0] = np.where(a[coincident] < c[near][coincident], 1.0, -1.0)
            f[coincident, 0] *= gains.b / gap[coincident] ** 2
        for k in range(3):  # three components, vectorised over pairs
            u[:, k] += np.bincount(a, f[:, k], minlength=n)
        active[a] = True
    u[active] += gains.delta * lateral(v_m[active])
    return u, active
