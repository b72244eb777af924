"""Moved to showc.fly.references (and showc.fly.profiles, .settings); kept so existing
imports work."""

from showc.fly.profiles import (
    QUINTIC_PEAK_ACCEL,
    QUINTIC_PEAK_RATE,
    Profile,
    RateBounds,
    _interrupts_kept,
    _solve_nlp,
    bang_bang_duration,
    design_profile,
    rate_bounds,
    shortest_duration,
)
from showc.fly.references import TransitionReference, binding_limit, plan_references
from showc.fly.settings import ReferenceSettings

__all__ = [
    "QUINTIC_PEAK_ACCEL",
    "QUINTIC_PEAK_RATE",
    "Profile",
    "RateBounds",
    "ReferenceSettings",
    "TransitionReference",
    "_interrupts_kept",
    "_solve_nlp",
    "bang_bang_duration",
    "binding_limit",
    "design_profile",
    "plan_references",
    "rate_bounds",
    "shortest_duration",
]
