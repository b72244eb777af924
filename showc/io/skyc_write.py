"""Skybrush compiled shows (``.skyc``): a verified show written for Skybrush to fly.

A ``.skyc`` is a ZIP holding ``show.json`` (version 1): ``swarm.drones[]`` each
``{type: "generic", settings: {name, home, landAt, trajectory, lights}}``, with
``settings.cues``, ``settings.validation``, optional ``settings.geofence``, ``meta`` and
optional ``media.audio``. Trajectories are Bézier pieces fitted to the verified frames
(``showc.io.bezier``: shared knots, certified deviation) and lights are bytecode
(``showc.io.skyc_lights``).

Coordinates: Skybrush shows are NWU (x north, y west, z up); showc is ENU (x east,
y north, z up). A showc point (x, y, z) is written as (y, -x, z): a rotation, so
distances, speeds and altitudes are unchanged. Times are show seconds (``takeoffTime``
0, so trajectory times are show times). The bytes depend only on the show: fixed ZIP
timestamps, sorted member order, deterministic JSON.

Skybrush's loader refuses more than 5,000 drones; so does this writer (see the README: a
show split over several files could not be checked as one).
"""

from __future__ import annotations

import base64
import io
import json
import math
import os
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from showc.io.atomic import write_bytes
from showc.io.bezier import Fit, fit_pieces
from showc.io.skyc_lights import compile_lights, encode_program
from showc.model.errors import InputError
from showc.model.frames import Frames, check_frames
from showc.model.limits import Limits

MAX_DRONES = 5000  # Skybrush's loader (show-format constants.ts)
MAX_AUDIO_BYTES = 64 << 20  # base64 in show.json: within the reader's 256 MB
ZIP_TIME = (1980, 1, 1, 0, 0, 0)


@dataclass(frozen=True)
class SkycStats:
    """What was written: ``size`` bytes, ``points`` per drone, ``frames``, certified
    ``deviation`` (m) of the curves from the verified frames, ``light_error`` (levels),
    ``audio`` (file name, a note why the track was left out, or "")."""

    size: int
    points: int
    frames: int
    deviation: float
    light_error: float
    audio: str = ""
    path: str = ""
    certified: bool | None = None  # the curves pass showc check (None: not checked)

    def __str__(self) -> str:
        return (
            f"wrote {self.path} ({self.size / 1e6:.2f} MB): {self.points} points per drone "
            f"for {self.frames} frames, curves within {100 * self.deviation:.1f} cm of the "
            f"verified frames, lights within {self.light_error:.1f} levels"
            + (f", audio {self.audio}" if self.audio else "")
            + ("" if self.certified is not False else "; the curves FAIL the show's limits")
        )


def to_skybrush(p: np.ndarray) -> np.ndarray:
    """showc ENU (..., 3) -> Skybrush NWU (..., 3): (x, y, z) -> (y, -x, z)."""
    return np.stack([p[..., 1], -p[..., 0], p[..., 2]], axis=-1)


def from_skybrush(p: np.ndarray) -> np.ndarray:
    """Skybrush NWU (..., 3) -> showc ENU: (X, Y, Z) -> (-Y, X, Z)."""
    return np.stack([-p[..., 1], p[..., 0], p[..., 2]], axis=-1)


def _mm(a: np.ndarray) -> list:
    return np.round(a, 3).tolist()


def validation_block(limits: Limits) -> dict[str, float]:
    """``settings.validation`` from showc limits (``maxAcceleration`` is a showc key that
    Skybrush ignores)."""
    return {
        "maxAltitude": float(limits.max_altitude),
        "maxVelocityXY": float(limits.max_speed_xy),
        "maxVelocityZ": float(limits.max_speed_down),
        "maxVelocityZUp": float(limits.max_speed_up),
        "minDistance": float(limits.min_separation),
        "maxAcceleration": float(limits.max_acceleration),
    }


