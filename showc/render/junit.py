"""The JUnit XML rendering of a verification ``Report``."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

from showc.model import Finding
from showc.model.causes import group_by_cause
from showc.verify.explain import _caused_lines, _finding_text, _unique, _worst_finding
from showc.verify.records import _WINDOWED, Report, Window, _in_window, _span

_CONTROL = re.compile("[\x00-\x09\x0b-\x1f\x7f]")
_XML_INVALID = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _xml_name(s: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "_-" else "_" for ch in s) or "show"


def to_junit(report: Report) -> str:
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
    name = report.name or "show"
    suite = ET.Element("testsuite", name=f"showc check {name}")
    cases = 0
    failures = 0
    windows = report.windows or (Window("show", "show", *_span(report.series.times)),)
    causes, _ = group_by_cause(report.findings)
    cause_of: dict[int, Finding] = {}
    for c in causes:
        cause_of.update((id(f), c.finding) for f in c.caused)
        cause_of[id(c.finding)] = c.finding
    warn = report.warnings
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
    for f in report.findings:
        if f.severity == "error":
            by_check.setdefault(f.check, []).append(f)
    for c in report.checks:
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
            case = ET.SubElement(suite, "testcase", classname=classname, name=f"{c.name} [{label}]")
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


def merge_junit(parts: list[tuple[str, str]]) -> str:
    """Combine each report's JUnit XML into one <testsuites> document."""
    root = ET.Element("testsuites", name="showc check")
    for file, xml in parts:
        doc = ET.fromstring(xml)
        suites = [doc] if doc.tag == "testsuite" else list(doc.iter("testsuite"))
        for s in suites:
            s.set("file", file)
            root.append(s)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"
