"""Simulator: time grid, limits respected on small plans, findings, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.distance import pdist

from showc.assign import assign
from showc.fly.findings import landing_findings
from showc.fly.gains import keyframe_spacings
from showc.fly.profiles import Profile, RateBounds, design_profile
from showc.fly.references import plan_references
from showc.fly.simulate import export_times, simulate, step_grid
from showc.show import ControllerParams, FlightPlan, HomeGrid, Limits
from showc.verify import verify


def circle(n: int, radius: float, center=(0.0, 0.0, 30.0)) -> np.ndarray:
    a = np.arange(n) * 2 * np.pi / n
    c = np.asarray(center)
    return np.stack([c[0] + radius * np.cos(a), np.full(n, c[1]), c[2] + radius * np.sin(a)], 1)


def make_plan(n=16, at=20.0, hold=5.0, back=20.0, radius=None, alt=30.0) -> FlightPlan:
    home = HomeGrid().positions(n)
    radius = radius or max(5.0, 3.0 * n / (2 * np.pi))
    targets = circle(n, radius, (0.0, 0.0, alt))
    g = targets[assign(home, targets).perm]
    times = np.array([0.0, at, at + hold, at + hold + back])
    return FlightPlan(
        times,
        np.stack([home, g, g, home]),
        np.zeros((4, n, 4), np.uint8),
        ("home", "ring", "ring", "land"),
    )


def fly(plan, limits=None, params=None, dt=0.05, rate=10.0):
    return simulate(
        plan,
        limits=limits or Limits(),
        params=params or ControllerParams(),
        timestep=dt,
        export_rate=rate,
    )


def on_schedule(flight, plan, limits=None) -> bool:
    """The verifier's arrival, hold and land checks of the recording all pass."""
    rep = verify(flight.times, flight.positions, limits=limits or Limits(), plan=plan)
    return all(rep.check(name).passed for name in ("arrival", "hold", "land"))


def check_limits(times, pos, limits):
    """Worst values of each limit measured on the exported straight-segment trajectory."""
    dt = np.diff(times)[:, None]
    vel = np.diff(pos, axis=0) / dt[..., None]
    acc = np.diff(vel, axis=0) / (0.5 * (dt[1:] + dt[:-1]))[..., None]
    sep = min(pdist(p).min() for p in pos)
    return {
        "max_speed_xy": np.hypot(vel[..., 0], vel[..., 1]).max(),
        "max_speed_up": vel[..., 2].max(),
        "max_speed_down": (-vel[..., 2]).max(),
        "max_acceleration": np.linalg.norm(acc, axis=2).max(),
        "min_separation": sep,
    }


@given(land=st.floats(0.05, 100.0), rate=st.sampled_from([1.0, 7.0, 10.0, 24.0, 30.0]))
@settings(max_examples=80, deadline=None)
def test_export_grid_contract(land, rate):
    t = export_times(land, rate)
    assert t[0] == 0.0 and t[-1] == land
    k = math.floor(land * rate + 1e-9)
    on_grid = t[: k + 1] if t[min(k, len(t) - 1)] == k / rate else t[:k]
    assert np.array_equal(on_grid, np.arange(len(on_grid)) / rate)
    assert np.all(np.diff(t) > 0)
    assert len(t) in (k + 1, k + 2)


@given(
    bps=st.lists(st.floats(0.0, 50.0), min_size=2, max_size=8, unique=True),
    dt=st.floats(0.01, 1.0),
)
@settings(max_examples=60, deadline=None)
def test_step_grid_hits_breakpoints_with_short_steps(bps, dt):
    bp = np.sort(np.asarray(bps))
    if np.min(np.diff(bp)) < 1e-6:
        return
    ends = step_grid(bp, dt)
    steps = np.diff(np.concatenate([[bp[0]], ends]))
    assert np.all(steps <= dt * (1 + 1e-9)) and np.all(steps > 0)
    assert all(np.any(ends == b) for b in bp[1:])


