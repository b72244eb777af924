"""Choreography (issue 15): part of the fleet and parking, composite parts, staggered
transitions, layered take-off / landing. Truth is computed independently: brute-force
dense sampling of nominal paths in float64, the assignment certificate, positions in the
plan compared with the targets."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from showc.assign import assign
from showc.choreography import PARKED_RGBA, build_plan, formation_targets, stagger_findings
from showc.choreography.parking import air_slots, goals_for
from showc.choreography.stagger import plan_stagger
from showc.lights import colors_at
from showc.model import (
    Formation,
    HomeGrid,
    InputError,
    Limits,
    Parking,
    ShapeSpec,
    Show,
    TransitionSpec,
)
from showc.model.plan import EASINGS, Stagger, ease, stagger_positions
from showc.parse import load_show

DARK = np.asarray(PARKED_RGBA, dtype=np.uint8)


def _brute_min_distance(x, g, st: Stagger, t0: float, t1: float, samples: int = 4000):
    """Nominal closest approach over all pairs by dense sampling (float64, no kd tree)."""
    best = np.inf
    for t in np.linspace(t0, t1, samples):
        p, _, _ = stagger_positions(x, g, st, float(t))
        d = np.linalg.norm(p[:, None] - p[None], axis=2)
        d[np.diag_indices(len(p))] = np.inf
        best = min(best, float(d.min()))
    return best


def _grid_formation(name, at, hold, k=None, **kw):
    return Formation(
        name,
        at,
        hold,
        ShapeSpec("grid", {"width": 20.0, "height": 20.0}, plane="xz"),
        (0.0, 0.0, 30.0),
        drones=k,
        **kw,
    )


# ------------------------------------------------------------------ part of the fleet
@pytest.mark.parametrize("mode", ["air", "ground"])
def test_part_of_the_fleet_parks_the_others_dark_and_fills_every_target(mode):
    n, k = 36, 16
    f1 = _grid_formation("small", 20.0, 4.0, k)
    f2 = _grid_formation("full", 40.0, 4.0)
    f3 = _grid_formation("small2", 60.0, 4.0, 9)
    show = Show("p", n, (f1, f2, f3), 90.0, parking=Parking(mode=mode))
    targets = [formation_targets(show, i, f) for i, f in enumerate(show.formations)]
    assert [len(t.points) for t in targets] == [16, 36, 9]
    plan, trs = build_plan(show, show.home.positions(n), targets)
    assert all(t.assignment.certified for t in trs)
    assert all(h.certified for t in trs for h in t.helpers)
    home = plan.positions[0]
    for label, t in (("small", targets[0]), ("small2", targets[2])):
        kf = plan.labels.index(label)
        p = plan.positions[kf]
        # every target is taken by exactly one drone
        d = np.linalg.norm(p[:, None] - t.points[None], axis=2)
        on_target = d.min(axis=0) < 1e-9
        assert on_target.all()
        in_f = d.min(axis=1) < 1e-9
        assert int(in_f.sum()) == len(t.points)
        # the others are dark, parked where the mode says
        assert np.all(plan.colors[kf][~in_f] == DARK)
        assert not np.any(np.all(plan.colors[kf][in_f] == DARK, axis=1))
        if mode == "ground":
            dh = np.linalg.norm(p[~in_f][:, None] - home[None], axis=2).min(axis=1)
            assert np.all(dh < 1e-9)  # on a home slot
        else:
            slots = air_slots(show, show.parking, [t.points for t in targets])
            ds = np.linalg.norm(p[~in_f][:, None] - slots[None], axis=2).min(axis=1)
            assert np.all(ds < 1e-9) and np.all(p[~in_f][:, 2] > home[0, 2] + 5.0)
    # lights: parked drones stay dark through the hold
    kf = plan.labels.index("small")
    c = colors_at(plan, np.array([plan.times[kf] + 1.0]))[0]
    assert int(np.all(c == DARK, axis=1).sum()) == n - k


def test_ground_parking_keeps_unneeded_drones_on_their_slot():
    """Drones no formation needs yet never leave the ground; a drone that is no longer
    needed lands (and then stays) on a home slot."""
    n = 25
    show = Show(
        "g",
        n,
        (_grid_formation("a", 20.0, 2.0, 9), _grid_formation("b", 35.0, 2.0, 4)),
        60.0,
        parking=Parking(mode="ground"),
    )
    targets = [formation_targets(show, i, f) for i, f in enumerate(show.formations)]
    plan, _ = build_plan(show, show.home.positions(n), targets)
    z = plan.positions[:, :, 2]
    flying_a = z[plan.labels.index("a")] > 1.0
    flying_b = z[plan.labels.index("b")] > 1.0
    assert flying_a.sum() == 9 and flying_b.sum() == 4
    never = ~flying_a & ~flying_b
    assert np.all(z[:, never] == 0.0)  # 16 drones never take off
    # drones of "a" not in "b" have landed on home slots at "b"
    landed = flying_a & ~flying_b
    home = plan.positions[0]
    p = plan.positions[plan.labels.index("b")][landed]
    assert np.all(np.linalg.norm(p[:, None] - home[None], axis=2).min(axis=1) < 1e-9)


def test_goal_set_stays_square_and_optimal_against_brute_force():
    rng = np.random.default_rng(3)
    n, k = 9, 4
    current = rng.uniform(-5, 5, (n, 3))
    targets = rng.uniform(-5, 5, (k, 3)) + [0, 0, 20]
    air = rng.uniform(-5, 5, (n, 3)) + [30, 0, 10]
    goals, _, _ = goals_for(current, targets, Parking(), air, current, np.full(n, -1))
    a = assign(current, goals)
    assert a.certified and len(goals) == n
    from itertools import permutations

    cost = min(
        sum(float(np.sum((current[i] - goals[p[i]]) ** 2)) for i in range(n))
        for p in permutations(range(n))
    )
    assert a.cost == pytest.approx(cost, rel=1e-9)


def test_assignment_with_parked_drones_at_10000_drones_is_certified():
    """10,000 drones, 2,000 in formation, 8,000 parked: one certified square assignment
    (targets + parking slots). Measured (loaded 2-core machine): see the README."""
    n, k = 10_000, 2_000
    f = Formation(
        "g",
        60.0,
        0.0,
        ShapeSpec("grid", {"width": 150.0, "height": 150.0}, plane="xz"),
        (0.0, 0.0, 100.0),
        drones=k,
    )
    show = Show("p", n, (f,), 200.0, home=HomeGrid(spacing=3.0), limits=Limits())
    t = formation_targets(show, 0, f)
    home = show.home.positions(n)
    air = air_slots(show, show.parking, [t.points])
    c0 = time.process_time()
    goals, _, _ = goals_for(home, t.points, show.parking, air, home, np.arange(n))
    a = assign(home, goals)
    cpu = time.process_time() - c0
    assert a.certified
    assert int(np.count_nonzero(a.perm >= k)) == n - k
    assert len(np.unique(a.perm)) == n
    assert cpu < 120.0


# ------------------------------------------------------------------ composite parts
def test_parts_that_crowd_each_other_are_named(tmp_path: Path):
    (tmp_path / "s.yaml").write_text(
        """show: parts
