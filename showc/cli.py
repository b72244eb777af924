"""``showc`` command line: argument handling, printing and exit codes only.

Exit codes: 0 every limit holds, 1 a safety limit is violated, 2 invalid input or usage.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from showc import __version__
from showc.io.outputs import Inputs, Output, refuse_clashing_targets, refuse_overwriting_inputs
from showc.model import InputError, ShowcError

if TYPE_CHECKING:
    from showc.model.frames import Frames
    from showc.pipeline import CompiledShow

EXIT_OK, EXIT_UNSAFE, EXIT_INPUT = 0, 1, 2
EXIT_INTERRUPTED, EXIT_PIPE = 130, 141  # 128 + SIGINT, 128 + SIGPIPE: neither reads as a verdict


def _escape(text: str, keep: str = "") -> str:
    """``text`` safe for a terminal: every character that is not printable (control
    characters such as ESC or NUL, lone surrogates, bidirectional overrides...) except
    those in ``keep`` is written as its Python escape (``\\x1b``, ``\\u202e``)."""
    if text.isprintable():
        return text
    out = []
    for c in text:
        if c.isprintable() or c in keep:
            out.append(c)
        else:
            o = ord(c)
            out.append(
                f"\\x{o:02x}" if o < 0x100 else f"\\u{o:04x}" if o < 0x10000 else f"\\U{o:08x}"
            )
    return "".join(out)


class _SafeStream:
    """A text stream that escapes what it is given (``_escape``, newlines kept): names,
    keys and messages come from files, and must never send escape sequences to the
    terminal, whichever code prints them."""

    def __init__(self, stream) -> None:
        self._stream = stream

    def write(self, text: str) -> int:
        self._stream.write(_escape(text, keep="\n"))
        return len(text)

    def __getattr__(self, name: str):
        return getattr(self._stream, name)


class _Parser(argparse.ArgumentParser):
    """argparse quotes the user's arguments in its errors: escape them too."""

    def _print_message(self, message: str, file=None) -> None:
        super()._print_message(_escape(message, keep="\n") if message else message, file)


