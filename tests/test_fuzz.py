"""Fuzz campaign: hostile show files, SVGs, meshes and MCAPs through the real CLI.

Families: show files (mutated bundled/seed shows and synthetic small ones), SVGs (seed
drawings + attribute, structure, prolog and byte mutations), meshes (OBJ/OFF/PLY/STL/GLB
written by trimesh, then number, line, count, glTF-JSON and byte mutations), MCAPs (a tiny
show compiled once, then byte flips, truncations and records rewritten with the mcap
writer: hostile metadata, attachments, flight plans, frames) and CLI arguments (outputs onto
inputs, folders, devices). Every example writes its files into a fresh folder and runs
``showc compile|check|export`` in a separate process (see :mod:`tests.fuzz_support`) under a
2 GB address-space limit and a 20 s wall-clock timeout, then asserts: exit code 0, 1 or 2;
no traceback; no MemoryError and peak RSS under 1.5 GB; finished in time; no temporary or
partial file left behind (exit 2 writes nothing); inputs unchanged; ``export --extract``
writes no dot-file or dot-folder.

CI runs a small deterministic budget (``derandomize``). A long local campaign:

    SHOWC_FUZZ_EXAMPLES=500 SHOWC_FUZZ_COLLECT=/tmp/fuzz-out python -m pytest -q tests/test_fuzz.py

``SHOWC_FUZZ_COLLECT=DIR`` records every failure (one folder per distinct signature with
the smallest reproducer, the command and the output) instead of stopping at the first;
``SHOWC_FUZZ_SEED=N`` picks other (reproducible) examples; ``SHOWC_FUZZ_EXEC=1`` runs
``python -m showc.cli`` itself instead of forked children; ``SHOWC_FUZZ_DEEP`` caps the
nesting of the deepest YAML values (the known-slow ones); ``SHOWC_FUZZ_TIMEOUT``,
``SHOWC_FUZZ_MEM_MB``, ``SHOWC_FUZZ_RSS_MB`` change the limits.

Failures already known and being fixed have a reproducer under ``tests/data/fuzz/`` (one
folder each: the files and ``case.json`` with the command). Those tests are
``xfail(strict=True)``: once fixed they XPASS and the ``known`` entry must go (see
tests/data/fuzz/make_cases.py). While a reproducer still fails, the campaign tolerates
failures with its signature (and the patterns its case lists), and only those.
"""

from __future__ import annotations

import copy
import io
import json
import os
import re
import shutil
import struct
import tempfile
import zipfile
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st

from tests.fuzz_support import (
    ROOT,
    RSS_BOUND,
    TIMEOUT,
    Raw,
    Run,
    Runner,
    encode_text,
    problems,
    signature,
    slug,
    to_yaml,
)

SHOWS = ROOT / "shows"
DATA = ROOT / "tests" / "data" / "fuzz"
EXAMPLES = int(os.environ.get("SHOWC_FUZZ_EXAMPLES", "0") or 0)
COLLECT = os.environ.get("SHOWC_FUZZ_COLLECT", "")
SEED = os.environ.get("SHOWC_FUZZ_SEED", "")
MAX_DRONES = 12  # valid shows stay small: each compiles in about a second
SLOW = float(os.environ.get("SHOWC_FUZZ_SLOW", "8"))  # s: collected as "slow" in a campaign
DEEP = int(os.environ.get("SHOWC_FUZZ_DEEP", "3000"))  # nesting depth of the deepest values

pytestmark = pytest.mark.timeout(0 if (EXAMPLES or COLLECT) else 900)  # 0: no limit


def fuzz_settings(ci_examples: int):
    """CI: ``ci_examples`` examples, the same ones every run (derandomized). Locally:
    SHOWC_FUZZ_EXAMPLES of them; random ones under SHOWC_FUZZ_COLLECT, or the ones of
    SHOWC_FUZZ_SEED=N (reproducible)."""
    n = EXAMPLES or ci_examples
    chosen = settings(
        max_examples=n,
        deadline=None,
        derandomize=not (COLLECT or SEED),
        database=None,
        # Shrinking costs minutes of CLI runs; the failure message carries the input anyway.
        phases=(Phase.explicit, Phase.generate)
        + ((Phase.shrink,) if os.environ.get("SHOWC_FUZZ_SHRINK") else ()),
        suppress_health_check=list(HealthCheck),
        print_blob=False,
    )

    def apply(test):
        test = chosen(test)
        return hypothesis_seed(int(SEED))(test) if SEED else test

    return apply


# --------------------------------------------------------------------------- harness


class Files(dict):
    """The files of one example (name -> bytes); ``main`` names the generated ones."""

    def __init__(self, data: dict[str, bytes], main: tuple[str, ...]) -> None:
        super().__init__(data)
        self.main = main

    def __repr__(self) -> str:
        parts = [
            f"{n}={self[n][:400]!r}{'...' if len(self[n]) > 400 else ''} ({len(self[n])} B)"
            for n in self.main
        ]
        others = sorted(set(self) - set(self.main))
        return "Files(" + ", ".join(parts) + (f", + {others}" if others else "") + ")"


@pytest.fixture(scope="module")
def runner():
    with Runner() as r:
        yield r


_FAILURE_TYPES: dict[str, type] = {}


def _failure_type(sig: str) -> type:
    """One exception class per signature, so hypothesis reports distinct bugs apart."""
    if sig not in _FAILURE_TYPES:
        name = "Fuzz_" + re.sub(r"\W", "_", slug(sig))
        _FAILURE_TYPES[sig] = type(name, (AssertionError,), {})
    return _FAILURE_TYPES[sig]


_TOLERATED: dict[str, str] = {}  # signature -> known case id (filled by `known_live`)
_SEEN: dict[str, int] = {}


def _work_dir() -> Path:
    base = Path(os.environ.get("SHOWC_FUZZ_TMP", tempfile.gettempdir())) / "showc-fuzz"
    base.mkdir(parents=True, exist_ok=True)
    return Path(tempfile.mkdtemp(dir=base))


def _save(folder: Path, files: dict[str, bytes], run: Run, probs: list[str]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "in").mkdir(exist_ok=True)
    for name, data in files.items():
        p = folder / "in" / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(data)
    (folder / "case.json").write_text(
        json.dumps({"argv": list(run.argv), "problems": probs}, indent=1) + "\n"
    )
    (folder / "run.txt").write_text(run.describe() + "\n")


def _collect(family: str, sig: str, files: dict[str, bytes], run: Run, probs: list[str]) -> None:
    """Keep the smallest reproducer of each signature under SHOWC_FUZZ_COLLECT."""
    size = sum(len(v) for v in files.values())
    folder = Path(COLLECT) / family / slug(sig)
    _SEEN[sig] = _SEEN.get(sig, 0) + 1
    best = folder / "size"
    if folder.exists() and best.exists() and int(best.read_text()) <= size:
        (folder / "count").write_text(str(_SEEN[sig]))
        return
    shutil.rmtree(folder, ignore_errors=True)
    _save(folder, files, run, probs)
    best.write_text(str(size))
    (folder / "count").write_text(str(_SEEN[sig]))
    with open(Path(COLLECT) / "index.jsonl", "a") as f:
        f.write(json.dumps({"family": family, "sig": sig, "size": size, "argv": run.argv}) + "\n")


def extract_problems(run: Run, folder: str) -> list[str]:
    """``export --extract DIR`` may write only plain names inside DIR: no dot-folders."""
    bad = [
        f
        for f in run.new_files
        if f.startswith(folder + "/")
        and any(part.startswith(".") for part in f[len(folder) + 1 :].split("/"))
    ]
    return [f"extract-hidden: wrote a dot-file or dot-folder path {sorted(bad)[:3]}"] if bad else []


def run_case(
    runner: Runner,
    family: str,
    files: dict[str, bytes],
    argv: list[str],
    allowed: set[str],
    *,
    extract_dir: str | None = None,
    inputs: set[str] | None = None,
) -> Run:
    """Write ``files``, run ``showc ARGV`` there and fail (or collect) on any problem."""
    d = _work_dir()
    try:
        for name, data in files.items():
            p = d / name
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data)
        run = runner.run(argv, d, dump_every=SLOW if COLLECT else 0)
        probs = problems(
            run, allowed_outputs=allowed, inputs=inputs, time_bound=SLOW if COLLECT else None
        )
        if extract_dir and run.rc == 0:
            probs += extract_problems(run, extract_dir)
        if COLLECT:
            Path(COLLECT).mkdir(parents=True, exist_ok=True)
            with open(Path(COLLECT) / "progress.log", "a") as f:
                f.write(f"{family} rc={run.rc} {run.wall:.2f}s {run.maxrss >> 20}MB {len(probs)}\n")
        if not probs:
            return run
        sig = f"{family}|{signature(run, probs)}"
        if _tolerated(sig):
            _SEEN[sig] = _SEEN.get(sig, 0) + 1
            return run
        if COLLECT:
            _collect(family, sig, files, run, probs)
            return run
        main = getattr(files, "main", tuple(files))
        listing = "\n".join(f"--- {n} ({len(files[n])} bytes): {files[n][:1500]!r}" for n in main)
        raise _failure_type(sig)(f"{'; '.join(probs)}\n{run.describe()}\n{listing}")
    finally:
        shutil.rmtree(d, ignore_errors=True)
        shutil.rmtree(str(d) + ".io", ignore_errors=True)


# --------------------------------------------------------------------------- hostile values

LONG = "W" * 3000
HOSTILE_STRINGS = [
    "",
    " ",
    "\t",
    "x" * 100_000,
    LONG,
    "\x1b[31mred\x1b[0m\x07",
    "a\x00b",
    "\u202eevil",
    "\ud800",
    "\udfff lone",
    "\U0001f600" * 5,
    "e\u0301" * 40,
    "$\\sqrt{\\sqrt{\\sqrt{x}}}$",
    "$\\frac{1}$",
    "$x^$",
    "$",
    "\\",
    "%s%n%x",
    "../../etc/passwd",
    "/etc/passwd",
    "C:\\windows",
    "a\nb\n\nc",
    "#f00",
    "#ff0000ff",
    "#gg0000",
    "red",
    "rgb(1, 2, 3)",
    "auto",
    "drones",
    ".git/config",
    "con",
    "\u0085\u2028\u2029",
    "\ufeffbom",
    "\uffff",
]