drones: 40
formations:
  - name: both
    at: 20
    hold: 2
    parts:
      - {name: ring, shape: {circle: {radius: 10}}, drones: 20, center: [0, 0, 30]}
      - {name: bar, shape: {line: {length: 24}}, drones: 20, center: [0, 0, 40]}
land: 50
"""
    )
    from showc.choreography import planning_findings, spacing_findings

    show = load_show(tmp_path / "s.yaml")
    targets = [formation_targets(show, i, f) for i, f in enumerate(show.formations)]
    assert len(targets[0].points) == 40
    plan, trs = build_plan(show, show.home.positions(40), targets)
    (f,) = spacing_findings(show, targets, plan)
    assert "parts 'ring' and 'bar'" in f.message and "crowd each other" in f.message
    a, b = f.drones
    kf = plan.labels.index("both")
    truth = float(np.linalg.norm(plan.positions[kf, a] - plan.positions[kf, b]))
    assert truth == pytest.approx(f.value) and truth < show.limits.min_separation
    assert f in planning_findings(show, targets, plan, trs)


def test_parts_apart_pass_and_keep_their_own_colours(tmp_path: Path):
    (tmp_path / "s.yaml").write_text(
        """show: parts
drones: 30
formations:
  - name: both
    at: 20
    hold: 2
    parts:
      - {shape: {circle: {radius: 8}}, drones: 12, center: [-15, 0, 30], color: "#ff0000"}
      - {shape: {circle: {radius: 8}}, drones: 12, center: [15, 0, 30], color: "#0000ff"}
