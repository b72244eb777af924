"""Audio/visual sync of the preview, measured in headless Chromium.

The show clock (the server's playback) is the master; the page's player (``sync.js``)
keeps an ``<audio>`` element on it. The truth here does not come from the player: every
stamp of the server's clock is recorded (``Sound.history``), the page's
``performance.now()`` is mapped onto the server's monotonic clock by the fastest of 40
round trips, and a sampler in the page records ``(performance.now(), audio.currentTime)``
every 10 ms. Each sample's difference is ``currentTime - offset`` minus the show clock at
that instant. After play, a seek while playing, 2x, 0.5x, pause and a seek while paused,
the median difference over the last second of each phase must be within one preview
frame (1/30 s of show time), and while paused the audio is paused on the show time.

The page is small (320 x 180, no ground grid): Chromium renders WebGL in software here, and a
1280 x 720 page keeps the main thread (the player's timers) busy at about 3 frames a
second. ``SHOWC_SYNC_REPORT=path.json`` keeps the figures.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from showc.preview import PreviewSettings, served
from tests.test_preview_audio import TINY, with_music, write_wav
from tests.test_preview_browser import CHROMIUM, FLAGS

pytestmark = [
    pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed"),
    pytest.mark.timeout(240),
]
OFFSET = 1.5  # s: show time t plays the track at t + 1.5
FRAME = 1.0 / 30.0  # s: one preview frame (PreviewSettings.fps)


def show_at(history: list[tuple[float, float, bool, float]], m: float) -> float:
    """The server's show clock s at its monotonic time ``m`` s, from its stamps."""
    at = [h[1] for h in history]
    k = int(np.searchsorted(at, m, side="right")) - 1
    t, t_at, playing, speed = history[max(k, 0)]
    return t + (m - t_at) * speed if playing else t


@contextlib.contextmanager
def player_page(url: str):
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as pw, tempfile.TemporaryDirectory() as profile:
        ctx = pw.chromium.launch_persistent_context(
            profile,
            executable_path=CHROMIUM,
            args=[*FLAGS, "--autoplay-policy=no-user-gesture-required"],
            headless=True,
            viewport={"width": 320, "height": 180},
        )
        try:
            page = ctx.new_page()
            page.goto(url, wait_until="load", timeout=60_000)
            page.wait_for_function(
                "window.showcAudio && showcAudio.audio.readyState >= 2", timeout=60_000
            )
            yield page
        finally:
            ctx.close()


def page_offset(page) -> float:
    """Server monotonic s minus page performance.now() s, from the fastest round trip."""
    best = (np.inf, 0.0)
    for _ in range(40):
        a = time.monotonic()
        p = page.evaluate("performance.now()")
        b = time.monotonic()
        best = min(best, (b - a, (a + b) / 2 - p / 1000.0))
    assert best[0] < 0.05, f"no round trip under 50 ms (fastest {best[0] * 1e3:.0f} ms)"
    return best[1]


@pytest.fixture(scope="module")
def musical(tmp_path_factory):
    from showc.pipeline import compile_show

    folder = tmp_path_factory.mktemp("sync")
    (folder / "tiny.yaml").write_text(TINY)
    compiled = compile_show(folder / "tiny.yaml")
    write_wav(folder / "track.wav", 30.0, rate=22050)
    return with_music(compiled, folder / "track.wav", offset=OFFSET)


def test_audio_follows_the_show_clock(musical):
    figures = {}
    with served(musical, host="127.0.0.1", port=0, settings=PreviewSettings(stars=0)) as (
        preview,
        url,
    ):
        preview.sound.history = []
        preview.set_ground(False)  # less for software WebGL to draw: the timers run
        preview.start()
        with player_page(url) as page:
            off = page_offset(page)
            page.evaluate(
                "window.__s = []; setInterval(() => { const a = showcAudio.audio;"
                " __s.push([performance.now(), a.currentTime, a.paused]); }, 10)"
            )

            def phase(name: str, seconds: float) -> np.ndarray:
                start = time.monotonic()
                time.sleep(seconds)
                samples = page.evaluate("(() => { const s = __s; __s = []; return s; })()")
                history = list(preview.sound.history)
                rows = []
                for perf, current, paused in samples:
                    m = perf / 1000.0 + off
                    if m >= start:
                        rows.append((m - start, current - OFFSET - show_at(history, m), paused))
                d = np.asarray(rows, dtype=np.float64)
                assert len(d) >= 10, f"{name}: the page sampled {len(d)} times"
                last = np.abs(d[d[:, 0] > seconds - 1.0, 1])
                off_frame = np.nonzero(np.abs(d[:, 1]) > FRAME)[0]
                settled = (
                    0.0 if not len(off_frame) else float(d[min(off_frame[-1] + 1, len(d) - 1), 0])
                )
                figures[name] = {
                    "median_ms": round(float(np.median(last)) * 1e3, 1),
                    "max_ms": round(float(last.max()) * 1e3, 1),
                    "settled_s": round(settled, 2),
                    "samples": int(len(d)),
                }
                return d

            preview.set_time(5.0)
            preview.play()
            playing = [phase("play", 4.0)]
            preview.set_time(9.0)  # a scrub while playing
            playing.append(phase("seek while playing", 3.0))
            preview.set_speed(2.0)
            playing.append(phase("speed 2x", 3.0))
            preview.set_time(4.0)
            preview.set_speed(0.5)
            playing.append(phase("seek + speed 0.5x", 3.0))
            preview.pause()
            paused = phase("pause", 2.0)
            preview.set_time(3.0)
            parked = phase("seek while paused", 2.0)
            assert not page.evaluate("showcAudio.blocked()")
    if os.environ.get("SHOWC_SYNC_REPORT"):
        Path(os.environ["SHOWC_SYNC_REPORT"]).write_text(json.dumps(figures, indent=1))
    for name, f in figures.items():
        assert f["median_ms"] <= FRAME * 1e3, (name, figures)
    for d in playing:  # the audio plays: not paused over the last second
        assert not d[d[:, 0] > d[-1, 0] - 1.0, 2].any()
    for d in (paused, parked):
        tail = d[d[:, 0] > 1.0]
        assert tail[:, 2].all(), "the audio pauses with the show"
        assert np.abs(tail[:, 1]).max() <= 0.002, "and waits on the show time"
