"""Planted violations, one per check: a small synthetic show that passes every check, then
one drone made to break exactly one limit, smoothly and within every other limit. Each
test asserts that exactly that check fails (every other one passes), and that it names the
right drone(s) and time. Plus the cases of issue 12 that passed although unsafe: a
formation underground, a drone sinking underground in hello's frames, a segment crossing a
polygon's slot between two frames, a 10 km segment passing a hovering drone, frames off
the export grid, and inputs whose violations are counted in the millions."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from showc.show import FlightPlan, Geofence, HomeGrid, InputError, Limits
from showc.verify import VerifyOptions, closest_approach, verify

RATE = 10.0
REPO = Path(__file__).resolve().parents[1]
HOME = HomeGrid(spacing=10.0).positions(4)  # drones 0 (-5,-5), 1 (5,-5), 2 (-5,5), 3 (5,5)
# keyframes: home, lift, a (no hold), b (held 70-80), descend, land
KT = np.array([0.0, 10.0, 30.0, 70.0, 80.0, 96.0, 110.0])
LABELS = ("home", "lift", "a", "b", "b", "descend", "land")
BOX = Geofence(floor=-10.0, ceiling=100.0, xmin=-20.0, xmax=20.0, ymin=-20.0, ymax=20.0)
LIMITS = Limits(
    min_separation=1.5,
    max_speed_xy=4.0,
    max_speed_up=3.0,
    max_speed_down=2.0,
    max_acceleration=4.0,
    max_altitude=22.0,
    arrival_tolerance=0.1,
    max_flight_time=105.0,
    geofence=BOX,
)
CHECKS = (
    "finite", "min_separation", "max_speed_xy", "max_speed_up", "max_speed_down",
    "max_acceleration", "max_altitude", "ground", "geofence", "arrival", "hold", "land",
    "max_flight_time",
)  # fmt: skip


def min_jerk(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def keyframes() -> np.ndarray:
    z = lambda h: HOME + [0.0, 0.0, h]  # noqa: E731
    a = z(15.0)
    b = a + [3.0, 0.0, 0.0]
    return np.stack([HOME, z(8.0), a, b, b, z(8.0), HOME])


def base_show(takeoff: float | np.ndarray = 2.0):
    """(times (T,), positions (T, 4, 3) float64, plan): every check passes.

    Each drone rests until ``takeoff`` s (per drone if an array), climbs to the lift
    keyframe by 10 s, then flies min-jerk moves keyframe to keyframe; it lands by 108 s
    and rests until 110 s."""
    kp = keyframes()
    times = np.arange(int(KT[-1] * RATE) + 1) / RATE
    t_start = np.broadcast_to(np.asarray(takeoff, dtype=float), (4,))
    moves = [(1, 10.0, 30.0, 2), (2, 30.0, 70.0, 3), (4, 80.0, 96.0, 5), (5, 96.0, 108.0, 6)]
    s0 = min_jerk((times[:, None] - t_start[None]) / (10.0 - t_start[None]))  # (T, 4)
    pos = kp[0][None] + s0[:, :, None] * (kp[1] - kp[0])[None]
    for k_from, t0, t1, k_to in moves:
        s = min_jerk((times - t0) / (t1 - t0))[:, None, None]
        later = times >= t0
        pos[later] = (kp[k_from][None] + s * (kp[k_to] - kp[k_from])[None])[later]
    plan = FlightPlan(KT, kp, np.full((len(KT), 4, 4), 255, np.uint8), LABELS)
    return times, pos, plan


def bump(pos, times, drone, direction, amp, t0, tm, t1):
    """Add to ``drone`` a smooth out-and-back displacement ``amp`` m along ``direction``:
    min-jerk from rest at t0 to amp at tm, back to rest at t1."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    s = np.where(
        times <= tm, min_jerk((times - t0) / (tm - t0)), 1 - min_jerk((times - tm) / (t1 - tm))
    )
    pos[:, drone] += amp * s[:, None] * d[None]


