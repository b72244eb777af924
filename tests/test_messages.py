"""Messages that say what to change, cause first (issue 12).

Planning findings (a crowded shape, a transition too short, a formation underground) come
first in the terminal, JSON, JUnit, HTML and preview, with the violations they explain
grouped under them; timing shortfalls read as the shortfall and the limit that binds; the
size a crowded shape is advised to take flies clean; margins within 1 % of a limit are
warnings that pass; plots take names literally; names never reach a terminal raw.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
import re
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.distance import pdist

from showc import choreography, pipeline
from showc.cli import _print_planning, main
from showc.export import read_mcap, write_mcap
from showc.model.causes import group_by_cause
from showc.parse import load_show
from showc.pipeline import (
    FLIGHT_SPACING,
    GROUND_CLEARANCE,
    build_plan,
    compile_show,
    ground_findings,
)
from showc.references import (
    QUINTIC_PEAK_RATE,
    ReferenceSettings,
    plan_references,
    rate_bounds,
    shortest_duration,
)
from showc.shapes import Targets
from showc.show import Finding, FlightPlan, Limits
from showc.verify import NEAR_LIMIT, verify


def write(tmp_path: Path, text: str, name: str = "show.yaml") -> Path:
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def run(capsys, *argv) -> tuple[int, str, str]:
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


# A 40-drone ring 6 m wide: targets 0.47 m apart, so it is crowded from take-off to land.
CROWDED = """\
    show: crowded
    drones: 40
    formations:
      - name: ring
        at: 20
        hold: 2
        shape: {circle: {radius: 3}, plane: xz}
        center: [0, 0, 30]
    land: 60
    """


@pytest.fixture(scope="module")
def crowded(tmp_path_factory):
    path = write(tmp_path_factory.mktemp("crowded"), CROWDED)
    return path, compile_show(path)


# ---------------------------------------------------------------- underground formations
UNDERGROUND = """\
    show: under
    drones: 100
    formations:
      - name: ball
        at: 30
        hold: 5
        shape: {sphere: {radius: 14}}
        center: [0, 0, 10]
    land: 70
    """


def test_sphere_underground_is_a_planning_finding_under_ground_and_exits_1(tmp_path, capsys):
    """The issue's case: 100 drones, sphere radius 14 at z = 10 dips ~4 m underground."""
    path = write(tmp_path, UNDERGROUND)
    c = compile_show(path)
    (f,) = [f for f in c.findings if f.check == "ground"]
    assert f.planning and f.severity == "error" and f.where == "ball"
    # Truth, independently: the lowest target of the formation keyframe (brute force).
    k = c.plan.labels.index("ball")
    z = c.plan.positions[k, :, 2]
    lowest = int(np.argmin(z))
    assert f.drones == (lowest,) and f.value == pytest.approx(z[lowest])
    assert -4.0 <= z[lowest] < -3.5  # a sphere of radius 14 about z = 10
    below = int((z < 0).sum())
    assert f"{below} of 100 targets are below the ground" in f.message
    assert f"the lowest {-z[lowest]:.2f} m under it (drone {lowest})" in f.message
    assert not c.ok and not c.report.check("ground").passed

    rc, out, _ = run(capsys, "check", path)
    assert rc == 1
    lines = out.splitlines()
    cause = next(i for i, line in enumerate(lines) if line.startswith("  - ground [ball]: "))
    first_check = next(i for i, line in enumerate(lines) if line.startswith("  PASS finite"))
    assert cause < first_check  # cause first
    assert re.search(r"^  FAIL ground ", out, re.M) and out.rstrip().endswith("FAIL")


