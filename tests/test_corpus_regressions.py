"""One test per failure class found running real drawings (Debian's openclipart-svg, see
benchmarks/shapes_corpus.py) through showc: each input is a hand-minimised file in
tests/data/corpus/ (or built here), and each asserts a clean one-line InputError that
names what the drawing holds instead of drawable geometry, or that the drawing now
compiles."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from showc.model import Formation, InputError, Limits, ShapeSpec
from showc.shapes import sample_formation

DATA = Path(__file__).parent / "data" / "corpus"


def sample(path: Path, n: int = 30, mode: str = "outline"):
    f = Formation(
        name="t",
        at=10.0,
        hold=0.0,
        shape=ShapeSpec("svg", {"path": path}, plane="xy", mode=mode),
        center=(0.0, 0.0, 50.0),
        size=80.0,
    )
    return sample_formation(f, n, limits=Limits(), rng=np.random.default_rng(0))


def refusal(path: Path, mode: str = "outline") -> str:
    with pytest.raises(InputError) as info:
        sample(path, mode=mode)
    msg = str(info.value)
    assert "\n" not in msg and "Traceback" not in msg and "internal error" not in msg.lower()
    assert msg.startswith(f"{path.name}: "), msg
    return msg


@pytest.mark.parametrize(
    "name, says",
    [
        ("image_only.svg", "only embedded raster images, which are not drawn"),
        ("unpainted.svg", "1 shape(s) with neither fill nor stroke"),
        ("hidden.svg", "1 hidden shape(s)"),
        ("defs_only.svg", "no path or basic shape outside <defs>"),
    ],
)
def test_a_drawing_without_geometry_says_what_it_holds(name, says):
    msg = refusal(DATA / name)
    assert "no drawable geometry in the SVG" in msg and says in msg, msg
