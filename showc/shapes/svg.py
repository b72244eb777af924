"""SVG shapes: real drawings (Inkscape, Illustrator, Figma exports) -> drone targets.

The file is first read through :mod:`showc.shapes.svg_guard` (size, XML safety, ``<use>``
expansion and the drawing's cost bounded before anything is parsed). ``svgelements`` then
reads it (nested transforms, ``<use>``, CSS classes and ``style`` fills, ``<defs>``
skipped, arcs, Béziers, units, ``viewBox``). Gradient fills fall back to the mean of
their stop colours. Coordinates and stroke widths must stay finite and under MAX_COORD
after every transform. Elements that are not drawn (text, images, clip paths, masks...)
are named in warnings.
"""

from __future__ import annotations

import io
import re
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

import numpy as np

from showc.model import InputError, ShapeSpec, escaped
from showc.shapes import drawing, svg_guard
from showc.shapes.base import Local, Param, ShapeKind
from showc.shapes.svg_guard import XLINK, local_name, path_cost, read_svg

__all__ = ["KIND", "load_drawing", "load_items", "not_drawn", "path_cost", "read_svg"]

MAX_VERTICES = 2_000_000  # after flattening curves
FLATTEN_STEPS = 2000  # a curve is flattened to ~1/FLATTEN_STEPS of the drawing's diagonal
MAX_COORD = 1e9  # drawing units after transforms; larger is a typo (scale(1e200), width="1e300in")
MIN_DIAG = 1e-6  # drawing units; a smaller drawing cannot be measured reliably

# Elements showc does not draw, and what that means for the designer.
NOT_DRAWN = {
    "text": "text is not drawn (convert it to paths)",
    "image": "images are not drawn",
    "foreignObject": "foreign objects are not drawn",
    "video": "video is not drawn",
    "clipPath": "clip paths are not applied (clipped shapes are drawn whole)",
    "mask": "masks are not applied (masked shapes are drawn whole)",
    "filter": "filters are not applied",
    "marker": "markers are not drawn",
    "pattern": "pattern fills are drawn grey",
    "use ": "<use> of another file is not followed (only #id within the drawing)",
}


def not_drawn(root: ElementTree.Element, name: str) -> tuple[str, ...]:
    """One warning per kind of element in the file that showc does not draw or apply."""
    counts: dict[str, int] = {}
    for el in root.iter():
        tag = "use " if _external(el) else local_name(el.tag)
        if tag in NOT_DRAWN:
            counts[tag] = counts.get(tag, 0) + 1
    return tuple(
        f"{name}: {n} <{tag.strip()}> element{'s' if n > 1 else ''}: {NOT_DRAWN[tag]}"
        for tag, n in counts.items()
    )


# never drawn by themselves, or (image, video, script...) never read at all: whatever they
# refer to (a file, a URL, a data: URI) is never opened or decoded
_UNRENDERED = {"mask", "marker", "clipPath", "pattern", "filter"}
_NEVER_READ = {"image", "video", "audio", "foreignObject", "script", "iframe", "feImage"}


def _external(el: ElementTree.Element) -> bool:
    """A ``<use>`` whose href names another file or a URL (only ``#id`` is followed)."""
    ref = (el.get(XLINK) or el.get("href") or "").strip()
    return local_name(el.tag) == "use" and bool(ref) and not ref.startswith("#")


def _drop_unrendered(root: ElementTree.Element) -> None:
    """Remove content that is never drawn by itself (masks, markers, clip paths,
    patterns, filters) and move <symbol>s into <defs> as groups, so that they only
    render through <use> (a symbol's own viewBox scaling is not applied)."""
    ns = root.tag[: root.tag.index("}") + 1] if root.tag.startswith("{") else ""
    defs = None
    for parent in list(root.iter()):
        for child in list(parent):
            tag = local_name(child.tag)
            if tag in _UNRENDERED or tag in _NEVER_READ or _external(child):
                parent.remove(child)
            elif tag == "symbol" and local_name(parent.tag) != "defs":
                if defs is None:
                    defs = ElementTree.SubElement(root, ns + "defs")
                parent.remove(child)
                child.tag = ns + "g"
                defs.append(child)
            elif tag == "symbol":
                child.tag = ns + "g"


