"""The .skyc reader on files written by hand from the format's rules (every segment kind,
every opcode), hostile files (one line, exit 2), Skybrush CSV exports, and hypothesis
properties of the light compiler and the curve maths."""

from __future__ import annotations

import base64
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from showc.cli import main
from showc.io.skyc_lights import colors_from_slices, compile_lights, run_program
from showc.io.skyc_read import read_skyc
from showc.model import InputError
from showc.verify.bezier import evaluate, halves, sample, subcurve
from showc.verify.curves import _pair_min


def _zip(path: Path, members: dict[str, bytes | str], compress=zipfile.ZIP_DEFLATED) -> Path:
    with zipfile.ZipFile(path, "w", compression=compress) as zf:
        for k, v in members.items():
            zf.writestr(k, v)
    return path


def _doc(drones: list[dict], **extra) -> dict:
    return {"version": 1, "swarm": {"drones": drones}, **extra}


def _drone(points, lights: bytes | None = None, takeoff=0.0) -> dict:
    s = {"name": "d", "trajectory": {"version": 1, "points": points, "takeoffTime": takeoff}}
    if lights is not None:
        s["lights"] = {"version": 1, "data": base64.b64encode(lights).decode()}
    return {"type": "generic", "settings": s}


def test_every_segment_kind_by_hand(tmp_path):
    """NWU points: linear, quadratic, cubic; evaluated in showc's ENU ((X,Y,Z) -> (-Y,X,Z))."""
    pts = [
        [0, [0, 0, 0], []],
        [2, [10, 0, 0], []],  # linear: X 0 -> 10 over 2 s
        [4, [10, 10, 0], [[20, 5, 0]]],  # quadratic via (20, 5, 0)
        [5, [0, 0, 6], [[10, 10, 2], [0, 0, 4]]],  # cubic
    ]
    path = _zip(tmp_path / "a.skyc", {"show.json": json.dumps(_doc([_drone(pts, takeoff=1.0)]))})
    f = read_skyc(path)
    P = sample(f.pieces, np.array([1.0, 2.0, 4.0, 5.5, 7.0]))[:, 0]
    enu = lambda x, y, z: [-y, x, z]  # noqa: E731
    assert np.allclose(P[0], enu(0, 0, 0))
    assert np.allclose(P[1], enu(5, 0, 0))  # halfway along the line, takeoffTime shifts
    # quadratic at u = 1/2: (P0 + 2Q + P2) / 4
    q = (np.array([10, 0, 0]) + 2 * np.array([20, 5, 0]) + np.array([10, 10, 0])) / 4
    assert np.allclose(P[2], enu(*q))
    c = np.array([[10, 10, 0], [10, 10, 2], [0, 0, 4], [0, 0, 6]], float)
    mid = (c[0] + 3 * c[1] + 3 * c[2] + c[3]) / 8
    assert np.allclose(P[3], enu(*mid))
    assert np.allclose(P[4], enu(0, 0, 6))
    # the white default for a drone without lights
    assert np.allclose(colors_from_slices(f.lights[0], np.array([0.5])), 255)


def _vu(n: int) -> list[int]:
    out = []
    while True:
        b, n = n & 0x7F, n >> 7
        out.append(b | 0x80 if n else b)
        if not n:
            return out


