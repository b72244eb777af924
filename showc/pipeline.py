"""The whole compiler as one library call: ``compile_show(path) -> CompiledShow``.

parse -> shapes -> assign -> simulate -> verify. Writing files (MCAP, CSV) is left to
``showc.export`` so that notebooks can compile and inspect a show without touching disk.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from showc.assign import Assignment, assign
from showc.lights import colors_at
from showc.parse import load_show
from showc.shapes import Targets, sample_formation
from showc.show import Finding, FlightPlan, InputError, Limits, Show
from showc.simulate import Flight, simulate
from showc.verify import Report, verify

Progress = Callable[[str, float], None]
"""Progress callback: (stage name, fraction done in [0, 1])."""

STANDBY_RGBA = (48, 48, 48, 255)  # dim white on the ground, so parked drones stay visible


@dataclass(frozen=True)
class Transition:
    """One assignment between consecutive keyframe sets (take-off, formation changes, landing)."""

    label: str  # "home -> ring", "ring -> star", "star -> land"
    assignment: Assignment


@dataclass(frozen=True)
class CompiledShow:
    """Everything the compiler produced for one show.

    ``times`` (T,) s at the export rate; ``positions`` (T, N, 3) float32 m, exactly what is
    exported and verified; ``colors`` (T, N, 4) uint8 RGBA.
    """

    show: Show
    targets: tuple[Targets, ...]
    transitions: tuple[Transition, ...]
    plan: FlightPlan
    flight: Flight
    times: np.ndarray
    positions: np.ndarray
    colors: np.ndarray
    report: Report
    findings: tuple[Finding, ...] = ()  # found while planning (before verification)

    @property
    def name(self) -> str:
        return self.show.name

    @property
    def limits(self) -> Limits:
        return self.show.limits

    @property
    def ok(self) -> bool:
        return self.report.ok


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


def spacing_findings(
    show: Show, targets: list[Targets] | tuple[Targets, ...], plan: FlightPlan
) -> list[Finding]:
    """A Finding for every formation whose best spacing is below ``min_separation``.

    Names the closest pair of drones (ids after assignment), the spacing reached, the
    spacing needed and the size at which the shape would fit.
    """
    need = show.limits.min_separation
    out = []
    for f, t in zip(show.formations, targets, strict=True):
        if t.spacing >= need:
            continue
        k = plan.labels.index(f.name)
        pts = plan.positions[k]
        dist, nn = cKDTree(pts).query(pts, k=2)
        i = int(np.argmin(dist[:, 1]))
        j = int(nn[i, 1])
        extent = float(np.ptp(t.points, axis=0).max())
        fit = extent * need / max(t.spacing, 1e-9)
        out.append(
            Finding(
                check="min_separation",
                message=(
                    f"formation {f.name!r}: targets are at best {t.spacing:.2f} m apart "
                    f"(drones {min(i, j)} and {max(i, j)}), "
                    f"{need:g} m needed; at {show.drones} drones it fits at size >= {fit:.1f} m "
                    f"(now {extent:.1f} m)"
                ),
                time=f.at,
                end=f.end,
                drones=(min(i, j), max(i, j)),
                value=t.spacing,
                limit=need,
                where=f.name,
            )
        )
    return out


def compile_show(source: str | Path | Show, *, progress: Progress | None = None) -> CompiledShow:
    """Compile a show file (or a parsed :class:`Show`) into verified trajectories.

    Raises :class:`showc.show.InputError` for invalid input. Safety problems do not raise:
    they are in ``result.report`` (``result.ok`` is False).
    """
    show = source if isinstance(source, Show) else load_show(source)
    say = progress or (lambda stage, frac: None)
    n = show.drones
    targets = []
    for i, f in enumerate(show.formations):
        say(f"shape {f.name}", i / len(show.formations))
        targets.append(sample_formation(f, n, limits=show.limits, rng=show.rng(i + 1)))
    say("shapes", 1.0)
    home = show.home.positions(n)
    say("assign", 0.0)
    plan, transitions = build_plan(show, home, targets)
    say("assign", 1.0)
    try:
        flight = simulate(
            plan,
            limits=show.limits,
            params=show.controller,
            timestep=show.timestep,
            export_rate=show.export_rate,
            progress=lambda frac: say("simulate", frac),
        )
    except InputError as e:  # e.g. a show too long for memory: name the show file
        raise InputError(e.where or (str(show.path) if show.path else None), e.message) from None
    positions = np.asarray(flight.positions, dtype=np.float32)
    colors = colors_at(plan, flight.times)
    say("verify", 0.0)
    findings = [*spacing_findings(show, targets, plan), *flight.findings]
    report = verify(
        flight.times, positions, limits=show.limits, plan=plan, findings=findings, name=show.name
    )
    say("verify", 1.0)
    return CompiledShow(
        show=show,
        targets=tuple(targets),
        transitions=transitions,
        plan=plan,
        flight=flight,
        times=np.asarray(flight.times, dtype=float),
        positions=positions,
        colors=colors,
        report=report,
        findings=tuple(findings),
    )
