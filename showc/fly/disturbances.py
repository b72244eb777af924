"""What the real world adds to a flight: the disturbance records (frozen, no logic).

``Disturbances`` bundles the models below; ``simulate(..., disturbances=None)`` (the
default) flies the perfect world exactly as before. Every random draw of a trial comes
from its ``seed``, one independent stream per model, so switching one model on or off
leaves the others' draws unchanged. Units: m, s, m/s, m/s^2.

Models (the modules that implement them in brackets):

``Wind`` (``fly.wind``): mean wind W from ``direction`` (deg, the way it blows towards,
0 = +x east, 90 = +y north), growing with height as W (max(z, 1 m) / 10 m)^shear, plus
Dryden turbulence: each horizontal component of the gust is a first-order Gauss-Markov
process (the Dryden longitudinal shaping filter, time constant L / max(W, 1 m/s)) of
standard deviation ``gusts`` (m/s, default 0.17 W, the low-altitude Dryden intensity at
30 m), the vertical one of ``gusts`` / 1.7. A share ``local`` of the gust is drawn per drone
(length ``local_length``), the rest is common to the swarm (length ``length``). The air
pushes a drone with a = ``drag`` (wind + gust) (linearised drag, 1/s).

``Noise`` (``fly.noise``): what a drone believes its position is = true + ``bias`` (a
constant per drone and trial) + a Gauss-Markov wander of std ``drift`` and time constant
``drift_time`` + white noise ``white`` (all std per axis, m; vertical x ``vertical``);
velocity measured with white noise ``velocity`` (m/s). The drone flies on its navigation
filter's estimate (the GNSS / IMU fusion of a flight controller): the receiver's white
noise reaches the controller through a first-order low-pass of time constant
``filter_time`` s (0: raw fixes), std white sqrt(h / (2 filter_time)) at step h; the bias and
the wander (slow) pass unchanged. ``Noise.preset(sigma)``: RTK is ``preset(0.02)``, plain
GNSS ``preset(1.5)``.

``Links`` (``fly.links``): the consensus graph of a disturbed flight is the directed
circulant graph with ``offsets`` (drone i receives from i - o; 1..5 by default, each edge
weighted 1 / len(offsets), so a drone's total coupling is the ring's), which stays strongly
connected when a tenth of its edges are down (the ring, ``offsets=(1,)``, essentially
never is at 1,000 drones). With ``switching`` it switches only at multiples of ``dwell``
s: then each edge is up with probability 1 - ``loss`` and only if its two drones are within
``range`` m; without it every edge stays up (a fixed graph). Broadcast positions (what avoidance and consensus see of a
neighbour) are lost per sender and step with probability ``loss``: the last one received
is used (stale). The simulator reports the share of time the graph among the drones that
have not failed was strongly connected.

``Observer`` (``fly.observer``): the design's disturbance observer, d_hat' = l (d - d_hat)
realised from measured velocity and the applied command; the command adds -d_hat.

``Actuators``: the thrust limit, a norm clip on the total command (m/s^2; None: the show's
``max_acceleration``, which the controller already clips to).

``Faults`` (``fly.faults``): ``count`` drones chosen at random fail at a random time in
``window`` (fractions of the show), each with a mode drawn from ``modes``: ``drop``
(motors off: falls), ``freeze`` (hovers where it is), ``drift`` (its position estimate
runs away at ``drift_speed`` m/s: the drone flies off the other way, unaware), ``land``
(descends at ``descent`` m/s where it is), ``home`` (flies straight to its home slot at
``home_speed`` m/s). Failed drones (but a drifting one, which does not know) leave the
consensus and stop avoiding; healthy drones avoid their real (measured) positions. With
``spares`` a dark parked drone takes over each failed drone's slot (``fly.spares``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

FAULT_MODES = ("drop", "freeze", "drift", "land", "home")


@dataclass(frozen=True)
class Wind:
    """Mean wind ``speed`` (m/s at 10 m) towards ``direction`` (deg) + Dryden gusts."""

    speed: float = 0.0
    direction: float = 0.0
    shear: float = 1.0 / 7.0
    gusts: float | None = None  # m/s std; None: 0.17 * speed
    length: float = 150.0  # m, common turbulence scale (Dryden low altitude, ~30 m AGL)
    local: float = 0.3  # share of the gust drawn per drone
    local_length: float = 10.0  # m
    drag: float = 0.25  # 1/s

    @property
    def sigma(self) -> float:
        return 0.17 * self.speed if self.gusts is None else self.gusts

    @property
    def active(self) -> bool:
        return self.speed > 0.0 or self.sigma > 0.0


@dataclass(frozen=True)
class Noise:
    """Position-measurement errors (std per horizontal axis, m) and velocity noise (m/s)."""

    white: float = 0.0
    bias: float = 0.0
    drift: float = 0.0
    drift_time: float = 30.0
    velocity: float = 0.0
    vertical: float = 1.5  # vertical errors are this many times the horizontal ones
    filter_time: float = 1.0  # s, the navigation filter's low-pass of the white noise

    @staticmethod
    def preset(sigma: float) -> Noise:
        """A receiver of about ``sigma`` m error: bias, wander and white noise of sigma/2
        each (total std 0.87 sigma per axis), velocity noise min(sigma, 0.05) m/s."""
        s = 0.5 * sigma
        return Noise(white=s, bias=s, drift=s, velocity=min(sigma, 0.05))

    @property
    def active(self) -> bool:
        return max(self.white, self.bias, self.drift, self.velocity) > 0.0


@dataclass(frozen=True)
class Links:
    """Random (``loss``) and range (``range`` m) link drops; the graph holds ``dwell`` s."""

    loss: float = 0.0
    range: float = math.inf
    dwell: float = 0.5
    offsets: tuple[int, ...] = (1, 2, 3, 4, 5)
    switching: bool = True

    @property
    def active(self) -> bool:
        return self.loss > 0.0 or math.isfinite(self.range)


@dataclass(frozen=True)
class Observer:
    """The disturbance observer: ``enabled``, bandwidth ``bandwidth`` (1/s)."""

    enabled: bool = False
    bandwidth: float = 2.0


@dataclass(frozen=True)
class Actuators:
    """Thrust limit (m/s^2) on the total command; None: the show's max_acceleration."""

    max_acceleration: float | None = None


