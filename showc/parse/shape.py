"""A formation's ``shape:`` mapping -> :class:`~showc.model.ShapeSpec`, and asset paths.

The mapping holds exactly one shape kind (``circle: {radius: 20}``, ``svg: logo.svg``...)
beside the side keys ``plane``, ``mode`` and ``fill``; every parameter keeps its location
so that the shapes registry can report misuse at the right line. An asset path (svg,
mesh) must be printable text, relative, inside the show file's folder, and an existing
file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from showc.model import InputError, Location, ShapeSpec, escaped
from showc.parse.errors import close_match
from showc.parse.yaml import SURROGATE, Positions, keypath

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


def shape_spec(
    raw: dict[str, Any],
    i: int,
    pos: Positions,
    base_dir: Path,
    path: tuple[Any, ...] | None = None,
) -> tuple[ShapeSpec, Path | None]:
    """The ShapeSpec of formation ``i``'s ``shape:`` mapping ``raw`` (or the one at data
    ``path``, e.g. a part's) and the asset file it uses (None for a primitive or text)."""
    path = path or ("formations", i, "shape")
    for k in raw:
        if not isinstance(k, str):
            raise InputError(pos.loc(path), f"shape keys must be names, got {k!r}")
    kinds = [k for k in raw if k not in SHAPE_SIDE_KEYS]
    strays = [k for k in kinds if k not in SHAPE_KINDS]
    if strays and len(kinds) > 1:  # a kind and a mistyped side key: name the stray key
        valid = [*sorted(SHAPE_SIDE_KEYS), "one shape kind (" + ", ".join(SHAPE_KINDS) + ")"]
        near = close_match(strays[0], sorted(SHAPE_SIDE_KEYS))
        msg = f"unknown key {strays[0]!r} in {keypath(path)}"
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
        asset = resolve_asset(value, base_dir, pos.loc(kpath))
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


def resolve_asset(rel: str, base_dir: Path, where: Location) -> Path:
    """The absolute path of asset ``rel``: printable, relative, inside ``base_dir``, a file."""
    quoted = repr(rel)  # repr escapes control characters and surrogates
    if SURROGATE.search(rel):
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
