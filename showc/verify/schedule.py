"""The schedule checks against a ``FlightPlan``: ``arrival``, ``hold``, ``land``,
``max_flight_time``, and the plan's formation / transition windows.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.spatial import cKDTree

from showc.model import Finding, FlightPlan
from showc.verify.records import Check, Window


def _interp(times: np.ndarray, P: np.ndarray, t: float) -> np.ndarray:
    """Positions (N, 3) float64 at time t (linear between frames, clamped at the ends)."""
    k = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 1))
    if k >= len(times) - 1:
        return P[-1].astype(np.float64)
    w = (t - times[k]) / (times[k + 1] - times[k])
    return (1 - w) * P[k].astype(np.float64) + w * P[k + 1].astype(np.float64)


class _Capped:
    """Findings of one check: every violation counted, at most ``cap`` made (the first)."""

    def __init__(self, name: str, cap: int) -> None:
        self.name, self.cap, self.count = name, max(int(cap), 0), 0
        self.items: list[Finding] = []

    def add(self, idx: np.ndarray, make: Callable[[int], Finding]) -> None:
        """Count the violations ``idx`` (drone ids); make findings for those that fit."""
        room = max(self.cap - len(self.items), 0)
        self.items += [make(int(i)) for i in idx[:room]]
        self.count += int(idx.size)

    def findings(self, limit: float | None) -> list[Finding]:
        n = self.count - len(self.items)
        more = f"... and {n} more {self.name} violation{'s' if n != 1 else ''} (not listed)"
        return self.items + ([Finding(self.name, more, limit=limit)] if n > 0 else [])


def _schedule(
    times: np.ndarray, P: np.ndarray, plan: FlightPlan, tol: float, cap: int
) -> list[tuple[Check, list[Finding]]]:
    """Arrival at each formation keyframe, hold through each hold, home slot at landing.

    Exact for the straight segments between frames: positions at a keyframe time are
    interpolated, and the distance to a fixed target is convex along a segment, so during a
    hold it is largest at a frame or at an end of the hold. At most ``cap`` findings per
    check are made; every violation is counted.
    """
    kt = np.asarray(plan.times, dtype=np.float64)
    kp = np.asarray(plan.positions, dtype=np.float64)
    labels = list(plan.labels)
    K = len(kt)
    eps = 1e-9 * max(1.0, abs(times[-1]))
    t_lo, t_hi = times[0] - eps, times[-1] + eps

    def not_covered(name: str, t: float, label: str) -> Finding:
        return Finding(
            name,
            f"keyframe '{label}' at t={t:.2f} s is outside the recording "
            f"({times[0]:.2f}-{times[-1]:.2f} s)",
            time=float(t),
            where=label,
        )

    # ---- arrival
    arr_f = _Capped("arrival", cap)
    worst = (-np.inf, None, ())
    hold_seg = {k for k, _, _, h in plan.segments() if h}
    for k in range(1, K - 1):
        if (k - 1) in hold_seg:  # the end of a hold: covered by the hold check
            continue
        if kt[k] == kt[k - 1] and np.array_equal(kp[k], kp[k - 1]):  # repeated keyframe
            continue
        t = float(kt[k])
        if not t_lo <= t <= t_hi:
            arr_f.add(np.zeros(1), lambda _, t=t, k=k: not_covered("arrival", t, labels[k]))
            continue
        d = np.linalg.norm(_interp(times, P, t) - kp[k], axis=1)
        m = int(np.argmax(d))
        if d[m] > worst[0]:
            worst = (float(d[m]), t, (m,))
        arr_f.add(
            np.flatnonzero(d > tol),
            lambda i, d=d, t=t, k=k: Finding(
                "arrival",
                f"drone {i} is {d[i]:.3f} m from its '{labels[k]}' "
                f"target at t={t:.2f} s (tolerance {tol:g} m)",
                time=t,
                end=t,
                drones=(i,),
                value=float(d[i]),
                limit=tol,
                where=labels[k],
            ),
        )
    arrival = _sched_check("arrival", worst, tol, arr_f)

    # ---- hold
    hold_f = _Capped("hold", cap)
    hworst = (-np.inf, None, ())
    for k, t0, t1, is_hold in plan.segments():
        if not is_hold:
            continue
        if not (t_lo <= t0 and t1 <= t_hi):
            tn = t1 if t1 > t_hi else t0
            hold_f.add(np.zeros(1), lambda _, tn=tn, k=k: not_covered("hold", tn, labels[k]))
            continue
        inner = np.flatnonzero((times > t0) & (times < t1))
        tt = np.concatenate([[t0], times[inner], [t1]])
        N = P.shape[1]
        dmax = np.zeros(N)
        first = np.full(N, np.inf)
        last = np.full(N, -np.inf)
        tw = np.zeros(N)
        blocks = [(_interp(times, P, t0)[None], tt[:1])]
        for b0 in range(0, inner.size, 128):
            idx = inner[b0 : b0 + 128]
            blocks.append((P[idx].astype(np.float64), times[idx]))
        blocks.append((_interp(times, P, t1)[None], tt[-1:]))
        for X, tb in blocks:
            d = np.linalg.norm(X - kp[k][None], axis=2)  # (F, N)
            arg = np.argmax(d, axis=0)
            dm = d[arg, np.arange(N)]
            upd = dm > dmax
            dmax = np.where(upd, dm, dmax)
            tw = np.where(upd, tb[arg], tw)
            out = d > tol
            anyo = out.any(axis=0)
            if anyo.any():
                fo = tb[np.argmax(out, axis=0)]
                lo = tb[len(tb) - 1 - np.argmax(out[::-1], axis=0)]
                first = np.where(anyo, np.minimum(first, fo), first)
                last = np.where(anyo, np.maximum(last, lo), last)
        m = int(np.argmax(dmax))
        if dmax[m] > hworst[0]:
            hworst = (float(dmax[m]), float(tw[m]), (m,))
        hold_f.add(
            np.flatnonzero(dmax > tol),
            lambda i, dmax=dmax, first=first, last=last, k=k: Finding(
                "hold",
                f"drone {i} drifts {dmax[i]:.3f} m from its "
                f"'{labels[k]}' target during the hold {first[i]:.2f}-"
                f"{last[i]:.2f} s (tolerance {tol:g} m)",
                time=float(first[i]),
                end=float(last[i]),
                drones=(i,),
                value=float(dmax[i]),
                limit=tol,
                where=labels[k],
            ),
        )
    hold = _sched_check("hold", hworst, tol, hold_f, skipped=not hold_seg)

    # ---- land
    land_f = _Capped("land", cap)
    t = float(kt[-1])
    lworst = (-np.inf, None, ())
    if not t_lo <= t <= t_hi:
        land_f.add(np.zeros(1), lambda _: not_covered("land", t, labels[-1]))
    else:
        X = _interp(times, P, t)
        d, slot = cKDTree(kp[0]).query(X)  # the home grid (keyframe 0), whatever kp[-1] says
        m = int(np.argmax(d))
        lworst = (float(d[m]), t, (m,))
        land_f.add(
            np.flatnonzero(d > tol),
            lambda i: Finding(
                "land",
                f"drone {i} is {d[i]:.3f} m from the nearest home "
                f"slot at landing t={t:.2f} s (tolerance {tol:g} m)",
                time=t,
                end=t,
                drones=(i,),
                value=float(d[i]),
                limit=tol,
                where=labels[-1],
            ),
        )
    land = _sched_check("land", lworst, tol, land_f)
    return [arrival, hold, land]


def _sched_check(
    name: str, worst: tuple, tol: float, fs: _Capped, skipped: bool = False
) -> tuple[Check, list[Finding]]:
    v, t, drones = worst
    value = None if not np.isfinite(v) else v
    n = fs.count
    return Check(
        name, n == 0, value, tol, "m", "max", tuple(drones), t, n, skipped=skipped and not n
    ), fs.findings(tol)


def _flight_time(
    times: np.ndarray, P: np.ndarray, limit: float, home_z: float, tol: float, cap: int
) -> tuple[Check, list[Finding]]:
    """Per drone: from the frame before it first rises above ``home_z + tol`` to the frame
    after it last is above it (a bound at most two frames longer than the true time)."""
    T, N = P.shape[:2]
    first = np.full(N, T, dtype=np.int64)
    last = np.full(N, -1, dtype=np.int64)
    for f0 in range(0, T, 256):
        air = P[f0 : f0 + 256, :, 2].astype(np.float64) - home_z > tol
        anya = air.any(axis=0)
        fa = f0 + np.argmax(air, axis=0)
        la = f0 + len(air) - 1 - np.argmax(air[::-1], axis=0)
        first = np.where(anya, np.minimum(first, fa), first)
        last = np.where(anya, np.maximum(last, la), last)
    flew = last >= 0
    t_off = times[np.clip(first - 1, 0, T - 1)]
    t_down = times[np.clip(last + 1, 0, T - 1)]
    ft = np.where(flew, t_down - t_off, 0.0)
    m = int(np.argmax(ft))
    fs = _Capped("max_flight_time", cap)
    fs.add(
        np.flatnonzero(ft > limit),
        lambda i: Finding(
            "max_flight_time",
            f"drone {i} flies {ft[i]:.1f} s ({t_off[i]:.1f}-{t_down[i]:.1f} s), limit {limit:g} s",
            time=float(t_off[i]),
            end=float(t_down[i]),
            drones=(i,),
            value=float(ft[i]),
            limit=limit,
        ),
    )
    n = fs.count
    return Check(
        "max_flight_time", n == 0, float(ft[m]), limit, "s", "max", (m,), float(t_off[m]), n
    ), fs.findings(limit)


def _windows(plan: FlightPlan | None, times: np.ndarray) -> tuple[Window, ...]:
    """Formation windows (label, at..at+hold) and transitions ("a -> b") of the plan."""
    if plan is None:
        return (Window("show", "show", float(times[0]), float(times[-1])),)
    kt = [float(t) for t in plan.times]
    labels = list(plan.labels)
    groups: list[list] = []  # [label, t_first, t_last]
    for lab, t in zip(labels, kt, strict=True):
        if groups and groups[-1][0] == lab:
            groups[-1][2] = t
        else:
            groups.append([lab, t, t])
    out: list[Window] = []
    for gi, (lab, t0, t1) in enumerate(groups):
        edge = gi == 0 or gi == len(groups) - 1
        if not edge or t1 > t0:
            out.append(Window(lab, "formation", t0, t1))
        if gi + 1 < len(groups):
            nxt = groups[gi + 1]
            out.append(Window(f"{lab} -> {nxt[0]}", "transition", t1, nxt[1]))
    return tuple(out)
