"""Skybrush light programs: per-frame colours compiled to bytecode, and bytecode run back.

The bytecode (version 1, as Skybrush's loader and firmware run it) is a byte string of
commands; every duration and timestamp is a variable-length unsigned integer (7 bits a
byte, least significant group first, high bit set on every byte but the last) counting
20 ms frames (50 per second). Commands: 0 end, 1 nop, 2 sleep D, 3 wait-until T,
4 set colour R G B D, 5 set grey L D, 6 set black D, 7 set white D, 8 fade to colour R G B
D, 9 fade to grey L D, 10 fade to black D, 11 fade to white D, 12 loop-begin K (K = 0:
forever), 13 loop-end, 20 / 21 pyro (one channel byte, no light effect). A fade starts
from the colour in effect and ends on its target, which then holds.

:func:`compile_lights` writes constant runs (set) and linear ramps (fade), never one
command per frame: breakpoints shared by all drones are found by a vectorised split of
the frame sequence (a ramp is kept while every drone's every frame is within
``tolerance`` levels of it). :func:`run_program` executes a program into slices
(start s, end s, start RGB, end RGB) with its cost bounded before it runs away (loops).
"""

from __future__ import annotations

import base64

import numpy as np

FPS = 50  # bytecode frames per second
OPCODES = frozenset({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 20, 21})
MAX_STEPS = 1_000_000  # commands one program may execute (loops included)
MAX_SLICES = 200_000  # colour slices one program may produce


class LightError(ValueError):
    """A light program that cannot be run (unknown opcode, truncated, runaway loop)."""


def _varuint(n: int) -> bytes:
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


_BLOCK = 1_000_000  # frame-drone-channel values per step (bounded memory at any fleet size)


