"""Moved to :mod:`showc.model` (errors, show, limits, findings, plan); kept so every existing
``from showc.show import ...`` works."""

from showc.model.errors import InputError, Location, ShowcError, escaped
from showc.model.findings import Finding
from showc.model.limits import Geofence, Limits
from showc.model.plan import FlightPlan
from showc.model.show import (
    MAX_EXTENT,
    RGB,
    ControllerParams,
    Formation,
    HomeGrid,
    ShapeSpec,
    Show,
    Vec3,
)

__all__ = [
    "MAX_EXTENT",
    "RGB",
    "ControllerParams",
    "Finding",
    "FlightPlan",
    "Formation",
    "Geofence",
    "HomeGrid",
    "InputError",
    "Limits",
    "Location",
    "ShapeSpec",
    "Show",
    "ShowcError",
    "Vec3",
    "escaped",
]
