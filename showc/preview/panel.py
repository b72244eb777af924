"""The preview's control panel: the viser GUI controls and their callbacks.

Playback (time slider in seconds with the cues and bars marked under it, play/pause, frame
steps, speed 0.25x-8x, loop, jump to a formation or a cue by name), Sound (on/off and volume
of the soundtrack, when the show has one), Safety (the verdict, the near-miss overlay and its counts, the
verifier's findings filtered by check, jumping to each) and View (trails, drone size,
ground, audience camera). Every control calls a method of ``Controls`` (the Preview);
values the preview writes itself (the slider following playback) do not loop back.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable, Iterator
from typing import Any, Protocol

import viser

from showc.model import Finding
from showc.preview.findings import check_filters, finding_entries, safety_text
from showc.preview.frames import ReportLike
from showc.preview.nearmiss import NearMisses
from showc.preview.playback import SPEEDS

__all__ = ["STEP_OPTIONS", "Controls", "Panel", "speed_text"]

STEP_OPTIONS = ("\u25c0 frame", "frame \u25b6")
NO_FINDINGS = "(no findings)"


def speed_text(speed: float) -> str:
    """The speed dropdown's text for ``speed``: ``"0.25x"``, ``"1x"``..."""
    return f"{speed:g}x"


class Controls(Protocol):
    """What the panel's controls drive (``showc.preview.Preview``)."""

    @property
    def trails(self) -> bool: ...

    def scrub(self, t: float) -> None: ...
    def toggle(self) -> None: ...
    def step(self, frames: int = 1) -> None: ...
    def set_speed(self, speed: float) -> None: ...
    def set_loop(self, loop: bool) -> None: ...
    def jump_to_formation(self, name: str) -> None: ...
    def jump_to_finding(self, index: int) -> None: ...
    def jump_to_cue(self, name: str) -> None: ...
    def set_muted(self, muted: bool) -> None: ...
    def set_volume(self, volume: float) -> None: ...
    def set_overlay(self, on: bool) -> None: ...
    def set_trails(self, on: bool, *, seconds: float | None = None) -> None: ...
    def set_drone_size(self, size: float) -> None: ...
    def set_ground(self, on: bool) -> None: ...
    def audience_view(self) -> None: ...


