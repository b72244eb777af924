"""MCAP / CSV / NPZ export: round trip, determinism, atomicity, damaged input."""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

import showc
from showc import export
from showc.export import extract_attachments, read_mcap, write_csv, write_mcap, write_npz
from showc.io import csv as io_csv
from showc.io import mcap_write, metadata
from showc.show import (
    ControllerParams,
    FlightPlan,
    Formation,
    Geofence,
    InputError,
    Limits,
    ShapeSpec,
    Show,
)

REPO = Path(__file__).resolve().parents[1]
JS_DIR = REPO / "tests" / "js"
SHOW_YAML = "show: tiny\ndrones: {n}\nformations: []\nland: {land}\n"
STATS = {"k1": 0.85, "k2": 2.56, "b": 10.0, "rho_min": 1.5, "d": 3.0, "delta": 1.0}


@dataclass(frozen=True)
class FakeReport:
    """What the exporters read from a report (``showc.model.frames.Verdict``)."""

    ok: bool
    min_separation: float
    time: float | None = None
    drones: list[int] | None = None

    @property
    def closest_approach(self) -> dict:
        return {"distance": self.min_separation, "time": self.time, "drones": self.drones}


def time_grid(land: float, rate: float) -> np.ndarray:
    """The ARCHITECTURE time grid: k / rate up to land, plus land when off the grid."""
    t = np.arange(math.floor(land * rate + 1e-9) + 1) / rate
    return t if math.isclose(t[-1], land) else np.append(t, land)


def make_compiled(folder: Path, *, n: int = 6, rate: float = 10.0, land: float = 4.0, seed=0):
    """A stand-in for the pipeline's CompiledShow with real Show/Limits/FlightPlan records."""
    folder.mkdir(parents=True, exist_ok=True)
    show_path = folder / "tiny.yaml"
    show_path.write_text(SHOW_YAML.format(n=n, land=land))
    (folder / "assets").mkdir(exist_ok=True)
    svg = folder / "assets" / "star.svg"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg"><path d="M0 0L1 1"/></svg>\n')
    limits = Limits(
        min_separation=1.25,
        max_altitude=90.0,
        max_flight_time=600.0,
        geofence=Geofence(floor=0.0, xmin=-50, xmax=50, polygon=((0, 0), (1, 0), (0, 1))),
    )
    ring = Formation(
        name="ring",
        at=1.5,
        hold=1.0,
        shape=ShapeSpec(kind="circle", params={"radius": 5.0}),
        center=(0.0, 0.0, 10.0),
    )
    show = Show(
        name="tiny",
        drones=n,
        formations=(ring,),
        land=land,
        seed=seed,
        export_rate=rate,
        limits=limits,
        controller=ControllerParams(k1=None, k2=None),
        path=show_path,
        assets=(svg,),
    )
    rng = np.random.default_rng(seed)
    home = show.home.positions(n)
    target = home + rng.uniform(-5, 5, (n, 3)) + [0, 0, 10]
    kt = np.array([0.0, 1.5, 2.5, land])
    kp = np.stack([home, target, target, home])
    kc = np.zeros((4, n, 4), np.uint8)
    kc[..., 3] = 255
    kc[1:3, :, 0] = rng.integers(0, 256, n, dtype=np.uint8)
    plan = FlightPlan(times=kt, positions=kp, colors=kc, labels=("home", "ring", "ring", "land"))
    times = time_grid(land, rate)
    seg = np.clip(np.searchsorted(kt, times, side="right") - 1, 0, len(kt) - 2)
    w = ((times - kt[seg]) / (kt[seg + 1] - kt[seg]))[:, None, None]
    positions = ((1 - w) * kp[seg] + w * kp[seg + 1]).astype(np.float32)
    colors = kc[seg]
    return SimpleNamespace(
        name="tiny",
        show=show,
        limits=limits,
        plan=plan,
        times=times,
        positions=positions,
        colors=colors,
        report=FakeReport(ok=True, min_separation=2.75),
        flight=SimpleNamespace(stats=dict(STATS)),
        findings=(),
    )


@pytest.fixture
def compiled(tmp_path):
    return make_compiled(tmp_path / "show")


def decode_all(path: Path):
    """Independent read-back with mcap's reader and the mcap_protobuf decoder."""
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        msgs = [
            (schema.name, channel.topic, message, decoded)
            for schema, channel, message, decoded in reader.iter_decoded_messages()
        ]
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        atts = {
            a.name: (a.media_type, a.log_time, a.create_time, a.data)
            for a in reader.iter_attachments()
        }
    return summary, msgs, meta, atts


# ------------------------------------------------------------------ round trip


