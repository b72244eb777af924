"""The verifier's records: check names and tolerances, ``VerifyOptions``, ``Check``,
``Window``, ``Series`` and ``Report`` (data with thin rendering methods).

Every check family and every rendering imports this module; it imports none of them
(the renderings are loaded on first use by ``Report``'s methods).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from showc.model import Finding, Limits
from showc.model.causes import Cause, group_by_cause

SCHEMA = "showc.verify.report"
_WINDOWED = {
    "min_separation",
    "max_speed_xy",
    "max_speed_up",
    "max_speed_down",
    "max_acceleration",
    "max_altitude",
    "ground",
    "geofence",
    "arrival",
    "hold",
}
SCHEMA_VERSION = 1
NEAR_LIMIT = 0.01
"""A passing check whose worst value is within this fraction of its limit (1 %: 1.507 m
against min_separation 1.5 m) is reported as a warning: it passes (exit 0), but barely."""
# How far (m) below the home plane a drone may dip (float32 noise at touch-down) before the
# ``ground`` check calls it flying into the ground.
GROUND_TOLERANCE = 0.01
GEOFENCE_TOLERANCE = 0.01  # m outside the geofence that is float32 noise, not a violation

# Check names in report order, with their unit and sense ("max": value must stay <= limit,
# "min": value must stay >= limit).
_CHECKS: dict[str, tuple[str, str]] = {
    "finite": ("", "max"),
    "min_separation": ("m", "min"),
    "max_speed_xy": ("m/s", "max"),
    "max_speed_up": ("m/s", "max"),
    "max_speed_down": ("m/s", "max"),
    "max_acceleration": ("m/s^2", "max"),
    "max_altitude": ("m", "max"),
    "ground": ("m", "max"),
    "geofence": ("m", "max"),
    "arrival": ("m", "max"),
    "hold": ("m", "max"),
    "land": ("m", "max"),
    "max_flight_time": ("s", "max"),
}
# Unit and sense of checks that earlier stages report (for "worst" in grouped lines).
_STAGE_CHECKS: dict[str, tuple[str, str]] = {"barrier": ("m", "min")}


@dataclass(frozen=True)
class VerifyOptions:
    """Tuning of the verifier; none of it changes what is checked, only how fast.

    ``skin`` (m): extra broad-phase radius; a candidate pair list is reused across frames
    while no drone strays more than ``skin / 2`` from the fleet's fitted common motion
    (translation, rotation, uniform scale). ``horizon`` (m, None for ``2 * min_separation``):
    separations below it are reported exactly in the per-frame series and the closest
    approach; above it the series is clipped to ``horizon`` (the true value is at least
    that). ``chunk``: frames per vectorised block of the per-drone checks. ``block``:
    pair-intervals per vectorised block of the separation narrow phase (sized for cache).
    ``max_pairs``: most candidate pairs listed at once; a degenerate input that needs more
    fails ``min_separation`` for that stretch instead of exhausting memory. ``max_epoch``:
    most frames one candidate list covers. ``float32_screen``: for float32 input run the
    pair narrow phase in float32 and re-evaluate in float64 every pair that comes within
    ``screen_margin`` (m) of ``min_separation`` (plus the float32 rounding bound of the
    pair's relative positions, which grows with their magnitude: long segments).
    ``max_findings``: most violations listed per check (the first to start); the rest are
    counted exactly (``Check.count``) and stand as one "... and K more" finding, so a show
    that violates everywhere costs memory for the answer, not for every violation.
    ``max_fence_work``: most element operations spent on the exact excursions of segments
    near a polygon geofence (a few per vertex pair of nearby edges); beyond it the rest
    fails ``geofence`` as not verified.
    """

    skin: float = 2.0
    horizon: float | None = None
    chunk: int = 128
    block: int = 1 << 15
    max_pairs: int = 20_000_000
    max_epoch: int = 600
    float32_screen: bool = True
    screen_margin: float = 1e-3
    max_findings: int = 1000
    max_fence_work: int = 2_000_000_000


@dataclass(frozen=True)
class Check:
    """Outcome of one limit.

    ``value`` is the worst value seen over the whole show (smallest separation, largest
    speed...), at ``time`` (s) for ``drones``; ``count`` the number of violations (merged
    intervals). ``sense`` is ``"max"`` (value must be <= limit) or ``"min"``. ``exact`` is
    False when ``value`` is only a bound (separation above the horizon).
    """

    name: str
    passed: bool
    value: float | None
    limit: float | None
    unit: str = ""
    sense: str = "max"
    drones: tuple[int, ...] = ()
    time: float | None = None
    count: int = 0
    exact: bool = True
    skipped: bool = False


@dataclass(frozen=True)
class Window:
    """A formation (hold) or transition window of the plan, ``start``..``end`` s."""

    label: str
    kind: str  # "formation" | "transition" | "show"
    start: float
    end: float


@dataclass(frozen=True)
class Series:
    """Per-frame worst values, every array (T,) aligned with ``times``.

    ``min_separation[k]``: smallest distance between any two drones over the continuous
    trajectory in [t_{k-1}, t_{k+1}] (clipped at ``horizon``); ``speed_xy``, ``speed_up``,
    ``speed_down``: largest segment speed of any drone on the segments touching frame k;
    ``acceleration``: largest acceleration norm at frame k (0 at the first and last frame);
    ``altitude``: highest drone at frame k above the home plane. ``pairs`` (T, 2) int64 the
    closest pair per frame (-1 when none within ``horizon``).
    """

    times: np.ndarray
    min_separation: np.ndarray
    pairs: np.ndarray
    speed_xy: np.ndarray
    speed_up: np.ndarray
    speed_down: np.ndarray
    acceleration: np.ndarray
    altitude: np.ndarray
    horizon: float


@dataclass(frozen=True)
class Report:
    """Result of ``verify``: one ``Check`` per limit, every violation, per-frame series."""

    checks: tuple[Check, ...]
    findings: tuple[Finding, ...]
    series: Series
    windows: tuple[Window, ...]
    limits: Limits
    n_drones: int
    name: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True when every check passed and no error finding was reported (warnings pass)."""
        return all(c.passed for c in self.checks) and not any(
            f.severity == "error" for f in self.findings
        )

    @property
    def violations(self) -> tuple[Finding, ...]:
        """Alias of ``findings``: every violation (merged time interval per drone/pair)."""
        return self.findings

    def check(self, name: str) -> Check:
        """The check called ``name`` (KeyError if absent)."""
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(name)

    @property
    def closest_approach(self) -> dict[str, Any]:
        """Smallest separation over the show: ``distance`` m, ``time`` s, ``drones`` pair.

        ``exact`` is False when no pair came nearer than the horizon (distance is then a
        lower bound).
        """
        c = self.check("min_separation")
        return {"distance": c.value, "time": c.time, "drones": list(c.drones), "exact": c.exact}

    @property
    def peaks(self) -> dict[str, dict[str, Any]]:
        """Peak speed / acceleration / altitude: ``{name: {value, time, drone}}``."""
        out = {}
        for name in (
            "max_speed_xy",
            "max_speed_up",
            "max_speed_down",
            "max_acceleration",
            "max_altitude",
        ):
            try:
                c = self.check(name)
            except KeyError:
                continue
            out[name] = {
                "value": c.value,
                "time": c.time,
                "drone": c.drones[0] if c.drones else None,
            }
        return out

    # ------------------------------------------------------------------ causes
    @property
    def causes(self) -> tuple[Cause, ...]:
        """Errors found while planning, each with the violations it explains (cause first)."""
        return group_by_cause(self.findings)[0]

    @property
    def warnings(self) -> tuple[Finding, ...]:
        """What passes but deserves a look: warning findings (e.g. SVG elements not drawn)
        and every check whose worst value is within ``NEAR_LIMIT`` (1 %) of its limit."""
        given = [f for f in self.findings if f.severity == "warning"]
        named = {f.check for f in given}
        near = [
            _with_where(w, self.windows)
            for c in self.checks
            if c.name not in named and (w := _near_limit(c))
        ]
        return tuple(given) + tuple(near)

    # ------------------------------------------------------------------ renderings
    # Thin methods for the public API; the renderings live in showc.render (imported on
    # first use, so the verifier never loads the writers or matplotlib).
    def summary(self, *, max_violations: int = 5) -> str:
        """Human summary (``showc.render.text.summary``)."""
        from showc.render.text import summary

        return summary(self, max_violations=max_violations)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict in the schema ``showc.verify.report`` v1
        (``showc.render.json.to_dict`` documents the keys)."""
        from showc.render.json import to_dict

        return to_dict(self)

    def to_json(self, *, indent: int | None = 2) -> str:
        """``to_dict`` as JSON text (non-finite numbers become null)."""
        from showc.render.json import to_json

        return to_json(self, indent=indent)

    def to_junit(self) -> str:
        """JUnit XML, one testcase per check per window (``showc.render.junit.to_junit``)."""
        from showc.render.junit import to_junit

        return to_junit(self)

    def plot(self, path: str | Path) -> Path:
        """Write the time-series plot to ``path`` (.png, .svg or .html;
        ``showc.render.plot.plot``)."""
        from showc.render.plot import plot

        return plot(self, path)

    def _html(self, svg: str) -> str:
        """The HTML page around an SVG plot (``showc.render.html.html``)."""
        from showc.render.html import html

        return html(self, svg)


def _fmt(v: float | None) -> str:
    return "-" if v is None else f"{v:.3f}"


def _span(times: np.ndarray) -> tuple[float, float]:
    return (float(times[0]), float(times[-1])) if len(times) else (0.0, 0.0)


def _in_window(f: Finding, w: Window, *, last: bool) -> bool:
    if f.time is None:
        return False
    s = float(f.time)
    e = float(f.end) if f.end is not None else s
    if w.end <= w.start:
        return s <= w.start <= e
    if e > s:
        return s < w.end and e > w.start
    return w.start <= s < w.end or (last and s == w.end)


def _with_where(f: Finding, windows: tuple[Window, ...]) -> Finding:
    if f.where or f.time is None:
        return f
    for i, w in enumerate(windows):
        if _in_window(f, w, last=i == len(windows) - 1):
            return dataclasses.replace(f, where=w.label)
    return f


def _near_limit(c: Check) -> Finding | None:
    """A warning when passing check ``c`` has its worst value within ``NEAR_LIMIT`` of its
    limit (on the side the limit binds), else None."""
    if c.name not in _CHECKS or c.name == "finite" or c.skipped or not c.passed or not c.exact:
        return None
    if c.value is None or c.limit is None or not (c.limit > 0 and math.isfinite(c.value)):
        return None
    spare = (c.value - c.limit if c.sense == "min" else c.limit - c.value) / c.limit
    if not 0.0 <= spare < NEAR_LIMIT:
        return None
    op = ">=" if c.sense == "min" else "<="
    txt = (
        f"worst {_fmt(c.value)} {c.unit} is within {100 * NEAR_LIMIT:g} % of the limit "
        f"({op} {c.limit:g} {c.unit}), {100 * spare:.2f} % to spare"
    )
    if c.drones:
        txt += " (drones " + ",".join(str(d) for d in c.drones[:6])
        txt += f" at t={c.time:.2f} s)" if c.time is not None else ")"
    return Finding(
        c.name, txt, c.time, tuple(c.drones), c.value, c.limit, end=c.time, severity="warning"
    )
