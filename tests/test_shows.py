"""Every show in shows/ compiles, flies within its limits and passes `showc check`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from showc.choreography import formation_size
from showc.pipeline import compile_show

# shows/record.yaml (20,000 drones x 10 min: minutes, GBs) has its own step in .ci/run.
SHOWS = sorted(
    p for p in (Path(__file__).resolve().parents[1] / "shows").glob("*.yaml") if p.stem != "record"
)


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


def test_record_show_uses_every_asset_and_mode_and_its_scaled_copies_fit():
    """shows/record.yaml (compiled in .ci/run, not here) is what issue 19 asks for: 20,000
    drones, about 10 minutes, the SVG in both modes, the mesh in both, text and primitives.
    benchmarks/pipeline.py's copy scaled to 1,000 drones keeps its targets spaced (sampled
    here; at 20,000 the sizes follow the sampler's advice, see the show's comments)."""
    import importlib.util
    import tempfile

    from showc.choreography import FLIGHT_SPACING, formation_targets
    from showc.parse import load_show

    root = Path(__file__).resolve().parents[1]
    show = load_show(root / "shows" / "record.yaml")
    assert show.drones == 20000 and 540 <= show.land <= 660
    kinds = {(f.shape.kind, f.shape.mode, f.shape.fill) for f in show.formations}
    assert {("svg", "fill"), ("svg", "outline")} <= {(k, m) for k, m, _ in kinds}
    assert {("mesh", "surface"), ("mesh", "volume")} <= {(k, v) for k, _, v in kinds}
    assert {"text", "circle", "sphere"} <= {k for k, _, _ in kinds}
    spec = importlib.util.spec_from_file_location("bench", root / "benchmarks" / "pipeline.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    with tempfile.TemporaryDirectory() as tmp:
        small = Path(tmp) / "record1000.yaml"
        small.write_text(bench.scaled_show(1000))
        for a in bench.ASSETS:
            (Path(tmp) / a).write_bytes((root / "shows" / a).read_bytes())
        scaled = load_show(small)
        assert scaled.drones == 1000 and len(scaled.formations) == len(show.formations)
        for i, f in enumerate(scaled.formations):
            t = formation_targets(scaled, i, f)
            assert t.spacing >= FLIGHT_SPACING * scaled.limits.min_separation * 0.9, f.name