def test_round_trip_with_mcap_reader_and_protobuf_decoder(tmp_path, compiled):
    out = tmp_path / "tiny.mcap"
    write_mcap(out, compiled)
    summary, msgs, meta, atts = decode_all(out)

    drones = [(m, d) for schema, topic, m, d in msgs if topic == "/drones"]
    assert all(s == "foxglove.PointCloud" for s, topic, _, _ in msgs if topic == "/drones")
    t, n = compiled.positions.shape[:2]
    assert len(drones) == t
    ns = np.rint(compiled.times * 1e9).astype(np.int64)
    for k, (m, d) in enumerate(drones):
        assert m.log_time == m.publish_time == ns[k]
        assert d.timestamp.seconds * 10**9 + d.timestamp.nanos == ns[k]
        assert d.frame_id == "world"
        assert (d.pose.orientation.w, d.pose.orientation.x, d.pose.position.z) == (1.0, 0.0, 0.0)
        assert d.point_stride == 16
        assert [(f.name, f.offset, f.type) for f in d.fields] == [
            ("x", 0, 7),
            ("y", 4, 7),
            ("z", 8, 7),
            ("red", 12, 1),
            ("green", 13, 1),
            ("blue", 14, 1),
            ("alpha", 15, 1),
        ]
        pts = np.frombuffer(d.data, dtype=[("p", "<f4", (3,)), ("c", "u1", (4,))])
        assert pts.shape == (n,)
        np.testing.assert_array_equal(pts["p"], compiled.positions[k])
        np.testing.assert_array_equal(pts["c"], compiled.colors[k])

    assert all(c.compression == "zstd" for c in summary.chunk_indexes)
    assert summary.statistics.message_count == t + 1  # + the one /showc/scene message

    md = meta["showc"]
    assert md["format_version"] == "1"
    assert md["showc_version"] == showc.__version__
    assert md["name"] == "tiny"
    assert md["drones"] == str(n)
    assert json.loads(md["frame_rate"]) == 10.0
    assert json.loads(md["limits.min_separation"]) == 1.25
    assert json.loads(md["limits.max_flight_time"]) == 600.0
    assert json.loads(md["limits.max_speed_xy"]) == Limits().max_speed_xy
    assert json.loads(md["limits.geofence"])["xmax"] == 50
    for key, value in STATS.items():
        assert json.loads(md[f"controller.{key}"]) == value
    assert json.loads(md["formations"]) == [{"name": "ring", "at": 1.5, "hold": 1.0}]
    show_bytes = compiled.show.path.read_bytes()
    assert md["source_sha256"] == hashlib.sha256(show_bytes).hexdigest()
    assert md["verdict"] == "pass"
    assert json.loads(md["min_separation"]) == 2.75

    assert atts["tiny.yaml"][0] == "application/yaml"
    assert atts["tiny.yaml"][3] == show_bytes
    assert atts["assets/star.svg"][3] == compiled.show.assets[0].read_bytes()
    assert all(a[1] == 0 and a[2] == 0 for a in atts.values())  # no wall clock
    assert export.PLAN_ATTACHMENT in atts


def test_read_mcap_rebuilds_the_recording(tmp_path, compiled):
    out = tmp_path / "tiny.mcap"
    write_mcap(out, compiled)
    rec = read_mcap(out)
    assert rec.name == "tiny"
    assert rec.limits == compiled.limits
    np.testing.assert_array_equal(rec.times, compiled.times)
    assert rec.positions.dtype == np.float32 and rec.colors.dtype == np.uint8
    np.testing.assert_array_equal(rec.positions, compiled.positions)
    np.testing.assert_array_equal(rec.colors, compiled.colors)
    np.testing.assert_array_equal(rec.plan.times, compiled.plan.times)
    np.testing.assert_array_equal(rec.plan.positions, compiled.plan.positions)
    np.testing.assert_array_equal(rec.plan.colors, compiled.plan.colors)
    assert rec.plan.labels == compiled.plan.labels
    assert set(rec.attachments) == {"tiny.yaml", "assets/star.svg"}
    assert rec.source_name == "tiny.yaml"
    assert rec.report is None
    assert rec.metadata["verdict"] == "pass"


def test_extracted_attachments_reproduce_the_show_folder(tmp_path, compiled):
    write_mcap(tmp_path / "x.mcap", compiled)
    rec = read_mcap(tmp_path / "x.mcap")
    show_file = extract_attachments(rec, tmp_path / "again")
    assert show_file == tmp_path / "again" / "tiny.yaml"
    assert show_file.read_bytes() == compiled.show.path.read_bytes()
    svg = tmp_path / "again" / "assets" / "star.svg"
    assert svg.read_bytes() == compiled.show.assets[0].read_bytes()
    assert json.loads(rec.metadata["home"]) == {"spacing": 3.0, "origin": [0.0, 0.0, 0.0]}


@pytest.mark.parametrize("name", ["../evil.yaml", "/etc/evil", "a/../../evil", "", "c:\\evil"])
def test_extraction_refuses_names_that_leave_the_folder(tmp_path, compiled, name):
    write_mcap(tmp_path / "x.mcap", compiled)
    rec = read_mcap(tmp_path / "x.mcap")
    evil = dataclasses.replace(rec, attachments={**rec.attachments, name: b"boom"})
    with pytest.raises(InputError, match="refusing to extract this attachment"):
        extract_attachments(evil, tmp_path / "out" / "inner")
    assert not (tmp_path / "out").exists()