def test_profiles_within_bounds_and_boundary_conditions():
    b = RateBounds({"max_speed_xy": 0.2}, 0.2)
    for T in (7.0, 8.0, 20.0):
        prof = design_profile(0.0, T, b)
        assert prof is not None
        t = np.linspace(0, T, 4001)
        s, sd, sdd = prof(t)
        assert s[0] == pytest.approx(0, abs=1e-12) and s[-1] == pytest.approx(1, abs=1e-9)
        assert sd[0] == pytest.approx(0, abs=1e-9) and sd[-1] == pytest.approx(0, abs=1e-6)
        assert sd.max() <= 0.2 * 1.001 and np.abs(sdd).max() <= 0.2 * 1.001
        assert np.all(np.diff(s) >= -1e-12)  # monotone: no drone backs up
    assert design_profile(0.0, 5.0, b) is None  # faster than the bang-bang bound


def test_small_plan_flies_within_limits_and_arrives():
    plan = make_plan(16)
    lim = Limits()
    flight = fly(plan, lim)
    assert flight.positions.shape == (451, 16, 3)
    assert np.array_equal(flight.times, np.arange(451) / 10.0)
    assert flight.findings == ()
    worst = check_limits(flight.times, flight.positions, lim)
    assert worst["max_speed_xy"] <= lim.max_speed_xy
    assert worst["max_speed_up"] <= lim.max_speed_up
    assert worst["max_speed_down"] <= lim.max_speed_down
    assert worst["max_acceleration"] <= lim.max_acceleration
    assert worst["min_separation"] >= lim.min_separation
    for k in (1, 2, 3):
        i = int(np.flatnonzero(flight.times == plan.times[k])[0])
        assert np.linalg.norm(flight.positions[i] - plan.positions[k], axis=1).max() <= 0.1
    s = flight.stats
    for key in ("k1", "k2", "b", "rho_min", "d", "delta", "steps", "min_distance"):
        assert key in s and np.isfinite(s[key])
    assert s["rho_min"] == lim.min_separation
    # d sits between rho_min and spacing / sqrt(2) (home grid 3 m, ring spacing ~3 m).
    spacing = min(sp for _, sp in keyframe_spacings(plan))
    assert lim.min_separation < s["d"] < spacing / math.sqrt(2)


def test_simulation_is_deterministic():
    plan = make_plan(12, at=12.0, hold=0.0, back=14.0)
    a, b = fly(plan), fly(plan)
    assert np.array_equal(a.positions, b.positions)
    assert a.findings == b.findings


def test_auto_gains_come_from_the_riccati_design():
    flight = fly(
        make_plan(9, at=15.0, hold=2.0, back=15.0), params=ControllerParams(k1=None, k2=None)
    )
    assert flight.stats["k1"] == pytest.approx(1 / math.sqrt(2))
    assert flight.stats["k2"] == pytest.approx(math.sqrt((math.sqrt(2) + 1) / 2))
    assert flight.stats["auto_gains"] == 1.0
    assert flight.stats["riccati_max_eigenvalue"] == pytest.approx(-1.0)  # -Q, Q = I


def test_off_grid_landing_gets_a_final_frame_and_odd_timestep():
    plan = make_plan(9, at=15.03, hold=2.0, back=16.0)
    flight = fly(plan, dt=0.07, rate=7.0)
    assert flight.times[-1] == pytest.approx(33.03)
    assert flight.times[-1] == plan.times[-1]
    assert np.allclose(flight.times[:-1], np.arange(len(flight.times) - 1) / 7.0, rtol=0, atol=0)
    assert on_schedule(flight, plan)


def test_too_short_transition_is_reported_with_shortest_duration_and_flown():
    plan = make_plan(16, at=4.0, hold=2.0, back=20.0)
    flight = fly(plan)
    timing = [f for f in flight.findings if f.where == "home -> ring"]
    assert timing and {f.check for f in timing} <= {
        "max_speed_xy",
        "max_speed_up",
        "max_speed_down",
        "max_acceleration",
    }
    assert "max_speed_up" in {f.check for f in timing}  # 30 m climb in 4 s at 3 m/s
    refs, _ = plan_references(plan, Limits())
    first = next(r for r in refs if r.k == 0)
    assert not first.feasible and first.min_duration > 10.0  # 30 m at 3 m/s takes > 10 s
    # One finding for the transition, the shortest window rounded up to 0.01 s.
    assert len(timing) == 1 and timing[0].planning
    need = math.ceil(first.min_duration * 100 - 1e-6) / 100
    assert f"needs {need:.2f} s" in timing[0].message
    assert flight.positions.shape[0] == 261  # still flown


