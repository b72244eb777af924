"""In-process tests of the viser preview: drive the controls from Python, check the scene.

The synthetic show (``make_show``) is built here so the tests need no pipeline: a few
hundred drones take off from a home grid, form a vertical ring seen from the audience,
hold it, morph into a square and land. Colours are distinctive: the left half of the
fleet magenta, the right half green, then all cyan in the square. ``near_miss=True``
plants two drones converging during the ring hold so the safety overlay has work to do.
``tests/test_preview_browser.py`` reuses ``make_show``.
"""

from __future__ import annotations

import contextlib
import io
import os
import signal
import subprocess
import sys
import threading
import time
import urllib.request
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.distance import pdist, squareform

from showc.preview import (
    Preview,
    PreviewSettings,
    formation_label,
    frame_at,
    led_rgb,
    near_misses,
    serve,
)
from showc.show import Finding, FlightPlan, HomeGrid, InputError, Limits

MAGENTA = (255, 0, 255)
GREEN = (0, 255, 90)
CYAN = (0, 220, 255)


@dataclass(frozen=True)
class FakeReport:
    """What the preview reads from a ``showc.verify.Report``."""

    ok: bool
    findings: tuple[Finding, ...] = ()

    @property
    def warnings(self) -> tuple[Finding, ...]:
        return tuple(f for f in self.findings if f.severity == "warning")


@dataclass(frozen=True)
class FakeShow:
    """The CompiledShow attributes the preview uses."""

    name: str
    limits: Limits
    plan: FlightPlan
    times: np.ndarray
    positions: np.ndarray
    colors: np.ndarray
    report: Any


def make_show(n: int = 300, *, rate: float = 10.0, near_miss: bool = False) -> FakeShow:
    """A ring-then-square show of ``n`` drones sampled at ``rate`` Hz (vectorised)."""
    home = HomeGrid(spacing=3.0).positions(n)
    ang = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    radius = 2.2 * n / (2 * np.pi)  # 2.2 m between neighbours: outside the amber margin
    ring = np.stack([radius * np.cos(ang), np.zeros(n), radius + 12 + radius * np.sin(ang)], 1)
    side = int(np.ceil(np.sqrt(n)))
    r, c = np.divmod(np.arange(n), side)
    square = np.stack([(c - side / 2) * 2.5, np.full(n, 5.0), 15 + r * 2.5], 1)
    key_t = np.array([0.0, 12.0, 18.0, 26.0, 30.0, 40.0])
    key_p = np.stack([home, ring, ring, square, square, home])
    labels = ("home", "ring", "ring", "square", "square", "land")
    left = ring[:, 0] < 0
    key_c = np.zeros((len(key_t), n, 4), dtype=np.uint8)
    key_c[..., 3] = 255
    key_c[:3, left, :3] = MAGENTA
    key_c[:3, ~left, :3] = GREEN
    key_c[3:, :, :3] = CYAN
    plan = FlightPlan(key_t, key_p, key_c, labels)

    times = np.round(np.arange(0.0, key_t[-1] + 1e-9, 1.0 / rate), 9)
    k = np.clip(np.searchsorted(key_t, times, side="right") - 1, 0, len(key_t) - 2)
    w = ((times - key_t[k]) / (key_t[k + 1] - key_t[k]))[:, None, None]
    positions = (key_p[k] + w * (key_p[k + 1] - key_p[k])).astype(np.float32)
    colors = key_c[k].copy()
    findings: tuple[Finding, ...] = ()
    if near_miss:
        # Drones 0 and 1 (neighbours on the ring) close to 1.0 m at t = 15 s and back.
        hold = (times >= 12.0) & (times <= 18.0)
        squeeze = np.clip(1.0 - np.abs(times - 15.0) / 3.0, 0.0, 1.0)[hold]
        mid = (positions[hold, 0] + positions[hold, 1]) / 2
        half = (positions[hold, 1] - positions[hold, 0]) / 2
        gap = np.linalg.norm(half, axis=1, keepdims=True)
        target = (gap - squeeze[:, None] * (gap - 0.5)) / gap  # half-gap shrinks to 0.5 m
        positions[hold, 0] = mid - half * target
        positions[hold, 1] = mid + half * target
        findings = (
            Finding(
                "min_separation",
                "drones 0 and 1 are 1.00 m apart (limit 1.5 m)",
                time=15.0,
                drones=(0, 1),
                value=1.0,
                limit=1.5,
                end=15.5,
                where="ring",
            ),
            Finding("max_speed_xy", "drone 7 reaches 8.4 m/s", time=20.0, drones=(7,)),
        )
    report = FakeReport(ok=not findings, findings=findings)
    return FakeShow("synthetic ring", Limits(), plan, times, positions, colors, report)