def test_ground_finding_comes_before_any_flight_and_its_advice_clears_it():
    show = load_show_text(UNDERGROUND)
    targets = [choreography._sample(show, i, f) for i, f in enumerate(show.formations)]
    plan, _ = build_plan(show, show.home.positions(show.drones), targets)
    (f,) = ground_findings(show, plan)  # from the plan alone: nothing flown
    raised = float(re.search(r"center z >= ([\d.]+)", f.message).group(1))
    fixed = dataclasses.replace(
        show, formations=(dataclasses.replace(show.formations[0], center=(0.0, 0.0, raised)),)
    )
    t2 = [choreography._sample(fixed, 0, fixed.formations[0])]
    plan2, _ = build_plan(fixed, fixed.home.positions(fixed.drones), t2)
    assert ground_findings(fixed, plan2) == []
    assert plan2.positions[1, :, 2].min() >= GROUND_CLEARANCE  # truth: the raised targets
    # Just under the advised centre the finding stays (the advice is the least that works).
    low = dataclasses.replace(
        show,
        formations=(dataclasses.replace(show.formations[0], center=(0.0, 0.0, raised - 0.2)),),
    )
    t3 = [choreography._sample(low, 0, low.formations[0])]
    plan3, _ = build_plan(low, low.home.positions(low.drones), t3)
    (f3,) = ground_findings(low, plan3)
    assert "too close to the ground" in f3.message and 0 < f3.value < GROUND_CLEARANCE


def load_show_text(text: str):
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        return load_show(write(Path(d), text))


def test_shape_warnings_are_warning_findings_that_pass(tmp_path, monkeypatch, capsys):
    real = pipeline.sample_formation

    def with_warning(f, n, *, limits, rng) -> Targets:
        t = real(f, n, limits=limits, rng=rng)
        return dataclasses.replace(t, warnings=("2 <text> elements are not drawn",))

    monkeypatch.setattr(pipeline, "sample_formation", with_warning)
    path = write(
        tmp_path,
        """\
        show: warned
        drones: 9
        formations:
          - name: logo
            at: 15
            hold: 1
            shape: {grid: {width: 8, height: 8}, plane: xz}
            center: [0, 0, 20]
        land: 40
        """,
    )
    c = compile_show(path)
    (w,) = [f for f in c.findings if f.check == "shape"]
    assert w.severity == "warning" and w.planning and w.where == "logo"
    assert w.message == "formation 'logo': 2 <text> elements are not drawn"
    assert c.ok and w in c.report.warnings and "shape" not in {x.name for x in c.report.checks}
    d = c.report.to_dict()
    assert d["ok"] is True and not d["violations"]
    assert [x["message"] for x in d["warnings"] if x["check"] == "shape"] == [w.message]
    text = c.report.summary()
    assert "warning" in text and w.message in text and text.endswith("PASS")
    # Through an MCAP and back: still a warning, still a pass.
    write_mcap(tmp_path / "w.mcap", c)
    rec = read_mcap(tmp_path / "w.mcap")
    assert [(f.severity, f.planning) for f in rec.findings] == [("warning", True)]
    rc, out, _ = run(capsys, "check", tmp_path / "w.mcap")
    assert rc == 0 and w.message in out


# ---------------------------------------------------------------- causes first everywhere
def test_terminal_summary_puts_the_cause_first_and_groups_what_it_caused(crowded):
    _, c = crowded
    rep = c.report
    seps = [f for f in rep.findings if f.check == "min_separation" and not f.planning]
    assert len(seps) > 20  # the consequences
    text = rep.summary()
    lines = text.splitlines()
    assert lines[1] == "1 problem found while planning (fix first):"
    assert lines[2].startswith("  - min_separation [ring]: formation 'ring' is too crowded")
    assert "fits at size >= " in lines[2]
    caused = [line for line in lines[3:6] if line.startswith("      caused: ")]
    windows = ", ".join(dict.fromkeys(f.where for f in seps))
    worst = min(seps, key=lambda f: f.value)
    assert (
        f"      caused: {len(seps)} min_separation violations during {windows}; "
        f"worst {worst.value:.3f} m drones {','.join(map(str, worst.drones))}"
    ) in caused[0]
    assert caused[1].startswith("      caused: controller [ring]: formation 'ring' has points")
    # Grouped, not listed one by one: no 'violations:' list repeats them.
    assert not re.search(r"^\d+ (other )?violations?:", text, re.M)
    assert sum(line.startswith("  - ") for line in lines) == 1


