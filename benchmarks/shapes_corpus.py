"""Shapes on real drawings: a fixed random sample of Debian's openclipart-svg corpus.

    python benchmarks/shapes_corpus.py [--files 200] [--seed 14] [--n 50 200 1000]
        [--jobs 2] [--timeout 30] [--mem-mb 2000] [--json OUT] [--corpus DIR]

The corpus (8,121 Inkscape / Illustrator SVG files) is taken from ``--corpus``, from
/tmp/openclipart or from ~/.cache/showc/openclipart when present, else fetched there with
``apt-get download openclipart-svg`` and ``dpkg-deb -x`` (never committed).

Every (file, mode, N) goes through the real path, ``showc.shapes.sample_formation`` with
the ShapeSpec a show file ``shape: {svg: FILE, mode: ...}`` parses to, in a worker
subprocess capped in CPU time (``--timeout`` s per shape) and address space (``--mem-mb``),
so one bad file cannot hang the run. Against each result the benchmark runs greedy
farthest-point sampling (FPS: a first point, then repeatedly the candidate farthest from
all picked so far) on a fine sampling of the same geometry: the visible outlines for
``outline``, the painted region (fills under their fill rule, else the strokes' areas)
for ``fill``. The formation is placed at the ``size`` where FPS spacing is ``--margin``
times ``min_separation`` (1.1 x 1.5 m by default), so "pass" means showc's targets keep
``min_separation`` where FPS would.

Columns: compiled (share without error), clear (share compiled or refused with a clear
one-line reason), pass, ratio = spacing / FPS spacing and evenness = min / mean
nearest-neighbour distance as (min, 5th percentile, median), coverage = farthest point of
the geometry from any target in mean NN spacings (median, 95th percentile), and CPU
seconds per shape (median, max). A second table times pathological drawings generated
here (self-intersecting stars, dense hatching, thousands of tiny paths), each in its own
worker: CPU and wall seconds of sample_formation and the worker's peak resident MB (the
FPS reference is computed in a forked child, so neither figure includes it).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import selectors
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

import numpy as np

CACHE = Path.home() / ".cache" / "showc" / "openclipart"
SVG_SUBDIR = Path("usr/share/openclipart/svg")
MIN_SEPARATION = 1.5  # m, the default Limits().min_separation


# --------------------------------------------------------------------------- corpus
def corpus_dir(explicit: str | None) -> Path:
    """The folder of openclipart SVG files, fetched into CACHE when absent."""
    if explicit:
        return Path(explicit)
    for base in (Path("/tmp/openclipart/x"), CACHE / "x"):
        if (base / SVG_SUBDIR).is_dir():
            return base / SVG_SUBDIR
    CACHE.mkdir(parents=True, exist_ok=True)
    print(f"fetching openclipart-svg into {CACHE} ...", file=sys.stderr)
    subprocess.run(["apt-get", "download", "openclipart-svg"], cwd=CACHE, check=True)
    deb = sorted(CACHE.glob("openclipart-svg_*.deb"))[-1]
    subprocess.run(["dpkg-deb", "-x", str(deb), str(CACHE / "x")], check=True)
    return CACHE / "x" / SVG_SUBDIR


def sample_files(root: Path, k: int, seed: int) -> list[Path]:
    files = sorted(p for p in root.rglob("*.svg") if p.is_file())
    rng = np.random.default_rng(seed)
    pick = rng.choice(len(files), size=min(k, len(files)), replace=False)
    return [files[i] for i in sorted(pick)]


# --------------------------------------------------------------------------- pathological
def _svg(body: str, w: float = 1000) -> str:
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{w}" '
        f'viewBox="0 0 {w} {w}">{body}</svg>'
    )


def pathological(folder: Path) -> list[Path]:
    """Generated drawings that once cost minutes: written to ``folder``, returned."""
    out = []

    def write(name: str, text: str) -> None:
        p = folder / name
        p.write_text(text)
        out.append(p)

    # a {73/29} star polygon: one closed path crossing itself ~2,000 times, stroked
    k = np.arange(73) * 29 * 2 * np.pi / 73
    pts = " ".join(f"{500 + 450 * np.cos(a):.2f},{500 + 450 * np.sin(a):.2f}" for a in k)
    write(
        "star-73.svg",
        _svg(f'<path d="M{pts}Z" fill="none" stroke="#f00" stroke-width="6"/>'),
    )
    # the same star filled under both rules
    write("star-73-evenodd.svg", _svg(f'<path d="M{pts}Z" fill="#0f0" fill-rule="evenodd"/>'))
    # a {211/105} star polygon filled: ~22,000 crossings, too many to split into faces
    # (refused before the fill-rule grid, shapes/raster.py)
    k = np.arange(211) * 105 * 2 * np.pi / 211
    pts = " ".join(f"{500 + 450 * np.cos(a):.2f},{500 + 450 * np.sin(a):.2f}" for a in k)
    write("star-211-evenodd.svg", _svg(f'<path d="M{pts}Z" fill="#0f0" fill-rule="evenodd"/>'))
    # dense hatching: 400 parallel strokes crossed by 400 others (160,000 crossings)
    lines = [f"M{x:.1f},0V1000" for x in np.linspace(0, 1000, 400)]
    lines += [f"M0,{y:.1f}L1000,{y + 300:.1f}" for y in np.linspace(-300, 1000, 400)]
    write(
        "hatching-400x400.svg",
        _svg(f'<path d="{" ".join(lines)}" fill="none" stroke="#000" stroke-width="1"/>'),
    )
    # thousands of tiny paths: 4,000 little filled triangles
    rng = np.random.default_rng(0)
    xy = rng.uniform(0, 1000, (4000, 2))
    tris = "".join(f'<path d="M{x:.1f},{y:.1f}l2,0l-1,2z" fill="#00f"/>' for x, y in xy)
    write("tiny-4000-paths.svg", _svg(tris))
    # a scribble: one 20,000-vertex random walk (self-intersecting), stroked wide
    walk = np.cumsum(rng.normal(0, 4, (20000, 2)), axis=0)
    walk = 50 + 900 * (walk - walk.min(0)) / np.ptp(walk, axis=0)
    d = "M" + " ".join(f"{x:.1f},{y:.1f}" for x, y in walk)
    write("scribble-20k.svg", _svg(f'<path d="{d}" fill="none" stroke="#000" stroke-width="8"/>'))
    return out


# --------------------------------------------------------------------------- worker
def fps_spacing(cand: np.ndarray, n: int) -> tuple[float, np.ndarray]:
    """Greedy farthest-point sampling of ``n`` of the candidate points (M, 2): (its
    minimum pairwise spacing, the picked points (n, 2))."""
    n = min(n, len(cand))
    pick = np.zeros(n, dtype=np.int64)
    d = np.linalg.norm(cand - cand[0], axis=1)
    best = np.inf
    for i in range(1, n):
        j = int(np.argmax(d))
        best = min(best, float(d[j]))  # distance of the new point to all picked before
        pick[i] = j
        d = np.minimum(d, np.linalg.norm(cand - cand[j], axis=1))
    return best, cand[pick]


def _along(lines: list[tuple[np.ndarray, bool]], count: int) -> np.ndarray:
    """About ``count`` points (M, 2) evenly by arc length along polylines [(pts, closed)]."""
    segs = []
    for p, closed in lines:
        q = np.vstack([p, p[:1]]) if closed else p
        segs.append(q)
    lengths = [float(np.linalg.norm(np.diff(q, axis=0), axis=1).sum()) for q in segs]
    total = sum(lengths)
    if total <= 0:
        return np.vstack([q[:1] for q in segs])
    step = total / count
    out = []
    for q, ln in zip(segs, lengths, strict=True):
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
        t = np.arange(0.0, ln + 1e-12, step) if ln > 0 else np.zeros(1)
        out.append(np.column_stack([np.interp(t, s, q[:, 0]), np.interp(t, s, q[:, 1])]))
    return np.vstack(out)


def _winding(points: np.ndarray, rings: list[np.ndarray]) -> np.ndarray:
    a = np.vstack(rings)
    b = np.vstack([np.roll(r, -1, axis=0) for r in rings])
    px, py = points[:, :1], points[:, 1:2]
    left = (b[:, 0] - a[:, 0]) * (py - a[:, 1]) - (px - a[:, 0]) * (b[:, 1] - a[:, 1])
    up = (a[:, 1] <= py) & (b[:, 1] > py) & (left > 0)
    down = (a[:, 1] > py) & (b[:, 1] <= py) & (left < 0)
    return up.sum(axis=1) - down.sum(axis=1)


def painted_region(items):
    """The painted area: fills under their fill rule, else the strokes' areas (shapely)."""
    import shapely

    regions = []
    for it in items:
        if it.fill is None:
            continue
        rings = [np.asarray(p, float) for p, _ in it.subpaths if len(p) >= 3]
        if not rings:
            continue
        lines = shapely.MultiLineString([np.vstack([r, r[:1]]) for r in rings])
        faces = [g for g in shapely.polygonize(list(shapely.node(lines).geoms)).geoms]
        faces = [g for g in faces if g.area > 0]
        if not faces:
            continue
        reps = np.array([[q.x, q.y] for q in (f.representative_point() for f in faces)])
        w = _winding(reps, rings)
        keep = (w % 2 != 0) if it.fill_rule == "evenodd" else (w != 0)
        regions += [f for f, k in zip(faces, keep, strict=True) if k]
    if not regions:
        for it in items:
            if it.stroke is None:
                continue
            for p, closed in it.subpaths:
                if len(p) >= 2:
                    q = np.vstack([p, p[:1]]) if closed else p
                    regions.append(shapely.LineString(q).buffer(max(it.stroke_width, 1e-9) / 2))
    return shapely.union_all(regions) if regions else shapely.Polygon()


