"""A formation's ``lights:``: a list of effects, each ``- KIND: {settings}``, checked.

Every effect may set ``start`` and ``end`` (times, inside the formation's hold; default
the whole hold) or ``duration`` (from ``start``). Colours are ``'#rgb'``, ``'#rrggbb'``,
``[r, g, b]``, ``black`` or ``white``. An image is an asset like an SVG: relative, inside
the show's folder, PNG or JPEG, its pixel count checked from the header before it is
decoded. Every bad value is an InputError at its place.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from showc.model import InputError, Location, Show
from showc.model.show import LightEffect
from showc.parse.colors import COLOR_FORMS, parse_color
from showc.parse.errors import shown_value, unknown_key_message
from showc.parse.music import Timing, resolve
from showc.parse.shape import resolve_asset
from showc.parse.times import is_plain
from showc.parse.yaml import Positions, keypath

MAX_EFFECTS = 64  # per formation
MAX_STOPS = 64
MAX_IMAGE_PIXELS = 4_000_000  # 2000 x 2000; more than any formation has drones
MAX_IMAGE_BYTES = 32 << 20
WINDOW = ("start", "end", "duration")
KEYS: dict[str, tuple[str, ...]] = {
    "solid": ("color",),
    "fade": ("to", "from"),
    "gradient": ("stops", "axis", "center", "radial", "radius", "speed"),
    "image": ("file",),
    "sparkle": ("color", "density", "rate", "seed"),
    "twinkle": ("color", "density", "rate", "seed"),
    "pulse": ("hz", "beats", "duty", "color", "low"),
    "strobe": ("hz", "beats", "duty", "color"),
}
EFFECT_KINDS = tuple(KEYS)
NAMED = {"black": (0, 0, 0), "white": (255, 255, 255)}


def parse_lights(
    raw: Any,
    window: tuple[float, float, str],
    fpath: tuple,
    pos: Positions,
    base_dir: Path,
    timing: Timing,
) -> tuple[tuple[LightEffect, ...], list[Path]]:
    """A ``lights`` list at ``fpath`` -> its effects and the image files. ``window`` is
    (from, to, what): the times the effects must lie in (a hold, a transition)."""
    if not isinstance(raw, list) or len(raw) > MAX_EFFECTS:
        raise InputError(
            pos.loc(fpath), f"lights should be a list of at most {MAX_EFFECTS} effects"
        )
    effects, assets = [], []
    for j, item in enumerate(raw):
        path = (*fpath, j)
        if not isinstance(item, dict) or len(item) != 1:
            raise InputError(
                pos.loc(path),
                "an effect is one KIND: {settings} with KIND one of " + ", ".join(EFFECT_KINDS),
            )
        ((kind, settings),) = item.items()
        if kind not in KEYS:
            raise InputError(
                pos.loc((*path, kind), key=True),
                unknown_key_message(kind, list(EFFECT_KINDS), keypath(fpath)),
            )
        path = (*path, kind)
        here = _Here(pos, path)
        if kind == "solid" and not isinstance(settings, dict):  # - solid: "#ff0000"
            settings, here = {"color": settings}, _Fixed(pos.loc(path))
        if not isinstance(settings, dict):
            raise InputError(pos.loc(path), f"{kind} settings should be a mapping")
        settings = dict(settings)
        for k in settings:
            if k not in KEYS[kind] + WINDOW:
                raise InputError(
                    pos.loc((*path, k), key=True),
                    unknown_key_message(k, list(KEYS[kind] + WINDOW), keypath(path)),
                )
        start, end = _window(settings, window, path, pos, timing, kind)
        params = _params(kind, settings, here, base_dir, start, end)
        if kind == "image":
            assets.append(params["file"])
        effects.append(LightEffect(kind, start, end, params, pos.loc(path)))
    return tuple(effects), assets


class _Here:
    """Locations of the settings of one effect."""

    def __init__(self, pos: Positions, path: tuple) -> None:
        self.pos, self.path = pos, path

    def __call__(self, key: str | None = None) -> Location:
        return self.pos.loc(self.path if key is None else (*self.path, key))


class _Fixed(_Here):
    """One location for every setting (an effect written as a bare value)."""

    def __init__(self, where: Location) -> None:
        self.where = where

    def __call__(self, key: str | None = None) -> Location:
        return self.where


def _window(s: dict, window: tuple, path: tuple, pos: Positions, timing: Timing, kind: str):
    """(start, end) s of the effect, inside ``window`` (from, to, what)."""
    lo, hi, what = window
    start = resolve(s, "start", (*path, "start"), pos, timing) if "start" in s else lo
    end = resolve(s, "end", (*path, "end"), pos, timing) if "end" in s else None
    for key, v in (("start", start), ("end", end)):
        if v is not None and (not is_plain(v) or not math.isfinite(v)):
            raise InputError(pos.loc((*path, key)), f"should be a time, got {shown_value(v)}")
    if "duration" in s:
        d = resolve(s, "duration", (*path, "duration"), pos, timing, start=float(start))
        if not is_plain(d) or not 0 <= d <= 1e5:
            raise InputError(pos.loc((*path, "duration")), f"should be >= 0 s, got {d!r}")
        s["duration"] = float(d)
        if end is None and kind != "fade":
            end = start + d
    end = hi if end is None else end
    if not lo - 1e-9 <= start <= end <= hi + 1e-9:
        raise InputError(
            pos.loc(path),
            f"the effect runs {start:g} s to {end:g} s; it must lie in {what}, "
            f"{lo:g} s to {hi:g} s (start <= end)",
        )
    return float(start), float(end)


def _color(v: Any, where: Location) -> tuple[int, int, int]:
    if isinstance(v, str) and v in NAMED:
        return NAMED[v]
    try:
        return parse_color(v)
    except ValueError:
        raise InputError(
            where, f"colour should be {COLOR_FORMS}, black or white, got {shown_value(v)}"
        ) from None


def _num(s: dict, key: str, here: _Here, lo: float, hi: float, default: Any) -> Any:
    v = s.get(key, default)
    if v is None:
        return None
    if not is_plain(v) or not math.isfinite(v) or not lo <= v <= hi:
        raise InputError(here(key), f"should be a number from {lo:g} to {hi:g}, got {v!r}")
    return float(v)


def _params(kind, s, here, base_dir, start, end) -> dict[str, Any]:
    p: dict[str, Any] = {}
    if kind in ("solid", "sparkle", "twinkle", "pulse", "strobe"):
        default = None if kind in ("pulse", "strobe") else (255, 255, 255)
        if kind == "solid" and "color" not in s:
            raise InputError(here(), "solid needs color")
        c = s.get("color", default)
        p["color"] = None if c is None else _color(c, here("color"))
    if kind == "fade":
        if "to" not in s and "from" not in s:
            raise InputError(here(), "fade needs to (a colour or black), from, or both")
        for k in ("to", "from"):
            p[k] = _color(s[k], here(k)) if k in s else None
        p["duration"] = s.get("duration", end - start)
    elif kind == "gradient":
        p.update(_gradient(s, here))
    elif kind == "image":
        p.update(_image(s, here, base_dir))
    elif kind in ("sparkle", "twinkle"):
        p["density"] = _num(s, "density", here, 0.0, 1.0, 0.1)
        p["rate"] = _num(s, "rate", here, 0.01, 100.0, 10.0)
        seed = s.get("seed", 0)
        if not (isinstance(seed, int) and not isinstance(seed, bool) and 0 <= seed < 2**63):
            raise InputError(here("seed"), f"seed should be a whole number >= 0, got {seed!r}")
        p["seed"] = seed
    elif kind in ("pulse", "strobe"):
        if ("hz" in s) == ("beats" in s):
            raise InputError(here(), f"{kind} needs hz (flashes a second) or beats (every n beats)")
        p["hz"] = _num(s, "hz", here, 0.01, 100.0, None)
        b = s.get("beats")
        if b is not None:
            if not (isinstance(b, int) and not isinstance(b, bool) and 1 <= b <= 64):
                raise InputError(here("beats"), f"beats should be a whole number 1-64, got {b!r}")
            p["beats"] = b
        p["duty"] = _num(s, "duty", here, 1e-3, 1.0, 0.5 if kind == "pulse" else 0.25)
        if kind == "pulse":
            p["low"] = _num(s, "low", here, 0.0, 1.0, 0.2)
    return p


def _gradient(s: dict, here: _Here) -> dict[str, Any]:
    stops = s.get("stops")
    if not isinstance(stops, list) or not 2 <= len(stops) <= MAX_STOPS:
        raise InputError(here("stops"), f"gradient needs stops: a list of 2 to {MAX_STOPS} colours")
    out = []
    for k, st in enumerate(stops):
        if isinstance(st, list) and len(st) == 2 and is_plain(st[0]):
            at, col = float(st[0]), st[1]
        else:
            at, col = k / (len(stops) - 1), st
        out.append((at, _color(col, here("stops"))))
    ats = [a for a, _ in out]
    if any(not 0 <= a <= 1 for a in ats) or ats != sorted(ats):
        raise InputError(here("stops"), "stop positions should run from 0 to 1 in order")
    axis = s.get("axis", "x")
    if not (axis in ("x", "y", "z") or _vec(axis, nonzero=True)):
        raise InputError(here("axis"), f"axis should be x, y, z or [x, y, z], got {axis!r}")
    center = s.get("center")
    if center is not None and not _vec(center):
        raise InputError(here("center"), f"center should be [x, y, z] m, got {center!r}")
    radial = s.get("radial", False)
    if not isinstance(radial, bool):
        raise InputError(here("radial"), f"radial should be true or false, got {radial!r}")
    return {
        "stops": tuple(out),
        "axis": axis if isinstance(axis, str) else tuple(float(a) for a in axis),
        "center": None if center is None else tuple(float(c) for c in center),
        "radial": radial,
        "radius": _num(s, "radius", here, 1e-3, 1e5, None),
        "speed": _num(s, "speed", here, -100.0, 100.0, 0.0),
    }


def _vec(v: Any, nonzero: bool = False) -> bool:
    ok = isinstance(v, list) and len(v) == 3 and all(is_plain(x) and abs(x) <= 1e5 for x in v)
    return ok and (not nonzero or any(x != 0 for x in v))


def _image(s: dict, here: _Here, base_dir: Path) -> dict[str, Any]:
    from PIL import Image, UnidentifiedImageError

    if not isinstance(s.get("file"), str):
        raise InputError(here(), "image needs file: a PNG or JPEG in the show's folder")
    where = here("file")
    path = resolve_asset(s["file"], base_dir, where)
    if path.stat().st_size > MAX_IMAGE_BYTES:
        raise InputError(where, f"image file over {MAX_IMAGE_BYTES:,} bytes")
    try:
        with Image.open(path) as im:  # reads the header only
            if im.format not in ("PNG", "JPEG"):
                raise InputError(where, f"image should be PNG or JPEG, got {im.format}")
            w, h = im.size
            if w * h > MAX_IMAGE_PIXELS or w < 1 or h < 1:
                raise InputError(
                    where, f"image is {w} x {h} pixels; at most {MAX_IMAGE_PIXELS:,} are read"
                )
            pixels = np.asarray(im.convert("RGB"), dtype=np.uint8)
    except InputError:
        raise
    except (
        UnidentifiedImageError,
        OSError,
        ValueError,
        SyntaxError,
        Image.DecompressionBombError,
    ) as e:
        raise InputError(where, f"image cannot be read: {e}") from None
    return {"file": path, "pixels": pixels}


def with_lights(show: Show, data: dict, pos: Positions, base_dir: Path, timing: Timing) -> Show:
    """``show`` with its formations' ``lights``/``lights_in``, its music, cues and resolved
    times (a show without them comes back equal to itself)."""
    formations, assets = [], list(show.assets)
    raw = data.get("formations", [])
    prev_end = 0.0
    for i, f in enumerate(show.formations):
        entry = raw[i] if i < len(raw) and isinstance(raw[i], dict) else {}
        if entry.get("lights") is not None:
            hold = (f.at, f.end, f"formation {f.name!r}'s hold")
            fpath = ("formations", i, "lights")
            effects, images = parse_lights(entry["lights"], hold, fpath, pos, base_dir, timing)
            assets.extend(images)
            f = replace(f, lights=effects)
        if entry.get("transition_lights") is not None:
            way = (prev_end, f.at, f"the transition into {f.name!r}")
            fpath = ("formations", i, "transition_lights")
            raw_way = entry["transition_lights"]
            effects, images = parse_lights(raw_way, way, fpath, pos, base_dir, timing)
            assets.extend(images)
            f = replace(f, transition_lights=effects)
        raw_parts = entry.get("parts") if isinstance(entry.get("parts"), list) else []
        if f.parts and any(isinstance(r, dict) and r.get("lights") for r in raw_parts):
            hold = (f.at, f.end, f"formation {f.name!r}'s hold")
            parts = []
            for j, part in enumerate(f.parts):
                r = raw_parts[j] if j < len(raw_parts) and isinstance(raw_parts[j], dict) else {}
                if r.get("lights") is not None:
                    ppath = ("formations", i, "parts", j, "lights")
                    effects, images = parse_lights(r["lights"], hold, ppath, pos, base_dir, timing)
                    assets.extend(images)
                    part = replace(part, lights=effects)
                parts.append(part)
            f = replace(f, parts=tuple(parts))
        prev_end = f.end
        if entry.get("lights_in", "blend") != "blend":
            f = replace(f, lights_in=entry["lights_in"])
        formations.append(f)
    return replace(
        show,
        formations=tuple(formations),
        assets=tuple(dict.fromkeys(assets)),
        music=timing.music,
        cues=timing.cues,
        times=tuple(timing.resolved),
    )