def test_min_separation_comes_from_the_typed_report(tmp_path, compiled):
    """The verdict and the closest pair in the metadata are the report's (verify's own
    ``Report.closest_approach``), checked against a brute-force search over the frames'
    straight segments (the pair and the distance at 1 mm)."""
    from showc.verify import verify

    rep = verify(compiled.times, compiled.positions, limits=compiled.limits, plan=compiled.plan)
    compiled.report = rep
    write_mcap(tmp_path / "a.mcap", compiled)
    md = read_mcap(tmp_path / "a.mcap").metadata
    assert md["verdict"] == ("pass" if rep.ok else "fail")
    p = compiled.positions.astype(np.float64)
    s = np.linspace(0.0, 1.0, 2001)[None, :, None, None]
    fine = (p[:-1, None] * (1 - s) + p[1:, None] * s).reshape(-1, p.shape[1], 3)
    d = np.linalg.norm(fine[:, :, None] - fine[:, None], axis=-1)
    d[:, np.arange(p.shape[1]), np.arange(p.shape[1])] = np.inf
    k, i, j = np.unravel_index(np.argmin(d), d.shape)
    assert json.loads(md["min_separation"]) == pytest.approx(d[k, i, j], abs=1e-3)
    assert sorted(json.loads(md["min_separation_drones"])) == sorted([int(i), int(j)])
    assert json.loads(md["min_separation_time"]) == rep.closest_approach["time"]


def test_a_closest_pair_that_is_not_finite_is_written_as_null(tmp_path, compiled):
    """A distance or time that is not a finite number is unknown: null, as in the JSON
    report; drone ids that are not whole numbers are dropped."""
    compiled.report = FakeReport(ok=True, min_separation=math.inf, time=math.nan, drones=[1.5])
    write_mcap(tmp_path / "a.mcap", compiled)
    md = read_mcap(tmp_path / "a.mcap").metadata
    got = [md[f"min_separation{k}"] for k in ("", "_time", "_drones")]
    assert got == ["null", "null", "null"]


def test_metadata_is_strict_json_even_for_infinite_limits(tmp_path, compiled):
    compiled.report = FakeReport(ok=True, min_separation=math.inf)  # e.g. a one-drone show
    write_mcap(tmp_path / "a.mcap", compiled)
    rec = read_mcap(tmp_path / "a.mcap")

    def reject(constant):
        raise AssertionError(f"non-standard JSON constant {constant}")

    plain = {"format", "showc_version", "name", "topic", "source_sha256", "verdict", "source_file"}
    for key, value in rec.metadata.items():
        if key not in plain:
            json.loads(value, parse_constant=reject)
    assert json.loads(rec.metadata["limits.geofence"])["ceiling"] == "inf"
    assert rec.limits.geofence.ceiling == math.inf
    assert rec.limits == compiled.limits


def test_failing_report_and_missing_show_are_recorded(tmp_path, compiled):
    compiled.report = FakeReport(ok=False, min_separation=0.4)
    write_mcap(tmp_path / "a.mcap", compiled)
    assert read_mcap(tmp_path / "a.mcap").metadata["verdict"] == "fail"
    # A compiled object built in Python without a show file or report still exports.
    bare = SimpleNamespace(
        name="bare",
        limits=Limits(),
        plan=compiled.plan,
        times=compiled.times,
        positions=compiled.positions,
        colors=compiled.colors,
        report=None,
    )
    write_mcap(tmp_path / "b.mcap", bare)
    rec = read_mcap(tmp_path / "b.mcap")
    assert rec.metadata["verdict"] == "unknown" and rec.attachments == {}
    np.testing.assert_array_equal(rec.positions, compiled.positions)


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    data=st.data(),
    t=st.integers(1, 6),
    n=st.integers(1, 7),
)
def test_any_float32_positions_and_colours_round_trip_exactly(tmp_path, data, t, n):
    finite = st.floats(width=32, allow_nan=False, allow_infinity=False)
    positions = data.draw(hnp.arrays(np.float32, (t, n, 3), elements=finite))
    colors = data.draw(hnp.arrays(np.uint8, (t, n, 4)))
    rate = data.draw(st.floats(0.01, 100.0))  # frames k / rate, the last one maybe earlier
    times = np.arange(t) / rate
    if t > 2:
        times[-1] = times[-2] + data.draw(st.floats(0.01, 1.0)) / rate
    plan = FlightPlan(
        times=np.array([0.0, times[-1]]),
        positions=positions[[0, -1]].astype(np.float64),
        colors=colors[[0, -1]],
        labels=("home", "land"),
    )
    obj = SimpleNamespace(
        name="h",
        limits=Limits(),
        plan=plan,
        times=times,
        positions=positions,
        colors=colors,
        report=None,
    )
    out = tmp_path / "h.mcap"
    write_mcap(out, obj)
    rec = read_mcap(out)
    np.testing.assert_array_equal(rec.positions.view(np.uint32), positions.view(np.uint32))
    np.testing.assert_array_equal(rec.colors, colors)
    assert np.all(np.abs(rec.times - times) <= 0.5e-9 + 1e-15 * times)


