"""Bound what an SVG file costs before svgelements reads it.

The file is size-capped, checked to be text, and parsed first with ``defusedxml`` (no
entity declarations, no external references, so no XML bomb or XXE). Then, in the raw
XML and before any geometry is built, ``<use>`` expansion is bounded (cycles, nesting,
elements) and a drawing's cost is counted in its path data (``<use>`` copies included):
a small file whose paths svgelements would take minutes to parse is refused in a
fraction of a second. NaN and infinite coordinates are refused here too (svgelements
would drop them silently).

``read_svg(path, where)`` runs every check and returns the file's bytes.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

import numpy as np

from showc.model import InputError

MAX_BYTES = 16 * 1024 * 1024
MAX_ELEMENTS = 200_000  # after <use> expansion
MAX_SEGMENTS = 100_000  # path segments in the whole drawing (parse time ~0.2 ms each)

XLINK = "{http://www.w3.org/1999/xlink}href"


def read_svg(path: Path, where: Any = None) -> bytes:
    """The SVG file's bytes after the size, binary and XML-safety checks (InputError)."""
    path = Path(path)
    name = path.name
    size = path.stat().st_size
    if size > MAX_BYTES:
        raise InputError(
            where,
            f"{name}: SVG file is {size / 2**20:.0f} MiB, over the {MAX_BYTES // 2**20} MiB limit",
        )
    with path.open("rb") as fh:
        data = fh.read(MAX_BYTES + 1)
    if data[:2] == b"\x1f\x8b":
        raise InputError(
            where, f"{name}: compressed SVG (.svgz) is not supported; save it uncompressed"
        )
    if b"\x00" in data[:65536] and not data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise InputError(where, f"{name}: not an SVG file (binary data)")
    import defusedxml
    import defusedxml.ElementTree as SafeET

    try:
        root = SafeET.fromstring(data, forbid_dtd=False, forbid_entities=True, forbid_external=True)
    except defusedxml.ExternalReferenceForbidden:
        raise InputError(
            where, f"{name}: SVG refers to an external entity; refused for safety"
        ) from None
    except defusedxml.EntitiesForbidden as exc:
        if getattr(exc, "sysid", None) or getattr(exc, "pubid", None):
            raise InputError(
                where, f"{name}: SVG declares an external entity (XXE); refused for safety"
            ) from None
        raise InputError(
            where, f"{name}: SVG declares XML entities (possible XML bomb); refused for safety"
        ) from None
    except defusedxml.DefusedXmlException as exc:
        raise InputError(where, f"{name}: unsafe XML refused: {exc}") from None
    except (ElementTree.ParseError, ValueError, UnicodeError) as exc:
        raise InputError(where, f"{name}: not a valid SVG file (XML error: {exc})") from None
    if local_name(root.tag) != "svg":
        raise InputError(
            where, f"{name}: not an SVG file (root element is <{local_name(root.tag)}>)"
        )
    _check_expansion(root, where, name)
    _check_numbers(root, where, name)
    return data


_GEOMETRY_ATTRS = (
    "d",
    "points",
    "x",
    "y",
    "x1",
    "y1",
    "x2",
    "y2",
    "cx",
    "cy",
    "r",
    "rx",
    "ry",
    "width",
    "height",
    "transform",
    "viewBox",
)
_NAN = re.compile(r"(?i)\b(nan|inf|infinity)\b")


def _check_numbers(root: ElementTree.Element, where: Any, name: str) -> None:
    """Refuse NaN/inf written into geometry attributes (svgelements would drop them silently)."""
    for el in root.iter():
        for attr in _GEOMETRY_ATTRS:
            value = el.get(attr)
            if value and _NAN.search(value):
                ident = el.get("id")
                label = f"<{local_name(el.tag)} id={ident}>" if ident else f"<{local_name(el.tag)}>"
                raise InputError(where, f"{name}: NaN or infinite coordinates in {label} {attr}")


