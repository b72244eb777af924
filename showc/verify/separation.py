"""The ``min_separation`` check: exact closest approach of every pair over every interval,
with the broad phase (``broadphase``) and the narrow phase (``closest``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from showc.model import Finding
from showc.verify.broadphase import _candidates, _epoch
from showc.verify.closest import _SCREEN_SLACK, _below_interval, _closest, _closest2
from showc.verify.records import Check, VerifyOptions
from showc.verify.runs import _fragments, _Runs


@dataclass(frozen=True)
class _Sep:
    check: Check
    findings: list[Finding]
    series: np.ndarray
    pairs: np.ndarray
    stats: dict[str, float]


def _separation(
    times: np.ndarray, P: np.ndarray, min_sep: float, horizon: float, opt: VerifyOptions
) -> _Sep:
    """Exact continuous-time minimum separation over every interval.

    Epochs (see ``_epoch``) bound how far every pair can come closer than it was at the
    epoch's first frame; ``_candidates`` keeps the pairs that could come within ``horizon``
    and each is evaluated exactly on every interval of the epoch: in float32 for float32
    input, with anything whose float32 value is within ``screen_margin`` of
    ``min_separation``, widened by the rounding bound of the pair's magnitudes (which is
    what long segments make large), re-evaluated in float64. Float64 decides every
    verdict, gives the reported distance of those pairs and their entry and exit times.
    Violations are merged per pair into runs of consecutive intervals and streamed
    (``_Runs``): counted exactly, at most ``max_findings`` listed.
    """
    T, N = P.shape[:2]
    n_int = max(T - 1, 0)
    imin2 = np.full(n_int, np.inf)  # squared per-interval minimum
    ipair = np.full((n_int, 2), -1, dtype=np.int64)
    itime = np.full(n_int, np.nan)
    runs = _Runs(False, opt.max_findings)
    overflow: list[Finding] = []
    builds = 0
    pair_frames = 0
    dt = np.diff(times)
    work = np.float32 if (opt.float32_screen and P.dtype == np.float32) else np.float64
    margin = opt.screen_margin if work == np.float32 else 0.0
    slack = _SCREEN_SLACK * float(np.finfo(work).eps)
    lim2 = (min_sep + margin) * (min_sep + margin)  # inf, not OverflowError
    min_sep2 = min_sep * min_sep
    clock = time.perf_counter()
    block_frags: list[tuple[np.ndarray, ...]] = []

    def exact64(ii: np.ndarray, jj: np.ndarray, kk: np.ndarray) -> tuple[np.ndarray, ...]:
        """Float64 relative positions of pairs (ii, jj) at both ends of intervals kk, and
        their closest approach: (r0, r1, d, s)."""
        r0 = P[kk, ii].astype(np.float64) - P[kk, jj].astype(np.float64)
        r1 = P[kk + 1, ii].astype(np.float64) - P[kk + 1, jj].astype(np.float64)
        d, s_ = _closest(r0, r1)
        return r0, r1, d, s_

    def refine(key: np.ndarray, kf: np.ndarray, kl: np.ndarray) -> tuple[np.ndarray, ...]:
        """Exact (distance, its time, entry, exit) of runs key on intervals kf..kl."""
        cnt = kl - kf + 1
        fr = np.repeat(np.arange(key.size), cnt)
        start = np.concatenate([[0], np.cumsum(cnt)[:-1]])
        kk = kf[fr] + np.arange(fr.size) - start[fr]
        ii, jj = np.divmod(key[fr], N)
        r0, r1, d, s_ = exact64(ii, jj, kk)
        best = np.lexsort((d, fr))[start]  # per run, the smallest (the earliest on ties)
        lo_, _ = _below_interval(r0[start], r1[start], min_sep)
        last = start + cnt - 1
        _, hi_ = _below_interval(r0[last], r1[last], min_sep)
        kb = kk[best]
        return (
            d[best],
            times[kb] + s_[best] * dt[kb],
            times[kf] + lo_ * dt[kf],
            times[kl] + hi_ * dt[kl],
        )

    def narrow(Ct: np.ndarray, f0: int, f1: int, pi_: np.ndarray, pj_: np.ndarray) -> int:
        """Exact closest approach of pairs (pi_, pj_) on intervals f0..f1-1 (Ct (N, F+1, 3)
        the frames f0..f1 drone-major); merges the per-interval minimum, collects hits.

        An entry whose float32 value, widened by its rounding bound, stays above the
        screen is decided by it. Below: certainly violating when even its upper bound is
        below ``min_separation`` (counted without float64 work); otherwise decided in
        float64; the per-interval minimum among them is found in float64."""
        F = f1 - f0
        mper = int(max(1, opt.block // F))
        cols = np.arange(F)
        sl = slice(f0, f1)
        for m0 in range(0, len(pi_), mper):
            ci, cj = pi_[m0 : m0 + mper], pj_[m0 : m0 + mper]
            g = np.take(Ct, ci, axis=0)
            g -= np.take(Ct, cj, axis=0)
            d2, s, q = _closest2(np.ascontiguousarray(g.transpose(2, 0, 1)))  # (Mc, F)
            k = np.argmin(d2, axis=0)
            fb = fs_ = fi_ = flag = None
            if d2[k, cols].min() < lim2 + 2 * slack * float(q.max()):  # else none can be
                lo = q[:, :-1] + q[:, 1:]
                lo *= -slack
                lo += d2  # a lower bound of the exact d2
                flag = lo < lim2
                if not flag.any():
                    flag = None
            if flag is not None:
                hi = d2 + (d2 - lo)  # an upper bound of the exact d2
                H = flag & (hi < min_sep2)  # violating whatever the rounding
                mk, fk = np.nonzero(flag & ~H)
                if mk.size:
                    _, _, d64, _ = exact64(ci[mk], cj[mk], fk + f0)
                    H[mk[d64 < min_sep], fk[d64 < min_sep]] = True
                # the least flagged entry per interval, in float64, then any that may beat it
                df = np.where(flag, d2, np.inf)
                fc = np.flatnonzero(flag.any(axis=0))
                kr = np.argmin(df[:, fc], axis=0)
                _, _, b64, bs64 = exact64(ci[kr], cj[kr], fc + f0)
                fb = np.full(F, np.inf)
                fs_ = np.zeros(F)
                fi_ = np.zeros(F, dtype=np.int64)
                fb[fc], fs_[fc], fi_[fc] = b64 * b64, bs64, kr
                rival = flag & (lo < fb[None, :])
                rival[kr, fc] = False
                mk, fk = np.nonzero(rival)
                if mk.size:
                    _, _, d64, s64 = exact64(ci[mk], cj[mk], fk + f0)
                    o = np.lexsort((d64, fk))
                    o = o[np.concatenate([[True], fk[o][1:] != fk[o][:-1]])]
                    up = d64[o] ** 2 < fb[fk[o]]
                    o = o[up]
                    fb[fk[o]], fs_[fk[o]], fi_[fk[o]] = d64[o] ** 2, s64[o], mk[o]
                d2[flag] = np.inf  # decided in float64, not by their float32 values
                k = np.argmin(d2, axis=0)
                if H.any():  # runs of consecutive violating intervals per pair
                    st = H.copy()
                    st[:, 1:] &= ~H[:, :-1]
                    en = H.copy()
                    en[:, :-1] &= ~H[:, 1:]
                    rs, cs = np.nonzero(st)
                    _, ce = np.nonzero(en)
                    z = np.full(rs.size, np.nan)  # values: only for listed runs (refine)
                    block_frags.append((ci[rs] * N + cj[rs], cs + f0, ce + f0, z, z, z, z))
            best = d2[k, cols].astype(np.float64)
            bs = s[k, cols].astype(np.float64)
            bi, bj = ci[k], cj[k]
            if fb is not None:
                take = fb < best
                best = np.where(take, fb, best)
                bs = np.where(take, fs_, bs)
                bi = np.where(take, ci[fi_], bi)
                bj = np.where(take, cj[fi_], bj)
            better = best < imin2[sl]
            if better.any():
                imin2[sl] = np.where(better, best, imin2[sl])
                ipair[sl] = np.where(better[:, None], np.stack([bi, bj], axis=1), ipair[sl])
                itime[sl] = np.where(better, times[sl] + bs * dt[sl], itime[sl])
        return len(pi_) * F

    def flush(f0: int, f1: int) -> None:
        if block_frags:
            frag = tuple(np.concatenate(x) for x in zip(*block_frags, strict=True))
        else:
            frag = _fragments(*(np.zeros(0),) * 6, False)
        runs.add(frag, f0, f1, exact=refine)
        block_frags.clear()

    skipped = 0
    a = 0
    while a < n_int:
        b, D, sigma = _epoch(P, a, horizon, opt.skin, opt.max_epoch, 32)
        cand = _candidates(P[a].astype(np.float64), D, sigma, horizon, opt.skin, opt.max_pairs)
        builds += 1
        if isinstance(cand, int):  # cannot be itemised: fail the epoch, never pass it
            overflow.append(
                Finding(
                    "min_separation",
                    f"{cand} drone pairs may come within {horizon:g} m during "
                    f"{times[a]:.2f}-{times[b]:.2f} s, more than can be checked pair by pair "
                    f"({opt.max_pairs}): drones piled up or jumping; not verified",
                    time=float(times[a]),
                    end=float(times[b]),
                    limit=min_sep,
                )
            )
            imin2[a:b] = 0.0
            a = b
            continue
        pi_, pj_, lb = cand
        if len(pi_) == 0:
            a = b
            continue
        # Two stages per block of frames: the pairs most likely to be closest first; then a
        # pair whose lower bound is at least min_separation and at least every interval's
        # minimum so far can neither violate nor be any interval's closest pair: skipped.
        order = np.argsort(pi_, kind="stable")
        pi_, pj_, lb = pi_[order], pj_[order], lb[order]
        first = lb <= np.median(lb) if len(lb) > 64 else np.ones(len(lb), dtype=bool)
        p1i, p1j = pi_[first], pj_[first]
        rest = np.flatnonzero(~first)
        fper = int(min(b - a, max(8, opt.block // max(len(p1i), 1))))
        for f0 in range(a, b, fper):
            f1 = min(b, f0 + fper)
            Ct = np.ascontiguousarray(P[f0 : f1 + 1].transpose(1, 0, 2), dtype=work)
            pair_frames += narrow(Ct, f0, f1, p1i, p1j)
            if rest.size:
                cut = max(min_sep, float(np.sqrt(imin2[f0:f1].max())))
                sel = rest[lb[rest] < cut]
                skipped += (rest.size - sel.size) * (f1 - f0)
                if sel.size:
                    pair_frames += narrow(Ct, f0, f1, pi_[sel], pj_[sel])
            flush(f0, f1)
        a = b
    imin = np.sqrt(imin2)
    stats = {
        "tree_builds": float(builds),
        "pair_intervals": float(pair_frames),
        "pair_intervals_skipped": float(skipped),
        "seconds": time.perf_counter() - clock,
    }

    # Per-frame series: frame k touches intervals k-1 and k.
    ser = np.full(T, np.inf)
    pr = np.full((T, 2), -1, dtype=np.int64)
    if n_int:
        ser[:-1] = imin
        pr[:-1] = ipair
        left = np.concatenate([[np.inf], imin])
        lpair = np.concatenate([[[-1, -1]], ipair])
        use = left < ser
        ser = np.where(use, left, ser)
        pr = np.where(use[:, None], lpair, pr)
    else:  # single frame: the closest pair and a count, never a list of all pairs
        d0, p0 = _frame_separation(P[0], float(times[0]), min_sep, runs, opt.max_pairs)
        if p0 is not None:
            ser[0], pr[0] = d0, p0
    clipped = ser >= horizon
    pr[clipped] = -1
    ser = np.minimum(ser, horizon)

    findings: list[Finding] = []
    r = runs.listed()
    for key, d, tc, t0, t1 in zip(
        r["key"].tolist(), r["v"].tolist(), r["tv"].tolist(), r["t0"].tolist(),
        r["t1"].tolist(), strict=True,
    ):  # fmt: skip
        i, j = divmod(key, N)
        findings.append(
            Finding(
                "min_separation",
                f"drones {i} and {j} {d:.3f} m apart at t={tc:.3f} s "
                f"(limit {min_sep:g} m), too close {t0:.3f}-{t1:.3f} s",
                time=t0,
                end=t1,
                drones=(i, j),
                value=d,
                limit=min_sep,
            )
        )
    findings += runs.more("min_separation", min_sep)
    findings += overflow
    if n_int and np.isfinite(imin).any():
        k = int(np.argmin(imin))
        best, bt, bp = float(imin[k]), float(itime[k]), tuple(int(x) for x in ipair[k])
        if bp[0] < 0:  # an epoch that could not be itemised
            bt, bp = float(times[k]), ()
    elif not n_int and np.isfinite(ser[0]) and pr[0, 0] >= 0:
        best, bt, bp = float(ser[0]), float(times[0]), tuple(int(x) for x in pr[0])
    else:
        best, bt, bp = math.inf, None, ()
    exact = best < horizon
    count = runs.count + len(overflow)
    check = Check(
        "min_separation",
        count == 0,
        best if exact else horizon,
        min_sep,
        "m",
        "min",
        bp if exact else (),
        bt if exact else None,
        count,
        exact,
    )
    return _Sep(check, findings, ser, pr, stats)


def _frame_separation(
    X: np.ndarray, t: float, min_sep: float, runs: _Runs, budget: int
) -> tuple[float, tuple[int, int] | None]:
    """One frame: the closest pair (distance m, (i, j)) and every pair closer than
    ``min_sep`` into ``runs``, without ever listing all pairs.

    The nearest neighbour of every drone gives the closest pair, a dual-tree count the
    exact number of violating pairs, and only the first ``runs.max_listed`` of them (by
    drone id) are listed, each neighbour query bounded by ``budget`` entries: N drones
    piled on one spot cost O(N log N), not N^2 pairs.
    """
    X = np.asarray(X, dtype=np.float64)
    N = len(X)
    if N < 2:
        return math.inf, None
    tree = cKDTree(X)
    d, j = tree.query(X, k=2)
    idx = np.arange(N)
    other = j[:, 0] != idx  # drones piled up: self may come second
    nb = np.where(other, j[:, 0], j[:, 1])
    i0 = int(np.argmin(np.where(other, d[:, 0], d[:, 1])))
    pair = (min(i0, int(nb[i0])), max(i0, int(nb[i0])))
    dmin = float(np.linalg.norm(X[pair[0]] - X[pair[1]]))
    if not dmin < min_sep:
        return dmin, pair
    r = float(np.nextafter(min_sep, 0.0))
    total = max((int(tree.count_neighbors(tree, r)) - N) // 2, 1)
    got: list[tuple[np.ndarray, ...]] = []
    need, start = runs.max_listed, 0
    while need > 0 and start < N:
        lens = tree.query_ball_point(X[start : start + 256], r, return_length=True)
        m = max(1, int(np.searchsorted(np.cumsum(lens), min(budget, max(4 * need, N)))))
        blk = np.arange(start, min(N, start + m))
        lists = tree.query_ball_point(X[blk], r)
        cnt = np.array([len(x) for x in lists], dtype=np.int64)
        me = np.repeat(blk, cnt)
        oth = np.concatenate([np.asarray(x, dtype=np.int64) for x in lists])
        keep = oth > me
        me, oth = me[keep], oth[keep]
        dd = np.linalg.norm(X[me] - X[oth], axis=1)
        ok = dd < min_sep
        o = np.lexsort((oth[ok], me[ok]))[:need]
        me, oth, dd = me[ok][o], oth[ok][o], dd[ok][o]
        got.append((me, oth, dd))
        need -= me.size
        start = int(blk[-1]) + 1
    me, oth, dd = (np.concatenate(x) for x in zip(*got, strict=True))
    z = np.zeros(me.size, dtype=np.int64)
    tt = np.full(me.size, t)
    runs.add(_fragments(me * N + oth, z, dd, tt, tt, tt, False), 0, 1)
    runs.count = max(runs.count, total)
    return dmin, pair
