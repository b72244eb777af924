"""Formation colours: ``"#rrggbb"``, ``"#rgb"`` or ``[r, g, b]`` -> an (r, g, b) tuple."""

from __future__ import annotations

import re
from typing import Any

from showc.parse.errors import shown_value

COLOR_FORMS = "'#rgb', '#rrggbb' or [r, g, b] with whole numbers 0-255"


def parse_color(value: Any) -> tuple[int, int, int]:
    """``"#rrggbb"``/``"#rgb"`` or ``[r, g, b]`` (whole numbers 0..255) -> (r, g, b).

    Raises ValueError with one message that lists the accepted forms."""
    rgb: tuple[int, int, int] | None = None
    if isinstance(value, str):
        m = re.fullmatch(r"#([0-9a-fA-F]{6}|[0-9a-fA-F]{3})", value.strip())
        if m:
            h = m.group(1)
            if len(h) == 3:
                h = "".join(c * 2 for c in h)
            rgb = (int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16))
    elif (
        isinstance(value, list | tuple)
        and len(value) == 3
        and all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c <= 255 for c in value)
    ):
        rgb = (int(value[0]), int(value[1]), int(value[2]))
    if rgb is None:
        raise ValueError(f"colour should be {COLOR_FORMS}, got {shown_value(value)}")
    return rgb
