"""Browser preview of a compiled show, served with viser (the only module that imports it).

The scene is a night sky seen from the audience: a dark gradient sky with faint stars,
the ground plane with the home grid, and every drone as a bright point in its LED colour
at its true position. A control panel scrubs and plays the show (time slider in seconds,
play/pause, speed 0.25x-8x, loop, frame steps, jump to a formation by name), overlays
near misses at the current time (pairs closer than ``min_separation`` in red, closer than
a warning margin in amber), lists the verifier's findings and jumps to each one, and can
draw trails of the last few seconds.

Positions between exported frames are the straight segment between them (the time-grid
contract in docs/ARCHITECTURE.md), so scrubbing and slow motion are smooth. Playback
follows the wall clock: when rendering is slower than the frame rate, frames are dropped
rather than the show falling behind, and every frame is one atomic viser message group.

``Preview`` is the scene plus its controls on an existing ``viser.ViserServer`` and can be
driven from Python (``set_time``, ``play``, ``pause``, ``step``, ``advance``...).
``serve`` builds a server, starts playback and blocks until Ctrl-C.
"""

from __future__ import annotations

import contextlib
import http
import io
import ipaddress
import math
import re
import socket
import threading
import time as _time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser
from scipy.spatial import cKDTree

from showc.findings import group_by_cause, printable
from showc.show import Finding, FlightPlan, InputError, ShowcError
from showc.verify import cause_groups

__all__ = [
    "NearMisses",
    "Preview",
    "PreviewSettings",
    "ServeAddress",
    "check_address",
    "finding_time",
    "formation_label",
    "frame_at",
    "near_misses",
    "request_refusal",
    "serve",
]

SPEEDS: tuple[float, ...] = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
DANGER_RGB = (255, 40, 40)  # pairs closer than min_separation
WARNING_RGB = (255, 176, 0)  # pairs closer than the warning margin
FOCUS_RGB = (255, 255, 255)  # drones of the finding last jumped to
MAX_FINDINGS_LISTED = 200
MAX_DRAWN_PAIRS = 5000  # closest pairs drawn as lines; every flagged drone gets a halo
TRAIL_SEGMENT_BUDGET = 120_000  # trail segments per frame: big fleets get fewer per drone
STEP_OPTIONS = ("\u25c0 frame", "frame \u25b6")


@dataclass(frozen=True)
class PreviewSettings:
    """How the preview looks and plays.

    ``fps``: most scene updates per second while playing. ``drone_size``: rendered diameter
    of a drone's light in m (None: from the show's extent so drones stay visible from the
    audience camera, at most 0.6 x the formations' typical spacing so neighbours stay apart). ``warn_factor``: the amber margin is
    ``min_separation * warn_factor``. ``trail_seconds`` / ``trail_samples``: length of the
    optional trails in s and how many segments each has (fewer for big fleets, at most
    ``TRAIL_SEGMENT_BUDGET`` in all). ``stars``: faint stars in the sky.
    """

    fps: float = 30.0
    drone_size: float | None = None
    warn_factor: float = 1.25
    trail_seconds: float = 3.0
    trail_samples: int = 12
    stars: int = 600
    loop: bool = True


@dataclass(frozen=True)
class NearMisses:
    """Pairs of drones closer than the warning margin at one instant.

    ``pairs`` (P, 2) int64 drone ids with ``i < j``, sorted by distance; ``distances``
    (P,) float64 m; ``danger`` (P,) bool, True where closer than ``min_separation``.
    """

    pairs: np.ndarray
    distances: np.ndarray
    danger: np.ndarray

    @property
    def danger_drones(self) -> np.ndarray:
        """Sorted unique ids (int64) of drones in a pair closer than ``min_separation``."""
        return _ids(self.pairs[self.danger])

    @property
    def warning_drones(self) -> np.ndarray:
        """Sorted unique ids of drones only in pairs inside the warning margin."""
        warn = _ids(self.pairs[~self.danger])
        return np.setdiff1d(warn, self.danger_drones, assume_unique=True)


def _ids(pairs: np.ndarray) -> np.ndarray:
    """Sorted unique drone ids (int64) appearing in ``pairs`` (P, 2), by a mask not a sort."""
    if len(pairs) == 0:
        return np.zeros(0, dtype=np.int64)
    mask = np.zeros(int(pairs.max()) + 1, dtype=bool)
    mask[pairs.ravel()] = True
    return np.flatnonzero(mask).astype(np.int64)


def frame_at(
    times: np.ndarray, positions: np.ndarray, colors: np.ndarray, t: float
) -> tuple[np.ndarray, np.ndarray, int]:
    """The show at time ``t`` s.

    ``times`` (T,) s increasing, ``positions`` (T, N, 3) m, ``colors`` (T, N, 4) or
    (T, N, 3) uint8. Returns positions (N, 3) float32 on the straight segment between the
    frames around ``t`` (exactly the frame when ``t`` is a frame time; clamped to the
    show), RGB colours (N, 3) uint8 of the latest frame at or before ``t`` with alpha
    folded in as brightness, and that frame's index.
    """
    n_frames = len(times)
    t = float(min(max(t, times[0]), times[-1]))
    k = int(np.searchsorted(times, t, side="right")) - 1
    k = min(max(k, 0), n_frames - 1)
    if k == n_frames - 1 or t <= times[k]:
        pos = np.asarray(positions[k], dtype=np.float32)
    else:
        w = np.float32((t - times[k]) / (times[k + 1] - times[k]))
        p0 = np.asarray(positions[k], dtype=np.float32)
        p1 = np.asarray(positions[k + 1], dtype=np.float32)
        pos = p0 + w * (p1 - p0)
    return pos, led_rgb(colors[k]), k


def led_rgb(colors: np.ndarray) -> np.ndarray:
    """(N, 4) RGBA (or (N, 3) RGB) uint8 -> (N, 3) uint8 RGB with alpha as brightness."""
    colors = np.asarray(colors)
    if colors.shape[-1] == 3:
        return np.ascontiguousarray(colors, dtype=np.uint8)
    rgb, alpha = colors[:, :3], colors[:, 3]
    if np.all(alpha == 255):
        return np.ascontiguousarray(rgb, dtype=np.uint8)
    scaled = (rgb.astype(np.uint16) * alpha[:, None].astype(np.uint16) + 127) // 255
    return scaled.astype(np.uint8)


