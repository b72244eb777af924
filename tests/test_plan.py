"""build_plan: keyframes home -> formations (with holds) -> land, one Transition per assignment.

The truth is computed independently: the keyframe times and labels from the schedule, the
drone on each slot by matching positions back to the targets (not through the plan's own
permutations), the optimal cost by scipy's ``linear_sum_assignment`` on squared distances
in float64, and the whole chain again through ``showc.assign.assign``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import cdist

import showc
from showc.assign import assign
from showc.pipeline import build_plan
from showc.shapes import Targets
from showc.show import Formation, HomeGrid, ShapeSpec, Show

STANDBY = (48, 48, 48, 255)  # the ground colour of parked drones (pipeline.STANDBY_RGBA)


def targets(rng: np.random.Generator, n: int, center: tuple[float, float, float]) -> Targets:
    pts = rng.uniform(-10.0, 10.0, (n, 3)) + np.asarray(center)
    cols = np.column_stack([rng.integers(0, 256, (n, 3)), np.full(n, 255)]).astype(np.uint8)
    d = cdist(pts, pts) + np.diag(np.full(n, np.inf))
    return Targets(pts, cols, float(d.min()) if n > 1 else float("inf"))


def make_show(n: int, schedule: list[tuple[str, float, float]], land: float) -> Show:
    formations = tuple(
        Formation(name, at, hold, ShapeSpec("circle", {"radius": 5.0}), (0.0, 0.0, 20.0))
        for name, at, hold in schedule
    )
    return Show("t", n, formations, land, home=HomeGrid(spacing=3.0))


def optimal_cost(a: np.ndarray, b: np.ndarray) -> float:
    """Brute-force-exact optimum of sum |a_i - b_perm(i)|^2 (float64 Hungarian)."""
    c = cdist(a, b, "sqeuclidean")
    r, k = linear_sum_assignment(c)
    return float(c[r, k].sum())


def slot_of(points: np.ndarray, row: np.ndarray) -> np.ndarray:
    """Index in ``points`` (M, 3) of each position of ``row`` (N, 3); exact matches only."""
    d = cdist(row, points)
    j = np.argmin(d, axis=1)
    assert np.all(d[np.arange(len(row)), j] == 0.0), "a keyframe position is not a target"
    return j


def check_plan(show: Show, home: np.ndarray, tgts: list[Targets]) -> None:
    """Every property of build_plan's result, from the schedule and an independent truth."""
    plan, transitions = build_plan(show, home, tgts)
    n, forms = show.drones, show.formations

    # Keyframes: home at 0, each formation at `at` (and again at `at + hold` if it holds), land.
    want_times, want_labels = [0.0], ["home"]
    for f in forms:
        for t in (f.at, f.at + f.hold) if f.hold > 0 else (f.at,):
            want_times.append(t)
            want_labels.append(f.name)
    want_times.append(show.land)
    want_labels.append("land")
    k = len(want_times)
    assert plan.times.tolist() == want_times
    assert plan.labels == tuple(want_labels)
    assert plan.positions.shape == (k, n, 3) and plan.positions.dtype == np.float64
    assert plan.colors.shape == (k, n, 4) and plan.colors.dtype == np.uint8
    assert np.array_equal(plan.positions[0], home)  # drone i starts on slot i

    # Holds: a held formation has two keyframes, same positions and colours, a hold segment.
    first = [want_labels.index(f.name) for f in forms]
    held = [j for j in range(k - 1) if plan.labels[j] == plan.labels[j + 1]]
    assert held == [j for j, f in zip(first, forms, strict=True) if f.hold > 0]
    for j in held:
        assert np.array_equal(plan.positions[j], plan.positions[j + 1])
        assert np.array_equal(plan.colors[j], plan.colors[j + 1])
        assert (j, plan.times[j], plan.times[j + 1], True) in plan.segments()

    # Each formation keyframe puts every drone on a distinct target, lit in that target's colour.
    for f, t, row in zip(forms, tgts, first, strict=True):
        slots = slot_of(t.points, plan.positions[row])
        assert np.array_equal(np.sort(slots), np.arange(n)), f.name
        assert np.array_equal(plan.colors[row], t.colors[slots]), f.name
    # Landing: every drone on a distinct home slot, standby colour at both ends.
    assert np.array_equal(np.sort(slot_of(home, plan.positions[-1])), np.arange(n))
    for row in (0, k - 1):
        assert np.all(plan.colors[row] == np.asarray(STANDBY, dtype=np.uint8))

    # One transition per move between distinct keyframe sets, labelled "from -> to": it
    # departs from a formation's last keyframe (its hold end) and arrives at the next one's first.
    names = ["home", *(f.name for f in forms), "land"]
    assert [tr.label for tr in transitions] == [
        f"{a} -> {b}" for a, b in zip(names[:-1], names[1:], strict=True)
    ]
    last = [i + (f.hold > 0) for i, f in zip(first, forms, strict=True)]
    goals = [t.points for t in tgts] + [home]
    # Travel figures are those of the keyframes; each drone goes where its permutation says;
    # the cost is the optimum (Hungarian in float64); the chain equals assign() run anew.
    current = home
    for tr, i0, i1, g in zip(transitions, [0, *last], [*first, k - 1], goals, strict=True):
        a, b = plan.positions[i0], plan.positions[i1]
        dist = np.linalg.norm(b - a, axis=1)
        got = tr.assignment
        assert got.total_distance == pytest.approx(dist.sum(), rel=1e-12, abs=1e-12)
        assert got.max_distance == pytest.approx(dist.max(), rel=1e-12, abs=1e-12)
        assert got.cost == pytest.approx(float(np.sum(dist**2)), rel=1e-12, abs=1e-12)
        assert np.array_equal(np.sort(got.perm), np.arange(n))
        assert np.array_equal(b, g[got.perm])
        assert got.cost <= optimal_cost(a, g) * (1 + 1e-9) + 1e-9
        again = assign(current, g)
        assert np.array_equal(again.perm, got.perm)
        current = g[again.perm]
        assert np.array_equal(current, b)
    return plan, transitions