def failing(rep) -> set[str]:
    return {c.name for c in rep.checks if not c.passed}


def only(rep, name):
    return [f for f in rep.findings if f.check == name]


def assert_only(rep, name, drones, t_expect, t_tol=0.15):
    """Exactly ``name`` fails; every finding names ``drones``; the worst is at t_expect
    (within t_tol) and a finding's interval covers t_expect."""
    assert failing(rep) == {name}, rep.summary()
    assert {c.name for c in rep.checks} == set(CHECKS)
    c = rep.check(name)
    assert c.count >= 1 and not c.passed
    fs = only(rep, name)
    assert fs and {f.drones for f in fs} == {drones}, fs
    assert tuple(sorted(c.drones)) == drones
    assert c.time == pytest.approx(t_expect, abs=t_tol)
    assert any(f.time - 1e-9 <= t_expect <= f.end + 1e-9 for f in fs), fs
    return c, fs


def check(pos, times, plan, limits=LIMITS, dtype=np.float64):
    return verify(times, pos.astype(dtype), limits=limits, plan=plan)


DTYPES = pytest.mark.parametrize("dtype", [np.float64, np.float32])


@DTYPES
def test_base_show_passes_every_check(dtype):
    times, pos, plan = base_show()
    rep = check(pos, times, plan, dtype=dtype)
    assert rep.ok, rep.summary()
    assert {c.name for c in rep.checks if not c.skipped} == set(CHECKS)
    assert rep.check("max_flight_time").value < LIMITS.max_flight_time


# ---------------------------------------------------------------- one check each
@DTYPES
def test_min_separation_only(dtype):
    times, pos, plan = base_show()
    bump(pos, times, 0, [1, 0, 0], 8.8, 40.0, 50.0, 60.0)  # to 1.2 m of drone 1
    rep = check(pos, times, plan, dtype=dtype)
    c, (f,) = assert_only(rep, "min_separation", (0, 1), 50.0)
    assert c.value == pytest.approx(1.2, abs=1e-5) and f.value == c.value
    assert f.time < 50.0 < f.end


@DTYPES
def test_max_speed_xy_only(dtype):
    times, pos, plan = base_show()
    bump(pos, times, 2, [-1, 0, 0], 14.4, 40.0, 46.0, 58.0)  # out at 4.5 m/s, back at 2.25
    rep = check(pos, times, plan, dtype=dtype)
    c, fs = assert_only(rep, "max_speed_xy", (2,), 43.0, t_tol=0.6)
    assert 4.3 < c.value < 4.6


@DTYPES
def test_max_speed_up_only(dtype):
    times, pos, plan = base_show()
    bump(pos, times, 3, [0, 0, 1], 6.0, 40.0, 43.3, 51.0)  # up at 3.4 m/s, down at 1.5 m/s
    rep = check(pos, times, plan, dtype=dtype)
    c, fs = assert_only(rep, "max_speed_up", (3,), 41.65, t_tol=0.3)
    assert 3.2 < c.value < 3.5


@DTYPES
def test_max_speed_down_only(dtype):
    times, pos, plan = base_show()
    bump(pos, times, 1, [0, 0, -1], 6.0, 40.0, 44.7, 51.0)  # down at 2.4 m/s, up at 1.8
    rep = check(pos, times, plan, dtype=dtype)
    c, fs = assert_only(rep, "max_speed_down", (1,), 42.35, t_tol=0.3)
    assert 2.2 < c.value < 2.5


