"""The crowded-formation finding's smallest `size` actually works: compile at it, check."""

from __future__ import annotations

import re
import shutil
import textwrap
from pathlib import Path

from showc.pipeline import compile_show

SHOWS = Path(__file__).resolve().parents[1] / "shows"

SHOW = """\
    show: fit
    drones: 60
    home:
      spacing: 3.0
    limits:
      min_separation: 1.5
    formations:
      - name: logo
        at: 30
        hold: 2
        shape: {{svg: logo.svg, mode: {mode}}}
        size: {size}
        center: [0, 0, 40]
    land: 70
    """


def _planning(c, check: str):
    return [f for f in c.report.findings if f.check == check and f.planning]


def test_advised_size_compiles_and_passes_min_separation(tmp_path):
    shutil.copy(SHOWS / "logo.svg", tmp_path / "logo.svg")
    for mode in ("outline", "fill"):
        path = tmp_path / f"{mode}.yaml"
        path.write_text(textwrap.dedent(SHOW.format(mode=mode, size=6)))
        (f,) = _planning(compile_show(path), "min_separation")
        size = float(re.search(r"set size: ([\d.]+)", f.message).group(1))
        assert size > 6
        path.write_text(textwrap.dedent(SHOW.format(mode=mode, size=size)))
        c = compile_show(path)
        assert _planning(c, "min_separation") == []
        assert not [x for x in c.report.findings if x.check == "min_separation"]
