"""Adversarial review of the integrated compiler: what real users and CI will throw at it.

Each test pins a finding of the red-team pass (docs in the module's report): bad input never
gives a traceback (exit 2, one line naming the file), no half-written output, determinism
across processes, a safety gate that tampered files cannot fool, and the semantics a show
designer expects. Bugs in modules owned by others are ``xfail(strict=True)`` with the fix
described in the reason.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from showc.cli import main
from showc.export import read_mcap, write_mcap
from showc.parse import load_show, parse_show
from showc.pipeline import compile_show
from showc.show import FlightPlan, InputError, Limits
from showc.simulate import SimSettings, simulate

ROOT = Path(__file__).resolve().parents[1]
SHOWS = ROOT / "shows"
DATA = ROOT / "tests" / "data" / "shapes"

TINY = textwrap.dedent(
    """\
    show: tiny
    drones: 4
    home: {spacing: 3.0}
    formations:
      - name: a
        at: 10.0
        hold: 1.0
        shape: {circle: {radius: 5}}
        center: [0, 0, 10]
        color: "#ff2000"
    land: 25.0
    """
)


def run_cli(capsys, *args: str) -> tuple[int, str, str]:
    """``showc ARGS`` in-process: any exception escaping ``main`` is a traceback (test error)."""
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def write_show(folder: Path, text: str, name: str = "show.yaml") -> Path:
    p = folder / name
    p.write_text(text)
    return p


def one_error_line(err: str, file: str) -> str:
    """The CLI's stderr for invalid input: exactly one line that names the file."""
    lines = [ln for ln in err.splitlines() if ln.strip() and "Warning" not in ln]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert file in lines[0], lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def hello_mcap(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("hello") / "hello.mcap"
    write_mcap(out, compile_show(SHOWS / "hello.yaml"))
    return out


@pytest.fixture(scope="module")
def hello(hello_mcap):
    return read_mcap(hello_mcap)


# =========================================================================== 1. bad input


@pytest.mark.parametrize(
    ("old", "new", "says"),
    [
        ("land: 25.0", "land: 1e300", "less than or equal to 100000"),  # was ValueError in simulate
        ("home: {spacing: 3.0}", "home: {spacing: 3.0}\ntimestep: 1.0e-300", "control steps"),
        ("drones: 4", "drones: -4", "drones"),
        ("at: 10.0", "at: .nan", "finite"),
        ("radius: 5", "radius: -5", "radius"),
        ("center: [0, 0, 10]", "center: [0, 0]", "too few items"),
        ("formations:", "formations: []\nx:", "unknown key"),
    ],
)
def test_bad_values_exit_2_with_one_line(tmp_path, capsys, old, new, says):
    show = write_show(tmp_path, TINY.replace(old, new))
    rc, _, err = run_cli(capsys, "compile", show, "-o", tmp_path / "out.mcap")
    assert rc == 2
    assert says in one_error_line(err, "") or says in err
    assert not (tmp_path / "out.mcap").exists()


def test_a_show_too_big_for_memory_is_refused_before_allocating():
    show = parse_show(TINY)
    plan = FlightPlan(
        times=np.array([0.0, 10.0]),
        positions=np.zeros((2, 4, 3)),
        colors=np.zeros((2, 4, 4), np.uint8),
        labels=("home", "land"),
    )
    with pytest.raises(InputError, match="GiB of positions"):
        simulate(
            plan,
            limits=show.limits,
            params=show.controller,
            timestep=0.05,
            export_rate=10.0,
            settings=SimSettings(max_position_bytes=1000),
        )


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("center: [0, 0, 10]", "center: [1.0e300, 0, 10]"),  # was ZeroDivisionError
        ("home: {spacing: 3.0}", "home: {spacing: 3.0, origin: [1.0e300, 0, 0]}"),
        ("home: {spacing: 3.0}", "home: {spacing: 3.0}\nlimits: {min_separation: 1.0e300}"),
    ],
)
def test_absurd_numbers_are_input_errors(tmp_path, capsys, old, new):
    """Overflowing coordinates / limits are refused at parse time (beyond 100 km)."""
    show = write_show(tmp_path, TINY.replace(old, new))
    with np.errstate(all="ignore"):
        rc, out, err = run_cli(capsys, "check", show)
    assert rc == 2, err
    assert "less than or equal to 100000" in one_error_line(err, str(show))


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("radius: 5", "radius: 1.0e300"),  # assign: 'cost matrix is infeasible'
        ("home: {spacing: 3.0}", "home: {spacing: 1.0e300}"),  # same
        ("radius: 5", "radius: 999999999999999999999999999999999999999999"),  # SVD no converge
    ],
)
def test_huge_lengths_are_input_errors(tmp_path, capsys, old, new):
    show = write_show(tmp_path, TINY.replace(old, new))
    with np.errstate(all="ignore"):
        rc, _, err = run_cli(capsys, "check", show)
    assert rc == 2
    one_error_line(err, str(show))


