"""The preview's soundtrack over HTTP (no viser): the routes the browser's player uses.

The show clock is the master. The server's playback (``Playback``, ticked by the wall
clock) decides the show time; the page's player (``sync.js``, injected into viser's
page) polls ``CLOCK_PATH`` about ten times a second, extrapolates the show time between
polls, and keeps an HTML ``<audio>`` element on it: paused and parked on the show time
while the show is paused, seeked on a jump (scrub, step, loop, a seek of more than
``HARD_SEEK`` s; aimed ahead by how far behind the last seek landed), and at the show's
speed with a small playback-rate nudge (at most ``NUDGE`` of it, pitch preserved) that
pulls the remaining drift to zero in about half a second while playing.

Every route sits behind the same Host/Origin guard as viser's own page and websocket
(:func:`showc.preview.access.guarded_websockets`).
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources

from showc.preview.access import Headers, Reply, Routes
from showc.preview.soundtrack import Soundtrack

__all__ = [
    "AUDIO_PATH",
    "CLOCK_PATH",
    "HARD_SEEK",
    "NUDGE",
    "SCRIPT_PATH",
    "Clock",
    "Reply",
    "audio_reply",
    "clock_reply",
    "inject_script",
    "routes",
    "script_reply",
]

AUDIO_PATH = "/showc/audio"
CLOCK_PATH = "/showc/clock"
SCRIPT_PATH = "/showc/sync.js"
HARD_SEEK = 0.06  # s of drift past which the player seeks instead of nudging the rate
NUDGE = 0.1  # largest playback-rate correction, a fraction of the speed
POLL_MS = 100  # how often the player asks for the clock


@dataclass(frozen=True)
class Clock:
    """The show clock as the player reads it: ``time`` s now (extrapolated from the last
    tick while playing), ``playing``, ``speed`` (x), ``offset`` s (show time t plays the
    track at t + offset), ``muted``, ``volume`` 0..1, ``end`` s (the show's last frame),
    ``frame`` s (one preview frame: the sync the player aims for), ``at`` the server's
    monotonic clock s at which ``time`` holds (the player maps its own clock onto it by
    the fastest of its recent polls, so a slow reply does not shift its estimate)."""

    time: float
    playing: bool
    speed: float
    offset: float
    muted: bool
    volume: float
    end: float
    frame: float
    at: float = 0.0


_NO_STORE = {"Cache-Control": "no-store"}


def clock_reply(clock: Clock) -> Reply:
    """``CLOCK_PATH``: the clock as JSON, never cached."""
    body = json.dumps(
        {
            "time": clock.time,
            "playing": clock.playing,
            "speed": clock.speed,
            "offset": clock.offset,
            "muted": clock.muted,
            "volume": clock.volume,
            "end": clock.end,
            "frame": clock.frame,
            "at": clock.at,
            "hardSeek": HARD_SEEK,
            "nudge": NUDGE,
            "pollMs": POLL_MS,
        }
    ).encode()
    return 200, {"Content-Type": "application/json", **_NO_STORE}, body


_RANGE = re.compile(r"bytes=(\d*)-(\d*)")


def audio_reply(data: bytes, media_type: str, range_header: str | None) -> Reply:
    """``AUDIO_PATH``: the track, whole (200) or the one byte range asked for (206; a
    media element seeks with ranges), 416 for a range it cannot serve."""
    size = len(data)
    base = {"Content-Type": media_type, "Accept-Ranges": "bytes", **_NO_STORE}
    if not range_header:
        return 200, base, data
    m = _RANGE.fullmatch(range_header.strip())
    start = end = None
    if m and (m.group(1) or m.group(2)) and len(range_header) < 64:
        if m.group(1):
            start = int(m.group(1))
            end = min(int(m.group(2)), size - 1) if m.group(2) else size - 1
        else:  # the last n bytes
            start, end = max(0, size - int(m.group(2))), size - 1
    if start is None or end is None or start > end or start >= size:
        return 416, {**base, "Content-Range": f"bytes */{size}"}, b""
    headers = {**base, "Content-Range": f"bytes {start}-{end}/{size}"}
    return 206, headers, data[start : end + 1]


def script_reply() -> Reply:
    """``SCRIPT_PATH``: the player (``sync.js``)."""
    body = resources.files("showc.preview").joinpath("sync.js").read_bytes()
    return 200, {"Content-Type": "application/javascript", **_NO_STORE}, body


def inject_script(html: bytes) -> bytes:
    """Viser's page with the player's ``<script>`` before ``</head>`` (unchanged without
    one)."""
    tag = f'<script src="{SCRIPT_PATH}" defer></script>'.encode()
    return html.replace(b"</head>", tag + b"</head>", 1)


def routes(track: Soundtrack, clock: Callable[[], Clock]) -> Routes:
    """The soundtrack's routes for :func:`showc.preview.access.guarded_websockets`:
    ``AUDIO_PATH`` (``track``'s bytes), ``CLOCK_PATH`` (``clock()`` now), ``SCRIPT_PATH``;
    None (viser's) for any other path."""

    def reply(path: str, headers: Headers) -> Reply | None:
        if path == CLOCK_PATH:
            return clock_reply(clock())
        if path == AUDIO_PATH:
            ranges = _header(headers, "Range")
            return audio_reply(track.data, track.media_type, ranges)
        if path == SCRIPT_PATH:
            return script_reply()
        return None

    return reply


def _header(headers: Headers, name: str) -> str | None:
    get_all = getattr(headers, "get_all", None)
    if get_all is not None:
        values = list(get_all(name))
        return values[0] if len(values) == 1 else None
    return headers.get(name)
