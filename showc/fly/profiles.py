"""Time-scaling profiles s(t): one shared by every drone of a transition.

Every drone flies the straight line from its keyframe position ``x_i`` to the next one
``g_i`` with the same profile: ``r_i(t) = x_i + (g_i - x_i) s(t)``, ``s(t0) = 0``,
``s(t1) = 1``, ``s'`` and ``s''`` zero at both ends. Drone i's speed along the line is
``|g_i - x_i| s'(t)`` and its acceleration ``|g_i - x_i| s''(t)``, so each limit bounds
``s'`` or ``|s''|`` by the drone with the largest (horizontal, up, down, total)
displacement (``rate_bounds``). The profile is the minimum-jerk quintic when that fits
(it is the unconstrained optimum), otherwise a minimum-jerk profile with
piecewise-constant jerk designed by a small NLP (casadi Opti + ipopt) subject to the
bounds (``design_profile``); ``shortest_duration`` is the shortest window one fits in.
Units: s, 1/s, 1/s^2 (s is dimensionless).
"""

from __future__ import annotations

import bisect
import contextlib
import functools
import math
import signal
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from showc.model import Limits

# Peak |s'| and |s''| of the quintic 10t^3 - 15t^4 + 6t^5 on t in [0, 1].
QUINTIC_PEAK_RATE = 1.875
QUINTIC_PEAK_ACCEL = 10.0 / math.sqrt(3.0)


