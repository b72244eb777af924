"""Broad phase of ``min_separation``: epochs of frames over which one candidate pair list
(a ``cKDTree`` query) is provably valid, and the candidate lists.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def _epoch(
    P: np.ndarray, a: int, horizon: float, skin: float, max_epoch: int, chunk: int
) -> tuple[int, np.ndarray, float]:
    """Extent of the epoch that starts at frame a and the bounds that make it sound.

    The fleet's common motion from frame a is modelled as a similarity (uniform scale x
    rotation ``M(t)`` plus offset ``m(t)``: formations that move, turn, grow or shrink), fitted
    per frame and linearly interpolated between frames like the trajectory itself. With
    ``y_i = x_i(a) - c`` and residual ``u_i(t) = x_i(t) - M(t) y_i - m(t)`` (linear on each
    interval, so bounded by its values at the frames),

        |x_i(t) - x_j(t)| >= sigma |x_i(a) - x_j(a)| - D_i - D_j   for all t in [t_a, t_b],

    where ``sigma`` bounds the smallest singular value of M(t) (Weyl: on an interval it is at
    least min over the ends minus half of |M_k+1 - M_k|_F) and ``D`` bounds |u|. Frames are
    added while (horizon + 2 max D) / sigma <= horizon + skin. If even the first interval
    fails, it is taken alone with the pure-translation model (M = I, sigma = 1).

    Returns ``(b, D (N,) float64 m, sigma)``.
    """
    T, N = P.shape[:2]
    work = np.float32 if P.dtype == np.float32 else np.float64
    eps = float(np.finfo(work).eps)
    Xa = P[a].astype(np.float64)
    c = Xa.mean(axis=0)
    Y = (Xa - c).astype(work)
    Y64 = Y.astype(np.float64)
    var = float(np.einsum("ni,ni->", Y64, Y64)) / N
    ymax = float(np.abs(Y64).max(initial=0.0))
    limit = horizon + skin
    D2 = np.zeros(N, dtype=work)
    w_mean = np.full(N, 1.0 / N, dtype=work)
    sigma, pad = 1.0, 0.0
    M_prev, sv_prev = np.eye(3), 1.0
    b, step = a, 2
    while b < T - 1 and b - a < max_epoch:
        n = min(step, T - 1 - b, max_epoch - (b - a))
        X = P[b + 1 : b + 1 + n]
        # (n, 3): the offset m(t), the fleet's mean (any common vector is sound)
        mX = np.matmul(w_mean, X).astype(np.float64)
        if var > 0:
            cov = np.matmul(X.transpose(0, 2, 1), Y).astype(np.float64) / N
            Uu, S, Vt = np.linalg.svd(cov)
            dg = np.ones((n, 3))
            dg[:, 2] = np.where(np.linalg.det(Uu @ Vt) < 0, -1.0, 1.0)
            scale = np.maximum((S * dg).sum(axis=1) / var, 0.0)
            M = (scale[:, None, None] * (Uu @ (dg[:, :, None] * Vt))).astype(work)
        else:
            scale = np.ones(n)
            M = np.broadcast_to(np.eye(3, dtype=work), (n, 3, 3))
        M64 = M.astype(np.float64)  # exactly the matrices used for the residuals
        Ur = X - np.matmul(Y, M.transpose(0, 2, 1))
        Ur -= mX.astype(work)[:, None, :]
        u2 = np.einsum("fni,fni->fn", Ur, Ur)
        # |X| <= |M y| + |m| + |u|: a bound of the magnitudes without another pass over X
        xmag = float(scale.max()) * ymax * 1.8 + float(np.abs(mX).max()) * 1.8
        xmag += float(np.sqrt(u2.max(initial=0.0)))
        fpad = 32 * eps * (xmag + ymax * (1 + float(scale.max())) + 1.0)
        sv = np.linalg.svd(M64, compute_uv=False)[:, -1]
        dM = np.linalg.norm(np.diff(np.concatenate([M_prev[None], M64]), axis=0), axis=(1, 2))
        svs = np.concatenate([[sv_prev], sv])
        sig_run = np.minimum.accumulate(np.minimum(np.minimum(svs[:-1], svs[1:]) - dM / 2, sigma))
        d_run = np.sqrt(np.maximum.accumulate(np.maximum(u2.max(axis=1), D2.max()))) + max(
            pad, fpad
        )
        ok = (sig_run > 0) & (horizon + 2 * d_run <= limit * np.maximum(sig_run, 0.0))
        take = n if ok.all() else int(np.argmin(ok))
        if take == 0:
            if b == a:  # the first interval alone, pure translation (sigma = 1)
                U1 = P[a + 1] - Y - mX[0].astype(work)
                D = np.sqrt(np.einsum("ni,ni->n", U1, U1).astype(np.float64)) + fpad
                return a + 1, D, 1.0
            break
        D2 = np.maximum(D2, u2[:take].max(axis=0))
        sigma, pad = float(sig_run[take - 1]), max(pad, fpad)
        M_prev, sv_prev = M64[take - 1], float(sv[take - 1])
        b += take
        if take < n:
            break
        step = min(step * 2, chunk)
    return b, np.sqrt(D2.astype(np.float64)) + pad, sigma


def _candidates(
    Pa: np.ndarray, D: np.ndarray, sigma: float, horizon: float, skin: float, max_pairs: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | int:
    """Every pair (i < j) whose lower bound lb = sigma |Pa_i - Pa_j| - D_i - D_j (the least
    distance it can reach in the epoch) is below ``horizon``: i, j (M,) int64 and lb (M,) m.

    Drones with D <= skin / 2 ("slow") are paired by one fixed-radius tree query; the few
    fast ones (a drone that jumps) query with their own radius, so one outlier cannot blow
    the radius up for the whole fleet. When more than ``max_pairs`` pairs would have to be
    listed (a degenerate input: drones piled up or teleporting) returns that count instead.
    """
    N = len(Pa)
    tree = cKDTree(Pa)
    slow = D <= skin / 2
    d_slow = float(D[slow].max(initial=0.0))
    r_slow = (horizon + 2 * d_slow) / sigma
    fast = np.flatnonzero(~slow)
    r = (horizon + D[fast] + float(D.max())) / sigma
    if N * (N - 1) // 2 > max_pairs:  # count before listing (bounded memory)
        # a strided sample first: the full count only when the sample says it is crowded
        idx = np.arange(0, N, max(1, N // 512))
        m = int(tree.query_ball_point(Pa[idx], r_slow, return_length=True).sum()) - len(idx)
        est = m * N / len(idx) / 2
        n = 0
        if est > max_pairs / 8 or fast.size:
            n = (int(tree.query_ball_point(Pa, r_slow, return_length=True).sum()) - N) // 2
        if fast.size:
            n += int(tree.query_ball_point(Pa[fast], r, return_length=True).sum())
        if n > max_pairs:
            return n
    pairs = tree.query_pairs(r_slow, output_type="ndarray")
    pi_, pj_ = pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)
    if fast.size:
        both = slow[pi_] & slow[pj_]
        pi_, pj_ = pi_[both], pj_[both]
        lists = tree.query_ball_point(Pa[fast], r, return_sorted=False)
        cnt = np.array([len(x) for x in lists], dtype=np.int64)
        other = np.concatenate([np.asarray(x, dtype=np.int64) for x in lists])
        me = np.repeat(fast, cnt)
        sel = (other != me) & (slow[other] | (me < other))  # each fast-fast pair once
        lo, hi = np.minimum(me[sel], other[sel]), np.maximum(me[sel], other[sel])
        pi_, pj_ = np.concatenate([pi_, lo]), np.concatenate([pj_, hi])
    da = np.linalg.norm(Pa[pi_] - Pa[pj_], axis=1)
    lb = sigma * da - D[pi_] - D[pj_]
    keep = lb < horizon
    return pi_[keep], pj_[keep], lb[keep]
