"""Continuous-time safety verification of exported trajectories (``showc check``).

``verify(times, positions, limits=..., plan=...)`` checks what will actually be flown:
between two exported frames every drone moves on the straight segment (linear
interpolation, the promise of the export), and every check below is exact for that
continuous-time trajectory, not only at the samples.

* ``min_separation``: the exact closest approach of every pair of linearly moving drones
  inside every interval. A broad phase (a ``cKDTree`` built once per *epoch*) finds the
  candidate pairs. The fleet's common motion (translation, rotation, uniform scaling) is
  modelled and removed; an epoch lasts while what is left stays within ``skin``, so the
  pair list provably stays valid and the tree is rebuilt only every few dozen frames.
* ``max_speed_xy`` / ``max_speed_up`` / ``max_speed_down``: segment velocities.
* ``max_acceleration``: second differences at the frames (norm of the 3D vector), on the
  uniform frame grid the export promises (anything else is refused: the value of a second
  difference depends on the spacing of the frames).
* ``max_altitude`` / ``ground``: height above / depth below the home plane (the plan's home
  grid, else z = 0) at the frames (z is linear between them).
* ``geofence``: the optional box (convex: frames are exact) or polygon prism with floor and
  ceiling (exact largest excursion of every segment that comes near the polygon).

Every check but ``min_separation`` feeds a ``_Tracker`` the quantity whose larger value is
worse (a bound from below is fed negated), so its screening can only look at the worst
drone. Violations are merged per drone (pair) into runs of consecutive frames, counted
exactly (``Check.count``); at most ``VerifyOptions.max_findings`` per check are listed.
* ``arrival`` / ``hold`` / ``land`` (when a ``FlightPlan`` is given): every formation reached
  by its keyframe time within ``arrival_tolerance`` and held within it; every drone on a
  home-grid slot at landing.
* ``max_flight_time`` (optional): take-off to touch-down per drone.

Findings from earlier stages (simulator, shape spacing) passed as ``findings`` count as
failures and appear under their own check names (warnings are reported, never failures).
The report lists what was found while planning first, with the violations it explains
grouped under it (``showc.model.causes``), and warns about checks that pass within 1 % of a
limit.

The result is a ``Report`` that summarises (``summary``), serialises (``to_dict``,
``to_json``, ``to_junit``) and plots itself (``plot``) through ``showc.render``. The JSON
schema is documented in ``showc.render.json.to_dict``.

Layout (one check family per module; ``records`` is imported by all of them and by the
report, and imports none): ``records`` (Check, Window, Series, VerifyOptions, Report),
``plan`` (input validation), ``closest`` / ``broadphase`` / ``separation``, ``runs``
(violation runs, ``_Tracker``), ``kinematics``, ``polygon`` / ``geofence``, ``schedule``,
``explain`` (words shared by the renderings), ``core`` (``verify``).
"""

from showc.verify.closest import closest_approach
from showc.verify.core import verify
from showc.verify.explain import cause_groups
from showc.verify.plan import check_plan
from showc.verify.records import (
    GEOFENCE_TOLERANCE,
    GROUND_TOLERANCE,
    NEAR_LIMIT,
    SCHEMA,
    SCHEMA_VERSION,
    Check,
    Report,
    Series,
    VerifyOptions,
    Window,
)

__all__ = [
    "GEOFENCE_TOLERANCE",
    "GROUND_TOLERANCE",
    "NEAR_LIMIT",
    "SCHEMA",
    "SCHEMA_VERSION",
    "Check",
    "Report",
    "Series",
    "VerifyOptions",
    "Window",
    "cause_groups",
    "check_plan",
    "closest_approach",
    "verify",
]
