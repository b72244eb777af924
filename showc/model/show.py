"""The parsed show: what a show file says, validated (``Show`` and its parts).

Frozen dataclasses with no behaviour beyond small derived properties. Units are SI
throughout: metres, seconds, m/s, m/s^2. Axes: x east, y north, z up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from showc.model.disturbances import DisturbanceSpec
from showc.model.errors import Location
from showc.model.limits import Limits

Vec3 = tuple[float, float, float]
RGB = tuple[int, int, int]

MAX_EXTENT = 100_000.0
"""m: the largest length or coordinate a show may use (100 km). Anything larger is a typo,
and squared distances of ~1e150 m would overflow the assignment and the simulator."""


@dataclass(frozen=True)
class ControllerParams:
    """Gains of the switched consensus + avoidance controller (``controller:``).

    ``k1``/``k2`` are None for ``auto`` (designed from the communication graph).
    ``rho_min``/``d`` are None when the show leaves them to be derived: ``rho_min``
    from ``Limits.min_separation``, ``d`` between ``rho_min`` and the formation spacing.
    """

    k1: float | None = 0.85
    k2: float | None = 2.56
    b: float = 10.0
    rho_min: float | None = None
    d: float | None = None
    delta: float = 1.0


@dataclass(frozen=True)
class HomeGrid:
    """The ground grid drones take off from and land on.

    Rows and columns are derived from the fleet size: ``cols = ceil(sqrt(N))``.
    ``origin`` is the centre of the grid (z is normally 0).
    """

    spacing: float = 3.0
    origin: Vec3 = (0.0, 0.0, 0.0)

    def positions(self, n: int) -> np.ndarray:
        """Slot positions, shape (n, 3) float64 in metres, row-major from the south-west."""
        cols = max(1, math.ceil(math.sqrt(n)))
        rows = max(1, math.ceil(n / cols))
        idx = np.arange(n)
        r, c = np.divmod(idx, cols)
        xy = np.stack([c - (cols - 1) / 2.0, r - (rows - 1) / 2.0], axis=1) * self.spacing
        out = np.zeros((n, 3))
        out[:, :2] = xy
        out += np.asarray(self.origin, dtype=float)
        return out


@dataclass(frozen=True)
class ShapeSpec:
    """A formation's target shape as written in the show.

    ``kind`` is the registry key (``circle``, ``sphere``, ``grid``, ``line``, ``box``,
    ``text``, ``svg``, ``mesh``...). ``params`` holds the kind's own mapping (for
    ``svg``/``mesh`` it has ``path`` already resolved to an absolute ``Path``), and the
    keys that sit beside the kind: ``plane`` (``xy``/``xz``/``yz``), ``mode`` (svg:
    ``outline``/``fill``) and ``fill`` (mesh: ``surface``/``volume``).
    """

    kind: str
    params: dict[str, Any] = field(default_factory=dict)
    plane: str = "xz"
    mode: str = "outline"
    fill: str = "surface"
    where: Location | None = None  # the shape mapping in the show file
    keys: dict[str, Location] = field(default_factory=dict)  # where each param key was written

    def loc(self, key: str | None = None) -> Location | None:
        """Location of param ``key`` (or of the shape itself) for error messages."""
        if key is not None and key in self.keys:
            return self.keys[key]
        return self.where


# ---- choreography (issue 15) -------------------------------------------------------------
@dataclass(frozen=True)
class Part:
    """One shape of a composite formation (``parts:``): ``drones`` of the fleet placed with
    their own ``center``/``size``/``rotate``/``color`` at the formation's time."""

    shape: ShapeSpec
    drones: int
    center: Vec3
    size: float | None = None
    rotate: Vec3 = (0.0, 0.0, 0.0)
    color: RGB | None = None
    name: str = ""  # "part 1", or the part's ``name:``
    where: Location | None = None
    lights: tuple[LightEffect, ...] = ()  # layered over the formation's, on this part only


@dataclass(frozen=True)
class Parking:
    """Where drones that a formation leaves out wait (``parking:``), dark.

    ``mode`` ``"air"``: hovering on a grid of ``spacing`` m in ``plane`` around ``center``
    (None: derived, behind the formations, see ``showc.choreography``); ``"ground"``: on
    the home grid (they take off when first needed and land as soon as they are not).
    """

    mode: str = "air"
    center: Vec3 | None = None
    plane: str = "xy"
    spacing: float | None = None
    where: Location | None = None


@dataclass(frozen=True)
class TransitionSpec:
    """How the drones fly into a formation (``transition:``) or land (``landing:``).

    ``style`` ``"synchronized"`` (every drone departs at the segment's start and arrives at
    its end) or ``"staggered"``: drone i departs ``phase_i * depart`` s late and arrives
    ``(1 - phase_i) * arrive`` s early, ``phase_i`` in [0, 1] from ``order``
    (``distance``: its travel, ``height``: its goal's height, top first, ``axis``: its start
    along ``axis``, ``wave``: its start's distance from ``origin``). ``profile`` is the
    velocity profile along each line: ``smooth`` (the minimum-jerk quintic), ``linear``
    (cruise with smooth ramps), ``smooth-in`` / ``smooth-out`` (gentle start / arrival).
    """

    style: str = "synchronized"
    order: str = "distance"
    depart: float = 0.0  # s, departure spread
    arrive: float = 0.0  # s, arrival spread
    profile: str = "smooth"
    axis: Vec3 = (1.0, 0.0, 0.0)
    origin: Vec3 | None = None  # wave centre (None: the formation's center)
    reverse: bool = False
    where: Location | None = None

    @property
    def default(self) -> bool:
        """True when this is today's lockstep, quintic transition."""
        return self.style == "synchronized" and self.profile == "smooth"


