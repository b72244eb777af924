"""Light effects on exact colours at chosen times; truth computed here in float64."""

from __future__ import annotations

import numpy as np
import pytest

import showc.lights.core as core
from showc.lights import colors_at
from showc.lights.color import to_linear, to_srgb
from showc.model import FlightPlan, Formation, ShapeSpec, Show
from showc.model.show import LightEffect, Music

N = 4
STANDBY = (48, 48, 48)
BASE = (200, 100, 50)


def dec(c):
    c = np.asarray(c, dtype=np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def enc(x):
    x = np.clip(np.asarray(x, dtype=np.float64), 0, 1)
    s = np.where(x <= 0.0031308, x * 12.92, 1.055 * x ** (1 / 2.4) - 0.055)
    return np.rint(s * 255).astype(int)


def mixed(a, b, w):
    return enc(dec(a) + w * (dec(b) - dec(a)))


def _plan() -> FlightPlan:
    """home (t=0) -> formation 'a' reached at 10, held to 20 -> land at 30. Drones on a
    line along x (0, 1, 2, 3 m) at z = 10."""
    line = np.zeros((N, 3))
    line[:, 0] = np.arange(N)
    line[:, 2] = 10
    pos = np.stack([np.zeros((N, 3)), line, line, np.zeros((N, 3))])
    cols = np.zeros((4, N, 4), dtype=np.uint8)
    cols[..., 3] = 255
    cols[[0, 3], :, :3] = STANDBY
    cols[[1, 2], :, :3] = BASE
    return FlightPlan(np.array([0.0, 10.0, 20.0, 30.0]), pos, cols, ("home", "a", "a", "land"))


def _show(*effects: LightEffect, lights_in: str = "blend", beats=None) -> Show:
    f = Formation(
        "a",
        10.0,
        10.0,
        ShapeSpec("line", plane="xz"),
        (1.5, 0.0, 10.0),
        lights=tuple(effects),
        lights_in=lights_in,
    )
    music = None if beats is None else Music(file=None, beats=np.asarray(beats, float))
    return Show("t", N, (f,), 30.0, music=music)


def fx(kind, start=10.0, end=20.0, **params) -> LightEffect:
    return LightEffect(kind, start, end, params)


def rgb(show, t):
    return colors_at(_plan(), np.asarray(t, dtype=float), show=show)[..., :3].astype(int)


def test_srgb_round_trip_is_exact():
    v = np.arange(256, dtype=np.uint8)
    assert np.array_equal(
        to_srgb(to_linear(np.stack([v, v, v], axis=1))[:, :]), np.stack([v] * 3, 1)
    )


def test_no_effects_keeps_the_old_bytes():
    t = np.linspace(-1, 31, 321)
    old = colors_at(_plan(), t)
    assert np.array_equal(colors_at(_plan(), t, show=_show()), old)
    c = old[:, 0, 0].astype(float)
    k = np.searchsorted(t, 5.0)
    assert c[k] == np.rint(48 + (t[k] / 10) * (200 - 48))


def test_solid_in_hold_and_transitions_ramp_to_it():
    show = _show(fx("solid", color=(0, 255, 0)))
    c = rgb(show, [5.0, 10.0, 15.0, 20.0, 25.0])
    assert (c[1:4] == (0, 255, 0)).all()
    # the take-off ramps (sRGB components) from standby to the solid colour
    assert c[0, 0].tolist() == [24, 152, 24]
    assert c[4, 0].tolist() == [24, 152, 24]


def test_fade_to_black_and_from_a_colour():
    show = _show(fx("fade", start=12.0, to=(0, 0, 0), duration=2.0, **{"from": None}))
    c = rgb(show, [11.0, 13.0, 14.0, 19.0])
    assert (c[0] == BASE).all()
    assert (c[1] == enc(dec(BASE) * 0.5)).all()
    assert (c[2] == 0).all() and (c[3] == 0).all()
    show = _show(fx("fade", start=10.0, to=None, duration=4.0, **{"from": (0, 0, 255)}))
    c = rgb(show, [11.0])
    assert (c[0] == mixed((0, 0, 255), BASE, 0.25)).all()


def test_linear_gradient_along_x():
    stops = ((0.0, (255, 0, 0)), (1.0, (0, 0, 255)))
    c = rgb(_show(fx("gradient", stops=stops, axis="x")), [15.0])[0]
    for i in range(N):
        assert c[i].tolist() == mixed((255, 0, 0), (0, 0, 255), i / 3).tolist()


def test_radial_gradient_from_a_point_and_scrolling():
    stops = ((0.0, (255, 255, 255)), (0.5, (255, 0, 0)), (1.0, (0, 0, 0)))
    e = fx("gradient", stops=stops, center=(0.0, 0.0, 10.0), radius=3.0)
    c = rgb(_show(e), [15.0])[0]
    assert c[0].tolist() == [255, 255, 255]
    assert c[3].tolist() == [0, 0, 0]
    assert c[1].tolist() == mixed((255, 255, 255), (255, 0, 0), 2 / 3).tolist()
    moving = fx("gradient", stops=stops, center=(0.0, 0.0, 10.0), radius=3.0, speed=0.25)
    c = rgb(_show(moving), [11.0])[0]  # shifted by 0.25: drone 3 (u=1) -> 0.75
    assert c[3].tolist() == mixed((255, 0, 0), (0, 0, 0), 0.5).tolist()


def test_image_projected_in_the_formation_plane():
    px = np.zeros((1, 2, 3), dtype=np.uint8)
    px[0, 0] = (255, 0, 0)
    px[0, 1] = (0, 0, 255)
    c = rgb(_show(fx("image", pixels=px)), [15.0])[0]
    assert c.tolist() == [[255, 0, 0], [255, 0, 0], [0, 0, 255], [0, 0, 255]]


@pytest.mark.parametrize("kind", ["sparkle", "twinkle"])
def test_sparkle_density_and_determinism(kind, monkeypatch):
    t = np.arange(10.0, 20.0, 0.05)
    all_on = rgb(_show(fx(kind, color=(255, 255, 255), density=1.0, rate=2.0, seed=1)), t)
    none = rgb(_show(fx(kind, color=(255, 255, 255), density=0.0, rate=2.0, seed=1)), t)
    assert (none == BASE).all()
    if kind == "sparkle":
        assert (all_on == 255).all()
    else:  # a triangle within each 0.5 s slot: peak at mid-slot (t = 10.25)
        k = np.argmin(np.abs(t - 10.25))
        assert (all_on[k] == 255).all()
        quarter = rgb(_show(fx(kind, color=(255,) * 3, density=1.0, rate=2.0, seed=1)), [10.125])
        assert (quarter == mixed(BASE, (255,) * 3, 0.5)).all()
    e = fx(kind, color=(255, 255, 255), density=0.3, rate=2.0, seed=9)
    whole = rgb(_show(e), t)
    monkeypatch.setattr(core, "CHUNK", 7)  # one or two frames at a time
    assert np.array_equal(rgb(_show(e), t), whole)
    assert np.array_equal(rgb(_show(e), t[::-1])[::-1], whole)


def test_sparkle_density_is_what_was_asked():
    from showc.lights.sparkle import uniform

    u = uniform(5, np.arange(20_000), np.arange(50))
    assert abs((u < 0.1).mean() - 0.1) < 0.002
    assert not np.array_equal(
        uniform(5, np.arange(10), np.arange(3)), uniform(6, np.arange(10), np.arange(3))
    )


def test_pulse_in_hz_scales_brightness():
    e = fx("pulse", hz=1.0, duty=0.5, low=0.2)
    c = rgb(_show(e), [10.0, 10.25, 10.5, 10.75, 11.0])
    assert (c[0] == BASE).all() and (c[4] == BASE).all()
    assert (c[1] == enc(dec(BASE) * (0.2 + 0.8 * 0.5))).all()
    assert (c[2] == enc(dec(BASE) * 0.2)).all() and (c[3] == c[2]).all()


def test_pulse_and_strobe_on_the_beat():
    beats = np.arange(0.0, 40.0, 0.5)
    strobe = fx("strobe", beats=1, duty=0.25, color=(255, 255, 255))
    c = rgb(_show(strobe, beats=beats), [12.0, 12.1, 12.2, 12.5])
    assert (c[0] == 255).all() and (c[1] == 255).all()
    assert (c[2] == 0).all() and (c[3] == 255).all()
    pulse = fx("pulse", beats=2, duty=1.0, color=(0, 255, 0), low=0.2)
    c = rgb(_show(pulse, beats=beats), [12.0, 12.5])  # every 2nd beat: period 1 s
    assert (c[0] == (0, 255, 0)).all()
    assert (c[1] == mixed(BASE, (0, 255, 0), 0.5)).all()
    # before the first beat a rhythm on beats does nothing
    late = np.arange(15.0, 40.0, 0.5)
    assert (rgb(_show(strobe, beats=late), [12.0]) == BASE).all()


def test_layers_apply_in_order():
    solid = fx("solid", color=(0, 0, 255))
    dark = fx("fade", to=(0, 0, 0), duration=0.0, start=15.0, **{"from": None})
    c = rgb(_show(solid, dark), [12.0, 16.0])
    assert c[0, 0].tolist() == [0, 0, 255] and (c[1] == 0).all()
    c = rgb(_show(dark, solid), [16.0])
    assert c[0, 0].tolist() == [0, 0, 255]


def test_transition_modes():
    keep = rgb(_show(lights_in="keep"), [2.0, 9.9, 10.0])
    assert (keep[0] == STANDBY).all() and (keep[1] == STANDBY).all() and (keep[2] == BASE).all()
    dim = rgb(_show(lights_in="dim"), [2.5, 5.0, 7.5])
    assert (dim[0] == enc(dec(STANDBY) * 0.5)).all()
    assert (dim[1] == 0).all()
    assert (dim[2] == enc(dec(BASE) * 0.5)).all()


def test_flicker_effects_do_not_set_the_transition_colours():
    e = fx("strobe", hz=1.0, duty=0.5, color=(255, 255, 255))
    c = rgb(_show(e), [5.0, 25.0])
    assert c[0, 0].tolist() == np.rint(np.array(STANDBY) + 0.5 * (np.array(BASE) - 48)).tolist()
    assert (c[1] == c[0]).all()


def test_transition_lights_layer_over_the_transition_only():
    f = _show().formations[0]
    way = (fx("solid", start=0.0, end=10.0, color=(255, 0, 255)),)
    show = _show()
    show = type(show)("t", N, (type(f)(**{**f.__dict__, "transition_lights": way}),), 30.0)
    c = rgb(show, [0.0, 5.0, 9.9, 10.0, 15.0, 25.0])
    assert (c[:3] == (255, 0, 255)).all()
    assert (c[3:5] == BASE).all()
    assert (c[5] == rgb(_show(), [25.0])[0]).all()  # the landing is not the transition into 'a'


def test_srgb_encoding_by_table_is_exact():
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.random(1_000_000), np.linspace(0, 1, 1_000_001)]).astype(np.float32)
    assert np.array_equal(to_srgb(x), enc(x.astype(np.float64)).astype(np.uint8))