def _gradients(root: ElementTree.Element) -> dict[str, tuple[int, int, int, int]]:
    """Mean stop colour of every linear/radial gradient by id (following href chains)."""
    from svgelements import Color

    els = {el.get("id"): el for el in root.iter() if el.get("id")}

    def stops(el: ElementTree.Element, depth: int = 0) -> list[tuple[int, int, int]]:
        out = []
        for st in el:
            if local_name(st.tag) != "stop":
                continue
            value = st.get("stop-color")
            style = st.get("style") or ""
            m = re.search(r"stop-color\s*:\s*([^;]+)", style)
            if m:
                value = m.group(1).strip()
            c = Color(value or "black")
            if c.value is not None:
                out.append((c.red, c.green, c.blue))
        if not out and depth < 10:
            ref = (el.get(XLINK) or el.get("href") or "").lstrip("#")
            if ref in els:
                return stops(els[ref], depth + 1)
        return out

    result = {}
    for gid, el in els.items():
        if local_name(el.tag) in ("linearGradient", "radialGradient"):
            s = stops(el)
            if s:
                m = np.rint(np.mean(np.array(s, dtype=float), axis=0)).astype(int)
                result[gid] = (int(m[0]), int(m[1]), int(m[2]), 255)
    return result


def _paint(element: Any, attr: str, gradients: dict) -> tuple[int, int, int, int] | None:
    raw = element.values.get(attr)
    if isinstance(raw, str) and raw.strip().startswith("url("):
        m = re.match(r"url\(\s*['\"]?#([^)'\"]+)", raw.strip())
        if m and m.group(1) in gradients:
            return gradients[m.group(1)]
        return (128, 128, 128, 255)  # a pattern or unknown paint server
    c = getattr(element, attr, None)
    if c is None or c.value is None:
        return None
    opacity = element.values.get(f"{attr}-opacity", element.values.get("opacity", 1))
    try:
        if float(opacity) <= 0:
            return None
    except (TypeError, ValueError):
        pass
    if c.alpha == 0:
        return None
    return (int(c.red), int(c.green), int(c.blue), 255)


def _segments(path: Any) -> list[tuple[str, Any]]:
    """("move" | "line" | "close" | "curve", segment) for an svgelements Path."""
    import svgelements as se

    out = []
    for seg in path:
        if isinstance(seg, se.Move):
            out.append(("move", seg))
        elif seg.start is None or seg.end is None:
            continue
        elif isinstance(seg, se.Close):
            out.append(("close", seg))
        elif isinstance(seg, se.Line):
            out.append(("line", seg))
        else:
            out.append(("curve", seg))
    return out


def _curve_probe(seg: Any) -> tuple[np.ndarray, float]:
    probe = np.asarray(seg.npoint(np.linspace(0.0, 1.0, 17)), dtype=float)
    length = float(np.linalg.norm(np.diff(probe, axis=0), axis=1).sum())
    return probe, length if np.isfinite(length) else 0.0


def _flatten(
    segs: list[tuple[str, Any]], lengths: dict[int, float], tol: float
) -> list[tuple[np.ndarray, bool]]:
    """Subpaths as polylines [(M, 2) in SVG coordinates, closed]; curves every ~``tol``."""
    subpaths: list[tuple[list[np.ndarray], bool]] = []
    current: list[np.ndarray] = []
    closed = False
    for k, (kind, seg) in enumerate(segs):
        end = np.array([[seg.end.x, seg.end.y]], dtype=float)
        if kind == "move":
            if current:
                subpaths.append((current, closed))
            current, closed = [end], False
            continue
        if not current:
            current = [np.array([[seg.start.x, seg.start.y]], dtype=float)]
        if kind == "close":
            current.append(end)
            closed = True
        elif kind == "line":
            current.append(end)
        else:
            m = int(np.clip(np.ceil(lengths[k] / tol), 4, 4000))
            current.append(np.asarray(seg.npoint(np.linspace(0.0, 1.0, m + 1)[1:]), dtype=float))
    if current:
        subpaths.append((current, closed))
    return [(np.vstack(parts), c) for parts, c in subpaths]