class _Progress:
    """Stage progress on stderr, only when stderr is a terminal."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.last = ""

    def __call__(self, stage: str, frac: float) -> None:
        if not self.enabled:
            return
        line = f"\r{_escape(stage):<24} {100 * frac:5.1f}%"  # stage names hold formation names
        if line != self.last:
            sys.stderr.write(line)
            sys.stderr.flush()
            self.last = line

    def done(self) -> None:
        if self.enabled and self.last:
            sys.stderr.write("\r" + " " * len(self.last) + "\r")
            sys.stderr.flush()
            self.last = ""


def _progress(args: argparse.Namespace) -> _Progress:
    return _Progress(sys.stderr.isatty() and not getattr(args, "quiet", False))


def _guard(outputs: Sequence[Output]) -> Callable[[Inputs], None]:
    """The ``on_inputs`` hook that refuses ``outputs`` overwriting an input of the command."""
    return lambda inputs: refuse_overwriting_inputs(outputs, inputs)


def _compile(path: str, args: argparse.Namespace, outputs: Sequence[Output] = ()) -> CompiledShow:
    """The compiled show file ``path``, with progress on stderr (:func:`compile_file`)."""
    from showc.checking import compile_file

    prog = _progress(args)
    try:
        return compile_file(path, progress=prog, on_inputs=_guard(outputs))
    finally:
        prog.done()


def _load(path: str, args: argparse.Namespace, outputs: Sequence[Output] = ()) -> Frames:
    """A compiled show (YAML) or a recording (MCAP) with its verification report
    (:func:`showc.checking.check`). ``outputs`` (the files the command will write) are
    refused before any work when one of them is an input: the show file, one of its
    assets, or the MCAP."""
    from showc.checking import check

    prog = _progress(args)
    try:
        return check(path, progress=prog, on_inputs=_guard(outputs), limits_file=args.limits)[0]
    finally:
        prog.done()


def _header(data) -> str:
    n = data.positions.shape[1]
    dur = float(data.times[-1]) if len(data.times) else 0.0
    return f"{_escape(data.name)}: {n} drones, {dur:.1f} s, {len(data.times)} frames"


def cmd_compile(args: argparse.Namespace) -> int:
    from showc.io.mcap_write import write_mcap
    from showc.pipeline import Stopwatch, stage_summary

    out = Path(args.output) if args.output else Path(args.show).with_suffix(".mcap")
    compiled = _compile(args.show, args, [Output(p) for p in (str(out), args.skyc) if p])
    prog, watch = _progress(args), Stopwatch()
    try:
        with watch.stage("export"):
            write_mcap(out, compiled, progress=lambda frac: prog("write", frac))
    finally:
        prog.done()
    print(_header(compiled))
    for t in compiled.transitions:
        a = t.assignment
        print(f"  assign {t.label:<28} total {a.total_distance:9.1f} m", end="")
        print(f"   longest {a.max_distance:6.1f} m")
    _print_planning(compiled)
    print(compiled.report.summary())
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB)")
    _skyc(args, compiled, compiled.show)
    print(stage_summary([*compiled.stages, *watch.stages]))
    return EXIT_OK if compiled.ok else EXIT_UNSAFE


def _skyc(args: argparse.Namespace, data, show) -> None:
    if args.skyc:  # a Skybrush show file (.skyc) beside the other outputs
        from showc.io.skyc_check import curves_pass  # refit until the curves pass too
        from showc.io.skyc_write import write_skyc

        judge = curves_pass(data.limits) if getattr(data, "ok", None) is not False else None
        print(write_skyc(args.skyc, data, show=show, tolerance=args.tolerance, accept=judge))


def _print_planning(compiled) -> None:
    """Problems found before verification that the report does not list.

    The report's summary opens with what was found while planning (crowded shapes, timing,
    formations underground), each with the violations it explains, so this prints only
    findings missing from the report (none for a compile), names made printable."""
    listed = {id(f) for f in compiled.report.findings}
    missing = [f for f in compiled.findings if id(f) not in listed]
    if missing:
        print(f"{len(missing)} problem(s) found while planning:")
        for f in missing[:10]:
            where = f" [{f.where}]" if f.where else ""
            # Escaped here too: the caller's stdout need not be main's escaping stream.
            print(_escape(f"  - {f.check}{where}: {f.message}"))
        if len(missing) > 10:
            print(f"  ... and {len(missing) - 10} more")


def cmd_check(args: argparse.Namespace) -> int:
    from showc.checking import is_flown, is_mcap

    outputs = [Output(p) for p in (args.junit, args.plot) if p]
    results = []
    for path in args.files:
        data = _load(path, args, outputs)
        results.append((path, data, data.report))
    if args.json:
        docs = []
        for path, _, report in results:
            d = report.to_dict()
            d["file"] = path
            docs.append(d)
        print(json.dumps(docs[0] if len(docs) == 1 else docs, indent=2, sort_keys=True))
    else:
        for path, data, report in results:
            print(f"{path}: {_header(data)}")
            if not (is_mcap(path) or is_flown(path)):
                _print_planning(data)
            print(report.summary())
    if args.junit:
        from showc.io.atomic import write_text
        from showc.render.junit import merge_junit

        write_text(Path(args.junit), merge_junit([(p, r.to_junit()) for p, _, r in results]))
    if args.plot:
        if len(results) != 1:
            raise ShowcError("--plot takes a single show")
        results[0][2].plot(args.plot)
    return EXIT_OK if all(r.ok for _, _, r in results) else EXIT_UNSAFE


def cmd_preview(args: argparse.Namespace) -> int:
    from showc.preview import check_address, serve

    address = check_address(args.host, args.port)  # before loading: a bad address fails fast
    if address.exposed:
        where = (
            f"every network interface ({address.bind})"
            if address.all_interfaces
            else f"{address.bind}, an address other machines can reach"
        )
        _error(
            f"showc: warning: --host {args.host} listens on {where}: anyone who can reach "
            "this machine can watch the preview"
        )
    data = _load(args.show, args)
    if args.trial is not None:  # a robustness trial, flown again from its seed
        from showc.commands.robustness import replay_trial

        data = replay_trial(data, args)

    def ready(url: str) -> None:
        print(f"showc preview of {data.name}: open {url}  (Ctrl-C to stop)", flush=True)

    serve(data, host=args.host, port=args.port, on_ready=ready)
    return EXIT_OK


def cmd_export(args: argparse.Namespace) -> int:
    from showc.checking import is_mcap, read_recording
    from showc.io.attachments import extract_attachments
    from showc.io.csv import write_csv
    from showc.io.npz import write_npz

    if not (args.csv or args.npz or args.extract or args.skyc):
        raise ShowcError("nothing to export: give --csv DIR, --npz, --skyc FILE, --extract DIR")
    if args.extract and not is_mcap(args.file):
        raise ShowcError("--extract takes a compiled SHOW.mcap")
    files, folders = {"--npz": args.npz, "--skyc": args.skyc}, {"--csv": args.csv}
    refuse_clashing_targets(files, {**folders, "--extract": args.extract})  # before writing
    outputs = [Output(p) for p in (args.npz, args.skyc) if p]
    outputs += [Output(args.csv, csv_folder=True)] if args.csv else []
    if is_mcap(args.file):  # the frames as recorded; exporting them needs no verdict
        data = read_recording(args.file, on_inputs=_guard(outputs))
    else:
        data = _compile(args.file, args, outputs)
    if args.extract:
        shown = extract_attachments(data, Path(args.extract))
        print(
            f"extracted the show and its assets to {args.extract}" + (f": {shown}" if shown else "")
        )
    if args.csv:
        write_csv(data, Path(args.csv))
        print(f"wrote {data.positions.shape[1]} CSV files to {args.csv}")
    if args.npz:
        write_npz(data, Path(args.npz))
        print(f"wrote {args.npz}")
    _skyc(args, data, getattr(data, "show", None))
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="showc",
        description="Compile, check, preview and export drone light shows.",
        epilog="Exit codes: 0 ok, 1 safety limit violated, 2 invalid input or usage "
        "(130 interrupted, 141 output pipe closed).",
    )
    p.add_argument("--version", action="version", version=f"showc {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    c = sub.add_parser("compile", help="compile a show file to MCAP and verify it")
    c.add_argument("show", metavar="SHOW.yaml")
    c.add_argument("-o", "--output", metavar="OUT.mcap", help="default: beside the show")
    c.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    c.set_defaults(func=cmd_compile)

    k = sub.add_parser("check", help="verify shows (YAML or MCAP) against their limits")
    k.add_argument("files", nargs="+", metavar="SHOW.yaml|SHOW.mcap|SHOW.skyc|CSVDIR|CSV.zip")
    k.add_argument("--json", action="store_true", help="print a machine-readable report")
    k.add_argument("--junit", metavar="FILE", help="write a JUnit XML report")
    k.add_argument("--plot", metavar="FILE", help="write a plot (.png or .html)")
    k.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    k.set_defaults(func=cmd_check)

    v = sub.add_parser("preview", help="watch the show in a browser")
    v.add_argument("show", metavar="SHOW.yaml|SHOW.mcap|SHOW.skyc|CSVDIR|CSV.zip")
    for q in (k, v):
        q.add_argument("--limits", metavar="FILE.yaml", help="limits for .skyc / CSV files")
    v.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to listen on; default 127.0.0.1 (this machine only); 0.0.0.0 shares "
        "it with the network",
    )
    v.add_argument("--port", type=int, default=8080)
    v.add_argument("--trial", type=int, metavar="SEED", help="replay a robustness trial")
    from showc.commands.robustness import add_disturbance_args

    add_disturbance_args(v)
    v.set_defaults(func=cmd_preview)

    e = sub.add_parser("export", help="export a compiled show to CSV / NPZ")
    e.add_argument("file", metavar="SHOW.mcap|SHOW.yaml")
    e.add_argument("--csv", metavar="DIR", help="one CSV per drone: t_ms,x,y,z,r,g,b")
    e.add_argument("--npz", metavar="FILE", help="times, positions, colors as NumPy arrays")
    e.add_argument("--extract", metavar="DIR", help="write the show file and assets it carries")
    for q in (c, e):
        q.add_argument("--skyc", metavar="OUT.skyc", help="a Skybrush show: curves, light bytecode")
        q.add_argument("--tolerance", type=float, default=0.05, help="--skyc curve deviation, m")
    e.set_defaults(func=cmd_export)

    from showc.commands import register_all  # later subcommands, one module each

    register_all(sub)
    return p


def _error(message: str) -> None:
    """One line on stderr, escaped: file names and messages may hold anything."""
    print(_escape(message.rstrip("\n")), file=sys.stderr)


def _silence_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null so the interpreter's final flush
    does not print a second BrokenPipeError."""
    with contextlib.suppress(AttributeError, OSError, ValueError, io.UnsupportedOperation):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.__stdout__.fileno())


