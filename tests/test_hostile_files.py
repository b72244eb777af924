"""Hostile MCAP files: made to write where they must not, block, cost gigabytes or crash.

Each case builds the hostile file, computes what it would cost or do independently (the
sizes the mcap writer recorded, the names it carries, the frame times it holds) and
asserts the clean refusal: exit 2, one line naming the file and the cause, nothing
written, and -- where a cost is bounded -- the time and peak memory of the process.
"""

from __future__ import annotations

import io
import os
import signal
import stat
import struct
import subprocess
import sys
import time
import zipfile
import zlib
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

from showc.cli import main
from showc.export import extract_attachments, read_mcap, write_mcap
from showc.show import InputError
from tests.test_export import make_compiled

ROOT = Path(__file__).resolve().parents[1]
MB = 1 << 20


def run_cli(capsys, *args) -> tuple[int, str, str]:
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def one_line(err: str, *needles: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


TIME = Path("/usr/bin/time")


def measured(*args, timeout: float = 120) -> tuple[int, str, float, float]:
    """``showc ARGS`` in a child process: (exit code, stderr, seconds, peak RSS in MB).

    The peak comes from /usr/bin/time, a small parent: a child forked from pytest itself
    would report pytest's own size as its peak. NaN when /usr/bin/time is missing.
    """
    cmd = [sys.executable, "-m", "showc.cli", *map(str, args)]
    if TIME.exists():
        cmd = [str(TIME), "-f", "@@peak %M", *cmd]
    t0 = time.monotonic()
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        start_new_session=True,
    )
    try:
        _, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # time and showc both: a blocked child must go
        proc.communicate()
        raise
    seconds = time.monotonic() - t0
    lines = stderr.splitlines()
    peak = float("nan")
    if lines and lines[-1].startswith("@@peak "):
        peak = int(lines.pop().split()[1]) / 1024
    err = "\n".join(ln for ln in lines if not ln.startswith("Command exited with"))
    return proc.returncode, err, seconds, peak


def bounded(seconds: float, peak: float) -> bool:
    """Within the budget of every refusal here: 30 s and 300 MB (Python with numpy, scipy
    and mcap imported is about 80 MB; each hostile file used to take 0.3-3.6 GB)."""
    return seconds < 30 and not peak >= 300


# --------------------------------------------------------------------------- crafting


@pytest.fixture(scope="module")
def base(tmp_path_factory) -> Path:
    """A small, valid showc MCAP: 6 drones, 41 frames at 10 Hz, tiny.yaml + assets/star.svg."""
    folder = tmp_path_factory.mktemp("base")
    out = folder / "base.mcap"
    write_mcap(out, make_compiled(folder / "show", n=6, rate=10.0, land=4.0))
    return out


def rewrite(src: Path, dst: Path, *, attachments=None, meta=None, frames=None, plan=None):
    """Copy ``src`` to ``dst`` with the mcap package's own writer, changing on the way:
    ``attachments(list of (name, media, data))``, ``meta`` (metadata updates),
    ``frames(list of (log_time, data))`` of /drones, ``plan`` (flight-plan NPZ bytes)."""
    with open(src, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        messages = [(ch.id, m.log_time, m.data) for _, ch, m in reader.iter_messages()]
        metadata = dict(next(m for m in reader.iter_metadata() if m.name == "showc").metadata)
        atts = [(a.name, a.media_type, a.data) for a in reader.iter_attachments()]
    drones = next(i for i, ch in summary.channels.items() if ch.topic == "/drones")
    if frames is not None:
        kept = frames([(t, d) for c, t, d in messages if c == drones])
        messages = [m for m in messages if m[0] != drones] + [(drones, t, d) for t, d in kept]
        metadata["frames"] = str(len(kept))
    if attachments is not None:
        atts = attachments(atts)
    if plan is not None:
        atts = [(n, m, plan if m.endswith("+npz") else d) for n, m, d in atts]
    metadata.update(meta or {})
    with open(dst, "wb") as f:
        w = Writer(f)
        w.start()
        schemas = {
            sid: w.register_schema(s.name, s.encoding, s.data) for sid, s in summary.schemas.items()
        }
        channels = {
            cid: w.register_channel(c.topic, c.message_encoding, schemas[c.schema_id], c.metadata)
            for cid, c in summary.channels.items()
        }
        for cid, t, data in sorted(messages, key=lambda m: m[1]):
            w.add_message(channels[cid], t, data, t)
        w.add_metadata("showc", metadata)
        for name, media, data in atts:
            w.add_attachment(0, 0, name, media, data)
        w.finish()
    return dst


def npy_header(dtype: str, shape: tuple[int, ...]) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        buf, {"descr": dtype, "fortran_order": False, "shape": shape}
    )
    return buf.getvalue()