def load_items(path: Path, where: Any = None) -> list[drawing.Item]:
    """The drawing's visible items in draw order, coordinates flipped to y-up (InputError)."""
    return load_drawing(path, where)[0]


def load_drawing(path: Path, where: Any = None) -> tuple[list[drawing.Item], tuple[str, ...]]:
    """(visible items in draw order, y flipped up; warnings naming what is not drawn)."""
    import svgelements as se

    name = escaped(Path(path).name)
    data = read_svg(path, where)
    root = ElementTree.fromstring(data)  # already proven safe by defusedxml
    warnings = not_drawn(root, name)
    gradients = _gradients(root)
    _drop_unrendered(root)
    try:
        svg = se.SVG.parse(io.BytesIO(ElementTree.tostring(root)), reify=True)
        elements = list(svg.elements())
    except Exception as exc:  # svgelements raises assorted errors on malformed input
        raise InputError(where, f"{name}: cannot read SVG: {_one_line(exc)}") from None
    shapes = []
    skipped = {"text": 0, "hidden": 0, "unpainted": 0}
    for el in elements:
        if isinstance(el, se.Text):
            skipped["text"] += 1
            continue
        if not isinstance(el, se.Shape) or isinstance(el, se.SVG | se.Group | se.Use):
            continue
        if str(el.values.get("visibility", "visible")).strip() in ("hidden", "collapse"):
            skipped["hidden"] += 1
            continue
        fill = _paint(el, "fill", gradients)
        stroke = _paint(el, "stroke", gradients)
        if fill is None and stroke is None:
            skipped["unpainted"] += 1
            continue
        shapes.append((el, fill, stroke))
    raw = []
    n_segments = 0
    total_curve = 0.0
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    for el, fill, stroke in shapes:
        try:
            p = se.Path(el)
            p.reify()  # apply the element's full transform to its segments
            segs = _segments(p)
        except Exception as exc:
            raise InputError(
                where, f"{name}: bad geometry in <{_tag(el)}>: {_one_line(exc)}"
            ) from None
        n_segments += len(segs)
        if n_segments > svg_guard.MAX_SEGMENTS:
            raise InputError(
                where, f"{name}: over {svg_guard.MAX_SEGMENTS} path segments; simplify the drawing"
            )
        lengths: dict[int, float] = {}
        pts = [np.array([[seg.end.x, seg.end.y]], dtype=float) for _, seg in segs]
        for k, (kind, seg) in enumerate(segs):
            if kind == "curve":
                probe, lengths[k] = _curve_probe(seg)
                total_curve += lengths[k]
                pts.append(probe)
        if not pts or len(segs) < 2:
            continue
        allp = np.vstack(pts)
        if not np.isfinite(allp).all():
            raise InputError(where, f"{name}: NaN or infinite coordinates in <{_tag(el)}>")
        lo, hi = np.minimum(lo, allp.min(axis=0)), np.maximum(hi, allp.max(axis=0))
        raw.append((el, segs, lengths, fill, stroke))
    if not raw:
        raise InputError(
            where, f"{name}: no drawable geometry in the SVG{_why_empty(warnings, skipped)}"
        )
    reach = float(np.max(np.abs(np.concatenate([lo, hi]))))
    if not reach <= MAX_COORD:
        raise InputError(
            where,
            f"{name}: coordinates reach {reach:.3g} drawing units after transforms, width/height "
            f"and viewBox (at most {MAX_COORD:g}); check scale() and the units",
        )
    diag = float(np.linalg.norm(hi - lo))
    if diag <= 0:
        raise InputError(where, f"{name}: the drawing has zero size")
    if diag < MIN_DIAG:
        raise InputError(
            where,
            f"{name}: the drawing is {diag:.3g} drawing units across (at least {MIN_DIAG:g}); "
            "check scale() and the units",
        )
    # flatten curves to 1/FLATTEN_STEPS of the diagonal, coarser if that would exceed
    # the vertex budget (a drawing made of a huge number of long curves)
    tol = max(diag / FLATTEN_STEPS, total_curve / (MAX_VERTICES / 2))
    items = []
    vertices = 0
    for el, segs, lengths, fill, stroke in raw:
        subs = _flatten(segs, lengths, tol)
        flipped = []
        for pts, closed in subs:
            if not np.isfinite(pts).all():
                raise InputError(where, f"{name}: NaN or infinite coordinates in <{_tag(el)}>")
            vertices += len(pts)
            flipped.append((pts * [1.0, -1.0], closed))
        if vertices > MAX_VERTICES:
            raise InputError(
                where, f"{name}: over {MAX_VERTICES} vertices once curves are flattened"
            )
        sw = float(getattr(el, "implicit_stroke_width", None) or el.stroke_width or 1.0)
        if not (np.isfinite(sw) and abs(sw) <= MAX_COORD):
            raise InputError(
                where,
                f"{name}: stroke width {sw:g} in <{_tag(el)}> is not a finite width up to "
                f"{MAX_COORD:g} drawing units",
            )
        rule = str(el.values.get("fill-rule", "nonzero")).strip()
        items.append(
            drawing.Item(
                tuple(flipped), fill, stroke, sw, "evenodd" if rule == "evenodd" else "nonzero"
            )
        )
    return items, warnings