@dataclass(frozen=True)
class Profile:
    """A time-scaling s(t) on [t0, t1] (s).

    ``kind`` is ``"quintic"`` (closed form) or ``"nlp"`` (piecewise-constant jerk in
    normalised time tau = (t - t0) / (t1 - t0): ``knots`` (M+1,) tau, ``state`` (M+1, 3)
    holding s, ds/dtau, d2s/dtau2 at the knots, ``jerk`` (M,) d3s/dtau3 per piece).
    """

    t0: float
    t1: float
    kind: str = "quintic"
    knots: np.ndarray | None = None
    state: np.ndarray | None = None
    jerk: np.ndarray | None = None

    @property
    def duration(self) -> float:
        return self.t1 - self.t0

    def at(self, t: float) -> tuple[float, float, float]:
        """Scalar ``self(t)`` without array overhead (the simulator calls it every step)."""
        T = self.t1 - self.t0
        if T <= 0.0:
            return (1.0 if t >= self.t0 else 0.0), 0.0, 0.0
        tau = min(max((t - self.t0) / T, 0.0), 1.0)
        if self.kind == "quintic":
            s, ds, dds = _quintic(tau)
        else:
            assert self.knots is not None and self.state is not None and self.jerk is not None
            m = min(max(bisect.bisect_right(self._knots_list, tau) - 1, 0), len(self.jerk) - 1)
            s0, v0, a0 = self._state_list[m]
            s, ds, dds = _piece(tau - self._knots_list[m], s0, v0, a0, self._jerk_list[m])
        return s, ds / T, dds / (T * T)

    @functools.cached_property
    def _knots_list(self) -> list[float]:
        return [float(x) for x in self.knots]  # type: ignore[union-attr]

    @functools.cached_property
    def _state_list(self) -> list[tuple[float, float, float]]:
        return [tuple(map(float, r)) for r in self.state]  # type: ignore[union-attr,misc]

    @functools.cached_property
    def _jerk_list(self) -> list[float]:
        return [float(x) for x in self.jerk]  # type: ignore[union-attr]

    def __call__(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """s, s' (1/s), s'' (1/s^2) at show time(s) ``t``; clamped outside [t0, t1]."""
        T = self.duration
        t = np.asarray(t, dtype=float)
        if T <= 0.0:
            one = np.ones_like(t)
            return np.where(t >= self.t0, one, 0.0 * one), 0.0 * one, 0.0 * one
        tau = np.clip((t - self.t0) / T, 0.0, 1.0)
        if self.kind == "quintic":
            s, ds, dds = _quintic(tau)
        else:
            assert self.knots is not None and self.state is not None and self.jerk is not None
            m = np.clip(np.searchsorted(self.knots, tau, side="right") - 1, 0, len(self.jerk) - 1)
            s0, v0, a0 = self.state[m, 0], self.state[m, 1], self.state[m, 2]
            s, ds, dds = _piece(tau - self.knots[m], s0, v0, a0, self.jerk[m])
        return s, ds / T, dds / (T * T)


Num = TypeVar("Num", float, np.ndarray)


def _quintic(tau: Num) -> tuple[Num, Num, Num]:
    """s, ds/dtau, d2s/dtau2 of the quintic 10 tau^3 - 15 tau^4 + 6 tau^5 (scalar or array)."""
    s = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
    ds = 30.0 * tau**2 * (1.0 - tau) ** 2
    dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
    return s, ds, dds


def _piece(h: Num, s0: Num, v0: Num, a0: Num, j: Num) -> tuple[Num, Num, Num]:
    """s, ds/dtau, d2s/dtau2 at h into a constant-jerk piece starting at (s0, v0, a0)."""
    s = s0 + h * (v0 + h * (a0 / 2.0 + h * j / 6.0))
    ds = v0 + h * (a0 + h * j / 2.0)
    dds = a0 + h * j
    return s, ds, dds


@dataclass(frozen=True)
class RateBounds:
    """Bounds on the shared profile from every drone's limits (``inf`` when unbounded).

    ``rate`` bounds s' (1/s) per speed limit name; ``accel`` bounds |s''| (1/s^2).
    """

    rate: dict[str, float]
    accel: float

    def scaled(self, speed: float, accel: float) -> RateBounds:
        return RateBounds({k: v * speed for k, v in self.rate.items()}, self.accel * accel)

    @property
    def max_rate(self) -> float:
        return min(self.rate.values())


def rate_bounds(start: np.ndarray, goal: np.ndarray, limits: Limits) -> RateBounds:
    """Bounds on s' and |s''| for straight lines start (N, 3) -> goal (N, 3), m."""
    disp = np.asarray(goal, float) - np.asarray(start, float)
    if disp.size == 0:
        return RateBounds({"max_speed_xy": math.inf}, math.inf)
    xy = float(np.max(np.hypot(disp[:, 0], disp[:, 1])))
    up = float(np.max(disp[:, 2], initial=0.0))
    down = float(np.max(-disp[:, 2], initial=0.0))
    total = float(np.max(np.linalg.norm(disp, axis=1)))

    def bound(limit: float, dist: float) -> float:
        return limit / dist if dist > 0.0 else math.inf

    return RateBounds(
        {
            "max_speed_xy": bound(limits.max_speed_xy, xy),
            "max_speed_up": bound(limits.max_speed_up, up),
            "max_speed_down": bound(limits.max_speed_down, down),
        },
        bound(limits.max_acceleration, total),
    )


def bang_bang_duration(rate: float, accel: float) -> float:
    """Shortest time (s) to go from s = 0 to 1 at rest with s' <= rate, |s''| <= accel.

    The acceleration-limited trapezoid; a smooth profile needs slightly longer.
    """
    if math.isinf(rate) and math.isinf(accel):
        return 0.0
    if not (rate > 0.0 and accel > 0.0):  # an infinite (overflowed) distance: never
        return math.inf
    if math.isinf(accel):
        return 1.0 / rate
    if rate * rate >= accel:  # triangle: the speed bound is never reached
        return 2.0 / math.sqrt(accel)
    return 1.0 / rate + rate / accel


def _quintic_fits(T: float, bounds: RateBounds) -> bool:
    return QUINTIC_PEAK_RATE / T <= bounds.max_rate * (1 + 1e-12) and QUINTIC_PEAK_ACCEL / (
        T * T
    ) <= bounds.accel * (1 + 1e-12)


def _solve_nlp(
    T: float, bounds: RateBounds, intervals: int
) -> tuple[np.ndarray, np.ndarray] | None:
    """Minimum-jerk piecewise-constant-jerk profile on [0, 1] in tau; None if infeasible.

    Returns (state (M+1, 3), jerk (M,)) in normalised time. Limits in real time become
    ds/dtau <= rate * T and |d2s/dtau2| <= accel * T^2.
    """
    import casadi as ca  # deferred: only transitions whose limits bind pay the import

    M = intervals
    h = 1.0 / M
    vmax = bounds.max_rate * T
    amax = bounds.accel * T * T
    opti = ca.Opti()
    X = opti.variable(3, M + 1)  # s, v, a at knots
    J = opti.variable(1, M)
    opti.minimize(ca.sumsqr(J) * h)
    s, v, a = X[0, :], X[1, :], X[2, :]
    opti.subject_to(s[:-1] + v[:-1] * h + a[:-1] * h**2 / 2 + J * h**3 / 6 == s[1:])
    opti.subject_to(v[:-1] + a[:-1] * h + J * h**2 / 2 == v[1:])
    opti.subject_to(a[:-1] + J * h == a[1:])
    opti.subject_to(X[:, 0] == ca.DM([0.0, 0.0, 0.0]))
    opti.subject_to(X[:, M] == ca.DM([1.0, 0.0, 0.0]))
    opti.subject_to(opti.bounded(0.0, v, vmax) if math.isfinite(vmax) else v >= 0.0)
    if math.isfinite(vmax):
        # Within a piece v is quadratic, with Bezier control points v_k, v_k + a_k h / 2 and
        # v_(k+1): it never exceeds the largest of them, so bounding the middle one bounds
        # the whole piece (a bound at the midpoint only let it overshoot by ~0.5 %).
        opti.subject_to(v[:-1] + a[:-1] * h / 2 <= vmax)
    if math.isfinite(amax):
        opti.subject_to(opti.bounded(-amax, a, amax))
    # Warm start: the quintic.
    tau = np.linspace(0.0, 1.0, M + 1)
    opti.set_initial(X[0, :], tau**3 * (10 - 15 * tau + 6 * tau**2))
    opti.set_initial(X[1, :], 30 * tau**2 * (1 - tau) ** 2)
    opti.set_initial(X[2, :], 60 * tau * (1 - tau) * (1 - 2 * tau))
    opti.solver(
        "ipopt",
        {"print_time": False},
        {"print_level": 0, "sb": "yes", "max_iter": 200, "tol": 1e-10},
    )
    try:
        with _interrupts_kept():
            sol = opti.solve()
    except RuntimeError:
        return None
    state = np.asarray(sol.value(X), dtype=float).T.reshape(M + 1, 3)
    jerk = np.asarray(sol.value(J), dtype=float).reshape(M)
    # Rebuild the states from the jerk exactly so evaluation is self-consistent.
    state = _integrate_jerk(jerk, h)
    if abs(state[-1, 0] - 1.0) > 1e-6 or abs(state[-1, 1]) > 1e-6:
        return None
    ok_rate = np.max(state[:, 1]) <= vmax * (1 + 1e-4) + 1e-9
    ok_acc = np.max(np.abs(state[:, 2])) <= amax * (1 + 1e-4) + 1e-9
    if not (ok_rate and ok_acc):
        return None
    return state, jerk


@contextlib.contextmanager
def _interrupts_kept() -> Iterator[None]:
    """Re-raise a Ctrl-C that CasADi swallows.

    During a solve CasADi polls Python's signal handlers and catches the KeyboardInterrupt
    they raise, ending ipopt with 'NonIpopt_Exception_Thrown' — which reads as an infeasible
    profile, so an interrupted compile went on and wrote its output. A handler that notes
    the signal lets us raise it again once the solve has returned (main thread only, and
    only when Python's default handler is in place).
    """
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield
        return
    hit = []

    def note(signum: int, frame: Any) -> None:
        hit.append(signum)
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, note)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        if hit:
            raise KeyboardInterrupt


