"""Hostile show files and assets (issue 12): every cost bounded before the work starts, every
failure one clear ``FILE:LINE:COL`` line (exit 2), never a traceback, never raw control
characters. Each test builds the hostile input, and where a cost is involved asserts the
refusal comes within a time and a traced-memory budget the old code exceeded many times
over (measured figures in the comments: before -> after)."""

from __future__ import annotations

import json
import os
import struct
import textwrap
import time
import tracemalloc
import zipfile
from pathlib import Path

import numpy as np
import pytest
import trimesh

from showc.cli import main
from showc.parse import MAX_DRONES, MAX_SEED, load_show, parse_color, parse_show
from showc.shapes import drawing, mesh_guard, sample_formation
from showc.shapes import svg as svg_mod
from showc.show import Formation, InputError, Limits, Location, ShapeSpec
from showc.simulate import STEP_COST_DRONES, SimSettings, _check_size

SHOW = textwrap.dedent(
    """\
    show: t
    drones: 9
    seed: 0
    formations:
      - name: f
        at: 30
        shape: {circle: {radius: 10}}
        center: [0, 0, 30]
    land: 60
    """
)


def show_with(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "show.yaml"
    p.write_text(text)
    return p


def asset_show(tmp_path: Path, shape: str, extra: str = "") -> Path:
    text = SHOW.replace("{circle: {radius: 10}}", shape).replace(
        "    center:", f"    size: 20\n{extra}    center:"
    )
    return show_with(tmp_path, text)


def error(path: Path) -> str:
    with pytest.raises(InputError) as info:
        load_show(path)
    msg = str(info.value)
    assert "\n" not in msg and all(c.isprintable() for c in msg), repr(msg)
    return msg


def sample(spec: ShapeSpec, n: int = 50, size: float | None = 20.0):
    f = Formation("f", 10.0, 0.0, spec, (0.0, 0.0, 50.0), size=size, where=Location("s.yaml", 2, 3))
    return sample_formation(f, n, limits=Limits(), rng=np.random.default_rng(0))


def asset(path: Path, kind: str, **kw) -> ShapeSpec:
    return ShapeSpec(kind, {"path": path.resolve()}, where=Location("s.yaml", 3, 5), keys={}, **kw)


class Budget:
    """Wall time and traced peak memory (numpy allocations included) of a block. Tracing
    slows pure-Python parsing many times over: ``memory=False`` measures time only."""

    def __init__(self, memory: bool = True) -> None:
        self.memory = memory
        self.peak_mb = 0.0

    def __enter__(self) -> Budget:
        if self.memory:
            tracemalloc.start()
        self.t0 = time.perf_counter()
        return self

    def __exit__(self, *exc) -> None:
        self.seconds = time.perf_counter() - self.t0
        if self.memory:
            self.peak_mb = tracemalloc.get_traced_memory()[1] / 2**20
            tracemalloc.stop()


# =========================================================================== numbers


def test_seed_of_250k_hex_digits_is_refused_at_its_place_in_a_second(tmp_path):
    # before: > 60 s for 900k digits (numpy's SeedSequence on a huge integer is quadratic);
    # the file cap (256 KiB) now refuses that one by size, this one by its length
    p = show_with(tmp_path, SHOW.replace("seed: 0", "seed: 0x" + "f" * 250_000))
    with Budget(memory=False) as b:
        msg = error(p)
    assert msg.endswith(
        "show.yaml:3:7: a number written with 250,002 characters (at most 100); quote it if it is text"
    )
    assert b.seconds < 10


@pytest.mark.parametrize("key", ["drones", "seed", "land"])
def test_thousands_of_digits_never_reach_int_conversion(tmp_path, key):
    # before: ValueError "Exceeds the limit (4300 digits) for integer string conversion"
    line = {"drones": "drones: 9", "seed": "seed: 0", "land": "land: 60"}[key]
    for digits in ("0x" + "f" * 5000, "9" * 5000):
        msg = error(show_with(tmp_path, SHOW.replace(line, f"{key}: {digits}")))
        assert f"a number written with {len(digits):,} characters" in msg


def test_seed_and_drones_are_bounded_at_parse(tmp_path):
    assert (
        load_show(show_with(tmp_path, SHOW.replace("seed: 0", f"seed: {MAX_SEED}"))).seed
        == 2**64 - 1
    )
    msg = error(show_with(tmp_path, SHOW.replace("seed: 0", f"seed: {MAX_SEED + 1}")))
    assert "seed: should be less than or equal to 18446744073709551615" in msg
    msg = error(show_with(tmp_path, SHOW.replace("drones: 9", f"drones: {MAX_DRONES + 1}")))
    assert "drones: should be less than or equal to 50000" in msg


def test_an_empty_value_is_positioned_not_a_traceback(tmp_path):
    # found by fuzzing: `seed:` with no value crashed the position lookup (TypeError)
    assert "show.yaml:3:1: seed: should be a valid integer, got None" in error(
        show_with(tmp_path, SHOW.replace("seed: 0", "seed:"))
    )


# =========================================================================== simulation budget


def test_a_show_of_hours_is_refused_before_shapes_with_what_to_change(tmp_path):
    # before: accepted at the step cap (1e8 steps), ran for hours (1.9 GB after 60 s)
    p = show_with(tmp_path, SHOW.replace("land: 60", "land: 100000\ntimestep: 0.001"))
    with Budget() as b:
        msg = error(p)
    assert (
        "show.yaml:9:7: land: land = 100000 s at timestep 0.001 s is 101,000,002 control steps"
        in msg
    )
    assert msg.endswith("raise timestep to at least 0.1 s, or shorten the show (land)")
    assert b.seconds < 5 and b.peak_mb < 100


def test_the_budget_is_steps_times_drones_plus_the_fixed_step_cost():
    s = SimSettings()
    # independent arithmetic: 1,000 drones at 0.05 s and 10 Hz; steps = land/dt + frames
    n, dt = 1000, 0.05
    land_max = s.max_work / (n + STEP_COST_DRONES) / (1 / dt + 10)  # seconds at the budget
    _check_size(land_max * 0.99, int(land_max * 0.99 * 10) + 1, n, dt, s)  # under: accepted
    with pytest.raises(InputError, match="control steps for 1,000 drones, over the budget"):
        _check_size(land_max * 1.01, int(land_max * 1.01 * 10) + 1, n, dt, s)
    # a 20,000-drone, 10-minute show at the defaults (README's pipeline benchmark) fits
    _check_size(600.0, 6001, 20_000, 0.05, s)


def test_frames_times_drones_memory_is_bounded(tmp_path):
    # 50,000 drones x 2.8 h at 100 Hz would be 224 GiB of positions
    text = SHOW.replace("drones: 9", "drones: 50000").replace("land: 60", "land: 10000")
    msg = error(show_with(tmp_path, text + "export_rate: 100\ntimestep: 0.5\n"))
    assert "land:" in msg and ("budget" in msg or "GiB of positions" in msg)


def test_formations_times_drones_is_bounded(tmp_path):
    forms = "".join(
        f"  - {{name: f{i}, at: {10 + i}, shape: {{circle: {{radius: 10}}}}}}\n" for i in range(50)
    )
    text = SHOW.replace("drones: 9", "drones: 50000").split("formations:")[0]
    msg = error(show_with(tmp_path, text + "formations:\n" + forms + "land: 200\n"))
    assert "formations: 50 formations x 50,000 drones is over the 2,000,000" in msg


# =========================================================================== show-file messages


@pytest.mark.parametrize(
    ("old", "new", "expect"),
    [
        (  # the key exists elsewhere: say where, never suggest the key itself
            "    at: 30",
            "    at: 30\n    seed: 3",
            "formations[0].seed: unknown key 'seed' in formations[0] ('seed' belongs at "
            "the top level of the show); valid keys here: name, at, hold, shape, center, size, "
            "rotate, color, drones, parts, transition, motion",
        ),
        (  # not close to anything: no suggestion, the valid keys
            "seed: 0",
            "seed: 0\nspin: 90",
            "spin: unknown key 'spin' in the show; valid keys here: show, drones, seed, "
            "timestep, export_rate, home, limits, controller, formations, land",
        ),
        ("seed: 0", "seed: 0\nlamps: off", "unknown key 'lamps' in the show; valid keys"),
        (
            "    at: 30",
            "    at: 30\n    hodl: 2",
            "unknown key 'hodl' in formations[0] (did you mean 'hold'?)",
        ),
        ("    at: 30", "    at: 30\n    colour: '#fff'", "(did you mean 'color'?)"),
        ("    at: 30", "    at: 30\n    centre: [0, 0, 9]", "(did you mean 'center'?)"),
        (
            "land: 60",
            "land: 60\nhome: {spcing: 2}",
            "home.spcing: unknown key 'spcing' in home (did you mean 'spacing'?)",
        ),
        (  # a mistyped side key beside a shape kind is named, not called a second kind
            "{circle: {radius: 10}}",
            "{circle: {radius: 10}, plnae: xy}",
            "formations[0].shape.plnae: unknown key 'plnae' in formations[0].shape (did you "
            "mean 'plane'?); valid keys here: fill, mode, plane, one shape kind",
        ),
    ],
)
def test_unknown_keys_list_the_valid_keys_and_suggest_only_close_different_ones(
    tmp_path, old, new, expect
):
    assert old in SHOW
    msg = error(show_with(tmp_path, SHOW.replace(old, new)))
    assert expect in msg
    if "did you mean" not in expect:  # spin -> 'spacing', lights -> 'limits', drones -> itself
        assert "did you mean" not in msg


@pytest.mark.parametrize(
    "value",
    [
        "['#f00', '#00f']",
        "'#ggg'",
        "red",
        "[255, 0]",
        "[256, 0, 0]",
        "[true, 0, 0]",
        "[1.5, 0, 0]",
        "7",
    ],
)
def test_a_wrong_colour_gets_one_message_listing_the_forms(tmp_path, value):
    text = SHOW.replace("    center:", f"    color: {value}\n    center:")
    msg = error(show_with(tmp_path, text))
    assert (
        "show.yaml:8:12: formations[0].color: colour should be '#rgb', '#rrggbb' or [r, g, b] with whole numbers 0-255, got "
        in msg
    )
    assert msg.count("should") == 1


def test_colour_forms_that_work():
    assert parse_color([255, 0, 0]) == (255, 0, 0)
    assert parse_color("#f00") == parse_color("#ff0000") == (255, 0, 0)


@pytest.mark.parametrize(
    ("shape", "key"),
    [
        ("{circle: {radius: 10}}", "radius"),
        ("{sphere: {radius: 10}}", "radius"),
        ("{line: {length: 10}}", "length"),
        ("{grid: {width: 10, height: 5}}", "width"),
        ("{box: {width: 1, height: 2, depth: 3}}", "width"),
    ],
)
def test_size_beside_a_primitives_own_dimensions_is_an_error_naming_both(tmp_path, shape, key):
    text = SHOW.replace("{circle: {radius: 10}}", shape).replace(
        "    center:", "    size: 30\n    center:"
    )
    msg = error(show_with(tmp_path, text))
    kind = shape[1:].split(":")[0]
    assert f"show.yaml:8:11: formations[0].size: size and {kind} {key} (line 7) both set" in msg


def test_size_with_text_is_the_documented_font_size(tmp_path):
    show = load_show(asset_show(tmp_path, '{text: "HI"}'))
    assert show.formations[0].size == 20


# =========================================================================== control characters


def test_control_characters_in_an_unknown_key_are_escaped(tmp_path):
    msg = error(show_with(tmp_path, SHOW.replace("seed: 0", 'seed: 0\n"sp\\x1b[2Jin": 3')))
    assert "\x1b" not in msg
    assert "show.yaml:4:1: sp\\x1b[2Jin: unknown key 'sp\\x1b[2Jin' in the show" in msg


@pytest.mark.parametrize(
    ("path", "expect"),
    [
        ('"a\\0b.glb"', "asset path 'a\\x00b.glb' contains control characters"),
        ('"a\\x1b[31mred.svg"', "asset path 'a\\x1b[31mred.svg' contains control characters"),
        (
            '"a\\udc80.svg"',
            "show.yaml:7:18: text with a lone surrogate \\udc80 is not valid Unicode",
        ),
    ],
)
def test_asset_paths_with_nul_control_or_surrogates(tmp_path, path, expect):
    # before: ValueError "embedded null byte" (traceback); raw ESC in "looked for ..."
    msg = error(asset_show(tmp_path, f"{{svg: {path}}}"))
    assert expect in msg


def test_library_callers_get_the_same_escaping():
    err = InputError(Location("s.yaml", 1, 2, "k\x07"), "bad \udc80 and \x1b")
    assert str(err) == "s.yaml:1:2: k\\x07: bad \\udc80 and \\x1b"


# =========================================================================== text shapes


def text_spec(value: str, mode: str = "outline") -> ShapeSpec:
    return ShapeSpec(
        "text",
        {"text": value},
        mode=mode,
        where=Location("s.yaml", 3, 5),
        keys={"text": Location("s.yaml", 3, 12, "text")},
    )


@pytest.mark.parametrize(
    "value",
    ["$\\sqrt{\\sqrt{\\sqrt{\\sqrt{\\sqrt{\\sqrt{x}}}}}}$", "$\\frac{1}$", "$$", "$5 and $6"],
)
def test_dollars_are_text_not_mathtext(value):
    # before: RecursionError / ParseSyntaxException from matplotlib's mathtext parser
    t = sample(text_spec(value), 60)
    assert t.points.shape == (60, 3) and np.isfinite(t.points).all()
    from showc.shapes.text import text_items

    # drawn literally: the outline of "$" alone is part of the drawing
    def rings(text: str) -> int:
        items = text_items(text, "DejaVu Sans")
        return len(items[0].subpaths) if items else 0

    assert rings(value) > rings(value.replace("$", ""))


def test_text_with_unprintable_characters_and_long_text_are_refused():
    with pytest.raises(
        InputError, match=r"s.yaml:3:12: text: the text contains the unprintable character \\ud800"
    ):
        sample(text_spec("\ud800"))
    with (
        Budget() as b,
        pytest.raises(InputError, match="the text has 3,000 characters, over the 500"),
    ):
        sample(text_spec("W" * 3000, mode="fill"))
    assert b.seconds < 2
    with pytest.raises(InputError, match="outlines have 50,500 vertices, over the 50,000"):
        sample(text_spec("@" * 500, mode="fill"))


def test_drawing_errors_on_the_text_path_are_input_errors(monkeypatch):
    # before: DrawingError escaped sample_text (only svg caught it)
    monkeypatch.setattr(drawing, "MAX_FILL_VERTICES", 10)
    with pytest.raises(InputError, match="s.yaml:3:12: text: a filled shape has over 10 vertices"):
        sample(text_spec("HI", mode="fill"))


# =========================================================================== SVG


def svg_file(tmp_path: Path, body: str, attrs: str = "") -> Path:
    p = tmp_path / "d.svg"
    p.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" {attrs}>{body}</svg>')
    return p


def test_a_path_of_two_million_segments_is_refused_before_parsing(tmp_path):
    # before: 48.9 s and 1,220 MB (svgelements parsed it all, then the cap was checked)
    p = svg_file(tmp_path, '<path d="M0,0' + " l1.5,0 l0,1.5" * 1_000_000 + '" stroke="red"/>')
    assert p.stat().st_size > 13_000_000
    with Budget() as b, pytest.raises(InputError, match="d.svg: over 100,000 path segments"):
        sample(asset(p, "svg"))
    assert b.seconds < 15 and b.peak_mb < 400


def test_use_copies_count_toward_the_segments(tmp_path):
    d = "M0,0" + " l1,0" * 2000
    body = f'<defs><path id="p" d="{d}" stroke="red"/></defs>' + '<use href="#p"/>' * 60
    with pytest.raises(InputError, match="over 100,000 path segments \\(<use> copies included\\)"):
        sample(asset(svg_file(tmp_path, body), "svg"))


def test_implicit_repeats_are_counted_like_svgelements_counts_them():
    import svgelements as se

    for d in ["M0,0 L1,1 2,2 3,3", "M0 0h1v1h-1z", "M0,0 C1,1 2,2 3,3 4,4 5,5 6,6", "m1 1 2 2 3 3"]:
        truth = sum(1 for seg in se.Path(d) if not isinstance(seg, se.Move))
        moves = sum(1 for seg in se.Path(d) if isinstance(seg, se.Move))
        assert svg_mod.path_cost(d)[0] == truth + moves, d


@pytest.mark.parametrize(
    ("body", "attrs", "mode", "expect"),
    [
        (
            '<g transform="scale(1e200)"><rect width="10" height="10" fill="red"/></g>',
            "",
            "outline",
            "coordinates reach 1e+201 drawing units",
        ),
        (
            '<g transform="scale(1e200)"><rect width="10" height="10" fill="red"/></g>',
            "",
            "fill",
            "coordinates reach 1e+201 drawing units",
        ),
        (
            '<rect width="10" height="10" fill="red"/>',
            'width="1e300in" height="1in" viewBox="0 0 10 10"',
            "outline",
            "coordinates reach 4.8e+301",
        ),
        (
            '<path d="M0,0 L10,10" stroke="red" stroke-width="1e999" fill="none"/>',
            "",
            "fill",
            "stroke width inf in <path> is not a finite width",
        ),
        (
            '<path d="M0,0 L10,10" style="stroke:red;stroke-width:1e999" fill="none"/>',
            "",
            "outline",
            "stroke width inf",
        ),
    ],
)
def test_non_finite_svg_geometry_is_a_clear_error(tmp_path, body, attrs, mode, expect):
    # before: ValueError "cannot convert float NaN to integer", "buffer distance must be
    # finite", a RuntimeWarning and an int64 overflow: tracebacks
    with pytest.raises(InputError, match=expect.replace("(", "\\(").replace("+", "\\+")):
        sample(asset(svg_file(tmp_path, body, attrs), "svg", mode=mode))


def test_elements_that_are_not_drawn_are_named_in_warnings(tmp_path):
    body = (
        '<rect width="10" height="10" fill="red"/><text x="1" y="1">Hi</text><text>there</text>'
        '<image href="x.png" width="5" height="5"/>'
        '<clipPath id="c"><rect width="3" height="3"/></clipPath><g clip-path="url(#c)"/>'
    )
    t = sample(asset(svg_file(tmp_path, body), "svg"))
    assert t.warnings == (
        "d.svg: 2 <text> elements: text is not drawn (convert it to paths)",
        "d.svg: 1 <image> element: images are not drawn",
        "d.svg: 1 <clipPath> element: clip paths are not applied (clipped shapes are drawn whole)",
    )
    plain = sample(asset(svg_file(tmp_path, '<rect width="10" height="10" fill="red"/>'), "svg"))
    assert plain.warnings == ()


def test_a_wide_stroke_in_fill_mode_is_placed_within_size(tmp_path):
    body = '<path d="M0,0 L10,0" stroke="red" stroke-width="1e6" fill="none"/>'
    t = sample(asset(svg_file(tmp_path, body), "svg", mode="fill"), size=30.0)
    assert np.ptp(t.points, axis=0).max() <= 30.0 + 1e-6


# =========================================================================== meshes


def instanced_glb(path: Path, subdivisions: int, copies: int, share_mesh: bool) -> Path:
    """One icosphere drawn ``copies`` times: as many nodes of one mesh (share_mesh) or as
    many meshes sharing one accessor (what trimesh's exporter writes)."""
    ball = trimesh.creation.icosphere(subdivisions=subdivisions)
    scene = trimesh.Scene()
    for i in range(copies):
        m = np.eye(4)
        m[0, 3] = 3.0 * i
        scene.add_geometry(ball, geom_name="ball", node_name=f"n{i}", transform=m)
    data = scene.export(file_type="glb")
    if share_mesh:
        (n,) = struct.unpack("<I", data[12:16])
        doc = json.loads(data[20 : 20 + n])
        doc["meshes"] = doc["meshes"][:1]
        for node in doc["nodes"]:
            node["mesh"] = 0
        js = json.dumps(doc).encode()
        js += b" " * (-len(js) % 4)
        rest = data[20 + n :]
        data = b"glTF" + struct.pack("<II", 2, 20 + len(js) + len(rest))
        data += struct.pack("<I4s", len(js), b"JSON") + js + rest
    path.write_bytes(data)
    return path


@pytest.mark.parametrize("share_mesh", [False, True])
def test_a_glb_instancing_one_mesh_800_times_is_refused_before_building(tmp_path, share_mesh):
    # before: 12 s and 2,889 MB (16,384,000 faces concatenated before the face limit)
    p = instanced_glb(tmp_path / "inst.glb", 5, 800, share_mesh)
    assert p.stat().st_size < 600_000
    with (
        Budget() as b,
        pytest.raises(InputError, match=r"inst.glb: over 5,000,000 faces counting every instance"),
    ):
        sample(asset(p, "mesh"))
    assert b.seconds < 10 and b.peak_mb < 100


def test_instances_are_counted_from_the_scene_graph_not_guessed(tmp_path, monkeypatch):
    monkeypatch.setattr(mesh_guard, "MAX_FACES", 80 * 50)  # an icosphere(1) has 80 faces
    sample(asset(instanced_glb(tmp_path / "ok.glb", 1, 50, True), "mesh"))  # exactly at the limit
    with pytest.raises(InputError, match="over 4,000 faces"):
        sample(asset(instanced_glb(tmp_path / "over.glb", 1, 51, True), "mesh"))


def dae_binary_tree(path: Path, levels: int) -> Path:
    """A COLLADA box whose scene instances a node that instances the previous one twice,
    ``levels`` deep: 2**levels boxes from a few kB."""
    box = trimesh.exchange.dae.export_collada(trimesh.creation.box()).decode()
    nodes = ['<node id="n0"><instance_geometry url="#geometry0"/></node>']
    nodes += [
        f'<node id="n{k}"><node><instance_node url="#n{k - 1}"/></node>'
        f'<node><instance_node url="#n{k - 1}"/></node></node>'
        for k in range(1, levels)
    ]
    head, scene = box.split("<library_visual_scenes>")
    scene = (
        '<library_visual_scenes><visual_scene id="s"><node id="root">'
        f'<instance_node url="#n{levels - 1}"/></node></visual_scene></library_visual_scenes>'
        '<scene><instance_visual_scene url="#s"/></scene></COLLADA>'
    )
    path.write_text(head + "<library_nodes>" + "".join(nodes) + "</library_nodes>" + scene)
    return path


def test_a_collada_instancing_tree_is_refused_in_a_second(tmp_path):
    # before: did not finish in 30 s (pycollada expands 2**25 node instances)
    p = dae_binary_tree(tmp_path / "tree.dae", 25)
    with Budget() as b, pytest.raises(InputError, match="tree.dae: over 100,000 scene nodes"):
        sample(asset(p, "mesh"))
    assert b.seconds < 5


def test_a_3mf_zip_bomb_and_xml_entities_are_refused(tmp_path):
    bomb = tmp_path / "bomb.3mf"
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("3D/3dmodel.model", "<model/>")
        zf.writestr("3D/pad.bin", b"\0" * (300 << 20))
    assert bomb.stat().st_size < 1_000_000
    with pytest.raises(InputError, match="bomb.3mf: the 3MF archive unzips to 300 MiB"):
        sample(asset(bomb, "mesh"))
    ent = tmp_path / "ent.dae"
    ent.write_text('<?xml version="1.0"?><!DOCTYPE c [<!ENTITY a "aaaa">]><COLLADA>&a;</COLLADA>')
    with pytest.raises(InputError, match="ent.dae: the file declares XML entities"):
        sample(asset(ent, "mesh"))


def test_a_gltf_buffer_that_is_a_fifo_is_refused_not_waited_on(tmp_path):
    os.mkfifo(tmp_path / "buf.bin")
    doc = {
        "asset": {"version": "2.0"},
        "buffers": [{"uri": "buf.bin", "byteLength": 42}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
    }
    (tmp_path / "m.gltf").write_text(json.dumps(doc))
    with Budget() as b, pytest.raises(InputError, match="'buf.bin' is not a regular file"):
        sample(asset(tmp_path / "m.gltf", "mesh"))
    assert b.seconds < 5


def test_a_huge_texture_is_refused_before_decoding(tmp_path):
    # before: a 451 kB GLB with a 12,000 x 12,000 texture took 3,408 MB
    from PIL import Image

    m = trimesh.creation.box()
    uv = np.random.default_rng(0).random((len(m.vertices), 2))
    m.visual = trimesh.visual.TextureVisuals(uv=uv, image=Image.new("RGB", (5000, 4000)))
    p = tmp_path / "tex.glb"
    p.write_bytes(m.export(file_type="glb"))
    with Budget() as b, pytest.raises(InputError, match="tex.glb: textures of 20.0 megapixels"):
        sample(asset(p, "mesh"))
    assert b.peak_mb < 100


# =========================================================================== the CLI line


def test_the_cli_prints_one_line_and_exits_2(tmp_path, capsys):
    p = show_with(tmp_path, SHOW.replace("land: 60", "land: 100000\ntimestep: 0.001"))
    assert main(["check", "-q", str(p)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith(f"{p}:9:7: land: ")


def test_parse_fuzz_gives_only_input_errors(tmp_path):
    """Scalar mutations of a bundled show: parse_show either accepts or raises InputError
    with one printable line (a seeded sweep; a fuzz campaign found the empty-value crash)."""
    base = (Path(__file__).resolve().parents[1] / "shows" / "hello.yaml").read_text()
    atoms = [
        "1e999",
        ".nan",
        "[]",
        "{}",
        "~",
        "",
        '"\\x1b"',
        '"\\ud800"',
        "9" * 120,
        "0x" + "f" * 40,
        "!!binary aGk=",
        "!!python/object:os.system",
        "&a 1",
        "[[[[1]]]]",
        "2001-12-14",
        "- 3",
    ]
    rng = np.random.default_rng(12)
    lines = base.splitlines()
    keyed = [i for i, ln in enumerate(lines) if ":" in ln and not ln.lstrip().startswith("#")]
    for _ in range(300):
        ls = list(lines)
        for i in rng.choice(keyed, size=2, replace=False):
            ls[i] = ls[i].partition(":")[0] + ": " + atoms[rng.integers(len(atoms))]
        try:
            parse_show("\n".join(ls) + "\n", file="f.yaml", base_dir=tmp_path)
        except InputError as e:
            assert "\n" not in str(e) and str(e).isprintable(), repr(str(e))


def test_deep_nesting_is_refused_by_the_event_scan_before_composing():
    """1,500 nested '[' (3 kB) took ~20 s in ruamel's recursive composer before its
    RecursionError; the iterative event scan now stops at MAX_DEPTH, naming the place."""
    from showc.parse import parse_show

    text = "show: deep\njunk: " + "[" * 1500 + "]" * 1500 + "\n"
    t0 = time.process_time()
    with pytest.raises(InputError, match=r"nested more than 32 levels deep") as e:
        parse_show(text, file="deep.yaml")
    assert time.process_time() - t0 < 2.0
    assert str(e.value).startswith("deep.yaml:2:")
    ok = (
        "show: ok\ndrones: 4\nformations:\n  - name: ring\n    at: 20\n    hold: 0\n"
        "    shape: {circle: {radius: 10}}\n    center: [0, 0, 20]\nland: 40\n"
        "limits:\n  geofence:\n    polygon: [[-90, -90], [90, -90], [90, 90], [-90, 90]]\n"
    )
    assert parse_show(ok, file="ok.yaml").limits.geofence.polygon  # 4 levels are fine


def test_too_many_yaml_values_are_refused_by_the_event_scan():
    """A 750 kB flow list took 25 s (ruamel round-trip, twice) to report 'unknown key'; the
    scan now stops at MAX_YAML_VALUES events, at the place where the budget ran out, and a
    long comment is skipped by the scan's safe parser (the round-trip one took 14 s on 1 MB)."""
    from showc.parse import parse_show
    from showc.parse.yaml import MAX_YAML_VALUES

    text = "show: big\njunk: [" + ", ".join(["1"] * (MAX_YAML_VALUES + 5)) + "]\n"
    with pytest.raises(InputError, match=r"more than 20,000 YAML values") as e:
        parse_show(text, file="big.yaml")
    line, col = str(e.value).split(":")[1:3]
    assert line == "2" and int(col) > 6 * 3 * 1000  # inside the list, not at its start
    polygon = ", ".join(f"[{x}, {y}]" for x, y in [(-90, -90), (90, -90), (90, 90)] * 300)
    ok = (
        "show: ok\ndrones: 4\nformations:\n  - name: ring\n    at: 20\n    hold: 0\n"
        "    shape: {circle: {radius: 10}}\n    center: [0, 0, 20]\nland: 40\n"
        f"# {'a long comment ' * 10_000}\nlimits:\n  geofence:\n    polygon: [{polygon}]\n"
    )
    assert len(parse_show(ok, file="ok.yaml").limits.geofence.polygon) == 900


def test_show_files_over_256_kib_are_refused_before_reading(tmp_path):
    from showc.parse import MAX_SHOW_BYTES, load_show

    big = tmp_path / "big.yaml"
    big.write_bytes(b"show: x\n" + b"#" * MAX_SHOW_BYTES)
    with pytest.raises(InputError, match=r"a show file must be under 262144"):
        load_show(big)
