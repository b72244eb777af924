"""Text shapes: a string in a font shipped with matplotlib (DejaVu Sans by default).

``text: "HI"`` or ``text {text: "HI", font: "DejaVu Sans"}``; ``mode: outline``
follows the glyph outlines, ``mode: fill`` fills the letters. Without ``size`` the
font size is ``HEIGHT`` m (one line). The local frame has the text running along u with
v up (so it reads left to right for the audience in xz); ``\n`` starts a new line.
The string is drawn literally: ``$`` does not start matplotlib mathtext (whose parser
raises on nested or malformed formulas), and its cost is bounded by MAX_TEXT_CHARS and
MAX_TEXT_VERTICES before any glyph is filled.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from showc.model import InputError, ShapeSpec
from showc.shapes import drawing
from showc.shapes.base import Local, Param, ShapeKind

HEIGHT = 10.0  # m, font size when the formation gives no size
MAX_TEXT_CHARS = 500  # far more than a sky can show; fill time grows with the glyph count
MAX_TEXT_VERTICES = 50_000  # glyph outline vertices (~100 per letter in DejaVu Sans)


def check_text(text: str) -> str | None:
    """Why ``text`` cannot be drawn (a user-facing reason), or None when it can."""
    if len(text) > MAX_TEXT_CHARS:
        return f"the text has {len(text):,} characters, over the {MAX_TEXT_CHARS} allowed"
    bad = next((c for c in text if c != "\n" and not c.isprintable()), None)
    if bad is not None:
        return f"the text contains the unprintable character {repr(bad)[1:-1]}"
    return None


def text_items(text: str, font: str) -> list[drawing.Item]:
    """The text's glyph outlines as one filled item of closed polylines (font size HEIGHT)."""
    import matplotlib
    from matplotlib.font_manager import FontProperties, findfont
    from matplotlib.textpath import TextPath

    prop = FontProperties(family=font)
    try:
        findfont(prop, fallback_to_default=False)
    except ValueError:
        raise ValueError(f"font {font!r} not found") from None
    lines = text.split("\n")
    subs = []
    for row, line_text in enumerate(lines):
        if not line_text.strip():
            continue
        with matplotlib.rc_context({"text.parse_math": False}):  # "$" is just a dollar
            tp = TextPath((0.0, -1.25 * HEIGHT * row), line_text, size=HEIGHT, prop=prop)
        for poly in tp.to_polygons(closed_only=True):
            p = np.asarray(poly, dtype=float)
            if len(p) >= 2 and np.array_equal(p[0], p[-1]):
                p = p[:-1]
            if len(p) >= 3:
                subs.append((p, True))
    return [drawing.Item(tuple(subs), drawing.WHITE, None, 0.0, "nonzero")] if subs else []


def sample_text(spec: ShapeSpec, params: dict[str, Any], n: int, rng: np.random.Generator) -> Local:
    value = params.get("text") or params.get("value")
    if params.get("text") is not None and params.get("value") is not None:
        raise InputError(spec.loc("text"), "give the text once")
    if value is None:
        raise InputError(spec.loc(), 'text needs the string to show, e.g. {text: "HI"}')
    where = spec.loc("text") if params.get("text") is not None else spec.loc("value")
    problem = check_text(value)
    if problem:
        raise InputError(where, problem)
    try:
        items = text_items(value, params["font"])
    except ValueError as exc:
        raise InputError(spec.loc("font"), f"{exc} (try 'DejaVu Sans')") from None
    if not items:
        raise InputError(where, "the text has no visible glyphs")
    vertices = sum(len(p) for p, _ in items[0].subpaths)
    if vertices > MAX_TEXT_VERTICES:
        raise InputError(
            where,
            f"the text's outlines have {vertices:,} vertices, over the {MAX_TEXT_VERTICES:,} "
            "allowed; shorten it",
        )
    try:
        if spec.mode == "fill":
            pts, _ = drawing.sample_fill(items, n)
        else:
            pts, _ = drawing.sample_outline(items, n)
    except drawing.DrawingError as exc:
        raise InputError(where, str(exc)) from None
    extent = np.vstack([p for p, _ in items[0].subpaths])
    return Local(
        np.column_stack([pts, np.zeros(n)]),
        None,
        np.column_stack([extent, np.zeros(len(extent))]),
    )


KIND = ShapeKind(
    sample_text,
    {
        "text": Param("text", required=False),
        "value": Param("text", required=False),  # the shorthand `text: "HI"`
        "font": Param("text", required=False, default="DejaVu Sans"),
    },
    modes=("outline", "fill"),
    doc="text in a matplotlib font; font size 10 m unless size is given",
)