def test_integer_key_in_shape(tmp_path, capsys):
    show = write_show(
        tmp_path, TINY.replace("{circle: {radius: 5}}", "{circle: {radius: 5}, 3: 4}")
    )
    rc, _, err = run_cli(capsys, "check", show)
    assert rc == 2
    one_error_line(err, str(show))


@pytest.mark.parametrize(
    "junk",
    [
        "junk: " + "[" * 1200 + "]" * 1200,  # deeply nested
        "junk: " + "{a: " * 1200 + "1" + "}" * 1200,
    ],
)
def test_deeply_nested_yaml(tmp_path, junk):
    show = write_show(tmp_path, TINY + junk + "\n")
    with pytest.raises(InputError):
        load_show(show)


def test_recursive_alias(tmp_path):
    show = write_show(tmp_path, "&r {show: *r}\n")
    with pytest.raises(InputError):
        load_show(show)


def test_billion_laughs(tmp_path):
    bomb = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
    prev = "a"
    for c in "bcdefgh":  # 9^8 = 43 M nodes once expanded
        bomb += f"{c}: &{c} [" + ",".join([f"*{prev}"] * 9) + "]\n"
        prev = c
    show = write_show(tmp_path, bomb + TINY)
    start = time.monotonic()
    try:
        p = subprocess.run(
            [sys.executable, "-m", "showc.cli", "check", str(show)],
            capture_output=True,
            text=True,
            timeout=4,
            cwd=ROOT,
        )
    except subprocess.TimeoutExpired:
        pytest.fail("showc check hangs on a YAML alias bomb")
    assert p.returncode == 2 and time.monotonic() - start < 4
    one_error_line(p.stderr, str(show))


def test_show_path_that_is_a_directory(tmp_path, capsys):
    (tmp_path / "show.yaml").mkdir()
    rc, _, err = run_cli(capsys, "compile", tmp_path / "show.yaml")
    assert rc == 2
    assert "not a file" in one_error_line(err, "show.yaml")


def test_symlinked_asset_that_escapes_the_folder(tmp_path, capsys):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "star.svg").write_bytes((SHOWS / "logo.svg").read_bytes())
    show_dir = tmp_path / "show"
    show_dir.mkdir()
    (show_dir / "logo.svg").symlink_to(outside / "star.svg")
    show = write_show(
        show_dir,
        TINY.replace("{circle: {radius: 5}}", "{svg: logo.svg}").replace(
            "center:", "size: 10\n    center:"
        ),
    )
    rc, _, err = run_cli(capsys, "check", show)
    assert rc == 2
    assert "leaves the show file's folder" in one_error_line(err, str(show))


@pytest.mark.parametrize(
    ("asset", "data", "says"),
    [
        ("a.svg", b"", "not a valid SVG"),
        ("a.svg", bytes(range(256)) * 8, "binary"),
        ("a.svg", b"<svg xmlns='http://www.w3.org/2000/svg'><path d='M 1 1'/></svg>", ""),
        ("a.stl", b"", "empty"),
        ("a.glb", b"glTF" + os.urandom(100), "cannot read mesh"),
        ("a.ply", b"ply\nformat ascii 1.0\nelement vertex 99999999999\nend_header\n", ""),
    ],
)
def test_garbage_assets(tmp_path, capsys, asset, data, says):
    (tmp_path / asset).write_bytes(data)
    kind = "svg" if asset.endswith(".svg") else "mesh"
    show = write_show(
        tmp_path,
        TINY.replace("{circle: {radius: 5}}", f"{{{kind}: {asset}}}").replace(
            "center:", "size: 10\n    center:"
        ),
    )
    rc, _, err = run_cli(capsys, "check", show)
    assert rc == 2
    assert says in one_error_line(err, str(show))


# --------------------------------------------------------------------------- output paths


def test_output_onto_the_show_file_is_refused(tmp_path, capsys):
    """`showc compile show.yaml -o show.yaml` used to replace the user's show with the MCAP."""
    show = write_show(tmp_path, TINY)
    rc, _, err = run_cli(capsys, "compile", show, "-o", show)
    assert rc == 2
    assert "refusing to overwrite" in one_error_line(err, str(show))
    assert show.read_text() == TINY


def test_default_output_of_a_show_named_mcap_is_refused(tmp_path, capsys):
    """A show file called x.mcap: the default output (same stem, .mcap) is the input itself."""
    show = write_show(tmp_path, TINY, name="show.mcap")
    rc, _, err = run_cli(capsys, "compile", show)
    assert rc == 2
    assert show.read_text() == TINY


def test_output_onto_an_asset_is_refused(tmp_path, capsys):
    svg = tmp_path / "logo.svg"
    svg.write_bytes((SHOWS / "logo.svg").read_bytes())
    text = TINY.replace("{circle: {radius: 5}}", "{svg: logo.svg}").replace(
        "center:", "size: 20\n    center:"
    )
    show = write_show(tmp_path, text)
    rc, _, err = run_cli(capsys, "compile", show, "-o", svg)
    assert rc == 2
    assert svg.read_bytes() == (SHOWS / "logo.svg").read_bytes()


