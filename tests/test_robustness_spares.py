"""Spare drones: a dark parked drone takes over a failed drone's slot (``fly.spares``).

A 14-drone show whose formations use 12 (two parked, dark): a planted freeze of a lit
drone early in the show leaves its slot empty at the next formation; with spares, one of
the two parked drones is at that slot at both of its keyframes, checked on the exported
frames against the plan (independently of the trial's own measurements), and lands on its
own home slot; the smoothstep blend's derivatives are those of finite differences.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from showc.fly.disturbances import Disturbances, Faults
from showc.fly.simulate import simulate
from showc.fly.spares import _smooth
from showc.pipeline import compile_show

PARK = textwrap.dedent(
    """\
    show: park
    drones: 14
    seed: 0
    timestep: 0.05
    home: {spacing: 3.0}
    limits: {min_separation: 1.5}
    parking: {center: [0, 20, 12], plane: xz, spacing: 3.0}
    formations:
      - name: ring
        at: 12.0
        hold: 4.0
        drones: 12
        shape: {circle: {radius: 6}}
        center: [0, 0, 15]
        color: "#ff2000"
      - name: line
        at: 26.0
        hold: 4.0
        drones: 12
        shape: {line: {length: 24}}
        center: [0, 0, 12]
        color: "#00ff00"
    land: 45.0
    """
)
MODES = ("freeze", "land", "drop", "home")


@pytest.fixture(scope="module")
def park(tmp_path_factory):
    p = tmp_path_factory.mktemp("park") / "park.yaml"
    p.write_text(PARK)
    return compile_show(p)


def _fly(c, spares: bool):
    s = c.show
    d = Disturbances(seed=11, faults=Faults(1, modes=MODES, spares=spares))
    return simulate(
        c.plan, limits=s.limits, params=s.controller, timestep=s.timestep,
        export_rate=s.export_rate, disturbances=d,
    )  # fmt: skip


def test_a_parked_drone_refills_the_failed_slot(park):
    plan = park.plan
    without = _fly(park, False)
    ((failed, mode, when),) = without.trial.faults
    assert mode == "freeze" and when < 12.0  # planted: the ring loses a drone
    assert without.trial.empty_slots["line @ 26 s"] == 1 and without.trial.spares == ()
    dark = np.all(plan.colors[1:-1, :, :3] == 0, axis=2)  # (formation keyframes, N)
    assert not dark[:, failed].any()  # a lit drone failed
    with_ = _fly(park, True)
    ((spare, f, ready),) = with_.trial.spares
    assert f == failed and dark[:, spare].all() and ready < 26.0
    assert with_.trial.empty_slots["line @ 26 s"] == 0
    assert with_.trial.max_formation_error < 0.5 and with_.trial.healthy_collisions == 0
    for k, t in ((3, 26.0), (4, 30.0)):  # the frames at the line's keyframes
        i = int(np.argmin(np.abs(with_.times - t)))
        at = with_.positions[i, spare].astype(float)
        assert np.linalg.norm(at - plan.positions[k][failed]) < 0.5
        stayed = without.positions[i, spare].astype(float)
        assert np.linalg.norm(stayed - plan.positions[k][spare]) < 0.5  # parked without
    assert np.linalg.norm(with_.positions[-1, spare] - plan.positions[-1][spare]) < 0.5


def test_smoothstep_derivatives():
    x = np.linspace(0.01, 0.99, 50)
    e = 1e-6
    s, ds, dds = _smooth(x)
    sp, dsp, _ = _smooth(x + e)
    sm, dsm, _ = _smooth(x - e)
    np.testing.assert_allclose(ds, (sp - sm) / (2 * e), rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(dds, (dsp - dsm) / (2 * e), rtol=1e-5, atol=1e-6)
    s0, d0, _ = _smooth(np.array([0.0, 1.0]))
    assert s0.tolist() == [0.0, 1.0] and d0.tolist() == [0.0, 0.0]