SMALL = make_show(12)


# --------------------------------------------------------------------------- fixtures
@contextlib.contextmanager
def viser_server():
    import viser

    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        yield server
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


@pytest.fixture(scope="module")
def server():
    with viser_server() as s:
        yield s


@pytest.fixture(scope="module")
def player():
    """A Preview of SMALL on its own server, for property tests (module scope)."""
    with viser_server() as s:
        yield Preview(SMALL, s, settings=PreviewSettings(stars=0))


@pytest.fixture(scope="module")
def show() -> FakeShow:
    return make_show(300, near_miss=True)


@pytest.fixture
def preview(server, show) -> Preview:
    server.scene.reset()
    server.gui.reset()
    return Preview(show, server, settings=PreviewSettings(stars=50))


def brute_pairs(points: np.ndarray, below: float) -> set[tuple[int, int]]:
    d = squareform(pdist(points.astype(np.float64)))
    i, j = np.nonzero(np.triu(d < below, k=1))
    return set(zip(i.tolist(), j.tolist(), strict=True))


# --------------------------------------------------------------------------- scene == frame
def test_slider_at_a_frame_shows_that_frame(preview, show):
    for k in (0, 57, 150, 251, len(show.times) - 1):
        preview.time_slider.value = float(show.times[k])
        assert preview.frame == k
        np.testing.assert_array_equal(preview.scene_points(), show.positions[k])
        np.testing.assert_array_equal(preview.scene_colors(), show.colors[k, :, :3])
        assert preview.scene_points().dtype == np.float32


def test_slider_between_frames_is_the_straight_segment(preview, show):
    t = 7.25  # between frames 72 and 73 at 10 Hz
    preview.time_slider.value = t
    w = (t - show.times[72]) / (show.times[73] - show.times[72])
    expected = show.positions[72] + np.float32(w) * (show.positions[73] - show.positions[72])
    np.testing.assert_allclose(preview.scene_points(), expected, atol=1e-4)
    np.testing.assert_array_equal(preview.scene_colors(), show.colors[72, :, :3])
    assert preview.time == pytest.approx(t)


def test_distinctive_colours_reach_the_scene(preview):
    preview.set_time(15.0)
    rgb = {tuple(c) for c in preview.scene_colors().tolist()}
    assert rgb == {MAGENTA, GREEN}
    preview.jump_to_formation("square")
    assert {tuple(c) for c in preview.scene_colors().tolist()} == {CYAN}


# --------------------------------------------------------------------------- safety overlay
@pytest.mark.parametrize("t", [0.0, 13.7, 14.4, 15.0, 16.2, 21.3])
def test_highlighted_drones_are_the_close_pairs(preview, show, t):
    preview.set_time(t)
    pts = preview.scene_points()
    danger = brute_pairs(pts, show.limits.min_separation)
    near = brute_pairs(pts, show.limits.min_separation * 1.25)
    got = preview.near
    assert set(map(tuple, got.pairs[got.danger].tolist())) == danger
    assert set(map(tuple, got.pairs.tolist())) == near
    red = sorted({d for p in danger for d in p})
    np.testing.assert_array_equal(got.danger_drones, red)
    amber = sorted({d for p in near for d in p} - set(red))
    np.testing.assert_array_equal(got.warning_drones, amber)
    # What is drawn: halos on exactly those drones, one line per pair.
    assert preview.danger_cloud.visible == bool(red)
    if red:
        np.testing.assert_array_equal(preview.danger_cloud.points, pts[red])
    assert preview.warning_cloud.visible == bool(amber)
    if amber:
        np.testing.assert_array_equal(preview.warning_cloud.points, pts[amber])
    assert preview.pair_lines.visible == bool(near)
    if near:
        assert len(preview.pair_lines.points) == len(near)


def test_planted_near_miss_is_red_at_its_time_and_clear_before(preview):
    preview.set_time(15.0)
    assert (0, 1) in set(map(tuple, preview.near.pairs[preview.near.danger].tolist()))
    assert preview.near.distances[0] == pytest.approx(1.0, abs=1e-4)
    assert "**1** pair(s) < 1.5 m" in preview.near_md.content
    preview.set_time(11.0)  # before the planted squeeze: only whatever the flight itself has
    pts = preview.scene_points()
    assert len(preview.near.pairs) == len(brute_pairs(pts, 1.875))


