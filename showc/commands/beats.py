"""``showc beats TRACK [--json]``: a track's tempo, beat times and onsets (librosa)."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "beats",
        help="print a track's tempo, beat times and onsets",
        description="Detect the tempo, beats and onsets of an audio file (WAV, FLAC, OGG or "
        "MP3; at most 20 minutes, 64 MiB). Times are seconds of track time.",
    )
    p.add_argument("track", help="audio file")
    p.add_argument("--json", action="store_true", help="print JSON for machines")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from showc.audio import analyse, read_mono
    from showc.model import InputError

    path = Path(args.track)
    if not path.is_file():
        raise InputError(args.track, "no such file")
    samples, rate, info = read_mono(path, args.track)
    a = analyse(samples, rate)
    if args.json:
        doc = {
            "file": args.track,
            "format": info.format,
            "rate": info.rate,
            "channels": info.channels,
            "duration": round(info.duration, 3),
            "tempo": round(a.tempo, 2),
            "beats": [round(float(b), 3) for b in a.beats],
            "onsets": [round(float(o), 3) for o in a.onsets],
        }
        print(json.dumps(doc, indent=2))
        return 0
    plural = "s" if info.channels != 1 else ""
    print(
        f"{args.track}: {info.format}, {info.rate} Hz, {info.channels} channel{plural}, "
        f"{info.duration:.2f} s"
    )
    print(f"tempo: {a.tempo:.1f} bpm")
    print(f"beats ({len(a.beats)}): " + " ".join(f"{b:.3f}" for b in a.beats))
    print(f"onsets ({len(a.onsets)}): " + " ".join(f"{o:.3f}" for o in a.onsets))
    return 0
