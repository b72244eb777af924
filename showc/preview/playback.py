"""Playback of the preview (no viser): the play state machine and the wall-clock thread.

``Playback`` says what play, pause, step and advance do to the show time; it renders
nothing and takes no lock (the preview holds its own around each call). ``Ticker``
follows the wall clock: when rendering is slower than the frame rate, the next step is
longer (frames are dropped) rather than the show falling behind.
"""

from __future__ import annotations

import threading
import time as _time
from collections.abc import Callable

import numpy as np

from showc.preview.timeline import frame_index

__all__ = ["SPEEDS", "Playback", "Ticker"]

SPEEDS: tuple[float, ...] = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)


class Playback:
    """The show time (s) on ``times`` (T,) s, and whether and how fast it plays.

    ``time`` stays in ``times[0]..times[-1]``; ``speed`` in ``SPEEDS[0]..SPEEDS[-1]``.
    """

    def __init__(self, times: np.ndarray, *, loop: bool) -> None:
        self.times = times
        self.start = float(times[0])
        self.end = float(times[-1])
        self.time = self.start
        self.playing = False
        self.speed = 1.0
        self.loop = bool(loop)

    @property
    def frame(self) -> int:
        """Index of the latest frame at or before ``time``."""
        return frame_index(self.times, self.time)

    def seek(self, t: float) -> None:
        """Go to ``t`` s, clamped to the show."""
        self.time = float(min(max(float(t), self.times[0]), self.times[-1]))

    def play(self) -> None:
        """Play from ``time``; from the start when at the end of a show longer than a frame."""
        if self.time >= self.end and self.end > self.start:
            self.time = self.start
        self.playing = True

    def pause(self) -> None:
        self.playing = False

    def set_speed(self, speed: float) -> None:
        """Speed multiplier, clamped to the supported range."""
        self.speed = float(min(max(speed, SPEEDS[0]), SPEEDS[-1]))

    def step_time(self, frames: int) -> float:
        """Time s of the frame ``frames`` frames on from ``time`` (negative: back; between
        frames the first step back lands on the frame just before), clamped to the show."""
        k = self.frame
        if frames < 0 and self.time > self.times[k]:
            frames += 1
        k = min(max(k + int(frames), 0), len(self.times) - 1)
        return float(self.times[k])

    def advance(self, dt: float) -> bool:
        """Move on ``dt`` s of wall time times ``speed`` if playing; False if paused.

        At the end the show wraps to the start when looping, else stops on the last frame.
        """
        if not self.playing:
            return False
        t = self.time + float(dt) * self.speed
        length = self.end - self.start
        if t >= self.end:
            if self.loop and length > 0:
                t = self.start + (t - self.start) % length
            else:
                t = self.end
                self.playing = False
        self.time = t
        return True


class Ticker:
    """Calls ``tick(dt)`` in a daemon thread at most ``fps`` times a second, ``dt`` the wall
    time in s since the previous call."""

    def __init__(self, fps: float, tick: Callable[[float], None]) -> None:
        self.period = 1.0 / max(fps, 1.0)
        self.tick = tick
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()

    def start(self) -> None:
        """Start the thread (no-op while it runs)."""
        if self._thread is not None:
            return
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="showc-preview", daemon=True)
        self._thread.start()

    def close(self) -> None:
        """Stop the thread and wait for it (at most 5 s)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None

    def _run(self) -> None:
        last = _time.monotonic()
        while not self._stop.is_set():
            now = _time.monotonic()
            # Wall-clock step: a slow render makes the next step longer (frames dropped),
            # never the show slower.
            self.tick(now - last)
            last = now
            spent = _time.monotonic() - now
            self._stop.wait(max(0.002, self.period - spent))
