"""Export a compiled show: MCAP for Foxglove and flight tools, CSV per drone, NPZ.

The MCAP file is showc's product. Its layout (format version ``FORMAT_VERSION``):

- topic ``/drones``: one ``foxglove.PointCloud`` (protobuf, schema from ``foxglove-sdk``)
  per exported frame; point i is drone i in every frame; fields ``x, y, z`` float32 at byte
  offsets 0, 4, 8 and ``red, green, blue, alpha`` uint8 at 12..15 (stride 16);
  ``frame_id`` ``world``; log time = publish time = message timestamp = show time in ns from 0.
- topic ``/showc/scene`` (small, for Foxglove users): one ``foxglove.SceneUpdate`` at t = 0
  with the home-grid ground pad and one text label per formation.
- metadata record ``showc``: every value a string (JSON for numbers, lists and objects):
  format and showc versions, show name, drone count, frame rate, every limit
  (``limits.<name>``), the resolved controller gains (``controller.<name>``), the formation
  schedule, the sha256 of the show file, and the verification verdict with the minimum
  separation.
- attachments: the show file and every asset it uses, named relative to the show's folder,
  plus ``showc/flightplan.npz`` (media type ``FLIGHTPLAN_MEDIA_TYPE``), the keyframes of the
  flight plan as a deterministic NPZ.

Chunks are zstd-compressed; nothing in the file depends on the wall clock, so the same
compiled show gives a byte-identical file. Every writer here is atomic: it writes a
temporary file in the target folder and renames it over the target at the end.

This is the only module of showc that imports ``mcap`` / ``foxglove``.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import logging
import math
import os
import re
import secrets
import stat
import zipfile
import zlib
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

import showc
from showc.show import Finding, FlightPlan, Geofence, InputError, Limits

FORMAT_VERSION = 1
TOPIC = "/drones"
SCENE_TOPIC = "/showc/scene"
FRAME_ID = "world"
METADATA_NAME = "showc"
PLAN_ATTACHMENT = "showc/flightplan.npz"
FLIGHTPLAN_MEDIA_TYPE = "application/vnd.showc.flightplan+npz"
POINT_STRIDE = 16  # bytes per drone: 3 x float32 + 4 x uint8
CHUNK_SIZE = 8 * 1024 * 1024  # uncompressed bytes per chunk: room for long zstd matches
MCAP_MAGIC = b"\x89MCAP0\r\n"
_NPZ_DATE = (1980, 1, 1, 0, 0, 0)  # fixed zip member date: deterministic NPZ files
_MEDIA_TYPES = {
    ".yaml": "application/yaml",
    ".yml": "application/yaml",
    ".svg": "image/svg+xml",
    ".stl": "model/stl",
    ".obj": "model/obj",
    ".ply": "application/ply",
    ".glb": "model/gltf-binary",
    ".gltf": "model/gltf+json",
    ".png": "image/png",
    ".json": "application/json",
    ".txt": "text/plain",
    ".csv": "text/csv",
}
_POINT_DTYPE = np.dtype({"names": ["p", "c"], "formats": [("<f4", (3,)), ("u1", (4,))]})
assert _POINT_DTYPE.itemsize == POINT_STRIDE


@dataclass(frozen=True)
class Recording:
    """A show read back from a showc MCAP file.

    ``times`` (T,) float64 s (from the log times, exact to 1 ns); ``positions`` (T, N, 3)
    float32 m; ``colors`` (T, N, 4) uint8 RGBA; ``metadata`` the ``showc`` metadata record
    (strings, JSON-encoded values); ``attachments`` the show file and its assets by name
    relative to the show's folder. ``report`` is None until someone verifies it.
    """

    name: str
    limits: Limits
    plan: FlightPlan
    times: np.ndarray
    positions: np.ndarray
    colors: np.ndarray
    metadata: dict[str, str] = field(default_factory=dict)
    attachments: dict[str, bytes] = field(default_factory=dict)
    report: Any = None
    findings: tuple[Finding, ...] = ()  # problems found while planning (metadata)

    @property
    def n_drones(self) -> int:
        return int(self.positions.shape[1])

    @property
    def source_name(self) -> str | None:
        """Attachment name of the show file, if the file carries it."""
        name = self.metadata.get("source_file", "")
        return name or None

    @property
    def frame_rate(self) -> float | None:
        """Frames per second the file states (frame k is at k / rate), None if unstated."""
        try:
            rate = json.loads(self.metadata.get("frame_rate", "null"))
        except ValueError:
            return None
        return float(rate) if isinstance(rate, int | float) and not isinstance(rate, bool) else None


@dataclass(frozen=True)
class ReadLimits:
    """What reading one MCAP may cost, checked before the work starts (an MCAP may come
    from anyone, and a few kB of zstd or deflate can claim gigabytes).

    ``max_drones`` as in a show file (``parse.MAX_DRONES``); ``max_frames`` the longest
    show (``land`` <= 1e5 s) at the highest export rate (100 Hz); ``max_frame_bytes`` the
    frames' positions, T x N x 12 bytes, the simulator's own cap
    (``SimSettings.max_position_bytes``), so whatever showc writes it reads back.
    ``max_expansion``: everything decompressed (chunks, flight plan) at most this many
    times the file's size plus ``expansion_allowance`` bytes (simulated shows expand
    2-4x; synthetic frames held bit-identical about 100x). ``max_formations``: what a
    1 MiB show file can hold (>= 35 bytes each).
    ``keyframe_slack``: the flight plan may have at most frames + this many keyframes
    (the verifier works per keyframe: more keyframes than frames would cost more than
    the frames; the slack leaves room for a few formations closer together than a frame
    interval at a very low export rate). ``time_tolerance_ns``: how far a frame may lie
    from its time ``k / frame_rate``.
    """

    max_drones: int = 50_000
    max_frames: int = 10_000_001
    max_frame_bytes: int = 16 << 30
    max_expansion: float = 256.0
    expansion_allowance: int = 1 << 20
    max_formations: int = 30_000
    keyframe_slack: int = 64
    time_tolerance_ns: int = 1_000


_FRAME_OVERHEAD = 1024  # bytes per /drones message besides its points (record, protobuf)


# --------------------------------------------------------------------------- helpers


@contextlib.contextmanager
def _atomic_path(path: Path) -> Iterator[Path]:
    """Yield a fresh temporary path beside ``path``; rename it over ``path`` on success.

    On any exception (KeyboardInterrupt included) the temporary file is removed and an
    existing ``path`` is left untouched. The file gets the usual umask-derived mode.
    """
    path = Path(path)
    folder = path.parent
    if path.exists() and not path.is_file():  # os.replace would swap out /dev/null itself
        what = "a folder" if path.is_dir() else "not a regular file (a device or FIFO)"
        raise InputError(str(path), f"cannot write here: {what}; give a file path")
    try:
        for _ in range(100):
            tmp = folder / f".{path.name}.{secrets.token_hex(4)}.tmp"
            try:
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            except FileExistsError:
                continue
            os.close(fd)
            break
        else:  # pragma: no cover - 100 collisions of 32 random bits
            raise FileExistsError(f"cannot create a temporary file in {folder}")
    except OSError as exc:
        raise InputError(str(path), f"cannot write here: {exc.strerror or exc}") from None
    try:
        yield tmp
        try:
            os.replace(tmp, path)
        except OSError as exc:  # e.g. the target is a folder
            raise InputError(str(path), f"cannot write here: {exc.strerror or exc}") from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


class _Collect(logging.Handler):
    def __init__(self, out: list[str]) -> None:
        super().__init__(logging.WARNING)
        self.out = out

    def emit(self, record: logging.LogRecord) -> None:
        if len(self.out) < 10:
            self.out.append(record.getMessage())


@contextlib.contextmanager
def _writer_errors() -> Iterator[list[str]]:
    """Errors the foxglove SDK logs while writing (it logs a failed write per message, e.g.
    951 lines for a full disk, instead of raising): collected, not printed."""
    log = logging.getLogger("foxglove")
    errors: list[str] = []
    handler = _Collect(errors)
    propagate = log.propagate
    log.addHandler(handler)
    log.propagate = False
    try:
        yield errors
    finally:
        log.removeHandler(handler)
        log.propagate = propagate


def _npz_bytes(arrays: Mapping[str, np.ndarray]) -> bytes:
    """A deterministic NPZ (deflated, fixed member dates, no pickles) as bytes."""
    buf = io.BytesIO()
    _write_npz_stream(buf, arrays)
    return buf.getvalue()


def _write_npz_stream(stream: BinaryIO, arrays: Mapping[str, np.ndarray]) -> None:
    with zipfile.ZipFile(stream, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for key, value in arrays.items():
            info = zipfile.ZipInfo(f"{key}.npy", date_time=_NPZ_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            with zf.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asanyarray(value), allow_pickle=False)


def _check_frames(data: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Validate ``data.times/positions/colors``; return them as (T,) f8, (T,N,3) f4, (T,N,4) u1."""
    times = np.asarray(data.times, dtype=np.float64)
    positions = np.asarray(data.positions)
    colors = np.asarray(data.colors)
    if times.ndim != 1 or times.size == 0:
        raise ValueError(f"times must have shape (T,) with T >= 1, got {times.shape}")
    t = times.shape[0]
    if positions.ndim != 3 or positions.shape[0] != t or positions.shape[2] != 3:
        raise ValueError(f"positions must have shape ({t}, N, 3), got {positions.shape}")
    n = positions.shape[1]
    if colors.shape != (t, n, 4) or colors.dtype != np.uint8:
        raise ValueError(
            f"colors must be uint8 of shape ({t}, {n}, 4), got {colors.dtype} {colors.shape}"
        )
    if not np.all(np.isfinite(times)) or times[0] < 0:
        raise ValueError("times must be finite and start at or after 0")
    return times, positions.astype(np.float32, copy=False), colors