def test_progress_rises_to_one(tmp_path, compiled):
    seen: list[float] = []
    write_mcap(tmp_path / "p.mcap", compiled, progress=seen.append)
    assert seen[0] == 0.0 and seen[-1] == 1.0
    assert all(a < b for a, b in zip(seen, seen[1:], strict=False))


def test_scene_topic_is_one_small_message(tmp_path, compiled):
    out = tmp_path / "s.mcap"
    write_mcap(out, compiled)
    _, msgs, _, _ = decode_all(out)
    scene = [(s, m, d) for s, topic, m, d in msgs if topic == "/showc/scene"]
    assert len(scene) == 1
    schema, message, decoded = scene[0]
    assert schema == "foxglove.SceneUpdate" and message.log_time == 0
    assert [e.id for e in decoded.entities] == ["home", "formations"]
    assert decoded.entities[1].texts[0].text.startswith("ring")
    assert len(message.data) < 1000
    write_mcap(tmp_path / "n.mcap", compiled, scene=False)
    _, msgs, _, _ = decode_all(tmp_path / "n.mcap")
    assert {topic for _, topic, _, _ in msgs} == {"/drones"}


# ------------------------------------------------------------------ determinism


def test_same_input_gives_byte_identical_files(tmp_path, compiled):
    write_mcap(tmp_path / "a.mcap", compiled)
    write_mcap(tmp_path / "b.mcap", compiled)
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()
    # A different seed (different positions) gives a different file.
    other = make_compiled(tmp_path / "other", seed=1)
    write_mcap(tmp_path / "c.mcap", other)
    assert (tmp_path / "c.mcap").read_bytes() != (tmp_path / "a.mcap").read_bytes()


def test_files_are_identical_across_processes(tmp_path):
    """A fresh interpreter (other hash seed, later wall-clock time) writes the same bytes."""
    script = (
        "import sys; from pathlib import Path; sys.path[:0] = [sys.argv[1], sys.argv[2]];"
        "from test_export import make_compiled; from showc.export import write_mcap;"
        "write_mcap(Path(sys.argv[3]) / 'out.mcap', make_compiled(Path(sys.argv[3]) / 'show'))"
    )
    digests = []
    for i, hashseed in enumerate(("1", "2")):
        folder = tmp_path / f"run{i}"
        env = {**os.environ, "PYTHONHASHSEED": hashseed}
        args = [sys.executable, "-c", script, str(REPO), str(REPO / "tests"), str(folder)]
        subprocess.run(args, check=True, env=env, timeout=120)
        digests.append(hashlib.sha256((folder / "out.mcap").read_bytes()).hexdigest())
    assert digests[0] == digests[1]


# ------------------------------------------------------------------ atomicity


@pytest.mark.parametrize("error", [RuntimeError, KeyboardInterrupt])
def test_failed_write_leaves_old_file_and_no_partial_file(tmp_path, compiled, monkeypatch, error):
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    out = out_dir / "show.mcap"
    out.write_bytes(b"previous export")
    real = mcap_write._timestamp
    calls = []

    def failing(ns):
        calls.append(ns)
        if len(calls) > 5:  # mid-write: after the scene and a few frames were logged
            raise error("simulated failure")
        return real(ns)

    monkeypatch.setattr(mcap_write, "_timestamp", failing)
    with pytest.raises(error):
        write_mcap(out, compiled)
    assert len(calls) == 6
    assert out.read_bytes() == b"previous export"
    assert sorted(p.name for p in out_dir.iterdir()) == ["show.mcap"]

    fresh = out_dir / "fresh.mcap"
    with pytest.raises(error):
        write_mcap(fresh, compiled)
    assert not fresh.exists()
    assert sorted(p.name for p in out_dir.iterdir()) == ["show.mcap"]


_KILL_CHILD = """
import os, signal, sys, time
from pathlib import Path
sys.path[:0] = [sys.argv[1], sys.argv[2]]
mode, folder = sys.argv[3], Path(sys.argv[4])
# As from a terminal: under nohup (or a CI runner started by it) SIGHUP is inherited as
# ignored, and the writer rightly leaves an ignored signal alone.
signal.signal(signal.SIGHUP, signal.SIG_DFL)


def stall(*_):  # mid-write: say so, then wait for the signal
    print("writing", flush=True)
    time.sleep(60)


if mode == "atomic":
    from showc.io.atomic import atomic_path

    with atomic_path(folder / "out.txt") as tmp:
        tmp.write_bytes(b"half a file")
        stall()
elif mode == "mcap":
    from test_export import make_compiled
    from showc.export import write_mcap

    compiled = make_compiled(folder / "show")
    write_mcap(folder / "out.mcap", compiled, progress=lambda f: f > 0 and stall())
else:
    from test_export import make_compiled
    from showc.io import csv as io_csv

    compiled = make_compiled(folder / "show")
    io_csv._CSV_BATCH_BYTES, real, calls = 1, io_csv._csv_rows, []

    def rows(*args):
        calls.append(1)
        if len(calls) == 3:  # two drones' files are in the staging folder
            stall()
        return real(*args)

    io_csv._csv_rows = rows
    io_csv.write_csv(compiled, folder / "csv")
"""


