"""The soundtrack in the MCAP and what the preview reads of it (no browser).

A tiny show compiled here gets ``music`` and ``cues`` set directly (until the show file
has its ``music:`` key), with a WAV synthesised here (numpy + the stdlib wave module):
the export attaches the track (media type set, size bounded before reading) and records
cues, beats and bars in the metadata; the official ``mcap`` reader sees them, and
``read_mcap`` gives back the same soundtrack the compiled show has.
"""

from __future__ import annotations

import dataclasses
import json
import wave
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from showc.io import attachments, metadata
from showc.io.mcap_read import read_mcap
from showc.io.mcap_write import write_mcap
from showc.model import Cue, InputError, Music
from showc.preview.soundtrack import (
    Soundtrack,
    bar_beat,
    soundtrack_of,
    timeline_marks,
)

TINY = """\
show: tiny
drones: 4
seed: 0
home:
  spacing: 3.0
formations:
  - name: line
    at: 8.0
    hold: 4.0
    shape: {grid: {width: 6, height: 6}, plane: xz}
    center: [0, 0, 10]
    color: "#00ff00"
land: 24.0
"""
RATE = 8000  # Hz
BPM = 120.0


def write_wav(path: Path, seconds: float, *, bpm: float = BPM, rate: int = RATE) -> bytes:
    """A mono 16-bit WAV of ``seconds`` s: a 1 kHz click (20 ms) on every beat from 0 s.
    Returns its bytes."""
    n = int(seconds * rate)
    t = np.arange(n) / rate
    phase = t % (60.0 / bpm)
    signal = np.where(phase < 0.02, 0.5 * np.sin(2 * np.pi * 1000.0 * t), 0.0)
    pcm = np.round(signal * 32767).astype("<i2")
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(pcm.tobytes())
    return path.read_bytes()


def with_music(compiled, wav: Path, *, offset: float = 1.5, cues=None):
    """``compiled`` with ``music`` (beats every 0.5 s from 0.5 s, 4 per bar) and cues."""
    beats = np.arange(0.5, float(compiled.times[-1]), 60.0 / BPM)
    music = Music(file=wav.resolve(), offset=offset, bpm=BPM, beats=beats, beats_per_bar=4)
    cues = cues if cues is not None else (Cue("drop", 8.0), Cue("outro", 12.25))
    show = dataclasses.replace(compiled.show, music=music, cues=cues)
    return dataclasses.replace(compiled, show=show)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    from showc.pipeline import compile_show

    folder = tmp_path_factory.mktemp("tiny")
    (folder / "tiny.yaml").write_text(TINY)
    compiled = compile_show(folder / "tiny.yaml")
    audio = write_wav(folder / "track.wav", 20.0)
    return with_music(compiled, folder / "track.wav"), audio


def test_mcap_carries_the_audio_and_the_beat_grid(tiny, tmp_path):
    """Round trip through the official mcap reader: the WAV is an attachment with its
    media type, byte for byte; cues, beats and bars are in the showc metadata."""
    from mcap.reader import make_reader

    compiled, audio = tiny
    out = tmp_path / "tiny.mcap"
    write_mcap(out, compiled)
    with open(out, "rb") as f:
        reader = make_reader(f)
        found = {a.name: a for a in reader.iter_attachments()}
        meta = next(m.metadata for m in reader.iter_metadata() if m.name == "showc")
    assert found["track.wav"].media_type == "audio/wav"
    assert bytes(found["track.wav"].data) == audio
    music = json.loads(meta["music"])
    assert music == {
        "file": "track.wav",
        "media_type": "audio/wav",
        "offset": 1.5,
        "bpm": BPM,
        "beats_per_bar": 4,
    }
    beats = np.asarray(json.loads(meta["beats"]))
    np.testing.assert_array_equal(beats, compiled.show.music.beats)  # exact (float repr)
    np.testing.assert_array_equal(np.asarray(json.loads(meta["bars"])), beats[::4])
    assert json.loads(meta["cues"]) == [
        {"name": "drop", "time": 8.0},
        {"name": "outro", "time": 12.25},
    ]
    assert "track.wav" in json.loads(meta["attachments"])

    # read_mcap -> the same soundtrack the compiled show gives the preview.
    recording = read_mcap(out)
    want, got = soundtrack_of(compiled), soundtrack_of(recording)
    assert want is not None and got is not None and got.has_audio
    assert (got.name, got.media_type, got.data) == ("track.wav", "audio/wav", audio)
    assert (got.offset, got.bpm, got.beats_per_bar, got.cues) == (
        want.offset,
        want.bpm,
        want.beats_per_bar,
        want.cues,
    )
    np.testing.assert_array_equal(got.beats, want.beats)
    np.testing.assert_array_equal(got.bars, want.bars)

    # `showc export --extract` writes the track next to the show: it compiles again.
    folder = attachments.extract_attachments(recording, tmp_path / "x")
    assert folder is not None and (tmp_path / "x" / "track.wav").read_bytes() == audio


