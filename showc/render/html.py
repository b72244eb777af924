"""The self-contained HTML page of a verification ``Report`` around its SVG plot."""

from __future__ import annotations

import base64
import html as _html_mod

from showc.model.causes import group_by_cause, printable
from showc.render.json import to_json
from showc.verify.explain import _caused_lines, _finding_text, _status, check_text
from showc.verify.records import Report


def html(report: Report, svg: str) -> str:
    def esc(text: str) -> str:
        return _html_mod.escape(printable(text))

    causes, others = group_by_cause(report.findings)
    rows = "".join(
        f"<tr class='{'pass' if c.passed else 'fail'}'><td>{_status(c)}</td>"
        f"<td>{esc(c.name)}</td><td>{esc(check_text(report, c))}</td></tr>"
        for c in report.checks
    )
    plan = ""
    if causes:
        items = "".join(
            f"<li><b>{esc(_finding_text(c.finding))}</b>"
            + (
                "<ul>" + "".join(f"<li>{esc(x)}</li>" for x in _caused_lines(c.caused)) + "</ul>"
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
    warn = report.warnings
    warns = (
        f"<h2 id='warnings'>{len(warn)} warnings (not failures)</h2><ul>"
        + "".join(f"<li>{esc(_finding_text(f))}</li>" for f in warn)
        + "</ul>"
        if warn
        else ""
    )
    title = f"showc check {report.name}".rstrip()
    data = base64.b64encode(to_json(report, indent=None).encode()).decode()
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'>"
        f"<title>{esc(title)}</title><style>"
        "body{font-family:sans-serif;margin:1em}td{padding:2px 8px}"
        ".pass td:first-child{color:green}.fail td:first-child{color:#c00;font-weight:bold}"
        ".planning>li{margin-bottom:.5em}"
        "</style></head><body>"
        f"<h1>{esc(title)}: {'PASS' if report.ok else 'FAIL'}</h1>{plan}"
        f"{svg[svg.find('<svg') :]}<table>{rows}</table>"
        f"<h2 id='violations'>{len(others)} {head}</h2><ul>{viol}</ul>{more}{warns}"
        f"<script type='application/json' id='report' data-encoding='base64'>{data}</script>"
        "</body></html>"
    )