def _time_ns(times: np.ndarray) -> np.ndarray:
    """Show times (T,) s -> (T,) int64 ns, strictly increasing."""
    ns = np.rint(times * 1e9).astype(np.int64)
    if ns.size > 1 and not np.all(np.diff(ns) > 0):
        raise ValueError("frame times must be strictly increasing (at 1 ns resolution)")
    return ns


def _strict(value: Any) -> Any:
    """``value`` with non-finite floats as the strings "inf", "-inf", "nan" (strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {k: _strict(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_strict(v) for v in value]
    return value


def _json(value: Any) -> str:
    """Compact, key-sorted, strict JSON (any reader parses it; inf is written "inf")."""
    return json.dumps(_strict(value), sort_keys=True, separators=(",", ":"), allow_nan=False)


def _limit_value(value: Any) -> Any:
    if isinstance(value, Geofence):
        d = {f.name: getattr(value, f.name) for f in fields(Geofence)}
        if d["polygon"] is not None:
            d["polygon"] = [list(map(float, v)) for v in d["polygon"]]
        return d
    return value


def _number(key: str, value: Any, *, positive: bool = True, inf_ok: bool = False) -> float:
    """``value`` as a float limit; ValueError unless a real number in the show file's domain."""
    if isinstance(value, str) and value in ("inf", "-inf", "nan"):  # strict-JSON spelling
        value = float(value)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{key} should be a number, got {value!r}")
    value = float(value)
    if math.isnan(value) or (math.isinf(value) and not inf_ok):
        raise ValueError(f"{key} should be a finite number, got {value}")
    if positive and not value > 0:
        raise ValueError(f"{key} should be greater than 0, got {value:g}")
    return value


def _limits_from_metadata(meta: Mapping[str, str]) -> Limits:
    """The file's own limits (its contract), validated as strictly as a show file's.

    A missing limit takes its default; a NaN, infinite, zero, negative or non-numeric
    one raises ValueError, so a tampered file can never switch a check off.
    """
    kwargs: dict[str, Any] = {}
    for f in fields(Limits):
        key = f"limits.{f.name}"
        if key not in meta:
            continue
        value = json.loads(meta[key])
        if f.name == "geofence":
            if value is not None:
                value = _geofence_from_metadata(key, value)
        elif f.name == "max_flight_time" and value is None:
            pass
        else:
            value = _number(key, value)
        kwargs[f.name] = value
    return Limits(**kwargs)


def _geofence_from_metadata(key: str, value: Any) -> Geofence:
    if not isinstance(value, dict):
        raise ValueError(f"{key} should be an object, got {value!r}")
    poly = value.pop("polygon", None)
    known = {g.name for g in fields(Geofence)} - {"polygon"}
    gf: dict[str, Any] = {
        k: _number(f"{key}.{k}", v, positive=False, inf_ok=k != "floor")
        for k, v in value.items()
        if k in known
    }
    if poly is not None:
        if not isinstance(poly, list) or len(poly) < 3:
            raise ValueError(f"{key}.polygon should list at least 3 [x, y] vertices")
        pts = []
        for p in poly:
            if not isinstance(p, list) or len(p) != 2:
                raise ValueError(f"{key}.polygon vertices should be [x, y], got {p!r}")
            pts.append(tuple(_number(f"{key}.polygon", c, positive=False) for c in p))
        gf["polygon"] = tuple(pts)
    g = Geofence(**gf)
    if not (g.ceiling > g.floor and g.xmax > g.xmin and g.ymax > g.ymin):
        raise ValueError(f"{key} is empty (ceiling <= floor or max <= min)")
    return g


