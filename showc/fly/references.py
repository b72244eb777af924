"""Timed references for a flight plan: one profile per moving segment, timing findings.

Sharing one profile ``s(t)`` between every drone of a transition is what lets the
squared-distance assignment guarantee separation (the lines are synchronised; see
``showc.fly.profiles``). ``plan_references`` designs the profile of each moving segment
within the limits; a window that fits none is reported with the shortest feasible
duration, the binding limit and the fix, and flown with the quintic (the verifier then
flags what is violated). ``PlanReference`` evaluates r_i(t), r_i'(t), r_i''(t) for the
stepper. Units: m, s, m/s, m/s^2; positions (N, 3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from showc.fly.profiles import (
    QUINTIC_PEAK_ACCEL,
    QUINTIC_PEAK_RATE,
    Profile,
    RateBounds,
    bang_bang_duration,
    design_profile,
    rate_bounds,
    shortest_duration,
)
from showc.fly.settings import ReferenceSettings
from showc.model import Finding, FlightPlan, Limits
from showc.model.plan import Stagger, ease_peaks, movement_state, stagger_positions


@dataclass(frozen=True)
class TransitionReference:
    """The reference for plan segment ``k``: straight lines with profile ``profile``."""

    k: int
    profile: Profile
    feasible: bool
    min_duration: float  # s, shortest feasible window (a lower bound when feasible)


def plan_references(
    plan: FlightPlan,
    limits: Limits,
    settings: ReferenceSettings = ReferenceSettings(),  # noqa: B008 (frozen)
) -> tuple[list[TransitionReference], list[Finding]]:
    """One profile per moving segment of ``plan`` (holds are skipped) and timing findings.

    A segment whose window fits no profile within the limits yields one Finding (``check``
    the limit that binds, ``where`` ``"A -> B"``, the shortfall and the fix in its message),
    and is flown with the quintic in its window.
    """
    refs: list[TransitionReference] = []
    findings: list[Finding] = []
    for k in range(len(plan.times) - 1):  # zero-length moves: an instantaneous jump
        if plan.times[k + 1] <= plan.times[k] and not np.array_equal(
            plan.positions[k], plan.positions[k + 1]
        ):
            full = rate_bounds(plan.positions[k], plan.positions[k + 1], limits)
            tmin = bounded_shortest(full.scaled(*settings.margins[-1]), 0.0, settings.intervals)
            where = plan.segment_label(k)
            check = min(full.rate, key=lambda c: full.rate[c])
            findings.append(
                Finding(
                    check=check,
                    message=(
                        f"transition {where} has no time but needs at least "
                        f"{_ceil2(tmin):.2f} s: give {plan.labels[k + 1]!r} a later time"
                    ),
                    time=float(plan.times[k]),
                    end=float(plan.times[k + 1]),
                    where=where,
                    planning=True,
                )
            )
    for k, t0, t1, hold in plan.segments():
        if hold:
            continue
        x, g = plan.positions[k], plan.positions[k + 1]
        if plan.movements and plan.moving_segment(k):  # flown by the movement itself
            continue
        st = plan.stagger(k)
        if st is not None:  # per-drone windows: each drone's own line within the limits
            findings.extend(stagger_timing_findings(plan, st, limits))
            continue
        full = rate_bounds(x, g, limits)
        prof = None
        for ms, ma in settings.margins:
            prof = design_profile(t0, t1, full.scaled(ms, ma), intervals=settings.intervals)
            if prof is not None:
                break
        last = full.scaled(*settings.margins[-1])
        if prof is not None:
            refs.append(
                TransitionReference(k, prof, True, bang_bang_duration(last.max_rate, last.accel))
            )
            continue
        tmin = bounded_shortest(last, t1 - t0, settings.intervals)
        prof = Profile(t0, t1, "quintic")
        refs.append(TransitionReference(k, prof, False, tmin))
        findings.extend(_timing_findings(plan, k, t0, t1, x, g, limits, tmin))
    return refs, findings


HOPELESS = 0.1
"""A window shorter than this fraction of the bang-bang lower bound is far from flyable: its
shortest duration is not searched for (each NLP solve costs ~0.5 s, and a small file can
hold hundreds of such transitions) but given in closed form by the quintic, which always
fits in ``quintic_duration`` s: advice that works when followed, at most ~2x the optimum."""


def quintic_duration(bounds: RateBounds) -> float:
    """Shortest window (s) in which the quintic fits ``bounds`` (closed form)."""
    t_rate = QUINTIC_PEAK_RATE / bounds.max_rate if bounds.max_rate > 0 else math.inf
    t_acc = math.sqrt(QUINTIC_PEAK_ACCEL / bounds.accel) if bounds.accel > 0 else math.inf
    return max(t_rate, t_acc)


def bounded_shortest(bounds: RateBounds, window: float, intervals: int) -> float:
    """The shortest feasible duration (s) for a transition given ``window`` s: searched with
    the NLP (``shortest_duration``) when the window is near it, the quintic's closed form when
    the window is under ``HOPELESS`` x the bang-bang lower bound (the search is bounded before
    it starts: distance / speed first)."""
    lo = bang_bang_duration(bounds.max_rate, bounds.accel)
    if not math.isfinite(lo) or window < HOPELESS * lo:
        return quintic_duration(bounds)
    return shortest_duration(bounds, intervals=intervals)


_MOVES = {  # limit -> (what the drone does, unit)
    "max_speed_xy": ("fly {:.1f} m horizontally", "m/s"),
    "max_speed_up": ("climb {:.1f} m", "m/s"),
    "max_speed_down": ("descend {:.1f} m", "m/s"),
    "max_acceleration": ("move {:.1f} m", "m/s^2"),
}


def _ceil2(x: float) -> float:
    """``x`` s rounded up to 0.01 s: a window of the printed length is long enough."""
    return math.ceil(x * 100.0 - 1e-6) / 100.0


def binding_limit(x: np.ndarray, g: np.ndarray, limits: Limits) -> tuple[str, int, float]:
    """The limit that sets a transition's shortest duration, for lines x (N, 3) -> g (N, 3).

    Returns (limit name, drone, its distance in m along what that limit bounds). The
    slowest speed limit binds when cruising at it takes longer than the acceleration-
    limited rest-to-rest move of the farthest drone (2 / sqrt(accel bound)), else
    ``max_acceleration`` binds.
    """
    disp = np.asarray(g, float) - np.asarray(x, float)
    dist = {
        "max_speed_xy": np.hypot(disp[:, 0], disp[:, 1]),
        "max_speed_up": np.maximum(disp[:, 2], 0.0),
        "max_speed_down": np.maximum(-disp[:, 2], 0.0),
        "max_acceleration": np.linalg.norm(disp, axis=1),
    }
    b = rate_bounds(x, g, limits)
    speed = min(b.rate, key=lambda c: b.rate[c])
    rate = b.rate[speed]
    name = speed if 1.0 / rate >= 2.0 / math.sqrt(b.accel) else "max_acceleration"
    i = int(np.argmax(dist[name]))
    return name, i, float(dist[name][i])


def _timing_findings(
    plan: FlightPlan,
    k: int,
    t0: float,
    t1: float,
    x: np.ndarray,
    g: np.ndarray,
    limits: Limits,
    tmin: float,
) -> list[Finding]:
    """One Finding for a transition whose window is shorter than ``tmin`` s: the shortfall,
    the limit that binds (``check``) and the drone that needs the time. ``value``/``limit``
    are that limit's peak if the window is flown as is (with the quintic) and the limit."""
    T = t1 - t0
    a, b = plan.labels[k], plan.labels[k + 1]
    where = plan.segment_label(k)
    check, i, dist = binding_limit(x, g, limits)
    lim = float(getattr(limits, check))
    move, unit = _MOVES[check]
    quintic = QUINTIC_PEAK_ACCEL / (T * T) if check == "max_acceleration" else QUINTIC_PEAK_RATE / T
    need = _ceil2(tmin)
    short = need - T
    pct = 100.0 * short / T
    pct_text = f"{pct:.1f}" if pct >= 0.1 else f"{pct:.2f}"
    until = _ceil2(t0 + tmin)
    fix = (
        f"set land: {until:.2f} or later"
        if b == "land"
        else f"start {b!r} at {until:.2f} s or later (or end {a!r} by {_floor2(t1 - tmin):.2f} s)"
        if a != "home"
        else f"start {b!r} at {until:.2f} s or later"
    )
    return [
        Finding(
            check=check,
            message=(
                f"transition {where} is {short:.2f} s too short ({pct_text} %): it has "
                f"{T:.2f} s and needs {need:.2f} s for drone {i} to "
                f"{move.format(dist)} within {check} {lim:g} {unit}; {fix}"
            ),
            time=t0,
            end=t1,
            drones=(i,),
            value=float(dist * quintic),
            limit=lim,
            where=where,
            planning=True,
        )
    ]


