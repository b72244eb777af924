"""Reading a ``.skyc`` (anyone's: Skybrush Studio's, showc's) without trusting it.

Every cost is bounded before the work: the archive's size, its member count, every
member's declared and actual uncompressed size and compression ratio (a zip bomb is
refused before it is inflated), JSON nesting, ``$ref`` chains (only ``zip:NAME`` of a
member: a loop, a missing member or anything outside the archive is refused), drone
count (Skybrush's 5,000), points per drone and in all, control points per segment (0, 1
or 2), times (finite, never going backwards), light programs (size, opcodes, runaway
loops). Every problem is one :class:`InputError` line naming the file.

The result is a :class:`Flown` show: the curves as shared-knot cubic pieces
(``showc.verify.bezier.Pieces``, in showc's ENU axes), the light slices per drone, the
limits from ``settings.validation``, the cues.
"""

from __future__ import annotations

import base64
import binascii
import json
import math
import os
import posixpath
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from showc.io.skyc_lights import LightError, run_program
from showc.io.skyc_write import MAX_DRONES, from_skybrush
from showc.model.errors import InputError
from showc.model.limits import Geofence, Limits, limits_from_dict
from showc.verify.bezier import Pieces, elevate, subcurve

MAX_FILE = 256 << 20  # bytes of the archive
MAX_MEMBERS = 20_000
MAX_MEMBER_BYTES = 256 << 20  # uncompressed, per member (JSON parsing costs ~5x in memory)
MAX_TOTAL_BYTES = 256 << 20  # uncompressed, all members read
MAX_RATIO = 50  # uncompressed / compressed, for members over 1 MiB (JSON numbers: ~3-5)
MAX_REFS = 4 * MAX_DRONES + 100
MAX_REF_DEPTH = 16
MAX_POINTS_PER_DRONE = 200_000
MAX_POINTS = 5_000_000
MAX_PIECE_DRONES = 4_000_000  # shared pieces x drones that the checks may hold
MAX_DURATION = 24 * 3600.0  # s
MAX_LIGHT_BYTES = 1 << 20


@dataclass(frozen=True)
class Flown:
    """A show as flown: ``name``, ``pieces`` (ENU, show seconds), ``lights`` one (S, 8)
    slice array per drone (``showc.io.skyc_lights.run_program``), ``limits``, ``cues``
    [(name, time s)], ``names`` of the drones, ``validation`` the file's block as read."""

    name: str
    pieces: Pieces
    lights: list[np.ndarray]
    limits: Limits
    cues: list[tuple[str, float]] = field(default_factory=list)
    names: list[str] = field(default_factory=list)
    validation: dict[str, Any] = field(default_factory=dict)


class _Bad(Exception):
    """A problem with the file (the caller adds the file's name)."""


SkycFormatError = _Bad


def _no_constant(name: str) -> Any:
    raise _Bad(f"{name} is not a number in JSON")


