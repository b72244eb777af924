"""Choreography at 1,000 drones (issue 15): one show per feature, compile time by stage.

``python benchmarks/choreography.py [benchmarks/choreo/*.yaml]`` prints, per show, CPU and
wall seconds of each stage (parse, shapes, plan = assignments + parking + staggers +
movements, planning findings, simulate, lights, verify), the closest approach reached
against ``min_separation``, the fraction of control steps in which the avoidance term was
on for some pair (and of drone-steps), and the verdict.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from showc.choreography import build_plan, formation_targets, planning_findings
from showc.fly.simulate import simulate
from showc.lights import colors_at
from showc.parse import load_show
from showc.verify import verify


def run(path: Path) -> None:
    clock: dict[str, tuple[float, float]] = {}

    def timed(name, fn):
        c, w = time.process_time(), time.perf_counter()
        out = fn()
        clock[name] = (time.process_time() - c, time.perf_counter() - w)
        return out

    show = timed("parse", lambda: load_show(path))
    targets = timed(
        "shapes", lambda: [formation_targets(show, i, f) for i, f in enumerate(show.formations)]
    )
    home = show.home.positions(show.drones)
    plan, trs = timed("plan", lambda: build_plan(show, home, targets))
    planning = timed("findings", lambda: planning_findings(show, targets, plan, trs))
    flight = timed(
        "simulate",
        lambda: simulate(
            plan,
            limits=show.limits,
            params=show.controller,
            timestep=show.timestep,
            export_rate=show.export_rate,
        ),
    )
    pos = np.asarray(flight.positions, dtype=np.float32)
    timed("lights", lambda: colors_at(plan, flight.times))
    report = timed(
        "verify",
        lambda: verify(
            flight.times, pos, limits=show.limits, plan=plan, findings=[*planning, *flight.findings]
        ),
    )
    ca = report.closest_approach
    sep = next(c for c in report.checks if c.name == "min_separation")
    stages = "  ".join(f"{k} {c:.2f}/{w:.2f}" for k, (c, w) in clock.items())
    total_c = sum(c for c, _ in clock.values())
    total_w = sum(w for _, w in clock.values())
    st = flight.stats
    regrouped = [t.stagger.regrouped for t in trs if t.stagger is not None]
    print(
        f"{path.stem}: {show.drones} drones, K = {[len(t.points) for t in targets]}, "
        f"certified {all(t.assignment.certified for t in trs)}, regrouped {regrouped}\n"
        f"  cpu/wall s: {stages}  total {total_c:.1f}/{total_w:.1f}\n"
        f"  closest {sep.value:.3f} m (min_separation {show.limits.min_separation:g} m; {ca}), "
        f"avoidance on in {100 * st['avoidance_active_fraction']:.1f} % of steps, "
        f"{100 * st['avoidance_drone_fraction']:.3f} % of drone-steps; "
        f"{'PASS' if report.ok else 'FAIL'}"
    )
    if not report.ok:
        print(report.summary())


if __name__ == "__main__":
    paths = [Path(p) for p in sys.argv[1:]] or sorted(Path("benchmarks/choreo").glob("*.yaml"))
    for p in paths:
        run(p)
        sys.stdout.flush()
