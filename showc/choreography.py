"""Choreography: the formations chained into a flight plan, and what planning finds.

``build_plan`` assigns drones home -> formation 1 -> ... -> home with optimal assignments
and lays the keyframes out in time (:class:`~showc.model.FlightPlan`, one
:class:`Transition` per assignment). ``planning_findings`` looks at the plan before
anything is flown: formations too crowded for ``min_separation`` (with the size at which
they fly), targets underground or too close to it, and the shapes' own warnings. These
findings are the likely causes of what the flight then violates (``showc.model.causes``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from showc.assign import Assignment, assign
from showc.model import MAX_EXTENT, Finding, FlightPlan, Formation, Show
from showc.model.spacing import nearest_neighbours
from showc.shapes import Targets, sample_formation

STANDBY_RGBA = (48, 48, 48, 255)  # dim white on the ground, so parked drones stay visible


@dataclass(frozen=True)
class Transition:
    """One assignment between consecutive keyframe sets (take-off, formation changes, landing)."""

    label: str  # "home -> ring", "ring -> star", "star -> land"
    assignment: Assignment


def build_plan(
    show: Show, home: np.ndarray, targets: list[Targets] | tuple[Targets, ...]
) -> tuple[FlightPlan, tuple[Transition, ...]]:
    """Chain optimal assignments home -> formation 1 -> ... -> home into keyframes.

    ``home`` (N, 3) are the grid slots; drone i starts on slot i and lands on whichever slot
    the final assignment gives it. Returns the plan and one ``Transition`` per assignment.
    """
    n = show.drones
    standby = np.broadcast_to(np.asarray(STANDBY_RGBA, dtype=np.uint8), (n, 4))
    times: list[float] = [0.0]
    pos: list[np.ndarray] = [home]
    cols: list[np.ndarray] = [standby]
    labels: list[str] = ["home"]
    transitions: list[Transition] = []
    current = home
    for f, t in zip(show.formations, targets, strict=True):
        a = assign(current, t.points)
        transitions.append(Transition(f"{labels[-1]} -> {f.name}", a))
        current = t.points[a.perm]
        colors = t.colors[a.perm]
        for when in (f.at, f.end) if f.hold > 0 else (f.at,):
            times.append(when)
            pos.append(current)
            cols.append(colors)
            labels.append(f.name)
    a = assign(current, home)
    transitions.append(Transition(f"{labels[-1]} -> land", a))
    times.append(show.land)
    pos.append(home[a.perm])
    cols.append(standby)
    labels.append("land")
    plan = FlightPlan(
        times=np.asarray(times),
        positions=np.stack(pos),
        colors=np.stack(cols).astype(np.uint8),
        labels=tuple(labels),
    )
    return plan, tuple(transitions)


GROUND_CLEARANCE = 0.5
"""m: the least height above the home plane (the ground) a formation target may have. A
target lower than that puts a hovering drone into, or just over, the ground: a planning
finding (check ``ground``) before anything is flown."""

FLIGHT_SPACING = math.sqrt(2.0) * 1.05
"""Spacing between a formation's targets, as a multiple of ``min_separation``, that the
advice for a crowded shape asks for. Targets exactly ``min_separation`` apart are not
enough to fly: the squared-distance assignment keeps the synchronised straight-line paths
of a transition only ``spacing / sqrt(2)`` apart, and the controller's avoidance radius
``d`` sits between ``min_separation`` and that (README "Flight simulation",
``simulate.resolve_gains``). So the spacing must exceed ``sqrt(2) * min_separation``; 5 %
more keeps ``d`` clear of the barrier."""


def _sample(show: Show, i: int, f: Formation) -> Targets:
    """Formation ``f`` (index ``i``) sampled as ``compile_show`` samples it (same stream)."""
    return sample_formation(f, show.drones, limits=show.limits, rng=show.rng(i + 1))


def _up(x: float, step: float = 0.1) -> float:
    """``x`` rounded up to a multiple of ``step`` (advice that is met when followed)."""
    return math.ceil(x / step - 1e-9) * step


def spacing_findings(
    show: Show, targets: list[Targets] | tuple[Targets, ...], plan: FlightPlan
) -> list[Finding]:
    """A Finding for every formation whose best spacing is below ``min_separation``.

    Names the closest pair of drones (ids after assignment), the spacing reached, the
    spacing needed and the size at which the shape flies: targets ``FLIGHT_SPACING *
    min_separation`` apart. The size is exact: a shape's samples do not depend on its size,
    so spacing is proportional to size, measured once more at size 1 m.
    """
    need = show.limits.min_separation
    fly = FLIGHT_SPACING * need
    out = []
    for fi, (f, t) in enumerate(zip(show.formations, targets, strict=True)):
        if t.spacing >= need:
            continue
        k = plan.labels.index(f.name)
        pts = plan.positions[k]
        dist, nn = nearest_neighbours(pts)
        i = int(np.argmin(dist))
        j = int(nn[i])
        per_m = _sample(show, fi, replace(f, size=1.0)).spacing  # spacing at size 1 m
        if not (per_m > 0 and math.isfinite(per_m)):
            advice = "some targets coincide, so no size fits: use fewer drones or another shape"
        else:
            now = t.spacing / per_m
            fit = _up(fly / per_m)
            advice = (
                f"at {show.drones} drones it fits at size >= {fit:.1f} m (now {now:.1f} m): "
                f"set size: {fit:.1f}, which puts targets {fly:.2f} m apart, the spacing the "
                f"flight needs"
            )
            if fit > MAX_EXTENT:
                advice = (
                    f"at {show.drones} drones it would need size {fit:.3g} m, more than a show "
                    "may use: use fewer drones"
                )
        out.append(
            Finding(
                check="min_separation",
                message=(
                    f"formation {f.name!r} is too crowded: its targets are at best "
                    f"{t.spacing:.2f} m apart (drones {min(i, j)} and {max(i, j)}), "
                    f"min_separation is {need:g} m; {advice}"
                ),
                time=f.at,
                end=f.end,
                drones=(min(i, j), max(i, j)),
                value=t.spacing,
                limit=need,
                where=f.name,
                planning=True,
            )
        )
    return out


def ground_findings(show: Show, plan: FlightPlan) -> list[Finding]:
    """A Finding (check ``ground``) for every formation with a target lower than
    ``GROUND_CLEARANCE`` above the home plane: names the lowest target (drone id after
    assignment, its height) and how far to raise the formation's ``center``."""
    ground = float(np.min(plan.positions[0, :, 2]))  # the home plane, as ``verify`` uses it
    out = []
    for f in show.formations:
        k = plan.labels.index(f.name)
        h = plan.positions[k, :, 2] - ground  # (N,) m above the ground
        i = int(np.argmin(h))
        low = float(h[i])
        if low >= GROUND_CLEARANCE:
            continue
        raise_by = _up(GROUND_CLEARANCE - low)
        fix = (
            f"raise its center by {raise_by:.1f} m (center z >= {f.center[2] + raise_by:.1f}) to "
            f"keep the {GROUND_CLEARANCE:g} m clearance"
        )
        if low < 0:
            below = int(np.count_nonzero(h < 0))
            what = (
                f"formation {f.name!r} is underground: {below} of {len(h)} targets are below "
                f"the ground, the lowest {-low:.2f} m under it (drone {i})"
            )
        else:
            what = (
                f"formation {f.name!r} is too close to the ground: its lowest target is "
                f"{low:.2f} m above it (drone {i}), under the {GROUND_CLEARANCE:g} m clearance"
            )
        out.append(
            Finding(
                check="ground",
                message=f"{what}; {fix}",
                time=f.at,
                end=f.end,
                drones=(i,),
                value=low,
                limit=GROUND_CLEARANCE,
                where=f.name,
                planning=True,
            )
        )
    return out


def shape_warnings(show: Show, targets: list[Targets] | tuple[Targets, ...]) -> list[Finding]:
    """Each formation's ``Targets.warnings`` as a warning Finding (check ``shape``)."""
    return [
        Finding(
            check="shape",
            message=f"formation {f.name!r}: {w}",
            time=f.at,
            end=f.end,
            where=f.name,
            severity="warning",
            planning=True,
        )
        for f, t in zip(show.formations, targets, strict=True)
        for w in t.warnings
    ]


def planning_findings(
    show: Show, targets: list[Targets] | tuple[Targets, ...], plan: FlightPlan
) -> list[Finding]:
    """What the plan shows before anything is flown, in report order: crowded formations
    (:func:`spacing_findings`), targets near or under the ground (:func:`ground_findings`)
    and the shapes' warnings (:func:`shape_warnings`)."""
    return [
        *spacing_findings(show, targets, plan),
        *ground_findings(show, plan),
        *shape_warnings(show, targets),
    ]
