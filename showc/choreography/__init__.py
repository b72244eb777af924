"""Choreography: the formations chained into a flight plan, and what planning finds.

``build_plan`` assigns drones home -> formation 1 -> ... -> home with optimal assignments
and lays the keyframes out in time (:class:`~showc.model.FlightPlan`, one
:class:`Transition` per assignment); formations of part of the fleet park the others
(``parking``), staggered transitions get per-drone windows whose nominal paths keep
``min_separation`` (``stagger``). ``planning_findings`` looks at the plan before anything
is flown: formations and parts too crowded for ``min_separation``, staggered transitions
that conflict, targets underground or too close to it, the shapes' warnings and light
effects faster than the export rate can show.

Modules: ``targets`` (a formation's targets, parts together), ``parking``, ``stagger``,
``chain`` (``build_plan``), ``findings``.
"""

from showc.choreography.chain import STANDBY_RGBA, Transition, build_plan
from showc.choreography.findings import (
    FLIGHT_SPACING,
    GROUND_CLEARANCE,
    ground_findings,
    light_findings,
    planning_findings,
    shape_warnings,
    spacing_findings,
    stagger_findings,
)
from showc.choreography.findings import _sample as _sample  # tests sample as planning does
from showc.choreography.parking import PARKED_RGBA
from showc.choreography.targets import formation_size, formation_targets

__all__ = [
    "FLIGHT_SPACING",
    "GROUND_CLEARANCE",
    "PARKED_RGBA",
    "STANDBY_RGBA",
    "Transition",
    "build_plan",
    "formation_size",
    "formation_targets",
    "ground_findings",
    "light_findings",
    "planning_findings",
    "shape_warnings",
    "spacing_findings",
    "stagger_findings",
]
