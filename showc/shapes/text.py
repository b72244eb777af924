"""Text shapes: a string in a font shipped with matplotlib (DejaVu Sans by default).

``text: "HI"`` or ``text {text: "HI", font: "DejaVu Sans"}``; ``mode: outline``
follows the glyph outlines, ``mode: fill`` fills the letters. Without ``size`` the
font size is ``HEIGHT`` m (one line). The local frame has the text running along u with
v up (so it reads left to right for the audience in xz); ``\n`` starts a new line.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from showc.shapes import drawing
from showc.shapes.base import Local, Param, ShapeKind
from showc.show import InputError, ShapeSpec

HEIGHT = 10.0  # m, font size when the formation gives no size


def text_items(text: str, font: str) -> list[drawing.Item]:
    """The text's glyph outlines as one filled item of closed polylines (font size HEIGHT)."""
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
    try:
        items = text_items(value, params["font"])
    except ValueError as exc:
        raise InputError(spec.loc("font"), f"{exc} (try 'DejaVu Sans')") from None
    if not items:
        raise InputError(spec.loc("text"), "the text has no visible glyphs")
    if spec.mode == "fill":
        pts, _ = drawing.sample_fill(items, n)
    else:
        pts, _ = drawing.sample_outline(items, n)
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