class _Archive:
    def __init__(self, path: Path) -> None:
        self.path = path
        size = path.stat().st_size
        if size > MAX_FILE:
            raise _Bad(f"{size} bytes, more than the {MAX_FILE} a show file may have")
        if not zipfile.is_zipfile(path):
            raise _Bad("not a ZIP archive (a .skyc is a ZIP holding show.json)")
        try:
            self.zf = zipfile.ZipFile(path)
            infos = self.zf.infolist()
        except (zipfile.BadZipFile, OSError, ValueError) as e:
            raise _Bad(f"damaged ZIP archive ({e})") from None
        if len(infos) > MAX_MEMBERS:
            raise _Bad(f"{len(infos)} members in the archive, more than {MAX_MEMBERS}")
        self.infos = {i.filename: i for i in infos}
        self.read_bytes = 0
        self.docs: dict[str, Any] = {}
        self.refs = 0

    def member(self, name: str) -> bytes:
        info = self.infos.get(name)
        if info is None:
            raise _Bad(f"no member {name!r} in the archive")
        if info.file_size > MAX_MEMBER_BYTES:
            raise _Bad(f"{name}: {info.file_size} bytes uncompressed, more than allowed")
        if info.file_size > 1 << 20 and info.file_size > MAX_RATIO * max(info.compress_size, 1):
            raise _Bad(
                f"{name}: compressed {info.file_size // max(info.compress_size, 1)}:1, a zip bomb"
            )
        budget = min(MAX_MEMBER_BYTES, MAX_TOTAL_BYTES - self.read_bytes)
        if info.file_size > budget:
            raise _Bad(f"the archive's members add up to more than {MAX_TOTAL_BYTES} bytes")
        try:
            with self.zf.open(info) as f:
                data = f.read(info.file_size + 1)  # a member that lies is cut here
        except (zipfile.BadZipFile, OSError, ValueError, NotImplementedError) as e:
            raise _Bad(f"{name}: cannot be read ({e})") from None
        if len(data) > info.file_size:
            raise _Bad(f"{name}: longer than its header says")
        self.read_bytes += len(data)
        return data

    def json(self, name: str, stack: tuple[str, ...]) -> Any:
        if name in stack:
            raise _Bad(f"$ref loop: {' -> '.join((*stack, name))}")
        if len(stack) >= MAX_REF_DEPTH:
            raise _Bad(f"$ref chain deeper than {MAX_REF_DEPTH}")
        if name in self.docs:
            return self.docs[name]
        try:
            raw = self.member(name)
            doc = json.loads(raw, parse_constant=_no_constant)
        except RecursionError:
            raise _Bad(f"{name}: JSON nested too deeply") from None
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            raise _Bad(f"{name}: invalid JSON ({e})") from None
        if b"$ref" in raw or b"\\u" in raw:  # else no key can be "$ref": nothing to walk
            doc = self.resolve(doc, (*stack, name))
        self.docs[name] = doc
        return doc

    def resolve(self, node: Any, stack: tuple[str, ...]) -> Any:
        """``node`` with every ``{"$ref": "zip:NAME"}`` replaced (iteratively)."""
        root = [node]
        todo: list[tuple[Any, Any]] = [(root, 0)]
        while todo:
            parent, key = todo.pop()
            v = parent[key]
            if isinstance(v, dict):
                if "$ref" in v:
                    parent[key] = self.ref(v["$ref"], stack)
                    continue
                todo.extend((v, k) for k in v)
            elif isinstance(v, list):
                todo.extend((v, i) for i in range(len(v)))
        return root[0]

    def ref(self, target: Any, stack: tuple[str, ...]) -> Any:
        self.refs += 1
        if self.refs > MAX_REFS:
            raise _Bad(f"more than {MAX_REFS} $refs")
        if not isinstance(target, str) or not target.startswith("zip:"):
            raise _Bad(f"$ref {target!r} points outside the archive (only zip:NAME is read)")
        name = target[4:]
        norm = posixpath.normpath(name)
        if "#" in name or norm.startswith(("/", "..")) or norm != name or "\\" in name:
            raise _Bad(f"$ref {target!r} points outside the archive")
        if name.endswith((".json", ".yaml")):
            if name.endswith(".yaml"):
                raise _Bad(f"$ref {target!r}: YAML members are not read")
            return self.json(name, stack)
        return {"asset": name}  # binary asset: not loaded


_NUM = (int, float)  # exact types: a JSON true is not a number
_isfinite = math.isfinite


def _num(v: Any, what: str) -> float:
    if type(v) not in _NUM or not _isfinite(v):
        raise _Bad(f"{what} should be a finite number, got {v!r}"[:200])
    return v


def _vec(v: Any, what: str) -> list[float]:
    if type(v) is list and len(v) == 3:  # the common case, without a call per number
        a, b, c = v
        if (
            type(a) in _NUM
            and type(b) in _NUM
            and type(c) in _NUM
            and _isfinite(a)
            and _isfinite(b)
            and _isfinite(c)
        ):
            return v
    if not isinstance(v, list) or len(v) != 3:
        raise _Bad(f"{what} should be [x, y, z], got {v!r}"[:200])
    return [_num(c, what) for c in v]


