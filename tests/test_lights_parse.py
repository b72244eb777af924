"""lights: in the show file: effects parsed into records, every bad value at its place."""

from __future__ import annotations

import re

import numpy as np
import pytest
from PIL import Image

from showc.model import InputError
from showc.parse import load_show

SHOW = """show: t
drones: 4
music: {file: track.wav, bpm: 120}
formations:
  - name: a
    at: 20
    hold: 8
    shape: {grid: {width: 6, height: 6}, plane: xz}
    center: [0, 0, 20]
    lights:
LIGHTS
land: 60
"""


@pytest.fixture
def folder(tmp_path):
    import soundfile as sf

    sf.write(tmp_path / "track.wav", np.zeros(8000 * 40, dtype=np.float32), 8000)
    Image.fromarray(np.full((4, 6, 3), 200, dtype=np.uint8)).save(tmp_path / "pic.png")
    return tmp_path


def _load(folder, lights: str):
    p = folder / "show.yaml"
    p.write_text(SHOW.replace("LIGHTS", lights))
    return load_show(p)


def test_effects_become_records(folder):
    show = _load(
        folder,
        """      - solid: "#ff0000"
      - fade: {to: black, start: {beat: 45}, duration: {beats: 2}}
      - gradient: {radial: true, stops: [[0, white], [1, "#00f"]], speed: 0.5}
      - image: {file: pic.png}
      - sparkle: {density: 0.2, rate: 4, seed: 3, end: 24}
      - twinkle: {color: [1, 2, 3]}
      - pulse: {beats: 2}
      - strobe: {hz: 4, duty: 0.1, start: "0:26"}""",
    )
    e = show.formations[0].lights
    assert [x.kind for x in e] == [
        "solid",
        "fade",
        "gradient",
        "image",
        "sparkle",
        "twinkle",
        "pulse",
        "strobe",
    ]
    assert e[0].params["color"] == (255, 0, 0) and (e[0].start, e[0].end) == (20.0, 28.0)
    assert (e[1].start, e[1].end, e[1].params["duration"]) == (22.0, 28.0, 1.0)
    assert e[1].params["to"] == (0, 0, 0) and e[1].params["from"] is None
    assert e[2].params["stops"] == ((0.0, (255, 255, 255)), (1.0, (0, 0, 255)))
    assert e[3].params["pixels"].shape == (4, 6, 3) and folder / "pic.png" in show.assets
    assert (e[4].start, e[4].end) == (20.0, 24.0) and e[4].params["color"] == (255, 255, 255)
    assert e[6].params == {"color": None, "hz": None, "beats": 2, "duty": 0.5, "low": 0.2}
    assert e[7].start == 26.0


BAD = [
    (
        "      - glow: {}",
        r":11:9: formations\[0\]\.lights\[0\]\.glow: unknown key 'glow' in formations\[0\]\.lights",
    ),
    ("      - solid: '#ggg'", r":11:16: .*colour should be"),
    ("      - solid: {colour: red}", r":11:17: .*unknown key 'colour' .*did you mean 'color'"),
    ("      - fade: {}", r":11:15: .*fade needs to"),
    ("      - fade: {to: black, start: 10}", r"it must lie in formation 'a''s hold, 20 s to 28 s"),
    ("      - fade: {to: black, duration: {beats: -2}}", r":11:37: .*beats should be >= 0"),
    ("      - gradient: {stops: [red]}", r":11:27: .*gradient needs stops"),
    (
        "      - gradient: {stops: [[0.5, white], [0.2, black]]}",
        r"stop positions should run from 0 to 1",
    ),
    ("      - gradient: {stops: [white, black], axis: w}", r":11:49: .*axis should be x, y, z"),
    ("      - image: {file: ../pic.png}", r":11:23: .*leaves the show file's folder"),
    ("      - image: {file: track.wav}", r":11:23: .*image cannot be read"),
    ("      - sparkle: {density: 2}", r":11:28: .*should be a number from 0 to 1"),
    ("      - pulse: {duty: 0.5}", r":11:16: .*pulse needs hz .* or beats"),
    ("      - strobe: {beats: 0}", r":11:25: .*beats should be a whole number 1-64"),
    ("      - strobe: {hz: 2, start: {bar: 99}}", r"bar 99 is outside the music's beats"),
    ("      - [solid]", r":11:9: .*an effect is one KIND"),
]


