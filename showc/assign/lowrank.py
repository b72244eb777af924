"""Rank-one problems solved exactly by sorting: a vertical formation landing on the home grid.

For centred starts a (N, 3) and goals g (N, 3) the cost is ``|a_i|^2 + |g_j|^2 - 2 a_i . g_j``
and only the cross term depends on the matching. When the starts span a subspace ``Sa`` and the
goals a subspace ``Sg`` whose product of projections has rank one (a formation in the vertical
``xz`` plane and the home grid in the ``xy`` plane share only the x axis), the cross term is
``-2 s_i t_j`` with scalars ``s = sigma a.p`` and ``t = g.q``: a one-dimensional problem whose
optimal matchings are the monotone ones (sort both, pair in order). Such problems are the most
degenerate a shortest-path solver meets (every monotone matching is optimal: huge plateaus of
tight edges), and the most common in a show (take-off and landing).

The potentials are the 1D ones: with the pairs in sorted order (s_k, t_k), ``v_l = |g_l|^2 + w_l``
with ``w_1 = 0`` and ``w_l = w_(l-1) - 2 s_(l-1) (t_l - t_(l-1))``; then every reduced cost is
``>= 0`` (the telescoping sums are bounded by the monotone s). Nothing here is trusted: the caller
certifies the result over all N x N pairs, and falls back to the general solver if it fails.
"""

from __future__ import annotations

import numpy as np

#: Singular values below this fraction of the largest are rounding (flat formations).
_FLAT = 1e-10
#: A cross singular value below this is zero (the subspaces share one direction only).
_CROSS = 1e-10


def _span(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal basis (3, r) of the subspace spanned by centred points x (N, 3) and the
    principal axes (3, 3) in order, signs fixed (largest-magnitude component positive)."""
    _, s, vt = np.linalg.svd(x, full_matrices=False)
    big = np.abs(vt)
    sign = np.sign(vt[np.arange(3), np.argmax(big, axis=1)])
    vt = vt * np.where(sign == 0, 1.0, sign)[:, None]
    r = int(np.sum(s > _FLAT * max(float(s[0]), 1e-300)))
    return vt[:r].T, vt.T


def _order(primary: np.ndarray, secondary: np.ndarray) -> np.ndarray:
    """Sort order by ``primary`` (near-equal values, within 1e-9 of its range, as ties) and then
    ``secondary``."""
    q = 1e-9 * max(float(np.abs(primary).max(initial=0.0)), 1e-300)
    return np.lexsort((secondary, np.round(primary / q)))


def rank_one(a: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Optimal perm (N,), potentials u (N,), v (N,) m^2 for centred a (N, 3), g (N, 3) when the
    cross term ``a_i . g_j`` has rank one (``None`` otherwise, or for M != N).

    Ties (equal projections) go in the order of each cloud's second principal axis, so the
    result is deterministic. The caller must certify it.
    """
    n = len(a)
    if n != len(g) or n == 0:
        return None
    pa, axes_a = _span(a)
    pg, axes_g = _span(g)
    if pa.shape[1] == 0 or pg.shape[1] == 0:
        p = q = np.array([1.0, 0.0, 0.0])
        sigma = 0.0
    else:
        uu, sv, vvt = np.linalg.svd(pa.T @ pg)
        if len(sv) > 1 and sv[1] > _CROSS:
            return None
        p, q, sigma = pa @ uu[:, 0], pg @ vvt[0], float(sv[0])
    s = sigma * (a @ p)
    t = g @ q
    oa = _order(s, a @ axes_a[:, 1])
    og = _order(t, g @ axes_g[:, 1])
    perm = np.empty(n, dtype=np.int64)
    perm[oa] = og
    ss, ts = s[oa], t[og]
    w = np.zeros(n)
    w[1:] = np.cumsum(-2.0 * ss[:-1] * np.diff(ts))
    v = np.empty(n)
    v[og] = np.einsum("ij,ij->i", g[og], g[og]) + w
    d = a - g[perm]
    u = np.einsum("ij,ij->i", d, d) - v[perm]
    return perm, u, v


def flat_basis(a: np.ndarray, g: np.ndarray) -> np.ndarray | None:
    """Orthonormal basis Q (3, r), r < 3, of the flatter cloud's span (centred a (N, 3), g (M, 3)),
    or ``None`` when both are fully 3D. With a (or g) in span(Q), ``a . g = (Q^T a) . (Q^T g)``:
    the problem in the r projected coordinates has the same optimal matchings (the costs differ
    by a constant per row and per column). Take-off from the ground grid is such a problem."""
    pa, pg = _span(a)[0], _span(g)[0]
    q = pa if pa.shape[1] <= pg.shape[1] else pg
    return q if q.shape[1] < 3 else None