def _integrate_jerk(jerk: np.ndarray, h: float) -> np.ndarray:
    state = np.zeros((len(jerk) + 1, 3))
    for m, j in enumerate(jerk):  # loop over profile pieces (~50), not drones
        s, v, a = state[m]
        state[m + 1] = (
            s + v * h + a * h * h / 2 + j * h**3 / 6,
            v + a * h + j * h * h / 2,
            a + j * h,
        )
    return state


def design_profile(
    t0: float, t1: float, bounds: RateBounds, *, intervals: int = 48
) -> Profile | None:
    """The minimum-jerk profile on [t0, t1] within ``bounds``, or None if none fits."""
    T = t1 - t0
    if T <= 0.0:
        return None
    if _quintic_fits(T, bounds):
        return Profile(t0, t1, "quintic")
    if T < bang_bang_duration(bounds.max_rate, bounds.accel):
        return None
    res = _solve_nlp(T, bounds, intervals)
    if res is None:
        return None
    state, jerk = res
    return Profile(t0, t1, "nlp", np.linspace(0.0, 1.0, intervals + 1), state, jerk)


def shortest_duration(bounds: RateBounds, *, intervals: int = 48) -> float:
    """Shortest window (s) in which ``design_profile`` succeeds (to ~0.5 %).

    Starts from the bang-bang lower bound, grows 5 % at a time until a profile fits, then
    bisects. Only called for transitions that do not fit (a few NLP solves each)."""
    lo = bang_bang_duration(bounds.max_rate, bounds.accel)
    if lo <= 0.0:
        return 0.0
    start = lo
    hi = lo * 1.02
    while design_profile(0.0, hi, bounds, intervals=intervals) is None:
        lo = hi
        hi *= 1.05
        if hi > start * 2.5:  # the quintic always fits by then
            break
    while hi - lo > 0.005 * hi:
        mid = 0.5 * (lo + hi)
        if design_profile(0.0, mid, bounds, intervals=intervals) is None:
            lo = mid
        else:
            hi = mid
    return hi