land: 50
"""
    )
    show = load_show(tmp_path / "s.yaml")
    t = formation_targets(show, 0, show.formations[0])
    assert t.spacing >= show.limits.min_separation
    assert np.all(t.colors[:12, :3] == (255, 0, 0)) and np.all(t.colors[12:, :3] == (0, 0, 255))
    assert np.all(t.points[:12, 0] < 0) and np.all(t.points[12:, 0] > 0)


# ------------------------------------------------------------------ staggered
def _crossing_case():
    """Two drones whose optimal lines run one behind the other: in lockstep they keep
    about 10 m, but if A leaves first and B last, A passes B's start 1 m from it."""
    x = np.array([[0.0, 0.0, 10.0], [10.0, 1.0, 10.0], [5.0, 30.0, 10.0]])
    g = np.array([[20.0, 0.0, 10.0], [30.0, 1.0, 10.0], [10.0, 30.0, 10.0]])
    assert assign(x, g).perm.tolist() == [0, 1, 2]  # the lines are the optimal matching
    return x, g


def test_planted_unsafe_stagger_is_repaired():
    x, g = _crossing_case()
    spec = TransitionSpec(style="staggered", order="axis", depart=8.0, arrive=0.0)
    # the planted order: A (x = 0) first, B (x = 10) last
    planted = Stagger(0, np.array([0.0, 8.0, 4.0]), np.array([10.0, 10.0, 10.0]))
    assert _brute_min_distance(x, g, planted, 0.0, 10.0) < 1.2  # it is unsafe
    sp = plan_stagger(0, x, g, 0.0, 10.0, spec, 1.5, np.zeros(3))
    assert sp.regrouped >= 1 and len(sp.unresolved) == 0
    truth = _brute_min_distance(x, g, sp.stagger, 0.0, 10.0)
    assert truth >= 1.5
    # the planner's figure: a lower bound, inf when no pair comes near min_separation
    assert sp.min_distance >= 1.5 and (sp.min_distance == np.inf or sp.min_distance <= truth)
    # the drone that was not in the way keeps its stagger
    assert sp.stagger.depart[2] > 0.0


@pytest.mark.parametrize("profile", EASINGS)
def test_staggered_windows_follow_the_order(profile):
    x, g = _crossing_case()
    x, g = x + [0, 0, 0], g.copy()
    x[1, 1] = 20.0  # B far from A's line: no conflict, the stagger stays as ordered
    g[1, 1] = 20.0
    spec = TransitionSpec(style="staggered", order="axis", depart=4.0, arrive=2.0, profile=profile)
    sp = plan_stagger(0, x, g, 0.0, 10.0, spec, 1.5, np.zeros(3))
    assert sp.regrouped == 0
    st = sp.stagger
    assert st.depart.tolist() == pytest.approx([0.0, 4.0, 2.0])
    assert st.arrive.tolist() == pytest.approx([8.0, 10.0, 9.0])
    for i in range(3):  # at rest before and after its own window, on its line between
        for t, want in ((st.depart[i] - 1e-9, x[i]), (st.arrive[i], g[i])):
            p, v, _ = stagger_positions(x, g, st, max(float(t), 0.0))
            assert p[i] == pytest.approx(want, abs=1e-6) and np.allclose(v[i], 0.0, atol=1e-6)


