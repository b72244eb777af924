"""``music:`` and ``cues:``, and every time expression of the show resolved to seconds.

``music: {file, offset, bpm, first_beat, beats_per_bar}``: the file is an asset (relative,
inside the show's folder) read by :mod:`showc.audio` (header checked and bounded first).
The beat grid is ``first_beat + k * 60 / bpm`` (track seconds) when ``bpm`` is given, else
detected from the track; show time t plays the track at ``t + offset``, so a beat at
track time b is at show time ``b - offset``. ``cues: [{name, time}, ...]`` names moments;
their times may use beats and bars. Then ``at``, ``hold`` and ``land`` written as anything
but plain seconds are resolved in the data, before the schema checks them as numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from showc.model import Cue, InputError, Music
from showc.model.show import ResolvedTime
from showc.parse.errors import shown_value, unknown_key_message
from showc.parse.shape import resolve_asset
from showc.parse.times import Timebase, duration_of, is_plain, time_of, written
from showc.parse.yaml import Positions, keypath

MUSIC_KEYS = ("file", "offset", "bpm", "first_beat", "beats_per_bar")
CUE_KEYS = ("name", "time")
MAX_CUES = 1_000


@dataclass(frozen=True)
class Timing:
    """The show's music, cues, what times may refer to, and the times resolved so far."""

    music: Music | None = None
    cues: tuple[Cue, ...] = ()
    base: Timebase = field(default_factory=Timebase)
    resolved: list[ResolvedTime] = field(default_factory=list)


def parse_timing(data: dict[str, Any], pos: Positions, base_dir: Path) -> Timing:
    """Music and cues of the show ``data``; its ``at``/``hold``/``land`` resolved in place."""
    music = _music(data.get("music"), pos, base_dir) if "music" in data else None
    beats = music.beats if music is not None else np.zeros(0)
    base = Timebase(beats, music.beats_per_bar if music else 4)
    resolved: list[ResolvedTime] = []
    cues = _cues(data.get("cues"), pos, base, resolved) if "cues" in data else ()
    base = Timebase(base.beats, base.beats_per_bar, {c.name: c.time for c in cues})
    timing = Timing(music, cues, base, resolved)
    _resolve_plan_times(data, pos, timing)
    return timing


def resolve(data: dict, key: Any, path: tuple, pos: Positions, timing: Timing, start=None):
    """Replace ``data[key]`` (a time, or a duration from ``start`` s) by its seconds when it
    is written as a clock, beat, bar or cue; plain numbers and wrong types are left to the
    schema. Returns the seconds (or the value as it was)."""
    value = data[key]
    if not isinstance(value, str | dict):
        return value
    where = pos.loc(path)
    if start is None:
        s = time_of(value, where, timing.base)
    else:
        s = duration_of(value, start, where, timing.base)
    timing.resolved.append(ResolvedTime(keypath(path), written(value), s, where))
    data[key] = s
    return s


def _resolve_plan_times(data: dict[str, Any], pos: Positions, timing: Timing) -> None:
    formations = data.get("formations")
    if isinstance(formations, list):
        for i, f in enumerate(formations):
            if not isinstance(f, dict):
                continue
            at = resolve(f, "at", ("formations", i, "at"), pos, timing) if "at" in f else None
            if "hold" in f and is_plain(at):
                resolve(f, "hold", ("formations", i, "hold"), pos, timing, start=float(at))
    if "land" in data:
        resolve(data, "land", ("land",), pos, timing)


def _mapping(value: Any, path: tuple, keys: tuple[str, ...], pos: Positions, what: str) -> dict:
    if not isinstance(value, dict):
        raise InputError(pos.loc(path), f"{what} should be a mapping, got {shown_value(value)}")
    for k in value:
        if k not in keys:
            raise InputError(
                pos.loc((*path, k), key=True), unknown_key_message(k, list(keys), keypath(path))
            )
    return value


def _number(m: dict, key: str, path: tuple, pos: Positions, lo: float, hi: float) -> Any:
    v = m.get(key)
    if v is None:
        return None
    if not is_plain(v) or not math.isfinite(v) or not lo <= v <= hi:
        raise InputError(
            pos.loc((*path, key)), f"should be a number from {lo:g} to {hi:g}, got {shown_value(v)}"
        )
    return float(v)


def _music(value: Any, pos: Positions, base_dir: Path) -> Music:
    from showc.audio import analyse, grid, probe, read_mono

    path = ("music",)
    m = _mapping(value, path, MUSIC_KEYS, pos, "music")
    if not isinstance(m.get("file"), str):
        raise InputError(pos.loc(path), "music needs file: the track (WAV, FLAC, OGG or MP3)")
    where = pos.loc((*path, "file"))
    file = resolve_asset(m["file"], base_dir, where)
    offset = _number(m, "offset", path, pos, -3600.0, 3600.0) or 0.0
    bpm = _number(m, "bpm", path, pos, 20.0, 400.0)
    first = _number(m, "first_beat", path, pos, 0.0, 3600.0)
    bpb = m.get("beats_per_bar", 4)
    if not (isinstance(bpb, int) and not isinstance(bpb, bool) and 1 <= bpb <= 64):
        raise InputError(
            pos.loc((*path, "beats_per_bar")), f"should be a whole number 1-64, got {bpb!r}"
        )
    if first is not None and bpm is None:
        raise InputError(
            pos.loc((*path, "first_beat")), "first_beat needs bpm (without bpm beats are detected)"
        )
    if bpm is not None:
        info = probe(file, where)
        beats = grid(bpm, first or 0.0, info.duration)
    else:
        samples, rate, _ = read_mono(file, where)
        beats = analyse(samples, rate).beats
    if len(beats) < 2:
        raise InputError(where, "the track has fewer than two beats: give bpm and first_beat")
    return Music(file, offset, bpm, np.asarray(beats, float) - offset, bpb, pos.loc(path))


def _cues(
    value: Any, pos: Positions, base: Timebase, resolved: list[ResolvedTime]
) -> tuple[Cue, ...]:
    if not isinstance(value, list) or len(value) > MAX_CUES:
        raise InputError(
            pos.loc(("cues",)), f"cues should be a list (at most {MAX_CUES}) of {{name, time}}"
        )
    cues: dict[str, Cue] = {}
    for i, c in enumerate(value):
        path = ("cues", i)
        c = _mapping(c, path, CUE_KEYS, pos, "a cue")
        name = c.get("name")
        if not isinstance(name, str) or not name or "time" not in c:
            raise InputError(pos.loc(path), "a cue needs name (text) and time")
        if name in cues:
            raise InputError(pos.loc((*path, "name")), f"duplicate cue name {name!r}")
        where = pos.loc((*path, "time"))
        t = time_of(c["time"], where, base)
        if not 0 <= t <= 1e5:
            raise InputError(where, f"a cue's time should be >= 0 s, got {t:g} s")
        if not is_plain(c["time"]):
            resolved.append(ResolvedTime(keypath((*path, "time")), written(c["time"]), t, where))
        cues[name] = Cue(name, t, pos.loc(path))
    return tuple(sorted(cues.values(), key=lambda c: c.time))