def _closest_approach(report: Any) -> dict[str, Any]:
    """The report's minimum separation: ``{distance m, time s, drones}``, read defensively.

    Uses only ``report.to_json()`` (its ``closest_approach`` object, else the
    ``min_separation`` check), or a ``min_separation`` attribute; unknown parts are None.
    """
    none: dict[str, Any] = {"distance": None, "time": None, "drones": None}
    if report is None:
        return none
    found: Any = getattr(report, "min_separation", None)
    if found is None:
        try:
            d = json.loads(report.to_json())
        except Exception:  # noqa: BLE001 - any report shape is acceptable here
            return none
        if not isinstance(d, dict):
            return none
        found = d.get("closest_approach") or d.get("min_separation")
        if found is None:
            checks = d.get("checks")
            items = checks.values() if isinstance(checks, dict) else checks or []
            for c in items:
                if isinstance(c, dict) and c.get("name", c.get("check")) == "min_separation":
                    found = {"distance": c.get("value"), "time": c.get("time")}
                    found["drones"] = c.get("drones")
                    break
    if not isinstance(found, dict):
        found = {"distance": found}
    out = dict(none)
    for key in ("distance", "time"):
        try:
            out[key] = float(found.get(key)) if found.get(key) is not None else None
        except (TypeError, ValueError):
            out[key] = None
    drones = found.get("drones")
    if isinstance(drones, list | tuple) and all(isinstance(i, int) for i in drones):
        out["drones"] = [int(i) for i in drones]
    return out


def _attachments(compiled: Any) -> tuple[str | None, list[tuple[str, bytes]]]:
    """(show-file attachment name or None, [(name, bytes)]) for the show file and its assets."""
    show = getattr(compiled, "show", None)
    if show is None:
        return None, []
    base = Path(show.path).resolve().parent if show.path else Path.cwd()
    files: dict[str, Path] = {}
    source_name = None
    if show.path is not None:
        source_name = Path(show.path).name
        files[source_name] = Path(show.path)
    for asset in show.assets:
        asset = Path(asset).resolve()
        try:
            name = asset.relative_to(base).as_posix()
        except ValueError:
            name = asset.name
        files[name] = asset
    out = []
    for name, file in sorted(files.items()):
        try:
            out.append((name, file.read_bytes()))
        except OSError as exc:
            raise InputError(str(file), f"cannot attach: {exc.strerror or exc}") from None
    return source_name, out


def _export_rate(compiled: Any, times: np.ndarray) -> float | None:
    """Frames per second: the show's export rate, a recording's own, else 1 / first interval."""
    rate = getattr(getattr(compiled, "show", None), "export_rate", None)
    if rate is None:
        rate = getattr(compiled, "frame_rate", None)
    if rate is None and times.shape[0] > 1:
        rate = 1.0 / float(times[1] - times[0])
    return None if rate is None else float(rate)


def _metadata(compiled: Any, times: np.ndarray, n: int, source: bytes | None) -> dict[str, str]:
    show = getattr(compiled, "show", None)
    limits: Limits = compiled.limits
    report = getattr(compiled, "report", None)
    meta: dict[str, str] = {
        "format": "showc-mcap",
        "format_version": str(FORMAT_VERSION),
        "showc_version": showc.__version__,
        "name": str(compiled.name),
        "drones": str(n),
        "frames": str(times.shape[0]),
        "duration": _json(float(times[-1])),
        "topic": TOPIC,
    }
    rate = _export_rate(compiled, times)
    meta["frame_rate"] = _json(float(rate) if rate is not None else None)
    for f in fields(Limits):
        meta[f"limits.{f.name}"] = _json(_limit_value(getattr(limits, f.name)))
    # Controller: the resolved gains of the simulation, else what the show asked for.
    requested = getattr(show, "controller", None)
    stats = getattr(getattr(compiled, "flight", None), "stats", None) or {}
    for key in ("k1", "k2", "b", "rho_min", "d", "delta"):
        value = stats.get(key, getattr(requested, key, None))
        meta[f"controller.{key}"] = _json(None if value is None else float(value))
    if requested is not None:
        meta["controller.requested"] = _json(
            {f.name: getattr(requested, f.name) for f in fields(requested)}
        )
    if show is not None:
        meta["formations"] = _json(
            [{"name": f.name, "at": float(f.at), "hold": float(f.hold)} for f in show.formations]
        )
        meta["home"] = _json(
            {"spacing": float(show.home.spacing), "origin": [float(c) for c in show.home.origin]}
        )
        meta["land"] = _json(float(show.land))
        meta["seed"] = _json(int(show.seed))
        meta["timestep"] = _json(float(show.timestep))
    meta["source_sha256"] = hashlib.sha256(source).hexdigest() if source is not None else ""
    meta["planning_findings"] = _json(
        [_finding_record(f) for f in getattr(compiled, "findings", ()) or ()]
    )
    ok = getattr(report, "ok", None)
    meta["verdict"] = "unknown" if ok is None else ("pass" if ok else "fail")
    closest = _closest_approach(report)
    meta["min_separation"] = _json(closest["distance"])
    meta["min_separation_time"] = _json(closest["time"])
    meta["min_separation_drones"] = _json(closest["drones"])
    return meta


def _finding_record(f: Finding) -> dict[str, Any]:
    rec: dict[str, Any] = {
        "check": str(f.check),
        "message": str(f.message),
        "time": None if f.time is None else float(f.time),
        "drones": [int(i) for i in f.drones],
        "value": None if f.value is None else float(f.value),
        "limit": None if f.limit is None else float(f.limit),
        "end": None if f.end is None else float(f.end),
        "where": str(f.where),
    }
    # Only when not the default, so files without such findings keep their bytes.
    if f.severity != "error":
        rec["severity"] = str(f.severity)
    if f.planning:
        rec["planning"] = True
    return rec