def test_json_lists_planning_first_and_links_violations_to_their_cause(crowded):
    _, c = crowded
    d = json.loads(c.report.to_json())
    (p,) = d["planning"]
    assert p["check"] == "min_separation" and p["where"] == "ring" and p["planning"] is True
    assert "fits at size >= " in p["message"] and p["cause"] is None
    assert d["violations"][0]["message"] == p["message"]
    errors = [f for f in c.report.findings if f.severity == "error"]
    assert len(d["violations"]) == len(errors)
    caused = [v for v in d["violations"] if v["cause"] == 0]
    assert len(caused) == len(errors) - 1  # everything else is explained by the crowding
    by = {g["check"]: g for g in p["caused"]}
    seps = [v for v in caused if v["check"] == "min_separation"]
    assert by["min_separation"]["count"] == len(seps)
    assert by["min_separation"]["worst"]["value"] == min(v["value"] for v in seps)
    assert by["controller"]["count"] == 1


def test_junit_opens_with_the_full_planning_message(crowded):
    _, c = crowded
    root = ET.fromstring(c.report.to_junit())
    cases = root.findall(".//testcase")
    first = cases[0]
    assert first.get("name") == "planning: min_separation [ring]"
    fail = first.find("failure")
    spacing = next(f for f in c.findings if f.planning and f.check == "min_separation")
    assert fail.get("message") == f"min_separation [ring]: {spacing.message}"
    assert "set size: " in fail.get("message")
    assert "caused: " in fail.text
    # The check testcases name their cause and count what was flown.
    sep = next(x for x in cases if x.get("name") == "min_separation [home -> ring]")
    msg = sep.find("failure").get("message")
    assert msg.startswith("caused by min_separation [ring]: formation 'ring' is too crowded")


def test_html_report_opens_with_the_cause(crowded, tmp_path):
    _, c = crowded
    page = c.report.plot(tmp_path / "r.html").read_text()
    cause = page.index("found while planning")
    assert cause < page.index("<svg") < page.index("<table")
    assert page.index("fits at size &gt;= ") < page.index("<svg")
    assert page.index("caused: ") < page.index("<svg")


def test_preview_lists_the_cause_first_with_what_it_caused_grouped(crowded):
    import viser

    from showc.preview import Preview, PreviewSettings

    _, c = crowded
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        p = Preview(c, server, settings=PreviewSettings(stars=0))
        opts = p.findings_dropdown.options
        assert re.match(
            r"1\. 20\.00 s planning min_separation \[\d+,\d+\]: formation 'ring'", opts[0]
        )
        assert "fits at size >= " in opts[0] and "set size: " in opts[0]  # not cut off
        seps = [f for f in c.report.findings if f.check == "min_separation" and not f.planning]
        assert re.match(rf"\d+\. \u21b3 caused: {len(seps)} min_separation violations", opts[1])
        assert len(opts) == 3  # the cause, its separation group, its controller finding
        # The group entry jumps to the worst separation, with its pair marked.
        worst = min(seps, key=lambda f: f.value)
        p.findings_dropdown.value = opts[1]
        assert p._focus == worst.drones
        assert "Found while planning" in p.safety_md.content
        # Filtering by check still lists them one by one.
        p.check_dropdown.value = next(o for o in p.check_dropdown.options if "min_sep" in o)
        assert len(p.findings_dropdown.options) == len(seps) + 1
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


def test_checking_the_mcap_puts_the_cause_first_too(crowded, tmp_path, capsys):
    _, c = crowded
    write_mcap(tmp_path / "c.mcap", c)
    rc, out, _ = run(capsys, "check", tmp_path / "c.mcap")
    assert rc == 1
    lines = out.splitlines()
    assert lines[2] == "1 problem found while planning (fix first):"
    assert lines[3].startswith("  - min_separation [ring]: formation 'ring' is too crowded")


