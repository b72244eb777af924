"""Reference profiles: the shared time-scaling s(t) of each transition (showc.fly.profiles,
showc.fly.references).

The truth is independent of the module: end conditions and peaks from the quintic's closed
form (and finite differences), the drones' speeds and accelerations recomputed from their
displacements times s' and s'' on a dense grid against the ``Limits`` themselves, and the
physical lower bound on any window (the bang-bang trapezoid) written out by hand.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from showc.fly.profiles import (
    QUINTIC_PEAK_ACCEL,
    QUINTIC_PEAK_RATE,
    Profile,
    RateBounds,
    design_profile,
    rate_bounds,
    shortest_duration,
)
from showc.fly.references import plan_references
from showc.fly.settings import ReferenceSettings
from showc.show import FlightPlan, Limits

LIMITS = Limits()  # 8 m/s horizontal, 3 up, 2 down, 4 m/s^2
SLOW = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def dense(p: Profile, samples: int = 100_001) -> tuple[np.ndarray, ...]:
    t = np.linspace(p.t0, p.t1, samples)
    return (t, *p(t))


def trapezoid_time(rate: float, accel: float) -> float:
    """Hand-written lower bound: the fastest rest-to-rest s: 0 -> 1 with s' <= rate,
    |s''| <= accel is bang-bang (triangle when the speed bound is never reached)."""
    if rate * rate >= accel:
        return 2.0 / math.sqrt(accel)
    return 1.0 / rate + rate / accel


def quintic_time(b: RateBounds) -> float:
    """The shortest window in which the quintic fits: its peaks 1.875 / T and 5.7735 / T^2."""
    return max(15 / 8 / b.max_rate, math.sqrt(10 / math.sqrt(3) / b.accel))


def assert_rest_to_rest(p: Profile, tol: float = 0.0) -> None:
    for t, s_end in ((p.t0, 0.0), (p.t1, 1.0)):
        s, ds, dds = p.at(t)
        assert abs(s - s_end) <= tol and abs(ds) <= tol and abs(dds) <= tol, (t, s, ds, dds)
        arr = tuple(float(x) for x in p(t))
        assert arr == pytest.approx((s, ds, dds), abs=1e-15)  # scalar and array paths agree


def assert_within(p: Profile, b: RateBounds, overshoot: float = 0.01) -> None:
    """0 <= s <= 1 never going back, |s''| <= the acceleration bound, s' <= every rate bound
    at the knots and piece midpoints (where the NLP constrains it) and within ``overshoot``
    (relative) between them: the documented sub-percent overshoot of a quadratic piece."""
    _, s, ds, dds = dense(p)
    assert ds.min() >= -1e-12
    assert s.min() >= -1e-12 and s.max() <= 1 + 1e-12
    assert np.abs(dds).max() <= b.accel * (1 + 1e-4)  # linear per piece: extremes at knots
    assert ds.max() <= b.max_rate * (1 + overshoot)
    if p.kind == "nlp":
        tau = np.concatenate([p.knots, (p.knots[:-1] + p.knots[1:]) / 2])
        assert p(p.t0 + tau * p.duration)[1].max() <= b.max_rate * (1 + 1e-6)


# --------------------------------------------------------------------------- quintic


@given(t0=st.floats(0.0, 500.0), duration=st.floats(0.05, 300.0))
def test_quintic_is_rest_to_rest_exactly(t0, duration):
    p = Profile(t0, t0 + duration)
    T = p.duration  # the duration the profile sees, after rounding of t0 + duration
    assert_rest_to_rest(p, tol=1e-15 / min(1.0, T * T))
    # Clamped outside its window.
    assert p.at(t0 - 1.0) == (0.0, 0.0, 0.0)
    assert p.at(p.t1 + 1.0)[0] == 1.0


@pytest.mark.parametrize("duration", [0.5, 7.0, 40.0])
def test_quintic_peaks_and_derivatives(duration):
    p = Profile(3.0, 3.0 + duration)
    t, s, ds, dds = dense(p)
    assert ds.max() == pytest.approx(QUINTIC_PEAK_RATE / duration, rel=1e-8)
    assert np.abs(dds).max() == pytest.approx(QUINTIC_PEAK_ACCEL / duration**2, rel=1e-8)
    assert QUINTIC_PEAK_RATE == 15 / 8 and QUINTIC_PEAK_ACCEL == pytest.approx(10 / 3**0.5)
    # The derivatives are those of s (central differences, independent of the closed forms).
    h = t[1] - t[0]
    assert np.abs(np.gradient(s, h) - ds)[1:-1].max() <= 1e-6 / duration
    assert np.abs(np.gradient(ds, h) - dds)[1:-1].max() <= 1e-6 / duration**2
    assert np.all(np.diff(s) >= 0)


def test_design_profile_is_the_quintic_when_it_fits_and_none_for_an_empty_window():
    b = rate_bounds(np.zeros((1, 3)), np.array([[10.0, 0.0, 0.0]]), LIMITS)
    t_fit = quintic_time(b)
    assert design_profile(0.0, t_fit * 1.001, b).kind == "quintic"
    assert design_profile(0.0, t_fit * 0.95, b).kind == "nlp"  # quintic too fast: NLP
    assert design_profile(5.0, 5.0, b) is None
    assert design_profile(5.0, 4.0, b) is None


# --------------------------------------------------------------------------- rate bounds


@settings(max_examples=60, deadline=None)
@given(
    disp=st.lists(
        st.tuples(*[st.integers(-200_000, 200_000)] * 3), min_size=1, max_size=8
    ),  # mm: a displacement of 1e-300 m would overflow limit / distance
)
def test_rate_bounds_make_the_worst_drone_reach_each_limit(disp):
    """With s' at a bound, every drone is within that limit and the worst one is on it."""
    d = np.asarray(disp, dtype=float) / 1000.0
    start = np.full_like(d, 7.0)
    b = rate_bounds(start, start + d, LIMITS)
    per_drone = {
        "max_speed_xy": np.hypot(d[:, 0], d[:, 1]),
        "max_speed_up": np.maximum(d[:, 2], 0.0),
        "max_speed_down": np.maximum(-d[:, 2], 0.0),
    }
    for name, dist in per_drone.items():
        lim = getattr(LIMITS, name)
        if dist.max() == 0.0:
            assert b.rate[name] == math.inf
            continue
        speeds = dist * b.rate[name]
        assert speeds.max() == pytest.approx(lim, rel=1e-12)
        assert np.all(speeds <= lim * (1 + 1e-12))
    total = np.linalg.norm(d, axis=1)
    if total.max() > 0.0:
        assert (total * b.accel).max() == pytest.approx(LIMITS.max_acceleration, rel=1e-12)
    assert b.max_rate == min(b.rate.values())


