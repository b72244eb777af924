"""music:, cues: and time expressions in the show file: resolved values and positioned errors."""

from __future__ import annotations

import re

import numpy as np
import pytest
import soundfile as sf

from showc.model import InputError
from showc.parse import load_show
from showc.parse.times import Timebase, clock, duration_of, time_of

HEAD = """show: t
drones: 4
home: {spacing: 3.0}
"""
BODY = """formations:
  - name: a
    at: AT
    hold: HOLD
    shape: {grid: {width: 6, height: 6}, plane: xz}
    center: [0, 0, 20]
    LIGHTS
land: LAND
"""


def _write(tmp_path, extra="", at="20", hold="4", land="60", lights="color: '#ff0000'"):
    sr = 8000
    t = np.arange(40 * sr) / sr
    sf.write(tmp_path / "track.wav", (0.1 * np.sin(2 * np.pi * 220 * t)).astype(np.float32), sr)
    text = HEAD + extra + BODY.replace("AT", at).replace("HOLD", hold).replace("LAND", land)
    text = text.replace("LIGHTS", lights)
    p = tmp_path / "show.yaml"
    p.write_text(text)
    return p


MUSIC = "music: {file: track.wav, bpm: 120, first_beat: 1.0, offset: 0.5}\n"


def test_times_in_every_form_resolve(tmp_path):
    cues = "cues:\n  - {name: drop, time: {bar: 5}}\n  - {name: intro, time: '0:02'}\n"
    show = load_show(_write(tmp_path, MUSIC + cues, at="drop", hold="{beats: 6}", land="'1:00.5'"))
    # beats at track 1.0 + 0.5 k -> show 0.5 + 0.5 k; bar 5 = beat 17 = 8.5 s
    assert show.music.beats[0] == 0.5 and show.music.beats[1] == 1.0
    assert [(c.name, c.time) for c in show.cues] == [("intro", 2.0), ("drop", 8.5)]
    f = show.formations[0]
    assert f.at == 8.5 and f.hold == 3.0 and show.land == 60.5
    got = {r.key: (r.written, r.seconds) for r in show.times}
    assert got["formations[0].at"] == ("'drop'", 8.5)
    assert got["formations[0].hold"] == ("{beats: 6}", 3.0)
    assert got["land"] == ("'1:00.5'", 60.5)
    assert got["cues[0].time"] == ("{bar: 5}", 8.5)


def test_plain_seconds_are_not_reported_and_show_without_music_is_unchanged(tmp_path):
    show = load_show(_write(tmp_path))
    assert show.times == () and show.music is None and show.cues == ()
    assert show.formations[0].lights == ()


def test_time_expressions_directly():
    tb = Timebase(np.array([1.0, 2.0, 3.0, 3.5, 4.0]), 2, {"x": 7.0})
    loc = "f"
    assert time_of({"beat": 2.5}, loc, tb) == 2.5
    assert time_of({"bar": 2}, loc, tb) == 3.0
    assert time_of("x", loc, tb) == 7.0
    assert time_of("1:02:03.5", loc, tb) == 3723.5
    # a duration in beats follows the tempo change: beat 2 (2.0 s) + 2 beats = beat 4 (3.5 s)
    assert duration_of({"beats": 2}, 2.0, loc, tb) == 1.5
    assert duration_of({"bars": 1}, 1.0, loc, tb) == 2.0
    assert clock("1:75") is None and clock("abc") is None


BAD = [
    ({"at": "'soon'"}, MUSIC, r":7:9: formations\[0\]\.at: 'soon' is neither a clock time"),
    ({"at": "{beat: 2}"}, "", r":6:9: formations\[0\]\.at: beat 2 needs a beat grid: add music"),
    ({"at": "{beat: 500}"}, MUSIC, r":7:9: .*beat 500 is outside the music's beats 1\.\.79"),
    ({"hold": "{beats: -1}"}, MUSIC, r":8:11: formations\[0\]\.hold: beats should be >= 0"),
    ({"at": "{beats: 2}"}, MUSIC, r":7:9: formations\[0\]\.at: a time should be seconds"),
    ({"land": "'1:99'"}, "", r":11:7: land: '1:99' is neither a clock time"),
    (
        {},
        "music: {file: track.wav, bmp: 120}\n",
        r":4:26: music\.bmp: unknown key 'bmp' in music \(did you mean 'bpm'\?\)",
    ),
    ({}, "music: {file: ../x.wav}\n", r":4:15: music\.file: asset path '\.\./x\.wav' leaves"),
    ({}, "music: {file: show.yaml, bpm: 100}\n", r":4:15: music\.file: not a readable WAV"),
    (
        {},
        "music: {file: track.wav, first_beat: 1}\n",
        r":4:38: music\.first_beat: first_beat needs bpm",
    ),
    (
        {},
        "music: {file: track.wav, bpm: 1000}\n",
        r":4:31: music\.bpm: should be a number from 20 to 400",
    ),
    (
        {},
        MUSIC + "cues: [{name: a, time: 1}, {name: a, time: 2}]\n",
        r":5:35: cues\[1\]\.name: duplicate cue name 'a'",
    ),
    ({}, "cues: [{name: a, time: a}]\n", r":4:24: cues\[0\]\.time: 'a' is neither"),
]


@pytest.mark.parametrize(("kw", "extra", "pattern"), BAD)
def test_bad_times_and_music_are_positioned(tmp_path, kw, extra, pattern):
    with pytest.raises(InputError) as e:
        load_show(_write(tmp_path, extra, **kw))
    assert re.search(pattern, str(e.value)), str(e.value)
    assert str(e.value).startswith(str(tmp_path / "show.yaml") + ":")


def test_detected_beats_when_no_bpm(tmp_path):
    sr = 22050
    y = np.zeros(20 * sr, dtype=np.float32)
    t = np.arange(int(0.1 * sr)) / sr
    click = (np.sin(2 * np.pi * 80 * t) * np.exp(-t * 30)).astype(np.float32)
    truth = np.arange(0.5, 19.5, 0.5)
    for b in truth:
        y[int(b * sr) : int(b * sr) + len(click)] += click
    sf.write(tmp_path / "track.flac", y, sr)
    p = _write(tmp_path, "music: {file: track.flac}\n")
    beats = load_show(p).music.beats
    from showc.audio import f_measure

    assert f_measure(truth, beats) >= 0.95
