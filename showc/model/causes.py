"""Causes first: which findings explain which.

A finding made while planning (``Finding.planning``: a crowded shape, a transition too
short, a formation underground, controller settings) is usually the *cause* of the
violations the flight then shows in the same window: a crowded ``ring`` explains the
``min_separation`` violations on the way into it, during it and on the way out. Reports
(terminal, JSON, JUnit, HTML, preview) list the causes first and group those
consequences under them instead of listing them one by one.

``group_by_cause(findings)`` does the grouping; it is pure (no numpy) and linear in the
number of findings times the (few) causes.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from showc.model.findings import Finding

TIMING = frozenset({"max_speed_xy", "max_speed_up", "max_speed_down", "max_acceleration"})

# What a planning finding of each check can cause (checks of the findings it explains).
_CONSEQUENCES: dict[str, frozenset[str]] = {
    # A crowded shape: drones too close on the way in, in it and on the way out, and the
    # avoidance fighting for room (barrier, late arrivals, the controller switched off).
    "min_separation": frozenset({"min_separation", "barrier", "arrival", "hold", "controller"}),
    "ground": frozenset({"ground", "geofence"}),
    # Controller settings that cannot work: the avoidance or the tracking fails.
    "controller": frozenset({"min_separation", "barrier", "arrival", "hold", "land"}),
    **{c: TIMING | {"arrival", "hold", "barrier"} for c in TIMING},
}
# Which cause comes first when several could explain the same finding.
_RANK = {"min_separation": 0, "ground": 1, **{c: 2 for c in TIMING}, "controller": 3}


@dataclass(frozen=True)
class Cause:
    """A planning error ``finding`` and the error findings it explains (``caused``, in the
    order they were reported)."""

    finding: Finding
    caused: tuple[Finding, ...] = ()


def transition_ends(label: str) -> tuple[str, str] | None:
    """``("ring", "star")`` for a transition label ``"ring -> star"``, else None."""
    a, sep, b = label.partition(" -> ")
    return (a, b) if sep else None


def _in_window(cause: Finding, f: Finding) -> bool:
    """Whether ``f`` happened where ``cause`` applies: its formation and the transitions
    into and out of it, or its transition (and, for a late arrival, the formation it
    leads to). A cause with no window (controller gains) applies everywhere."""
    if not cause.where:
        return True
    if f.where == cause.where:
        return True
    ends = transition_ends(cause.where)
    if ends is None:  # a formation
        mine = transition_ends(f.where)
        return mine is not None and cause.where in mine
    return f.check in ("arrival", "hold") and f.where == ends[1]


def explains(cause: Finding, f: Finding) -> bool:
    """True when planning finding ``cause`` is a likely cause of finding ``f``."""
    if cause is f or cause.severity != "error" or f.severity != "error":
        return False
    return f.check in _CONSEQUENCES.get(cause.check, frozenset()) and _in_window(cause, f)


def group_by_cause(findings: Iterable[Finding]) -> tuple[tuple[Cause, ...], tuple[Finding, ...]]:
    """``(causes, others)`` for the error findings of a report.

    ``causes``: the planning errors, crowded shapes first, then ground, timing and
    controller findings, each with the findings it explains (a planning finding that
    another one explains, e.g. the avoidance switched off because a shape is crowded, is
    listed under it rather than as a cause of its own). ``others``: the error findings no
    cause explains, in their order. Warnings are in neither.
    """
    errors = [f for f in findings if f.severity == "error"]
    planning = sorted(
        (f for f in errors if f.planning), key=lambda f: _RANK.get(f.check, len(_RANK))
    )
    roots: list[Finding] = []
    caused: dict[int, list[Finding]] = {}
    placed: set[int] = set()
    for f in planning:
        owner = next((c for c in roots if explains(c, f)), None)
        if owner is None:
            roots.append(f)
            caused[id(f)] = []
        else:
            caused[id(owner)].append(f)
        placed.add(id(f))
    others = []
    for f in errors:
        if id(f) in placed:
            continue
        owner = next((c for c in roots if explains(c, f)), None)
        if owner is None:
            others.append(f)
        else:
            caused[id(owner)].append(f)
    # The flight's violations first, then the planning findings they share a cause with.
    causes = tuple(Cause(c, tuple(sorted(caused[id(c)], key=lambda f: f.planning))) for c in roots)
    return causes, tuple(others)


def by_check(fs: Iterable[Finding]) -> list[tuple[str, list[Finding]]]:
    """Findings grouped by ``check``, groups in order of first appearance."""
    out: dict[str, list[Finding]] = {}
    for f in fs:
        out.setdefault(f.check, []).append(f)
    return list(out.items())


def windows_of(fs: Iterable[Finding], most: int = 4) -> str:
    """The distinct windows (``where``) of ``fs`` in order of appearance, as text."""
    seen: list[str] = []
    for f in fs:
        if f.where and f.where not in seen:
            seen.append(f.where)
    text = ", ".join(seen[:most])
    return text + (f" and {len(seen) - most} more" if len(seen) > most else "")


def printable(text: str) -> str:
    """``text`` with every character a terminal could act on (control characters, line
    breaks, bidi overrides...) replaced by '?': names come from files."""
    return "".join(c if c.isprintable() else "?" for c in str(text))
