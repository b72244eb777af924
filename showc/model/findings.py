"""A problem any stage found (``Finding``) and its one serialisation.

:func:`finding_to_dict` / :func:`finding_from_dict` are the record the MCAP metadata
stores (``planning_findings``: one object per finding). The JSON report (schema
``showc.verify.report`` v1) keeps its own keys for the same fields (``start``/``end``,
``cause``); its renderer maps them from this record.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from showc.model.errors import InputError, Location


@dataclass(frozen=True)
class Finding:
    """A problem found by any stage (simulation, verification...).

    ``check`` names the limit or rule (``min_separation``, ``max_speed_xy``, ``arrival``...),
    ``drones`` the drone ids involved, ``time`` the show time in s (start of the
    violating interval), ``value``/``limit`` the measured worst value and the limit.
    ``severity`` is ``"error"`` (the show fails, exit 1) or ``"warning"`` (reported, exit 0:
    a margin within 1 % of a limit, an SVG element that is not drawn...). ``planning`` is
    True for what the compiler found before flying anything (a crowded shape, a transition
    too short, targets underground, controller settings): the likely cause of violations in
    its window, so reports list it first and group those violations under it.
    """

    check: str
    message: str
    time: float | None = None
    drones: tuple[int, ...] = ()
    value: float | None = None
    limit: float | None = None
    end: float | None = None  # s, end of the violating interval if known
    where: str = ""  # formation or transition label, e.g. "ring" or "ring -> star"
    severity: str = "error"  # "error" | "warning"
    planning: bool = False  # found while planning, before simulation


SEVERITIES = ("error", "warning")
_NUMBERS = ("time", "value", "limit", "end")  # float or None: s, the check's unit, s


def _float(v: Any) -> float | None:
    return None if v is None else float(v)


def finding_to_dict(f: Finding) -> dict[str, Any]:
    """``{check, message, time, drones, value, limit, end, where}`` (+ ``severity`` when not
    "error", ``planning: true`` when set: files without such findings keep their bytes).

    Numbers are floats or None (``time``/``end`` in s, ``value``/``limit`` in the check's
    unit, possibly infinite: the caller's JSON encoder decides how to spell that); drones
    are ints.
    """
    rec: dict[str, Any] = {
        "check": str(f.check),
        "message": str(f.message),
        "time": _float(f.time),
        "drones": [int(i) for i in f.drones],
        "value": _float(f.value),
        "limit": _float(f.limit),
        "end": _float(f.end),
        "where": str(f.where),
    }
    if f.severity != "error":
        rec["severity"] = str(f.severity)
    if f.planning:
        rec["planning"] = True
    return rec


def finding_from_dict(d: Mapping[str, Any], where: Location | str | None = None) -> Finding:
    """The ``Finding`` that ``d`` (what :func:`finding_to_dict` wrote, JSON-decoded) states.

    ``check`` must be a string; numbers may be JSON numbers, numeric strings or ``"inf"``;
    ``severity`` "error" (default) or "warning"; missing optional keys take their defaults.
    Raises ``InputError(where, ...)`` with what is wrong.
    """
    if not isinstance(d, Mapping) or not isinstance(d.get("check"), str):
        raise InputError(where, f"bad finding {d!r}")
    try:
        num = {k: _float(d.get(k)) for k in _NUMBERS}
        drones = tuple(int(i) for i in d.get("drones") or ())
    except (TypeError, ValueError) as exc:
        raise InputError(where, f"bad finding {d['check']!r}: {exc}") from None
    severity = d.get("severity", "error")
    if severity not in SEVERITIES:
        raise InputError(where, f"bad finding severity {severity!r}")
    return Finding(
        check=d["check"],
        message=str(d.get("message", "")),
        drones=drones,
        where=str(d.get("where", "")),
        severity=severity,
        planning=d.get("planning") is True,
        **num,
    )


__all__ = ["SEVERITIES", "Finding", "finding_from_dict", "finding_to_dict"]
