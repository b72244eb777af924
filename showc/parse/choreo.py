"""The choreography keys of a show file (issue 15): ``drones``, ``parts`` and ``transition``
on a formation, ``parking`` and ``landing`` at the top level, checked across keys.

Each error is an :class:`~showc.model.InputError` at the key that is wrong
(``FILE:LINE:COL: formations[1].parts[0].drones: ...``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from showc.model import (
    InputError,
    Location,
    Motion,
    Parking,
    Part,
    ShapeSpec,
    TransitionSpec,
)
from showc.model.limits import Limits
from showc.parse.colors import parse_color
from showc.parse.schema import _Formation, _Motion, _Parking, _Show, _Transition
from showc.parse.shape import SIZED_KINDS, shape_spec
from showc.parse.yaml import Positions, keypath


def formation_shape(
    f: _Formation, doc: Any, i: int, pos: Positions, base_dir: Path
) -> tuple[ShapeSpec, tuple[Part, ...], list[Path]]:
    """The formation's shape (its first part's for a composite), its parts and asset files."""
    fpath = ("formations", i)
    if f.shape is not None and f.parts:
        raise InputError(
            pos.loc((*fpath, "parts"), key=True),
            "give either 'shape' or 'parts', not both (a composite formation's shapes are "
            "its parts)",
        )
    if f.shape is None and not f.parts:
        where = pos.loc(fpath)
        raise InputError(
            Location(where.file, where.line, where.col, keypath((*fpath, "shape"))),
            "required key missing (or give 'parts')",
        )
    if f.shape is not None:
        spec, asset = shape_spec(doc["formations"][i]["shape"], i, pos, base_dir)
        return spec, (), [asset] if asset is not None else []
    if f.size is not None:
        raise InputError(
            pos.loc((*fpath, "size")), "a composite formation's size is set on each of its parts"
        )
    parts: list[Part] = []
    assets: list[Path] = []
    names: set[str] = set()
    for j, p in enumerate(f.parts or ()):
        ppath = (*fpath, "parts", j)
        spec, asset = shape_spec(
            doc["formations"][i]["parts"][j]["shape"], i, pos, base_dir, (*ppath, "shape")
        )
        if asset is not None:
            assets.append(asset)
            if p.size is None:
                raise InputError(
                    pos.loc(ppath), f"'size' is required for {spec.kind} shapes (m, largest extent)"
                )
        given = [k for k in SIZED_KINDS.get(spec.kind, ()) if k in spec.params]
        if p.size is not None and given:
            raise InputError(
                pos.loc((*ppath, "size")),
                f"size and {spec.kind} {given[0]} both set the {spec.kind}'s size; give one",
            )
        name = p.name or f"part {j + 1}"
        if name in names:
            raise InputError(pos.loc((*ppath, "name")), f"duplicate part name {name!r}")
        names.add(name)
        color = None
        if p.color is not None:
            try:
                color = parse_color(p.color)
            except ValueError as e:
                raise InputError(pos.loc((*ppath, "color")), str(e)) from None
        parts.append(
            Part(
                shape=spec,
                drones=p.drones,
                center=p.center,
                size=p.size,
                rotate=p.rotate,
                color=color,
                name=name,
                where=pos.loc(ppath),
            )
        )
    return parts[0].shape, tuple(parts), assets


def formation_drones(
    f: _Formation, parts: tuple[Part, ...], fleet: int, i: int, pos: Positions
) -> int | None:
    """How many drones formation ``i`` uses (None: the whole fleet), checked against the fleet
    and the parts."""
    fpath = ("formations", i)
    total = sum(p.drones for p in parts)
    if parts and total > fleet:
        raise InputError(
            pos.loc((*fpath, "parts")),
            f"the parts use {total:,} drones, more than the fleet's {fleet:,}",
        )
    if f.drones is not None:
        if f.drones > fleet:
            raise InputError(
                pos.loc((*fpath, "drones")),
                f"drones = {f.drones:,} is more than the fleet's {fleet:,}",
            )
        if parts and f.drones != total:
            raise InputError(
                pos.loc((*fpath, "drones")),
                f"drones = {f.drones:,} but the parts use {total:,}: give the drones on each "
                "part (or leave this out)",
            )
        return f.drones
    return total if parts else None


def transition_spec(
    t: _Transition | None, path: tuple[Any, ...], window: float, pos: Positions
) -> TransitionSpec | None:
    """A ``transition:`` (or ``landing:``) with its spreads checked against the ``window`` (s)
    the transition has; None for today's lockstep default."""
    if t is None:
        return None
    depart, arrive = (
        (t.spread, t.spread) if isinstance(t.spread, float) else (t.spread.depart, t.spread.arrive)
    )
    if t.style == "synchronized" and (depart or arrive):
        raise InputError(
            pos.loc((*path, "spread")),
            "a spread needs style: staggered (a synchronized transition departs and arrives "
            "in lockstep)",
        )
    longest = max(depart, arrive)
    if longest >= 0.8 * window:
        raise InputError(
            pos.loc((*path, "spread")),
            f"spread {longest:g} s leaves too little of the {window:g} s transition to fly: "
            f"keep it under {0.8 * window:.2f} s (80 %), or give the transition more time",
        )
    if t.order == "axis" and not any(t.axis):
        raise InputError(pos.loc((*path, "axis")), "axis must not be [0, 0, 0]")
    spec = TransitionSpec(
        style=t.style,
        order=t.order,
        depart=depart,
        arrive=arrive,
        profile=t.profile,
        axis=t.axis,
        origin=t.origin,
        reverse=t.reverse,
        where=pos.loc(path),
    )
    return None if spec.default else spec