def near_misses(points: np.ndarray, min_separation: float, warning: float) -> NearMisses:
    """Pairs of ``points`` (N, 3) m closer than ``warning`` m (a cKDTree query).

    Pairs closer than ``min_separation`` m are flagged ``danger``. ``warning`` should be at
    least ``min_separation``.
    """
    radius = max(float(warning), float(min_separation))
    pts = np.asarray(points, dtype=np.float64)
    if len(pts) < 2 or radius <= 0:
        empty = np.zeros((0, 2), dtype=np.int64)
        return NearMisses(empty, np.zeros(0), np.zeros(0, dtype=bool))
    # An unbalanced, non-compact tree builds about 30 % faster for one query per frame.
    tree = cKDTree(pts, balanced_tree=False, compact_nodes=False)
    pairs = tree.query_pairs(radius, output_type="ndarray").astype(np.int64)
    dist = np.linalg.norm(pts[pairs[:, 0]] - pts[pairs[:, 1]], axis=1)
    keep = dist < radius
    pairs, dist = pairs[keep], dist[keep]
    order = np.lexsort((pairs[:, 1], pairs[:, 0], dist))
    pairs, dist = pairs[order], dist[order]
    return NearMisses(pairs, dist, dist < min_separation)


def formation_label(plan: FlightPlan | None, t: float) -> str:
    """What the show is doing at ``t`` s: a keyframe label, or ``"a -> b"`` in a transition."""
    if plan is None or len(plan.times) == 0:
        return ""
    times = np.asarray(plan.times, dtype=float)
    k = int(np.searchsorted(times, t, side="right")) - 1
    if k < 0:
        return plan.labels[0]
    if k >= len(times) - 1 or t <= times[k]:
        return plan.labels[min(k, len(times) - 1)]
    a, b = plan.labels[k], plan.labels[k + 1]
    if a == b or np.array_equal(plan.positions[k], plan.positions[k + 1]):
        return a
    return f"{a} -> {b}"


def _findings(report: Any) -> tuple[Finding, ...]:
    """The report's findings in the order the list shows them, causes first.

    What was found while planning (a crowded shape, a transition too short, a formation
    underground), each followed by the violations it explains, then the other errors by
    time, then the warnings (``report.warnings`` when the report has them: findings that
    pass and checks within 1 % of a limit). ``.findings`` or ``.violations`` of any report.
    """
    if report is None:
        return ()
    items = getattr(report, "findings", None)
    if items is None:
        items = getattr(report, "violations", ())
    items = tuple(items or ())
    causes, others = group_by_cause(items)

    def by_time(fs: Any) -> list[Finding]:
        return sorted(fs, key=lambda f: (f.time is None, f.time or 0.0))

    warnings = getattr(report, "warnings", None)
    if warnings is None:
        warnings = [f for f in items if f.severity == "warning"]
    out: list[Finding] = []
    for c in causes:
        out.append(c.finding)
        out += by_time(c.caused)
    return (*out, *by_time(others), *warnings)


def _overview(findings: tuple[Finding, ...]) -> list[tuple[int, str]]:
    """The 'all' list: (index in ``findings`` to jump to, text) per entry. A cause found
    while planning in full, then one entry per check of what it caused (jumping to the
    worst of them) instead of each one; the other findings one by one."""
    causes, _ = group_by_cause(findings)
    index = {id(f): i for i, f in enumerate(findings)}
    grouped: set[int] = set()
    out: list[tuple[int, str]] = []
    for c in causes:
        out.append((index[id(c.finding)], _finding_text(c.finding)))
        for text, worst in cause_groups(c.caused):
            out.append((index[id(worst)], f"\u21b3 {text}"))
        grouped.update(id(f) for f in (c.finding, *c.caused))
    out += [(i, _finding_text(f)) for i, f in enumerate(findings) if id(f) not in grouped]
    return out


def finding_time(f: Finding) -> float | None:
    """Where to look at a finding, s: mid-interval if ``end`` is known, else ``time``."""
    if f.time is None:
        return None
    if f.end is not None and f.end >= f.time:
        return 0.5 * (f.time + f.end)
    return float(f.time)


def _finding_text(f: Finding) -> str:
    """One list entry: time, check, drones and message (names made printable). A finding
    from planning keeps its whole message: its end says what to change (the size a
    crowded shape fits at, the time a transition needs); others are cut at 120 chars."""
    when = f"{f.time:.2f} s" if f.time is not None else "-"
    drones = ",".join(str(d) for d in f.drones[:4]) + ("..." if len(f.drones) > 4 else "")
    kind = "warning " if f.severity == "warning" else ("planning " if f.planning else "")
    head = f"{when} {kind}{f.check}" + (f" [{drones}]" if drones else "")
    text = printable(f"{head}: {f.message}")
    return text if f.planning else text[:120]


def _sky_image(height: int = 256) -> np.ndarray:
    """(height, 2, 3) uint8 night-sky gradient: near black at the top, dusk blue low down."""
    s = np.linspace(0.0, 1.0, height)[:, None] ** 2.2
    top, horizon = np.array([2.0, 3.0, 9.0]), np.array([20.0, 26.0, 48.0])
    rows = top + s * (horizon - top)
    return np.repeat(rows[:, None, :], 2, axis=1).astype(np.uint8)