def test_three_formations_with_and_without_holds():
    rng = np.random.default_rng(7)
    n = 9
    show = make_show(n, [("ring", 10.0, 4.0), ("star", 20.0, 0.0), ("wall", 30.0, 2.5)], 50.0)
    home = show.home.positions(n)
    tgts = [targets(rng, n, (0, 0, 20 + 5 * i)) for i in range(3)]
    plan, transitions = check_plan(show, home, tgts)
    # Written out once, for the reader: the exact keyframes of this schedule.
    assert plan.times.tolist() == [0.0, 10.0, 14.0, 20.0, 30.0, 32.5, 50.0]
    assert plan.labels == ("home", "ring", "ring", "star", "wall", "wall", "land")
    assert [t.label for t in transitions] == [
        "home -> ring",
        "ring -> star",
        "star -> wall",
        "wall -> land",
    ]
    assert [s for s in plan.segments() if s[3]] == [(1, 10.0, 14.0, True), (4, 30.0, 32.5, True)]


def test_no_formation_is_home_to_land():
    show = make_show(4, [], 10.0)
    home = show.home.positions(4)
    plan, transitions = check_plan(show, home, [])
    assert plan.labels == ("home", "land") and plan.times.tolist() == [0.0, 10.0]
    assert [t.label for t in transitions] == ["home -> land"]
    assert transitions[0].assignment.total_distance == 0.0  # each drone stays on its slot


def test_drones_land_on_the_slot_nearest_their_last_position():
    """Two drones that swapped sides land swapped: the landing is assigned, not 'back to i'."""
    show = make_show(2, [("swap", 10.0, 0.0)], 20.0)
    home = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]])
    # Targets above the home slots, listed in the opposite order.
    pts = np.array([[10.0, 0.0, 5.0], [0.0, 0.0, 5.0]])
    cols = np.array([[255, 0, 0, 255], [0, 0, 255, 255]], dtype=np.uint8)
    plan, transitions = check_plan(show, home, [Targets(pts, cols, 10.0)])
    assert transitions[0].assignment.perm.tolist() == [1, 0]  # drone 0 to the target above it
    assert plan.positions[1].tolist() == [[0.0, 0.0, 5.0], [10.0, 0.0, 5.0]]
    assert plan.colors[1].tolist() == [[0, 0, 255, 255], [255, 0, 0, 255]]  # colour follows slot
    assert plan.positions[2].tolist() == home.tolist()
    assert transitions[0].assignment.total_distance == 10.0
    assert transitions[1].assignment.max_distance == 5.0


def test_targets_must_match_the_schedule():
    """One Targets per formation: a missing one is refused, not silently dropped."""
    show = make_show(3, [("a", 5.0, 0.0), ("b", 9.0, 0.0)], 20.0)
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError):
        build_plan(show, show.home.positions(3), [targets(rng, 3, (0, 0, 10))])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    n=st.integers(1, 12),
    holds=st.lists(st.sampled_from([0.0, 0.5, 3.0]), max_size=4),
    seed=st.integers(0, 2**32 - 1),
    spacing=st.sampled_from([1.0, 2.5, 4.0]),
)
def test_build_plan_invariants(n, holds, seed, spacing):
    """For any fleet and schedule: the keyframes, slots, colours, labels and travel figures
    agree with the independent computation, and every assignment is optimal."""
    rng = np.random.default_rng(seed)
    t, schedule = 0.0, []
    for i, hold in enumerate(holds):
        t += 5.0
        schedule.append((f"f{i}", t, hold))
        t += hold
    show = Show("h", n, make_show(n, schedule, t + 5.0).formations, t + 5.0, home=HomeGrid(spacing))
    home = show.home.positions(n)
    tgts = [targets(rng, n, (0.0, 0.0, 15.0)) for _ in holds]
    check_plan(show, home, tgts)


def test_bundled_show_plan_is_build_plan_of_its_targets():
    """The pipeline's plan is build_plan's, and hello's schedule gives its documented keyframes."""
    hello = showc.compile_show(Path(__file__).resolve().parents[1] / "shows" / "hello.yaml")
    show = hello.show
    home = show.home.positions(show.drones)
    plan, transitions = check_plan(show, home, list(hello.targets))
    assert plan.times.tolist() == [0.0, 20.0, 24.0, 36.0, 40.0, 50.0, 54.0, 95.0]
    assert np.array_equal(plan.positions, hello.plan.positions)
    assert np.array_equal(plan.colors, hello.plan.colors)
    assert plan.labels == hello.plan.labels
    assert [t.label for t in transitions] == [t.label for t in hello.transitions]
    for mine, theirs in zip(transitions, hello.transitions, strict=True):
        assert np.array_equal(mine.assignment.perm, theirs.assignment.perm)
