"""Continuous-time safety verification of exported trajectories (``showc check``).

``verify(times, positions, limits=..., plan=...)`` checks what will actually be flown:
between two exported frames every drone moves on the straight segment (linear
interpolation, the promise of the export), and every check below is exact for that
continuous-time trajectory, not only at the samples.

* ``min_separation``: the exact closest approach of every pair of linearly moving drones
  inside every interval. A broad phase (a ``cKDTree`` built once per *epoch*) finds the
  candidate pairs. The fleet's common motion (translation, rotation, uniform scaling) is
  modelled and removed; an epoch lasts while what is left stays within ``skin``, so the
  pair list provably stays valid and the tree is rebuilt only every few dozen frames.
* ``max_speed_xy`` / ``max_speed_up`` / ``max_speed_down``: segment velocities.
* ``max_acceleration``: second differences at the frames (norm of the 3D vector), on the
  uniform frame grid the export promises (anything else is refused: the value of a second
  difference depends on the spacing of the frames).
* ``max_altitude`` / ``ground``: height above / depth below the home plane (the plan's home
  grid, else z = 0) at the frames (z is linear between them).
* ``geofence``: the optional box (convex: frames are exact) or polygon prism with floor and
  ceiling (exact largest excursion of every segment that comes near the polygon).

Every check but ``min_separation`` feeds a ``_Tracker`` the quantity whose larger value is
worse (a bound from below is fed negated), so its screening can only look at the worst
drone. Violations are merged per drone (pair) into runs of consecutive frames, counted
exactly (``Check.count``); at most ``VerifyOptions.max_findings`` per check are listed.
* ``arrival`` / ``hold`` / ``land`` (when a ``FlightPlan`` is given): every formation reached
  by its keyframe time within ``arrival_tolerance`` and held within it; every drone on a
  home-grid slot at landing.
* ``max_flight_time`` (optional): take-off to touch-down per drone.

Findings from earlier stages (simulator, shape spacing) passed as ``findings`` count as
failures and appear under their own check names (warnings are reported, never failures).
The report lists what was found while planning first, with the violations it explains
grouped under it (``showc.findings``), and warns about checks that pass within 1 % of a
limit.

The result is a ``Report`` that summarises (``summary``), serialises (``to_dict``,
``to_json``, ``to_junit``) and plots itself (``plot``). The JSON schema is documented in
``Report.to_dict``.
"""

from __future__ import annotations