def test_overlay_off_hides_highlights(preview):
    preview.set_time(15.0)
    assert preview.danger_cloud.visible
    preview.overlay_checkbox.value = False
    assert not preview.danger_cloud.visible and not preview.pair_lines.visible
    assert len(preview.near.pairs) == 0
    preview.overlay_checkbox.value = True
    assert preview.danger_cloud.visible


def test_findings_list_jumps_to_each(preview, show):
    findings = show.report.findings
    assert preview.findings_dropdown.options[0].startswith("1. 15.00 s min_separation [0,1]")
    preview.findings_dropdown.value = preview.findings_dropdown.options[1]
    assert preview.time == pytest.approx(findings[1].time)
    np.testing.assert_array_equal(preview.focus_cloud.points, preview.scene_points()[[7]])
    preview.play()
    preview.findings_dropdown.value = preview.findings_dropdown.options[0]
    assert not preview.playing
    assert preview.time == pytest.approx(15.25)  # the middle of its interval 15.0-15.5 s
    np.testing.assert_array_equal(preview.focus_cloud.points, preview.scene_points()[[0, 1]])
    assert "FAILED" in preview.safety_md.content and "2 finding" in preview.safety_md.content


def test_highlights_equal_what_the_verifier_reports(server):
    """Run the real verifier on the show and compare with the overlay frame by frame."""
    from showc.verify import VerifyOptions, verify

    show = make_show(300, near_miss=True)
    # every violation listed (2,834 here; verify lists 1,000 per check by default)
    full = VerifyOptions(max_findings=100_000)
    report = verify(show.times, show.positions, limits=show.limits, plan=show.plan, options=full)
    seps = [f for f in report.findings if f.check == "min_separation"]
    assert not report.ok and len(seps) > 100  # straight-line transitions cross a lot
    intervals: dict[tuple[int, int], list[tuple[float, float]]] = {}
    for f in seps:
        intervals.setdefault(tuple(sorted(f.drones)), []).append((f.time, f.end))
    server.scene.reset()
    server.gui.reset()
    preview = Preview(replace(show, report=report), server, settings=PreviewSettings(stars=0))
    eps = 1e-3  # s: at an interval's ends the distance is min_separation itself
    checked = 0
    for t in show.times[::4]:
        preview.set_time(float(t))
        red = set(map(tuple, preview.near.pairs[preview.near.danger].tolist()))
        inside = {p for p, ivs in intervals.items() if any(a + eps < t < b - eps for a, b in ivs)}
        edge = {
            p
            for p, ivs in intervals.items()
            if any(abs(t - a) <= eps or abs(t - b) <= eps for a, b in ivs)
        }
        assert inside <= red <= inside | edge, t
        checked += len(red)
    assert checked > 1000
    # The list holds the first 200 findings (by time) and each jump shows its pair in red.
    assert len(preview.findings_dropdown.options) == 200
    assert "first 200 of a kind listed" in preview.safety_md.content
    # Separation findings come first in the filter; choosing it lists only them.
    first = preview.check_dropdown.options[1]
    assert first == f"min_separation ({len(seps)})"
    preview.set_time(33.0)
    preview.check_dropdown.value = first
    assert preview.time == 33.0  # refilling the list does not jump
    options = preview.findings_dropdown.options
    assert len(options) == 200 and all(" min_separation " in o for o in options)
    for option in options[::23]:
        preview.findings_dropdown.value = option
        preview.finding_button.value = True  # "Go to finding" (the first is already selected)
        f = preview.findings[int(option.split(".")[0]) - 1]
        assert preview.time == pytest.approx(0.5 * (f.time + f.end))
        assert tuple(sorted(f.drones)) in set(
            map(tuple, preview.near.pairs[preview.near.danger].tolist())
        )
        np.testing.assert_array_equal(
            preview.focus_cloud.points, preview.scene_points()[list(f.drones)]
        )


# --------------------------------------------------------------------------- timeline
def test_play_advance_speed_and_loop(preview, show):
    preview.set_time(1.0)
    preview.play_button.value = True  # click
    assert preview.playing and preview.play_button.label == "Pause"
    preview.advance(0.5)
    assert preview.time == pytest.approx(1.5)
    preview.speed_dropdown.value = "4x"
    preview.advance(0.5)
    assert preview.time == pytest.approx(3.5)
    np.testing.assert_allclose(
        preview.scene_points(), frame_at(show.times, show.positions, show.colors, 3.5)[0]
    )
    assert preview.time_slider.value == pytest.approx(3.5)
    preview.set_speed(8.0)
    preview.set_time(39.0)
    preview.advance(0.5)  # 4 s past 39 s wraps to 3 s of a 40 s show
    assert preview.playing and preview.time == pytest.approx(3.0)
    preview.loop_checkbox.value = False
    preview.set_time(39.0)
    preview.advance(0.5)
    assert not preview.playing and preview.time == pytest.approx(40.0)
    assert preview.play_button.label == "Play"
    preview.play()  # at the end: restarts
    assert preview.playing and preview.time == pytest.approx(0.0)
    preview.play_button.value = True
    assert not preview.playing
    preview.advance(1.0)
    assert preview.time == pytest.approx(0.0)


