"""Every assignment a show's plan makes, timed: the transitions of ``shows/record.yaml``.

    PYTHONPATH=. nice -n 10 python benchmarks/assign_show.py [SHOW.yaml ...] [--drones N]
        [--jsonl FILE]

``benchmarks/assign.py`` times pairs of single formations; a real show also flies part of the
fleet (the rest parked), so its transitions mix a formation with a parking carpet on either
side. This samples the show's formations as ``showc compile`` does, then builds its plan
(``showc.choreography.chain.build_plan``) with every call of ``showc.assign.assign`` timed
(process CPU seconds and wall seconds; the machine may be shared) and its certificate kept:
one row per call, in the order the plan makes them (helper assignments of a part-of-the-fleet
formation on the ground included). ``--drones`` scales the show first, as
``benchmarks/pipeline.py`` does. Default show: ``shows/record.yaml`` (20,000 drones).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def timed_plan(path: Path) -> list[dict]:
    """Rows (dict per ``assign`` call: n, m, cpu, seconds, certified, gap, method) of the plan
    of the show file ``path``."""
    import numpy as np

    import showc.assign as assign_mod
    from showc.choreography import chain, formation_size, formation_targets, parking
    from showc.parse import load_show
    from showc.shapes import sample_formation

    show = load_show(path)
    targets = [
        formation_targets(show, i, f)
        if f.parts
        else sample_formation(f, formation_size(show, f), limits=show.limits, rng=show.rng(i + 1))
        for i, f in enumerate(show.formations)
    ]
    rows: list[dict] = []
    solve = assign_mod.assign
    solve(np.random.default_rng(0).random((1500, 3)), np.random.default_rng(1).random((1500, 3)))

    def recorded(starts, goals, **kw):
        c0, t0 = time.process_time(), time.perf_counter()
        res = solve(starts, goals, **kw)
        rows.append(
            {
                "n": len(starts),
                "m": len(goals),
                "cpu": time.process_time() - c0,
                "seconds": time.perf_counter() - t0,
                "certified": bool(res.certified),
                "gap": float(res.gap),
                "method": res.method,
            }
        )
        return res

    chain.assign, parking.assign = recorded, recorded
    try:
        _, transitions = chain.build_plan(show, show.home.positions(show.drones), targets)
    finally:
        chain.assign, parking.assign = solve, solve
    labels = iter(t.label for t in transitions)
    for r in rows:  # a transition's own assignment comes after its helpers
        r["label"] = next(labels) if (r["n"], r["m"]) == (show.drones, show.drones) else "helper"
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("shows", nargs="*", type=Path, default=[ROOT / "shows" / "record.yaml"])
    ap.add_argument("--drones", type=int, help="scale each show to this fleet first")
    ap.add_argument("--jsonl", help="append each row as JSON to this file")
    args = ap.parse_args()
    from benchmarks.pipeline import ASSETS, scaled_show

    print(time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))
    print("| show | transition | N x M | CPU s | wall s | certified (gap m^2) | solver |")
    print("|---|---|---:|---:|---:|---|---|")
    for path in args.shows:
        with tempfile.TemporaryDirectory() as tmp:
            if args.drones:
                scaled = Path(tmp) / path.name
                scaled.write_text(scaled_show(args.drones, path.read_text()))
                for asset in ASSETS:
                    if (path.parent / asset).exists():
                        (Path(tmp) / asset).write_bytes((path.parent / asset).read_bytes())
                path = scaled
            rows = timed_plan(path)
        for r in rows:
            last = r["method"].split("; ")[-1]
            print(
                f"| {path.stem} | {r['label']} | {r['n']:,} x {r['m']:,} | {r['cpu']:.2f} | "
                f"{r['seconds']:.2f} | {'yes' if r['certified'] else 'NO'} ({r['gap']:.0e}) | "
                f"{last} |",
                flush=True,
            )
            if args.jsonl:
                with open(args.jsonl, "a") as out:
                    out.write(json.dumps({"show": path.stem, **r}) + "\n")


if __name__ == "__main__":
    main()