def _bounds(data_positions: np.ndarray, plan: FlightPlan | None) -> tuple[np.ndarray, np.ndarray]:
    """(3,), (3,) min/max corner over a sample of frames and the plan keyframes, m."""
    step = max(1, len(data_positions) // 64)
    sample = np.asarray(data_positions[::step], dtype=np.float32).reshape(-1, 3)
    lo, hi = sample.min(axis=0), sample.max(axis=0)
    last = np.asarray(data_positions[-1], dtype=np.float32)
    lo, hi = np.minimum(lo, last.min(axis=0)), np.maximum(hi, last.max(axis=0))
    if plan is not None and len(plan.times):
        kp = np.asarray(plan.positions, dtype=np.float32).reshape(-1, 3)
        lo, hi = np.minimum(lo, kp.min(axis=0)), np.maximum(hi, kp.max(axis=0))
    return lo.astype(np.float64), hi.astype(np.float64)


def _home_spacing(home: np.ndarray) -> float:
    """Typical distance between neighbouring home slots (N, 3) in the ground plane, m."""
    if len(home) < 2:
        return 3.0
    d, _ = cKDTree(home[:, :2]).query(home[:, :2], k=2)
    spacing = float(np.median(d[:, 1]))
    return spacing if spacing > 0 else 3.0


def _formation_spacing(plan: FlightPlan | None, positions: np.ndarray) -> float:
    """Smallest median nearest-neighbour distance over the formation keyframes, m.

    Uses the plan's keyframes between home and land (or the middle frame without a plan).
    """
    if plan is not None and len(plan.times) > 2:
        frames = [np.asarray(plan.positions[k]) for k in range(1, len(plan.times) - 1)]
    else:
        frames = [np.asarray(positions[len(positions) // 2])]
    if frames[0].shape[0] < 2:
        return math.inf
    spacings = [np.median(cKDTree(f).query(f, k=2)[0][:, 1]) for f in frames]
    return float(min(spacings))


def audience_camera(
    lo: np.ndarray, hi: np.ndarray, fov: float, aspect: float = 16 / 9
) -> tuple[np.ndarray, np.ndarray]:
    """Camera (position, look_at) in m south of the show (-y) looking north (+y).

    ``lo``/``hi`` (3,) bound the show; ``fov`` vertical field of view in radians. The
    whole volume fits the view with a margin, seen from a little above the ground.
    """
    center = (lo + hi) / 2.0
    extent = np.maximum(hi - lo, 1.0)
    half = max(extent[0] / aspect, extent[2]) / 2.0
    dist = 1.25 * half / math.tan(fov / 2.0) + extent[1] / 2.0
    look = np.array([center[0], center[1], max(center[2], 0.5 * hi[2])])
    eye = np.array([center[0], center[1] - dist, max(2.0, 0.35 * look[2])])
    return eye, look


class Preview:
    """The show's scene and controls on a viser server, drivable from Python.

    ``data`` has ``name``, ``limits``, ``plan`` (FlightPlan with labels), ``times`` (T,) s,
    ``positions`` (T, N, 3) float32 m, ``colors`` (T, N, 4) uint8 and ``report`` (``.ok``
    and ``.findings`` of Finding; may be None). Arrays are used in place, not copied.
    Call ``start()`` to run wall-clock playback in a thread, ``close()`` to stop it.
    """

    def __init__(
        self,
        data: Any,
        server: viser.ViserServer,
        *,
        settings: PreviewSettings = PreviewSettings(),
    ) -> None:
        self.settings = settings
        self.server = server
        self.name = str(getattr(data, "name", "") or "show")
        self.limits = data.limits
        self.plan: FlightPlan | None = getattr(data, "plan", None)
        self.report = getattr(data, "report", None)
        self.times = np.asarray(data.times, dtype=np.float64)
        self.positions = data.positions
        self.colors = data.colors
        self._check_arrays()
        self.findings = _findings(self.report)
        self.min_separation = float(self.limits.min_separation)
        self.warning_distance = self.min_separation * float(settings.warn_factor)

        self._lock = threading.RLock()
        self._echo = threading.local()  # set while we write GUI values ourselves
        self._time = float(self.times[0])
        self._playing = False
        self._speed = 1.0
        self._loop = bool(settings.loop)
        self._overlay = True
        self._trails = False
        self._trail_seconds = float(settings.trail_seconds)
        self._focus: tuple[int, ...] = ()
        self._sent_colors: np.ndarray | None = None
        self._trail_colors_for: np.ndarray | None = None
        self._trail_colors_len = 0
        self._status_text = ""
        self.near = near_misses(np.zeros((0, 3)), 1.0, 1.0)
        self.frames_rendered = 0
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._scrub_lock = threading.Lock()
        self._scrub_target = self._time

        self._lo, self._hi = _bounds(self.positions, self.plan)
        self._fov = math.radians(50.0)
        self._eye, self._look = audience_camera(self._lo, self._hi, self._fov)
        span = float(np.linalg.norm(self._eye - self._look))
        self._span = span
        if settings.drone_size is not None:
            self.drone_size = float(settings.drone_size)
        else:
            # Big enough to see from the audience camera, small enough that neighbours in
            # a formation stay apart.
            spacing = _formation_spacing(self.plan, self.positions)
            self.drone_size = round(min(max(0.5, span / 220.0), max(0.2, 0.6 * spacing)), 2)
        self._build_scene()
        self._build_gui()
        self.set_time(self._time)

    # ----------------------------------------------------------------- validation
    def _check_arrays(self) -> None:
        t, p, c = self.times, self.positions, self.colors
        if t.ndim != 1 or len(t) == 0:
            raise InputError(None, f"preview: times must be a non-empty (T,) array, got {t.shape}")
        if p.ndim != 3 or p.shape[0] != len(t) or p.shape[2] != 3:
            raise InputError(
                None, f"preview: positions must be (T, N, 3) with T={len(t)}, got {p.shape}"
            )
        if p.shape[1] == 0:
            raise InputError(None, "preview: the show has no drones")
        if c.ndim != 3 or c.shape[:2] != p.shape[:2] or c.shape[2] not in (3, 4):
            raise InputError(
                None, f"preview: colors must be (T, N, 4) matching positions, got {c.shape}"
            )
        if len(t) > 1 and np.any(np.diff(t) <= 0):
            raise InputError(None, "preview: times must be strictly increasing")

    # ----------------------------------------------------------------- scene
    def _build_scene(self) -> None:
        scene, s = self.server.scene, self.settings
        lo, hi, span = self._lo, self._hi, self._span
        scene.set_up_direction("+z")
        scene.set_background_image(_sky_image(), format="png")
        center = (lo + hi) / 2.0
        ground = float(2.0 * max(hi[0] - lo[0], hi[1] - lo[1], span) + 50.0)
        cell = float(10 ** math.floor(math.log10(max(ground / 60.0, 1.0))))
        self.ground = scene.add_grid(
            "/ground",
            width=ground,
            height=ground,
            plane="xy",
            cell_size=cell,
            section_size=cell * 5,
            cell_color=(28, 34, 48),
            section_color=(52, 62, 86),
            plane_color=(6, 8, 14),
            plane_opacity=1.0,
            shadow_opacity=0.0,
            fade_distance=3.0 * span,
            position=(float(center[0]), float(center[1]), -0.15),
        )
        home = np.asarray(
            self.plan.positions[0]
            if self.plan is not None and len(self.plan.times)
            else self.positions[0],
            dtype=np.float64,
        )
        spacing = _home_spacing(home)
        h_lo, h_hi = home[:, :2].min(axis=0) - spacing / 2, home[:, :2].max(axis=0) + spacing / 2
        # Grid lines fall at multiples of the cell size from the grid's centre, so put
        # the centre on a cell boundary (h_lo + k * spacing): then every slot sits in the
        # middle of its own square.
        h_mid = h_lo + np.round((h_hi - h_lo) / 2 / spacing) * spacing
        h_half = np.maximum(h_mid - h_lo, h_hi - h_mid)
        # A grid whose cells are centred on the home slots: each drone sits in its own square.
        self.home = scene.add_grid(
            "/home_grid",
            width=float(2 * h_half[0]),
            height=float(2 * h_half[1]),
            plane="xy",
            cell_size=spacing,
            section_size=spacing,
            cell_color=(50, 60, 88),
            section_color=(50, 60, 88),
            plane_color=(12, 15, 26),
            plane_opacity=1.0,
            shadow_opacity=0.0,
            fade_distance=6.0 * span,
            position=(float(h_mid[0]), float(h_mid[1]), float(home[:, 2].min()) - 0.05),
        )
        if s.stars > 0:
            rng = np.random.default_rng(20260101)  # cosmetic, fixed so scenes are identical
            az = rng.uniform(0, 2 * np.pi, s.stars)
            el = np.arcsin(rng.uniform(0.05, 1.0, s.stars))
            r = 6.0 * span
            stars = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=1)
            stars = (stars * r + [center[0], center[1], 0.0]).astype(np.float32)
            shade = rng.uniform(35, 95, (s.stars, 1))
            star_rgb = (shade * [0.9, 0.95, 1.0]).astype(np.uint8)
            self.stars = scene.add_point_cloud(
                "/stars",
                points=stars,
                colors=star_rgb,
                point_size=r * 0.0025,
                point_shape="circle",
                point_shading="flat",
                precision="float32",
            )
        blank_seg = np.zeros((1, 2, 3), dtype=np.float32)
        self.pair_lines = scene.add_line_segments(
            "/safety/pairs",
            points=blank_seg,
            colors=np.zeros((1, 2, 3), dtype=np.uint8),
            thickness=2.5,
            thickness_units="screen",
            visible=False,
        )
        blank = np.zeros((1, 3), dtype=np.float32)

        def overlay(name: str, rgb: tuple[int, int, int], scale: float, shape: str):
            return scene.add_point_cloud(
                f"/safety/{name}",
                points=blank,
                colors=rgb,
                point_size=self.drone_size * scale,
                point_shape=shape,
                point_shading="flat",
                precision="float32",
                visible=False,
            )

        self.danger_cloud = overlay("danger", DANGER_RGB, 2.2, "circle")
        self.warning_cloud = overlay("warning", WARNING_RGB, 2.0, "circle")
        self.focus_cloud = overlay("focus", FOCUS_RGB, 3.0, "diamond")
        # Created after the overlay halos: three.js draws equal-depth sprites in creation
        # order with a less-or-equal depth test, so each LED stays visible over its halo.
        n = self.positions.shape[1]
        self.cloud = scene.add_point_cloud(
            "/drones",
            points=np.zeros((n, 3), dtype=np.float32),
            colors=np.zeros((n, 3), dtype=np.uint8),
            point_size=self.drone_size,
            point_shape="circle",
            point_shading="flat",
            precision="float32",
        )
        self.trail_lines = scene.add_line_segments(
            "/trails",
            points=blank_seg,
            colors=np.zeros((1, 2, 3), dtype=np.uint8),
            thickness=max(self.drone_size * 0.35, 0.1),
            visible=False,
        )
        cam = self.server.initial_camera
        cam.fov = self._fov
        cam.far = float(max(1000.0, 20.0 * span))
        cam.near = float(max(0.05, span / 2000.0))
        cam.up = (0.0, 0.0, 1.0)
        cam.look_at = tuple(float(v) for v in self._look)
        cam.position = tuple(float(v) for v in self._eye)

    # ----------------------------------------------------------------- gui
    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.configure_theme(dark_mode=True, show_logo=False, show_share_button=False)
        gui.set_panel_label(self.name)
        end = float(self.times[-1])
        with gui.add_folder("Playback"):
            self.status_md = gui.add_markdown("")
            step = float(min(0.05, end / 100.0)) if end > 0 else 0.05
            self.time_slider = gui.add_slider(
                "Time (s)", min=float(self.times[0]), max=end, step=step, initial_value=0.0
            )
            self.play_button = gui.add_button("Play", icon=viser.Icon.PLAYER_PLAY)
            self.step_buttons = gui.add_button_group("Step", options=STEP_OPTIONS)
            self.speed_dropdown = gui.add_dropdown(
                "Speed", options=[_speed_text(v) for v in SPEEDS], initial_value="1x"
            )
            self.loop_checkbox = gui.add_checkbox("Loop", initial_value=self._loop)
            names = self.formation_names or ("(none)",)
            self.formation_dropdown = gui.add_dropdown(
                "Formation", options=list(names), initial_value=names[0]
            )
            self.formation_button = gui.add_button("Go to formation")
        with gui.add_folder("Safety"):
            self.safety_md = gui.add_markdown(self._safety_text())
            self.overlay_checkbox = gui.add_checkbox("Near-miss overlay", initial_value=True)
            self.near_md = gui.add_markdown("")
            counts: dict[str, int] = {}
            for f in self.findings:
                if f.severity == "error":  # warnings are in the overview, after the errors
                    counts[f.check] = counts.get(f.check, 0) + 1
            kinds = sorted(counts, key=lambda c: (c != "min_separation", -counts[c], c))
            self._filters = {f"all ({len(self.findings)})": None}
            self._filters.update({f"{c} ({counts[c]})": c for c in kinds})
            self.check_dropdown = gui.add_dropdown(
                "Show", options=list(self._filters), initial_value=next(iter(self._filters))
            )
            self._listed: list[int] = []
            self._finding_options: list[str] = ["(no findings)"]
            self.findings_dropdown = gui.add_dropdown(
                "Findings", options=self._finding_options, initial_value=self._finding_options[0]
            )
            self._list_findings(None)
            self.finding_button = gui.add_button(
                "Go to finding", icon=viser.Icon.ALERT_TRIANGLE, disabled=not self.findings
            )
        with gui.add_folder("View"):
            self.trails_checkbox = gui.add_checkbox("Trails", initial_value=False)
            self.trail_slider = gui.add_slider(
                "Trail (s)", min=0.5, max=10.0, step=0.5, initial_value=self._trail_seconds
            )
            self.size_slider = gui.add_slider(
                "Drone size (m)",
                min=0.1,
                max=float(max(5.0, 4 * self.drone_size)),
                step=0.05,
                initial_value=float(self.drone_size),
            )
            self.home_checkbox = gui.add_checkbox("Ground and home grid", initial_value=True)
            self.camera_button = gui.add_button("Audience view", icon=viser.Icon.CAMERA)

        self.time_slider.on_update(self._guard(lambda ev: self.scrub(ev.target.value)))
        self.play_button.on_click(self._guard(lambda ev: self.toggle()))
        self.step_buttons.on_click(
            self._guard(lambda ev: self.step(-1 if ev.target.value == STEP_OPTIONS[0] else +1))
        )
        self.speed_dropdown.on_update(
            self._guard(lambda ev: self.set_speed(float(ev.target.value.rstrip("x"))))
        )
        self.loop_checkbox.on_update(self._guard(lambda ev: self.set_loop(ev.target.value)))
        self.formation_dropdown.on_update(
            self._guard(lambda ev: self.jump_to_formation(ev.target.value))
        )
        self.formation_button.on_click(
            self._guard(lambda ev: self.jump_to_formation(self.formation_dropdown.value))
        )
        self.check_dropdown.on_update(
            self._guard(lambda ev: self._list_findings(self._filters.get(ev.target.value)))
        )
        self.findings_dropdown.on_update(self._guard(lambda ev: self._jump_selected_finding()))
        self.finding_button.on_click(self._guard(lambda ev: self._jump_selected_finding()))
        self.overlay_checkbox.on_update(self._guard(lambda ev: self.set_overlay(ev.target.value)))
        self.trails_checkbox.on_update(self._guard(lambda ev: self.set_trails(ev.target.value)))
        self.trail_slider.on_update(
            self._guard(lambda ev: self.set_trails(self._trails, seconds=ev.target.value))
        )
        self.size_slider.on_update(self._guard(lambda ev: self.set_drone_size(ev.target.value)))
        self.home_checkbox.on_update(self._guard(lambda ev: self._set_ground(ev.target.value)))
        self.camera_button.on_click(self._guard(lambda ev: self.audience_view()))

    def _guard(self, fn: Callable[[Any], None]) -> Callable[[Any], None]:
        """Wrap a GUI callback so writes the preview makes itself do not loop back."""

        def cb(event: Any) -> None:
            if getattr(self._echo, "on", False):
                return
            fn(event)

        return cb

    @contextlib.contextmanager
    def _writing_gui(self):
        self._echo.on = True
        try:
            yield
        finally:
            self._echo.on = False

    # ----------------------------------------------------------------- state
    @property
    def time(self) -> float:
        """Current show time, s."""
        return self._time

    @property
    def playing(self) -> bool:
        return self._playing

    @property
    def speed(self) -> float:
        return self._speed

    @property
    def loop(self) -> bool:
        return self._loop

    @property
    def end(self) -> float:
        """Show length, s (time of the last frame)."""
        return float(self.times[-1])

    @property
    def frame(self) -> int:
        """Index of the latest exported frame at or before the current time."""
        k = int(np.searchsorted(self.times, self._time, side="right")) - 1
        return min(max(k, 0), len(self.times) - 1)

    @property
    def formation(self) -> str:
        """What the show is doing now (a formation, or ``a -> b``)."""
        return formation_label(self.plan, self._time)

    @property
    def formation_names(self) -> tuple[str, ...]:
        """Keyframe labels in show order, each once."""
        if self.plan is None:
            return ()
        return tuple(dict.fromkeys(self.plan.labels))

    def formation_time(self, name: str) -> float:
        """Time of the first keyframe labelled ``name``, s (KeyError if none)."""
        if self.plan is not None:
            for t, label in zip(self.plan.times, self.plan.labels, strict=False):
                if label == name:
                    return float(t)
        raise KeyError(name)

    # ----------------------------------------------------------------- actions
    def set_time(self, t: float) -> None:
        """Show the scene at ``t`` s (clamped to the show); playback continues from there."""
        with self._lock:
            self._time = float(min(max(float(t), self.times[0]), self.times[-1]))
            self._anchor()
            self._render()

    def scrub(self, t: float) -> None:
        """``set_time`` for a stream of slider events: only the newest waiting one renders.

        A browser sends slider positions faster than a large show renders; events that
        arrive while a render is in progress are coalesced instead of queueing up.
        """
        self._scrub_target = float(t)
        while self._scrub_lock.acquire(blocking=False):
            try:
                target = self._scrub_target
                self.set_time(target)
            finally:
                self._scrub_lock.release()
            if self._scrub_target == target:
                return
        # Another thread is rendering; it re-reads _scrub_target when it finishes.

    def play(self) -> None:
        """Start playing from the current time (from the start when at the end)."""
        with self._lock:
            if self._time >= self.end and self.end > self.times[0]:
                self._time = float(self.times[0])
            self._playing = True
            self._anchor()
            self._update_play_button()
            self._render()

    def pause(self) -> None:
        with self._lock:
            self._playing = False
            self._update_play_button()

    def toggle(self) -> None:
        """Play when paused, pause when playing."""
        if self._playing:
            self.pause()
        else:
            self.play()

    def step(self, frames: int = 1) -> None:
        """Pause and move ``frames`` exported frames forward (negative: back)."""
        with self._lock:
            self.pause()
            k = self.frame
            if frames < 0 and self._time > self.times[k]:
                frames += 1  # between frames: the first step back lands on frame k
            k = min(max(k + int(frames), 0), len(self.times) - 1)
            self.set_time(float(self.times[k]))

    def set_speed(self, speed: float) -> None:
        """Playback speed multiplier, clamped to 0.25..8."""
        with self._lock:
            self._speed = float(min(max(speed, SPEEDS[0]), SPEEDS[-1]))
            self._anchor()
            text = _speed_text(self._speed)
            if text in self.speed_dropdown.options and self.speed_dropdown.value != text:
                with self._writing_gui():
                    self.speed_dropdown.value = text

    def set_loop(self, loop: bool) -> None:
        with self._lock:
            self._loop = bool(loop)
            if self.loop_checkbox.value != self._loop:
                with self._writing_gui():
                    self.loop_checkbox.value = self._loop

    def jump_to_formation(self, name: str) -> None:
        """Pause at the time the formation ``name`` is reached (unknown names are ignored)."""
        try:
            t = self.formation_time(name)
        except KeyError:
            return
        with self._lock:
            self.pause()
            self.set_time(t)

    def jump_to_finding(self, index: int) -> None:
        """Pause at finding ``index`` (of ``self.findings``), mark its drones, aim cameras.

        Goes to ``finding_time(f)``: the middle of the violating interval when it is known
        (for a pair on straight segments that is its closest approach), else its start.
        """
        with self._lock:
            f = self.findings[index]
            self._focus = tuple(int(d) for d in f.drones if 0 <= int(d) < self.n_drones)
            self.pause()
            t = finding_time(f)
            self.set_time(t if t is not None else self._time)
            if self._focus:
                self._aim_cameras(self._frame_positions[list(self._focus)].mean(axis=0))

    def _jump_selected_finding(self) -> None:
        value = self.findings_dropdown.value
        if value in self._finding_options and self._listed:
            self.jump_to_finding(self._listed[self._finding_options.index(value)])

    def _list_findings(self, check: str | None) -> None:
        """Fill the findings list: ``None`` the overview (causes first, what they caused
        grouped under them, then the rest by time), a check name its findings by time."""
        with self._lock:
            if check is None:
                entries = _overview(self.findings)[:MAX_FINDINGS_LISTED]
            else:
                entries = [
                    (i, _finding_text(f))
                    for i, f in enumerate(self.findings)
                    if f.check == check and f.severity == "error"
                ][:MAX_FINDINGS_LISTED]
            self._listed = [i for i, _ in entries]
            # Numbered by finding (a grouped entry by the worst finding it stands for).
            options = [f"{i + 1}. {text}" for i, text in entries]
            self._finding_options = options or ["(no findings)"]
            with self._writing_gui():  # refilling the list must not jump
                self.findings_dropdown.options = self._finding_options
                self.findings_dropdown.value = self._finding_options[0]

    def set_overlay(self, on: bool) -> None:
        """Show or hide the near-miss overlay."""
        with self._lock:
            self._overlay = bool(on)
            self._render()

    def set_trails(self, on: bool, *, seconds: float | None = None) -> None:
        """Show or hide trails of the last ``seconds`` s."""
        with self._lock:
            self._trails = bool(on)
            if seconds is not None:
                self._trail_seconds = float(seconds)
            self._render()

    def set_drone_size(self, size: float) -> None:
        """Rendered diameter of the drones' lights, m."""
        with self._lock:
            self.drone_size = float(size)
            self.cloud.point_size = self.drone_size
            self.danger_cloud.point_size = self.drone_size * 2.2
            self.warning_cloud.point_size = self.drone_size * 2.0
            self.focus_cloud.point_size = self.drone_size * 3.0

    def _set_ground(self, on: bool) -> None:
        self.ground.visible = bool(on)
        self.home.visible = bool(on)

    def audience_view(self) -> None:
        """Move every connected camera back to the audience view."""
        for client in self.server.get_clients().values():
            with client.atomic():
                client.camera.up_direction = (0.0, 0.0, 1.0)
                client.camera.position = tuple(float(v) for v in self._eye)
                client.camera.look_at = tuple(float(v) for v in self._look)

    def _aim_cameras(self, target: np.ndarray) -> None:
        for client in self.server.get_clients().values():
            pos = np.asarray(client.camera.position, dtype=float)
            away = pos - target
            norm = float(np.linalg.norm(away)) or 1.0
            dist = min(norm, max(25.0, 12.0 * self.min_separation))
            with client.atomic():
                client.camera.look_at = tuple(float(v) for v in target)
                client.camera.position = tuple(float(v) for v in target + away / norm * dist)

    # ----------------------------------------------------------------- playback
    @property
    def n_drones(self) -> int:
        return int(self.positions.shape[1])

    def _anchor(self) -> None:
        self._anchor_time = self._time
        self._anchor_wall = _time.monotonic()

    def advance(self, dt: float) -> None:
        """Advance playback by ``dt`` s of wall time (times the speed) if playing.

        At the end the show wraps to the start when looping, else pauses on the last frame.
        """
        with self._lock:
            if not self._playing:
                return
            t = self._time + float(dt) * self._speed
            length = self.end - float(self.times[0])
            if t >= self.end:
                if self._loop and length > 0:
                    t = float(self.times[0]) + (t - float(self.times[0])) % length
                else:
                    t = self.end
                    self._playing = False
                    self._update_play_button()
            self._time = t
            self._render()

    def start(self) -> None:
        """Run wall-clock playback in a daemon thread at up to ``settings.fps``."""
        if self._thread is not None:
            return
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="showc-preview", daemon=True)
        self._thread.start()

    def close(self) -> None:
        """Stop the playback thread (the server is left running)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None

    def _run(self) -> None:
        period = 1.0 / max(self.settings.fps, 1.0)
        last = _time.monotonic()
        while not self._stop.is_set():
            now = _time.monotonic()
            # Wall-clock step: a slow render makes the next step longer (frames dropped),
            # never the show slower.
            self.advance(now - last)
            last = now
            spent = _time.monotonic() - now
            self._stop.wait(max(0.002, period - spent))

    # ----------------------------------------------------------------- rendering
    def _render(self) -> None:
        """One atomic scene update for the current time."""
        pos, rgb, _ = frame_at(self.times, self.positions, self.colors, self._time)
        self._frame_positions = pos
        near = (
            near_misses(pos, self.min_separation, self.warning_distance) if self._overlay else None
        )
        self.near = near if near is not None else near_misses(np.zeros((0, 3)), 1.0, 1.0)
        with self.server.atomic():
            self.cloud.points = pos
            if self._sent_colors is None or not np.array_equal(self._sent_colors, rgb):
                self.cloud.colors = rgb
                self._sent_colors = rgb
            self._render_overlay(pos, near)
            self._render_trails()
            self._render_gui()
        self.frames_rendered += 1

    def _render_overlay(self, pos: np.ndarray, near: NearMisses | None) -> None:
        show = near is not None and len(near.pairs) > 0
        if show:
            assert near is not None
            drawn = near.pairs[:MAX_DRAWN_PAIRS]  # sorted closest first
            seg = pos[drawn]  # (P, 2, 3)
            col = np.where(near.danger[: len(drawn), None, None], DANGER_RGB, WARNING_RGB)
            self.pair_lines.points = seg
            self.pair_lines.colors = np.broadcast_to(col, seg.shape).astype(np.uint8)
        self.pair_lines.visible = show
        for cloud, ids in (
            (self.danger_cloud, near.danger_drones if near is not None else ()),
            (self.warning_cloud, near.warning_drones if near is not None else ()),
            (self.focus_cloud, np.asarray(self._focus, dtype=np.int64)),
        ):
            ids = np.asarray(ids, dtype=np.int64)
            if len(ids):
                cloud.points = pos[ids]
            cloud.visible = bool(len(ids))

    def _render_trails(self) -> None:
        if not self._trails:
            self.trail_lines.visible = False
            return
        n = self.n_drones
        k = max(1, min(int(self.settings.trail_samples), TRAIL_SEGMENT_BUDGET // n))
        ts = self._time - np.linspace(0.0, self._trail_seconds, k + 1)
        ts = ts[ts >= self.times[0]]
        if len(ts) < 2:
            self.trail_lines.visible = False
            return
        frames = np.stack([frame_at(self.times, self.positions, self.colors, t)[0] for t in ts])
        seg = np.stack([frames[:-1], frames[1:]], axis=2).reshape(-1, 2, 3)  # (k*n, 2, 3)
        self.trail_lines.points = seg
        rgb = self._sent_colors if self._sent_colors is not None else np.zeros((n, 3), np.uint8)
        if self._trail_colors_for is not rgb or self._trail_colors_len != len(ts):
            # Fading colours change only with the LEDs (or the trail length): not every frame.
            fade = np.linspace(0.8, 0.0, len(ts))  # brightness at each sample, newest first
            col = np.stack([fade[:-1], fade[1:]], axis=1)[:, None, :, None] * rgb[None, :, None, :]
            self.trail_lines.colors = col.reshape(-1, 2, 3).astype(np.uint8)
            self._trail_colors_for, self._trail_colors_len = rgb, len(ts)
        self.trail_lines.visible = True

    def _render_gui(self) -> None:
        with self._writing_gui():
            if abs(self.time_slider.value - self._time) > 1e-9:
                self.time_slider.value = round(self._time, 6)
            text = (
                f"**{self._time:.2f} s** / {self.end:.2f} s, frame {self.frame}"
                f"  \n`{self.formation}`"
            )
            if text != self._status_text:
                self.status_md.content = text
                self._status_text = text
                label = self.formation.split(" -> ")[-1]  # in a transition: where it goes
                if label in self.formation_names and self.formation_dropdown.value != label:
                    self.formation_dropdown.value = label  # follows the show, no jump
            if self._overlay:
                n_d, n_w = int(self.near.danger.sum()), int((~self.near.danger).sum())
                near_text = (
                    f"now: **{n_d}** pair(s) < {self.min_separation:g} m, "
                    f"**{n_w}** < {self.warning_distance:g} m"
                )
            else:
                near_text = "overlay off"
            if self.near_md.content != near_text:
                self.near_md.content = near_text

    def _update_play_button(self) -> None:
        self.play_button.label = "Pause" if self._playing else "Play"
        self.play_button.icon = viser.Icon.PLAYER_PAUSE if self._playing else viser.Icon.PLAYER_PLAY

    def _safety_text(self) -> str:
        if self.report is None:
            return "No verification report."
        ok = bool(getattr(self.report, "ok", True))
        n = len(self.findings)
        if ok and n == 0:
            return "Verified: **all checks pass**."
        head = "Verified: **all checks pass**" if ok else "Verification **FAILED**"
        more = f" (first {MAX_FINDINGS_LISTED} of a kind listed)" if n > MAX_FINDINGS_LISTED else ""
        text = f"{head}: {n} finding(s){more}."
        causes, _ = group_by_cause(self.findings)
        if causes:  # the cause in full, first: its end says what to change
            text += "\n\n**Found while planning (fix first):**\n\n" + "\n".join(
                f"- {_md(_finding_text(c.finding))}" for c in causes[:5]
            )
        return text

    # ----------------------------------------------------------------- read-back
    def scene_points(self) -> np.ndarray:
        """(N, 3) float32 drone positions currently in the scene, m."""
        return np.asarray(self.cloud.points)

    def scene_colors(self) -> np.ndarray:
        """(N, 3) uint8 drone colours currently in the scene."""
        return np.asarray(self.cloud.colors)


def _md(text: str) -> str:
    """``text`` shown literally in the GUI's markdown (names come from files)."""
    return re.sub(r"([\\`*_{}\[\]()#+\-.!|<>~$])", r"\\\1", text)


def _speed_text(speed: float) -> str:
    return f"{speed:g}x"


@dataclass(frozen=True)
class ServeAddress:
    """Where the preview listens, normalised from ``--host``.

    ``bind`` is what the server binds (a canonical numeric address, or the host name as
    given); ``url_host`` the host of the URL to open (loopback when binding every
    interface); ``all_interfaces`` for 0.0.0.0 / :: (``--host 0`` is 0.0.0.0);
    ``exposed`` when other machines can connect (every interface, or an address that is
    not loopback); ``names`` the host names (lowercase) a browser may send in ``Host`` and
    ``Origin`` besides IP literals, which DNS rebinding cannot forge.
    """

    bind: str
    url_host: str
    all_interfaces: bool
    exposed: bool
    names: frozenset[str]

    def url(self, port: int) -> str:
        return f"http://{self.url_host}:{port}"


def _ip(text: str) -> ipaddress.IPv4Address | ipaddress.IPv6Address | None:
    try:
        return ipaddress.ip_address(text)
    except ValueError:
        return None


def _shorthand_ipv4(host: str) -> ipaddress.IPv4Address | None:
    """``0``, ``127.1``, ``0x7f000001``: what inet_aton (and so the resolver) reads them as."""
    if not host or any(not (c.isdigit() or c in ".xXabcdefABCDEF") for c in host):
        return None
    try:
        return ipaddress.IPv4Address(socket.inet_aton(host))
    except (OSError, ValueError):
        return None


def check_address(host: str, port: int) -> ServeAddress:
    """The normalised address to serve on; ShowcError unless ``host`` is an address this
    machine can bind and ``port`` is 0..65535 (viser binds in a background thread: a bad
    address there used to print a traceback and leave ``serve`` waiting forever).

    Numeric shorthands (``0``, ``127.1``, ``0x7f000001``) become the address they mean.
    """
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ShowcError(f"--port must be 0-65535, got {port!r}")
    bare = host[1:-1] if host.startswith("[") and host.endswith("]") else host
    ip = _ip(bare) or _shorthand_ipv4(host)
    try:
        infos = socket.getaddrinfo(str(ip) if ip else host, None, type=socket.SOCK_STREAM)
        family, kind, _, _, addr = infos[0]
        with socket.socket(family, kind) as probe:
            probe.bind((addr[0], 0))
    except (OSError, UnicodeError, ValueError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise ShowcError(f"cannot serve on --host {host}: {reason}") from None
    resolved = [ipaddress.ip_address(str(info[4][0]).split("%")[0]) for info in infos]
    every = any(a.is_unspecified for a in resolved)
    exposed = every or any(not a.is_loopback for a in resolved)
    names = {"localhost"}
    if ip is None:
        names.add(host.lower().rstrip("."))
    if exposed:
        names |= {socket.gethostname().lower(), socket.getfqdn().lower()}
    if ip is None:
        return ServeAddress(host, host, every, exposed, frozenset(names))
    bind = str(ip)
    if every:
        url_host = "127.0.0.1" if ip.version == 4 else "[::1]"
    else:
        url_host = bind if ip.version == 4 else f"[{bind}]"
    return ServeAddress(bind, url_host, every, exposed, frozenset(names))


def _host_port(value: str) -> tuple[str, int] | None:
    """``(host, port)`` of a ``Host`` header or an origin's authority, lowercase; None if
    malformed. The port defaults to 80 (plain http)."""
    value = value.strip().lower()
    if value.startswith("["):
        end = value.find("]")
        name, rest = value[1:end], value[end + 1 :]
        if end < 0 or (rest and not rest.startswith(":")) or _ip(name) is None:
            return None
        port = rest[1:] if rest else "80"
    else:
        name, sep, port = value.rpartition(":")
        if not sep:
            name, port = value, "80"
        if ":" in name:
            return None
    if not (port.isdigit() and len(port) <= 5 and name):
        return None
    return name.rstrip("."), int(port)


def request_refusal(headers: Any, address: ServeAddress, port: int | None) -> str | None:
    """Why a request to the preview must be refused (HTTP 403), or None to serve it.

    ``Host`` must name this server (an IP literal, ``localhost`` or the name served,
    and the port served): another name is a page that had its own domain rebound to this
    machine (DNS rebinding). ``Origin``, when sent (browsers always send it for a
    websocket), must be this same address over http: another is a foreign page
    connecting to the preview (cross-site websocket hijacking).
    """
    if port is None:
        return "the preview is not ready"
    hosts, origins = _all(headers, "Host"), _all(headers, "Origin")
    if len(hosts) != 1 or len(origins) > 1:
        return "one Host header (and at most one Origin) expected"
    host = _host_port(hosts[0])
    if host is None or host[1] != port or not (_ip(host[0]) or host[0] in address.names):
        return f"Host {hosts[0]!r} is not this preview's address"
    if origins:
        origin = origins[0]
        page = _host_port(origin[len("http://") :]) if origin.startswith("http://") else None
        if page != host:
            return f"Origin {origin!r} is not this preview's page"
    return None


def _all(headers: Any, name: str) -> list[str]:
    """Every value of header ``name`` (websockets' Headers, or a plain mapping)."""
    if hasattr(headers, "get_all"):
        return list(headers.get_all(name))
    value = headers.get(name)
    return [] if value is None else [value]


_SERVE_PATCH = threading.Lock()


@contextlib.contextmanager
def _guarded_websockets(refusal: Callable[[Any], str | None]) -> Iterator[list[bool]]:
    """While the block runs, websockets servers (viser's) refuse with HTTP 403 every
    request for which ``refusal(headers)`` gives a reason, before viser sees it.

    viser builds its server with ``websockets.asyncio.server.serve`` inside its own
    thread, with its own ``process_request`` and no hook of ours; this wraps that call
    for as long as ``ViserServer()`` takes to bind. Yields a list that is non-empty once
    a server was guarded, so the caller can refuse to serve if viser changed.
    """
    import websockets.asyncio.server as ws_server

    real = ws_server.serve
    guarded: list[bool] = []

    def guarded_serve(handler: Any, *args: Any, process_request: Any = None, **kw: Any) -> Any:
        def check(connection: Any, request: Any) -> Any:
            reason = refusal(request.headers)
            if reason is not None:
                return connection.respond(http.HTTPStatus.FORBIDDEN, f"forbidden: {reason}\n")
            return None if process_request is None else process_request(connection, request)

        guarded.append(True)
        return real(handler, *args, process_request=check, **kw)

    with _SERVE_PATCH:
        ws_server.serve = guarded_serve
        try:
            yield guarded
        finally:
            ws_server.serve = real


def serve(
    data: Any,
    *,
    host: str = "127.0.0.1",
    port: int = 8080,
    on_ready: Callable[[str], None] | None = None,
    settings: PreviewSettings = PreviewSettings(),
    stop: threading.Event | None = None,
) -> None:
    """Serve the preview of ``data`` (a CompiledShow or Recording) until Ctrl-C.

    Binds ``host:port`` as normalised by :func:`check_address` (viser moves to the next
    free port if ``port`` is taken; 0 picks any free port) and calls ``on_ready(url)``
    with the URL actually served once the scene is ready. Requests whose ``Host`` or
    ``Origin`` is not this address get HTTP 403 (:func:`request_refusal`). Returns after
    Ctrl-C (KeyboardInterrupt) or when ``stop`` is set, having stopped playback and the
    server.
    """
    address = check_address(host, port)
    served: list[int] = []

    def refusal(headers: Any) -> str | None:
        return request_refusal(headers, address, served[0] if served else None)

    # viser prints a banner of its own; the CLI reports the URL through on_ready instead.
    with contextlib.redirect_stdout(io.StringIO()), _guarded_websockets(refusal) as guarded:
        server = viser.ViserServer(host=address.bind, port=port, label=None, verbose=False)
    served.append(server.get_port())
    preview: Preview | None = None
    try:
        if not guarded:
            raise ShowcError(
                f"viser {viser.__version__} no longer serves through websockets' serve(): "
                "cannot check Origin and Host, so not serving the preview"
            )
        preview = Preview(data, server, settings=settings)
        preview.start()
        if on_ready is not None:
            on_ready(address.url(server.get_port()))
        event = stop if stop is not None else threading.Event()
        while not event.wait(0.25):
            pass
    except KeyboardInterrupt:
        pass
    finally:
        if preview is not None:
            preview.close()
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()