def swap_plan() -> FlightPlan:
    """Two drones swapping places head-on (not what the assignment would ever produce)."""
    a = np.array([[0.0, 0.0, 10.0], [10.0, 0.0, 10.0]])
    return FlightPlan(
        np.array([0.0, 8.0, 16.0]),
        np.stack([a, a[::-1], a]),
        np.zeros((3, 2, 4), np.uint8),
        ("a", "b", "c"),
    )


def test_head_on_swap_is_avoided_and_late_arrival_reported_once():
    # The avoidance makes both drones late at 'b' (t = 8 s) and at landing (t = 16 s): the
    # verifier reports each miss, and the simulator does not report it a second time.
    plan = swap_plan()
    flight = fly(plan)
    assert flight.stats["min_distance"] > Limits().min_separation
    assert flight.stats["avoidance_active_fraction"] > 0
    assert not [f for f in flight.findings if f.check == "barrier"]
    assert not [f for f in flight.findings if f.check == "arrival"]
    rep = verify(
        flight.times, flight.positions, limits=Limits(), plan=plan, findings=flight.findings
    )
    late = {(f.check, f.time, f.drones) for f in rep.findings if f.check in ("arrival", "land")}
    # The truth from the recording: drones farther than the tolerance at each keyframe.
    truth = set()
    for check, k in (("arrival", 1), ("land", 2)):
        i = int(np.flatnonzero(flight.times == plan.times[k])[0])
        left = np.linalg.norm(flight.positions[i] - plan.positions[k], axis=1)
        truth |= {(check, float(plan.times[k]), (int(d),)) for d in np.flatnonzero(left > 0.1)}
    assert truth == {(c, t, (d,)) for c, t in (("arrival", 8.0), ("land", 16.0)) for d in (0, 1)}
    arrivals = [f for f in rep.findings if f.check in ("arrival", "land")]
    assert len(arrivals) == len(truth) and late == truth  # each miss once
    assert rep.check("arrival").count == 2 and rep.check("land").count == 2
    f = next(f for f in arrivals if f.check == "arrival")
    left = np.linalg.norm(flight.positions[80] - plan.positions[1], axis=1)
    assert f.value == pytest.approx(left.max()) and f.limit == 0.1


def test_landing_on_a_slot_not_its_own_is_the_simulators_to_report():
    # Drone 0 lands exactly on drone 1's planned slot and drone 1 on no slot at all: the
    # verifier's land check (nearest home slot) passes drone 0 and reports drone 1, so the
    # simulator reports drone 0 only (it knows the planned slot).
    home = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [6.0, 0.0, 0.0]])
    plan = FlightPlan(
        np.array([0.0, 10.0, 20.0]),
        np.stack([home, home + [0.0, 0.0, 10.0], home]),
        np.zeros((3, 3, 4), np.uint8),
        ("home", "up", "land"),
    )
    q = home.copy()
    q[0] = home[1]
    q[1] = home[1] + [0.0, 1.5, 0.0]
    found = landing_findings(plan, q, 0.1)
    assert [(f.check, f.drones, f.time, f.where) for f in found] == [
        ("arrival", (0,), 20.0, "up -> land")
    ]
    assert found[0].value == pytest.approx(3.0)
    assert landing_findings(plan, home, 0.1) == []


def test_segment_label_names_transitions_and_holds():
    plan = make_plan(4)  # home, ring, ring, land
    assert [plan.segment_label(k) for k in range(3)] == ["home -> ring", "ring", "ring -> land"]


