"""Bounded cost on pathological drawings (issue 14): the work entering the expensive steps
is bounded by a function of N and the file's size, never of the crossings; proved by
counting what enters those steps (no timing), by a memory- and CPU-capped subprocess on
the full-size benchmark drawings, and by correctness (exact N, spacing >= 0.9 x
farthest-point sampling of the exact geometry, evenness >= 0.8) at small N.

The references are independent of the samplers: the exact painted area is shapely's
union of the stroke buffers, FPS is the brute-force O(n M) loop of
``tests/fps_reference.py`` on a fine grid of that area or a fine resampling of the curves.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from showc.shapes import drawing, pack, raster, spread
from showc.shapes.drawing import Item
from tests.fps_reference import farthest_point_indices as brute_fps
from tests.test_shapes_spacing import fill_fps, nn, outline_fps

BLACK = (0, 0, 0, 255)


def hatching(k: int, width: float = 1.0) -> list[Item]:
    """``k`` vertical strokes crossed by ``k`` slanted ones over 1000 x 1000 (one item,
    as in benchmarks/shapes_corpus.py): about k**2 crossings."""
    subs = [(np.array([[x, 0.0], [x, 1000.0]]), False) for x in np.linspace(0, 1000, k)]
    subs += [(np.array([[0.0, y], [1000.0, y + 300]]), False) for y in np.linspace(-300, 1000, k)]
    return [Item(tuple(subs), None, BLACK, width)]


def scribble(m: int, seed: int = 0, width: float = 8.0) -> list[Item]:
    """One ``m``-vertex random walk over 50..950 (self-crossing), stroked ``width``."""
    walk = np.cumsum(np.random.default_rng(seed).normal(0, 4, (m, 2)), axis=0)
    walk = 50 + 900 * (walk - walk.min(0)) / np.ptp(walk, axis=0)
    return [Item(((walk, False),), None, BLACK, width)]


def exact_stroke_area(items: list[Item]) -> shapely.Geometry:
    return shapely.union_all(
        [
            shapely.LineString(p).buffer(it.stroke_width / 2.0, quad_segs=4)
            for it in items
            for p, _ in it.subpaths
        ]
    )


# ------------------------------------------------------------------ fill: rasterised strokes
@pytest.fixture
def spy_region(monkeypatch):
    """Record the region handed to best_in_region; fail if the buffer union runs."""
    seen = {}
    real = spread.best_in_region

    def spy(region, n):
        seen["vertices"] = int(shapely.get_num_coordinates(region))
        seen["region"] = region
        return real(region, n)

    def no_union(*_a, **_k):
        raise AssertionError("the stroke buffers were united")

    monkeypatch.setattr(spread, "best_in_region", spy)
    monkeypatch.setattr(drawing, "_stroke_region", no_union)
    return seen


@pytest.mark.parametrize("k, n", [(120, 40), (120, 150)])
def test_hatching_fill_is_a_formation_spaced_like_fps_of_the_exact_area(spy_region, k, n):
    # before: the union of the buffers (620,000 vertices at 400 x 400) was refused
    items = hatching(k)
    pts, colors = drawing.sample_fill(items, n)
    assert pts.shape == (n, 2) and colors.shape == (n, 4) and (colors == BLACK).all()
    exact = exact_stroke_area(items)
    assert nn(pts).min() >= 0.9 * fill_fps(exact, n)
    assert nn(pts).min() / nn(pts).mean() >= 0.8
    # every drone on (or within a grid cell of) the paint
    grid_cell = raster.grid_for(
        raster.segments_of([(p, c) for p, c in items[0].subpaths]), np.full(2 * k, 0.5), n
    ).h
    reach = (raster.CLOSE * raster.RESOLUTION + 2) * grid_cell  # gaps closed, cells
    assert shapely.dwithin(exact, shapely.points(pts), reach).all()
    # the region entering the sampler is bounded by the grid's cells, not the crossings
    assert spy_region["vertices"] <= 4 * (raster.CELL_BUDGET * n + raster.CELL_FLOOR)


@settings(max_examples=25, deadline=None)
@given(
    w=st.floats(1e-3, 1e4),
    aspect=st.floats(1e-3, 1e3),
    width=st.floats(1e-4, 1e3),
    count=st.integers(1, 50),
    n=st.integers(1, 5000),
)
def test_the_grid_never_exceeds_its_cell_budget(w, aspect, width, count, n):
    rng = np.random.default_rng(count)
    seg = rng.random((count, 2, 2)) * np.array([w, w * aspect])
    grid = raster.grid_for(seg, np.full(count, width / 2.0), n)
    assert grid.cells <= raster.CELL_BUDGET * n + raster.CELL_FLOOR
    # and the painted cells cover every stroke's centre line
    paint = raster.paint_strokes(seg, np.full(count, width / 2.0), grid)
    mid = seg.mean(axis=1)
    col = ((mid[:, 0] - grid.origin[0]) / grid.h).astype(int)
    row = ((mid[:, 1] - grid.origin[1]) / grid.h).astype(int)
    assert paint[row, col].all()


def test_the_raster_area_matches_the_exact_area_of_wide_strokes():
    items = scribble(600, seed=2, width=30.0)
    exact = exact_stroke_area(items)
    p, closed = items[0].subpaths[0]
    seg = raster.segments_of([(p, closed)])
    half = np.full(len(seg), 15.0)
    grid = raster.grid_for(seg, half, 300)
    paint = raster.paint_strokes(seg, half, grid)
    painted = raster.cells_region(paint, grid)
    # the painted cells are the exact area to within a cell (Hausdorff distance)
    assert painted.within(exact.buffer(1.5 * grid.h))
    assert exact.within(painted.buffer(1.5 * grid.h))
    assert abs(painted.area - exact.area) <= 0.1 * exact.area
    # closing only adds gaps narrower than the spacing, never strays further
    radius = raster.CLOSE * raster.RESOLUTION
    closed_region = raster.cells_region(raster.close_gaps(paint, radius), grid)
    assert shapely.difference(exact, closed_region).area <= 0.02 * exact.area
    assert closed_region.within(exact.buffer((radius + 2) * grid.h))


def test_scribble_fill_spacing_vs_fps(spy_region):
    items = scribble(6000)
    pts, _ = drawing.sample_fill(items, 80)
    assert pts.shape == (80, 2)
    assert nn(pts).min() >= 0.9 * fill_fps(exact_stroke_area(items), 80)
    assert nn(pts).min() / nn(pts).mean() >= 0.8


def test_parallel_hatching_fill_is_rasterised_and_spaced_like_fps(spy_region):
    # 600 strokes 0.3 wide, 0.5 apart, none crossing: 600 strips as buffers (2,000 such
    # strokes took 12 CPU s at N = 1000); strokes closer than the gap the grid closes
    items = [
        Item(((np.array([[0.0, i * 0.5], [200.0, i * 0.5 + 60.0]]), False),), None, BLACK, 0.3)
        for i in range(600)
    ]
    pts, _ = drawing.sample_fill(items, 60)
    assert pts.shape == (60, 2)
    assert nn(pts).min() >= 0.9 * fill_fps(exact_stroke_area(items), 60)
    assert nn(pts).min() / nn(pts).mean() >= 0.8


@settings(max_examples=5, deadline=None)
@given(
    k=st.integers(220, 300),
    width=st.floats(0.2, 3.0),
    n=st.integers(20, 120),
    seed=st.integers(0, 2**16),
)
def test_random_crossing_strokes_fill_exact_n_and_spacing_vs_fps(k, width, n, seed):
    # k strokes across a 100 x 100 box at random angles: thousands of crossings, so the
    # strokes are painted on the grid; against FPS of the exact union of their buffers
    rng = np.random.default_rng(seed)
    c = rng.uniform(0, 100, (k, 2))
    a = rng.uniform(0, np.pi, k)
    d = np.column_stack([np.cos(a), np.sin(a)]) * 100
    items = [
        Item(((np.stack([c[i] - d[i], c[i] + d[i]]), False),), None, BLACK, width) for i in range(k)
    ]
    assert drawing._strokes_cross_often(items, n)
    pts, _ = drawing.sample_fill(items, n)
    assert pts.shape == (n, 2)
    assert nn(pts).min() >= 0.9 * fill_fps(exact_stroke_area(items), n)
    assert nn(pts).min() / nn(pts).mean() >= 0.8


def test_few_crossings_keep_the_exact_stroke_area(monkeypatch):
    # ordinary drawings are untouched: a star of 7 strokes is filled from its exact buffer
    def no_raster(*_a, **_k):
        raise AssertionError("rasterised")

    monkeypatch.setattr(raster, "stroke_region", no_raster)
    items = [Item(((np.array([[0, 0], [100, 30], [20, 90], [50, -20]]), True),), None, BLACK, 4)]
    pts, _ = drawing.sample_fill(items, 30)
    assert pts.shape == (30, 2)


# ------------------------------------------------------------------ outline: no noding
def test_scribble_outline_is_not_noded_and_keeps_the_spacing(monkeypatch):
    # before: ~29,000 crossings noded into 58,000 pieces, 21 CPU s in the packing
    seen = {}
    real = pack.best_on_curves

    def spy(lines, n):
        seen["pieces"] = len(lines)
        seen["vertices"] = sum(len(ln.points) for ln in lines)
        return real(lines, n)

    monkeypatch.setattr(pack, "best_on_curves", spy)
    items = scribble(6000)
    pts, _ = drawing.sample_outline(items, 100)
    assert seen == {"pieces": 1, "vertices": 6000}
    assert pts.shape == (100, 2)
    assert nn(pts).min() >= 0.9 * outline_fps(items, 100)
    assert nn(pts).min() / nn(pts).mean() >= 0.8


@settings(max_examples=10, deadline=None)
@given(k=st.integers(2, 200), seed=st.integers(0, 2**16))
def test_pieces_after_noding_are_bounded_by_the_crossing_cap(k, seed):
    rng = np.random.default_rng(seed)
    items = [Item(((rng.uniform(0, 100, (2, 2)), False),), None, BLACK, 1.0) for _ in range(k)]
    lines = drawing.outline_lines(items)
    merged = drawing._merge(lines)
    segments = sum(len(ln.points) - 1 for ln in lines)
    assert len(merged) <= segments + 2 * drawing.MERGE_MAX_CROSSINGS


# ------------------------------------------------------------------ capped subprocess
CAPPED = textwrap.dedent(
    """
    import resource, sys
    import numpy as np
    sys.path.insert(0, {tests!r})
    from test_shapes_bounded import hatching, scribble
    from showc.shapes import drawing
    cap = 1200 * 2**20
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    resource.setrlimit(resource.RLIMIT_CPU, (60, 60))
    for items, mode in [(hatching(400), "fill"), (scribble(20000), "outline"),
                        (scribble(20000), "fill")]:
        fn = drawing.sample_fill if mode == "fill" else drawing.sample_outline
        pts, _ = fn(items, 300)
        assert pts.shape == (300, 2), pts.shape
    print("ok")
    """
)


def test_full_size_pathological_drawings_fit_in_a_memory_and_cpu_cap(tmp_path):
    # the benchmark's rows at N = 300 in one process capped at 1.2 GB of address space
    # and 60 CPU s (generous: ~3 CPU s and ~200 MB resident today; before, the hatching
    # fill ran past 30 CPU s and the scribble outline took 21 CPU s)
    from pathlib import Path

    code = CAPPED.format(tests=str(Path(__file__).parent))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr[-2000:]


# ------------------------------------------------------------------ fill rule on a grid
def star_ring(k: int, step: int, r: float = 500.0) -> np.ndarray:
    a = 2 * np.pi * (np.arange(k) * step % k) / k
    return np.column_stack([r * np.cos(a), r * np.sin(a)])


def brute_winding(points: np.ndarray, ring: np.ndarray) -> np.ndarray:
    """Winding numbers by summing signed angles (independent of the crossing rule)."""
    a = ring[None, :, :] - points[:, None, :]
    b = np.roll(ring, -1, axis=0)[None, :, :] - points[:, None, :]
    ang = np.arctan2(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0], (a * b).sum(-1))
    return np.rint(ang.sum(axis=1) / (2 * np.pi)).astype(int)


def test_winding_on_the_grid_matches_brute_force():
    ring = star_ring(37, 13, 100.0)
    grid = raster.grid_for(np.array([[[-100.0, -100.0], [100.0, 100.0]]]), np.zeros(1), 50, 4e4)
    w = raster.winding_cells([ring], grid)
    rows, cols = np.mgrid[0 : grid.shape[0], 0 : grid.shape[1]]
    centres = np.column_stack(
        [
            grid.origin[0] + (cols.ravel() + 0.5) * grid.h,
            grid.origin[1] + (rows.ravel() + 0.5) * grid.h,
        ]
    )
    truth = brute_winding(centres, ring)
    assert np.array_equal(np.abs(w.ravel()), np.abs(truth))


@pytest.mark.parametrize("rule", ["evenodd", "nonzero"])
def test_a_shape_crossing_itself_700000_times_is_filled_like_fps(rule, monkeypatch):
    # {1201/600}: ~700,000 crossings, too many to split into faces; filled on a grid
    ring = star_ring(1201, 600)
    item = Item(((ring, True),), BLACK, None, 1.0, rule)
    pts, _ = drawing.sample_fill([item], 60)
    assert pts.shape == (60, 2)
    # FPS of grid points inside the exact area (brute-force winding numbers)
    h = 1000.0 / 90
    g = np.stack(np.meshgrid(np.arange(-500, 500, h), np.arange(-500, 500, h)), -1).reshape(-1, 2)
    w = np.concatenate([brute_winding(c, ring) for c in np.array_split(g, 10)])
    g = g[(w % 2 != 0) if rule == "evenodd" else (w != 0)]
    fps = float(nn(g[brute_fps(g, 60)]).min())
    assert nn(pts).min() >= 0.9 * fps
    assert nn(pts).min() / nn(pts).mean() >= 0.8


def test_a_shape_geos_cannot_node_is_filled_on_the_grid(tmp_path):
    # the fuzz campaign's case svg-denormal-corner-radius-fill: a rotated rect with
    # ry=1e-320 made shapely raise "TopologyException: Iterated noding failed to converge"
    # in drawing.item_region (a traceback); now filled on the grid under its fill rule
    from showc.shapes import svg

    path = tmp_path / "d.svg"
    path.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 200 100"><g transform="rotate(15)">'
        '<rect width="60" height="30" rx="5" ry="1e-320" fill="#f00"/></g></svg>'
    )
    items, _ = svg.load_drawing(path)
    pts, colors = drawing.sample_fill(items, 30)
    assert pts.shape == (30, 2) and (colors == (255, 0, 0, 255)).all()
    rect = shapely.affinity.rotate(shapely.box(0, -30, 60, 0), -15, origin=(0, 0))  # y up
    assert shapely.dwithin(rect, shapely.points(pts), 3.0).all()
    assert nn(pts).min() >= 0.9 * fill_fps(rect, 30)
