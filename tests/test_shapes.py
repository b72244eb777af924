"""Shapes stage: exact counts, placement, colours, SVG/mesh features and bad inputs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.distance import pdist

from showc.shapes import KINDS, Targets, evenness, sample_formation
from showc.show import Formation, InputError, Limits, Location, ShapeSpec

DATA = Path(__file__).parent / "data" / "shapes"
LIMITS = Limits()


def formation(kind: str, params: dict | None = None, **kw) -> Formation:
    spec_kw = {k: kw.pop(k) for k in list(kw) if k in ("plane", "mode", "fill")}
    keys = {k: Location("show.yaml", 3, 10 + i, f"shape.{k}") for i, k in enumerate(params or {})}
    spec = ShapeSpec(
        kind, dict(params or {}), where=Location("show.yaml", 3, 5, "shape"), keys=keys, **spec_kw
    )
    kw.setdefault("center", (0.0, 0.0, 50.0))
    return Formation(
        name="f", at=10.0, hold=0.0, shape=spec, where=Location("show.yaml", 2, 3, "f"), **kw
    )


def sample(f: Formation, n: int, seed: int = 0) -> Targets:
    return sample_formation(f, n, limits=LIMITS, rng=np.random.default_rng(seed))


def svg(name: str, **kw) -> Formation:
    kw.setdefault("size", 30.0)
    return formation("svg", {"path": (DATA / name).resolve()}, **kw)


def mesh(name: str, **kw) -> Formation:
    kw.setdefault("size", 30.0)
    return formation("mesh", {"path": (DATA / name).resolve()}, **kw)


def check_targets(t: Targets, n: int) -> None:
    assert t.points.shape == (n, 3) and t.points.dtype == np.float64
    assert t.colors.shape == (n, 4) and t.colors.dtype == np.uint8
    assert np.isfinite(t.points).all()
    if n >= 2:
        assert t.spacing == pytest.approx(pdist(t.points).min(), rel=1e-9)


PRIMITIVES = [
    ("circle", {"radius": 20.0}, {}),
    ("circle", {"radius": 20.0}, {"mode": "fill"}),
    ("line", {"length": 30.0}, {}),
    ("grid", {"width": 30.0, "height": 20.0}, {}),
    ("sphere", {"radius": 10.0}, {}),
    ("sphere", {"radius": 10.0}, {"fill": "volume"}),
    ("box", {"width": 12.0, "height": 8.0, "depth": 6.0}, {}),
    ("box", {"width": 12.0, "height": 8.0, "depth": 6.0}, {"fill": "volume"}),
    ("text", {"text": "HI"}, {"size": 20.0}),
    ("text", {"text": "HI"}, {"size": 20.0, "mode": "fill"}),
]


@settings(max_examples=25, deadline=None)
@given(
    case=st.sampled_from(PRIMITIVES),
    n=st.integers(min_value=1, max_value=150),
    seed=st.integers(min_value=0, max_value=2**16),
)
def test_every_primitive_gives_exactly_n_targets(case, n, seed):
    kind, params, kw = case
    t = sample(formation(kind, params, **kw), n, seed)
    check_targets(t, n)


@pytest.mark.parametrize("kind,params,kw", PRIMITIVES)
def test_deterministic_given_seed(kind, params, kw):
    f = formation(kind, params, **kw)
    a, b = sample(f, 120, seed=7), sample(f, 120, seed=7)
    assert np.array_equal(a.points, b.points) and np.array_equal(a.colors, b.colors)


def test_circle_geometry_and_centre():
    t = sample(formation("circle", {"radius": 20.0}, center=(5.0, -3.0, 40.0)), 90)
    r = np.linalg.norm(t.points - [5.0, -3.0, 40.0], axis=1)
    assert np.allclose(r, 20.0)
    assert np.allclose(t.points[:, 1], -3.0)  # default plane xz: the ring faces the audience
    assert t.spacing == pytest.approx(2 * 20.0 * np.sin(np.pi / 90))


def test_plane_xy_circle_lies_flat():
    t = sample(formation("circle", {"radius": 10.0}, plane="xy"), 40)
    assert np.allclose(t.points[:, 2], 50.0)


def test_size_and_center_place_the_bounding_box():
    t = sample(
        formation("grid", {"width": 10.0, "height": 5.0}, size=40.0, center=(1.0, 2.0, 60.0)), 200
    )
    lo, hi = t.points.min(axis=0), t.points.max(axis=0)
    assert (hi - lo).max() == pytest.approx(40.0, rel=1e-6)
    assert np.allclose((lo + hi) / 2, [1.0, 2.0, 60.0], atol=1e-6)


def test_rotate_turns_the_shape():
    flat = sample(formation("line", {"length": 20.0}), 11)
    turned = sample(formation("line", {"length": 20.0}, rotate=(0.0, 0.0, 90.0)), 11)
    assert np.ptp(flat.points[:, 0]) == pytest.approx(20.0)
    assert np.ptp(turned.points[:, 1]) == pytest.approx(20.0)
    assert np.ptp(turned.points[:, 0]) == pytest.approx(0.0, abs=1e-9)


def test_line_is_evenly_spaced_with_ends():
    t = sample(formation("line", {"length": 30.0}), 31)
    assert t.spacing == pytest.approx(1.0)
    assert np.ptp(t.points[:, 0]) == pytest.approx(30.0)


def test_formation_color_overrides():
    t = sample(svg("features.svg", color=(1, 2, 3)), 50)
    assert (t.colors == [1, 2, 3, 255]).all()


def test_default_color_is_white():
    t = sample(formation("sphere", {"radius": 5.0}), 30)
    assert (t.colors == 255).all()


def test_small_spacing_is_reported_not_raised():
    t = sample(formation("circle", {"radius": 2.0}), 100)
    assert t.spacing < LIMITS.min_separation
    assert t.spacing == pytest.approx(2 * 2.0 * np.sin(np.pi / 100))


# ----------------------------------------------------------------------------- SVG


@pytest.mark.parametrize("plane", ["xz", "yz", "xy"])
def test_svg_is_not_mirrored_or_upside_down(plane):
    # ell.svg: a tall bar on the left with a foot to the right at the bottom
    t = sample(svg("ell.svg", plane=plane, mode="fill"), 300)
    right, up = {"xz": (0, 2), "yz": (1, 2), "xy": (0, 1)}[plane]
    p = t.points - t.points.mean(axis=0)
    lower = p[:, up] < np.quantile(p[:, up], 0.15)
    upper = p[:, up] > np.quantile(p[:, up], 0.7)
    assert p[lower, right].mean() > 0.0  # the foot extends to the right, at the bottom
    assert p[upper, right].mean() < 0.0  # the bar rises on the left


def test_svg_colors_from_css_style_use_and_gradient():
    t = sample(svg("features.svg", mode="outline"), 400)
    colors = {tuple(c) for c in t.colors}
    assert (255, 0, 0, 255) in colors  # CSS class fill on a nested-transformed rect
    assert (0, 255, 0, 255) in colors  # style fill on a <use>d path
    assert (0, 0, 255, 255) in colors  # CSS stroke on the arc
    assert (128, 128, 128, 255) in colors  # gradient -> mean of its stops
    assert (0x12, 0x34, 0x56, 255) not in colors  # <defs> are not drawn
    assert (255, 0, 255, 255) not in colors  # display: none


def test_svg_nested_transforms():
    # 10x5 rect, scale 3, rotate 90: 15 wide and 30 tall once placed
    t = sample(svg("nested.svg", mode="outline"), 200)
    assert np.ptp(t.points[:, 0]) == pytest.approx(15.0, rel=1e-3)
    assert np.ptp(t.points[:, 2]) == pytest.approx(30.0, rel=1e-3)


def test_svg_fill_rules():
    eo = sample(svg("evenodd.svg", mode="fill", size=100.0, center=(0, 0, 0)), 300)
    nz = sample(svg("nonzero.svg", mode="fill", size=100.0, center=(0, 0, 0)), 300)
    in_hole = lambda p: (np.abs(p[:, 0]) < 24) & (np.abs(p[:, 2]) < 24)  # noqa: E731
    assert not in_hole(eo.points).any()
    assert in_hole(nz.points).sum() > 30


def test_svg_duplicate_geometry_does_not_double_drones():
    t = sample(svg("duplicate.svg", mode="outline", size=40.0), 80)
    assert t.spacing == pytest.approx(160.0 / 80, rel=0.02)
    assert (t.colors == [0, 255, 0, 255]).all()  # the stroke drawn on top wins


# ----------------------------------------------------------------------------- meshes


def test_mesh_vertex_colors():
    t = sample(mesh("ball_colors.ply", center=(0, 0, 0)), 300)
    top = t.points[:, 2] > 3.0  # the model's +y (red) is up in plane xz
    bottom = t.points[:, 2] < -3.0
    assert (t.colors[top, 0] > 200).all() and (t.colors[top, 2] < 60).all()
    assert (t.colors[bottom, 2] > 200).all() and (t.colors[bottom, 0] < 60).all()


@pytest.mark.parametrize("name", ["box_faces.glb", "box_faces.ply"])
def test_mesh_face_colors(name):
    t = sample(mesh(name, center=(0, 0, 0)), 300)
    p = t.points
    plus_x = (p[:, 0] > 14.99) & (np.abs(p[:, 1]) < 7.0) & (np.abs(p[:, 2]) < 7.0)  # off the edges
    assert plus_x.sum() > 5
    assert (t.colors[plus_x] == [255, 0, 255, 255]).all()


def test_mesh_without_colors_is_white():
    t = sample(mesh("torus.stl"), 100)
    assert (t.colors == 255).all()


@pytest.mark.parametrize(
    "name",
    ["cone.off", "cone.obj", "torus.stl", "box_faces.glb", "box_faces.ply", "ball_colors.ply"],
)
def test_mesh_formats_load(name):
    check_targets(sample(mesh(name), 64), 64)


def test_mesh_volume_inside():
    t = sample(mesh("ball_colors.ply", fill="volume", center=(0, 0, 0)), 200)
    check_targets(t, 200)
    assert np.linalg.norm(t.points, axis=1).max() <= 15.0 + 1e-6
    assert evenness(t.points) > 0.99  # an FCC lattice


# ----------------------------------------------------------------------------- bad inputs


BAD = [
    (svg("empty.svg"), "empty.svg: no drawable geometry in the SVG"),
    (svg("text_only.svg"), "no drawable geometry in the SVG (text must be converted to paths)"),
    (
        svg("bomb.svg"),
        "bomb.svg: SVG declares XML entities (possible XML bomb); refused for safety",
    ),
    (svg("xxe.svg"), "xxe.svg: SVG declares an external entity (XXE); refused for safety"),
    (svg("use_bomb.svg"), "use_bomb.svg: the drawing is too detailed to read in seconds"),
    (svg("nan.svg"), "nan.svg: NaN or infinite coordinates in <path> d"),
    (svg("binary.svg"), "binary.svg: not an SVG file (binary data)"),
    (mesh("points_only.ply"), "points_only.ply: the mesh has no faces"),
    (mesh("nan.obj"), "nan.obj: the mesh has NaN or infinite vertex coordinates"),
    (mesh("open_bowl.stl", fill="volume"), "open_bowl.stl: the mesh is not watertight"),
    (formation("blob", {}), "unknown shape kind 'blob'"),
    (formation("circle", {}), "circle needs parameter 'radius'"),
    (formation("circle", {"radius": 3, "width": 2}), "unknown parameter 'width' for circle"),
    (formation("circle", {"radius": "big"}), "radius must be a number, got 'big'"),
    (formation("circle", {"radius": -1}), "radius must be > 0 m, got -1"),
    (formation("circle", {"radius": True}), "radius must be a number, got True"),
    (formation("circle", {"radius": float("nan")}), "radius must be finite"),
    (formation("line", {"length": 5}, fill="volume"), "fill 'volume' is not available for line"),
    (formation("sphere", {"radius": 5}, mode="fill"), "mode 'fill' is not available for sphere"),
    (formation("text", {"text": "  "}), "text must be a non-empty string"),
    (formation("svg", {"path": (DATA / "star.svg").resolve()}), "a svg shape needs 'size' (m)"),
]


@pytest.mark.parametrize("f,message", BAD, ids=[m[:40] for _, m in BAD])
def test_bad_input_is_a_one_line_input_error(f, message):
    with pytest.raises(InputError) as info:
        sample(f, 50)
    text = str(info.value)
    assert message in text
    assert "\n" not in text
    assert text.startswith("show.yaml:")  # located in the show file


def test_huge_svg_is_refused_without_reading(tmp_path):
    big = tmp_path / "huge.svg"
    with big.open("wb") as fh:
        fh.truncate(2 * 1024**3)  # a sparse 2 GiB file
    with pytest.raises(InputError, match="huge.svg: SVG file is 2048 MiB, over the 16 MiB limit"):
        sample(formation("svg", {"path": big}, size=10.0), 10)


def test_huge_mesh_is_refused_without_reading(tmp_path):
    big = tmp_path / "huge.stl"
    with big.open("wb") as fh:
        fh.truncate(2 * 1024**3)
    with pytest.raises(InputError, match="huge.stl: mesh file is 2048 MiB, over the 256 MiB limit"):
        sample(formation("mesh", {"path": big}, size=10.0), 10)


def test_registry_lists_the_documented_kinds():
    assert {"circle", "sphere", "grid", "line", "box", "text", "svg", "mesh"} <= set(KINDS)


def test_text_shorthand_and_font_errors():
    t = sample(formation("text", {"value": "HI"}), 120)  # `text: "HI"` in the show
    check_targets(t, 120)
    with pytest.raises(InputError, match="font 'Nope Sans' not found"):
        sample(formation("text", {"text": "HI", "font": "Nope Sans"}), 50)
    with pytest.raises(InputError, match="text needs the string to show"):
        sample(formation("text", {}), 50)


def test_svg_with_too_many_segments_is_refused(monkeypatch):
    from showc.shapes import svg_guard

    monkeypatch.setattr(svg_guard, "MAX_SEGMENTS", 50)
    with pytest.raises(InputError, match="text_paths.svg: over 50 path segments"):
        sample(svg("text_paths.svg"), 50)


def test_fill_mode_refuses_huge_regions(monkeypatch):
    from showc.shapes import drawing

    monkeypatch.setattr(drawing, "MAX_FILL_VERTICES", 100)
    with pytest.raises(InputError, match="over 100 vertices; simplify it or use mode: outline"):
        sample(svg("text_paths.svg", mode="fill"), 50)


def test_crossing_scribbles_stay_bounded(tmp_path):
    # long self-crossing curves: noding them all would explode; it must stay quick
    rng = np.random.default_rng(0)
    paths = []
    for _ in range(40):
        p = rng.uniform(0, 1000, (31, 2))
        d = "M " + " C ".join(
            " ".join(f"{x:.1f} {y:.1f}" for x, y in p[i : i + 3]) for i in range(1, 31, 3)
        )
        paths.append(f'<path fill="none" stroke="#fff" d="{d}"/>')
    f = tmp_path / "scribble.svg"
    f.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1000 1000">'
        + "".join(paths)
        + "</svg>"
    )
    check_targets(sample(formation("svg", {"path": f}, size=100.0), 500), 500)


@settings(max_examples=30, deadline=None)
@given(
    k=st.integers(min_value=3, max_value=12),
    n=st.integers(min_value=1, max_value=250),
    seed=st.integers(min_value=0, max_value=10_000),
    mode=st.sampled_from(["outline", "fill"]),
)
def test_random_polygon_drawings_give_n_points_on_the_shape(k, n, seed, mode):
    import shapely

    from showc.shapes import drawing

    rng = np.random.default_rng(seed)
    ang = 2 * np.pi * (np.arange(k) + rng.uniform(0.1, 0.9, k)) / k
    r = rng.uniform(0.3, 1.0, k)
    poly = np.column_stack([r * np.cos(ang), r * np.sin(ang)]) * 50.0
    item = drawing.Item(((poly, True),), (255, 0, 0, 255), None)
    sampler = drawing.sample_outline if mode == "outline" else drawing.sample_fill
    pts, colors = sampler([item], n)
    assert pts.shape == (n, 2) and np.isfinite(pts).all()
    assert (colors == [255, 0, 0, 255]).all()
    shape = shapely.Polygon(poly)
    target = shape.exterior if mode == "outline" else shape
    assert shapely.distance(target, shapely.points(pts)).max() <= 1e-6 * 50.0
    if n >= 2:
        assert pdist(pts).min() > 0.0  # never two drones on one spot


def test_mesh_texture_colors():
    t = sample(mesh("textured.glb", center=(0, 0, 0)), 200)
    left, right = t.points[:, 0] < -2.0, t.points[:, 0] > 2.0
    assert left.sum() > 20 and right.sum() > 20
    assert (t.colors[left, 0] > 200).all() and (t.colors[left, 2] < 60).all()
    assert (t.colors[right, 2] > 200).all() and (t.colors[right, 0] < 60).all()


def test_svg_skips_masks_markers_clip_paths_and_unused_symbols():
    from showc.shapes import svg as svg_mod

    items = svg_mod.load_items(DATA / "unrendered.svg")
    assert [it.fill for it in items] == [(255, 255, 255, 255), (0, 0, 255, 255)]
    # the symbol is drawn where it is used (x=70, y=70 in SVG units, y flipped)
    assert np.allclose(items[1].subpaths[0][0].mean(axis=0), [75.0, -75.0], atol=1.5)


def test_fill_with_fewer_drones_than_outline_rings():
    """Regression (found by hypothesis): 'HI' has two outline rings, and filling it with two
    drones grew the lattice spacing without bound (non-finite buffer distance)."""
    import shapely

    from showc.model.spacing import min_spacing
    from showc.shapes import drawing, planar, text

    items = text.text_items("HI", "DejaVu Sans")
    region = shapely.union_all([drawing.item_region(it) for it in items if it.fill is not None])
    for n in (1, 2, 3):
        pts = planar.fill_region(region, n)
        assert pts.shape == (n, 2)
        assert shapely.contains_xy(region.buffer(1e-6), pts[:, 0], pts[:, 1]).all()
    assert min_spacing(planar.fill_region(region, 2)) > 3.0  # one drone per letter


# ----------------------------------------------------------------------------- 3MF and DAE


@pytest.mark.parametrize("name", ["octa.3mf", "octa.dae"])
def test_3mf_and_dae_meshes_load(name):
    """octa.3mf / octa.dae (hand-written by make_assets.py, not by trimesh): the regular
    octahedron |x| + |y| + |z| = 1. Loading needs trimesh's extras (lxml + networkx for
    3MF, pycollada for DAE), which a fresh install now has."""
    from showc.shapes.mesh import load_mesh

    m = load_mesh(DATA / name)
    assert len(m.faces) == 8 and m.is_watertight
    assert abs(m.volume) == pytest.approx(4.0 / 3.0)  # analytic: 8 corner simplices of 1/6
    surface = sample(mesh(name, size=30.0, center=(0.0, 0.0, 0.0), plane="xy"), 120)
    check_targets(surface, 120)
    scale = 30.0 / 2.0  # largest extent 2 (from -1 to 1) placed at 30 m
    assert np.abs(np.abs(surface.points).sum(axis=1) / scale - 1.0).max() < 1e-6  # on the surface
    volume = sample(mesh(name, size=30.0, center=(0.0, 0.0, 0.0), plane="xy", fill="volume"), 120)
    check_targets(volume, 120)
    assert (np.abs(volume.points).sum(axis=1) / scale <= 1.0 + 1e-9).all()  # inside
