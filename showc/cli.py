"""``showc`` command line: argument handling, printing and exit codes only.

Exit codes: 0 every limit holds, 1 a safety limit is violated, 2 invalid input or usage.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

from showc import __version__
from showc.show import InputError, ShowcError

EXIT_OK, EXIT_UNSAFE, EXIT_INPUT = 0, 1, 2


class _Progress:
    """Stage progress on stderr, only when stderr is a terminal."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.last = ""

    def __call__(self, stage: str, frac: float) -> None:
        if not self.enabled:
            return
        line = f"\r{stage:<24} {100 * frac:5.1f}%"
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


def _compile(path: str, args: argparse.Namespace):
    from showc.parse import load_show

    show = load_show(path)  # validate before importing the heavier stages
    from showc.pipeline import compile_show

    prog = _progress(args)
    try:
        return compile_show(show, progress=prog)
    finally:
        prog.done()


def _is_mcap(path: str) -> bool:
    return Path(path).suffix.lower() == ".mcap"


def _load(path: str, args: argparse.Namespace):
    """A compiled show (YAML) or a recording (MCAP) with a fresh verification report.

    Both have ``name, limits, plan, times, positions, colors, report``. An MCAP is checked
    against the limits in its own metadata, from the frames it actually holds.
    """
    if _is_mcap(path):
        from dataclasses import replace

        from showc.export import read_mcap
        from showc.verify import verify

        rec = read_mcap(path)
        return replace(
            rec,
            report=verify(
                rec.times,
                rec.positions,
                limits=rec.limits,
                plan=rec.plan,
                findings=rec.findings,
                name=rec.name,
            ),
        )
    return _compile(path, args)


def _printable(text: str) -> str:
    """Names come from files: never let them send escape sequences to the terminal."""
    return "".join(c if c.isprintable() else "?" for c in text)


def _header(data) -> str:
    n = data.positions.shape[1]
    dur = float(data.times[-1]) if len(data.times) else 0.0
    return f"{_printable(data.name)}: {n} drones, {dur:.1f} s, {len(data.times)} frames"


def cmd_compile(args: argparse.Namespace) -> int:
    from showc.export import write_mcap

    compiled = _compile(args.show, args)
    out = Path(args.output) if args.output else Path(args.show).with_suffix(".mcap")
    prog = _progress(args)
    try:
        write_mcap(out, compiled, progress=lambda frac: prog("write", frac))
    finally:
        prog.done()
    print(_header(compiled))
    for t in compiled.transitions:
        a = t.assignment
        print(
            f"  assign {t.label:<28} total {a.total_distance:9.1f} m   longest {a.max_distance:6.1f} m"
        )
    _print_planning(compiled)
    print(compiled.report.summary())
    size = out.stat().st_size / 1e6
    print(f"wrote {out} ({size:.1f} MB)")
    return EXIT_OK if compiled.ok else EXIT_UNSAFE


def _print_planning(compiled) -> None:
    """Problems found before verification that the report does not list.

    The report's summary opens with what was found while planning (crowded shapes, timing,
    formations underground), each with the violations it explains, so this prints only
    findings missing from the report (none for a compile), names made printable."""
    listed = {id(f) for f in getattr(compiled.report, "findings", ())}
    missing = [f for f in compiled.findings if id(f) not in listed]
    if missing:
        print(f"{len(missing)} problem(s) found while planning:")
        for f in missing[:10]:
            where = f" [{f.where}]" if f.where else ""
            print(_printable(f"  - {f.check}{where}: {f.message}"))
        if len(missing) > 10:
            print(f"  ... and {len(missing) - 10} more")


def _merge_junit(parts: list[tuple[str, str]]) -> str:
    """Combine each report's JUnit XML into one <testsuites> document."""
    root = ET.Element("testsuites", name="showc check")
    for file, xml in parts:
        doc = ET.fromstring(xml)
        suites = [doc] if doc.tag == "testsuite" else list(doc.iter("testsuite"))
        for s in suites:
            s.set("file", file)
            root.append(s)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def _refuse_overwriting_inputs(outputs: list[str | None], inputs: list[str]) -> None:
    """A report path that names an input (show file, MCAP) would destroy it: refuse."""
    given = {Path(f).resolve() for f in inputs}
    for out in outputs:
        if out and Path(out).resolve() in given:
            raise ShowcError(f"{out}: refusing to overwrite an input file with a report")


