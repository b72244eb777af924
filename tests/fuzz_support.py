"""Run the showc CLI on untrusted files under hard limits and judge the outcome.

The fuzz campaign (tests/test_fuzz.py) needs thousands of CLI runs. Starting
``python -m showc.cli`` costs about a second of imports each time, so by default the runs go
through a *fork server*: one helper process imports showc once and forks a fresh child per
run. The child is a separate process with its own limits (``RLIMIT_AS``, ``RLIMIT_CPU``), its
own working folder and stdout/stderr files, and it runs exactly what ``python -m showc.cli``
runs (``showc.cli.main(argv)``, an uncaught exception printed as a traceback, exit 1).
``SHOWC_FUZZ_EXEC=1`` runs the real ``python -m showc.cli`` instead (slower, same checks).

A :class:`Run` records the exit code, stdout, stderr, wall time, peak RSS and peak virtual
size; :func:`problems` lists what is wrong with it (a traceback, an exit code outside
0/1/2, a timeout, the memory limit reached, leftover temporary or partial files).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Limits for one CLI run on a small hostile file (override for slow machines).
# RLIMIT_AS: a fresh ``python -m showc.cli`` maps ~0.35 GB before reading anything, so 2 GB
# total. The fork server's children start from the server's (larger) map and get the same
# headroom above it (MEM_HEADROOM).
MEM_LIMIT = int(os.environ.get("SHOWC_FUZZ_MEM_MB", "2048")) << 20
MEM_HEADROOM = MEM_LIMIT - (352 << 20)
RSS_BOUND = int(os.environ.get("SHOWC_FUZZ_RSS_MB", "1536")) << 20  # peak RSS, bytes
TIMEOUT = float(os.environ.get("SHOWC_FUZZ_TIMEOUT", "20"))  # wall seconds, then SIGKILL
EXEC = os.environ.get("SHOWC_FUZZ_EXEC", "") not in ("", "0")

_PRELOAD = (
    "showc.cli",
    "showc.parse",
    "showc.pipeline",
    "showc.export",
    "showc.verify",
    "showc.shapes",
    "showc.shapes.svg",
    "showc.shapes.mesh",
    "showc.shapes.text",
    "mcap.reader",
    "mcap_protobuf.decoder",
    "trimesh",
)


@dataclass(frozen=True)
class Run:
    """One CLI run: ``argv`` (after ``showc``), in folder ``cwd``."""

    argv: tuple[str, ...]
    cwd: str
    rc: int | None  # exit code; None when killed by a signal
    signal: int | None  # the signal that ended it (SIGKILL after a timeout)
    timed_out: bool
    wall: float  # s
    maxrss: int  # bytes, peak resident set size
    vmpeak: int | None  # bytes, peak virtual size (None if the child could not report it)
    vmlimit: int | None  # bytes, the RLIMIT_AS the child ran under
    stdout: str
    stderr: str
    files_before: frozenset[str] = field(default=frozenset())
    files_after: frozenset[str] = field(default=frozenset())
    changed: frozenset[str] = field(default=frozenset())  # files that existed and changed

    @property
    def new_files(self) -> set[str]:
        return set(self.files_after - self.files_before)

    def describe(self) -> str:
        err = self.stderr.strip()
        if len(err) > 3000:
            err = err[:1500] + "\n...\n" + err[-1500:]
        return (
            f"showc {' '.join(self.argv)}  (in {self.cwd})\n"
            f"rc={self.rc} signal={self.signal} timed_out={self.timed_out} "
            f"wall={self.wall:.2f}s maxrss={self.maxrss >> 20}MB "
            f"vmpeak={(self.vmpeak or 0) >> 20}MB\n"
            f"stdout (tail): {self.stdout[-600:]!r}\nstderr:\n{err}"
        )


# --------------------------------------------------------------------------- file listing


def _digests(folder: Path, names: frozenset[str]) -> dict[str, str]:
    out = {}
    for n in names:
        try:
            out[n] = hashlib.sha1((folder / n).read_bytes()).hexdigest()
        except OSError:
            out[n] = ""
    return out


def list_files(folder: Path) -> frozenset[str]:
    """Every file (not folder) under ``folder``, as paths relative to it."""
    out = set()
    for dirpath, _dirs, files in os.walk(folder):
        for f in files:
            out.add(os.path.relpath(os.path.join(dirpath, f), folder))
    return frozenset(out)


# --------------------------------------------------------------------------- the child


def _child_main(argv: list[str], stats_path: str, timeout: float, dump_every: float = 0) -> int:
    """What ``python -m showc.cli ARGV`` does, in this (forked) process."""
    import faulthandler
    import traceback

    faulthandler.enable(file=sys.stderr, all_threads=True)
    # Just before the parent's SIGKILL, show where the time went.
    # (every ``dump_every`` s when set, so that merely slow runs show where they spend it).
    every = dump_every if 0 < dump_every < timeout else max(0.5, timeout - 1.0)
    faulthandler.dump_traceback_later(every, repeat=every == dump_every, file=sys.stderr)
    rc = 1
    try:
        from showc.cli import main

        sys.argv = ["showc", *argv]
        if argv[:1] == ["__alloc__"]:  # harness self-test: touch this many bytes
            bytearray(int(argv[1]))
            rc = 0
        else:
            rc = main(argv)
        if rc is None:
            rc = 0
    except SystemExit as e:  # argparse usage errors exit 2 this way
        code = e.code
        if code is None:
            rc = 0
        elif isinstance(code, int):
            rc = code
        else:
            print(code, file=sys.stderr)
            rc = 1
    except BaseException:  # noqa: BLE001 - what the interpreter does with an uncaught error
        traceback.print_exc()
        rc = 1
    finally:
        faulthandler.cancel_dump_traceback_later()
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        except Exception:  # noqa: BLE001 - a closed stream must not hide the exit code
            pass
        _write_stats(stats_path)
    return rc if isinstance(rc, int) else 1


def _write_stats(path: str) -> None:
    try:
        status = Path("/proc/self/status").read_text()
        vals = {}
        for key in ("VmPeak", "VmHWM"):
            m = re.search(rf"^{key}:\s+(\d+) kB", status, re.M)
            if m:
                vals[key] = int(m.group(1)) << 10
        vals["limit"] = resource.getrlimit(resource.RLIMIT_AS)[0]
        Path(path).write_text(json.dumps(vals))
    except Exception:  # noqa: BLE001 - stats are best effort (memory may be exhausted)
        pass


def _vmsize() -> int:
    m = re.search(r"^VmSize:\s+(\d+) kB", Path("/proc/self/status").read_text(), re.M)
    return int(m.group(1)) << 10 if m else 0


def _limit_child(mem: int, timeout: float) -> None:
    os.setsid()
    resource.setrlimit(resource.RLIMIT_AS, (mem, mem))
    cpu = int(timeout * 2 + 5)
    resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 5))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def _wait(pid: int, timeout: float) -> tuple[int, resource.struct_rusage, bool, float]:
    t0 = time.monotonic()
    timed_out = False
    delay = 0.002
    while True:
        wpid, status, ru = os.wait4(pid, os.WNOHANG)
        if wpid == pid:
            return status, ru, timed_out, time.monotonic() - t0
        if not timed_out and time.monotonic() - t0 > timeout:
            timed_out = True
            for target in (lambda: os.killpg(pid, signal.SIGKILL), lambda: os.kill(pid, 9)):
                try:
                    target()
                except OSError:
                    pass
        time.sleep(delay)
        delay = min(0.02, delay * 1.5)


def _decode_status(status: int) -> tuple[int | None, int | None]:
    if os.WIFSIGNALED(status):
        return None, os.WTERMSIG(status)
    return os.WEXITSTATUS(status), None


def _fork_run(req: dict, close: tuple[int, ...] = ()) -> dict:
    """Fork a child that runs the CLI under limits; return what happened (JSON-able)."""
    io_dir = Path(req["io"])
    out_p, err_p, stats_p = (str(io_dir / n) for n in ("stdout", "stderr", "stats.json"))
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:  # child
        rc = 1
        try:
            for fd in close:  # the protocol pipes
                os.close(fd)
            _limit_child(_vmsize() + req["mem"] - MEM_LIMIT + MEM_HEADROOM, req["timeout"])
            os.chdir(req["cwd"])
            fd_in = os.open(os.devnull, os.O_RDONLY)
            fd_out = os.open(out_p, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            fd_err = os.open(err_p, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            os.dup2(fd_in, 0)
            os.dup2(fd_out, 1)
            os.dup2(fd_err, 2)
            for fd in (fd_in, fd_out, fd_err):
                os.close(fd)
            rc = _child_main(req["argv"], stats_p, req["timeout"], req.get("dump_every", 0))
        except BaseException:  # noqa: BLE001
            try:
                import traceback

                traceback.print_exc()
            finally:
                rc = 1
        os._exit(rc & 0xFF)
    status, ru, timed_out, wall = _wait(pid, req["timeout"])
    rc, sig = _decode_status(status)
    return {"rc": rc, "signal": sig, "timed_out": timed_out, "wall": wall, "maxrss": ru.ru_maxrss}


def serve() -> None:
    """The fork server: import showc once, then one forked CLI run per request line."""
    import importlib

    for mod in _PRELOAD:
        importlib.import_module(mod)
    _warm_up()
    proto_in = os.fdopen(os.dup(0), "r")
    proto_out = os.fdopen(os.dup(1), "w")
    devnull = os.open(os.devnull, os.O_RDWR)
    os.dup2(devnull, 0)  # nothing the children inherit reaches the protocol pipes
    os.dup2(devnull, 1)
    proto_out.write("ready\n")
    proto_out.flush()
    for line in proto_in:
        req = json.loads(line)
        res = _fork_run(req, (proto_in.fileno(), proto_out.fileno()))
        proto_out.write(json.dumps(res) + "\n")
        proto_out.flush()


def _warm_up() -> None:
    """Compile a tiny show once (numba kernels, lazy imports) so each child starts warm."""
    import tempfile

    from showc.export import read_mcap, write_mcap
    from showc.pipeline import compile_show

    with tempfile.TemporaryDirectory() as d:
        show = Path(d) / "warm.yaml"
        show.write_text(TINY_SHOW)
        write_mcap(Path(d) / "warm.mcap", compile_show(show))
        read_mcap(Path(d) / "warm.mcap")


TINY_SHOW = """\
show: tiny
drones: 4
timestep: 0.1
home: {spacing: 3.0}
formations:
  - name: a
    at: 10.0
    hold: 1.0
    shape: {circle: {radius: 5}}
    center: [0, 0, 10]
    color: "#ff2000"