def stagger_timing_findings(plan: FlightPlan, st: Stagger, limits: Limits) -> list[Finding]:
    """One Finding when some drone of staggered segment ``st.k`` cannot fly its line in its
    own window within the limits: the drone whose need is largest against its limit, its
    peak, and how much longer its window must be. Vectorised over drones."""
    k = st.k
    x, g = plan.positions[k], plan.positions[k + 1]
    disp = g - x
    T = np.maximum(st.arrive - st.depart, 1e-12)
    rate, acc = ease_peaks(st.profile)
    dist = {
        "max_speed_xy": np.hypot(disp[:, 0], disp[:, 1]),
        "max_speed_up": np.maximum(disp[:, 2], 0.0),
        "max_speed_down": np.maximum(-disp[:, 2], 0.0),
    }
    need = {c: d * rate / T for c, d in dist.items()}
    need["max_acceleration"] = np.linalg.norm(disp, axis=1) * acc / (T * T)
    ratio = {c: v / float(getattr(limits, c)) for c, v in need.items()}
    check = max(ratio, key=lambda c: float(ratio[c].max(initial=0.0)))
    i = int(np.argmax(ratio[check]))
    r = float(ratio[check][i])
    if r <= 1.0 + 1e-9:
        return []
    lim = float(getattr(limits, check))
    longer = float(T[i]) * (math.sqrt(r) if check == "max_acceleration" else r)
    unit = "m/s^2" if check == "max_acceleration" else "m/s"
    where = plan.segment_label(k)
    t0, t1 = float(plan.times[k]), float(plan.times[k + 1])
    return [
        Finding(
            check=check,
            message=(
                f"staggered transition {where}: drone {i} needs {need[check][i]:.2f} {unit} "
                f"in its {T[i]:.2f} s window ({st.depart[i]:.2f}-{st.arrive[i]:.2f} s), over "
                f"{check} {lim:g} {unit}: it needs {_ceil2(longer):.2f} s; give the "
                "transition a smaller spread or more time"
            ),
            time=t0,
            end=t1,
            drones=(i,),
            value=float(need[check][i]),
            limit=lim,
            where=where,
            planning=True,
        )
    ]