def test_without_music_nothing_is_added(tiny, tmp_path):
    compiled, _ = tiny
    plain = dataclasses.replace(
        compiled, show=dataclasses.replace(compiled.show, music=None, cues=())
    )
    write_mcap(tmp_path / "plain.mcap", plain)
    rec = read_mcap(tmp_path / "plain.mcap")
    assert not {"music", "beats", "bars", "cues"} & set(rec.metadata)
    assert "track.wav" not in rec.attachments
    assert soundtrack_of(rec) is None and soundtrack_of(plain) is None


def test_cues_without_music(tiny, tmp_path):
    compiled, _ = tiny
    cued = dataclasses.replace(
        compiled, show=dataclasses.replace(compiled.show, music=None, cues=(Cue("go", 3.0),))
    )
    write_mcap(tmp_path / "cued.mcap", cued)
    track = soundtrack_of(read_mcap(tmp_path / "cued.mcap"))
    assert track is not None and not track.has_audio and track.cues == (("go", 3.0),)


def test_music_too_large_is_refused_before_reading(tiny, tmp_path, monkeypatch):
    compiled, _ = tiny
    monkeypatch.setattr(attachments, "MAX_AUDIO_BYTES", 1000)
    with pytest.raises(InputError, match="at most 0 MiB is attached") as err:
        write_mcap(tmp_path / "big.mcap", compiled)
    assert "track.wav" in str(err.value.where)
    assert not (tmp_path / "big.mcap").exists()
    with pytest.raises(InputError, match="at most 0 MiB"):
        soundtrack_of(compiled)


def test_music_that_is_not_audio_is_refused(tiny, tmp_path):
    compiled, _ = tiny
    fake = tmp_path / "track.exe"
    fake.write_bytes(b"MZ")
    bad = with_music(compiled, fake)
    with pytest.raises(InputError, match="music must be one of .wav"):
        write_mcap(tmp_path / "bad.mcap", bad)


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("music", '{"file":"gone.wav","offset":0}', "is not an attachment"),
        ("music", '{"file":"tiny.yaml","offset":0}', "is not .wav"),
        ("music", '{"file":"track.wav","offset":"soon"}', "offset should be a finite number"),
        ("music", '{"file":"track.wav","offset":0,"beats_per_bar":0}', "beats_per_bar"),
        ("music", "[1]", "music should be an object"),
        ("beats", "[3, 2]", "increasing order"),
        ("beats", '["x"]', "should hold numbers"),
        ("bars", "{", "invalid music"),
        ("cues", '[{"name": 3, "time": 1}]', "each cue should be"),
        ("cues", '[{"name": "a", "time": "inf"}]', "each cue should be"),
    ],
)
def test_malformed_music_metadata_is_one_clear_error(tiny, tmp_path, key, value, message):
    compiled, _ = tiny
    out = tmp_path / "ok.mcap"
    write_mcap(out, compiled)
    rec = read_mcap(out)
    meta = {**rec.metadata, key: value}
    with pytest.raises(InputError, match=message) as err:
        soundtrack_of(dataclasses.replace(rec, metadata=meta))
    assert "\n" not in str(err.value)


def test_the_cost_of_reading_beats_is_bounded():
    meta = {"music": '{"file":"a.wav","offset":0}', "beats": json.dumps([0.0] * 11)}
    with pytest.raises(InputError, match="at most 10 times"):
        metadata.music_of(meta, {"a.wav": b"RIFF"}, "x.mcap", most=10)


