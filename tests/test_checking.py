"""``showc.check(path)``: the library entry point that ``showc check`` / ``preview`` call."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

import showc
from showc.io.mcap_read import read_mcap
from showc.io.mcap_write import write_mcap
from showc.io.recording import Recording
from showc.model.errors import InputError
from tests.test_robustness import TINY, run_cli, write_show


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tiny")
    show = write_show(folder, TINY)
    compiled, report = showc.check(show)
    mcap = folder / "tiny.mcap"
    write_mcap(mcap, compiled)
    return show, compiled, report, mcap


def test_a_show_file_is_compiled_and_its_report_returned(tiny):
    show, compiled, report, _ = tiny
    assert report is compiled.report and compiled.name == "tiny"
    assert report.ok and compiled.positions.shape[1] == 4


def test_an_mcap_is_verified_against_its_own_limits(tiny, tmp_path):
    """The recording's report is computed anew from the frames it holds: the same verdict
    and closest pair as the compile's (the frames are the compile's, as float32), and a
    tampered frame in the file fails it."""
    _, compiled, report, mcap = tiny
    rec, again = showc.check(mcap)
    assert isinstance(rec, Recording) and rec.report is again
    assert again.ok == report.ok
    assert again.closest_approach["distance"] == pytest.approx(
        report.closest_approach["distance"], abs=1e-5
    )
    near = read_mcap(mcap)
    positions = near.positions.copy()
    positions[100, 1] = positions[100, 0] + np.float32(0.2)  # 0.2 * sqrt(3) m away at 10 s
    write_mcap(tmp_path / "near.mcap", replace(near, positions=positions))
    _, bad = showc.check(tmp_path / "near.mcap")
    sep = bad.check("min_separation")
    assert not bad.ok and sep.value == pytest.approx(0.2 * np.sqrt(3), abs=1e-6)
    assert sep.time == pytest.approx(10.0) and sep.drones == (0, 1)


def test_the_inputs_are_named_before_any_work(tiny, monkeypatch):
    """``on_inputs`` sees the show file (or the MCAP) before anything is compiled or read,
    so the CLI can refuse an output that would overwrite one of them."""
    show, _, _, mcap = tiny
    import showc.io.mcap_read
    import showc.pipeline

    def never(*a, **k):
        raise AssertionError("work started before the inputs were checked")

    monkeypatch.setattr(showc.pipeline, "compile_show", never)
    monkeypatch.setattr(showc.io.mcap_read, "read_mcap", never)
    seen = []

    def refuse(inputs):
        seen.append([(p.name, what) for p, what in inputs])
        raise InputError(None, "refused")

    for path in (show, mcap):
        with pytest.raises(InputError, match="refused"):
            showc.check(path, on_inputs=refuse)
    assert seen == [[("show.yaml", "the show file")], [("tiny.mcap", "the MCAP being read")]]


def test_the_cli_check_is_the_library_check(tiny, capsys):
    """`showc check --json FILE.mcap` prints the report ``check`` returns."""
    _, _, _, mcap = tiny
    rc, out, _ = run_cli(capsys, "check", "--json", mcap)
    _, report = showc.check(mcap)
    doc = json.loads(out)
    assert rc == 0 and doc.pop("file") == str(mcap)
    assert doc == json.loads(report.to_json())


def test_compiled_shows_and_recordings_satisfy_the_frames_contract(tiny):
    """Both carry every member of ``Frames`` (their reports every member of ``Verdict``),
    with the documented types: what verify, export and preview read."""
    from showc.model.frames import Frames, Verdict

    _, compiled, _, mcap = tiny
    rec, _ = showc.check(mcap)
    members = sorted(n for n in vars(Frames) if not n.startswith("_"))
    members += ["times", "positions", "colors"]  # from FrameArrays
    for frames in (compiled, rec):
        assert all(hasattr(frames, m) for m in members), type(frames)
        assert frames.times.dtype == np.float64 and frames.times.ndim == 1
        assert frames.positions.dtype == np.float32
        assert frames.positions.shape == (len(frames.times), 4, 3)
        assert frames.colors.dtype == np.uint8 and frames.colors.shape == (len(frames.times), 4, 4)
        for m in (n for n in vars(Verdict) if not n.startswith("_")):
            assert hasattr(frames.report, m)