def _trajectory(traj: Any, d: int) -> tuple[np.ndarray, np.ndarray]:
    """(times (S+1,), ctrl (S, 4, 3)) in NWU of drone ``d``'s trajectory."""
    where = f"drone {d}: trajectory"
    if not isinstance(traj, dict) or traj.get("version") != 1:
        raise _Bad(f"{where}: should be an object with version 1")
    pts = traj.get("points")
    if not isinstance(pts, list) or not pts:
        raise _Bad(f"{where}: points should be a non-empty list")
    if len(pts) > MAX_POINTS_PER_DRONE:
        raise _Bad(f"{where}: {len(pts)} points, more than {MAX_POINTS_PER_DRONE}")
    t0 = traj.get("takeoffTime")
    shift = 0.0 if t0 is None else _num(t0, f"{where}: takeoffTime")
    times, ends, ctrls = [], [], []
    for k, p in enumerate(pts):
        if not isinstance(p, list) or len(p) not in (2, 3):
            raise _Bad(f"{where}: point {k} should be [t, [x, y, z], [control points]]")
        t = _num(p[0], f"{where}: point {k} time") + shift
        x = _vec(p[1], f"{where}: point {k}")
        c = p[2] if len(p) == 3 else []
        if not isinstance(c, list) or len(c) > 2:
            n = len(c) if isinstance(c, list) else c
            raise _Bad(f"{where}: point {k} has {n} control points (at most 2)")
        c = [_vec(q, f"{where}: point {k} control point") for q in c]
        if times:
            if t < times[-1]:
                raise _Bad(
                    f"{where}: time goes backwards at point {k} ({t:g} s after {times[-1]:g} s)"
                )
            if t == times[-1]:
                if x != ends[-1] or c:
                    raise _Bad(f"{where}: point {k} moves the drone in no time (t = {t:g} s)")
                continue
        times.append(t)
        ends.append(x)
        ctrls.append(c)
    if times[-1] - times[0] > MAX_DURATION or abs(times[0]) > MAX_DURATION:
        raise _Bad(f"{where}: longer than {MAX_DURATION:g} s")
    P = np.array(ends, dtype=np.float64)
    if len(P) == 1:  # a single point: the drone stays there
        return np.array([times[0], times[0] + 1.0]), np.repeat(P[:1], 4, axis=0)[None]
    return np.array(times), _cubics(P, ctrls[1:])


def _cubics(P: np.ndarray, ctrls: list[list]) -> np.ndarray:
    """(S, 4, 3) cubic control points of the segments ending at P[1:], each linear,
    quadratic or cubic by its control points (degree-elevated: the same curves)."""
    S = len(P) - 1
    out = np.empty((S, 4, 3))
    out[:, 0], out[:, 3] = P[:-1], P[1:]
    n = np.fromiter((len(c) for c in ctrls), dtype=np.int64, count=S)
    for deg in (1, 2, 3):
        idx = np.flatnonzero(n == deg - 1)
        if idx.size == 0:
            continue
        mid = np.array([ctrls[i] for i in idx], dtype=np.float64).reshape(idx.size, deg - 1, 3)
        seg = np.concatenate([P[idx][:, None], mid, P[idx + 1][:, None]], axis=1)
        out[idx] = elevate(seg)
    return out


def share_pieces(per: list[tuple[np.ndarray, np.ndarray]]) -> Pieces:
    """Shared knots (the union of every drone's) and each drone's cubic on each piece."""
    knots = np.unique(np.concatenate([t for t, _ in per]))
    if len(knots) < 2:
        knots = np.array([knots[0], knots[0] + 1.0])
    K, N = len(knots) - 1, len(per)
    if K * N > MAX_PIECE_DRONES:
        raise _Bad(
            f"{K} distinct segment times x {N} drones: more than the "
            f"{MAX_PIECE_DRONES} pieces a check may hold"
        )
    ctrl = np.empty((K, N, 4, 3))
    mid = 0.5 * (knots[:-1] + knots[1:])
    for i, (t, c) in enumerate(per):
        s = np.searchsorted(t, mid, side="right") - 1
        before, after = s < 0, s >= len(c)
        s = np.clip(s, 0, len(c) - 1)
        dt = t[s + 1] - t[s]
        u0 = np.clip((knots[:-1] - t[s]) / dt, 0.0, 1.0)
        u1 = np.clip((knots[1:] - t[s]) / dt, 0.0, 1.0)
        ctrl[:, i] = subcurve(c[s], u0, u1)
        ctrl[before, i] = c[0, 0]
        ctrl[after, i] = c[-1, 3]
    return Pieces(knots, from_skybrush(ctrl))


_VALIDATION = {
    "minDistance": "min_separation",
    "maxVelocityXY": "max_speed_xy",
    "maxVelocityZ": "max_speed_down",
    "maxAltitude": "max_altitude",
    "maxAcceleration": "max_acceleration",
}


