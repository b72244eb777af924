"""One trial of a campaign: the seeds, the disturbed flight, its verdict, its replay.

A campaign of seed S flies trial i with seed ``trial_seeds(S, n)[i]`` (distinct 32-bit
integers from ``numpy.random.SeedSequence(S)``); everything random in a trial comes from
its own seed, so ``replay`` (``showc preview SHOW.yaml --trial SEED``) flies it again, bit
for bit. A trial passes when no pair of drones (failed ones included) comes nearer than
the show's ``min_separation`` and every healthy drone reaches every formation within
``tolerance`` m.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from showc.fly.disturbances import Disturbances
from showc.fly.simulate import Flight, simulate
from showc.model import ControllerParams, FlightPlan, Limits


@dataclass(frozen=True)
class CampaignOptions:
    """``trials`` flights from campaign ``seed``; ``tolerance`` (m) a formation's pass."""

    trials: int = 20
    seed: int = 0
    tolerance: float = 0.5


@dataclass(frozen=True)
class FlightSetup:
    """What a worker needs to fly the plan (the show's simulation inputs); ``references``
    the plan's transition references, designed once for every trial (``prepared``)."""

    plan: FlightPlan
    limits: Limits
    params: ControllerParams
    timestep: float
    export_rate: float
    references: tuple | None = None

    def prepared(self) -> FlightSetup:
        """This setup with its references designed (the same for every trial: the
        reference profiles depend on the plan and the limits only)."""
        if self.references is not None:
            return self
        from showc.fly.references import plan_references
        from showc.fly.settings import SimSettings

        refs = plan_references(self.plan, self.limits, SimSettings().reference)
        return replace(self, references=refs)


def trial_seeds(seed: int, n: int) -> list[int]:
    """n distinct trial seeds of campaign ``seed`` (32-bit, reproducible)."""
    out: list[int] = []
    state = np.random.SeedSequence(int(seed))
    while len(out) < n:  # SeedSequence words are distinct with near certainty; make sure
        words = state.generate_state(2 * n + 8, dtype=np.uint32).tolist()
        seen = set(out)
        out.extend(w for w in dict.fromkeys(words) if w not in seen)
        state = np.random.SeedSequence(int(seed) + len(out) + 1)
    return out[:n]


def fly(setup: FlightSetup, dist: Disturbances) -> Flight:
    """The disturbed flight of ``setup`` under ``dist``."""
    return simulate(
        setup.plan,
        limits=setup.limits,
        params=setup.params,
        timestep=setup.timestep,
        export_rate=setup.export_rate,
        disturbances=dist,
        references=setup.references,
    )


def run_trial(setup: FlightSetup, dist: Disturbances, tolerance: float) -> dict:
    """One trial (the task a worker runs): the ``Trial`` as a dict plus ``passed``,
    ``healthy_passed`` (no pair of healthy drones too near, formations reached) and
    ``cpu_s`` (this process's CPU seconds for the flight)."""
    import time

    c0 = time.process_time()
    flight = fly(setup, dist)
    assert flight.trial is not None
    tr = flight.trial
    reached = tr.max_formation_error <= tolerance
    out = tr.to_dict()
    out["passed"] = tr.collisions == 0 and reached
    out["healthy_passed"] = tr.healthy_collisions == 0 and reached
    out["formations_reached"] = reached
    out["cpu_s"] = time.process_time() - c0
    return out


def replay(compiled, dist: Disturbances):
    """A compiled show (``showc.pipeline.CompiledShow``) flown again under ``dist``: the
    same record with the disturbed flight's positions and their verification report."""
    from showc.verify import verify

    show = compiled.show
    setup = FlightSetup(
        compiled.plan, show.limits, show.controller, show.timestep, show.export_rate
    )
    flight = fly(setup, dist)
    positions = np.asarray(flight.positions, dtype=np.float32)
    findings = (*(f for f in compiled.findings if f.planning), *flight.findings)
    report = verify(
        flight.times,
        positions,
        limits=show.limits,
        plan=compiled.plan,
        findings=findings,
        name=show.name,
    )
    return replace(compiled, flight=flight, positions=positions, report=report)
