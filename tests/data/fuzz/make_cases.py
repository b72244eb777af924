"""Write the fuzz reproducers in this folder: one sub-folder per case.

Each case holds ``in/`` (the files, exactly as the campaign wrote them, minimised by hand)
and ``case.json``: the ``argv`` after ``showc``, the ``family`` (show, svg, mesh, mcap), the
outputs the command may leave (``allowed``), an optional ``timeout`` in seconds, and
``known``: why it fails today and who fixes it. tests/test_fuzz.py runs every case under
the campaign's limits; a case with ``known`` is ``xfail(strict=True)`` and, while it still
fails, the campaign tolerates failures with its signature or a ``tolerate`` pattern.

    python tests/data/fuzz/make_cases.py      # rewrite every case folder (from the repo root)

When a fix lands, the case XPASSes: delete its ``known`` (it then guards the fix).
"""

from __future__ import annotations

import copy
import json
import shutil
import struct
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
sys.path.insert(0, str(ROOT))

ISSUE = "ISSUE12 (known, being fixed): "
NEW = "found by fuzzing (new): "

COMPILE = ["compile", "show.yaml", "-o", "out.mcap", "-q"]
CHECK = ["check", "show.yaml", "-q"]
YAML_PARSE = r"^show\|[^|]+\|(slow|timeout)\|(parse\.py:_\w+|scanner\.py:\w+|parser\.py:\w+|composer\.py:\w+|reader\.py:\w+)$"


def show_cases() -> list[dict]:
    def show(body: str) -> dict[str, bytes]:
        return {"show.yaml": body.encode("utf-8", "surrogatepass")}

    tiny = (
        "show: x\ndrones: 4\ntimestep: 0.1\nformations:\n  - name: a\n    at: 10.0\n"
        "    shape: {SHAPE}\n    center: [0, 0, 10]\nland: 20.0\n"
    )
    return [
        dict(
            id="show-yaml-int-over-4300-digits",
            argv=CHECK,
            files=show("show: x\ndrones: " + "9" * 4400 + "\n"),
            known=ISSUE + "YAML integers over 4,300 digits: ValueError from ruamel's int "
            "constructor escapes parse._load_yaml (traceback, exit 1)",
        ),
        dict(
            id="show-yaml-impossible-date",
            argv=CHECK,
            files=show("show: x\ndrones: 2001-13-99\n"),
            known=NEW + "a plain scalar that looks like a date (2001-13-99, 2001-02-30) "
            "makes ruamel's timestamp constructor raise ValueError; parse._load_yaml only "
            "catches YAMLError (traceback, exit 1). Same root cause as the 4,300-digit case: "
            "catch constructor errors (ValueError, KeyError, IndexError, TypeError) there",
        ),
        dict(
            id="show-yaml-bool-tag",
            argv=CHECK,
            files=show("show: !!bool x\n"),
            known=NEW + "explicit tag '!!bool x': KeyError in ruamel construct_yaml_bool "
            "escapes parse._load_yaml ('!!int x' / '!!float x' ValueError, '!!int 0x' "
            "IndexError likewise)",
        ),
        dict(
            id="show-yaml-int-tag-empty-hex",
            argv=CHECK,
            files=show("show: x\ndrones: !!int 0x\n"),
            known=NEW + "'!!int 0x': IndexError in ruamel construct_yaml_int escapes "
            "parse._load_yaml",
        ),
        dict(
            id="show-yaml-tagged-root",
            argv=CHECK,
            files=show("!custom 1\n"),
            known=NEW + "a document that is one tagged scalar ('!custom 1', '!!str 5', "
            "'!!omap [a: 1]') : parse._Positions.loc reads node.lc.line, which is None for "
            "it -> TypeError (traceback) instead of 'a show file must be a mapping'",
        ),
        dict(
            id="show-yaml-deep-flow-nesting",
            argv=CHECK,
            files=show("show: x\ndrones: " + "[" * 1200 + "]" * 1200 + "\n"),
            timeout=5,
            tolerate=[YAML_PARSE],
            known=NEW + "cost: a 2.4 kB show of 1,200 nested '[' takes ~15 s (1,000: 10 s, "
            "4,000: 61 s) in ruamel's scanner/composer before parse._load_yaml reports 'YAML "
            "nested too deeply' (RecursionError); bound the nesting depth before parsing",
        ),
        dict(
            id="show-yaml-300kB-list",
            argv=CHECK,
            generate={"show.yaml": "long_flow_list_yaml"},
            files={},
            timeout=6,
            tolerate=[YAML_PARSE],
            known=NEW + "cost: parsing is ~25 kB/s (ruamel round-trip, run twice: "
            "parse._reject_aliases then yaml.load), so the 1 MiB show-file cap admits files "
            "that take over a minute: 'junk: [1, 1, ...]' of 300 kB takes ~24 s, 990 kB 78 s "
            "to report 'unknown key junk'; a 1 MB geofence polygon (50k vertices) 39 s. Lower "
            "the cap or bound tokens/nodes before parsing, and parse once (generated at test "
            "time: tests/test_fuzz.long_flow_list_yaml)",
        ),
        dict(
            id="show-text-surrogate-pair-escape",
            argv=COMPILE,
            allowed=["out.mcap"],
            files=show(tiny.replace("{SHAPE}", '{text: "\\ud83d\\ude00"}')),
            known=ISSUE + "text with a lone surrogate (YAML decodes the escaped pair "
            "separately): TypeError from matplotlib's layout in shapes/text.text_items",
        ),
        dict(
            id="show-plot-mathtext-name",
            argv=["check", "show.yaml", "--plot", "p.html", "-q"],
            allowed=["p.html"],
            files=show(
                tiny.replace("name: a", "name: '$\\frac{1}$'").replace(
                    "{SHAPE}", "{circle: {radius: 5}}"
                )
            ),
            known=ISSUE + "check --plot (also .html) when a formation name holds matplotlib "
            "mathtext ($\\frac{1}$): ParseSyntaxException from verify._figure after PASS "
            "was printed",
        ),
        dict(
            id="show-box-volume-sliver",
            argv=COMPILE,
            allowed=["out.mcap"],
            files=show(
                tiny.replace(
                    "{SHAPE}",
                    "{box: {width: 25, height: 1.0e-9, depth: 1.0e-9}, fill: volume}",
                )
            ),
            known=NEW + "cost: a box volume of 25 m x 1 nm x 1 nm for 4 drones asks "
            "shapes/sampling.fcc_lattice (via lattice_fit in primitives.box) for a 1.7 GiB "
            "lattice: MemoryError traceback under 2 GB; bound the lattice size by n first",
        ),
        dict(
            id="show-asset-path-nul",
            argv=CHECK,
            files=show(
                tiny.replace("{SHAPE}", '{svg: "a\\0b"}').replace("center", "size: 10\n    center")
            ),
            known=ISSUE + "asset path with NUL: ValueError (embedded null byte) from "
            "Path.resolve in parse._resolve_asset",
        ),
        dict(
            id="show-asset-path-surrogate",
            argv=CHECK,
            files=show(
                tiny.replace("{SHAPE}", '{svg: "\\ud800.svg"}').replace(
                    "center", "size: 10\n    center"
                )
            ),
            known=ISSUE + "asset path with a lone surrogate: UnicodeEncodeError from "
            "Path.resolve in parse._resolve_asset",
        ),
    ]


