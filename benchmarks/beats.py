"""Beat detection against ground truth on synthetic tracks with known beats.

    python benchmarks/beats.py [--seconds 30]

Each track is synthesised here: a kick on every beat (downbeats louder), optionally
hi-hats between the beats, white noise, and a tempo that ramps or steps. The detector is
showc.audio.analyse (librosa, see showc/audio/beats.py). Scored with the beat-tracking
F-measure, 70 ms window, mir_eval's definition and evaluate() convention: beats before 5 s
are dropped from both lists first. Prints one row per track and the CPU seconds of the
detection (time.process_time; the first track also pays librosa's import and numba JIT).
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from showc.audio import analyse, f_measure

SR = 22_050


def track(bpm, seconds, *, to=None, step=False, hats=False, noise=0.0, seed=0):
    """(samples (S,) float32, beats (B,) s): beats from 0.5 s at ``bpm``, ramping linearly
    to ``to`` bpm over the track (or stepping to it at half-time with ``step``)."""
    rng = np.random.default_rng(seed)
    beats = [0.5]
    while beats[-1] < seconds - 0.3:
        frac = beats[-1] / seconds
        cur = (
            bpm if to is None else (to if frac >= 0.5 else bpm) if step else bpm + (to - bpm) * frac
        )
        beats.append(beats[-1] + 60.0 / cur)
    beats = np.array(beats[:-1])
    y = np.zeros(int(seconds * SR))
    t = np.arange(int(0.25 * SR)) / SR
    kick = np.sin(2 * np.pi * (50 + 100 * np.exp(-t * 25)) * t) * np.exp(-t * 12)
    th = np.arange(int(0.04 * SR)) / SR
    hat = rng.normal(0, 1, len(th)) * np.exp(-th * 90) * 0.12
    for i, b in enumerate(beats):
        s = int(b * SR)
        y[s : s + len(kick)] += kick[: len(y) - s] * (1.0 if i % 4 == 0 else 0.7)
        if hats and i + 1 < len(beats):
            h = int((b + beats[i + 1]) / 2 * SR)
            y[h : h + len(hat)] += hat[: max(0, len(y) - h)]
    y = y / np.abs(y).max()
    if noise:
        y = y + rng.normal(0, noise, len(y))
    return y.astype(np.float32), beats


def cases():
    for bpm in (60, 80, 100, 120, 140, 160, 180):
        yield f"steady {bpm}", dict(bpm=bpm)
    for bpm in (70, 125, 175):
        yield f"steady {bpm} + hi-hats", dict(bpm=bpm, hats=True)
    for bpm in (90, 150):
        yield f"steady {bpm} + noise 0.3", dict(bpm=bpm, noise=0.3, hats=True)
    yield "ramp 100 -> 140", dict(bpm=100, to=140)
    yield "ramp 160 -> 120", dict(bpm=160, to=120, hats=True)
    yield "step 90 -> 120", dict(bpm=90, to=120, step=True)
    yield "step 150 -> 100 + noise", dict(bpm=150, to=100, step=True, noise=0.3)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=30.0)
    args = ap.parse_args()
    print(f"# {platform.machine()}, python {platform.python_version()}, {args.seconds:g} s tracks")
    print(f"{'track':<26} {'tempo':>7} {'found':>7} {'F':>6} {'P':>6} {'R':>6} {'cpu s':>6}")
    steady = []
    for name, kw in cases():
        y, truth = track(seconds=args.seconds, **kw)
        t0 = time.process_time()
        a = analyse(y, SR)
        cpu = time.process_time() - t0
        ref, est = truth[truth >= 5.0], a.beats[a.beats >= 5.0]
        f = f_measure(ref, est)
        hit = round(f * (len(ref) + len(est)) / 2)
        p, r = hit / max(len(est), 1), hit / max(len(ref), 1)
        if name.startswith("steady"):
            steady.append(f)
        true_tempo = 60.0 / np.median(np.diff(truth))
        print(f"{name:<26} {true_tempo:7.1f} {a.tempo:7.1f} {f:6.3f} {p:6.3f} {r:6.3f} {cpu:6.2f}")
    print(f"# steady tempo: min F {min(steady):.3f}, mean F {np.mean(steady):.3f}")


if __name__ == "__main__":
    main()