@pytest.mark.parametrize(
    ("mode", "sig"),
    [("atomic", "SIGTERM"), ("atomic", "SIGHUP"), ("mcap", "SIGTERM"), ("csv", "SIGTERM")],
)
def test_a_kill_mid_write_leaves_no_temporary_file(tmp_path, mode, sig):
    """SIGTERM (``kill``, a CI timeout) or SIGHUP (terminal closed) during a write used to end
    the process without cleanup: the hidden temporary file (or CSV staging folder) stayed.
    Now the cleanup runs, the old file is untouched and the process still dies by the
    signal."""
    signum = getattr(signal, sig)
    (tmp_path / "out.txt").write_bytes(b"old")
    (tmp_path / "out.mcap").write_bytes(b"old")
    (tmp_path / "csv").mkdir()
    (tmp_path / "csv" / "drone_0000.csv").write_bytes(b"old")
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*") if "show" not in p.parts)
    args = [sys.executable, "-c", _KILL_CHILD, str(REPO), str(REPO / "tests"), mode, str(tmp_path)]
    child = subprocess.Popen(args, stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline() == "writing\n"
        hidden = [p for p in tmp_path.rglob(".*") if "show" not in p.parts]
        assert hidden, "the write should be under way, its temporary file present"
        child.send_signal(signum)
        assert child.wait(timeout=30) == -signum  # the signal still ends the process
    finally:
        child.kill()
        child.wait()
    after = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*") if "show" not in p.parts)
    assert after == before  # no temporary file or folder left, nothing new
    for name in ("out.txt", "out.mcap", "csv/drone_0000.csv"):
        assert (tmp_path / name).read_bytes() == b"old"


def test_a_signal_while_the_temporary_file_is_created_is_delivered_after_cleanup(tmp_path):
    """The temporary file's creation and the recording of its name are one step for the
    signal: a SIGTERM in between is raised only after it, so the cleanup knows the file."""
    script = (
        "import os, signal, sys; sys.path[:0] = [sys.argv[1]]\n"
        "from showc.io.atomic import Terminated, _Guard\n"
        "g = _Guard(); g.install()\n"
        "try:\n"
        "    with g.hold():\n"
        "        os.kill(os.getpid(), signal.SIGTERM)\n"
        "        print('held', flush=True)\n"
        "except Terminated:\n"
        "    print('raised after', flush=True)\n"
        "g.restore()\n"
        "print('not reached', flush=True)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", script, str(REPO)], capture_output=True, text=True, timeout=60
    )
    assert proc.stdout == "held\nraised after\n"
    assert proc.returncode == -signal.SIGTERM


def test_signal_dispositions_are_restored_and_custom_ones_left_alone(tmp_path):
    from showc.io.atomic import atomic_path, write_text

    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    write_text(tmp_path / "a.txt", "x")
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    seen = []
    old = signal.signal(signal.SIGTERM, lambda *a: seen.append(a[0]))
    try:
        with atomic_path(tmp_path / "b.txt") as tmp:
            os.kill(os.getpid(), signal.SIGTERM)  # the caller's own handler runs as before
            tmp.write_text("y")
        assert seen == [signal.SIGTERM] and (tmp_path / "b.txt").read_text() == "y"
    finally:
        signal.signal(signal.SIGTERM, old)


def test_atomic_writes_work_outside_the_main_thread(tmp_path):
    """Signal handlers can only be set in the main thread; a write from another thread
    still works (cleaning up on exceptions only)."""
    import threading

    from showc.io.atomic import write_text

    errors: list[BaseException] = []

    def run():
        try:
            write_text(tmp_path / "t.txt", "from a thread")
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    t = threading.Thread(target=run)
    t.start()
    t.join()
    assert not errors and (tmp_path / "t.txt").read_text() == "from a thread"


def test_successful_write_replaces_old_file_with_normal_permissions(tmp_path, compiled):
    out = tmp_path / "show.mcap"
    out.write_bytes(b"old")
    write_mcap(out, compiled)
    assert read_mcap(out).name == "tiny"
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask
    assert sorted(p.name for p in tmp_path.iterdir()) == ["show", "show.mcap"]


@pytest.mark.parametrize("which", ["show file", "asset"])
def test_writing_the_mcap_over_an_input_of_the_show_is_refused(compiled, which):
    """From Python too (not only the CLI): the target is the show file or an asset."""
    target = compiled.show.path if which == "show file" else compiled.show.assets[0]
    before = target.read_bytes()
    with pytest.raises(InputError, match=f"refusing to overwrite {target.name}, "):
        write_mcap(target, compiled)
    assert target.read_bytes() == before
    assert not [p for p in target.parent.iterdir() if p.name.startswith(".")]


def test_asset_gone_since_compile_is_an_input_error(tmp_path, compiled):
    compiled.show.assets[0].unlink()
    with pytest.raises(InputError, match="cannot attach"):
        write_mcap(tmp_path / "x.mcap", compiled)
    assert not (tmp_path / "x.mcap").exists()


