"""Time expressions: seconds, ``"1:24.5"``, ``{beat: 64}``, ``{bar: 16}`` or a cue name.

A *time* is a moment of the show, in seconds from its start: a number, a clock string
``"M:SS.s"`` / ``"H:MM:SS"``, ``{beat: n}`` (beat 1 is the music's first beat; fractions lie
between beats), ``{bar: n}`` (bar 1 starts on beat 1; ``beats_per_bar`` beats a bar) or the
name of a cue. A *duration* is a number of seconds, a clock string, ``{beats: n}`` or
``{bars: n}``, counted along the beat grid from where it starts (so it follows tempo
changes). Beats and bars need ``music:``; every bad value is an InputError at its place.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from showc.model import MAX_EXTENT, InputError, Location
from showc.parse.errors import shown_value

TIME_FORMS = "seconds, 'M:SS.s', {beat: n}, {bar: n} or a cue name"
DURATION_FORMS = "seconds, 'M:SS.s', {beats: n} or {bars: n}"
_CLOCK = re.compile(r"(?:(\d{1,3}):)?(\d{1,4}):(\d{1,2}(?:\.\d{0,6})?)")


@dataclass(frozen=True)
class Timebase:
    """What a time can refer to: ``beats`` (B,) show seconds, increasing; the bar length;
    the cues by name (s)."""

    beats: np.ndarray = field(default_factory=lambda: np.zeros(0))
    beats_per_bar: int = 4
    cues: dict[str, float] = field(default_factory=dict)


def is_plain(value: Any) -> bool:
    """A plain number of seconds (left to the schema's own checks)."""
    return isinstance(value, int | float) and not isinstance(value, bool)


def written(value: Any) -> str:
    """A time expression as the designer wrote it, for reports: ``{beat: 64}``, ``'1:24.5'``."""
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {shown_value(v)}" for k, v in value.items()) + "}"
    return shown_value(value)


def clock(text: str) -> float | None:
    """``"M:SS.s"`` or ``"H:MM:SS.s"`` -> seconds, None when ``text`` is not a clock."""
    m = _CLOCK.fullmatch(text.strip())
    if m is None:
        return None
    h, mins, secs = int(m.group(1) or 0), int(m.group(2)), float(m.group(3))
    if secs >= 60 or (m.group(1) and mins >= 60):
        return None
    return h * 3600.0 + mins * 60.0 + secs


def time_of(value: Any, where: Location, tb: Timebase) -> float:
    """A time expression -> seconds from show start. Raises InputError at ``where``."""
    if is_plain(value):
        return _finite(float(value), where)
    if isinstance(value, str):
        if value in tb.cues:
            return tb.cues[value]
        s = clock(value)
        if s is not None:
            return _finite(s, where)
        cues = ", ".join(repr(c) for c in list(tb.cues)[:12]) or "none defined"
        raise InputError(
            where,
            f"{shown_value(value)} is neither a clock time 'M:SS.s' nor a cue name "
            f"(cues: {cues}); a time is {TIME_FORMS}",
        )
    if isinstance(value, dict) and len(value) == 1:
        ((key, n),) = value.items()
        if key in ("beat", "bar"):
            index = _number(n, where, key)
            if key == "bar":
                index = (index - 1) * tb.beats_per_bar + 1
            return _beat_time(index, where, tb, f"{key} {n:g}")
    raise InputError(where, f"a time should be {TIME_FORMS}, got {written(value)}")


def duration_of(value: Any, start: float, where: Location, tb: Timebase) -> float:
    """A duration expression starting at ``start`` s -> seconds (>= 0)."""
    if is_plain(value):
        return _finite(float(value), where)
    if isinstance(value, str):
        s = clock(value)
        if s is not None:
            return _finite(s, where)
    if isinstance(value, dict) and len(value) == 1:
        ((key, n),) = value.items()
        if key in ("beats", "bars"):
            count = _number(n, where, key)
            if count < 0:
                raise InputError(where, f"{key} should be >= 0, got {n:g}")
            if key == "bars":
                count *= tb.beats_per_bar
            first = _beat_index(start, where, tb)
            return _beat_time(first + count, where, tb, f"{n:g} {key} after {start:g} s") - start
    raise InputError(where, f"a duration should be {DURATION_FORMS}, got {written(value)}")


def _number(n: Any, where: Location, key: str) -> float:
    if not is_plain(n) or not math.isfinite(float(n)) or abs(float(n)) > MAX_EXTENT:
        raise InputError(where, f"{key} should be a number, got {shown_value(n)}")
    return float(n)


def _finite(s: float, where: Location) -> float:
    if not math.isfinite(s) or abs(s) > MAX_EXTENT:
        raise InputError(where, f"a time should be a finite number of seconds, got {s:g}")
    return s


def _need_beats(where: Location, tb: Timebase, what: str) -> np.ndarray:
    if len(tb.beats) < 2:
        raise InputError(
            where, f"{what} needs a beat grid: add music: {{file: ..., bpm: ...}} to the show"
        )
    return tb.beats


def _beat_time(index: float, where: Location, tb: Timebase, what: str) -> float:
    """Show seconds of beat number ``index`` (1-based, fractional between beats)."""
    beats = _need_beats(where, tb, what)
    if index < 1 or index > len(beats):
        raise InputError(
            where,
            f"{what} is outside the music's beats 1..{len(beats)} "
            f"({beats[0]:g} s to {beats[-1]:g} s)",
        )
    return float(np.interp(index - 1, np.arange(len(beats)), beats))


def _beat_index(t: float, where: Location, tb: Timebase) -> float:
    """The (1-based, fractional) beat number at show time ``t``."""
    beats = _need_beats(where, tb, "a duration in beats")
    if t < beats[0] or t > beats[-1]:
        raise InputError(
            where,
            f"a duration in beats starts at {t:g} s, outside the beats "
            f"({beats[0]:g} s to {beats[-1]:g} s)",
        )
    return float(np.interp(t, beats, np.arange(len(beats)))) + 1.0
