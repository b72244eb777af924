"""The per-stage timings a compile returns and ``showc compile`` prints at the end."""

from __future__ import annotations

import re
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from showc.checking import compile_file
from showc.pipeline import Stopwatch, compile_show, peak_rss_mb, stage_summary

SHOWS = Path(__file__).resolve().parents[1] / "shows"
LIBRARY_STAGES = ["parse", "shapes", "assign", "plan", "simulate", "lights", "verify"]


def test_compile_returns_every_stage_in_order_with_sane_figures():
    cpu0, wall0 = time.process_time(), time.perf_counter()
    compiled = compile_file(SHOWS / "hello.yaml")
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    st = compiled.stages
    assert [s.stage for s in st] == LIBRARY_STAGES
    assert all(s.wall >= 0 and s.cpu >= 0 for s in st)
    # The stages are disjoint parts of the call: their sums cannot exceed the whole.
    assert sum(s.wall for s in st) <= wall + 1e-3
    assert sum(s.cpu for s in st) <= cpu + 0.05
    # Peak memory so far never decreases and stays below the process's own peak now.
    peaks = [s.peak_mb for s in st]
    assert all(p is not None and p > 0 for p in peaks)
    assert peaks == sorted(peaks)
    assert peaks[-1] <= resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024 + 1e-9
    # A parsed Show has no parse stage.
    again = compile_show(compiled.show)
    assert [s.stage for s in again.stages] == LIBRARY_STAGES[1:]
    # Timings are not an output: the frames are the same.
    assert np.array_equal(again.positions, compiled.positions)


def test_stopwatch_measures_cpu_and_wall():
    watch = Stopwatch()
    with watch.stage("spin"):
        t = time.process_time()
        while time.process_time() - t < 0.05:
            pass
    with watch.stage("sleep"):
        time.sleep(0.05)
    spin, sleep = watch.stages
    assert spin.cpu >= 0.05 and spin.wall >= spin.cpu - 0.01
    assert sleep.wall >= 0.05 and sleep.cpu < 0.04
    text = stage_summary(watch.stages)
    assert re.search(r"^  spin +\d+\.\d\d +\d+\.\d\d$", text, re.M)
    total = re.search(r"^  total +(\d+\.\d\d) +(\d+\.\d\d)$", text, re.M)
    assert total and float(total.group(1)) >= 0.1 and float(total.group(2)) >= 0.05
    assert text.splitlines()[-1] == f"peak memory: {peak_rss_mb():,.0f} MB resident"


def test_compile_command_prints_the_stage_summary_last(tmp_path):
    out = tmp_path / "hello.mcap"
    proc = subprocess.run(
        [sys.executable, "-m", "showc.cli", "compile", str(SHOWS / "hello.yaml"), "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = proc.stdout.splitlines()
    head = lines.index("stage        wall s    CPU s")
    rows = [ln.split() for ln in lines[head + 1 : -1]]
    assert [r[0] for r in rows] == [*LIBRARY_STAGES, "export", "total"]
    assert all(float(r[1]) >= 0 and float(r[2]) >= 0 for r in rows)
    total = rows[-1]
    assert abs(float(total[1]) - sum(float(r[1]) for r in rows[:-1])) < 0.05
    peak = re.fullmatch(r"peak memory: ([\d,]+) MB resident", lines[-1])
    assert peak and 50 < int(peak.group(1).replace(",", "")) < 4000
