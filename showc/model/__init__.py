"""Records and small queries that every stage shares; nothing here imports a later stage.

``from showc.model import Show, Limits, FlightPlan, Finding, InputError, ...`` gives the
records; the submodules hold one idea each (errors, show, limits, findings, plan, frames,
budget, spacing, causes).
"""

from showc.model.errors import InputError, Location, ShowcError, escaped
from showc.model.findings import Finding
from showc.model.limits import Geofence, Limits
from showc.model.plan import FlightPlan
from showc.model.show import (
    MAX_EXTENT,
    RGB,
    ControllerParams,
    Cue,
    Formation,
    HomeGrid,
    Motion,
    Music,
    Parking,
    Part,
    ShapeSpec,
    Show,
    TransitionSpec,
    Vec3,
)

__all__ = [
    "MAX_EXTENT",
    "RGB",
    "ControllerParams",
    "Cue",
    "Finding",
    "FlightPlan",
    "Formation",
    "Geofence",
    "HomeGrid",
    "InputError",
    "Limits",
    "Location",
    "Motion",
    "Music",
    "Parking",
    "Part",
    "ShapeSpec",
    "Show",
    "ShowcError",
    "TransitionSpec",
    "Vec3",
    "escaped",
]