def test_unwritable_target_is_an_input_error(tmp_path, compiled):
    with pytest.raises(InputError, match="cannot write"):
        write_mcap(tmp_path / "no" / "such" / "dir" / "x.mcap", compiled)
    assert not (tmp_path / "no").exists()
    (tmp_path / "taken.mcap").mkdir()
    (tmp_path / "taken.mcap" / "keep").write_text("x")
    with pytest.raises(InputError, match="cannot write"):
        write_mcap(tmp_path / "taken.mcap", compiled)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["show", "taken.mcap"]


# ------------------------------------------------------------------ damaged input


@pytest.fixture
def good_file(tmp_path, compiled):
    out = tmp_path / "good.mcap"
    write_mcap(out, compiled)
    return out


def test_empty_file(tmp_path):
    (tmp_path / "e.mcap").write_bytes(b"")
    with pytest.raises(InputError, match="empty file") as info:
        read_mcap(tmp_path / "e.mcap")
    assert str(info.value).startswith(str(tmp_path / "e.mcap"))


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        read_mcap(tmp_path / "missing.mcap")
    with pytest.raises(InputError, match="directory"):
        read_mcap(tmp_path)


def test_random_bytes(tmp_path):
    rng = np.random.default_rng(7)
    (tmp_path / "r.mcap").write_bytes(rng.bytes(5000))
    with pytest.raises(InputError, match="not an MCAP file"):
        read_mcap(tmp_path / "r.mcap")


def test_yaml_is_not_mcap(tmp_path, compiled):
    with pytest.raises(InputError, match="not an MCAP file"):
        read_mcap(compiled.show.path)


@settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(cut=st.floats(0.0, 1.0, exclude_max=True))
def test_any_truncation_is_a_clear_error(good_file, tmp_path, cut):
    data = good_file.read_bytes()
    bad = tmp_path / "cut.mcap"
    bad.write_bytes(data[: int(cut * len(data))])
    with pytest.raises(InputError, match="truncated|empty|not an MCAP"):
        read_mcap(bad)


@settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(seed=st.integers(0, 2**32 - 1), size=st.integers(0, 20000))
def test_garbage_between_valid_magic_bytes_is_a_clear_error(tmp_path, seed, size):
    magic = export.MCAP_MAGIC
    bad = tmp_path / "garbage.mcap"
    bad.write_bytes(magic + np.random.default_rng(seed).bytes(size) + magic)
    with pytest.raises(InputError):
        read_mcap(bad)


def test_flipped_byte_inside_a_chunk_is_a_clear_error(good_file, tmp_path):
    with open(good_file, "rb") as f:
        chunk = make_reader(f).get_summary().chunk_indexes[0]
    data = bytearray(good_file.read_bytes())
    middle = chunk.chunk_start_offset + chunk.chunk_length // 2
    data[middle] ^= 0xFF
    bad = tmp_path / "flipped.mcap"
    bad.write_bytes(bytes(data))
    with pytest.raises(InputError, match="corrupted"):
        read_mcap(bad)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(where=st.floats(0.0, 1.0, exclude_max=True), mask=st.integers(1, 255))
def test_any_damaged_byte_is_a_clear_error(good_file, tmp_path, where, mask):
    """Chunk, data-section and summary CRCs together cover every byte of the file."""
    data = bytearray(good_file.read_bytes())
    data[int(where * len(data))] ^= mask
    bad = tmp_path / "damaged.mcap"
    bad.write_bytes(bytes(data))
    with pytest.raises(InputError, match="corrupted|not an MCAP|truncated"):
        read_mcap(bad)


def test_file_from_a_newer_format_is_refused(tmp_path, compiled, monkeypatch):
    with monkeypatch.context() as m:
        m.setattr(metadata, "FORMAT_VERSION", export.FORMAT_VERSION + 1)
        write_mcap(tmp_path / "new.mcap", compiled)
    with pytest.raises(InputError, match="newer showc"):
        read_mcap(tmp_path / "new.mcap")


def test_valid_mcap_from_another_tool_is_rejected(tmp_path):
    from mcap.writer import Writer

    other = tmp_path / "other.mcap"
    with open(other, "wb") as f:
        w = Writer(f)
        w.start()
        w.finish()
    with pytest.raises(InputError, match="not a showc MCAP"):
        read_mcap(other)


# ------------------------------------------------------------------ CSV and NPZ


def test_csv_one_file_per_drone(tmp_path, compiled):
    paths = write_csv(compiled, tmp_path / "csv")
    t, n = compiled.positions.shape[:2]
    assert [p.name for p in paths] == [f"drone_{i:04d}.csv" for i in range(n)]
    assert sorted(p.name for p in (tmp_path / "csv").iterdir()) == [p.name for p in paths]
    for i, p in enumerate(paths):
        with open(p, newline="") as f:
            rows = list(csv.reader(f))
        assert rows[0] == ["t_ms", "x", "y", "z", "r", "g", "b"]
        body = np.array(rows[1:], dtype=float)
        assert body.shape == (t, 7)
        np.testing.assert_array_equal(body[:, 0], np.rint(compiled.times * 1000))
        np.testing.assert_allclose(body[:, 1:4], compiled.positions[:, i], atol=5e-4 + 1e-6)
        np.testing.assert_array_equal(body[:, 4:7], compiled.colors[:, i, :3])
    again = write_csv(compiled, tmp_path / "csv2")
    assert [p.read_bytes() for p in paths] == [p.read_bytes() for p in again]