@settings(max_examples=60, deadline=None)
@given(
    bars=st.integers(0, 400),
    per_bar=st.integers(1, 7),
    n_cues=st.integers(0, 60),
    most=st.integers(1, 80),
)
def test_timeline_marks_keep_every_cue_and_at_most_most_marks(bars, per_bar, n_cues, most):
    beats = np.arange(bars * per_bar) * 0.5
    cues = tuple((f"c{i}", float(i) * 1.25) for i in range(n_cues))
    track = Soundtrack(beats=beats, bars=beats[::per_bar], beats_per_bar=per_bar, cues=cues)
    end = float(max(beats[-1] if len(beats) else 0.0, cues[-1][1] if cues else 0.0))
    marks = timeline_marks(track, 0.0, end, most)
    labelled = [m for m in marks if isinstance(m, tuple)]
    assert len(marks) <= max(most, 0)
    assert labelled == [(t, n) for n, t in cues][:most]  # cues first, all of them that fit
    values = [m[0] if isinstance(m, tuple) else m for m in marks]
    assert values == sorted(values)
    bar_marks = [v for v in values if not any(v == t for t, _ in labelled)]
    assert set(bar_marks) <= set(beats[::per_bar].tolist())
    if len(cues) < most and bars:
        assert bar_marks, "bars get the room the cues leave"


