"""Properties: for every check, the verifier's fast path (blocks, float32 screening, epochs,
trackers, runs) against a brute-force evaluation over all drones and frames in float64 of
the same numbers, on random trajectories in float32 and float64.

The brute force is written from the definition of each check, independently of the
verifier: per segment / frame values with plain numpy, every pair's exact closest
approach on every segment (``closest_approach``), point distances to the polygon with
shapely, interpolation with ``np.interp``. Limits are drawn between the smallest and the
largest brute-force value, so both verdicts occur, never exactly at a value.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from showc.show import FlightPlan, Geofence, Limits
from showc.verify import GEOFENCE_TOLERANCE, GROUND_TOLERANCE, closest_approach, verify

BIG = Limits(
    min_separation=1e-6,
    max_speed_xy=1e9,
    max_speed_up=1e9,
    max_speed_down=1e9,
    max_acceleration=1e9,
    max_altitude=1e9,
    arrival_tolerance=1e9,
)
CASES = dict(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 7),
    T=st.integers(2, 24),
    dtype=st.sampled_from([np.float64, np.float32]),
    rate=st.sampled_from([1.0, 10.0, 24.0]),
    short=st.floats(0.0, 0.9),
)
PROP = settings(max_examples=40, deadline=None)


def walk(seed, n, T, dtype, rate, short, scale=1.0):
    """(times (T,), positions (T, n, 3) dtype, rng): a random walk on the export grid,
    the last frame ``short`` of a step early (land off the grid)."""
    rng = np.random.default_rng(seed)
    times = np.arange(T) / rate
    if T >= 3:
        times[-1] -= short / rate
    start = rng.uniform(-6, 6, size=(n, 3))
    start[:, 2] = rng.uniform(-1, 8, size=n)
    steps = rng.normal(0, rng.uniform(0.05, 2.0) * scale, size=(T - 1, n, 3))
    pos = np.concatenate([start[None], start[None] + np.cumsum(steps, axis=0)])
    return times, pos.astype(dtype), rng


def limit_between(rng, values):
    """A limit strictly inside the range of ``values`` (or just above a single value)."""
    lo, hi = float(np.min(values)), float(np.max(values))
    if hi - lo < 1e-9:
        return hi + 0.5 + abs(hi)
    return lo + (hi - lo) * rng.uniform(0.05, 0.95)


def runs(V, limit):
    """Violation runs of (index, drone) values V (I, N) > limit: [(drone, first, last, max)]."""
    out = []
    for d in range(V.shape[1]):
        bad = np.flatnonzero(V[:, d] > limit)
        if not bad.size:
            continue
        cut = np.flatnonzero(np.diff(bad) > 1) + 1
        for r in np.split(bad, cut):
            out.append((d, int(r[0]), int(r[-1]), float(V[r, d].max())))
    return sorted(out)


def assert_tracker_check(rep, name, V, limit, times, span):
    """Fast path == brute force for a per-drone check with values V (I, N), larger worse."""
    c = rep.check(name)
    expect = runs(V, limit)
    assert c.passed == (not expect)
    assert c.count == len(expect)
    assert c.value == pytest.approx(V.max(), rel=1e-12, abs=1e-12)
    fs = sorted((f.drones[0], f.time, f.end, f.value) for f in rep.findings if f.check == name)
    assert len(fs) == len(expect)
    for (d, k0, k1, v), (fd, ft0, ft1, fv) in zip(expect, fs, strict=True):
        assert fd == d and fv == pytest.approx(v, rel=1e-12, abs=1e-12)
        assert ft0 == times[k0] and ft1 == times[k1 + span]


def f64(pos):
    return pos.astype(np.float64)


# ---------------------------------------------------------------- kinematics
def velocities(times, p):
    return np.diff(p, axis=0) / np.diff(times)[:, None, None]


@PROP
@given(**CASES)
def test_speed_xy_matches_brute_force(seed, n, T, dtype, rate, short):
    times, pos, rng = walk(seed, n, T, dtype, rate, short)
    V = velocities(times, f64(pos))
    sxy = np.hypot(V[..., 0], V[..., 1])
    lim = limit_between(rng, sxy)
    rep = verify(times, pos, limits=Limits(**{**BIG.__dict__, "max_speed_xy": lim}), plan=None)
    assert_tracker_check(rep, "max_speed_xy", sxy, lim, times, 1)


@PROP
@given(**CASES)
def test_speed_up_matches_brute_force(seed, n, T, dtype, rate, short):
    times, pos, rng = walk(seed, n, T, dtype, rate, short)
    up = velocities(times, f64(pos))[..., 2]
    lim = limit_between(rng, np.abs(up))
    rep = verify(times, pos, limits=Limits(**{**BIG.__dict__, "max_speed_up": lim}), plan=None)
    assert_tracker_check(rep, "max_speed_up", up, lim, times, 1)


@PROP
@given(**CASES)
def test_speed_down_matches_brute_force(seed, n, T, dtype, rate, short):
    times, pos, rng = walk(seed, n, T, dtype, rate, short)
    down = -velocities(times, f64(pos))[..., 2]
    lim = limit_between(rng, np.abs(down))
    rep = verify(times, pos, limits=Limits(**{**BIG.__dict__, "max_speed_down": lim}), plan=None)
    assert_tracker_check(rep, "max_speed_down", down, lim, times, 1)


@PROP
@given(**{**CASES, "T": st.integers(3, 24)})
def test_acceleration_matches_brute_force(seed, n, T, dtype, rate, short):
    times, pos, rng = walk(seed, n, T, dtype, rate, short)
    V = velocities(times, f64(pos))
    h = (times[2:] - times[:-2]) / 2
    A = np.zeros((T, n))
    A[1:-1] = np.linalg.norm(np.diff(V, axis=0) / h[:, None, None], axis=2)
    lim = limit_between(rng, A[1:-1])
    rep = verify(times, pos, limits=Limits(**{**BIG.__dict__, "max_acceleration": lim}), plan=None)
    assert_tracker_check(rep, "max_acceleration", A, lim, times, 0)


@PROP
@given(**CASES)
def test_altitude_matches_brute_force(seed, n, T, dtype, rate, short):
    times, pos, rng = walk(seed, n, T, dtype, rate, short)
    z = f64(pos)[..., 2]  # no plan: the home plane is z = 0
    lim = limit_between(rng, np.abs(z) + 0.1)
    rep = verify(times, pos, limits=Limits(**{**BIG.__dict__, "max_altitude": lim}), plan=None)
    assert_tracker_check(rep, "max_altitude", z, lim, times, 0)


@PROP
@given(**CASES, home=st.floats(-3.0, 3.0))
def test_ground_matches_brute_force(seed, n, T, dtype, rate, short, home):
    """Depth below the home plane (the plan's lowest home slot): the lowest drone counts."""
    times, pos, rng = walk(seed, n, T, dtype, rate, short)
    p = f64(pos)
    kp = np.stack([p[0], p[-1]])
    kp[0, :, 2] = np.maximum(kp[0, :, 2], home)
    kp[0, 0, 2] = home  # the home plane
    plan = FlightPlan(times[[0, -1]], kp, np.zeros((2, n, 4), np.uint8), ("home", "land"))
    depth = home - p[..., 2]
    rep = verify(times, pos, limits=BIG, plan=plan)
    assert_tracker_check(rep, "ground", depth, GROUND_TOLERANCE, times, 0)
    # the ground check is not the altitude check turned round: its worst is the lowest drone
    assert rep.check("ground").drones == (int(np.unravel_index(depth.argmax(), depth.shape)[1]),)


# ---------------------------------------------------------------- geofence
@PROP
@given(**CASES, box=st.tuples(*[st.floats(-4.0, 4.0)] * 6))
def test_geofence_box_matches_brute_force(seed, n, T, dtype, rate, short, box):
    """Box excess per frame (a maximum of linear functions: convex along a segment, so the
    frames hold every segment's maximum; also checked here by sampling the segments)."""
    times, pos, rng = walk(seed, n, T, dtype, rate, short)
    b = sorted(box[:2]), sorted(box[2:4]), sorted(box[4:])
    g = Geofence(floor=b[2][0], ceiling=b[2][1] + 4, xmin=b[0][0] - 2, xmax=b[0][1] + 2,
                 ymin=b[1][0] - 2, ymax=b[1][1] + 2)  # fmt: skip
    p = f64(pos)

    def excess(X):
        x, y, z = X[..., 0], X[..., 1], X[..., 2]
        return np.maximum.reduce(
            [g.xmin - x, x - g.xmax, g.ymin - y, y - g.ymax, g.floor - z, z - g.ceiling]
        )

    E = excess(p)
    u = np.linspace(0, 1, 33)[:, None, None, None]
    inner = excess(p[:-1] + u * (p[1:] - p[:-1])).max(axis=0)  # (T-1, n)
    assert np.all(inner <= np.maximum(E[:-1], E[1:]) + 1e-9)
    rep = verify(times, pos, limits=Limits(**{**BIG.__dict__, "geofence": g}), plan=None)
    c = rep.check("geofence")
    if (E > GEOFENCE_TOLERANCE).any():
        assert_tracker_check(rep, "geofence", E, GEOFENCE_TOLERANCE, times, 0)
    else:
        assert c.passed and c.count == 0 and c.value == pytest.approx(E.max(), abs=1e-12)


@settings(max_examples=30, deadline=None)
@given(**CASES, slot=st.floats(0.3, 4.0), depth=st.floats(1.0, 9.0))
def test_geofence_polygon_matches_brute_force(seed, n, T, dtype, rate, short, slot, depth):
    """A non-convex polygon (a square with a slot cut from its north side) and random
    walks around its boundary: per frame the exact distance outside (shapely), per segment
    the largest distance outside sampled at 1025 points (within half a step of the truth:
    the distance to a set is 1-Lipschitz). The fast path's value lies in that bracket,
    every frame it flags is outside by more than the tolerance, every frame outside by more
    than the tolerance plus the bracket is flagged."""
    shapely = pytest.importorskip("shapely")
    times, pos, rng = walk(seed, n, T, dtype, rate, short, scale=2.0)
    x0 = rng.uniform(-3, 3 - slot)
    poly = ((-8, -8), (8, -8), (8, 8), (x0 + slot, 8), (x0 + slot, 8 - depth), (x0, 8 - depth),
            (x0, 8), (-8, 8))  # fmt: skip
    g = Geofence(floor=-1e6, ceiling=1e6, polygon=poly)
    P = shapely.Polygon(poly)
    p = f64(pos)[..., :2]
    fr = shapely.distance(shapely.points(p.reshape(-1, 2)), P).reshape(p.shape[:2])  # (T, n)
    S = 1025
    u = np.linspace(0, 1, S)[None, :, None, None]
    seg = p[:-1, None] + u * (p[1:] - p[:-1])[:, None]  # (T-1, S, n, 2)
    sd = shapely.distance(shapely.points(seg.reshape(-1, 2)), P).reshape(T - 1, S, n)
    half = np.linalg.norm(p[1:] - p[:-1], axis=2) / (S - 1) / 2  # (T-1, n)
    s_lo = sd.max(axis=1)  # truth per segment in [s_lo, s_lo + half]
    # per frame: the frame, and the segments touching it whose maximum is inside them
    inner = np.where(s_lo > np.maximum(fr[:-1], fr[1:]) + 1e-9, s_lo, 0.0)
    lo, hi = fr.copy(), fr.copy()
    for a, b in ((0, T - 1), (1, T)):  # segment k touches frames k and k + 1
        lo[a:b] = np.maximum(lo[a:b], inner)
        hi[a:b] = np.maximum(hi[a:b], s_lo + half)
    rep = verify(times, pos, limits=Limits(**{**BIG.__dict__, "geofence": g}), plan=None)
    c = rep.check("geofence")
    truth_lo, truth_hi = max(fr.max(), s_lo.max()), max(fr.max(), (s_lo + half).max())
    if truth_lo > GEOFENCE_TOLERANCE:
        assert not c.passed
    if truth_hi <= GEOFENCE_TOLERANCE:
        assert c.passed
    if not c.passed:
        assert truth_lo - 1e-9 <= c.value <= truth_hi + 1e-9
    flagged = set()
    for f in rep.findings:
        if f.check == "geofence":
            k0, k1 = np.searchsorted(times, [f.time, f.end])
            flagged |= {(int(k), f.drones[0]) for k in range(k0, k1 + 1)}
    must = {(int(k), int(d)) for k, d in np.argwhere(lo > GEOFENCE_TOLERANCE + 1e-9)}
    may = {(int(k), int(d)) for k, d in np.argwhere(hi > GEOFENCE_TOLERANCE - 1e-9)}
    assert must <= flagged <= may


# ---------------------------------------------------------------- separation
@settings(max_examples=60, deadline=None)
@given(**{**CASES, "n": st.integers(2, 9)}, long=st.booleans())
def test_min_separation_matches_all_pairs_exact(seed, n, T, dtype, rate, short, long):
    """Every pair's exact closest approach on every segment in float64: the same
    violations (pair, consecutive intervals), count, worst value and its pair; the value
    exact whenever a violation exists. ``long``: a few drones on long fast segments far
    from the origin (float32 rounding of large relative positions)."""
    times, pos, rng = walk(seed, n, T, dtype, rate, short)
    if long:
        p = f64(pos)
        p += rng.uniform(-3000, 3000, size=3)
        m = rng.integers(0, n)
        p[:, m] += np.linspace(-1, 1, T)[:, None] * rng.normal(0, 500, size=3)
        pos = p.astype(dtype)
    p = f64(pos)
    i, j = np.array(list(combinations(range(n), 2))).T
    d, s = closest_approach(p[:-1, i], p[1:, i], p[:-1, j], p[1:, j])  # (T-1, pairs)
    lim = limit_between(rng, d)
    rep = verify(times, pos, limits=Limits(**{**BIG.__dict__, "min_separation": lim}), plan=None)
    c = rep.check("min_separation")
    expect = runs(-d, -lim)  # larger -d is worse: d < lim
    assert c.passed == (not expect) and c.count == len(expect)
    fs = sorted((f.drones, f.time, f.end, f.value) for f in rep.findings if f.check == c.name)
    pairs = list(zip(i.tolist(), j.tolist(), strict=True))
    assert [x[0] for x in fs] == sorted(pairs[r[0]] for r in expect)
    got = {}
    for pr, t0, t1, v in fs:
        got.setdefault(pr, []).append((t0, t1, v))
    for q, k0, k1, negv in expect:
        runs_q = got[pairs[q]]
        # the run that covers intervals k0..k1: starts in interval k0, ends in k1
        (t0, t1, v) = next(x for x in runs_q if times[k0] <= x[0] <= times[k0 + 1] + 1e-12)
        assert times[k1] <= t1 <= times[min(k1 + 1, T - 1)]
        assert v == pytest.approx(-negv, abs=1e-9)
    if expect or dtype == np.float64:
        assert c.value == pytest.approx(min(d.min(), rep.series.horizon), abs=1e-9)
    else:  # float32, nothing below the limit: the screen's value, within its rounding bound
        q = np.einsum("...i,...i->...", p[:, i] - p[:, j], p[:, i] - p[:, j])
        bound = 64 * np.finfo(np.float32).eps * (q[:-1] + q[1:]).max()
        assert abs(c.value**2 - min(d.min(), rep.series.horizon) ** 2) <= bound + 1e-9
    if c.exact and expect:
        k = np.unravel_index(np.argmin(d), d.shape)
        assert d[k] == pytest.approx(c.value, abs=1e-9)


# ---------------------------------------------------------------- schedule
def plan_for(times, p, rng, hold: bool):
    """A plan through the trajectory: keyframes at random times near the drones' positions
    there (some off by more than a tolerance), optionally a hold (keyframes 1 and 2)."""
    n = p.shape[1]
    t_lo, t_hi = times[0], times[-1]
    kt = np.concatenate([[t_lo], np.sort(rng.uniform(t_lo, t_hi, size=3)), [t_hi]])
    at = np.stack([interp(times, p, t) for t in kt])
    kp = at + rng.normal(0, 0.15, size=at.shape) * (rng.uniform(size=(len(kt), n, 1)) < 0.5)
    if hold:
        kp[2] = kp[1]
    labels = ("home", "f1", "f2" if not hold else "f1", "f3", "land")
    return FlightPlan(kt, kp, np.zeros((len(kt), n, 4), np.uint8), labels)


def interp(times, p, t):
    n = p.shape[1]
    return np.array([[np.interp(t, times, p[:, d, c]) for c in range(3)] for d in range(n)])


@PROP
@given(**{**CASES, "T": st.integers(2, 24)}, hold=st.booleans(), tol=st.floats(0.05, 0.3))
def test_arrival_matches_brute_force(seed, n, T, dtype, rate, short, hold, tol):
    times, pos, rng = walk(seed, n, T, dtype, rate, short, scale=0.2)
    p = f64(pos)
    plan = plan_for(times, p, rng, hold)
    rep = verify(times, pos, limits=Limits(**{**BIG.__dict__, "arrival_tolerance": tol}),
                 plan=plan)  # fmt: skip
    expect = []
    worst = -np.inf
    for k in range(1, len(plan.times) - 1):
        if hold and k == 2:  # the end of the hold: the hold check's
            continue
        d = np.linalg.norm(interp(times, p, plan.times[k]) - plan.positions[k], axis=1)
        worst = max(worst, d.max())
        expect += [(int(m), float(plan.times[k]), float(d[m])) for m in np.flatnonzero(d > tol)]
    got = sorted((f.drones[0], f.time, f.value) for f in rep.findings if f.check == "arrival")
    assert len(got) == len(expect) and rep.check("arrival").count == len(expect)
    for (m, t, v), (gm, gt, gv) in zip(sorted(expect), got, strict=True):
        assert (gm, gt) == (m, t) and gv == pytest.approx(v, abs=1e-9)
    assert rep.check("arrival").value == pytest.approx(worst, abs=1e-9)


@PROP
@given(**CASES, tol=st.floats(0.05, 0.5))
def test_hold_matches_brute_force(seed, n, T, dtype, rate, short, tol):
    """The distance to a fixed target is convex along a segment: its maximum over a hold
    is at a frame inside it or at its ends (interpolated); also checked by sampling."""
    times, pos, rng = walk(seed, n, T, dtype, rate, short, scale=0.2)
    p = f64(pos)
    plan = plan_for(times, p, rng, True)
    t0, t1 = plan.times[1], plan.times[2]
    target = plan.positions[1]
    tt = np.concatenate([[t0], times[(times > t0) & (times < t1)], [t1]])
    dist = np.stack([np.linalg.norm(interp(times, p, t) - target, axis=1) for t in tt])
    fine = np.linspace(t0, t1, 801)
    dense = np.stack([np.linalg.norm(interp(times, p, t) - target, axis=1) for t in fine])
    assert dense.max() <= dist.max() + 1e-9
    rep = verify(times, pos, limits=Limits(**{**BIG.__dict__, "arrival_tolerance": tol}),
                 plan=plan)  # fmt: skip
    c = rep.check("hold")
    dmax = dist.max(axis=0)
    bad = np.flatnonzero(dmax > tol)
    assert c.count == bad.size and c.passed == (bad.size == 0)
    assert c.value == pytest.approx(dmax.max(), abs=1e-9)
    got = sorted((f.drones[0], f.value, f.time, f.end) for f in rep.findings if f.check == "hold")
    assert [g[0] for g in got] == bad.tolist()
    for m, (_, v, ft0, ft1) in zip(bad, got, strict=True):
        out = tt[dist[:, m] > tol]
        assert v == pytest.approx(dmax[m], abs=1e-9)
        assert ft0 == pytest.approx(out.min()) and ft1 == pytest.approx(out.max())


@PROP
@given(**CASES, tol=st.floats(0.05, 0.5))
def test_land_matches_brute_force(seed, n, T, dtype, rate, short, tol):
    times, pos, rng = walk(seed, n, T, dtype, rate, short, scale=0.2)
    p = f64(pos)
    plan = plan_for(times, p, rng, False)
    rep = verify(times, pos, limits=Limits(**{**BIG.__dict__, "arrival_tolerance": tol}),
                 plan=plan)  # fmt: skip
    X = interp(times, p, plan.times[-1])
    d = np.linalg.norm(X[:, None] - plan.positions[0][None], axis=2).min(axis=1)
    c = rep.check("land")
    bad = np.flatnonzero(d > tol)
    assert c.count == bad.size and c.value == pytest.approx(d.max(), abs=1e-9)
    got = sorted((f.drones[0], f.value) for f in rep.findings if f.check == "land")
    assert [g[0] for g in got] == bad.tolist()
    assert all(gv == pytest.approx(d[m], abs=1e-9) for m, (_, gv) in zip(bad, got, strict=True))


@PROP
@given(**CASES, tol=st.floats(0.05, 0.5))
def test_flight_time_matches_brute_force(seed, n, T, dtype, rate, short, tol):
    """From the frame before a drone first rises above the home plane + tolerance to the
    frame after it last is above it, per drone, by a loop over frames."""
    times, pos, rng = walk(seed, n, T, dtype, rate, short)
    p = f64(pos)
    ft = np.zeros(n)
    span = {}
    for m in range(n):
        up = [k for k in range(T) if p[k, m, 2] > tol]
        if up:
            a, b = times[max(up[0] - 1, 0)], times[min(up[-1] + 1, T - 1)]
            ft[m], span[m] = b - a, (a, b)
    lim = limit_between(rng, np.r_[ft, 0.0]) if ft.max() > 0 else 1.0
    rep = verify(times, pos, limits=Limits(**{**BIG.__dict__, "arrival_tolerance": tol,
                                              "max_flight_time": lim}), plan=None)  # fmt: skip
    c = rep.check("max_flight_time")
    bad = np.flatnonzero(ft > lim)
    assert c.count == bad.size and c.value == pytest.approx(ft.max())
    got = sorted((f.drones[0], f.time, f.end) for f in rep.findings if f.check == c.name)
    assert got == [(int(m), *span[m]) for m in bad]


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    k=st.integers(3, 24),
    m=st.integers(1, 16),
    spread=st.floats(0.05, 0.95),
)
def test_segment_excess_matches_shapely_on_star_polygons(seed, k, m, spread):
    """Random star-shaped (non-convex) polygons with k vertices and random segments: the
    exact largest distance outside along each segment lies within half a sampling step
    above shapely's sampled maximum (distance to a set is 1-Lipschitz), and its ``s``
    is where that distance is reached."""
    shapely = pytest.importorskip("shapely")
    from showc.verify import polygon as fence

    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * np.pi, size=k))
    rad = 10 * (1 - spread * rng.uniform(size=k))
    pv = np.stack([rad * np.cos(ang), rad * np.sin(ang)], axis=1)
    P = shapely.Polygon(pv)
    if not P.is_valid or P.area < 1e-3:
        return
    a, b = pv, np.roll(pv, -1, axis=0)
    p = rng.uniform(-13, 13, size=(m, 2))
    q = p + rng.normal(0, rng.uniform(0.1, 15), size=(m, 2))
    amt, s = fence.segment_excess(p, q, a, b)
    S = 2001
    u = np.linspace(0, 1, S)[:, None, None]
    pts = p[None] + u * (q - p)[None]  # (S, m, 2)
    d = shapely.distance(shapely.points(pts.reshape(-1, 2)), P).reshape(S, m)
    half = np.linalg.norm(q - p, axis=1) / (S - 1) / 2
    assert np.all(amt >= d.max(axis=0) - 1e-9)
    assert np.all(amt <= d.max(axis=0) + half + 1e-9)
    at = shapely.distance(shapely.points(p + s[:, None] * (q - p)), P)
    np.testing.assert_allclose(at, amt, atol=1e-9)