def _geofence(limits: Limits) -> dict | None:
    g = limits.geofence
    if g is None:
        return None
    if g.polygon is not None:
        pts = np.array([[x, y, 0.0] for x, y in g.polygon])
    elif all(math.isfinite(v) for v in (g.xmin, g.xmax, g.ymin, g.ymax)):
        pts = np.array(
            [[g.xmin, g.ymin, 0], [g.xmax, g.ymin, 0], [g.xmax, g.ymax, 0], [g.xmin, g.ymax, 0]],
            dtype=float,
        )
    else:
        return None
    return {
        "version": 1,
        "polygons": [{"isInclusion": True, "points": _mm(to_skybrush(pts))}],
    }


def _cues_and_segments(frames: Frames, show: Any) -> tuple[list[dict], dict]:
    plan = frames.plan
    cues: list[dict] = []
    seen_prev = None
    for t, label in zip(plan.times, plan.labels, strict=True):
        if label != seen_prev and label not in ("home",):
            cues.append({"name": str(label), "time": float(t)})
        seen_prev = label
    for c in getattr(show, "cues", ()) or ():
        cues.append({"name": str(c.name), "time": float(c.time)})
    cues.sort(key=lambda c: (c["time"], c["name"]))
    inner = [
        float(t)
        for t, lb in zip(plan.times, plan.labels, strict=True)
        if lb not in ("home", "land")
    ]
    end = float(frames.times[-1])
    if inner:
        a, b = inner[0], inner[-1]
        segments = {"takeoff": [0.0, a], "show": [a, b], "landing": [b, end]}
    else:
        segments = {"show": [0.0, end]}
    return cues, segments


def _audio(show: Any) -> tuple[dict | None, str]:
    music = getattr(show, "music", None)
    if music is None:
        return None, ""
    path = Path(music.file)
    if path.suffix.lower() != ".mp3":  # the show still flies; say why it is silent
        return None, f"not {path.name} (Skybrush plays MP3 only: convert the track to embed it)"
    size = path.stat().st_size
    if size > MAX_AUDIO_BYTES:
        raise InputError(None, f"{path.name}: {size} bytes of audio, more than {MAX_AUDIO_BYTES}")
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    start = -float(music.offset)
    return {
        "data": data,
        "filename": path.name,
        "mediaType": "audio/mpeg",
        "startTime": start,
    }, path.name


def _trajectory(fit: Fit, pts: list) -> dict:
    """One drone's trajectory; ``pts`` its (K, 4, 3) NWU control points (rounded) as lists."""
    t = fit.pieces.times
    points: list[list[Any]] = [[float(t[0]), pts[0][0], []]]
    for k in range(len(t) - 1):
        c = pts[k]
        points.append([float(t[k + 1]), c[3], [] if fit.linear[k] else [c[1], c[2]]])
    return {"version": 1, "points": points, "takeoffTime": 0.0, "landingTime": float(t[-1])}


_DRONES = "\u0000drones\u0000"  # placeholder for the drones' JSON, spliced in as text


def _dumps(obj: Any) -> str:
    return json.dumps(obj, separators=(",", ":"), sort_keys=True, allow_nan=False)