def test_every_opcode_by_hand():
    """A program using every command, run against the format's rules by hand."""
    prog = bytes(
        [1]  # nop
        + [4, 255, 0, 0]
        + _vu(50)  # red 1 s: 0..1
        + [2]
        + _vu(25)  # sleep 0.5 s: red holds, 1..1.5
        + [5, 100]
        + _vu(25)  # grey 100, 1.5..2
        + [8, 0, 0, 255]
        + _vu(50)  # fade to blue, 2..3
        + [9, 50]
        + _vu(50)  # fade to grey 50, 3..4
        + [10]
        + _vu(50)  # fade to black, 4..5
        + [11]
        + _vu(50)  # fade to white, 5..6
        + [6]
        + _vu(50)  # black, 6..7
        + [7]
        + _vu(50)  # white, 7..8
        + [3]
        + _vu(450)  # wait until 9 s: white holds
        + [12, 3, 6]
        + _vu(5)
        + [7]
        + _vu(5)
        + [13]  # 3 x (black, white) 0.1 s each
        + [20, 1, 21, 2]  # pyro: no light effect
        + [0]
    )
    s = run_program(prog, horizon=100)
    at = lambda t: colors_from_slices(s, np.array([t]))[0]  # noqa: E731
    assert np.allclose(at(0.5), [255, 0, 0]) and np.allclose(at(1.2), [255, 0, 0])
    assert np.allclose(at(1.7), [100, 100, 100])
    assert np.allclose(at(2.5), [50, 50, 177.5])
    assert np.allclose(at(3.5), [25, 25, 152.5])
    assert np.allclose(at(4.5), [25, 25, 25])
    assert np.allclose(at(5.5), [127.5] * 3)
    assert np.allclose(at(6.5), 0) and np.allclose(at(7.5), 255) and np.allclose(at(8.5), 255)
    assert np.allclose(at(9.05), 0) and np.allclose(at(9.15), 255) and np.allclose(at(9.45), 0)
    assert np.allclose(at(9.25), 0) and np.allclose(at(9.55), 255) and np.allclose(at(50), 255)


@pytest.mark.parametrize(
    ("prog", "match"),
    [
        (bytes([99]), "unknown light program command 99"),
        (bytes([4, 1, 2]), "ends in the middle"),
        (bytes([13]), "never began"),
        (bytes([12, 0, 1, 13]), "runs more than"),
    ],
)
def test_bad_programs(prog, match):
    from showc.io.skyc_lights import LightError

    with pytest.raises(LightError, match=match):
        run_program(prog, horizon=10)


def _good(tmp_path: Path) -> dict:
    return _doc([_drone([[0, [0, 0, 0], []], [1, [0, 0, 1], []]])])


def _hostile(tmp_path: Path, kind: str) -> Path:
    p = tmp_path / f"{kind}.skyc"
    good = _good(tmp_path)
    pts_ok = [[0, [0, 0, 0], []], [1, [0, 0, 1], []]]
    if kind == "not_zip":
        p.write_bytes(b"hello, not a zip")
    elif kind == "bomb":
        _zip(p, {"show.json": b" " * (20 << 20)})
    elif kind == "ref_loop":
        _zip(
            p,
            {
                "show.json": json.dumps({"$ref": "zip:a.json"}),
                "a.json": json.dumps({"x": {"$ref": "zip:show.json"}}),
            },
        )
    elif kind == "ref_escaped":  # "$ref" spelled with a JSON escape is still a $ref
        _zip(p, {"show.json": '{"\\u0024ref": "zip:show.json"}'})
    elif kind == "ref_outside":
        _zip(p, {"show.json": json.dumps({**good, "swarm": {"$ref": "zip:../etc/passwd.json"}})})
    elif kind == "ref_http":
        _zip(p, {"show.json": json.dumps({**good, "swarm": {"$ref": "https://x/y.json"}})})
    elif kind == "backwards":
        pts = [[0, [0, 0, 0], []], [2, [0, 0, 1], []], [1, [0, 0, 2], []]]
        _zip(p, {"show.json": json.dumps(_doc([_drone(pts)]))})
    elif kind == "nan":
        _zip(
            p,
            {
                "show.json": json.dumps(
                    _doc([_drone([[0, [0, 0, float("nan")], []], [1, [0, 0, 1], []]])])
                )
            },
        )
    elif kind == "control_points":
        pts = [[0, [0, 0, 0], []], [1, [0, 0, 1], [[0, 0, 0]] * 3]]
        _zip(p, {"show.json": json.dumps(_doc([_drone(pts)]))})
    elif kind == "opcode":
        _zip(p, {"show.json": json.dumps(_doc([_drone(pts_ok, bytes([4, 1, 2, 3, 5, 77]))]))})
    elif kind == "drones":
        _zip(p, {"show.json": json.dumps(_doc([_drone(pts_ok)] * 5001))})
    elif kind == "version":
        _zip(p, {"show.json": json.dumps({**good, "version": 2})})
    elif kind == "no_show_json":
        _zip(p, {"other.json": "{}"})
    elif kind == "deep":
        _zip(p, {"show.json": "[" * 100_000 + "]" * 100_000})
    return p


