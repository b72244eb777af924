"""Per-frame cost of the viser preview (interpolation, cKDTree near misses, viser messages),
and the cost of the soundtrack's routes (the clock one player polls ten times a second).

Usage: python benchmarks/preview.py [N ...]  (default 2000 20000)
       python benchmarks/preview.py --sound   (the /showc/clock and /showc/audio replies)
"""

import contextlib
import io
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import viser  # noqa: E402

from showc.preview import Preview  # noqa: E402
from tests.test_preview import make_show  # noqa: E402


def per_frame(p: Preview, times: np.ndarray, repeats: int = 3) -> float:
    """Median over ``repeats`` passes of the mean ms per scene update."""
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for t in times:
            p.set_time(float(t))
        runs.append((time.perf_counter() - t0) / len(times) * 1e3)
    return float(np.median(runs))


def sound() -> None:
    """Wall and CPU ms per reply of the clock and of a 1 MB track, over loopback."""
    import tempfile
    import urllib.request

    from showc.pipeline import compile_show
    from showc.preview import PreviewSettings, served
    from tests.test_preview_audio import TINY, with_music, write_wav

    folder = Path(tempfile.mkdtemp())
    (folder / "tiny.yaml").write_text(TINY)
    compiled = compile_show(folder / "tiny.yaml")
    write_wav(folder / "track.wav", 24.0, rate=22050)  # 1.06 MB
    compiled = with_music(compiled, folder / "track.wav")
    print("| reply | wall ms | CPU ms (server + client) |")
    print("| --- | ---: | ---: |")
    with served(compiled, host="127.0.0.1", port=0, settings=PreviewSettings(stars=0)) as (
        _,
        url,
    ):
        for path, n in (("/showc/clock", 500), ("/showc/audio", 50)):
            w0, c0 = time.perf_counter(), time.process_time()
            for _ in range(n):
                urllib.request.urlopen(url + path).read()
            wall, cpu = time.perf_counter() - w0, time.process_time() - c0
            print(f"| {path} | {wall / n * 1e3:.2f} | {cpu / n * 1e3:.2f} |")


if sys.argv[1:] == ["--sound"]:
    sound()
    sys.exit(0)

print("| drones | overlay on, ms/frame | overlay off | overlay + trails |")
print("| ---: | ---: | ---: | ---: |")
for n in [int(a) for a in sys.argv[1:]] or [2000, 20000]:
    show = make_show(n)
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        p = Preview(show, server)
        ts = np.linspace(1, 39, 60) + 0.033
        on = per_frame(p, ts)
        p.set_overlay(False)
        off = per_frame(p, ts)
        p.set_overlay(True)
        p.set_trails(True)
        trails = per_frame(p, ts[:20])
        server.stop()
    print(f"| {n:,} | {on:.1f} | {off:.1f} | {trails:.1f} |")
