"""Parse a YAML show file into a validated :class:`showc.show.Show`.

The file is read with ruamel.yaml's round-trip loader, which keeps the line and
column of every key and value and rejects duplicate keys. The plain data is then
validated by pydantic models (unknown keys, types and ranges), and the few rules
that span several keys (time order, asset paths) are checked here. Every error is
an :class:`~showc.show.InputError` that reads ``FILE:LINE:COL: key.path: message``.
"""

from __future__ import annotations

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
    escaped,
)

MAX_SHOW_BYTES = 1 << 20  # a show file is text written by a person; 1 MiB is generous
MAX_DRONES = 50_000
MAX_SEED = 2**64 - 1
MAX_NUMBER_CHARS = 100  # a number written with more characters is a typo (or an attack)
MAX_FORMATIONS = 1_000
MAX_FORMATION_DRONES = 2_000_000  # formations x drones: shapes, assignments and keyframes
ASSET_KINDS = {"svg", "mesh"}  # shape kinds whose value is a file path
SHAPE_SIDE_KEYS = {"plane", "mode", "fill"}
SHAPE_KINDS = ("circle", "line", "grid", "sphere", "box", "text", "svg", "mesh")
# Primitives whose own parameters set their size: `size` beside them would silently override.
SIZED_KINDS = {
    "circle": ("radius",),
    "line": ("length",),
    "grid": ("width", "height"),
    "sphere": ("radius",),
    "box": ("width", "height", "depth"),
}
# Spelling variants too far apart to be suggested as typos.
_SYNONYMS = {"colour": "color", "centre": "center", "rotation": "rotate"}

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
    k1: Gain = 0.85
    k2: Gain = 2.56
    b: Pos = 10.0
    rho_min: Pos | None = None
    d: Pos | None = None
    delta: NonNeg = 1.0


class _Formation(_Model):
    name: Str = Field(min_length=1)
    at: Pos
    hold: NonNeg = 0.0
    shape: dict[str, Any]
    center: Vec3 = (0.0, 0.0, 50.0)
    size: Pos | None = None
    rotate: Vec3 = (0.0, 0.0, 0.0)
    color: Any = None  # checked by parse_color: one message for every wrong form


class _Show(_Model):
    show: Str = Field(min_length=1)
    drones: Int = Field(ge=1, le=MAX_DRONES)
    seed: Int = Field(0, ge=0, le=MAX_SEED)
    timestep: Annotated[float, Strict(), Field(gt=0, le=0.5, allow_inf_nan=False)] = 0.05
    export_rate: Annotated[float, Strict(), Field(gt=0, le=100, allow_inf_nan=False)] = 10.0
    home: _Home = _Home()
    limits: _Limits = _Limits()
    controller: _Controller = _Controller()
    formations: list[_Formation] = Field(min_length=1, max_length=MAX_FORMATIONS)
    land: Pos


# Where each model sits, for "'drones' belongs at the top level of the show".
_PLACES: dict[type[_Model], str] = {
    _Show: "at the top level of the show",
    _Home: "in home",
    _Limits: "in limits",
    _Geofence: "in limits.geofence",
    _Controller: "in controller",
    _Formation: "in each formation",
}


def _model_at(path: tuple[Any, ...]) -> type[_Model] | None:
    """The pydantic model that validates the mapping at data ``path`` (list indices skipped)."""
    model: type[_Model] = _Show
    for part in path:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(str(part))
        if field is None:
            return None
        inner = _inner_model(field.annotation)
        if inner is None:
            return None
        model = inner
    return model


def _inner_model(annotation: Any) -> type[_Model] | None:
    if isinstance(annotation, type) and issubclass(annotation, _Model):
        return annotation
    for arg in getattr(annotation, "__args__", ()):
        found = _inner_model(arg)
        if found is not None:
            return found
    return None


def unknown_key_message(key: str, valid: list[str], parent: str, model: Any = None) -> str:
    """``unknown key 'KEY' in PARENT`` + a close, different suggestion + the valid keys."""
    msg = f"unknown key {key!r} in {parent}"  # repr escapes control characters
    elsewhere = [place for m, place in _PLACES.items() if m is not model and key in m.model_fields]
    near = [_SYNONYMS[key]] if _SYNONYMS.get(key) in valid else _close(key, valid)
    if near and near[0] != key:
        msg += f" (did you mean {near[0]!r}?)"
    elif elsewhere:
        msg += f" ({key!r} belongs {elsewhere[0]})"
    return msg + "; valid keys here: " + ", ".join(valid)