@given(t=st.floats(-5.0, 120.0), per_bar=st.integers(1, 7))
def test_bar_beat_counts_beats_from_one(t, per_bar):
    beats = 0.75 + np.arange(200) * 0.5
    track = Soundtrack(beats=beats, bars=beats[::per_bar], beats_per_bar=per_bar)
    got = bar_beat(track, t)
    passed = int(np.sum(beats <= t))  # brute force: beats already played
    if passed == 0:
        assert got is None
    else:
        assert got == ((passed - 1) // per_bar + 1, (passed - 1) % per_bar + 1)


# --------------------------------------------------------------------------- served routes
def fetch(port: int, path: str, **headers: str) -> tuple[int, dict[str, str], bytes]:
    """GET ``path`` from the preview with exactly ``headers`` (Host defaults to ours)."""
    import http.client

    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    try:
        conn.putrequest("GET", path, skip_host=True, skip_accept_encoding=True)
        conn.putheader("Host", headers.pop("Host", f"127.0.0.1:{port}"))
        for name, value in headers.items():
            conn.putheader(name.replace("_", "-"), value)
        conn.endheaders()
        reply = conn.getresponse()
        return reply.status, dict(reply.getheaders()), reply.read()
    finally:
        conn.close()


def test_the_audio_routes_are_served_behind_the_guard(tiny):
    from showc.preview import PreviewSettings, served

    compiled, audio = tiny
    with served(compiled, host="127.0.0.1", port=0, settings=PreviewSettings(stars=0)) as (
        preview,
        url,
    ):
        port = int(url.rsplit(":", 1)[1])
        status, headers, body = fetch(port, "/showc/audio")
        assert (status, headers["Content-Type"], body) == (200, "audio/wav", audio)
        assert headers["Accept-Ranges"] == "bytes"
        status, headers, body = fetch(port, "/showc/audio", Range="bytes=100-199")
        assert (status, body) == (206, audio[100:200])
        assert headers["Content-Range"] == f"bytes 100-199/{len(audio)}"
        assert fetch(port, "/showc/audio", Range=f"bytes={len(audio)}-")[0] == 416
        status, _, body = fetch(port, "/showc/clock?x=1")
        clock = json.loads(body)
        assert status == 200 and clock["time"] == pytest.approx(preview.time)
        assert clock["offset"] == 1.5 and clock["playing"] is False
        status, headers, body = fetch(port, "/showc/sync.js")
        assert status == 200 and b"showcAudio" in body
        page = fetch(port, "/")[2]
        assert b'<script src="/showc/sync.js" defer></script></head>' in page
        assert fetch(port, "/", Accept_Encoding="gzip")[2] == page  # viser gzips: undone
        # The same guard as viser's page and websocket: another Host (DNS rebinding) or
        # a foreign Origin (a page elsewhere) gets 403 on every route of ours.
        for path in ("/showc/audio", "/showc/clock", "/showc/sync.js", "/"):
            status, _, body = fetch(port, path, Host=f"evil.example:{port}")
            assert status == 403 and b"forbidden" in body, path
            status, _, body = fetch(port, path, Origin="http://evil.example")
            assert status == 403 and audio[:64] not in body, path
            assert fetch(port, path, Origin=f"http://127.0.0.1:{port}")[0] == 200


def test_without_music_no_route_and_no_player(tiny):
    from showc.preview import PreviewSettings, served

    compiled, _ = tiny
    plain = dataclasses.replace(
        compiled, show=dataclasses.replace(compiled.show, music=None, cues=())
    )
    with served(plain, host="127.0.0.1", port=0, settings=PreviewSettings(stars=0)) as (_, url):
        port = int(url.rsplit(":", 1)[1])
        assert fetch(port, "/showc/audio")[0] == 404  # viser's: no such file
        assert fetch(port, "/showc/clock")[0] == 404
        assert b"/showc/sync.js" not in fetch(port, "/")[2]


@settings(max_examples=200, deadline=None)
@given(
    size=st.integers(0, 300), a=st.integers(0, 400) | st.none(), b=st.integers(0, 400) | st.none()
)
def test_byte_ranges_match_slicing(size, a, b):
    from showc.preview.audio import audio_reply

    data = bytes(range(256)) * 2
    data = data[:size]
    header = f"bytes={'' if a is None else a}-{'' if b is None else b}"
    status, headers, body = audio_reply(data, "audio/wav", header)
    if a is None and b is None:
        want = None
    elif a is None:  # the last b bytes
        want = (max(0, size - b), size - 1) if b and size else None
    else:
        want = (a, min(size - 1, b) if b is not None else size - 1)
        if want[0] > want[1] or a >= size:
            want = None
    if want is None:
        assert status == 416 and body == b"" and headers["Content-Range"] == f"bytes */{size}"
    else:
        assert status == 206 and body == data[want[0] : want[1] + 1]
        assert headers["Content-Range"] == f"bytes {want[0]}-{want[1]}/{size}"


def test_a_recording_plays_its_attached_track(tiny, tmp_path):
    """`showc preview SHOW.mcap`: the track comes from the attachment, the marks from the
    metadata."""
    from showc.preview import PreviewSettings, served

    compiled, audio = tiny
    write_mcap(tmp_path / "tiny.mcap", compiled)
    recording = read_mcap(tmp_path / "tiny.mcap")
    with served(recording, host="127.0.0.1", port=0, settings=PreviewSettings(stars=0)) as (
        preview,
        url,
    ):
        port = int(url.rsplit(":", 1)[1])
        assert fetch(port, "/showc/audio")[2] == audio
        assert json.loads(fetch(port, "/showc/clock")[2])["offset"] == 1.5
        assert preview.cue_dropdown is not None and preview.cue_dropdown.options == (
            "drop",
            "outro",
        )
        # Cues labelled and bars (every 2 s) under the slider, as the viser message sends.
        marks = {(m.value, m.label) for m in preview.time_slider._marks}
        assert {(8.0, "drop"), (12.25, "outro"), (0.5, None), (2.5, None)} <= marks
        preview.jump_to_cue("outro")
        assert preview.time == pytest.approx(12.25) and not preview.playing
        # Beats 0.5, 1.0 ... 12.0 s have passed: beat 24, the 4th of bar 6.
        assert "bar 6 beat 4" in preview.status_md.content


@settings(max_examples=100, deadline=None)
@given(
    start=st.floats(0.0, 20.0),
    dt=st.floats(0.0, 0.2),
    old=st.sampled_from([0.25, 0.5, 1.0, 2.0, 4.0, 8.0]),
    new=st.sampled_from([0.25, 0.5, 1.0, 2.0, 4.0, 8.0]),
)
def test_the_clock_is_what_the_next_tick_makes_it(start, dt, old, new):
    """Between ticks the clock the players read is where the next tick puts the show,
    also when the speed changed since the last tick (the show clock is the master)."""
    from showc.preview import sound as sound_module
    from showc.preview.playback import Playback
    from showc.preview.sound import Sound

    now = [100.0]
    real = sound_module._time.monotonic
    sound_module._time.monotonic = lambda: now[0]
    try:
        pb = Playback(np.arange(0.0, 40.01, 0.1), loop=False)
        clock = Sound(None, end=pb.end, fps=30.0)
        pb.set_speed(old)
        pb.seek(start)
        pb.play()
        clock.stamp(pb)
        now[0] += dt
        pb.set_speed(new)
        clock.respeed(pb.speed)
        seen = clock.clock()
        pb.advance(dt)  # the tick
        assert seen.time == pytest.approx(pb.time, abs=1e-9)
        assert seen.playing and seen.speed == new and seen.at == now[0]
        pb.pause()
        clock.stamp(pb)
        now[0] += 5.0
        assert clock.clock().time == pb.time and not clock.clock().playing
    finally:
        sound_module._time.monotonic = real
