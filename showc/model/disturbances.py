"""The show file's ``disturbances:`` key: what ``showc robustness`` flies a show in.

A record of plain, validated values (``showc.parse.disturbances`` checks them); ``None``
means the key was not written, so the command's option or its default applies. The
command-line options override every key. The models these values drive are documented in
``showc.fly.disturbances``. Units: m, s, m/s, m/s^2, degrees.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

FAULT_MODE_NAMES = ("drop", "freeze", "drift", "land", "home")


@dataclass(frozen=True)
class DisturbanceSpec:
    """``wind`` m/s at 10 m towards ``direction`` deg, ``gusts`` m/s std, ``shear`` exponent;
    ``noise`` m (0.02 RTK, 1.5 GNSS); ``link_loss`` 0..1, ``link_range`` m, ``dwell`` s;
    ``faults`` drones with ``fault_modes``, ``spares`` (parked drones refill their slots); ``observer``, ``avoidance`` on/off; ``thrust``
    m/s^2; ``trials`` of the campaign and the formation ``tolerance`` m."""

    wind: float | None = None
    gusts: float | None = None
    direction: float | None = None
    shear: float | None = None
    noise: float | None = None
    link_loss: float | None = None
    link_range: float | None = None
    dwell: float | None = None
    faults: int | None = None
    fault_modes: tuple[str, ...] | None = None
    spares: bool | None = None
    observer: bool | None = None
    avoidance: bool | None = None
    thrust: float | None = None
    trials: int | None = None
    tolerance: float | None = None

    def given(self) -> dict[str, object]:
        """The keys the file wrote, with their values."""
        return {
            f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None
        }
