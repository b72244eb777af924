"""Moved to showc.fly.simulate (and showc.fly.gains, .stepper, .paper, .settings); kept so
existing imports work."""

from showc.fly.gains import keyframe_spacings, resolve_gains
from showc.fly.paper import ConsensusRun, simulate_consensus
from showc.fly.settings import SimSettings
from showc.fly.simulate import Flight, _check_size, export_times, simulate, step_grid
from showc.fly.stepper import Stepper as _Stepper
from showc.model.budget import STEP_COST_DRONES

__all__ = [
    "ConsensusRun",
    "STEP_COST_DRONES",
    "Flight",
    "SimSettings",
    "_Stepper",
    "_check_size",
    "export_times",
    "keyframe_spacings",
    "resolve_gains",
    "simulate",
    "simulate_consensus",
    "step_grid",
]