HOSTILE = {
    "not_zip": "not a ZIP",
    "bomb": "zip bomb",
    "ref_loop": "$ref loop",
    "ref_escaped": "$ref loop",
    "ref_outside": "outside the archive",
    "ref_http": "outside the archive",
    "backwards": "time goes backwards",
    "nan": "not a number",
    "control_points": "3 control points",
    "opcode": "unknown light program command 77",
    "drones": "5001 drones",
    "version": "only version 1",
    "no_show_json": "no member 'show.json'",
    "deep": "nested too deeply",
}


@pytest.mark.parametrize("kind", sorted(HOSTILE))
def test_hostile_files_one_line_exit_2(tmp_path, capsys, kind):
    p = _hostile(tmp_path, kind)
    with pytest.raises(InputError, match=None) as e:
        read_skyc(p)
    assert HOSTILE[kind] in str(e.value)
    assert main(["check", str(p)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and HOSTILE[kind] in err and "internal error" not in err


def _csv(rows: list[list[float]]) -> str:
    return "Time_msec,x,y,z,Red,Green,Blue\n" + "".join(
        ",".join(f"{v:g}" for v in r) + "\n" for r in rows
    )


def test_skybrush_csv_folder_and_zip(tmp_path, capsys):
    d = tmp_path / "csv"
    d.mkdir()
    a = [[0, 0, 0, 0, 255, 0, 0], [10000, 0, 0, 10, 0, 0, 255], [20000, 0, 0, 0, 0, 0, 255]]
    b = [[0, 3, 0, 0, 0, 255, 0], [10000, 3, 0, 10, 0, 255, 0], [20000, 3, 0, 0, 0, 255, 0]]
    (d / "Drone 1.csv").write_text(_csv(a))
    (d / "Drone 2.csv").write_text(_csv(b))
    from showc.checking import check

    rec, rep = check(d)
    assert rec.positions.shape[1] == 2 and rep.ok
    assert rep.check("min_separation").value == pytest.approx(3.0, abs=1e-4)
    assert rep.check("max_speed_up").value == pytest.approx(1.0, abs=1e-4)
    jumps = [f for f in rep.warnings if f.check == "velocity_jump"]  # up 1 m/s, then down
    assert jumps and jumps[0].value == pytest.approx(2.0) and jumps[0].time == pytest.approx(10)
    k = int(np.searchsorted(rec.times, 5.0))
    assert np.allclose(rec.colors[k, 0, :3], [128, 0, 128], atol=1)  # halfway red -> blue
    z = _zip(tmp_path / "csv.zip", {"Drone 1.csv": _csv(a), "Drone 2.csv": _csv(b)})
    assert main(["check", str(z)]) == 0
    lim = tmp_path / "l.yaml"
    lim.write_text("min_separation: 3.5\n")
    assert main(["check", str(z), "--limits", str(lim)]) == 1
    (d / "Drone 2.csv").write_text(_csv([b[0], b[2], b[1]]))
    assert main(["check", str(d)]) == 2
    assert "time does not increase" in capsys.readouterr().err


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.integers(1, 40),
            st.integers(0, 255),
            st.integers(0, 255),
            st.integers(0, 255),
            st.booleans(),
        ),
        min_size=1,
        max_size=8,
    )
)
def test_lights_compile_then_run_reproduces_the_frames(spec):
    """Keyframed colours (held or faded, like showc's plans) compiled and run back are
    within a level at every frame."""
    keys = [(0, np.array([0, 0, 0]))]
    frames = [np.zeros(3)]
    for n, r, g, b, fade in spec:
        c0 = frames[-1]
        c1 = np.array([r, g, b], float)
        for k in range(1, n + 1):
            frames.append(c0 + (c1 - c0) * k / n if fade else c1)
        keys.append((len(frames) - 1, c1))
    cols = np.rint(np.array(frames))[:, None, :].astype(np.uint8)
    times = np.arange(len(frames)) * 0.1
    progs, worst = compile_lights(times, cols)
    out = colors_from_slices(run_program(progs[0], horizon=times[-1]), times)
    assert np.abs(out - cols[:, 0]).max() <= 1.0 + 1e-9


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-50, 50), min_size=24, max_size=24),
    st.floats(0.05, 0.95),
    st.floats(0.05, 0.95),
)
def test_subdivision_is_the_same_curve(vals, a, b):
    c = np.array(vals).reshape(2, 4, 3)
    lo, hi = min(a, b), max(a, b) + 1e-3
    s = subcurve(c, np.full(2, lo), np.full(2, hi))
    u = np.linspace(0, 1, 7)
    assert np.allclose(
        evaluate(s[:, None], u[None]), evaluate(c[:, None], lo + u[None] * (hi - lo)), atol=1e-8
    )
    left, right = halves(c)
    assert np.allclose(
        evaluate(left[:, None], u[None]), evaluate(c[:, None], u[None] / 2), atol=1e-8
    )
    assert np.allclose(
        evaluate(right[:, None], u[None]), evaluate(c[:, None], 0.5 + u[None] / 2), atol=1e-8
    )


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-5, 5), min_size=12, max_size=12))
def test_pair_min_is_a_certified_lower_bound(vals):
    """The certified lower bound is never above the brute-force minimum of the difference
    curve, and within 1e-3 m of it."""
    D = np.array(vals).reshape(1, 4, 3)
    u = np.linspace(0, 1, 20001)
    truth = float(np.linalg.norm(evaluate(D, u[:, None]), axis=-1).min())
    lo, up, *_ = _pair_min(D, np.zeros(1), np.ones(1), np.array([[0, 1]]), 1.0, 100.0)
    assert lo <= truth + 1e-12
    assert up >= truth - 1e-6
    assert truth - lo <= 1e-3


