"""The switched consensus + collision-avoidance controller (see DEVELOPERS.md).

Drones are double integrators q' = v, v' = u in 3D. With formation errors
``e_i = q_i - r_i(t)`` (``r_i`` the timed reference, or a constant offset ``h_i`` in the
design's setting) the control of drone i is

    u_i = r_i'' + sum_j a_ij [k1 sat(e_j - e_i) + k2 sat(e'_j - e'_i)]      (consensus)
               - g [k1 sat(e_i) + k2 sat(e'_i)]                              (virtual leader)
               + [sum_{j: rho_ij < d} b (q_i - q_j) / (rho_ij (rho_ij - rho_min)^2)
                  + delta (v_iy, -v_ix, 0)]   only while some rho_ij < d     (avoidance)

clipped to the acceleration limit. The communication graph is a directed circulant graph
(a directed ring by default) stored as scipy.sparse matrices, so its Laplacian spectrum is
known in closed form (an FFT of one row) at any N. With pinning gain g on every drone the
matrix of the linearised closed loop is H = L + g I whose eigenvalues are lambda(L) + g, so
``alpha`` (smallest real part) is exactly g; without a leader (the design's setting) it is
the smallest real part of the non-zero Laplacian eigenvalues.

Gains ``auto``: K = [k1 k2] = B^T P with P the stabilising solution of
A^T P + P A - 2 alpha P B B^T P + Q = 0 (scipy.linalg.solve_continuous_are with
R = 1 / (2 alpha)), hence A^T P + P A - 2 alpha P B B^T P = -Q < 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp

SQRT3 = math.sqrt(3.0)
ONES3 = np.ones(3)
A_DI = np.array([[0.0, 1.0], [0.0, 0.0]])
B_DI = np.array([[0.0], [1.0]])


# --------------------------------------------------------------------------- graph
@dataclass(frozen=True)
class Graph:
    """A directed communication graph on N drones.

    Drone ``dst[e]`` receives from ``src[e]`` with weight ``weight[e]`` (E edges).
    ``adjacency`` (N, N) csr: a_ij > 0 when i receives from j. ``laplacian`` = D - A (csr).
    ``gather`` (N, E) csr sums weighted edge terms into their receiving drone.
    ``eigenvalues`` (N,) complex Laplacian spectrum when known in closed form.
    ``offsets`` is set for circulant graphs, whose edge terms are computed with rolls.
    """

    n: int
    src: np.ndarray
    dst: np.ndarray
    weight: np.ndarray
    adjacency: sp.csr_matrix
    laplacian: sp.csr_matrix
    gather: sp.csr_matrix
    eigenvalues: np.ndarray
    offsets: tuple[int, ...] | None = None  # circulant: i receives from i - o (fast path)
    weight_value: float = 1.0  # the common edge weight of a circulant graph

    @property
    def alpha(self) -> float:
        """Smallest real part of the non-zero Laplacian eigenvalues (0 if there are none)."""
        lam = self.eigenvalues
        nz = lam[np.abs(lam) > 1e-9 * max(1.0, float(np.max(np.abs(lam), initial=0.0)))]
        return float(np.min(nz.real)) if nz.size else 0.0


def circulant_graph(n: int, offsets: tuple[int, ...] = (1,), weight: float = 1.0) -> Graph:
    """Directed circulant graph: drone i receives from (i - o) mod n for each offset o.

    ``offsets=(1,)`` is the directed ring (strongly connected for n >= 2). The Laplacian
    is circulant, so its eigenvalues are sum_o w (1 - exp(-2 pi i k o / n)), k = 0..n-1.
    """
    if n < 1:
        raise ValueError("a graph needs at least one drone")
    offs = sorted({int(o) % n for o in offsets} - {0}) if n > 1 else []
    ids = np.arange(n)
    dst = np.concatenate([ids for _ in offs]) if offs else np.zeros(0, np.int64)
    src = np.concatenate([(ids - o) % n for o in offs]) if offs else np.zeros(0, np.int64)
    w = np.full(dst.shape, float(weight))
    adj = sp.csr_matrix((w, (dst, src)), shape=(n, n))
    deg = np.asarray(adj.sum(axis=1)).ravel()
    lap = (sp.diags(deg) - adj).tocsr()
    gather = sp.csr_matrix((w, (dst, np.arange(dst.size))), shape=(n, max(dst.size, 0)))
    k = np.arange(n)
    lam = np.zeros(n, dtype=complex)
    for o in offs:  # a handful of offsets, vectorised over the n eigenvalues
        lam += weight * (1.0 - np.exp(-2j * np.pi * k * o / n))
    return Graph(
        n,
        src.astype(np.int64),
        dst.astype(np.int64),
        w,
        adj,
        lap,
        gather,
        lam,
        tuple(offs),
        float(weight),
    )


def directed_ring(n: int, weight: float = 1.0) -> Graph:
    """Drone i receives from drone i - 1 (mod n): alpha = w (1 - cos(2 pi / n))."""
    return circulant_graph(n, (1,), weight)


# --------------------------------------------------------------------------- gains
def design_gains(alpha: float, Q: np.ndarray | None = None) -> tuple[float, float, np.ndarray]:
    """k1, k2 and P (2, 2) from A^T P + P A - 2 alpha P B B^T P + Q = 0 (Q = I by default)."""
    if not alpha > 0.0:
        raise ValueError(f"alpha must be positive, got {alpha}")
    Q = np.eye(2) if Q is None else np.asarray(Q, dtype=float)
    P = scipy.linalg.solve_continuous_are(A_DI, B_DI, Q, np.array([[1.0 / (2.0 * alpha)]]))
    P = 0.5 * (P + P.T)
    K = (B_DI.T @ P).ravel()
    return float(K[0]), float(K[1]), P


def riccati_residual(P: np.ndarray, alpha: float) -> np.ndarray:
    """A^T P + P A - 2 alpha P B B^T P (2, 2); negative definite for a valid design."""
    return A_DI.T @ P + P @ A_DI - 2.0 * alpha * P @ B_DI @ B_DI.T @ P


def closed_loop_margin(k1: float, k2: float, eigenvalues: np.ndarray) -> float:
    """Largest real part of the roots of s^2 + lambda k2 s + lambda k1 over ``eigenvalues``.

    These are the poles of the linearised error dynamics, one pair per eigenvalue of the
    coupling matrix (L + g I with a leader). Negative means asymptotically stable.
    """
    lam = np.asarray(eigenvalues, dtype=complex)
    p = lam * k2
    q = lam * k1
    disc = np.sqrt(p * p - 4.0 * q)
    r1 = (-p + disc) / 2.0
    r2 = (-p - disc) / 2.0
    return float(max(np.max(r1.real, initial=-np.inf), np.max(r2.real, initial=-np.inf)))


@dataclass(frozen=True)
class Gains:
    """Resolved controller settings (SI units).

    ``pinning`` is the virtual-leader gain g (0 for the design's leaderless consensus).
    ``sat_position`` (m) / ``sat_velocity`` (m/s) are the norm saturation levels of the
    consensus and pinning error terms (inf: none). ``max_acceleration`` (m/s^2) clips the
    total command (inf: none). Avoidance acts on pairs with rho_min < ... rho < d.
    """

    k1: float = 0.85
    k2: float = 2.56
    b: float = 10.0
    rho_min: float = 1.0
    d: float = 3.0
    delta: float = 1.0
    pinning: float = 0.0
    sat_position: float = math.inf
    sat_velocity: float = math.inf
    max_acceleration: float = math.inf
    avoidance: bool = True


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