def limits_from_validation(block: Any, geofence: Any = None) -> Limits:
    """Limits from ``settings.validation`` (and ``settings.geofence``): ``minDistance``,
    ``maxVelocityXY``, ``maxVelocityZ`` (down, and up unless ``maxVelocityZUp``),
    ``maxAltitude``, showc's ``maxAcceleration``; missing ones take showc's defaults."""
    block = block if isinstance(block, dict) else {}
    d: dict[str, Any] = {}
    for key, name in _VALIDATION.items():
        if key in block:
            d[name] = block[key]
    up = block.get("maxVelocityZUp", block.get("maxVelocityZ"))
    if up is not None:
        d["max_speed_up"] = up
    if isinstance(geofence, dict):
        polys = [
            p
            for p in geofence.get("polygons") or []
            if isinstance(p, dict) and p.get("isInclusion", True)
        ]
        if polys:
            pts = np.array([_vec(q, "geofence point") for q in polys[0].get("points", [])])
            if len(pts) >= 3:
                enu = from_skybrush(pts)
                d["geofence"] = {"polygon": [[float(x), float(y)] for x, y, _ in enu]}
    lim = limits_from_dict(d, "settings.validation")
    if lim.geofence is not None and not isinstance(lim.geofence, Geofence):
        raise _Bad("settings.geofence is not a polygon")
    return lim


def read_skyc(path: str | os.PathLike[str]) -> Flown:
    """The show a ``.skyc`` flies (see the module). Raises ``InputError(path, ...)``."""
    p = Path(path)
    try:
        arc = _Archive(p)
        spec = arc.json("show.json", ())
        return _flown(spec)
    except _Bad as e:
        raise InputError(str(p), str(e)) from None
    except LightError as e:
        raise InputError(str(p), f"lights: {e}") from None


def flown_from_json(spec: Any) -> Flown:
    """The show in an already parsed ``show.json`` (no ``$ref``s), e.g. one just written."""
    try:
        return _flown(spec)
    except _Bad as e:
        raise InputError(None, f"show.json: {e}") from None


def _flown(spec: Any) -> Flown:
    if not isinstance(spec, dict):
        raise _Bad("show.json should be an object")
    if spec.get("version") != 1:
        raise _Bad(f"show.json version {spec.get('version')!r}: only version 1 is read")
    drones = (
        (spec.get("swarm") or {}).get("drones") if isinstance(spec.get("swarm"), dict) else None
    )
    if not isinstance(drones, list) or not drones:
        raise _Bad("no drones (swarm.drones is empty or missing)")
    if len(drones) > MAX_DRONES:
        raise _Bad(f"{len(drones)} drones, more than the {MAX_DRONES} Skybrush loads")
    per, names, programs = [], [], []
    total = 0
    for d, drone in enumerate(drones):
        s = drone.get("settings") if isinstance(drone, dict) else None
        if not isinstance(s, dict):
            raise _Bad(f"drone {d}: no settings")
        traj = s.get("trajectory")
        n = (
            len(traj.get("points") or [])
            if isinstance(traj, dict) and isinstance(traj.get("points"), list)
            else 0
        )
        total += n
        if total > MAX_POINTS:
            raise _Bad(f"more than {MAX_POINTS} trajectory points in all")
        per.append(_trajectory(traj, d))
        names.append(str(s.get("name", d)))
        programs.append(_program(s.get("lights"), d))
    pieces = share_pieces(per)
    end = float(pieces.times[-1])
    lights = [run_program(pr, horizon=end) for pr in programs]
    settings = spec.get("settings") if isinstance(spec.get("settings"), dict) else {}
    validation = settings.get("validation") if isinstance(settings.get("validation"), dict) else {}
    limits = limits_from_validation(validation, settings.get("geofence"))
    cues = []
    cs = settings.get("cues")
    if isinstance(cs, dict) and isinstance(cs.get("items"), list):
        for c in cs["items"][:10_000]:
            if isinstance(c, dict) and "time" in c:
                cues.append((str(c.get("name", ""))[:200], _num(c["time"], "cue time")))
    meta = spec.get("meta") if isinstance(spec.get("meta"), dict) else {}
    name = str(meta.get("title") or "skyc show")[:200]
    return Flown(name, pieces, lights, limits, cues, names, dict(validation))


def _program(lights: Any, d: int) -> bytes:
    if lights is None:
        return bytes([7, 127])  # the loader's default: white
    if not isinstance(lights, dict) or lights.get("version") != 1:
        raise _Bad(f"drone {d}: lights should be an object with version 1")
    data = lights.get("data")
    if not isinstance(data, str) or len(data) > MAX_LIGHT_BYTES * 4 // 3 + 4:
        raise _Bad(f"drone {d}: lights.data should be base64 text under {MAX_LIGHT_BYTES} bytes")
    try:
        return base64.b64decode(data, validate=True)
    except (binascii.Error, ValueError):
        raise _Bad(f"drone {d}: lights.data is not base64") from None


__all__ = ["Flown", "SkycFormatError", "limits_from_validation", "read_skyc", "share_pieces"]