# --------------------------------------------------------------------------- NLP profiles


@SLOW
@given(
    dx=st.floats(20.0, 150.0),
    dz=st.floats(-60.0, 60.0),
    frac=st.floats(0.02, 0.95),
)
def test_nlp_profile_flies_every_drone_within_its_limits(dx, dz, frac):
    """A window shorter than the quintic needs but not impossible: the NLP profile, designed
    within the pipeline's last margin, is rest-to-rest and keeps every drone's horizontal
    speed, climb, descent and acceleration within the limits (per drone, dense grid)."""
    start = np.array([[0.0, 0.0, 30.0], [5.0, 0.0, 30.0], [0.0, 5.0, 30.0]])
    goal = start + np.array([[dx, 0.0, 0.0], [0.0, 0.0, abs(dz)], [0.3 * dx, 0.0, -abs(dz) / 2]])
    b = rate_bounds(start, goal, LIMITS).scaled(*ReferenceSettings().margins[-1])
    lo, hi = trapezoid_time(b.max_rate, b.accel), quintic_time(b)
    T = lo * 1.1 + frac * (hi - lo * 1.1)
    p = design_profile(0.0, T, b)
    assert p is not None and p.kind == "nlp"
    assert_rest_to_rest(p, tol=1e-9)
    assert_within(p, b)
    # Per drone, in m/s and m/s^2, against the limits themselves.
    _, _, ds, dds = dense(p, 20_001)
    d = goal - start
    tol = 1 + 1e-9
    assert (np.hypot(d[:, 0], d[:, 1])[:, None] * ds).max() <= LIMITS.max_speed_xy * tol
    assert (np.maximum(d[:, 2], 0)[:, None] * ds).max() <= LIMITS.max_speed_up * tol
    assert (np.maximum(-d[:, 2], 0)[:, None] * ds).max() <= LIMITS.max_speed_down * tol
    acc = np.linalg.norm(d, axis=1)[:, None] * np.abs(dds)
    assert acc.max() <= LIMITS.max_acceleration * tol


