"""Skybrush .skyc export: round trip against the MCAP, determinism, the CLI, and the
curve checks catching a .skyc that flies worse than its verified frames."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from showc.cli import main
from showc.io.skyc_check import check_flown
from showc.io.skyc_lights import colors_from_slices
from showc.io.skyc_read import read_skyc
from showc.io.skyc_write import skyc_document, to_skybrush, write_skyc
from showc.verify.bezier import sample

SHOWS = Path(__file__).resolve().parents[1] / "shows"


@pytest.fixture(scope="module")
def hello(tmp_path_factory):
    from showc.pipeline import compile_show

    return compile_show(SHOWS / "hello.yaml")


@pytest.fixture(scope="module")
def hello_skyc(hello, tmp_path_factory):
    path = tmp_path_factory.mktemp("skyc") / "hello.skyc"
    stats = write_skyc(path, hello, show=hello.show)
    return path, stats


def test_round_trip_positions_and_colours_at_every_frame(hello, hello_skyc):
    path, stats = hello_skyc
    flown = read_skyc(path)
    P = sample(flown.pieces, hello.times)
    err = np.linalg.norm(P - hello.positions.astype(np.float64), axis=2)
    assert err.max() <= 0.05  # the default tolerance...
    assert err.max() <= stats.deviation + 1e-9  # ...and within the certified bound
    cols = np.stack([colors_from_slices(s, hello.times) for s in flown.lights], axis=1)
    assert np.abs(cols - hello.colors[..., :3]).max() <= 1.0
    assert stats.points < len(hello.times) / 10  # far fewer points than frames


def test_deviation_bound_holds_between_frames(hello, hello_skyc):
    """Brute force at 20 points per frame interval against the verified straight
    segments: never above the certified bound."""
    path, stats = hello_skyc
    flown = read_skyc(path)
    t = hello.times
    w = np.linspace(0, 1, 21)[:-1]
    k = np.repeat(np.arange(len(t) - 1), len(w))
    ww = np.tile(w, len(t) - 1)
    fine = t[k] + ww * (t[k + 1] - t[k])
    P = hello.positions.astype(np.float64)
    L = P[k] + ww[:, None, None] * (P[k + 1] - P[k])
    B = sample(flown.pieces, fine)
    assert np.linalg.norm(B - L, axis=2).max() <= stats.deviation + 1e-9


def test_document_follows_the_format(hello, hello_skyc):
    path, _ = hello_skyc
    with zipfile.ZipFile(path) as zf:
        assert zf.namelist() == ["show.json"]
        assert zf.getinfo("show.json").date_time == (1980, 1, 1, 0, 0, 0)
        doc = json.loads(zf.read("show.json"))
    assert doc["version"] == 1
    drones = doc["swarm"]["drones"]
    assert len(drones) == hello.positions.shape[1]
    s = drones[3]["settings"]
    assert drones[3]["type"] == "generic"
    home = to_skybrush(hello.positions[0, 3].astype(np.float64))
    assert np.allclose(s["home"], home, atol=1e-3)
    # NWU: x is showc's y (north), y is minus showc's x (west)
    assert np.allclose(
        s["home"],
        [hello.positions[0, 3, 1], -hello.positions[0, 3, 0], hello.positions[0, 3, 2]],
        atol=1e-3,
    )
    pts = s["trajectory"]["points"]
    ts = [p[0] for p in pts]
    assert all(b > a for a, b in zip(ts, ts[1:], strict=False))
    assert all(len(p[2]) in (0, 1, 2) for p in pts)
    assert s["lights"]["version"] == 1
    v = doc["settings"]["validation"]
    lim = hello.show.limits
    assert v["minDistance"] == lim.min_separation and v["maxVelocityXY"] == lim.max_speed_xy
    assert v["maxVelocityZUp"] == lim.max_speed_up and v["maxVelocityZ"] == lim.max_speed_down
    assert v["maxAltitude"] == lim.max_altitude
    cues = {c["name"]: c["time"] for c in doc["settings"]["cues"]["items"]}
    for f in hello.show.formations:
        assert cues[f.name] == pytest.approx(f.at)
    assert doc["meta"]["title"] == hello.show.name
    assert doc["meta"]["segments"]["show"][0] == pytest.approx(hello.show.formations[0].at)


def test_bytes_are_deterministic(hello, hello_skyc, tmp_path):
    path, _ = hello_skyc
    again = tmp_path / "again.skyc"
    write_skyc(again, hello, show=hello.show)
    assert again.read_bytes() == path.read_bytes()


def test_same_verdict_as_the_mcap(hello, hello_skyc):
    path, _ = hello_skyc
    _, report = check_flown(read_skyc(path))
    assert report.ok == hello.report.ok
    mc = hello.report.check("min_separation").value
    sk = report.check("min_separation").value
    assert abs(mc - sk) <= 2 * 0.05 + 1e-6  # each drone within 5 cm of its frames


def test_a_skyc_that_flies_worse_than_its_frames_is_caught(hello, tmp_path):
    """The same verified frames fitted with a 3 m tolerance: the curves cut corners and
    overshoot, and the certified checks on the curves fail where the MCAP passed."""
    assert hello.report.ok
    bad = tmp_path / "loose.skyc"
    write_skyc(bad, hello, tolerance=3.0)
    _, report = check_flown(read_skyc(bad))
    assert not report.ok
    assert main(["check", str(bad)]) == 1


def test_cli_export_check_and_limits(hello, tmp_path, capsys):
    from showc.io.mcap_write import write_mcap

    mcap = tmp_path / "hello.mcap"
    write_mcap(mcap, hello)
    out = tmp_path / "hello.skyc"
    assert main(["export", str(mcap), "--skyc", str(out)]) == 0
    assert "points per drone" in capsys.readouterr().out
    assert main(["check", str(out)]) == 0
    lim = tmp_path / "tight.yaml"
    lim.write_text("limits:\n  min_separation: 2.5\n")
    assert main(["check", str(out), "--limits", str(lim)]) == 1
    lim.write_text("max_speed_xy: -1\n")
    assert main(["check", str(out), "--limits", str(lim)]) == 2
    assert "max_speed_xy" in capsys.readouterr().err


def test_over_the_loader_cap_is_refused():
    from types import SimpleNamespace

    from showc.model import InputError

    n = 5001
    t = np.array([0.0, 0.1])
    fr = SimpleNamespace(times=t, positions=np.zeros((2, n, 3), np.float32), colors=None)
    with pytest.raises(InputError, match="at most 5000 drones"):
        skyc_document(fr)


def test_audio_cues_and_geofence(hello, tmp_path):
    """The show's music goes in media.audio (base64, audio/mpeg, start at -offset), its
    named cues join the formation cues, and a geofence polygon is written in NWU."""
    from dataclasses import replace

    from showc.io.skyc_read import limits_from_validation
    from showc.model import Geofence
    from showc.model.show import Cue, Music

    mp3 = tmp_path / "song.mp3"
    mp3.write_bytes(b"ID3fake-mp3-bytes")
    fence = Geofence(polygon=((-100.0, -100.0), (100.0, -100.0), (100.0, 100.0), (-90.0, 100.0)))
    show = replace(
        hello.show,
        music=Music(file=mp3, offset=2.5),
        cues=(Cue("drop", 30.0),),
        limits=replace(hello.show.limits, geofence=fence),
    )
    frames = replace(hello, show=show)
    doc, *_ = skyc_document(frames, show=show)
    audio = doc["media"]["audio"]
    assert audio["mediaType"] == "audio/mpeg" and audio["startTime"] == -2.5
    import base64

    assert base64.b64decode(audio["data"]) == mp3.read_bytes()
    names = [c["name"] for c in doc["settings"]["cues"]["items"]]
    assert "drop" in names and "ring" in names
    poly = doc["settings"]["geofence"]["polygons"][0]
    assert poly["isInclusion"] and poly["points"][3] == [100.0, 90.0, 0.0]
    back = limits_from_validation(doc["settings"]["validation"], doc["settings"]["geofence"])
    assert back.geofence.polygon == fence.polygon
    wav = tmp_path / "song.wav"
    wav.write_bytes(b"RIFF")
    # a track Skybrush cannot play is left out, and the writer says so (the show still flies)
    doc, _fit, _err, note = skyc_document(hello, show=replace(show, music=Music(file=wav)))
    assert "media" not in doc and "song.wav" in note and "MP3" in note


def test_preview_dispatches_a_skyc(hello_skyc, monkeypatch):
    """`showc preview X.skyc` hands the preview the frames sampled from the curves."""
    import showc.preview

    path, _ = hello_skyc
    seen = {}
    monkeypatch.setattr(showc.preview, "serve", lambda data, **kw: seen.setdefault("d", data))
    assert main(["preview", str(path)]) == 0
    data = seen["d"]
    assert data.positions.shape[1] == 64 and data.report.ok
    assert "ring" in data.plan.labels


@pytest.mark.parametrize(
    "name", sorted(p.stem for p in SHOWS.glob("*.yaml") if p.stem not in ("hello", "record"))
)
def test_every_bundled_show_same_verdict(name, tmp_path):
    """hello is covered above; every other bundled show exports (as `showc compile
    --skyc` does: curves judged before writing) a .skyc whose curve check gives the MCAP's
    verdict, with the certified separation within 2 x tolerance."""
    from showc.io.skyc_check import curves_pass
    from showc.pipeline import compile_show

    compiled = compile_show(SHOWS / f"{name}.yaml")
    out = tmp_path / f"{name}.skyc"
    write_skyc(out, compiled, show=compiled.show, accept=curves_pass(compiled.limits))
    _, report = check_flown(read_skyc(out))
    assert report.ok == compiled.report.ok
    a = report.check("min_separation").value
    b = compiled.report.check("min_separation").value
    assert abs(a - b) <= 2 * 0.05 + 1e-6


def test_refused_export_leaves_no_file_and_never_overwrites_the_input(hello, tmp_path):
    from types import SimpleNamespace

    from showc.io.mcap_write import write_mcap
    from showc.model import InputError

    target = tmp_path / "old.skyc"
    target.write_bytes(b"previous")
    n = 5001
    fr = SimpleNamespace(
        times=np.array([0.0, 0.1]), positions=np.zeros((2, n, 3), np.float32), colors=None
    )
    with pytest.raises(InputError):
        write_skyc(target, fr)
    assert target.read_bytes() == b"previous"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.skyc"]
    mcap = tmp_path / "hello.mcap"
    write_mcap(mcap, hello)
    before = mcap.read_bytes()
    assert main(["export", str(mcap), "--skyc", str(mcap)]) == 2
    assert mcap.read_bytes() == before


def test_writer_refits_until_the_judge_accepts_the_curves(hello, tmp_path):
    """The exporter checks its curves before writing: a fit the judge refuses (music.yaml's
    5 cm fit overshot max_speed_up between frames) is redone at half the tolerance."""
    from showc.io.skyc_check import curves_pass

    seen = []

    def judge(text):
        seen.append(len(text))
        return len(seen) >= 3  # refuse twice

    stats = write_skyc(tmp_path / "a.skyc", hello, tolerance=0.08, accept=judge)
    assert len(seen) == 3 and stats.certified and stats.deviation <= 0.02 + 1e-9
    never = write_skyc(tmp_path / "b.skyc", hello, accept=lambda _t: False, refits=1)
    assert never.certified is False and "FAIL" in str(never)
    assert curves_pass(hello.limits)((tmp_path / "a.skyc").exists() and _text(tmp_path / "a.skyc"))


def _text(path):
    import zipfile

    with zipfile.ZipFile(path) as z:
        return z.read("show.json").decode()
