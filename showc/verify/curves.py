"""Certified checks on Bézier trajectories (what a ``.skyc`` flies), not on samples.

Every bound comes from the convex-hull property (``showc.verify.bezier``): a curve lies in
the hull of its control points, so a convex function (a norm, a coordinate) is at most
its largest value on the control points, and at least its value on any point of the
curve (the end points, the middle). Where the two bounds straddle the limit, or could
hold the worst value, the piece is halved (de Casteljau) until they are within ``eps``.

* ``min_separation``: for a pair flying cubic pieces over the same time span the
  difference ``B_i(t) - B_j(t)`` is the cubic of the differences of their control points.
  Its distance from the origin is at least ``min_k u . Q_k`` for any unit ``u`` (here the
  direction of the curve's middle point) and at most the distance at any curve point.
  Candidate pairs per piece come from a ``cKDTree`` over the pieces' bounding spheres
  (a piece is halved for all drones until every sphere is small).
* speeds from the velocity curves (quadratic: control points ``3 (P_{k+1} - P_k) / dt``),
  acceleration from the acceleration lines (exact: its largest norm is at an end),
  altitude and ground from the z of the control points.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from showc.model import Finding, Limits
from showc.verify.bezier import Pieces, acceleration_ctrl, halves, velocity_ctrl
from showc.verify.records import Check

EPS = 1e-4  # m or m/s: how close the certified bounds are driven to each other
MAX_SPLITS = 48


@dataclass(frozen=True)
class CurveChecks:
    """The curve checks: ``checks`` by name, ``findings`` (violations), ``stats``."""

    checks: dict[str, Check]
    findings: list[Finding]
    stats: dict[str, float]


def _split(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Halves of Bézier curves of any degree: (M, d+1, 3) -> two (M, d+1, 3)."""
    left, right = [c[:, 0]], [c[:, -1]]
    cur = c
    while cur.shape[1] > 1:
        cur = 0.5 * (cur[:, :-1] + cur[:, 1:])
        left.append(cur[:, 0])
        right.append(cur[:, -1])
    return np.stack(left, axis=1), np.stack(right[::-1], axis=1)


def _max_convex(
    c: np.ndarray,
    t0: np.ndarray,
    t1: np.ndarray,
    f: Callable[[np.ndarray], np.ndarray],
    limit: float,
    owner: np.ndarray,
) -> tuple[float, float, int, np.ndarray, np.ndarray]:
    """Certified maximum of convex ``f`` over curves ``c`` (M, d+1, 3) flown over
    [t0, t1] (M,) s by drones ``owner`` (M,). Returns (lower, time, drone, violating
    drones, their first times): the maximum lies in [lower, lower + EPS]; a drone violates
    when a point of its curve exceeds ``limit`` or its bound cannot be brought under it."""
    best, best_t, best_d = -np.inf, np.nan, -1
    bad_t: dict[int, float] = {}
    for _ in range(MAX_SPLITS + 1):
        if len(c) == 0:
            break
        up = f(c).max(axis=1)
        ends = np.stack([f(c[:, 0]), f(c[:, -1])], axis=1)  # points on the curve
        lo = ends.max(axis=1)
        k = int(np.argmax(lo))
        if lo[k] > best:
            best = float(lo[k])
            best_t = float(t0[k] if ends[k, 0] >= ends[k, 1] else t1[k])
            best_d = int(owner[k])
        for i in np.flatnonzero(lo > limit):
            bad_t[int(owner[i])] = min(bad_t.get(int(owner[i]), np.inf), float(t0[i]))
        keep = (up > best + EPS) | ((up > limit) & (lo <= limit))
        tight = up - lo <= EPS * 1e-3  # no split can help: a straddle is not proven
        for i in np.flatnonzero(tight & (up > limit)):
            bad_t[int(owner[i])] = min(bad_t.get(int(owner[i]), np.inf), float(t0[i]))
        keep &= ~tight
        if not keep.any():
            c = c[:0]
            break
        c, t0, t1, owner = c[keep], t0[keep], t1[keep], owner[keep]
        a, b = _split(c)
        tm = 0.5 * (t0 + t1)
        c = np.concatenate([a, b])
        t0, t1 = np.concatenate([t0, tm]), np.concatenate([tm, t1])
        owner = np.concatenate([owner, owner])
    if len(c):  # not resolved: the bound stands
        up = f(c).max(axis=1)
        for i in np.flatnonzero(up > limit):
            bad_t[int(owner[i])] = min(bad_t.get(int(owner[i]), np.inf), float(t0[i]))
        if up.max() > best:
            best = float(up.max())
    drones = np.array(sorted(bad_t), dtype=np.int64)
    return best, best_t, best_d, drones, np.array([bad_t[int(d)] for d in drones])


