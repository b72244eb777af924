"""Parse a YAML show file into a validated :class:`showc.show.Show`.

The file is read with ruamel.yaml's round-trip loader, which keeps the line and
column of every key and value and rejects duplicate keys. The plain data is then
validated by pydantic models (unknown keys, types and ranges), and the few rules
that span several keys (time order, asset paths) are checked here. Every error is
an :class:`~showc.show.InputError` that reads ``FILE:LINE:COL: key.path: message``.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, Strict, ValidationError
from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.error import MarkedYAMLError, YAMLError

from showc.show import (
    MAX_EXTENT,
    ControllerParams,
    Formation,
    Geofence,
    HomeGrid,
    InputError,
    Limits,
    Location,
    ShapeSpec,
    Show,
)

MAX_SHOW_BYTES = 1 << 20  # a show file is text written by a person; 1 MiB is generous
MAX_DRONES = 50_000
ASSET_KINDS = {"svg", "mesh"}  # shape kinds whose value is a file path
SHAPE_SIDE_KEYS = {"plane", "mode", "fill"}

# Scalars are strict (no "3" -> 3, no true -> 1.0); containers are lax so YAML lists fill tuples.
# Lengths, times and coordinates are bounded by MAX_EXTENT (100 km / 1e5 s): anything larger
# is a typo, and would overflow squared distances downstream.
Pos = Annotated[float, Strict(), Field(gt=0, le=MAX_EXTENT, allow_inf_nan=False)]
NonNeg = Annotated[float, Strict(), Field(ge=0, le=MAX_EXTENT, allow_inf_nan=False)]
Real = Annotated[float, Strict(), Field(ge=-MAX_EXTENT, le=MAX_EXTENT, allow_inf_nan=False)]
Int = Annotated[int, Strict()]
Str = Annotated[str, Strict()]
Vec3 = tuple[Real, Real, Real]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class _Home(_Model):
    spacing: Pos = 3.0
    origin: Vec3 = (0.0, 0.0, 0.0)


class _Geofence(_Model):
    floor: Real = 0.0
    ceiling: Real | None = None
    x: tuple[Real, Real] | None = None
    y: tuple[Real, Real] | None = None
    polygon: list[tuple[Real, Real]] | None = Field(None, min_length=3)


class _Limits(_Model):
    min_separation: Pos = 1.5
    max_speed_xy: Pos = 8.0
    max_speed_up: Pos = 3.0
    max_speed_down: Pos = 2.0
    max_acceleration: Pos = 4.0
    max_altitude: Pos = 120.0
    arrival_tolerance: Pos = 0.1
    max_flight_time: Pos | None = None
    geofence: _Geofence | None = None


Gain = Pos | Literal["auto"]


class _Controller(_Model):
    k1: Gain = ControllerParams().k1
    k2: Gain = ControllerParams().k2
    b: Pos = 10.0
    rho_min: Pos | None = None
    d: Pos | None = None
    delta: NonNeg = 1.0


Color = Str | tuple[Int, Int, Int]


class _Formation(_Model):
    name: Str = Field(min_length=1)
    at: Pos
    hold: NonNeg = 0.0
    shape: dict[str, Any]
    center: Vec3 = (0.0, 0.0, 50.0)
    size: Pos | None = None
    rotate: Vec3 = (0.0, 0.0, 0.0)
    color: Color | None = None


class _Show(_Model):
    show: Str = Field(min_length=1)
    drones: Int = Field(ge=1, le=MAX_DRONES)
    seed: Int = Field(0, ge=0)
    timestep: Annotated[float, Strict(), Field(gt=0, le=0.5, allow_inf_nan=False)] = 0.05
    export_rate: Annotated[float, Strict(), Field(gt=0, le=100, allow_inf_nan=False)] = 10.0
    home: _Home = _Home()
    limits: _Limits = _Limits()
    controller: _Controller = _Controller()
    formations: list[_Formation] = Field(min_length=1)
    land: Pos


_KNOWN_KEYS = sorted(
    {
        name
        for model in (_Home, _Geofence, _Limits, _Controller, _Formation, _Show)
        for name in model.model_fields
    }
)

# --------------------------------------------------------------------------- positions


def _plain(node: Any) -> Any:
    """ruamel round-trip nodes -> plain dict/list/scalars (for validation)."""
    if isinstance(node, dict):
        return {str(k): _plain(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_plain(v) for v in node]
    if isinstance(node, bool):
        return bool(node)
    if isinstance(node, int):
        return int(node)
    if isinstance(node, float):
        return float(node)
    if isinstance(node, str):
        return str(node)
    return node


class _Positions:
    """Looks up the (line, col) of a key path in the loaded document."""

    def __init__(self, file: str, root: Any) -> None:
        self.file = file
        self.root = root

    def loc(self, path: tuple[Any, ...], *, key: bool = False) -> Location:
        """Location of the value at ``path`` (of its key when ``key``), or of the deepest
        existing parent when the path does not exist (a missing key)."""
        node = self.root
        line, col = 1, 1
        if hasattr(node, "lc"):
            line, col = node.lc.line + 1, node.lc.col + 1
        for i, part in enumerate(path):
            last = i == len(path) - 1
            if isinstance(node, CommentedMap) and part in node:
                pos = node.lc.key(part) if (key and last) else node.lc.value(part)
                line, col = pos[0] + 1, pos[1] + 1
                node = node[part]
            elif isinstance(node, CommentedSeq) and isinstance(part, int) and part < len(node):
                pos = node.lc.item(part)
                line, col = pos[0] + 1, pos[1] + 1
                node = node[part]
            else:
                break
        return Location(self.file, line, col, _keypath(path))


def _keypath(path: tuple[Any, ...]) -> str:
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


_TYPE_WORDS = {
    "float_type": "a number",
    "int_type": "a whole number",
    "string_type": "a string",
    "literal_error": "'auto'",
    "dict_type": "a mapping",
    "list_type": "a list",
    "tuple_type": "a list",
    "model_type": "a mapping",
}


def _validation_error(err: ValidationError, pos: _Positions) -> InputError:
    """The first pydantic error, positioned and worded for a show designer."""
    # A mistyped key explains the "missing" error it causes: report unknown keys first.
    errors = sorted(err.errors(), key=lambda e: e["type"] != "extra_forbidden")
    first = errors[0]
    data_path = tuple(p for p in first["loc"] if isinstance(p, int | str) and not _is_branch(p))
    # Union errors arrive once per branch at the same place: merge their wording.
    same = [
        e
        for e in errors
        if tuple(p for p in e["loc"] if isinstance(p, int | str) and not _is_branch(p)) == data_path
    ]
    kind = first["type"]
    if kind == "extra_forbidden":
        where = pos.loc(data_path, key=True)
        parent = _keypath(data_path[:-1]) or "the show"
        msg = f"unknown key '{data_path[-1]}' in {parent}"
        near = difflib.get_close_matches(str(data_path[-1]), _KNOWN_KEYS, n=1)
        return InputError(where, msg + (f" (did you mean '{near[0]}'?)" if near else ""))
    if kind == "missing" and data_path and isinstance(data_path[-1], int):
        where = pos.loc(data_path[:-1])
        return InputError(where, "too few items: give a list like [x, y, z]")
    if kind == "too_long":
        return InputError(pos.loc(data_path), "too many items: " + first["msg"].lower())
    if kind == "missing":
        where = pos.loc(data_path)
        return InputError(
            Location(where.file, where.line, where.col, _keypath(data_path)), "required key missing"
        )
    if len(same) > 1 and all(e["type"] in _TYPE_WORDS for e in same):
        words = " or ".join(dict.fromkeys(_TYPE_WORDS[e["type"]] for e in same))
        msg = f"should be {words}"
    else:
        msg = first["msg"]
        msg = msg[0].lower() + msg[1:] if msg else msg
        msg = msg.replace("input should", "should").replace("value should", "should")
    got = first.get("input")
    if not isinstance(got, dict | list):
        msg += f", got {got!r}"
    return InputError(pos.loc(data_path), msg)


def _is_branch(part: Any) -> bool:
    # pydantic names union branches in loc ("float", "literal['auto']", "function-after[...]").
    return isinstance(part, str) and (
        part in {"float", "int", "str", "tuple[int, int, int]"}
        or part.startswith(("literal[", "function-", "constrained-", "tuple[", "list["))
    )


# --------------------------------------------------------------------------- loading


def _read_text(path: Path, file: str) -> str:
    where = Location(file, 0, 0)
    if not path.exists():
        raise InputError(file, "no such file")
    if not path.is_file():
        raise InputError(file, "not a file")
    size = path.stat().st_size
    if size > MAX_SHOW_BYTES:
        raise InputError(where, f"file is {size} bytes; a show file must be under {MAX_SHOW_BYTES}")
    raw = path.read_bytes()
    if b"\0" in raw:
        raise InputError(where, "not a text file (contains NUL bytes)")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(where, f"not UTF-8 text (byte {e.start})") from None


def _reject_aliases(yaml: YAML, text: str, file: str) -> None:
    """A show needs no anchors or aliases; refusing them rules out alias bombs ("billion
    laughs") and recursive documents before anything is expanded."""
    from ruamel.yaml.events import AliasEvent

    for event in yaml.parse(text):
        if isinstance(event, AliasEvent):
            m = event.start_mark
            raise InputError(
                Location(file, m.line + 1, m.column + 1),
                f"YAML aliases (*{event.anchor}) are not allowed in a show file",
            )


def _load_yaml(text: str, file: str) -> Any:
    yaml = YAML(typ="rt")
    yaml.allow_duplicate_keys = False
    try:
        _reject_aliases(yaml, text, file)
        return yaml.load(text)
    except RecursionError:
        raise InputError(Location(file, 1, 1), "YAML nested too deeply") from None
    except MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (0, 0)
        problem = (e.problem or "invalid YAML").strip()
        if "duplicate key" in problem or "found duplicate key" in str(e):
            m = re.search(r'duplicate key "?([^"\s]+)"?', str(e))
            problem = f"duplicate key '{m.group(1)}'" if m else "duplicate key"
        raise InputError(Location(file, line, col), problem) from None
    except YAMLError as e:
        raise InputError(Location(file, 1, 1), f"invalid YAML: {e}") from None


def parse_color(value: Any) -> tuple[int, int, int]:
    """``"#rrggbb"``/``"#rgb"`` or ``[r, g, b]`` (0..255) -> (r, g, b); ValueError if neither."""
    if isinstance(value, str):
        m = re.fullmatch(r"#([0-9a-fA-F]{6}|[0-9a-fA-F]{3})", value.strip())
        if not m:
            raise ValueError(f"colour {value!r} is not '#rrggbb'")
        h = m.group(1)
        if len(h) == 3:
            h = "".join(c * 2 for c in h)
        return (int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16))
    r, g, b = value
    if not all(0 <= c <= 255 for c in (r, g, b)):
        raise ValueError(f"colour {list(value)} has a channel outside 0..255")
    return (int(r), int(g), int(b))


