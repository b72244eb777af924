"""Show-file validation: every error names FILE:LINE:COL and the key path."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from showc.parse import load_show, parse_color
from showc.show import InputError

SHOWS = Path(__file__).resolve().parents[1] / "shows"

GOOD = """\
show: t
drones: 9
formations:
  - name: ring
    at: 10
    hold: 2
    shape: {circle: {radius: 10}, plane: xy}
    center: [0, 0, 20]
    color: "#ff8000"
  - name: pic
    at: 25
    shape: {svg: a.svg, plane: xz, mode: fill}
    size: 20
land: 40
"""


def write(tmp_path: Path, text: str, name: str = "show.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    (tmp_path / "a.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg"/>')
    return p


def error_of(path: Path) -> str:
    with pytest.raises(InputError) as e:
        load_show(path)
    return str(e.value)


def test_hello_parses_with_defaults():
    show = load_show(SHOWS / "hello.yaml")
    assert show.name == "hello"
    assert show.drones == 64
    assert show.limits.min_separation == 1.5
    assert show.controller.k1 == 0.85 and show.controller.rho_min is None
    assert [f.name for f in show.formations] == ["ring", "globe", "wall"]
    assert show.formations[0].color == (255, 32, 0)
    assert show.formations[0].shape.kind == "circle"
    assert show.formations[0].shape.params == {"radius": 20}
    assert show.path == (SHOWS / "hello.yaml").resolve()


def test_good_show_resolves_assets(tmp_path):
    show = load_show(write(tmp_path, GOOD))
    spec = show.formations[1].shape
    assert spec.kind == "svg" and spec.mode == "fill" and spec.plane == "xz"
    assert spec.params["path"] == (tmp_path / "a.svg").resolve()
    assert show.assets == ((tmp_path / "a.svg").resolve(),)
    # The shapes stage can still point at the exact param in the file.
    assert show.formations[0].shape.loc("radius").line == 7


@pytest.mark.parametrize(
    ("old", "new", "expect"),
    [
        # a mistyped key, with a suggestion
        (
            "    hold: 2",
            "    hodl: 2",
            r"show\.yaml:6:5: formations\[0\]\.hodl: unknown key 'hodl'.*'hold'",
        ),
        # a bad value
        (
            "plane: xy}",
            "plane: ab}",
            r"show\.yaml:7:\d+: formations\[0\]\.shape\.plane: plane must be",
        ),
        (
            "drones: 9",
            "drones: nine",
            r"show\.yaml:2:9: drones: should be a valid integer, got 'nine'",
        ),
        ("drones: 9", "drones: 0", r"show\.yaml:2:9: drones: .*greater than or equal to 1"),
        (
            'color: "#ff8000"',
            "color: orange",
            r"show\.yaml:9:12: formations\[0\]\.color: colour should be '#rgb', '#rrggbb' "
            r"or \[r, g, b\] with whole numbers 0-255, got 'orange'",
        ),
        (
            "center: [0, 0, 20]",
            "center: [0, 20]",
            r"show\.yaml:8:\d+: formations\[0\]\.center: too few items",
        ),
        # a missing asset
        (
            "svg: a.svg",
            "svg: nope.svg",
            r"show\.yaml:12:\d+: formations\[1\]\.shape\.svg: asset 'nope.svg' not found",
        ),
        (
            "svg: a.svg",
            "svg: ../a.svg",
            r"formations\[1\]\.shape\.svg: asset path '../a.svg' leaves",
        ),
        ("svg: a.svg", "svg: /etc/passwd", r"must be relative"),
        # time order
        (
            "    at: 25",
            "    at: 11",
            r"show\.yaml:11:9: formations\[1\]\.at: at = 11 s must come after formation 'ring' ends at 12 s",
        ),
        ("land: 40", "land: 20", r"show\.yaml:14:7: land: land = 20 s must come after"),
        # structure
        ("    size: 20\n", "", r"show\.yaml:10:5: formations\[1\]: 'size' is required for svg"),
        (
            "{circle: {radius: 10}, plane: xy}",
            "{plane: xy}",
            r"formations\[0\]\.shape: no shape kind",
        ),
        ("drones: 9", "drones: 9\ndrones: 10", r"show\.yaml:3:1: duplicate key 'drones'"),
        ("land: 40", "land: 40\ncontroller: {k1: auto}", r"controller: k1 and k2 must both"),
        (
            "land: 40",
            "land: 40\ncontroller: {d: 1.0}",
            r"controller\.d: d = 1 m must exceed rho_min",
        ),
        (
            "land: 40",
            "land: 40\nlimits: {max_speed_xy: -3}",
            r"limits\.max_speed_xy: should be greater than 0",
        ),
        ("land: 40", "land: 40\ntimestep: .nan", r"timestep: should be a finite number"),
        (
            "  - name: pic",
            "  - name: ring",
            r"formations\[1\]\.name: duplicate formation name 'ring'",
        ),
        (
            "show: t",
            "show: t\nformation: []",
            r"show\.yaml:2:1: formation: unknown key 'formation'.*'formations'",
        ),
    ],
)
def test_errors_name_file_line_col_and_key(tmp_path, old, new, expect):
    assert old in GOOD
    msg = error_of(write(tmp_path, GOOD.replace(old, new)))
    assert re.search(expect, msg), msg
    assert "\n" not in msg


def test_yaml_syntax_error_is_positioned(tmp_path):
    msg = error_of(write(tmp_path, "show: x\n  drones: 3: 4\n"))
    assert re.match(r".*show\.yaml:2:\d+: ", msg), msg


@pytest.mark.parametrize(
    ("content", "expect"),
    [
        (b"\x00\x01binary", "not a text file"),
        (b"\xff\xfe show", "not UTF-8"),
        (b"- 1\n- 2\n", "must be a mapping"),
        (b"", "must be a mapping"),
    ],
)
def test_unreadable_files(tmp_path, content, expect):
    p = tmp_path / "show.yaml"
    p.write_bytes(content)
    assert expect in error_of(p)


def test_missing_and_huge_files(tmp_path):
    assert "no such file" in error_of(tmp_path / "absent.yaml")
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (2 << 20))
    assert "must be under" in error_of(big)


def test_parse_color():
    assert parse_color("#ff2000") == (255, 32, 0)
    assert parse_color("#fff") == (255, 255, 255)
    assert parse_color([1, 2, 3]) == (1, 2, 3)
    with pytest.raises(ValueError):
        parse_color([1, 2, 300])


def test_mode_and_fill_misuse_is_reported_at_the_side_key(tmp_path):
    from showc.pipeline import compile_show

    text = GOOD.replace("{circle: {radius: 10}, plane: xy}", "{line: {length: 20}, mode: fill}")
    with pytest.raises(
        InputError,
        match=r"show\.yaml:7:\d+: formations\[0\]\.shape\.mode: mode 'fill' is not available for line",
    ):
        compile_show(write(tmp_path, text))
