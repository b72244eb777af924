"""The preview's soundtrack (no viser): the audio, its offset and the beat grid and cues.

A compiled show reads its ``music:`` file (bounded by ``MAX_AUDIO_BYTES``, checked before
reading); a show read back from an MCAP takes the audio attachment and the ``music`` /
``beats`` / ``bars`` / ``cues`` metadata (:func:`showc.io.metadata.music_of`), so
``showc preview SHOW.mcap`` plays the track too. ``timeline_marks`` and ``bar_beat``
are what the timeline shows.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from showc.io.attachments import media_type, read_audio
from showc.io.metadata import FromShow, cues_of, music_of
from showc.io.recording import Recording
from showc.model.frames import Frames

__all__ = ["MAX_MARKS", "Soundtrack", "bar_beat", "soundtrack_of", "timeline_marks"]

MAX_MARKS = 48  # marks under the time slider (cues first, then every k-th bar)


@dataclass(frozen=True)
class Soundtrack:
    """What the preview plays and marks.

    ``data`` the audio file's bytes (``media_type``; ``name`` its file name, or None: the
    show has cues but no music); show time t plays the track at ``t + offset`` s.
    ``beats`` (B,) float64 and ``bars`` (K,) float64 show s, increasing; ``cues``
    ``(name, time s)`` in time order.
    """

    name: str | None = None
    media_type: str = "application/octet-stream"
    data: bytes = b""
    offset: float = 0.0
    bpm: float | None = None
    beats: np.ndarray = field(default_factory=lambda: np.zeros(0))
    bars: np.ndarray = field(default_factory=lambda: np.zeros(0))
    beats_per_bar: int = 4
    cues: tuple[tuple[str, float], ...] = ()

    @property
    def has_audio(self) -> bool:
        return self.name is not None and len(self.data) > 0


def soundtrack_of(data: Frames) -> Soundtrack | None:
    """The soundtrack of a compiled show or a recording (None: neither music nor cues).

    ``InputError`` (one line) when the music file cannot be read or is too large, or when
    a recording's music metadata is malformed or names no attachment.
    """
    if isinstance(data, Recording):
        where = data.name or "recording"
        music = music_of(data.metadata, data.attachments, where)
        cues = cues_of(data.metadata, where)
        if music is None:
            return Soundtrack(cues=cues) if cues else None
        return Soundtrack(
            name=Path(music.file).name,
            media_type=music.media_type,
            data=data.attachments[music.file],
            offset=music.offset,
            bpm=music.bpm,
            beats=music.beats,
            bars=music.bars,
            beats_per_bar=music.beats_per_bar,
            cues=cues,
        )
    show = data.show if isinstance(data, FromShow) else None
    if show is None:
        return None
    cues = tuple((c.name, float(c.time)) for c in show.cues)
    if show.music is None:
        return Soundtrack(cues=cues) if cues else None
    m = show.music
    file = Path(m.file)
    audio = read_audio(file)  # bounded before reading
    beats = np.asarray(m.beats, dtype=np.float64)
    per_bar = max(1, int(m.beats_per_bar))
    return Soundtrack(
        name=file.name,
        media_type=media_type(file.name),
        data=audio,
        offset=float(m.offset),
        bpm=m.bpm,
        beats=beats,
        bars=beats[::per_bar].copy(),
        beats_per_bar=per_bar,
        cues=cues,
    )


def timeline_marks(
    track: Soundtrack | None, start: float, end: float, most: int = MAX_MARKS
) -> tuple[float | tuple[float, str], ...]:
    """Marks under the time slider, in time order: each cue labelled with its name, and
    bars unlabelled (every k-th bar, k the smallest that keeps at most ``most`` marks in
    all; the bar numbers are in the status line). Only marks within ``start``..``end`` s."""
    if track is None:
        return ()
    cues = [(float(t), name) for name, t in track.cues if start <= t <= end][:most]
    bars = track.bars[(track.bars >= start) & (track.bars <= end)]
    room = most - len(cues)
    if room <= 0 or len(bars) == 0:
        picked = np.zeros(0)
    else:
        picked = bars[:: int(np.ceil(len(bars) / room))]
    taken = {round(t, 6) for t, _ in cues}
    marks: list[tuple[float, float | tuple[float, str]]] = [(t, (t, n)) for t, n in cues]
    marks += [(float(b), float(b)) for b in picked if round(float(b), 6) not in taken]
    return tuple(m for _, m in sorted(marks, key=lambda m: m[0]))


def bar_beat(track: Soundtrack | None, t: float) -> tuple[int, int] | None:
    """(bar, beat in the bar), both from 1, of the latest beat at or before ``t`` s; None
    without beats or before the first."""
    if track is None or len(track.beats) == 0:
        return None
    k = int(np.searchsorted(track.beats, t, side="right")) - 1
    if k < 0:
        return None
    return k // track.beats_per_bar + 1, k % track.beats_per_bar + 1
