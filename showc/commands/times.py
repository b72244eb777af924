"""``showc times SHOW [--json]``: every time the show file writes as a beat, bar, cue or
clock, with the seconds it resolved to; the cues; the music's beat grid."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "times",
        help="print the show's resolved times, cues and beat grid",
        description="Parse a show file and print each time written as a beat, bar, cue or "
        "'M:SS' with the seconds it resolved to, then the cues and the music's beats.",
    )
    p.add_argument("show", help="show file (YAML)")
    p.add_argument("--json", action="store_true", help="print JSON for machines")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import json

    from showc.parse import load_show

    show = load_show(args.show)
    music = show.music
    if args.json:
        doc = {
            "show": show.name,
            "times": [
                {
                    "key": r.key,
                    "written": r.written,
                    "seconds": round(r.seconds, 6),
                    "line": r.where.line if r.where else None,
                }
                for r in show.times
            ],
            "cues": [{"name": c.name, "time": round(c.time, 6)} for c in show.cues],
            "music": None
            if music is None
            else {
                "file": music.file.name,
                "offset": music.offset,
                "bpm": music.bpm,
                "beats_per_bar": music.beats_per_bar,
                "beats": [round(float(b), 6) for b in music.beats],
            },
        }
        print(json.dumps(doc, indent=2))
        return 0
    for r in show.times:
        line = f"{r.where.line}: " if r.where else ""
        print(f"{line}{r.key} = {r.written} -> {r.seconds:.3f} s")
    for c in show.cues:
        print(f"cue {c.name!r}: {c.time:.3f} s")
    if music is not None:
        how = f"{music.bpm:g} bpm" if music.bpm else "detected"
        first = ", ".join(f"{b:.3f}" for b in music.beats[:4])
        print(
            f"music {music.file.name}: {len(music.beats)} beats ({how}), "
            f"{music.beats_per_bar} a bar, offset {music.offset:g} s; first beats {first} s"
        )
    return 0
