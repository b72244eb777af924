"""Beats and onsets of a track, a beat grid from a tempo, and the beat F-measure.

Detection is librosa's (the standard music-analysis library, well kept; numba, its
heaviest dependency, is already one of showc's): the onset envelope is the spectral flux of
the *linear*-power mel spectrogram, where loud events (kick, bass) outweigh quiet broadband
ones (librosa's default log-power flux makes the tracker lock onto off-beat hi-hats of a
synthetic track, F = 0); the tempo is librosa's estimate on it, per 8 s window when it
changes; Ellis' dynamic-programming tracker places the beats at half, once and twice that
tempo and the metrical level the loud events mark is kept (``_metrical_level``). Figures:
benchmarks/beats.py and the README. ``f_measure`` is the beat-tracking F-measure as mir_eval
defines it: estimated and reference beats matched one to one within +-70 ms (a maximum
bipartite matching), F = 2PR / (P + R).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MAX_BEATS = 100_000


@dataclass(frozen=True)
class BeatAnalysis:
    """``tempo`` bpm (the median beat period's), ``beats`` (B,) and ``onsets`` (O,) s of
    track time, increasing; ``duration`` s."""

    tempo: float
    beats: np.ndarray
    onsets: np.ndarray
    duration: float


def analyse(samples: np.ndarray, rate: int) -> BeatAnalysis:
    """Beats and onsets of ``samples`` (S,) float32 mono at ``rate`` Hz."""
    import librosa

    y = np.asarray(samples, dtype=np.float32)
    sr = 22_050
    if rate != sr:
        y = librosa.resample(y, orig_sr=rate, target_sr=sr, res_type="soxr_hq")
    hop = 256
    mel = _mel(librosa, y, sr, hop)
    env = librosa.onset.onset_strength(S=librosa.power_to_db(mel), sr=sr, hop_length=hop)
    loud = np.concatenate([[0.0], np.maximum(0.0, np.diff(mel, axis=1)).sum(axis=0)])
    bpm = _tempo_curve(librosa, loud, sr, hop)
    frames = _metrical_level(librosa, loud, sr, hop, bpm)
    beats = librosa.frames_to_time(frames, sr=sr, hop_length=hop)
    onsets = librosa.onset.onset_detect(
        onset_envelope=env, sr=sr, hop_length=hop, units="time", backtrack=False
    )
    tempo = 60.0 / float(np.median(np.diff(beats))) if len(beats) > 1 else 0.0
    return BeatAnalysis(tempo, np.asarray(beats, float), np.asarray(onsets, float), len(y) / sr)


BLOCK_FRAMES = 4096  # mel frames computed at once (47 s at hop 256): bounded memory


def _mel(librosa, y: np.ndarray, sr: int, hop: int, n_fft: int = 2048) -> np.ndarray:
    """librosa's mel power spectrogram of ``y`` (centred frames), computed BLOCK_FRAMES
    frames at a time so that a long track never holds its whole STFT: (128, F) float32."""
    pad = np.pad(y, n_fft // 2)
    frames = 1 + len(y) // hop
    out = []
    for f0 in range(0, frames, BLOCK_FRAMES):
        f1 = min(frames, f0 + BLOCK_FRAMES)
        seg = pad[f0 * hop : (f1 - 1) * hop + n_fft]
        out.append(
            librosa.feature.melspectrogram(y=seg, sr=sr, n_fft=n_fft, hop_length=hop, center=False)
        )
    return np.concatenate(out, axis=1)


def _tempo_curve(librosa, env: np.ndarray, sr: int, hop: int) -> np.ndarray | float:
    """The tempo (bpm) per onset frame: librosa's local estimate (8 s windows), steadied by
    a 4 s median, octave flips folded to the whole track's estimate; a single number when
    it hardly changes (within 4 %). The tempogram is computed in blocks (bounded memory)."""
    from scipy.ndimage import median_filter

    win = int(round(8.0 * sr / hop))
    block, margin = BLOCK_FRAMES * 4, win
    parts, total = [], np.zeros(win)
    for f0 in range(0, len(env), block):  # blocks with 8 s of context each side
        lo, hi = max(0, f0 - margin), min(len(env), f0 + block + margin)
        tg = librosa.feature.tempogram(
            onset_envelope=env[lo:hi], sr=sr, hop_length=hop, win_length=win
        )
        core = tg[:, f0 - lo : f0 - lo + min(block, len(env) - f0)]
        total += core.sum(axis=1)
        parts.append(librosa.feature.tempo(tg=core, sr=sr, hop_length=hop, aggregate=None))
    local = np.concatenate(parts)
    mean_tg = (total / max(len(env), 1))[:, None]
    glob = float(librosa.feature.tempo(tg=mean_tg, sr=sr, hop_length=hop)[0])
    local = median_filter(local, size=max(1, int(4.0 * sr / hop)), mode="nearest")
    local = local * 2.0 ** np.round(np.log2(glob / local))  # octave flips folded back
    if np.all(np.abs(local / glob - 1.0) < 0.04):
        return glob
    return local


def _metrical_level(
    librosa, loud: np.ndarray, sr: int, hop: int, bpm: np.ndarray | float
) -> np.ndarray:
    """Beat frames at the metrical level the loud events mark: beats are tracked at half,
    once and twice the estimated tempo, and the fastest level whose quieter beats (the 25th
    percentile of the flux at its beats, above the median frame's) are at least 30 % as loud as the loudest level's
    wins: accented downbeats pass, off-beat hi-hats and silence do not. (A tempo estimate counts quiet
    off-beats too, doubling a slow tempo; it can also halve a fast one.)"""
    from scipy.ndimage import maximum_filter1d

    peak = maximum_filter1d(loud, 5)
    floor = float(np.median(peak))  # noise: what an arbitrary frame shows
    levels = []
    for c in (bpm / 2, bpm, bpm * 2):
        if not 30.0 <= np.median(c) <= 300.0:
            continue
        _, frames = librosa.beat.beat_track(
            onset_envelope=loud, sr=sr, hop_length=hop, trim=False, bpm=c
        )
        score = float(np.percentile(peak[frames], 25)) - floor if len(frames) else 0.0
        levels.append((float(np.median(c)), score, frames))
    best = max(score for _, score, _ in levels)
    fastest = max((lv for lv in levels if lv[1] >= 0.3 * best), key=lambda lv: lv[0])
    return fastest[2]


def grid(bpm: float, first_beat: float, duration: float) -> np.ndarray:
    """(B,) track seconds ``first_beat + k * 60 / bpm`` for k = 0, 1, ... up to ``duration``."""
    period = 60.0 / bpm
    n = min(MAX_BEATS, max(0, math.floor((duration - first_beat) / period + 1e-9) + 1))
    return first_beat + period * np.arange(n)


def f_measure(reference: np.ndarray, estimated: np.ndarray, window: float = 0.07) -> float:
    """Beat F-measure of ``estimated`` against ``reference`` (both (B,) s): beats matched
    one to one within ``window`` s (maximum matching), F = 2PR / (P + R); 0 if either is
    empty."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import maximum_bipartite_matching

    ref = np.sort(np.asarray(reference, dtype=float))
    est = np.sort(np.asarray(estimated, dtype=float))
    if len(ref) == 0 or len(est) == 0:
        return 0.0
    lo = np.searchsorted(est, ref - window, side="left")
    hi = np.searchsorted(est, ref + window, side="right")
    rows = np.repeat(np.arange(len(ref)), hi - lo)
    cols = np.concatenate([np.arange(a, b) for a, b in zip(lo, hi, strict=True)] or [[]])
    hits = np.abs(ref[rows] - est[cols.astype(int)]) <= window
    graph = csr_matrix(
        (np.ones(int(hits.sum())), (rows[hits], cols[hits].astype(int))),
        shape=(len(ref), len(est)),
    )
    matched = int((maximum_bipartite_matching(graph, perm_type="column") >= 0).sum())
    p, r = matched / len(est), matched / len(ref)
    return 0.0 if p + r == 0 else 2 * p * r / (p + r)