def _kin(pieces: Pieces, limits: Limits, home_z: float) -> list[tuple]:
    K, N = pieces.ctrl.shape[:2]
    dt = np.diff(pieces.times)
    t0 = np.repeat(pieces.times[:-1], N)
    t1 = np.repeat(pieces.times[1:], N)
    owner = np.tile(np.arange(N), K)
    flat = pieces.ctrl.reshape(K * N, 4, 3)
    dtf = np.repeat(dt, N)
    V = velocity_ctrl(flat, dtf)
    A = acceleration_ctrl(flat, dtf)
    out = []
    specs = (
        (
            "max_speed_xy",
            V,
            lambda c: np.hypot(c[..., 0], c[..., 1]),
            limits.max_speed_xy,
            "m/s",
            "horizontal speed",
        ),
        ("max_speed_up", V, lambda c: c[..., 2], limits.max_speed_up, "m/s", "climb speed"),
        ("max_speed_down", V, lambda c: -c[..., 2], limits.max_speed_down, "m/s", "descent speed"),
        (
            "max_acceleration",
            A,
            lambda c: np.linalg.norm(c, axis=-1),
            limits.max_acceleration,
            "m/s^2",
            "acceleration",
        ),
        ("max_altitude", flat, lambda c: c[..., 2] - home_z, limits.max_altitude, "m", "altitude"),
    )
    for name, c, f, lim, unit, what in specs:
        out.append((name, *_max_convex(c, t0, t1, f, lim, owner), lim, unit, what))
    return out


def _pair_min(
    D: np.ndarray, t0: np.ndarray, t1: np.ndarray, pairs: np.ndarray, limit: float, horizon: float
) -> tuple[float, float, float, tuple[int, int], dict[tuple[int, int], float]]:
    """Certified minimum of |D(t)| over difference cubics ``D`` (M, 4, 3) of ``pairs``
    (M, 2) over [t0, t1]: (lower, upper, time, pair, violating pairs -> first time)."""
    lo_all, up_best, t_best, p_best = np.inf, np.inf, np.nan, (-1, -1)
    bad: dict[tuple[int, int], float] = {}
    for it in range(MAX_SPLITS + 1):
        if len(D) == 0:
            break
        q0, q3 = D[:, 0], D[:, 3]
        m = (D[:, 0] + 3 * D[:, 1] + 3 * D[:, 2] + D[:, 3]) / 8.0
        dm = np.linalg.norm(m, axis=1)
        d0, d3 = np.linalg.norm(q0, axis=1), np.linalg.norm(q3, axis=1)
        up = np.minimum(np.minimum(d0, d3), dm)
        u = m / np.where(dm > 0, dm, 1.0)[:, None]
        lo = np.maximum(np.einsum("mkc,mc->mk", D, u).min(axis=1), 0.0)
        k = int(np.argmin(up))
        if up[k] < up_best:
            up_best = float(up[k])
            which = int(np.argmin([d0[k], dm[k], d3[k]]))
            t_best = float((t0[k], 0.5 * (t0[k] + t1[k]), t1[k])[which])
            p_best = (int(pairs[k, 0]), int(pairs[k, 1]))
        for i in np.flatnonzero(up < limit):
            key = (int(pairs[i, 0]), int(pairs[i, 1]))
            bad[key] = min(bad.get(key, np.inf), float(t0[i]))
        undecided = (lo < limit) & (up >= limit)
        tight = up - lo <= 1e-9  # no split can help: a straddle is not proven
        for i in np.flatnonzero(tight & undecided):
            key = (int(pairs[i, 0]), int(pairs[i, 1]))
            bad[key] = min(bad.get(key, np.inf), float(t0[i]))
        keep = ((lo < up_best - EPS) | undecided) & (lo < horizon) & ~tight
        drop = ~keep
        if drop.any():
            lo_all = min(lo_all, float(np.minimum(lo[drop], horizon).min()))
        if not keep.any() or it == MAX_SPLITS:
            if keep.any():
                lo_all = min(lo_all, float(lo[keep].min()))
                for i in np.flatnonzero(keep & (lo < limit)):
                    key = (int(pairs[i, 0]), int(pairs[i, 1]))
                    bad[key] = min(bad.get(key, np.inf), float(t0[i]))
            break
        D, t0, t1, pairs = D[keep], t0[keep], t1[keep], pairs[keep]
        a, b = halves(D)
        tm = 0.5 * (t0 + t1)
        D = np.concatenate([a, b])
        t0, t1 = np.concatenate([t0, tm]), np.concatenate([tm, t1])
        pairs = np.concatenate([pairs, pairs])
    return lo_all, up_best, t_best, p_best, bad


