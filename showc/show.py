"""Plain records that flow through the pipeline.

Everything here is a frozen dataclass with no behaviour beyond small derived
properties: the parsed show (``Show`` and its parts), the flight plan that the
assignment stage produces (``FlightPlan``) and the ``Finding`` records that any
stage may report. Units are SI throughout: metres, seconds, m/s, m/s^2.
Axes: x east, y north, z up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

Vec3 = tuple[float, float, float]
RGB = tuple[int, int, int]

MAX_EXTENT = 100_000.0
"""m: the largest length or coordinate a show may use (100 km). Anything larger is a typo,
and squared distances of ~1e150 m would overflow the assignment and the simulator."""


class ShowcError(Exception):
    """Base of every error showc reports to a user (CLI exit code 2)."""

    exit_code = 2


@dataclass(frozen=True)
class Location:
    """Where something came from in a show file: ``FILE:LINE:COL`` and a key path.

    ``line`` and ``col`` are 1-based; either may be 0 when unknown.
    """

    file: str
    line: int = 0
    col: int = 0
    key: str = ""

    def __str__(self) -> str:
        head = f"{self.file}:{self.line}:{self.col}"
        return f"{head}: {self.key}" if self.key else head


def escaped(text: str) -> str:
    """``text`` with every non-printable character (control characters, lone surrogates,
    bidi overrides) written as its Python escape, so file content never reaches a terminal
    raw. Idempotent on printable text."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class InputError(ShowcError):
    """Invalid input, reported as ``FILE:LINE:COL: key.path: what is wrong``.

    The message and place are stored with non-printable characters escaped (one line,
    nothing raw from the file)."""

    def __init__(self, where: Location | str | None, message: str) -> None:
        self.where = where
        self.message = escaped(message)
        super().__init__(escaped(f"{where}: {message}") if where else self.message)


@dataclass(frozen=True)
class Geofence:
    """Allowed flight volume: an axis-aligned box, or a polygon prism.

    ``polygon`` is a sequence of (x, y) vertices in metres (None for a box given by
    ``xmin..ymax``); ``floor``/``ceiling`` bound z in metres.
    """

    floor: float = 0.0
    ceiling: float = math.inf
    xmin: float = -math.inf
    xmax: float = math.inf
    ymin: float = -math.inf
    ymax: float = math.inf
    polygon: tuple[tuple[float, float], ...] | None = None


@dataclass(frozen=True)
class Limits:
    """The safety envelope every compiled show must satisfy (``limits:`` in the show)."""

    min_separation: float = 1.5  # m, centre to centre, every pair, every moment
    max_speed_xy: float = 8.0  # m/s horizontal
    max_speed_up: float = 3.0  # m/s climb
    max_speed_down: float = 2.0  # m/s descent
    max_acceleration: float = 4.0  # m/s^2, norm of the 3D acceleration
    max_altitude: float = 120.0  # m above the home plane
    arrival_tolerance: float = 0.1  # m, distance to a formation target at `at` and during `hold`
    max_flight_time: float | None = None  # s from take-off to touch-down, per drone
    geofence: Geofence | None = None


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

    @property
    def end(self) -> float:
        """Time the hold ends, s."""
        return self.at + self.hold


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

    @property
    def base_dir(self) -> Path:
        return self.path.parent if self.path else Path.cwd()

    def rng(self, stream: int = 0) -> np.random.Generator:
        """A generator derived from ``seed``; distinct ``stream`` ids give independent streams."""
        return np.random.default_rng([self.seed, stream])


@dataclass(frozen=True)
class Finding:
    """A problem found by any stage (simulation, verification...).

    ``check`` names the limit or rule (``min_separation``, ``max_speed_xy``, ``arrival``...),
    ``drones`` the drone ids involved, ``time`` the show time in s (start of the
    violating interval), ``value``/``limit`` the measured worst value and the limit.
    ``severity`` is ``"error"`` (the show fails, exit 1) or ``"warning"`` (reported, exit 0:
    a margin within 1 % of a limit, an SVG element that is not drawn...). ``planning`` is
    True for what the compiler found before flying anything (a crowded shape, a transition
    too short, targets underground, controller settings): the likely cause of violations in
    its window, so reports list it first and group those violations under it.
    """

    check: str
    message: str
    time: float | None = None
    drones: tuple[int, ...] = ()
    value: float | None = None
    limit: float | None = None
    end: float | None = None  # s, end of the violating interval if known
    where: str = ""  # formation or transition label, e.g. "ring" or "ring -> star"
    severity: str = "error"  # "error" | "warning"
    planning: bool = False  # found while planning, before simulation


@dataclass(frozen=True)
class FlightPlan:
    """Keyframes every drone must pass through, after assignment.

    ``times`` (K,) s, strictly non-decreasing, first 0 and last the landing time.
    ``positions`` (K, N, 3) float64 m: drone i must be at ``positions[k, i]`` at
    ``times[k]``; consecutive equal rows are holds. ``colors`` (K, N, 4) uint8 RGBA at
    each keyframe. ``labels`` (K,) names each keyframe ("home", a formation name,
    or "land"). Segment k runs from keyframe k to k + 1.
    """

    times: np.ndarray
    positions: np.ndarray
    colors: np.ndarray
    labels: tuple[str, ...]

    @property
    def n_drones(self) -> int:
        return int(self.positions.shape[1])

    def segment_label(self, k: int) -> str:
        """Name of segment k (keyframe k to k + 1): ``"a -> b"``, or ``"a"`` when both
        keyframes carry the same label (a hold)."""
        a, b = self.labels[k], self.labels[k + 1]
        return a if a == b else f"{a} -> {b}"

    def segments(self) -> list[tuple[int, float, float, bool]]:
        """(k, t0, t1, is_hold) for every segment k with t1 > t0."""
        out = []
        for k in range(len(self.times) - 1):
            t0, t1 = float(self.times[k]), float(self.times[k + 1])
            if t1 > t0:
                hold = bool(np.array_equal(self.positions[k], self.positions[k + 1]))
                out.append((k, t0, t1, hold))
        return out