@pytest.mark.parametrize("target", ["is_dir", "missing_dir/out.mcap"])
def test_unwritable_output_paths(tmp_path, capsys, target):
    show = write_show(tmp_path, TINY)
    (tmp_path / "is_dir").mkdir()
    rc, _, err = run_cli(capsys, "compile", show, "-o", tmp_path / target)
    assert rc == 2
    one_error_line(err, target.split("/")[0])
    assert (tmp_path / "is_dir").is_dir() and not list((tmp_path / "is_dir").iterdir())
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_output_onto_a_device_or_fifo_is_refused(tmp_path, capsys):
    """`-o /dev/null` (a CI habit) as root used to *replace /dev/null* with the MCAP: the
    atomic rename swaps out whatever is at the path. A FIFO stands in for the device here."""
    show = write_show(tmp_path, TINY)
    fifo = tmp_path / "null"
    os.mkfifo(fifo)
    rc, _, err = run_cli(capsys, "compile", show, "-o", fifo)
    assert rc == 2
    assert "not a regular file" in one_error_line(err, "null")
    assert fifo.is_fifo()


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--port", "99999"], "--port must be 0-65535"),
        (["--port", "-1"], "--port must be 0-65535"),
        (["--host", "no-such-host.invalid"], "cannot serve on --host"),
        (["--host", "192.0.2.1"], "cannot serve on --host"),  # TEST-NET: not this machine
    ],
)
def test_preview_bad_address_exits_2_instead_of_hanging(capsys, hello_mcap, args, says):
    """viser binds in a thread: a bad port printed a traceback there and `serve` waited
    forever; an address not on this machine hung silently."""
    rc, _, err = run_cli(capsys, "preview", hello_mcap, *args)
    assert rc == 2
    assert says in one_error_line(err, "")


@pytest.mark.parametrize("flag", ["--junit", "--plot"])
def test_check_report_into_a_directory(tmp_path, capsys, flag):
    show = write_show(tmp_path, TINY)
    (tmp_path / "r.xml").mkdir()
    rc, _, err = run_cli(capsys, "check", show, flag, tmp_path / "r.xml")
    assert rc == 2
    one_error_line(err, "r.xml")


# --------------------------------------------------------------------------- corrupted MCAPs


