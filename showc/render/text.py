"""The human summary of a verification ``Report`` (``showc check`` output)."""

from __future__ import annotations

from showc.model.causes import group_by_cause, printable
from showc.verify.explain import _caused_lines, _finding_text, _status, check_text
from showc.verify.records import Report


def summary(report: Report, *, max_violations: int = 5) -> str:
    """Human summary: the causes found while planning with the violations they explain,
    one line per check, the first few other violations, the warnings and the verdict."""
    causes, others = group_by_cause(report.findings)
    lines = []
    title = f"showc check{': ' + report.name if report.name else ''}"
    t = report.series.times
    span = f"{t[0]:.1f}-{t[-1]:.1f} s" if len(t) else "no frames"
    lines.append(f"{title} ({report.n_drones} drones, {len(t)} frames, {span})")
    if causes:
        n = len(causes)
        lines.append(f"{n} problem{'s' if n != 1 else ''} found while planning (fix first):")
        for c in causes:
            lines.append(f"  - {_finding_text(c.finding)}")
            lines += [f"      {line}" for line in _caused_lines(c.caused)]
    width = max((len(c.name) for c in report.checks), default=10)
    for c in report.checks:
        lines.append(f"  {_status(c):4} {c.name:<{width}}  {check_text(report, c)}")
    n = len(others)
    if n:
        head = "other violation" if causes else "violation"
        lines.append(f"{n} {head}{'s' if n != 1 else ''}:")
        for f in others[:max_violations]:
            lines.append(f"  - {_finding_text(f)}")
        if n > max_violations:
            lines.append(f"  ... and {n - max_violations} more")
    warn = report.warnings
    if warn:
        lines.append(f"{len(warn)} warning{'s' if len(warn) != 1 else ''} (not failures):")
        lines += [f"  - {_finding_text(f)}" for f in warn[:max_violations]]
        if len(warn) > max_violations:
            lines.append(f"  ... and {len(warn) - max_violations} more")
    lines.append("PASS" if report.ok else "FAIL")
    # Names come from the show file: no control characters (terminal escapes, line
    # breaks that fake a verdict) inside a line.
    return "\n".join(printable(line) for line in lines)
