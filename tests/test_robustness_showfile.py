"""The show file's ``disturbances:`` key: parsed into a ``DisturbanceSpec``, every bad
value refused in one ``FILE:LINE:COL: disturbances.KEY: message`` line (the line and column
found independently, from the text), used by ``showc robustness`` with the command-line
options overriding it."""

from __future__ import annotations

import argparse
import json
import math
import textwrap

import pytest

from showc.cli import main
from showc.commands.robustness import OPTIONS, disturbances_from_args
from showc.fly.disturbances import FAULT_MODES
from showc.model import InputError
from showc.model.disturbances import FAULT_MODE_NAMES
from showc.parse import parse_show

TINY = textwrap.dedent(
    """\
    show: tiny
    drones: 10
    seed: 0
    timestep: 0.05
    home: {spacing: 3.0}
    limits: {min_separation: 1.5}
    formations:
      - name: ring
        at: 8.0
        hold: 2.0
        shape: {circle: {radius: 5}}
        center: [0, 0, 10]
        color: "#ff2000"
    land: 18.0
    """
)
HEAD = TINY + "disturbances:\n"
FULL = {
    "wind": "5.0",
    "gusts": "1.0",
    "direction": "90.0",
    "shear": "0.2",
    "noise": "0.02",
    "link_loss": "0.1",
    "link_range": "40.0",
    "dwell": "1.0",
    "faults": "2",
    "fault_modes": "[freeze, land]",
    "spares": "true",
    "observer": "false",
    "avoidance": "true",
    "thrust": "6.0",
    "trials": "3",
    "tolerance": "0.7",
}


def show_text(keys: dict[str, str]) -> str:
    return HEAD + "".join(f"  {k}: {v}\n" for k, v in keys.items())


def none_args(**kw) -> argparse.Namespace:
    """The command's options as argparse gives them when none is written."""
    return argparse.Namespace(**{**dict.fromkeys(OPTIONS), **kw})


def test_the_fault_modes_are_one_list():
    assert FAULT_MODE_NAMES == FAULT_MODES


def test_every_key_is_read():
    spec = parse_show(show_text(FULL), file="s.yaml").disturbances
    assert spec is not None
    assert spec.given() == {
        "wind": 5.0, "gusts": 1.0, "direction": 90.0, "shear": 0.2, "noise": 0.02,
        "link_loss": 0.1, "link_range": 40.0, "dwell": 1.0, "faults": 2,
        "fault_modes": ("freeze", "land"), "spares": True, "observer": False, "avoidance": True,
        "thrust": 6.0, "trials": 3, "tolerance": 0.7,
    }  # fmt: skip
    d = disturbances_from_args(none_args(), 5, spec)
    assert (d.seed, d.wind.speed, d.wind.gusts, d.wind.direction, d.wind.shear) == (
        5,
        5.0,
        1.0,
        90.0,
        0.2,
    )
    assert d.noise.white == pytest.approx(0.01) and d.noise.bias == pytest.approx(0.01)
    assert (d.links.loss, d.links.range, d.links.dwell) == (0.1, 40.0, 1.0)
    assert (d.faults.count, d.faults.modes, d.faults.spares) == (2, ("freeze", "land"), True)
    assert (d.observer.enabled, d.avoidance, d.actuators.max_acceleration) == (False, True, 6.0)


def test_no_key_is_no_spec_and_the_defaults():
    assert parse_show(TINY, file="s.yaml").disturbances is None
    d = disturbances_from_args(none_args(), 0, None)
    assert d.wind.speed == 0 and not d.noise.active and d.links.loss == 0
    assert math.isinf(d.links.range) and d.faults.count == 0
    assert d.observer.enabled and d.avoidance


def test_the_command_line_overrides_the_file():
    spec = parse_show(show_text(FULL), file="s.yaml").disturbances
    d = disturbances_from_args(
        none_args(wind=0.0, faults=0, observer=True, fault_modes="drop", link_loss=0.3), 0, spec
    )
    assert d.wind.speed == 0 and d.faults.count == 0 and d.faults.modes == ("drop",)
    assert d.observer.enabled and d.links.loss == 0.3
    assert d.links.dwell == 1.0 and d.actuators.max_acceleration == 6.0  # kept from the file