@settings(max_examples=40, deadline=None)
@given(
    values=hnp.arrays(np.int64, st.integers(1, 40), elements=st.integers(-(2**50), 2**50)),
    decimals=st.sampled_from([0, 1, 3]),
)
def test_vectorised_decimal_text_matches_integer_formatting(values, decimals):
    def expected(v: int) -> str:
        sign, a = ("-" if v < 0 else ""), abs(v)
        head, tail = divmod(a, 10**decimals)
        return sign + str(head) + (f".{tail:0{decimals}d}" if decimals else "")

    chars = io_csv._decimal_chars(values, decimals).T  # (S, W)
    got = [bytes(row[row != io_csv._PAD]).decode() for row in chars]
    assert got == [expected(int(v)) for v in values]


@settings(
    max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    positions=hnp.arrays(
        np.float32, (5, 3, 3), elements=st.floats(-5000, 5000, width=32, allow_subnormal=False)
    ),
    colors=hnp.arrays(np.uint8, (5, 3, 4)),
)
def test_csv_text_is_plain_decimal_within_half_a_millimetre(tmp_path, positions, colors):
    obj = SimpleNamespace(times=np.arange(5) * 0.25, positions=positions, colors=colors)
    paths = write_csv(obj, tmp_path / "h")
    number = re.compile(r"^-?(0|[1-9][0-9]*)\.[0-9]{3}$")
    for i, p in enumerate(paths):
        lines = p.read_text().splitlines()
        assert lines[0] == "t_ms,x,y,z,r,g,b" and len(lines) == 6
        rows = [line.split(",") for line in lines[1:]]
        assert [r[0] for r in rows] == ["0", "250", "500", "750", "1000"]
        for k, r in enumerate(rows):
            assert all(number.match(x) for x in r[1:4]), r
            assert r[1:4] != ["-0.000"] * 3 and "-0.000" not in r
            got = np.array(r[1:4], dtype=float)
            assert np.all(np.abs(got - positions[k, i].astype(float)) <= 5e-4 + 1e-9)
            assert [int(x) for x in r[4:7]] == colors[k, i, :3].tolist()


def test_interrupted_csv_export_leaves_the_folder_as_it_was(tmp_path, compiled, monkeypatch):
    folder = tmp_path / "csv"
    folder.mkdir()
    (folder / "drone_0000.csv").write_text("old")
    monkeypatch.setattr(io_csv, "_CSV_BATCH_BYTES", 1)  # one drone per batch
    real, calls = io_csv._csv_rows, []

    def failing(*args):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(io_csv, "_csv_rows", failing)
    with pytest.raises(KeyboardInterrupt):
        write_csv(compiled, folder)
    assert len(calls) == 3
    assert [p.name for p in folder.iterdir()] == ["drone_0000.csv"]
    assert (folder / "drone_0000.csv").read_text() == "old"


def test_csv_from_a_recording_matches_csv_from_the_compiled_show(tmp_path, compiled):
    write_mcap(tmp_path / "x.mcap", compiled)
    a = write_csv(compiled, tmp_path / "a")
    b = write_csv(read_mcap(tmp_path / "x.mcap"), tmp_path / "b")
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]


def test_npz_round_trip_and_determinism(tmp_path, compiled):
    write_npz(compiled, tmp_path / "a.npz")
    write_npz(compiled, tmp_path / "b.npz")
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    with np.load(tmp_path / "a.npz", allow_pickle=False) as z:
        assert str(z["name"]) == "tiny"
        np.testing.assert_array_equal(z["times"], compiled.times)
        np.testing.assert_array_equal(z["positions"], compiled.positions)
        assert z["positions"].dtype == np.float32
        np.testing.assert_array_equal(z["colors"], compiled.colors)
        np.testing.assert_array_equal(z["plan_positions"], compiled.plan.positions)
        assert tuple(z["plan_labels"]) == compiled.plan.labels


def test_npz_failure_keeps_old_file(tmp_path, compiled, monkeypatch):
    out = tmp_path / "a.npz"
    out.write_bytes(b"old")

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(np.lib.format, "write_array", boom)
    with pytest.raises(KeyboardInterrupt):
        write_npz(compiled, out)
    assert out.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.npz", "show"]


def test_bad_arrays_are_rejected(tmp_path, compiled):
    bad = SimpleNamespace(**{**vars(compiled), "colors": compiled.colors.astype(np.int32)})
    with pytest.raises(ValueError, match="colors"):
        write_mcap(tmp_path / "x.mcap", bad)
    bad = SimpleNamespace(**{**vars(compiled), "times": compiled.times[::-1].copy()})
    with pytest.raises(ValueError, match="increasing|start"):
        write_mcap(tmp_path / "x.mcap", bad)
    assert not (tmp_path / "x.mcap").exists()