def far_show(n: int) -> str:
    """n formations 90 km apart, 2 s each, one drone: every transition is hopeless."""
    lines = ["show: far", "drones: 1", "timestep: 0.1", "formations:"]
    for i in range(n):
        lines += [
            f"  - name: f{i}",
            f"    at: {1 + 2 * i}.0",
            "    shape: {circle: {radius: 1}}",
            f"    center: [{(i % 2) * 90000}, 0, 10]",
        ]
    return "\n".join([*lines, f"land: {2 + 2 * n}.0"]) + "\n"


def cost_cases() -> list[dict]:
    return [
        dict(
            id="show-hopeless-transitions",
            argv=COMPILE,
            allowed=["out.mcap"],
            files={"show.yaml": far_show(8).encode()},
            timeout=8,
            tolerate=[
                r"^show\|compile\|(slow|timeout)\|.*(references|simulate|verify|control)\.py:\w+$"
            ],
            known=NEW + "cost: transitions that cannot be flown (90 km in 1 s) cost ~2 s "
            "each in references.shortest_duration (casadi NLP bisection, ~0.5 s per solve) "
            "plus simulate/verify of the hopeless flight: 1 drone and 8 such formations take "
            "20 s, 32 take 66 s (a 2.7 kB file, 661 frames); the same 32 formations 3 m apart "
            "take 9.7 s. Bound the search (or report the distance / max speed) first",
        ),
    ]


