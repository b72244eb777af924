"""Whole-pipeline benchmark: the record show (``shows/record.yaml``) scaled to N drones.

    PYTHONPATH=. nice -n 10 python benchmarks/pipeline.py [--drones 1000 5000 10000 20000]

For each fleet size it writes ``shows/record.yaml`` scaled to N (beside copies of its
assets, ``logo.svg`` and ``rocket.glb``), compiles it with ``showc.compile_file``, writes
the MCAP, and prints wall and CPU seconds per stage (``CompiledShow.stages``), the peak
resident memory (``ru_maxrss``) and the verdict. Every size has the same formations, in the
same order and at the same times (10 minutes), at the spacing of the record show: a
planar fill or a surface scales its size by s = sqrt(N / 20000), a volume by
(N / 20000)^(1/3), an outline by s with s times the drones, a part-of-the-fleet formation
keeps its share of the fleet; the home grid keeps its 3 m spacing. Each size runs in its
own process, so peak memory is per size.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RECORD = ROOT / "shows" / "record.yaml"
ASSETS = ("logo.svg", "rocket.glb")
STAGES = ["parse", "shapes", "assign", "plan", "simulate", "lights", "verify", "export"]


def scaled_show(n: int, text: str | None = None) -> str:
    """``shows/record.yaml`` (or the show ``text``) scaled from its fleet to ``n`` drones."""
    from ruamel.yaml import YAML

    yaml = YAML(typ="safe")
    doc = yaml.load(text if text is not None else RECORD.read_text())
    ratio = n / doc["drones"]
    s, v = math.sqrt(ratio), ratio ** (1 / 3)
    doc["drones"] = n
    doc["show"] = f"{doc['show']}-{n}"
    for f in doc["formations"]:
        shape = f["shape"]
        outline = shape.get("mode", "outline") == "outline" and ("svg" in shape or "text" in shape)
        outline |= "circle" in shape and shape.get("mode", "outline") == "outline"
        volume = shape.get("fill") == "volume"
        k = s if outline else (v if volume else s)  # the length scale of this formation
        if "drones" in f:  # a share of the fleet: an outline's drones go with its length
            f["drones"] = max(2, round(f["drones"] * (s if outline else ratio)))
        if "size" in f:
            f["size"] = round(f["size"] * k, 2)
        for kind in ("circle", "sphere"):
            if kind in shape:
                shape[kind]["radius"] = round(shape[kind]["radius"] * k, 2)
    out = io.StringIO()
    YAML().dump(doc, out)
    return out.getvalue()


def run_one(n: int) -> dict:
    from showc.checking import compile_file
    from showc.io.mcap_write import write_mcap
    from showc.pipeline import Stopwatch, peak_rss_mb

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"record{n}.yaml"
        path.write_text(scaled_show(n))
        for a in ASSETS:
            shutil.copy(ROOT / "shows" / a, Path(tmp) / a)
        cpu0, wall0 = time.process_time(), time.perf_counter()
        compiled = compile_file(path)
        watch = Stopwatch()
        out = Path(tmp) / "out.mcap"
        with watch.stage("export"):
            write_mcap(out, compiled)
        stages = {st.stage: (st.wall, st.cpu) for st in (*compiled.stages, *watch.stages)}
        return {
            "drones": n,
            "frames": len(compiled.times),
            "stages": stages,
            "wall": time.perf_counter() - wall0,
            "cpu": time.process_time() - cpu0,
            "mcap_mb": out.stat().st_size / 1e6,
            "peak_mb": peak_rss_mb(),
            "ok": bool(compiled.report.ok),
            "summary": "" if compiled.report.ok else compiled.report.summary(max_violations=3),
        }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--drones", type=int, nargs="+", default=[1000, 5000, 10000, 20000])
    ap.add_argument("--one", type=int, help=argparse.SUPPRESS)  # child process mode
    args = ap.parse_args()
    if args.one:
        print(json.dumps(run_one(args.one)))
        return
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores, "
          f"load average {load:.1f} at the start; CPU s (wall s) per stage")  # fmt: skip
    cols = ["drones", "frames", *STAGES, "total", "peak MB", "MCAP MB", "ok"]
    print("| " + " | ".join(cols) + " |")
    print("|" + "---:|" * len(cols))
    for n in args.drones:
        proc = subprocess.run(
            [sys.executable, __file__, "--one", str(n)], capture_output=True, text=True
        )
        if proc.returncode != 0:
            print(f"| {n} | failed: {proc.stderr.strip().splitlines()[-1:]} |", flush=True)
            continue
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        cells = [f"{r['drones']:,}", f"{r['frames']:,}"]
        cells += [f"{r['stages'][s][1]:.1f} ({r['stages'][s][0]:.1f})" for s in STAGES]
        cells += [f"**{r['cpu']:.1f}** ({r['wall']:.1f})", f"{r['peak_mb']:,.0f}"]
        cells += [f"{r['mcap_mb']:.0f}", "yes" if r["ok"] else "**no**"]
        print("| " + " | ".join(cells) + " |", flush=True)
        if r["summary"]:
            print(r["summary"], file=sys.stderr)


if __name__ == "__main__":
    main()