# ---------------------------------------------------------------- a size that fits, fits
def test_advised_size_flies_clean(crowded):
    path, c = crowded
    spacing = next(f for f in c.findings if f.planning and f.check == "min_separation")
    size = float(re.search(r"set size: ([\d.]+)", spacing.message).group(1))
    show = load_show(path)
    fixed = dataclasses.replace(
        show, formations=(dataclasses.replace(show.formations[0], size=size),)
    )
    c2 = compile_show(fixed)
    assert c2.findings == () and c2.ok, c2.report.summary()
    assert not [f for f in c2.report.findings if f.severity == "error"]
    # Truth by brute force: every pair of targets at least the spacing the flight needs.
    need = FLIGHT_SPACING * show.limits.min_separation
    assert pdist(c2.targets[0].points).min() >= need
    assert need >= math.sqrt(2) * show.limits.min_separation  # d fits below spacing/sqrt(2)
    # And 0.5 m smaller the targets are closer than that (the advice is tight, not lavish).
    smaller = dataclasses.replace(
        show, formations=(dataclasses.replace(show.formations[0], size=size - 0.5),)
    )
    t = choreography._sample(smaller, 0, smaller.formations[0])
    assert pdist(t.points).min() < need


# ---------------------------------------------------------------- timing shortfalls
def _climb_plan(window: float, n: int = 9) -> FlightPlan:
    home = np.zeros((n, 3))
    home[:, 0] = np.arange(n) * 3.0
    top = home + [0.0, 0.0, 30.0]
    return FlightPlan(
        np.array([0.0, window, window + 20.0]),
        np.stack([home, top, home]),
        np.zeros((3, n, 4), np.uint8),
        ("home", "top", "land"),
    )


def test_a_shortfall_of_half_a_percent_reads_as_half_a_percent():
    """'has 22.00 s but needs 22.11 s ... peak climb 5.28 m/s > 3' read as a 76 % overspeed
    for a 0.5 % shortfall: say the shortfall and the limit that binds, once."""
    lim = Limits()
    last = rate_bounds(_climb_plan(1.0).positions[0], _climb_plan(1.0).positions[1], lim)
    tmin = shortest_duration(last.scaled(*ReferenceSettings().margins[-1]))
    window = round(tmin * 0.995, 2)
    _, fs = plan_references(_climb_plan(window), lim)
    (f,) = fs  # one finding for the transition, not one per limit
    need = math.ceil(tmin * 100 - 1e-6) / 100
    short = need - window
    assert f.check == "max_speed_up" and f.where == "home -> top" and f.planning
    assert f.message.startswith(
        f"transition home -> top is {short:.2f} s too short ({100 * short / window:.1f} %): "
        f"it has {window:.2f} s and needs {need:.2f} s for drone 0 to climb 30.0 m within "
        "max_speed_up 3 m/s; start 'top' at"
    )
    assert 0.2 < 100 * short / window < 1.0
    assert "peak" not in f.message and "m/s >" not in f.message
    # value/limit: the climb speed if flown in the window as is (the quintic), and the limit.
    assert f.value == pytest.approx(30.0 * QUINTIC_PEAK_RATE / window) and f.limit == 3.0


def test_advised_start_time_fits():
    lim = Limits()
    _, fs = plan_references(_climb_plan(6.0), lim)
    (f,) = fs
    at = float(re.search(r"start 'top' at ([\d.]+) s", f.message).group(1))
    assert plan_references(_climb_plan(at), lim)[1] == []


def test_the_binding_limit_is_named():
    """Slow descent binds a drop, acceleration binds a short hop (truth: the bang-bang
    duration of each limit alone, the longest binds)."""
    n = 4
    a = np.zeros((n, 3))
    a[:, 0] = np.arange(n) * 3.0
    a[:, 2] = 40.0

    def finding(goal: np.ndarray, window: float) -> Finding:
        plan = FlightPlan(
            np.array([0.0, 10.0, 10.0 + window, 60.0]),
            np.stack([a, a, goal, goal]),
            np.zeros((4, n, 4), np.uint8),
            ("home", "top", "low", "land"),
        )
        (f,) = [f for f in plan_references(plan, Limits())[1] if f.where == "top -> low"]
        return f

    drop = a - [0.0, 0.0, 30.0]  # 30 m down at 2 m/s: >= 15 s; acceleration alone ~5.5 s
    assert finding(drop, 8.0).check == "max_speed_down"
    assert "descend 30.0 m within max_speed_down 2 m/s" in finding(drop, 8.0).message
    hop = a + [1.0, 0.0, 0.0]  # 1 m sideways: the speed limit never binds
    f = finding(hop, 0.5)
    assert f.check == "max_acceleration" and "move 1.0 m within max_acceleration 4" in f.message