def mesh_show(name: str, fill: str = "surface") -> bytes:
    return (
        "show: mesh\ndrones: 9\ntimestep: 0.1\nformations:\n  - name: m\n    at: 10.0\n"
        f"    size: 10\n    shape: {{mesh: {name}, fill: {fill}}}\n    center: [0, 0, 20]\n"
        "land: 22.0\n"
    ).encode()


def mesh_cases() -> list[dict]:
    stl = (
        "solid \nfacet normal 0.0 -0.0 10}\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
        "vertex 0 1 0\nendloop\nendfacet\nendsolid\n"
    )
    return [
        dict(
            id="mesh-obj-2d-vertices",
            argv=COMPILE,
            allowed=["out.mcap"],
            files={"show.yaml": mesh_show("m.obj"), "m.obj": b"v 0 0\nv 1 0\nv 0 1\nf 1 2 3\n"},
            known=NEW + "OBJ vertices with two coordinates ('v 0 0'): trimesh builds (n, 2) "
            "vertices; IndexError in shapes/mesh.surface_sample (traceback). load_mesh must "
            "check vertices.shape == (n, 3)",
        ),
        dict(
            id="mesh-obj-1d-vertex",
            argv=COMPILE,
            allowed=["out.mcap"],
            files={"show.yaml": mesh_show("m.obj"), "m.obj": b"v 0\nv 1\nv 2\nf 1 2 3\n"},
            known=NEW + "OBJ vertices with one coordinate: ValueError (1, 3, 1) from "
            "trimesh's area in shapes/mesh.load_mesh's extent check, outside its try",
        ),
        dict(
            id="mesh-stl-logged-traceback",
            argv=COMPILE,
            allowed=["out.mcap"],
            files={"show.yaml": mesh_show("m.stl"), "m.stl": stl.encode()},
            known=NEW + "an ASCII STL with a bad 'facet normal' line: showc exits 2 with a "
            "clean line, but trimesh first logs two tracebacks to stderr ('failed to extract "
            "face_normals'); shapes/mesh.load_mesh should silence the trimesh logger while "
            "loading (as export does for foxglove)",
        ),
    ]


def svg_show(mode: str) -> bytes:
    return (
        "show: s\ndrones: 6\ntimestep: 0.1\nformations:\n  - name: a\n    at: 10.0\n"
        f"    size: 10\n    shape: {{svg: d.svg, mode: {mode}}}\n    center: [0, 0, 10]\n"
        "land: 20.0\n"
    ).encode()


def svg_cases() -> list[dict]:
    tri = '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100"><path d="M10 10 L90 10 L50 90 Z" fill="gold" {}/></svg>'
    return [
        dict(
            id="svg-scale-1e200-outline",
            argv=COMPILE,
            allowed=["out.mcap"],
            files={
                "show.yaml": svg_show("outline"),
                "d.svg": tri.format('transform="scale(1e200)"').encode(),
            },
            known=ISSUE + "SVG scale(1e200): in outline mode the overflowing coordinates "
            "reach shapes/sampling._pieces -> ValueError 'cannot convert float NaN to integer'",
        ),
        dict(
            id="svg-css-transform-1e200-outline",
            argv=COMPILE,
            allowed=["out.mcap"],
            files={
                "show.yaml": svg_show("outline"),
                "d.svg": tri.format('style="transform:scale(1e200)"').encode(),
            },
            known=ISSUE + "the same overflow through a CSS transform in style= (not the "
            "transform attribute that svg._check_numbers looks at): ValueError in "
            "shapes/sampling._pieces; check the coordinates after svgelements applies them",
        ),
        dict(
            id="svg-huge-coordinate-outline",
            argv=COMPILE,
            allowed=["out.mcap"],
            files={
                "show.yaml": svg_show("outline"),
                "d.svg": b'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100"><circle cx="1e300" cy="50" r="40" fill="none" stroke="#00f"/><path d="M10 10 L90 10 L50 90 Z" fill="gold"/></svg>',
            },
            known=ISSUE + "the overflow needs no transform: a finite but huge coordinate "
            "written in the file (circle cx=1e300; path 'M0 0 h1e300 v1e300 z') reaches "
            "shapes/sampling._pieces / _resample as NaN lengths -> ValueError. Bound the "
            "flattened coordinates, not only the transform attribute",
        ),
        dict(
            id="svg-denormal-corner-radius-fill",
            argv=COMPILE,
            allowed=["out.mcap"],
            files={
                "show.yaml": svg_show("fill"),
                "d.svg": b'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 200 100"><g transform="rotate(15)"><rect width="60" height="30" rx="5" ry="1e-320" fill="#f00"/></g></svg>',
            },
            known=NEW + "a rotated rect with corner radii rx=5 ry=1e-320 (denormal), fill "
            "mode: shapely raises GEOSException 'TopologyException: Iterated noding failed to "
            "converge' in shapes/drawing.item_region (uncaught, traceback). Catch GEOS errors "
            "(or snap/clean the rings) there",
        ),
        dict(
            id="svg-fill-far-apart-shapes",
            argv=COMPILE,
            allowed=["out.mcap"],
            files={
                "show.yaml": svg_show("fill"),
                "d.svg": b'<svg xmlns="http://www.w3.org/2000/svg"><rect width="60" height="30" fill="#f00"/><rect x="1e8" width="60" height="30" fill="#0f0"/></svg>',
            },
            timeout=10,
            tolerate=[r"^svg\|\w+\|[a-z+-]*(oom|rss|vm-limit|timeout)[a-z+-]*(\|.*)?$"],
            known=NEW + "cost: fill mode with two small filled rects far apart (x = 0 and "
            "x = 1e8; a 150-byte SVG, 6 drones) builds a hex lattice over the whole bounding "
            "box in shapes/sampling.hex_lattice: MemoryError under 2 GB. Unbounded it is worse: "
            "x = 1e7 takes 0.47 GB, x = 1e9 took 24 GB and 60 s before the kernel killed it. "
            "Bound the lattice by n (or per region) before allocating",
        ),
    ]


