"""Simulator options beyond the show's ``controller:`` block (frozen records, no logic).

``ReferenceSettings``: how much of each limit a transition's reference profile may use.
``SimSettings``: pinning, graph weight, saturations, the Verlet skin, sub-steps and the
size guards. Both are passed as arguments (no globals); defaults are what ``showc`` flies.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from showc.model.budget import DEFAULT as _BUDGET


@dataclass(frozen=True)
class ReferenceSettings:
    """How much of each limit the reference may use (the rest is feedback headroom).

    ``margins`` are (speed, acceleration) fractions of the limits tried in turn; a
    transition that fits none of them is reported (the last keeps a little headroom for
    the feedback and the profile's sub-percent overshoot between NLP knots).
    ``intervals`` is the number of constant-jerk pieces of an NLP profile.
    """

    margins: tuple[tuple[float, float], ...] = ((0.95, 0.8), (0.98, 0.9), (0.995, 0.97))
    intervals: int = 48


@dataclass(frozen=True)
class SimSettings:
    """Simulator settings beyond the show's ``controller:`` block.

    ``pinning`` virtual-leader gain g on every drone (so alpha of L + g I is g);
    ``ring_weight`` a_ij of the directed ring; ``sat_position`` (m) / ``sat_velocity`` (m/s) saturation of the
    error terms; ``skin`` (m) Verlet skin, or, when ``skin_steps`` > 0, chosen at each
    rebuild as ``skin_steps`` steps at the current relative speed, within ``skin_range`` (m)
    (hovering formations then keep a short list and never rebuild; fast transitions
    rebuild about every skin_steps / 2 steps); ``max_substeps`` per step; ``gap_fraction``
    the share of a pair's gap to rho_min it may close in one sub-step.
    """

    pinning: float = 1.0
    ring_weight: float = 1.0
    sat_position: float = 2.0
    sat_velocity: float = 2.0
    skin: float = 2.0
    skin_steps: float = 16.0
    skin_range: tuple[float, float] = (1.0, 3.0)
    max_substeps: int = 64
    gap_fraction: float = 0.5
    reference: ReferenceSettings = field(default_factory=ReferenceSettings)
    # Guards against shows that cannot fit a machine (a typo like land: 1e7 or timestep:
    # 1e-9), refused with a clear message before anything large is allocated: the
    # showc.model.budget limits (work = steps x (drones + STEP_COST_DRONES)).
    max_steps: int = _BUDGET.max_steps
    max_work: float = _BUDGET.max_work
    max_position_bytes: int = _BUDGET.max_position_bytes  # exported (T, N, 3) float32