def _piece_error(colors: np.ndarray, a: int, b: int) -> np.ndarray:
    """Largest deviation (levels) over drones and channels of frames a+1..b-1 from the
    straight line between frames a and b: (b - a - 1,) float32, in bounded blocks."""
    c0 = colors[a].astype(np.float32)
    dc = colors[b].astype(np.float32) - c0
    step = max(1, _BLOCK // max(c0.size, 1))
    out = np.empty(max(b - a - 1, 0), dtype=np.float32)
    for f in range(a + 1, b, step):
        g = min(f + step, b)
        w = ((np.arange(f, g) - a) / (b - a)).astype(np.float32)[:, None, None]
        line = c0[None] + w * dc[None]
        out[f - a - 1 : g - a - 1] = np.abs(colors[f:g].astype(np.float32) - line).max(axis=(1, 2))
    return out


def _breakpoints(colors: np.ndarray, tolerance: float) -> np.ndarray:
    """Frame indices (sorted, first 0 and last T-1) where a linear piece of every drone's
    colour may start or end. ``colors`` (T, N, 3) uint8; a piece [a, b] is accepted when
    every frame of every drone is within ``tolerance`` of the straight line from a to b.
    """
    T = colors.shape[0]
    keep = {0, T - 1}
    stack = [(0, T - 1)] if T > 1 else []
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        err = _piece_error(colors, a, b)
        k = int(np.argmax(err))
        if err[k] > tolerance:
            m = a + 1 + k
            keep.add(m)
            stack += [(a, m), (m, b)]
    return np.array(sorted(keep), dtype=np.int64)


def _set(c: tuple[int, int, int], d: int) -> bytes:
    r, g, b = c
    if r == g == b:
        if r == 0:
            return bytes([6]) + _varuint(d)
        if r == 255:
            return bytes([7]) + _varuint(d)
        return bytes([5, r]) + _varuint(d)
    return bytes([4, r, g, b]) + _varuint(d)


def _fade(c: tuple[int, int, int], d: int) -> bytes:
    r, g, b = c
    if r == g == b:
        if r == 0:
            return bytes([10]) + _varuint(d)
        if r == 255:
            return bytes([11]) + _varuint(d)
        return bytes([9, r]) + _varuint(d)
    return bytes([8, r, g, b]) + _varuint(d)


def compile_lights(
    times: np.ndarray, colors: np.ndarray, *, tolerance: float = 1.0
) -> tuple[list[bytes], float]:
    """Bytecode for every drone from its per-frame colour.

    ``times`` (T,) s from show start (rounded to 20 ms frames, each breakpoint on its own
    frame so durations never drift); ``colors`` (T, N, 3 or 4) uint8 (RGB used).
    Returns (programs, worst) with one program per drone and the largest deviation in
    levels of the compiled program from the given colours at the frames.
    """
    rgb = np.asarray(colors)[..., :3]
    T, N = rgb.shape[:2]
    frames = np.rint(np.asarray(times, dtype=np.float64) * FPS).astype(np.int64)
    bp = _breakpoints(rgb, tolerance)
    cols = rgb[bp].astype(int)  # (B, N, 3)
    fb = frames[bp]
    worst = 0.0
    for a, b in zip(bp[:-1], bp[1:], strict=True):
        if b - a > 1:
            worst = max(worst, float(_piece_error(rgb, int(a), int(b)).max()))
    programs: list[bytes] = []
    const = np.all(cols[1:] == cols[:-1], axis=2)  # (B-1, N): piece k is constant
    for i in range(N):
        out = bytearray()
        cur = tuple(int(v) for v in cols[0, i])
        run = 0  # frames of constant colour ``cur`` not yet written
        for k in range(len(bp) - 1):
            d = int(fb[k + 1] - fb[k])
            if const[k, i]:
                run += d
                continue
            out += _set(cur, run)  # duration 0 still sets the colour the fade starts from
            run = 0
            cur = tuple(int(v) for v in cols[k + 1, i])
            out += _fade(cur, d)
        if run or not out:
            out += _set(cur, run)
        out.append(0)
        programs.append(bytes(out))
    return programs, worst


def encode_program(program: bytes) -> dict:
    """The ``lights`` object of a drone: ``{"version": 1, "data": base64}``."""
    return {"version": 1, "data": base64.b64encode(program).decode("ascii")}


def run_program(program: bytes, *, horizon: float) -> np.ndarray:
    """The colour slices of ``program`` up to ``horizon`` s: (S, 8) float64 rows
    ``[start, end, r0, g0, b0, r1, g1, b1]`` (levels 0..255; r0 == r1... for constant
    slices). Before the first slice the colour is black; after the last, its end colour
    holds. A sleep or a wait holds the colour in effect. Raises :class:`LightError`.
    """
    n = len(program)
    pos = 0
    t = 0  # frames
    color = [0.0, 0.0, 0.0]
    rows: list[list[float]] = []
    loops: list[list[int]] = []
    limit = int(horizon * FPS) + 1
    steps = 0

    def byte() -> int:
        nonlocal pos
        if pos >= n:
            raise LightError("light program ends in the middle of a command")
        v = program[pos]
        pos += 1
        return v

    def varuint() -> int:
        value = shift = 0
        while True:
            b = byte()
            value |= (b & 0x7F) << shift
            shift += 7
            if b < 128:
                return value
            if shift > 35:
                raise LightError("light program has an over-long duration")

    def emit(d: int, end: list[float]) -> None:
        nonlocal t, color
        if d > 0:
            rows.append([t / FPS, (t + d) / FPS, *color, *end])
            if len(rows) > MAX_SLICES:
                raise LightError(f"light program has more than {MAX_SLICES} colour changes")
        t += d
        color = list(end)

    while pos < n and t <= limit:
        steps += 1
        if steps > MAX_STEPS:
            raise LightError(f"light program runs more than {MAX_STEPS} commands")
        op = byte()
        if op == 0:
            break
        if op not in OPCODES:
            raise LightError(f"unknown light program command {op} at byte {pos - 1}")
        if op == 1:
            continue
        if op == 2:
            emit(varuint(), color)
        elif op == 3:
            target = varuint()
            emit(max(0, target - t), color)
        elif op in (4, 8):
            c = [float(byte()), float(byte()), float(byte())]
            d = varuint()
            if op == 4:
                color = c
            emit(d, c)
        elif op in (5, 9):
            g = float(byte())
            d = varuint()
            if op == 5:
                color = [g, g, g]
            emit(d, [g, g, g])
        elif op in (6, 7, 10, 11):
            g = 0.0 if op in (6, 10) else 255.0
            d = varuint()
            if op in (6, 7):
                color = [g, g, g]
            emit(d, [g, g, g])
        elif op == 12:
            k = byte()
            loops.append([pos, k if k > 0 else -1])
        elif op == 13:
            if not loops:
                raise LightError("light program ends a loop it never began")
            top = loops[-1]
            if top[1] > 0:
                top[1] -= 1
            if top[1] != 0:
                pos = top[0]
            else:
                loops.pop()
        else:  # 20, 21: pyro channel
            byte()
    return np.array(rows, dtype=np.float64).reshape(-1, 8)


def colors_from_slices(slices: np.ndarray, times: np.ndarray) -> np.ndarray:
    """RGB levels (T, 3) float64 of the slices (:func:`run_program`) at ``times`` (T,) s.
    At a boundary the later slice holds (as the loader does)."""
    times = np.asarray(times, dtype=np.float64)
    if len(slices) == 0:
        return np.zeros((len(times), 3))
    k = np.searchsorted(slices[:, 0], times, side="right") - 1
    before = k < 0
    k = np.clip(k, 0, len(slices) - 1)
    s = slices[k]
    dur = s[:, 1] - s[:, 0]
    w = np.clip((times - s[:, 0]) / np.where(dur > 0, dur, 1.0), 0.0, 1.0)
    out = s[:, 2:5] + w[:, None] * (s[:, 5:8] - s[:, 2:5])
    out[before] = 0.0
    return out


def colors_of_fleet(slices: list[np.ndarray], times: np.ndarray) -> np.ndarray:
    """RGB (T, N, 3) uint8 (rounded levels) of every drone's slices at ``times`` (T,) s:
    :func:`colors_from_slices` for each drone, in one search over all drones' slices
    (keys ``drone * span + start``), in blocks of frames (no float copy of the result)."""
    times = np.asarray(times, dtype=np.float64)
    N = len(slices)
    counts = np.array([len(s) for s in slices], dtype=np.int64)
    out = np.zeros((len(times), N, 3), dtype=np.uint8)
    if counts.sum() == 0:
        return out
    allsl = np.concatenate([s for s in slices if len(s)])
    owner = np.repeat(np.arange(N), counts)
    lo = min(float(allsl[:, 0].min()), float(times.min(initial=0.0)))
    span = max(float(allsl[:, 1].max()), float(times.max(initial=0.0))) - lo + 1.0
    keys = owner * span + (allsl[:, 0] - lo)
    first = np.concatenate([[0], np.cumsum(counts)[:-1]])
    start = allsl[:, 0]
    dur = allsl[:, 1] - allsl[:, 0]
    inv = np.where(dur > 0, 1.0 / np.where(dur > 0, dur, 1.0), 0.0)
    c0 = allsl[:, 2:5].astype(np.float32)
    dc = (allsl[:, 5:8] - allsl[:, 2:5]).astype(np.float32)
    step = max(1, 1_000_000 // N)
    for a in range(0, len(times), step):
        t = times[a : a + step]
        q = np.arange(N)[None, :] * span + (t[:, None] - lo)  # (F, N)
        k = np.searchsorted(keys, q, side="right") - 1
        valid = (k >= first[None]) & (counts[None] > 0)
        k = np.clip(k, 0, len(allsl) - 1)
        w = np.clip((t[:, None] - start[k]) * inv[k], 0.0, 1.0).astype(np.float32)
        c = c0[k] + w[..., None] * dc[k]
        c[~valid] = 0.0
        np.rint(c, out=c)
        out[a : a + step] = np.clip(c, 0, 255)
    return out


__all__ = [
    "colors_of_fleet",
    "FPS",
    "OPCODES",
    "LightError",
    "colors_from_slices",
    "compile_lights",
    "encode_program",
    "run_program",
]
