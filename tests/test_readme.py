"""The README's example show compiles and passes, and its set-up commands are the ones CI runs."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

from showc.pipeline import compile_show

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_readme_example_show_flies_safely(tmp_path):
    block = re.search(r"```yaml\n(show: .*?)```", README, re.S)
    assert block, "the README shows an example show file"
    show = tmp_path / "example.yaml"
    show.write_text(block.group(1))
    shutil.copy(ROOT / "shows" / "logo.svg", tmp_path / "logo.svg")
    compiled = compile_show(show)
    assert compiled.report.ok, compiled.report.summary()


def test_readme_has_exactly_the_two_marked_setup_commands():
    for tag in ("install", "test"):
        assert README.count(f"<!-- ci:{tag} -->") == 1
    ci = (ROOT / ".ci" / "run").read_text()
    assert "readme_cmd install" in ci and "readme_cmd test" in ci
