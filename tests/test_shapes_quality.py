"""Measured quality of every built-in and bundled shape: evenness, fidelity, coverage.

Run with ``-s`` to see the table. For each shape:

- evenness = (minimum nearest-neighbour distance) / (mean nearest-neighbour distance);
- fidelity = largest distance from a target to the source geometry, as a fraction of
  the shape's size (largest bounding-box extent);
- coverage = largest distance from any point of the geometry (dense samples) to its
  nearest target, in units of the mean nearest-neighbour spacing.

Everything is measured in the shape's local frame (placement is a similarity, so the
ratios are the same once placed).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import shapely
import trimesh
from scipy.spatial import cKDTree

from showc.shapes import KINDS, _check_params, drawing, mesh, svg, text
from showc.shapes.polyline import resample
from showc.shapes.quality import nn_distances
from showc.show import ShapeSpec

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "shapes"
SHOWS = ROOT / "shows"

Row = tuple[str, str, int, float, float, float]  # name, mode, N, evenness, fidelity, coverage


def local(kind: str, params: dict, n: int, **kw):
    spec = ShapeSpec(kind, params, **kw)
    k = KINDS[kind]
    return k.sample(spec, _check_params(spec, k), n, np.random.default_rng(0))


def drawing_items(source: str | Path) -> list[drawing.Item]:
    if isinstance(source, Path):
        return svg.load_items(source)
    return text.text_items(source, "DejaVu Sans")


def measure_outline(items, pts2):
    lines = drawing.outline_lines(items)
    geom = shapely.MultiLineString(
        [np.vstack([ln.points, ln.points[:1]]) if ln.closed else ln.points for ln in lines]
    )
    size = float(np.ptp(np.vstack([ln.points for ln in lines]), axis=0).max())
    fid = float(shapely.distance(geom, shapely.points(pts2)).max()) / size
    step = size / 4000
    dense = np.vstack([resample(ln.points, ln.closed, step) for ln in lines])
    return fid, dense


def measure_fill(items, pts2):
    regions = [drawing.item_region(it) for it in items if it.fill is not None]
    region = shapely.union_all(regions)
    b = region.bounds
    size = max(b[2] - b[0], b[3] - b[1])
    fid = float(shapely.distance(region, shapely.points(pts2)).max()) / size
    g = np.mgrid[b[0] : b[2] : 300j, b[1] : b[3] : 300j].reshape(2, -1).T
    dense = g[shapely.contains_xy(region, g[:, 0], g[:, 1])]
    return fid, dense


def measure_mesh_surface(m, pts):
    from trimesh.proximity import closest_point

    size = float(np.ptp(m.vertices, axis=0).max())
    _, d, _ = closest_point(m, pts)
    dense, _ = trimesh.sample.sample_surface_even(m, 20000, seed=1)
    return float(d.max()) / size, np.asarray(dense)


def measure_mesh_volume(m, pts):
    from trimesh.proximity import closest_point

    mm = m.copy()
    mm.merge_vertices(merge_tex=True, merge_norm=True)
    size = float(np.ptp(mm.vertices, axis=0).max())
    inside = mesh.RayParity(mm)
    out = ~inside(pts)
    fid = 0.0
    if out.any():
        _, d, _ = closest_point(mm, pts[out])
        fid = float(d.max()) / size
    rng = np.random.default_rng(1)
    cand = rng.uniform(mm.bounds[0], mm.bounds[1], (60000, 3))
    dense = cand[inside(cand)]
    return fid, dense


def metrics(name: str, mode: str, pts: np.ndarray, fid: float, dense: np.ndarray) -> Row:
    nn = nn_distances(pts)
    even = float(nn.min() / nn.mean())
    d, _ = cKDTree(pts).query(dense)
    cover = float(d.max() / nn.mean())
    return (name, mode, len(pts), even, float(fid), cover)


# Every measured case: (name, mode) -> a function giving (targets, fidelity, dense samples).
Case = Callable[[], tuple[np.ndarray, float, np.ndarray]]


def outline_case(source: str | Path) -> Case:
    def run():
        items = drawing_items(source)
        pts, _ = drawing.sample_outline(items, 300)
        return (pts, *measure_outline(items, pts))

    return run


def fill_case(source: str | Path) -> Case:
    def run():
        items = drawing_items(source)
        pts, _ = drawing.sample_fill(items, 300)
        return (pts, *measure_fill(items, pts))

    return run


def surface_case(path: Path) -> Case:
    def run():
        m = mesh.load_mesh(path)
        pts, _, _ = mesh.surface_sample(m, 400, np.random.default_rng(0))
        return (pts, *measure_mesh_surface(m, pts))

    return run


def volume_case(path: Path) -> Case:
    def run():
        m = mesh.load_mesh(path)
        pts = mesh.volume_points(m, 400)
        return (pts, *measure_mesh_volume(m, pts))

    return run


def circle_case():
    loc = local("circle", {"radius": 10.0}, 300)
    t = np.linspace(0, 2 * np.pi, 20000)
    ring = np.column_stack([10 * np.cos(t), 10 * np.sin(t), 0 * t])
    fid = np.abs(np.linalg.norm(loc.points, axis=1) - 10).max() / 20
    return loc.points, fid, ring


def sphere_surface_case():
    loc = local("sphere", {"radius": 10.0}, 400)
    dense = trimesh.creation.icosphere(subdivisions=5, radius=10.0).vertices
    fid = np.abs(np.linalg.norm(loc.points, axis=1) - 10).max() / 20
    return loc.points, fid, dense


def box_case():
    loc = local("box", {"width": 12.0, "height": 8.0, "depth": 6.0}, 400)
    b = trimesh.creation.box(extents=(12.0, 8.0, 6.0))
    return (loc.points, *measure_mesh_surface(b, loc.points))


def sphere_volume_case():
    loc = local("sphere", {"radius": 10.0}, 400, fill="volume")
    g = np.random.default_rng(1).uniform(-10, 10, (40000, 3))
    g = g[np.linalg.norm(g, axis=1) <= 10]
    fid = max(0.0, np.linalg.norm(loc.points, axis=1).max() - 10) / 20
    return loc.points, fid, g


def random_torus_case():
    """The baseline: area-weighted random points on the torus."""
    m = mesh.load_mesh(DATA / "torus.stl")
    pts, _ = trimesh.sample.sample_surface(m, 400, seed=0)
    pts = np.asarray(pts)
    return (pts, *measure_mesh_surface(m, pts))


OUTLINES = [
    ("star.svg", DATA / "star.svg"),
    ("features.svg", DATA / "features.svg"),
    ("nested.svg", DATA / "nested.svg"),
    ("text_paths.svg", DATA / "text_paths.svg"),
    ("ell.svg", DATA / "ell.svg"),
    ("duplicate.svg", DATA / "duplicate.svg"),
    ("shows/logo.svg", SHOWS / "logo.svg"),
    ("text 'HI'", "HI"),
    ("text 'showc'", "showc"),
]
FILLS = [
    ("star.svg", DATA / "star.svg"),
    ("features.svg", DATA / "features.svg"),
    ("evenodd.svg", DATA / "evenodd.svg"),
    ("text_paths.svg", DATA / "text_paths.svg"),
    ("shows/logo.svg", SHOWS / "logo.svg"),
    ("text 'HI'", "HI"),
]
MESHES = [
    ("ball_colors.ply", DATA / "ball_colors.ply"),
    ("torus.stl", DATA / "torus.stl"),
    ("cone.off", DATA / "cone.off"),
    ("box_faces.glb", DATA / "box_faces.glb"),
    ("open_bowl.stl", DATA / "open_bowl.stl"),
    ("shows/rocket.glb", SHOWS / "rocket.glb"),
]
VOLUMES = [MESHES[0], MESHES[1], MESHES[5]]
PRIMITIVES = [
    ("circle", "outline", circle_case),
    ("sphere", "surface", sphere_surface_case),
    ("box", "surface", box_case),
    ("sphere", "volume", sphere_volume_case),
]

CASES: dict[tuple[str, str], Case] = {
    **{(name, "outline"): outline_case(src) for name, src in OUTLINES},
    **{(name, "fill"): fill_case(src) for name, src in FILLS},
    **{(name, "surface"): surface_case(path) for name, path in MESHES},
    **{(name, "volume"): volume_case(path) for name, path in VOLUMES},
    **{(name, "primitive " + mode): fn for name, mode, fn in PRIMITIVES},
    ("torus (random)", "baseline"): random_torus_case,
}


@functools.cache
def measured(name: str, mode: str) -> Row:
    """The row of case (name, mode), computed once per session whichever test asks first.

    A cache, not a list the tests append to: every test (and the table) gets its rows
    whatever ran before it, so no test depends on the order or on the others running.
    """
    pts, fid, dense = CASES[name, mode]()
    return metrics(name, mode.removeprefix("primitive "), pts, fid, dense)


@pytest.mark.parametrize("name", [o[0] for o in OUTLINES])
def test_outline_quality(name):
    _, _, _, even, fid, cover = measured(name, "outline")
    assert even >= 0.8
    assert fid <= 0.01
    assert cover <= 1.5


@pytest.mark.parametrize("name", [o[0] for o in FILLS])
def test_fill_quality(name):
    _, _, _, even, fid, cover = measured(name, "fill")
    assert even >= 0.8
    assert fid <= 1e-9  # every target inside the filled region
    assert cover <= 1.5


@pytest.mark.parametrize("name", [m[0] for m in MESHES])
def test_mesh_surface_quality(name):
    _, _, _, even, fid, cover = measured(name, "surface")
    assert even >= 0.8
    assert fid <= 0.01
    assert cover <= 1.5


@pytest.mark.parametrize("name", [m[0] for m in VOLUMES])
def test_mesh_volume_quality(name):
    _, _, _, even, fid, cover = measured(name, "volume")
    assert even >= 0.95  # an FCC lattice
    assert fid <= 1e-9
    assert cover <= 1.5


@pytest.mark.parametrize("name,mode", [(p[0], p[1]) for p in PRIMITIVES])
def test_primitive_quality(name, mode):
    _, _, _, even, fid, cover = measured(name, "primitive " + mode)
    assert even >= 0.8 and fid <= 0.01 and cover <= 1.5


def test_random_sampling_baseline_is_uneven():
    """The metric discriminates: area-weighted random points score far below our sampler."""
    _, _, _, even, _, cover = measured("torus (random)", "baseline")
    assert even < 0.5
    assert cover > 1.5


def test_zz_print_quality_table():
    """Prints the table of every case (pytest -s); self-contained: it measures what it prints
    (cached, so after the tests above it costs nothing)."""
    rows = [measured(name, mode) for name, mode in CASES]
    lines = [
        f"{'shape':<18} {'mode':<8} {'N':>5} {'evenness':>9} {'fidelity':>9} {'coverage':>9}",
    ]
    for name, kind, n, even, fid, cover in rows:
        lines.append(f"{name:<18} {kind:<8} {n:>5} {even:>9.3f} {fid:>8.4%} {cover:>8.2f}x")
    print("\n" + "\n".join(lines))
    assert len(rows) == len(CASES) == 29
    # Every sampler case beats the random baseline on both evenness and coverage.
    base = measured("torus (random)", "baseline")
    for row in rows:
        if row != base:
            assert row[3] > 2 * base[3] and row[5] < base[5], row
