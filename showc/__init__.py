"""showc: a drone light-show choreography compiler.

YAML show -> shapes -> optimal assignment -> simulated switched formation control ->
continuous-time verification -> MCAP export / browser preview.
"""

from showc.model import (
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


def __getattr__(name: str):
    # The pipeline pulls in every stage (scipy, trimesh, casadi): import it on first use so
    # that `import showc` stays cheap for code that only needs the records.
    if name in {"compile_show", "CompiledShow"}:
        from showc import pipeline

        return getattr(pipeline, name)
    if name in {"check", "load_and_check"}:
        from showc import checking

        return getattr(checking, name)
    if name == "load_show":
        from showc.parse import load_show

        return load_show
    raise AttributeError(f"module 'showc' has no attribute {name!r}")


__all__ = [
    "CompiledShow",
    "check",
    "compile_show",
    "load_show",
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
