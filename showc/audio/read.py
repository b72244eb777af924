"""Read a soundtrack with soundfile: WAV, FLAC, OGG (Vorbis/Opus) and MP3, bounded.

Before a sample is decoded the file's size is capped (:data:`MAX_AUDIO_BYTES`) and its
header read (``soundfile.info``): the format must be one of the four, the sample rate
sane, the duration under :data:`MAX_AUDIO_SECONDS`. Reading then asks for at most that
many frames, so a header that lies cannot make it decode more.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from showc.model import InputError, Location

MAX_AUDIO_BYTES = 64 << 20  # a 10-minute MP3 is ~10 MB, a 10-minute 16-bit WAV ~100 MB mono
MAX_AUDIO_SECONDS = 20 * 60.0
MAX_RATE = 192_000
FORMATS = {"WAV": "WAV", "WAVEX": "WAV", "FLAC": "FLAC", "OGG": "OGG", "MP3": "MP3"}


@dataclass(frozen=True)
class AudioInfo:
    """A soundtrack's header: ``format`` (WAV, FLAC, OGG, MP3), ``rate`` Hz, ``channels``,
    ``frames`` and ``duration`` s."""

    format: str
    rate: int
    channels: int
    frames: int
    duration: float


def probe(path: Path, where: Location | str | None = None) -> AudioInfo:
    """The header of audio file ``path``, checked; InputError at ``where`` otherwise."""
    import soundfile as sf

    where = where if where is not None else str(path)
    try:
        size = path.stat().st_size
    except OSError as e:
        raise InputError(where, f"cannot read audio file: {e.strerror or e}") from None
    if size > MAX_AUDIO_BYTES:
        raise InputError(
            where, f"audio file is {size:,} bytes; at most {MAX_AUDIO_BYTES:,} are read"
        )
    try:
        info = sf.info(str(path))
    except (sf.LibsndfileError, RuntimeError, TypeError) as e:
        raise InputError(where, f"not a readable WAV, FLAC, OGG or MP3 file ({e})") from None
    fmt = FORMATS.get(info.format)
    if fmt is None:
        raise InputError(where, f"audio format {info.format} is not WAV, FLAC, OGG or MP3")
    if not (0 < info.samplerate <= MAX_RATE) or not (0 < info.channels <= 16):
        raise InputError(where, f"audio header has {info.samplerate} Hz, {info.channels} channels")
    duration = info.frames / info.samplerate
    if duration > MAX_AUDIO_SECONDS:
        raise InputError(
            where,
            f"audio is {duration:,.0f} s long; a show's track may be at most "
            f"{MAX_AUDIO_SECONDS:,.0f} s",
        )
    return AudioInfo(fmt, int(info.samplerate), int(info.channels), int(info.frames), duration)


def read_mono(path: Path, where: Location | str | None = None) -> tuple[np.ndarray, int, AudioInfo]:
    """(samples (S,) float32 in [-1, 1], the channels averaged; rate Hz; the header)."""
    import soundfile as sf

    info = probe(path, where)
    cap = int(MAX_AUDIO_SECONDS * info.rate)
    try:
        data, rate = sf.read(str(path), frames=cap, dtype="float32", always_2d=True)
    except (sf.LibsndfileError, RuntimeError) as e:
        raise InputError(where or str(path), f"audio cannot be decoded ({e})") from None
    return data.mean(axis=1, dtype=np.float32), int(rate), info
