"""The CLI end to end: exit codes, messages, and an MCAP the official reader reads back."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

ROOT = Path(__file__).resolve().parents[1]
SHOWS = ROOT / "shows"


def showc(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "showc.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )


def read_points(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """times (T,), positions (T, N, 3), colours (T, N, 4) from /drones via the official reader."""
    times, frames, colours = [], [], []
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, cloud in reader.iter_decoded_messages(topics=["/drones"]):
            assert channel.topic == "/drones"
            assert cloud.frame_id == "world"
            kinds = {7: "<f4", 1: "u1"}  # foxglove NumericType FLOAT32 = 7, UINT8 = 1
            dtype = np.dtype(
                {
                    "names": [fl.name for fl in cloud.fields],
                    "formats": [kinds[fl.type] for fl in cloud.fields],
                    "offsets": [fl.offset for fl in cloud.fields],
                    "itemsize": cloud.point_stride,
                }
            )
            pts = np.frombuffer(cloud.data, dtype=dtype)
            times.append(message.log_time / 1e9)
            frames.append(np.stack([pts["x"], pts["y"], pts["z"]], axis=1))
            colours.append(np.stack([pts[c] for c in ("red", "green", "blue", "alpha")], axis=1))
    return np.array(times), np.stack(frames), np.stack(colours)


@pytest.fixture(scope="module")
def hello_mcap(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    out = tmp_path_factory.mktemp("hello") / "hello.mcap"
    return out, showc("compile", SHOWS / "hello.yaml", "-o", out)


def test_compile_hello_writes_readable_mcap(hello_mcap):
    out, proc = hello_mcap
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "hello: 64 drones" in proc.stdout
    assert f"wrote {out}" in proc.stdout
    times, pos, col = read_points(out)
    assert pos.shape == (len(times), 64, 3)
    assert col.shape == (len(times), 64, 4)
    assert times[0] == 0.0 and times[-1] == pytest.approx(95.0)
    assert np.all(np.diff(times) > 0)
    # On the ground at both ends, airborne in between, within the altitude limit.
    assert np.allclose(pos[0, :, 2], 0.0, atol=1e-6)
    assert np.allclose(pos[-1, :, 2], 0.0, atol=0.1)
    assert pos[:, :, 2].max() > 20 and pos[:, :, 2].max() <= 120


def test_check_mcap_passes(hello_mcap):
    out, _ = hello_mcap
    proc = showc("check", out)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    proc = showc("check", out, "--json")
    assert proc.returncode == 0
    doc = json.loads(proc.stdout)
    assert doc["ok"] is True


def test_version_and_help():
    assert showc("--version").stdout.startswith("showc ")
    proc = showc("--help")
    assert proc.returncode == 0 and "compile" in proc.stdout and "check" in proc.stdout
    assert showc("frobnicate").returncode == 2
    assert showc("compile").returncode == 2


BASE = """\
show: t
drones: 16
home: {spacing: 3.0}
formations:
  - name: ring
    at: 20
    hold: 2
    shape: {circle: {radius: 12}}
    center: [0, 0, 25]
