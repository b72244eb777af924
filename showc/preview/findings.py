"""The verifier's findings as the preview lists them (no viser): order, texts, filters.

What was found while planning comes first, each cause followed by what it explains, then
the other errors by time, then the warnings. Texts come from files (formation names), so
they are made printable, and escaped for the panel's markdown.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

from showc.model import Finding
from showc.model.causes import group_by_cause, printable
from showc.preview.frames import ReportLike
from showc.verify import cause_groups

__all__ = [
    "MAX_FINDINGS_LISTED",
    "check_filters",
    "finding_entries",
    "finding_text",
    "md",
    "ordered_findings",
    "overview",
    "safety_text",
]

MAX_FINDINGS_LISTED = 200


def ordered_findings(report: ReportLike | None) -> tuple[Finding, ...]:
    """The report's findings in the order the list shows them, causes first.

    What was found while planning (a crowded shape, a transition too short, a formation
    underground), each followed by the violations it explains, then the other errors by
    time, then ``report.warnings`` (findings that pass and checks within 1 % of a limit).
    """
    if report is None:
        return ()
    items = tuple(report.findings or ())
    causes, others = group_by_cause(items)

    def by_time(fs: Iterable[Finding]) -> list[Finding]:
        return sorted(fs, key=lambda f: (f.time is None, f.time or 0.0))

    out: list[Finding] = []
    for c in causes:
        out.append(c.finding)
        out += by_time(c.caused)
    return (*out, *by_time(others), *report.warnings)


def overview(findings: tuple[Finding, ...]) -> list[tuple[int, str]]:
    """The 'all' list: (index in ``findings`` to jump to, text) per entry. A cause found
    while planning in full, then one entry per check of what it caused (jumping to the
    worst of them) instead of each one; the other findings one by one."""
    causes, _ = group_by_cause(findings)
    index = {id(f): i for i, f in enumerate(findings)}
    grouped: set[int] = set()
    out: list[tuple[int, str]] = []
    for c in causes:
        out.append((index[id(c.finding)], finding_text(c.finding)))
        for text, worst in cause_groups(c.caused):
            out.append((index[id(worst)], f"\u21b3 {text}"))
        grouped.update(id(f) for f in (c.finding, *c.caused))
    out += [(i, finding_text(f)) for i, f in enumerate(findings) if id(f) not in grouped]
    return out


def finding_entries(findings: tuple[Finding, ...], check: str | None) -> list[tuple[int, str]]:
    """At most ``MAX_FINDINGS_LISTED`` (index, text) entries: ``check`` None the overview,
    a check name its errors by time."""
    if check is None:
        return overview(findings)[:MAX_FINDINGS_LISTED]
    return [
        (i, finding_text(f))
        for i, f in enumerate(findings)
        if f.check == check and f.severity == "error"
    ][:MAX_FINDINGS_LISTED]


def check_filters(findings: tuple[Finding, ...]) -> dict[str, str | None]:
    """The 'Show' choices: ``"all (n)"`` -> None, then ``"check (n)"`` -> check per kind of
    error, separation first, then by count (warnings are in the overview only)."""
    counts: dict[str, int] = {}
    for f in findings:
        if f.severity == "error":
            counts[f.check] = counts.get(f.check, 0) + 1
    kinds = sorted(counts, key=lambda c: (c != "min_separation", -counts[c], c))
    filters: dict[str, str | None] = {f"all ({len(findings)})": None}
    filters.update({f"{c} ({counts[c]})": c for c in kinds})
    return filters


def finding_text(f: Finding) -> str:
    """One list entry: time, check, drones and message (names made printable). A finding
    from planning keeps its whole message: its end says what to change (the size a
    crowded shape fits at, the time a transition needs); others are cut at 120 chars."""
    when = f"{f.time:.2f} s" if f.time is not None else "-"
    drones = ",".join(str(d) for d in f.drones[:4]) + ("..." if len(f.drones) > 4 else "")
    kind = "warning " if f.severity == "warning" else ("planning " if f.planning else "")
    head = f"{when} {kind}{f.check}" + (f" [{drones}]" if drones else "")
    text = printable(f"{head}: {f.message}")
    return text if f.planning else text[:120]


def safety_text(report: ReportLike | None, findings: tuple[Finding, ...]) -> str:
    """The Safety folder's markdown: the verdict, how many findings, the causes first."""
    if report is None:
        return "No verification report."
    ok = bool(report.ok)
    n = len(findings)
    if ok and n == 0:
        return "Verified: **all checks pass**."
    head = "Verified: **all checks pass**" if ok else "Verification **FAILED**"
    more = f" (first {MAX_FINDINGS_LISTED} of a kind listed)" if n > MAX_FINDINGS_LISTED else ""
    text = f"{head}: {n} finding(s){more}."
    causes, _ = group_by_cause(findings)
    if causes:  # the cause in full, first: its end says what to change
        text += "\n\n**Found while planning (fix first):**\n\n" + "\n".join(
            f"- {md(finding_text(c.finding))}" for c in causes[:5]
        )
    return text


def md(text: str) -> str:
    """``text`` shown literally in the GUI's markdown (names come from files)."""
    return re.sub(r"([\\`*_{}\[\]()#+\-.!|<>~$])", r"\\\1", text)