@settings(max_examples=30, deadline=None)
@given(
    # Before the end: play() at the end restarts from 0 by design (tested on its own).
    start=st.floats(0.0, 40.0, exclude_max=True),
    speed=st.sampled_from([0.25, 0.5, 1.0, 2.0, 4.0, 8.0]),
    steps=st.lists(st.floats(0.0, 3.0), min_size=1, max_size=8),
    loop=st.booleans(),
)
def test_playback_is_wall_time_times_speed(player, start, speed, steps, loop):
    """Property: however the wall time is chopped into steps, the show time is the same."""
    p = player
    p.set_loop(loop)
    p.set_speed(speed)
    p.set_time(start)
    p.play()
    for dt in steps:
        p.advance(dt)
    total = start + speed * sum(steps)
    if loop:
        expected = total % 40.0 if total >= 40.0 else total
        # A wrap lands the same place whatever the chopping, up to float rounding.
        assert (
            p.time == pytest.approx(expected, abs=1e-6) or abs(abs(p.time - expected) - 40.0) < 1e-6
        )
        assert p.playing
    else:
        assert p.time == pytest.approx(min(total, 40.0), abs=1e-9)
        assert p.playing == (total < 40.0)
    assert 0.0 <= p.time <= 40.0
    np.testing.assert_array_equal(
        p.scene_points(), frame_at(SMALL.times, SMALL.positions, SMALL.colors, p.time)[0]
    )


def test_slider_events_during_a_slow_render_are_coalesced(preview, monkeypatch):
    """Events arriving while a frame renders collapse to the newest: no backlog, no lag."""
    rendered: list[float] = []
    real = Preview.set_time

    def slow(self, t):
        rendered.append(t)
        time.sleep(0.3)
        real(self, t)

    monkeypatch.setattr(Preview, "set_time", slow)
    first = threading.Thread(target=preview.scrub, args=(1.0,))
    first.start()
    while not rendered:
        time.sleep(0.005)
    for t in (2.0, 3.0, 4.0, 5.0):  # a drag, while frame 1.0 is still rendering
        preview.time_slider.value = t
    first.join(timeout=10)
    assert rendered == [1.0, 5.0]
    assert preview.time == 5.0


def test_speed_is_clamped_to_the_supported_range(preview):
    preview.set_speed(100.0)
    assert preview.speed == 8.0 and preview.speed_dropdown.value == "8x"
    preview.set_speed(0.01)
    assert preview.speed == 0.25 and preview.speed_dropdown.value == "0.25x"


def test_step_frames(preview, show):
    preview.set_time(7.25)
    preview.step_buttons.value = preview.step_buttons.options[1]  # "frame >"
    assert preview.frame == 73 and preview.time == pytest.approx(show.times[73])
    preview.step_buttons.value = preview.step_buttons.options[0]  # "< frame"
    assert preview.frame == 72
    preview.set_time(7.25)
    preview.step(-1)  # between frames: back to the frame just before
    assert preview.time == pytest.approx(show.times[72])
    preview.set_time(0.0)
    preview.step(-1)
    assert preview.frame == 0
    preview.set_time(40.0)
    preview.step(+3)
    assert preview.frame == len(show.times) - 1


def test_jump_to_formation_by_name(preview, show):
    assert preview.formation_names == ("home", "ring", "square", "land")
    preview.formation_dropdown.value = "square"
    assert preview.time == pytest.approx(26.0)
    np.testing.assert_array_equal(preview.scene_points(), show.positions[260])
    assert "`square`" in preview.status_md.content and "26.00 s" in preview.status_md.content
    preview.set_time(20.0)
    preview.formation_button.value = True  # "Go to formation" re-jumps to the selection
    assert preview.time == pytest.approx(26.0)
    preview.set_time(5.0)
    assert preview.formation == "home -> ring"
    assert "`home -> ring`" in preview.status_md.content
    assert preview.formation_dropdown.value == "ring"  # in a transition: the next formation
    preview.set_time(14.0)  # the dropdown follows the show without jumping
    assert preview.formation_dropdown.value == "ring" and preview.time == pytest.approx(14.0)