def cli_cases() -> list[dict]:
    from tests.test_fuzz import MCAP_SHOW

    show = {"show.yaml": MCAP_SHOW.encode(), "logo.svg": (ROOT / "shows" / "logo.svg").read_bytes()}
    why = (
        NEW + "export --npz writes over {what} (cli.cmd_export / export.write_npz do "
        "not refuse inputs, unlike check --junit/--plot and compile -o)"
    )
    return [
        dict(
            id="cli-export-extract-then-fail",
            argv=["export", "x.mcap", "--extract", "out", "--npz", "out"],
            allowed=[],
            files={"x.mcap": __import__("tests.test_fuzz").test_fuzz.base_mcap()["data"]},
            known=NEW + "export --extract DIR --npz DIR: the attachments are extracted "
            "into DIR, then --npz fails ('a folder') with exit 2, leaving DIR/mini.yaml and "
            "DIR/logo.svg behind (cli.cmd_export checks output targets only as it writes "
            "each; --csv D --npz D likewise). Check every target before writing any",
        ),
        dict(
            id="cli-export-npz-onto-show-file",
            argv=["export", "show.yaml", "--npz", "show.yaml"],
            allowed=[],
            files=dict(show),
            known=why.format(what="the show file it compiles"),
        ),
        dict(
            id="cli-export-npz-onto-asset",
            argv=["export", "show.yaml", "--npz", "logo.svg"],
            allowed=[],
            files=dict(show),
            known=why.format(what="an asset of the show (logo.svg)"),
        ),
    ]