def test_lockstep_conflict_is_rejected_with_a_positioned_finding(tmp_path: Path):
    """Lines that come too near even in lockstep cannot be repaired by timing: a planning
    finding at the transition's FILE:LINE:COL names the pair."""
    from showc.choreography.chain import Transition

    x = np.array([[0.0, 0.0, 10.0], [1.0, 0.0, 10.0]])
    g = np.array([[0.0, 0.0, 20.0], [1.0, 0.0, 20.0]])  # 1 m apart all the way
    where = load_show_where(tmp_path)
    spec = TransitionSpec(style="staggered", order="height", depart=3.0, where=where)
    sp = plan_stagger(0, x, g, 0.0, 10.0, spec, 1.5, np.zeros(3))
    assert len(sp.unresolved) == 1
    show = Show("s", 2, (_grid_formation("a", 10.0, 0.0),), 20.0)
    (f,) = stagger_findings(show, [Transition("home -> a", assign(x, g), (), sp, spec)])
    assert f.message.startswith(f"{where.file}:{where.line}:{where.col}: ")
    assert f.drones == (0, 1) and f.value == pytest.approx(1.0, abs=0.01) and f.planning


def load_show_where(tmp_path: Path):
    p = tmp_path / "w.yaml"
    p.write_text(
        """show: w
drones: 4
formations:
  - name: a
    at: 20
    shape: {circle: {radius: 5}}
    transition: {style: staggered, spread: 3}
land: 40
"""
    )
    w = load_show(p).formations[0].transition.where
    assert w.line == 7
    return w


def test_easings_are_rest_to_rest_and_consistent():
    tau = np.linspace(0.0, 1.0, 100001)
    h = tau[1]
    for p in EASINGS:
        s, ds, dds = ease(p, tau)
        assert s[0] == 0.0 and s[-1] == pytest.approx(1.0) and ds[0] == ds[-1] == 0.0
        assert np.all(np.diff(s) >= -1e-15)
        assert np.max(np.abs(np.gradient(s, h) - ds)) < 1e-6
        assert np.max(np.abs(np.gradient(ds, h) - dds)) < 2e-3


# ------------------------------------------------------------------ bad values positioned
BASE = """show: bad
drones: 20
formations:
  - name: a
    at: 20
    hold: 2
{extra}
land: 40
"""


@pytest.mark.parametrize(
    ("extra", "line", "needle"),
    [
        ("    shape: {circle: {radius: 9}}\n    drones: 30", 8, "more than the fleet"),
        ("    shape: {circle: {radius: 9}}\n    drones: 0", 8, "greater than or equal to 1"),
        (
            "    shape: {circle: {radius: 9}}\n    transition: {style: staggered, spread: 19}",
            8,
            "leaves too little",
        ),
        (
            "    shape: {circle: {radius: 9}}\n    transition: {spread: 2}",
            8,
            "needs style: staggered",
        ),
        (
            "    shape: {circle: {radius: 9}}\n    transition: {style: staggered, order: size}",
            8,
            "order",
        ),
        (
            "    parts:\n      - {shape: {circle: {radius: 5}}, drones: 15}\n"
            "      - {shape: {circle: {radius: 5}}, drones: 15, center: [20, 0, 30]}",
            8,
            "more than the fleet",
        ),
        (
            "    shape: {circle: {radius: 9}}\n    parts:\n      - {shape: {circle: {radius: 5}}, drones: 5}",
            8,
            "either 'shape' or 'parts'",
        ),
        ("    center: [0, 0, 30]", 4, "shape: required key missing"),
    ],
)
def test_bad_choreography_values_are_positioned(tmp_path: Path, extra, line, needle):
    p = tmp_path / "bad.yaml"
    p.write_text(BASE.format(extra=extra))
    with pytest.raises(InputError) as e:
        load_show(p)
    text = str(e.value)
    assert text.startswith(f"{p}:{line}:"), text
    assert needle in text, text