def test_trails_follow_the_last_seconds(preview, show):
    preview.set_time(10.0)
    preview.trails_checkbox.value = True
    seg = preview.trail_lines.points
    k = preview.settings.trail_samples
    assert preview.trail_lines.visible and seg.shape == (k * show.positions.shape[1], 2, 3)
    # The newest segment of each drone starts at its current position.
    np.testing.assert_allclose(seg[: show.positions.shape[1], 0], preview.scene_points(), atol=1e-5)
    # Trails fade from 80 % of the LED colour at the drone to black at the tail.
    n = show.positions.shape[1]
    cols = preview.trail_lines.colors
    np.testing.assert_array_equal(
        cols[:n, 0], (0.8 * preview.scene_colors().astype(float)).astype(np.uint8)
    )
    np.testing.assert_array_equal(cols[-n:, 1], 0)
    preview.trail_slider.value = 1.0
    np.testing.assert_allclose(
        preview.trail_lines.points[-show.positions.shape[1] :, 1],
        frame_at(show.times, show.positions, show.colors, 9.0)[0],
        atol=1e-4,
    )
    preview.trails_checkbox.value = False
    assert not preview.trail_lines.visible


def test_playback_thread_follows_the_wall_clock(preview):
    preview.set_speed(2.0)
    preview.set_time(0.0)
    preview.play()
    rendered = preview.frames_rendered
    t0 = time.monotonic()
    preview.start()
    time.sleep(0.6)
    preview.close()
    elapsed = time.monotonic() - t0
    assert 0.0 < preview.time <= 2.0 * elapsed + 1e-6
    frames = preview.frames_rendered - rendered
    assert 1 <= frames <= preview.settings.fps * elapsed + 2  # capped, never queued up


def test_camera_starts_on_the_audience_side(preview, show):
    cam = preview.server.initial_camera
    lo = show.positions.reshape(-1, 3).min(axis=0)
    hi = show.positions.reshape(-1, 3).max(axis=0)
    assert cam.position[1] < lo[1]  # south of everything
    view = np.asarray(cam.look_at) - np.asarray(cam.position)
    assert view[1] > 0 and abs(view[0]) < 1e-6  # looking north, straight on
    assert lo[0] <= cam.look_at[0] <= hi[0] and 0.0 < cam.look_at[2] <= hi[2]


def test_a_recording_read_back_from_mcap_previews_the_same(server, show, tmp_path):
    from showc.export import read_mcap, write_mcap

    write_mcap(tmp_path / "s.mcap", replace(show, report=None))  # FakeReport is no Verdict
    rec = read_mcap(tmp_path / "s.mcap")
    server.scene.reset()
    server.gui.reset()
    p = Preview(rec, server, settings=PreviewSettings(stars=0))
    assert p.formation_names == ("home", "ring", "square", "land")
    assert p.safety_md.content == "No verification report."  # a recording carries none
    p.formation_dropdown.value = "square"
    np.testing.assert_array_equal(p.scene_points(), show.positions[260])
    np.testing.assert_array_equal(p.scene_colors(), show.colors[260, :, :3])
    p.set_time(15.0)
    assert (0, 1) in set(map(tuple, p.near.pairs[p.near.danger].tolist()))


def test_a_single_frame_show_still_works(server, show):
    one = replace(show, times=show.times[:1], positions=show.positions[:1], colors=show.colors[:1])
    server.scene.reset()
    server.gui.reset()
    p = Preview(one, server, settings=PreviewSettings(stars=0))
    p.play()
    p.advance(1.0)
    p.step(+1)
    p.step(-1)
    assert p.time == 0.0 and not p.playing and p.frame == 0
    np.testing.assert_array_equal(p.scene_points(), show.positions[0])


def test_bad_arrays_are_input_errors(server, show):
    with pytest.raises(InputError, match="positions must be"):
        Preview(replace(show, positions=show.positions[:, :, :2]), server)
    with pytest.raises(InputError, match="colors must be"):
        Preview(replace(show, colors=show.colors[:-1]), server)
    with pytest.raises(InputError, match="no drones"):
        Preview(replace(show, positions=show.positions[:, :0], colors=show.colors[:, :0]), server)
    with pytest.raises(InputError, match="strictly increasing"):
        Preview(replace(show, times=show.times[::-1].copy()), server)


