"""The JSON rendering of a verification ``Report``: schema ``showc.verify.report`` v1."""

from __future__ import annotations

import json
import math
from typing import Any

from showc.model import Finding, Limits
from showc.model.causes import by_check, group_by_cause
from showc.model.limits import limits_to_dict
from showc.verify.explain import _sense, _unique, _worst_finding
from showc.verify.records import SCHEMA, SCHEMA_VERSION, Report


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


def _limits_dict(lim: Limits) -> dict[str, Any]:
    return limits_to_dict(lim)  # the one limits codec; infinite or NaN values as null


def to_dict(report: Report) -> dict[str, Any]:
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
    t = report.series.times
    causes = group_by_cause(report.findings)[0]
    cause_of: dict[int, int] = {}
    for i, c in enumerate(causes):
        cause_of.update((id(f), i) for f in c.caused)
    errors = [f for f in report.findings if f.severity == "error"]
    # Causes first, then what else was found while planning, then the rest in order.
    ordered = _unique([c.finding for c in causes] + [f for f in errors if f.planning] + errors)
    return {
        "schema": SCHEMA,
        "version": SCHEMA_VERSION,
        "ok": report.ok,
        "name": report.name,
        "drones": report.n_drones,
        "frames": int(len(t)),
        "start": _num(t[0]) if len(t) else None,
        "end": _num(t[-1]) if len(t) else None,
        "limits": _limits_dict(report.limits),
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
            for c in report.checks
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
        "warnings": [_finding_dict(f) for f in report.warnings],
        "windows": [
            {"label": w.label, "kind": w.kind, "start": _num(w.start), "end": _num(w.end)}
            for w in report.windows
        ],
        "closest_approach": {
            k: (_num(v) if isinstance(v, float) else v) for k, v in report.closest_approach.items()
        },
        "peaks": {
            k: {kk: _num(vv) if isinstance(vv, float) else vv for kk, vv in v.items()}
            for k, v in report.peaks.items()
        },
    }


def to_json(report: Report, *, indent: int | None = 2) -> str:
    """``to_dict`` as JSON text (non-finite numbers become null)."""
    return json.dumps(report.to_dict(), indent=indent, allow_nan=False)
