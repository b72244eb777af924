"""Tests of the continuous-time verifier: a clean synthetic show passes, planted
violations are caught with the right drones and times, and the exact geometry agrees
with brute force."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from itertools import combinations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from showc.assign import assign
from showc.show import Finding, FlightPlan, Geofence, HomeGrid, InputError, Limits
from showc.verify import VerifyOptions, closest_approach, verify

RATE = 10.0


def min_jerk(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def synthetic_show(n: int = 36, rate: float = RATE):
    """A passing show: take off, fly to a ring, hold, come down, land.

    Keyframes: home (0 s) -> lift (8 s) -> ring (20..30 s) -> descend (42 s) -> land (54 s).
    Moves are synchronised straight-line min-jerk moves between optimally assigned targets.
    Returns (times (T,), positions (T, n, 3), plan).
    """
    home = HomeGrid().positions(n)
    lift = home + [0, 0, 10]
    r = n * 3.0 / (2 * math.pi)
    ang = 2 * math.pi * np.arange(n) / n
    ring_pts = np.stack([r * np.cos(ang), r * np.sin(ang), np.full(n, 20.0)], axis=1)
    ring = ring_pts[assign(lift, ring_pts).perm]
    descend_pts = lift
    descend = descend_pts[assign(ring, descend_pts).perm]
    land = descend - [0, 0, 10]
    kt = np.array([0.0, 8.0, 20.0, 30.0, 42.0, 54.0])
    kp = np.stack([home, lift, ring, ring, descend, land])
    labels = ("home", "lift", "ring", "ring", "descend", "land")
    times = np.arange(0, int(round(kt[-1] * rate)) + 1) / rate
    pos = np.empty((len(times), n, 3))
    for k in range(len(kt) - 1):
        sel = (times >= kt[k]) & (times <= kt[k + 1])
        s = min_jerk((times[sel] - kt[k]) / (kt[k + 1] - kt[k]))
        pos[sel] = kp[k][None] + s[:, None, None] * (kp[k + 1] - kp[k])[None]
    colors = np.full((len(kt), n, 4), 255, dtype=np.uint8)
    plan = FlightPlan(times=kt, positions=kp, colors=colors, labels=labels)
    return times, pos, plan


LIMITS = Limits(geofence=Geofence(ceiling=30.0))


@pytest.fixture(scope="module")
def show():
    return synthetic_show()


def frame(times, t):
    return int(round(t * RATE))


def only(report, check):
    return [f for f in report.findings if f.check == check]


# ---------------------------------------------------------------- clean show
def test_clean_show_passes(show):
    times, pos, plan = show
    rep = verify(times, pos, limits=LIMITS, plan=plan)
    assert rep.ok, rep.summary()
    assert rep.findings == ()
    sep = rep.check("min_separation")
    assert sep.passed and sep.exact
    assert LIMITS.min_separation < sep.value <= 3.0 + 1e-9
    # brute-force cross-check of the reported closest approach
    n = pos.shape[1]
    i, j = np.array(list(combinations(range(n), 2))).T
    d, _ = closest_approach(pos[:-1, i], pos[1:, i], pos[:-1, j], pos[1:, j])
    assert sep.value == pytest.approx(d.min(), abs=1e-9)
    assert rep.check("max_speed_xy").value < LIMITS.max_speed_xy
    assert rep.series.min_separation.shape == times.shape
    assert rep.series.speed_xy.shape == times.shape


def test_geofence_clearance_reported(show):
    times, pos, plan = show
    fence = Geofence(floor=-1.0, ceiling=30.0, xmin=-100, xmax=100, ymin=-100, ymax=100)
    c = verify(times, pos, limits=Limits(geofence=fence), plan=plan).check("geofence")
    assert c.passed and c.value == pytest.approx(-1.0)  # 1 m above the floor on the ground
    fence = Geofence(floor=-5.0, ceiling=21.5, xmin=-100, xmax=100, ymin=-100, ymax=100)
    c = verify(times, pos, limits=Limits(geofence=fence), plan=plan).check("geofence")
    assert c.passed and c.value == pytest.approx(-1.5) and 20.0 <= c.time <= 30.0  # the ring


def test_clean_show_float32_passes(show):
    times, pos, plan = show
    rep = verify(times, pos.astype(np.float32), limits=LIMITS, plan=plan)
    assert rep.ok, rep.summary()


# ---------------------------------------------------------------- mutations
def test_swap_crossing_between_samples_is_caught(show):
    """Two ring neighbours swap places in one interval of the hold: every sample keeps
    them 3 m apart, but their segments cross at the middle of the interval."""
    times, pos, plan = show
    pos = pos.copy()
    ring = plan.positions[2]
    i = 0
    j = int(np.argsort(np.linalg.norm(ring - ring[i], axis=1))[1])
    k = frame(times, 25.0)
    pos[k + 1 :, [i, j]] = pos[k + 1 :, [j, i]]
    # a sample-only checker sees nothing:
    d_samples = np.linalg.norm(pos[:, i] - pos[:, j], axis=1)
    assert d_samples.min() > 2.0
    rep = verify(times, pos, limits=LIMITS, plan=plan)
    assert not rep.ok
    fs = only(rep, "min_separation")
    assert len(fs) == 1
    f = fs[0]
    assert f.drones == tuple(sorted((i, j)))
    assert f.value == pytest.approx(0.0, abs=1e-9)
    assert times[k] <= f.time < f.end <= times[k + 1]
    c = rep.check("min_separation")
    assert not c.passed and c.time == pytest.approx(times[k] + 0.05)
    assert f.where == "ring"


def test_head_on_pass_within_speed_limits_missed_by_samples():
    """Two drones pass head-on at legal speed, 1.3 m apart, crossing mid-interval: every
    sample is >= 1.5 m apart, the continuous closest approach is 1.3 m."""
    rate = 10.0
    D = 6.4
    length = 7.9 * D / 1.875  # peak min-jerk speed 7.9 m/s
    t_mid = 3.25  # half-way between samples 3.2 and 3.3
    times = np.arange(0, 66) / rate
    s = min_jerk((times - (t_mid - D / 2)) / D)
    x = -length / 2 + length * s
    pos = np.zeros((len(times), 2, 3))
    pos[:, 0, 0], pos[:, 1, 0] = x, -x
    pos[:, 0, 1], pos[:, 1, 1] = 0.65, -0.65
    pos[:, :, 2] = 10.0
    d_samples = np.linalg.norm(pos[:, 0] - pos[:, 1], axis=1)
    assert d_samples.min() > 1.5  # a sample-only checker passes this
    rep = verify(times, pos, limits=Limits(), plan=None)
    assert rep.check("max_speed_xy").passed and rep.check("max_acceleration").passed
    (f,) = only(rep, "min_separation")
    assert f.drones == (0, 1)
    assert f.value == pytest.approx(1.3, abs=1e-6)
    assert 3.2 < f.time < 3.25 < f.end < 3.3
    # entry and exit times match a fine sampling of the straight segments
    u = np.linspace(0, 1, 100001)[:, None]
    k = 32
    gap = np.linalg.norm(
        (pos[k, 0] + u * (pos[k + 1, 0] - pos[k, 0]))
        - (pos[k, 1] + u * (pos[k + 1, 1] - pos[k, 1])),
        axis=1,
    )
    inside = times[k] + u[gap < 1.5, 0] * (times[k + 1] - times[k])
    assert f.time == pytest.approx(inside.min(), abs=1e-5)
    assert f.end == pytest.approx(inside.max(), abs=1e-5)
    assert rep.check("min_separation").time == pytest.approx(3.25, abs=1e-3)


def test_speed_spike_is_caught(show):
    times, pos, plan = show
    pos = pos.copy()
    k, m = frame(times, 35.0), 7
    pos[k, m, 0] += 2.0  # 20 m/s horizontal in and out of frame k
    rep = verify(times, pos, limits=LIMITS, plan=plan)
    fs = only(rep, "max_speed_xy")
    assert len(fs) == 1 and fs[0].drones == (m,)
    assert fs[0].time == pytest.approx(times[k - 1]) and fs[0].end == pytest.approx(times[k + 1])
    assert fs[0].value > 19.0
    assert only(rep, "max_acceleration")[0].drones == (m,)
    assert rep.check("max_speed_xy").drones == (m,)
    assert not rep.ok


def test_above_ceiling_is_caught(show):
    times, pos, plan = show
    pos = pos.copy()
    m = 11
    k0, k1 = frame(times, 24.0), frame(times, 26.0)
    pos[k0 : k1 + 1, m, 2] = 32.0  # 2 m above the 30 m ceiling
    limits = Limits(max_altitude=31.0, geofence=Geofence(ceiling=30.0))
    rep = verify(times, pos, limits=limits, plan=plan)
    (g,) = only(rep, "geofence")
    assert g.drones == (m,) and g.value == pytest.approx(2.0)
    assert g.time == pytest.approx(24.0) and g.end == pytest.approx(26.0)
    (a,) = only(rep, "max_altitude")
    assert a.drones == (m,) and a.value == pytest.approx(32.0)
    assert {f.drones for f in only(rep, "hold")} == {(m,)}


def test_late_arrival_is_caught(show):
    times, pos, plan = show
    pos = pos.copy()
    m = 5
    t0, t1 = 8.0, 20.0
    sel = (times >= t0) & (times <= t1 + 2.0)
    s = min_jerk((times[sel] - t0 - 2.0) / (t1 - t0))  # starts 2 s late, arrives 2 s late
    pos[sel, m] = plan.positions[1, m] + s[:, None] * (plan.positions[2, m] - plan.positions[1, m])
    rep = verify(times, pos, limits=LIMITS, plan=plan)
    (f,) = only(rep, "arrival")
    assert f.drones == (m,) and f.time == pytest.approx(20.0) and f.where == "ring"
    assert f.value > LIMITS.arrival_tolerance
    assert {x.drones for x in only(rep, "hold")} == {(m,)}
    assert not rep.ok


def test_not_on_home_slot_at_land(show):
    times, pos, plan = show
    pos = pos.copy()
    pos[-5:, 3, 0] += 1.0
    rep = verify(times, pos, limits=LIMITS, plan=plan)
    (f,) = only(rep, "land")
    assert f.drones == (3,) and f.value == pytest.approx(1.0) and f.time == pytest.approx(54.0)


def test_polygon_geofence_catches_notch_cut():
    """An L-shaped fence: a segment between two inside frames cuts the outside corner."""
    poly = ((0, 0), (20, 0), (20, 10), (10, 10), (10, 20), (0, 20))
    times = np.array([0.0, 1.0, 2.0])
    pos = np.zeros((3, 2, 3))
    pos[:, :, 2] = 5.0
    pos[:, 0, :2] = [[2, 2], [5, 5], [8, 8]]  # well inside
    pos[:, 1, :2] = [[15, 5], [15, 8], [8, 15]]  # 15,8 -> 8,15 cuts the notch at (10,10)
    lim = Limits(max_speed_xy=100, max_acceleration=100, geofence=Geofence(polygon=poly))
    rep = verify(times, pos, limits=lim, plan=None)
    fs = only(rep, "geofence")
    assert [f.drones for f in fs] == [(1,)]
    assert fs[0].time == pytest.approx(1.0) and fs[0].value > 0.5
    pos[2, 1, :2] = [25, 25]  # now the last frame is outside too
    rep = verify(times, pos, limits=lim, plan=None)
    assert only(rep, "geofence")[0].value > 5.0


def test_flight_time(show):
    times, pos, plan = show
    rep = verify(times, pos, limits=Limits(max_flight_time=40.0), plan=plan)
    c = rep.check("max_flight_time")
    assert not c.passed and c.count == pos.shape[1]
    assert 51.0 <= c.value <= 54.0
    assert verify(times, pos, limits=Limits(max_flight_time=55.0), plan=plan).ok


def test_external_findings_fail_under_their_own_name(show):
    times, pos, plan = show
    f = Finding("spacing", "ring spacing 1.2 m < 1.5 m", value=1.2, limit=1.5, where="ring")
    rep = verify(times, pos, limits=LIMITS, plan=plan, findings=[f])
    assert not rep.ok
    assert rep.check("spacing").passed is False
    assert f in rep.findings
    assert "spacing" in rep.summary()
    cases = ET.fromstring(rep.to_junit()).findall(".//testcase")
    (case,) = [c for c in cases if c.get("name").startswith("spacing")]
    assert case.get("name") == "spacing [ring]" and case.find("failure") is not None


def test_nan_positions_fail(show):
    times, pos, plan = show
    pos = pos.copy()
    pos[100, 4, 2] = np.nan
    rep = verify(times, pos, limits=LIMITS, plan=plan)
    assert not rep.ok and only(rep, "finite")[0].drones == (4,)


def test_bad_input_raises(show):
    times, pos, plan = show
    with pytest.raises(InputError):
        verify(times[:-1], pos, limits=LIMITS, plan=plan)
    with pytest.raises(InputError):
        verify(times[::-1], pos, limits=LIMITS, plan=plan)
    with pytest.raises(InputError):
        verify(times, pos[..., :2], limits=LIMITS, plan=plan)


# ---------------------------------------------------------------- reports
def test_report_outputs(show, tmp_path):
    times, pos, plan = show
    pos = pos.copy()
    pos[frame(times, 35.0), 7, 0] += 2.0
    rep = verify(times, pos, limits=LIMITS, plan=plan, name="demo")
    d = json.loads(rep.to_json())
    assert d["schema"] == "showc.verify.report" and d["version"] == 1 and d["ok"] is False
    assert len(d["violations"]) == len(rep.findings)
    v = next(v for v in d["violations"] if v["check"] == "max_speed_xy")
    assert v["drones"] == [7] and v["start"] < v["end"]
    assert {c["name"] for c in d["checks"]} >= {"min_separation", "max_speed_xy", "arrival"}
    assert d["closest_approach"]["exact"] is True

    root = ET.fromstring(rep.to_junit())
    cases = root.findall(".//testcase")
    names = {c.get("name") for c in cases}
    assert "min_separation [ring]" in names and "max_speed_xy [ring -> descend]" in names
    assert "arrival [ring]" in names and "arrival [lift -> ring]" not in names
    assert "land [show]" in names and "max_flight_time [show]" in names
    failed = {c.get("name") for c in cases if c.find("failure") is not None}
    assert "max_speed_xy [ring -> descend]" in failed
    assert "max_speed_xy [ring]" not in failed
    assert int(root.find("testsuite").get("failures")) == len(failed)

    text = rep.summary()
    assert "FAIL max_speed_xy" in text and "PASS min_separation" in text

    png = rep.plot(tmp_path / "r.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    page = rep.plot(tmp_path / "r.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and "<svg" in page and "src=" not in page


def test_windows_follow_plan_labels(show):
    times, pos, plan = show
    rep = verify(times, pos, limits=LIMITS, plan=plan)
    assert [w.label for w in rep.windows] == [
        "home -> lift",
        "lift",
        "lift -> ring",
        "ring",
        "ring -> descend",
        "descend",
        "descend -> land",
    ]


# ---------------------------------------------------------------- geometry
coord = st.floats(-20, 20, allow_nan=False)
vec = st.tuples(coord, coord, coord)


@settings(max_examples=200, deadline=None)
@given(vec, vec, vec, vec)
def test_closest_approach_matches_fine_sampling(p0, p1, q0, q1):
    p0, p1, q0, q1 = map(np.array, (p0, p1, q0, q1))
    d, s = closest_approach(p0, p1, q0, q1)
    u = np.linspace(0, 1, 20001)[:, None]
    dd = np.linalg.norm((p0 + u * (p1 - p0)) - (q0 + u * (q1 - q0)), axis=1)
    # sampling step 5e-5 of the interval; relative speed <= 140 m/interval
    assert float(d) <= dd.min() + 1e-9
    assert float(d) >= dd.min() - 140 * 5e-5
    at = np.linalg.norm((p0 + s * (p1 - p0)) - (q0 + s * (q1 - q0)))
    assert at == pytest.approx(float(d), abs=1e-9)


@settings(max_examples=25, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.integers(2, 25),
    st.floats(0.05, 4.0),
    st.sampled_from([np.float64, np.float32]),
)
def test_broad_phase_matches_all_pairs(seed, n, skin, dtype):
    """Random walks dense enough to come close: verify's per-interval minimum equals the
    all-pairs brute force, whatever the skin."""
    rng = np.random.default_rng(seed)
    T = 30
    start = rng.uniform(-6, 6, size=(n, 3))
    steps = rng.normal(scale=rng.uniform(0.05, 1.5), size=(T - 1, n, 3))
    pos = np.concatenate([start[None], start[None] + np.cumsum(steps, axis=0)]).astype(dtype)
    times = np.arange(T) / RATE
    lim = Limits(min_separation=1.5)
    rep = verify(times, pos, limits=lim, plan=None, options=VerifyOptions(skin=skin))
    i, j = np.array(list(combinations(range(n), 2))).T
    p = pos.astype(np.float64)
    d, _ = closest_approach(p[:-1, i], p[1:, i], p[:-1, j], p[1:, j])  # (T-1, pairs)
    per_int = d.min(axis=1)
    per_frame = np.minimum(np.r_[per_int, np.inf], np.r_[np.inf, per_int])
    expect = np.minimum(per_frame, rep.series.horizon)
    tol = 1e-4 if dtype == np.float32 else 1e-9
    np.testing.assert_allclose(rep.series.min_separation, expect, atol=tol)
    bad = {tuple(int(x) for x in (i[m], j[m])) for m in np.flatnonzero((d < 1.5 - tol).any(0))}
    found = {f.drones for f in rep.findings if f.check == "min_separation"}
    assert bad <= found
    assert found <= {
        tuple(int(x) for x in (i[m], j[m])) for m in np.flatnonzero((d < 1.5 + tol).any(0))
    }


@settings(max_examples=25, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.integers(2, 30),
    st.floats(-0.6, 0.6),
    st.floats(-0.04, 0.04),
    st.floats(0.0, 0.3),
    st.sampled_from([np.float64, np.float32]),
)
def test_broad_phase_sound_under_rigid_and_scaling_motion(seed, n, turn, grow, noise, dtype):
    """Formations that turn, shrink/grow and translate (what the similarity model of the
    broad phase removes), plus per-drone noise and an occasional jump: per-interval minimum
    still equals the all-pairs brute force."""
    rng = np.random.default_rng(seed)
    T = 40
    base = rng.uniform(-5, 5, size=(n, 3))
    ang = np.cumsum(rng.normal(turn / T * 4, 0.05, size=T))
    scale = np.exp(np.cumsum(np.full(T, grow)))
    shift = np.cumsum(rng.normal(0, 0.8, size=(T, 3)), axis=0)
    c, s = np.cos(ang), np.sin(ang)
    R = np.zeros((T, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1
    pos = scale[:, None, None] * np.einsum("tij,nj->tni", R, base) + shift[:, None]
    pos += rng.normal(0, noise, size=pos.shape)
    if n > 2:
        pos[T // 2, rng.integers(n)] += rng.normal(0, 6, size=3)  # a jump
    pos = pos.astype(dtype)
    times = np.arange(T) / RATE
    rep = verify(times, pos, limits=Limits(), plan=None, options=VerifyOptions(skin=1.0))
    i, j = np.array(list(combinations(range(n), 2))).T
    p = pos.astype(np.float64)
    d, _ = closest_approach(p[:-1, i], p[1:, i], p[:-1, j], p[1:, j])
    per_int = d.min(axis=1)
    per_frame = np.minimum(np.r_[per_int, np.inf], np.r_[np.inf, per_int])
    tol = 1e-4 if dtype == np.float32 else 1e-9
    np.testing.assert_allclose(
        rep.series.min_separation, np.minimum(per_frame, rep.series.horizon), atol=tol
    )


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_shrinking_turning_formation(dtype):
    """A 4 m lattice that shrinks to 1.2 m while turning: the broad phase reuses its pairs
    over long epochs (the similarity model) and still sees every pair come close."""
    T = 61
    g = np.stack(np.meshgrid(np.arange(6), np.arange(6), [0.0], indexing="ij"), -1).reshape(-1, 3)
    base = (g - g.mean(axis=0)) * 4.0
    s = np.linspace(1.0, 0.3, T)
    ang = np.linspace(0, 1.0, T)
    c, sn = np.cos(ang), np.sin(ang)
    R = np.zeros((T, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -sn, sn, c, 1
    pos = (s[:, None, None] * np.einsum("tij,nj->tni", R, base) + [50.0, -20.0, 30.0]).astype(dtype)
    times = np.arange(T) / RATE
    rep = verify(times, pos, limits=Limits(max_speed_xy=100), plan=None)
    # segment chords of a turning lattice are a hair shorter than the spacing at the frames
    i, j = np.array(list(combinations(range(len(base)), 2))).T
    p = pos.astype(np.float64)
    d, _ = closest_approach(p[:-1, i], p[1:, i], p[:-1, j], p[1:, j])
    per_int = d.min(axis=1)
    per_frame = np.minimum(np.r_[per_int, np.inf], np.r_[np.inf, per_int])
    tol = 1e-4 if dtype == np.float32 else 1e-9
    np.testing.assert_allclose(rep.series.min_separation, np.minimum(per_frame, 3.0), atol=tol)
    assert rep.extra["separation_stats"]["tree_builds"] < T / 3  # candidates were reused
    first = min(f.time for f in rep.findings if f.check == "min_separation")
    t_cross = np.interp(1.5, (4 * s)[::-1], times[::-1])
    assert abs(first - t_cross) < 0.1
    n_close = len(rep.findings)
    assert n_close == 60  # every lattice-neighbour pair (2 * 6 * 5), once each


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(-3e-5, 3e-5), st.floats(10.0, 400.0))
def test_float32_kinematics_decided_in_float64(seed, rel, offset):
    """Speeds and accelerations within a hair of the limit: the verdict on float32 data is
    the one float64 arithmetic gives on the same float32 numbers."""
    rng = np.random.default_rng(seed)
    T, n = 12, 5
    lim = Limits(min_separation=0.1)
    v = lim.max_speed_xy * (1 + rel)
    t = np.arange(T) / RATE
    pos = np.zeros((T, n, 3))
    pos[:, :, 0] = offset + v * t[:, None] + np.arange(n) * 3.0
    pos[:, :, 1] = rng.uniform(-50, 50, size=n)
    pos[:, :, 2] = 20.0
    pos[T // 2 :, 2, 2] += (
        0.5 * lim.max_acceleration * (1 + rel) * (t[T // 2 :] - t[T // 2 - 1]) ** 2
    )
    p32 = pos.astype(np.float32)
    rep = verify(t, p32, limits=lim, plan=None)
    p = p32.astype(np.float64)
    V = np.diff(p, axis=0) * RATE
    sxy = np.hypot(V[..., 0], V[..., 1])
    A = np.linalg.norm(np.diff(V, axis=0) * RATE, axis=2)
    assert rep.check("max_speed_xy").passed == bool(sxy.max() <= lim.max_speed_xy)
    assert rep.check("max_speed_xy").value == pytest.approx(sxy.max(), rel=1e-12)
    assert rep.check("max_acceleration").passed == bool(A.max() <= lim.max_acceleration)


def test_single_frame_and_static_show():
    pos = HomeGrid(spacing=1.0).positions(9)[None]
    rep = verify(np.array([0.0]), pos, limits=Limits(), plan=None)
    (c,) = [c for c in rep.checks if c.name == "min_separation"]
    assert not c.passed and c.value == pytest.approx(1.0)
    assert len(only(rep, "min_separation")) == 20  # 3 x 3 grid: 12 edges + 8 diagonals (1.41 m)


def test_keyframes_between_frames_are_interpolated():
    """A keyframe at 1.234 s (not on the 10 Hz grid) is checked at 1.234 s exactly."""
    times = np.arange(0, 31) / RATE
    pos = np.zeros((len(times), 1, 3))
    pos[:, 0, 0] = 2.0 * times  # 2 m/s along x
    pos[:, 0, 2] = 5.0
    at = 1.234
    target = np.array([[2.0 * at, 0.0, 5.0]])
    kp = np.stack([pos[0], target, pos[-1]])
    plan = FlightPlan(
        np.array([0.0, at, 3.0]), kp, np.zeros((3, 1, 4), np.uint8), ("home", "dot", "land")
    )
    lim = Limits(arrival_tolerance=0.01)
    assert verify(times, pos, limits=lim, plan=plan).check("arrival").passed
    kp[1, 0, 0] += 0.05  # 5 cm ahead of where the drone is at 1.234 s
    rep = verify(times, pos, limits=lim, plan=plan)
    (f,) = only(rep, "arrival")
    assert f.time == pytest.approx(at) and f.value == pytest.approx(0.05)


def test_degenerate_pile_up_fails_without_exhausting_memory():
    """400 drones piled on 4 spots: more pairs than the budget fails, never passes."""
    rng = np.random.default_rng(1)
    T, n = 5, 400
    pos = np.repeat(rng.integers(0, 2, size=(1, n, 3)).astype(float), T, axis=0)
    times = np.arange(T) / RATE
    rep = verify(times, pos, limits=Limits(), plan=None, options=VerifyOptions(max_pairs=1000))
    c = rep.check("min_separation")
    assert not c.passed and c.value == 0.0
    assert any("not verified" in f.message for f in only(rep, "min_separation"))
    full = verify(times, pos, limits=Limits(), plan=None)  # within the default budget
    assert not full.check("min_separation").passed and full.check("min_separation").value == 0.0


@pytest.mark.parametrize("seed", range(4))
def test_swarm_series_matches_brute_force(seed):
    """A dense random swarm (hundreds of candidate pairs, minimum moving from pair to pair):
    the per-frame closest approach equals the all-pairs brute force at every frame."""
    rng = np.random.default_rng(seed)
    T, n = 60, 60
    start = rng.uniform(-5, 5, size=(n, 3))
    vel = rng.normal(0, 1.0, size=(n, 3))
    acc = rng.normal(0, 0.5, size=(T, n, 3))
    v = vel[None] + np.cumsum(acc, axis=0) / RATE
    pos = start[None] + np.cumsum(v, axis=0) / RATE
    times = np.arange(T) / RATE
    rep = verify(times, pos, limits=Limits(min_separation=1.5), plan=None)
    assert rep.extra["separation_stats"]["pair_intervals_skipped"] > 0  # both stages ran
    i, j = np.array(list(combinations(range(n), 2))).T
    d, _ = closest_approach(pos[:-1, i], pos[1:, i], pos[:-1, j], pos[1:, j])
    per_int = d.min(axis=1)
    per_frame = np.minimum(np.r_[per_int, np.inf], np.r_[np.inf, per_int])
    np.testing.assert_allclose(
        rep.series.min_separation, np.minimum(per_frame, rep.series.horizon), atol=1e-9
    )
    bad = {(int(i[m]), int(j[m])) for m in np.flatnonzero((d < 1.5).any(axis=0))}
    assert {f.drones for f in only(rep, "min_separation")} == bad


def test_second_stage_pairs_are_not_skipped_when_they_are_closest():
    """Loose-bound pairs (moving) are evaluated first; static pairs at 2.4 m must still be
    found as the closest wherever the moving pairs (2.0..3.0 m apart) are farther."""
    rng = np.random.default_rng(7)
    T, npairs = 21, 40
    t = np.arange(T) / (T - 1)
    cells = np.stack(np.meshgrid(np.arange(9), np.arange(9), indexing="ij"), -1).reshape(-1, 2)
    centres = np.zeros((2 * npairs, 3))
    centres[:, :2] = cells[: 2 * npairs] * 12.0
    axis = rng.normal(size=(2 * npairs, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    pos = np.zeros((T, 4 * npairs, 3))
    # static pairs 0..npairs-1 at 2.4 m
    for p in range(npairs):
        pos[:, 2 * p] = centres[p] - 1.2 * axis[p]
        pos[:, 2 * p + 1] = centres[p] + 1.2 * axis[p]
    # moving pairs: drift 0.8 m (directions cancel out) and breathe 2.0..3.0 m
    sep = 2.5 + 0.5 * np.sin(2 * np.pi * 2 * t)
    for q in range(npairs):
        p = npairs + q
        drift = (1 if q % 2 else -1) * axis[p - q % 2] * 0.8
        c = centres[p][None] + drift[None] * t[:, None]
        pos[:, 2 * p] = c - 0.5 * sep[:, None] * axis[p]
        pos[:, 2 * p + 1] = c + 0.5 * sep[:, None] * axis[p]
    times = np.arange(T) / RATE
    rep = verify(times, pos, limits=Limits(max_speed_xy=50), plan=None)
    n = pos.shape[1]
    i, j = np.array(list(combinations(range(n), 2))).T
    d, _ = closest_approach(pos[:-1, i], pos[1:, i], pos[:-1, j], pos[1:, j])
    per_int = d.min(axis=1)
    per_frame = np.minimum(np.r_[per_int, np.inf], np.r_[np.inf, per_int])
    assert (np.abs(per_frame - 2.4) < 1e-9).sum() > 3  # the static pairs matter somewhere
    np.testing.assert_allclose(rep.series.min_separation, np.minimum(per_frame, 3.0), atol=1e-9)


def test_json_schema_keys_are_stable(show):
    """The documented schema (version 1): renaming or dropping a key is a breaking change."""
    times, pos, plan = show
    pos = pos.copy()
    pos[frame(times, 35.0), 7, 0] += 2.0
    d = json.loads(verify(times, pos, limits=LIMITS, plan=plan).to_json())
    assert set(d) == {
        "schema", "version", "ok", "name", "drones", "frames", "start", "end", "limits",
        "checks", "violations", "windows", "closest_approach", "peaks",
        "planning", "warnings",  # added within version 1
    }  # fmt: skip
    assert set(d["checks"][0]) == {
        "name", "passed", "skipped", "value", "limit", "unit", "sense", "drones", "time",
        "count", "exact",
    }  # fmt: skip
    assert set(d["violations"][0]) == {
        "check", "message", "drones", "start", "end", "value", "limit", "where",
        "severity", "planning", "cause",  # added within version 1
    }  # fmt: skip
    assert set(d["windows"][0]) == {"label", "kind", "start", "end"}
    assert set(d["closest_approach"]) == {"distance", "time", "drones", "exact"}
    assert set(d["peaks"]["max_speed_xy"]) == {"value", "time", "drone"}
    assert set(d["limits"]) >= {"min_separation", "max_speed_xy", "geofence"}
