"""The preview in a real browser: headless Chromium renders the viser client over WebGL.

Starts the preview on a free loopback port, opens it in Debian's ``chromium`` (driven
by Playwright through ``executable_path``, so Playwright downloads nothing) with a fresh
profile and software WebGL, and counts pixels in the drones' colours in screenshots:
the ring's magenta half must be drawn left of its green half (audience view from -y),
the planted near miss must show a red halo, and a jump to the next formation must reach
the browser (cyan square, no magenta left), and the page's Play / Pause buttons must
drive playback on the server. Skipped only where Chromium is absent.

Set ``SHOWC_PREVIEW_SCREENSHOT=path.png`` to keep the ring screenshot.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from showc.preview import DANGER_RGB, Preview, PreviewSettings
from tests.test_preview import CYAN, GREEN, MAGENTA, make_show, viser_server

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = [
    "--headless=new",
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
VIEW = {"width": 1280, "height": 720}

pytestmark = [
    pytest.mark.skipif(
        CHROMIUM is None,
        reason="Chromium is not installed (apt-get install -y chromium); .ci/run installs it",
    ),
    pytest.mark.timeout(240),
]


def colour_mask(img: np.ndarray, rgb: tuple[int, int, int], tol: int = 40) -> np.ndarray:
    """(H, W) bool: pixels of ``img`` (H, W, 3) within ``tol`` of ``rgb`` on every channel."""
    return np.all(np.abs(img.astype(np.int16) - np.asarray(rgb, dtype=np.int16)) <= tol, axis=-1)


def decode(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


@contextlib.contextmanager
def browser_page(url: str):
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as pw, tempfile.TemporaryDirectory() as profile:
        ctx = pw.chromium.launch_persistent_context(
            profile,
            executable_path=CHROMIUM,
            args=FLAGS,
            headless=True,
            viewport=VIEW,
        )
        try:
            page = ctx.new_page()
            page.goto(url, wait_until="load", timeout=60_000)
            yield page
        finally:
            ctx.close()


def wait_for_pixels(page, want, *, timeout: float = 90.0) -> np.ndarray:
    """Screenshot until ``want(img)`` is true (the client needs time to connect and draw)."""
    deadline = time.monotonic() + timeout
    img = decode(page.screenshot())
    while not want(img) and time.monotonic() < deadline:
        time.sleep(1.0)
        img = decode(page.screenshot())
    return img


def test_chromium_renders_the_drones():
    show = make_show(300, near_miss=True)
    with viser_server() as server:
        preview = Preview(show, server, settings=PreviewSettings(stars=200))
        preview.set_time(15.0)  # ring hold, the planted pair 1.0 m apart
        with browser_page(f"http://127.0.0.1:{server.get_port()}") as page:
            ring = wait_for_pixels(
                page,
                lambda im: (
                    colour_mask(im, MAGENTA).sum() > 200 and colour_mask(im, GREEN).sum() > 200
                ),
            )
            if os.environ.get("SHOWC_PREVIEW_SCREENSHOT"):
                Path(os.environ["SHOWC_PREVIEW_SCREENSHOT"]).write_bytes(page.screenshot())
            assert len(server.get_clients()) == 1
            magenta, green = colour_mask(ring, MAGENTA), colour_mask(ring, GREEN)
            assert magenta.sum() > 200 and green.sum() > 200, (magenta.sum(), green.sum())
            # Seen from the audience (south, looking north), x grows to the right: the
            # ring's west half (magenta) is drawn left of its east half (green).
            mx, gx = np.nonzero(magenta)[1].mean(), np.nonzero(green)[1].mean()
            assert mx < VIEW["width"] / 2 < gx, (mx, gx)
            # The ring stands above the ground: its drones are in the upper part.
            assert np.nonzero(magenta | green)[0].mean() < VIEW["height"] * 0.8
            # The planted near miss is highlighted in red.
            assert colour_mask(ring, DANGER_RGB, tol=30).sum() > 3
            assert colour_mask(ring, CYAN).sum() == 0

            preview.jump_to_formation("square")  # from Python: must reach the browser
            square = wait_for_pixels(
                page,
                lambda im: (
                    colour_mask(im, CYAN).sum() > 200 and colour_mask(im, MAGENTA).sum() == 0
                ),
            )
            assert colour_mask(square, CYAN).sum() > 200
            assert colour_mask(square, MAGENTA).sum() == 0
            assert colour_mask(square, GREEN).sum() == 0

            # The controls work from the page: clicking Play starts playback on the server.
            start = preview.time
            page.get_by_role("button", name="Play").click()
            deadline = time.monotonic() + 30
            while not preview.playing and time.monotonic() < deadline:
                time.sleep(0.1)
            assert preview.playing
            preview.start()  # the wall-clock playback thread, as serve() runs it
            try:
                deadline = time.monotonic() + 30
                while preview.time < start + 0.5 and time.monotonic() < deadline:
                    time.sleep(0.1)
                assert preview.time >= start + 0.5
                page.get_by_role("button", name="Pause").click()
                deadline = time.monotonic() + 30
                while preview.playing and time.monotonic() < deadline:
                    time.sleep(0.1)
                assert not preview.playing
            finally:
                preview.close()


RING_RGB = (255, 32, 0)  # shows/hello.yaml's first formation, "#ff2000"
# The 3D view without viser's panel (right) and its software-WebGL notice (top left,
# orange): x from 320 to 940 px of the 1280 px page.
SCENE_X = slice(320, 940)


def ring_pixels(img: np.ndarray) -> np.ndarray:
    """(H, 620) bool: pixels of the scene (``SCENE_X``) in the ring's red."""
    return colour_mask(img[:, SCENE_X], RING_RGB, 60)


def test_first_view_of_hello_shows_lit_drones():
    """Issue 16: the preview used to open at t = 0 (64 drones in standby grey on the
    ground, no lit drone in a screenshot). It now opens in the ring's hold, framed by the
    audience camera; going back to t = 0 removes every ring-red pixel (the control)."""
    from showc.pipeline import compile_show

    show = compile_show(Path(__file__).parent.parent / "shows" / "hello.yaml")
    with viser_server() as server:
        preview = Preview(show, server, settings=PreviewSettings(stars=200))
        assert 20.0 <= preview.time <= 24.0 and preview.formation == "ring"
        with browser_page(f"http://127.0.0.1:{server.get_port()}") as page:
            first = wait_for_pixels(page, lambda im: ring_pixels(im).sum() > 64)
            if os.environ.get("SHOWC_PREVIEW_SCREENSHOT"):
                Path(os.environ["SHOWC_PREVIEW_SCREENSHOT"]).with_suffix(".hello.png").write_bytes(
                    page.screenshot()
                )
            lit = ring_pixels(first)
            assert lit.sum() > 64, lit.sum()  # 64 drones, each several pixels wide
            ys, xs = np.nonzero(lit)
            xs = xs + SCENE_X.start
            # Framed: the ring (40 m across) is drawn whole, a fair part of the view wide.
            assert xs.max() - xs.min() > 0.2 * VIEW["width"], (xs.min(), xs.max())
            assert ys.max() - ys.min() > 0.3 * VIEW["height"], (ys.min(), ys.max())
            preview.set_time(0.0)
            home = wait_for_pixels(page, lambda im: ring_pixels(im).sum() == 0)
            assert ring_pixels(home).sum() == 0
