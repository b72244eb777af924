"""Exact plane geometry of points and straight segments against a polygon geofence.

Everything is float64 and vectorised: points ``xy`` (M, 2) m, segments ``p -> q`` (M, 2),
polygon edges ``a -> b`` (E, 2) (vertex i to vertex i + 1, closed). Used by
``showc.verify`` for the polygon prism of ``Geofence``: a drone flies the straight segment
between two frames, and a segment between two inside points can still leave a
non-convex polygon, by any amount (a 4 m slot crossed by a 400 m segment).
"""

from __future__ import annotations

import numpy as np


def point_seg_dist(xy: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points xy (M, 2) to every edge a->b (E, 2): (M, E) m."""
    ab = b - a
    L = np.einsum("ei,ei->e", ab, ab)
    w = xy[:, None, :] - a[None]
    t = np.clip(np.einsum("mei,ei->me", w, ab) / np.where(L > 0, L, 1), 0, 1)
    c = w - t[..., None] * ab[None]
    return np.sqrt(np.einsum("mei,mei->me", c, c))


def inside(xy: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Crossing-number point-in-polygon for xy (M, 2), edges a->b (E, 2): (M,) bool."""
    x, y = xy[:, 0:1], xy[:, 1:2]
    ay, by = a[None, :, 1], b[None, :, 1]
    straddle = (ay > y) != (by > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = a[None, :, 0] + (y - ay) * (b[None, :, 0] - a[None, :, 0]) / (by - ay)
    return (np.count_nonzero(straddle & (x < xc), axis=1) % 2) == 1


def excess(xy: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance outside the polygon per point (M,) m, 0 inside or on the boundary."""
    if len(xy) == 0:
        return np.zeros(0)
    d = point_seg_dist(xy, a, b).min(axis=1)
    return np.where(inside(xy, a, b), 0.0, d)


def seg_seg_dist(p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance between every segment p->q (M, 2) and every edge a->b (E, 2): (M, E) m.

    0 where they cross properly; otherwise the least of the four endpoint-to-segment
    distances (exact for two segments that do not cross, touching ones included)."""

    def orient(u: np.ndarray, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        return (v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1]) - (v[..., 1] - u[..., 1]) * (
            w[..., 0] - u[..., 0]
        )

    P_, Q_, A_, B_ = p[:, None], q[:, None], a[None], b[None]
    cross = (orient(P_, Q_, A_) * orient(P_, Q_, B_) < 0) & (
        orient(A_, B_, P_) * orient(A_, B_, Q_) < 0
    )
    d = np.minimum(point_seg_dist(p, a, b), point_seg_dist(q, a, b))
    d = np.minimum(d, point_seg_dist(a, p, q).T)
    d = np.minimum(d, point_seg_dist(b, p, q).T)
    return np.where(cross, 0.0, d)


def segment_excess(
    p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray, *, block: int = 1 << 21
) -> tuple[np.ndarray, np.ndarray]:
    """Exact largest distance outside the polygon along each segment p->q (M, 2).

    Returns ``(excess (M,) m, s (M,))``, ``s`` in [0, 1] the fraction of the segment where
    it is reached (0 for a segment that stays inside). The distance to the boundary along a
    segment is the least of the squared-distance quadratics of the nearby features (the
    edges' lines and vertices), each convex; the least one can change only where two of
    them are equal, so the maximum is at an end of the segment or at a root of a pairwise
    difference: all of these are evaluated exactly (distance to the edges, inside test).
    Only edges that can be nearest somewhere are paired: an edge farther from the segment
    than ``(d(p) + d(q) + |pq|) / 2`` (a bound of the distance to the boundary anywhere on
    it, by the triangle inequality) never is. ``block`` bounds the pairs held at once.
    """
    dp = point_seg_dist(p, a, b).min(axis=1)
    dq = point_seg_dist(q, a, b).min(axis=1)
    f0 = np.where(inside(p, a, b), 0.0, dp)
    f1 = np.where(inside(q, a, b), 0.0, dq)
    best = np.maximum(f0, f1)
    s_best = np.where(f1 > f0, 1.0, 0.0)
    D = q - p
    U = 0.5 * (dp + dq + np.hypot(D[:, 0], D[:, 1]))
    near = seg_seg_dist(p, q, a, b) <= U[:, None] * (1 + 1e-9) + 1e-12
    k = near.sum(axis=1)
    ab = b - a
    ln = np.hypot(ab[:, 0], ab[:, 1])
    n = np.stack([-ab[:, 1], ab[:, 0]], axis=1) / np.where(ln > 0, ln, 1)[:, None]
    for kk in np.unique(k):
        rows = np.flatnonzero(k == kk)
        F = 3 * int(kk)
        if F < 2:
            continue
        iu, ju = np.triu_indices(F, 1)
        step = max(1, block // (len(iu) * max(1, int(kk))))
        for r0 in range(0, len(rows), step):
            m = rows[r0 : r0 + step]
            e = np.argsort(~near[m], axis=1, kind="stable")[:, : int(kk)]  # (m, k) near edges
            pm, Dm = p[m][:, None], D[m][:, None]  # (m, 1, 2)
            # quadratics A s^2 + B s + C of the squared distance to each feature (m, F)
            A_, B_, C_ = [], [], []
            for V in (a[e], b[e]):  # vertices (m, k, 2)
                w = pm - V
                A_.append(np.broadcast_to(np.einsum("mxi,mxi->mx", Dm, Dm), w.shape[:2]))
                B_.append(2 * np.einsum("mxi,mki->mk", Dm, w))
                C_.append(np.einsum("mki,mki->mk", w, w))
            ne = n[e]  # the edges' lines (a zero-length edge has n = 0: its vertices count)
            w = np.einsum("mki,mki->mk", ne, pm - a[e])
            u = np.einsum("mki,mxi->mk", ne, Dm)
            A_.append(u * u)
            B_.append(2 * w * u)
            C_.append(w * w)
            A, B, C = (np.concatenate(x, axis=1) for x in (A_, B_, C_))
            dA, dB, dC = A[:, iu] - A[:, ju], B[:, iu] - B[:, ju], C[:, iu] - C[:, ju]
            disc = np.sqrt(np.maximum(dB * dB - 4 * dA * dC, 0.0))  # extra roots are harmless
            qq = -0.5 * (dB + np.where(dB < 0, -disc, disc))
            with np.errstate(divide="ignore", invalid="ignore"):
                s = np.concatenate([qq / dA, dC / qq], axis=1)  # (m, 2P)
            ok = np.isfinite(s) & (s > 0) & (s < 1)
            mi, ci = np.nonzero(ok)
            if not mi.size:
                continue
            sv = s[mi, ci]
            xy = p[m[mi]] + sv[:, None] * D[m[mi]]
            # distance to the boundary: the near edges of that segment suffice
            ea, eb = a[e[mi]], b[e[mi]]  # (c, k, 2)
            abe = eb - ea
            L2 = np.einsum("cki,cki->ck", abe, abe)
            wv = xy[:, None, :] - ea
            t = np.clip(np.einsum("cki,cki->ck", wv, abe) / np.where(L2 > 0, L2, 1), 0, 1)
            cv = wv - t[..., None] * abe
            g = np.sqrt(np.einsum("cki,cki->ck", cv, cv).min(axis=1))
            rows_c = m[mi]
            up = g > best[rows_c]
            if not up.any():
                continue
            rows_c, g, sv, xy = rows_c[up], g[up], sv[up], xy[up]
            out = ~inside(xy, a, b)
            rows_c, g, sv = rows_c[out], g[out], sv[out]
            o = np.lexsort((-g, rows_c))
            first = o[np.concatenate([[True], rows_c[o][1:] != rows_c[o][:-1]])] if o.size else o
            take = g[first] > best[rows_c[first]]
            best[rows_c[first[take]]] = g[first[take]]
            s_best[rows_c[first[take]]] = sv[first[take]]
    return best, s_best


def work(p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray) -> int:
    """Element operations ``segment_excess`` will spend on these segments (before it runs)."""
    dp = point_seg_dist(p, a, b).min(axis=1)
    dq = point_seg_dist(q, a, b).min(axis=1)
    D = q - p
    U = 0.5 * (dp + dq + np.hypot(D[:, 0], D[:, 1]))
    k = (seg_seg_dist(p, q, a, b) <= U[:, None] * (1 + 1e-9) + 1e-12).sum(axis=1)
    F = 3 * k.astype(np.int64)
    return int((F * (F - 1) * (k + len(a) + 8)).sum()) + 8 * len(p) * len(a)
