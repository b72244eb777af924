"""Words for checks and findings, shared by the report's renderings (text, JUnit, HTML)
and the preview: check status and worst-value text, finding text, cause groups.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from showc.model import Finding
from showc.model.causes import by_check, windows_of
from showc.verify.records import _CHECKS, _STAGE_CHECKS, Check, Report, _fmt


def _status(c: Check) -> str:
    return "SKIP" if c.skipped else ("PASS" if c.passed else "FAIL")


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


def check_text(report: Report, c: Check) -> str:
    """The check line's text: its worst value with the sense that is checked, or for a
    check of an earlier stage (controller, barrier...) its first problem in words."""
    mine = [f for f in report.findings if f.check == c.name and f.severity == "error"]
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