land: 45
"""


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "show.yaml"
    p.write_text(textwrap.dedent(text))
    return p


@pytest.mark.parametrize(
    ("old", "new", "expect"),
    [
        (
            "    hold: 2",
            "    hlod: 2",
            r"show\.yaml:7:5: formations\[0\]\.hlod: unknown key 'hlod'",
        ),
        (
            "drones: 16",
            "drones: -4",
            r"show\.yaml:2:9: drones: should be greater than or equal to 1",
        ),
        (
            "{circle: {radius: 12}}",
            "{svg: missing.svg}\n    size: 10",
            r"show\.yaml:8:\d+: formations\[0\]\.shape\.svg: asset 'missing.svg' not found",
        ),
    ],
)
def test_invalid_input_exits_2_with_position_and_no_output(tmp_path, old, new, expect):
    show = _write(tmp_path, BASE.replace(old, new))
    proc = showc("compile", show)
    assert proc.returncode == 2
    assert re.search(expect, proc.stderr), proc.stderr
    assert "Traceback" not in proc.stderr
    assert not list(tmp_path.glob("*.mcap")), "no output file on invalid input"
    assert showc("check", show).returncode == 2


def test_unreadable_mcap_exits_2(tmp_path):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"not an mcap file at all")
    proc = showc("check", bad)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "bad.mcap" in proc.stderr


def test_crowded_formation_exits_1_naming_formation_pair_time_amount(tmp_path):
    show = _write(
        tmp_path,
        BASE.replace("drones: 16", "drones: 100")
        .replace("radius: 12", "radius: 2")
        .replace("spacing: 3.0", "spacing: 2.0")
        .replace("at: 20", "at: 25"),
    )
    out = tmp_path / "show.mcap"
    proc = showc("compile", show, "-o", out)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert out.exists(), "an unsafe show is still written so it can be inspected"
    text = proc.stdout
    assert "FAIL" in text and "min_separation" in text
    assert "'ring'" in text  # the formation
    assert re.search(r"0\.\d+ m apart", text)  # the amount reached (2 pi 2 / 100 = 0.13 m)
    assert re.search(r"drones \d+ and \d+", text)  # a pair
    assert showc("check", out).returncode == 1


def test_too_short_transition_exits_1_naming_the_limit(tmp_path):
    # 120 m east in 8 s at one altitude: only the horizontal limit can be broken.
    show = _write(
        tmp_path,
        """\
        show: fast
        drones: 16
        limits: {max_speed_xy: 4.0, max_acceleration: 20.0}
        formations:
          - name: west
            at: 30
            hold: 2
            shape: {grid: {width: 12, height: 12}, plane: xz}
            center: [-60, 0, 25]
          - name: east
            at: 40
            shape: {grid: {width: 12, height: 12}, plane: xz}
            center: [60, 0, 25]
        land: 90
        """,
    )
    proc = showc("compile", show, "-o", tmp_path / "o.mcap")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    out = proc.stdout
    # The planner names the transition, the window it has and the one it needs...
    assert re.search(
        r"max_speed_xy \[west -> east\]: transition west -> east is \d+\.\d+ s too short "
        r"\(\d+\.\d %\): it has 8\.00 s and needs \d+\.\d+ s",
        out,
    )
    # ...and the verifier the drones, the time and the amount.
    assert re.search(
        r"FAIL max_speed_xy +worst \d+\.\d+ m/s \(limit <= 4 m/s\) drones \d+ at t=3\d\.\d+ s", out
    )
    assert "PASS max_speed_up" in out and "PASS min_separation" in out


def test_export_csv_npz_and_extract(hello_mcap, tmp_path):
    out, _ = hello_mcap
    proc = showc(
        "export",
        out,
        "--csv",
        tmp_path / "csv",
        "--npz",
        tmp_path / "h.npz",
        "--extract",
        tmp_path / "src",
    )
    assert proc.returncode == 0, proc.stderr
    files = sorted((tmp_path / "csv").glob("*.csv"))
    assert len(files) == 64
    assert files[0].read_text().splitlines()[0] == "t_ms,x,y,z,r,g,b"
    with np.load(tmp_path / "h.npz") as z:
        assert z["positions"].shape[1:] == (64, 3)
    # The MCAP carries its show: extracting it and checking it again passes.
    assert (tmp_path / "src" / "hello.yaml").read_text() == (SHOWS / "hello.yaml").read_text()
    assert showc("export", out).returncode == 2  # nothing asked for


def test_check_every_bundled_show_with_junit(tmp_path):
    import xml.etree.ElementTree as ET

    shows = sorted(p for p in SHOWS.glob("*.yaml") if p.stem != "record")  # own CI step
    report = tmp_path / "report.xml"
    proc = showc("check", *shows, "--junit", report, "-q")
    assert proc.returncode == 0, proc.stdout
    root = ET.parse(report).getroot()
    assert root.tag == "testsuites"
    suites = root.findall("testsuite")
    assert sorted(s.get("file") for s in suites) == sorted(map(str, shows))
    cases = root.findall(".//testcase")
    assert len(cases) >= 10 * len(shows)
    assert not root.findall(".//failure")
    assert any("min_separation" in c.get("name", "") for c in cases)


# --------------------------------------------------------------------------- hostile CLI use


def run_main(capsys, *args) -> tuple[int, str, str]:
    """``showc ARGS`` in-process: an exception escaping ``main`` fails the test."""
    from showc.cli import main

    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def _show_with_asset(tmp_path: Path) -> tuple[Path, Path]:
    svg = tmp_path / "logo.svg"
    svg.write_bytes((SHOWS / "logo.svg").read_bytes())
    text = BASE.replace("{circle: {radius: 12}}", "{svg: logo.svg}\n    size: 20")
    return _write(tmp_path, text), svg


@pytest.mark.parametrize(
    "args",
    [
        ["check", "{show}", "--junit", "{svg}"],
        ["check", "{show}", "--plot", "{svg}"],
        ["check", "{show}", "--junit", "{link}"],  # a hard link to the asset
        ["check", "{show}", "--plot", "{dir}/./logo.svg"],
        ["compile", "{show}", "-o", "{svg}"],
        ["export", "{show}", "--npz", "{svg}"],
        ["check", "{show}", "--junit", "{show}"],
    ],
)
def test_outputs_onto_the_show_or_its_assets_are_refused(tmp_path, capsys, args):
    show, svg = _show_with_asset(tmp_path)
    link = tmp_path / "link.svg"
    os.link(svg, link)
    before = {p: p.read_bytes() for p in (show, svg)}
    argv = [a.format(show=show, svg=svg, link=link, dir=tmp_path) for a in args]
    rc, _, err = run_main(capsys, *argv)
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "refusing to overwrite" in lines[0], err
    assert {p: p.read_bytes() for p in before} == before


def test_export_onto_the_input_mcap_is_refused(tmp_path, capsys, hello_mcap):
    mcap = tmp_path / "h.mcap"
    mcap.write_bytes(hello_mcap[0].read_bytes())
    rc, _, err = run_main(capsys, "export", mcap, "--npz", mcap)
    assert rc == 2 and "refusing to overwrite h.mcap, the MCAP being read" in err
    rc, _, err = run_main(capsys, "check", mcap, "--plot", tmp_path / "." / "h.mcap")
    assert rc == 2 and "refusing to overwrite" in err
    assert mcap.read_bytes() == hello_mcap[0].read_bytes()


def test_an_unexpected_exception_is_one_line_and_exit_2(capsys, monkeypatch, hello_mcap):
    """An uncaught exception used to exit 1, which reads as 'unsafe show'."""
    import showc.io.mcap_read

    def broken(*args, **kwargs):
        raise ZeroDivisionError("float division by zero\nsecond line")

    monkeypatch.setattr(showc.io.mcap_read, "read_mcap", broken)
    rc, out, err = run_main(capsys, "check", hello_mcap[0])
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("showc: internal error: ZeroDivisionError: float division by zero")
    assert "report" in lines[0] and "second line" not in err


def test_a_broken_pipe_is_not_a_verdict(capsys, monkeypatch, hello_mcap):
    """BrokenPipeError is an OSError: its handler after `except OSError` never ran."""
    import showc.cli

    def closed(args):
        raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(showc.cli, "cmd_check", closed)
    rc, _, err = run_main(capsys, "check", hello_mcap[0])
    assert rc == 141 and err == ""


def test_stdout_closed_early_exits_141_without_a_traceback(hello_mcap):
    proc = subprocess.Popen(
        [sys.executable, "-m", "showc.cli", "check", "--json", str(hello_mcap[0])],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    proc.stdout.close()  # like `showc check --json x.mcap | head -c 0`
    err = proc.stderr.read()
    assert proc.wait(timeout=300) == 141
    assert err == "", err


ESC = "\x1b"


@pytest.mark.parametrize(
    ("old", "new", "command"),
    [
        ("show: t\n", 'show: "\\e]0;owned\\a\\e[2J"\n', "check"),  # the show's name
        ("  - name: ring", '  - name: "\\e[31mring\\u202e"', "compile"),  # a formation name
        ("drones: 16", 'drones: 16\n"\\e[2Jx": 1', "check"),  # an unknown key
        ("{circle: {radius: 12}}", '{svg: "\\e[2J.svg"}\n    size: 10', "check"),  # an asset
    ],
)
def test_control_characters_never_reach_the_terminal(tmp_path, capsys, old, new, command):
    text = BASE.replace(old, new)
    assert text != BASE
    show = _write(tmp_path, text)
    extra = ["-o", tmp_path / "o.mcap"] if command == "compile" else []
    rc, out, err = run_main(capsys, command, show, *extra)
    assert rc in (0, 1, 2)
    assert ESC not in out + err and "\u202e" not in out + err and "\a" not in out + err
    assert "\\x1b" in out + err  # shown, escaped
    assert "Traceback" not in err


def test_control_characters_in_arguments_are_escaped(capsys, tmp_path):
    rc, _, err = run_main(capsys, "check", tmp_path / f"{ESC}[2Jx.mcap")
    assert rc == 2 and ESC not in err and "\\x1b[2Jx.mcap" in err
    with pytest.raises(SystemExit) as exit_info:
        run_main(capsys, f"{ESC}[2J")
    assert exit_info.value.code == 2
    _, err = capsys.readouterr()
    assert ESC not in err and "\\x1b[2J" in err


def test_ctrl_c_inside_exec_generated_code_still_exits_130(tmp_path):
    """A Ctrl-C that lands in code run by exec() (dataclasses, pydantic build functions
    that way while importing) makes CPython 3.11 kill itself with SIGINT when `python -m`
    exits, even though the KeyboardInterrupt was caught: the exit code was -2, not 130."""
    (tmp_path / "entry.py").write_text(
        "import sys, showc.cli as cli\n"
        "cli.cmd_check = lambda args: exec('raise KeyboardInterrupt')\n"
        "sys.argv = ['showc', 'check', 'x.mcap']\n"
        "sys.exit(cli.main())\n"
    )
    proc = subprocess.run(
        [sys.executable, "-m", "entry"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        timeout=120,
    )
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr == "showc: interrupted\n"


def test_progress_lines_escape_formation_names(capsys):
    from showc import cli

    progress = cli._Progress(True)
    progress(f"shape {ESC}[2Jring", 0.5)
    progress.done()
    err = capsys.readouterr().err
    assert ESC not in err and "shape \\x1b[2Jring" in err