@DTYPES
def test_max_acceleration_only(dtype):
    times, pos, plan = base_show()
    bump(pos, times, 0, [0, 1, 0], 0.4, 40.0, 40.6, 41.2)  # 6.4 m/s^2 at 1.25 m/s
    rep = check(pos, times, plan, dtype=dtype)
    # min-jerk: the largest acceleration is 0.21 of a move from either end of the bump
    a = np.linalg.norm(np.diff(pos[:, 0], 2, axis=0), axis=1) * RATE**2
    t_peak = times[1 + int(np.argmax(a))]
    assert t_peak in (40.1, 41.1)
    c, fs = assert_only(rep, "max_acceleration", (0,), t_peak, t_tol=1e-9)
    assert 4.5 < c.value < 7.0 and c.value == pytest.approx(a.max(), rel=1e-5)
    assert all(40.0 <= f.time <= f.end <= 41.2 for f in fs)


@DTYPES
def test_max_altitude_only(dtype):
    times, pos, plan = base_show()
    bump(pos, times, 2, [0, 0, 1], 10.0, 35.0, 45.0, 60.0)  # to 25 m > 22 m
    rep = check(pos, times, plan, dtype=dtype)
    c, fs = assert_only(rep, "max_altitude", (2,), 45.0, t_tol=0.05)
    assert c.value == pytest.approx(25.0, abs=1e-5)


@DTYPES
def test_ground_only(dtype):
    """Sinks smoothly from 15 m to 3 m underground and climbs back, inside the fence."""
    times, pos, plan = base_show()
    bump(pos, times, 1, [0, 0, -1], 18.0, 32.0, 50.0, 64.0)
    vz = np.diff(pos[:, 1, 2]) * RATE
    assert -vz.min() < LIMITS.max_speed_down and vz.max() < LIMITS.max_speed_up
    rep = check(pos, times, plan, dtype=dtype)
    c, fs = assert_only(rep, "ground", (1,), 50.0, t_tol=0.05)
    assert c.value == pytest.approx(3.0, abs=1e-5)
    assert fs[0].time < 50.0 < fs[0].end


@DTYPES
def test_geofence_box_only(dtype):
    times, pos, plan = base_show()
    bump(pos, times, 3, [1, 0, 0], 18.0, 35.0, 45.0, 55.0)  # x to 23.x m > 20 m
    rep = check(pos, times, plan, dtype=dtype)
    k = int(np.argmax(pos[:, 3, 0]))  # the bump's peak plus the formation's slow shift
    assert 45.0 <= times[k] <= 46.0
    c, fs = assert_only(rep, "geofence", (3,), times[k], t_tol=1e-9)
    assert c.value == pytest.approx(pos[k, 3, 0] - 20.0, abs=1e-5)


@DTYPES
def test_geofence_polygon_only(dtype):
    """A slot in the fence right at a reflex corner: drone 1 flies diagonally out and back
    across it; the frames on both sides of the corner are inside, the straight segment
    between them is outside by ~3 cm (the tolerance is 1 cm)."""
    shapely = pytest.importorskip("shapely")
    times, pos, plan = base_show()
    bump(pos, times, 1, [1, -1, 0], 6.0, 35.0, 42.0, 49.0)
    p = pos[:, 1, :2].astype(dtype).astype(np.float64)
    k = int(np.argmax(np.linalg.norm(np.diff(p[: int(42.0 * RATE)], axis=0), axis=1)))
    mid = 0.5 * (p[k] + p[k + 1])
    vx, vy = mid - 0.6 * np.abs(p[k + 1] - p[k]) / 2  # the corner, below-left of the chord
    # a 0.5 m strip cut into the fence from its east side, its west end at the corner
    poly = ((-20, -20), (20, -20), (20, vy), (vx, vy), (vx, vy + 0.5), (20, vy + 0.5),
            (20, 20), (-20, 20))  # fmt: skip
    lim = Limits(**{**LIMITS.__dict__, "geofence": Geofence(floor=-10, ceiling=100, polygon=poly)})
    P = shapely.Polygon(poly)
    assert P.contains(shapely.Point(p[k])) and P.contains(shapely.Point(p[k + 1]))
    # truth: every segment of drone 1 sampled at 2001 points (within 0.1 mm of each max);
    # outside 34-50 s it is more than 1 m inside
    assert shapely.distance(shapely.points(p[np.r_[:340, 500 : len(p)]]), P.exterior).min() > 1
    u = np.linspace(0, 1, 2001)
    seg = p[340:500, None] + u[None, :, None] * (p[341:501] - p[340:500])[:, None]
    dist = shapely.distance(shapely.points(seg.reshape(-1, 2)), P).reshape(160, -1)
    ks, us = np.unravel_index(np.argmax(dist), dist.shape)
    truth, ks = dist[ks, us], ks + 340
    t_worst = times[ks] + u[us] * (times[ks + 1] - times[ks])
    assert truth > 0.02 and dist[k - 340].max() > 0.02  # outside by more than the tolerance
    rep = check(pos, times, plan, limits=lim, dtype=dtype)
    c, fs = assert_only(rep, "geofence", (1,), t_worst, t_tol=1e-3)
    assert truth - 1e-9 <= c.value <= truth + 1e-4
    # the outbound crossing between two inside frames: exactly that segment's frames
    assert (times[k], times[k + 1]) in [(f.time, f.end) for f in fs]
    assert all(35.0 <= f.time <= f.end <= 49.0 for f in fs)


