"""The most computing a show may ask for, checked before any work starts.

A show file is small and may come from anyone: a typo such as ``land: 1e7`` or
``timestep: 1e-9`` must be refused with a clear line at once, not after hours or gigabytes.
The parser checks a show against :data:`DEFAULT` before sampling any shape; the simulator
checks again with its own settings before it allocates the trajectory.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from showc.model.errors import InputError

STEP_COST_DRONES = 500
"""A control step costs about as much as this many drones of work besides the drones
themselves (neighbour lists, references, bookkeeping), so work = steps x (N + 500)."""


class SizeLimits(Protocol):
    max_steps: int
    max_work: float
    max_position_bytes: int


@dataclass(frozen=True)
class Budget:
    """``max_steps`` control steps; ``max_work`` steps x (drones + STEP_COST_DRONES): 1e9 is a
    few minutes (50,000 drones fly 10 minutes at 0.05 s, 20,000 drones 27);
    ``max_position_bytes`` exported (T, N, 3) float32 positions: 4 GiB is ~9 GB compile peak."""

    max_steps: int = 100_000_000
    max_work: float = 1e9
    max_position_bytes: int = 4 << 30


DEFAULT = Budget()


def check_size(
    land: float, frames: int, n: int, timestep: float, budget: SizeLimits = DEFAULT
) -> None:
    """InputError, before anything is allocated, when the show costs more than ``budget``
    allows: work = (land / timestep + frames) control steps x (n + STEP_COST_DRONES) above
    ``max_work``, or exported positions (frames x n x 3 float32) above ``max_position_bytes``.
    ``land`` and ``timestep`` in s, ``frames`` exported frames, ``n`` drones. The message says
    what to change (timestep, land, export_rate or the fleet)."""
    steps = land / timestep + frames  # every frame is also a step boundary
    work = steps * (n + STEP_COST_DRONES)
    if steps > budget.max_steps or work > budget.max_work:
        room = min(budget.max_work / (n + STEP_COST_DRONES), budget.max_steps) - frames
        need = land / room if room > 0 else math.inf
        fix = (
            f"raise timestep to at least {need:.2g} s, or shorten the show (land)"
            if need <= 0.5  # the show file's largest timestep
            else "shorten the show (land) or fly fewer drones"
            + (", and lower export_rate" if room <= 0 else "")
        )
        raise InputError(
            None,
            f"land = {land:g} s at timestep {timestep:g} s is {steps:,.0f} control steps for "
            f"{n:,} drone{'s' if n != 1 else ''}, over the budget of {budget.max_work:.2g} "
            f"(steps x (drones + {STEP_COST_DRONES}), a few minutes of computing): {fix}",
        )
    need_bytes = frames * n * 3 * 4
    if need_bytes > budget.max_position_bytes:
        raise InputError(
            None,
            f"{frames:,} frames x {n:,} drones needs {need_bytes / 2**30:.1f} GiB of positions "
            f"(at most {budget.max_position_bytes / 2**30:.0f} GiB): shorten the show "
            "(land) or lower export_rate",
        )