@dataclass(frozen=True)
class Faults:
    """``count`` random failures in ``window`` (fractions of the show) with ``modes``."""

    count: int = 0
    modes: tuple[str, ...] = FAULT_MODES
    window: tuple[float, float] = (0.15, 0.85)
    drift_speed: float = 0.5
    descent: float = 1.0
    home_speed: float = 3.0
    hold_gain: float = 1.0  # 1/s^2, a failsafe's position loop (critically damped)
    spares: bool = False  # a dark parked drone takes over a failed drone's slot (fly.spares)
    spare_speed: float = 1.5  # m/s, a spare's mean speed to the slot


@dataclass(frozen=True)
class Disturbances:
    """Everything a trial adds to the perfect world, and the seed of its random draws.

    ``avoidance`` False switches the avoidance term off (to measure what it buys);
    ``near_miss`` (a multiple of the show's min_separation) the distance counted as a near miss;
    ``max_substeps`` the controller evaluations per control step: 1 (default) runs the
    controller at the show's timestep with the command held over the step (a sampled
    controller, as on a real drone; the integration of a held command is exact); more lets
    the integrator sub-step near the barrier as the perfect-world simulator does, at most
    that many times per step.
    """

    seed: int = 0
    wind: Wind = field(default_factory=Wind)
    noise: Noise = field(default_factory=Noise)
    links: Links = field(default_factory=Links)
    observer: Observer = field(default_factory=Observer)
    actuators: Actuators = field(default_factory=Actuators)
    faults: Faults = field(default_factory=Faults)
    avoidance: bool = True
    near_miss: float = 1.2  # a pair nearer than this many min_separation is a near miss
    max_substeps: int = 1
