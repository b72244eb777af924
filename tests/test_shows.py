"""Every show in shows/ compiles, flies within its limits and passes `showc check`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from showc.choreography import formation_size
from showc.pipeline import compile_show

SHOWS = sorted((Path(__file__).resolve().parents[1] / "shows").glob("*.yaml"))


@pytest.mark.parametrize("path", SHOWS, ids=[p.stem for p in SHOWS])
def test_bundled_show_is_safe(path):
    compiled = compile_show(path)
    n = compiled.show.drones
    assert compiled.positions.shape == (len(compiled.times), n, 3)
    assert compiled.colors.shape == (len(compiled.times), n, 4)
    assert compiled.report.ok, compiled.report.summary()
    # Every formation's targets are exactly the drones it uses (N, or its K), spaced at
    # least min_separation.
    for f, t in zip(compiled.show.formations, compiled.targets, strict=True):
        assert t.points.shape == (formation_size(compiled.show, f), 3)
        assert t.spacing >= compiled.limits.min_separation
    # Drone ids are stable: each transition is a permutation.
    for tr in compiled.transitions:
        assert np.array_equal(np.sort(tr.assignment.perm), np.arange(n))


def test_compile_is_deterministic():
    hello = SHOWS[0].parent / "hello.yaml"
    a = compile_show(hello)
    b = compile_show(hello)
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.colors, b.colors)
