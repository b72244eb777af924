"""Reading tracks (bounded), the beat grid, the beat F-measure and detection on known beats."""

from __future__ import annotations

import json

import numpy as np
import pytest
import soundfile as sf
from hypothesis import given, settings
from hypothesis import strategies as st

import showc.audio.read as read
from showc.audio import analyse, f_measure, grid, probe, read_mono
from showc.cli import main
from showc.model import InputError

SR = 22050


def click_track(bpm: float, seconds: float = 20.0, first: float = 0.5, hats: bool = True):
    """Kicks on the beats (and quieter hi-hats between them): (samples, true beats)."""
    rng = np.random.default_rng(0)
    beats = np.arange(first, seconds - 0.3, 60.0 / bpm)
    y = np.zeros(int(seconds * SR))
    t = np.arange(int(0.25 * SR)) / SR
    kick = np.sin(2 * np.pi * (50 + 100 * np.exp(-t * 25)) * t) * np.exp(-t * 12)
    th = np.arange(int(0.04 * SR)) / SR
    hat = rng.normal(0, 1, len(th)) * np.exp(-th * 90) * 0.12
    for b in beats:
        s = int(b * SR)
        y[s : s + len(kick)] += kick[: len(y) - s]
        if hats:
            h = int((b + 30.0 / bpm) * SR)
            y[h : h + len(hat)] += hat[: max(0, len(y) - h)]
    return (0.5 * y / np.abs(y).max()).astype(np.float32), beats


def brute_f(ref, est, w=0.07):
    """F-measure by trying every one-to-one matching greedily from each side (small inputs
    whose beats are more than 2 w apart, where the matching is unique)."""
    used, hits = set(), 0
    for r in ref:
        for j, e in enumerate(est):
            if j not in used and abs(r - e) <= w:
                used.add(j)
                hits += 1
                break
    if not len(ref) or not len(est) or not hits:
        return 0.0
    p, r = hits / len(est), hits / len(ref)
    return 2 * p * r / (p + r)


@settings(deadline=None)
@given(
    st.lists(st.integers(0, 200), min_size=1, max_size=30, unique=True),
    st.lists(st.floats(-0.06, 0.06), min_size=30, max_size=30),
    st.lists(st.integers(0, 200), max_size=10, unique=True),
)
def test_f_measure_matches_brute_force(ref_slots, jitter, extra_slots):
    ref = np.array(sorted(ref_slots), dtype=float) * 0.2
    est = ref + np.array(jitter[: len(ref)]) * (np.arange(len(ref)) % 3 != 0)
    est = np.sort(np.concatenate([est, np.array(extra_slots, dtype=float) * 0.2 + 0.1]))
    assert f_measure(ref, est) == pytest.approx(brute_f(ref, est))


def test_f_measure_values():
    ref = np.arange(10.0)
    assert f_measure(ref, ref + 0.069) == 1.0
    assert f_measure(ref, ref + 0.071) == 0.0
    assert f_measure(ref, ref[::2]) == pytest.approx(2 * 1 * 0.5 / 1.5)
    assert f_measure(ref, np.zeros(0)) == 0.0


def test_grid():
    g = grid(120.0, 0.25, 2.0)
    assert np.allclose(g, [0.25, 0.75, 1.25, 1.75])


@pytest.mark.parametrize(
    ("fmt", "subtype", "name"),
    [
        ("WAV", "PCM_16", "t.wav"),
        ("FLAC", "PCM_16", "t.flac"),
        ("OGG", "VORBIS", "t.ogg"),
        ("MP3", "MPEG_LAYER_III", "t.mp3"),
    ],
)
def test_reads_every_format(tmp_path, fmt, subtype, name):
    y, _ = click_track(120.0, seconds=3.0)
    sf.write(tmp_path / name, np.stack([y, y], axis=1), SR, format=fmt, subtype=subtype)
    samples, rate, info = read_mono(tmp_path / name)
    assert info.format == fmt and info.channels == 2 and rate == SR
    assert abs(len(samples) / rate - 3.0) < 0.1


def test_caps_are_checked_before_decoding(tmp_path, monkeypatch):
    y, _ = click_track(120.0, seconds=3.0)
    sf.write(tmp_path / "t.wav", y, SR)
    monkeypatch.setattr(read, "MAX_AUDIO_SECONDS", 2.0)
    with pytest.raises(InputError, match="audio is 3 s long; a show's track may be at most 2 s"):
        probe(tmp_path / "t.wav")
    monkeypatch.setattr(read, "MAX_AUDIO_BYTES", 1000)
    with pytest.raises(InputError, match="at most 1,000 are read"):
        read_mono(tmp_path / "t.wav")
    (tmp_path / "x.wav").write_bytes(b"RIFF" + b"\0" * 100)
    with pytest.raises(InputError, match="not a readable WAV"):
        probe(tmp_path / "x.wav")


@pytest.mark.parametrize("bpm", [72.0, 128.0, 170.0])
def test_detection_finds_known_beats(bpm):
    y, truth = click_track(bpm)
    a = analyse(y, SR)
    assert abs(a.tempo - bpm) < 0.03 * bpm
    assert f_measure(truth[truth >= 5], a.beats[a.beats >= 5]) >= 0.95
    assert len(a.onsets) >= len(truth)


def test_beats_command(tmp_path, capsys):
    y, truth = click_track(120.0, seconds=12.0)
    sf.write(tmp_path / "t.flac", y, SR)
    assert main(["beats", str(tmp_path / "t.flac"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["format"] == "FLAC" and abs(doc["tempo"] - 120) < 3
    est = np.array(doc["beats"])
    assert f_measure(truth[truth >= 5], est[est >= 5]) >= 0.95
    assert main(["beats", str(tmp_path / "t.flac")]) == 0
    assert "tempo: 1" in capsys.readouterr().out
    assert main(["beats", str(tmp_path / "none.ogg")]) == 2
    assert "none.ogg: no such file" in capsys.readouterr().err


def test_times_command(capsys):
    from pathlib import Path

    show = Path(__file__).resolve().parents[1] / "shows" / "music.yaml"
    assert main(["times", str(show), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    times = {t["key"]: t["seconds"] for t in doc["times"]}
    assert times["formations[0].at"] == 18.5 and times["land"] == 95.0
    assert [c["name"] for c in doc["cues"]] == ["drop", "bridge", "finale"]
    assert doc["music"]["beats"][:2] == [0.5, 1.0]