def plan_npz(real: dict[str, np.ndarray], zeros: dict[str, tuple[str, tuple]]) -> bytes:
    """An NPZ with the arrays ``real`` and members of zeros streamed in (a deflate bomb
    costs its writer no memory either)."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for key, value in real.items():
            b = io.BytesIO()
            np.lib.format.write_array(b, value, allow_pickle=False)
            z.writestr(f"{key}.npy", b.getvalue())
        for key, (dtype, shape) in zeros.items():
            with z.open(f"{key}.npy", "w") as m:
                m.write(npy_header(dtype, shape))
                left = int(np.prod(shape)) * np.dtype(dtype).itemsize
                block = bytes(8 * MB)
                while left > 0:
                    m.write(block[: min(left, len(block))])
                    left -= len(block)
    return buf.getvalue()


def summary_crc_fixed(data: bytearray) -> bytearray:
    """Recompute the footer's summary CRC after editing the summary section."""
    summary_start = struct.unpack_from("<Q", data, len(data) - 8 - 20)[0]
    crc = zlib.crc32(bytes(data[summary_start : len(data) - 12]))
    struct.pack_into("<I", data, len(data) - 12, crc)
    return data


# --------------------------------------------------------------------------- extraction


@pytest.mark.parametrize(
    "name",
    [
        ".git/config",  # the next `git status` in DIR would run its fsmonitor command
        ".envrc",
        "assets/.hidden/x.svg",
        "conftest.py",  # pytest imports it
        "Makefile",
        "run.sh",
        "other.yaml",  # a YAML file that is not the show
        "assets/tiny.yaml",
        "a\x00b.svg",
        "\x1b]0;pwned\x07.svg",
        "\u202egvs.exe",
        "../escape.svg",
        "/etc/escape.svg",
        "a//b.svg",
        "a\\..\\b.svg",
        "c:evil.svg",
    ],
)
def test_extract_refuses_hostile_names_before_writing_anything(tmp_path, capsys, base, name):
    evil = rewrite(
        base,
        tmp_path / "evil.mcap",
        attachments=lambda a: [*a, (name, "text/plain", b"[core]\n\tfsmonitor = touch PWNED\n")],
    )
    with open(evil, "rb") as f:  # the truth: the file really carries that name
        assert name in {a.name for a in make_reader(f).iter_attachments()}
    out = tmp_path / "out"
    rc, _, err = run_cli(capsys, "export", evil, "--extract", out)
    assert rc == 2
    line = one_line(err, "refusing to extract this attachment")
    assert line.isprintable()  # control characters are shown escaped, never raw
    assert not out.exists()  # nothing written: not even the valid show file


