"""Regenerate the golden files of the bundled shows: ``python tests/golden/regen.py``.

For every ``shows/NAME.yaml`` this runs the CLI in-process, from the repository root with
the relative path ``shows/NAME.yaml`` (so that nothing machine-dependent reaches the
output), and writes into ``tests/golden/``:

- ``NAME.report.json``: stdout of ``showc check shows/NAME.yaml --json``;
- ``NAME.junit.xml``: the file written by ``showc check shows/NAME.yaml --junit FILE``;
- ``NAME.metadata.json``: every metadata record of the MCAP written by
  ``showc compile shows/NAME.yaml -o NAME.mcap``, in file order, as
  ``[{"name": ..., "metadata": {key: value}}]`` (the values are the record's own strings),
  pretty-printed with sorted keys;
- ``mcap.sha256``: ``sha256sum``-style lines ``HASH  NAME.mcap`` for every bundled show.

Nothing in these outputs depends on the wall clock, the folder or the hash seed (checked
by compiling twice, from another folder with absolute paths, and under other
PYTHONHASHSEEDs): the only run-dependent field is the path the user typed, which appears
as ``file`` in the JSON report and the JUnit ``<testsuite file=...>``; running from the
repository root with a relative path fixes it to ``shows/NAME.yaml``.

Review what changed with ``git diff tests/golden`` before committing. ``tests/test_golden.py``
compares these files byte for byte (it imports ``render`` from here, so the test and the
regeneration cannot drift apart).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden"
SHOWS = ROOT / "shows"
KINDS = ("report.json", "junit.xml", "metadata.json")
SHA_FILE = "mcap.sha256"
HEAVY = ("record",)  # shows/record.yaml: 20,000 drones x 10 min, too heavy for the suite


def bundled_shows() -> list[str]:
    """Names of the bundled shows (``shows/*.yaml`` stems), sorted; not the record-scale
    show (``HEAVY``: minutes and gigabytes, checked by its own CI step, bytes not pinned)."""
    return sorted(p.stem for p in SHOWS.glob("*.yaml") if p.stem not in HEAVY)


def run_cli(*argv: str) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``showc ARGV`` run in this process."""
    from showc.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def metadata_records(mcap: Path) -> list[dict]:
    """Every metadata record of ``mcap`` in file order: [{"name", "metadata"}]."""
    from mcap.reader import make_reader

    with mcap.open("rb") as f:
        return [
            {"name": m.name, "metadata": dict(m.metadata)} for m in make_reader(f).iter_metadata()
        ]


def render(name: str, workdir: Path) -> dict[str, object]:
    """The golden outputs of show ``name``, computed now.

    Returns ``{"report.json": str, "junit.xml": str, "metadata.json": str,
    "sha256": str, "check_code": int, "compile_code": int, "mcap": Path}``; the MCAP is
    written to ``workdir``.
    """
    show = f"shows/{name}.yaml"
    junit = workdir / f"{name}.junit.xml"
    mcap = workdir / f"{name}.mcap"
    with contextlib.chdir(ROOT):
        check_code, report, err = run_cli("check", show, "--json", "--junit", str(junit), "-q")
        if check_code not in (0, 1):
            raise RuntimeError(f"showc check {show} exited {check_code}: {err}")
        compile_code, _, err = run_cli("compile", show, "-o", str(mcap), "-q")
        if compile_code not in (0, 1):
            raise RuntimeError(f"showc compile {show} exited {compile_code}: {err}")
    meta = json.dumps(metadata_records(mcap), indent=2, sort_keys=True) + "\n"
    return {
        "report.json": report,
        "junit.xml": junit.read_text(),
        "metadata.json": meta,
        "sha256": hashlib.sha256(mcap.read_bytes()).hexdigest(),
        "check_code": check_code,
        "compile_code": compile_code,
        "mcap": mcap,
    }


def sha_lines(hashes: dict[str, str]) -> str:
    """``mcap.sha256`` text: one ``HASH  NAME.mcap`` line per show, sorted by name."""
    return "".join(f"{hashes[n]}  {n}.mcap\n" for n in sorted(hashes))


def main() -> int:
    GOLDEN.mkdir(parents=True, exist_ok=True)
    wanted: dict[str, str] = {}
    hashes: dict[str, str] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in bundled_shows():
            out = render(name, Path(tmp))
            for kind in KINDS:
                wanted[f"{name}.{kind}"] = str(out[kind])
            hashes[name] = str(out["sha256"])
    wanted[SHA_FILE] = sha_lines(hashes)
    changed = 0
    for file, text in sorted(wanted.items()):
        path = GOLDEN / file
        if path.exists() and path.read_text() == text:
            continue
        path.write_text(text)
        changed += 1
        print(f"wrote {path.relative_to(ROOT)}")
    for path in sorted(GOLDEN.iterdir()):  # goldens of shows that no longer exist
        if path.is_file() and path.name not in wanted and path.suffix != ".py":
            path.unlink()
            changed += 1
            print(f"removed {path.relative_to(ROOT)}")
    print(
        f"{changed} golden file(s) changed" + ("; review: git diff tests/golden" if changed else "")
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
