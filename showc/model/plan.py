"""The flight plan: keyframes every drone must pass through, after assignment."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


# ---- choreography (issue 15)
@dataclass(frozen=True)
class Stagger:
    """Per-drone timing of plan segment ``k`` (a transition): drone i leaves keyframe k at
    ``depart[i]`` s and reaches keyframe k + 1 at ``arrive[i]`` s (``t_k <= depart[i] <
    arrive[i] <= t_{k+1}``), along its straight line with velocity profile ``profile``
    (``showc.fly.profiles.EASINGS``); it waits on the keyframe before and after. ``depart``,
    ``arrive`` (N,) float64. A synchronized transition with a non-smooth profile is a Stagger
    whose windows are all the segment's."""

    k: int
    depart: np.ndarray
    arrive: np.ndarray
    profile: str = "smooth"


@dataclass(frozen=True)
class Movement:
    """A formation moving during its hold: keyframes ``k0``..``k1`` (times ``t0``..``t1`` s)
    sample ``movement_positions``; drones with ``moving`` (N,) bool False (parked) stay.
    ``base`` (N, 3) m are the positions at ``t0``; ``pivot`` (3,) m, ``axis`` (3,) unit,
    ``degrees`` in all, ``offset`` (3,) m, ``scale`` the factor at ``t1``, ``ease`` one of
    ``EASINGS`` (see ``showc.model.show.Motion``)."""

    k0: int
    k1: int
    t0: float
    t1: float
    base: np.ndarray
    moving: np.ndarray
    pivot: np.ndarray
    axis: np.ndarray
    degrees: float
    offset: np.ndarray
    scale: float
    ease: str = "smooth"


@dataclass(frozen=True)
class FlightPlan:
    """Keyframes every drone must pass through, after assignment.

    ``times`` (K,) s, strictly non-decreasing, first 0 and last the landing time.
    ``positions`` (K, N, 3) float64 m: drone i must be at ``positions[k, i]`` at
    ``times[k]``; consecutive equal rows are holds. ``colors`` (K, N, 4) uint8 RGBA at
    each keyframe. ``labels`` (K,) names each keyframe ("home", a formation name,
    or "land"). Segment k runs from keyframe k to k + 1. ``staggers``: per-drone departure
    and arrival times of the segments that are not flown in lockstep (:class:`Stagger`).
    ``dark`` (K, N) bool or None: True where drone i is parked at keyframe k (left out of
    the formation, in the parking area or on the ground); its LEDs stay off whatever light
    effects the formation layers on (None: every drone takes part everywhere). ``part``
    (K, N) int16 or None: which part of a composite formation drone i forms at keyframe k
    (-1: none), so a part's own light effects reach its drones only.
    """

    times: np.ndarray
    positions: np.ndarray
    colors: np.ndarray
    labels: tuple[str, ...]
    # ---- choreography (issue 15): per-drone timing of some transitions (none: lockstep)
    staggers: tuple[Stagger, ...] = ()
    movements: tuple[Movement, ...] = ()  # formations that move during their hold
    dark: np.ndarray | None = None  # (K, N) bool: parked drones, kept dark
    part: np.ndarray | None = None  # (K, N) int16: part of a composite formation, -1 none

    def movement(self, t: float) -> Movement | None:
        """The movement under way at time ``t`` (s), if any (``t0 <= t < t1``)."""
        for m in self.movements:
            if m.t0 <= t < m.t1:
                return m
        return None

    def moving_segment(self, k: int) -> bool:
        """True when segment ``k`` lies inside a movement (flown by the movement, not a line)."""
        return any(m.k0 <= k < m.k1 for m in self.movements)

    def stagger(self, k: int) -> Stagger | None:
        """The per-drone timing of segment ``k``, or None when it is flown in lockstep."""
        for s in self.staggers:
            if s.k == k:
                return s
        return None

    @property
    def n_drones(self) -> int:
        return int(self.positions.shape[1])

    def segment_label(self, k: int) -> str:
        """Name of segment k (keyframe k to k + 1): ``"a -> b"``, or ``"a"`` when both
        keyframes carry the same label (a hold)."""
        a, b = self.labels[k], self.labels[k + 1]
        return a if a == b else f"{a} -> {b}"

    def segments(self) -> list[tuple[int, float, float, bool]]:
        """(k, t0, t1, is_hold) for every segment k with t1 > t0."""
        out = []
        for k in range(len(self.times) - 1):
            t0, t1 = float(self.times[k]), float(self.times[k + 1])
            if t1 > t0:
                hold = bool(np.array_equal(self.positions[k], self.positions[k + 1]))
                out.append((k, t0, t1, hold))
        return out


# ---- choreography (issue 15): the velocity profiles a Stagger's lines are flown with
EASINGS = ("smooth", "linear", "smooth-in", "smooth-out")
_RAMP = 0.2  # ``linear``: fraction of the window spent on each smooth ramp