def _shape_spec(
    raw: dict[str, Any], i: int, pos: _Positions, base_dir: Path
) -> tuple[ShapeSpec, Path | None]:
    path = ("formations", i, "shape")
    for k in raw:
        if not isinstance(k, str):
            raise InputError(pos.loc(path), f"shape keys must be names, got {k!r}")
    kinds = [k for k in raw if k not in SHAPE_SIDE_KEYS]
    if len(kinds) != 1:
        what = "no shape kind" if not kinds else f"several shape kinds ({', '.join(kinds)})"
        raise InputError(
            pos.loc(path), f"{what}: give exactly one, e.g. {{circle: {{radius: 20}}}}"
        )
    kind = kinds[0]
    value = raw[kind]
    kpath = (*path, kind)
    for side in SHAPE_SIDE_KEYS & raw.keys():
        if not isinstance(raw[side], str):
            raise InputError(pos.loc((*path, side)), f"should be a string, got {raw[side]!r}")
    plane = raw.get("plane", "xz")
    if plane not in {"xy", "xz", "yz"}:
        raise InputError(pos.loc((*path, "plane")), f"plane must be xy, xz or yz, got {plane!r}")
    mode = raw.get("mode", "outline")
    if mode not in {"outline", "fill"}:
        raise InputError(pos.loc((*path, "mode")), f"mode must be outline or fill, got {mode!r}")
    fill = raw.get("fill", "surface")
    if fill not in {"surface", "volume"}:
        raise InputError(pos.loc((*path, "fill")), f"fill must be surface or volume, got {fill!r}")

    asset = None
    keys: dict[str, Location] = {}
    if kind in ASSET_KINDS:
        if not isinstance(value, str) or not value.strip():
            raise InputError(
                pos.loc(kpath), f"should be a file path relative to the show, got {value!r}"
            )
        asset = _resolve_asset(value, base_dir, pos.loc(kpath))
        params: dict[str, Any] = {"path": asset}
        keys["path"] = pos.loc(kpath)
    elif isinstance(value, dict):
        params = dict(value)
        keys = {k: pos.loc((*kpath, k)) for k in value}
    elif value is None:
        params = {}
    else:
        params = {"value": value}
        keys["value"] = pos.loc(kpath)
    # Which kinds take which mode/fill is the shapes registry's business; it reports misuse
    # at these locations.
    keys.update({side: pos.loc((*path, side)) for side in SHAPE_SIDE_KEYS & raw.keys()})
    spec = ShapeSpec(
        kind=kind,
        params=params,
        plane=plane,
        mode=mode,
        fill=fill,
        where=pos.loc(kpath, key=True),
        keys=keys,
    )
    return spec, asset


