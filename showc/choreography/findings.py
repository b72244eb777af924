"""What planning finds: crowded formations and parts, targets near the ground, staggered
transitions that conflict even in lockstep, and the shapes' own warnings.

``planning_findings`` looks at the plan before anything is flown; these findings are the
likely causes of what the flight then violates (``showc.model.causes``).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.spatial import cKDTree

from showc.choreography.chain import Transition
from showc.choreography.motion import motion_findings
from showc.choreography.parking import PARKED_RGBA
from showc.choreography.targets import formation_size, formation_targets, part_offsets
from showc.model import MAX_EXTENT, Finding, FlightPlan, Formation, Show
from showc.model.spacing import nearest_neighbours
from showc.shapes import Targets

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
    return formation_targets(show, i, f)


def _drone_pair(plan: FlightPlan, k: int, p: np.ndarray, q: np.ndarray) -> tuple[int, int]:
    """Two distinct drones whose keyframe-k positions are the targets ``p`` and ``q`` (3,)
    (exact matches after assignment; coincident targets give two drones)."""
    _, idx = cKDTree(plan.positions[k]).query(np.stack([p, q]), k=2)
    i = int(idx[0, 0])
    return i, int(idx[1, 0] if idx[1, 0] != i else idx[1, 1])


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
        dist, nn = nearest_neighbours(t.points)
        ti = int(np.argmin(dist))
        tj = int(nn[ti])
        i, j = _drone_pair(plan, k, t.points[ti], t.points[tj])
        if f.parts:
            out.append(_parts_finding(f, t, ti, tj, i, j, need))
            continue
        drones = formation_size(show, f)
        per_m = _sample(show, fi, replace(f, size=1.0)).spacing  # spacing at size 1 m
        if not (per_m > 0 and math.isfinite(per_m)):
            advice = "some targets coincide, so no size fits: use fewer drones or another shape"
        else:
            now = t.spacing / per_m
            fit = _up(fly / per_m)
            advice = (
                f"at {drones} drones it fits at size >= {fit:.1f} m (now {now:.1f} m): "
                f"set size: {fit:.1f}, which puts targets {fly:.2f} m apart, the spacing the "
                f"flight needs"
            )
            if fit > MAX_EXTENT:
                advice = (
                    f"at {drones} drones it would need size {fit:.3g} m, more than a show "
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


def _parts_finding(
    f: Formation, t: Targets, ti: int, tj: int, i: int, j: int, need: float
) -> Finding:
    """The crowded pair of a composite formation: two parts that crowd each other, or one
    part too crowded in itself."""
    off = part_offsets(f)
    pa, pb = (int(np.searchsorted(off, x, side="right")) - 1 for x in (ti, tj))
    a, b = f.parts[min(pa, pb)], f.parts[max(pa, pb)]
    if pa != pb:
        what = (
            f"parts {a.name!r} and {b.name!r} of formation {f.name!r} crowd each other: "
            f"their targets come {t.spacing:.2f} m apart"
        )
        fix = "move their centers apart or make them smaller"
    else:
        what = f"part {a.name!r} of formation {f.name!r} is too crowded: its targets are at best {t.spacing:.2f} m apart"
        fix = "give it a larger size or fewer drones"
    return Finding(
        check="min_separation",
        message=(
            f"{what} (drones {min(i, j)} and {max(i, j)}), min_separation is {need:g} m; {fix}"
        ),
        time=f.at,
        end=f.end,
        drones=(min(i, j), max(i, j)),
        value=t.spacing,
        limit=need,
        where=f.name,
        planning=True,
    )


def stagger_findings(
    show: Show, transitions: tuple[Transition, ...] | list[Transition]
) -> list[Finding]:
    """A Finding for every transition whose nominal paths come nearer than ``min_separation``
    even after the planner's repair (lockstep pairs: the targets are too crowded), named at
    the ``transition:`` key (FILE:LINE:COL)."""
    out = []
    need = show.limits.min_separation
    for tr in transitions:
        sp = tr.stagger
        if sp is None or not len(sp.unresolved):
            continue
        c = sp.unresolved
        q = int(np.argmin(c.dist))
        i, j = int(c.i[q]), int(c.j[q])
        at = f"{tr.spec.where}: " if tr.spec is not None and tr.spec.where else ""
        out.append(
            Finding(
                check="min_separation",
                message=(
                    f"{at}transition {tr.label}: the planned paths of drones {min(i, j)} and "
                    f"{max(i, j)} come {max(float(c.dist[q]), 0.0):.2f} m apart at t="
                    f"{c.time[q]:.2f} s (min_separation {need:g} m), even in lockstep; "
                    f"{len(c)} pair{'s' if len(c) != 1 else ''} in all: space the targets "
                    "of the formations further apart"
                ),
                time=float(c.time[q]),
                end=float(c.time[q]),
                drones=(min(i, j), max(i, j)),
                value=float(c.dist[q]),
                limit=need,
                where=tr.label.split(" -> ")[-1],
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
        if formation_size(show, f) < show.drones:  # only the drones in the formation
            in_f = np.any(plan.colors[k] != np.asarray(PARKED_RGBA, np.uint8), axis=1)
            in_f |= h > 0.5 * GROUND_CLEARANCE  # dark targets (black shapes) count too
            h = np.where(in_f, h, np.inf)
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


#: Light effects with a rate (Hz) of their own.
_RATED = ("pulse", "strobe", "sparkle", "twinkle")


def light_findings(show: Show) -> list[Finding]:
    """A warning (check ``lights``) for each light effect faster than the exported frames
    (``export_rate`` Hz) can show: a ``pulse``/``strobe`` (``hz``) or ``twinkle`` (``rate``,
    a rise and fall per slot) at or above half the export rate aliases (a 10 Hz strobe
    exported at 10 Hz is always on or always off, 8 Hz looks like 2 Hz); a ``sparkle`` faster
    than the export rate has slots no frame shows. Effects on the beat are not judged."""
    out = []
    for f in show.formations:
        groups = [("", f.lights), (" (its transition)", f.transition_lights)]
        groups += [(f" part {p.name!r}", p.lights) for p in f.parts]
        for label, effects in groups:
            for e in effects:
                key = "hz" if e.kind in ("pulse", "strobe") else "rate"
                rate = e.params.get(key) if e.kind in _RATED else None
                top = show.export_rate if e.kind == "sparkle" else show.export_rate / 2.0
                if not rate or (rate <= top if e.kind == "sparkle" else rate < top):
                    continue
                what = "above the" if e.kind == "sparkle" else "at or above half the"
                at = f"{e.where}: " if e.where else ""
                out.append(
                    Finding(
                        check="lights",
                        message=(
                            f"{at}formation {f.name!r}{label}: {e.kind} {key} {rate:g} Hz is "
                            f"{what} export rate ({show.export_rate:g} Hz): the exported "
                            f"frames cannot show it; lower {key} or raise export_rate"
                        ),
                        time=e.start,
                        end=e.end,
                        where=f.name,
                        value=float(rate),
                        limit=top,
                        severity="warning",
                        planning=True,
                    )
                )
    return out


def planning_findings(
    show: Show,
    targets: list[Targets] | tuple[Targets, ...],
    plan: FlightPlan,
    transitions: tuple[Transition, ...] | list[Transition] = (),
) -> list[Finding]:
    """What the plan shows before anything is flown, in report order: crowded formations
    (:func:`spacing_findings`), staggered transitions that conflict
    (:func:`stagger_findings`), targets near or under the ground (:func:`ground_findings`),
    the shapes' warnings (:func:`shape_warnings`) and light effects the export rate cannot
    show (:func:`light_findings`)."""
    return [
        *spacing_findings(show, targets, plan),
        *stagger_findings(show, transitions),
        *motion_findings(show, plan),
        *ground_findings(show, plan),
        *shape_warnings(show, targets),
        *light_findings(show),
    ]
