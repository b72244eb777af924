"""The formations chained into a flight plan: assignments, parking, keyframes, staggers.

``build_plan`` assigns drones home -> formation 1 -> ... -> home with optimal assignments
(:class:`Transition` per assignment) and lays the keyframes out in time
(:class:`~showc.model.FlightPlan`). A formation of K < N drones gets N - K parking goals
beside its targets (``showc.choreography.parking``); parked drones are dark. A transition
with a ``transition:`` (or the show's ``landing:``) gets per-drone windows
(``showc.choreography.stagger``), checked and repaired so its nominal paths keep
``min_separation``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from showc.assign import Assignment, assign
from showc.choreography.motion import keyframes, movement
from showc.choreography.parking import PARKED_RGBA, air_slots, goals_for
from showc.choreography.stagger import Conflicts, StaggerPlan, plan_stagger
from showc.choreography.targets import part_offsets
from showc.model import FlightPlan, Formation, Show, TransitionSpec
from showc.model.plan import Movement, Stagger
from showc.shapes import Targets

STANDBY_RGBA = (48, 48, 48, 255)  # dim white on the ground, so parked drones stay visible


@dataclass(frozen=True)
class Transition:
    """One assignment between consecutive keyframe sets (take-off, formation changes, landing).

    ``helpers``: the assignments that chose the goal set (ground parking: which drones take
    part, where the others land), each certified like ``assignment``. ``stagger``: the
    per-drone timing when the transition is not flown in lockstep, with its repair."""

    label: str  # "home -> ring", "ring -> star", "star -> land"
    assignment: Assignment
    helpers: tuple[Assignment, ...] = ()
    stagger: StaggerPlan | None = None
    spec: TransitionSpec | None = None


def build_plan(
    show: Show, home: np.ndarray, targets: list[Targets] | tuple[Targets, ...]
) -> tuple[FlightPlan, tuple[Transition, ...]]:
    """Chain optimal assignments home -> formation 1 -> ... -> home into keyframes.

    ``home`` (N, 3) are the grid slots; drone i starts on slot i and lands on whichever slot
    the final assignment gives it. ``targets[f]`` holds formation f's K_f <= N targets.
    Returns the plan and one ``Transition`` per assignment.
    """
    n = show.drones
    standby = np.broadcast_to(np.asarray(STANDBY_RGBA, dtype=np.uint8), (n, 4))
    times: list[float] = [0.0]
    pos: list[np.ndarray] = [home]
    cols: list[np.ndarray] = [standby]
    labels: list[str] = ["home"]
    transitions: list[Transition] = []
    staggers: list[Stagger] = []
    movements: list[Movement] = []
    darks: list[np.ndarray] = [np.zeros(n, dtype=bool) for _ in times]  # parked per keyframe
    parts_of: list[np.ndarray] = [np.full(n, -1, dtype=np.int16) for _ in times]
    partial = any(len(t.points) < n for t in targets)
    air = None
    if partial and show.parking.mode == "air":
        air = air_slots(show, show.parking, [t.points for t in targets])
    slot_of = np.arange(n, dtype=np.int64)  # home slot each drone sits on (-1: airborne)
    current = home
    for f, t in zip(show.formations, targets, strict=True):
        k = len(t.points)
        goals, goal_slot, helpers = goals_for(current, t.points, show.parking, air, home, slot_of)
        a = assign(current, goals)
        seg = len(times) - 1
        prev_t = times[-1]
        nxt = goals[a.perm]
        tr = Transition(f"{labels[-1]} -> {f.name}", a, tuple(helpers))
        if f.transition is not None:
            sp = plan_stagger(
                seg,
                current,
                nxt,
                prev_t,
                f.at,
                f.transition,
                show.limits.min_separation,
                _centre(f, t.points),
            )
            staggers.append(sp.stagger)
            tr = Transition(tr.label, a, tr.helpers, sp, f.transition)
        transitions.append(tr)
        current = nxt
        slot_of = goal_slot[a.perm]
        parked = a.perm >= k
        colors = t.colors[np.minimum(a.perm, k - 1)].copy()
        colors[parked] = PARKED_RGBA
        part_ids = np.full(n, -1, dtype=np.int16)
        if f.parts:  # targets offsets[j]:offsets[j + 1] belong to part j
            part_ids = (np.searchsorted(part_offsets(f), a.perm, side="right") - 1).astype(np.int16)
            part_ids[parked] = -1
        if f.motion is not None and f.hold > 0:  # keyframes along the movement
            mv, when = movement(f, len(times), current, ~parked)
            movements.append(mv)
            frames = keyframes(mv, when)
            current = frames[-1]
        else:
            when = [f.at, f.end] if f.hold > 0 else [f.at]
            frames = [current] * len(when)
        for w, p in zip(when, frames, strict=True):
            times.append(float(w))
            pos.append(p)
            cols.append(colors)
            darks.append(parked)
            parts_of.append(part_ids)
            labels.append(f.name)
    a = assign(current, home)
    tr = Transition(f"{labels[-1]} -> land", a)
    final = home[a.perm]
    if show.landing is not None:
        sp = plan_stagger(
            len(times) - 1,
            current,
            final,
            times[-1],
            show.land,
            show.landing,
            show.limits.min_separation,
            _centre(show.formations[-1], targets[-1].points),
        )
        staggers.append(sp.stagger)
        tr = Transition(tr.label, a, (), sp, show.landing)
    transitions.append(tr)
    times.append(show.land)
    pos.append(final)
    cols.append(standby)
    darks.append(np.zeros(n, dtype=bool))
    parts_of.append(np.full(n, -1, dtype=np.int16))
    labels.append("land")
    plan = FlightPlan(
        times=np.asarray(times),
        positions=np.stack(pos),
        colors=np.stack(cols).astype(np.uint8),
        labels=tuple(labels),
        staggers=tuple(staggers),
        movements=tuple(movements),
        dark=np.stack(darks) if partial else None,
        part=np.stack(parts_of) if any(f.parts for f in show.formations) else None,
    )
    return plan, tuple(transitions)


def _centre(f: Formation, points: np.ndarray) -> np.ndarray:
    """The formation's centre (3,) m: its ``center``, or for parts their bounding box's."""
    if f.parts:
        return 0.5 * (points.min(axis=0) + points.max(axis=0))
    return np.asarray(f.center, dtype=float)


__all__ = ["STANDBY_RGBA", "Conflicts", "Transition", "build_plan"]