HOSTILE_YAML = [
    Raw(".nan"),
    Raw(".inf"),
    Raw("-.inf"),
    Raw(".NaN"),
    Raw("1e309"),
    Raw("-1e309"),
    1e308,
    -1e308,
    5e-324,
    -0.0,
    0,
    -1,
    1,
    0.5,
    2**31,
    2**63,
    -(2**63) - 1,
    2**64 + 1,
    Raw("9" * 5000),
    Raw("-" + "9" * 4400),
    Raw("0x" + "f" * 4400),
    Raw("0x" + "F" * 20),
    Raw("0x1f"),
    Raw("0o777"),
    Raw("0b101"),
    Raw("1_000"),
    Raw("1:30"),
    Raw("+12"),
    Raw("012"),
    Raw("1." + "3" * 5000),
    Raw("1e" + "9" * 400),
    Raw("0." + "0" * 400 + "1"),
    True,
    False,
    None,
    Raw("~"),
    Raw("yes"),
    Raw("off"),
    Raw("''"),
    Raw("2001-12-14t21:59:43.10-05:00"),
    Raw("2002-12-14"),
    Raw("!!binary aGVsbG8="),
    Raw("!!python/object/apply:os.system ['echo pwned']"),
    Raw("!!python/name:os.system"),
    Raw("!custom 1"),
    Raw("!!set {a, b}"),
    Raw("!!omap [a: 1]"),
    Raw("!!str 5"),
    Raw("!!int '0x10'"),
    Raw("!!float 'nan'"),
    Raw("!!timestamp 2001-01-01"),
    Raw("&a 1"),
    Raw("*a"),
    Raw("*undefined"),
    Raw("{a: 1, a: 2}"),
    Raw("[1, 2"),
    Raw("{"),
    Raw("|\n  block\n  text"),
    Raw("'unterminated"),
    Raw('"\\x"'),
    Raw('"\\uD800"'),
    Raw('"\\U0010FFFF"'),
    Raw('"\\0"'),
    Raw('"\\e[2J"'),
    Raw("[" * DEEP + "]" * DEEP),
    Raw("{a: " * (DEEP * 2 // 3) + "1" + "}" * (DEEP * 2 // 3)),
    Raw("[" * 60 + "1" + "]" * 60),
    [],
    {},
    [1, 2, 3],
    [[[[]]]],
    {"x": 1},
    [0, 0],
    [0, 0, 0, 0],
    [Raw(".nan")] * 3,
    ["a", "b", "c"],
    [255, 0, 0],
    [256, 0, 0],
    [-1, 0, 0],
    [True, False, None],
    [Raw("1e309"), 0, 0],
    list(range(2000)),
    [[0.0, 0.0]] * 3,
    *HOSTILE_STRINGS,
]

hostile_yaml = st.one_of(
    st.sampled_from(HOSTILE_YAML).map(copy.deepcopy),  # lists and dicts get mutated later
    st.integers(-5, 20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-200, 200),
    st.text(max_size=30),
)

KNOWN_KEYS = [
    "show", "drones", "seed", "timestep", "export_rate", "home", "spacing", "origin",
    "limits", "min_separation", "max_speed_xy", "max_speed_up", "max_speed_down",
    "max_acceleration", "max_altitude", "arrival_tolerance", "max_flight_time", "geofence",
    "floor", "ceiling", "x", "y", "polygon", "controller", "k1", "k2", "b", "rho_min", "d",
    "delta", "formations", "name", "at", "hold", "shape", "center", "size", "rotate", "color",
    "land", "plane", "mode", "fill", "circle", "sphere", "grid", "line", "box", "text", "svg",
    "mesh", "radius", "width", "height", "depth", "length", "font", "value",
]  # fmt: skip
ODD_KEYS = [
    "dorne", "Drones", "DRONES", "spin", "lights", "colour", "land ", " show", "formation",
    "drones_", "spacin", "<<", Raw("1"), Raw("null"), Raw("~"), Raw("true"), Raw("[a, b]"),
    Raw("{a: 1}"), Raw("? complex"), Raw("*a"), Raw("&k key"), Raw("!!int 3"), Raw(".nan"),
    *HOSTILE_STRINGS[:20],
]  # fmt: skip
odd_key = st.one_of(st.sampled_from(KNOWN_KEYS), st.sampled_from(ODD_KEYS), st.text(max_size=12))


def _paths(doc, prefix=()):
    """Every node's path in a dict/list tree (the root is ())."""
    out = [prefix]
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += _paths(v, (*prefix, i))
    return out


def _get(doc, path):
    for p in path:
        doc = doc[p]
    return doc


def _set(doc, path, value):
    if not path:
        return value
    _get(doc, path[:-1])[path[-1]] = value
    return doc


@st.composite
def mutate_tree(draw, doc):
    """One structural mutation of a YAML document tree."""
    paths = _paths(doc)
    path = paths[draw(st.integers(0, len(paths) - 1))]
    node = _get(doc, path)
    op = draw(
        st.sampled_from(
            [
                "value", "value", "value", "delete", "add_key", "rename", "wrap_list",
                "wrap_dict", "nest", "duplicate", "alias", "tag", "swap_type",
            ]
        )
    )  # fmt: skip
    if op == "value":
        return _set(doc, path, draw(hostile_yaml))
    if op == "delete" and path:
        parent = _get(doc, path[:-1])
        del parent[path[-1]]
        return doc
    if op == "add_key" and isinstance(node, dict):
        node[draw(odd_key)] = draw(hostile_yaml)
        return doc
    if op == "rename" and path and isinstance(path[-1], str):
        parent = _get(doc, path[:-1])
        new = draw(odd_key)
        items = [(new if k == path[-1] else k, v) for k, v in parent.items()]
        parent.clear()
        parent.update(items)
        return doc
    if op == "wrap_list":
        return _set(doc, path, [node])
    if op == "wrap_dict":
        return _set(doc, path, {draw(odd_key): node})
    if op == "nest":
        depth = draw(st.sampled_from([10, 100, 300, min(DEEP, 1200)]))
        return _set(doc, path, Raw("[" * depth + "]" * depth))
    if op == "duplicate" and isinstance(node, list) and node:
        k = draw(st.integers(1, 8))
        node.extend(copy.deepcopy(node[:1]) * k)
        return doc
    if op == "alias":
        other = paths[draw(st.integers(0, len(paths) - 1))]
        if other and path and other[: len(path)] != path and path[: len(other)] != other:
            _set(
                doc,
                path,
                Raw("&x " + to_yaml(node).strip()) if not isinstance(node, dict | list) else node,
            )
            _set(doc, other, Raw("*x"))
        return doc
    if op == "tag" and not isinstance(node, dict | list):
        tag = draw(
            st.sampled_from(["!!str", "!!int", "!!float", "!!bool", "!!null", "!!binary", "!foo"])
        )
        return _set(doc, path, Raw(f"{tag} {to_yaml(node).strip()}"))
    if op == "swap_type":
        swapped = {int: float, float: int}.get(type(node))
        if swapped is not None and not isinstance(node, bool):
            try:
                return _set(doc, path, swapped(node))
            except (OverflowError, ValueError):
                return doc
        if isinstance(node, int | float) and not isinstance(node, bool):
            return _set(doc, path, str(node))
    return doc


@st.composite
def mutate_bytes(draw, data: bytes, *, max_ops: int = 3) -> bytes:
    """Byte-level damage: flips, insertions, deletions, truncation, junk, repeats."""
    buf = bytearray(data)
    for _ in range(draw(st.integers(1, max_ops))):
        op = draw(
            st.sampled_from(["flip", "set", "insert", "delete", "truncate", "repeat", "junk"])
        )
        if not buf:
            buf += draw(st.binary(min_size=1, max_size=16))
            continue
        i = draw(st.integers(0, len(buf) - 1))
        if op == "flip":
            buf[i] ^= 1 << draw(st.integers(0, 7))
        elif op == "set":
            buf[i] = draw(st.sampled_from([0, 0xFF, 0x7F, 0x80, ord("9"), ord("-"), ord("\n")]))
        elif op == "insert":
            buf[i:i] = draw(
                st.sampled_from([b"\x00", b"\xff\xfe", b"\xed\xa0\x80", b"\n\t", b"-1", b"nan",
                                 b"1e999", b"99999999999", b"<", b"&", b"]]>", b"\r"])
                | st.binary(max_size=8)
            )  # fmt: skip
        elif op == "delete":
            del buf[i : i + draw(st.integers(1, 64))]
        elif op == "truncate":
            del buf[i:]
        elif op == "repeat":
            j = min(len(buf), i + draw(st.integers(1, 200)))
            buf[j:j] = bytes(buf[i:j]) * draw(st.integers(1, 50))
        else:
            buf[i:i] = draw(st.binary(min_size=1, max_size=200))
    return bytes(buf)


# --------------------------------------------------------------------------- show files


def _bundled(name: str) -> dict:
    from ruamel.yaml import YAML

    doc = YAML(typ="safe").load((SHOWS / f"{name}.yaml").read_text())
    doc["drones"] = min(doc["drones"], MAX_DRONES)
    doc["timestep"] = 0.1
    return doc


def _seed_shows() -> list[dict]:
    tiny = {
        "show": "tiny",
        "drones": 4,
        "timestep": 0.1,
        "home": {"spacing": 3.0},
        "formations": [
            {
                "name": "a",
                "at": 10.0,
                "hold": 1.0,
                "shape": {"circle": {"radius": 5}},
                "center": [0, 0, 10],
                "color": "#ff2000",
            }
        ],
        "land": 20.0,
    }
    full = {
        "show": "full",
        "drones": 6,
        "seed": 3,
        "timestep": 0.1,
        "export_rate": 5.0,
        "home": {"spacing": 2.5, "origin": [1.0, -2.0, 0.0]},
        "limits": {
            "min_separation": 1.0,
            "max_speed_xy": 6.0,
            "max_speed_up": 2.5,
            "max_speed_down": 1.5,
            "max_acceleration": 3.0,
            "max_altitude": 60.0,
            "arrival_tolerance": 0.2,
            "max_flight_time": 50.0,
            "geofence": {
                "floor": 0.0,
                "ceiling": 50.0,
                "x": [-40, 40],
                "y": [-40, 40],
                "polygon": [[-30, -30], [30, -30], [30, 30], [-30, 30]],
            },
        },
        "controller": {"k1": 0.85, "k2": 2.56, "b": 10.0, "rho_min": 1.0, "d": 3.0, "delta": 1.0},
        "formations": [
            {"name": "t", "at": 8.0, "hold": 1.0, "shape": {"text": "HI", "mode": "fill"},
             "size": 12, "center": [0, 0, 12]},
            {"name": "b", "at": 16.0, "shape": {"box": {"width": 6, "height": 6, "depth": 6},
             "fill": "volume"}, "center": [0, 0, 10], "rotate": [10, 20, 30], "color": [0, 255, 0]},
            {"name": "l", "at": 24.0, "hold": 0.5, "shape": {"line": {"length": 12}, "plane": "xy"},
             "center": [0, 0, 8]},
        ],
        "land": 34.0,
    }  # fmt: skip
    return [tiny, full, _bundled("hello"), _bundled("logo"), _bundled("rocket")]


SEED_SHOWS = _seed_shows()
SHOW_ASSETS = {"logo.svg": (SHOWS / "logo.svg").read_bytes(), "rocket.glb": (SHOWS / "rocket.glb").read_bytes()}  # fmt: skip

TEXTS = [
    "HI", "A", "Hi\nYo", "WWWWWWWWWWWWWWWWWWWW", "\u00c5\u00df\u00e7", "\U0001f600", "$x^2$",
    "$\\sqrt{\\sqrt{2}}$", "$\\frac{1}$", "$$", "\ud800", "a\x00b", "\x1b[2J", " ", ".",
    "e\u0301\u0302\u0303", "\u202eRTL", "I" * 200, "\n\n\nX",
]  # fmt: skip
FONTS = ["DejaVu Sans", "DejaVu Serif", "monospace", "serif", "Nope", "", "/etc/passwd", "../x"]


def _length():
    return st.one_of(
        st.floats(0.5, 40),
        st.sampled_from([1e-9, 1e-3, 0.1, 99999.0, 1e5]),
    )


@st.composite
def shape_strategy(draw):
    kind = draw(st.sampled_from(["circle", "sphere", "grid", "line", "box", "text", "text"]))
    if kind in ("circle", "sphere"):
        body = {"radius": draw(_length())}
    elif kind == "grid":
        body = {"width": draw(_length()), "height": draw(_length())}
    elif kind == "line":
        body = {"length": draw(_length())}
    elif kind == "box":
        body = {"width": draw(_length()), "height": draw(_length()), "depth": draw(_length())}
    else:
        text = draw(st.sampled_from(TEXTS) | st.text(max_size=12))
        if draw(st.booleans()):
            body = text
        else:
            body = {"text": text, "font": draw(st.sampled_from(FONTS))}
    shape = {kind: body}
    if draw(st.booleans()):
        shape["plane"] = draw(st.sampled_from(["xy", "xz", "yz"]))
    if kind in ("circle", "text") and draw(st.booleans()):
        shape["mode"] = draw(st.sampled_from(["outline", "fill"]))
    if kind in ("sphere", "box") and draw(st.booleans()):
        shape["fill"] = draw(st.sampled_from(["surface", "volume"]))
    return shape


coord = st.floats(-60, 60) | st.sampled_from([0.0, -5.0, 1e5, -1e5])


@st.composite
def synth_show(draw):
    """A show built from scratch: small, mostly valid, with edge values in valid ranges."""
    n_form = draw(st.integers(1, 3))
    t = 0.0
    forms = []
    for i in range(n_form):
        t += draw(st.floats(0.2, 25))
        hold = draw(st.sampled_from([0.0, 0.5, 2.0]) | st.floats(0, 5))
        f = {
            "name": draw(st.sampled_from([f"f{i}", f"f{i} \x1b[1m", f"f{i}$\\frac{{1}}$"]) | st.just(f"f{i}")),
            "at": round(t, 3),
            "hold": hold,
            "shape": draw(shape_strategy()),
            "center": [draw(coord), draw(coord), draw(st.floats(-20, 80))],
        }  # fmt: skip
        if draw(st.booleans()):
            f["size"] = draw(_length())
        if draw(st.booleans()):
            f["rotate"] = [draw(st.floats(-720, 720)) for _ in range(3)]
        if draw(st.booleans()):
            f["color"] = draw(
                st.sampled_from(["#fff", "#ff0000", [255, 0, 0], "#f00 ", "blue", [1.5, 0, 0]]).map(
                    copy.deepcopy
                )
            )
        forms.append(f)
        t += hold
    doc = {
        "show": draw(st.sampled_from(["synth", "s\x1b[31m", "\u202eX", "$\\frac{1}$"])),
        "drones": draw(st.integers(1, MAX_DRONES)),
        "seed": draw(st.sampled_from([0, 1, 2**32, 2**63, 2**64 + 7]) | st.integers(0, 100)),
        "timestep": draw(st.sampled_from([0.05, 0.1, 0.2, 0.5]) | st.floats(0.05, 0.5)),
        "formations": forms,
        "land": round(t + draw(st.floats(0.2, 30)), 3),
    }
    if draw(st.booleans()):
        doc["export_rate"] = draw(st.sampled_from([0.5, 1.0, 10.0, 100.0]) | st.floats(0.2, 100))
    if draw(st.booleans()):
        doc["home"] = {"spacing": draw(st.floats(0.001, 20)), "origin": [draw(coord), draw(coord), draw(st.floats(-5, 5))]}  # fmt: skip
    limit_keys = ["min_separation", "max_speed_xy", "max_speed_up", "max_speed_down",
                  "max_acceleration", "max_altitude", "arrival_tolerance", "max_flight_time"]  # fmt: skip
    limits = {}
    for k in draw(st.lists(st.sampled_from(limit_keys), max_size=4, unique=True)):
        limits[k] = draw(st.floats(1e-3, 300) | st.sampled_from([1e-9, 1e5]))
    if draw(st.booleans()):
        pts = draw(
            st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=3, max_size=8)
        )
        limits["geofence"] = draw(
            st.fixed_dictionaries(
                {},
                optional={
                    "floor": st.floats(-5, 5),
                    "ceiling": st.floats(1, 200),
                    "x": st.builds(lambda: [-40.0, 40.0]),
                    "y": st.builds(lambda: [-40.0, 40.0]),
                    "polygon": st.builds(lambda: [list(p) for p in pts]),
                },
            )
        )
    if limits:
        doc["limits"] = limits
    if draw(st.booleans()):
        gains = st.floats(1e-3, 100) | st.sampled_from(["auto", 1e5, 1e-9])
        doc["controller"] = draw(
            st.fixed_dictionaries(
                {},
                optional={"k1": gains, "k2": gains, "b": st.floats(1e-3, 1e3),
                          "rho_min": st.floats(0.1, 5), "d": st.floats(0.1, 20),
                          "delta": st.floats(0, 10)},
            )
        )  # fmt: skip
    return doc


def tame(doc):
    """Keep valid shows cheap: huge but valid drone counts, durations and rates are legitimate
    big answers, not hostile small inputs; clamp them (invalid values pass through)."""
    if not isinstance(doc, dict):
        return doc
    d = doc.get("drones")
    if type(d) is int and MAX_DRONES < d <= 50_000:
        doc["drones"] = MAX_DRONES
    land = doc.get("land")
    if type(land) in (int, float) and 120 < land <= 1e5:
        doc["land"] = 120.0
    ts = doc.get("timestep")
    if type(ts) in (int, float) and 0 < ts < 0.05:
        doc["timestep"] = 0.05
    forms = doc.get("formations")
    if isinstance(forms, list) and len(forms) > 6:
        del forms[6:]
    return doc


@st.composite
def show_files(draw):
    """(files, show name): a mutated seed or synthetic show plus the assets it may use."""
    if draw(st.integers(0, 2)) == 0:
        doc = draw(synth_show())
    else:
        doc = copy.deepcopy(draw(st.sampled_from(SEED_SHOWS)))
    for _ in range(draw(st.integers(0, 4))):
        doc = draw(mutate_tree(doc))
    text = to_yaml(tame(doc), ascii_only=draw(st.booleans()))
    data = encode_text(text)
    if draw(st.integers(0, 4)) == 0:
        data = draw(mutate_bytes(data))
    return Files({"show.yaml": data, **SHOW_ASSETS}, ("show.yaml",))


def show_command(draw_cmd: str) -> tuple[list[str], set[str]]:
    return {
        "compile": (["compile", "show.yaml", "-o", "out.mcap", "-q"], {"out.mcap"}),
        "compile_beside": (["compile", "show.yaml"], {"show.mcap"}),
        "check": (["check", "show.yaml", "-q"], set()),
        "json": (["check", "show.yaml", "--json", "-q"], set()),
        "junit": (["check", "show.yaml", "--junit", "r.xml", "-q"], {"r.xml"}),
        "plot": (["check", "show.yaml", "--plot", "p.png", "-q"], {"p.png"}),
        "plot_html": (["check", "show.yaml", "--plot", "p.html", "-q"], {"p.html"}),
        "export": (["export", "show.yaml", "--csv", "csv", "--npz", "o.npz"], {"csv/", "o.npz"}),
    }[draw_cmd]


SHOW_COMMANDS = ["compile"] * 4 + ["compile_beside", "check", "json", "junit", "plot", "plot_html", "export"]  # fmt: skip


@fuzz_settings(30)
@given(files=show_files(), cmd=st.sampled_from(SHOW_COMMANDS))
def test_fuzz_show_files(runner, known_live, files, cmd):
    argv, allowed = show_command(cmd)
    run_case(runner, "show", files, argv, allowed)


# --------------------------------------------------------------------------- SVG files

SVG_NS = 'xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"'


def _el(tag, attrs=None, children=None, text=None):
    return [tag, dict(attrs or {}), list(children or []), text]


def _seed_svgs() -> list[list]:
    star = "M50 5 L61 39 L97 39 L68 61 L79 95 L50 74 L21 95 L32 61 L3 39 L39 39 Z"
    return [
        _el("svg", {"viewBox": "0 0 100 100", "width": "100", "height": "100"},
            [_el("circle", {"cx": "50", "cy": "50", "r": "40", "fill": "none", "stroke": "#00f",
                            "stroke-width": "4"}),
             _el("path", {"d": star, "fill": "gold"})]),
        _el("svg", {"width": "10cm", "height": "5cm", "viewBox": "0 0 200 100"},
            [_el("g", {"transform": "translate(10,10) rotate(15) scale(1.5)"},
                 [_el("rect", {"x": "0", "y": "0", "width": "60", "height": "30", "rx": "5",
                               "fill": "#f00"}),
                  _el("ellipse", {"cx": "100", "cy": "40", "rx": "30", "ry": "10",
                                  "style": "fill:#0f0;stroke:black"})])]),
        _el("svg", {"viewBox": "0 0 100 100"},
            [_el("defs", {}, [_el("linearGradient", {"id": "g"},
                                  [_el("stop", {"offset": "0", "stop-color": "red"}),
                                   _el("stop", {"offset": "1", "stop-color": "blue"})]),
                              _el("path", {"id": "p", "d": "M0 0 C 20 40 40 40 60 0 A 20 20 0 0 1 0 0 Z"})]),
             _el("use", {"xlink:href": "#p", "fill": "url(#g)", "transform": "translate(20 30)"}),
             _el("use", {"href": "#p", "fill": "#123", "x": "10", "y": "50"}),
             _el("polygon", {"points": "10,10 90,10 50,90", "fill": "none", "stroke": "#abc"}),
             _el("polyline", {"points": "0,100 50,60 100,100", "stroke": "#fff", "fill": "none"}),
             _el("line", {"x1": "0", "y1": "0", "x2": "100", "y2": "100", "stroke": "#000"})]),
        _el("svg", {"viewBox": "0 0 50 50"},
            [_el("style", {}, [], ".a{fill:#f0f} #b{stroke:red}"),
             _el("rect", {"class": "a", "width": "40", "height": "40", "fill-rule": "evenodd"}),
             _el("path", {"id": "b", "d": "m5 5 h30 v30 h-30 z m5 5 h20 v20 h-20 z",
                          "fill-rule": "evenodd", "fill": "#333"}),
             _el("text", {"x": "5", "y": "45"}, [], "HELLO"),
             _el("clipPath", {"id": "c"}, [_el("rect", {"width": "10", "height": "10"})]),
             _el("image", {"href": "data:image/png;base64,AAAA", "width": "10", "height": "10"})]),
    ]  # fmt: skip


SEED_SVGS = _seed_svgs()
SVG_ATTRS = [
    "transform", "d", "points", "width", "height", "viewBox", "x", "y", "r", "rx", "ry", "cx",
    "cy", "x1", "y1", "x2", "y2", "stroke-width", "fill", "stroke", "style", "fill-rule", "href",
    "xlink:href", "class", "opacity", "fill-opacity", "visibility", "preserveAspectRatio",
    "font-size", "id", "display", "stroke-dasharray", "vector-effect",
]  # fmt: skip
SVG_VALUES = [
    "scale(1e200)", "scale(1e-200)", "scale(0)", "scale(-1 1)", "matrix(0 0 0 0 0 0)",
    "matrix(1e308 0 0 1e308 0 0)", "rotate(nan)", "rotate(1e308)", "translate(1e308,1e308)",
    "skewX(90)", "skewY(89.99999999)", "scale(1e200) scale(1e200)", "translate(nan)",
    "1e300in", "1e300", "-1e300", "1e999", "-1", "0", "", "1e-320", "100%", "50vh", "1em",
    "nan", "inf", "-inf", "Infinity", "0 0 0 0", "0 0 -10 10", "0 0 1e308 1e308",
    "0 0 1e-300 1e-300", "M0 0 A1e308 1e308 0 1 1 1 1", "M0 0 A0 0 0 1 1 10 10",
    "M 1e308 1e308 L -1e308 -1e308", "M0 0 Q", "M0,0 c junk", "M0 0 L" + " 1 1" * 3000,
    "M0 0" + " l1 1" * 20000, "M0 0 C" + " 1 2 3 4 5 6" * 5000, "0,0 1", "0,0 " * 10000,
    "url(#nope)", "url(#g)", "#zzzzzz", "rgb(300,-1,nan)", "hsl(1e308, 50%, 50%)", "none",
    "currentColor", "inherit", "fill:url(#x);stroke-width:1e999", "fill:#f00;" * 2000,
    "#p", "#self", "#", "http://example.com/x.svg#a", "file:///etc/passwd", "hidden",
    "collapse", "evenodd", "nonzero", "xMidYMid slice", "1e9", "1e12", "\x00", "\ud800",
]  # fmt: skip


_NUMS = ["1e300", "-1e300", "1e999", "-1", "0", "", "1e-320", "nan", "inf", "1e9", "1e12", "1e38"]
SVG_BY_ATTR = {
    "transform": [
        "scale(1e200)", "scale(1e-200)", "scale(0)", "scale(-1 1)", "matrix(0 0 0 0 0 0)",
        "matrix(1e308 0 0 1e308 0 0)", "rotate(nan)", "rotate(1e308)", "translate(1e308,1e308)",
        "skewX(90)", "skewY(89.99999999)", "scale(1e200) scale(1e200)", "translate(nan)",
        "scale(1e20)", "scale(1e-20)", "matrix(1 1 1 1 0 0)", "scale(1e154)", "rotate(45) " * 500,
    ],
    "length": ["1e300in", "1e300", "1e300cm", "1e-300mm", "0in", "-5pt", "100%", "50vh", "1em",
               "1e999", "1e38px", *_NUMS],
    "viewBox": ["0 0 0 0", "0 0 -10 10", "0 0 1e308 1e308", "0 0 1e-300 1e-300", "nan 0 1 1",
                "0 0 1e-12 1e12", "0,0,100", "1e308 1e308 1 1"],
    "d": ["M0 0 A1e308 1e308 0 1 1 1 1", "M0 0 A0 0 0 1 1 10 10", "M 1e308 1e308 L -1e308 -1e308",
          "M0 0 Q", "M0,0 c junk", "M0 0 L" + " 1 1" * 3000, "M0 0" + " l1 1" * 20000,
          "M0 0 C" + " 1 2 3 4 5 6" * 5000, "M0 0 A1e-300 1e-300 0 1 1 1e-300 0 Z",
          "M0 0 L1e-300 0 L0 1e-300 Z", "M0 0 L10 0 L10 10 Z" * 3000, "M0 0 h1e300 v1e300 z",
          "M0 0 L10 10 L0 10 Z M0 0 L10 10 L0 10 Z", "m0 0" * 5000, "M0 0 Z" * 5000],
    "points": ["0,0 1", "0,0 " * 10000, "0 0 1e308 0 0 1e308", "nan,nan 1,1 2,2", "0,0 10,0 10,10"],
    "paint": ["url(#nope)", "url(#g)", "#zzzzzz", "rgb(300,-1,nan)", "hsl(1e308, 50%, 50%)",
              "none", "currentColor", "inherit", "transparent", "rgba(0,0,0,0)", "#f00"],
    "style": ["fill:url(#x);stroke-width:1e999", "fill:#f00;" * 2000, "stroke-width:1e300",
              "fill:#f00;stroke:#0f0;stroke-width:1e999", "display:none", "visibility:hidden",
              "transform:scale(1e200)", "font-size:1e300px"],
    "href": ["#p", "#self", "#", "http://example.com/x.svg#a", "file:///etc/passwd", "#u0",
             "data:image/svg+xml;base64,PHN2Zy8+", "../../etc/passwd"],
}  # fmt: skip
_ATTR_GROUP = {
    "transform": "transform", "width": "length", "height": "length", "x": "length",
    "y": "length", "r": "length", "rx": "length", "ry": "length", "cx": "length",
    "cy": "length", "x1": "length", "y1": "length", "x2": "length", "y2": "length",
    "stroke-width": "length", "font-size": "length", "viewBox": "viewBox", "d": "d",
    "points": "points", "fill": "paint", "stroke": "paint", "style": "style", "href": "href",
    "xlink:href": "href",
}  # fmt: skip


def _all_els(el, out=None):
    out = [] if out is None else out
    out.append(el)
    for c in el[2]:
        _all_els(c, out)
    return out


@st.composite
def mutate_svg(draw, root):
    els = _all_els(root)
    el = els[draw(st.integers(0, len(els) - 1))]
    op = draw(
        st.sampled_from(["attr", "attr", "attr", "del_attr", "child", "remove", "wrap", "dup",
                         "use_chain", "use_cycle", "text", "tag"])
    )  # fmt: skip
    if op == "attr":
        name = draw(st.sampled_from(SVG_ATTRS))
        group = SVG_BY_ATTR.get(_ATTR_GROUP.get(name, ""), SVG_VALUES)
        el[1][name] = draw(
            st.sampled_from(group) | st.sampled_from(SVG_VALUES) | st.text(max_size=20)
        )
    elif op == "del_attr" and el[1]:
        del el[1][draw(st.sampled_from(sorted(el[1])))]
    elif op == "child":
        tag = draw(st.sampled_from(
            ["path", "rect", "circle", "text", "image", "use", "g", "symbol", "clipPath", "mask",
             "pattern", "marker", "foreignObject", "script", "style", "svg", "tspan", "switch",
             "a", "defs", "linearGradient", "unknown", "svg:path"]))  # fmt: skip
        attrs = {draw(st.sampled_from(SVG_ATTRS)): draw(st.sampled_from(SVG_VALUES))}
        if tag == "path":
            attrs["d"] = draw(
                st.sampled_from(
                    ["M0 0 L10 10 L0 10 Z", "M 1e308 1e308 L -1e308 -1e308", "M0,0 c junk"]
                )
            )
        text = draw(st.sampled_from([None, "x", "@import url(http://x/a.css);", "<![CDATA[x]]>"]))
        el[2].append(_el(tag, attrs, [], text))
    elif op == "remove" and el is not root:
        for parent in els:
            if el in parent[2]:
                parent[2].remove(el)
                break
    elif op == "wrap" and el is not root:
        depth = draw(st.sampled_from([2, 50, 250, 2000]))
        transform = draw(st.sampled_from(["scale(10)", "rotate(1)", "translate(1 1)", ""]))
        for parent in els:
            if el in parent[2]:
                i = parent[2].index(el)
                parent[2][i] = _el("__wrap__", {"depth": str(depth), "transform": transform}, [el])
                break
    elif op == "dup" and el is not root:
        for parent in els:
            if el in parent[2]:
                parent[2].extend([copy.deepcopy(el) for _ in range(draw(st.integers(1, 30)))])
                break
    elif op == "use_chain":
        levels, fan = draw(st.integers(1, 12)), draw(st.integers(1, 10))
        defs = [_el("rect", {"id": "u0", "width": "1", "height": "1", "fill": "#fff"})]
        for k in range(1, levels + 1):
            defs.append(
                _el(
                    "g",
                    {"id": f"u{k}"},
                    [_el("use", {"href": f"#u{k - 1}", "x": str(k)}) for _ in range(fan)],
                )
            )
        root[2].append(_el("defs", {}, defs))
        root[2].append(_el("use", {"href": f"#u{levels}"}))
    elif op == "use_cycle":
        el[1]["id"] = "self"
        el[2].append(_el("use", {"href": "#self"}))
    elif op == "text":
        el[3] = draw(st.sampled_from(["HELLO", "&amp;", "x" * 10000, "]]>", "\x0b"]))
    elif op == "tag":
        el[0] = draw(st.sampled_from(["g", "svg", "path", "x:path", "", "1", "use", "text"]))
    return root


def _xml_escape(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace('"', "&quot;")


def svg_text(el, *, raw: bool = False, ns: bool = True) -> str:
    tag, attrs, children, text = el
    if tag == "__wrap__":  # ``depth`` nested groups, written without recursion
        t = f' transform="{attrs["transform"]}"' if attrs.get("transform") else ""
        d = int(attrs["depth"]) if str(attrs.get("depth", "")).isdigit() else 1
        inner = "".join(svg_text(c, raw=raw, ns=False) for c in children)
        return f"<g{t}>" * d + inner + "</g>" * d
    a = "".join(f' {k}="{v if raw else _xml_escape(v)}"' for k, v in attrs.items())
    if ns:
        a = " " + SVG_NS + a
    inner = "".join(svg_text(c, raw=raw, ns=False) for c in children)
    if text:
        inner = (text if raw else _xml_escape(text)) + inner
    return f"<{tag}{a}>{inner}</{tag}>" if inner else f"<{tag}{a}/>"


PROLOGS = [
    "",
    '<?xml version="1.0" encoding="UTF-8"?>\n',
    '<?xml version="1.0" encoding="UTF-16"?>\n',
    '<?xml version="1.1"?>\n',
    '<!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">]>\n',
    '<!DOCTYPE svg [<!ENTITY x SYSTEM "file:///etc/passwd">]>\n',
    '<!DOCTYPE svg [<!ENTITY % p SYSTEM "http://example.com/p.dtd"> %p;]>\n',
    '<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd">\n',
    "<?xml-stylesheet href='http://example.com/s.css'?>\n",
    "\ufeff",
    "<!-- comment -->\n",
]


@st.composite
def svg_files(draw):
    root = copy.deepcopy(draw(st.sampled_from(SEED_SVGS)))
    for _ in range(draw(st.integers(0, 4))):
        root = draw(mutate_svg(root))
    prolog = draw(st.sampled_from(PROLOGS))
    body = svg_text(root, raw=draw(st.integers(0, 9)) == 0)
    if "ENTITY" in prolog and draw(st.booleans()):
        body = body.replace("</svg>", "<text>&b;&x;</text></svg>")
    text = prolog + body
    enc = "utf-16" if "UTF-16" in prolog else "utf-8"
    data = text.encode(enc, "surrogatepass")
    if draw(st.integers(0, 4)) == 0:
        data = draw(mutate_bytes(data))
    mode = draw(st.sampled_from(["outline", "fill"]))
    show = {
        "show": "svg",
        "drones": draw(st.integers(1, MAX_DRONES)),
        "timestep": 0.1,
        "formations": [
            {"name": "s", "at": 10.0, "hold": 1.0, "size": draw(st.sampled_from([10, 30, 30, 1e-3, 3000])),
             "shape": {"svg": "d.svg", "mode": mode}, "center": [0, 0, 20]}
        ],
        "land": 22.0,
    }  # fmt: skip
    return Files({"show.yaml": to_yaml(show).encode(), "d.svg": data}, ("d.svg", "show.yaml"))


@fuzz_settings(25)
@given(files=svg_files())
def test_fuzz_svg(runner, known_live, files):
    run_case(runner, "svg", files, ["compile", "show.yaml", "-o", "out.mcap", "-q"], {"out.mcap"})


# --------------------------------------------------------------------------- meshes


def _seed_meshes() -> dict[str, bytes]:
    """Small valid meshes in every text and binary format trimesh writes."""
    import trimesh

    meshes = {
        "box": trimesh.creation.box((1.0, 2.0, 3.0)),
        "ico": trimesh.creation.icosphere(subdivisions=1),
        "cyl": trimesh.creation.cylinder(radius=1.0, height=2.0, sections=8),
        "tri": trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False),
    }
    opened = trimesh.creation.box()
    opened.update_faces(np.arange(len(opened.faces)) > 1)
    meshes["open"] = opened
    out = {}
    for name, m in meshes.items():
        out[f"{name}.obj"] = m.export(file_type="obj").encode()
        out[f"{name}.off"] = m.export(file_type="off").encode()
        out[f"{name}.ply"] = m.export(file_type="ply", encoding="ascii")
        out[f"{name}_bin.ply"] = m.export(file_type="ply", encoding="binary")
        out[f"{name}.stl"] = m.export(file_type="stl_ascii").encode()
        out[f"{name}_bin.stl"] = m.export(file_type="stl")
        out[f"{name}.glb"] = m.export(file_type="glb")
    return out


SEED_MESHES = _seed_meshes()
NUMBERS = [b"nan", b"-nan", b"inf", b"-inf", b"1e308", b"-1e308", b"1e400", b"99999999999",
           b"-1", b"0", b"0x10", b"1.#INF", b"9" * 400, b"4294967295", b"2147483648", b"-0",
           b"1e-320", b"", b"x"]  # fmt: skip
MESH_LINES = [
    b"f 1 2 999999", b"f -1 -2 -3", b"f 0 0 0", b"f 1//1 2//2 3//3", b"f 1/2/3", b"v 1 2",
    b"v nan nan nan", b"v 1e308 1e308 1e308", b"vt 0 0", b"vn 0 0 0", b"usemtl x", b"mtllib ../../etc/passwd",
    b"mtllib x.mtl", b"o obj", b"g g", b"element vertex 2000000000", b"element face 999999999",
    b"property list uchar int vertex_indices", b"property list uint int vertex_indices",
    b"property double x", b"format binary_little_endian 1.0", b"format binary_big_endian 1.0",
    b"comment \xff\xfe", b"OFF", b"99999999 99999999 0", b"3 0 1 99999", b"255 0 1 2",
    b"facet normal nan 0 0", b"outer loop", b"vertex 1 2", b"endloop", b"endfacet", b"solid",
    b"endsolid", b"f " + b" ".join(str(i).encode() for i in range(1, 2000)),
]  # fmt: skip


@st.composite
def mutate_mesh(draw, name: str, data: bytes) -> bytes:
    binary = name.endswith((".glb", "_bin.stl", "_bin.ply"))
    op = draw(
        st.sampled_from(
            ["number", "line", "bytes", "count"] if not binary else ["bytes", "count", "glb"]
        )
    )
    if op == "number" and not binary:
        tokens = list(re.finditer(rb"-?\d+(?:\.\d+)?(?:e-?\d+)?", data))
        if tokens:
            for _ in range(draw(st.integers(1, 4))):
                m = tokens[draw(st.integers(0, len(tokens) - 1))]
                new = draw(st.sampled_from(NUMBERS))
                data = data[: m.start()] + new + data[m.end() :]
                tokens = list(re.finditer(rb"-?\d+(?:\.\d+)?(?:e-?\d+)?", data))
                if not tokens:
                    break
        return data
    if op == "line" and not binary:
        lines = data.split(b"\n")
        for _ in range(draw(st.integers(1, 3))):
            i = draw(st.integers(0, len(lines)))
            kind = draw(st.sampled_from(["insert", "delete", "dup", "replace"]))
            if kind == "insert" or not lines:
                lines.insert(i, draw(st.sampled_from(MESH_LINES)))
            elif kind == "delete":
                del lines[min(i, len(lines) - 1)]
            elif kind == "dup":
                j = min(i, len(lines) - 1)
                lines[j:j] = [lines[j]] * draw(st.integers(1, 500))
            else:
                lines[min(i, len(lines) - 1)] = draw(st.sampled_from(MESH_LINES))
        return b"\n".join(lines)
    if op == "count":
        if name.endswith("_bin.stl") and len(data) >= 84:
            count = draw(st.sampled_from([0, 1, 2**31, 2**32 - 1, 50_000_000, 1000]))
            return data[:80] + struct.pack("<I", count) + data[84:]
        m = re.search(rb"(element (?:vertex|face) )(\d+)", data)
        if m:
            new = draw(st.sampled_from([b"0", b"1", b"2000000000", b"99999999999999999999", b"-5"]))
            return data[: m.start(2)] + new + data[m.end(2) :]
    if op == "glb" and name.endswith(".glb") and len(data) > 20:
        return _mutate_glb(draw, data)
    return draw(mutate_bytes(data))


def _mutate_glb(draw, data: bytes) -> bytes:
    """Rewrite the glTF JSON chunk of a GLB with hostile counts, indices and node trees."""
    json_len = struct.unpack_from("<I", data, 12)[0]
    try:
        doc = json.loads(data[20 : 20 + json_len])
        assert isinstance(doc, dict)
    except (ValueError, UnicodeDecodeError, AssertionError):  # an earlier mutation broke it
        return draw(mutate_bytes(data))
    rest = data[20 + json_len :]
    op = draw(st.sampled_from(["accessor", "buffer", "nodes", "deep", "uri", "mode", "matrix"]))
    if op == "accessor" and doc.get("accessors"):
        acc = doc["accessors"][draw(st.integers(0, len(doc["accessors"]) - 1))]
        key = draw(
            st.sampled_from(["count", "byteOffset", "componentType", "type", "bufferView", "max"])
        )
        acc[key] = draw(st.sampled_from([0, -1, 2**31, 10**12, 5126, "VEC9", None, [1e308] * 3]))
    elif op == "buffer" and doc.get("bufferViews"):
        bv = doc["bufferViews"][0]
        bv[draw(st.sampled_from(["byteLength", "byteOffset", "byteStride", "buffer"]))] = draw(
            st.sampled_from([0, -1, 2**31, 10**12, 4, 7, 99])
        )
    elif op == "nodes":
        k = draw(st.sampled_from([10, 100, 800, 3000]))
        doc["nodes"] = [{"mesh": 0} for _ in range(k)]
        doc["scenes"] = [{"nodes": list(range(k))}]
        doc["scene"] = 0
    elif op == "deep":
        k = draw(st.sampled_from([50, 500, 5000]))
        doc["nodes"] = [{"children": [i + 1]} for i in range(k)] + [{"mesh": 0}]
        doc["scenes"] = [{"nodes": [0]}]
    elif op == "uri":
        for b in doc.get("buffers", []):
            b["uri"] = draw(st.sampled_from(["../../../etc/passwd", "/etc/passwd", "http://example.com/x.bin",
                                              "data:application/octet-stream;base64,AAAA", "x.bin"]))  # fmt: skip
    elif op == "mode":
        for m in doc.get("meshes", []):
            for p in m.get("primitives", []):
                p["mode"] = draw(st.sampled_from([0, 1, 3, 5, 6, 99]))
    elif op == "matrix":
        doc.setdefault("nodes", [{"mesh": 0}])[0]["matrix"] = draw(
            st.sampled_from([[1e308] * 16, [0.0] * 16, [float("nan")] * 16, [1] * 15]).map(list)
        )
    body = json.dumps(doc).encode()
    body += b" " * (-len(body) % 4)
    total = 12 + 8 + len(body) + len(rest)
    return data[:4] + struct.pack("<I", struct.unpack_from("<I", data, 4)[0]) + struct.pack("<I", total) + struct.pack("<I", len(body)) + data[16:20] + body + rest  # fmt: skip


@st.composite
def mesh_files(draw):
    name = draw(st.sampled_from(sorted(SEED_MESHES)))
    data = SEED_MESHES[name]
    for _ in range(draw(st.integers(1, 2))):
        data = draw(mutate_mesh(name, data))
    ext = name.rsplit(".", 1)[1]
    fill = draw(st.sampled_from(["surface", "volume"]))
    show = {
        "show": "mesh",
        "drones": draw(st.integers(1, MAX_DRONES)),
        "timestep": 0.1,
        "formations": [
            {"name": "m", "at": 10.0, "hold": 1.0, "size": 10,
             "shape": {"mesh": f"m.{ext}", "fill": fill}, "center": [0, 0, 20]}
        ],
        "land": 22.0,
    }  # fmt: skip
    return Files({"show.yaml": to_yaml(show).encode(), f"m.{ext}": data}, (f"m.{ext}", "show.yaml"))


@fuzz_settings(25)
@given(files=mesh_files())
def test_fuzz_mesh(runner, known_live, files):
    run_case(runner, "mesh", files, ["compile", "show.yaml", "-o", "out.mcap", "-q"], {"out.mcap"})


# --------------------------------------------------------------------------- MCAP files

MCAP_SHOW = """\
show: mini
drones: 4
timestep: 0.1
export_rate: 5.0
home: {spacing: 3.0}
formations:
  - name: ring
    at: 8.0
    hold: 1.0
    shape: {circle: {radius: 5}}
    center: [0, 0, 10]
    color: "#ff2000"
  - name: logo
    at: 16.0
    shape: {svg: logo.svg}
    size: 12
    center: [0, 0, 12]
land: 26.0
"""


_BASE: dict = {}


def base_mcap() -> dict:
    """The tiny show compiled once (in this process) and read back into plain records."""
    if _BASE:
        return _BASE
    from mcap.reader import make_reader

    from showc.export import write_mcap
    from showc.pipeline import compile_show

    with tempfile.TemporaryDirectory() as d:
        (Path(d) / "mini.yaml").write_text(MCAP_SHOW)
        shutil.copy(SHOWS / "logo.svg", d)
        write_mcap(Path(d) / "mini.mcap", compile_show(Path(d) / "mini.yaml"))
        data = (Path(d) / "mini.mcap").read_bytes()
    reader = make_reader(io.BytesIO(data))
    summary = reader.get_summary()
    _BASE.update(
        data=data,
        profile=reader.get_header().profile,
        schemas={s.id: (s.name, s.encoding, bytes(s.data)) for s in summary.schemas.values()},
        channels={
            c.id: (c.topic, c.message_encoding, c.schema_id, dict(c.metadata))
            for c in summary.channels.values()
        },
        messages=[
            [c.id, m.log_time, m.publish_time, m.sequence, bytes(m.data)]
            for _s, c, m in reader.iter_messages(log_time_order=True)
        ],
        metadata=[[m.name, dict(m.metadata)] for m in reader.iter_metadata()],
        attachments=[
            [a.name, a.media_type, a.log_time, a.create_time, bytes(a.data)]
            for a in reader.iter_attachments()
        ],
    )
    return _BASE


def _pointcloud_class():
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    base = base_mcap()
    sid = next(i for i, s in base["schemas"].items() if s[0] == "foxglove.PointCloud")
    fds = descriptor_pb2.FileDescriptorSet.FromString(base["schemas"][sid][2])
    pool = descriptor_pool.DescriptorPool()
    for fd in fds.file:
        pool.Add(fd)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName("foxglove.PointCloud"))


