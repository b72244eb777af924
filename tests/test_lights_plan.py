"""Keyframe plan construction and LED colour blending."""

from __future__ import annotations

import numpy as np

from showc.lights import colors_at
from showc.show import FlightPlan


def _plan() -> FlightPlan:
    n = 3
    pos = np.zeros((3, n, 3))
    pos[1, :, 2] = 10
    cols = np.zeros((3, n, 4), dtype=np.uint8)
    cols[:, :, 3] = 255
    cols[1, :, 0] = 200
    return FlightPlan(
        times=np.array([0.0, 10.0, 20.0]),
        positions=pos,
        colors=cols,
        labels=("home", "a", "land"),
    )


def test_colors_blend_linearly_and_hold_at_ends():
    plan = _plan()
    c = colors_at(plan, np.array([0.0, 5.0, 10.0, 15.0, 20.0, 25.0]))
    assert c.shape == (6, 3, 4) and c.dtype == np.uint8
    assert list(c[:, 0, 0]) == [0, 100, 200, 100, 0, 0]
    assert np.all(c[..., 3] == 255)


def test_plan_segments_flag_holds():
    plan = _plan()
    pos = np.concatenate([plan.positions[:2], plan.positions[1:2], plan.positions[2:]])
    p = FlightPlan(
        times=np.array([0.0, 10.0, 12.0, 20.0]),
        positions=pos,
        colors=np.concatenate([plan.colors[:2], plan.colors[1:]]),
        labels=("home", "a", "a", "land"),
    )
    assert p.segments() == [(0, 0.0, 10.0, False), (1, 10.0, 12.0, True), (2, 12.0, 20.0, False)]