def test_bad_parking_values_are_positioned(tmp_path: Path):
    p = tmp_path / "bad.yaml"
    p.write_text(
        BASE.format(extra="    shape: {circle: {radius: 9}}") + "parking: {spacing: 1.0}\n"
    )
    with pytest.raises(InputError) as e:
        load_show(p)
    assert str(e.value).startswith(f"{p}:9:20: parking.spacing") and "too tight" in str(e.value)
    p.write_text(BASE.format(extra="    shape: {circle: {radius: 9}}") + "parking: roof\n")
    with pytest.raises(InputError) as e:
        load_show(p)
    assert str(e.value).startswith(f"{p}:9:")


# ------------------------------------------------------------------ moving formations
def _movement(degrees=90.0, scale=1.0, offset=(0.0, 0.0, 0.0), hold=10.0):
    from showc.model.plan import Movement

    rng = np.random.default_rng(5)
    base = rng.uniform(-10, 10, (20, 3)) + [0, 0, 30]
    moving = np.ones(20, dtype=bool)
    moving[-3:] = False  # parked drones stay put
    return Movement(
        0,
        1,
        10.0,
        10.0 + hold,
        base,
        moving,
        np.array([0.0, 0.0, 30.0]),
        np.array([0.0, 0.0, 1.0]),
        degrees,
        np.asarray(offset, dtype=float),
        scale,
    )


def test_movement_positions_match_an_independent_rotation():
    from scipy.spatial.transform import Rotation

    from showc.model.plan import movement_positions

    m = _movement(degrees=90.0, scale=1.5, offset=(3.0, 0.0, 2.0))
    end = movement_positions(m, m.t1)
    rot = Rotation.from_euler("z", 90.0, degrees=True).as_matrix()
    want = m.pivot + m.offset + 1.5 * (m.base - m.pivot) @ rot.T
    assert np.allclose(end[m.moving], want[m.moving], atol=1e-9)
    assert np.array_equal(end[~m.moving], m.base[~m.moving])
    # rigid when not scaled: every pairwise distance is kept all along
    r = _movement(degrees=200.0)
    d0 = np.linalg.norm(r.base[:, None] - r.base[None], axis=2)
    for t in np.linspace(r.t0, r.t1, 7):
        p = movement_positions(r, float(t))
        mv = r.moving
        d = np.linalg.norm(p[mv][:, None] - p[mv][None], axis=2)
        assert np.allclose(d, d0[np.ix_(mv, mv)], atol=1e-9)


def test_too_fast_motion_is_a_finding_with_the_peak_speed():
    from showc.choreography.motion import motion_findings
    from showc.model import FlightPlan

    m = _movement(degrees=360.0, hold=10.0)
    plan = FlightPlan(
        np.array([0.0, 10.0, 20.0]),
        np.stack([m.base, m.base, m.base]),
        np.zeros((3, 20, 4), np.uint8),
        ("home", "spin", "spin"),
        movements=(m,),
    )
    fast_ok = Limits(max_acceleration=100.0)  # so that the speed limit is the one that binds
    show = Show("m", 20, (_grid_formation("spin", 10.0, 10.0),), 40.0, limits=fast_ok)
    (f,) = motion_findings(show, plan)
    # independent truth: the quintic's peak rate 1.875 x the mean angular speed, times radius
    r = np.hypot(*(m.base[m.moving] - m.pivot)[:, :2].T)
    peak = 1.875 * np.radians(360.0) / 10.0 * r.max()
    assert f.check == "max_speed_xy" and f.value == pytest.approx(peak, rel=2e-3)
    assert f.planning and f.where == "spin"
    slow = replace_motion(m, 30.0)
    plan2 = FlightPlan(plan.times, plan.positions, plan.colors, plan.labels, movements=(slow,))
    assert motion_findings(show, plan2) == []