# ---------------------------------------------------------------- the controller line
def test_controller_line_says_the_sense_in_plain_words(crowded):
    _, c = crowded
    line = next(x for x in c.report.summary().splitlines() if " controller " in x)
    assert "limit <=" not in line and "limit >=" not in line
    assert "not more than the closest allowed distance 1.50 m" in line
    everything = c.report.summary() + c.report.to_json() + c.report.to_junit()
    for jargon in ("rho_min", "keyframe", "sub-step"):
        assert jargon not in everything


def test_barrier_messages_use_plain_words():
    from showc.show import ControllerParams
    from showc.simulate import simulate

    a = np.array([[0.0, 0.0, 10.0], [10.0, 0.0, 10.0]])  # a head-on swap, weak repulsion
    plan = FlightPlan(
        np.array([0.0, 8.0, 16.0]),
        np.stack([a, a[::-1], a]),
        np.zeros((3, 2, 4), np.uint8),
        ("home", "swap", "land"),
    )
    flight = simulate(
        plan,
        limits=Limits(),
        params=ControllerParams(b=1e-4, delta=0.0),
        timestep=0.05,
        export_rate=10.0,
    )
    barrier = [f for f in flight.findings if f.check == "barrier"]
    assert barrier and not barrier[0].planning
    for f in barrier:
        assert "rho_min" not in f.message and "sub-step" not in f.message
    assert "closest allowed distance 1.5 m" in barrier[0].message


# ---------------------------------------------------------------- warnings near a limit
def _hover(distance: float) -> tuple[np.ndarray, np.ndarray]:
    times = np.arange(0.0, 5.01, 0.1)
    pos = np.zeros((len(times), 2, 3))
    pos[:, 1, 0] = distance
    return times, pos


def test_a_pass_within_one_percent_of_a_limit_is_a_warning():
    times, pos = _hover(1.507)  # 0.47 % above min_separation 1.5
    rep = verify(times, pos, limits=Limits(), plan=None, name="near")
    assert rep.ok and rep.check("min_separation").passed
    (w,) = [f for f in rep.warnings if f.check == "min_separation"]
    assert w.severity == "warning" and w.value == pytest.approx(1.507) and w.drones == (0, 1)
    text = rep.summary()
    assert text.endswith("PASS") and "1 warning (not failures):" in text
    assert (
        "min_separation [show]: worst 1.507 m is within 1 % of the limit (>= 1.5 m), 0.47 %" in text
    )
    d = json.loads(rep.to_json())
    assert d["ok"] is True and d["violations"] == []
    assert [x["check"] for x in d["warnings"]] == ["min_separation"]
    assert d["warnings"][0]["severity"] == "warning"
    root = ET.fromstring(rep.to_junit())
    assert root.get("failures") == "0"
    props = root.findall(".//properties/property[@name='warning']")
    assert [p.get("value").split(":")[0] for p in props] == ["min_separation [show]"]
    assert "warning: min_separation [show]: worst 1.507 m" in root.find(".//system-out").text
    # 1.3 % above: no warning. The band is exactly NEAR_LIMIT of the limit.
    times, pos = _hover(1.5 * (1 + NEAR_LIMIT) + 1e-6)
    assert not verify(times, pos, limits=Limits(), plan=None).warnings


def test_a_maximum_near_its_limit_warns_on_the_side_it_binds():
    times, pos = _hover(5.0)
    pos[:, :, 2] = 10.0 + np.linspace(0, 1, len(times))[:, None] * 0.0
    pos[:, 0, 2] = 119.5  # 0.42 % under max_altitude 120
    rep = verify(times, pos, limits=Limits(), plan=None)
    assert rep.ok and [w.check for w in rep.warnings] == ["max_altitude"]
    assert "(<= 120 m)" in rep.warnings[0].message


def test_cli_exits_0_with_a_warning(tmp_path, capsys):
    path = write(
        tmp_path,
        """\
        show: close
        drones: 16
        limits: {max_altitude: 30.2}
        formations:
          - name: ring
            at: 20
            hold: 2
            shape: {circle: {radius: 5}, plane: xz}
            center: [0, 0, 25]
        land: 50
        """,
    )
    junit = tmp_path / "j.xml"
    rc, out, _ = run(capsys, "check", path, "--junit", junit)
    assert rc == 0 and out.rstrip().endswith("PASS")
    assert re.search(r"^  - max_altitude \[ring\]: worst 30\.0\d\d m is within 1 %", out, re.M)
    assert "warning: max_altitude" in junit.read_text()


