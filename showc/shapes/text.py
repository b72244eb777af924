"""Text shapes: a string in a font shipped with matplotlib (DejaVu Sans by default).

``text {text: "HI", font: "DejaVu Sans"}``; ``mode: outline`` follows the glyph
outlines, ``mode: fill`` puts a lattice inside the letters. The local frame has the
text running along u with v up (so it reads left to right for the audience in xz).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from showc.shapes import drawing
from showc.shapes.base import Local, Param, ShapeKind
from showc.show import InputError, ShapeSpec


def text_items(text: str, font: str) -> list[drawing.Item]:
    """One item per glyph run: the text's outlines as closed polylines, 1 unit tall."""
    from matplotlib.font_manager import FontProperties, findfont
    from matplotlib.textpath import TextPath

    prop = FontProperties(family=font)
    findfont(prop, fallback_to_default=True)
    lines = text.split("\n")
    subs = []
    for row, line_text in enumerate(lines):
        if not line_text.strip():
            continue
        tp = TextPath((0.0, -1.25 * row), line_text, size=1.0, prop=prop)
        for poly in tp.to_polygons(closed_only=True):
            p = np.asarray(poly, dtype=float)
            if len(p) >= 2 and np.array_equal(p[0], p[-1]):
                p = p[:-1]
            if len(p) >= 3:
                subs.append((p, True))
    return [drawing.Item(tuple(subs), drawing.WHITE, None, 0.0, "nonzero")] if subs else []


def sample_text(spec: ShapeSpec, params: dict[str, Any], n: int, rng: np.random.Generator) -> Local:
    items = text_items(params["text"], params["font"])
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
    {"text": Param("text"), "font": Param("text", required=False, default="DejaVu Sans")},
    modes=("outline", "fill"),
    doc="text in a matplotlib font; natural height 1 m per line unless size is given",
)
