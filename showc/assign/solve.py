"""``assign``: validation, the centred frame, the coarse-to-fine driver and its ``Assignment``."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from showc.assign.candidates import c_min
from showc.assign.certificate import certify_centred
from showc.assign.dense import dense_duals, dense_perm
from showc.assign.frame import centre, validate
from showc.assign.lowrank import flat_basis, rank_one
from showc.assign.sparse import sparse_solve
from showc.assign.transport import positions, shared_multiscale, stratified

#: Problems up to this many drones are solved by dense ``linear_sum_assignment``.
DENSE_LIMIT = 1000


@dataclass(frozen=True)
class Assignment:
    """Result of ``assign``.

    ``perm`` (N,) int64: drone i goes to ``goals[perm[i]]``. ``cost`` is the sum of squared
    distances in m^2; ``total_distance``/``max_distance`` in m. ``certified`` is True when the
    dual certificate (``u`` (N,), ``v`` (M,) potentials in m^2, in the caller's coordinates)
    passed the all-pairs check; ``gap`` is the certified bound ``cost - optimum`` in m^2.
    ``method`` names the solver of each level, coarsest first.
    """

    perm: np.ndarray
    cost: float
    total_distance: float
    max_distance: float
    certified: bool
    u: np.ndarray | None = field(default=None, repr=False)
    v: np.ndarray | None = field(default=None, repr=False)
    gap: float = float("nan")
    method: str = "dense"


def _multiscale(
    a: np.ndarray, g: np.ndarray, dense_limit: int, factor: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Solve centred a (N, 3), g (M, 3) by coarse-to-fine: duals of an even 1/factor subsample
    guess the full duals. Returns (perm (N,), u (N,), v (M,) m^2, one log line per level).

    Kantorovich potentials of uniform point clouds do not depend on the number of points, so the
    coarse u, extended to every goal by its c-transform, seeds the candidate graph and the
    potentials of the full problem. The subsample (``stratified``) depends on the points only,
    so results are deterministic.
    """
    n, m = len(a), len(g)
    if n <= dense_limit:
        perm = dense_perm(a, g)
        u, v, rounds = dense_duals(a, g, perm)
        return perm, u, v, [f"dense {n}x{m} ({rounds} dual rounds)"]
    nc = max(1, n // factor)
    mc = min(m, max(nc, int(round(m * nc / n))))
    ia, ig = stratified(a, nc), stratified(g, mc)
    _, uc, _, log = _multiscale(a[ia], g[ig], dense_limit, factor)
    v0, _ = c_min(g, a[ia], uc)  # v_j = min_i (c_ij - u_i) over the coarse starts
    u0, _ = c_min(a, g, v0)
    perm, u, v, rounds = sparse_solve(a, g, u0, v0)
    return perm, u, v, [*log, f"sparse {n}x{m} ({rounds} rounds)"]


def _planar(a: np.ndarray, g: np.ndarray, dense_limit: int) -> tuple:
    """Solve projected a (N, 3), g (N, 3): (perm (N,), v (N,) m^2, log). When many goals (or
    starts) share a position (a volume seen from its side), as a transportation problem on the
    positions (``transport``), the starts' side as goals if they are the shared one."""
    n = len(a)
    if len(positions(g)[0]) < 0.9 * n:
        perm, _, v, log = shared_multiscale(a, g, dense_limit)
        return perm, v, log
    if len(positions(a)[0]) < 0.9 * n:
        perm_t, u_t, _, log = shared_multiscale(g, a, dense_limit)
        perm = np.empty(n, dtype=np.int64)
        perm[perm_t] = np.arange(n)
        return perm, u_t, ["transposed", *log]
    perm, _, v, log = _multiscale(a, g, dense_limit, 2)
    return perm, v, log


def _projected(a: np.ndarray, g: np.ndarray, dense_limit: int, rtol: float) -> tuple:
    """Solve centred a (N, 3), g (M, 3) in the coordinates of the flatter cloud's plane (see
    ``lowrank.flat_basis``): (perm, u, v, log, certificate on the full costs), or Nones."""
    q = flat_basis(a, g)
    if q is None:
        return (None,) * 5
    a2 = np.zeros_like(a)
    g2 = np.zeros_like(g)
    a2[:, : q.shape[1]], g2[:, : q.shape[1]] = a @ q, g @ q
    perm, v2, log = _planar(a2, g2, dense_limit)
    v = v2 + np.einsum("ij,ij->i", g, g) - np.einsum("ij,ij->i", g2, g2)
    d = a - g[perm]
    u = np.einsum("ij,ij->i", d, d) - v[perm]
    cert = certify_centred(a, g, perm, v, rtol)
    return perm, u, v, [f"projected to {q.shape[1]}D", *log], cert


def assign(
    starts: np.ndarray,
    goals: np.ndarray,
    *,
    rtol: float = 1e-9,
    dense_limit: int = DENSE_LIMIT,
) -> Assignment:
    """Match starts (N, 3) to goals (M, 3), M >= N, minimising the sum of squared distances (m).

    Up to ``dense_limit`` drones dense ``linear_sum_assignment``; above, coarse to fine,
    shortest augmenting paths on candidate graphs chosen by dual potentials, grown until the
    duals hold for all pairs (see ``showc.assign``). Either way the returned potentials are
    certified over all N x M pairs (``certified``; ``gap`` <= ``rtol * cost`` plus rounding).
    Deterministic; raises ``InputError`` on malformed input or M < N. Memory: O((N + M) k)
    (and the dense (N, M) matrix up to ``dense_limit``).
    """
    a0, g0 = validate(starts, goals)
    n, m = len(a0), len(g0)
    if n == 0:
        empty = np.zeros(0, dtype=np.int64)
        return Assignment(empty, 0.0, 0.0, 0.0, True, np.zeros(0), np.zeros(m), 0.0)
    a, g, d = centre(a0, g0)
    flat = rank_one(a, g) if n > dense_limit else None
    cert = certify_centred(a, g, flat[0], flat[2], rtol) if flat is not None else None
    if flat is not None and cert is not None and cert.ok:  # e.g. a vertical formation landing
        (perm, u, v), log = flat, [f"rank-one sort {n}x{m}"]
    else:
        perm, u, v, log, cert = (
            _projected(a, g, dense_limit, rtol) if dense_limit < n == m else (None,) * 5
        )
        if cert is None or not cert.ok:
            perm, u, v, log = _multiscale(a, g, dense_limit, 2)
            cert = certify_centred(a, g, perm, v, rtol)
    # Potentials back to the caller's frame: c_orig_ij = c_ij + (2 a_i.d + |d|^2) - 2 g_j.d.
    u_out = u + 2.0 * (a @ d) + float(d @ d)
    v_out = v - 2.0 * (g @ d)
    dist = np.linalg.norm(g0[perm] - a0, axis=1)
    return Assignment(
        perm=perm,
        cost=float(np.sum(dist**2)),
        total_distance=float(dist.sum()),
        max_distance=float(dist.max(initial=0.0)),
        certified=cert.ok,
        u=u_out,
        v=v_out,
        gap=cert.gap,
        method="; ".join(log),
    )