def _resolve_asset(rel: str, base_dir: Path, where: Location) -> Path:
    p = Path(rel)
    if p.is_absolute():
        raise InputError(where, f"asset path {rel!r} must be relative to the show file's folder")
    full = (base_dir / p).resolve()
    try:
        full.relative_to(base_dir.resolve())
    except ValueError:
        raise InputError(where, f"asset path {rel!r} leaves the show file's folder") from None
    if not full.exists():
        raise InputError(where, f"asset {rel!r} not found (looked for {full})")
    if not full.is_file():
        raise InputError(where, f"asset {rel!r} is not a file")
    return full


def parse_show(text: str, *, file: str = "<show>", base_dir: Path | None = None) -> Show:
    """Validate show-file text. ``file`` names it in errors; assets resolve against ``base_dir``."""
    base_dir = base_dir or Path.cwd()
    doc = _load_yaml(text, file)
    pos = _Positions(file, doc)
    if not isinstance(doc, CommentedMap):
        raise InputError(pos.loc(()), "a show file must be a mapping of keys (show, drones, ...)")
    data = _plain(doc)
    try:
        m = _Show.model_validate(data)
    except ValidationError as e:
        raise _validation_error(e, pos) from None

    formations: list[Formation] = []
    assets: list[Path] = []
    names: set[str] = set()
    prev_end = 0.0
    prev_name = "take-off (t = 0)"
    for i, f in enumerate(m.formations):
        fpath = ("formations", i)
        if f.name in names:
            raise InputError(pos.loc((*fpath, "name")), f"duplicate formation name {f.name!r}")
        names.add(f.name)
        if f.at <= prev_end:
            raise InputError(
                pos.loc((*fpath, "at")),
                f"at = {f.at:g} s must come after {prev_name} ends at {prev_end:g} s",
            )
        spec, asset = _shape_spec(doc["formations"][i]["shape"], i, pos, base_dir)
        if asset is not None:
            assets.append(asset)
            if f.size is None:
                raise InputError(
                    pos.loc(fpath), f"'size' is required for {spec.kind} shapes (m, largest extent)"
                )
        color = None
        if f.color is not None:
            try:
                color = parse_color(f.color)
            except ValueError as e:
                raise InputError(pos.loc((*fpath, "color")), str(e)) from None
        formations.append(
            Formation(
                name=f.name,
                at=f.at,
                hold=f.hold,
                shape=spec,
                center=f.center,
                size=f.size,
                rotate=f.rotate,
                color=color,
                where=pos.loc(fpath),
            )
        )
        prev_end = f.at + f.hold
        prev_name = f"formation {f.name!r}"
    if m.land <= prev_end:
        raise InputError(
            pos.loc(("land",)),
            f"land = {m.land:g} s must come after {prev_name} ends at {prev_end:g} s",
        )

    c = m.controller
    if (c.k1 == "auto") != (c.k2 == "auto"):
        raise InputError(pos.loc(("controller",)), "k1 and k2 must both be numbers or both 'auto'")
    rho_min = c.rho_min
    if c.d is not None and c.d <= (rho_min if rho_min is not None else m.limits.min_separation):
        raise InputError(
            pos.loc(("controller", "d")),
            f"d = {c.d:g} m must exceed rho_min ({rho_min or m.limits.min_separation:g} m)",
        )
    controller = ControllerParams(
        k1=None if c.k1 == "auto" else c.k1,
        k2=None if c.k2 == "auto" else c.k2,
        b=c.b,
        rho_min=rho_min,
        d=c.d,
        delta=c.delta,
    )
    lim = m.limits
    geofence = None
    if lim.geofence is not None:
        g = lim.geofence
        ceiling = math.inf if g.ceiling is None else g.ceiling
        if ceiling <= g.floor:
            raise InputError(
                pos.loc(("limits", "geofence", "ceiling")), "ceiling must exceed floor"
            )
        for axis, rng in (("x", g.x), ("y", g.y)):
            if rng is not None and rng[1] <= rng[0]:
                raise InputError(
                    pos.loc(("limits", "geofence", axis)), "give [min, max] with min < max"
                )
        geofence = Geofence(
            floor=g.floor,
            ceiling=ceiling,
            xmin=g.x[0] if g.x else -math.inf,
            xmax=g.x[1] if g.x else math.inf,
            ymin=g.y[0] if g.y else -math.inf,
            ymax=g.y[1] if g.y else math.inf,
            polygon=tuple(tuple(p) for p in g.polygon) if g.polygon else None,
        )
    limits = Limits(**{**lim.model_dump(exclude={"geofence"}), "geofence": geofence})
    return Show(
        name=m.show,
        drones=m.drones,
        formations=tuple(formations),
        land=m.land,
        seed=m.seed,
        timestep=m.timestep,
        export_rate=m.export_rate,
        home=HomeGrid(spacing=m.home.spacing, origin=m.home.origin),
        limits=limits,
        controller=controller,
        assets=tuple(dict.fromkeys(assets)),
    )


def load_show(path: str | Path) -> Show:
    """Read and validate a show file. Raises :class:`InputError` (``FILE:LINE:COL: ...``)."""
    p = Path(path)
    file = str(path)
    text = _read_text(p, file)
    show = parse_show(text, file=file, base_dir=p.resolve().parent)
    return replace(show, path=p.resolve())
