"""showc: a drone light-show choreography compiler.

YAML show -> shapes -> optimal assignment -> simulated switched formation control ->
continuous-time verification -> MCAP export / browser preview.
"""

from showc.show import (
    ControllerParams,
    Finding,
    FlightPlan,
    Formation,
    Geofence,
    HomeGrid,
    InputError,
    Limits,
    Location,
    ShapeSpec,
    Show,
    ShowcError,
)

__version__ = "0.1.0"

__all__ = [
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
    "__version__",
]