@dataclass(frozen=True)
class Motion:
    """A formation that moves during its hold (``motion:``), eased in and out.

    At hold fraction u = ease((t - at) / hold) every drone of the formation is at
    ``pivot + offset u + (1 + (scale - 1) u) R(axis, degrees u) (p - pivot)``: rotated
    ``degrees`` in all about ``axis`` through ``pivot`` (None: the formation's centre),
    scaled by ``scale`` at the end, moved by ``offset`` m. ``ease`` is one of
    ``showc.model.plan.EASINGS``.
    """

    axis: Vec3 = (0.0, 0.0, 1.0)
    degrees: float = 0.0
    offset: Vec3 = (0.0, 0.0, 0.0)
    scale: float = 1.0
    ease: str = "smooth"
    pivot: Vec3 | None = None
    where: Location | None = None


@dataclass(frozen=True)
class LightEffect:
    """One light effect (``lights:`` of a formation), layered over the colours below it.

    ``kind`` is ``solid``, ``fade``, ``gradient``, ``image``, ``sparkle``, ``twinkle``,
    ``pulse`` or ``strobe``; ``params`` holds its checked settings (colours as (r, g, b)
    sRGB 0-255 tuples, times and durations in s, an image's ``file`` as an absolute Path).
    It is lit over ``[start, end)`` s of show time. Nothing in it names a formation, so the
    same record can light a part of one or a transition.
    """

    kind: str
    start: float
    end: float
    params: dict[str, Any] = field(default_factory=dict)
    where: Location | None = None


@dataclass(frozen=True)
class ResolvedTime:
    """A time written in the show file as a beat, bar, cue or ``"m:ss"`` and the seconds
    it resolved to (``showc times`` prints them)."""

    key: str  # the key path, e.g. "formations[1].at"
    written: str  # as written, e.g. "{beat: 64}"
    seconds: float
    where: Location | None = None


@dataclass(frozen=True)
class Formation:
    """One timed formation of the show."""

    name: str
    at: float  # s from show start when the formation must be reached
    hold: float  # s it is held
    shape: ShapeSpec
    center: Vec3  # m, centre of the placed shape's bounding box
    size: float | None = None  # m, largest extent of the placed bounding box
    rotate: Vec3 = (0.0, 0.0, 0.0)  # degrees about x, then y, then z
    color: RGB | None = None  # overrides the shape's own colours
    where: Location | None = None  # the formation's entry in the show file
    # ---- choreography (issue 15): part of the fleet, parts, the transition into it
    drones: int | None = None  # drones taking part (None: the whole fleet, or the parts' sum)
    parts: tuple[Part, ...] = ()  # composite formation: shapes placed at the same time
    transition: TransitionSpec | None = None  # how the drones fly into this formation
    motion: Motion | None = None  # how it moves during its hold (None: it holds still)
    # --- light effects (showc.lights) ---
    lights: tuple[LightEffect, ...] = ()  # layered in order over the hold
    lights_in: str = "blend"  # how colours change in the transition into it: blend, dim, keep
    transition_lights: tuple[LightEffect, ...] = ()  # layered over that transition

    @property
    def end(self) -> float:
        """Time the hold ends, s."""
        return self.at + self.hold


@dataclass(frozen=True)
class Cue:
    """A named moment of the show (``cues:``), s from show start."""

    name: str
    time: float
    where: Location | None = None


@dataclass(frozen=True)
class Music:
    """The show's soundtrack (``music:``) and its beat grid.

    ``file`` is the audio file, absolute and inside the show's folder. Show time t plays
    the track at ``t + offset`` s. ``beats`` (B,) float64 holds beat times in show seconds,
    increasing (from ``bpm``/``first_beat`` or detected from the track); ``beats_per_bar``
    groups them into bars (bar 1 starts at beat 1, ``beats[0]``).
    """

    file: Path
    offset: float = 0.0
    bpm: float | None = None
    beats: np.ndarray = field(default_factory=lambda: np.zeros(0))
    beats_per_bar: int = 4
    where: Location | None = None


@dataclass(frozen=True)
class Show:
    """A validated show file."""

    name: str
    drones: int
    formations: tuple[Formation, ...]
    land: float
    seed: int = 0
    timestep: float = 0.05
    export_rate: float = 10.0
    home: HomeGrid = HomeGrid()
    limits: Limits = Limits()
    controller: ControllerParams = ControllerParams()
    path: Path | None = None  # the show file, if it came from one
    assets: tuple[Path, ...] = ()  # every asset file the show uses (absolute)
    music: Music | None = None  # the soundtrack, if the show has one
    cues: tuple[Cue, ...] = ()  # named moments, in time order
    # ---- choreography (issue 15)
    parking: Parking = Parking()  # where drones a formation leaves out wait
    landing: TransitionSpec | None = None  # how the last formation lands (None: lockstep)
    times: tuple[ResolvedTime, ...] = ()  # every time not written as plain seconds, resolved
    disturbances: DisturbanceSpec | None = None  # what showc robustness flies it in (issue 18)

    @property
    def base_dir(self) -> Path:
        return self.path.parent if self.path else Path.cwd()

    def rng(self, stream: int = 0) -> np.random.Generator:
        """A generator derived from ``seed``; distinct ``stream`` ids give independent streams."""
        return np.random.default_rng([self.seed, stream])