def test_nlp_profile_has_no_overshoot_between_knots():
    # Speed-dominated, near the minimum duration: the profile's quadratic pieces of s' peak
    # between knots. Bounding the middle Bezier control point of each piece bounds the whole
    # piece (a midpoint bound let it overshoot by 0.51 % at 13.109 s, 1.049 x bang-bang).
    b = RateBounds({"max_speed_xy": 0.08}, 0.08**2 * 1e5)
    for T in (13.1087248359375, shortest_duration(b), 15.0):
        p = design_profile(0.0, T, b)
        assert p is not None and p.kind == "nlp"
        _, _, ds, _ = dense(p, 400_001)
        assert ds.max() <= b.max_rate * (1 + 1e-6), T


def test_nlp_profile_is_smooth_across_its_knots():
    b = RateBounds({"max_speed_xy": 0.08}, 0.04)
    p = design_profile(0.0, 20.0, b)
    assert p.kind == "nlp" and len(p.jerk) == 48
    knots = p.knots[1:-1] * p.duration
    before, after = np.array(p(knots - 1e-9)), np.array(p(knots + 1e-9))
    assert np.abs(before - after).max() <= 1e-8  # s, s' and s'' continuous (jerk jumps)
    assert_within(p, b)


def test_scalar_path_equals_array_path_everywhere():
    # The simulator evaluates profiles with ``at`` (scalar, every step); reports and tests
    # with ``__call__`` (arrays): both must agree inside and outside the window (to an ulp:
    # Python's and numpy's powers may round differently).
    nlp = design_profile(2.0, 22.0, RateBounds({"max_speed_xy": 0.08}, 0.04))
    assert nlp is not None and nlp.kind == "nlp"
    for p in (Profile(2.0, 9.5), nlp, Profile(3.0, 3.0)):
        t = np.linspace(0.0, 25.0, 2001)
        arrays = np.stack(p(t), axis=1)
        scalars = np.array([p.at(float(x)) for x in t])
        np.testing.assert_allclose(arrays, scalars, rtol=1e-15, atol=1e-15, err_msg=p.kind)


# --------------------------------------------------------------------------- shortest duration

CASES = {
    "speed-limited": RateBounds({"max_speed_xy": 0.08, "max_speed_up": 0.1}, 0.04),
    "acceleration-limited": RateBounds({"max_speed_xy": 1.0}, 0.04),
    "speed-dominated": RateBounds({"max_speed_xy": 0.08}, 100.0),
}


@functools.cache
def tmin_of(name: str) -> float:
    return shortest_duration(CASES[name])


@pytest.mark.parametrize("name", CASES)
def test_shortest_duration_is_a_lower_bound_that_fits(name):
    b = CASES[name]
    tmin = tmin_of(name)
    # Never below the physics: no rest-to-rest profile beats bang-bang...
    bang = trapezoid_time(b.max_rate, b.accel)
    assert bang <= tmin <= quintic_time(b) * (1 + 1e-12)
    assert design_profile(0.0, bang * 0.999, b) is None
    # ... a shorter window is infeasible, and at the found one a profile fits the bounds.
    assert design_profile(0.0, tmin * 0.99, b) is None
    p = design_profile(0.0, tmin, b)
    assert p is not None
    assert_rest_to_rest(p, tol=1e-9)
    assert_within(p, b)


def test_shortest_duration_is_deterministic():
    assert shortest_duration(CASES["acceleration-limited"]) == tmin_of("acceleration-limited")


def test_shortest_duration_of_no_motion_is_zero():
    assert shortest_duration(rate_bounds(np.ones((3, 3)), np.ones((3, 3)), LIMITS)) == 0.0


def test_design_profile_is_deterministic():
    b = CASES["speed-limited"]
    p, q = design_profile(1.0, 19.0, b), design_profile(1.0, 19.0, b)
    assert p.kind == q.kind == "nlp"
    for a, c in ((p.knots, q.knots), (p.state, q.state), (p.jerk, q.jerk)):
        assert a.tobytes() == c.tobytes()


# --------------------------------------------------------------------------- plan_references


def plan_with_a_rushed_transition() -> FlightPlan:
    """home -> up (20 s for 30 m: fits) -> hold -> over (4 s for 60 m: cannot) -> land."""
    n = 3
    home = np.column_stack([np.arange(n) * 3.0, np.zeros(n), np.zeros(n)])
    up = home + [0.0, 0.0, 30.0]
    over = up + [60.0, 0.0, 0.0]
    cols = np.full((6, n, 4), 255, dtype=np.uint8)
    return FlightPlan(
        times=np.array([0.0, 20.0, 24.0, 28.0, 28.0, 80.0]),
        positions=np.stack([home, up, up, over, over + [0.0, 5.0, 0.0], home]),
        colors=cols,
        labels=("home", "up", "up", "over", "jump", "land"),
    )