@pytest.mark.parametrize(("lights", "pattern"), BAD)
def test_bad_effects_are_positioned(folder, lights, pattern):
    with pytest.raises(InputError) as e:
        _load(folder, lights)
    assert re.search(pattern, str(e.value)), str(e.value)


def test_image_pixels_are_capped_before_decoding(folder, monkeypatch):
    import showc.parse.lights as pl

    monkeypatch.setattr(pl, "MAX_IMAGE_PIXELS", 10)
    opened = []
    real = Image.Image.convert
    monkeypatch.setattr(Image.Image, "convert", lambda *a, **k: opened.append(1) or real(*a, **k))
    with pytest.raises(InputError, match=r"image is 6 x 4 pixels; at most 10 are read"):
        _load(folder, "      - image: {file: pic.png}")
    assert opened == []


def test_lights_in_modes(folder):
    p = folder / "show.yaml"
    p.write_text(
        SHOW.replace("LIGHTS", "      - solid: white").replace(
            "hold: 8", "hold: 8\n    lights_in: dim"
        )
    )
    assert load_show(p).formations[0].lights_in == "dim"
    p.write_text(
        SHOW.replace("LIGHTS", "      - solid: white").replace(
            "hold: 8", "hold: 8\n    lights_in: fast"
        )
    )
    with pytest.raises(
        InputError, match=r":8:16: formations\[0\]\.lights_in: should be 'blend', 'dim' or 'keep'"
    ):
        load_show(p)


def test_transition_lights_lie_in_the_transition(folder):
    p = folder / "show.yaml"
    text = SHOW.replace("LIGHTS", "      - solid: white")
    p.write_text(
        text.replace(
            "    lights:", "    transition_lights:\n      - strobe: {hz: 2, end: 10}\n    lights:"
        )
    )
    e = load_show(p).formations[0].transition_lights
    assert [(x.kind, x.start, x.end) for x in e] == [("strobe", 0.0, 10.0)]
    p.write_text(
        text.replace(
            "    lights:", "    transition_lights:\n      - strobe: {hz: 2, end: 21}\n    lights:"
        )
    )
    with pytest.raises(
        InputError,
        match=r":11:17: formations\[0\]\.transition_lights\[0\]\.strobe: the effect runs 0 s to 21 s; it must lie in the transition into 'a', 0 s to 20 s",
    ):
        load_show(p)


def test_lights_at_the_top_level_says_where_it_belongs(folder):
    p = folder / "show.yaml"
    p.write_text(SHOW.replace("LIGHTS", "      - solid: white") + "lights: []\n")
    with pytest.raises(
        InputError, match=r"unknown key 'lights' in the show \('lights' belongs in each formation\)"
    ):
        load_show(p)


@pytest.mark.parametrize(
    ("effect", "export_rate", "warned"),
    [
        ("{strobe: {hz: 8}}", 10, True),  # 8 Hz sampled at 10 Hz: aliased
        ("{strobe: {hz: 5}}", 10, True),  # exactly half: always the same phase
        ("{strobe: {hz: 4}}", 10, False),
        ("{strobe: {hz: 8}}", 25, False),
        ("{pulse: {hz: 6}}", 10, True),
        ("{sparkle: {rate: 12, density: 0.2}}", 10, True),  # slots no frame shows
        ("{sparkle: {rate: 8, density: 0.2}}", 10, False),  # random: every slot is shown
        ("{twinkle: {rate: 6, density: 0.2}}", 10, True),  # its rise and fall aliases
        ("{twinkle: {rate: 2, density: 0.2}}", 10, False),
        ('{solid: {color: "#ff0000"}}', 10, False),
    ],
)
def test_light_rates_the_export_cannot_show_are_warned(effect, export_rate, warned):
    from showc.choreography import light_findings
    from showc.parse import parse_show

    show = parse_show(
        "show: s\ndrones: 4\nhome: {spacing: 3.0}\n"
        f"export_rate: {export_rate}\n"
        "formations:\n  - name: ring\n    at: 20\n    hold: 10\n"
        "    shape: {circle: {radius: 4}}\n    center: [0, 0, 20]\n"
        f"    lights:\n      - {effect}\nland: 45\n"
    )
    found = light_findings(show)
    assert [f.severity for f in found] == (["warning"] if warned else [])
    if warned:
        assert found[0].check == "lights" and found[0].where == "ring"
        assert "export rate" in found[0].message and "<show>:12:" in found[0].message
