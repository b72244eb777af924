"""The ``geofence`` check: the box (convex: frames are exact) or polygon prism (exact
largest excursion of every segment near the polygon, ``polygon``), floor and ceiling.
"""

from __future__ import annotations

import math

import numpy as np

from showc.model import Finding, Geofence
from showc.verify import polygon as fence
from showc.verify.records import GEOFENCE_TOLERANCE, Check, VerifyOptions
from showc.verify.runs import _Tracker


def _box_excess(X: np.ndarray, g: Geofence) -> np.ndarray:
    """Signed distance outside the box/floor/ceiling per point: X (..., 3) -> (...,) m.

    Positive outside (by how much, along the worst axis), negative inside (the clearance to
    the nearest face), -inf for an unbounded fence."""
    x, y, z = X[..., 0], X[..., 1], X[..., 2]
    return np.maximum.reduce(
        [g.xmin - x, x - g.xmax, g.ymin - y, y - g.ymax, g.floor - z, z - g.ceiling]
    )


def _geofence(
    times: np.ndarray, P: np.ndarray, g: Geofence, home_z: float, opt: VerifyOptions
) -> tuple[Check, list[Finding]]:
    """Box/floor/ceiling on frames, polygon on frames and exactly on segments.

    The box excess is a maximum of linear functions, convex along a straight segment, so
    its largest value on a segment is at a frame: frames are exact. Per block of frames
    each drone's bounding box gives its exact worst box excess at once; only drones that
    leave the box are evaluated frame by frame. For a polygon, drones whose bounding box is
    farther inside than its half diagonal are cleared; for the others every frame is
    checked, and every segment that comes within a hair of the boundary or has an end
    outside gets its exact largest excursion (``fence.segment_excess``). An excursion
    inside a segment (beyond both of its ends) counts at both of its frames, with the time
    where it is reached. ``opt.max_fence_work`` bounds that work; beyond it the
    remaining segments fail as not verified.
    """
    T, N = P.shape[:2]
    # A drone resting on a floor at z = 0 lands a few float32 ulps below it: tolerated.
    tr = _Tracker("geofence", GEOFENCE_TOLERANCE, "m", T, opt.max_findings)
    poly = g.polygon is not None
    if poly:
        pv = np.asarray(g.polygon, dtype=np.float64)
        ea, eb = pv, np.roll(pv, -1, axis=0)
    worst = (-np.inf, -1, -1)  # (excess, drone, frame): clearance when nothing is outside
    work_left = opt.max_fence_work
    unverified: list[Finding] = []
    for f0 in range(0, T, opt.chunk):
        f1 = min(T, f0 + opt.chunk)  # frames f0..f1-1
        X = P[f0:f1]
        lo3 = X.min(axis=0).astype(np.float64)
        hi3 = X.max(axis=0).astype(np.float64)
        e = np.maximum.reduce(
            [
                g.xmin - lo3[:, 0],
                hi3[:, 0] - g.xmax,
                g.ymin - lo3[:, 1],
                hi3[:, 1] - g.ymax,
                g.floor - lo3[:, 2],
                hi3[:, 2] - g.ceiling,
            ]
        )  # (N,) exact worst box excess of each drone over the block
        cand = e > 0
        sus = np.zeros(0, dtype=np.int64)
        s0 = max(f0 - 1, 0)  # the segments touching frames f0..f1-1: s0..s1-1
        s1 = min(f1, T - 1)
        if poly:
            Xs = P[s0 : s1 + 1, :, :2]
            lo, hi = Xs.min(axis=0).astype(np.float64), Xs.max(axis=0).astype(np.float64)
            c = 0.5 * (lo + hi)
            h = 0.5 * np.linalg.norm(hi - lo, axis=1)
            clear = fence.inside(c, ea, eb) & (fence.point_seg_dist(c, ea, eb).min(axis=1) > h)
            sus = np.flatnonzero(~clear)
            cand[sus] = True
        d = int(np.argmax(e))
        if e[d] > worst[0]:
            fr = int(np.argmax(_box_excess(X[:, d].astype(np.float64), g)))
            worst = (float(e[d]), d, f0 + fr)
        cols = np.flatnonzero(cand)
        if not cols.size:
            continue
        ex = _box_excess(X[:, cols].astype(np.float64), g)  # (F, m)
        when = np.repeat(times[f0:f1, None], cols.size, axis=1)
        if poly:
            np.maximum(ex, 0.0, out=ex)  # clearance to a polygon is not computed
            ws = np.searchsorted(cols, sus)
            Xp = P[s0 : s1 + 1][:, sus, :2].astype(np.float64)  # frames s0..s1
            pe = fence.excess(Xp.reshape(-1, 2), ea, eb).reshape(len(Xp), sus.size)
            ex[:, ws] = np.maximum(ex[:, ws], pe[f0 - s0 : f0 - s0 + (f1 - f0)])
            if len(Xp) > 1:
                p, q = Xp[:-1].reshape(-1, 2), Xp[1:].reshape(-1, 2)
                ends = np.maximum(pe[:-1], pe[1:]).reshape(-1)
                near = fence.seg_seg_dist(p, q, ea, eb).min(axis=1) <= 1e-6
                si = np.flatnonzero(near | (ends > 0))
                cost = fence.work(p[si], q[si], ea, eb) if si.size else 0
                if cost > work_left:
                    unverified.append(
                        Finding(
                            "geofence",
                            f"{si.size} segments near the polygon during "
                            f"{times[s0]:.2f}-{times[s1]:.2f} s need more exact work than "
                            f"allowed ({opt.max_fence_work}); not verified",
                            time=float(times[s0]),
                            end=float(times[s1]),
                            limit=GEOFENCE_TOLERANCE,
                        )
                    )
                    si = si[:0]
                work_left -= cost
                if si.size:
                    amt, sa = fence.segment_excess(p[si], q[si], ea, eb)
                    kseg, mi = np.divmod(si, sus.size)
                    inner = (sa > 0) & (sa < 1) & (amt > ends[si])
                    kseg, mi, amt, sa = kseg[inner], mi[inner], amt[inner], sa[inner]
                    k = kseg + s0  # segment index
                    tin = times[k] + sa * (times[k + 1] - times[k])
                    for fr in (k, k + 1):  # both frames of the segment, if in this block
                        ok = (fr >= f0) & (fr < f1)
                        r, cc, v, tv = fr[ok] - f0, ws[mi[ok]], amt[ok], tin[ok]
                        o = np.lexsort((-v, cc, r))  # one update per (frame, drone)
                        o = (
                            o[
                                np.concatenate(
                                    [[True], (r[o][1:] != r[o][:-1]) | (cc[o][1:] != cc[o][:-1])]
                                )
                            ]
                            if o.size
                            else o
                        )
                        r, cc, v, tv = r[o], cc[o], v[o], tv[o]
                        up = v > ex[r, cc]
                        ex[r[up], cc[up]] = v[up]
                        when[r[up], cc[up]] = tv[up]
        tr.feed(ex, f0, times, 0, cols=cols, when=when)
    c, fs = tr.result(times, "outside the geofence by")
    if unverified:
        c = Check(c.name, False, c.value, c.limit, c.unit, c.sense, c.drones, c.time,
                  c.count + len(unverified))  # fmt: skip
        fs += unverified
    elif not fs and worst[1] >= 0:
        v = worst[0] if not poly else max(worst[0], 0.0)
        v = v if math.isfinite(v) else None
        c = Check(
            "geofence", True, v, GEOFENCE_TOLERANCE, "m", "max", (worst[1],), float(times[worst[2]])
        )
    return c, fs