def parking_spec(m: _Show, pos: Positions, limits: Limits) -> Parking:
    """The show's parking area (``parking: ground`` or a mapping), spacing checked."""
    p = m.parking
    if p is None:
        return Parking()
    if p == "ground":
        return Parking(mode="ground", where=pos.loc(("parking",)))
    assert isinstance(p, _Parking)
    need = limits.min_separation * 1.5
    if p.spacing is not None and p.spacing < need:
        raise InputError(
            pos.loc(("parking", "spacing")),
            f"spacing {p.spacing:g} m is too tight for min_separation {limits.min_separation:g} "
            f"m: give at least {need:g} m (1.5 x), so drones can fly into their slots",
        )
    return Parking(
        mode="air", center=p.center, plane=p.plane, spacing=p.spacing, where=pos.loc(("parking",))
    )


AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def motion_spec(
    mo: _Motion | None, path: tuple[Any, ...], hold: float, pos: Positions
) -> Motion | None:
    """A formation's ``motion:`` as a :class:`Motion` (rates times the hold), or None."""
    if mo is None:
        return None
    if hold <= 0:
        raise InputError(pos.loc(path, key=True), "a motion needs a hold > 0 s to move in")
    axis, degrees = (0.0, 0.0, 1.0), 0.0
    if mo.rotate is not None:
        r = mo.rotate
        rpath = (*path, "rotate")
        if (r.degrees is None) == (r.rate is None):
            raise InputError(
                pos.loc(rpath), "give one of degrees (in all) or rate (degrees per second)"
            )
        axis = AXES[r.axis] if isinstance(r.axis, str) else tuple(r.axis)
        if not any(axis):
            raise InputError(pos.loc((*rpath, "axis")), "axis must not be [0, 0, 0]")
        degrees = r.degrees if r.degrees is not None else r.rate * hold  # type: ignore[operator]
        if abs(degrees) > 3600:
            raise InputError(
                pos.loc(rpath), f"{degrees:g} degrees in one hold is more than 10 turns"
            )
    offset = (0.0, 0.0, 0.0)
    if mo.translate is not None:
        tr = mo.translate
        if (tr.offset is None) == (tr.velocity is None):
            raise InputError(
                pos.loc((*path, "translate")), "give one of offset (m, in all) or velocity (m/s)"
            )
        offset = tr.offset if tr.offset is not None else tuple(v * hold for v in tr.velocity)  # type: ignore[union-attr]
    return Motion(
        axis=axis,
        degrees=float(degrees),
        offset=offset,
        scale=mo.scale,
        ease=mo.ease,
        pivot=mo.pivot,
        where=pos.loc(path),
    )
