"""The show file's schema: pydantic models of every mapping, with types, ranges and defaults.

Scalars are strict (no ``"3"`` -> 3, no ``true`` -> 1.0); containers are lax so YAML
lists fill tuples. Unknown keys are refused (``extra="forbid"``). The models' class names
(``_Home``, ...) appear in some pydantic messages, so they are kept as they are. The rules
that span several keys (time order, assets, sizes) are checked in :mod:`showc.parse.build`.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, Strict

from showc.model import MAX_EXTENT, ControllerParams, Geofence, HomeGrid, Limits
from showc.model.disturbances import FAULT_MODE_NAMES

MAX_DRONES = 50_000
MAX_SEED = 2**64 - 1
MAX_FORMATIONS = 1_000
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


# Defaults come from the records the parser builds (one declaration of each).
_HOME, _LIMITS, _CONTROLLER = HomeGrid(), Limits(), ControllerParams()


class _Home(_Model):
    spacing: Pos = _HOME.spacing
    origin: Vec3 = _HOME.origin


class _Geofence(_Model):
    floor: Real = Geofence().floor
    ceiling: Real | None = None
    x: tuple[Real, Real] | None = None
    y: tuple[Real, Real] | None = None
    polygon: list[tuple[Real, Real]] | None = Field(None, min_length=3)


class _Limits(_Model):
    min_separation: Pos = _LIMITS.min_separation
    max_speed_xy: Pos = _LIMITS.max_speed_xy
    max_speed_up: Pos = _LIMITS.max_speed_up
    max_speed_down: Pos = _LIMITS.max_speed_down
    max_acceleration: Pos = _LIMITS.max_acceleration
    max_altitude: Pos = _LIMITS.max_altitude
    arrival_tolerance: Pos = _LIMITS.arrival_tolerance
    max_flight_time: Pos | None = _LIMITS.max_flight_time
    geofence: _Geofence | None = None


Gain = Pos | Literal["auto"]


class _Controller(_Model):
    k1: Gain = _CONTROLLER.k1
    k2: Gain = _CONTROLLER.k2
    b: Pos = _CONTROLLER.b
    rho_min: Pos | None = _CONTROLLER.rho_min
    d: Pos | None = _CONTROLLER.d
    delta: NonNeg = _CONTROLLER.delta


# ---- choreography (issue 15): part of the fleet, parts, parking, transitions --------------
Plane = Literal["xy", "xz", "yz"]


class _Part(_Model):
    name: Str | None = Field(None, min_length=1)
    shape: dict[str, Any]
    drones: Int = Field(ge=1, le=MAX_DRONES)
    center: Vec3 = (0.0, 0.0, 50.0)
    size: Pos | None = None
    rotate: Vec3 = (0.0, 0.0, 0.0)
    color: Any = None
    lights: list[Any] | None = None  # checked by showc.parse.lights


class _Parking(_Model):
    center: Vec3 | None = None
    plane: Plane = "xy"
    spacing: Pos | None = None


class _Spread(_Model):
    depart: NonNeg = 0.0
    arrive: NonNeg = 0.0


class _Transition(_Model):
    style: Literal["synchronized", "staggered"] = "synchronized"
    order: Literal["distance", "height", "axis", "wave"] = "distance"
    spread: NonNeg | _Spread = 0.0
    profile: Literal["smooth", "linear", "smooth-in", "smooth-out"] = "smooth"
    axis: Vec3 = (1.0, 0.0, 0.0)
    origin: Vec3 | None = None
    reverse: Annotated[bool, Strict()] = False


class _Rotate(_Model):
    axis: Literal["x", "y", "z"] | Vec3 = "z"
    degrees: Real | None = None  # in all, over the hold
    rate: Real | None = None  # deg/s


class _Translate(_Model):
    offset: Vec3 | None = None  # m, in all, over the hold
    velocity: Vec3 | None = None  # m/s


class _Motion(_Model):
    rotate: _Rotate | None = None
    translate: _Translate | None = None
    scale: Annotated[float, Strict(), Field(gt=0, le=100, allow_inf_nan=False)] = 1.0
    ease: Literal["smooth", "linear", "smooth-in", "smooth-out"] = "smooth"
    pivot: Vec3 | None = None


class _Formation(_Model):
    name: Str = Field(min_length=1)
    at: Pos
    hold: NonNeg = 0.0
    shape: dict[str, Any] | None = None  # required unless the formation has parts
    center: Vec3 = (0.0, 0.0, 50.0)
    size: Pos | None = None
    rotate: Vec3 = (0.0, 0.0, 0.0)
    color: Any = None  # checked by parse_color: one message for every wrong form
    # choreography (issue 15)
    drones: Int | None = Field(None, ge=1, le=MAX_DRONES)
    parts: list[_Part] | None = Field(None, min_length=1, max_length=64)
    transition: _Transition | None = None
    motion: _Motion | None = None
    # --- light effects: checked by showc.parse.lights ---
    lights: list[Any] | None = None
    lights_in: Literal["blend", "dim", "keep"] = "blend"
    transition_lights: list[Any] | None = None


# ---- robustness (issue 18): what `showc robustness` flies the show in -------------------
Bool = Annotated[bool, Strict()]
Share = Annotated[float, Strict(), Field(ge=0, lt=1, allow_inf_nan=False)]


class _Disturbances(_Model):
    wind: Annotated[float, Strict(), Field(ge=0, le=60, allow_inf_nan=False)] | None = None
    gusts: Annotated[float, Strict(), Field(ge=0, le=30, allow_inf_nan=False)] | None = None
    direction: Annotated[float, Strict(), Field(ge=-360, le=360, allow_inf_nan=False)] | None = None
    shear: Annotated[float, Strict(), Field(ge=0, le=1, allow_inf_nan=False)] | None = None
    noise: Annotated[float, Strict(), Field(ge=0, le=50, allow_inf_nan=False)] | None = None
    link_loss: Share | None = None
    link_range: Pos | None = None
    dwell: Annotated[float, Strict(), Field(ge=0.01, le=1e4, allow_inf_nan=False)] | None = None
    faults: Annotated[int, Strict(), Field(ge=0, le=MAX_DRONES)] | None = None
    fault_modes: list[Literal[FAULT_MODE_NAMES]] | None = Field(None, min_length=1, max_length=5)
    spares: Bool | None = None
    observer: Bool | None = None
    avoidance: Bool | None = None
    thrust: Pos | None = None
    trials: Annotated[int, Strict(), Field(ge=1, le=1_000_000)] | None = None
    tolerance: Pos | None = None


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
    parking: Literal["ground"] | _Parking | None = None  # choreography (issue 15)
    landing: _Transition | None = None  # choreography (issue 15)
    # --- music and cues: checked (and times resolved) by showc.parse.music ---
    music: Any = None
    cues: Any = None
    disturbances: _Disturbances | None = None  # checked by showc.parse.disturbances


# Where each model sits, for "'drones' belongs at the top level of the show".
PLACES: dict[type[_Model], str] = {
    _Show: "at the top level of the show",
    _Home: "in home",
    _Limits: "in limits",
    _Geofence: "in limits.geofence",
    _Controller: "in controller",
    _Formation: "in each formation",
    _Part: "in each of a formation's parts",
    _Parking: "in parking",
    _Transition: "in a formation's transition (or landing)",
    _Spread: "in a transition's spread",
    _Motion: "in a formation's motion",
    _Rotate: "in motion.rotate",
    _Translate: "in motion.translate",
    _Disturbances: "in disturbances",
}


def model_at(path: tuple[Any, ...]) -> type[_Model] | None:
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