def _separation(pieces: Pieces, limit: float, horizon: float) -> tuple:
    """Certified min separation over all pairs and pieces (see the module)."""
    lo_all, up_all, t_all, p_all = horizon, np.inf, np.nan, (-1, -1)
    bad: dict[tuple[int, int], float] = {}
    radius_cap = max(0.25 * horizon, 0.1)
    n_items = 0
    stack = [
        (pieces.ctrl[k], float(pieces.times[k]), float(pieces.times[k + 1]), 0)
        for k in range(len(pieces.times) - 1)
    ]
    while stack:
        c, a, b, depth = stack.pop()
        centre = c.mean(axis=1)
        r = np.linalg.norm(c - centre[:, None], axis=2).max(axis=1)
        rmax = float(r.max())
        if rmax > radius_cap and depth < 12:
            left, right = halves(c)
            m = 0.5 * (a + b)
            stack += [(right, m, b, depth + 1), (left, a, m, depth + 1)]
            continue
        pairs = cKDTree(centre).query_pairs(horizon + 2 * rmax, output_type="ndarray")
        if len(pairs) == 0:
            continue
        pairs = pairs[np.argsort(pairs[:, 0] * len(c) + pairs[:, 1], kind="stable")]
        gap = np.linalg.norm(centre[pairs[:, 0]] - centre[pairs[:, 1]], axis=1)
        pairs = pairs[gap - r[pairs[:, 0]] - r[pairs[:, 1]] < horizon]
        if len(pairs) == 0:
            continue
        n_items += len(pairs)
        D = c[pairs[:, 0]] - c[pairs[:, 1]]
        M = len(pairs)
        lo, up, t, p, bd = _pair_min(D, np.full(M, a), np.full(M, b), pairs, limit, horizon)
        lo_all = min(lo_all, lo)
        if up < up_all:
            up_all, t_all, p_all = up, t, p
        for key, tt in bd.items():
            bad[key] = min(bad.get(key, np.inf), tt)
    return lo_all, up_all, t_all, p_all, bad, n_items


JUMP_WARNING = 0.5  # m/s: a velocity jump across a knot above this is reported (warning)


def _velocity_jump(pieces: Pieces) -> tuple[float, float, int]:
    """(largest change of velocity m/s across a knot, its time s, its drone): 0 for C1
    curves (showc's, up to the rounding of the control points), large for straight
    segments (the drone's controller absorbs it; no limit is stated for it)."""
    if len(pieces.times) < 3:
        return 0.0, float(pieces.times[0]), 0
    dt = np.diff(pieces.times)
    c = pieces.ctrl
    v_end = 3.0 * (c[:-1, :, 3] - c[:-1, :, 2]) / dt[:-1, None, None]
    v_start = 3.0 * (c[1:, :, 1] - c[1:, :, 0]) / dt[1:, None, None]
    jump = np.linalg.norm(v_end - v_start, axis=2)  # (K-1, N)
    k, i = np.unravel_index(int(np.argmax(jump)), jump.shape)
    return float(jump[k, i]), float(pieces.times[k + 1]), int(i)


def check_curves(
    pieces: Pieces,
    limits: Limits,
    *,
    home_z: float = 0.0,
    horizon: float | None = None,
    max_findings: int = 1000,
) -> CurveChecks:
    """Certified ``min_separation``, speed, acceleration and altitude checks of
    ``pieces`` against ``limits``. ``horizon`` (m, default ``2 * min_separation``): a
    minimum separation above it is reported as that (a bound), as the sampled verifier
    does. A check passes only when its limit is proven on the curves."""
    hz = horizon if horizon is not None else 2.0 * limits.min_separation
    hz = max(hz, limits.min_separation)
    checks: dict[str, Check] = {}
    findings: list[Finding] = []
    lo, up, t, pair, bad, n_items = _separation(pieces, limits.min_separation, hz)
    checks["min_separation"] = Check(
        "min_separation",
        not bad,
        float(lo),
        limits.min_separation,
        "m",
        "min",
        tuple(pair) if pair[0] >= 0 else (),
        None if np.isnan(t) else t,
        len(bad),
        exact=lo < hz,
    )
    for (i, j), tt in sorted(bad.items(), key=lambda kv: kv[1])[:max_findings]:
        findings.append(
            Finding(
                "min_separation",
                f"drones {i} and {j} come closer than {limits.min_separation:g} m on their curves",
                time=tt,
                drones=(i, j),
                limit=limits.min_separation,
            )
        )
    for name, best, bt, bd, drones, first, lim, unit, what in _kin(pieces, limits, home_z):
        checks[name] = Check(
            name,
            drones.size == 0,
            best,
            lim,
            unit,
            "max",
            (bd,) if bd >= 0 else (),
            None if np.isnan(bt) else bt,
            int(drones.size),
        )
        order = np.argsort(first, kind="stable")[:max_findings]
        for k in order:
            findings.append(
                Finding(
                    name,
                    f"drone {int(drones[k])}: {what} above {lim:g} {unit} on its curve",
                    time=float(first[k]),
                    drones=(int(drones[k]),),
                    limit=lim,
                )
            )
    jump, jt, jd = _velocity_jump(pieces)
    if jump > JUMP_WARNING:
        findings.append(
            Finding(
                "velocity_jump",
                f"drone {jd}: velocity jumps by {jump:.2f} m/s between segments"
                " (the drone's controller must absorb it)",
                time=jt,
                drones=(jd,),
                value=jump,
                severity="warning",
            )
        )
    stats = {"pair_pieces": float(n_items), "separation_upper": float(up), "velocity_jump": jump}
    return CurveChecks(checks, findings, stats)


__all__ = ["EPS", "CurveChecks", "check_curves"]