def ease(profile: str, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """s, ds/dtau, d2s/dtau2 of ``profile`` at normalised time ``tau`` (clipped to [0, 1]).

    Every profile is rest to rest with continuous acceleration: ``smooth`` the quintic
    10 tau^3 - 15 tau^4 + 6 tau^5; ``smooth-in`` / ``smooth-out`` the quintic of a warped
    time w = (tau + tau^2) / 2 (slow start, brisk arrival) or its mirror; ``linear`` a
    cruise at constant speed with smoothstep ramps in speed over the first and last 20 %.
    """
    tau = np.clip(np.asarray(tau, dtype=np.float64), 0.0, 1.0)
    if profile == "smooth":
        return _quintic(tau)
    if profile == "smooth-in":
        w, dw, ddw = (tau + tau * tau) / 2.0, (1.0 + 2.0 * tau) / 2.0, np.ones_like(tau)
        s, ds, dds = _quintic(w)
        return s, ds * dw, dds * dw * dw + ds * ddw
    if profile == "smooth-out":
        s, ds, dds = ease("smooth-in", 1.0 - tau)
        return 1.0 - s, ds, -dds
    if profile == "linear":
        f = _RAMP
        vmax = 1.0 / (1.0 - f)
        x_in = np.clip(tau / f, 0.0, 1.0)
        x_out = np.clip((1.0 - tau) / f, 0.0, 1.0)
        # ramp-up area f (x^3 - x^4/2), cruise, ramp-down mirrored
        up = f * (x_in**3 - x_in**4 / 2.0)
        down = f * (x_out**3 - x_out**4 / 2.0)
        mid = np.clip(tau - f, 0.0, 1.0 - 2.0 * f)
        s = vmax * np.where(tau >= 1.0 - f, 0.5 * f + (1.0 - 2.0 * f) + (0.5 * f - down), 0.0)
        s = np.where(tau < 1.0 - f, vmax * (up + mid), s)
        v = np.where(tau < f, 3 * x_in**2 - 2 * x_in**3, 1.0)
        v = np.where(tau > 1.0 - f, 3 * x_out**2 - 2 * x_out**3, v)
        a = np.where(tau < f, (6 * x_in - 6 * x_in**2) / f, 0.0)
        a = np.where(tau > 1.0 - f, -(6 * x_out - 6 * x_out**2) / f, a)
        return s, vmax * v, vmax * a
    raise ValueError(f"unknown profile {profile!r} (one of {', '.join(EASINGS)})")


def _quintic(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    s = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
    ds = 30.0 * tau**2 * (1.0 - tau) ** 2
    dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
    return s, ds, dds


def ease_peaks(profile: str) -> tuple[float, float]:
    """Peak ds/dtau and peak |d2s/dtau2| of ``profile`` (sampled finely, rounded up 0.1 %)."""
    tau = np.linspace(0.0, 1.0, 20001)
    _, ds, dds = ease(profile, tau)
    return float(ds.max()) * 1.001, float(np.abs(dds).max()) * 1.001


def stagger_positions(
    x: np.ndarray, g: np.ndarray, st: Stagger, t: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nominal r (N, 3) m, r' m/s, r'' m/s^2 at time ``t`` of a staggered segment whose
    lines run from ``x`` (N, 3) to ``g`` (N, 3)."""
    T = np.maximum(st.arrive - st.depart, 1e-12)
    s, ds, dds = ease(st.profile, (t - st.depart) / T)
    D = g - x
    return x + D * s[:, None], D * (ds / T)[:, None], D * (dds / (T * T))[:, None]


def movement_positions(m: Movement, t: float) -> np.ndarray:
    """Nominal positions (N, 3) m of every drone at time ``t`` (s) of movement ``m``
    (Rodrigues' rotation, vectorised over drones)."""
    u = float(ease(m.ease, np.asarray((t - m.t0) / (m.t1 - m.t0)))[0])
    v = m.base - m.pivot
    th = np.radians(m.degrees * u)
    k = m.axis
    c, s = np.cos(th), np.sin(th)
    rot = v * c + np.cross(k, v) * s + np.outer(v @ k, k) * (1.0 - c)
    p = m.pivot + m.offset * u + (1.0 + (m.scale - 1.0) * u) * rot
    return np.where(m.moving[:, None], p, m.base)


def movement_state(m: Movement, t: float, eps: float = 1e-3) -> tuple[np.ndarray, ...]:
    """r (N, 3) m, r' m/s, r'' m/s^2 of movement ``m`` at ``t`` (central differences of
    :func:`movement_positions`, eps s, taken inside the movement's window)."""
    r = movement_positions(m, t)
    tc = min(max(t, m.t0 + eps), m.t1 - eps) if m.t1 - m.t0 > 2 * eps else t
    a, b, c = (movement_positions(m, tc + d) for d in (-eps, 0.0, eps))
    return r, (c - a) / (2 * eps), (c - 2 * b + a) / (eps * eps)
