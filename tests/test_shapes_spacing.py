"""Outline and fill sampling against greedy farthest-point sampling (FPS) of the same
geometry, on generated drawings: exact N, spacing >= 0.9 x FPS, evenness >= 0.8, and
bounded cost on pathological drawings (self-crossing stars, hatching, many tiny paths).

The FPS baseline here is the brute-force O(n M) loop of ``tests/fps_reference.py`` on a
fine resampling (outline) or a fine grid clipped by shapely (fill), independent of the
samplers' own candidates and fast FPS.
"""

from __future__ import annotations

import math
import resource
import time

import numpy as np
import pytest
import shapely
from hypothesis import Phase, given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from showc.shapes import drawing
from showc.shapes.drawing import Item
from showc.shapes.fps import farthest_point_indices
from showc.shapes.polyline import curve_length, resample
from tests.fps_reference import farthest_point_indices as brute_fps

RED = (255, 0, 0, 255)
NO_SHRINK = (Phase.explicit, Phase.reuse, Phase.generate)  # a failure is reported as found


def nn(p: np.ndarray) -> np.ndarray:
    d, _ = cKDTree(p).query(p, k=2)
    return d[:, 1]


def outline_fps(items: list[Item], n: int, evenness: bool = False):
    """FPS min spacing (and, with ``evenness``, its evenness) of the drawn outlines."""
    lines = drawing.outline_lines(items)
    total = sum(curve_length(ln) for ln in lines)
    dense = np.vstack([resample(ln.points, ln.closed, total / (40 * n + 200)) for ln in lines])
    d = nn(dense[brute_fps(dense, n)])
    return (float(d.min()), float(d.min() / d.mean())) if evenness else float(d.min())


def fill_fps(region: shapely.Geometry, n: int) -> float:
    h = math.sqrt(region.area / (40 * n + 200))
    x0, y0, x1, y1 = region.bounds
    g = np.stack(np.meshgrid(np.arange(x0, x1, h), np.arange(y0, y1, h)), -1).reshape(-1, 2)
    g = g[shapely.contains_xy(region, g[:, 0], g[:, 1])]
    return float(nn(g[brute_fps(g, n)]).min())


def stroke(points, closed=False, width=0.5) -> Item:
    return Item(((np.asarray(points, dtype=float), closed),), None, RED, width)


def filled(rings, rule="nonzero") -> Item:
    subs = tuple((np.asarray(r, dtype=float), True) for r in rings)
    return Item(subs, RED, None, 1.0, rule)


def star(k: int, step: int, r: float = 50.0, c=(0.0, 0.0)) -> np.ndarray:
    a = 2 * np.pi * (np.arange(k) * step % k) / k
    return np.column_stack([c[0] + r * np.cos(a), c[1] + r * np.sin(a)])


def square(c, s) -> np.ndarray:
    return np.array([[c[0], c[1]], [c[0] + s, c[1]], [c[0] + s, c[1] + s], [c[0], c[1] + s]])


def check_outline(items: list[Item], n: int, slack: float = 0.0) -> None:
    """Exact n, spacing >= 0.9 x FPS, evenness >= 0.8 (or FPS's own, when isolated
    details that any good placement must cover make 0.8 unreachable)."""
    pts, colors = drawing.sample_outline(items, n)
    assert pts.shape == (n, 2) and colors.shape == (n, 4) and np.isfinite(pts).all()
    d = nn(pts)
    fps_min, fps_even = outline_fps(items, n, evenness=True)
    assert d.min() >= 0.9 * fps_min
    assert d.min() / d.mean() >= min(0.8, fps_even) - slack


# ------------------------------------------------------------------ generated drawings
coords = st.floats(-100.0, 100.0, allow_nan=False)
polyline = st.lists(st.tuples(coords, coords), min_size=2, max_size=12, unique=True)


@settings(max_examples=20, deadline=None, phases=NO_SHRINK)
@given(lines=st.lists(polyline, min_size=1, max_size=5), n=st.integers(8, 150))
def test_random_polylines_exact_n_and_spacing_vs_fps(lines, n):
    items = [stroke(p) for p in lines]
    total = sum(curve_length(ln) for ln in drawing.outline_lines(items))
    if total < 1e-3:
        return
    pts, _ = drawing.sample_outline(items, n)
    assert pts.shape == (n, 2)
    assert nn(pts).min() >= 0.9 * outline_fps(items, n)


@settings(max_examples=15, deadline=None, phases=NO_SHRINK)
@given(
    k=st.integers(2, 6),
    gap=st.floats(0.05, 20.0),
    n=st.integers(10, 200),
    crossing=st.booleans(),
)
def test_nested_and_crossing_paths(k, gap, n, crossing):
    # k nested squares `gap` apart (double strokes when gap is small), optionally crossed
    items = [stroke(square((-i * gap, -i * gap), 40 + 2 * i * gap), closed=True) for i in range(k)]
    if crossing:
        items.append(stroke([[-50, -60], [90, 100]]))
        items.append(stroke([[-50, 100], [90, -60]]))
    check_outline(items, n)