def write_records(
    model: dict,
    *,
    crcs: bool = True,
    compression: str = "zstd",
    chunked: bool = True,
    statistics: bool = True,
) -> bytes:
    from mcap.writer import CompressionType, Writer

    buf = io.BytesIO()
    w = Writer(
        buf,
        chunk_size=1 << 20,
        compression={"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}[compression],
        use_chunking=chunked,
        enable_crcs=crcs,
        enable_data_crcs=crcs,
        use_statistics=statistics,
    )  # fmt: skip
    w.start(profile=model["profile"], library="fuzz")
    sids = {old: w.register_schema(n, e, d) for old, (n, e, d) in model["schemas"].items()}
    cids = {
        old: w.register_channel(topic, enc, sids.get(sid, 0), meta)
        for old, (topic, enc, sid, meta) in model["channels"].items()
    }
    for cid, log, pub, seq, data in model["messages"]:
        w.add_message(cids.get(cid, cid), log, data, pub, seq)
    for name, meta in model["metadata"]:
        w.add_metadata(name, meta)
    for name, media, log, create, data in model["attachments"]:
        w.add_attachment(create, log, name, media, data)
    w.finish()
    return buf.getvalue()


META_VALUES = [
    "", "NaN", "nan", "Infinity", "-Infinity", "1e309", "-1", "0", "0.0", "1e-300", "1e9",
    "99999999999999999999", "1" * 5000, "0x10", "x" * 100_000, "null", "true", "[]", "{}",
    '{"a":', "[1, 2]", '"str"', "1.5", "2", "100000", "\x1b[2J\x07", "\u202e", "$\\frac{1}$",
    '[{"name": "a", "at": 1e308, "hold": -1}]', '{"spacing": -1, "origin": [1]}',
    '[{"check": "x", "message": "\\u001b[31m", "drones": [1e30], "time": "nan"}]',
    '[{"check": "$\\\\frac{1}$", "message": "m", "drones": [-1, 99999999999]}]',
    '[{"check": "c", "drones": ' + str(list(range(50000))) + "}]",
    '{"floor": 0, "ceiling": 1e308, "polygon": [[0, 0], [1, 1]]}',
    '{"floor": 0, "ceiling": 10, "polygon": ' + str([[i % 7, i % 5] for i in range(20000)]) + "}",
    '{"floor": "nan"}', "[" * 5000 + "]" * 5000,
]  # fmt: skip
ATT_NAMES = [
    ".git/config", ".git/hooks/pre-commit", ".bashrc", "../escape.yaml", "/tmp/abs.yaml",
    "a\x00b", "a/../../b", "", ".", "..", "dir/", "x" * 300, "mini.yaml", "logo.svg",
    "sub/dir/deep.svg", "C:evil", "a\\b", "\x1b[31m.yaml", "con", ".showc",
    "a/.hidden/b", "Makefile", ".envrc", "node_modules/.bin/x",
]  # fmt: skip


def _npz(arrays: dict, *, pickle: bool = False) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for k, v in arrays.items():
            with z.open(f"{k}.npy", "w") as f:
                np.lib.format.write_array(f, np.asanyarray(v), allow_pickle=pickle)
    return buf.getvalue()


def _npy_header(shape: tuple, descr: str = "<f8") -> bytes:
    head = repr({"descr": descr, "fortran_order": False, "shape": shape}).encode()
    head += b" " * (-(len(head) + 11) % 64) + b"\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(head)) + head


def _zip_raw(members: list[tuple[str, bytes, int]]) -> bytes:
    """A zip whose members are raw deflate streams with the stated uncompressed size."""
    local, central, off = b"", b"", 0
    for name, comp, usize in members:
        n = name.encode()
        head = struct.pack("<4sHHHHHIIIHH", b"PK\x03\x04", 20, 0, 8, 0, 0x21, 0, len(comp), usize, len(n), 0) + n  # fmt: skip
        central += struct.pack("<4sHHHHHHIIIHHHHHII", b"PK\x01\x02", 20, 20, 0, 8, 0, 0x21, 0, len(comp), usize, len(n), 0, 0, 0, 0, 0, off) + n  # fmt: skip
        local += head + comp
        off += len(head) + len(comp)
    end = struct.pack(
        "<4sHHHHIIH", b"PK\x05\x06", 0, 0, len(members), len(members), len(central), off, 0
    )
    return local + central + end


_BOMB: dict = {}


def deflate_bomb(member: str, shape: tuple, gib: float) -> bytes:
    """An NPZ member of ``gib`` GiB of zeros in a few MB (repeated full-flush deflate blocks)."""
    key = (member, shape, gib)
    if key not in _BOMB:
        block = b"\0" * (1 << 24)
        c = zlib.compressobj(9, zlib.DEFLATED, -15)
        head = _npy_header(shape)
        first = c.compress(head) + c.flush(zlib.Z_FULL_FLUSH)
        rep = c.compress(block) + c.flush(zlib.Z_FULL_FLUSH)
        k = int(gib * 64)
        _BOMB[key] = _zip_raw([(member, first + rep * k + c.flush(), len(head) + k * len(block))])
    return _BOMB[key]


def _plan_arrays() -> dict:
    from showc.export import PLAN_ATTACHMENT

    base = base_mcap()
    data = next(a[4] for a in base["attachments"] if a[0] == PLAN_ATTACHMENT)
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


@st.composite
def hostile_plan(draw) -> bytes:
    arrays = {k: v.copy() for k, v in _plan_arrays().items()}
    op = draw(st.sampled_from(["times", "positions", "colors", "labels", "missing", "extra",
                               "many", "pickle", "lying", "bomb", "junk", "empty"]))  # fmt: skip
    k, n = arrays["positions"].shape[:2]
    if op == "times":
        t = arrays["times"].astype(float)
        choice = draw(st.sampled_from(["nan", "reverse", "huge", "short", "neg", "dup", "int"]))
        t = {"nan": np.where(np.arange(k) == 1, np.nan, t), "reverse": t[::-1], "huge": t * 1e300,
             "short": t[:-1], "neg": t - 100, "dup": np.zeros_like(t), "int": t.astype(np.int64)}[choice]  # fmt: skip
        arrays["times"] = t
    elif op == "positions":
        p = arrays["positions"]
        choice = draw(st.sampled_from(["nan", "shape", "dtype", "huge", "2d", "drones"]))
        arrays["positions"] = {
            "nan": np.where(np.arange(p.size).reshape(p.shape) == 0, np.nan, p),
            "shape": p[:, :, :2], "dtype": p.astype(np.complex128), "huge": p * 1e300,
            "2d": p.reshape(k, -1), "drones": np.concatenate([p, p], axis=1),
        }[choice]  # fmt: skip
    elif op == "colors":
        arrays["colors"] = draw(
            st.sampled_from(
                [arrays["colors"][:, :, :3], arrays["colors"].astype(float) * 1e9, np.zeros((1,))]
            )
        )
    elif op == "labels":
        arrays["labels"] = draw(
            st.sampled_from(
                [
                    np.array(["\x1b[2J"] * k),
                    np.array([b"x"] * k),
                    np.arange(k),
                    np.array(["a"] * (k + 3)),
                    np.array("x"),
                ]
            )
        )
    elif op == "missing":
        del arrays[draw(st.sampled_from(sorted(arrays)))]
    elif op == "extra":
        arrays["extra"] = np.zeros(10)
    elif op == "many":
        m = draw(st.sampled_from([1000, 100_000]))
        arrays["times"] = np.linspace(0, float(arrays["times"][-1]), m)
        arrays["positions"] = np.repeat(arrays["positions"][:1], m, axis=0)
        arrays["colors"] = np.repeat(arrays["colors"][:1], m, axis=0)
        arrays["labels"] = np.array(["home"] * m)
    elif op == "pickle":
        arrays["labels"] = np.array([{"a": 1}] * k, dtype=object)
        return _npz(arrays, pickle=True)
    elif op == "lying":
        member = draw(st.sampled_from(["times", "positions", "labels"]))
        shape = draw(st.sampled_from([(10**10,), (10**6, n, 3), (2**62,), (-1,)]))
        raw = _npy_header(shape) + b"\0" * 64
        return _zip_raw([(f"{member}.npy", zlib.compress(raw)[2:-4], len(raw))])
    elif op == "bomb":
        gib = float(os.environ.get("SHOWC_FUZZ_BOMB_GIB", "1.5"))
        count = int(gib * 2**30 / 8)
        return deflate_bomb("times.npy", (count,), gib)
    elif op == "junk":
        return draw(st.binary(max_size=300))
    elif op == "empty":
        return b""
    return _npz(arrays)


FLOATS32 = [float("nan"), float("inf"), -float("inf"), 3e38, -3e38, 1e-45, -3.0, 0.0, 1e6]


@st.composite
def mutate_mcap_model(draw, model: dict) -> dict:
    from showc.export import FLIGHTPLAN_MEDIA_TYPE, METADATA_NAME

    op = draw(st.sampled_from(
        ["meta", "meta", "meta", "meta_del", "meta_add", "meta_dup", "att_name", "att_name",
         "att_data", "att_media", "att_del", "att_many", "plan", "plan", "frame_value",
         "frame_drop", "frame_dup", "frame_time", "frame_len", "frame_layout", "topic",
         "schema", "encoding", "extra_channel"]))  # fmt: skip
    meta = next((m for m in model["metadata"] if m[0] == METADATA_NAME), None)
    msgs = model["messages"]
    drone_ch = next((i for i, c in model["channels"].items() if c[0] == "/drones"), None)
    if drone_ch is None:  # renamed by an earlier mutation
        drone_ch = min(model["channels"])
    frames = [m for m in msgs if m[0] == drone_ch]
    if op.startswith(("frame_value", "frame_len", "frame_layout")) and not _decoded_frames(
        model, frames
    ):
        op = "frame_drop"
    if op == "meta" and meta:
        key = draw(st.sampled_from(sorted(meta[1])))
        meta[1][key] = draw(st.sampled_from(META_VALUES) | st.text(max_size=20))
    elif op == "meta_del" and meta:
        del meta[1][draw(st.sampled_from(sorted(meta[1])))]
    elif op == "meta_add" and meta:
        meta[1][draw(st.sampled_from(["limits.bogus", "controller.x", "\x1b", "", "a" * 1000]))] = (
            "1"
        )
    elif op == "meta_dup" and meta:
        other = copy.deepcopy(meta)
        other[1]["drones"] = draw(st.sampled_from(["1", "8", "100000"]))
        model["metadata"].insert(draw(st.integers(0, 1)), other)
    elif op == "att_name":
        real = [a for a in model["attachments"] if a[1] != FLIGHTPLAN_MEDIA_TYPE]
        if real:
            real[draw(st.integers(0, len(real) - 1))][0] = draw(st.sampled_from(ATT_NAMES))
        if meta and draw(st.booleans()) and real:
            meta[1]["source_file"] = real[0][0]
    elif op == "att_data":
        a = model["attachments"][draw(st.integers(0, len(model["attachments"]) - 1))]
        a[4] = draw(
            st.sampled_from([b"", b"\x00" * 100, b"show: x\n", os.urandom(64), b"x" * 100_000])
        )
    elif op == "att_media":
        a = model["attachments"][draw(st.integers(0, len(model["attachments"]) - 1))]
        a[1] = draw(st.sampled_from([FLIGHTPLAN_MEDIA_TYPE, "", "text/html", "\x00"]))
    elif op == "att_del":
        del model["attachments"][draw(st.integers(0, len(model["attachments"]) - 1))]
    elif op == "att_many":
        model["attachments"] += [
            [f"f{i}.svg", "image/svg+xml", 0, 0, b"<svg/>"]
            for i in range(draw(st.sampled_from([10, 2000])))
        ]
    elif op == "plan":
        for a in model["attachments"]:
            if a[1] == FLIGHTPLAN_MEDIA_TYPE:
                a[4] = draw(hostile_plan())
    elif op == "frame_value" and frames:
        cls = _pointcloud_class()
        m = frames[draw(st.integers(0, len(frames) - 1))]
        pc = cls.FromString(m[4])
        arr = bytearray(pc.data)
        for _ in range(draw(st.integers(1, 4))):
            i = draw(st.integers(0, max(0, len(arr) // 16 - 1)))
            comp = draw(st.integers(0, 2))
            struct.pack_into("<f", arr, i * 16 + comp * 4, draw(st.sampled_from(FLOATS32)))
        pc.data = bytes(arr)
        m[4] = pc.SerializeToString()
    elif op == "frame_drop" and frames:
        msgs.remove(frames[draw(st.integers(0, len(frames) - 1))])
    elif op == "frame_dup" and frames:
        m = frames[draw(st.integers(0, len(frames) - 1))]
        msgs.insert(msgs.index(m), list(m))
    elif op == "frame_time" and frames:
        m = frames[draw(st.integers(0, len(frames) - 1))]
        m[1] = m[2] = draw(
            st.sampled_from([0, 1, 2**63 - 1, 2**62, m[1] + 1, m[1] - 10**8, 10**18])
        )
    elif op == "frame_len" and frames:
        cls = _pointcloud_class()
        m = frames[draw(st.integers(0, len(frames) - 1))]
        pc = cls.FromString(m[4])
        pc.data = draw(
            st.sampled_from(
                [pc.data[:-16], pc.data + pc.data[:16], b"", pc.data[:-1], pc.data * 100]
            )
        )
        m[4] = pc.SerializeToString()
    elif op == "frame_layout" and frames:
        cls = _pointcloud_class()
        idx = draw(st.integers(0, len(frames) - 1))
        for m in frames[idx : idx + draw(st.sampled_from([1, len(frames)]))]:
            pc = cls.FromString(m[4])
            choice = draw(st.sampled_from(["stride", "offset", "name", "drop", "type"]))
            if choice == "stride":
                pc.point_stride = draw(st.sampled_from([0, 1, 12, 17, 2**31 - 1]))
            elif choice == "offset":
                pc.fields[0].offset = draw(st.sampled_from([4, 13, 2**31 - 1]))
            elif choice == "name":
                pc.fields[0].name = draw(st.sampled_from(["q", "\x1b", "z"]))
            elif choice == "drop":
                del pc.fields[-1]
            else:
                pc.fields[0].type = 8
            m[4] = pc.SerializeToString()
    elif op == "topic":
        t, e, s, md = model["channels"][drone_ch]
        model["channels"][drone_ch] = (draw(st.sampled_from(["/other", "", "/drones/"])), e, s, md)
    elif op == "schema":
        sid = next(iter(model["schemas"]))
        n, e, d = model["schemas"][sid]
        model["schemas"][sid] = (n, e, draw(st.sampled_from([b"", b"\x00junk", d[: len(d) // 2]])))
    elif op == "encoding":
        t, e, s, md = model["channels"][drone_ch]
        model["channels"][drone_ch] = (t, draw(st.sampled_from(["json", "cdr", ""])), s, md)
    elif op == "extra_channel":
        t, e, s, md = model["channels"][drone_ch]
        new = max(model["channels"]) + 1
        model["channels"][new] = (t, e, s, md)
        if frames:
            f0 = frames[0]
            msgs.append([new, f0[1], f0[2], 0, f0[4]])
    msgs.sort(key=lambda m: m[1])
    return model


def _decoded_frames(model: dict, frames: list) -> bool:
    """Whether the chosen frames still hold PointClouds (an earlier mutation may differ)."""
    from google.protobuf.message import DecodeError

    cls = _pointcloud_class()
    try:
        for m in frames[:1]:
            cls.FromString(m[4])
    except DecodeError:
        return False
    return True


@st.composite
def mcap_files(draw):
    base = base_mcap()
    kind = draw(st.sampled_from(["rewrite", "rewrite", "rewrite", "bytes", "truncate", "nocrc"]))
    if kind == "bytes":
        data = draw(mutate_bytes(base["data"]))
    elif kind == "truncate":
        data = base["data"][: draw(st.integers(0, len(base["data"])))]
    else:
        model = copy.deepcopy({k: v for k, v in base.items() if k != "data"})
        for _ in range(draw(st.integers(0 if kind == "nocrc" else 1, 3))):
            model = draw(mutate_mcap_model(model))
        data = write_records(
            model,
            crcs=kind != "nocrc",
            compression=draw(st.sampled_from(["zstd", "lz4", "none"])),
            chunked=draw(st.booleans()),
            statistics=draw(st.integers(0, 3)) > 0,
        )
        if kind == "nocrc":
            data = draw(mutate_bytes(data, max_ops=2))
    return Files({"x.mcap": data}, ("x.mcap",))


MCAP_COMMANDS = {
    "check": (["check", "x.mcap", "-q"], set(), None),
    "json": (["check", "x.mcap", "--json", "-q"], set(), None),
    "junit": (["check", "x.mcap", "--junit", "r.xml", "-q"], {"r.xml"}, None),
    "plot": (["check", "x.mcap", "--plot", "p.png", "-q"], {"p.png"}, None),
    "export": (["export", "x.mcap", "--csv", "csv", "--npz", "o.npz"], {"csv/", "o.npz"}, None),
    "extract": (["export", "x.mcap", "--extract", "ex"], {"ex/"}, "ex"),
}
MCAP_CMDS = ["check", "check", "json", "junit", "export", "extract", "extract", "plot"]


@fuzz_settings(30)
@given(files=mcap_files(), cmd=st.sampled_from(MCAP_CMDS))
def test_fuzz_mcap(runner, known_live, files, cmd):
    argv, allowed, extract = MCAP_COMMANDS[cmd]
    run_case(runner, "mcap", files, argv, allowed, extract_dir=extract)


# --------------------------------------------------------------------------- arguments

ARG_TARGETS = [
    "show.yaml", "logo.svg", "x.mcap", "out.mcap", "r.xml", "p.png", "p.html", "p.svg",
    "o.npz", "csv", ".", "..", "/dev/null", "sub/dir/o.mcap", "", "-", ".hidden", "ex",
    "show.yaml/", "x.mcap.tmp", "con", "a\x1bb", "nope/",
]  # fmt: skip
ARG_INPUTS = ["show.yaml", "x.mcap", "logo.svg", "missing.yaml", ".", "", "csv"]


@st.composite
def cli_args(draw) -> tuple[list[str], set[str], set[str]]:
    """(argv, outputs it may write, inputs it reads) for compile / check / export."""
    cmd = draw(st.sampled_from(["compile", "check", "export"]))
    target = st.sampled_from(ARG_TARGETS)
    if cmd == "compile":
        src = draw(st.sampled_from(["show.yaml", *ARG_INPUTS]))
        argv, outs = ["compile", src, "-q"], set()
        if draw(st.booleans()):
            t = draw(target)
            argv += ["-o", t]
            outs.add(t)
        else:
            try:
                outs.add(str(Path(src).with_suffix(".mcap")))
            except ValueError:  # "" or "."
                pass
        srcs = [src]
    elif cmd == "check":
        srcs = draw(st.lists(st.sampled_from(ARG_INPUTS), min_size=1, max_size=3))
        argv, outs = ["check", *srcs, "-q"], set()
        for flag in draw(
            st.lists(st.sampled_from(["--json", "--junit", "--plot"]), max_size=2, unique=True)
        ):
            if flag == "--json":
                argv.append(flag)
            else:
                t = draw(target)
                argv += [flag, t]
                outs.add(t)
    else:
        src = draw(st.sampled_from(["x.mcap", "show.yaml", *ARG_INPUTS]))
        argv, outs, srcs = ["export", src], set(), [src]
        for flag in draw(
            st.lists(
                st.sampled_from(["--csv", "--npz", "--extract"]),
                min_size=1,
                max_size=2,
                unique=True,
            )
        ):
            t = draw(target)
            argv += [flag, t]
            outs.add(t.rstrip("/") + "/" if flag in ("--csv", "--extract") else t)
    inputs = {f for f in srcs if f in ("show.yaml", "x.mcap")}
    if "show.yaml" in inputs:
        inputs.add("logo.svg")
    return argv, outs, inputs


@fuzz_settings(20)
@given(args=cli_args())
def test_fuzz_cli_arguments(runner, known_live, args):
    """Output paths onto inputs, folders, devices, odd names: never destroy an input."""
    argv, outs, inputs = args
    files = Files(
        {"show.yaml": MCAP_SHOW.encode(), "logo.svg": SHOW_ASSETS["logo.svg"], "x.mcap": base_mcap()["data"]},
        (),
    )  # fmt: skip
    allowed = {os.path.normpath(o) for o in outs if o} | {
        os.path.normpath(o) + "/" for o in outs if o
    }
    if "./" in allowed or "../" in allowed:
        allowed.add("*")  # a folder output that is the example's own folder
    if "compile" in argv and ("-o" not in argv or "" in outs):  # -o "" means no -o
        allowed.add("show.mcap")
    run_case(runner, "cli", files, argv, allowed, inputs=inputs)


# --------------------------------------------------------------------------- known cases


def known_cases() -> list[Path]:
    return sorted(p.parent for p in DATA.glob("*/case.json")) if DATA.exists() else []


def plan_bomb_mcap() -> bytes:
    """The tiny show's MCAP with a flight plan whose ``times`` member inflates to 0.75 GiB."""
    from showc.export import FLIGHTPLAN_MEDIA_TYPE

    model = copy.deepcopy({k: v for k, v in base_mcap().items() if k != "data"})
    for a in model["attachments"]:
        if a[1] == FLIGHTPLAN_MEDIA_TYPE:
            a[4] = deflate_bomb("times.npy", (int(0.75 * 2**30 / 8),), 0.75)
    return write_records(model)


def long_flow_list_yaml() -> bytes:
    """A 750 kB show: an unknown key holding a flow list of 250,000 ones."""
    return ("show: x\njunk: [" + ", ".join(["1"] * 250_000) + "]\n").encode()


def plan_100k_keyframes_mcap() -> bytes:
    """The tiny show's MCAP with a 100,000-keyframe flight plan (0.6 MB)."""
    from showc.export import FLIGHTPLAN_MEDIA_TYPE

    model = copy.deepcopy({k: v for k, v in base_mcap().items() if k != "data"})
    arrays = _plan_arrays()
    k = 100_000
    arrays["times"] = np.linspace(0.0, float(arrays["times"][-1]), k)
    arrays["positions"] = np.repeat(arrays["positions"][:1], k, axis=0)
    arrays["colors"] = np.repeat(arrays["colors"][:1], k, axis=0)
    arrays["labels"] = np.array(["home"] * k)
    for a in model["attachments"]:
        if a[1] == FLIGHTPLAN_MEDIA_TYPE:
            a[4] = _npz(arrays)
    return write_records(model)


GENERATED = {
    "plan_bomb_mcap": plan_bomb_mcap,
    "long_flow_list_yaml": long_flow_list_yaml,
    "plan_100k_keyframes_mcap": plan_100k_keyframes_mcap,
}  # inputs too big to keep in the repository


def _load_case(folder: Path) -> tuple[dict, dict[str, bytes]]:
    case = json.loads((folder / "case.json").read_text())
    files = {name: GENERATED[gen]() for name, gen in case.get("generate", {}).items()}
    for p in sorted((folder / "in").rglob("*")):
        if p.is_file():
            files[str(p.relative_to(folder / "in"))] = p.read_bytes()
    return case, files


_KNOWN_RUNS: dict[str, tuple[Run, list[str], dict]] = {}


def _run_known(runner: Runner, folder: Path) -> tuple[Run, list[str], dict]:
    """Run one saved case (once per session: the campaign and its test share the result)."""
    if folder.name in _KNOWN_RUNS:
        return _KNOWN_RUNS[folder.name]
    case, files = _load_case(folder)
    d = _work_dir()
    try:
        for name, data in files.items():
            p = d / name
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data)
        run = runner.run(case["argv"], d, timeout=float(case.get("timeout", TIMEOUT)))
        rss = int(case.get("rss_mb", RSS_BOUND >> 20)) << 20
        probs = problems(run, allowed_outputs=set(case.get("allowed", [])), rss_bound=rss)
        if case.get("extract_dir") and run.rc == 0:
            probs += extract_problems(run, case["extract_dir"])
        _KNOWN_RUNS[folder.name] = (run, probs, case)
        return run, probs, case
    finally:
        shutil.rmtree(d, ignore_errors=True)


def _any_command(sig: str) -> str:
    """``family|command|rest`` -> ``family|rest``: the same fault reached by another command."""
    parts = sig.split("|")
    return "|".join(parts[:1] + parts[2:])


def _tolerated(sig: str) -> bool:
    return _any_command(sig) in {_any_command(k) for k in _TOLERATED} or any(
        re.search(p, sig) for p in _TOLERATED_PATTERNS
    )


_TOLERATED_PATTERNS: list[str] = []


@pytest.fixture(scope="module")
def known_live(runner):
    """Run every known reproducer once; while one still fails, tolerate its exact signature
    (and the patterns its case.json lists for failures that move, such as timeouts)."""
    live = {}
    for folder in known_cases():
        run, probs, case = _run_known(runner, folder)
        if probs and case.get("known"):
            sig = f"{case['family']}|{signature(run, probs)}"
            live[sig] = folder.name
            _TOLERATED_PATTERNS.extend(case.get("tolerate", []))
    _TOLERATED.update(live)
    yield live
    _TOLERATED.clear()
    _TOLERATED_PATTERNS.clear()


def _known_param(folder: Path):
    case = json.loads((folder / "case.json").read_text())
    marks = []
    if case.get("known"):
        marks.append(pytest.mark.xfail(strict=True, reason=case["known"]))
    return pytest.param(folder, id=folder.name, marks=marks)


@pytest.mark.parametrize("folder", [_known_param(f) for f in known_cases()])
def test_fuzz_reproducer(runner, folder):
    """Each saved reproducer: no traceback, exit 0/1/2, bounded time and memory."""
    run, probs, _case = _run_known(runner, folder)
    assert not probs, f"{'; '.join(probs)}\n{run.describe()}"


def test_runner_catches_what_it_must(runner, tmp_path):
    """The harness itself: a timeout, the memory limit, a traceback and leftovers are reported."""
    from tests.fuzz_support import MEM_HEADROOM, TINY_SHOW

    (tmp_path / "show.yaml").write_text(TINY_SHOW)
    fine = runner.run(["check", "show.yaml", "-q"], tmp_path)
    assert fine.rc == 0 and problems(fine) == [], fine.describe()
    slow = runner.run(["compile", "show.yaml", "-o", "o.mcap"], tmp_path, timeout=0.05)
    assert slow.timed_out and problems(slow)[0].startswith("timeout:"), slow.describe()
    starved = runner.run(["__alloc__", str(MEM_HEADROOM + (64 << 20))], tmp_path)
    assert starved.rc == 1 and any(p.startswith("oom:") for p in problems(starved)), (
        starved.describe()
    )
    fed = runner.run(["__alloc__", str(MEM_HEADROOM // 2)], tmp_path)
    assert fed.rc == 0 and fed.maxrss > MEM_HEADROOM // 2, fed.describe()
    crash = Run(("check",), "/", 1, None, False, 0.1, 1 << 20, None, None, "", 'Traceback (most recent call last):\n  File "/a/showc/x.py", line 1, in f\nValueError: v\n')  # fmt: skip
    assert [p.split(":")[0] for p in problems(crash)] == ["traceback"]
    assert signature(crash, problems(crash)) == "check|traceback|ValueError|x.py:f"
    left = Run(("check",), "/", 2, None, False, 0.1, 1 << 20, None, None, "", "", frozenset(), frozenset({".o.mcap.1234.tmp"}))  # fmt: skip
    assert [p.split(":")[0] for p in problems(left)] == ["temp-files", "partial-output"]


def test_exec_mode_matches_fork_mode(runner, tmp_path):
    """`python -m showc.cli` itself gives what the forked children give (one hostile case)."""
    (tmp_path / "show.yaml").write_bytes(b"show: x\ndrones: [1\n")
    forked = runner.run(["check", "show.yaml"], tmp_path)
    with Runner(exec_mode=True) as real:
        execd = real.run(["check", "show.yaml"], tmp_path)
    assert (forked.rc, forked.stdout, forked.stderr) == (execd.rc, execd.stdout, execd.stderr)
    assert execd.rc == 2 and problems(execd) == []