def _findings_from_metadata(meta: Mapping[str, str]) -> tuple[Finding, ...]:
    """The planning findings a compile recorded (shape spacing, controller, timing...)."""
    raw = json.loads(meta.get("planning_findings", "[]"))
    if not isinstance(raw, list):
        raise ValueError("planning_findings should be a list")
    out = []
    for r in raw:
        if not isinstance(r, dict) or not isinstance(r.get("check"), str):
            raise ValueError(f"bad planning finding {r!r}")
        num = {
            k: (None if r.get(k) is None else float(r[k]))
            for k in ("time", "value", "limit", "end")
        }
        severity = r.get("severity", "error")
        if severity not in ("error", "warning"):
            raise ValueError(f"bad planning finding severity {severity!r}")
        out.append(
            Finding(
                check=r["check"],
                message=str(r.get("message", "")),
                drones=tuple(int(i) for i in r.get("drones") or ()),
                where=str(r.get("where", "")),
                severity=severity,
                planning=r.get("planning") is True,
                **num,
            )
        )
    return tuple(out)


def _plan_arrays(plan: FlightPlan) -> dict[str, np.ndarray]:
    labels = [str(s) for s in plan.labels]
    return {
        "times": np.asarray(plan.times, dtype=np.float64),
        "positions": np.asarray(plan.positions, dtype=np.float64),
        "colors": np.asarray(plan.colors, dtype=np.uint8),
        "labels": np.array(labels, dtype=f"<U{max([1, *map(len, labels)])}"),
    }


# --------------------------------------------------------------------------- MCAP writer


def _point_fields() -> list[Any]:
    from foxglove.messages import PackedElementField
    from foxglove.messages import PackedElementFieldNumericType as T

    spec = [("x", 0, T.Float32), ("y", 4, T.Float32), ("z", 8, T.Float32)]
    spec += [("red", 12, T.Uint8), ("green", 13, T.Uint8), ("blue", 14, T.Uint8)]
    spec += [("alpha", 15, T.Uint8)]
    return [PackedElementField(name=n, offset=o, type=t) for n, o, t in spec]