def _damaged(hello_mcap: Path, tmp_path: Path) -> list[Path]:
    data = hello_mcap.read_bytes()
    rng = np.random.default_rng(7)
    out = []
    for i, cut in enumerate([0, 7, 8, 100, len(data) // 2, len(data) - 9, len(data) - 1]):
        p = tmp_path / f"cut{i}.mcap"
        p.write_bytes(data[:cut])
        out.append(p)
    for i, at in enumerate(rng.integers(0, len(data), 12)):
        b = bytearray(data)
        b[int(at)] ^= 1 << int(rng.integers(0, 8))
        p = tmp_path / f"flip{i}.mcap"
        p.write_bytes(bytes(b))
        out.append(p)
    p = tmp_path / "noise.mcap"
    p.write_bytes(b"\x89MCAP0\r\n" + rng.bytes(5000) + b"\x89MCAP0\r\n")
    out.append(p)
    (tmp_path / "dir.mcap").mkdir()
    out.append(tmp_path / "dir.mcap")
    return out


@pytest.mark.parametrize("command", ["check", "preview", "export"])
def test_corrupted_mcaps_exit_2_in_one_line(tmp_path, capsys, hello_mcap, command):
    for p in _damaged(hello_mcap, tmp_path):
        extra = ["--npz", str(tmp_path / "x.npz")] if command == "export" else []
        rc, _, err = run_cli(capsys, command, p, *extra)
        assert rc == 2, p.name
        one_error_line(err, p.name)
    assert not (tmp_path / "x.npz").exists()


# =========================================================================== 2. no half output


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time of process ``pid`` so far, s (Linux /proc; 0 if unreadable)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def test_ctrl_c_during_compile_leaves_no_file_and_keeps_the_old_one(tmp_path):
    out = tmp_path / "hello.mcap"
    out.write_bytes(b"previous output")
    slow = tmp_path / "slow.yaml"  # hello with 10x the control steps: ~4 s of CPU in the pipeline
    slow.write_text((SHOWS / "hello.yaml").read_text().replace("timestep: 0.05", "timestep: 0.005"))
    p = subprocess.Popen(
        [sys.executable, "-m", "showc.cli", "compile", str(slow), "-o", str(out)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # a background CI job may ignore SIGINT; a user's terminal does not
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    # Inside the pipeline: the imports take about 1.5 s of CPU. Wait on the child's CPU time,
    # not the wall clock, so that a loaded machine does not interrupt it during the imports.
    deadline = time.monotonic() + 120
    while _cpu_seconds(p.pid) < 2.5 and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert "Traceback" not in err
    assert out.read_bytes() == b"previous output"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["hello.mcap", "slow.yaml"]


def test_ctrl_c_while_writing_keeps_the_old_file(tmp_path, hello):
    out = tmp_path / "x.mcap"
    out.write_bytes(b"old")

    def interrupt(frac: float) -> None:
        if frac > 0.3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_mcap(out, hello, progress=interrupt)
    assert out.read_bytes() == b"old"
    assert [x.name for x in tmp_path.iterdir()] == ["x.mcap"]


def test_ctrl_c_inside_ipopt_is_not_swallowed():
    """CasADi catches the KeyboardInterrupt of a Ctrl-C during an ipopt solve and ends it as
    'NonIpopt_Exception_Thrown': the profile designer took that for an infeasible profile
    and compiled on (seen: exit 0 and the old output replaced after Ctrl-C)."""
    from showc.references import _interrupts_kept

    # As in a terminal: a background job (CI, `cmd &`) may start with SIGINT ignored.
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        _ipopt_interrupt(_interrupts_kept)
    finally:
        signal.signal(signal.SIGINT, before)


def _ipopt_interrupt(_interrupts_kept) -> None:
    with pytest.raises(KeyboardInterrupt), _interrupts_kept():
        try:  # what CasADi does with the interrupt
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    with _interrupts_kept():  # no signal: nothing raised
        pass


def test_invalid_show_leaves_the_previous_output(tmp_path, capsys):
    out = tmp_path / "show.mcap"
    out.write_bytes(b"old")
    show = write_show(tmp_path, TINY.replace("drones: 4", "drones: four"))
    rc, _, _ = run_cli(capsys, "compile", show)
    assert rc == 2 and out.read_bytes() == b"old"


# =========================================================================== 3. determinism

_DET = textwrap.dedent(
    """\
    import sys
    from pathlib import Path
    from showc.cli import main
    out = Path(sys.argv[1])
    for s in ("hello", "logo", "rocket"):
        main(["compile", f"shows/{s}.yaml", "-o", str(out / f"{s}.mcap"), "-q"])
        sys.stdout = open(out / f"{s}.json", "w")
        main(["check", str(out / f"{s}.mcap"), "--json", "--junit", str(out / f"{s}.xml")])
        sys.stdout.close()
        sys.stdout = sys.__stdout__
    """
)


def test_every_bundled_show_is_byte_identical_across_processes(tmp_path):
    runs = []
    for i, hashseed in enumerate(["1", "2"]):
        d = tmp_path / f"run{i}"
        d.mkdir()
        env = {**os.environ, "PYTHONHASHSEED": hashseed}
        subprocess.run(
            [sys.executable, "-c", _DET, str(d)], cwd=ROOT, env=env, check=True, timeout=300
        )
        runs.append(d)
    names = sorted(p.name for p in runs[0].iterdir())
    assert len(names) == 9
    for name in names:
        a, b = (runs[0] / name).read_bytes(), (runs[1] / name).read_bytes()
        if name.endswith((".json", ".xml")):  # they name the file: make the folders equal
            b = b.replace(b"run1", b"run0")
        assert a == b, name
    assert json.loads((runs[0] / "hello.json").read_text())["ok"] is True


# =========================================================================== 4. the gate


def _check_mcap(capsys, tmp_path: Path, rec) -> tuple[int, dict, str]:
    p = tmp_path / "tampered.mcap"
    write_mcap(p, rec)
    rc, out, err = run_cli(capsys, "check", p, "--json")
    return rc, (json.loads(out) if out.strip() else {}), err


def _violations(doc: dict, check: str) -> list[dict]:
    return [v for v in doc["violations"] if v["check"] == check]


def test_planted_crossing_between_samples_is_caught(tmp_path, capsys, hello):
    """Two drones swap places within one frame interval: both samples are far apart, the
    straight segments cross. The gate must name the pair and the interval."""
    P = hello.positions.copy()
    k = 250  # t = 25 s, mid-transition
    i, j = 0, 1
    d = float(np.linalg.norm(P[k, i] - P[k, j]))
    assert d > 2 * hello.limits.min_separation  # far apart at the samples
    P[k + 1 :, [i, j]] = P[k + 1 :, [j, i]]  # exchange them from frame k+1 on
    rc, doc, _ = _check_mcap(capsys, tmp_path, replace(hello, positions=P))
    assert rc == 1 and doc["ok"] is False
    sep = _violations(doc, "min_separation")
    assert any(
        set(v["drones"]) == {i, j} and v["start"] >= 25.0 - 1e-6 and v["end"] <= 25.1 + 1e-6
        for v in sep
    ), sep


def test_planted_slow_drift_into_a_neighbour_is_caught(tmp_path, capsys, hello):
    """A drone drifts gently into its neighbour while holding (no speed limit broken)."""
    P = hello.positions.astype(np.float64)
    k0, k1 = 210, 230  # the ring hold, 21-23 s
    i = 0
    j = int(np.argsort(np.linalg.norm(P[k0] - P[k0, i], axis=1))[1])
    w = np.clip((np.arange(len(P)) - k0) / (k1 - k0), 0, 1)[:, None]
    w = np.minimum(w, np.clip((260 - np.arange(len(P))) / (260 - k1), 0, 1)[:, None])
    P[:, i] = P[:, i] + w * 0.8 * (P[:, j] - P[:, i])
    rc, doc, _ = _check_mcap(capsys, tmp_path, replace(hello, positions=P.astype(np.float32)))
    assert rc == 1
    sep = _violations(doc, "min_separation")
    assert sep and all(set(v["drones"]) == {i, j} for v in sep)
    assert min(v["start"] for v in sep) > 21.0 and max(v["end"] for v in sep) < 26.0


def test_a_drone_above_the_ceiling_and_a_missed_landing(tmp_path, capsys, hello):
    P = hello.positions.copy()
    top = float(P[:, :, 2].max())
    P[300:310, 7, 2] = top + 2.0  # drone 7 two metres above everyone else at 30-31 s
    P[-1, 9, 0] += 0.5  # drone 9 half a metre off its slot at land
    lim = replace(hello.limits, max_altitude=top + 1.0)
    rc, doc, _ = _check_mcap(capsys, tmp_path, replace(hello, positions=P, limits=lim))
    assert rc == 1
    assert {7} <= {d for v in _violations(doc, "max_altitude") for d in v["drones"]}
    land = _violations(doc, "land")
    assert [v["drones"] for v in land] == [[9]]


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("min_separation", float("nan")),
        ("min_separation", 0.0),
        ("min_separation", -1.0),
        ("max_speed_xy", float("inf")),
        ("max_acceleration", float("nan")),
        ("arrival_tolerance", float("nan")),
    ],
)
def test_limits_that_switch_a_check_off_are_invalid(tmp_path, capsys, hello, name, value):
    """NaN compares false with everything: a NaN (or zero, negative, infinite) limit in a
    tampered MCAP used to turn its check into a silent PASS. Now: invalid input."""
    P = hello.positions.copy()
    P[300, 5] = P[300, 6] + np.float32(0.3)  # a collision
    rc, _, err = _check_mcap(
        capsys, tmp_path, replace(hello, positions=P, limits=replace(hello.limits, **{name: value}))
    )
    assert rc == 2
    assert f"limits.{name}" in one_error_line(err, "tampered.mcap")


def test_loosened_but_valid_limits_are_the_files_contract(tmp_path, capsys, hello):
    """Issue 2: for an MCAP the limits come from the file's own metadata. A file whose
    min_separation was loosened to 0.25 m is judged by 0.25 m (documented); the gate that
    cannot be loosened is `showc check SHOW.yaml`, whose limits are in the reviewed source."""
    real = json.loads(hello.metadata["min_separation"])  # 1.73 m for hello
    P = hello.positions.copy()
    P[300, 5] = P[300, 6] + np.float32(0.3)  # a 0.3 m near miss...
    rec = replace(hello, positions=P, limits=replace(hello.limits, min_separation=0.25))
    rc, doc, _ = _check_mcap(capsys, tmp_path, rec)
    assert doc["limits"]["min_separation"] == 0.25
    sep = next(c for c in doc["checks"] if c["name"] == "min_separation")
    assert sep["passed"] and sep["value"] == pytest.approx(0.3, abs=0.01)  # ...allowed by it
    assert rc == 1  # the teleport still breaks the (unchanged) speed limits
    assert real > 1.5


@pytest.mark.parametrize("cut", ["formations", "nan", "late"])
def test_a_tampered_flight_plan_cannot_skip_the_schedule(tmp_path, capsys, hello, cut):
    """Dropping formations and the land keyframe from the embedded plan used to skip the
    arrival/hold/land checks (exit 0 for a show that never lands)."""
    pl = hello.plan
    if cut == "formations":
        plan = FlightPlan(pl.times[:2], pl.positions[:2], pl.colors[:2], pl.labels[:2])
    elif cut == "nan":
        plan = replace(pl, positions=pl.positions * np.nan)
    else:
        plan = replace(pl, times=pl.times * 2)
    rc, _, err = _check_mcap(capsys, tmp_path, replace(hello, plan=plan))
    assert rc == 2
    assert "flight plan" in one_error_line(err, "tampered.mcap")


def test_landing_is_judged_against_the_home_grid_not_the_plans_last_keyframe(
    tmp_path, capsys, hello
):
    """Rewrite the plan's land keyframe to where the drones were made to end up: `land`
    still fails, because it checks the home grid (keyframe 0)."""
    P = hello.positions.copy()
    ramp = np.clip((np.arange(len(P)) - 900) / 50, 0, 1).astype(np.float32)
    P[:, 3, 0] += 2.0 * ramp  # drone 3 drifts 2 m east over the last 5 s
    kp = hello.plan.positions.copy()
    kp[-1, 3] = P[-1, 3]
    rc, doc, _ = _check_mcap(
        capsys, tmp_path, replace(hello, positions=P, plan=replace(hello.plan, positions=kp))
    )
    assert rc == 1
    assert [v["drones"] for v in _violations(doc, "land")] == [[3]]


# =========================================================================== 5. semantics


def test_xz_drawing_is_not_mirrored_for_the_audience(tmp_path):
    """ell.svg: a vertical bar on the left, its foot at the bottom pointing right. Seen from
    -y looking +y (x to the right, z up) the bar must be on the left and the foot low."""
    (tmp_path / "ell.svg").write_bytes((DATA / "ell.svg").read_bytes())
    text = TINY.replace("drones: 4", "drones: 40").replace(
        "{circle: {radius: 5}}", "{svg: ell.svg, mode: fill, plane: xz}"
    )
    text = text.replace("center: [0, 0, 10]", "size: 30\n    center: [0, 0, 20]")
    text = text.replace('    color: "#ff2000"\n', "")
    c = compile_show(write_show(tmp_path, text))
    pts = c.plan.positions[c.plan.labels.index("a")]
    x, y, z = pts.T
    assert np.allclose(y, 0.0, atol=1e-6)
    top = z > np.median(z) + 5  # the upper part is only the bar
    low = z < z.min() + 4  # the foot
    assert x[top].max() < x.min() + 0.4 * np.ptp(x)  # bar on the left (west)
    assert x[low].max() > x.min() + 0.8 * np.ptp(x)  # foot reaches the right (east)
    assert z.max() - z.min() == pytest.approx(30.0, rel=0.1)  # upright: 100 tall, 60 wide
    # and the preview's audience camera sees it that way round: screen-right is +x
    from showc.preview import audience_camera

    eye, look = audience_camera(pts.min(axis=0), pts.max(axis=0), math.radians(50))
    forward = (look - eye) / np.linalg.norm(look - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    sx = (pts - eye) @ right
    assert eye[1] < pts[:, 1].min()  # south of the show
    assert sx[top].max() < sx[low].max()  # bar left of the foot's tip on screen


def test_mcap_colours_positions_and_schedule_match_the_show(hello):
    show = load_show(SHOWS / "hello.yaml")
    t, P, C = hello.times, hello.positions, hello.colors
    home = show.home.positions(show.drones)
    # on the ground at t = 0 and at land, every drone on a distinct home slot
    assert np.allclose(P[0], home, atol=1e-5)
    final = P[-1].astype(np.float64)
    d = np.linalg.norm(final[:, None] - home[None], axis=2)
    assert np.all(d.min(axis=1) < 0.05) and len(set(d.argmin(axis=1))) == show.drones
    assert t[-1] == pytest.approx(show.land)
    for f in show.formations:
        k0 = int(np.argmin(np.abs(t - f.at)))
        k1 = int(np.argmin(np.abs(t - f.end)))
        assert t[k0] == pytest.approx(f.at, abs=1e-9)
        # the formation colour at `at` and through the hold
        assert np.all(C[k0 : k1 + 1, :, :3] == np.asarray(f.color, np.uint8)), f.name
        assert np.all(C[k0 : k1 + 1, :, 3] == 255)
        # `hold` holds: nobody moves more than the arrival tolerance during it
        drift = np.linalg.norm(P[k0 : k1 + 1] - P[k0], axis=2).max()
        assert drift <= show.limits.arrival_tolerance, (f.name, drift)
        # reached: the sampled centre is the formation's centre
        lo, hi = P[k0].min(axis=0), P[k0].max(axis=0)
        assert np.allclose((lo + hi) / 2, f.center, atol=0.5), f.name


def test_home_origin_is_respected(tmp_path):
    text = TINY.replace("home: {spacing: 3.0}", "home: {spacing: 3.0, origin: [40, -25, 0]}")
    text = text.replace("center: [0, 0, 10]", "center: [40, -25, 10]")
    c = compile_show(write_show(tmp_path, text))
    assert c.ok, c.report.summary()
    for k in (0, -1):
        q = c.positions[k].astype(np.float64)
        assert np.allclose(q.mean(axis=0), [40, -25, 0], atol=0.01)
        assert np.allclose(q[:, 2], 0.0, atol=0.01)


def test_verify_refuses_nan_limits_from_python():
    times = np.arange(3) * 0.1
    P = np.zeros((3, 2, 3))
    P[:, 1, 0] = 0.1  # a collision
    with pytest.raises(InputError, match="min_separation"):
        from showc.verify import verify

        verify(times, P, limits=Limits(min_separation=float("nan")), plan=None)


def test_control_characters_in_names_keep_the_junit_report_valid(tmp_path, capsys):
    """YAML allows "\\x07" in a name, XML 1.0 does not: the JUnit merge raised ParseError."""
    import xml.etree.ElementTree as ET

    text = TINY.replace("name: a", 'name: "a\\x07b]]>"').replace("show: tiny", 'show: "t\\x1bx"')
    show = write_show(tmp_path, text)
    rc, _, err = run_cli(capsys, "check", show, "--junit", tmp_path / "r.xml")
    assert rc == 0, err
    suite = ET.parse(tmp_path / "r.xml").getroot()[0]
    rc, out, _ = run_cli(capsys, "check", show)
    summary = out[out.index("showc check:") :]  # the verifier's part (cli's header: see report)
    assert "\x1b" not in summary and "\x07" not in summary  # no terminal escapes from a name
    assert {c.get("name") for c in suite} >= {"arrival [a\ufffdb]]>]"}


def test_metadata_frame_count_is_checked_before_allocating(tmp_path, capsys, hello, monkeypatch):
    """A file announcing 10^9 frames must not allocate 10^9 x N x 3 floats first."""
    p = tmp_path / "big.mcap"
    write_mcap(p, hello)
    rec = read_mcap(p)
    assert rec.metadata["frames"] == str(len(hello.times))
    from showc.io import metadata

    real = metadata.encode

    def lying(*args, **kwargs):
        meta = real(*args, **kwargs)
        meta["frames"] = str(10**9)
        return meta

    monkeypatch.setattr(metadata, "encode", lying)
    write_mcap(p, hello)
    rc, _, err = run_cli(capsys, "check", p)
    assert rc == 2
    assert "the metadata announces 1000000000" in one_error_line(err, "big.mcap")


def test_duplicate_frame_times_in_an_mcap_are_named(tmp_path, capsys, hello, monkeypatch):
    from showc.io import mcap_write

    def dup(times):
        ns = np.rint(np.asarray(times) * 1e9).astype(np.int64)
        ns[500] = ns[499]
        return ns

    monkeypatch.setattr(mcap_write, "_time_ns", dup)
    p = tmp_path / "dup.mcap"
    write_mcap(p, hello)
    rc, _, err = run_cli(capsys, "check", p)
    assert rc == 2
    assert "strictly increase" in one_error_line(err, "dup.mcap")


_BAD_D = TINY.replace("home: {spacing: 3.0}", "home: {spacing: 3.0}\ncontroller: {d: 100}")


def test_planning_findings_travel_in_the_mcap(tmp_path):
    """`d` above the formation spacing fails the compile (a planning finding) while every
    frame is within limits; the MCAP now records those findings."""
    c = compile_show(write_show(tmp_path, _BAD_D))
    assert not c.ok and c.findings and all(f.check == "controller" for f in c.findings)
    write_mcap(tmp_path / "d.mcap", c)
    rec = read_mcap(tmp_path / "d.mcap")
    assert rec.metadata["verdict"] == "fail"
    assert [(f.check, f.message, f.value) for f in rec.findings] == [
        (f.check, f.message, f.value) for f in c.findings
    ]


def test_checking_the_mcap_gives_the_compiles_verdict(tmp_path, capsys):
    show = write_show(tmp_path, _BAD_D)
    rc_compile, _, _ = run_cli(capsys, "compile", show, "-o", tmp_path / "d.mcap", "-q")
    rc_check, _, _ = run_cli(capsys, "check", tmp_path / "d.mcap")
    assert rc_compile == 1
    assert rc_check == rc_compile


def test_mesh_with_huge_coordinates(tmp_path, capsys):
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1e300 0 0\nv 0 1e300 0\nf 1 2 3\n")
    text = TINY.replace("{circle: {radius: 5}}", "{mesh: m.obj}")
    show = write_show(tmp_path, text.replace("center:", "size: 10\n    center:"))
    with np.errstate(all="ignore"):
        rc, _, err = run_cli(capsys, "check", show)
    assert rc == 2
    one_error_line(err, str(show))


@pytest.mark.parametrize(
    "argv",
    [[], ["check"], ["compile"], ["frobnicate"], ["preview", "x.mcap", "--port", "abc"]],
)
def test_bad_usage_exits_2(capsys, argv):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
    assert "Traceback" not in capsys.readouterr().err


def test_export_with_nothing_to_do_and_bad_targets(tmp_path, capsys, hello_mcap):
    rc, _, err = run_cli(capsys, "export", hello_mcap)
    assert rc == 2 and "nothing to export" in err
    (tmp_path / "file").write_text("x")
    rc, _, err = run_cli(capsys, "export", hello_mcap, "--csv", tmp_path / "file")
    assert rc == 2
    one_error_line(err, "file")
    rc, _, err = run_cli(capsys, "export", hello_mcap, "--npz", tmp_path / "no" / "x.npz")
    assert rc == 2
    one_error_line(err, "x.npz")


@pytest.mark.parametrize("ext", [".png", ".html"])
def test_plot_is_written_atomically(tmp_path, capsys, hello_mcap, monkeypatch, ext):
    """An error while writing the plot (here: the disk fills up) keeps the old plot."""
    target = tmp_path / f"p{ext}"
    rc, _, _ = run_cli(capsys, "check", hello_mcap, "--plot", target)
    assert rc == 0 and target.stat().st_size > 1000
    good = target.read_bytes()

    def full(self, data):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Path, "write_bytes", full)
    rc, _, err = run_cli(capsys, "check", hello_mcap, "--plot", target)
    monkeypatch.undo()
    assert rc == 2 and "No space left" in err
    assert target.read_bytes() == good
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]


def test_junit_onto_the_show_file_is_refused(tmp_path, capsys):
    show = write_show(tmp_path, TINY)
    rc, _, _ = run_cli(capsys, "check", show, "--junit", show)
    assert show.read_text() == TINY
    assert rc == 2


def test_a_formation_underground_fails_the_gate(tmp_path, capsys):
    """A formation 3 m below the home plane used to PASS every check (exit 0): nothing
    looked below the ground without a geofence. The new `ground` check names the drones."""
    text = TINY.replace("{circle: {radius: 5}}", "{circle: {radius: 5}, plane: xy}")
    text = text.replace("center: [0, 0, 10]", "center: [0, 0, -3]").replace("at: 10.0", "at: 20.0")
    show = write_show(tmp_path, text.replace("land: 25.0", "land: 45.0"))
    rc, out, _ = run_cli(capsys, "check", show, "--json")
    doc = json.loads(out)
    assert rc == 1
    ground = next(c for c in doc["checks"] if c["name"] == "ground")
    assert not ground["passed"] and ground["value"] == pytest.approx(3.0, abs=1e-3)
    flown = [v for v in _violations(doc, "ground") if not v["planning"]]
    assert sorted(d for v in flown for d in v["drones"]) == [0, 1, 2, 3]
    # ...and the planner said so first, before anything was flown.
    (cause,) = doc["planning"]
    assert cause["check"] == "ground" and "is underground" in cause["message"]
    assert doc["ok"] is False


def test_disk_full_while_writing_is_one_line_and_keeps_the_old_file(tmp_path):
    """A full disk made the foxglove SDK log one 'error logging message' per frame (951
    lines for hello) and then raise a RuntimeError traceback from writer.close()."""
    import resource

    out = tmp_path / "hello.mcap"
    out.write_bytes(b"old")

    def small_files() -> None:  # writes past 200 kB fail with EFBIG, like a full disk
        resource.setrlimit(resource.RLIMIT_FSIZE, (200_000, 200_000))

    p = subprocess.run(
        [sys.executable, "-m", "showc.cli", "compile", str(SHOWS / "hello.yaml"), "-o", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
        preexec_fn=small_files,
    )
    assert p.returncode == 2, p.stderr[-500:]
    assert "cannot write the MCAP" in one_error_line(p.stderr, "hello.mcap")
    assert out.read_bytes() == b"old"
    assert [x.name for x in tmp_path.iterdir()] == ["hello.mcap"]


@pytest.mark.parametrize(
    ("fence", "ok"),
    [
        ("{x: [-50, 50], y: [-50, 50], ceiling: 60}", True),
        ("{polygon: [[-50, -50], [50, -50], [50, 50], [-50, 50]], ceiling: 60}", True),
        ("{polygon: [[-50, 50], [50, 50], [50, -50], [-50, -50]], ceiling: 60}", True),  # cw
        ("{x: [-4.95, 50], y: [-50, 50], ceiling: 60}", False),  # circle reaches x = -5
        ("{x: [-50, 50], y: [-50, 50], ceiling: 14.9}", False),  # and z = 15
    ],
)
def test_geofence_with_the_default_floor_does_not_fail_every_landing(tmp_path, capsys, fence, ok):
    """Drones touch down a few float32 ulps (~3e-5 m) below z = 0: with the default floor 0
    every geofenced show failed `geofence` at `land` by '0.000 m'. Now 1 cm is tolerated;
    a 5 cm breach still fails."""
    text = TINY.replace(
        "home: {spacing: 3.0}", f"home: {{spacing: 3.0}}\nlimits: {{geofence: {fence}}}"
    )
    rc, out, _ = run_cli(capsys, "check", write_show(tmp_path, text), "--json")
    gf = next(c for c in json.loads(out)["checks"] if c["name"] == "geofence")
    assert gf["passed"] is ok and rc == (0 if ok else 1), gf
    if not ok:
        assert gf["value"] > 0.04


def test_ctrl_c_re_raised_as_another_error_still_exits_130(monkeypatch, capsys):
    """Python 3.11 turns a Ctrl-C during class creation (in an import) into a RuntimeError
    whose context is the KeyboardInterrupt: that is an interruption (130), not a bug (2)."""
    import showc.cli as cli

    def interrupted_import(args):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as e:
            raise RuntimeError("Error calling __set_name__ on '_ProxyMethod' instance") from e

    monkeypatch.setattr(cli, "cmd_check", interrupted_import)
    assert cli.main(["check", "shows/hello.yaml"]) == 130
    err = capsys.readouterr().err
    assert "interrupted" in err and "internal error" not in err
