"""``disturbances:``: the validated key as a ``DisturbanceSpec`` (the schema checks each
value's type and range with FILE:LINE:COL errors; the rules across keys are here).

    disturbances:
      wind: 5            # m/s at 10 m
      gusts: 0.85        # m/s std (default 0.17 x wind)
      direction: 90      # deg, towards; 0 east, 90 north
      noise: 0.02        # m: 0.02 RTK, 1.5 plain GNSS
      link_loss: 0.1
      faults: 5
      fault_modes: [drop, freeze]
      spares: true       # dark parked drones refill the failed drones' slots
      trials: 200

Rules across keys: ``faults`` at most the show's drones; ``fault_modes`` without repeats and
only with ``faults``; ``gusts`` or ``direction`` only with ``wind``.
"""

from __future__ import annotations

from dataclasses import fields

from showc.model import InputError
from showc.model.disturbances import DisturbanceSpec
from showc.parse.schema import _Disturbances
from showc.parse.yaml import Positions


def disturbance_spec(
    m: _Disturbances | None, drones: int, pos: Positions
) -> DisturbanceSpec | None:
    """The ``disturbances:`` mapping ``m`` (validated by the schema) as a record; None when
    the show has no such key."""
    if m is None:
        return None

    def at(key: str) -> object:
        return pos.loc(("disturbances", key))

    if m.faults is not None and m.faults > drones:
        raise InputError(at("faults"), f"{m.faults} is more than the show's {drones} drones")
    modes = tuple(m.fault_modes) if m.fault_modes is not None else None
    if modes is not None:
        if len(set(modes)) != len(modes):
            raise InputError(at("fault_modes"), "each mode at most once")
        if not m.faults:
            raise InputError(
                at("fault_modes"),
                "give faults (how many drones fail) with it",
            )
    for key in ("gusts", "direction"):
        if getattr(m, key) is not None and m.wind is None:
            raise InputError(at(key), "give wind (the mean speed, m/s) with it")
    given = {f.name: getattr(m, f.name) for f in fields(DisturbanceSpec)}  # same key names
    return DisturbanceSpec(**{**given, "fault_modes": modes})