def test_barrier_crossing_is_reported():
    # A repulsion far too weak to stop a head-on pair: they reach rho_min, and say so.
    flight = fly(swap_plan(), params=ControllerParams(b=1e-4, delta=0.0))
    barrier = [f for f in flight.findings if f.check == "barrier"]
    assert barrier and barrier[0].drones == (0, 1)
    assert barrier[0].value <= Limits().min_separation
    assert flight.stats["barrier_crossings"] > 0


def test_d_above_formation_spacing_is_reported_not_flown():
    plan = make_plan(16)
    flight = fly(plan, params=ControllerParams(d=5.0))
    bad = [f for f in flight.findings if f.check == "controller"]
    assert len(bad) == 1 and "push each other all the time" in bad[0].message
    assert flight.stats["d"] < 3.0 and flight.stats["d_requested"] == 5.0
    assert on_schedule(flight, plan)


def test_single_drone_and_progress_callback():
    plan = make_plan(1, at=10.0, hold=1.0, back=12.0, alt=10.0)
    seen = []
    flight = simulate(
        plan,
        limits=Limits(),
        params=ControllerParams(),
        timestep=0.05,
        export_rate=10.0,
        progress=seen.append,
    )
    assert flight.positions.shape[1] == 1 and not flight.findings
    assert seen[-1] == 1.0 and all(a < b for a, b in zip(seen, seen[1:], strict=False))


def test_profile_clamps_outside_window():
    p = Profile(1.0, 3.0)
    s, sd, sdd = p(np.array([0.0, 1.0, 3.0, 5.0]))
    assert np.allclose(s, [0, 0, 1, 1]) and np.allclose(sd, 0) and np.allclose(sdd, 0)


def test_bad_arguments_raise_input_errors():
    from showc.show import InputError

    plan = make_plan(4, at=10.0, hold=0.0, back=12.0, alt=10.0)
    with pytest.raises(InputError, match="timestep"):
        fly(plan, dt=0.0)
    with pytest.raises(InputError, match="export_rate"):
        fly(plan, rate=-1.0)
    bad = FlightPlan(plan.times[::-1].copy(), plan.positions, plan.colors, plan.labels)
    with pytest.raises(InputError, match="times"):
        fly(bad)


def test_instant_jump_is_a_timing_finding():
    a = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    b = a + [0.0, 0.0, 10.0]
    plan = FlightPlan(
        np.array([0.0, 5.0, 5.0, 15.0]),
        np.stack([a, a, b, a]),
        np.zeros((4, 2, 4), np.uint8),
        ("home", "x", "y", "land"),
    )
    flight = fly(plan)
    jump = [f for f in flight.findings if f.where == "x -> y" and f.check != "arrival"]
    assert len(jump) == 1 and jump[0].check == "max_speed_up"


@given(seed=st.integers(0, 2**31 - 1), skin_steps=st.sampled_from([0.0, 4.0, 16.0]))
@settings(max_examples=15, deadline=None)
def test_verlet_list_always_holds_every_pair_nearer_than_d(seed, skin_steps):
    from showc.fly.gains import Gains, directed_ring
    from showc.fly.stepper import Stepper

    rng = np.random.default_rng(seed)
    n = 40
    q0 = rng.uniform(0.0, 12.0, (n, 3))
    v0 = rng.uniform(-6.0, 6.0, (n, 3))
    goal = rng.uniform(0.0, 12.0, (n, 3))
    gains = Gains(rho_min=0.5, d=1.5, pinning=1.0, max_acceleration=4.0, sat_position=2.0)
    st_ = Stepper(q0, v0, directed_ring(n), gains, 1.0, 64, 0.5, skin_steps, (0.6, 3.0), 0.05)
    zero = np.zeros((n, 3))
    for k in range(60):
        st_.step(0.05 * k, 0.05, lambda t, h: (goal, zero, None))
        d = np.linalg.norm(st_.q[:, None] - st_.q[None], axis=2)
        i, j = np.nonzero(np.triu(d < gains.d, 1))
        listed = set(zip(st_.pairs[0].tolist(), st_.pairs[1].tolist(), strict=True))
        listed |= {(b, a) for a, b in listed}
        assert set(zip(i.tolist(), j.tolist(), strict=True)) <= listed


