"""The ``showc`` metadata record of an MCAP file: what it says and how it is read back.

Every value is a string: compact, key-sorted, strict JSON for numbers, lists and objects
(an infinite number is written ``"inf"``). Keys: ``format``, ``format_version``,
``showc_version``, ``name``, ``drones``, ``frames``, ``duration`` (s), ``topic``,
``frame_rate`` (Hz); ``limits.<name>`` for every limit (:func:`limits_to_dict`);
``controller.<k1|k2|b|rho_min|d|delta>`` the resolved gains (else what the show asked for)
and ``controller.requested``; from the show: ``formations`` ([{name, at s, hold s}]),
``home`` ({spacing m, origin [x, y, z] m}), ``land`` (s), ``seed``, ``timestep`` (s);
``source_sha256`` of the show file, ``planning_findings`` ([:func:`finding_to_dict`]),
``verdict`` (pass / fail / unknown) and ``min_separation`` (m), ``min_separation_time``
(s), ``min_separation_drones`` ([i, j]); the writer adds ``source_file`` and
``attachments``. A show with music adds ``music`` ({file: its attachment, media_type,
offset s, bpm or null, beats_per_bar}), ``beats`` ([s], show time) and ``bars`` ([s], the
first beat of each bar); a show with cues adds ``cues`` ([{name, time s}]). Without them
the keys are absent (the bundled shows' bytes do not change).

What the file records besides the frames depends on what is written: a compiled show
(:class:`FromShow`, :class:`Flown`), a :class:`Recording` read back, or bare
:class:`~showc.model.frames.Frames`; :func:`source_of` tells them apart by type.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any, Protocol, TypeVar, runtime_checkable

import numpy as np

import showc
from showc.io.attachments import AUDIO_SUFFIXES, attachment_name, media_type
from showc.io.contract import FORMAT, FORMAT_VERSION, TOPIC
from showc.io.recording import Recording
from showc.model import Show
from showc.model.errors import InputError
from showc.model.findings import Finding, finding_from_dict, finding_to_dict
from showc.model.frames import Frames, Verdict
from showc.model.limits import LIMIT_NAMES, Limits, limits_from_dict, limits_to_dict

T = TypeVar("T")
GAINS = ("k1", "k2", "b", "rho_min", "d", "delta")  # controller.<name>


class HasStats(Protocol):
    @property
    def stats(self) -> Mapping[str, Any]: ...


@runtime_checkable
class FromShow(Protocol):
    """Frames compiled from a show (``CompiledShow``): its schedule, controller and files."""

    @property
    def show(self) -> Show | None: ...


@runtime_checkable
class Flown(Protocol):
    """Frames a simulation produced: ``flight.stats`` holds the resolved controller gains."""

    @property
    def flight(self) -> HasStats | None: ...


@runtime_checkable
class Planned(Protocol):
    """Frames that carry the problems found while planning them."""

    @property
    def findings(self) -> Sequence[Finding]: ...


@dataclass(frozen=True)
class Source:
    """What the file records besides the frames: the ``show`` (None for a recording or bare
    frames), the resolved controller ``gains``, the planning ``findings`` and the stated
    ``frame_rate`` (Hz; None: derived from the frame times)."""

    show: Show | None = None
    gains: Mapping[str, Any] = field(default_factory=dict)
    findings: tuple[Finding, ...] = ()
    frame_rate: float | None = None


def source_of(frames: Frames) -> Source:
    """The :class:`Source` of ``frames``, by what they are (see the module)."""
    show = frames.show if isinstance(frames, FromShow) else None
    flight = frames.flight if isinstance(frames, Flown) else None
    findings = tuple(frames.findings or ()) if isinstance(frames, Planned) else ()
    rate = show.export_rate if show is not None else None
    if rate is None and isinstance(frames, Recording):
        rate = frames.frame_rate
    gains = (flight.stats if flight is not None else None) or {}
    return Source(show=show, gains=gains, findings=findings, frame_rate=rate)


def frame_rate(source: Source, times: np.ndarray) -> float | None:
    """Frames per second: the show's export rate, a recording's own, else 1 / first interval
    of ``times`` (T,) s; None for a single frame."""
    rate = source.frame_rate
    if rate is None and times.shape[0] > 1:
        rate = 1.0 / float(times[1] - times[0])
    return None if rate is None else float(rate)


# --------------------------------------------------------------------------- encoding


def _strict(value: Any) -> Any:
    """``value`` with non-finite floats as the strings "inf", "-inf", "nan" (strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {k: _strict(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_strict(v) for v in value]
    return value


def to_json(value: Any) -> str:
    """Compact, key-sorted, strict JSON (any reader parses it; inf is written "inf")."""
    return json.dumps(_strict(value), sort_keys=True, separators=(",", ":"), allow_nan=False)


def _finite(v: Any) -> float | None:
    try:
        x = None if v is None else float(v)
    except (TypeError, ValueError):
        return None
    return x if x is not None and math.isfinite(x) else None


def closest_approach(report: Verdict | None) -> dict[str, Any]:
    """The report's closest pair: ``{distance m, time s, drones [i, j]}``, each None when
    unknown (no report) or not finite (no pair: a one-drone show)."""
    if report is None:
        return {"distance": None, "time": None, "drones": None}
    c = report.closest_approach
    drones = c.get("drones")
    ok = isinstance(drones, list | tuple) and all(isinstance(i, int | np.integer) for i in drones)
    return {
        "distance": _finite(c.get("distance")),
        "time": _finite(c.get("time")),
        "drones": [int(i) for i in drones] if ok else None,
    }


def encode(
    frames: Frames, source: Source, times: np.ndarray, n: int, show_file: bytes | None
) -> dict[str, str]:
    """The metadata record (``{key: string}``) for ``frames`` at ``times`` (T,) s with ``n``
    drones; ``show_file`` the bytes of the show file attached, if any."""
    show, limits, report = source.show, frames.limits, frames.report
    meta: dict[str, str] = {
        "format": FORMAT,
        "format_version": str(FORMAT_VERSION),
        "showc_version": showc.__version__,
        "name": str(frames.name),
        "drones": str(n),
        "frames": str(times.shape[0]),
        "duration": to_json(float(times[-1])),
        "topic": TOPIC,
    }
    rate = frame_rate(source, times)
    meta["frame_rate"] = to_json(float(rate) if rate is not None else None)
    for name, value in limits_to_dict(limits, nonfinite="string").items():
        meta[f"limits.{name}"] = to_json(value)
    # Controller: the resolved gains of the simulation, else what the show asked for.
    requested = show.controller if show is not None else None
    asked = (
        {} if requested is None else {f.name: getattr(requested, f.name) for f in fields(requested)}
    )
    for key in GAINS:
        value = source.gains.get(key, asked.get(key))
        meta[f"controller.{key}"] = to_json(None if value is None else float(value))
    if requested is not None:
        meta["controller.requested"] = to_json(asked)
    if show is not None:
        meta["formations"] = to_json(
            [{"name": f.name, "at": float(f.at), "hold": float(f.hold)} for f in show.formations]
        )
        meta["home"] = to_json(
            {"spacing": float(show.home.spacing), "origin": [float(c) for c in show.home.origin]}
        )
        meta["land"] = to_json(float(show.land))
        meta["seed"] = to_json(int(show.seed))
        meta["timestep"] = to_json(float(show.timestep))
        meta.update(music_record(show))
    meta["source_sha256"] = hashlib.sha256(show_file).hexdigest() if show_file is not None else ""
    meta["planning_findings"] = to_json([finding_to_dict(f) for f in source.findings])
    meta["verdict"] = "unknown" if report is None else ("pass" if report.ok else "fail")
    closest = closest_approach(report)
    meta["min_separation"] = to_json(closest["distance"])
    meta["min_separation_time"] = to_json(closest["time"])
    meta["min_separation_drones"] = to_json(closest["drones"])
    return meta


def music_record(show: Show) -> dict[str, str]:
    """The ``music``, ``beats``, ``bars`` and ``cues`` keys of ``show`` (none when it has
    neither music nor cues)."""
    meta: dict[str, str] = {}
    music = show.music
    if music is not None:
        name = attachment_name(show, music.file)
        beats = [float(b) for b in np.asarray(music.beats, dtype=np.float64)]
        meta["music"] = to_json(
            {
                "file": name,
                "media_type": media_type(name),
                "offset": float(music.offset),
                "bpm": None if music.bpm is None else float(music.bpm),
                "beats_per_bar": int(music.beats_per_bar),
            }
        )
        meta["beats"] = to_json(beats)
        meta["bars"] = to_json(beats[:: max(1, int(music.beats_per_bar))])
    if show.cues:
        meta["cues"] = to_json([{"name": c.name, "time": float(c.time)} for c in show.cues])
    return meta


# --------------------------------------------------------------------------- decoding


def count(meta: Mapping[str, str], key: str, where: str) -> int:
    """The whole number ``meta[key]`` (at most 20 digits), else ``InputError``."""
    text = meta.get(key, "")
    if not (isinstance(text, str) and 0 < len(text) <= 20 and text.isdigit()):
        raise InputError(where, f"metadata {key!r} should be a whole number, got {text[:40]!r}")
    return int(text)


def stated_rate(meta: Mapping[str, str], frames: int, where: str) -> float | None:
    """The metadata's frame rate (Hz); required (finite, > 0) when there are 2+ frames."""
    try:
        rate = json.loads(meta.get("frame_rate", "null"))
    except ValueError:
        rate = "?"
    if rate is None and frames == 1:
        return None
    if isinstance(rate, bool) or not isinstance(rate, int | float) or not 0 < rate < math.inf:
        raise InputError(where, f"metadata frame_rate should be a number > 0, got {rate!r}")
    return float(rate)


def formation_count(meta: Mapping[str, str], most: int, where: str) -> int:
    """How many formations ``formations`` lists (at most ``most``), else ``InputError``."""
    try:
        formations = json.loads(meta.get("formations", "[]"))
    except ValueError:
        formations = None
    if not isinstance(formations, list):
        raise InputError(where, "metadata 'formations' should be a list")
    if len(formations) > most:
        raise InputError(where, f"metadata lists {len(formations)} formations (at most {most})")
    return len(formations)


def _decoded(what: str, where: str, decode: Callable[[], T]) -> T:
    """``decode()``, its ``InputError`` or JSON error as ``InputError(where, invalid what)``."""
    try:
        return decode()
    except ValueError as exc:  # not JSON
        reason = str(exc)
    except InputError as exc:
        reason = exc.message
    raise InputError(where, f"invalid {what}: {reason}")


def limits_of(meta: Mapping[str, str], where: str) -> Limits:
    """The file's own limits (its contract), validated as strictly as a show file's
    (:func:`limits_from_dict`); a missing one takes its default."""

    def decode() -> Limits:
        keys = [n for n in LIMIT_NAMES if f"limits.{n}" in meta]
        return limits_from_dict({n: json.loads(meta[f"limits.{n}"]) for n in keys})

    return _decoded("limits in the showc metadata", where, decode)


def findings_of(meta: Mapping[str, str], where: str) -> tuple[Finding, ...]:
    """The planning findings a compile recorded (shape spacing, controller, timing...)."""

    def decode() -> tuple[Finding, ...]:
        raw = json.loads(meta.get("planning_findings", "[]"))
        if not isinstance(raw, list):
            raise InputError(None, "planning_findings should be a list")
        return tuple(finding_from_dict(r) for r in raw)

    return _decoded("planning findings in the metadata", where, decode)


@dataclass(frozen=True)
class MusicMeta:
    """The soundtrack a file records: ``file`` its attachment's name, ``media_type``,
    ``offset`` s (show time t plays the track at t + offset), ``bpm`` (None: not stated),
    ``beats`` (B,) float64 and ``bars`` (K,) float64 show s increasing, ``beats_per_bar``."""

    file: str
    media_type: str
    offset: float
    bpm: float | None
    beats: np.ndarray
    bars: np.ndarray
    beats_per_bar: int


def _times(raw: Any, key: str, most: int) -> np.ndarray:
    """(K,) float64 from a JSON list of finite, non-decreasing numbers (at most ``most``)."""
    if not isinstance(raw, list) or len(raw) > most:
        raise InputError(None, f"{key} should be a list of at most {most} times")
    if any(isinstance(v, bool) or not isinstance(v, int | float) for v in raw):
        raise InputError(None, f"{key} should hold numbers (s)")
    out = np.asarray(raw, dtype=np.float64)
    if not np.all(np.isfinite(out)) or np.any(np.diff(out) < 0):
        raise InputError(None, f"{key} should be finite times in increasing order")
    return out


def _number(raw: Mapping[str, Any], key: str, *, optional: bool = False) -> float | None:
    value = raw.get(key)
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(None, f"music.{key} should be a finite number, got {value!r}")
    return float(value)


def music_of(
    meta: Mapping[str, str], attachments: Mapping[str, bytes], where: str, most: int = 1_000_000
) -> MusicMeta | None:
    """The file's soundtrack (None without a ``music`` key), validated: its attachment is
    among ``attachments`` with an audio suffix, numbers finite, ``beats`` and ``bars``
    increasing lists of at most ``most`` times; else ``InputError(where, ...)``."""
    if "music" not in meta:
        return None

    def decode() -> MusicMeta:
        raw = json.loads(meta["music"])
        if not isinstance(raw, dict):
            raise InputError(None, "music should be an object")
        file = raw.get("file")
        if not isinstance(file, str) or file not in attachments:
            raise InputError(None, f"music.file {str(file)[:80]!r} is not an attachment")
        if not file.lower().endswith(AUDIO_SUFFIXES):
            raise InputError(None, f"music.file {file[:80]!r} is not {'/'.join(AUDIO_SUFFIXES)}")
        per_bar = raw.get("beats_per_bar", 4)
        if isinstance(per_bar, bool) or not isinstance(per_bar, int) or not 1 <= per_bar <= 64:
            raise InputError(None, f"music.beats_per_bar should be 1-64, got {per_bar!r}")
        bpm = _number(raw, "bpm", optional=True)
        return MusicMeta(
            file=file,
            media_type=media_type(file),
            offset=float(_number(raw, "offset") or 0.0),
            bpm=bpm,
            beats=_times(json.loads(meta.get("beats", "[]")), "beats", most),
            bars=_times(json.loads(meta.get("bars", "[]")), "bars", most),
            beats_per_bar=per_bar,
        )

    return _decoded("music in the showc metadata", where, decode)


def cues_of(
    meta: Mapping[str, str], where: str, most: int = 100_000
) -> tuple[tuple[str, float], ...]:
    """The file's cues as ``(name, time s)`` in time order (none without a ``cues`` key);
    ``InputError(where, ...)`` unless a list of at most ``most`` {name, finite time}."""

    def decode() -> tuple[tuple[str, float], ...]:
        raw = json.loads(meta.get("cues", "[]"))
        if not isinstance(raw, list) or len(raw) > most:
            raise InputError(None, f"cues should be a list of at most {most}")
        out = []
        for c in raw:
            name = c.get("name") if isinstance(c, dict) else None
            t = c.get("time") if isinstance(c, dict) else None
            ok = isinstance(t, int | float) and not isinstance(t, bool) and math.isfinite(t)
            if not isinstance(name, str) or not ok:
                raise InputError(None, "each cue should be {name: text, time: s}")
            out.append((name, float(t)))
        return tuple(sorted(out, key=lambda c: c[1]))

    return _decoded("cues in the showc metadata", where, decode)