def skyc_text(
    frames: Frames, *, show: Any = None, tolerance: float = 0.05
) -> tuple[str, Fit, float, str]:
    """(show.json text, the fit, light error in levels, audio file name). Each drone is
    serialised on its own (one drone's points as Python objects at a time)."""
    times, positions, colors = check_frames(frames.times, frames.positions, frames.colors)
    N = positions.shape[1]
    if N > MAX_DRONES:
        raise InputError(
            None,
            f"{N} drones: Skybrush loads at most {MAX_DRONES} drones per show file; showc "
            "does not split a show (each part would be checked without the others)",
        )
    if not np.isfinite(positions).all():
        raise InputError(None, "positions hold NaN or infinity: nothing to fly")
    fit = fit_pieces(times, positions, tolerance=tolerance)
    nwu = np.round(to_skybrush(fit.pieces.ctrl), 3)  # (K, N, 4, 3)
    programs, light_err = compile_lights(
        times, colors if colors is not None else np.full((len(times), N, 4), 255, np.uint8)
    )
    home = _mm(to_skybrush(positions[0].astype(np.float64)))
    land = _mm(to_skybrush(positions[-1].astype(np.float64)))
    drones = []
    for i in range(N):
        drone = {
            "type": "generic",
            "settings": {
                "name": f"drone_{i:04d}",
                "home": home[i],
                "landAt": land[i],
                "trajectory": _trajectory(fit, nwu[:, i].tolist()),
                "lights": encode_program(programs[i]),
            },
        }
        drones.append(_dumps(drone))
    cues, segments = _cues_and_segments(frames, show)
    settings: dict[str, Any] = {
        "cues": {"version": 1, "items": cues},
        "validation": validation_block(frames.limits),
    }
    fence = _geofence(frames.limits)
    if fence is not None:
        settings["geofence"] = fence
    doc: dict[str, Any] = {
        "version": 1,
        "environment": {"type": "outdoor"},
        "meta": {"title": str(frames.name), "segments": segments},
        "settings": settings,
        "swarm": {"drones": _DRONES},
    }
    audio, audio_name = _audio(show)
    if audio is not None:
        doc["media"] = {"audio": audio}
    head = _dumps(doc)
    mark = _dumps(_DRONES)
    a = head.index(mark)
    text = head[:a] + "[" + ",".join(drones) + "]" + head[a + len(mark) :]
    return text, fit, light_err, audio_name


def skyc_document(
    frames: Frames, *, show: Any = None, tolerance: float = 0.05
) -> tuple[dict, Fit, float, str]:
    """(show.json as a dict, the fit, light error in levels, audio file name)."""
    text, fit, err, audio = skyc_text(frames, show=show, tolerance=tolerance)
    return json.loads(text), fit, err, audio


def skyc_bytes(text: str) -> bytes:
    """The ZIP holding ``text`` as ``show.json``: the same bytes for the same text."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        info = zipfile.ZipInfo("show.json", date_time=ZIP_TIME)
        info.compress_type = zipfile.ZIP_DEFLATED
        info.external_attr = 0o644 << 16
        info.create_system = 3
        zf.writestr(info, text.encode("utf-8"), compresslevel=9)
    return buf.getvalue()


def write_skyc(
    path: str | os.PathLike[str],
    frames: Frames,
    *,
    show: Any = None,
    tolerance: float = 0.05,
    accept: Callable[[str], bool] | None = None,
    refits: int = 3,
) -> SkycStats:
    """Write ``frames`` (a compiled or recorded show) as a ``.skyc`` at ``path``
    (atomically); ``show`` (the :class:`showc.model.Show`, if known) adds its cues and
    music. ``tolerance`` (m) bounds the curves' deviation from the verified frames.

    ``accept(show_json_text) -> bool`` (see :func:`showc.io.skyc_check.curves_pass`)
    judges the fitted curves before anything is written; while it refuses them, the fit
    is redone with half the tolerance, at most ``refits`` times (5 cm -> 0.625 cm), and
    ``SkycStats.certified`` tells whether the written curves were accepted."""
    tol = float(tolerance)
    ok = None
    for attempt in range(refits + 1):
        text, fit, light_err, audio = skyc_text(frames, show=show, tolerance=tol)
        if accept is None:
            break
        ok = bool(accept(text))
        if ok or attempt == refits:
            break
        tol /= 2.0
    data = skyc_bytes(text)
    del text
    write_bytes(Path(path), data)
    return SkycStats(
        len(data),
        len(fit.knots),
        len(frames.times),
        fit.deviation,
        light_err,
        audio,
        str(path),
        certified=ok,
    )


__all__ = [
    "MAX_DRONES",
    "SkycStats",
    "from_skybrush",
    "skyc_bytes",
    "skyc_document",
    "skyc_text",
    "to_skybrush",
    "validation_block",
    "write_skyc",
]