@settings(max_examples=25, deadline=None)
@given(
    st.integers(1, 6),
    st.integers(2, 5),
    st.integers(0, 2**31 - 1),
    st.sampled_from([0.01, 0.05, 0.2]),
)
def test_random_trajectories_round_trip_within_the_certified_bound(
    tmp_path_factory, n, k, seed, tol
):
    """Random minimum-jerk flights between random keyframes (drones that also hold and
    jump in speed): written, read back, the curves stay within the certified deviation of
    the frames' straight segments (brute force at 10 points per interval), which is at
    most the tolerance."""
    from types import SimpleNamespace

    from showc.io.skyc_write import write_skyc
    from showc.model import FlightPlan, Limits

    rng = np.random.default_rng(seed)
    keys = rng.uniform(-30, 30, (k + 1, n, 3))
    times = np.arange(int(k * 40) + 1) / 10.0  # 4 s per move at 10 Hz
    seg = np.minimum((times // 4.0).astype(int), k - 1)
    u = np.clip((times - 4.0 * seg) / rng.uniform(1.0, 4.0), 0, 1)
    s = (10 * u**3 - 15 * u**4 + 6 * u**5)[:, None, None]
    pos = ((1 - s) * keys[seg] + s * keys[seg + 1]).astype(np.float32)
    cols = np.zeros((len(times), n, 4), np.uint8)
    plan = FlightPlan(np.array([0.0, times[-1]]), keys[[0, -1]], cols[[0, -1]], ("home", "land"))
    fr = SimpleNamespace(
        name="r", limits=Limits(), plan=plan, times=times, positions=pos, colors=cols
    )
    path = tmp_path_factory.mktemp("h") / "r.skyc"
    stats = write_skyc(path, fr, tolerance=tol)
    assert stats.deviation <= tol
    flown = read_skyc(path)
    w = np.linspace(0, 1, 11)[:-1]
    kk = np.repeat(np.arange(len(times) - 1), len(w))
    ww = np.tile(w, len(times) - 1)
    P = pos.astype(np.float64)
    L = P[kk] + ww[:, None, None] * (P[kk + 1] - P[kk])
    B = sample(flown.pieces, times[kk] + ww * 0.1)
    assert np.linalg.norm(B - L, axis=2).max() <= stats.deviation + 1e-9


def test_curve_checks_planted_values(tmp_path):
    """Two drones crossing 1.2 m apart (z) at t = 10 s in the middle of their only segments,
    and a third whose cubic peaks at 4.5 m/s mid-segment with zero speed at both ends:
    the certified values are the true ones (within 1e-3) and the verdicts follow."""
    from showc.io.skyc_check import check_flown
    from showc.model import Limits

    a = _drone([[0, [-50, 0, 10], []], [20, [50, 0, 10], []]])
    b = _drone([[0, [0, -50, 11.2], []], [20, [0, 50, 11.2], []]])
    c = _drone(
        [[0, [0, 80, 5], []], [10, [30, 80, 5], [[0, 80, 5], [30, 80, 5]]], [20, [30, 80, 5], []]]
    )
    v = {"minDistance": 1.5, "maxVelocityXY": 5.01, "maxVelocityZ": 2, "maxAltitude": 50}
    path = _zip(
        tmp_path / "p.skyc", {"show.json": json.dumps(_doc([a, b, c], settings={"validation": v}))}
    )
    flown = read_skyc(path)
    assert flown.limits.min_separation == 1.5 and flown.limits.max_speed_xy == 5.01
    _, rep = check_flown(flown)
    sep = rep.check("min_separation")
    assert not sep.passed and 1.2 - 1e-3 <= sep.value <= 1.2 + 1e-12
    assert sep.drones == (0, 1) and abs(sep.time - 10.0) < 0.05
    sp = rep.check("max_speed_xy")
    assert sp.passed and abs(sp.value - 5.0) < 1e-3  # drones 0 and 1 fly at exactly 5 m/s
    _, rep = check_flown(flown, Limits(min_separation=1.0, max_speed_xy=4.9))
    assert rep.check("min_separation").passed
    assert not rep.check("max_speed_xy").passed
    c_only = _zip(tmp_path / "c.skyc", {"show.json": json.dumps(_doc([c]))})
    _, rep = check_flown(read_skyc(c_only), Limits(max_speed_xy=4.4))
    sp = rep.check("max_speed_xy")
    assert not sp.passed and abs(sp.value - 4.5) < 1e-3 and abs(sp.time - 5.0) < 0.1
    _, rep = check_flown(read_skyc(c_only), Limits(max_speed_xy=4.6))
    assert rep.check("max_speed_xy").passed


@settings(max_examples=30, deadline=None)
@given(
    st.lists(
        st.lists(st.tuples(st.integers(0, 30), st.integers(0, 255), st.booleans()), max_size=5),
        min_size=1,
        max_size=5,
    )
)
def test_fleet_colours_match_each_drone_run_alone(spec):
    """The one-search evaluation over all drones equals each drone's own evaluation."""
    from showc.io.skyc_lights import colors_of_fleet

    slices = []
    for cmds in spec:
        prog = (
            b"".join(
                bytes([8 if fade else 4, g, 255 - g, g // 2]) + bytes(_vu(d)) for d, g, fade in cmds
            )
            + b"\x00"
        )
        slices.append(run_program(prog, horizon=10))
    times = np.linspace(0, 4, 41)
    fleet = colors_of_fleet(slices, times)
    for i, s in enumerate(slices):
        assert np.abs(fleet[:, i] - colors_from_slices(s, times)).max() <= 0.5 + 1e-9
