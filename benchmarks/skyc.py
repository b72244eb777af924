"""Skybrush .skyc export and check: size, points, deviation, seconds, certified separation.

Usage: PYTHONPATH=. python benchmarks/skyc.py [--show shows/*.yaml] [--drones 5000]
                                               [--duration 600]

For each show (the bundled ones, and a generated show of ``--drones`` drones from
``benchmarks/pipeline.py``'s record show), it compiles the show, writes the MCAP and the
``.skyc`` (default 5 cm tolerance), reads the ``.skyc`` back and checks it on its curves
(``showc check``'s path), and prints one markdown row: sizes, points per drone against
frames, the certified deviation, write and check seconds (wall and CPU), and the certified
minimum separation on the curves against the MCAP's exact figure. ``--one`` runs a single
show in this process (the driver runs each in its own process for per-show peak memory).
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _clock() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def run_one(path: str) -> dict:
    from showc.io.mcap_write import write_mcap
    from showc.io.skyc_check import check_flown
    from showc.io.skyc_read import read_skyc
    from showc.io.skyc_write import write_skyc
    from showc.pipeline import compile_show

    compiled = compile_show(path)
    with tempfile.TemporaryDirectory() as tmp:
        mcap = Path(tmp) / "show.mcap"
        skyc = Path(tmp) / "show.skyc"
        write_mcap(mcap, compiled)
        w0, c0 = _clock()
        stats = write_skyc(skyc, compiled, show=compiled.show)
        w1, c1 = _clock()
        _, report = check_flown(read_skyc(skyc))
        w2, c2 = _clock()
        mcap_mb = mcap.stat().st_size / 1e6
    sep = report.check("min_separation")
    return {
        "show": compiled.show.name,
        "drones": compiled.positions.shape[1],
        "frames": len(compiled.times),
        "mcap_mb": mcap_mb,
        "skyc_mb": stats.size / 1e6,
        "points": stats.points,
        "deviation_cm": 100 * stats.deviation,
        "write_s": w1 - w0,
        "write_cpu": c1 - c0,
        "check_s": w2 - w1,
        "check_cpu": c2 - c1,
        "curve_sep": sep.value,
        "mcap_sep": compiled.report.check("min_separation").value,
        "mcap_ok": compiled.report.ok,
        "skyc_ok": report.ok,
        "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--show", nargs="*", default=sorted(str(p) for p in Path("shows").glob("*.yaml"))
    )
    ap.add_argument("--drones", type=int, nargs="*", default=[5000])
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--one", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        print(json.dumps(run_one(args.one)))
        return
    shows = list(args.show)
    tmp = tempfile.TemporaryDirectory()
    for n in args.drones:
        sys.path.insert(0, str(Path(__file__).parent))
        from pipeline import show_text

        p = Path(tmp.name) / f"record-{n}.yaml"
        p.write_text(show_text(n, args.duration))
        shows.append(str(p))
    print(
        "| show | drones | frames | MCAP MB | .skyc MB | points/drone | max deviation cm "
        "| write s (CPU) | check s (CPU) | min sep curves m | MCAP exact m | verdict | peak MB |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|")
    for s in shows:
        out = subprocess.run(
            [sys.executable, __file__, "--one", s], capture_output=True, text=True, check=True
        )
        r = json.loads(out.stdout.strip().splitlines()[-1])
        verdict = "same" if r["mcap_ok"] == r["skyc_ok"] else "DIFFERENT"
        verdict += " (pass)" if r["skyc_ok"] else " (fail)"
        print(
            f"| {r['show']} | {r['drones']:,} | {r['frames']:,} | {r['mcap_mb']:.2f} | "
            f"{r['skyc_mb']:.2f} | {r['points']} | {r['deviation_cm']:.1f} | "
            f"{r['write_s']:.2f} ({r['write_cpu']:.2f}) | {r['check_s']:.2f} ({r['check_cpu']:.2f}) "
            f"| {r['curve_sep']:.3f} | {r['mcap_sep']:.3f} | {verdict} | {r['peak_mb']:.0f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