def test_gradient_stops_match_numpy_interp():
    from showc.lights.gradient import colors

    stops = ((0.0, (255, 0, 0)), (0.3, (0, 255, 0)), (0.3, (0, 0, 255)), (1.0, (9, 9, 9)))
    u = np.random.default_rng(1).random(1000)
    got = colors(u, stops).astype(np.float64)
    lin = dec(np.array([s[1] for s in stops]))
    at = [s[0] for s in stops]
    want = np.stack([np.interp(u, at, lin[:, c]) for c in range(3)], axis=-1)
    assert np.allclose(got, want, atol=1e-6)


def test_parked_drones_stay_dark_under_every_effect():
    """Drone 3 is left out of 'a' (parked, dark keyframes): no layered effect may light it,
    in the hold or in a transition to or from its parked keyframes; the others are lit."""
    import dataclasses

    plan = _plan()
    dark = np.zeros((4, N), dtype=bool)
    dark[[1, 2], 3] = True
    cols = plan.colors.copy()
    cols[[1, 2], 3, :3] = 0
    plan = dataclasses.replace(plan, colors=cols, dark=dark)
    show = _show(
        fx("solid", color=(0, 0, 255)),
        fx("sparkle", color=(255, 255, 255), density=1.0, rate=4.0, seed=1),
        fx("gradient", stops=((0.0, (255, 0, 0)), (1.0, (0, 255, 0))), axis="x"),
    )
    t = np.linspace(0.0, 30.0, 301)
    out = colors_at(plan, t, show=show)[..., :3].astype(int)
    hold = (t >= 10) & (t <= 20)
    assert (out[hold, 3] == 0).all()
    assert (out[hold, :3].sum(axis=-1) > 0).all()
    # on the way in and out it ramps from / to dark, never to an effect's colour
    way_in = (t > 0) & (t < 10)
    assert (np.diff(out[way_in, 3].sum(axis=-1)) <= 0).all()
