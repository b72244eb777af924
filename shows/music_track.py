"""Synthesise the bundled show's soundtrack and picture: ``python shows/music_track.py``.

Writes ``shows/music.ogg`` (60 s, 120 bpm, first beat at 0.5 s, mono 22,050 Hz Vorbis:
kick on every beat, snare on 2 and 4, hi-hats between beats, a bass and pad chord per bar
A-F-C-G, faded out over the last 2 s) and ``shows/music_sun.png`` (24 x 24: a sun over
the sea) with numpy, soundfile and Pillow. Royalty-free: the project made it. The Ogg
stream serial number is random, so a rerun gives the same audio in different bytes (the
committed file is the reference).
"""

from pathlib import Path

import numpy as np
import soundfile as sf
from PIL import Image

HERE = Path(__file__).resolve().parent


sr = 22050
bpm = 120.0
first = 0.5
seconds = 60.0
beat = 60 / bpm
n = int(seconds * sr)
y = np.zeros(n)
rng = np.random.default_rng(16)


def add(at, sig):
    s = int(round(at * sr))
    seg = sig[: max(0, n - s)]
    y[s : s + len(seg)] += seg


t = np.arange(int(0.3 * sr)) / sr
kick = np.sin(2 * np.pi * (50 + 100 * np.exp(-t * 25)) * t) * np.exp(-t * 12)
tn = np.arange(int(0.15 * sr)) / sr
snare = (
    rng.normal(0, 1, len(tn)) * np.exp(-tn * 25) * 0.35
    + np.sin(2 * np.pi * 190 * tn) * np.exp(-tn * 20) * 0.3
)
th = np.arange(int(0.04 * sr)) / sr
hat = rng.normal(0, 1, len(th)) * np.exp(-th * 90) * 0.12
roots = [55.0, 43.65, 65.41, 49.0]  # A1 F1 C2 G1
beats = first + beat * np.arange(int((seconds - first) / beat) + 1)
for i, b in enumerate(beats):
    add(b, kick * (1.0 if i % 4 == 0 else 0.8))
    if i % 4 in (1, 3):
        add(b, snare)
    add(b + beat / 2, hat)
    if i % 4 == 0:
        bar = i // 4
        f = roots[bar % 4]
        tb = np.arange(int(4 * beat * sr)) / sr
        env = np.minimum(1, tb * 20) * np.exp(-tb * 0.6)
        bass = (np.sin(2 * np.pi * f * tb) + 0.3 * np.sin(2 * np.pi * 2 * f * tb)) * env * 0.35
        pad = sum(np.sin(2 * np.pi * f * 4 * r * tb) for r in (1, 1.26, 1.5)) * env * 0.05
        add(b, bass + pad)
y /= np.abs(y).max() * 1.05
fade = np.minimum(1, (seconds - np.arange(n) / sr) / 2.0)
y *= fade
sf.write(
    HERE / "music.ogg",
    y.astype(np.float32),
    sr,
    format="OGG",
    subtype="VORBIS",
    compression_level=0.8,
)
# a 24 x 24 image: a sun over the sea
h = w = 24
yy, xx = np.mgrid[0:h, 0:w]
img = np.zeros((h, w, 3), np.uint8)
img[:] = (10, 20, 90)
img[yy < 14] = (255, 120, 30)
img[(yy - 9) ** 2 + (xx - 12) ** 2 < 25] = (255, 230, 60)
img[yy >= 14] = (0, 70, 200)
img[(yy >= 14) & ((yy + xx) % 5 == 0)] = (120, 200, 255)
Image.fromarray(img).save(HERE / "music_sun.png", optimize=True)