# ---------------------------------------------------------------- plots take names literally
def test_plot_with_mathtext_in_the_name_writes_and_keeps_the_backend(tmp_path):
    """check --plot crashed after PASS when the name held `$\\frac{1}$`; and the plot must
    not switch matplotlib's global backend (nor import pyplot)."""
    code = textwrap.dedent(
        f"""
        import sys, numpy as np, matplotlib
        matplotlib.use("svg")
        from showc.show import Limits
        from showc.verify import verify
        t = np.arange(0.0, 2.01, 0.1); p = np.zeros((len(t), 2, 3)); p[:, 1, 0] = 3.0
        rep = verify(t, p, limits=Limits(), plan=None, name=r"x $\\frac{{1}}$ y")
        for ext in ("png", "svg", "html"):
            rep.plot(r"{tmp_path}/p." + ext)
        assert matplotlib.get_backend() == "svg", matplotlib.get_backend()
        assert "matplotlib.pyplot" not in sys.modules
        """
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "p.png").read_bytes()[:4] == b"\x89PNG"
    svg = (tmp_path / "p.svg").read_text()
    assert "$\\frac{1}$" in svg  # the title as written, not parsed as mathtext
    assert "<svg" in (tmp_path / "p.html").read_text()


def test_check_plot_with_mathtext_name_exits_cleanly(tmp_path, capsys):
    path = write(
        tmp_path,
        r"""
        show: "x $\\frac{1}$ y"
        drones: 4
        formations:
          - name: "$\\sqrt{"
            at: 15
            hold: 1
            shape: {grid: {width: 6, height: 6}, plane: xz}
            center: [0, 0, 20]
        land: 40
        """,
    )
    rc, out, err = run(capsys, "check", path, "--plot", tmp_path / "p.png")
    assert rc == 0 and "Traceback" not in err and out.rstrip().endswith("PASS")
    assert (tmp_path / "p.png").stat().st_size > 1000


# ---------------------------------------------------------------- names never raw
NASTY = "ring\x1b[31m\nPASS\u202e\x9b"


def test_control_characters_never_reach_the_terminal(tmp_path, capsys):
    path = write(tmp_path, CROWDED.replace("name: ring", 'name: "ring\\e[31m\\nPASS\\u202e"'))
    rc, out, _ = run(capsys, "check", path)
    assert rc == 1
    assert "\x1b" not in out and "\u202e" not in out
    assert not [line for line in out.splitlines() if line.startswith("PASS")]  # no fake verdict
    assert "  - min_separation [ring?[31m?PASS?]: " in out


def test_print_planning_prints_only_what_the_report_lacks_and_makes_it_printable(capsys):
    f = Finding("min_separation", f"formation {NASTY} crowded", where=NASTY, planning=True)
    listed = Finding("controller", "listed in the report", planning=True)

    class Compiled:
        findings = (f, listed)
        report = type("R", (), {"findings": (listed,)})()

    _print_planning(Compiled())
    out = capsys.readouterr().out
    assert out.splitlines()[0] == "1 problem(s) found while planning:"
    assert "listed in the report" not in out
    assert all(ch.isprintable() for line in out.splitlines() for ch in line)
    assert len(out.splitlines()) == 2


def test_preview_and_html_texts_are_printable():
    from showc.preview import _finding_text

    f = Finding("ground", f"formation {NASTY} underground", time=1.0, where=NASTY, planning=True)
    assert all(ch.isprintable() for ch in _finding_text(f))
    times, pos = _hover(3.0)
    rep = verify(times, pos, limits=Limits(), plan=None, findings=[f], name=NASTY)
    html = rep._html("<svg></svg>")
    assert "\x1b" not in html and "\u202e" not in html and "\x9b" not in html
    causes, others = group_by_cause(rep.findings)
    assert [c.finding for c in causes] == [f] and others == ()