def cmd_check(args: argparse.Namespace) -> int:
    _refuse_overwriting_inputs([args.junit, args.plot], args.files)
    results = []
    for path in args.files:
        data = _load(path, args)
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
            if not _is_mcap(path):
                _print_planning(data)
            print(report.summary())
    if args.junit:
        _write_text(Path(args.junit), _merge_junit([(p, r.to_junit()) for p, _, r in results]))
    if args.plot:
        if len(results) != 1:
            raise ShowcError("--plot takes a single show")
        results[0][2].plot(args.plot)
    return EXIT_OK if all(r.ok for _, _, r in results) else EXIT_UNSAFE


def _write_text(path: Path, text: str) -> None:
    """Write atomically: a temporary file beside the target, renamed at the end."""
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    except OSError as e:
        raise ShowcError(f"{path}: cannot write: {e.strerror or e}") from None
    finally:
        tmp.unlink(missing_ok=True)


def cmd_preview(args: argparse.Namespace) -> int:
    from showc.preview import serve

    data = _load(args.show, args)

    def ready(url: str) -> None:
        print(f"showc preview of {data.name}: open {url}  (Ctrl-C to stop)", flush=True)

    serve(data, host=args.host, port=args.port, on_ready=ready)
    return EXIT_OK


def cmd_export(args: argparse.Namespace) -> int:
    from showc.export import extract_attachments, read_mcap, write_csv, write_npz

    if not (args.csv or args.npz or args.extract):
        raise ShowcError("nothing to export: give --csv DIR, --npz FILE and/or --extract DIR")
    if args.extract:
        if not _is_mcap(args.file):
            raise ShowcError("--extract takes a compiled SHOW.mcap")
        shown = extract_attachments(read_mcap(args.file), Path(args.extract))
        print(
            f"extracted the show and its assets to {args.extract}" + (f": {shown}" if shown else "")
        )
        if not (args.csv or args.npz):
            return EXIT_OK
    data = _load(args.file, args)
    if args.csv:
        write_csv(data, Path(args.csv))
        print(f"wrote {data.positions.shape[1]} CSV files to {args.csv}")
    if args.npz:
        write_npz(data, Path(args.npz))
        print(f"wrote {args.npz}")
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="showc",
        description="Compile, check, preview and export drone light shows.",
        epilog="Exit codes: 0 ok, 1 safety limit violated, 2 invalid input or usage.",
    )
    p.add_argument("--version", action="version", version=f"showc {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    c = sub.add_parser("compile", help="compile a show file to MCAP and verify it")
    c.add_argument("show", metavar="SHOW.yaml")
    c.add_argument("-o", "--output", metavar="OUT.mcap", help="default: beside the show")
    c.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    c.set_defaults(func=cmd_compile)

    k = sub.add_parser("check", help="verify shows (YAML or MCAP) against their limits")
    k.add_argument("files", nargs="+", metavar="SHOW.yaml|SHOW.mcap")
    k.add_argument("--json", action="store_true", help="print a machine-readable report")
    k.add_argument("--junit", metavar="FILE", help="write a JUnit XML report")
    k.add_argument("--plot", metavar="FILE", help="write a plot (.png or .html)")
    k.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    k.set_defaults(func=cmd_check)

    v = sub.add_parser("preview", help="watch the show in a browser")
    v.add_argument("show", metavar="SHOW.yaml|SHOW.mcap")
    v.add_argument("--host", default="127.0.0.1", help="default 127.0.0.1 (0.0.0.0 to share)")
    v.add_argument("--port", type=int, default=8080)
    v.set_defaults(func=cmd_preview)

    e = sub.add_parser("export", help="export a compiled show to CSV / NPZ")
    e.add_argument("file", metavar="SHOW.mcap|SHOW.yaml")
    e.add_argument("--csv", metavar="DIR", help="one CSV per drone: t_ms,x,y,z,r,g,b")
    e.add_argument("--npz", metavar="FILE", help="times, positions, colors as NumPy arrays")
    e.add_argument("--extract", metavar="DIR", help="write the show file and assets it carries")
    e.set_defaults(func=cmd_export)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except InputError as e:
        print(str(e), file=sys.stderr)  # FILE:LINE:COL: key: message, as compilers do
        return EXIT_INPUT
    except ShowcError as e:
        print(f"showc: {e}", file=sys.stderr)
        return EXIT_INPUT
    except OSError as e:  # unreadable input, unwritable output
        print(f"showc: {e.filename or ''}: {e.strerror or e}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("showc: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
