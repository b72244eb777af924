"""What a disturbed flight measured of itself: the ``Trial`` record (plain numbers).

Distances are of the true positions, sampled at the end of every control step (k-d tree
nearest pairs): ``min_separation`` over every pair, ``min_separation_healthy`` over pairs of
drones that never failed. ``collisions`` / ``healthy_collisions``: distinct pairs that came
nearer than the show's min_separation; ``near_misses`` distinct pairs nearer than
``near_miss`` x min_separation, per segment label. ``formation_errors``: per keyframe
(label @ time) the largest distance of a healthy drone to its target, m.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from showc.fly.disturbances import FAULT_MODES
from showc.model import FlightPlan

if TYPE_CHECKING:
    from showc.fly.disturbed import DisturbedStepper


@dataclass(frozen=True)
class Trial:
    """One disturbed flight's measurements (m, s); see the module docstring."""

    seed: int
    min_separation: float
    min_separation_healthy: float
    collisions: int
    healthy_collisions: int
    first_collision: float | None
    near_misses: dict[str, int] = field(default_factory=dict)
    formation_errors: dict[str, float] = field(default_factory=dict)
    faults: tuple[tuple[int, str, float], ...] = ()  # (drone, mode, time s)
    links: dict[str, float] = field(default_factory=dict)
    empty_slots: dict[str, int] = field(default_factory=dict)  # per keyframe, failed drones'
    spares: tuple[tuple[int, int, float], ...] = ()  # (spare, failed drone, slot refilled at s)

    @property
    def max_formation_error(self) -> float:
        return max(self.formation_errors.values(), default=0.0)

    def to_dict(self) -> dict:
        return {
            "seed": self.seed,
            "min_separation": self.min_separation,
            "min_separation_healthy": self.min_separation_healthy,
            "collisions": self.collisions,
            "healthy_collisions": self.healthy_collisions,
            "first_collision": self.first_collision,
            "max_formation_error": self.max_formation_error,
            "near_misses": dict(self.near_misses),
            "formation_errors": dict(self.formation_errors),
            "faults": [list(f) for f in self.faults],
            "links": dict(self.links),
            "empty_slots": dict(self.empty_slots),
            "spares": [list(x) for x in self.spares],
        }


def keyframe_name(plan: FlightPlan, k: int) -> str:
    """'label @ t s' of keyframe k."""
    label = plan.labels[k] if k < len(plan.labels) else str(k)
    return f"{label} @ {float(plan.times[k]):g} s"


def trial_of(stepper: DisturbedStepper, plan: FlightPlan) -> Trial:
    """The ``Trial`` of a finished disturbed run on ``plan``."""
    from showc.fly.disturbed import distinct

    fp = stepper.faults
    n_kf = len(plan.times)
    errors = {keyframe_name(plan, k): e for k, e in sorted(stepper.errors.items()) if k < n_kf - 1}
    near = {
        plan.segment_label(k): distinct(codes) for k, codes in sorted(stepper.near_pairs.items())
    }
    faults = tuple(
        (int(d), FAULT_MODES[int(m)], float(t))
        for d, m, t in zip(fp.drones, fp.modes, fp.times, strict=True)
    )
    return Trial(
        seed=int(stepper.dist.seed),
        min_separation=float(stepper.min_true),
        min_separation_healthy=float(stepper.min_healthy),
        collisions=distinct(stepper.collision_codes),
        healthy_collisions=distinct(stepper.healthy_codes),
        first_collision=stepper.first_collision,
        near_misses=near,
        formation_errors=errors,
        faults=faults,
        links=stepper.links.stats(),
        empty_slots={keyframe_name(plan, k): e for k, e in sorted(stepper.empty_slots.items())},
        spares=stepper.spares.swaps() if stepper.spares is not None else (),
    )