def test_a_lone_surrogate_in_a_name_is_refused(tmp_path, base):
    rec = read_mcap(base)
    evil = replace(rec, attachments={**rec.attachments, "\udcff.svg": b"<svg/>"})
    with pytest.raises(InputError, match="control or invisible"):
        extract_attachments(evil, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_extract_writes_plain_files_of_the_show(tmp_path, capsys, base):
    out = tmp_path / "out"
    rc, stdout, _ = run_cli(capsys, "export", base, "--extract", out)
    assert rc == 0
    files = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert files == ["assets/star.svg", "tiny.yaml"]
    mask = os.umask(0)
    os.umask(mask)
    for p in out.rglob("*"):
        mode = stat.S_IMODE(p.stat().st_mode)
        assert mode == (0o755 if p.is_dir() else 0o644) & ~mask  # nothing executable
    assert f"{out / 'tiny.yaml'}" in stdout


def test_extract_never_overwrites(tmp_path, capsys, base):
    out = tmp_path / "out"
    out.mkdir()
    (out / "tiny.yaml").write_text("mine\n")
    rc, _, err = run_cli(capsys, "export", base, "--extract", out)
    assert rc == 2
    one_line(err, "tiny.yaml", "already exists")
    assert (out / "tiny.yaml").read_text() == "mine\n"
    assert not (out / "assets").exists()  # checked before anything was written


def test_extract_never_follows_a_symbolic_link(tmp_path, capsys, base):
    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    out.mkdir()
    elsewhere.mkdir()
    (out / "assets").symlink_to(elsewhere)
    rc, _, err = run_cli(capsys, "export", base, "--extract", out)
    assert rc == 2
    one_line(err, "symbolic link")
    assert not list(elsewhere.iterdir()) and not (out / "tiny.yaml").exists()


def test_a_link_planted_after_the_check_is_not_followed(tmp_path, base, monkeypatch):
    """The check and the writing are separate steps: a link created between them (a race)
    is still refused by O_NOFOLLOW, and what was already written is removed again."""
    from showc.io import attachments

    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    elsewhere.mkdir()
    real_check = attachments._check_targets

    def check_then_plant(root, names):
        real_check(root, names)
        root.mkdir()
        (root / "assets").symlink_to(elsewhere)

    monkeypatch.setattr(attachments, "_check_targets", check_then_plant)
    with pytest.raises(InputError, match="cannot extract"):
        extract_attachments(read_mcap(base), out)
    assert not list(elsewhere.iterdir())
    assert sorted(p.name for p in out.iterdir()) == ["assets"]  # only the planted link


# --------------------------------------------------------------------------- not a file


@pytest.mark.parametrize("command", [["check"], ["export", "--npz", "x.npz"], ["preview"]])
def test_a_fifo_is_refused_instead_of_blocking(tmp_path, command):
    fifo = tmp_path / "show.mcap"
    os.mkfifo(fifo)
    rc, err, seconds, _ = measured(command[0], fifo, *command[1:], timeout=60)
    assert rc == 2, err
    one_line(err, "show.mcap", "FIFO")
    assert seconds < 30


def test_a_device_and_a_directory_are_refused(tmp_path, capsys):
    if Path("/dev/zero").exists():
        rc, _, err = run_cli(capsys, "check", "/dev/zero")
        assert rc == 2  # not a .mcap: read as a show file, which refuses it too
        rc, _, err = run_cli(capsys, "export", "/dev/zero", "--npz", tmp_path / "x.npz")
        assert rc == 2
        with pytest.raises(InputError, match="is a device"):
            read_mcap("/dev/zero")
    (tmp_path / "d.mcap").mkdir()
    rc, _, err = run_cli(capsys, "check", tmp_path / "d.mcap")
    assert rc == 2
    one_line(err, "d.mcap", "directory")


# --------------------------------------------------------------------------- costs


def test_a_hundred_thousand_keyframes_are_refused_up_front(tmp_path, base):
    k = 100_000
    times = np.linspace(0.0, 4.0, k)
    bomb = plan_npz(
        {"times": times, "labels": np.array(["x"] * k)},
        {"positions": ("<f8", (k, 6, 3)), "colors": ("|u1", (k, 6, 4))},
    )
    evil = rewrite(base, tmp_path / "keys.mcap", plan=bomb)
    with open(evil, "rb") as f:
        frames = make_reader(f).get_summary().statistics.channel_message_counts
    assert max(frames.values()) == 41 and k > 41 + 64  # the truth: far more keyframes than frames
    rc, err, seconds, peak = measured("check", evil)
    assert rc == 2
    one_line(err, "keys.mcap", f"about {k} keyframes", "41 frames has at most 105")
    assert bounded(seconds, peak), (seconds, peak)


def test_a_deflate_bomb_in_the_flight_plan_is_refused_before_inflating(tmp_path, base):
    k = 4_000_000  # 576 MB of zeros in a few hundred kB
    bomb = plan_npz(
        {
            "times": np.array([0.0, 4.0]),
            "colors": np.zeros((2, 6, 4), np.uint8),
            "labels": np.array(["home", "land"]),
        },
        {"positions": ("<f8", (k, 6, 3))},
    )
    with zipfile.ZipFile(io.BytesIO(bomb)) as z:  # the truth, from the zip directory
        inflated = z.getinfo("positions.npy").file_size
    assert inflated > 500 * MB and len(bomb) < 2 * MB
    evil = rewrite(base, tmp_path / "bomb.mcap", plan=bomb)
    rc, err, seconds, peak = measured("check", evil)
    assert rc == 2
    one_line(err, "bomb.mcap", f"'positions' decompresses to {inflated} bytes")
    assert bounded(seconds, peak), (seconds, peak)


def _lying_zip(data: bytes, member: str, size: int) -> bytes:
    """``data`` with ``member``'s uncompressed size stated as ``size`` in both headers."""
    out = bytearray(data)
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        info = z.getinfo(member)
    assert out[info.header_offset : info.header_offset + 4] == b"PK\x03\x04"
    struct.pack_into("<I", out, info.header_offset + 22, size)  # local header
    at = out.find(b"PK\x01\x02")
    while at >= 0:  # central directory entries
        name_len = struct.unpack_from("<H", out, at + 28)[0]
        if out[at + 46 : at + 46 + name_len] == member.encode():
            struct.pack_into("<I", out, at + 24, size)
        at = out.find(b"PK\x01\x02", at + 4)
    return bytes(out)


def test_a_zip_header_that_understates_a_size_cannot_inflate_more(tmp_path, base):
    k = 2_000_000  # 288 MB of zeros, stated as 1 kB
    bomb = plan_npz(
        {
            "times": np.array([0.0, 4.0]),
            "colors": np.zeros((2, 6, 4), np.uint8),
            "labels": np.array(["home", "land"]),
        },
        {"positions": ("<f8", (k, 6, 3))},
    )
    lie = _lying_zip(bomb, "positions.npy", 1024)
    with zipfile.ZipFile(io.BytesIO(lie)) as z:
        assert z.getinfo("positions.npy").file_size == 1024
    evil = rewrite(base, tmp_path / "lie.mcap", plan=lie)
    rc, err, seconds, peak = measured("check", evil)
    assert rc == 2
    one_line(err, "lie.mcap", "flight plan attachment")
    assert bounded(seconds, peak), (seconds, peak)


def _bomb_frame(base: Path, dst: Path, size: int) -> tuple[Path, int]:
    """/drones frame 0 replaced by ``size`` zero bytes; returns the file and the
    uncompressed size the mcap writer recorded for that chunk."""
    rewrite(base, dst, frames=lambda fr: [(fr[0][0], bytes(size)), *fr[1:]])
    with open(dst, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    return dst, max(c.uncompressed_size for c in chunks)


def test_a_zstd_bomb_in_the_frames_is_refused_before_decompressing(tmp_path, base):
    evil, unpacked = _bomb_frame(base, tmp_path / "zbomb.mcap", 256 * MB)
    assert unpacked > 256 * MB and evil.stat().st_size < 2 * MB
    rc, err, seconds, peak = measured("check", evil)
    assert rc == 2
    one_line(err, "zbomb.mcap", "chunks decompress to", "compression bomb")
    assert bounded(seconds, peak), (seconds, peak)


def test_a_chunk_index_that_understates_its_size_is_refused(tmp_path, base):
    """zstd trusts the size in its own frame header, not the one the MCAP index states:
    a small stated size with a 256 MB frame would still inflate 256 MB."""
    evil, unpacked = _bomb_frame(base, tmp_path / "zlie.mcap", 256 * MB)
    data = bytearray(evil.read_bytes())
    with open(evil, "rb") as f:
        ci = max(make_reader(f).get_summary().chunk_indexes, key=lambda c: c.uncompressed_size)
    at = ci.chunk_start_offset + 1 + 8 + 16  # opcode, length, start and end times
    assert struct.unpack_from("<Q", data, at)[0] == unpacked
    struct.pack_into("<Q", data, at, 100)
    summary_start = struct.unpack_from("<Q", data, len(data) - 28)[0]
    old = struct.pack("<Q", unpacked)
    assert data.count(old, summary_start) == 1
    i = data.index(old, summary_start)
    data[i : i + 8] = struct.pack("<Q", 100)
    evil.write_bytes(summary_crc_fixed(data))
    rc, err, seconds, peak = measured("check", evil)
    assert rc == 2
    one_line(err, "zlie.mcap", f"a chunk decompresses to {unpacked} bytes, its index states 100")
    assert bounded(seconds, peak), (seconds, peak)


@pytest.mark.parametrize(
    ("meta", "says"),
    [
        ({"drones": "9" * 5000}, "should be a whole number"),
        ({"drones": "-6"}, "should be a whole number"),
        ({"drones": str(10**6)}, "showc reads at most 50000 drones"),
        ({"frames": str(10**8)}, "the metadata announces 100000000 frames"),
        ({"frame_rate": '"fast"'}, "frame_rate should be a number"),
        ({"formations": "[" + ",".join(["{}"] * 30_001) + "]"}, "formations (at most 30000)"),
    ],
)
def test_metadata_counts_are_bounded_before_allocating(tmp_path, capsys, base, meta, says):
    evil = rewrite(base, tmp_path / "meta.mcap", meta=meta)
    rc, _, err = run_cli(capsys, "check", evil)
    assert rc == 2
    one_line(err, "meta.mcap", says)


# --------------------------------------------------------------------------- time grid


def test_frames_off_the_stated_rate_are_refused(tmp_path, capsys, base):
    """Dropping a frame keeps the path piecewise linear but changes the acceleration the
    frames show; the file must say the rate its frames are at."""
    evil = rewrite(base, tmp_path / "gap.mcap", frames=lambda fr: fr[:20] + fr[21:])
    with open(evil, "rb") as f:
        times = [m.log_time for _, _, m in make_reader(f).iter_messages(topics=["/drones"])]
    assert times[20] == 2_100_000_000  # the truth: frame 20 is where 2.1 s was
    rc, _, err = run_cli(capsys, "check", evil)
    assert rc == 2
    one_line(err, "gap.mcap", "frame 20 is at 2.1 s", "10 Hz grid (2 s)")


def test_a_final_frame_at_land_between_grid_times_is_valid(tmp_path):
    c = make_compiled(tmp_path / "show", rate=10.0, land=4.05)
    assert np.isclose(c.times[-2], 4.0) and np.isclose(c.times[-1], 4.05)
    write_mcap(tmp_path / "l.mcap", c)
    np.testing.assert_allclose(read_mcap(tmp_path / "l.mcap").times, c.times, atol=1e-9)


def test_the_writer_refuses_frames_off_the_grid(tmp_path):
    c = make_compiled(tmp_path / "show")
    keep = np.ones(len(c.times), bool)
    keep[20] = False
    bad = SimpleNamespace(
        **{**vars(c), "times": c.times[keep], "positions": c.positions[keep]},
    )
    bad.colors = c.colors[keep]
    with pytest.raises(ValueError, match="off the 10 Hz grid"):
        write_mcap(tmp_path / "g.mcap", bad)
    assert not (tmp_path / "g.mcap").exists()


# --------------------------------------------------------------------------- CRCs


def test_a_changed_attachment_byte_fails_the_data_section_crc(tmp_path, base):
    """An attachment is outside every chunk: only the data-section CRC covers it."""
    data = bytearray(base.read_bytes())
    at = data.index(b"show: tiny")
    data[at] ^= 0x20
    bad = tmp_path / "flip.mcap"
    bad.write_bytes(bytes(data))
    with pytest.raises(InputError, match="data section CRC mismatch"):
        read_mcap(bad)


def test_a_changed_summary_byte_fails_the_summary_crc(tmp_path, base):
    data = bytearray(base.read_bytes())
    summary_start = struct.unpack_from("<Q", data, len(data) - 28)[0]
    data[summary_start + 20] ^= 0x01
    bad = tmp_path / "flip.mcap"
    bad.write_bytes(bytes(data))
    with pytest.raises(InputError, match="summary section CRC mismatch"):
        read_mcap(bad)


# --------------------------------------------------------------------------- confinement
# A glTF's buffers and images and an SVG's <image> / <use> may only reach files inside the
# show's folder. Every file the process opens while loading is recorded by an audit hook
# (it sees builtins.open, io.open and os.open alike), so "never read" is observed, not
# inferred from an error message.

_OPENED: list[str] | None = None


def _audit(event: str, args: tuple) -> None:
    if event == "open" and _OPENED is not None and isinstance(args[0], str | bytes | Path):
        _OPENED.append(os.fsdecode(args[0]))


sys.addaudithook(_audit)


def _opened_while(fn) -> tuple[object, list[str]]:
    global _OPENED
    _OPENED = []
    try:
        try:
            result: object = fn()
        except InputError as exc:
            result = exc
        return result, [os.path.realpath(p) for p in _OPENED]
    finally:
        _OPENED = None


def _triangle_gltf(uri: str, image: str | None = None) -> str:
    import json

    doc = {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": 44, "uri": uri}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
        ],
    }  # fmt: skip
    if image is not None:
        doc["images"] = [{"uri": image}]
        doc["textures"] = [{"source": 0}]
        doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
        doc["meshes"][0]["primitives"][0]["material"] = 0
    return json.dumps(doc)


_TRIANGLE = (
    np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes()
    + np.array([0, 1, 2, 0], np.uint16).tobytes()
)


@pytest.fixture
def outside(tmp_path):
    """(show folder, a folder beside it holding a valid buffer, texture and drawing)."""
    show, out = tmp_path / "show", tmp_path / "out"
    show.mkdir()
    out.mkdir()
    (out / "secret.bin").write_bytes(_TRIANGLE)
    (out / "secret.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 64)
    (out / "secret.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg"><rect id="a" width="9" height="9"/></svg>'
    )
    return show, out


@pytest.mark.parametrize(
    "uri, says",
    [
        ("../out/secret.bin", "a path outside the mesh's folder"),
        ("sub/../../out/secret.bin", "a path outside the mesh's folder"),
        ("{out}/secret.bin", "an absolute path outside"),
        ("file://{out}/secret.bin", "only files beside the mesh are read"),
        ("link.bin", "a link leading outside the mesh's folder"),
    ],
)
def test_a_gltf_buffer_outside_the_show_folder_is_never_read(outside, uri, says):
    from showc.shapes.mesh import load_mesh

    show, out = outside
    (show / "link.bin").symlink_to(out / "secret.bin")
    (show / "m.gltf").write_text(_triangle_gltf(uri.format(out=out)))
    result, opened = _opened_while(lambda: load_mesh(show / "m.gltf"))
    assert isinstance(result, InputError), result
    assert "m.gltf: cannot read mesh: refers to" in str(result) and says in str(result)
    assert "\n" not in str(result)
    assert not [p for p in opened if p.startswith(str(out.resolve()))], opened


def test_a_gltf_buffer_beside_it_is_read_and_a_texture_outside_is_not(outside):
    from showc.shapes.mesh import load_mesh

    show, out = outside
    (show / "ok.bin").write_bytes(_TRIANGLE)
    (show / "m.gltf").write_text(_triangle_gltf("ok.bin", image="../out/secret.png"))
    result, opened = _opened_while(lambda: load_mesh(show / "m.gltf"))
    assert not isinstance(result, InputError), result
    assert len(result.faces) == 1
    assert str((show / "ok.bin").resolve()) in opened
    assert not [p for p in opened if p.startswith(str(out.resolve()))], opened


@pytest.mark.parametrize(
    "element",
    [
        '<image xlink:href="../out/secret.png" width="9" height="9"/>',
        '<image href="{out}/secret.png" width="9" height="9"/>',
        '<image xlink:href="file://{out}/secret.png" width="9" height="9"/>',
        '<image xlink:href="link.png" width="9" height="9"/>',
        '<use xlink:href="../out/secret.svg#a"/>',
        '<use href="{out}/secret.svg#a"/>',
        '<use xlink:href="link.svg#a"/>',
        '<style>@import url("../out/secret.svg");</style>',
    ],
)
def test_an_svg_never_reads_a_file_it_refers_to(outside, element):
    from showc.shapes.svg import load_drawing

    show, out = outside
    (show / "link.png").symlink_to(out / "secret.png")
    (show / "link.svg").symlink_to(out / "secret.svg")
    (show / "d.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
        f'width="100" height="100">{element.format(out=out)}'
        '<rect width="50" height="40" fill="red"/></svg>'
    )
    result, opened = _opened_while(lambda: load_drawing(show / "d.svg"))
    assert not isinstance(result, InputError), result
    items, warnings = result
    assert len(items) == 1  # only the rect: nothing was pulled in from elsewhere
    mine = [p for p in opened if p.startswith(str(show.parent.resolve()))]
    assert mine == [str((show / "d.svg").resolve())]
    if "<style" not in element:
        assert any("not drawn" in w or "not followed" in w for w in warnings), warnings


def test_a_data_uri_image_is_neither_decoded_nor_drawn(tmp_path):
    """15 MB of base64 inside an <image>: under the file cap, dropped before svgelements."""
    import base64

    from showc.shapes.svg import load_drawing

    blob = base64.b64encode(b"\x89PNG\r\n\x1a\n" + os.urandom(11 * MB)).decode()
    (tmp_path / "d.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">'
        f'<image href="data:image/png;base64,{blob}" width="9" height="9"/>'
        '<rect width="50" height="40" fill="red"/></svg>'
    )
    t0 = time.process_time()
    items, warnings = load_drawing(tmp_path / "d.svg")
    assert time.process_time() - t0 < 10
    assert len(items) == 1 and any("<image>" in w for w in warnings)
