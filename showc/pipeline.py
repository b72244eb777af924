"""The whole compiler as one library call: ``compile_show(path) -> CompiledShow``.

The stages in order: parse (``showc.parse``) -> shapes (``showc.shapes``) -> choreography
(``showc.choreography``: assignments, keyframes, planning findings) -> simulate -> lights
-> verify. Writing files (MCAP, CSV) is left to ``showc.export`` so that notebooks can
compile and inspect a show without touching disk.
"""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from showc.choreography import (
    FLIGHT_SPACING,
    GROUND_CLEARANCE,
    STANDBY_RGBA,
    Transition,
    build_plan,
    formation_size,
    formation_targets,
    ground_findings,
    planning_findings,
    shape_warnings,
    spacing_findings,
)
from showc.fly.simulate import Flight, simulate
from showc.lights import colors_at
from showc.model import Finding, FlightPlan, InputError, Limits, Show
from showc.parse import load_show
from showc.shapes import Targets, sample_formation
from showc.verify import Report, verify

# Planning moved to showc.choreography; these names stay importable from here.
__all__ = [
    "FLIGHT_SPACING",
    "GROUND_CLEARANCE",
    "STANDBY_RGBA",
    "CompiledShow",
    "Progress",
    "StageTime",
    "Stopwatch",
    "Transition",
    "build_plan",
    "compile_show",
    "peak_rss_mb",
    "stage_summary",
    "ground_findings",
    "planning_findings",
    "shape_warnings",
    "spacing_findings",
]

Progress = Callable[[str, float], None]
"""Progress callback: (stage name, fraction done in [0, 1])."""


@dataclass(frozen=True)
class StageTime:
    """One stage of a compile: ``wall`` and ``cpu`` seconds (this process, all threads) and
    ``peak_mb``, the process's peak resident memory so far at the stage's end, MB (None
    where the platform does not say)."""

    stage: str
    wall: float
    cpu: float
    peak_mb: float | None


def peak_rss_mb() -> float | None:
    """Peak resident set size of this process so far, MB (``getrusage``'s ``ru_maxrss``;
    None on platforms without the ``resource`` module)."""
    try:
        import resource
    except ImportError:  # Windows
        return None
    kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return kb / 2**20 if sys.platform == "darwin" else kb / 1024  # macOS says bytes


def stage_summary(stages: list[StageTime] | tuple[StageTime, ...]) -> str:
    """The end-of-run summary ``showc compile`` prints: wall and CPU seconds per stage, their
    total and the process's peak resident memory (now, so it covers every stage)."""
    lines = ["stage        wall s    CPU s"]
    lines += [f"  {st.stage:<9} {st.wall:8.2f} {st.cpu:8.2f}" for st in stages]
    wall, cpu = sum(st.wall for st in stages), sum(st.cpu for st in stages)
    lines.append(f"  {'total':<9} {wall:8.2f} {cpu:8.2f}")
    peak = peak_rss_mb()
    lines.append("peak memory: " + ("unknown" if peak is None else f"{peak:,.0f} MB resident"))
    return "\n".join(lines)


@dataclass
class Stopwatch:
    """Collects :class:`StageTime` records: ``with watch.stage("simulate"): ...``."""

    stages: list[StageTime] = field(default_factory=list)

    @contextlib.contextmanager
    def stage(self, name: str) -> Iterator[None]:
        wall0, cpu0 = time.perf_counter(), time.process_time()
        try:
            yield
        finally:
            self.stages.append(
                StageTime(
                    name,
                    time.perf_counter() - wall0,
                    time.process_time() - cpu0,
                    peak_rss_mb(),
                )
            )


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
    # Seconds and peak memory per stage, in order: parse (when given a path), shapes,
    # assign (build_plan: assignments, parking, staggers, motions), plan (the planning
    # findings), simulate, lights, verify. Never written to any output (those are
    # deterministic); `showc compile` prints them with its own export stage.
    stages: tuple[StageTime, ...] = ()

    @property
    def name(self) -> str:
        return self.show.name

    @property
    def limits(self) -> Limits:
        return self.show.limits

    @property
    def ok(self) -> bool:
        return self.report.ok


def compile_show(source: str | Path | Show, *, progress: Progress | None = None) -> CompiledShow:
    """Compile a show file (or a parsed :class:`Show`) into verified trajectories.

    Raises :class:`showc.model.InputError` for invalid input. Safety problems do not raise:
    they are in ``result.report`` (``result.ok`` is False).
    """
    watch = Stopwatch()
    if isinstance(source, Show):
        show = source
    else:
        with watch.stage("parse"):
            show = load_show(source)
    say = progress or (lambda stage, frac: None)
    n = show.drones
    targets = []
    with watch.stage("shapes"):
        for i, f in enumerate(show.formations):
            say(f"shape {f.name}", i / len(show.formations))
            k = formation_size(show, f)  # drones taking part (issue 15: part of the fleet)
            targets.append(
                formation_targets(show, i, f)
                if f.parts
                else sample_formation(f, k, limits=show.limits, rng=show.rng(i + 1))
            )
        say("shapes", 1.0)
    home = show.home.positions(n)
    say("assign", 0.0)
    with watch.stage("assign"):
        plan, transitions = build_plan(show, home, targets)
    say("assign", 1.0)
    # Found before anything is flown: the likely causes of what the flight then violates.
    with watch.stage("plan"):
        planning = planning_findings(show, targets, plan, transitions)
    try:
        with watch.stage("simulate"):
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
    positions = np.asarray(flight.positions, dtype=np.float32)  # the flight's own array
    with watch.stage("lights"):
        colors = colors_at(plan, flight.times, show=show)
    say("verify", 0.0)
    findings = [*planning, *flight.findings]
    with watch.stage("verify"):
        report = verify(
            flight.times,
            positions,
            limits=show.limits,
            plan=plan,
            findings=findings,
            name=show.name,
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
        stages=tuple(watch.stages),
    )
