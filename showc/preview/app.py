"""The preview application: ``Preview``, a show on a viser server, drivable from Python.

``Preview`` owns the state and the lock and puts the pieces together: a ``Playback``
(the play state machine) ticked by a wall-clock ``Ticker``, the ``Scene`` (what is
drawn), the ``Panel`` (the controls, which call back into the Preview) and the
``Camera``. Every frame is one atomic viser message group.
"""

from __future__ import annotations

import threading

import numpy as np
import viser

from showc.model import FlightPlan
from showc.preview.audio import Clock
from showc.preview.camera import Camera, default_drone_size, formation_spacing, show_bounds
from showc.preview.findings import ordered_findings
from showc.preview.frames import Frames, check_frames
from showc.preview.nearmiss import NearMisses, near_misses, no_near_misses
from showc.preview.panel import Panel
from showc.preview.playback import Playback, Ticker
from showc.preview.scene import Scene
from showc.preview.settings import DEFAULT_SETTINGS, PreviewSettings
from showc.preview.sound import Sound
from showc.preview.soundtrack import Soundtrack, bar_beat, timeline_marks
from showc.preview.timeline import (
    finding_time,
    formation_label,
    formation_names,
    formation_time,
    frame_at,
    opening_time,
    trail_times,
)

__all__ = ["Preview"]