def mcap_cases() -> list[dict]:
    from tests import test_fuzz as T

    base = T.base_mcap()

    def model():
        return copy.deepcopy({k: v for k, v in base.items() if k != "data"})

    def frame_values(changes: list[tuple[int, int, float]], frame: int = 100) -> bytes:
        m = model()
        cls = T._pointcloud_class()
        msg = [x for x in m["messages"] if m["channels"][x[0]][0] == "/drones"][frame]
        pc = cls.FromString(msg[4])
        arr = bytearray(pc.data)
        for drone, axis, value in changes:
            struct.pack_into("<f", arr, drone * 16 + axis * 4, value)
        pc.data = bytes(arr)
        msg[4] = pc.SerializeToString()
        return T.write_records(m)

    def attachment_named(name: str) -> bytes:
        m = model()
        att = next(a for a in m["attachments"] if a[0] == "logo.svg")
        att[0] = name
        return T.write_records(m)

    def plan_keyframes(k: int) -> bytes:
        import numpy as np

        m = model()
        arrays = T._plan_arrays()
        arrays["times"] = np.linspace(0.0, float(arrays["times"][-1]), k)
        arrays["positions"] = np.repeat(arrays["positions"][:1], k, axis=0)
        arrays["colors"] = np.repeat(arrays["colors"][:1], k, axis=0)
        arrays["labels"] = np.array(["home"] * k)
        for a in m["attachments"]:
            if a[0] == "showc/flightplan.npz":
                a[4] = T._npz(arrays)
        return T.write_records(m)

    def claims(drones: int, frames: int) -> bytes:
        m = model()
        meta = next(x for x in m["metadata"] if x[0] == "showc")[1]
        meta.update(drones=str(drones), frames=str(frames))
        return T.write_records(m, statistics=False)

    extract = ["export", "x.mcap", "--extract", "ex"]
    check = ["check", "x.mcap", "-q"]
    return [
        dict(
            id="mcap-frame-coordinate-3e38",
            argv=check,
            files={"x.mcap": frame_values([(0, 1, 3e38)])},
            timeout=8,
            known=NEW + "cost: one finite but huge float32 coordinate (y = 3e38 for drone 0 "
            "in one frame of a 4-drone, 132-frame MCAP) makes `check` run for minutes in "
            "verify._separation/_epoch (killed at 40 s); the 'finite' check passes it on",
        ),
        dict(
            id="mcap-frame-coordinates-pm3e38",
            argv=check,
            files={"x.mcap": frame_values([(0, 1, 3e38), (1, 1, -3e38)])},
            timeout=8,
            known=NEW + "two drones at y = +3e38 and -3e38 in one frame: numpy LinAlgError "
            "'SVD did not converge' from verify._epoch (traceback, exit 1)",
        ),
        dict(
            id="mcap-metadata-claims-112GiB",
            argv=check,
            files={"x.mcap": claims(100_000, 100_000)},
            known=NEW + "without a statistics record, export._read allocates the "
            "(frames, drones, 3) arrays the metadata announces (100,000 x 100,000: 112 GiB) "
            "before reading a single frame; it fails as 'corrupted MCAP file (MemoryError: "
            "Unable to allocate 112. GiB ...)'. Check the claims against the file size and the "
            "first message first",
        ),
        dict(
            id="mcap-extract-dot-git",
            argv=extract,
            allowed=["ex/"],
            extract_dir="ex",
            files={"x.mcap": attachment_named(".git/config")},
            known=ISSUE + "export --extract writes an attachment named .git/config into "
            "DIR (export.extract_attachments)",
        ),
        dict(
            id="mcap-extract-nul-name",
            argv=extract,
            allowed=["ex/"],
            extract_dir="ex",
            files={"x.mcap": attachment_named("a\x00b.svg")},
            known=ISSUE + "export --extract of an attachment named with a NUL: ValueError "
            "(embedded null byte) from export._atomic_path",
        ),
        dict(
            id="mcap-plan-deflate-bomb",
            argv=check,
            generate={"x.mcap": "plan_bomb_mcap"},
            files={},
            rss_mb=512,
            timeout=10,
            tolerate=[r"^mcap\|\w+\|[a-z+-]*(rss|oom|vm-limit)[a-z+-]*(\|.*)?$"],
            known=ISSUE + "a flight plan NPZ whose 'times' member inflates 0.8 MB -> 0.75 GiB "
            "(generated at test time: tests/test_fuzz.plan_bomb_mcap): check reaches ~0.9 GB "
            "RSS in export._read (np.load) before it fails with exit 2 (1.5 GiB: 1.65 GB)",
        ),
        dict(
            id="mcap-plan-30k-keyframes",
            argv=check,
            files={"x.mcap": plan_keyframes(30_000)},
            timeout=6,
            tolerate=[r"^mcap\|check\|(slow|timeout|rss|oom)\|.*verify\.py:\w+$"],
            known=ISSUE + "a flight-plan attachment with many keyframes: 30k keyframes "
            "(0.2 MB MCAP, 4 drones, 132 frames) take 15.6 s in check (verify._schedule, "
            "~0.5 ms per keyframe, not bounded by the frames); 100k take minutes",
        ),
    ]


def write(case: dict) -> None:
    folder = HERE / case["id"]
    shutil.rmtree(folder, ignore_errors=True)
    (folder / "in").mkdir(parents=True)
    for name, data in case.pop("files").items():
        (folder / "in" / name).write_bytes(data)
    family = case["id"].split("-", 1)[0]
    meta = {"family": family, **{k: v for k, v in case.items() if k != "id"}}
    (folder / "case.json").write_text(json.dumps(meta, indent=1, ensure_ascii=True) + "\n")


def main() -> None:
    cases = show_cases() + cost_cases() + svg_cases() + mesh_cases() + cli_cases()
    for case in cases + mcap_cases():
        write(case)
        print(case["id"])


if __name__ == "__main__":
    main()