land: 20.0
"""


class Runner:
    """Runs ``showc ARGV`` in a folder under the limits; see the module docstring."""

    def __init__(self, *, exec_mode: bool = EXEC) -> None:
        self.exec_mode = exec_mode
        self.proc: subprocess.Popen | None = None
        if not exec_mode:
            env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONHASHSEED="0")
            self.proc = subprocess.Popen(
                [sys.executable, "-c", "from tests.fuzz_support import serve; serve()"],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                text=True,
                cwd=str(ROOT),
                env=env,
            )
            assert self.proc.stdout is not None
            line = self.proc.stdout.readline()
            if line.strip() != "ready":
                raise RuntimeError(f"fork server did not start: {line!r}")

    def close(self) -> None:
        if self.proc is not None:
            assert self.proc.stdin is not None
            self.proc.stdin.close()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
            self.proc = None

    def __enter__(self) -> Runner:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def run(
        self,
        argv: list[str] | tuple[str, ...],
        cwd: Path,
        *,
        timeout: float = TIMEOUT,
        mem: int = MEM_LIMIT,
        dump_every: float = 0,
    ) -> Run:
        cwd = Path(cwd)
        io_dir = Path(str(cwd) + ".io")
        io_dir.mkdir(exist_ok=True)
        before = list_files(cwd)
        digests = _digests(cwd, before)
        argv = [str(a) for a in argv]
        req = {
            "argv": argv,
            "cwd": str(cwd),
            "io": str(io_dir),
            "mem": mem,
            "timeout": timeout,
            "dump_every": dump_every,
        }
        if self.exec_mode:
            res = self._exec(req)
        else:
            assert self.proc is not None and self.proc.stdin and self.proc.stdout
            self.proc.stdin.write(json.dumps(req) + "\n")
            self.proc.stdin.flush()
            line = self.proc.stdout.readline()
            if not line:
                raise RuntimeError("fork server died")
            res = json.loads(line)
        stats = {}
        with _suppress():
            stats = json.loads((io_dir / "stats.json").read_text())
        out = (io_dir / "stdout").read_text(errors="replace")
        err = (io_dir / "stderr").read_text(errors="replace")
        shutil.rmtree(io_dir, ignore_errors=True)
        return Run(
            argv=tuple(argv),
            cwd=str(cwd),
            rc=res["rc"],
            signal=res["signal"],
            timed_out=res["timed_out"],
            wall=res["wall"],
            maxrss=int(res["maxrss"]) << 10,
            vmpeak=stats.get("VmPeak"),
            vmlimit=stats.get("limit"),
            stdout=out,
            stderr=err,
            files_before=before,
            files_after=(after := list_files(cwd)),
            changed=frozenset(
                n for n, h in _digests(cwd, before & after).items() if digests[n] != h
            )
            | (before - after),
        )

    def _exec(self, req: dict) -> dict:
        """The real ``python -m showc.cli`` (used with SHOWC_FUZZ_EXEC=1)."""
        io_dir = Path(req["io"])
        wrapper = (
            "import runpy,sys,atexit;"
            f"from tests.fuzz_support import _write_stats as w;atexit.register(w,{str(io_dir / 'stats.json')!r});"
            "sys.argv=['showc',*sys.argv[1:]];runpy.run_module('showc.cli',run_name='__main__')"
        )
        env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONHASHSEED="0")
        with open(io_dir / "stdout", "wb") as fo, open(io_dir / "stderr", "wb") as fe:
            p = subprocess.Popen(
                [sys.executable, "-X", "faulthandler", "-c", wrapper, *req["argv"]],
                cwd=req["cwd"],
                stdin=subprocess.DEVNULL,
                stdout=fo,
                stderr=fe,
                env=env,
                preexec_fn=lambda: _limit_child(req["mem"], req["timeout"]),
            )
            status, ru, timed_out, wall = _wait(p.pid, req["timeout"])
            p.returncode = 0  # reaped by os.wait4 above
        rc, sig = _decode_status(status)
        return {
            "rc": rc,
            "signal": sig,
            "timed_out": timed_out,
            "wall": wall,
            "maxrss": ru.ru_maxrss,
        }


class _suppress:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> bool:
        return True


# --------------------------------------------------------------------------- judging


def _is_temp(name: str) -> bool:
    base = os.path.basename(name)
    return base.endswith(".tmp") or ".tmp" in base and base.startswith(".")


def problems(
    run: Run,
    *,
    allowed_outputs: set[str] = frozenset(),
    inputs: set[str] | None = None,
    rss_bound: int = RSS_BOUND,
    time_bound: float | None = None,
) -> list[str]:
    """What is wrong with ``run`` (empty when it behaved).

    ``allowed_outputs``: new files the command may leave (relative to its folder) when it
    exits 0 or 1; a name ending in ``/`` allows everything under that folder. Exit 2 must
    leave no new file at all (no half-written output). ``inputs``: files the command reads
    (default: every file that was there before), which must come out unchanged.
    """
    out: list[str] = []
    text = run.stdout + "\n" + run.stderr
    if run.timed_out:
        out.append(f"timeout: still running after {run.wall:.1f} s (killed)")
    elif time_bound is not None and run.wall > time_bound:
        out.append(f"slow: {run.wall:.1f} s > {time_bound:g} s")
    last = run.stderr.rstrip().rsplit("\n", 1)[-1].strip()
    dumping = last.startswith(("File", "Thread ")) or last.endswith("(most recent call first):")
    if run.signal == signal.SIGSEGV and "Timeout (" in run.stderr and dumping:
        # faulthandler's timed stack dump can crash the process it dumps: a slow run
        out.append(f"slow: {run.wall:.1f} s (crashed while dumping its stack)")
    elif run.signal is not None and not run.timed_out:
        out.append(f"signal: killed by {signal.Signals(run.signal).name}")
    if run.rc is not None and run.rc not in (0, 1, 2):
        out.append(f"exit-code: {run.rc} (allowed 0, 1, 2)")
    if "Traceback (most recent call last)" in text and not run.timed_out:
        out.append("traceback: an uncaught exception")
    if "Fatal Python error" in text and not run.timed_out:
        out.append("fatal: Fatal Python error")
    if "MemoryError" in text or "Unable to allocate" in text or "std::bad_alloc" in text:
        out.append("oom: ran out of memory (MemoryError or a failed allocation)")
    if run.vmpeak and run.vmlimit and run.vmpeak >= run.vmlimit - (64 << 20):
        out.append(f"vm-limit: reached the address-space limit (VmPeak {run.vmpeak >> 20} MB)")
    if run.maxrss > rss_bound:
        out.append(f"rss: peak RSS {run.maxrss >> 20} MB > {rss_bound >> 20} MB")
    touched = run.changed if inputs is None else run.changed & set(inputs)
    if touched:
        out.append(f"input-modified: {sorted(touched)[:5]} changed or vanished")
    new = run.new_files
    temps = sorted(f for f in new if _is_temp(f) and f not in allowed_outputs)
    if temps:
        out.append(f"temp-files: left behind {temps[:5]}")
    if run.rc == 2 and new:
        out.append(f"partial-output: exit 2 but new files were written: {sorted(new)[:5]}")
    elif run.rc in (0, 1):

        def ok(f: str) -> bool:
            return (
                "*" in allowed_outputs
                or f in allowed_outputs
                or any(a.endswith("/") and f.startswith(a) for a in allowed_outputs)
            )

        extra = sorted(f for f in new if not ok(f) and not _is_temp(f))
        if extra:
            out.append(f"unexpected-output: {extra[:5]}")
    return out


_FRAME = re.compile(r'File "([^"]+)", line (\d+),? in (\S+)')


def signature(run: Run, probs: list[str]) -> str:
    """A short key that groups runs failing the same way at the same place."""
    kinds = sorted({p.split(":")[0] for p in probs})
    text = run.stderr
    if "most recent call first" in text:  # faulthandler dumps (slow, timeout): use the last
        dump = text.rsplit("most recent call first", 1)[1]
        frames = _FRAME.findall(dump)[::-1]  # innermost first there
    else:
        frames = _FRAME.findall(text)
    showc_frames = [f for f in frames if "/showc/" in f[0]]
    where = ""
    if showc_frames:
        f = showc_frames[-1]
        where = f"{f[0].split('/showc/', 1)[1]}:{f[2]}"
    elif frames:
        f = frames[-1]
        where = f"{Path(f[0]).name}:{f[2]}"
    exc = ""
    if "traceback" in kinds:
        tail = [ln for ln in text.strip().splitlines() if ln and not ln.startswith(" ")]
        if tail:
            exc = re.split(r"[:(]", tail[-1], maxsplit=1)[0].strip()
    cmd = run.argv[0] if run.argv else ""
    return "|".join(x for x in (cmd, "+".join(kinds), exc, where) if x)


def slug(sig: str) -> str:
    clean = re.sub(r"[^A-Za-z0-9]+", "-", sig).strip("-")[:60]
    return f"{clean}-{hashlib.sha1(sig.encode()).hexdigest()[:8]}"


if __name__ == "__main__":  # pragma: no cover
    serve()


# --------------------------------------------------------------------------- YAML writing


class Raw(str):
    """A YAML token written verbatim (``.nan``, ``0xfff...``, ``*alias``, ``!!binary ...``)."""


_PLAIN = re.compile(r"[A-Za-z_][A-Za-z0-9_ .\-/]*")
_YAML_WORDS = {
    "y", "n", "yes", "no", "on", "off", "true", "false", "null", "nan", "inf", "~",
}  # fmt: skip


def yaml_scalar(value: object, *, ascii_only: bool = False) -> str:
    """One scalar in YAML (1.2) syntax; strings double-quoted unless plainly safe."""
    if isinstance(value, Raw):
        return str(value)
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if value != value:
            return ".nan"
        if value in (float("inf"), float("-inf")):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)
    s = str(value)
    if _PLAIN.fullmatch(s) and s.lower() not in _YAML_WORDS and s == s.strip():
        return s
    has_surrogate = any(0xD800 <= ord(c) <= 0xDFFF for c in s)
    return json.dumps(s, ensure_ascii=ascii_only or has_surrogate)


def _flow_ok(v: object) -> bool:
    return (
        isinstance(v, list) and 0 < len(v) <= 8 and all(not isinstance(x, dict | list) for x in v)
    )


def to_yaml(doc: object, *, indent: int = 0, ascii_only: bool = False) -> str:
    """``doc`` (dicts, lists, scalars, :class:`Raw`) as block-style YAML text."""
    pad = " " * indent
    if isinstance(doc, dict):
        if not doc:
            return pad + "{}\n"
        out = []
        for k, v in doc.items():
            key = yaml_scalar(k, ascii_only=ascii_only)
            if isinstance(v, dict) and v:
                out.append(f"{pad}{key}:\n" + to_yaml(v, indent=indent + 2, ascii_only=ascii_only))
            elif isinstance(v, list) and v and not _flow_ok(v):
                out.append(f"{pad}{key}:\n" + to_yaml(v, indent=indent + 2, ascii_only=ascii_only))
            else:
                out.append(f"{pad}{key}: {_inline(v, ascii_only)}\n")
        return "".join(out)
    if isinstance(doc, list):
        if not doc:
            return pad + "[]\n"
        out = []
        for v in doc:
            if isinstance(v, dict | list) and v and not _flow_ok(v):
                body = to_yaml(v, indent=indent + 2, ascii_only=ascii_only)
                out.append(pad + "- " + body[indent + 2 :])
            else:
                out.append(f"{pad}- {_inline(v, ascii_only)}\n")
        return "".join(out)
    return pad + _inline(doc, ascii_only) + "\n"


def _inline(v: object, ascii_only: bool) -> str:
    if isinstance(v, list):
        return "[" + ", ".join(_inline(x, ascii_only) for x in v) + "]"
    if isinstance(v, dict):
        return (
            "{"
            + ", ".join(
                f"{yaml_scalar(k, ascii_only=ascii_only)}: {_inline(x, ascii_only)}"
                for k, x in v.items()
            )
            + "}"
        )
    return yaml_scalar(v, ascii_only=ascii_only)


def encode_text(text: str) -> bytes:
    """UTF-8, with lone surrogates written as their (invalid) 3-byte forms."""
    return text.encode("utf-8", "surrogatepass")