class Panel:
    """The GUI of one preview on ``server``, wired to ``controls``.

    ``start``/``end`` s the show's first and last frame times, ``formations`` the keyframe
    labels to jump to, ``findings`` the report's findings in list order (``report`` gives
    the verdict; None: not verified), ``min_separation``/``warning_distance`` m the
    overlay's thresholds; ``lock`` is the preview's, held while the findings list changes.
    ``marks`` go under the time slider (``timeline_marks``), ``cues`` (name, time s) can
    be jumped to, ``audio`` names the soundtrack (None: no Sound folder).
    """

    def __init__(
        self,
        server: viser.ViserServer,
        controls: Controls,
        *,
        lock: threading.RLock,
        name: str,
        start: float,
        end: float,
        loop: bool,
        formations: tuple[str, ...],
        findings: tuple[Finding, ...],
        report: ReportLike | None,
        min_separation: float,
        warning_distance: float,
        trail_seconds: float,
        drone_size: float,
        marks: tuple[float | tuple[float, str], ...] = (),
        cues: tuple[tuple[str, float], ...] = (),
        audio: str | None = None,
    ) -> None:
        self._lock = lock
        self._echo = threading.local()  # set while we write GUI values ourselves
        self.end = end
        self.formations = formations
        self.findings = findings
        self.min_separation = min_separation
        self.warning_distance = warning_distance
        self._status_text = ""
        self._listed: list[int] = []
        self._finding_options: list[str] = [NO_FINDINGS]
        gui = server.gui
        gui.configure_theme(dark_mode=True, show_logo=False, show_share_button=False)
        gui.set_panel_label(name)
        with gui.add_folder("Playback"):
            self.status_md = gui.add_markdown("")
            step = float(min(0.05, end / 100.0)) if end > 0 else 0.05
            self.time_slider = gui.add_slider(
                "Time (s)",
                min=start,
                max=end,
                step=step,
                initial_value=0.0,
                marks=marks or None,
            )
            self.play_button = gui.add_button("Play", icon=viser.Icon.PLAYER_PLAY)
            self.step_buttons = gui.add_button_group("Step", options=STEP_OPTIONS)
            self.speed_dropdown = gui.add_dropdown(
                "Speed", options=[speed_text(v) for v in SPEEDS], initial_value="1x"
            )
            self.loop_checkbox = gui.add_checkbox("Loop", initial_value=loop)
            names = formations or ("(none)",)
            self.formation_dropdown = gui.add_dropdown(
                "Formation", options=list(names), initial_value=names[0]
            )
            self.formation_button = gui.add_button("Go to formation")
            self.cue_dropdown = None
            if cues:
                names = [name for name, _ in cues]
                self.cue_dropdown = gui.add_dropdown("Cue", options=names, initial_value=names[0])
        self.sound_checkbox = self.volume_slider = None
        if audio is not None:
            with gui.add_folder("Sound"):
                gui.add_markdown(f"`{audio}`")
                self.sound_checkbox = gui.add_checkbox("Sound", initial_value=True)
                self.volume_slider = gui.add_slider(
                    "Volume", min=0.0, max=1.0, step=0.05, initial_value=1.0
                )
        with gui.add_folder("Safety"):
            self.safety_md = gui.add_markdown(safety_text(report, findings))
            self.overlay_checkbox = gui.add_checkbox("Near-miss overlay", initial_value=True)
            self.near_md = gui.add_markdown("")
            self.filters = check_filters(findings)
            self.check_dropdown = gui.add_dropdown(
                "Show", options=list(self.filters), initial_value=next(iter(self.filters))
            )
            self.findings_dropdown = gui.add_dropdown(
                "Findings", options=self._finding_options, initial_value=self._finding_options[0]
            )
            self.list_findings(None)
            self.finding_button = gui.add_button(
                "Go to finding", icon=viser.Icon.ALERT_TRIANGLE, disabled=not findings
            )
        with gui.add_folder("View"):
            self.trails_checkbox = gui.add_checkbox("Trails", initial_value=False)
            self.trail_slider = gui.add_slider(
                "Trail (s)", min=0.5, max=10.0, step=0.5, initial_value=trail_seconds
            )
            self.size_slider = gui.add_slider(
                "Drone size (m)",
                min=0.1,
                max=float(max(5.0, 4 * drone_size)),
                step=0.05,
                initial_value=float(drone_size),
            )
            self.home_checkbox = gui.add_checkbox("Ground and home grid", initial_value=True)
            self.camera_button = gui.add_button("Audience view", icon=viser.Icon.CAMERA)
        self._connect(controls)

    def _connect(self, c: Controls) -> None:
        """Each control's callback: one call into ``c``."""
        on = self._guard
        self.time_slider.on_update(on(lambda ev: c.scrub(ev.target.value)))
        self.play_button.on_click(on(lambda ev: c.toggle()))
        self.step_buttons.on_click(
            on(lambda ev: c.step(-1 if ev.target.value == STEP_OPTIONS[0] else +1))
        )
        self.speed_dropdown.on_update(
            on(lambda ev: c.set_speed(float(ev.target.value.rstrip("x"))))
        )
        self.loop_checkbox.on_update(on(lambda ev: c.set_loop(ev.target.value)))
        self.formation_dropdown.on_update(on(lambda ev: c.jump_to_formation(ev.target.value)))
        self.formation_button.on_click(
            on(lambda ev: c.jump_to_formation(self.formation_dropdown.value))
        )
        self.check_dropdown.on_update(
            on(lambda ev: self.list_findings(self.filters.get(ev.target.value)))
        )
        self.findings_dropdown.on_update(on(lambda ev: self._jump_selected(c)))
        self.finding_button.on_click(on(lambda ev: self._jump_selected(c)))
        self.overlay_checkbox.on_update(on(lambda ev: c.set_overlay(ev.target.value)))
        self.trails_checkbox.on_update(on(lambda ev: c.set_trails(ev.target.value)))
        self.trail_slider.on_update(on(lambda ev: c.set_trails(c.trails, seconds=ev.target.value)))
        self.size_slider.on_update(on(lambda ev: c.set_drone_size(ev.target.value)))
        self.home_checkbox.on_update(on(lambda ev: c.set_ground(ev.target.value)))
        self.camera_button.on_click(on(lambda ev: c.audience_view()))
        if self.cue_dropdown is not None:
            self.cue_dropdown.on_update(on(lambda ev: c.jump_to_cue(ev.target.value)))
        if self.sound_checkbox is not None and self.volume_slider is not None:
            self.sound_checkbox.on_update(on(lambda ev: c.set_muted(not ev.target.value)))
            self.volume_slider.on_update(on(lambda ev: c.set_volume(ev.target.value)))

    def _guard(self, fn: Callable[[Any], None]) -> Callable[[Any], None]:
        """Wrap a GUI callback so writes the preview makes itself do not loop back."""

        def cb(event: Any) -> None:
            if getattr(self._echo, "on", False):
                return
            fn(event)

        return cb

    @contextlib.contextmanager
    def _writing(self) -> Iterator[None]:
        self._echo.on = True
        try:
            yield
        finally:
            self._echo.on = False

    # ----------------------------------------------------------------- findings
    def list_findings(self, check: str | None) -> None:
        """Fill the findings list: ``None`` the overview (causes first, what they caused
        grouped under them, then the rest by time), a check name its findings by time."""
        with self._lock:
            entries = finding_entries(self.findings, check)
            self._listed = [i for i, _ in entries]
            # Numbered by finding (a grouped entry by the worst finding it stands for).
            options = [f"{i + 1}. {text}" for i, text in entries]
            self._finding_options = options or [NO_FINDINGS]
            with self._writing():  # refilling the list must not jump
                self.findings_dropdown.options = self._finding_options
                self.findings_dropdown.value = self._finding_options[0]

    def _jump_selected(self, c: Controls) -> None:
        value = self.findings_dropdown.value
        if value in self._finding_options and self._listed:
            c.jump_to_finding(self._listed[self._finding_options.index(value)])

    # ----------------------------------------------------------------- state shown
    def render(
        self,
        *,
        time: float,
        frame: int,
        formation: str,
        near: NearMisses | None,
        beat: tuple[int, int] | None = None,
    ) -> None:
        """Show the state at ``time`` s: the slider, the status line (with ``beat``, the
        (bar, beat) of the music, if any; the formation dropdown follows it without
        jumping) and the near-miss counts (None: overlay off)."""
        with self._writing():
            if abs(self.time_slider.value - time) > 1e-9:
                self.time_slider.value = round(time, 6)
            bar = f", bar {beat[0]} beat {beat[1]}" if beat is not None else ""
            text = f"**{time:.2f} s** / {self.end:.2f} s, frame {frame}{bar}  \n`{formation}`"
            if text != self._status_text:
                self.status_md.content = text
                self._status_text = text
                label = formation.split(" -> ")[-1]  # in a transition: where it goes
                if label in self.formations and self.formation_dropdown.value != label:
                    self.formation_dropdown.value = label
            if near is not None:
                n_d, n_w = int(near.danger.sum()), int((~near.danger).sum())
                near_text = (
                    f"now: **{n_d}** pair(s) < {self.min_separation:g} m, "
                    f"**{n_w}** < {self.warning_distance:g} m"
                )
            else:
                near_text = "overlay off"
            if self.near_md.content != near_text:
                self.near_md.content = near_text

    def show_playing(self, playing: bool) -> None:
        """The play button says what a click does: Pause while playing, else Play."""
        self.play_button.label = "Pause" if playing else "Play"
        self.play_button.icon = viser.Icon.PLAYER_PAUSE if playing else viser.Icon.PLAYER_PLAY

    def show_speed(self, speed: float) -> None:
        """Select ``speed`` in the dropdown (when it is one of its choices)."""
        text = speed_text(speed)
        if text in self.speed_dropdown.options and self.speed_dropdown.value != text:
            with self._writing():
                self.speed_dropdown.value = text

    def show_loop(self, loop: bool) -> None:
        """Tick or untick the Loop box."""
        if self.loop_checkbox.value != loop:
            with self._writing():
                self.loop_checkbox.value = loop
