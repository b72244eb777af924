"""Show-file text -> a validated :class:`~showc.model.Show`.

The YAML document (:mod:`showc.parse.yaml`) is validated by the pydantic schema
(:mod:`showc.parse.schema`, unknown keys, types and ranges); the rules that span several
keys are checked here, in this order: the plan's size (formations x drones), formation
names and time order, shapes and their assets, ``size`` against a primitive's own
dimensions, colours, the landing time, the controller, the geofence, and the
simulation's cost. Every error is an :class:`~showc.model.InputError` that reads
``FILE:LINE:COL: key.path: message``.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

from pydantic import ValidationError
from ruamel.yaml.comments import CommentedMap

from showc.model import (
    ControllerParams,
    Formation,
    Geofence,
    HomeGrid,
    InputError,
    Limits,
    Show,
)
from showc.model.budget import check_size
from showc.parse.choreo import (
    formation_drones,
    formation_shape,
    motion_spec,
    parking_spec,
    transition_spec,
)
from showc.parse.colors import parse_color
from showc.parse.disturbances import disturbance_spec
from showc.parse.errors import validation_error
from showc.parse.lights import with_lights
from showc.parse.music import parse_timing
from showc.parse.schema import _Controller, _Limits, _Show
from showc.parse.shape import SIZED_KINDS
from showc.parse.yaml import Positions, load_yaml, plain, read_text

MAX_FORMATION_DRONES = 2_000_000  # formations x drones: shapes, assignments and keyframes


def parse_show(text: str, *, file: str = "<show>", base_dir: Path | None = None) -> Show:
    """Validate show-file text. ``file`` names it in errors; assets resolve against ``base_dir``."""
    base_dir = base_dir or Path.cwd()
    doc = load_yaml(text, file)
    pos = Positions(file, doc)
    if not isinstance(doc, CommentedMap):
        raise InputError(pos.loc(()), "a show file must be a mapping of keys (show, drones, ...)")
    data = plain(doc)
    timing = parse_timing(data, pos, base_dir)  # music, cues; beat/bar/cue times -> seconds
    try:
        m = _Show.model_validate(data)
    except ValidationError as e:
        raise validation_error(e, pos) from None

    if len(m.formations) * m.drones > MAX_FORMATION_DRONES:
        raise InputError(
            pos.loc(("formations",)),
            f"{len(m.formations)} formations x {m.drones:,} drones is over the "
            f"{MAX_FORMATION_DRONES:,} drone-targets this compiler plans; use fewer formations "
            "or drones",
        )
    formations, assets = _formations(m, doc, pos, base_dir)
    controller = _controller(m.controller, m.limits, pos)
    limits = _limits(m.limits, pos)
    _check_cost(m, pos)
    last_end = formations[-1].end
    show = Show(
        name=m.show,
        drones=m.drones,
        formations=formations,
        land=m.land,
        seed=m.seed,
        timestep=m.timestep,
        export_rate=m.export_rate,
        home=HomeGrid(spacing=m.home.spacing, origin=m.home.origin),
        limits=limits,
        controller=controller,
        assets=tuple(dict.fromkeys(assets)),
        parking=parking_spec(m, pos, limits),
        landing=transition_spec(m.landing, ("landing",), m.land - last_end, pos),
        disturbances=disturbance_spec(m.disturbances, m.drones, pos),
    )
    return with_lights(show, data, pos, base_dir, timing)  # effects, music, cues, times


def _formations(
    m: _Show, doc: Any, pos: Positions, base_dir: Path
) -> tuple[tuple[Formation, ...], list[Path]]:
    """The formations in time order (and the asset files they use), then the landing time
    checked to come after the last one."""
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
        spec, parts, used = formation_shape(f, doc, i, pos, base_dir)
        assets.extend(used)
        if used and not parts:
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
                drones=formation_drones(f, parts, m.drones, i, pos),
                parts=parts,
                transition=transition_spec(
                    f.transition, (*fpath, "transition"), f.at - prev_end, pos
                ),
                motion=motion_spec(f.motion, (*fpath, "motion"), f.hold, pos),
            )
        )
        prev_end = f.at + f.hold
        prev_name = f"formation {f.name!r}"
    if m.land <= prev_end:
        raise InputError(
            pos.loc(("land",)),
            f"land = {m.land:g} s must come after {prev_name} ends at {prev_end:g} s",
        )
    return tuple(formations), assets


def _controller(c: _Controller, lim: _Limits, pos: Positions) -> ControllerParams:
    """The controller settings (``'auto'`` gains -> None), checked against each other."""
    if (c.k1 == "auto") != (c.k2 == "auto"):
        raise InputError(pos.loc(("controller",)), "k1 and k2 must both be numbers or both 'auto'")
    rho_min = c.rho_min
    if c.d is not None and c.d <= (rho_min if rho_min is not None else lim.min_separation):
        raise InputError(
            pos.loc(("controller", "d")),
            f"d = {c.d:g} m must exceed rho_min ({rho_min or lim.min_separation:g} m)",
        )
    return ControllerParams(
        k1=None if c.k1 == "auto" else c.k1,
        k2=None if c.k2 == "auto" else c.k2,
        b=c.b,
        rho_min=rho_min,
        d=c.d,
        delta=c.delta,
    )


def _limits(lim: _Limits, pos: Positions) -> Limits:
    """The safety limits, with the geofence's ranges checked (a missing bound is infinite)."""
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
    return Limits(**{**lim.model_dump(exclude={"geofence"}), "geofence": geofence})


def _check_cost(m: _Show, pos: Positions) -> None:
    """Refuse a show whose simulation would cost more than the compiler allows (steps x
    drones, frames x drones) now, before any shape is sampled or drone assigned."""
    frames = math.floor(m.land * m.export_rate) + 2
    try:
        check_size(m.land, frames, m.drones, m.timestep)
    except InputError as e:
        raise InputError(pos.loc(("land",)), e.message) from None


def load_show(path: str | Path) -> Show:
    """Read and validate a show file. Raises :class:`InputError` (``FILE:LINE:COL: ...``)."""
    p = Path(path)
    file = str(path)
    text = read_text(p, file)
    show = parse_show(text, file=file, base_dir=p.resolve().parent)
    return replace(show, path=p.resolve())