def _close(word: str, candidates: list[str]) -> list[str]:
    """The candidate a typo of ``word`` most likely meant: within one edit (a wrong, missing,
    extra or swapped letter), two for words over six letters; [] when none is that close."""
    budget = 1 if len(word) <= 6 else 2
    best = sorted((_edits(word, c), c) for c in candidates if c != word)
    return [best[0][1]] if best and best[0][0] <= budget else []


def _edits(a: str, b: str) -> int:
    """Optimal-string-alignment distance (Levenshtein plus adjacent swaps); 3 if longer."""
    if abs(len(a) - len(b)) > 2 or len(a) > 64:
        return 3
    d = [[i + j if i * j == 0 else 0 for j in range(len(b) + 1)] for i in range(len(a) + 1)]
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            cost = int(a[i - 1] != b[j - 1])
            d[i][j] = min(d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost)
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                d[i][j] = min(d[i][j], d[i - 2][j - 2] + 1)
    return d[-1][-1]


def _shown_value(value: Any) -> str:
    """A value for an error message: bounded in length, never raw control characters."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 200:
        return f"a number of about {int(value.bit_length() * 0.30103)} digits"
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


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
                if pos is None or node[part] is None:  # an empty value: point at its key
                    pos = node.lc.key(part)
                if pos:
                    line, col = pos[0] + 1, pos[1] + 1
                node = node[part]
            elif isinstance(node, CommentedSeq) and isinstance(part, int) and part < len(node):
                pos = node.lc.item(part)
                if pos:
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
            out += ("." if out else "") + escaped(str(part))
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
        model = _model_at(data_path[:-1])
        valid = list(model.model_fields) if model is not None else []
        return InputError(where, unknown_key_message(str(data_path[-1]), valid, parent, model))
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
        msg += f", got {_shown_value(got)}"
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


_NUMBER_LIKE = re.compile(r"[-+]?\.?[0-9]")
_SURROGATE = re.compile("[\ud800-\udfff]")


def _scan_events(yaml: YAML, text: str, file: str) -> None:
    """Refuse, before anything is constructed, what a show never needs and what would cost
    or crash later: anchors and aliases (alias bombs, "billion laughs", recursive documents), numbers
    written with more than MAX_NUMBER_CHARS characters (Python refuses to convert integers
    over 4,300 digits, and big ints cost quadratic time downstream) and text that is not
    valid Unicode (lone surrogates from ``"\\ud800"`` escapes cannot be printed or used as
    file names)."""
    from ruamel.yaml.events import AliasEvent, ScalarEvent

    for event in yaml.parse(text):
        m = event.start_mark
        if isinstance(event, AliasEvent):
            raise InputError(
                Location(file, m.line + 1, m.column + 1),
                f"YAML aliases (*{escaped(str(event.anchor))}) are not allowed in a show file",
            )
        if getattr(event, "anchor", None) is not None:  # useless without aliases; ruamel
            raise InputError(  # would print a warning for a reused one
                Location(file, m.line + 1, m.column + 1),
                f"YAML anchors (&{escaped(str(event.anchor))}) are not allowed in a show file",
            )
        if not isinstance(event, ScalarEvent):
            continue
        value = event.value
        if (
            event.style is None
            and len(value) > MAX_NUMBER_CHARS
            and _NUMBER_LIKE.match(value)
            and not re.search(r"\s", value)
        ):
            raise InputError(
                Location(file, m.line + 1, m.column + 1),
                f"a number written with {len(value):,} characters (at most {MAX_NUMBER_CHARS}); "
                "quote it if it is text",
            )
        bad = _SURROGATE.search(value)
        if bad is not None:
            raise InputError(
                Location(file, m.line + 1, m.column + 1),
                f"text with a lone surrogate {escaped(bad.group())} is not valid Unicode "
                "(write a character beyond U+FFFF as \\U0001F600, not as a surrogate pair)",
            )


def _load_yaml(text: str, file: str) -> Any:
    yaml = YAML(typ="rt")
    yaml.allow_duplicate_keys = False
    try:
        _scan_events(yaml, text, file)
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
    except ValueError as e:  # a scalar the constructor cannot convert; the scan names most
        raise InputError(Location(file, 1, 1), f"invalid YAML value: {e}") from None


COLOR_FORMS = "'#rgb', '#rrggbb' or [r, g, b] with whole numbers 0-255"


def parse_color(value: Any) -> tuple[int, int, int]:
    """``"#rrggbb"``/``"#rgb"`` or ``[r, g, b]`` (whole numbers 0..255) -> (r, g, b).

    Raises ValueError with one message that lists the accepted forms."""
    rgb: tuple[int, int, int] | None = None
    if isinstance(value, str):
        m = re.fullmatch(r"#([0-9a-fA-F]{6}|[0-9a-fA-F]{3})", value.strip())
        if m:
            h = m.group(1)
            if len(h) == 3:
                h = "".join(c * 2 for c in h)
            rgb = (int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16))
    elif (
        isinstance(value, list | tuple)
        and len(value) == 3
        and all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c <= 255 for c in value)
    ):
        rgb = (int(value[0]), int(value[1]), int(value[2]))
    if rgb is None:
        raise ValueError(f"colour should be {COLOR_FORMS}, got {_shown_value(value)}")
    return rgb


def _shape_spec(
    raw: dict[str, Any], i: int, pos: _Positions, base_dir: Path
) -> tuple[ShapeSpec, Path | None]:
    path = ("formations", i, "shape")
    for k in raw:
        if not isinstance(k, str):
            raise InputError(pos.loc(path), f"shape keys must be names, got {k!r}")
    kinds = [k for k in raw if k not in SHAPE_SIDE_KEYS]
    strays = [k for k in kinds if k not in SHAPE_KINDS]
    if strays and len(kinds) > 1:  # a kind and a mistyped side key: name the stray key
        valid = [*sorted(SHAPE_SIDE_KEYS), "one shape kind (" + ", ".join(SHAPE_KINDS) + ")"]
        near = _close(strays[0], sorted(SHAPE_SIDE_KEYS))
        msg = f"unknown key {strays[0]!r} in {_keypath(path)}"
        msg += f" (did you mean {near[0]!r}?)" if near else ""
        raise InputError(
            pos.loc((*path, strays[0]), key=True), msg + "; valid keys here: " + ", ".join(valid)
        )
    if len(kinds) != 1:
        what = (
            "no shape kind"
            if not kinds
            else f"several shape kinds ({', '.join(escaped(k) for k in kinds)})"
        )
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
    quoted = repr(rel)  # repr escapes control characters and surrogates
    if _SURROGATE.search(rel):
        raise InputError(where, f"asset path {quoted} is not valid Unicode text")
    if any(not c.isprintable() for c in rel):
        raise InputError(where, f"asset path {quoted} contains control characters")
    p = Path(rel)
    if p.is_absolute():
        raise InputError(where, f"asset path {quoted} must be relative to the show file's folder")
    try:
        full = (base_dir / p).resolve()
        full.relative_to(base_dir.resolve())
    except ValueError:
        raise InputError(where, f"asset path {quoted} leaves the show file's folder") from None
    except (OSError, RuntimeError) as e:  # a symlink loop, a name too long
        raise InputError(where, f"asset path {quoted} cannot be resolved: {e}") from None
    try:
        exists, is_file = full.exists(), full.is_file()
    except OSError as e:
        raise InputError(where, f"asset {quoted} cannot be read: {e.strerror or e}") from None
    if not exists:
        raise InputError(where, f"asset {quoted} not found (looked for {escaped(str(full))})")
    if not is_file:
        raise InputError(where, f"asset {quoted} is not a file")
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

    if len(m.formations) * m.drones > MAX_FORMATION_DRONES:
        raise InputError(
            pos.loc(("formations",)),
            f"{len(m.formations)} formations x {m.drones:,} drones is over the "
            f"{MAX_FORMATION_DRONES:,} drone-targets this compiler plans; use fewer formations "
            "or drones",
        )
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
        given = [k for k in SIZED_KINDS.get(spec.kind, ()) if k in spec.params]
        if f.size is not None and given:
            dims = spec.loc(given[0])
            raise InputError(
                pos.loc((*fpath, "size")),
                f"size and {spec.kind} {given[0]} (line {dims.line if dims else '?'}) both set "
                f"the {spec.kind}'s size; give only one: remove 'size' (it is for text, svg "
                "and mesh shapes) or the dimension",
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
    _check_cost(m, pos)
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


def _check_cost(m: _Show, pos: _Positions) -> None:
    """Refuse a show whose simulation would cost more than the compiler allows (steps x
    drones, frames x drones) now, before any shape is sampled or drone assigned."""
    from showc.simulate import SimSettings, _check_size

    frames = math.floor(m.land * m.export_rate) + 2
    try:
        _check_size(m.land, frames, m.drones, m.timestep, SimSettings())
    except InputError as e:
        raise InputError(pos.loc(("land",)), e.message) from None


def load_show(path: str | Path) -> Show:
    """Read and validate a show file. Raises :class:`InputError` (``FILE:LINE:COL: ...``)."""
    p = Path(path)
    file = str(path)
    text = _read_text(p, file)
    show = parse_show(text, file=file, base_dir=p.resolve().parent)
    return replace(show, path=p.resolve())