def candidates(items, mode: str, n: int) -> np.ndarray:
    """A fine sampling (M, 2) of the geometry FPS picks from, in drawing units (y up)."""
    import shapely

    count = int(min(max(30 * n, 20_000), 60_000))
    if mode == "outline":
        lines = [
            (np.asarray(p, float), closed or (it.fill is not None and it.stroke is None))
            for it in items
            if it.fill is not None or it.stroke is not None
            for p, closed in it.subpaths
            if len(p) >= 2
        ]
        return _along(lines, count)
    region = painted_region(items)
    if region.is_empty or region.area <= 0:
        raise ValueError("no painted area")
    step = float(np.sqrt(region.area / count))
    x0, y0, x1, y1 = region.bounds
    gx, gy = np.meshgrid(np.arange(x0, x1 + step, step), np.arange(y0, y1 + step, step))
    grid = np.column_stack([gx.ravel(), gy.ravel()])
    shapely.prepare(region)
    inside = grid[shapely.contains_xy(region, grid[:, 0], grid[:, 1])]
    polys = getattr(region, "geoms", [region])
    rings = [
        (np.asarray(r.coords)[:-1], True)
        for poly in polys
        for r in [poly.exterior, *poly.interiors]
        if len(r.coords) >= 4
    ]
    return np.vstack([inside, _along(rings, max(1, count // 4))])


def _reference(path: str, mode: str) -> np.ndarray:
    from showc.shapes import svg

    items, _ = svg.load_drawing(Path(path))
    return candidates(items, mode, 1000)


def reference_candidates(path: Path, mode: str) -> np.ndarray:
    """:func:`candidates` of the drawing, computed in a forked child process, so that the
    reference's own cost (the exact painted region of 400 x 400 hatching: 15 CPU s,
    620 MB) is not counted in the worker's peak memory or CPU time."""
    import multiprocessing

    with multiprocessing.get_context("fork").Pool(1) as pool:
        return pool.apply(_reference, (str(path), mode))


def run_task(path: Path, mode: str, n: int, margin: float, cache: dict) -> dict:
    """One shape through sample_formation, measured against FPS (a JSON-able row)."""
    from scipy.spatial import cKDTree

    from showc.model import InputError
    from showc.shapes import KINDS, evenness, place, sample_formation
    from showc.show import Formation, Limits, ShapeSpec

    row: dict = {"file": str(path), "mode": mode, "n": n}
    key = (str(path), mode)
    try:
        if key not in cache:
            cache[key] = reference_candidates(path, mode)
        cand = cache[key]
        lo, hi = cand.min(axis=0), cand.max(axis=0)
        d_fps, _ = fps_spacing(cand, n)
        size = margin * MIN_SEPARATION * float((hi - lo).max()) / d_fps if d_fps > 0 else 100.0
    except Exception:  # noqa: BLE001 - the real path below reports what is wrong
        cand, d_fps, size = None, 0.0, 100.0
    kind = KINDS["svg"]
    seen = {}

    def spy(spec, params, k, rng):
        seen["local"] = kind.sample(spec, params, k, rng)
        return seen["local"]

    formation = Formation(
        name=path.stem,
        at=10.0,
        hold=0.0,
        shape=ShapeSpec("svg", {"path": path}, plane="xy", mode=mode),
        center=(0.0, 0.0, 100.0),
        size=size,
    )
    KINDS["svg"] = type(kind)(**{**kind.__dict__, "sample": spy})
    c0, w0 = time.process_time(), time.perf_counter()
    try:
        t = sample_formation(formation, n, limits=Limits(), rng=np.random.default_rng(0))
    except InputError as exc:
        msg = str(exc)
        row.update(status="refused", reason=msg)
        return row
    except Exception as exc:  # noqa: BLE001 - a crash is what the benchmark counts
        row.update(status="crash", reason=f"{type(exc).__name__}: {exc}"[:300])
        return row
    finally:
        KINDS["svg"] = kind
        row.update(cpu=time.process_time() - c0, wall=time.perf_counter() - w0)
    row["status"] = "ok"
    if cand is None or d_fps <= 0:
        return row
    local = seen["local"]
    m, scale, offset = place.placement(
        local.extent, plane="xy", rotate=(0.0, 0.0, 0.0), size=size, center=(0.0, 0.0, 100.0)
    )
    fps_world = scale * d_fps
    geo = place.apply(np.column_stack([cand, np.zeros(len(cand))]), m, scale, offset)
    nn = cKDTree(t.points).query(t.points, k=2)[0][:, 1] if n > 1 else np.ones(1)
    far = float(cKDTree(t.points).query(geo)[0].max())
    row.update(
        spacing=t.spacing,
        fps=fps_world,
        ratio=t.spacing / fps_world,
        evenness=evenness(t.points),
        coverage=far / float(nn.mean()) if nn.mean() > 0 else float("inf"),
        fps_passes=fps_world >= MIN_SEPARATION - 1e-9,
        passes=t.spacing >= MIN_SEPARATION - 1e-9,
    )
    return row


def worker() -> None:
    """Read tasks (JSON list on stdin), print one 'start' line then one result per task."""
    import resource

    tasks = json.loads(sys.stdin.read())
    cache: dict = {}
    for i, (path, mode, n, margin) in enumerate(tasks):
        print(json.dumps({"start": i}), flush=True)
        row = run_task(Path(path), mode, n, margin, cache)
        row["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(json.dumps({"done": i, "row": row}), flush=True)


def _limits(mem_mb: int):
    def apply() -> None:
        import resource

        cap = mem_mb * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    return apply


WALL_FACTOR = 8


def _cpu(pid: int) -> float:
    """CPU seconds (user + system) process ``pid`` has used so far (Linux /proc)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return float("inf")


def run_file(tasks: list, timeout: float, mem_mb: int) -> list[dict]:
    """Run ``tasks`` [(path, mode, n, margin)] in worker subprocesses: one killed after
    ``timeout`` s on a task records it as 'timeout' and a fresh worker goes on."""
    rows: list[dict] = []
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    todo = list(tasks)
    while todo:
        proc = subprocess.Popen(
            [sys.executable, __file__, "--worker"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
            preexec_fn=_limits(mem_mb),
        )
        proc.stdin.write(json.dumps([[str(p), m, n, g] for p, m, n, g in todo]))
        proc.stdin.close()
        sel = selectors.DefaultSelector()
        sel.register(proc.stdout, selectors.EVENT_READ)
        current, deadline, done = None, time.monotonic() + timeout + 30, 0
        started, cpu0 = time.monotonic(), 0.0
        while True:
            left = deadline - time.monotonic()
            if left <= 0 or not sel.select(timeout=left):
                if time.monotonic() < deadline:
                    continue
                # the cap is CPU seconds: on a loaded machine a worker may get a fraction
                # of a core, so the wall deadline moves on (up to WALL_FACTOR x the cap)
                used = _cpu(proc.pid) - cpu0
                if used < timeout and time.monotonic() - started < WALL_FACTOR * timeout:
                    deadline = time.monotonic() + max(1.0, timeout - used)
                    continue
                proc.kill()
                proc.wait()
                path, mode, n, _ = todo[current if current is not None else 0]
                rows.append(
                    {"file": str(path), "mode": mode, "n": n, "status": "timeout",
                     "reason": f"over {timeout:g} CPU s", "cpu": timeout}
                )  # fmt: skip
                rest = todo[(current if current is not None else 0) + 1 :]
                # a larger N of the same file and mode would only time out again
                for q in rest:
                    if (q[0], q[1]) == (path, mode):
                        rows.append(
                            {"file": str(q[0]), "mode": q[1], "n": q[2], "status": "timeout",
                             "reason": f"skipped: over {timeout:g} CPU s at a smaller N"}
                        )  # fmt: skip
                todo = [q for q in rest if (q[0], q[1]) != (path, mode)]
                break
            line = proc.stdout.readline()
            if not line:  # the worker died (memory cap, signal)
                proc.wait()
                err = proc.stderr.read().strip().splitlines()
                i = current if current is not None else 0
                path, mode, n, _ = todo[i]
                last = err[-1] if err else f"exit {proc.returncode}"
                status = "memory" if "MemoryError" in last or proc.returncode < 0 else "crash"
                rows.append(
                    {"file": str(path), "mode": mode, "n": n, "status": status,
                     "reason": last[:300]}
                )  # fmt: skip
                todo = todo[i + 1 :]
                break
            msg = json.loads(line)
            if "start" in msg:
                current = msg["start"]
                deadline = started = time.monotonic()
                deadline += timeout
                cpu0 = _cpu(proc.pid)
            else:
                rows.append(msg["row"])
                done += 1
                if done == len(todo):
                    proc.wait()
                    todo = []
                    break
    return rows


# --------------------------------------------------------------------------- tables
def _q(values: list[float], fmt: str = "{:.2f}") -> str:
    if not values:
        return "-"
    v = np.asarray(values, float)
    return " / ".join(fmt.format(x) for x in (v.min(), np.percentile(v, 5), np.median(v)))


def corpus_table(rows: list[dict], ns: list[int], files: int) -> str:
    out = [
        "| mode | N | compiled | clear | pass | ratio min / p5 / med | evenness min / p5 / med "
        "| coverage med / p95 | CPU s med / max |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for mode in ("outline", "fill"):
        for n in ns:
            rs = [r for r in rows if r["mode"] == mode and r["n"] == n]
            if not rs:
                continue
            ok = [r for r in rs if r["status"] == "ok"]
            clear = [r for r in rs if r["status"] in ("ok", "refused") and _clear(r)]
            measured = [r for r in ok if "ratio" in r]
            fpsp = [r for r in measured if r["fps_passes"]]
            cov = [r["coverage"] for r in measured if np.isfinite(r["coverage"])]
            cpu = [r["cpu"] for r in rs if "cpu" in r]
            out.append(
                f"| {mode} | {n} | {len(ok) / len(rs):.1%} | {len(clear) / len(rs):.1%} "
                f"| {sum(r['passes'] for r in fpsp) / max(1, len(fpsp)):.1%} "
                f"| {_q([r['ratio'] for r in measured])} "
                f"| {_q([r['evenness'] for r in measured])} "
                f"| {np.median(cov) if cov else float('nan'):.2f} / "
                f"{np.percentile(cov, 95) if cov else float('nan'):.2f} "
                f"| {np.median(cpu) if cpu else 0:.2f} / {max(cpu) if cpu else 0:.2f} |"
            )
    return "\n".join(out)


def _clear(row: dict) -> bool:
    """A refusal is clear when it is one line naming the file and no internal error."""
    if row["status"] == "ok":
        return True
    reason = row.get("reason", "")
    return "\n" not in reason and "internal error" not in reason.lower() and ": " in reason


def failure_classes(rows: list[dict]) -> dict[str, int]:
    """Count failures by reason with file names and numbers blanked out."""
    counts: dict[str, int] = {}
    for r in rows:
        if r["status"] == "ok":
            continue
        reason = r.get("reason", "")
        reason = reason.split(": ", 1)[1] if ": " in reason else reason
        reason = re.sub(r"[\w.%+-]+\.svg", "FILE", reason)
        reason = re.sub(r"\d[\d,.e+-]*", "#", reason)
        key = f"{r['status']}: {reason[:120]}"
        counts[key] = counts.get(key, 0) + 1
    return dict(sorted(counts.items(), key=lambda kv: -kv[1]))


def patho_table(rows: list[dict]) -> str:
    out = [
        "| drawing | mode | N | status | CPU s | wall s | peak MB | ratio | evenness |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        status = r["status"] if r["status"] == "ok" else f"{r['status']}: {r.get('reason', '')}"
        out.append(
            f"| {Path(r['file']).name} | {r['mode']} | {r['n']} | {status[:60]} "
            f"| {r.get('cpu', float('nan')):.2f} | {r.get('wall', float('nan')):.2f} "
            f"| {r.get('peak_mb', float('nan')):.0f} | {r.get('ratio', float('nan')):.2f} "
            f"| {r.get('evenness', float('nan')):.2f} |"
        )
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--files", type=int, default=200)
    ap.add_argument("--seed", type=int, default=14)
    ap.add_argument("--n", type=int, nargs="+", default=[50, 200, 1000])
    ap.add_argument("--modes", nargs="+", default=["outline", "fill"])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=30.0, help="CPU s per shape")
    ap.add_argument("--mem-mb", type=int, default=2000, help="address space per worker")
    ap.add_argument("--margin", type=float, default=1.1)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--corpus")
    ap.add_argument("--no-patho", action="store_true")
    args = ap.parse_args()
    files = sample_files(corpus_dir(args.corpus), args.files, args.seed)
    jobs = [[(f, m, n, args.margin) for m in args.modes for n in args.n] for f in files]
    t0, c0 = time.perf_counter(), os.times()
    rows: list[dict] = []
    partial = args.json.with_suffix(".partial.jsonl") if args.json else None
    if partial:
        partial.write_text("")
    with ThreadPoolExecutor(max(1, args.jobs)) as pool:
        futures = [pool.submit(run_file, t, args.timeout, args.mem_mb) for t in jobs]
        for k, fut in enumerate(as_completed(futures)):
            res = fut.result()
            rows += res
            if partial:  # rows as they come, so a run cut short still has its data
                with partial.open("a") as fh:
                    fh.writelines(json.dumps(r) + "\n" for r in res)
            if (k + 1) % 20 == 0:
                print(f"  {k + 1}/{len(jobs)} files", file=sys.stderr, flush=True)
    rows.sort(key=lambda r: (r["file"], r["mode"], r["n"]))
    patho: list[dict] = []
    if not args.no_patho:
        tmp = Path(tempfile.mkdtemp(prefix="showc-patho-"))
        try:
            for p in pathological(tmp):
                for mode in args.modes:
                    for n in (300, 1000):
                        patho += run_file([(p, mode, n, args.margin)], args.timeout, args.mem_mb)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    wall = time.perf_counter() - t0
    c1 = os.times()
    load = os.getloadavg()
    print(
        f"# {time.strftime('%Y-%m-%d', time.gmtime())}, {platform.machine()} "
        f"{os.cpu_count()} cores, python {platform.python_version()}, load "
        f"{load[0]:.1f}; {len(files)} files (seed {args.seed}), margin {args.margin}, "
        f"{wall:.0f} s wall, {c1.children_user + c1.children_system - c0.children_user - c0.children_system:.0f} s CPU"
    )
    print()
    print(corpus_table(rows, args.n, len(files)))
    print()
    print("Failures by reason:")
    for reason, count in failure_classes(rows).items():
        print(f"- {count} x {reason}")
    if patho:
        print()
        print(patho_table(patho))
    if args.json:
        args.json.write_text(json.dumps({"rows": rows, "pathological": patho}, indent=1))


if __name__ == "__main__":
    if sys.argv[1:] == ["--worker"]:
        worker()
    else:
        main()