import base64
import dataclasses
import html
import io
import json
import math
import os
import re
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from showc import fence
from showc.findings import Cause, by_check, group_by_cause, printable, windows_of
from showc.show import Finding, FlightPlan, Geofence, InputError, Limits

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

    # ------------------------------------------------------------------ text
    def summary(self, *, max_violations: int = 5) -> str:
        """Human summary: the causes found while planning with the violations they explain,
        one line per check, the first few other violations, the warnings and the verdict."""
        causes, others = group_by_cause(self.findings)
        lines = []
        title = f"showc check{': ' + self.name if self.name else ''}"
        t = self.series.times
        span = f"{t[0]:.1f}-{t[-1]:.1f} s" if len(t) else "no frames"
        lines.append(f"{title} ({self.n_drones} drones, {len(t)} frames, {span})")
        if causes:
            n = len(causes)
            lines.append(f"{n} problem{'s' if n != 1 else ''} found while planning (fix first):")
            for c in causes:
                lines.append(f"  - {_finding_text(c.finding)}")
                lines += [f"      {line}" for line in _caused_lines(c.caused)]
        width = max((len(c.name) for c in self.checks), default=10)
        for c in self.checks:
            lines.append(f"  {_status(c):4} {c.name:<{width}}  {self._check_text(c)}")
        n = len(others)
        if n:
            head = "other violation" if causes else "violation"
            lines.append(f"{n} {head}{'s' if n != 1 else ''}:")
            for f in others[:max_violations]:
                lines.append(f"  - {_finding_text(f)}")
            if n > max_violations:
                lines.append(f"  ... and {n - max_violations} more")
        warn = self.warnings
        if warn:
            lines.append(f"{len(warn)} warning{'s' if len(warn) != 1 else ''} (not failures):")
            lines += [f"  - {_finding_text(f)}" for f in warn[:max_violations]]
            if len(warn) > max_violations:
                lines.append(f"  ... and {len(warn) - max_violations} more")
        lines.append("PASS" if self.ok else "FAIL")
        # Names come from the show file: no control characters (terminal escapes, line
        # breaks that fake a verdict) inside a line.
        return "\n".join(printable(line) for line in lines)

    def _check_text(self, c: Check) -> str:
        """The check line's text: its worst value with the sense that is checked, or for a
        check of an earlier stage (controller, barrier...) its first problem in words."""
        mine = [f for f in self.findings if f.check == c.name and f.severity == "error"]
        planned = sum(f.planning for f in mine)
        if c.name in _CHECKS or c.name in _STAGE_CHECKS:
            txt = _worst_text(c)
            if planned and not c.passed:
                txt += f" ({planned} found while planning)"
            return txt
        if not mine:
            return _worst_text(c)
        more = f" (+{len(mine) - 1} more)" if len(mine) > 1 else ""
        return f"{len(mine)} problem{'s' if len(mine) != 1 else ''}: {mine[0].message}{more}"

    # ------------------------------------------------------------------ json
    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict in the stable schema ``showc.verify.report`` version 1.

        Keys: ``schema`` (str), ``version`` (int), ``ok`` (bool), ``name`` (str),
        ``drones`` (int), ``frames`` (int), ``start``/``end`` (s), ``limits`` (the Limits
        fields; geofence as a dict or null), ``checks`` (list of {name, passed, skipped,
        value, limit, unit, sense, drones, time, count, exact}), ``violations`` (list of
        {check, message, drones, start, end, value, limit, where, severity, planning, cause}:
        every error, those found while planning first; ``cause`` is the index in
        ``planning`` of the planning finding that explains it, or null), ``planning`` (list
        of the errors found while planning that explain others, cause first, each a
        violation record plus ``caused``: [{check, count, windows, worst}] with ``worst``
        a violation record), ``warnings`` (list of violation records with severity
        "warning": findings that pass, and checks within 1 % of their limit),
        ``windows`` (list of {label, kind, start, end}), ``closest_approach``
        ({distance, time, drones, exact}), ``peaks`` ({name: {value, time, drone}}).
        Times in s, lengths in m, speeds in m/s, accelerations in m/s^2; unknown values are
        null. Fields are only ever added within a version (``planning``, ``warnings`` and
        the violations' ``severity``, ``planning`` and ``cause`` were).
        """
        t = self.series.times
        causes = group_by_cause(self.findings)[0]
        cause_of: dict[int, int] = {}
        for i, c in enumerate(causes):
            cause_of.update((id(f), i) for f in c.caused)
        errors = [f for f in self.findings if f.severity == "error"]
        # Causes first, then what else was found while planning, then the rest in order.
        ordered = _unique([c.finding for c in causes] + [f for f in errors if f.planning] + errors)
        return {
            "schema": SCHEMA,
            "version": SCHEMA_VERSION,
            "ok": self.ok,
            "name": self.name,
            "drones": self.n_drones,
            "frames": int(len(t)),
            "start": _num(t[0]) if len(t) else None,
            "end": _num(t[-1]) if len(t) else None,
            "limits": _limits_dict(self.limits),
            "checks": [
                {
                    "name": c.name,
                    "passed": c.passed,
                    "skipped": c.skipped,
                    "value": _num(c.value),
                    "limit": _num(c.limit),
                    "unit": c.unit,
                    "sense": c.sense,
                    "drones": [int(d) for d in c.drones],
                    "time": _num(c.time),
                    "count": c.count,
                    "exact": c.exact,
                }
                for c in self.checks
            ],
            "violations": [_finding_dict(f, cause_of.get(id(f))) for f in ordered],
            "planning": [
                {
                    **_finding_dict(c.finding),
                    "caused": [
                        {
                            "check": check,
                            "count": len(fs),
                            "windows": list(dict.fromkeys(f.where for f in fs if f.where)),
                            "worst": _finding_dict(_worst_finding(fs, _sense(check)), i),
                        }
                        for check, fs in by_check(c.caused)
                    ],
                }
                for i, c in enumerate(causes)
            ],
            "warnings": [_finding_dict(f) for f in self.warnings],
            "windows": [
                {"label": w.label, "kind": w.kind, "start": _num(w.start), "end": _num(w.end)}
                for w in self.windows
            ],
            "closest_approach": {
                k: (_num(v) if isinstance(v, float) else v)
                for k, v in self.closest_approach.items()
            },
            "peaks": {
                k: {kk: _num(vv) if isinstance(vv, float) else vv for kk, vv in v.items()}
                for k, v in self.peaks.items()
            },
        }

    def to_json(self, *, indent: int | None = 2) -> str:
        """``to_dict`` as JSON text (non-finite numbers become null)."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    # ------------------------------------------------------------------ junit
    def to_junit(self) -> str:
        """JUnit XML: the causes found while planning first, then one testcase per check per
        formation/transition window.

        Each cause is a failing testcase ``"planning: <check> [<window>]"`` whose failure
        message is the planning finding's full text (e.g. the size a crowded shape fits at)
        and whose body lists what it caused. The check testcases are named
        ``"<check> [<window>]"`` with the plan's labels (``"ring"``, ``"ring -> star"``):
        the time-based checks get one per window, ``arrival``/``hold`` one per formation,
        the others (``land``, ``max_flight_time``, findings from earlier stages) one
        ``[show]`` testcase, or one per window their findings name (``where``). A testcase
        fails when an error of its check overlaps its window (its message names the cause
        when there is one); errors outside every window land on a ``[show]`` testcase.
        Warnings (not failures) are suite properties named ``warning`` and the suite's
        ``<system-out>``.
        """
        name = self.name or "show"
        suite = ET.Element("testsuite", name=f"showc check {name}")
        cases = 0
        failures = 0
        windows = self.windows or (Window("show", "show", *_span(self.series.times)),)
        causes, _ = group_by_cause(self.findings)
        cause_of: dict[int, Finding] = {}
        for c in causes:
            cause_of.update((id(f), c.finding) for f in c.caused)
            cause_of[id(c.finding)] = c.finding
        warn = self.warnings
        if warn:
            props = ET.SubElement(suite, "properties")
            for f in warn:
                ET.SubElement(props, "property", name="warning", value=_finding_text(f))
        classname = f"showc.{_xml_name(name)}"
        for c in causes:
            f = c.finding
            case = ET.SubElement(
                suite,
                "testcase",
                classname=classname,
                name=f"planning: {f.check} [{f.where or 'show'}]",
            )
            cases += 1
            failures += 1
            fail = ET.SubElement(case, "failure", message=_finding_text(f), type="planning")
            fail.text = "\n".join([_finding_text(f), *_caused_lines(c.caused)])
        by_check: dict[str, list[Finding]] = {}
        for f in self.findings:
            if f.severity == "error":
                by_check.setdefault(f.check, []).append(f)
        for c in self.checks:
            fs = by_check.get(c.name, [])
            if c.skipped or c.name not in _WINDOWED:
                mine: tuple[Window, ...] = ()
            elif c.name in ("arrival", "hold"):
                mine = tuple(w for w in windows if w.kind == "formation")
            else:
                mine = windows
            placed: set[int] = set()
            per_window = []
            for w in mine:
                hit = [f for f in fs if _in_window(f, w, last=w is windows[-1])]
                placed.update(id(f) for f in hit)
                per_window.append((w.label, hit))
            rest = [f for f in fs if id(f) not in placed]
            if not mine:  # not time-windowed: group by the label a finding names, if any
                labels = {w.label for w in windows}
                named: dict[str, list[Finding]] = {}
                for f in rest:
                    named.setdefault(f.where if f.where in labels else "show", []).append(f)
                per_window += sorted(named.items()) or [("show", [])]
            elif rest:
                per_window.append(("show", rest))
            for label, hit in per_window:
                case = ET.SubElement(
                    suite, "testcase", classname=classname, name=f"{c.name} [{label}]"
                )
                cases += 1
                if c.skipped:
                    ET.SubElement(case, "skipped", message="not configured")
                elif hit:
                    failures += 1
                    # The causes head the message; count and worst are what was flown
                    # (a planning finding alone fails the testcase with its own text).
                    why = _unique([cause_of[id(f)] for f in hit if id(f) in cause_of])
                    head = "".join(f"caused by {_finding_text(x)} | " for x in why)
                    flown = [f for f in hit if not f.planning] or hit
                    worst = _worst_finding(flown, c.sense)
                    fail = ET.SubElement(
                        case,
                        "failure",
                        message=f"{head}{len(flown)} violation(s); worst: {_finding_text(worst)}",
                        type=c.name,
                    )
                    body = [f"caused by {_finding_text(x)}" for x in why]
                    body += [_finding_text(f) for f in flown[:50]]
                    if len(flown) > 50:
                        body.append(f"... and {len(flown) - 50} more")
                    fail.text = "\n".join(body)
        if warn:
            out = ET.SubElement(suite, "system-out")
            out.text = "\n".join(f"warning: {_finding_text(f)}" for f in warn)
        suite.set("tests", str(cases))
        suite.set("failures", str(failures))
        suite.set("errors", "0")
        suite.set("skipped", str(sum(1 for e in suite.iter("skipped"))))
        root = ET.Element("testsuites", tests=str(cases), failures=str(failures))
        root.append(suite)
        ET.indent(root)
        # Names come from the show file: a control character in one (legal in YAML) is not
        # legal in XML 1.0, and CI's JUnit readers reject the whole report.
        body = _XML_INVALID.sub("\ufffd", ET.tostring(root, encoding="unicode"))
        return '<?xml version="1.0" encoding="UTF-8"?>\n' + body + "\n"

    # ------------------------------------------------------------------ plot
    def plot(self, path: str | Path) -> Path:
        """Write the time-series plot to ``path``: ``.png``, ``.svg`` or self-contained
        ``.html``.

        Three panels over show time: minimum separation, peak speeds, peak acceleration, with
        the limits drawn as dashed lines and formation windows shaded. Drawn on a
        ``matplotlib.figure.Figure`` of its own (no pyplot, no global backend switch), with
        every text taken literally (a name like ``$\\frac{1}$`` is not mathtext).
        """
        path = Path(path)
        ext = path.suffix.lower()
        if ext not in (".png", ".html", ".htm", ".svg"):
            raise InputError(str(path), "plot file must end in .png, .svg or .html")
        if path.exists() and not path.is_file():
            raise InputError(str(path), "cannot write here: not a regular file")
        import matplotlib

        with matplotlib.rc_context({"text.parse_math": False, "text.usetex": False}):
            fig = self._figure()
            if ext in (".png", ".svg"):
                out = io.BytesIO()
                fig.savefig(out, format=ext[1:], dpi=110)
                data = out.getvalue()
            else:
                buf = io.StringIO()
                fig.savefig(buf, format="svg")
                data = self._html(buf.getvalue()).encode("utf-8")
        # Atomic: an error or Ctrl-C never leaves half a plot or clobbers the old one.
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        try:
            tmp.write_bytes(data)
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)
        return path

    def _figure(self):  # noqa: ANN202 - matplotlib figure
        """The plot as a stand-alone ``Figure`` on an Agg canvas (``savefig`` picks the
        SVG canvas itself). Texts are drawn with ``parse_math=False``."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        s = self.series
        lim = self.limits
        fig = Figure(figsize=(11, 8))
        FigureCanvasAgg(fig)
        axes = fig.subplots(3, 1, sharex=True)
        lit = {"parse_math": False}
        t = s.times
        ax = axes[0]
        ax.plot(t, s.min_separation, color="tab:blue", lw=1, label="closest pair")
        ax.axhline(lim.min_separation, color="tab:red", ls="--", lw=1, label="min_separation")
        ax.set_ylabel("min separation (m)", **lit)
        ax.set_ylim(0, max(s.horizon * 1.05, lim.min_separation * 1.2))
        ax = axes[1]
        ax.plot(t, s.speed_xy, lw=1, color="tab:blue", label="horizontal")
        ax.plot(t, s.speed_up, lw=1, color="tab:green", label="climb")
        ax.plot(t, s.speed_down, lw=1, color="tab:orange", label="descent")
        ax.axhline(lim.max_speed_xy, color="tab:blue", ls="--", lw=0.8)
        ax.axhline(lim.max_speed_up, color="tab:green", ls="--", lw=0.8)
        ax.axhline(lim.max_speed_down, color="tab:orange", ls="--", lw=0.8)
        ax.set_ylabel("peak speed (m/s)", **lit)
        ax = axes[2]
        ax.plot(t, s.acceleration, lw=1, color="tab:purple", label="acceleration")
        ax.axhline(lim.max_acceleration, color="tab:purple", ls="--", lw=0.8, label="limit")
        ax.set_ylabel("peak accel (m/s²)", **lit)
        ax.set_xlabel("show time (s)", **lit)
        ax0 = axes[0]
        ax0.axhline(s.horizon, color="0.5", ls=":", lw=0.8, label="series clipped above")
        for w in self.windows:
            if w.kind != "formation":
                continue
            if w.end > w.start:
                for a in axes:
                    a.axvspan(w.start, w.end, color="0.85", alpha=0.6, lw=0)
            else:
                for a in axes:
                    a.axvline(w.start, color="0.6", lw=0.8)
            ax0.text(
                (w.start + w.end) / 2,
                0.02,
                printable(w.label),
                transform=ax0.get_xaxis_transform(),
                ha="center",
                va="bottom",
                fontsize=7,
                color="0.3",
                **lit,
            )
        for f in self.findings:
            if f.time is not None and f.check in ("min_separation",):
                axes[0].axvline(f.time, color="tab:red", lw=0.5, alpha=0.5)
        for a in axes:
            a.legend(loc="best", fontsize=7)
            a.grid(alpha=0.3)
        title = printable(f"showc check {self.name}".rstrip())
        fig.suptitle(f"{title}: {'PASS' if self.ok else 'FAIL'}", **lit)
        fig.tight_layout()
        return fig

    def _html(self, svg: str) -> str:
        def esc(text: str) -> str:
            return html.escape(printable(text))

        causes, others = group_by_cause(self.findings)
        rows = "".join(
            f"<tr class='{'pass' if c.passed else 'fail'}'><td>{_status(c)}</td>"
            f"<td>{esc(c.name)}</td><td>{esc(self._check_text(c))}</td></tr>"
            for c in self.checks
        )
        plan = ""
        if causes:
            items = "".join(
                f"<li><b>{esc(_finding_text(c.finding))}</b>"
                + (
                    "<ul>"
                    + "".join(f"<li>{esc(x)}</li>" for x in _caused_lines(c.caused))
                    + "</ul>"
                    if c.caused
                    else ""
                )
                + "</li>"
                for c in causes
            )
            plan = (
                f"<h2 id='planning'>{len(causes)} found while planning (fix first)</h2>"
                f"<ul class='planning'>{items}</ul>"
            )
        viol = "".join(f"<li>{esc(_finding_text(f))}</li>" for f in others[:200])
        more = f"<p>... and {len(others) - 200} more</p>" if len(others) > 200 else ""
        head = "other violations" if causes else "violations"
        warn = self.warnings
        warns = (
            f"<h2 id='warnings'>{len(warn)} warnings (not failures)</h2><ul>"
            + "".join(f"<li>{esc(_finding_text(f))}</li>" for f in warn)
            + "</ul>"
            if warn
            else ""
        )
        title = f"showc check {self.name}".rstrip()
        data = base64.b64encode(self.to_json(indent=None).encode()).decode()
        return (
            "<!DOCTYPE html><html><head><meta charset='utf-8'>"
            f"<title>{esc(title)}</title><style>"
            "body{font-family:sans-serif;margin:1em}td{padding:2px 8px}"
            ".pass td:first-child{color:green}.fail td:first-child{color:#c00;font-weight:bold}"
            ".planning>li{margin-bottom:.5em}"
            "</style></head><body>"
            f"<h1>{esc(title)}: {'PASS' if self.ok else 'FAIL'}</h1>{plan}"
            f"{svg[svg.find('<svg') :]}<table>{rows}</table>"
            f"<h2 id='violations'>{len(others)} {head}</h2><ul>{viol}</ul>{more}{warns}"
            f"<script type='application/json' id='report' data-encoding='base64'>{data}</script>"
            "</body></html>"
        )


# ====================================================================== entry point
def verify(
    times: np.ndarray,
    positions: np.ndarray,
    *,
    limits: Limits,
    plan: FlightPlan | None,
    findings: Sequence[Finding] = (),
    name: str = "",
    options: VerifyOptions = VerifyOptions(),
) -> Report:
    """Check the continuous-time trajectory through ``positions`` against ``limits``.

    ``times`` (T,) float s, strictly increasing and on a uniform grid ``t_0 + k h`` (only
    the last frame may come sooner: ``land`` off the grid), the time grid of the export;
    ``positions`` (T, N, 3) float32/float64 m (between frames drones move on straight
    segments). ``plan`` gives the schedule (None skips arrival/hold/land). ``findings``
    from earlier stages count as failures. Raises ``InputError`` on malformed arrays and
    on frames off a uniform grid: acceleration (a second difference of the frames) would
    depend on how the frames are spaced, so it is bounded only at the exported rate.
    """
    times = np.asarray(times, dtype=np.float64)
    positions = np.asarray(positions)
    if positions.dtype not in (np.float32, np.float64):
        positions = positions.astype(np.float64)
    if positions.ndim != 3 or positions.shape[2] != 3:
        raise InputError(None, f"positions must have shape (T, N, 3), got {positions.shape}")
    if times.ndim != 1 or len(times) != positions.shape[0]:
        raise InputError(None, f"times must have shape ({positions.shape[0]},), got {times.shape}")
    if len(times) < 1 or positions.shape[1] < 1:
        raise InputError(None, "nothing to check: no frames or no drones")
    if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
        raise InputError(None, "times must be finite and strictly increasing")
    _check_grid(times)
    if plan is not None and plan.positions.shape[1] != positions.shape[1]:
        raise InputError(
            None, f"plan has {plan.positions.shape[1]} drones, trajectory has {positions.shape[1]}"
        )
    if plan is not None:
        check_plan(plan, times)
    _check_limits(limits)

    windows = _windows(plan, times)
    home_z = float(np.min(plan.positions[0, :, 2])) if plan is not None else 0.0
    T, N = positions.shape[:2]
    horizon = options.horizon if options.horizon is not None else 2.0 * limits.min_separation
    horizon = max(horizon, limits.min_separation)

    out: list[Finding] = []
    checks: dict[str, Check] = {}

    finite = np.ones(positions.shape[1], dtype=bool)
    for f0 in range(0, positions.shape[0], 256):
        # a sum over frames is NaN/inf exactly when a term is (float64: no overflow)
        tot = positions[f0 : f0 + 256].sum(axis=0, dtype=np.float64)
        finite &= np.isfinite(tot).all(axis=1)
    bad = np.flatnonzero(~finite)
    checks["finite"] = Check(
        "finite",
        bad.size == 0,
        float(bad.size),
        0.0,
        "drones",
        "max",
        tuple(int(i) for i in bad[:10]),
        None,
        int(bad.size),
    )
    if bad.size:
        out.append(
            Finding(
                "finite",
                f"{bad.size} drone(s) have NaN/inf positions",
                drones=tuple(int(i) for i in bad),
                value=float(bad.size),
                limit=0.0,
            )
        )
    # Non-finite positions fail above; replace them so the remaining checks still run.
    if bad.size:
        positions = np.nan_to_num(positions, nan=0.0, posinf=1e9, neginf=-1e9)

    sep = _separation(times, positions, limits.min_separation, horizon, options)
    checks["min_separation"] = sep.check
    out += sep.findings

    kin = _kinematics(times, positions, limits, home_z, options)
    for c in kin.checks:
        checks[c.name] = c
    out += kin.findings

    if limits.geofence is not None:
        c, fs = _geofence(times, positions, limits.geofence, home_z, options)
        checks["geofence"] = c
        out += fs
    else:
        checks["geofence"] = Check("geofence", True, None, None, "m", "max", skipped=True)

    if plan is not None:
        for c, fs in _schedule(
            times, positions, plan, limits.arrival_tolerance, options.max_findings
        ):
            checks[c.name] = c
            out += fs
    else:
        for nm in ("arrival", "hold", "land"):
            checks[nm] = Check(nm, True, None, limits.arrival_tolerance, "m", "max", skipped=True)

    if limits.max_flight_time is not None:
        c, fs = _flight_time(
            times,
            positions,
            limits.max_flight_time,
            home_z,
            limits.arrival_tolerance,
            options.max_findings,
        )
        checks["max_flight_time"] = c
        out += fs
    else:
        checks["max_flight_time"] = Check(
            "max_flight_time", True, None, None, "s", "max", skipped=True
        )

    # Place our findings in their formation/transition window.
    out = [_with_where(f, windows) for f in out]
    # Findings from earlier stages: failures under their own names.
    extra = list(findings)
    for f in extra:
        if f.severity == "warning":  # reported, never a failure
            continue
        c = checks.get(f.check)
        if c is None:
            unit, sense = _CHECKS.get(f.check, ("", "max"))
            checks[f.check] = Check(
                f.check, False, f.value, f.limit, unit, sense, tuple(f.drones), f.time, 1
            )
        else:
            checks[f.check] = Check(
                c.name,
                False,
                c.value if c.value is not None else f.value,
                c.limit if c.limit is not None else f.limit,
                c.unit,
                c.sense,
                c.drones or tuple(f.drones),
                c.time if c.time is not None else f.time,
                c.count + 1,
                c.exact,
                False,
            )
    order = list(_CHECKS) + [k for k in checks if k not in _CHECKS]
    # "... and K more" (no time) goes after the violations of its check that are listed
    ordered = sorted(out, key=lambda f: (_finding_key(f)[0], f.time is None, _finding_key(f)))
    all_findings = tuple(ordered) + tuple(extra)

    series = Series(
        times=times,
        min_separation=sep.series,
        pairs=sep.pairs,
        speed_xy=kin.series["speed_xy"],
        speed_up=kin.series["speed_up"],
        speed_down=kin.series["speed_down"],
        acceleration=kin.series["acceleration"],
        altitude=kin.series["altitude"],
        horizon=horizon,
    )
    return Report(
        checks=tuple(checks[k] for k in order if k in checks),
        findings=all_findings,
        series=series,
        windows=windows,
        limits=limits,
        n_drones=N,
        name=name,
        extra={"separation_stats": sep.stats},
    )


# ====================================================================== geometry
def check_plan(plan: FlightPlan, times: np.ndarray) -> None:
    """InputError unless ``plan`` is a well-formed schedule for the trajectory at ``times``:
    K >= 2 keyframes, finite, times never decreasing from the first frame to the last (the
    home grid at the start, ``land`` at the last frame), so no check can be skipped by a
    plan that stops early (e.g. a tampered MCAP)."""
    kt = np.asarray(plan.times, dtype=np.float64)
    kp = np.asarray(plan.positions)
    if kt.ndim != 1 or kt.size < 2 or kp.ndim != 3 or kp.shape[0] != kt.size or kp.shape[2] != 3:
        raise InputError(
            None,
            f"flight plan needs times (K >= 2,) and positions (K, N, 3), got {kt.shape}, "
            f"{kp.shape}",
        )
    if len(plan.labels) != kt.size:
        raise InputError(None, f"flight plan has {len(plan.labels)} labels for {kt.size} keyframes")
    if not (np.all(np.isfinite(kt)) and np.all(np.isfinite(kp))):
        raise InputError(None, "flight plan times and positions must be finite")
    if np.any(np.diff(kt) < 0):
        raise InputError(None, "flight plan times must never decrease")
    eps = 1e-6 * max(1.0, abs(float(times[-1])))
    if abs(kt[0] - times[0]) > eps or abs(kt[-1] - times[-1]) > eps:
        raise InputError(
            None,
            f"flight plan spans {kt[0]:g}-{kt[-1]:g} s but the trajectory {times[0]:g}-"
            f"{times[-1]:g} s: the plan must run from take-off to land",
        )


def _check_grid(times: np.ndarray) -> None:
    """InputError unless ``times`` (T,) s is a uniform grid ``t_0 + k h`` with at most a
    shorter last frame (``land`` off the grid): the time grid of docs/ARCHITECTURE.md.

    Acceleration is a second difference of the frames; on a straight-line path it is
    concentrated at the corners, and its value depends on the spacing of the frames there
    (the same path reads 79 m/s^2 at 10 Hz and 1.3 m/s^2 with the hover frames dropped), so
    it is only meaningful at the rate the show was exported at. Tolerance: 1e-6 of a step
    or 2 ns, whichever is larger (MCAP stores nanoseconds)."""
    T = len(times)
    if T < 3:
        return
    h = (times[T - 2] - times[0]) / (T - 2)
    tol = max(1e-6 * h, 2e-9)
    k = np.arange(T - 1)
    off = np.abs(times[:-1] - (times[0] + k * h))
    bad = int(np.argmax(off))
    if off[bad] > tol:
        raise InputError(
            None,
            f"frame times must be on a uniform grid (every {h:.6g} s from {times[0]:.6g} s, "
            f"only the last frame may be closer): frame {bad} is at {times[bad]:.9g} s, "
            f"expected {times[0] + bad * h:.9g} s",
        )
    if times[-1] - times[-2] > h + tol:
        raise InputError(
            None,
            f"frame times must be on a uniform grid (every {h:.6g} s): the last frame is "
            f"{times[-1] - times[-2]:.6g} s after the one before, more than a step",
        )


def _check_limits(limits: Limits) -> None:
    """InputError for a NaN, zero or negative limit: a comparison with NaN is never a violation,
    so such a limit would silently switch its check off."""
    for f in dataclasses.fields(Limits):
        v = getattr(limits, f.name)
        if f.name == "geofence" or (f.name == "max_flight_time" and v is None):
            continue
        if not (isinstance(v, int | float) and not isinstance(v, bool) and v > 0):
            raise InputError(None, f"limits.{f.name} must be a number > 0, got {v!r}")


def closest_approach(
    p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Exact closest approach of two points moving linearly over one interval.

    ``p0, p1`` (..., 3) start/end of the first, ``q0, q1`` of the second (m). Returns
    ``(distance (...,) m, s (...,))`` with ``s`` in [0, 1] the fraction of the interval at
    which the minimum distance is reached (the earliest one when the distance is constant).
    """
    r0 = np.asarray(p0, dtype=np.float64) - np.asarray(q0, dtype=np.float64)
    r1 = np.asarray(p1, dtype=np.float64) - np.asarray(q1, dtype=np.float64)
    return _closest(r0, r1)