class Preview:
    """The show's scene and controls on a viser server, drivable from Python.

    ``data`` is any ``Frames`` (a CompiledShow or a Recording): ``name``, ``limits``,
    ``plan`` (FlightPlan with labels), ``times`` (T,) s, ``positions`` (T, N, 3) float32 m,
    ``colors`` (T, N, 4) uint8 and ``report`` (``.ok``, ``.findings`` and ``.warnings``;
    may be None). Arrays are used in place, not copied. The scene's nodes
    (``cloud``, ``danger_cloud``...) and the panel's controls (``time_slider``...) are
    attributes too. Call ``start()`` to run wall-clock playback in a thread, ``close()``
    to stop it. ``soundtrack`` (:func:`showc.preview.soundtrack.soundtrack_of`) puts the
    cues and bars on the timeline and, served by :func:`showc.preview.serve`, plays the
    track in the browser, following :meth:`clock`.
    """

    def __init__(
        self,
        data: Frames,
        server: viser.ViserServer,
        *,
        settings: PreviewSettings = DEFAULT_SETTINGS,
        soundtrack: Soundtrack | None = None,
    ) -> None:
        self.settings = settings
        self.soundtrack = soundtrack
        self.server = server
        self.name = str(data.name or "show")
        self.limits = data.limits
        self.plan: FlightPlan | None = data.plan
        self.report = data.report
        self.times, self.positions, self.colors = check_frames(
            data.times, data.positions, data.colors
        )
        self.findings = ordered_findings(self.report)
        self.min_separation = float(self.limits.min_separation)
        self.warning_distance = self.min_separation * float(settings.warn_factor)

        self._lock = threading.RLock()
        self._playback = Playback(self.times, loop=settings.loop)
        self._ticker = Ticker(settings.fps, self.advance)
        self._overlay = True
        self._trails = False
        self._trail_seconds = float(settings.trail_seconds)
        self._focus: tuple[int, ...] = ()
        self.near: NearMisses = no_near_misses()
        self.frames_rendered = 0
        self._scrub_lock = threading.Lock()
        self._scrub_target = self._playback.time
        self.sound = Sound(soundtrack, end=self._playback.end, fps=settings.fps)

        self._lo, self._hi = show_bounds(self.positions, self.plan)
        self.camera = Camera(server, self._lo, self._hi)
        if settings.drone_size is not None:
            self.drone_size = float(settings.drone_size)
        else:
            spacing = formation_spacing(self.plan, self.positions)
            self.drone_size = default_drone_size(self.camera.span, spacing)
        self._build_scene()
        self._build_panel()
        # Open where the show is visible (t = 0 is every drone in standby on the ground).
        opening = settings.open_at
        self.set_time(opening_time(self.plan, self.times) if opening is None else opening)

    def _build_scene(self) -> None:
        plan, s = self.plan, self.settings
        home = plan.positions[0] if plan is not None and len(plan.times) else self.positions[0]
        self.scene = Scene(
            self.server,
            n_drones=self.n_drones,
            lo=self._lo,
            hi=self._hi,
            span=self.camera.span,
            home=np.asarray(home, dtype=np.float64),
            drone_size=self.drone_size,
            stars=s.stars,
            trail_samples=s.trail_samples,
        )
        sc = self.scene  # its nodes, as attributes of the preview
        self.ground = sc.ground
        self.home = sc.home
        self.pair_lines = sc.pair_lines
        self.danger_cloud = sc.danger_cloud
        self.warning_cloud = sc.warning_cloud
        self.focus_cloud = sc.focus_cloud
        self.cloud = sc.cloud
        self.trail_lines = sc.trail_lines
        if s.stars > 0:
            self.stars = sc.stars
        self.camera.set_initial()

    def _build_panel(self) -> None:
        self.panel = p = Panel(
            self.server,
            self,
            lock=self._lock,
            name=self.name,
            start=float(self.times[0]),
            end=self.end,
            loop=self._playback.loop,
            formations=self.formation_names,
            findings=self.findings,
            report=self.report,
            min_separation=self.min_separation,
            warning_distance=self.warning_distance,
            trail_seconds=self._trail_seconds,
            drone_size=self.drone_size,
            marks=timeline_marks(self.soundtrack, float(self.times[0]), self.end),
            cues=self.soundtrack.cues if self.soundtrack is not None else (),
            audio=self.sound.audio,
        )
        # Its controls, as attributes of the preview.
        self.status_md = p.status_md
        self.time_slider = p.time_slider
        self.play_button = p.play_button
        self.step_buttons = p.step_buttons
        self.speed_dropdown = p.speed_dropdown
        self.loop_checkbox = p.loop_checkbox
        self.formation_dropdown = p.formation_dropdown
        self.formation_button = p.formation_button
        self.safety_md = p.safety_md
        self.overlay_checkbox = p.overlay_checkbox
        self.near_md = p.near_md
        self.check_dropdown = p.check_dropdown
        self.findings_dropdown = p.findings_dropdown
        self.finding_button = p.finding_button
        self.trails_checkbox = p.trails_checkbox
        self.trail_slider = p.trail_slider
        self.size_slider = p.size_slider
        self.home_checkbox = p.home_checkbox
        self.camera_button = p.camera_button
        self.cue_dropdown = p.cue_dropdown
        self.sound_checkbox = p.sound_checkbox
        self.volume_slider = p.volume_slider

    # ----------------------------------------------------------------- state
    @property
    def time(self) -> float:
        """Current show time, s."""
        return self._playback.time

    @property
    def playing(self) -> bool:
        return self._playback.playing

    @property
    def speed(self) -> float:
        return self._playback.speed

    @property
    def loop(self) -> bool:
        return self._playback.loop

    @property
    def trails(self) -> bool:
        """Whether trails are drawn."""
        return self._trails

    @property
    def end(self) -> float:
        """Show length, s (time of the last frame)."""
        return self._playback.end

    @property
    def frame(self) -> int:
        """Index of the latest exported frame at or before the current time."""
        return self._playback.frame

    @property
    def n_drones(self) -> int:
        return int(self.positions.shape[1])

    @property
    def formation(self) -> str:
        """What the show is doing now (a formation, or ``a -> b``)."""
        return formation_label(self.plan, self._playback.time)

    @property
    def formation_names(self) -> tuple[str, ...]:
        """Keyframe labels in show order, each once."""
        return formation_names(self.plan)

    def formation_time(self, name: str) -> float:
        """Time of the first keyframe labelled ``name``, s (KeyError if none)."""
        return formation_time(self.plan, name)

    # ----------------------------------------------------------------- actions
    def set_time(self, t: float) -> None:
        """Show the scene at ``t`` s (clamped to the show); playback continues from there."""
        with self._lock:
            self._playback.seek(t)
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
            self._playback.play()
            self.panel.show_playing(True)
            self._render()

    def pause(self) -> None:
        with self._lock:
            self._playback.pause()
            self.sound.stamp(self._playback)
            self.panel.show_playing(False)

    def toggle(self) -> None:
        """Play when paused, pause when playing."""
        if self._playback.playing:
            self.pause()
        else:
            self.play()

    def step(self, frames: int = 1) -> None:
        """Pause and move ``frames`` exported frames forward (negative: back)."""
        with self._lock:
            self.pause()
            self.set_time(self._playback.step_time(frames))

    def set_speed(self, speed: float) -> None:
        """Playback speed multiplier, clamped to 0.25..8."""
        with self._lock:
            self._playback.set_speed(speed)
            self.sound.respeed(self._playback.speed)
            self.panel.show_speed(self._playback.speed)

    def set_loop(self, loop: bool) -> None:
        with self._lock:
            self._playback.loop = bool(loop)
            self.panel.show_loop(self._playback.loop)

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
            self.set_time(t if t is not None else self._playback.time)
            if self._focus:
                target = self._frame_positions[list(self._focus)].mean(axis=0)
                self.camera.aim(target, self.min_separation)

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
            self.scene.set_drone_size(self.drone_size)

    def set_ground(self, on: bool) -> None:
        """Show or hide the ground and the home grid."""
        self.scene.set_ground(on)

    def audience_view(self) -> None:
        """Move every connected camera back to the audience view."""
        self.camera.audience_view()

    def jump_to_cue(self, name: str) -> None:
        """Pause at the cue ``name`` (unknown names are ignored)."""
        t = self.sound.cue_time(name)
        if t is not None:
            with self._lock:
                self.pause()
                self.set_time(t)

    def set_muted(self, muted: bool) -> None:
        """Silence the track (the browsers' players follow within a poll)."""
        self.sound.muted = bool(muted)

    def set_volume(self, volume: float) -> None:
        """The track's volume, 0..1."""
        self.sound.set_volume(volume)

    def clock(self) -> Clock:
        """The show clock now, for the browsers' players (any thread, no lock)."""
        return self.sound.clock()

    # ----------------------------------------------------------------- playback
    def advance(self, dt: float) -> None:
        """Advance playback by ``dt`` s of wall time (times the speed) if playing.

        At the end the show wraps to the start when looping, else pauses on the last frame.
        """
        with self._lock:
            if not self._playback.advance(dt):
                return
            if not self._playback.playing:
                self.panel.show_playing(False)
            self._render()

    def start(self) -> None:
        """Run wall-clock playback in a daemon thread at up to ``settings.fps``."""
        self._ticker.start()

    def close(self) -> None:
        """Stop the playback thread (the server is left running)."""
        self._ticker.close()

    # ----------------------------------------------------------------- rendering
    def _render(self) -> None:
        """One atomic scene update for the current time."""
        self.sound.stamp(self._playback)
        t = self._playback.time
        pos, rgb, _ = frame_at(self.times, self.positions, self.colors, t)
        self._frame_positions = pos
        near = (
            near_misses(pos, self.min_separation, self.warning_distance) if self._overlay else None
        )
        self.near = near if near is not None else no_near_misses()
        with self.server.atomic():
            self.scene.draw(pos, rgb, near, self._focus)
            self.scene.draw_trails(self._trail_frames(t) if self._trails else None)
            self.panel.render(
                time=t,
                frame=self.frame,
                formation=self.formation,
                near=near,
                beat=bar_beat(self.soundtrack, t),
            )
        self.frames_rendered += 1

    def _trail_frames(self, t: float) -> np.ndarray | None:
        """(S, N, 3) float32 positions m at the trail's sample times, newest first (None
        when fewer than two samples fall inside the show)."""
        ts = trail_times(self.times, t, self._trail_seconds, self.scene.trail_segments)
        if len(ts) < 2:
            return None
        return np.stack([frame_at(self.times, self.positions, self.colors, s)[0] for s in ts])

    # ----------------------------------------------------------------- read-back
    def scene_points(self) -> np.ndarray:
        """(N, 3) float32 drone positions currently in the scene, m."""
        return self.scene.points()

    def scene_colors(self) -> np.ndarray:
        """(N, 3) uint8 drone colours currently in the scene."""
        return self.scene.colors()