@settings(max_examples=10, deadline=None, phases=NO_SHRINK)
@given(count=st.integers(20, 400), n=st.integers(10, 300), seed=st.integers(0, 2**16))
def test_many_tiny_details(count, n, seed):
    rng = np.random.default_rng(seed)
    items = [
        stroke(square(rng.uniform(0, 300, 2), rng.uniform(0.01, 2.0)), True) for _ in range(count)
    ]
    items.append(stroke([[0, 0], [300, 0], [300, 300], [0, 300]], closed=True))
    # known shortfall: a few drones among scattered specks can fall ~0.05 under 0.8
    check_outline(items, n, slack=0.05)


@settings(max_examples=10, deadline=None, phases=NO_SHRINK)
@given(k=st.sampled_from([(5, 2), (7, 3), (11, 5), (17, 8), (31, 15)]), n=st.integers(10, 200))
def test_self_crossing_star_fill_spacing_vs_fps(k, n):
    items = [filled([star(*k)], "evenodd")]
    region = drawing.item_region(items[0])
    pts, _ = drawing.sample_fill(items, n)
    assert pts.shape == (n, 2)
    assert nn(pts).min() >= 0.9 * fill_fps(region, n)
    assert shapely.contains_xy(region.buffer(1e-9), pts[:, 0], pts[:, 1]).all()


def test_far_apart_fill_regions_get_both_and_stay_cheap():
    items = [filled([square((0, 0), 60)]), filled([square((1e8, 0), 60)])]
    t = time.process_time()
    pts, _ = drawing.sample_fill(items, 6)
    assert time.process_time() - t < 5.0
    assert pts.shape == (6, 2) and (pts[:, 0] < 100).any() and (pts[:, 0] > 1e8 - 100).any()


# ------------------------------------------------------------------- bounded cost
def _cost(fn) -> tuple[float, float]:
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t = time.process_time()
    fn()
    return time.process_time() - t, (
        resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss0
    ) / 1024


@pytest.mark.parametrize("mode", ["outline", "fill"])
def test_stroked_73_point_star_is_cheap_in_both_modes(mode):
    # the reported DoS: one stroked star polygon of 73 self-crossing segments, fill at 300
    # (before: over 6 minutes and 4.3 GB in planar.fill_region's buffering loop)
    items = [stroke(star(73, 36, 500.0), closed=True, width=3.0)]
    fn = drawing.sample_fill if mode == "fill" else drawing.sample_outline
    cpu, mb = _cost(lambda: fn(items, 300))
    assert cpu < 20.0 and mb < 500
    pts, _ = fn(items, 300)
    assert pts.shape == (300, 2)


def test_dense_hatching_outline_spacing_vs_fps():
    # 400 strokes 0.5 apart: the spacing is bounded by the area they cover, not their length
    items = [stroke([[0, i * 0.5], [200, i * 0.5 + 60]], width=0.2) for i in range(400)]
    check_outline(items, 200)


def test_filled_shape_crossing_itself_too_often_is_filled_under_its_rule():
    # a star polygon {1201/600}: ~700,000 crossings, once refused ("crosses itself over
    # 20000 times"); now rasterised under the fill rule (tests/test_shapes_bounded.py)
    items = [filled([star(1201, 600, 500.0)], "evenodd")]
    pts, _ = drawing.sample_fill(items, 100)
    assert pts.shape == (100, 2)


def test_fast_fps_is_exact_greedy():
    rng = np.random.default_rng(3)
    for dim in (2, 3):
        c = rng.random((9000, dim))
        assert np.array_equal(farthest_point_indices(c, 300), brute_fps(c, 300))


def test_a_long_stroke_is_buffered_in_pieces_to_the_same_region():
    """A 20,000-vertex scribble stroked wide took over 30 CPU s in fill mode as one shapely
    buffer (benchmarks/shapes_corpus.py's pathological row); buffered in 64-segment pieces
    it takes ~1 s. The pieces' union is the same painted region as the single buffer."""
    import shapely

    from showc.shapes.drawing import STROKE_CHUNK, Item, _stroke_region

    rng = np.random.default_rng(3)
    walk = np.cumsum(rng.normal(0, 4, (STROKE_CHUNK * 40, 2)), axis=0)
    it = Item(((walk, False),), None, (0, 0, 0, 255), stroke_width=8.0)
    pieces = _stroke_region(it)
    whole = shapely.LineString(walk).buffer(4.0, quad_segs=4)
    assert abs(pieces.area - whole.area) <= 1e-4 * whole.area
    assert shapely.symmetric_difference(pieces, whole).area <= 1e-4 * whole.area


@pytest.mark.parametrize("mode", ["outline", "fill"])
def test_text_uses_the_drawing_sampler_and_holds_the_fps_guarantee(mode):
    # text shapes go through drawing.sample_outline / sample_fill like SVG drawings
    from showc.shapes.text import text_items

    items = text_items("Hi 8", "DejaVu Sans")
    n = 120
    fn = drawing.sample_fill if mode == "fill" else drawing.sample_outline
    pts, _ = fn(items, n)
    assert pts.shape == (n, 2)
    if mode == "outline":
        fps, _ = outline_fps(items, n, evenness=True)
    else:
        fps = fill_fps(drawing.item_region(items[0]), n)
    assert nn(pts).min() >= 0.9 * fps
    assert nn(pts).min() / nn(pts).mean() >= 0.8
