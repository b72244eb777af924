"""Audio: reading a soundtrack (bounded before decoding) and finding its beats and onsets.

- :mod:`~showc.audio.read`: ``probe(path)`` (header only) and ``read_mono(path)`` for WAV,
  FLAC, OGG and MP3 through soundfile (libsndfile >= 1.1 reads MP3), sizes and durations
  capped before any sample is decoded;
- :mod:`~showc.audio.beats`: ``analyse(samples, rate)`` (tempo, beats, onsets through
  librosa), ``grid(bpm, first_beat, duration)`` and ``f_measure`` (the beat-tracking
  F-measure, 70 ms window, as mir_eval defines it).
"""

from showc.audio.beats import BeatAnalysis, analyse, f_measure, grid
from showc.audio.read import MAX_AUDIO_BYTES, MAX_AUDIO_SECONDS, AudioInfo, probe, read_mono

__all__ = [
    "MAX_AUDIO_BYTES",
    "MAX_AUDIO_SECONDS",
    "AudioInfo",
    "BeatAnalysis",
    "analyse",
    "f_measure",
    "grid",
    "probe",
    "read_mono",
]