@functools.cache
def references_once():
    return plan_references(plan_with_a_rushed_transition(), LIMITS)


def test_plan_references_profiles_moves_and_reports_what_cannot_fit():
    plan = plan_with_a_rushed_transition()
    refs, findings = references_once()
    assert [r.k for r in refs] == [0, 2, 4]  # the hold (1) and the zero-length jump (3) skipped
    by_k = {r.k: r for r in refs}
    assert by_k[0].feasible and by_k[4].feasible
    for r in (by_k[0], by_k[4]):  # feasible: the profile spans its window, within the margins
        assert (r.profile.t0, r.profile.t1) == (plan.times[r.k], plan.times[r.k + 1])
        assert r.min_duration <= r.profile.duration
        full = rate_bounds(plan.positions[r.k], plan.positions[r.k + 1], LIMITS)
        assert_within(r.profile, full.scaled(*ReferenceSettings().margins[-1]))
        assert_rest_to_rest(r.profile, tol=1e-9)
    rushed = by_k[2]
    assert not rushed.feasible and rushed.profile.kind == "quintic"  # flown anyway, reported
    assert (rushed.profile.t0, rushed.profile.t1) == (24.0, 28.0)
    last = rate_bounds(plan.positions[2], plan.positions[3], LIMITS).scaled(
        *ReferenceSettings().margins[-1]
    )
    assert rushed.min_duration > 4.0  # the shortest window that fits (to 0.5 %)
    assert design_profile(0.0, rushed.min_duration, last) is not None
    assert design_profile(0.0, rushed.min_duration * 0.99, last) is None
    # 60 m in 4 s with the quintic: peak 60 * 1.875 / 4 = 28.1 m/s, 60 * 5.77 / 16 = 21.7 m/s^2.
    rushed_findings = [f for f in findings if f.where == "up -> over"]
    # One finding per transition, under the limit that binds (here acceleration: at 4 m/s^2 a
    # 60 m rest-to-rest move needs 2 sqrt(60 / 4) = 7.75 s, at 8 m/s it would need 7.5 s).
    assert len(rushed_findings) == 1
    acc = rushed_findings[0]
    assert acc.check == "max_acceleration" and acc.planning
    assert acc.value == pytest.approx(60 * QUINTIC_PEAK_ACCEL / 16)
    assert acc.limit == LIMITS.max_acceleration and (acc.time, acc.end) == (24.0, 28.0)
    assert "too short" in acc.message and "max_acceleration" in acc.message
    # The zero-length move is named too.
    jump = [f for f in findings if f.where == "over -> jump"]
    assert len(jump) == 1 and "has no time" in jump[0].message
    assert len(findings) == 2


def test_plan_references_is_deterministic():
    r1, f1 = references_once()
    r2, f2 = plan_references(plan_with_a_rushed_transition(), LIMITS)
    assert f1 == f2
    assert [(r.k, r.feasible, r.min_duration, r.profile.kind) for r in r1] == [
        (r.k, r.feasible, r.min_duration, r.profile.kind) for r in r2
    ]
    for a, b in zip(r1, r2, strict=True):
        for x, y in ((a.profile.state, b.profile.state), (a.profile.jerk, b.profile.jerk)):
            assert (x is None and y is None) or x.tobytes() == y.tobytes()


def test_hopeless_transition_gets_a_closed_form_duration_without_a_search(monkeypatch):
    """A window far below the bang-bang bound is not searched (each NLP solve ~0.5 s): the
    quintic's closed form is returned, and a profile does fit in it."""
    import math

    from showc.fly import references
    from showc.fly.profiles import QUINTIC_PEAK_ACCEL, QUINTIC_PEAK_RATE, RateBounds

    def boom(*a, **k):
        raise AssertionError("searched")

    monkeypatch.setattr(references, "shortest_duration", boom)
    b = RateBounds({"max_speed_xy": 8.0 / 90000.0}, 4.0 / 90000.0)
    t = references.bounded_shortest(b, 2.0, 48)
    assert t == max(QUINTIC_PEAK_RATE / b.max_rate, math.sqrt(QUINTIC_PEAK_ACCEL / b.accel))
    assert design_profile(0.0, t * 1.0001, b) is not None
