"""LED colours over time: keyframe colours through each transition, effects over each hold.

The base layer is the plan's keyframe colours: held before the first and after the last
keyframe, constant through a hold, and in a transition changed as the formation it flies
into asks (``lights_in``): ``blend`` (the default: a linear ramp in sRGB components, the
behaviour of shows without effects), ``dim`` (down to black at mid-transition in linear
light, the next colours coming up from black) or ``keep`` (the old colours until arrival).
Over each formation's hold its ``lights`` are layered in order in linear-light RGB. The
steady effects (solid, fade, gradient, image) also set the colours a transition starts
from and arrives at, so a transition ramps from what the drones showed to what they will
show; the flickering ones (sparkle, twinkle, pulse, strobe) do not. A formation's
``transition_lights`` are layered over the transition into it (after ``lights_in``), on
the targets the drones fly to.

Loops run over time chunks, keyframe segments, formations and effects, never over drones.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from showc.lights import fade, gradient, image, pulse, solid, sparkle
from showc.lights.color import to_linear, to_srgb
from showc.lights.scene import Scene
from showc.model import FlightPlan, Formation, Show
from showc.model.show import LightEffect
from showc.shapes.place import frame_matrix

Effect = Callable[[np.ndarray, np.ndarray, Scene, LightEffect], np.ndarray]
EFFECTS: dict[str, Effect] = {
    "solid": solid.apply,
    "fade": fade.apply,
    "gradient": gradient.apply,
    "image": image.apply,
    "sparkle": sparkle.apply,
    "twinkle": sparkle.apply,
    "pulse": pulse.apply,
    "strobe": pulse.apply,
}
STEADY = frozenset({"solid", "fade", "gradient", "image"})
CHUNK = 1 << 21  # drone-frames computed at once (about 50 MB of float32 working arrays)


def colors_at(plan: FlightPlan, times: np.ndarray, *, show: Show | None = None) -> np.ndarray:
    """RGBA colour of every drone at every time.

    ``times`` (T,) s -> (T, N, 4) uint8 sRGB. ``show`` gives the formations' ``lights`` and
    ``lights_in`` and the music's beats; without it (or without effects) each transition
    is a linear sRGB ramp between the keyframe colours, as it always was.
    """
    times = np.asarray(times, dtype=float)
    kt = np.asarray(plan.times, dtype=float)
    lit = _lit(plan, show)
    keycols = np.array(plan.colors, dtype=np.uint8)
    for f, k, scene, layers in lit:  # what the steady effects show at arrival and departure
        for j in (k, k + 1) if f.hold > 0 else (k,):
            row = keycols[j][None].copy()  # each part's own effects, then the formation's
            for m, effects, sub in layers:
                row[:, m] = _layer(row[:, m], kt[j : j + 1], effects, sub, steady=True)
            keycols[j] = _layer(row, kt[j : j + 1], f.lights, scene, steady=True)[0]
    dark = plan.dark
    if dark is not None:  # parked drones stay dark whatever the effects say
        keycols[dark, :3] = 0
    modes = _modes(plan, show)
    out = np.empty((len(times), plan.n_drones, 4), dtype=np.uint8)
    step = max(1, CHUNK // max(plan.n_drones, 1))
    for a in range(0, len(times), step):
        t = times[a : a + step]
        out[a : a + step] = _base(t, kt, plan.colors, keycols, modes)
        block = out[a : a + step]
        for f, k, scene, layers in lit:
            sel = np.flatnonzero((t >= f.at) & (t <= f.end))
            for m, effects, sub in layers if len(sel) else ():  # each part's own effects,
                part = block[sel][:, m]  # then the formation's over the whole scene
                block[np.ix_(sel, np.flatnonzero(m))] = _layer(
                    part, t[sel], effects, sub, steady=False
                )
            if len(sel) and f.lights:
                block[sel] = _layer(block[sel], t[sel], f.lights, scene, steady=False)
            way = np.flatnonzero((t >= kt[k - 1]) & (t < f.at)) if k > 0 else []
            if len(way) and f.transition_lights:
                block[way] = _layer(block[way], t[way], f.transition_lights, scene, steady=False)
        if dark is not None:  # parked at a keyframe, or through a segment dark at both ends
            k0 = np.clip(np.searchsorted(kt, t, side="right") - 1, 0, len(kt) - 1)
            k1 = np.minimum(k0 + 1, len(kt) - 1)
            off = dark[k0] & (dark[k1] | (t == kt[k0])[:, None])
            block[..., :3][off] = 0
    return out


def _base(
    times: np.ndarray,
    kt: np.ndarray,
    plancols: np.ndarray,
    keycols: np.ndarray,
    modes: list[str],
) -> np.ndarray:
    """(T, N, 4) uint8: the plan's colours through each hold (``plancols`` (K, N, 4)), and
    through each transition from what the drones showed to what they will show
    (``keycols`` (K, N, 4): the plan's colours with the steady effects at that moment)."""
    out = np.empty((len(times), keycols.shape[1], 4), dtype=np.uint8)
    cols = keycols.astype(np.float32)
    seg = np.clip(np.searchsorted(kt, times, side="right") - 1, 0, len(kt) - 1)
    for k in np.unique(seg):
        idx = np.flatnonzero(seg == k)
        if k == len(kt) - 1 or kt[k + 1] <= kt[k]:
            out[idx] = keycols[k]
            continue
        if modes[k] == "hold":
            out[idx] = plancols[k]
            continue
        w = np.clip((times[idx] - kt[k]) / (kt[k + 1] - kt[k]), 0.0, 1.0)
        if modes[k] == "keep":
            out[idx] = keycols[k]
        elif modes[k] == "dim":
            half = w >= 0.5
            bright = np.abs(1.0 - 2.0 * w).astype(np.float32)[:, None, None]
            src = np.where(half[:, None, None], keycols[k + 1][None], keycols[k][None])
            out[idx] = src
            out[idx, :, :3] = to_srgb(to_linear(src[..., :3]) * bright)
        else:
            w = w.astype(np.float32)[:, None, None]
            c0, c1 = cols[k][None], cols[k + 1][None]
            out[idx] = np.rint(c0 + w * (c1 - c0)).astype(np.uint8)
    return out


def _layer(
    block: np.ndarray,
    times: np.ndarray,
    effects: tuple[LightEffect, ...],
    scene: Scene,
    *,
    steady: bool,
) -> np.ndarray:
    """``block`` (T, N, 4) uint8 with ``effects`` layered over it in order, at ``times``
    (T,); only the steady kinds when ``steady``."""
    effects = tuple(e for e in effects if (e.kind in STEADY) or not steady)
    if not effects:
        return block
    rgb = to_linear(block[..., :3])
    for e in effects:
        on = (times >= e.start) & (times <= e.end)
        if on.all():
            rgb = EFFECTS[e.kind](rgb, times, scene, e)
        elif on.any():
            rgb[on] = EFFECTS[e.kind](rgb[on], times[on], scene, e)
    out = block.copy()
    out[..., :3] = to_srgb(rgb)
    return out


def _lit(plan: FlightPlan, show: Show | None) -> list[tuple[Formation, int, Scene, list]]:
    """The formations that have effects, each with its arrival keyframe, its Scene and its
    parts' own layers: ``(drone mask (N,) bool, effects, the part's Scene of those drones)``."""
    if show is None:
        return []
    beats = np.asarray(show.music.beats if show.music is not None else np.zeros(0), float)
    out = []
    for f in show.formations:
        lit_parts = plan.part is not None and any(p.lights for p in f.parts)
        if not (f.lights or f.transition_lights or lit_parts) or f.name not in plan.labels:
            continue
        k = plan.labels.index(f.name)
        points = np.asarray(plan.positions[k], dtype=float)
        center = np.asarray(f.center, dtype=float)
        uv = ((points - center) @ frame_matrix(f.shape.plane, f.rotate))[:, :2]
        ids = np.arange(plan.n_drones, dtype=np.int64)
        layers = []
        for j, part in enumerate(f.parts if lit_parts else ()):
            m = plan.part[k] == j
            if part.lights and m.any():
                pc = np.asarray(part.center, dtype=float)
                puv = ((points[m] - pc) @ frame_matrix(part.shape.plane, part.rotate))[:, :2]
                layers.append((m, part.lights, Scene(points[m], puv, ids[m], beats, pc)))
        out.append((f, k, Scene(points, uv, ids, beats, center), layers))
    return out


def _modes(plan: FlightPlan, show: Show | None) -> list[str]:
    """For each keyframe segment, how its colours change (``blend`` unless the formation
    it flies into says otherwise)."""
    into = {f.name: f.lights_in for f in show.formations} if show is not None else {}
    labels = plan.labels
    return [
        into.get(labels[k + 1], "blend") if labels[k + 1] != labels[k] else "hold"
        for k in range(len(labels) - 1)
    ] + ["blend"]