def test_nlp_with_loose_bounds_is_the_minimum_jerk_quintic():
    from showc.fly.profiles import _solve_nlp

    state, _ = _solve_nlp(10.0, RateBounds({"max_speed_xy": 10.0}, 10.0), 48)
    tau = np.linspace(0.0, 1.0, 49)
    quintic = tau**3 * (10 - 15 * tau + 6 * tau**2)
    assert np.abs(state[:, 0] - quintic).max() < 2e-3


def test_shortest_duration_is_tight():
    from showc.fly.profiles import bang_bang_duration, shortest_duration

    b = RateBounds({"max_speed_xy": 0.1}, 0.05)
    tmin = shortest_duration(b)
    assert tmin >= bang_bang_duration(0.1, 0.05)
    assert design_profile(0.0, tmin, b) is not None
    assert design_profile(0.0, 0.99 * tmin, b) is None


@given(
    n=st.integers(2, 20),
    seed=st.integers(0, 2**31 - 1),
    alt=st.floats(8.0, 40.0),
)
@settings(max_examples=6, deadline=None)
def test_random_assigned_plans_with_enough_time_fly_clean(n, seed, alt):
    rng = np.random.default_rng(seed)
    home = HomeGrid().positions(n)
    # Targets: a randomly rotated and shifted vertical ring spaced >= 3 m, then assignment
    # on squared distance (home -> ring and ring -> home).
    radius = max(4.0, 3.2 * n / (2 * np.pi))
    a = np.arange(n) * 2 * np.pi / n + rng.uniform(0, 2 * np.pi)
    y = np.full(n, rng.uniform(-5.0, 5.0))
    targets = np.stack([radius * np.cos(a), y, alt + radius * np.sin(a)], 1)
    targets[:, 2] = np.maximum(targets[:, 2], 3.0)
    g = targets[assign(home, targets).perm]
    lim = Limits()
    up = float(np.max(g[:, 2]))
    far = float(np.max(np.linalg.norm(g - home, axis=1)))
    t1 = max(1.2 * 1.875 * up / lim.max_speed_up, 1.2 * 1.875 * far / lim.max_speed_xy, 6.0)
    t2 = t1 + 3.0
    t3 = t2 + max(1.2 * 1.875 * up / lim.max_speed_down, 6.0)
    home_back = home[assign(g, home).perm]
    plan = FlightPlan(
        np.array([0.0, t1, t2, t3]),
        np.stack([home, g, g, home_back]),
        np.zeros((4, n, 4), np.uint8),
        ("home", "ring", "ring", "land"),
    )
    flight = fly(plan, lim)
    worst = check_limits(flight.times, flight.positions, lim)
    if min(sp for _, sp in keyframe_spacings(plan)) >= 2.2:
        assert flight.findings == (), flight.findings
        assert worst["min_separation"] >= lim.min_separation
    for key in ("max_speed_xy", "max_speed_up", "max_speed_down", "max_acceleration"):
        assert worst[key] <= getattr(lim, key), key


def test_old_import_paths_still_work():
    # showc.simulate / showc.references / showc.control are shims over showc.fly: every name
    # they export is the moved object itself.
    import showc.control
    import showc.fly.control
    import showc.fly.gains
    import showc.fly.paper
    import showc.fly.profiles
    import showc.fly.references
    import showc.fly.settings
    import showc.fly.simulate
    import showc.fly.stepper
    import showc.model.budget
    import showc.references
    import showc.simulate

    new = [
        showc.fly.control,
        showc.fly.gains,
        showc.fly.paper,
        showc.fly.profiles,
        showc.fly.references,
        showc.fly.settings,
        showc.fly.simulate,
        showc.fly.stepper,
        showc.model.budget,
    ]
    for shim in (showc.simulate, showc.references, showc.control):
        assert shim.__doc__.startswith("Moved to showc.fly.")
        for name in shim.__all__:
            obj = getattr(shim, name)
            assert any(
                obj is vars(m).get(name.lstrip("_") if name == "_Stepper" else name) for m in new
            ), name
    assert showc.simulate._Stepper is showc.fly.stepper.Stepper
    assert showc.simulate.simulate is simulate