def _closest(r0: np.ndarray, r1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distance, s) of the segment r0 -> r1 (relative positions, (..., 3)) from the origin."""
    dr = r1 - r0
    a = np.einsum("...i,...i->...", dr, dr)
    b = np.einsum("...i,...i->...", r0, dr)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(a > 0, -b / np.where(a > 0, a, 1), 0)
    s = np.clip(s, 0, 1).astype(r0.dtype, copy=False)
    c = r0 + s[..., None] * dr
    return np.sqrt(np.einsum("...i,...i->...", c, c)), s


def _closest2(r: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Squared closest approach per interval of component-major relative positions.

    ``r`` (3, M, F+1): relative position of M pairs at F+1 frames. Returns
    ``(d2 (M, F), s (M, F), q (M, F+1))``: squared minimum distance on each interval's
    segment, the fraction of the interval where it is reached, and the squared relative
    distances at the frames. Rounding makes the computed d2 differ from the exact one of
    these ``r`` by a multiple of the unit roundoff times ``q_k + q_k+1`` (which long
    segments make large), never of the result: ``_SCREEN_SLACK`` eps is such a bound with
    a wide margin. Written as a few in-place passes over contiguous arrays
    (q_k = |r_k|^2, c_k = r_k . r_k+1) because this is the hot loop.
    """
    q = r[0] * r[0]
    q += r[1] * r[1]
    q += r[2] * r[2]
    c = r[0, :, :-1] * r[0, :, 1:]
    c += r[1, :, :-1] * r[1, :, 1:]
    c += r[2, :, :-1] * r[2, :, 1:]
    q0 = q[:, :-1]
    b = c - q0  # r0 . (r1 - r0)
    aa = q0 + q[:, 1:]
    aa -= 2 * c  # |r1 - r0|^2
    np.maximum(aa, np.finfo(r.dtype).tiny, out=aa)
    s = np.negative(b)
    with np.errstate(over="ignore", invalid="ignore"):
        s /= aa
    np.clip(s, 0, 1, out=s)
    aa *= s  # d2 = q0 + s (2 b + s aa)
    aa += b
    aa += b
    aa *= s
    aa += q0
    np.maximum(aa, 0, out=aa)
    return aa, s, q