def _timestamp(ns: int) -> Any:
    from foxglove.messages import Timestamp

    return Timestamp(sec=int(ns // 1_000_000_000), nsec=int(ns % 1_000_000_000))


def _scene_update(compiled: Any) -> Any | None:
    """The small `/showc/scene` message: home-grid pad and formation labels (None if no show)."""
    from foxglove import messages as m

    show = getattr(compiled, "show", None)
    if show is None:
        return None
    plan: FlightPlan = compiled.plan
    home = np.asarray(plan.positions[0], dtype=np.float64)  # (N, 3) home slots, m
    lo, hi = home.min(axis=0), home.max(axis=0)
    margin = float(show.home.spacing)
    mid = (lo + hi) / 2.0
    ground = m.CubePrimitive(  # one flat pad under the whole home grid
        pose=m.Pose(position=m.Vector3(x=float(mid[0]), y=float(mid[1]), z=float(lo[2]) - 0.05)),
        size=m.Vector3(x=float(hi[0] - lo[0]) + margin, y=float(hi[1] - lo[1]) + margin, z=0.05),
        color=m.Color(r=0.35, g=0.35, b=0.4, a=0.5),
    )
    texts = []
    for f in show.formations:
        cx, cy, cz = (float(c) for c in f.center)
        texts.append(
            m.TextPrimitive(
                pose=m.Pose(position=m.Vector3(x=cx, y=cy, z=cz)),
                billboard=True,
                font_size=14.0,
                scale_invariant=True,
                color=m.Color(r=1.0, g=1.0, b=1.0, a=0.8),
                text=f"{f.name} @ {f.at:g} s",
            )
        )
    ts = _timestamp(0)
    entities = [
        m.SceneEntity(timestamp=ts, frame_id=FRAME_ID, id="home", cubes=[ground]),
        m.SceneEntity(timestamp=ts, frame_id=FRAME_ID, id="formations", texts=texts),
    ]
    return m.SceneUpdate(entities=entities)


def _refuse_inputs(path: Path, compiled: Any) -> None:
    """InputError when ``path`` is the show file or one of its assets: writing the MCAP
    there would destroy the user's source (``showc compile show.yaml -o show.yaml``)."""
    show = getattr(compiled, "show", None)
    if show is None or not path.exists():
        return
    sources = [Path(show.path)] if getattr(show, "path", None) is not None else []
    sources += [Path(a) for a in getattr(show, "assets", ())]
    for src in sources:
        with contextlib.suppress(OSError):
            if os.path.samefile(path, src):
                raise InputError(
                    str(path), "refusing to overwrite an input of the show with its MCAP output"
                )


def write_mcap(
    path: str | os.PathLike[str],
    compiled: Any,
    *,
    scene: bool = True,
    compression_level: int = 0,
    progress: Callable[[float], None] | None = None,
) -> None:
    """Write ``compiled`` (a CompiledShow, or anything with its attributes) to MCAP, atomically.

    Uses ``compiled.name, .limits, .plan, .times (T,) s, .positions (T, N, 3) m,
    .colors (T, N, 4) uint8``, and when present ``.show`` (schedule, controller, the show
    file and its assets to attach), ``.flight.stats`` (resolved controller gains) and
    ``.report`` (``.ok`` and the minimum separation). ``scene`` adds the small
    ``/showc/scene`` topic; ``compression_level`` is zstd's (0 = its default);
    ``progress`` is called with the fraction of frames written (about every 1 %, then 1.0).

    Raises ``InputError`` when the target folder cannot be written; on any error or
    KeyboardInterrupt no partial file is left and an existing ``path`` is untouched.
    """
    import foxglove
    from foxglove.channels import PointCloudChannel, SceneUpdateChannel
    from foxglove.mcap import MCAPCompression, MCAPWriteOptions
    from foxglove.messages import PointCloud, Pose, Quaternion, Vector3

    path = Path(path)
    _refuse_inputs(path, compiled)
    times, positions, colors = _check_frames(compiled)
    ns = _time_ns(times)
    grid_ns = np.rint(times * 1e9).astype(np.int64)
    problem = _grid_problem(grid_ns, _export_rate(compiled, times), ReadLimits().time_tolerance_ns)
    if problem:  # never write a file that read_mcap refuses
        raise ValueError(problem)
    n = positions.shape[1]
    source_name, attachments = _attachments(compiled)
    source = dict(attachments).get(source_name) if source_name else None
    meta = _metadata(compiled, times, n, source)
    meta["source_file"] = source_name or ""
    meta["attachments"] = _json([name for name, _ in attachments])
    plan_npz = _npz_bytes(_plan_arrays(compiled.plan))
    scene_msg = _scene_update(compiled) if scene else None
    options = MCAPWriteOptions(
        compression=MCAPCompression.Zstd,
        chunk_size=CHUNK_SIZE,
        compression_level=compression_level,
        compression_threads=0,  # single-threaded zstd: the same bytes on every machine
    )
    point_fields = _point_fields()
    identity = Pose(position=Vector3(x=0.0, y=0.0, z=0.0), orientation=Quaternion(w=1.0))
    frame = np.zeros(n, dtype=_POINT_DTYPE)

    with _atomic_path(path) as tmp, _writer_errors() as errors:
        try:
            ctx = foxglove.Context()
            writer = foxglove.open_mcap(
                tmp, allow_overwrite=True, context=ctx, writer_options=options
            )
            try:
                drones = PointCloudChannel(TOPIC, context=ctx)
                if scene_msg is not None:
                    SceneUpdateChannel(SCENE_TOPIC, context=ctx).log(scene_msg, log_time=0)
                every = max(1, times.shape[0] // 100)
                for k in range(times.shape[0]):
                    if progress is not None and k % every == 0:
                        progress(k / times.shape[0])
                    frame["p"] = positions[k]
                    frame["c"] = colors[k]
                    t = int(ns[k])
                    msg = PointCloud(
                        timestamp=_timestamp(t),
                        frame_id=FRAME_ID,
                        pose=identity,
                        point_stride=POINT_STRIDE,
                        fields=point_fields,
                        data=frame.tobytes(),
                    )
                    drones.log(msg, log_time=t)
                writer.write_metadata(METADATA_NAME, meta)
                for name, data in attachments:
                    media = _MEDIA_TYPES.get(Path(name).suffix.lower(), "application/octet-stream")
                    writer.attach(log_time=0, create_time=0, name=name, media_type=media, data=data)
                writer.attach(
                    log_time=0,
                    create_time=0,
                    name=PLAN_ATTACHMENT,
                    media_type=FLIGHTPLAN_MEDIA_TYPE,
                    data=plan_npz,
                )
            except BaseException:
                with contextlib.suppress(RuntimeError, OSError):  # already failing
                    writer.close()
                raise
            writer.close()
            if errors:  # the SDK logs a failed message write instead of raising
                raise RuntimeError(f"FoxgloveError: {errors[0]}")
        except (RuntimeError, OSError) as exc:  # disk full, file system gone...
            if isinstance(exc, RuntimeError) and "FoxgloveError" not in str(exc):
                raise  # not the writer's: e.g. from a progress callback
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            for logged in errors:  # the SDK's log names the OS error (No space left...)
                found = re.search(r'message: "([^"]+)"', logged)
                if found:
                    reason = found.group(1)
                    break
            raise InputError(str(path), f"cannot write the MCAP: {reason}") from None
    if progress is not None:
        progress(1.0)


# --------------------------------------------------------------------------- MCAP reader


def read_mcap(path: str | os.PathLike[str], limits: ReadLimits = ReadLimits()) -> Recording:
    """Read a showc MCAP file back into a :class:`Recording`.

    Raises ``InputError(path, message)`` with a one-line reason for a missing, empty,
    truncated, corrupted or non-showc file, one that is not a regular file (a FIFO would
    block, a device never end), one whose frames are not at the frame rate its metadata
    states, and one that would cost more than ``limits`` allow.
    """
    p = Path(path)
    where = str(p)
    try:
        f = _open_regular(p, where)
        with f:
            return _read(f, where, limits)
    except InputError:
        raise
    except FileNotFoundError:
        raise InputError(where, "no such file") from None
    except IsADirectoryError:
        raise InputError(where, "is a directory, not an MCAP file") from None
    except OSError as exc:
        raise InputError(where, f"cannot read: {exc.strerror or exc}") from None
    except MemoryError:
        raise InputError(where, "too large to read into this machine's memory") from None
    except Exception as exc:  # noqa: BLE001 - damaged files make the readers raise anything
        reason = str(exc).splitlines()[0] if str(exc) else ""
        raise InputError(
            where,
            f"corrupted MCAP file ({type(exc).__name__}{': ' + reason if reason else ''})",
        ) from None


def _not_regular(mode: int) -> str | None:
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "is a directory, not an MCAP file"
    if stat.S_ISFIFO(mode):
        return "is a FIFO (named pipe), not an MCAP file: give a regular file"
    if stat.S_ISSOCK(mode):
        return "is a socket, not an MCAP file: give a regular file"
    return "is a device, not an MCAP file: give a regular file"


def _open_regular(p: Path, where: str) -> BinaryIO:
    """``p`` opened for reading, refused unless a regular file: checked before opening
    (opening a FIFO blocks) and again on the open file, opened without blocking."""
    problem = _not_regular(os.stat(p).st_mode)
    if problem:
        raise InputError(where, problem)
    fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    try:
        problem = _not_regular(os.fstat(fd).st_mode)
        if problem:
            raise InputError(where, problem)
        os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def _crc32(f: BinaryIO, start: int, stop: int) -> int:
    """CRC-32 of bytes [start, stop) of ``f``, read in 4 MiB blocks."""
    f.seek(start)
    crc, left = 0, stop - start
    while left > 0:
        block = f.read(min(left, 4 << 20))
        if not block:
            break
        crc = zlib.crc32(block, crc)
        left -= len(block)
    return crc


def _check_crcs(f: BinaryIO, size: int, where: str) -> int:
    """Check the footer, the summary CRC and the data section (its records and its CRC);
    return the number of chunk records in the data section.

    The mcap package parses the records (``Footer``, ``DataEnd``, ``StreamReader``) and
    checks the data-section CRC in its linear pass, but it never checks the footer's
    summary CRC (its seeking reader reads the summary unchecked), so that one is computed
    here. With the chunk CRCs the reader checks, every byte of the file is covered.
    """
    from mcap.data_stream import ReadDataStream
    from mcap.opcode import Opcode
    from mcap.reader import FOOTER_SIZE
    from mcap.records import Chunk, DataEnd, Footer
    from mcap.stream_reader import CRCValidationError, StreamReader

    footer_at = size - len(MCAP_MAGIC) - FOOTER_SIZE
    if footer_at < len(MCAP_MAGIC):
        raise InputError(where, "truncated MCAP file (too short for a footer)")
    f.seek(footer_at)
    stream = ReadDataStream(f)
    if stream.read1() != Opcode.FOOTER or stream.read8() != FOOTER_SIZE - 9:
        raise InputError(where, "corrupted MCAP file (bad footer record)")
    footer = Footer.read(stream)
    if footer.summary_start > footer_at:
        raise InputError(where, "corrupted MCAP file (bad footer record)")
    crc = footer.summary_crc
    if footer.summary_start and crc and _crc32(f, footer.summary_start, size - 12) != crc:
        raise InputError(where, "corrupted MCAP file (summary section CRC mismatch)")
    f.seek(0)
    chunks = 0
    records = StreamReader(f, emit_chunks=True, validate_crcs=True, record_size_limit=size)
    try:
        for record in records.records:
            if isinstance(record, DataEnd):
                return chunks
            chunks += isinstance(record, Chunk)
    except CRCValidationError:
        raise InputError(where, "corrupted MCAP file (data section CRC mismatch)") from None
    raise InputError(where, "corrupted MCAP file (no data section end record)")


def _count(meta: Mapping[str, str], key: str, where: str) -> int:
    text = meta.get(key, "")
    if not (isinstance(text, str) and 0 < len(text) <= 20 and text.isdigit()):
        raise InputError(where, f"metadata {key!r} should be a whole number, got {text[:40]!r}")
    return int(text)


def _frame_rate(meta: Mapping[str, str], frames: int, where: str) -> float | None:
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


def _grid_problem(times_ns: np.ndarray, rate: float | None, tol: int) -> str | None:
    """Why ``times_ns`` (T,) int64 ns is not the simulator's time grid, or None: frame k at
    k / rate (within ``tol`` ns), the last one optionally earlier (at ``land``). The
    acceleration check reads the frames, so it would depend on how they are spaced."""
    if times_ns.size < 2:
        return None
    if rate is None or not 0 < rate < math.inf:
        return f"{times_ns.size} frames need a frame rate, got {rate!r}"
    grid = np.rint(np.arange(times_ns.size, dtype=np.float64) / rate * 1e9)
    off = np.abs(times_ns[:-1] - grid[:-1]) > tol
    if not off.any() and times_ns[-1] <= grid[-1] + tol:
        return None
    k = int(np.argmax(off)) if off.any() else times_ns.size - 1
    return (
        f"frame {k} is at {times_ns[k] / 1e9:.9g} s, off the {rate:g} Hz grid "
        f"({grid[k] / 1e9:.9g} s): frames must be k / frame_rate (plus a final frame at "
        "land), or acceleration would depend on how they are spaced"
    )


def _check_chunks(
    f: BinaryIO, summary: Any, chunks: int, budget: tuple[int, str], where: str
) -> int:
    """Bytes all chunks decompress to, checked before any is: at most ``budget`` (bytes,
    what bounds them), each
    chunk's zstd frame no larger than its index states (zstd trusts the frame, not the
    index), compression zstd or none; every chunk in the file indexed. Returns the total."""
    import zstandard
    from mcap.data_stream import ReadDataStream
    from mcap.opcode import Opcode
    from mcap.records import Chunk

    indexes = summary.chunk_indexes
    if chunks != len(indexes):
        raise InputError(where, f"summary indexes {len(indexes)} chunks, the file holds {chunks}")
    total = 0
    for ci in indexes:
        if ci.compression not in ("zstd", ""):
            raise InputError(where, f"chunks compressed with {ci.compression!r}; showc reads zstd")
        total += ci.uncompressed_size
    if total > budget[0]:
        raise InputError(
            where,
            f"chunks decompress to {total} bytes, more than the {budget[0]} this file can "
            f"need ({budget[1]}): refusing a compression bomb",
        )
    for ci in indexes:
        f.seek(ci.chunk_start_offset)
        rec = ReadDataStream(f)
        if rec.read1() != Opcode.CHUNK:
            raise InputError(where, "corrupted MCAP file (a chunk index points at no chunk)")
        rec.read8()  # record length
        chunk = Chunk.read(rec)  # the compressed bytes: at most the file's size
        size = chunk.uncompressed_size
        if size != ci.uncompressed_size or chunk.compression != ci.compression:
            raise InputError(where, "corrupted MCAP file (a chunk disagrees with its index)")
        if chunk.compression == "zstd":
            content = zstandard.frame_content_size(chunk.data[:18])
            if content > size:  # -1 when unknown: zstd then stops at the stated size
                raise InputError(
                    where, f"a chunk decompresses to {content} bytes, its index states {size}"
                )
    return total


def _read_plan(data: bytes, n: int, frames: int, slack: int, budget: int, where: str) -> FlightPlan:
    """The flight-plan NPZ, decompressed within ``budget`` bytes and ``frames + slack``
    keyframes."""
    max_keyframes = frames + slack
    from showc.untrusted import NpzTooLarge, read_npz

    head = 1024  # .npy header
    k = max_keyframes
    limits = {
        "times": k * 8 + head,
        "positions": k * n * 24 + head,
        "colors": k * n * 4 + head,
        "labels": budget,
    }
    try:
        z = read_npz(data, limits, budget=budget)
    except NpzTooLarge as exc:
        if exc.key == "times" and exc.size > limits["times"]:  # (K,) float64
            raise InputError(
                where,
                f"flight plan has about {(exc.size - 128) // 8} keyframes; a file of "
                f"{max_keyframes - slack} frames has at most {max_keyframes} (frames + {slack})",
            ) from None
        raise InputError(where, f"flight plan attachment: {exc}") from None
    except ValueError as exc:
        raise InputError(where, f"flight plan attachment: {exc}") from None
    kinds = {"times": "fiu", "positions": "fiu", "colors": "u", "labels": "US"}
    for key, allowed in kinds.items():
        if z[key].dtype.kind not in allowed:
            raise InputError(where, f"flight plan attachment: {key!r} has type {z[key].dtype}")
    if z["times"].ndim != 1 or z["times"].size > max_keyframes:
        raise InputError(
            where,
            f"flight plan has {z['times'].size} keyframes; a file of "
            f"{max_keyframes - slack} frames has at most {max_keyframes} (frames + {slack})",
        )
    return FlightPlan(
        times=z["times"].astype(np.float64),
        positions=z["positions"].astype(np.float64),
        colors=z["colors"],
        labels=tuple(str(s) for s in z["labels"].reshape(-1)),
    )


def _n_formations(meta: Mapping[str, str], limits: ReadLimits, where: str) -> int:
    try:
        formations = json.loads(meta.get("formations", "[]"))
    except ValueError:
        formations = None
    if not isinstance(formations, list):
        raise InputError(where, "metadata 'formations' should be a list")
    if len(formations) > limits.max_formations:
        raise InputError(
            where, f"metadata lists {len(formations)} formations (at most {limits.max_formations})"
        )
    return len(formations)


def _read(f: BinaryIO, where: str, limits: ReadLimits) -> Recording:
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    head = f.read(len(MCAP_MAGIC))
    if not head:
        raise InputError(where, "empty file, not an MCAP file")
    if head != MCAP_MAGIC:
        raise InputError(where, "not an MCAP file (bad magic bytes)")
    size = f.seek(0, os.SEEK_END)
    f.seek(size - len(MCAP_MAGIC))
    if size < 2 * len(MCAP_MAGIC) or f.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
        raise InputError(where, "truncated MCAP file (no footer: the write did not finish)")
    n_chunks = _check_crcs(f, size, where)
    f.seek(0)

    reader = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
    summary = reader.get_summary()
    if summary is None:
        raise InputError(where, "MCAP file has no summary section")
    meta = next((m.metadata for m in reader.iter_metadata() if m.name == METADATA_NAME), None)
    if meta is None or meta.get("format") != "showc-mcap":
        raise InputError(where, f"not a showc MCAP file (no '{METADATA_NAME}' metadata record)")
    version = _count(meta, "format_version", where)
    if version > FORMAT_VERSION:
        raise InputError(
            where,
            f"written by a newer showc (format {version}; this showc reads up to {FORMAT_VERSION})",
        )
    n = _count(meta, "drones", where)
    frames = _count(meta, "frames", where)
    if n < 1 or frames < 1:
        raise InputError(where, f"metadata announces {n} drones and {frames} frames")
    if (
        n > limits.max_drones
        or frames > limits.max_frames
        or frames * n * 12 > limits.max_frame_bytes
    ):
        raise InputError(
            where,
            f"the metadata announces {frames} frames of {n} drones; showc reads at most "
            f"{limits.max_drones} drones, {limits.max_frames} frames and "
            f"{limits.max_frame_bytes >> 30} GiB of positions",
        )
    rate = _frame_rate(meta, frames, where)
    n_formations = _n_formations(meta, limits, where)
    stats = summary.statistics
    if stats is not None and stats.channel_message_counts:  # before allocating (T, N, 3)
        ids = [i for i, ch in summary.channels.items() if ch.topic == TOPIC]
        count = sum(stats.channel_message_counts.get(i, 0) for i in ids)
        if count != frames:
            raise InputError(where, f"{count} frames on {TOPIC}, the metadata announces {frames}")
    budget = int(limits.max_expansion * size) + limits.expansion_allowance
    scene = limits.expansion_allowance + 512 * n_formations + len(meta.get("formations", ""))
    needed = frames * (n * POINT_STRIDE + _FRAME_OVERHEAD) + scene
    bound = (
        (needed, f"its {frames} frames of {n} drones")
        if needed <= budget
        else (budget, f"{limits.max_expansion:g}x its size")
    )
    unpacked = _check_chunks(f, summary, n_chunks, bound, where)

    attachments: dict[str, bytes] = {}
    plan_npz = None
    for a in reader.iter_attachments():
        if a.media_type == FLIGHTPLAN_MEDIA_TYPE:
            plan_npz = a.data
        else:
            attachments[a.name] = bytes(a.data)
    if plan_npz is None:
        raise InputError(where, f"showc MCAP file lacks its flight plan ({PLAN_ATTACHMENT})")
    plan = _read_plan(plan_npz, n, frames, limits.keyframe_slack, max(0, budget - unpacked), where)

    times_ns = np.empty(frames, dtype=np.int64)
    positions = np.empty((frames, n, 3), dtype=np.float32)
    colors = np.empty((frames, n, 4), dtype=np.uint8)
    expected = [("x", 0), ("y", 4), ("z", 8), ("red", 12), ("green", 13), ("blue", 14)]
    expected.append(("alpha", 15))
    k = 0
    for _schema, _channel, message, msg in reader.iter_decoded_messages(
        topics=[TOPIC], log_time_order=True
    ):
        if k >= frames:
            raise InputError(where, f"more than the {frames} frames the metadata announces")
        layout = [(fl.name, fl.offset) for fl in msg.fields]
        if layout != expected or msg.point_stride != POINT_STRIDE:
            raise InputError(where, f"frame {k} has an unexpected point layout {layout}")
        if len(msg.data) != n * POINT_STRIDE:
            raise InputError(
                where, f"frame {k} has {len(msg.data) // POINT_STRIDE} points, not {n}"
            )
        pts = np.frombuffer(msg.data, dtype=_POINT_DTYPE)
        positions[k] = pts["p"]
        colors[k] = pts["c"]
        times_ns[k] = message.log_time
        k += 1
    if k != frames:
        raise InputError(where, f"{k} frames on {TOPIC}, the metadata announces {frames}")
    if times_ns[0] < 0 or np.any(np.diff(times_ns) <= 0):
        bad = int(np.argmax(np.diff(times_ns) <= 0)) + 1 if frames > 1 else 0
        raise InputError(
            where, f"frame {bad} at {times_ns[bad] / 1e9:g} s: frame times must strictly increase"
        )
    problem = _grid_problem(times_ns, rate, limits.time_tolerance_ns)
    if problem:
        raise InputError(where, problem)

    try:
        recorded = _limits_from_metadata(meta)
    except (ValueError, TypeError) as exc:
        raise InputError(where, f"invalid limits in the showc metadata: {exc}") from None
    try:
        planning = _findings_from_metadata(meta)
    except (ValueError, TypeError) as exc:
        raise InputError(where, f"invalid planning findings in the metadata: {exc}") from None
    from showc.verify import check_plan

    try:  # a plan that stops early would let `check` skip the schedule
        check_plan(plan, times_ns / 1e9)
        if plan.positions.shape[1] != n or plan.colors.shape != (*plan.positions.shape[:2], 4):
            raise InputError(None, f"flight plan is not for {n} drones")
    except InputError as exc:
        raise InputError(where, f"{exc.message} (flight plan attachment)") from None
    return Recording(
        name=meta.get("name", ""),
        limits=recorded,
        plan=plan,
        times=times_ns / 1e9,
        positions=positions,
        colors=colors,
        metadata=dict(meta),
        attachments=attachments,
        findings=planning,
    )


def extract_attachments(recording: Recording, directory: str | os.PathLike[str]) -> Path | None:
    """Write the show file and assets a recording carries into ``directory``.

    Each attachment goes to its relative name under ``directory`` (folders created), so
    the extracted show compiles again with nothing else. Returns the path of the show file,
    or None when the recording carries none. Only plain files named like a show and its
    assets are written, never over an existing file or through a symbolic link
    (:func:`showc.untrusted.extract_files`); any other name raises ``InputError`` before
    anything is written.
    """
    from showc.untrusted import extract_files

    source = recording.source_name
    extract_files(recording.attachments, directory, show_file=source, extra=(PLAN_ATTACHMENT,))
    return Path(directory) / source if source and source in recording.attachments else None


# --------------------------------------------------------------------------- CSV and NPZ


_PAD = 0  # filler byte of the fixed-width text matrix, removed before writing
_CSV_BATCH_BYTES = 64 << 20  # text built per batch of drones


def _decimal_chars(v: np.ndarray, decimals: int) -> np.ndarray:
    """Fixed-point text of integers ``v`` (any shape S) scaled by 10**-decimals.

    Returns uint8 (W, *S), character-major: ASCII digits with an optional '-' and '.', left-padded with
    ``_PAD`` bytes (no leading zeros, no negative zero). Vectorised: no per-value Python.
    """
    v = np.asarray(v)
    a = np.abs(v)
    top = int(a.max(initial=0))
    a = np.ascontiguousarray(a, dtype=np.int32 if top < 2**31 else np.int64)
    n_int = max(1, len(str(top // 10**decimals)))  # integer digits of the widest value
    n_dig = n_int + decimals
    dot = 1 if decimals else 0
    width = 1 + n_dig + dot  # sign slot, integer digits, '.', decimals
    chars = np.empty((width, *v.shape), dtype=np.uint8)
    chars[0] = _PAD
    if dot:
        chars[1 + n_int] = ord(".")
    n_lead = np.zeros(v.shape, dtype=np.int8)  # leading zeros of the integer part
    q = a
    for k in range(n_dig):  # least significant digit first
        j = n_dig - 1 - k  # this digit's place from the left, 0-based
        col = width - 1 - k if k < decimals else width - 1 - k - dot
        lead = q == 0 if j < n_int - 1 else None  # q == a // 10**k: nothing left here
        q, digit = np.divmod(q, 10)
        chars[col] = digit + 48
        if lead is not None:
            chars[col][lead] = _PAD
            n_lead += lead
    neg = v < 0
    if neg.any():
        idx = np.nonzero(neg)
        # The sign goes just left of the first significant digit (column n_lead).
        chars[(n_lead[idx].astype(np.intp), *idx)] = ord("-")
    return chars


def _csv_rows(shape: tuple[int, int], fields: list[np.ndarray]) -> np.ndarray:
    """CSV text as uint8 (B, T, W) from character-major fields, each (w, B or 1, T)."""
    width = sum(f.shape[0] + 1 for f in fields)
    rows = np.empty((width, *shape), dtype=np.uint8)  # character-major while filling
    at = 0
    for f in fields:
        w = f.shape[0]
        rows[at : at + w] = f
        rows[at + w] = ord(",")
        at += w + 1
    rows[-1] = ord("\n")
    return rows.transpose(1, 2, 0)


def write_csv(data: Any, directory: str | os.PathLike[str]) -> list[Path]:
    """Write one CSV per drone into ``directory`` (created if needed); return the paths.

    ``data`` has ``times (T,) s``, ``positions (T, N, 3) m`` and ``colors (T, N, 4)``
    (a CompiledShow or a Recording). Files are ``drone_0000.csv``... with the header
    ``t_ms,x,y,z,r,g,b``: time in integer ms, position in m rounded to the mm (three
    decimals), colour 0-255 (alpha is not written). The text is built with numpy for a
    batch of drones at once; all files go to a temporary folder inside ``directory``
    first and are moved in only once every one is written, so an error or Ctrl-C while
    writing leaves no partial CSV (existing files of the same names stay as they were).
    """
    times, positions, colors = _check_frames(data)
    directory = Path(directory)
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(str(directory), f"cannot create folder: {exc.strerror or exc}") from None
    t_ms = np.rint(times * 1000.0).astype(np.int64)
    t, n = positions.shape[:2]
    width = max(4, len(str(n - 1)))
    out = [directory / f"drone_{i:0{width}d}.csv" for i in range(n)]
    header = b"t_ms,x,y,z,r,g,b\n"
    t_chars = _decimal_chars(t_ms, 0)  # (w, T): the same time column in every file
    batch = max(1, _CSV_BATCH_BYTES // max(1, 80 * t))
    tmpdir = directory / f".showc-csv.{secrets.token_hex(4)}.tmp"
    try:
        tmpdir.mkdir()
        for b0 in range(0, n, batch):  # batches of drones; each batch is formatted at once
            b1 = min(n, b0 + batch)
            pos = positions[:, b0:b1, :].transpose(1, 2, 0)  # (B, 3, T)
            mm = np.rint(pos.astype(np.float64) * 1000.0).astype(np.int64)
            rgb = np.ascontiguousarray(colors[:, b0:b1, :3].transpose(1, 2, 0))  # (B, 3, T)
            fields = [t_chars[:, None, :]]
            fields += [_decimal_chars(mm[:, c], 3) for c in range(3)]
            fields += [_decimal_chars(rgb[:, c], 0) for c in range(3)]
            text = np.ascontiguousarray(_csv_rows((b1 - b0, t), fields)).reshape(b1 - b0, -1)
            for i in range(b0, b1):  # one file per drone: this loop only writes files
                row = text[i - b0]
                (tmpdir / out[i].name).write_bytes(header + row[row != _PAD].tobytes())
        for target in out:
            os.replace(tmpdir / target.name, target)
    finally:
        if tmpdir.exists():
            for leftover in tmpdir.iterdir():
                leftover.unlink()
            tmpdir.rmdir()
    return out


def write_npz(data: Any, path: str | os.PathLike[str]) -> None:
    """Write ``times (T,) s, positions (T, N, 3) float32 m, colors (T, N, 4) uint8`` to NPZ.

    When ``data`` has a ``plan`` its keyframes are added as ``plan_times``,
    ``plan_positions``, ``plan_colors``, ``plan_labels``; ``name`` is a 0-d string.
    The file is deterministic (fixed member dates) and written atomically.
    """
    times, positions, colors = _check_frames(data)
    arrays: dict[str, np.ndarray] = {
        "name": np.array(str(getattr(data, "name", ""))),
        "times": times,
        "positions": positions,
        "colors": colors,
    }
    plan = getattr(data, "plan", None)
    if plan is not None:
        arrays.update({f"plan_{k}": v for k, v in _plan_arrays(plan).items()})
    path = Path(path)
    with _atomic_path(path) as tmp, open(tmp, "wb") as f:
        _write_npz_stream(f, arrays)


__all__ = [
    "FORMAT_VERSION",
    "ReadLimits",
    "Recording",
    "extract_attachments",
    "read_mcap",
    "write_csv",
    "write_mcap",
    "write_npz",
]