BAD = [
    ("wind", "-1", "greater than or equal to 0"),
    ("wind", "61", "less than or equal to 60"),
    ("wind", '"5"', "number"),
    ("gusts", "31", "less than or equal to 30"),
    ("direction", ".nan", "finite"),
    ("shear", "2", "less than or equal to 1"),
    ("noise", "-0.1", "greater than or equal to 0"),
    ("link_loss", "1.0", "less than 1"),
    ("link_range", "0", "greater than 0"),
    ("dwell", "0.001", "greater than or equal to 0.01"),
    ("faults", "1.5", "integer"),
    ("faults", "-1", "greater than or equal to 0"),
    ("faults", "11", "more than the show's 10 drones"),
    ("fault_modes", "[explode]", "explode"),
    ("fault_modes", "[]", "at least 1"),
    ("fault_modes", "[drop, drop]", "each mode at most once"),
    ("observer", "1", "bool"),
    ("avoidance", '"yes"', "bool"),
    ("spares", "2", "bool"),
    ("thrust", "0", "greater than 0"),
    ("trials", "0", "greater than or equal to 1"),
    ("trials", "1e9", "integer"),
    ("tolerance", "-0.5", "greater than 0"),
    ("bogus", "1", "unknown key 'bogus' in disturbances"),
]


@pytest.mark.parametrize(("key", "value", "says"), BAD)
def test_each_bad_value_is_one_located_line(key, value, says):
    keys = {"wind": "5.0", "faults": "2", key: value}
    text = show_text(keys)
    lines = text.splitlines()
    line = next(i for i, ln in enumerate(lines) if ln.startswith(f"  {key}:")) + 1
    with pytest.raises(InputError) as e:
        parse_show(text, file="s.yaml")
    msg = str(e.value)
    assert msg.startswith(f"s.yaml:{line}:"), msg
    assert f"disturbances.{key}" in msg and says.lower() in msg.lower(), msg
    assert "\n" not in msg


@pytest.mark.parametrize(
    ("keys", "key", "says"),
    [
        ({"gusts": "1.0"}, "gusts", "give wind"),
        ({"direction": "45.0"}, "direction", "give wind"),
        ({"fault_modes": "[drop]"}, "fault_modes", "give faults"),
    ],
)
def test_keys_that_need_another(keys, key, says):
    text = show_text(keys)
    line = next(i for i, ln in enumerate(text.splitlines()) if ln.startswith(f"  {key}:")) + 1
    with pytest.raises(InputError) as e:
        parse_show(text, file="s.yaml")
    assert str(e.value).startswith(f"s.yaml:{line}:") and says in str(e.value)


def test_the_command_reads_the_key_and_exits_2_on_a_bad_one(tmp_path, capsys):
    pytest.importorskip("distributed")
    p = tmp_path / "d.yaml"
    keys = {"wind": "3.0", "noise": "0.02", "link_loss": "0.1", "faults": "1",
            "fault_modes": "[freeze]", "trials": "2", "tolerance": "0.7"}  # fmt: skip
    p.write_text(show_text(keys))
    js = tmp_path / "r.json"
    rc = main(["robustness", str(p), "--workers", "1", "--wind", "4", "--json", str(js), "-q"])
    doc = json.loads(js.read_text())
    assert rc in (0, 1) and doc["collision_free"]["n"] == 2  # trials from the file
    st = doc["settings"]
    assert st["wind"] == 4.0 and st["noise"] == 0.02 and st["faults"] == 1  # --wind overrides
    assert st["fault_modes"] == "freeze" and doc["tolerance"] == 0.7
    capsys.readouterr()
    text = show_text({"link_loss": "2"})
    p.write_text(text)
    line = text.splitlines().index("  link_loss: 2") + 1
    rc = main(["robustness", str(p), "-q"])
    err = capsys.readouterr().err
    assert rc == 2 and f"d.yaml:{line}:14:" in err and "disturbances.link_loss" in err
    assert len([ln for ln in err.splitlines() if ln.strip()]) == 1


def test_the_readme_example_is_valid():
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    block = readme.split("```yaml\ndisturbances:\n", 1)[1].split("```", 1)[0]
    spec = parse_show(HEAD + block, file="README.md").disturbances
    assert spec is not None and spec.wind == 5 and spec.trials == 200
    assert set(spec.given()) == set(FULL)  # the example shows every key
