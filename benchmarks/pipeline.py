"""Whole-pipeline benchmark: compile a 10-minute show at record scale, stage by stage.

    PYTHONPATH=. python benchmarks/pipeline.py [--drones 1000 5000 20000] [--duration 600]

For each fleet size it writes a show file (sphere, cube, carpet, sized so that the
formations fit ``min_separation`` at that N), compiles it with ``showc.compile_show``, writes
the MCAP, and prints seconds per stage, peak resident memory and the verdict. Each size runs
in its own process so peak memory is per size.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SHOW = """\
show: record-{n}
drones: {n}
seed: 1
timestep: 0.05
home: {{spacing: 3.0}}
limits:
  min_separation: 1.5
  max_altitude: {alt:.0f}
formations:
  - name: sphere
    at: {t0:.0f}
    hold: 10
    shape: {{sphere: {{radius: {r:.1f}}}}}
    center: [0, 0, {zc:.1f}]
    color: "#2080ff"
  - name: cube
    at: {t1:.0f}
    hold: 10
    shape: {{box: {{width: {b:.1f}, depth: {b:.1f}, height: {b:.1f}}}}}
    center: [0, 0, {zc:.1f}]
    color: "#ff2060"
  - name: carpet
    at: {t2:.0f}
    hold: 10
    shape: {{grid: {{width: {w:.1f}, height: {w:.1f}}}, plane: xy}}
    center: [0, 0, 40]
    color: "#ffd000"
land: {land:.0f}
"""


def show_text(n: int, duration: float) -> str:
    # Sizes for ~2.2 m spacing: sphere area 4 pi r^2, cube surface 6 b^2, carpet w^2.
    a = n * 2.2**2
    r = math.sqrt(a / (4 * math.pi))
    w = math.sqrt(a)
    b = math.sqrt(a / 6)
    zc = r + 20
    alt = max(zc + r, 60) + 10
    slot = duration / 5
    return SHOW.format(
        n=n, r=r, w=w, b=b, zc=zc, alt=alt, t0=slot, t1=2 * slot, t2=3 * slot, land=duration
    )


def run_one(n: int, duration: float) -> dict:
    import showc
    from showc.export import write_mcap

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"record{n}.yaml"
        path.write_text(show_text(n, duration))
        stamps: dict[str, float] = {}
        t_start = time.perf_counter()

        def progress(stage: str, frac: float) -> None:
            key = stage.split()[0]  # "shape sphere" -> "shape"
            stamps.setdefault(f"{key}:start", time.perf_counter())
            stamps[f"{key}:end"] = time.perf_counter()

        compiled = showc.compile_show(path, progress=progress)
        t_compiled = time.perf_counter()
        out = Path(tmp) / "out.mcap"
        write_mcap(out, compiled)
        t_written = time.perf_counter()
        rep = compiled.report
        res = {
            "drones": n,
            "frames": len(compiled.times),
            "parse+shapes": stamps.get("shapes:end", t_start) - t_start,
            "assign": stamps.get("assign:end", 0) - stamps.get("assign:start", 0),
            "simulate": stamps.get("simulate:end", 0) - stamps.get("simulate:start", 0),
            "verify": t_compiled - stamps.get("verify:start", t_compiled),
            "compile": t_compiled - t_start,
            "export": t_written - t_compiled,
            "mcap_mb": out.stat().st_size / 1e6,
            "peak_gb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6,
            "ok": bool(rep.ok),
            "summary": "" if rep.ok else rep.summary(max_violations=3),
        }
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--drones", type=int, nargs="+", default=[1000, 5000, 20000])
    ap.add_argument("--duration", type=float, default=600.0, help="show length, s")
    ap.add_argument("--one", type=int, help=argparse.SUPPRESS)  # child process mode
    args = ap.parse_args()
    if args.one:
        print(json.dumps(run_one(args.one, args.duration)))
        return
    cols = ["drones", "frames", "parse+shapes", "assign", "simulate", "verify", "compile",
            "export", "mcap_mb", "peak_gb", "ok"]  # fmt: skip
    print(f"{args.duration:.0f} s show, timestep 0.05 s, export 10 Hz; seconds per stage")
    print("| " + " | ".join(cols) + " |")
    print("|" + "---:|" * len(cols))
    for n in args.drones:
        proc = subprocess.run(
            [sys.executable, __file__, "--one", str(n), "--duration", str(args.duration)],
            capture_output=True,
            text=True,
        )
        if proc.returncode != 0:
            print(f"| {n} | failed: {proc.stderr.strip().splitlines()[-1:]} |")
            continue
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        cells = [f"{r[c]:.1f}" if isinstance(r[c], float) else str(r[c]) for c in cols]
        print("| " + " | ".join(cells) + " |", flush=True)
        if r["summary"]:
            print(r["summary"], file=sys.stderr)


if __name__ == "__main__":
    main()