def replace_motion(m, degrees):
    import dataclasses

    return dataclasses.replace(m, degrees=degrees)


def test_moving_formation_is_flown_and_checked_along_the_whole_motion(tmp_path: Path):
    p = tmp_path / "m.yaml"
    p.write_text(
        """show: spin
drones: 16
formations:
  - name: ring
    at: 25
    hold: 10
    shape: {circle: {radius: 8}}
    center: [0, 0, 20]
    motion: {rotate: {axis: y, degrees: 60}, translate: {offset: [4, 0, 0]}}
land: 60
"""
    )
    from showc.pipeline import compile_show

    c = compile_show(p)
    assert c.report.ok, c.report.summary()
    plan = c.plan
    assert len(plan.movements) == 1 and plan.labels.count("ring") == 21  # every 0.5 s
    arrival = next(x for x in c.report.checks if x.name == "arrival")
    assert arrival.value < c.limits.arrival_tolerance  # held to the moving targets
    # the recorded positions really move: at the end each drone sits on the rotated ring
    from showc.model.plan import movement_positions

    end = movement_positions(plan.movements[0], 35.0)
    k = int(np.searchsorted(c.times, 35.0))
    assert np.max(np.linalg.norm(c.positions[k] - end, axis=1)) < 0.1


def test_readme_choreography_example_parses(tmp_path: Path):
    import re

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    block = re.search(r"```yaml\n(parking: .*?)```", readme, re.S).group(1)
    p = tmp_path / "r.yaml"
    p.write_text("show: readme\ndrones: 300\n" + block)
    show = load_show(p)
    f0, f1 = show.formations
    assert [q.drones for q in f0.parts] == [64, 90] and f1.drones == 200
    assert f0.transition.order == "height" and f1.motion.scale == 1.15
    assert show.parking.plane == "xz" and show.landing.profile == "linear"


def test_ground_parking_flown_end_to_end(tmp_path: Path):
    """parking: ground through the whole compiler: drones not needed yet never leave the
    ground (recorded z stays 0), parked drones are dark in the exported colours, and the
    show passes the check."""
    p = tmp_path / "g.yaml"
    p.write_text(
        """show: ground
drones: 25
formations:
  - {name: few, at: 20, hold: 4, drones: 9, shape: {circle: {radius: 5}}, center: [0, 0, 15]}
  - {name: more, at: 40, hold: 4, drones: 16, shape: {circle: {radius: 8}}, center: [0, 0, 15]}
land: 70
parking: ground
"""
    )
    from showc.pipeline import compile_show

    c = compile_show(p)
    assert c.report.ok, c.report.summary()
    z = c.positions[:, :, 2]
    kf = c.plan.labels.index("more")
    never = np.all(c.plan.positions[1 : kf + 2, :, 2] == 0.0, axis=0)
    assert int(never.sum()) == 25 - 16
    # (the consensus term leaks micrometres from neighbours in flight into grounded drones)
    assert np.all(np.abs(z[:, never]) < 1e-4)
    xy = c.positions[:, never, :2] - c.positions[0, never, :2]
    assert np.all(np.linalg.norm(xy, axis=2) < 1e-4)
    k = int(np.searchsorted(c.times, 22.0))
    grounded = np.abs(z[k]) < 1e-3
    assert int(grounded.sum()) == 25 - 9
    assert np.all(c.colors[k][grounded] == DARK)