def _floor2(x: float) -> float:
    return math.floor(x * 100.0 + 1e-6) / 100.0


class PlanReference:
    """r_i(t), r_i'(t), r_i''(t) for a plan: lines with one profile per moving segment.

    ``profiles`` maps segment k to its profile; a segment without one (a hold, a
    zero-length move) sits on a keyframe with zero velocity and no feed-forward.
    """

    def __init__(self, plan: FlightPlan, profiles: dict[int, Profile]) -> None:
        self.plan = plan
        self.profiles = profiles
        self._k = -1
        self._D: np.ndarray | None = None
        self._zero = np.zeros((plan.n_drones, 3))

    def segment(self, t: float) -> int:
        """The segment k (keyframe k to k + 1) that time t (s) falls in, clamped."""
        k = int(np.searchsorted(self.plan.times, t, side="right")) - 1
        return min(max(k, 0), len(self.plan.times) - 2) if len(self.plan.times) > 1 else 0

    def __call__(self, t: float, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """r (N, 3) m and r' (N, 3) m/s at t, r'' (N, 3) m/s^2 at the middle of [t, t + h]
        (None for no feed-forward)."""
        plan = self.plan
        if len(plan.times) < 2:
            return plan.positions[0], self._zero, None
        k = self.segment(t)
        mv = plan.movement(t) if plan.movements else None
        if mv is not None:  # a moving formation: its motion, velocity and acceleration
            r, rv, _ = movement_state(mv, t)
            _, _, ra = movement_state(mv, t + 0.5 * h)
            return r, rv, ra
        st = plan.stagger(k) if plan.staggers else None
        if st is not None:  # per-drone windows (a staggered or eased transition)
            x, g = plan.positions[k], plan.positions[k + 1]
            r, rv, _ = stagger_positions(x, g, st, t)
            _, _, ra = stagger_positions(x, g, st, t + 0.5 * h)
            return r, rv, ra
        prof = self.profiles.get(k)
        if prof is None:  # hold (or a zero-length segment): sit on the later keyframe
            kk = k if t < plan.times[k + 1] else k + 1
            return plan.positions[kk], self._zero, None
        if k != self._k:
            self._k = k
            self._D = plan.positions[k + 1] - plan.positions[k]
        D = self._D
        assert D is not None
        s, sd, _ = prof.at(t)
        _, _, sdd = prof.at(t + 0.5 * h)
        return plan.positions[k] + D * s, D * sd, D * sdd
