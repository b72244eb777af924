"""Light effects on the parts of a composite formation: a part's ``lights`` reach its own
drones only, under the formation's ``lights``; parked drones stay dark."""

from __future__ import annotations

import numpy as np
import pytest

from showc.model import InputError
from showc.parse import load_show
from showc.pipeline import compile_show

SHOW = """\
show: parts
drones: 30
formations:
  - name: scene
    at: 30
    hold: 10
    parts:
      - name: sun
        shape: {circle: {radius: 10}}
        drones: 12
        center: [0, 0, 30]
        color: "#ffb000"
        lights:
          - solid: "#0000ff"
      - name: bar
        shape: {line: {length: 40}}
        drones: 10
        center: [0, 0, 10]
        color: "#ff0000"
    lights:
      - fade: {to: black, start: 38, duration: 2}
land: 70
"""


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    path = tmp_path_factory.mktemp("parts") / "parts.yaml"
    path.write_text(SHOW)
    return compile_show(path)


def _at(c, t):
    return c.colors[int(np.searchsorted(c.times, t)), :, :3].astype(int)


def test_a_parts_effect_lights_its_own_drones_only(compiled):
    assert compiled.ok
    part = compiled.plan.part[compiled.plan.labels.index("scene")]
    assert (part == 0).sum() == 12 and (part == 1).sum() == 10 and (part == -1).sum() == 8
    col = _at(compiled, 35.0)
    assert (col[part == 0] == [0, 0, 255]).all()  # sun: its own solid blue
    assert (col[part == 1] == [255, 0, 0]).all()  # bar: its colour, untouched
    assert (col[part == -1] == 0).all()  # parked: dark


def test_the_formations_effects_layer_over_the_parts(compiled):
    part = compiled.plan.part[compiled.plan.labels.index("scene")]
    mid = _at(compiled, 39.0)  # half-way through the formation's fade to black
    assert 0 < mid[part == 0][:, 2].min() < 255 and 0 < mid[part == 1][:, 0].min() < 255
    assert (_at(compiled, 40.0) == 0).all()


def test_a_bad_part_effect_is_positioned(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(SHOW.replace('- solid: "#0000ff"', "- glow: {}"))
    with pytest.raises(InputError) as e:
        load_show(path)
    assert str(e.value).startswith(f"{path}:14:13:") and "parts[0].lights" in str(e.value)