_COMMAND = re.compile(r"[MmZzLlHhVvCcSsQqTtAa][^MmZzLlHhVvCcSsQqTtAa]*")
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
# numbers per segment of each path command (Z closes with one segment)
_ARITY = {
    c: n
    for cs, n in (("MLT", 2), ("HV", 1), ("SQ", 4), ("C", 6), ("A", 7), ("Z", 1))
    for c in cs + cs.lower()
}
# What a drawing costs to read and sample, in units of a straight segment (~35 us): curves
# are probed and flattened one by one, arcs through svgelements' slow ellipse code, and each
# subpath or shape is resampled on its own (measured: 3,000 subpaths 3 s, 3,000 rects 5 s, 1,000 circles 4 s).
COST_CURVE, COST_ARC, COST_PIECE = 5, 20, 60
MAX_COST = 300_000  # ~10 s to read and sample
_COST = {c: COST_ARC if c in "Aa" else COST_CURVE if c in "CcSsQqTt" else 1 for c in _ARITY}
_SHAPE_COST = {  # <rect> (rounded: 4 arcs more), <circle>, <ellipse>, <line>
    "rect": 4 + COST_PIECE,
    "circle": 4 * COST_ARC + COST_PIECE,
    "ellipse": 4 * COST_ARC + COST_PIECE,
    "line": 1 + COST_PIECE,
}


def path_cost(d: str, stop: int = MAX_COST) -> tuple[int, int]:
    """(segments, cost) of SVG path data ``d``, implicit repeats included (``L1,1 2,2`` is
    two segments); counting stops once the cost is over ``stop``, so a 16 MiB path that
    svgelements would take a minute to parse is refused in a fraction of a second."""
    segments = cost = 0
    for m in _COMMAND.finditer(d):
        chunk = m.group()
        c = chunk[0]
        k = max(1, len(_NUMBER.findall(chunk, 1)) // _ARITY[c])
        segments += k
        cost += k * _COST[c] + (COST_PIECE if c in "Mm" else 0)
        if cost > stop:
            break
    return segments, cost


def _own_cost(el: ElementTree.Element) -> tuple[int, int]:
    """(segments, cost) of one element, without its children or <use> target."""
    tag = local_name(el.tag)
    if tag == "path":
        return path_cost(el.get("d") or "")
    if tag in ("polyline", "polygon"):
        k = len(_NUMBER.findall(el.get("points") or "")) // 2 + 1
        return k, k + COST_PIECE
    if tag in _SHAPE_COST:
        rounded = tag == "rect" and (el.get("rx") or el.get("ry"))
        return 8 if rounded else 4, _SHAPE_COST[tag] + (4 * COST_ARC if rounded else 0)
    return 0, 0


def local_name(tag: Any) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def _check_expansion(root: ElementTree.Element, where: Any, name: str) -> None:
    """Refuse files whose ``<use>`` references loop, or expand beyond MAX_ELEMENTS elements,
    MAX_SEGMENTS path segments or a cost of MAX_COST, counted in the raw XML before any
    parsing (``<use>`` copies included)."""
    ids = {el.get("id"): el for el in root.iter() if el.get("id")}
    memo: dict[int, np.ndarray] = {}
    active: set[int] = set()
    limit = np.array([MAX_ELEMENTS, MAX_SEGMENTS, MAX_COST])

    def size(el: ElementTree.Element, depth: int) -> np.ndarray:
        """[elements, segments, cost] of ``el`` with its children and <use> targets."""
        key = id(el)
        if key in memo:
            return memo[key]
        if key in active:
            raise InputError(where, f"{name}: <use> references form a cycle")
        if depth > 200:
            raise InputError(where, f"{name}: elements nested more than 200 deep")
        active.add(key)
        total = np.array([1, *_own_cost(el)], dtype=np.int64)
        for child in el:
            total += size(child, depth + 1)
            if (total > limit).any():
                break
        if local_name(el.tag) == "use":
            ref = (el.get(XLINK) or el.get("href") or "").lstrip("#")
            if ref in ids:
                total += size(ids[ref], depth + 1)
        active.discard(key)
        memo[key] = total
        if total[0] > MAX_ELEMENTS:
            raise InputError(
                where, f"{name}: over {MAX_ELEMENTS} elements once <use> is expanded; refused"
            )
        if total[1] > MAX_SEGMENTS:
            raise InputError(
                where,
                f"{name}: over {MAX_SEGMENTS:,} path segments (<use> copies included); "
                "simplify the drawing",
            )
        if total[2] > MAX_COST:
            raise InputError(
                where,
                f"{name}: the drawing is too detailed to read in seconds (over {MAX_COST:,} "
                f"units: a straight segment counts 1, a curve {COST_CURVE}, an arc {COST_ARC}, "
                f"a subpath or shape {COST_PIECE}, <use> copies included); simplify it",
            )
        return total

    size(root, 0)
