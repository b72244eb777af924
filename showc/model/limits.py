"""The safety envelope of a show: its records, the one validator and the one codec.

``Limits`` (with an optional ``Geofence``) is what every compiled show must satisfy. A
limit that is NaN, infinite, zero or negative would silently switch its check off (every
comparison with NaN is false), so :func:`validate_limits` refuses it, wherever the limits
come from: a show file, Python, or a (possibly tampered) MCAP's metadata.

:func:`limits_to_dict` / :func:`limits_from_dict` are the one serialisation: the JSON
report writes it with non-finite numbers as null, the MCAP metadata (one ``limits.<name>``
value each) with them spelled ``"inf"`` so that reading the file back restores them.
Units: m, s, m/s, m/s^2 (see the fields).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any, Literal

from showc.model.errors import InputError, Location


@dataclass(frozen=True)
class Geofence:
    """Allowed flight volume: an axis-aligned box, or a polygon prism.

    ``polygon`` is a sequence of (x, y) vertices in metres (None for a box given by
    ``xmin..ymax``); ``floor``/``ceiling`` bound z in metres.
    """

    floor: float = 0.0
    ceiling: float = math.inf
    xmin: float = -math.inf
    xmax: float = math.inf
    ymin: float = -math.inf
    ymax: float = math.inf
    polygon: tuple[tuple[float, float], ...] | None = None


@dataclass(frozen=True)
class Limits:
    """The safety envelope every compiled show must satisfy (``limits:`` in the show)."""

    min_separation: float = 1.5  # m, centre to centre, every pair, every moment
    max_speed_xy: float = 8.0  # m/s horizontal
    max_speed_up: float = 3.0  # m/s climb
    max_speed_down: float = 2.0  # m/s descent
    max_acceleration: float = 4.0  # m/s^2, norm of the 3D acceleration
    max_altitude: float = 120.0  # m above the home plane
    arrival_tolerance: float = 0.1  # m, distance to a formation target at `at` and during `hold`
    max_flight_time: float | None = None  # s from take-off to touch-down, per drone
    geofence: Geofence | None = None


LIMIT_NAMES: tuple[str, ...] = tuple(f.name for f in fields(Limits))
_BOUNDS = ("floor", "ceiling", "xmin", "xmax", "ymin", "ymax")  # Geofence's numbers
_SPELLED = {"inf": math.inf, "-inf": -math.inf, "nan": math.nan}  # strict-JSON spellings


def _is_number(v: object) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _problem(key: str, v: object, *, positive: bool = True, inf_ok: bool = False) -> str | None:
    """Why ``v`` is not a valid number for ``key``, or None."""
    if not _is_number(v):
        return f"{key} should be a number, got {v!r}"
    x = float(v)  # type: ignore[arg-type]
    if math.isnan(x) or (math.isinf(x) and not inf_ok):
        return f"{key} should be a finite number, got {x}"
    if positive and not x > 0:
        return f"{key} should be greater than 0, got {x:g}"
    return None


def validate_limits(limits: Limits, where: Location | str | None = None) -> Limits:
    """``limits`` unchanged, or ``InputError(where, ...)`` naming the first invalid limit.

    Every limit must be a finite number > 0 (``max_flight_time`` may be None). A geofence
    needs a finite ``floor``, bounds that are numbers (infinite for an open side, never
    NaN), a non-empty volume (``ceiling > floor``, ``xmax > xmin``, ``ymax > ymin``) and,
    when given, a polygon of at least 3 finite (x, y) vertices.
    """
    for name in LIMIT_NAMES:
        v = getattr(limits, name)
        if name == "geofence" or (name == "max_flight_time" and v is None):
            continue
        problem = _problem(f"limits.{name}", v)
        if problem:
            raise InputError(where, problem)
    g = limits.geofence
    if g is None:
        return limits
    if not isinstance(g, Geofence):
        raise InputError(where, f"limits.geofence should be a Geofence, got {g!r}")
    for b in _BOUNDS:
        problem = _problem(
            f"limits.geofence.{b}", getattr(g, b), positive=False, inf_ok=b != "floor"
        )
        if problem:
            raise InputError(where, problem)
    if g.polygon is not None:
        key = "limits.geofence.polygon"
        if len(g.polygon) < 3:
            raise InputError(where, f"{key} should list at least 3 [x, y] vertices")
        for p in g.polygon:
            if len(p) != 2:
                raise InputError(where, f"{key} vertices should be [x, y], got {p!r}")
            for c in p:
                problem = _problem(key, c, positive=False)
                if problem:
                    raise InputError(where, problem)
    if not (g.ceiling > g.floor and g.xmax > g.xmin and g.ymax > g.ymin):
        raise InputError(where, "limits.geofence is empty (ceiling <= floor or max <= min)")
    return limits


def _out(v: Any, nonfinite: str) -> Any:
    """A number for the dict: as given (non-finite spelled out) or float (non-finite None)."""
    if v is None:
        return None
    if nonfinite == "null":
        x = float(v)
        return x if math.isfinite(x) else None
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)  # "inf", "-inf", "nan"
    return v


def limits_to_dict(
    limits: Limits, *, nonfinite: Literal["null", "string"] = "null"
) -> dict[str, Any]:
    """``{name: value}`` for every limit, JSON-ready.

    Numbers in their units (m, m/s, m/s^2, s); ``max_flight_time`` None when unlimited;
    ``geofence`` None or ``{floor, ceiling, xmin, xmax, ymin, ymax, polygon}`` with
    ``polygon`` ``[[x, y], ...]`` (float m) or None. ``nonfinite="null"`` (the JSON
    report): every number a float, infinite or NaN ones None. ``nonfinite="string"`` (the
    MCAP metadata, read back by :func:`limits_from_dict`): numbers as given, infinite or NaN
    ones spelled ``"inf"``, ``"-inf"``, ``"nan"``.
    """
    out: dict[str, Any] = {}
    for name in LIMIT_NAMES:
        v = getattr(limits, name)
        if name != "geofence":
            out[name] = _out(v, nonfinite)
            continue
        if v is None:
            out[name] = None
            continue
        gd: dict[str, Any] = {b: _out(getattr(v, b), nonfinite) for b in _BOUNDS}
        poly = v.polygon
        if poly is not None and (poly or nonfinite == "string"):  # the report writes () as null
            gd["polygon"] = [[_out(float(c), nonfinite) for c in p] for p in poly]
        else:
            gd["polygon"] = None
        out[name] = gd
    return out


def _number(key: str, v: Any) -> Any:
    """``v`` as a float when it is a number or a strict-JSON spelling; else as it is (then
    :func:`validate_limits` names the problem)."""
    if isinstance(v, str) and v in _SPELLED:
        return _SPELLED[v]
    return float(v) if _is_number(v) else v


def limits_from_dict(d: Mapping[str, Any], where: Location | str | None = None) -> Limits:
    """The ``Limits`` that ``d`` (what :func:`limits_to_dict` wrote, JSON-decoded) states.

    A missing limit takes its default, an unknown key is ignored; numbers may be spelled
    ``"inf"``/``"-inf"``/``"nan"``. Validated as strictly as a show file's
    (:func:`validate_limits`): a NaN, infinite, zero, negative or non-numeric limit raises
    ``InputError(where, ...)``, so a tampered file can never switch a check off.
    """
    kwargs: dict[str, Any] = {}
    for name in LIMIT_NAMES:
        if name not in d:
            continue
        v = d[name]
        key = f"limits.{name}"
        if name == "geofence":
            v = None if v is None else _geofence_from_dict(key, v, where)
        elif not (name == "max_flight_time" and v is None):
            v = _number(key, v)
        kwargs[name] = v
    return validate_limits(Limits(**kwargs), where)


def _geofence_from_dict(key: str, value: Any, where: Location | str | None) -> Geofence:
    if not isinstance(value, Mapping):
        raise InputError(where, f"{key} should be an object, got {value!r}")
    gf: dict[str, Any] = {b: _number(f"{key}.{b}", value[b]) for b in _BOUNDS if b in value}
    poly = value.get("polygon")
    if poly is not None:
        if not isinstance(poly, list) or len(poly) < 3:
            raise InputError(where, f"{key}.polygon should list at least 3 [x, y] vertices")
        pts = []
        for p in poly:
            if not isinstance(p, list) or len(p) != 2:
                raise InputError(where, f"{key}.polygon vertices should be [x, y], got {p!r}")
            pts.append(tuple(_number(f"{key}.polygon", c) for c in p))
        gf["polygon"] = tuple(pts)
    return Geofence(**gf)


__all__ = [
    "LIMIT_NAMES",
    "Geofence",
    "Limits",
    "limits_from_dict",
    "limits_to_dict",
    "validate_limits",
]
