"""The cheap, measured-world pieces of a disturbed flight, against independent truth.

The one-gather consensus against the per-offset rolls of ``control.consensus_masked``; the
switching circulant graph's strong connectivity against a brute-force transitive closure,
and its share under 10 % loss at 1,000 drones (1..5 offsets: most of the time; the ring:
never); the fixed graph; the navigation filter's stationary std and correlation; the
observer held at zero on the ground (without it a drone with an upward-biased altimeter
never takes off); a crossing between two samples caught by the chord minimum.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from showc.fly.control import consensus_masked
from showc.fly.disturbances import Disturbances, Links, Noise, Observer
from showc.fly.disturbed import Consensus, DisturbedStepper
from showc.fly.gains import Gains, circulant_graph
from showc.fly.links import LinkState
from showc.fly.noise import Sensors
from showc.fly.observer import DisturbanceObserver
from showc.fly.simulate import simulate
from showc.fly.trial import trial_of
from tests.test_robustness_models import small  # noqa: F401, F811 (the 12-drone fixture)


def test_one_gather_consensus_equals_the_rolled_sum():
    rng = np.random.default_rng(4)
    n, offs = 37, (1, 2, 3, 5)
    g = circulant_graph(n, offs, 0.25)
    gains = Gains(k1=1.3, k2=2.1, sat_position=0.8, sat_velocity=0.5)
    e, ev, eb, evb = (rng.normal(size=(n, 3)) for _ in range(4))
    up = [rng.random(n) > 0.3 for _ in offs]
    want = consensus_masked(e, ev, eb, evb, g, gains, up)
    got = Consensus(g).term(e, ev, eb, evb, gains, np.concatenate(up).astype(float))
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def _closure_connected(n: int, edges: list[tuple[int, int]], alive: np.ndarray) -> bool:
    """Strong connectivity by boolean transitive closure (Warshall), float64-free."""
    idx = np.flatnonzero(alive)
    pos = {int(v): k for k, v in enumerate(idx)}
    m = len(idx)
    r = np.eye(m, dtype=bool)
    for a, b in edges:
        if alive[a] and alive[b]:
            r[pos[a], pos[b]] = True
    for k in range(m):  # Warshall, over a dozen nodes
        r |= r[:, k : k + 1] & r[k : k + 1, :]
    return bool(r.all())


def test_connectivity_agrees_with_a_transitive_closure():
    n, offs = 12, (1, 2)
    g = circulant_graph(n, offs)
    ls = LinkState(Links(loss=0.45, dwell=1.0, offsets=offs), g, n, np.random.default_rng(1))
    q = np.zeros((n, 3))
    seen = set()
    for k in range(300):
        failed = np.zeros(n, bool)
        if k % 3 == 0:
            failed[k % n] = True
        ls.switch(float(k), q, failed)
        ids = np.arange(n)
        edges = [(int((i - o) % n), int(i)) for j, o in enumerate(offs) for i in ids[ls.up[j]]]
        truth = _closure_connected(n, edges, ~failed)
        assert ls.connected == truth
        seen.add(truth)
    assert seen == {True, False}  # both cases were exercised


@pytest.mark.parametrize(("offsets", "lo", "hi"), [((1, 2, 3, 4, 5), 0.9, 1.0), ((1,), 0.0, 0.0)])
def test_ten_percent_loss_at_1000_drones(offsets, lo, hi):
    """P(strongly connected) ~ P(no drone loses all its in- or out-edges): about
    (1 - 0.1^5)^2000 = 0.98 for offsets 1..5; the ring needs all 1,000 edges up (0.9^1000)."""
    n = 1000
    g = circulant_graph(n, offsets)
    ls = LinkState(Links(loss=0.1, dwell=0.5, offsets=offsets), g, n, np.random.default_rng(2))
    q, failed = np.zeros((n, 3)), np.zeros(n, bool)
    for k in range(200):
        ls.switch(0.5 * k, q, failed)
        ls.account(0.5)
    s = ls.stats()
    assert lo <= s["strongly_connected_share"] <= hi
    assert s["edges_up_share"] == pytest.approx(0.9, abs=0.01)


def test_a_fixed_graph_keeps_every_edge_and_drops_a_failed_drones():
    n, offs = 200, (1, 2, 3)
    g = circulant_graph(n, offs)
    ls = LinkState(Links(loss=0.1, switching=False, offsets=offs), g, n, np.random.default_rng(3))
    q, failed = np.zeros((n, 3)), np.zeros(n, bool)
    for k in range(10):
        if k == 5:
            failed[17] = True
        ls.switch(0.5 * k, q, failed)
        ls.account(0.5)
    s = ls.stats()
    assert s["strongly_connected_share"] == 1.0  # the others stay connected around it
    assert s["graph_switches"] == 2  # the start, and once when drone 17 failed
    for j, o in enumerate(offs):  # drone 17's out-edges are down, every other edge up
        assert not ls.up[j][(17 + o) % n] and ls.up[j].sum() == n - 1


def test_the_navigation_filter_passes_a_share_of_the_white_noise():
    """f <- phi f + (1 - phi) n: std white sqrt((1 - phi) / (1 + phi)), lag-1 correlation phi."""
    noise = Noise(white=1.0, filter_time=1.0, vertical=1.0)
    s = Sensors(noise, 2000, np.random.default_rng(5))
    h = 0.05
    rec = np.empty((400, 2000))
    for k in range(400):
        s.advance(h)
        rec[k] = s.pos[:, 0]
    phi = math.exp(-h / noise.filter_time)
    assert rec.std() == pytest.approx(math.sqrt((1 - phi) / (1 + phi)), rel=0.03)
    r = np.mean(rec[1:] * rec[:-1]) / np.mean(rec * rec)
    assert r == pytest.approx(phi, abs=0.01)
    raw = Sensors(Noise(white=1.0, filter_time=0.0), 2000, np.random.default_rng(5))
    raw.advance(h)
    assert raw.pos[:, 0].std() == pytest.approx(1.0, rel=0.05)


def _fly(c, dist):
    s = c.show
    return simulate(
        c.plan, limits=s.limits, params=s.controller, timestep=s.timestep,
        export_rate=s.export_rate, disturbances=dist,
    ).trial  # fmt: skip


def test_the_observer_does_not_wind_up_on_the_ground(small, monkeypatch):  # noqa: F811
    """An altimeter biased upwards makes a grounded drone command down; measuring no motion,
    an observer running on the ground learns an upward push and presses ever harder, until
    its estimate takes the whole thrust and the nominal command is clipped to nothing."""
    dist = Disturbances(seed=3, noise=Noise(bias=1.0, vertical=1.5), observer=Observer(True))
    ok = _fly(small, dist)
    assert ok.max_formation_error < 6.0  # every drone took off (errors: the biases)
    monkeypatch.setattr(DisturbanceObserver, "ground", lambda self, mask, v: None)
    stuck = _fly(small, dist)
    assert stuck.max_formation_error > 12.0  # some drone never left the ground


def test_a_crossing_between_two_samples_is_measured():
    """Two drones pass 0.3 m apart in the middle of a 0.05 s step, 2.02 m apart at both ends."""
    q0 = np.array([[-1.0, 0.0, 10.0], [1.0, 0.3, 10.0]])
    v0 = np.array([[40.0, 0.0, 0.0], [-40.0, 0.0, 0.0]])
    gains = Gains(k1=1.0, k2=1.7, rho_min=1.2, d=1.5, max_acceleration=4.0)
    st = DisturbedStepper(
        q0, v0, circulant_graph(2), gains, 2.0, 64, 0.5,
        dist=Disturbances(avoidance=False), home=q0, land=1.0, near=1.8, min_separation=1.5,
    )  # fmt: skip

    def reference(t, h):
        return q0 + v0 * t, v0, None

    st.step(0.0, 0.05, reference)
    ends = np.linalg.norm(st.q[0] - st.q[1])
    assert ends > 1.9  # a check at the samples alone would pass
    tr = trial_of(st, type("P", (), {"times": [0.0], "labels": ["x"], "segment_label": str})())
    assert tr.min_separation == pytest.approx(0.3, abs=0.02)
    assert tr.collisions == 1 and tr.first_collision == pytest.approx(0.05)
