"""Browser preview of a compiled show, served with viser (the only package that imports it).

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

The package, one idea per module, in import order (the first ones never import viser):

- ``frames``: the ``Frames`` protocol the preview reads, and the arrays' validation
- ``timeline``: time and frame maths (``frame_at``, formation labels, finding times)
- ``nearmiss``: the near misses at one instant (``near_misses``, ``NearMisses``)
- ``findings``: the findings list's order, texts and filters
- ``camera``: the audience camera and the drawn drone size
- ``playback``: the play state machine and the wall-clock thread
- ``settings``: ``PreviewSettings``
- ``soundtrack``: the music, beats, bars and cues of a compiled show or a recording
- ``access``: the served address and the Host/Origin guard
- ``audio``: the soundtrack's HTTP routes and the show clock the page's player follows
  (``sync.js``, the player itself)
- ``sound``: the preview's sound state (the clock stamp, mute, volume)
- ``scene``: the viser scene (sky, ground, home grid, drones, overlays, trails)
- ``panel``: the GUI controls and their callbacks (imports viser)
- ``app``: ``Preview``, which puts those together (imports viser)
- ``server``: ``serve`` (imports viser)

With a soundtrack the browser plays the track in step with the show clock (the master;
the audio follows it within a frame), and the timeline marks the cues and bars.

``Preview``, ``serve``, ``served`` and ``STEP_OPTIONS`` load viser on first use, so that importing
this package (and the maths modules) works without it.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from showc.preview.access import ServeAddress, check_address, request_refusal
from showc.preview.camera import audience_camera
from showc.preview.findings import MAX_FINDINGS_LISTED, finding_text
from showc.preview.frames import Frames, ReportLike
from showc.preview.nearmiss import NearMisses, near_misses
from showc.preview.playback import SPEEDS
from showc.preview.scene import (
    DANGER_RGB,
    FOCUS_RGB,
    MAX_DRAWN_PAIRS,
    TRAIL_SEGMENT_BUDGET,
    WARNING_RGB,
)
from showc.preview.settings import PreviewSettings
from showc.preview.soundtrack import Soundtrack, soundtrack_of
from showc.preview.timeline import finding_time, formation_label, frame_at, led_rgb

if TYPE_CHECKING:
    from showc.preview.app import Preview
    from showc.preview.panel import STEP_OPTIONS
    from showc.preview.server import serve, served

__all__ = [
    "DANGER_RGB",
    "FOCUS_RGB",
    "MAX_DRAWN_PAIRS",
    "MAX_FINDINGS_LISTED",
    "SPEEDS",
    "STEP_OPTIONS",
    "TRAIL_SEGMENT_BUDGET",
    "WARNING_RGB",
    "Frames",
    "NearMisses",
    "Preview",
    "PreviewSettings",
    "ReportLike",
    "ServeAddress",
    "audience_camera",
    "check_address",
    "finding_text",
    "finding_time",
    "formation_label",
    "frame_at",
    "led_rgb",
    "near_misses",
    "request_refusal",
    "serve",
    "served",
    "soundtrack_of",
    "Soundtrack",
]

_finding_text = finding_text  # its name in the single-module preview (tests use it)

_NEEDS_VISER = {
    "Preview": "showc.preview.app",
    "STEP_OPTIONS": "showc.preview.panel",
    "serve": "showc.preview.server",
    "served": "showc.preview.server",
}


def __getattr__(name: str) -> Any:
    """``Preview``, ``serve`` and ``STEP_OPTIONS``, imported (with viser) on first use."""
    if name in _NEEDS_VISER:
        value = getattr(importlib.import_module(_NEEDS_VISER[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_NEEDS_VISER})