def _why_empty(warnings: tuple[str, ...], skipped: dict[str, int]) -> str:
    """What a drawing without drawable geometry holds instead, as a parenthesised hint."""
    said = " ".join(warnings)
    hints = []
    if skipped["text"]:
        hints.append("text must be converted to paths")
    for tag, what in (
        ("image", "only embedded raster images, which are not drawn"),
        ("foreignObject", "only foreign objects (HTML), which are not drawn"),
        ("filter", "only filter effects, which are not applied"),
    ):
        if f"<{tag}>" in said:
            hints.append(what)
    if skipped["unpainted"]:
        hints.append(f"{skipped['unpainted']} shape(s) with neither fill nor stroke")
    if skipped["hidden"]:
        hints.append(f"{skipped['hidden']} hidden shape(s)")
    if not hints:
        hints.append("no path or basic shape outside <defs>, masks and clip paths")
    return f" ({'; '.join(hints)})"


def _one_line(exc: Exception) -> str:
    """An exception from svgelements as one printable line (its type when it says nothing)."""
    lines = str(exc).strip().splitlines()
    return escaped(lines[0][:200]) if lines else type(exc).__name__


def _tag(el: Any) -> str:
    ident = getattr(el, "id", None)
    tag = type(el).__name__.lower()
    return f"{tag} id={ident}" if ident else tag


def sample_svg(spec: ShapeSpec, params: dict[str, Any], n: int, rng: np.random.Generator) -> Local:
    path = params["path"]
    where = spec.loc("path")
    items, warnings = load_drawing(path, where)
    try:
        if spec.mode == "fill":
            pts, colors = drawing.sample_fill(items, n)
        else:
            pts, colors = drawing.sample_outline(items, n)
    except drawing.DrawingError as exc:
        raise InputError(where, f"{escaped(Path(path).name)}: {exc}") from None
    extent = np.vstack([np.asarray(p) for it in items for p, _ in it.subpaths])
    lo, hi = extent.min(axis=0), extent.max(axis=0)
    slack = 1e-9 * float(np.ptp(extent, axis=0).max())
    if ((pts < lo - slack) | (pts > hi + slack)).any():  # filled wide strokes reach beyond
        extent = np.vstack([extent, pts])
    pad = np.zeros((len(extent), 1))
    return Local(np.column_stack([pts, np.zeros(n)]), colors, np.hstack([extent, pad]), warnings)


KIND = ShapeKind(
    sample_svg,
    {"path": Param("path")},
    modes=("outline", "fill"),
    needs_size=True,
    doc="SVG drawing; mode: outline (along strokes) or fill (lattice inside filled areas)",
)