@DTYPES
def test_arrival_only(dtype):
    times, pos, plan = base_show()
    bump(pos, times, 1, [0, 1, 0], 0.5, 26.0, 30.0, 34.0)  # 0.5 m off at 'a' (no hold)
    rep = check(pos, times, plan, dtype=dtype)
    c, (f,) = assert_only(rep, "arrival", (1,), 30.0, t_tol=1e-9)
    assert f.value == pytest.approx(0.5, abs=1e-5) and f.where == "a"


@DTYPES
def test_hold_only(dtype):
    times, pos, plan = base_show()
    bump(pos, times, 0, [0, 1, 0], 0.4, 72.0, 75.0, 78.0)  # drifts 0.4 m during b's hold
    rep = check(pos, times, plan, dtype=dtype)
    c, (f,) = assert_only(rep, "hold", (0,), 75.0, t_tol=1e-9)
    assert f.value == pytest.approx(0.4, abs=1e-5) and f.where == "b"


@DTYPES
def test_land_only(dtype):
    times, pos, plan = base_show()
    s = min_jerk((times - 100.0) / 8.0)
    pos[:, 2, 0] += 1.0 * s  # slides 1 m off its home slot while landing
    rep = check(pos, times, plan, dtype=dtype)
    c, (f,) = assert_only(rep, "land", (2,), 110.0, t_tol=1e-9)
    assert f.value == pytest.approx(1.0, abs=1e-5)


@DTYPES
def test_max_flight_time_only(dtype):
    times, pos, plan = base_show(takeoff=np.array([0.2, 2.0, 2.0, 2.0]))  # drone 0 early
    rep = check(pos, times, plan, dtype=dtype)
    z = pos[:, 0, 2].astype(dtype).astype(np.float64)
    air = np.flatnonzero(z > LIMITS.arrival_tolerance)
    t_off = times[air[0] - 1]
    c, (f,) = assert_only(rep, "max_flight_time", (0,), t_off, t_tol=1e-9)
    assert f.value == pytest.approx(times[air[-1] + 1] - t_off)
    assert f.value > LIMITS.max_flight_time


