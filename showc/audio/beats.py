"""Beats and onsets of a track, a beat grid from a tempo, and the beat F-measure.

Detection is librosa's (the standard music-analysis library, well kept, numba already a
dependency of showc): an onset-strength envelope, a tempo estimate and Ellis' dynamic-
programming beat tracker. ``f_measure`` is the beat-tracking F-measure as mir_eval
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
    env = librosa.onset.onset_strength(y=y, sr=sr, hop_length=hop)
    _, frames = librosa.beat.beat_track(onset_envelope=env, sr=sr, hop_length=hop, trim=False)
    beats = librosa.frames_to_time(frames, sr=sr, hop_length=hop)
    onsets = librosa.onset.onset_detect(
        onset_envelope=env, sr=sr, hop_length=hop, units="time", backtrack=False
    )
    tempo = 60.0 / float(np.median(np.diff(beats))) if len(beats) > 1 else 0.0
    return BeatAnalysis(tempo, np.asarray(beats, float), np.asarray(onsets, float), len(y) / sr)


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
