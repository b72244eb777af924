"""The disturbance models and the disturbed simulator, checked against independent truth.

The perfect world through the disturbed stepper equals the plain one; the observer's
effect against the closed-form steady-state offset of a constant push; the Dryden gust's
standard deviation and correlation time; the links' strongly connected share; a planted
fault with avoidance off collides, and a brute-force distance check of the exported frames
agrees; Wilson intervals against their defining equation.
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from showc.fly.disturbances import Disturbances, Faults, Links, Noise, Observer, Wind
from showc.fly.simulate import simulate
from showc.fly.wind import WindField
from showc.pipeline import compile_show
from showc.robustness.report import CampaignReport, wilson
from showc.robustness.trials import FlightSetup, run_trial, trial_seeds

ROOT = Path(__file__).resolve().parents[1]

SMALL = textwrap.dedent(
    """\
    show: small
    drones: 12
    seed: 0
    timestep: 0.05
    home: {spacing: 3.0}
    limits: {min_separation: 1.5}
    formations:
      - name: ring
        at: 12.0
        hold: 4.0
        shape: {circle: {radius: 6}}
        center: [0, 0, 15]
        color: "#ff2000"
    land: 30.0
    """
)


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    p = tmp_path_factory.mktemp("small") / "small.yaml"
    p.write_text(SMALL)
    return compile_show(p)


@pytest.fixture(scope="module")
def hello():
    return compile_show(ROOT / "shows" / "hello.yaml")


def fly(compiled, dist):
    s = compiled.show
    return simulate(
        compiled.plan,
        limits=s.limits,
        params=s.controller,
        timestep=s.timestep,
        export_rate=s.export_rate,
        disturbances=dist,
    )


def test_nothing_disturbed_flies_like_the_perfect_world(small):
    """All models off: the measured-world stepper reproduces the plain flight (to rounding)."""
    plain = small.flight
    same = fly(small, Disturbances(seed=7))
    assert plain.trial is None and same.trial is not None
    np.testing.assert_allclose(same.positions, plain.positions, atol=1e-4)
    assert same.trial.collisions == 0
    assert same.trial.links["strongly_connected_share"] == 1.0


def test_observer_removes_the_steady_wind_offset(small):
    """A uniform wind (no gusts, no shear) is a constant push a = drag W. Without the
    observer the pinned consensus settles at e = a / (g k1) (the ring term cancels for
    equal errors); with it the offset decays to ~0."""
    wind = Wind(speed=4.0, shear=0.0, gusts=0.0)
    off = fly(small, Disturbances(seed=1, wind=wind))
    on = fly(small, Disturbances(seed=1, wind=wind, observer=Observer(True)))
    k1, g = small.flight.stats["k1"], small.flight.stats["pinning"]
    expect = wind.drag * wind.speed / (g * k1)
    err_off = off.trial.formation_errors["ring @ 16 s"]
    assert err_off == pytest.approx(expect, rel=0.03)
    assert on.trial.formation_errors["ring @ 16 s"] < 0.02 * expect


def test_dryden_gust_has_its_intensity_and_correlation_time():
    """The Gauss-Markov gust: std sigma (stationary from the start) and autocorrelation
    e^-1 at lag L / V, measured over a long record."""
    wind = Wind(speed=5.0, gusts=2.0, local=0.0, length=50.0)
    f = WindField(wind, 1, np.random.default_rng(3))
    h, steps = 0.2, 30_000
    rec = np.empty(steps)
    for k in range(steps):  # a 6000 s record of the common gust's x component
        rec[k] = f.common[0]
        f.advance(h)
    assert rec.std() == pytest.approx(2.0, rel=0.08)
    lag = round(wind.length / wind.speed / h)
    r = np.corrcoef(rec[:-lag], rec[lag:])[0, 1]
    assert r == pytest.approx(math.exp(-1), abs=0.06)


def test_links_report_how_long_the_graph_stayed_strongly_connected(small):
    whole = fly(small, Disturbances(seed=1, links=Links(dwell=1.0)))
    assert whole.trial.links["strongly_connected_share"] == 1.0
    assert whole.trial.links["graph_switches"] == math.ceil(30.0 / 1.0)
    # A ring of 12 with each edge up with probability 0.9: P(all up) = 0.9^12 = 0.28.
    lossy = fly(small, Disturbances(seed=1, links=Links(loss=0.1, dwell=0.5, offsets=(1,))))
    assert 0.1 < lossy.trial.links["strongly_connected_share"] < 0.5
    assert lossy.trial.links["edges_up_share"] == pytest.approx(0.9, abs=0.03)
    # Links shorter than any two drones' distance: never connected, nobody collides.
    cut = fly(small, Disturbances(seed=1, links=Links(range=0.5)))
    assert cut.trial.links["strongly_connected_share"] == 0.0
    assert cut.trial.collisions == 0


def test_rtk_noise_wind_and_lost_links_keep_the_small_show_safe(small):
    d = Disturbances(
        seed=5, wind=Wind(5.0), noise=Noise.preset(0.02), links=Links(0.1), observer=Observer(True)
    )
    tr = fly(small, d).trial
    assert tr.collisions == 0 and tr.min_separation > 1.5
    assert tr.max_formation_error < 0.5


def _brute_min(positions: np.ndarray) -> float:
    """Smallest pair distance over frames (T, N, 3), all pairs, float64."""
    p = positions.astype(np.float64)
    d = np.linalg.norm(p[:, :, None, :] - p[:, None, :, :], axis=-1)
    iu = np.triu_indices(p.shape[1], 1)
    return float(d[:, iu[0], iu[1]].min())


def test_a_planted_fault_without_avoidance_collides_and_the_report_catches_it(hello):
    s = hello.show
    setup = FlightSetup(hello.plan, s.limits, s.controller, s.timestep, s.export_rate)
    planted = Disturbances(seed=2, faults=Faults(5, modes=("freeze",)), avoidance=False)
    tr = run_trial(setup, planted, tolerance=0.5)
    assert tr["collisions"] > 0 and not tr["passed"]
    frames = fly(hello, planted).positions  # independent: brute force over the frames
    assert _brute_min(frames) < s.limits.min_separation
    rep = CampaignReport.from_trials(
        [tr], show="hello", drones=64, min_separation=1.5, tolerance=0.5, settings={}
    )
    assert rep.collision_free.k == 0 and rep.worst_seed == 2
    # The same faults with avoidance: the healthy drones keep clear of the frozen ones.
    guarded = run_trial(setup, replace(planted, avoidance=True), tolerance=0.5)
    assert guarded["healthy_collisions"] == 0
    assert guarded["min_separation_healthy"] >= s.limits.min_separation


def test_same_seed_same_trial_and_distinct_seeds(small):
    s = small.show
    setup = FlightSetup(small.plan, s.limits, s.controller, s.timestep, s.export_rate)
    d = Disturbances(
        seed=11, wind=Wind(6.0), noise=Noise.preset(0.1), faults=Faults(2, modes=("freeze", "home"))
    )
    a, b = run_trial(setup, d, 0.5), run_trial(setup, d, 0.5)
    a.pop("cpu_s"), b.pop("cpu_s")
    assert a == b
    seeds = trial_seeds(0, 500)
    assert len(set(seeds)) == 500 and seeds == trial_seeds(0, 500)


@given(st.integers(0, 60), st.integers(1, 60))
def test_wilson_bounds_solve_the_score_equation(k, n):
    """Each bound p solves |k/n - p| = z sqrt(p (1 - p) / n) (or is 0 / 1 at the edges)."""
    k = min(k, n)
    lo, hi = wilson(k, n)
    z, ph = 1.96, k / n
    assert 0 <= lo <= ph <= hi <= 1
    for p in (lo, hi):
        if 0 < p < 1:
            assert abs(ph - p) == pytest.approx(z * math.sqrt(p * (1 - p) / n), rel=1e-9)