def _below_interval(r0: np.ndarray, r1: np.ndarray, m: float) -> tuple[np.ndarray, np.ndarray]:
    """Sub-interval [s_in, s_out] of [0, 1] where |r0 + s (r1 - r0)| < m (float64 (M, 3)).

    Only meaningful for segments whose closest approach is below ``m``.
    """
    dr = r1 - r0
    a = np.einsum("ij,ij->i", dr, dr)
    b = np.einsum("ij,ij->i", r0, dr)
    c = np.einsum("ij,ij->i", r0, r0) - m * m
    disc = np.maximum(b * b - a * c, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        sq = np.sqrt(disc)
        lo = np.where(a > 0, (-b - sq) / np.where(a > 0, a, 1), 0.0)
        hi = np.where(a > 0, (-b + sq) / np.where(a > 0, a, 1), 1.0)
    return np.clip(lo, 0, 1), np.clip(hi, 0, 1)


# ====================================================================== separation
@dataclass(frozen=True)
class _Sep:
    check: Check
    findings: list[Finding]
    series: np.ndarray
    pairs: np.ndarray
    stats: dict[str, float]


def _epoch(
    P: np.ndarray, a: int, horizon: float, skin: float, max_epoch: int, chunk: int
) -> tuple[int, np.ndarray, float]:
    """Extent of the epoch that starts at frame a and the bounds that make it sound.

    The fleet's common motion from frame a is modelled as a similarity (uniform scale x
    rotation ``M(t)`` plus offset ``m(t)``: formations that move, turn, grow or shrink), fitted
    per frame and linearly interpolated between frames like the trajectory itself. With
    ``y_i = x_i(a) - c`` and residual ``u_i(t) = x_i(t) - M(t) y_i - m(t)`` (linear on each
    interval, so bounded by its values at the frames),

        |x_i(t) - x_j(t)| >= sigma |x_i(a) - x_j(a)| - D_i - D_j   for all t in [t_a, t_b],

    where ``sigma`` bounds the smallest singular value of M(t) (Weyl: on an interval it is at
    least min over the ends minus half of |M_k+1 - M_k|_F) and ``D`` bounds |u|. Frames are
    added while (horizon + 2 max D) / sigma <= horizon + skin. If even the first interval
    fails, it is taken alone with the pure-translation model (M = I, sigma = 1).

    Returns ``(b, D (N,) float64 m, sigma)``.
    """
    T, N = P.shape[:2]
    work = np.float32 if P.dtype == np.float32 else np.float64
    eps = float(np.finfo(work).eps)
    Xa = P[a].astype(np.float64)
    c = Xa.mean(axis=0)
    Y = (Xa - c).astype(work)
    Y64 = Y.astype(np.float64)
    var = float(np.einsum("ni,ni->", Y64, Y64)) / N
    ymax = float(np.abs(Y64).max(initial=0.0))
    limit = horizon + skin
    D2 = np.zeros(N, dtype=work)
    w_mean = np.full(N, 1.0 / N, dtype=work)
    sigma, pad = 1.0, 0.0
    M_prev, sv_prev = np.eye(3), 1.0
    b, step = a, 2
    while b < T - 1 and b - a < max_epoch:
        n = min(step, T - 1 - b, max_epoch - (b - a))
        X = P[b + 1 : b + 1 + n]
        # (n, 3): the offset m(t), the fleet's mean (any common vector is sound)
        mX = np.matmul(w_mean, X).astype(np.float64)
        if var > 0:
            cov = np.matmul(X.transpose(0, 2, 1), Y).astype(np.float64) / N
            Uu, S, Vt = np.linalg.svd(cov)
            dg = np.ones((n, 3))
            dg[:, 2] = np.where(np.linalg.det(Uu @ Vt) < 0, -1.0, 1.0)
            scale = np.maximum((S * dg).sum(axis=1) / var, 0.0)
            M = (scale[:, None, None] * (Uu @ (dg[:, :, None] * Vt))).astype(work)
        else:
            scale = np.ones(n)
            M = np.broadcast_to(np.eye(3, dtype=work), (n, 3, 3))
        M64 = M.astype(np.float64)  # exactly the matrices used for the residuals
        Ur = X - np.matmul(Y, M.transpose(0, 2, 1))
        Ur -= mX.astype(work)[:, None, :]
        u2 = np.einsum("fni,fni->fn", Ur, Ur)
        # |X| <= |M y| + |m| + |u|: a bound of the magnitudes without another pass over X
        xmag = float(scale.max()) * ymax * 1.8 + float(np.abs(mX).max()) * 1.8
        xmag += float(np.sqrt(u2.max(initial=0.0)))
        fpad = 32 * eps * (xmag + ymax * (1 + float(scale.max())) + 1.0)
        sv = np.linalg.svd(M64, compute_uv=False)[:, -1]
        dM = np.linalg.norm(np.diff(np.concatenate([M_prev[None], M64]), axis=0), axis=(1, 2))
        svs = np.concatenate([[sv_prev], sv])
        sig_run = np.minimum.accumulate(np.minimum(np.minimum(svs[:-1], svs[1:]) - dM / 2, sigma))
        d_run = np.sqrt(np.maximum.accumulate(np.maximum(u2.max(axis=1), D2.max()))) + max(
            pad, fpad
        )
        ok = (sig_run > 0) & (horizon + 2 * d_run <= limit * np.maximum(sig_run, 0.0))
        take = n if ok.all() else int(np.argmin(ok))
        if take == 0:
            if b == a:  # the first interval alone, pure translation (sigma = 1)
                U1 = P[a + 1] - Y - mX[0].astype(work)
                D = np.sqrt(np.einsum("ni,ni->n", U1, U1).astype(np.float64)) + fpad
                return a + 1, D, 1.0
            break
        D2 = np.maximum(D2, u2[:take].max(axis=0))
        sigma, pad = float(sig_run[take - 1]), max(pad, fpad)
        M_prev, sv_prev = M64[take - 1], float(sv[take - 1])
        b += take
        if take < n:
            break
        step = min(step * 2, chunk)
    return b, np.sqrt(D2.astype(np.float64)) + pad, sigma


def _candidates(
    Pa: np.ndarray, D: np.ndarray, sigma: float, horizon: float, skin: float, max_pairs: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | int:
    """Every pair (i < j) whose lower bound lb = sigma |Pa_i - Pa_j| - D_i - D_j (the least
    distance it can reach in the epoch) is below ``horizon``: i, j (M,) int64 and lb (M,) m.

    Drones with D <= skin / 2 ("slow") are paired by one fixed-radius tree query; the few
    fast ones (a drone that jumps) query with their own radius, so one outlier cannot blow
    the radius up for the whole fleet. When more than ``max_pairs`` pairs would have to be
    listed (a degenerate input: drones piled up or teleporting) returns that count instead.
    """
    N = len(Pa)
    tree = cKDTree(Pa)
    slow = D <= skin / 2
    d_slow = float(D[slow].max(initial=0.0))
    r_slow = (horizon + 2 * d_slow) / sigma
    fast = np.flatnonzero(~slow)
    r = (horizon + D[fast] + float(D.max())) / sigma
    if N * (N - 1) // 2 > max_pairs:  # count before listing (bounded memory)
        # a strided sample first: the full count only when the sample says it is crowded
        idx = np.arange(0, N, max(1, N // 512))
        m = int(tree.query_ball_point(Pa[idx], r_slow, return_length=True).sum()) - len(idx)
        est = m * N / len(idx) / 2
        n = 0
        if est > max_pairs / 8 or fast.size:
            n = (int(tree.query_ball_point(Pa, r_slow, return_length=True).sum()) - N) // 2
        if fast.size:
            n += int(tree.query_ball_point(Pa[fast], r, return_length=True).sum())
        if n > max_pairs:
            return n
    pairs = tree.query_pairs(r_slow, output_type="ndarray")
    pi_, pj_ = pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)
    if fast.size:
        both = slow[pi_] & slow[pj_]
        pi_, pj_ = pi_[both], pj_[both]
        lists = tree.query_ball_point(Pa[fast], r, return_sorted=False)
        cnt = np.array([len(x) for x in lists], dtype=np.int64)
        other = np.concatenate([np.asarray(x, dtype=np.int64) for x in lists])
        me = np.repeat(fast, cnt)
        sel = (other != me) & (slow[other] | (me < other))  # each fast-fast pair once
        lo, hi = np.minimum(me[sel], other[sel]), np.maximum(me[sel], other[sel])
        pi_, pj_ = np.concatenate([pi_, lo]), np.concatenate([pj_, hi])
    da = np.linalg.norm(Pa[pi_] - Pa[pj_], axis=1)
    lb = sigma * da - D[pi_] - D[pj_]
    keep = lb < horizon
    return pi_[keep], pj_[keep], lb[keep]


# float32 eps units of (|r_k|^2 + |r_k+1|^2) by which a float32 closest approach may exceed
# the exact one of the same numbers: about 35 from a worst-case error analysis, 2.1 seen
# over 10^7 random long, passing and near-parallel segments.
_SCREEN_SLACK = 64.0


def _separation(
    times: np.ndarray, P: np.ndarray, min_sep: float, horizon: float, opt: VerifyOptions
) -> _Sep:
    """Exact continuous-time minimum separation over every interval.

    Epochs (see ``_epoch``) bound how far every pair can come closer than it was at the
    epoch's first frame; ``_candidates`` keeps the pairs that could come within ``horizon``
    and each is evaluated exactly on every interval of the epoch: in float32 for float32
    input, with anything whose float32 value is within ``screen_margin`` of
    ``min_separation``, widened by the rounding bound of the pair's magnitudes (which is
    what long segments make large), re-evaluated in float64. Float64 decides every
    verdict, gives the reported distance of those pairs and their entry and exit times.
    Violations are merged per pair into runs of consecutive intervals and streamed
    (``_Runs``): counted exactly, at most ``max_findings`` listed.
    """
    T, N = P.shape[:2]
    n_int = max(T - 1, 0)
    imin2 = np.full(n_int, np.inf)  # squared per-interval minimum
    ipair = np.full((n_int, 2), -1, dtype=np.int64)
    itime = np.full(n_int, np.nan)
    runs = _Runs(False, opt.max_findings)
    overflow: list[Finding] = []
    builds = 0
    pair_frames = 0
    dt = np.diff(times)
    work = np.float32 if (opt.float32_screen and P.dtype == np.float32) else np.float64
    margin = opt.screen_margin if work == np.float32 else 0.0
    slack = _SCREEN_SLACK * float(np.finfo(work).eps)
    lim2 = (min_sep + margin) * (min_sep + margin)  # inf, not OverflowError
    min_sep2 = min_sep * min_sep
    clock = time.perf_counter()
    block_frags: list[tuple[np.ndarray, ...]] = []

    def exact64(ii: np.ndarray, jj: np.ndarray, kk: np.ndarray) -> tuple[np.ndarray, ...]:
        """Float64 relative positions of pairs (ii, jj) at both ends of intervals kk, and
        their closest approach: (r0, r1, d, s)."""
        r0 = P[kk, ii].astype(np.float64) - P[kk, jj].astype(np.float64)
        r1 = P[kk + 1, ii].astype(np.float64) - P[kk + 1, jj].astype(np.float64)
        d, s_ = _closest(r0, r1)
        return r0, r1, d, s_

    def refine(key: np.ndarray, kf: np.ndarray, kl: np.ndarray) -> tuple[np.ndarray, ...]:
        """Exact (distance, its time, entry, exit) of runs key on intervals kf..kl."""
        cnt = kl - kf + 1
        fr = np.repeat(np.arange(key.size), cnt)
        start = np.concatenate([[0], np.cumsum(cnt)[:-1]])
        kk = kf[fr] + np.arange(fr.size) - start[fr]
        ii, jj = np.divmod(key[fr], N)
        r0, r1, d, s_ = exact64(ii, jj, kk)
        best = np.lexsort((d, fr))[start]  # per run, the smallest (the earliest on ties)
        lo_, _ = _below_interval(r0[start], r1[start], min_sep)
        last = start + cnt - 1
        _, hi_ = _below_interval(r0[last], r1[last], min_sep)
        kb = kk[best]
        return (
            d[best],
            times[kb] + s_[best] * dt[kb],
            times[kf] + lo_ * dt[kf],
            times[kl] + hi_ * dt[kl],
        )

    def narrow(Ct: np.ndarray, f0: int, f1: int, pi_: np.ndarray, pj_: np.ndarray) -> int:
        """Exact closest approach of pairs (pi_, pj_) on intervals f0..f1-1 (Ct (N, F+1, 3)
        the frames f0..f1 drone-major); merges the per-interval minimum, collects hits.

        An entry whose float32 value, widened by its rounding bound, stays above the
        screen is decided by it. Below: certainly violating when even its upper bound is
        below ``min_separation`` (counted without float64 work); otherwise decided in
        float64; the per-interval minimum among them is found in float64."""
        F = f1 - f0
        mper = int(max(1, opt.block // F))
        cols = np.arange(F)
        sl = slice(f0, f1)
        for m0 in range(0, len(pi_), mper):
            ci, cj = pi_[m0 : m0 + mper], pj_[m0 : m0 + mper]
            g = np.take(Ct, ci, axis=0)
            g -= np.take(Ct, cj, axis=0)
            d2, s, q = _closest2(np.ascontiguousarray(g.transpose(2, 0, 1)))  # (Mc, F)
            k = np.argmin(d2, axis=0)
            fb = fs_ = fi_ = flag = None
            if d2[k, cols].min() < lim2 + 2 * slack * float(q.max()):  # else none can be
                lo = q[:, :-1] + q[:, 1:]
                lo *= -slack
                lo += d2  # a lower bound of the exact d2
                flag = lo < lim2
                if not flag.any():
                    flag = None
            if flag is not None:
                hi = d2 + (d2 - lo)  # an upper bound of the exact d2
                H = flag & (hi < min_sep2)  # violating whatever the rounding
                mk, fk = np.nonzero(flag & ~H)
                if mk.size:
                    _, _, d64, _ = exact64(ci[mk], cj[mk], fk + f0)
                    H[mk[d64 < min_sep], fk[d64 < min_sep]] = True
                # the least flagged entry per interval, in float64, then any that may beat it
                df = np.where(flag, d2, np.inf)
                fc = np.flatnonzero(flag.any(axis=0))
                kr = np.argmin(df[:, fc], axis=0)
                _, _, b64, bs64 = exact64(ci[kr], cj[kr], fc + f0)
                fb = np.full(F, np.inf)
                fs_ = np.zeros(F)
                fi_ = np.zeros(F, dtype=np.int64)
                fb[fc], fs_[fc], fi_[fc] = b64 * b64, bs64, kr
                rival = flag & (lo < fb[None, :])
                rival[kr, fc] = False
                mk, fk = np.nonzero(rival)
                if mk.size:
                    _, _, d64, s64 = exact64(ci[mk], cj[mk], fk + f0)
                    o = np.lexsort((d64, fk))
                    o = o[np.concatenate([[True], fk[o][1:] != fk[o][:-1]])]
                    up = d64[o] ** 2 < fb[fk[o]]
                    o = o[up]
                    fb[fk[o]], fs_[fk[o]], fi_[fk[o]] = d64[o] ** 2, s64[o], mk[o]
                d2[flag] = np.inf  # decided in float64, not by their float32 values
                k = np.argmin(d2, axis=0)
                if H.any():  # runs of consecutive violating intervals per pair
                    st = H.copy()
                    st[:, 1:] &= ~H[:, :-1]
                    en = H.copy()
                    en[:, :-1] &= ~H[:, 1:]
                    rs, cs = np.nonzero(st)
                    _, ce = np.nonzero(en)
                    z = np.full(rs.size, np.nan)  # values: only for listed runs (refine)
                    block_frags.append((ci[rs] * N + cj[rs], cs + f0, ce + f0, z, z, z, z))
            best = d2[k, cols].astype(np.float64)
            bs = s[k, cols].astype(np.float64)
            bi, bj = ci[k], cj[k]
            if fb is not None:
                take = fb < best
                best = np.where(take, fb, best)
                bs = np.where(take, fs_, bs)
                bi = np.where(take, ci[fi_], bi)
                bj = np.where(take, cj[fi_], bj)
            better = best < imin2[sl]
            if better.any():
                imin2[sl] = np.where(better, best, imin2[sl])
                ipair[sl] = np.where(better[:, None], np.stack([bi, bj], axis=1), ipair[sl])
                itime[sl] = np.where(better, times[sl] + bs * dt[sl], itime[sl])
        return len(pi_) * F

    def flush(f0: int, f1: int) -> None:
        if block_frags:
            frag = tuple(np.concatenate(x) for x in zip(*block_frags, strict=True))
        else:
            frag = _fragments(*(np.zeros(0),) * 6, False)
        runs.add(frag, f0, f1, exact=refine)
        block_frags.clear()

    skipped = 0
    a = 0
    while a < n_int:
        b, D, sigma = _epoch(P, a, horizon, opt.skin, opt.max_epoch, 32)
        cand = _candidates(P[a].astype(np.float64), D, sigma, horizon, opt.skin, opt.max_pairs)
        builds += 1
        if isinstance(cand, int):  # cannot be itemised: fail the epoch, never pass it
            overflow.append(
                Finding(
                    "min_separation",
                    f"{cand} drone pairs may come within {horizon:g} m during "
                    f"{times[a]:.2f}-{times[b]:.2f} s, more than can be checked pair by pair "
                    f"({opt.max_pairs}): drones piled up or jumping; not verified",
                    time=float(times[a]),
                    end=float(times[b]),
                    limit=min_sep,
                )
            )
            imin2[a:b] = 0.0
            a = b
            continue
        pi_, pj_, lb = cand
        if len(pi_) == 0:
            a = b
            continue
        # Two stages per block of frames: the pairs most likely to be closest first; then a
        # pair whose lower bound is at least min_separation and at least every interval's
        # minimum so far can neither violate nor be any interval's closest pair: skipped.
        order = np.argsort(pi_, kind="stable")
        pi_, pj_, lb = pi_[order], pj_[order], lb[order]
        first = lb <= np.median(lb) if len(lb) > 64 else np.ones(len(lb), dtype=bool)
        p1i, p1j = pi_[first], pj_[first]
        rest = np.flatnonzero(~first)
        fper = int(min(b - a, max(8, opt.block // max(len(p1i), 1))))
        for f0 in range(a, b, fper):
            f1 = min(b, f0 + fper)
            Ct = np.ascontiguousarray(P[f0 : f1 + 1].transpose(1, 0, 2), dtype=work)
            pair_frames += narrow(Ct, f0, f1, p1i, p1j)
            if rest.size:
                cut = max(min_sep, float(np.sqrt(imin2[f0:f1].max())))
                sel = rest[lb[rest] < cut]
                skipped += (rest.size - sel.size) * (f1 - f0)
                if sel.size:
                    pair_frames += narrow(Ct, f0, f1, pi_[sel], pj_[sel])
            flush(f0, f1)
        a = b
    imin = np.sqrt(imin2)
    stats = {
        "tree_builds": float(builds),
        "pair_intervals": float(pair_frames),
        "pair_intervals_skipped": float(skipped),
        "seconds": time.perf_counter() - clock,
    }

    # Per-frame series: frame k touches intervals k-1 and k.
    ser = np.full(T, np.inf)
    pr = np.full((T, 2), -1, dtype=np.int64)
    if n_int:
        ser[:-1] = imin
        pr[:-1] = ipair
        left = np.concatenate([[np.inf], imin])
        lpair = np.concatenate([[[-1, -1]], ipair])
        use = left < ser
        ser = np.where(use, left, ser)
        pr = np.where(use[:, None], lpair, pr)
    else:  # single frame: the closest pair and a count, never a list of all pairs
        d0, p0 = _frame_separation(P[0], float(times[0]), min_sep, runs, opt.max_pairs)
        if p0 is not None:
            ser[0], pr[0] = d0, p0
    clipped = ser >= horizon
    pr[clipped] = -1
    ser = np.minimum(ser, horizon)

    findings: list[Finding] = []
    r = runs.listed()
    for key, d, tc, t0, t1 in zip(
        r["key"].tolist(), r["v"].tolist(), r["tv"].tolist(), r["t0"].tolist(),
        r["t1"].tolist(), strict=True,
    ):  # fmt: skip
        i, j = divmod(key, N)
        findings.append(
            Finding(
                "min_separation",
                f"drones {i} and {j} {d:.3f} m apart at t={tc:.3f} s "
                f"(limit {min_sep:g} m), too close {t0:.3f}-{t1:.3f} s",
                time=t0,
                end=t1,
                drones=(i, j),
                value=d,
                limit=min_sep,
            )
        )
    findings += runs.more("min_separation", min_sep)
    findings += overflow
    if n_int and np.isfinite(imin).any():
        k = int(np.argmin(imin))
        best, bt, bp = float(imin[k]), float(itime[k]), tuple(int(x) for x in ipair[k])
        if bp[0] < 0:  # an epoch that could not be itemised
            bt, bp = float(times[k]), ()
    elif not n_int and np.isfinite(ser[0]) and pr[0, 0] >= 0:
        best, bt, bp = float(ser[0]), float(times[0]), tuple(int(x) for x in pr[0])
    else:
        best, bt, bp = math.inf, None, ()
    exact = best < horizon
    count = runs.count + len(overflow)
    check = Check(
        "min_separation",
        count == 0,
        best if exact else horizon,
        min_sep,
        "m",
        "min",
        bp if exact else (),
        bt if exact else None,
        count,
        exact,
    )
    return _Sep(check, findings, ser, pr, stats)


def _frame_separation(
    X: np.ndarray, t: float, min_sep: float, runs: _Runs, budget: int
) -> tuple[float, tuple[int, int] | None]:
    """One frame: the closest pair (distance m, (i, j)) and every pair closer than
    ``min_sep`` into ``runs``, without ever listing all pairs.

    The nearest neighbour of every drone gives the closest pair, a dual-tree count the
    exact number of violating pairs, and only the first ``runs.max_listed`` of them (by
    drone id) are listed, each neighbour query bounded by ``budget`` entries: N drones
    piled on one spot cost O(N log N), not N^2 pairs.
    """
    X = np.asarray(X, dtype=np.float64)
    N = len(X)
    if N < 2:
        return math.inf, None
    tree = cKDTree(X)
    d, j = tree.query(X, k=2)
    idx = np.arange(N)
    other = j[:, 0] != idx  # drones piled up: self may come second
    nb = np.where(other, j[:, 0], j[:, 1])
    i0 = int(np.argmin(np.where(other, d[:, 0], d[:, 1])))
    pair = (min(i0, int(nb[i0])), max(i0, int(nb[i0])))
    dmin = float(np.linalg.norm(X[pair[0]] - X[pair[1]]))
    if not dmin < min_sep:
        return dmin, pair
    r = float(np.nextafter(min_sep, 0.0))
    total = max((int(tree.count_neighbors(tree, r)) - N) // 2, 1)
    got: list[tuple[np.ndarray, ...]] = []
    need, start = runs.max_listed, 0
    while need > 0 and start < N:
        lens = tree.query_ball_point(X[start : start + 256], r, return_length=True)
        m = max(1, int(np.searchsorted(np.cumsum(lens), min(budget, max(4 * need, N)))))
        blk = np.arange(start, min(N, start + m))
        lists = tree.query_ball_point(X[blk], r)
        cnt = np.array([len(x) for x in lists], dtype=np.int64)
        me = np.repeat(blk, cnt)
        oth = np.concatenate([np.asarray(x, dtype=np.int64) for x in lists])
        keep = oth > me
        me, oth = me[keep], oth[keep]
        dd = np.linalg.norm(X[me] - X[oth], axis=1)
        ok = dd < min_sep
        o = np.lexsort((oth[ok], me[ok]))[:need]
        me, oth, dd = me[ok][o], oth[ok][o], dd[ok][o]
        got.append((me, oth, dd))
        need -= me.size
        start = int(blk[-1]) + 1
    me, oth, dd = (np.concatenate(x) for x in zip(*got, strict=True))
    z = np.zeros(me.size, dtype=np.int64)
    tt = np.full(me.size, t)
    runs.add(_fragments(me * N + oth, z, dd, tt, tt, tt, False), 0, 1)
    runs.count = max(runs.count, total)
    return dmin, pair


def _fragments(
    key: np.ndarray,
    k: np.ndarray,
    v: np.ndarray,
    tv: np.ndarray,
    t0: np.ndarray,
    t1: np.ndarray,
    larger: bool,
) -> tuple[np.ndarray, ...]:
    """Hits (M,) -> fragments: maximal runs of consecutive indices ``k`` of one ``key``.

    Each hit has a value ``v`` at time ``tv`` and covers ``t0``..``t1`` s. Returns arrays
    (key, first k, last k, worst v, its time, start t, end t) sorted by (key, first k);
    the worst is the largest ``v`` when ``larger`` else the smallest (the earliest on ties).
    """
    if key.size == 0:
        z = np.zeros(0, dtype=np.int64)
        return z, z, z, np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0)
    order = np.lexsort((k, key))
    key, k, v, tv, t0, t1 = (x[order] for x in (key, k, v, tv, t0, t1))
    brk = np.flatnonzero((key[1:] != key[:-1]) | (k[1:] != k[:-1] + 1)) + 1
    st = np.concatenate([[0], brk])
    en = np.concatenate([brk, [key.size]]) - 1
    fid = np.repeat(np.arange(st.size), en - st + 1)
    best = np.lexsort((-v if larger else v, fid))[st]  # per fragment, worst first
    return key[st], k[st], k[en], v[best], tv[best], t0[st], t1[en]


class _Runs:
    """Violations of one check merged into runs (consecutive indices of one key), streamed.

    ``add`` takes the hits of one block of indices [k0, k1) as fragments (``_fragments``),
    blocks in increasing order. Every run is counted exactly (``count``); the details of at
    most ``max_listed`` runs (the first to start) are kept. Memory is bounded by the open
    runs (at most one per key, those reaching the end of the last block), whatever the
    number of violations.
    """

    _FIELDS = ("key", "last", "listed", "v", "tv", "t0", "t1")

    def __init__(self, larger: bool, max_listed: int) -> None:
        self.larger = larger
        self.max_listed = max(int(max_listed), 0)
        self.count = 0
        self.assigned = 0
        self.open = self._empty()
        self.done: list[dict[str, np.ndarray]] = []

    @staticmethod
    def _empty() -> dict[str, np.ndarray]:
        z, f = np.zeros(0, dtype=np.int64), np.zeros(0)
        return {"key": z, "last": z, "listed": np.zeros(0, dtype=bool), "v": f, "tv": f,
                "t0": f, "t1": f}  # fmt: skip

    def _close(self, runs: dict[str, np.ndarray]) -> None:
        keep = runs["listed"]
        if keep.any():
            self.done.append({f: a[keep] for f, a in runs.items()})

    def add(
        self,
        frag: tuple[np.ndarray, ...],
        k0: int,
        k1: int,
        exact: Callable[..., tuple[np.ndarray, ...]] | None = None,
    ) -> None:
        """Fragments of every hit with index in [k0, k1), grouped by key (``_fragments``).

        ``exact(key, first k, last k) -> (v, tv, t0, t1)`` when given computes the values
        of the fragments that are kept in detail (the listed runs); the others are only
        counted, so their values may be placeholders.
        """
        key, kf, kl, v, tv, t0, t1 = frag
        o = self.open
        used = np.zeros(key.size, dtype=bool)
        fi = oi = np.zeros(0, dtype=np.int64)
        if o["key"].size and key.size:
            first = np.concatenate([[True], key[1:] != key[:-1]]) & (kf == k0)
            cand = np.flatnonzero(first)
            pos = np.minimum(np.searchsorted(o["key"], key[cand]), o["key"].size - 1)
            hit = (o["key"][pos] == key[cand]) & (o["last"][pos] == k0 - 1)
            fi, oi = cand[hit], pos[hit]
            used[fi] = True
        new = np.flatnonzero(~used)
        new = new[np.lexsort((key[new], kf[new]))]  # listing goes by start
        room = max(self.max_listed - self.assigned, 0)
        listed = np.arange(new.size) < room
        if exact is not None:
            need = np.concatenate([fi[o["listed"][oi]], new[listed]])
            if need.size:
                v, tv, t0, t1 = (x.copy() for x in (v, tv, t0, t1))
                v[need], tv[need], t0[need], t1[need] = exact(key[need], kf[need], kl[need])
        if fi.size:
            better = v[fi] > o["v"][oi] if self.larger else v[fi] < o["v"][oi]
            o["v"][oi] = np.where(better, v[fi], o["v"][oi])
            o["tv"][oi] = np.where(better, tv[fi], o["tv"][oi])
            o["t1"][oi] = t1[fi]
            o["last"][oi] = kl[fi]
        still = o["last"] == k1 - 1
        self._close({f: a[~still] for f, a in o.items()})
        o = {f: a[still] for f, a in o.items()}
        if new.size:
            self.assigned += int(listed.sum())
            self.count += int(new.size)
            runs = {"key": key[new], "last": kl[new], "listed": listed, "v": v[new],
                    "tv": tv[new], "t0": t0[new], "t1": t1[new]}  # fmt: skip
            stays = runs["last"] == k1 - 1
            self._close({f: a[~stays] for f, a in runs.items()})
            if stays.any():
                o = {f: np.concatenate([o[f], runs[f][stays]]) for f in o}
                order = np.argsort(o["key"], kind="stable")
                o = {f: a[order] for f, a in o.items()}
        self.open = o

    def listed(self) -> dict[str, np.ndarray]:
        """Close every open run; the listed runs' fields, ordered by start time then key."""
        self._close(self.open)
        self.open = self._empty()
        if not self.done:
            return self._empty()
        out = {f: np.concatenate([d[f] for d in self.done]) for f in self._FIELDS}
        self.done = [out]
        order = np.lexsort((out["key"], out["t0"]))
        return {f: a[order] for f, a in out.items()}

    def more(self, name: str, limit: float | None) -> list[Finding]:
        """The one finding that stands for the runs that were counted but not listed."""
        n = self.count - self.assigned
        if n <= 0:
            return []
        return [
            Finding(
                name,
                f"... and {n} more {name} violation{'s' if n != 1 else ''} (not listed)",
                limit=limit,
            )
        ]


# ====================================================================== kinematics
@dataclass(frozen=True)
class _Kin:
    checks: list[Check]
    findings: list[Finding]
    series: dict[str, np.ndarray]


class _Tracker:
    """Worst value and violation runs of one check whose LARGER value is worse, fed block by
    block in increasing index order.

    Every quantity is fed oriented so that larger is worse (a bound from below, like the
    ground, is fed negated: depth = home_z - z = offset + (-z)), and the checked value is
    ``sqrt(vals)`` (when ``sqrt``) ``+ offset``: increasing by construction, so the row
    maximum of the screened values is always the row's worst drone and no check can be
    screened in the wrong direction.
    """

    def __init__(self, name: str, limit: float, unit: str, n_index: int, max_listed: int) -> None:
        self.name, self.limit, self.unit = name, float(limit), unit
        self.peak = np.full(n_index, -np.inf)
        self.arg = np.full(n_index, -1, dtype=np.int64)
        self.when = np.full(n_index, np.nan)  # time of the peak (nan: the index's own time)
        self.runs = _Runs(True, max_listed)
        self.screened = np.zeros(n_index, dtype=bool)  # peak only a float32 screen value
        self.exact: Callable[[np.ndarray], np.ndarray] | None = None
        self.margin = 0.0

    def feed(
        self,
        vals: np.ndarray,
        k0: int,
        times: np.ndarray,
        span: int,
        *,
        sqrt: bool = False,
        offset: float = 0.0,
        margin: float = 0.0,
        exact: Callable[[np.ndarray], np.ndarray] | None = None,
        cols: np.ndarray | None = None,
        when: np.ndarray | None = None,
    ) -> None:
        """Screen ``vals`` (F, N), larger is worse, for indices k0..k0+F-1.

        The checked quantity is ``sqrt(vals) + offset`` (``sqrt``) or ``vals + offset``.
        Rows whose worst is within ``margin`` of the limit are recomputed by
        ``exact(indices) -> (len, N) float64`` (the checked quantity itself) when given, so
        float32 screening never decides a pass or a fail; ``result`` recomputes the rows
        within ``margin`` of the overall worst, so the reported worst is exact too.
        ``margin`` must bound the screening's rounding error. ``cols`` (N,) maps columns to
        drone ids when ``vals`` holds only some drones; ``when`` (F, N) gives the time of
        each value (default: the index's time). Index k covers ``times[k]`` to
        ``times[k + span]``.
        """
        F = vals.shape[0]
        if F == 0:
            return

        def checked(x: np.ndarray) -> np.ndarray:
            x = x.astype(np.float64)
            return (np.sqrt(x) if sqrt else x) + offset

        rows = np.arange(F)
        if vals.shape[1] == 0:
            self.runs.add(_fragments(*(np.zeros(0),) * 6, True), k0, k0 + F)
            return
        arg = np.argmax(vals, axis=1)
        pk = checked(vals[rows, arg])
        sus = np.flatnonzero(pk > self.limit - margin)
        f = n = np.zeros(0, dtype=np.int64)
        hv = np.zeros(0)
        if sus.size:
            ev = exact(sus + k0) if exact is not None else checked(vals[sus])
            a2 = np.argmax(ev, axis=1)
            pk[sus] = ev[np.arange(len(sus)), a2]
            arg[sus] = a2
            fi, n = np.nonzero(ev > self.limit)
            f, hv = sus[fi], ev[fi, n]
        tk = times[k0 : k0 + F]
        tw = tk[rows] if when is None else when[rows, arg]
        ht = tk[f] if when is None else when[f, n]
        if cols is not None:
            arg, n = cols[arg], cols[n]
        sl = slice(k0, k0 + F)
        better = pk > self.peak[sl]
        self.peak[sl] = np.where(better, pk, self.peak[sl])
        self.arg[sl] = np.where(better, arg, self.arg[sl])
        self.when[sl] = np.where(better, tw, self.when[sl])
        if exact is not None:
            scr = np.ones(F, dtype=bool)
            scr[sus] = False
            self.screened[sl] |= scr & better
            self.exact, self.margin = exact, max(self.margin, margin)
        kk = f + k0
        frag = _fragments(n.astype(np.int64), kk, hv, ht, times[kk], times[kk + span], True)
        self.runs.add(frag, k0, k0 + F)

    def result(self, times: np.ndarray, what: str) -> tuple[Check, list[Finding]]:
        """The check (worst value, exact violation count) and at most ``max_listed`` findings."""
        findings: list[Finding] = []
        r = self.runs.listed()
        for n, v, tv, t0, t1 in zip(
            r["key"].tolist(), r["v"].tolist(), r["tv"].tolist(), r["t0"].tolist(),
            r["t1"].tolist(), strict=True,
        ):  # fmt: skip
            findings.append(
                Finding(
                    self.name,
                    f"drone {n} {what} {v:.3f} {self.unit} at t={tv:.2f} s "
                    f"(limit {self.limit:g} {self.unit}) during {t0:.2f}-{t1:.2f} s",
                    time=t0,
                    end=t1,
                    drones=(n,),
                    value=v,
                    limit=self.limit,
                )
            )
        findings += self.runs.more(self.name, self.limit)
        if self.exact is not None and len(self.peak) and np.isfinite(self.peak).any():
            # the rows that may hold the worst, if only screened: recomputed exactly
            top = np.flatnonzero(self.screened & (self.peak >= self.peak.max() - self.margin))
            for b0 in range(0, top.size, 128):
                k = top[b0 : b0 + 128]
                ev = self.exact(k)
                a = np.argmax(ev, axis=1)
                self.peak[k], self.arg[k] = ev[np.arange(k.size), a], a
            self.screened[top] = False
        if len(self.peak) and np.isfinite(self.peak).any():
            k = int(np.argmax(self.peak))
            t = float(self.when[k]) if np.isfinite(self.when[k]) else float(times[k])
            worst, drone = float(self.peak[k]), (int(self.arg[k]),)
        else:
            worst, drone, t = None, (), None
        n_viol = self.runs.count
        check = Check(self.name, n_viol == 0, worst, self.limit, self.unit, "max", drone, t, n_viol)
        return check, findings


def _kinematics(
    times: np.ndarray,
    P: np.ndarray,
    limits: Limits,
    home_z: float,
    opt: VerifyOptions,
) -> _Kin:
    """Segment speeds, frame accelerations, altitudes and depths, block by block over frames.

    Every quantity goes to its ``_Tracker`` oriented so that larger is worse: altitude is
    ``z - home_z``, the ground check's depth is ``home_z - z`` fed as ``-z`` (the lowest
    drone is the row maximum). Float32 input is screened in float32; every frame whose
    worst value is within a small margin of a limit is recomputed in float64 before
    anything is decided.
    """
    T, N = P.shape[:2]
    nseg = max(T - 1, 0)
    inv_dt = 1.0 / np.diff(times)
    # accelerations at frames 1..T-2: (v_k - v_{k-1}) / h_k
    inv_h = np.zeros(T)
    if T >= 3:
        inv_h[1:-1] = 2.0 / (times[2:] - times[:-2])
    work = np.float32 if P.dtype == np.float32 else np.float64
    f32 = work == np.float32
    rel = 1e-4 if f32 else 0.0
    cap = opt.max_findings
    sxy = _Tracker("max_speed_xy", limits.max_speed_xy, "m/s", nseg, cap)
    sup = _Tracker("max_speed_up", limits.max_speed_up, "m/s", nseg, cap)
    sdn = _Tracker("max_speed_down", limits.max_speed_down, "m/s", nseg, cap)
    acc = _Tracker("max_acceleration", limits.max_acceleration, "m/s^2", T, cap)
    alt = _Tracker("max_altitude", limits.max_altitude, "m", T, cap)
    # Below the home plane is underground: checked at the frames, which is exact for the
    # straight segments between them (z is linear, so its minimum is at an end).
    gnd = _Tracker("ground", GROUND_TOLERANCE, "m", T, cap)

    def vel64(k: np.ndarray) -> np.ndarray:  # segments k -> (len, N, 3) float64
        return (P[k + 1].astype(np.float64) - P[k].astype(np.float64)) * inv_dt[k, None, None]

    def acc64(k: np.ndarray) -> np.ndarray:  # frames k (1..T-2) -> (len, N)
        A = (vel64(k) - vel64(k - 1)) * inv_h[k, None, None]
        return np.sqrt(np.einsum("fni,fni->fn", A, A))

    def heights(Z: np.ndarray, k0: int) -> None:  # frames k0.. : altitude and depth
        alt.feed(
            Z, k0, times, 0, offset=-home_z, exact=lambda k: P[k, :, 2].astype(np.float64) - home_z
        )
        gnd.feed(
            np.negative(Z),
            k0,
            times,
            0,
            offset=home_z,
            exact=lambda k: home_z - P[k, :, 2].astype(np.float64),
        )

    ex = (lambda f: None) if not f32 else (lambda f: f)  # noqa: E731 - exact only for float32
    prev_v = None
    for f0 in range(0, max(nseg, 1), opt.chunk):
        f1 = min(nseg, f0 + opt.chunk)
        X = P[f0 : f1 + 1]  # frames f0..f1
        heights(X[: max(f1 - f0, 1), :, 2], f0)
        if nseg == 0:
            break
        V = np.diff(X, axis=0)
        V *= inv_dt[f0:f1, None, None].astype(work)  # segments f0..f1-1
        vmax = float(np.abs(V).max(initial=0.0))
        h2 = V[..., 0] * V[..., 0]
        h2 += V[..., 1] * V[..., 1]
        m_v = rel * limits.max_speed_xy + 1e-6 * f32
        sxy.feed(
            h2,
            f0,
            times,
            1,
            sqrt=True,
            margin=m_v,
            exact=ex(lambda k: np.hypot(*np.moveaxis(vel64(k)[..., :2], -1, 0))),
        )
        vz = np.ascontiguousarray(V[..., 2])
        sup.feed(
            vz,
            f0,
            times,
            1,
            margin=rel * limits.max_speed_up + 1e-6 * f32,
            exact=ex(lambda k: vel64(k)[..., 2]),
        )
        np.negative(vz, out=vz)
        sdn.feed(
            vz,
            f0,
            times,
            1,
            margin=rel * limits.max_speed_down + 1e-6 * f32,
            exact=ex(lambda k: -vel64(k)[..., 2]),
        )
        # accelerations at frames max(f0, 1)..f1-1
        Vx = V if prev_v is None else np.concatenate([prev_v[None], V])
        k0 = f0 if prev_v is None else f0 - 1  # segment index of Vx[0]
        if len(Vx) >= 2:
            kf = np.arange(k0 + 1, k0 + len(Vx))  # frames between consecutive segments
            A = np.diff(Vx, axis=0)
            A *= inv_h[kf, None, None].astype(work)
            a2 = np.einsum("fni,fni->fn", A, A)
            m_a = rel * limits.max_acceleration + 16 * 1.2e-7 * vmax * float(inv_h[kf].max()) * f32
            acc.feed(a2, int(kf[0]), times, 0, sqrt=True, margin=m_a, exact=ex(acc64))
        prev_v = V[-1]
    if nseg:
        heights(P[T - 1 : T, :, 2], T - 1)
    checks, findings = [], []
    for tr, what in (
        (sxy, "horizontal speed"),
        (sup, "climb speed"),
        (sdn, "descent speed"),
        (acc, "acceleration"),
        (alt, "altitude"),
        (gnd, "depth below the home plane"),
    ):
        c, fs = tr.result(times, what)
        if tr is acc and T < 3:
            c = Check(c.name, True, None, c.limit, c.unit, skipped=True)
        checks.append(c)
        findings += fs

    def frame_series(seg: np.ndarray) -> np.ndarray:
        out = np.zeros(T)
        if len(seg):
            s = np.where(np.isfinite(seg), seg, 0.0)
            out[:-1] = s
            out[1:] = np.maximum(out[1:], s)
        return out

    acc_s = np.where(np.isfinite(acc.peak), acc.peak, 0.0)
    series = {
        "speed_xy": frame_series(sxy.peak),
        "speed_up": np.maximum(frame_series(sup.peak), 0.0),
        "speed_down": np.maximum(frame_series(sdn.peak), 0.0),
        "acceleration": acc_s,
        "altitude": np.where(np.isfinite(alt.peak), alt.peak, 0.0),
    }
    return _Kin(checks, findings, series)


# ====================================================================== geofence
def _box_excess(X: np.ndarray, g: Geofence) -> np.ndarray:
    """Signed distance outside the box/floor/ceiling per point: X (..., 3) -> (...,) m.

    Positive outside (by how much, along the worst axis), negative inside (the clearance to
    the nearest face), -inf for an unbounded fence."""
    x, y, z = X[..., 0], X[..., 1], X[..., 2]
    return np.maximum.reduce(
        [g.xmin - x, x - g.xmax, g.ymin - y, y - g.ymax, g.floor - z, z - g.ceiling]
    )


def _geofence(
    times: np.ndarray, P: np.ndarray, g: Geofence, home_z: float, opt: VerifyOptions
) -> tuple[Check, list[Finding]]:
    """Box/floor/ceiling on frames, polygon on frames and exactly on segments.

    The box excess is a maximum of linear functions, convex along a straight segment, so
    its largest value on a segment is at a frame: frames are exact. Per block of frames
    each drone's bounding box gives its exact worst box excess at once; only drones that
    leave the box are evaluated frame by frame. For a polygon, drones whose bounding box is
    farther inside than its half diagonal are cleared; for the others every frame is
    checked, and every segment that comes within a hair of the boundary or has an end
    outside gets its exact largest excursion (``fence.segment_excess``). An excursion
    inside a segment (beyond both of its ends) counts at both of its frames, with the time
    where it is reached. ``opt.max_fence_work`` bounds that work; beyond it the
    remaining segments fail as not verified.
    """
    T, N = P.shape[:2]
    # A drone resting on a floor at z = 0 lands a few float32 ulps below it: tolerated.
    tr = _Tracker("geofence", GEOFENCE_TOLERANCE, "m", T, opt.max_findings)
    poly = g.polygon is not None
    if poly:
        pv = np.asarray(g.polygon, dtype=np.float64)
        ea, eb = pv, np.roll(pv, -1, axis=0)
    worst = (-np.inf, -1, -1)  # (excess, drone, frame): clearance when nothing is outside
    work_left = opt.max_fence_work
    unverified: list[Finding] = []
    for f0 in range(0, T, opt.chunk):
        f1 = min(T, f0 + opt.chunk)  # frames f0..f1-1
        X = P[f0:f1]
        lo3 = X.min(axis=0).astype(np.float64)
        hi3 = X.max(axis=0).astype(np.float64)
        e = np.maximum.reduce(
            [
                g.xmin - lo3[:, 0],
                hi3[:, 0] - g.xmax,
                g.ymin - lo3[:, 1],
                hi3[:, 1] - g.ymax,
                g.floor - lo3[:, 2],
                hi3[:, 2] - g.ceiling,
            ]
        )  # (N,) exact worst box excess of each drone over the block
        cand = e > 0
        sus = np.zeros(0, dtype=np.int64)
        s0 = max(f0 - 1, 0)  # the segments touching frames f0..f1-1: s0..s1-1
        s1 = min(f1, T - 1)
        if poly:
            Xs = P[s0 : s1 + 1, :, :2]
            lo, hi = Xs.min(axis=0).astype(np.float64), Xs.max(axis=0).astype(np.float64)
            c = 0.5 * (lo + hi)
            h = 0.5 * np.linalg.norm(hi - lo, axis=1)
            clear = fence.inside(c, ea, eb) & (fence.point_seg_dist(c, ea, eb).min(axis=1) > h)
            sus = np.flatnonzero(~clear)
            cand[sus] = True
        d = int(np.argmax(e))
        if e[d] > worst[0]:
            fr = int(np.argmax(_box_excess(X[:, d].astype(np.float64), g)))
            worst = (float(e[d]), d, f0 + fr)
        cols = np.flatnonzero(cand)
        if not cols.size:
            continue
        ex = _box_excess(X[:, cols].astype(np.float64), g)  # (F, m)
        when = np.repeat(times[f0:f1, None], cols.size, axis=1)
        if poly:
            np.maximum(ex, 0.0, out=ex)  # clearance to a polygon is not computed
            ws = np.searchsorted(cols, sus)
            Xp = P[s0 : s1 + 1][:, sus, :2].astype(np.float64)  # frames s0..s1
            pe = fence.excess(Xp.reshape(-1, 2), ea, eb).reshape(len(Xp), sus.size)
            ex[:, ws] = np.maximum(ex[:, ws], pe[f0 - s0 : f0 - s0 + (f1 - f0)])
            if len(Xp) > 1:
                p, q = Xp[:-1].reshape(-1, 2), Xp[1:].reshape(-1, 2)
                ends = np.maximum(pe[:-1], pe[1:]).reshape(-1)
                near = fence.seg_seg_dist(p, q, ea, eb).min(axis=1) <= 1e-6
                si = np.flatnonzero(near | (ends > 0))
                cost = fence.work(p[si], q[si], ea, eb) if si.size else 0
                if cost > work_left:
                    unverified.append(
                        Finding(
                            "geofence",
                            f"{si.size} segments near the polygon during "
                            f"{times[s0]:.2f}-{times[s1]:.2f} s need more exact work than "
                            f"allowed ({opt.max_fence_work}); not verified",
                            time=float(times[s0]),
                            end=float(times[s1]),
                            limit=GEOFENCE_TOLERANCE,
                        )
                    )
                    si = si[:0]
                work_left -= cost
                if si.size:
                    amt, sa = fence.segment_excess(p[si], q[si], ea, eb)
                    kseg, mi = np.divmod(si, sus.size)
                    inner = (sa > 0) & (sa < 1) & (amt > ends[si])
                    kseg, mi, amt, sa = kseg[inner], mi[inner], amt[inner], sa[inner]
                    k = kseg + s0  # segment index
                    tin = times[k] + sa * (times[k + 1] - times[k])
                    for fr in (k, k + 1):  # both frames of the segment, if in this block
                        ok = (fr >= f0) & (fr < f1)
                        r, cc, v, tv = fr[ok] - f0, ws[mi[ok]], amt[ok], tin[ok]
                        o = np.lexsort((-v, cc, r))  # one update per (frame, drone)
                        o = (
                            o[
                                np.concatenate(
                                    [[True], (r[o][1:] != r[o][:-1]) | (cc[o][1:] != cc[o][:-1])]
                                )
                            ]
                            if o.size
                            else o
                        )
                        r, cc, v, tv = r[o], cc[o], v[o], tv[o]
                        up = v > ex[r, cc]
                        ex[r[up], cc[up]] = v[up]
                        when[r[up], cc[up]] = tv[up]
        tr.feed(ex, f0, times, 0, cols=cols, when=when)
    c, fs = tr.result(times, "outside the geofence by")
    if unverified:
        c = Check(c.name, False, c.value, c.limit, c.unit, c.sense, c.drones, c.time,
                  c.count + len(unverified))  # fmt: skip
        fs += unverified
    elif not fs and worst[1] >= 0:
        v = worst[0] if not poly else max(worst[0], 0.0)
        v = v if math.isfinite(v) else None
        c = Check(
            "geofence", True, v, GEOFENCE_TOLERANCE, "m", "max", (worst[1],), float(times[worst[2]])
        )
    return c, fs


# ====================================================================== schedule
def _interp(times: np.ndarray, P: np.ndarray, t: float) -> np.ndarray:
    """Positions (N, 3) float64 at time t (linear between frames, clamped at the ends)."""
    k = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 1))
    if k >= len(times) - 1:
        return P[-1].astype(np.float64)
    w = (t - times[k]) / (times[k + 1] - times[k])
    return (1 - w) * P[k].astype(np.float64) + w * P[k + 1].astype(np.float64)


class _Capped:
    """Findings of one check: every violation counted, at most ``cap`` made (the first)."""

    def __init__(self, name: str, cap: int) -> None:
        self.name, self.cap, self.count = name, max(int(cap), 0), 0
        self.items: list[Finding] = []

    def add(self, idx: np.ndarray, make: Callable[[int], Finding]) -> None:
        """Count the violations ``idx`` (drone ids); make findings for those that fit."""
        room = max(self.cap - len(self.items), 0)
        self.items += [make(int(i)) for i in idx[:room]]
        self.count += int(idx.size)

    def findings(self, limit: float | None) -> list[Finding]:
        n = self.count - len(self.items)
        more = f"... and {n} more {self.name} violation{'s' if n != 1 else ''} (not listed)"
        return self.items + ([Finding(self.name, more, limit=limit)] if n > 0 else [])


def _schedule(
    times: np.ndarray, P: np.ndarray, plan: FlightPlan, tol: float, cap: int
) -> list[tuple[Check, list[Finding]]]:
    """Arrival at each formation keyframe, hold through each hold, home slot at landing.

    Exact for the straight segments between frames: positions at a keyframe time are
    interpolated, and the distance to a fixed target is convex along a segment, so during a
    hold it is largest at a frame or at an end of the hold. At most ``cap`` findings per
    check are made; every violation is counted.
    """
    kt = np.asarray(plan.times, dtype=np.float64)
    kp = np.asarray(plan.positions, dtype=np.float64)
    labels = list(plan.labels)
    K = len(kt)
    eps = 1e-9 * max(1.0, abs(times[-1]))
    t_lo, t_hi = times[0] - eps, times[-1] + eps

    def not_covered(name: str, t: float, label: str) -> Finding:
        return Finding(
            name,
            f"keyframe '{label}' at t={t:.2f} s is outside the recording "
            f"({times[0]:.2f}-{times[-1]:.2f} s)",
            time=float(t),
            where=label,
        )

    # ---- arrival
    arr_f = _Capped("arrival", cap)
    worst = (-np.inf, None, ())
    hold_seg = {k for k, _, _, h in plan.segments() if h}
    for k in range(1, K - 1):
        if (k - 1) in hold_seg:  # the end of a hold: covered by the hold check
            continue
        if kt[k] == kt[k - 1] and np.array_equal(kp[k], kp[k - 1]):  # repeated keyframe
            continue
        t = float(kt[k])
        if not t_lo <= t <= t_hi:
            arr_f.add(np.zeros(1), lambda _, t=t, k=k: not_covered("arrival", t, labels[k]))
            continue
        d = np.linalg.norm(_interp(times, P, t) - kp[k], axis=1)
        m = int(np.argmax(d))
        if d[m] > worst[0]:
            worst = (float(d[m]), t, (m,))
        arr_f.add(
            np.flatnonzero(d > tol),
            lambda i, d=d, t=t, k=k: Finding(
                "arrival",
                f"drone {i} is {d[i]:.3f} m from its '{labels[k]}' "
                f"target at t={t:.2f} s (tolerance {tol:g} m)",
                time=t,
                end=t,
                drones=(i,),
                value=float(d[i]),
                limit=tol,
                where=labels[k],
            ),
        )
    arrival = _sched_check("arrival", worst, tol, arr_f)

    # ---- hold
    hold_f = _Capped("hold", cap)
    hworst = (-np.inf, None, ())
    for k, t0, t1, is_hold in plan.segments():
        if not is_hold:
            continue
        if not (t_lo <= t0 and t1 <= t_hi):
            tn = t1 if t1 > t_hi else t0
            hold_f.add(np.zeros(1), lambda _, tn=tn, k=k: not_covered("hold", tn, labels[k]))
            continue
        inner = np.flatnonzero((times > t0) & (times < t1))
        tt = np.concatenate([[t0], times[inner], [t1]])
        N = P.shape[1]
        dmax = np.zeros(N)
        first = np.full(N, np.inf)
        last = np.full(N, -np.inf)
        tw = np.zeros(N)
        blocks = [(_interp(times, P, t0)[None], tt[:1])]
        for b0 in range(0, inner.size, 128):
            idx = inner[b0 : b0 + 128]
            blocks.append((P[idx].astype(np.float64), times[idx]))
        blocks.append((_interp(times, P, t1)[None], tt[-1:]))
        for X, tb in blocks:
            d = np.linalg.norm(X - kp[k][None], axis=2)  # (F, N)
            arg = np.argmax(d, axis=0)
            dm = d[arg, np.arange(N)]
            upd = dm > dmax
            dmax = np.where(upd, dm, dmax)
            tw = np.where(upd, tb[arg], tw)
            out = d > tol
            anyo = out.any(axis=0)
            if anyo.any():
                fo = tb[np.argmax(out, axis=0)]
                lo = tb[len(tb) - 1 - np.argmax(out[::-1], axis=0)]
                first = np.where(anyo, np.minimum(first, fo), first)
                last = np.where(anyo, np.maximum(last, lo), last)
        m = int(np.argmax(dmax))
        if dmax[m] > hworst[0]:
            hworst = (float(dmax[m]), float(tw[m]), (m,))
        hold_f.add(
            np.flatnonzero(dmax > tol),
            lambda i, dmax=dmax, first=first, last=last, k=k: Finding(
                "hold",
                f"drone {i} drifts {dmax[i]:.3f} m from its "
                f"'{labels[k]}' target during the hold {first[i]:.2f}-"
                f"{last[i]:.2f} s (tolerance {tol:g} m)",
                time=float(first[i]),
                end=float(last[i]),
                drones=(i,),
                value=float(dmax[i]),
                limit=tol,
                where=labels[k],
            ),
        )
    hold = _sched_check("hold", hworst, tol, hold_f, skipped=not hold_seg)

    # ---- land
    land_f = _Capped("land", cap)
    t = float(kt[-1])
    lworst = (-np.inf, None, ())
    if not t_lo <= t <= t_hi:
        land_f.add(np.zeros(1), lambda _: not_covered("land", t, labels[-1]))
    else:
        X = _interp(times, P, t)
        d, slot = cKDTree(kp[0]).query(X)  # the home grid (keyframe 0), whatever kp[-1] says
        m = int(np.argmax(d))
        lworst = (float(d[m]), t, (m,))
        land_f.add(
            np.flatnonzero(d > tol),
            lambda i: Finding(
                "land",
                f"drone {i} is {d[i]:.3f} m from the nearest home "
                f"slot at landing t={t:.2f} s (tolerance {tol:g} m)",
                time=t,
                end=t,
                drones=(i,),
                value=float(d[i]),
                limit=tol,
                where=labels[-1],
            ),
        )
    land = _sched_check("land", lworst, tol, land_f)
    return [arrival, hold, land]


def _sched_check(
    name: str, worst: tuple, tol: float, fs: _Capped, skipped: bool = False
) -> tuple[Check, list[Finding]]:
    v, t, drones = worst
    value = None if not np.isfinite(v) else v
    n = fs.count
    return Check(
        name, n == 0, value, tol, "m", "max", tuple(drones), t, n, skipped=skipped and not n
    ), fs.findings(tol)


def _flight_time(
    times: np.ndarray, P: np.ndarray, limit: float, home_z: float, tol: float, cap: int
) -> tuple[Check, list[Finding]]:
    """Per drone: from the frame before it first rises above ``home_z + tol`` to the frame
    after it last is above it (a bound at most two frames longer than the true time)."""
    T, N = P.shape[:2]
    first = np.full(N, T, dtype=np.int64)
    last = np.full(N, -1, dtype=np.int64)
    for f0 in range(0, T, 256):
        air = P[f0 : f0 + 256, :, 2].astype(np.float64) - home_z > tol
        anya = air.any(axis=0)
        fa = f0 + np.argmax(air, axis=0)
        la = f0 + len(air) - 1 - np.argmax(air[::-1], axis=0)
        first = np.where(anya, np.minimum(first, fa), first)
        last = np.where(anya, np.maximum(last, la), last)
    flew = last >= 0
    t_off = times[np.clip(first - 1, 0, T - 1)]
    t_down = times[np.clip(last + 1, 0, T - 1)]
    ft = np.where(flew, t_down - t_off, 0.0)
    m = int(np.argmax(ft))
    fs = _Capped("max_flight_time", cap)
    fs.add(
        np.flatnonzero(ft > limit),
        lambda i: Finding(
            "max_flight_time",
            f"drone {i} flies {ft[i]:.1f} s ({t_off[i]:.1f}-{t_down[i]:.1f} s), limit {limit:g} s",
            time=float(t_off[i]),
            end=float(t_down[i]),
            drones=(i,),
            value=float(ft[i]),
            limit=limit,
        ),
    )
    n = fs.count
    return Check(
        "max_flight_time", n == 0, float(ft[m]), limit, "s", "max", (m,), float(t_off[m]), n
    ), fs.findings(limit)


# ====================================================================== windows & text
def _windows(plan: FlightPlan | None, times: np.ndarray) -> tuple[Window, ...]:
    """Formation windows (label, at..at+hold) and transitions ("a -> b") of the plan."""
    if plan is None:
        return (Window("show", "show", float(times[0]), float(times[-1])),)
    kt = [float(t) for t in plan.times]
    labels = list(plan.labels)
    groups: list[list] = []  # [label, t_first, t_last]
    for lab, t in zip(labels, kt, strict=True):
        if groups and groups[-1][0] == lab:
            groups[-1][2] = t
        else:
            groups.append([lab, t, t])
    out: list[Window] = []
    for gi, (lab, t0, t1) in enumerate(groups):
        edge = gi == 0 or gi == len(groups) - 1
        if not edge or t1 > t0:
            out.append(Window(lab, "formation", t0, t1))
        if gi + 1 < len(groups):
            nxt = groups[gi + 1]
            out.append(Window(f"{lab} -> {nxt[0]}", "transition", t1, nxt[1]))
    return tuple(out)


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


def _status(c: Check) -> str:
    return "SKIP" if c.skipped else ("PASS" if c.passed else "FAIL")


def _fmt(v: float | None) -> str:
    return "-" if v is None else f"{v:.3f}"


def _worst_text(c: Check) -> str:
    if c.skipped:
        return "not configured"
    if c.name == "finite":
        n = int(c.value or 0)
        return f"{n} drone(s) with NaN/inf positions" + (
            " (" + ",".join(str(d) for d in c.drones[:6]) + ")" if n else ""
        )
    if c.name == "geofence" and c.passed and c.value is not None and c.value <= 0:
        if c.value < 0:
            return f"all inside; closest {-c.value:.3f} m from the fence (drone {c.drones[0]} at t={c.time:.2f} s)"
        return "all inside"
    if c.value is None:
        return "no data" + (f"; {c.count} violation(s)" if c.count else "")
    op = ">=" if c.sense == "min" else "<="
    lim = f"{c.limit:g}" if c.limit is not None else "-"
    worst = "worst" if c.exact else "all above"
    txt = f"{worst} {_fmt(c.value)} {c.unit} (limit {op} {lim} {c.unit})"
    if c.drones:
        who = "drones " + ",".join(str(d) for d in c.drones[:6])  # test_cli matches this
        txt += f" {who}"
    if c.time is not None:
        txt += f" at t={c.time:.2f} s"
    if c.count:
        txt += f"; {c.count} violation{'s' if c.count != 1 else ''}"
    return txt


def _finding_text(f: Finding) -> str:
    where = f" [{f.where}]" if f.where else ""
    return f"{f.check}{where}: {f.message}"


def _finding_key(f: Finding) -> tuple:
    order = list(_CHECKS)
    return (
        order.index(f.check) if f.check in order else len(order),
        f.time if f.time is not None else -math.inf,
        f.drones,
    )


def _worst_finding(fs: list[Finding], sense: str) -> Finding:
    vals = [f for f in fs if f.value is not None]
    if not vals:
        return fs[0]
    return min(vals, key=lambda f: f.value) if sense == "min" else max(vals, key=lambda f: f.value)


def _num(v: Any) -> Any:
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _finding_dict(f: Finding, cause: int | None = None) -> dict[str, Any]:
    return {
        "check": f.check,
        "message": f.message,
        "drones": [int(d) for d in f.drones],
        "start": _num(f.time),
        "end": _num(f.end if f.end is not None else f.time),
        "value": _num(f.value),
        "limit": _num(f.limit),
        "where": f.where,
        "severity": f.severity,
        "planning": bool(f.planning),
        "cause": cause,
    }


# Unit and sense of checks that earlier stages report (for "worst" in grouped lines).
_STAGE_CHECKS: dict[str, tuple[str, str]] = {"barrier": ("m", "min")}


def _unit_sense(check: str) -> tuple[str, str]:
    return _CHECKS.get(check) or _STAGE_CHECKS.get(check) or ("", "max")


def _sense(check: str) -> str:
    return _unit_sense(check)[1]


def _unique(fs: list[Finding]) -> list[Finding]:
    """``fs`` without repeats of the same object (equal findings stay: each is one event)."""
    seen: set[int] = set()
    out = []
    for f in fs:
        if id(f) not in seen:
            seen.add(id(f))
            out.append(f)
    return out


def cause_groups(fs: Sequence[Finding]) -> list[tuple[str, Finding]]:
    """What a cause explains, one (text, worst finding) per check in order of appearance:
    a single finding in full, several as 'caused: 37 min_separation violations during
    ring -> star; worst 0.620 m drones 3,9 at t=41.20 s'."""
    out = []
    for check, group in by_check(fs):
        unit, sense = _unit_sense(check)
        w = _worst_finding(group, sense)
        if len(group) == 1:
            out.append((f"caused: {_finding_text(w)}", w))
            continue
        txt = f"caused: {len(group)} {check} violations"
        during = windows_of(group)
        if during:
            txt += f" during {during}"
        if w.value is not None:
            txt += f"; worst {_fmt(w.value)} {unit}".rstrip()
        if w.drones:
            txt += " drones " + ",".join(str(d) for d in w.drones[:6])
        if w.time is not None:
            txt += f" at t={w.time:.2f} s"
        out.append((txt, w))
    return out


def _caused_lines(fs: Sequence[Finding]) -> list[str]:
    return [text for text, _ in cause_groups(fs)]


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


def _limits_dict(lim: Limits) -> dict[str, Any]:
    g = lim.geofence
    gd = None
    if g is not None:
        gd = {
            "floor": _num(g.floor),
            "ceiling": _num(g.ceiling),
            "xmin": _num(g.xmin),
            "xmax": _num(g.xmax),
            "ymin": _num(g.ymin),
            "ymax": _num(g.ymax),
            "polygon": [list(map(float, p)) for p in g.polygon] if g.polygon else None,
        }
    return {
        "min_separation": _num(lim.min_separation),
        "max_speed_xy": _num(lim.max_speed_xy),
        "max_speed_up": _num(lim.max_speed_up),
        "max_speed_down": _num(lim.max_speed_down),
        "max_acceleration": _num(lim.max_acceleration),
        "max_altitude": _num(lim.max_altitude),
        "arrival_tolerance": _num(lim.arrival_tolerance),
        "max_flight_time": _num(lim.max_flight_time),
        "geofence": gd,
    }


_CONTROL = re.compile("[\x00-\x09\x0b-\x1f\x7f]")
_XML_INVALID = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _xml_name(s: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "_-" else "_" for ch in s) or "show"
