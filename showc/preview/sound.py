"""The preview's sound state (no viser): the show clock the browsers' players follow.

``Sound`` holds the soundtrack (or None), the mute switch and volume, and a stamp of the
show clock (time, the monotonic time it held at, playing, speed) that the preview renews
on every tick, seek, play and pause. The HTTP thread reads it without the preview's lock
(one tuple, replaced whole) and extrapolates: while playing the time moves on from the
last tick at the speed, as the next tick will move it. The show clock is the master;
the audio follows it (``showc.preview.audio``).
"""

from __future__ import annotations

import time as _time

from showc.preview.audio import Clock
from showc.preview.playback import Playback
from showc.preview.soundtrack import Soundtrack

__all__ = ["Sound"]


class Sound:
    """The soundtrack ``track`` of a show ``end`` s long played at up to ``fps``."""

    def __init__(self, track: Soundtrack | None, *, end: float, fps: float) -> None:
        self.track = track
        self.end = float(end)
        self.frame = 1.0 / max(float(fps), 1.0)
        self.muted = False
        self.volume = 1.0
        self._stamp = (0.0, _time.monotonic(), False, 1.0)
        # Every stamp (time, monotonic s, playing, speed) when a list: for measuring.
        self.history: list[tuple[float, float, bool, float]] | None = None

    @property
    def audio(self) -> str | None:
        """The track's file name, None without audio."""
        return self.track.name if self.track is not None and self.track.has_audio else None

    def cue_time(self, name: str) -> float | None:
        """Time of the cue ``name`` s (None: no such cue)."""
        return dict(self.track.cues).get(name) if self.track is not None else None

    def stamp(self, playback: Playback) -> None:
        """Record the show clock now."""
        pb = playback
        self._stamp = (pb.time, _time.monotonic(), pb.playing, pb.speed)
        if self.history is not None:
            self.history.append(self._stamp)

    def respeed(self, speed: float) -> None:
        """The speed changed: the next tick moves on from the last at ``speed``, and so
        does the clock."""
        t, at, playing, _ = self._stamp
        self._stamp = (t, at, playing, float(speed))
        if self.history is not None:
            self.history.append(self._stamp)

    def set_volume(self, volume: float) -> None:
        self.volume = float(min(max(volume, 0.0), 1.0))

    def clock(self) -> Clock:
        """The show clock now (any thread)."""
        t, at, playing, speed = self._stamp
        now = _time.monotonic()
        if playing:
            t = min(t + (now - at) * speed, self.end)
        return Clock(
            time=t,
            playing=playing,
            speed=speed,
            offset=self.track.offset if self.track is not None else 0.0,
            muted=self.muted,
            volume=self.volume,
            end=self.end,
            frame=self.frame,
            at=now,
        )