# --------------------------------------------------------------------------- serve
def test_serve_reports_its_url_serves_the_client_and_stops(show):
    urls: list[str] = []
    stop = threading.Event()
    thread = threading.Thread(
        target=serve, args=(show,), kwargs={"port": 0, "on_ready": urls.append, "stop": stop}
    )
    thread.start()
    try:
        deadline = time.monotonic() + 30
        while not urls and time.monotonic() < deadline:
            time.sleep(0.05)
        assert urls and urls[0].startswith("http://127.0.0.1:")
        with urllib.request.urlopen(urls[0], timeout=10) as resp:
            assert resp.status == 200 and b"<html" in resp.read(2000).lower()
    finally:
        stop.set()
        thread.join(timeout=20)
    assert not thread.is_alive()


def test_ctrl_c_shuts_down_cleanly_and_quietly(tmp_path):
    """A real process: serve() prints nothing itself, and SIGINT ends it with exit code 0."""
    root = Path(__file__).resolve().parents[1]
    code = (
        "from tests.test_preview import make_show\n"
        "from showc.preview import serve\n"
        "serve(make_show(40), port=0, on_ready=lambda url: print('READY', url, flush=True))\n"
        "print('RETURNED', flush=True)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(root)}
    proc = subprocess.Popen(
        [sys.executable, "-c", code],
        cwd=root,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stdout.readline()
        assert line.startswith("READY http://127.0.0.1:"), line + proc.stderr.read()
        url = line.split()[1]
        with urllib.request.urlopen(url, timeout=10) as resp:
            assert resp.status == 200
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    assert out == "RETURNED\n"  # viser's own banner and "Server stopped" are swallowed
    assert "Traceback" not in err


# --------------------------------------------------------------------------- pure helpers
@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(0, 60),
    seed=st.integers(0, 2**31 - 1),
    box=st.floats(1.0, 20.0),
    dmin=st.floats(0.1, 3.0),
)
def test_near_misses_equal_brute_force(n, seed, box, dmin):
    pts = np.random.default_rng(seed).uniform(0, box, (n, 3)).astype(np.float32)
    got = near_misses(pts, dmin, dmin * 1.25)
    if n < 2:
        assert len(got.pairs) == 0
        return
    assert set(map(tuple, got.pairs.tolist())) == brute_pairs(pts, dmin * 1.25)
    assert set(map(tuple, got.pairs[got.danger].tolist())) == brute_pairs(pts, dmin)
    assert np.all(np.diff(got.distances) >= 0)


@settings(max_examples=40, deadline=None)
@given(t=st.floats(-5.0, 50.0))
def test_frame_at_lies_on_the_segment_and_hits_frames(t):
    show = SMALL
    pos, rgb, k = frame_at(show.times, show.positions, show.colors, t)
    tc = min(max(t, 0.0), 40.0)
    assert show.times[k] <= tc + 1e-12
    assert k == len(show.times) - 1 or tc < show.times[k + 1]
    lo = np.minimum(show.positions[k], show.positions[min(k + 1, len(show.times) - 1)])
    hi = np.maximum(show.positions[k], show.positions[min(k + 1, len(show.times) - 1)])
    assert np.all(pos >= lo - 1e-4) and np.all(pos <= hi + 1e-4)
    np.testing.assert_array_equal(rgb, show.colors[k, :, :3])
    pk, _, kk = frame_at(show.times, show.positions, show.colors, float(show.times[k]))
    assert kk == k
    np.testing.assert_array_equal(pk, show.positions[k])


def test_alpha_is_brightness():
    rgba = np.array([[255, 100, 0, 255], [255, 100, 0, 0], [200, 100, 50, 128]], dtype=np.uint8)
    np.testing.assert_array_equal(led_rgb(rgba), [[255, 100, 0], [0, 0, 0], [100, 50, 25]])


def test_formation_label_in_holds_and_transitions():
    plan = SMALL.plan
    assert formation_label(plan, 0.0) == "home"
    assert formation_label(plan, 6.0) == "home -> ring"
    assert formation_label(plan, 12.0) == "ring"
    assert formation_label(plan, 15.0) == "ring"
    assert formation_label(plan, 20.0) == "ring -> square"
    assert formation_label(plan, 40.0) == "land"
    assert formation_label(None, 3.0) == ""


# --------------------------------------------------------------------------- foreign pages
@pytest.fixture(scope="module")
def served():
    """One real preview on a free loopback port: (port, stop)."""
    urls: list[str] = []
    stop = threading.Event()
    thread = threading.Thread(
        target=serve,
        args=(make_show(20),),
        kwargs={"port": 0, "on_ready": urls.append, "stop": stop},
    )
    thread.start()
    deadline = time.monotonic() + 30
    while not urls and time.monotonic() < deadline:
        time.sleep(0.05)
    assert urls, "the preview did not start"
    yield int(urls[0].rsplit(":", 1)[1])
    stop.set()
    thread.join(timeout=20)


def raw_request(port: int, headers: list[tuple[str, str]], websocket: bool = True) -> int:
    """The HTTP status the preview answers a hand-written request with (a browser's
    headers are exactly what a foreign page can make it send)."""
    import socket

    import viser

    lines = ["GET / HTTP/1.1", *(f"{k}: {v}" for k, v in headers)]
    if websocket:
        lines += [
            "Upgrade: websocket",
            "Connection: Upgrade",
            "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==",
            "Sec-WebSocket-Version: 13",
            f"Sec-WebSocket-Protocol: viser-v{viser.__version__}",
        ]
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        s.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
        head = b""
        while b"\r\n" not in head:
            chunk = s.recv(4096)
            if not chunk:
                break
            head += chunk
    return int(head.split(b" ", 2)[1])


@pytest.mark.parametrize(
    ("headers", "websocket", "status"),
    [
        ([("Host", "127.0.0.1:{p}")], True, 101),  # a script without Origin
        ([("Host", "127.0.0.1:{p}"), ("Origin", "http://127.0.0.1:{p}")], True, 101),
        ([("Host", "localhost:{p}"), ("Origin", "http://localhost:{p}")], True, 101),
        ([("Host", "127.0.0.1:{p}")], False, 200),
        # cross-site websocket hijacking: any page the user visits
        ([("Host", "127.0.0.1:{p}"), ("Origin", "http://evil.example")], True, 403),
        ([("Host", "127.0.0.1:{p}"), ("Origin", "http://evil.example:{p}")], True, 403),
        ([("Host", "127.0.0.1:{p}"), ("Origin", "http://127.0.0.1:1")], True, 403),
        ([("Host", "127.0.0.1:{p}"), ("Origin", "https://127.0.0.1:{p}")], True, 403),
        ([("Host", "127.0.0.1:{p}"), ("Origin", "null")], True, 403),
        # DNS rebinding: evil.example now resolves to 127.0.0.1
        ([("Host", "evil.example:{p}"), ("Origin", "http://evil.example:{p}")], True, 403),
        ([("Host", "evil.example:{p}")], False, 403),
        ([("Host", "127.0.0.1:{p}"), ("Host", "evil.example:{p}")], True, 403),
        ([("Host", "127.0.0.1:1")], True, 403),
        ([], True, 403),
    ],
)
def test_preview_refuses_foreign_origins_and_hosts(served, headers, websocket, status):
    given = [(k, v.format(p=served)) for k, v in headers]
    assert raw_request(served, given, websocket=websocket) == status


def test_the_websockets_hook_is_removed_after_start(served):
    import websockets.asyncio.server as ws_server

    assert ws_server.serve.__name__ == "serve" and isinstance(ws_server.serve, type)


@pytest.mark.parametrize(
    ("host", "bind", "url_host", "every", "exposed"),
    [
        ("127.0.0.1", "127.0.0.1", "127.0.0.1", False, False),
        ("127.1", "127.0.0.1", "127.0.0.1", False, False),  # inet_aton shorthand
        ("0x7f000001", "127.0.0.1", "127.0.0.1", False, False),
        ("0", "0.0.0.0", "127.0.0.1", True, True),  # `--host 0` is every interface
        ("0.0.0.0", "0.0.0.0", "127.0.0.1", True, True),
        ("localhost", "localhost", "localhost", False, False),
    ],
)
def test_host_is_normalised_to_the_address_it_means(host, bind, url_host, every, exposed):
    from showc.preview import check_address

    a = check_address(host, 8080)
    assert (a.bind, a.url_host, a.all_interfaces, a.exposed) == (bind, url_host, every, exposed)
    assert a.url(8080) == f"http://{url_host}:8080"


def test_cli_warns_when_the_preview_is_reachable_from_the_network(capsys, monkeypatch, tmp_path):
    import showc.preview
    from showc.cli import main

    seen = {}
    monkeypatch.setattr(showc.preview, "serve", lambda data, **kw: seen.update(kw))
    show = tmp_path / "s.yaml"
    show.write_text("x: 1\n")  # never loaded: fails after the address is checked
    rc = main(["preview", str(show), "--host", "0", "--port", "0"])
    out, err = capsys.readouterr()
    assert rc == 2
    assert "warning: --host 0 listens on every network interface (0.0.0.0)" in err
    rc = main(["preview", str(show), "--port", "0"])
    assert "warning" not in capsys.readouterr().err


# --------------------------------------------------------------------------- package layout
MATHS_MODULES = (
    "frames",
    "timeline",
    "nearmiss",
    "findings",
    "camera",
    "playback",
    "settings",
    "access",
    "scene",
    "soundtrack",
    "audio",
    "sound",
)


def test_maths_modules_import_without_viser():
    """With viser unimportable, the maths modules and the package itself still import and
    compute; only ``Preview`` (which needs viser) fails, and only when asked for."""
    code = (
        "import sys\n"
        "sys.modules['viser'] = None\n"
        "import numpy as np\n"
        + "".join(f"import showc.preview.{m}\n" for m in MATHS_MODULES)
        + "import showc.preview as p\n"
        "pos, rgb, k = p.frame_at(np.array([0.0, 1.0]), np.zeros((2, 3, 3)),\n"
        "                         np.full((2, 3, 4), 255, np.uint8), 0.5)\n"
        "assert k == 0 and pos.shape == (3, 3)\n"
        "assert len(p.near_misses(np.zeros((3, 3)), 1.0, 1.0).pairs) == 3\n"
        "p.check_address('127.0.0.1', 0)\n"
        "try:\n"
        "    p.Preview\n"
        "except ImportError:\n"
        "    print('NO VISER')\n"
    )
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=root,
        env={**os.environ, "PYTHONPATH": str(root)},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout == "NO VISER\n"


def test_only_the_panel_app_and_server_import_viser():
    """Parse every module of the package: viser imported at run time (not only for type
    hints) by exactly the three modules that build GUI controls or a server."""
    import ast

    folder = Path(__file__).resolve().parents[1] / "showc" / "preview"
    importers = set()
    for path in folder.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in tree.body:  # top level; `if TYPE_CHECKING:` blocks are not
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            if any(n == "viser" or n.startswith("viser.") for n in names):
                importers.add(path.stem)
    assert importers == {"panel", "app", "server"}
    assert set(MATHS_MODULES) | importers | {"__init__"} == {p.stem for p in folder.glob("*.py")}


def test_every_name_of_the_single_module_preview_still_imports():
    import showc.preview as p
    from showc.preview.app import Preview as AppPreview
    from showc.preview.server import serve as real_serve

    old = (
        "NearMisses Preview PreviewSettings ServeAddress check_address finding_time "
        "formation_label frame_at near_misses request_refusal serve led_rgb audience_camera "
        "DANGER_RGB WARNING_RGB FOCUS_RGB SPEEDS STEP_OPTIONS MAX_FINDINGS_LISTED "
        "MAX_DRAWN_PAIRS TRAIL_SEGMENT_BUDGET _finding_text"
    ).split()
    assert all(hasattr(p, name) for name in old)
    assert p.Preview is AppPreview and p.serve is real_serve
    assert set(p.__all__) <= set(dir(p))
    with pytest.raises(AttributeError):
        p.no_such_name  # noqa: B018


@settings(max_examples=60, deadline=None)
@given(
    start=st.floats(0.0, 40.0),
    speed=st.floats(0.0, 20.0),
    steps=st.lists(st.floats(0.0, 3.0), min_size=1, max_size=8),
    loop=st.booleans(),
)
def test_playback_state_machine_alone(start, speed, steps, loop):
    """``Playback`` without a scene: time = start + speed x wall time, wrapped or stopped
    at the end, speed clamped to 0.25..8, as the brute-force sum says."""
    from showc.preview.playback import Playback

    pb = Playback(SMALL.times, loop=loop)
    pb.seek(start)
    pb.set_speed(speed)
    assert pb.speed == min(max(speed, 0.25), 8.0)
    pb.play()
    t0 = 0.0 if start >= 40.0 else start  # play() at the end restarts
    total = t0 + pb.speed * sum(steps)
    for dt in steps:
        assert pb.advance(dt)  # playing (stopping happens inside the last step)
        if not pb.playing:
            break
    if loop:
        assert pb.playing and 0.0 <= pb.time < 40.0
        assert abs((pb.time - total) / 40.0 - round((pb.time - total) / 40.0)) < 1e-9
    else:
        assert pb.time == pytest.approx(min(total, 40.0), abs=1e-9)
        assert pb.playing == (total < 40.0)
    pb.pause()
    assert not pb.advance(1.0)