# ---------------------------------------------------------------- issue 12 cases
def test_sphere_underground_fails_ground(tmp_path):
    """100 drones on a sphere of radius 14 centred 10 m up: the bottom is 3.9 m below the
    ground. `showc check` fails `ground` with exit 1 (it passed with exit 0)."""
    show = tmp_path / "sphere.yaml"
    show.write_text(
        "show: sphere\ndrones: 100\nformations:\n  - name: ball\n    at: 20.0\n"
        "    hold: 4.0\n    shape: {sphere: {radius: 14}}\n    center: [0, 0, 10]\nland: 50.0\n"
    )
    proc = subprocess.run(
        [sys.executable, "-m", "showc.cli", "check", str(show)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 1, proc.stdout + proc.stderr
    line = next(x for x in proc.stdout.splitlines() if x.split()[:2] == ["FAIL", "ground"])
    # ... and the cause comes first, found while planning, before any flight:
    assert proc.stdout.index(
        "- ground [ball]: formation 'ball' is underground"
    ) < proc.stdout.index(line)
    worst = float(line.split("worst")[1].split()[0])
    assert 3.5 < worst <= 4.0 + 1e-6  # the lowest target is 14 - 10 = 4 m below


@pytest.fixture(scope="module")
def hello():
    from showc.pipeline import compile_show

    c = compile_show(REPO / "shows" / "hello.yaml")
    return c.times, c.positions, c.plan, c.limits


def test_hello_drone_sinking_underground_fails_ground(hello):
    """In hello's own frames, the lowest drone of the wall leaves its path after the wall,
    sinks smoothly to 3 m underground and rejoins its landing path: within every speed and
    acceleration limit, and `ground` names it at the bottom of the dip."""
    times, pos, plan, limits = hello
    assert verify(times, pos, limits=limits, plan=plan).ok
    pos = pos.copy()
    t1, tm, t2 = 56.0, 76.0, 92.0
    k1, km, k2 = (int(round(t * 10)) for t in (t1, tm, t2))
    m = int(np.argmin(pos[k1, :, 2]))
    a, b = pos[k1, m].astype(np.float64), pos[k2, m].astype(np.float64)
    bottom = np.array([*(0.5 * (a[:2] + b[:2])), -3.0])
    tt = times[k1 : k2 + 1]
    s1 = min_jerk((tt - t1) / (tm - t1))[:, None]
    s2 = min_jerk((tt - tm) / (t2 - tm))[:, None]
    path = np.where(tt[:, None] <= tm, a + s1 * (bottom - a), bottom + s2 * (b - bottom))
    pos[k1 : k2 + 1, m] = path.astype(pos.dtype)
    v = np.diff(pos[:, m].astype(np.float64), axis=0) * 10
    assert np.hypot(v[:, 0], v[:, 1]).max() < limits.max_speed_xy
    assert v[:, 2].max() < limits.max_speed_up and -v[:, 2].min() < limits.max_speed_down
    rep = verify(times, pos, limits=limits, plan=plan)
    assert not rep.ok
    c = rep.check("ground")
    assert not c.passed and c.drones == (m,)
    assert c.value == pytest.approx(3.0 - pos[0, :, 2].min(), abs=1e-5)
    assert c.time == pytest.approx(tm, abs=1e-6)
    (f,) = only(rep, "ground")
    assert f.drones == (m,) and f.time < tm < f.end
    assert rep.check("max_acceleration").passed


def test_polygon_slot_crossed_between_frames_at_export_rate_001():
    """A 4 m slot in a 400 m polygon crossed by one 390 m segment (frames 100 s apart):
    both frames are inside, the segment runs 2 m outside. The 17-sample check missed it."""
    shapely = pytest.importorskip("shapely")
    poly = ((0, 0), (400, 0), (400, 20), (202, 20), (202, 4), (198, 4), (198, 20), (0, 20))
    times = np.array([0.0, 100.0])
    pos = np.zeros((2, 1, 3))
    pos[:, 0, 2] = 5.0
    pos[0, 0, :2], pos[1, 0, :2] = [0.5, 10.0], [390.5, 6.0]
    lim = Limits(geofence=Geofence(polygon=poly))
    rep = verify(times, pos, limits=lim, plan=None)
    c = rep.check("geofence")
    u = np.linspace(0, 1, 400001)[:, None]
    line = pos[0, 0, :2] + u * (pos[1, 0, :2] - pos[0, 0, :2])
    truth = shapely.distance(shapely.points(line), shapely.Polygon(poly)).max()
    assert truth == pytest.approx(2.0, abs=1e-3)
    assert not c.passed and c.drones == (0,)
    assert truth - 1e-9 <= c.value <= truth + 390 / 400000
    # reached where the segment crosses the slot's middle (x = 200)
    assert c.time == pytest.approx(100.0 * (200 - 0.5) / 390, abs=1e-6)
    assert failing(rep) == {"geofence"}


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_box_geofence_exact_on_segments(dtype):
    """Box excess is convex along a segment: the frames carry its maximum. A segment
    clipping the box's corner between two outside frames is caught with the right value."""
    shapely = pytest.importorskip("shapely")
    box = Geofence(floor=0, ceiling=50, xmin=0, xmax=10, ymin=0, ymax=10)
    times = np.array([0.0, 1.0, 2.0])
    pos = np.zeros((3, 1, 3), dtype=dtype)
    pos[:, 0] = [[5, 5, 5], [12, 4, 5], [4, 12, 5]]  # 2 m out, then through the corner
    rep = verify(times, pos, limits=Limits(max_speed_xy=100, max_acceleration=100,
                                           geofence=box), plan=None)  # fmt: skip
    c = rep.check("geofence")
    square = shapely.box(0, 0, 10, 10)
    u = np.linspace(0, 1, 10001)[:, None]
    p = pos[:, 0, :2].astype(np.float64)
    line = np.concatenate([p[0] + u * (p[1] - p[0]), p[1] + u * (p[2] - p[1])])
    excess = shapely.distance(shapely.points(line), square)  # Euclidean, >= box excess
    # box excess (worst axis) is 2.0 at both outside frames; shapely's Euclidean distance
    # agrees there, and no point between frames is farther out along any axis
    axis = np.maximum.reduce([-line[:, 0], line[:, 0] - 10, -line[:, 1], line[:, 1] - 10])
    assert axis.max() == pytest.approx(2.0) and excess.max() == pytest.approx(2.0, abs=1e-9)
    assert not c.passed and c.value == pytest.approx(2.0) and c.time == pytest.approx(1.0)


def test_long_segment_past_hovering_drone_fails():
    """A drone flies 10 km at 7.9 m/s (one segment) past a hovering one at 1.139 m: float32
    rounding of the long relative positions made it 'worst 2.000 m' or so."""
    L, v = 10_000.0, 7.9
    pos = np.zeros((2, 2, 3), np.float32)
    pos[:, 0] = [[-L / 2 + 3.7, 0, 20], [L / 2 + 3.7, 0, 20]]
    pos[:, 1] = [[0.0, 1.139, 20], [0.0, 1.139, 20]]
    p = pos.astype(np.float64)
    d, s = closest_approach(p[0, 0], p[1, 0], p[0, 1], p[1, 1])
    times = np.array([0.0, L / v])
    rep = verify(times, pos, limits=Limits(), plan=None)
    c = rep.check("min_separation")
    assert not c.passed and c.value == pytest.approx(float(d), abs=1e-9)
    assert c.time == pytest.approx(float(s) * L / v, abs=1e-6)


@pytest.mark.parametrize("length", [600.0, 2000.0, 10_000.0])
def test_random_long_segments_near_the_limit_are_decided_in_float64(length):
    """Random long segments passing a hovering drone at 1.40-1.55 m, float32 frames: the
    verdict equals the float64 closest approach of the same numbers, every time."""
    rng = np.random.default_rng(int(length))
    n = 300
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    mid = rng.uniform(-2000, 2000, size=(n, 3))
    perp = np.cross(d, rng.normal(size=(n, 3)))
    perp /= np.linalg.norm(perp, axis=1, keepdims=True)
    q = mid + perp * rng.uniform(1.40, 1.55, size=(n, 1))
    # all n encounters in one show: pair i is drones 2i, 2i+1, far from the others
    pos = np.zeros((2, 2 * n, 3))
    pos[0, 0::2], pos[1, 0::2] = mid - d * length / 2, mid + d * length / 2
    pos[:, 1::2] = q
    pos += (np.arange(n) * 3 * length)[None, :].repeat(2, axis=1)[..., None] * [1, 0, 0]
    pos = pos.astype(np.float32)
    p = pos.astype(np.float64)
    dd, _ = closest_approach(p[0, 0::2], p[1, 0::2], p[0, 1::2], p[1, 1::2])
    lim = Limits(max_speed_xy=1e4, max_speed_up=1e4, max_speed_down=1e4, max_altitude=1e5)
    rep = verify(np.array([0.0, length / 7.9]), pos, limits=lim, plan=None)
    found = {f.drones for f in only(rep, "min_separation")}
    expect = {(2 * i, 2 * i + 1) for i in np.flatnonzero(dd < 1.5)}
    assert found == expect and len(expect) > 30
    assert rep.check("min_separation").value == pytest.approx(dd.min(), abs=1e-9)


def test_frames_off_the_export_grid_are_refused():
    """The same piecewise-linear path (hover, 7.9 m/s, hover): 79 m/s^2 at 10 Hz, 1.3
    m/s^2 with the hover frames dropped. Frames must be on the grid; land may be closer."""
    t = np.arange(0, 241) / RATE
    pos = np.zeros((len(t), 1, 3))
    pos[:, 0, 0] = np.clip((t - 10.0) * 7.9, 0, 15.8)
    pos[:, 0, 2] = 10.0
    rep = verify(t, pos, limits=Limits(), plan=None)
    assert rep.check("max_acceleration").value == pytest.approx(79.0)
    keep = np.flatnonzero(np.isin(np.round(t * RATE), [0, 100, 120, 240]))
    with pytest.raises(InputError, match="uniform grid.*frame 1 is at 10 s"):
        verify(t[keep], pos[keep], limits=Limits(), plan=None)
    # land off the grid: a last frame closer than a step is the export's contract
    t2 = np.append(t, 24.05)
    p2 = np.concatenate([pos, pos[-1:]])
    assert verify(t2, p2, limits=Limits(), plan=None).check("max_acceleration").value > 70
    with pytest.raises(InputError, match="last frame"):
        verify(np.append(t, 24.25), p2, limits=Limits(), plan=None)
    jitter = t.copy()
    jitter[50] += 1e-4
    with pytest.raises(InputError, match="frame 50"):
        verify(jitter, pos, limits=Limits(), plan=None)
    ns = np.round(t * 1e9) / 1e9  # what MCAP's nanoseconds give back: accepted
    verify(ns + 1e-9 * (np.arange(len(t)) % 2), pos, limits=Limits(), plan=None)


# ---------------------------------------------------------------- bounded costs
@pytest.mark.parametrize("n", [1000, 8000])
def test_coincident_single_frame_is_counted_not_listed(n):
    """A single frame of n drones on one spot: n (n - 1) / 2 violating pairs counted
    exactly, 1000 listed and one '... and K more'; no N^2 list (8000 took > 10 GB)."""
    rep = verify(np.array([0.0]), np.zeros((1, n, 3), np.float32), limits=Limits(), plan=None)
    c = rep.check("min_separation")
    assert not c.passed and c.value == 0.0 and c.count == n * (n - 1) // 2
    fs = only(rep, "min_separation")
    i, j = np.triu_indices(min(n, 1002), 1)  # the first 1000 pairs by drone id
    first = [(int(a), int(b)) for a, b in zip(i, j, strict=True)][:1000]
    assert len(fs) == 1001 and [f.drones for f in fs[: len(first)]] == first
    assert fs[-1].message == f"... and {c.count - 1000} more min_separation violations (not listed)"
    assert rep.extra["separation_stats"]["pair_intervals"] == 0


def test_single_frame_matches_all_pairs():
    rng = np.random.default_rng(3)
    X = rng.uniform(0, 12, size=(300, 3))
    rep = verify(np.array([0.0]), X[None], limits=Limits(), plan=None,
                 options=VerifyOptions(max_findings=50))  # fmt: skip
    i, j = np.triu_indices(300, 1)
    d = np.linalg.norm(X[i] - X[j], axis=1)
    c = rep.check("min_separation")
    assert c.count == int((d < 1.5).sum()) and c.value == pytest.approx(d.min())
    assert c.drones == (int(i[d.argmin()]), int(j[d.argmin()]))
    fs = only(rep, "min_separation")
    listed = [f.drones for f in fs[:50]]
    order = np.lexsort((j, i))
    assert listed == [(int(i[k]), int(j[k])) for k in order if d[k] < 1.5][:50]


def test_dense_grid_violations_are_capped():
    """1000 drones 1 mm apart for 30 s: every pair violates at every frame. Exact counts
    (one run per pair), at most max_findings listed per check, bounded memory."""
    n = 1000
    home = HomeGrid(spacing=0.001).positions(n)
    times = np.arange(0, 31) / RATE
    pos = np.repeat(home[None], len(times), 0).astype(np.float32)
    pos[:, :, 2] -= np.linspace(0, 0.2, len(times))[:, None]  # sinking 2 cm/s: 'ground' too
    rep = verify(times, pos, limits=Limits(), plan=None, options=VerifyOptions(max_findings=20))
    c = rep.check("min_separation")
    assert c.count == n * (n - 1) // 2 and c.value == pytest.approx(0.001, rel=1e-3)
    assert len(only(rep, "min_separation")) == 21
    g = rep.check("ground")
    assert not g.passed and g.count == n and len(only(rep, "ground")) == 21
    assert g.value == pytest.approx(0.2, abs=1e-6) and g.time == pytest.approx(3.0)
    assert "... and 980 more ground violations" in only(rep, "ground")[-1].message


def test_many_drones_off_target_capped():
    times, pos, plan = base_show()
    rep = verify(times, pos + [0.0, 0.0, 0.0], limits=Limits(max_flight_time=1.0), plan=plan,
                 options=VerifyOptions(max_findings=2))  # fmt: skip
    c = rep.check("max_flight_time")
    assert c.count == 4 and len(only(rep, "max_flight_time")) == 3
    assert "... and 2 more max_flight_time violations" in only(rep, "max_flight_time")[-1].message
    assert math.isclose(c.value, max(f.value for f in only(rep, "max_flight_time")[:2]))


def test_polygon_work_is_bounded_before_it_starts():
    """A comb polygon (200 teeth) and a drone sweeping across it on long segments: the exact
    segment work is estimated before it runs; over the budget the segments fail as not
    verified instead of running for minutes. Within the budget the same input is decided."""
    teeth = 200
    xs = np.linspace(0, 100, 2 * teeth + 1)
    top = [(x, 10.0 if i % 2 else 9.0) for i, x in enumerate(xs)]
    poly = ((0.0, 0.0), (100.0, 0.0), *top[::-1])
    times = np.arange(5) * 10.0
    pos = np.zeros((5, 1, 3))
    pos[:, 0, 2] = 5.0
    pos[:, 0, 0] = [1, 99, 1, 99, 1]
    pos[:, 0, 1] = 9.5  # through every tooth and gap
    lim = Limits(max_speed_xy=100, geofence=Geofence(polygon=poly))
    small = verify(times, pos, limits=lim, plan=None, options=VerifyOptions(max_fence_work=10**5))
    c = small.check("geofence")
    assert not c.passed
    assert any("not verified" in f.message for f in only(small, "geofence"))
    full = verify(times, pos, limits=lim, plan=None)
    assert not full.check("geofence").passed
    # a valley 0.5 m below the line, between slopes rising 1 m in 0.25 m
    assert full.check("geofence").value == pytest.approx(0.125 / np.hypot(0.25, 1.0), abs=1e-9)