def _exit_now(code: int) -> None:
    """Flush and end the process with ``code``. After a Ctrl-C, CPython (3.11) kills itself
    with SIGINT at exit instead of using the exit code when the interrupt landed in code
    run by exec() (dataclasses and pydantic build functions that way while importing),
    even though the KeyboardInterrupt was caught; the temporary files are already gone."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(code)


def _interrupted(exc: BaseException) -> bool:
    """True when a KeyboardInterrupt is in ``exc``'s chain: Python 3.11 re-raises a Ctrl-C
    that lands in class creation during an import as ``RuntimeError: Error calling
    __set_name__``, which must still end as an interruption (130), not as a bug."""
    seen: set[int] = set()
    e: BaseException | None = exc
    while e is not None and id(e) not in seen:
        if isinstance(e, KeyboardInterrupt):
            return True
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return False


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    stdout = sys.stdout
    sys.stdout = _SafeStream(stdout)
    try:
        code = args.func(args)
        sys.stdout.flush()  # a closed pipe shows here, not at exit after main returned
        return code
    except InputError as e:
        _error(str(e))  # FILE:LINE:COL: key: message, as compilers do
        return EXIT_INPUT
    except ShowcError as e:
        _error(f"showc: {e}")
        return EXIT_INPUT
    except BrokenPipeError:  # before OSError, of which it is a subclass
        _silence_stdout()
        return EXIT_PIPE
    except OSError as e:  # unreadable input, unwritable output
        _error(f"showc: {e.filename or ''}: {e.strerror or e}")
        return EXIT_INPUT
    except KeyboardInterrupt:
        _error("showc: interrupted")
        if argv is None:  # showc itself, not a caller in Python: exit 130 now
            _exit_now(EXIT_INTERRUPTED)
        return EXIT_INTERRUPTED
    except MemoryError:
        _error("showc: out of memory (the show or file is too large for this machine)")
        return EXIT_INPUT
    except Exception as e:  # noqa: BLE001 - a bug: one line and exit 2, never 1 ("unsafe")
        if _interrupted(e):  # a Ctrl-C that Python re-raised as another error (in an import)
            _error("showc: interrupted")
            if argv is None:
                _exit_now(EXIT_INTERRUPTED)
            return EXIT_INTERRUPTED
        first = str(e).splitlines()[0] if str(e) else ""
        _error(
            f"showc: internal error: {type(e).__name__}{': ' + first if first else ''} "
            f"(a bug in showc {__version__}: please report it with the command and its input)"
        )
        return EXIT_INPUT
    finally:
        sys.stdout = stdout


if __name__ == "__main__":
    sys.exit(main())