# ------------------------------------------------------------------ independent reader


def node_reader_or_skip() -> str:
    """The node binary, or skip with the reason the TypeScript reader cannot run here."""
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed: the @mcap/core reader check needs Node.js")
    if not (JS_DIR / "node_modules" / "@mcap" / "core").is_dir():
        pytest.skip("@mcap/core is not installed: run `npm ci --prefix tests/js`")
    return node


@pytest.mark.parametrize("rate", [10.0, 3.0])  # 3 Hz: times that are not whole ns
def test_typescript_mcap_reader_sees_the_same_frames(tmp_path, rate):
    node = node_reader_or_skip()
    compiled = make_compiled(tmp_path / "show", rate=rate, land=4.0)
    out = tmp_path / "show.mcap"
    write_mcap(out, compiled)
    done = subprocess.run(
        [node, str(JS_DIR / "read_mcap.mjs"), str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    seen = json.loads(done.stdout)

    t = compiled.times.shape[0]
    ns = [str(v) for v in np.rint(compiled.times * 1e9).astype(np.int64)]
    drones = seen["topics"]["/drones"]
    assert drones["schema"] == "foxglove.PointCloud" and drones["encoding"] == "protobuf"
    assert drones["count"] == t
    assert drones["logTimes"] == ns and drones["publishTimes"] == ns
    frames = np.zeros(
        (t, compiled.positions.shape[1]), dtype=[("p", "<f4", (3,)), ("c", "u1", (4,))]
    )
    frames["p"], frames["c"] = compiled.positions, compiled.colors
    assert drones["dataSha256"] == [hashlib.sha256(f.tobytes()).hexdigest() for f in frames]
    assert seen["topics"]["/showc/scene"]["count"] == 1
    assert seen["statistics"]["messageCount"] == str(t + 1)
    assert seen["metadata"]["showc"] == read_mcap(out).metadata
    assert sorted(a["name"] for a in seen["attachments"]) == sorted(
        ["tiny.yaml", "assets/star.svg", export.PLAN_ATTACHMENT]
    )


# ------------------------------------------------------------------ the real pipeline


@pytest.fixture(scope="module")
def hello_compiled():
    try:
        from showc.pipeline import compile_show
    except ImportError as exc:  # until every stage has landed on this branch
        pytest.skip(f"the compile pipeline is not importable here: {exc}")
    return compile_show(REPO / "shows" / "hello.yaml")


def test_compiled_show_round_trips_through_mcap(tmp_path, hello_compiled):
    c = hello_compiled
    out = tmp_path / "hello.mcap"
    write_mcap(out, c)
    _, msgs, meta, atts = decode_all(out)
    frames = [d for _, topic, _, d in msgs if topic == "/drones"]
    assert len(frames) == len(c.times)
    pts = np.stack(
        [np.frombuffer(d.data, dtype=[("p", "<f4", (3,)), ("c", "u1", (4,))]) for d in frames]
    )
    np.testing.assert_array_equal(pts["p"], c.positions)
    np.testing.assert_array_equal(pts["c"], c.colors)
    assert meta["showc"]["verdict"] == ("pass" if c.report.ok else "fail")
    assert meta["showc"]["drones"] == str(c.positions.shape[1])
    assert "hello.yaml" in atts

    rec = read_mcap(out)
    np.testing.assert_array_equal(rec.positions, c.positions)
    assert rec.limits == c.limits and rec.plan.labels == c.plan.labels
    write_mcap(tmp_path / "again.mcap", c)
    assert (tmp_path / "again.mcap").read_bytes() == out.read_bytes()


def test_clashing_export_targets_are_refused_before_anything_is_written(tmp_path):
    """`--extract D --npz D` extracted the attachments, then failed on --npz and left them
    behind; `--csv D --npz D` likewise. Both are refused before any output exists."""
    from showc.io.outputs import refuse_clashing_targets
    from showc.model import InputError

    d = tmp_path / "out"
    for files, folders in (
        ({"--npz": str(d)}, {"--extract": str(d)}),
        ({"--npz": str(d)}, {"--csv": str(d)}),
        ({"--npz": str(d), "--skyc": str(tmp_path / "out/../out")}, {}),
    ):
        with pytest.raises(InputError, match="name the same path"):
            refuse_clashing_targets(files, folders)
    d.mkdir()
    with pytest.raises(InputError, match="--skyc writes a file, and this is a folder"):
        refuse_clashing_targets({"--skyc": str(d)}, {})
    assert list(d.iterdir()) == []
    refuse_clashing_targets({"--npz": str(tmp_path / "a.npz")}, {"--csv": str(d)})
    f = tmp_path / "show.yaml"  # found by the fuzz campaign: --extract .hidden --csv show.yaml
    f.write_text("x")
    with pytest.raises(InputError, match="--csv writes into a folder, and this is a file"):
        refuse_clashing_targets({}, {"--extract": str(d), "--csv": str(f)})
