"""Golden files: what the CLI reports for every bundled show, compared byte for byte.

Regenerate after an intended change with ONE command, then review the diff:

    python tests/golden/regen.py && git diff tests/golden

``tests/golden/`` holds, per bundled show ``shows/NAME.yaml``: ``NAME.report.json``
(``showc check shows/NAME.yaml --json``), ``NAME.junit.xml`` (``--junit``) and
``NAME.metadata.json`` (every metadata record of the compiled MCAP), plus
``mcap.sha256`` (the MCAP is byte-deterministic by contract). The outputs are produced by
``tests/golden/regen.py``'s ``render``, the same code the regeneration runs, once per
session. Nothing machine- or run-dependent is in them: the only field that depends on the
run is the path typed on the command line (``file``), fixed by running from the repository
root with ``shows/NAME.yaml``; the tests below check that the MCAP does not depend on the
folder and that no absolute path leaks into any golden output.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import shutil
from pathlib import Path

import pytest

from tests.golden import regen

GOLDEN = regen.GOLDEN
NAMES = regen.bundled_shows()
REGEN = "python tests/golden/regen.py"


@pytest.fixture(scope="module")
def outputs(tmp_path_factory) -> dict[str, dict]:
    """Every bundled show checked and compiled once through the CLI: {name: render(...)}."""
    work = tmp_path_factory.mktemp("golden")
    return {name: regen.render(name, work) for name in NAMES}


def compare(file: str, actual: str, note: str = "") -> None:
    """Fail with a unified diff (stored -> now) unless ``actual`` is the golden ``file``."""
    path = GOLDEN / file
    if not path.exists():
        pytest.fail(f"tests/golden/{file} is missing: run `{REGEN}` and commit it", pytrace=False)
    expected = path.read_text()
    if actual == expected:
        return
    diff = "".join(
        difflib.unified_diff(
            expected.splitlines(keepends=True),
            actual.splitlines(keepends=True),
            f"tests/golden/{file} (stored)",
            f"tests/golden/{file} (now)",
        )
    )
    pytest.fail(
        f"tests/golden/{file} differs from what the code produces now. If the change is "
        f"intended, run `{REGEN}` and review `git diff tests/golden`.{note}\n{diff}",
        pytrace=False,
    )


@pytest.mark.parametrize("kind", regen.KINDS)
@pytest.mark.parametrize("name", NAMES)
def test_golden_output(outputs, name, kind):
    compare(f"{name}.{kind}", outputs[name][kind])


def test_mcap_sha256(outputs):
    actual = regen.sha_lines({name: out["sha256"] for name, out in outputs.items()})
    compare(
        regen.SHA_FILE,
        actual,
        "\nThe MCAP bytes are part of the contract (same show -> same bytes): a changed hash "
        "with unchanged metadata goldens means the frames, the scene or the attachments changed.",
    )


def test_exit_codes_match_the_reports(outputs):
    for name, out in outputs.items():
        ok = json.loads(out["report.json"])["ok"]
        assert out["check_code"] == out["compile_code"] == (0 if ok else 1), name


def test_golden_dir_holds_exactly_the_bundled_shows():
    want = {f"{n}.{k}" for n in NAMES for k in regen.KINDS} | {regen.SHA_FILE}
    have = {p.name for p in GOLDEN.iterdir() if p.is_file() and p.suffix != ".py"}
    assert have == want, (
        f"run `{REGEN}`: stale {sorted(have - want)}, missing {sorted(want - have)}"
    )


def test_outputs_hold_no_machine_paths(outputs, tmp_path_factory):
    """No absolute path (repository, temporary folder, home) in any golden output."""
    tmp = str(tmp_path_factory.getbasetemp())
    for name, out in outputs.items():
        for kind in regen.KINDS:
            text = out[kind]
            for path in (str(regen.ROOT), tmp, str(Path.home())):
                assert path not in text, (name, kind, path)
        assert json.loads(out["report.json"])["file"] == f"shows/{name}.yaml"


def test_metadata_values_are_the_records_strings(outputs):
    """The golden keeps the contract's exact strings; the showc record is what read_mcap reads."""
    from showc.export import read_mcap

    for name, out in outputs.items():
        records = json.loads(out["metadata.json"])
        assert [r["name"] for r in records].count("showc") == 1
        showc_record = next(r["metadata"] for r in records if r["name"] == "showc")
        assert all(isinstance(v, str) for v in showc_record.values())
        assert read_mcap(out["mcap"]).metadata == showc_record
        assert (
            showc_record["source_sha256"]
            == hashlib.sha256((regen.SHOWS / f"{name}.yaml").read_bytes()).hexdigest()
        )


def test_checking_the_recording_gives_the_same_report(outputs):
    """``showc check NAME.mcap --json`` re-verifies the frames it holds: same report but 'file'."""
    for name, out in outputs.items():
        code, text, err = regen.run_cli("check", str(out["mcap"]), "--json")
        assert code == out["check_code"], err
        from_mcap, from_yaml = json.loads(text), json.loads(out["report.json"])
        assert from_mcap.pop("file") == str(out["mcap"])
        from_yaml.pop("file")
        assert from_mcap == from_yaml, name


def test_mcap_does_not_depend_on_the_folder(outputs, tmp_path):
    """The show copied elsewhere (with its assets) and compiled by absolute path: same bytes."""
    name = "logo" if "logo" in NAMES else NAMES[0]  # logo carries an asset (logo.svg)
    copy = tmp_path / "else" / "where"
    shutil.copytree(regen.SHOWS, copy, ignore=shutil.ignore_patterns("*.mcap"))
    out = tmp_path / "out.mcap"
    code, _, err = regen.run_cli("compile", str(copy / f"{name}.yaml"), "-o", str(out), "-q")
    assert code == outputs[name]["compile_code"], err
    assert hashlib.sha256(out.read_bytes()).hexdigest() == outputs[name]["sha256"]
