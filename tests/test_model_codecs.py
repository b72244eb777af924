"""The one validator and the one codec of each shared record (showc.model), the frame
validator, and the MCAP metadata they write: byte for byte what the old export wrote."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from showc.io.metadata import to_json
from showc.model.errors import InputError
from showc.model.findings import Finding, finding_from_dict, finding_to_dict
from showc.model.frames import FrameError, check_frames, check_plan
from showc.model.limits import (
    LIMIT_NAMES,
    Geofence,
    Limits,
    limits_from_dict,
    limits_to_dict,
    validate_limits,
)
from showc.show import FlightPlan

FENCE = Geofence(floor=0.0, xmin=-50, xmax=50, polygon=((0, 0), (1, 0), (0, 1)))
LIMITS = Limits(min_separation=1.25, max_altitude=90.0, max_flight_time=600.0, geofence=FENCE)
FINDINGS = (
    Finding(
        "min_separation",
        "ring is crowded",
        time=1.5,
        drones=(2, 3),
        value=0.8,
        limit=1.25,
        end=2.5,
        where="ring",
        planning=True,
    ),
    Finding(
        "max_speed_xy", "fast", value=math.inf, limit=8, where="home -> ring", severity="warning"
    ),
)
# What export._metadata wrote for these before the split (showc d2436a7): the file's bytes.
OLD_METADATA = {
    "limits.geofence": '{"ceiling":"inf","floor":0.0,"polygon":[[0.0,0.0],[1.0,0.0],[0.0,1.0]],'
    '"xmax":50,"xmin":-50,"ymax":"inf","ymin":"-inf"}',
    "limits.min_separation": "1.25",
    "limits.max_flight_time": "600.0",
    "planning_findings": '[{"check":"min_separation","drones":[2,3],"end":2.5,"limit":1.25,'
    '"message":"ring is crowded","planning":true,"time":1.5,"value":0.8,"where":"ring"},'
    '{"check":"max_speed_xy","drones":[],"end":null,"limit":8.0,"message":"fast",'
    '"severity":"warning","time":null,"value":"inf","where":"home -> ring"}]',
}


def test_metadata_values_are_the_bytes_the_old_export_wrote(tmp_path):
    from showc.io import metadata
    from tests.test_export import make_compiled

    c = make_compiled(tmp_path / "show")
    c.findings = FINDINGS
    meta = metadata.encode(c, metadata.source_of(c), c.times, 6, None)
    assert {k: meta[k] for k in OLD_METADATA} == OLD_METADATA
    assert c.limits == LIMITS


# --------------------------------------------------------------------------- limits

finite = st.floats(-1e4, 1e4, allow_nan=False)
positive = st.floats(1e-3, 1e4)


@st.composite
def limits(draw) -> Limits:
    kw = {n: draw(positive) for n in LIMIT_NAMES if n not in ("geofence", "max_flight_time")}
    kw["max_flight_time"] = draw(st.none() | positive)
    if draw(st.booleans()):
        floor = draw(finite)
        lo_x, lo_y = draw(st.none() | finite), draw(st.none() | finite)
        poly = draw(st.none() | st.lists(st.tuples(finite, finite), min_size=3, max_size=6))
        kw["geofence"] = Geofence(
            floor=floor,
            ceiling=draw(st.just(math.inf) | st.floats(floor + 1, floor + 1e4)),
            xmin=-math.inf if lo_x is None else lo_x,
            xmax=math.inf if lo_x is None else lo_x + draw(positive),
            ymin=-math.inf if lo_y is None else lo_y,
            ymax=math.inf if lo_y is None else lo_y + draw(positive),
            polygon=None if poly is None else tuple(poly),
        )
    return Limits(**kw)


@settings(max_examples=200, deadline=None)
@given(limits())
def test_limits_round_trip_through_the_metadata_spelling(lim):
    """What the MCAP metadata stores (strict JSON, "inf" spelled out) reads back equal."""
    stored = {k: to_json(v) for k, v in limits_to_dict(lim, nonfinite="string").items()}
    back = limits_from_dict({k: json.loads(v) for k, v in stored.items()})
    assert back == lim
    assert validate_limits(lim) is lim


@settings(max_examples=50, deadline=None)
@given(limits())
def test_the_json_report_writes_the_same_codec_with_null_for_non_finite(lim):
    """The report's ``limits`` object is ``limits_to_dict`` (inf and NaN as null)."""
    from showc.verify import verify

    t = np.arange(3) * 0.1
    pos = np.zeros((3, 2, 3))
    pos[:, 1, 0] = 10.0
    doc = verify(t, pos, limits=lim, plan=None).to_dict()["limits"]
    expected = limits_to_dict(lim)
    assert doc == expected
    json.dumps(expected, allow_nan=False)  # strict JSON: raises if an inf / NaN is left


BAD_LIMITS = [
    ({"min_separation": math.nan}, "limits.min_separation should be a finite number"),
    ({"max_speed_xy": math.inf}, "limits.max_speed_xy should be a finite number"),
    ({"max_speed_up": 0.0}, "limits.max_speed_up should be greater than 0"),
    ({"max_altitude": -1}, "limits.max_altitude should be greater than 0"),
    ({"max_flight_time": math.nan}, "limits.max_flight_time should be a finite number"),
    ({"arrival_tolerance": True}, "limits.arrival_tolerance should be a number"),
    ({"max_acceleration": "4"}, "limits.max_acceleration should be a number"),
    ({"geofence": Geofence(floor=math.inf)}, "limits.geofence.floor should be a finite"),
    ({"geofence": Geofence(xmax=math.nan)}, "limits.geofence.xmax should be a finite"),
    ({"geofence": Geofence(floor=5.0, ceiling=5.0)}, "limits.geofence is empty"),
    ({"geofence": Geofence(xmin=1.0, xmax=0.0)}, "limits.geofence is empty"),
    ({"geofence": Geofence(polygon=((0, 0), (1, 1)))}, "at least 3"),
    ({"geofence": Geofence(polygon=((0, 0), (1, 0), (0, math.nan)))}, "polygon should be"),
    ({"geofence": Geofence(polygon=((0, 0), (1, 0), (0,)))}, "vertices should be [x, y]"),
]


@pytest.mark.parametrize(("change", "says"), BAD_LIMITS)
def test_one_validator_refuses_limits_that_would_switch_a_check_off(change, says):
    bad = dataclasses.replace(Limits(), **change)
    with pytest.raises(InputError) as err:
        validate_limits(bad, "show.mcap")
    assert str(err.value).startswith("show.mcap: ") and says in str(err.value)
    # ... and so does the codec, whatever a tampered file spells them as
    stored = {k: json.loads(to_json(v)) for k, v in limits_to_dict(bad, nonfinite="string").items()}
    with pytest.raises(InputError, match=r"limits\."):
        limits_from_dict(stored)


def test_whole_numbers_are_limits_too():
    assert validate_limits(Limits(max_speed_xy=100, min_separation=2)).max_speed_xy == 100


@pytest.mark.parametrize(
    ("d", "says"),
    [
        ({"geofence": [0, 1]}, "limits.geofence should be an object"),
        ({"geofence": {"polygon": [[0, 0], [1, 0]]}}, "at least 3"),
        ({"geofence": {"polygon": [[0, 0], [1, 0], [0, 1, 2]]}}, "vertices should be"),
        ({"min_separation": None}, "should be a number, got None"),
        ({"max_speed_xy": "nan"}, "finite"),
        ({"geofence": {"ceiling": "-inf"}}, "is empty"),
    ],
)
def test_the_decoder_names_what_a_tampered_dict_gets_wrong(d, says):
    with pytest.raises(InputError, match=None) as err:
        limits_from_dict(d, "x.mcap")
    assert says in str(err.value)


def test_missing_limits_take_their_defaults_and_unknown_keys_are_ignored():
    assert limits_from_dict({"min_separation": 2, "added_later": 1}) == Limits(min_separation=2.0)


# --------------------------------------------------------------------------- findings

findings = st.builds(
    Finding,
    check=st.text(min_size=1, max_size=20),
    message=st.text(max_size=40),
    time=st.none() | st.floats(0, 1e5),
    drones=st.lists(st.integers(0, 50_000), max_size=4).map(tuple),
    value=st.none() | st.floats(allow_nan=False),
    limit=st.none() | st.floats(allow_nan=False),
    end=st.none() | st.floats(0, 1e5),
    where=st.text(max_size=20),
    severity=st.sampled_from(["error", "warning"]),
    planning=st.booleans(),
)


@settings(max_examples=200, deadline=None)
@given(findings)
def test_findings_round_trip_through_the_metadata_spelling(f):
    assert finding_from_dict(json.loads(to_json(finding_to_dict(f)))) == f


def test_default_severity_and_planning_are_not_written():
    d = finding_to_dict(Finding("arrival", "late", time=3.0, drones=(1,)))
    assert set(d) == {"check", "message", "time", "drones", "value", "limit", "end", "where"}


@pytest.mark.parametrize(
    ("d", "says"),
    [
        ({"message": "no check"}, "bad finding"),
        ({"check": "x", "time": "soon"}, "could not convert"),
        ({"check": "x", "drones": 7}, "not iterable"),
        ({"check": "x", "severity": "fatal"}, "severity 'fatal'"),
        (["check", "x"], "bad finding"),
    ],
)
def test_a_bad_finding_is_an_input_error(d, says):
    with pytest.raises(InputError) as err:
        finding_from_dict(d, "x.mcap")
    assert str(err.value).startswith("x.mcap: ") and says in str(err.value)


# --------------------------------------------------------------------------- frames


def frames(t=4, n=3):
    times = np.arange(t) * 0.1
    return times, np.zeros((t, n, 3), np.float32), np.zeros((t, n, 4), np.uint8)


@pytest.mark.parametrize(
    ("edit", "says"),
    [
        (lambda t, p, c: (t[:0], p[:0], c[:0]), "T >= 1"),
        (lambda t, p, c: (t, p[:, :, :2], c), "positions must have shape (4, N, 3)"),
        (lambda t, p, c: (t, p[:3], c), "positions must have shape (4, N, 3)"),
        (lambda t, p, c: (t, p[:, :0], c[:, :0]), "no drones"),
        (lambda t, p, c: (t, p, c.astype(np.int32)), "colors must be uint8"),
        (lambda t, p, c: (t, p, c[..., :3]), "colors must be uint8 of shape (4, 3, 4)"),
        (lambda t, p, c: (t - 1.0, p, c), "start at or after 0"),
        (lambda t, p, c: (np.where(t > 0.15, np.nan, t), p, c), "finite"),
        (lambda t, p, c: (t[::-1].copy(), p, c), "start at or after 0|strictly increasing"),
        (lambda t, p, c: (np.array([0.0, 0.1, 0.1, 0.2]), p, c), "strictly increasing"),
    ],
)
def test_one_frame_validator_names_the_problem(edit, says):
    import re

    with pytest.raises(FrameError, match=re.escape(says) if "|" not in says else says) as err:
        check_frames(*edit(*frames()))
    assert isinstance(err.value, InputError) and isinstance(err.value, ValueError)


def test_valid_frames_keep_their_float_type():
    t, p, c = frames()
    _, p32, _ = check_frames(t, p, c)
    _, p64, none = check_frames(t.tolist(), p.astype(np.float64))
    _, pint, _ = check_frames(t, p.astype(np.int16), c)
    assert (p32.dtype, p64.dtype, pint.dtype, none) == (np.float32, np.float64, np.float64, None)


def test_a_plan_must_span_the_frames():
    t, p, c = frames(t=11)
    kp = np.zeros((2, 3, 3))
    kc = np.zeros((2, 3, 4), np.uint8)
    check_plan(FlightPlan(np.array([0.0, 1.0]), kp, kc, ("home", "land")), t)
    with pytest.raises(FrameError, match="must run from take-off to land"):
        check_plan(FlightPlan(np.array([0.0, 0.5]), kp, kc, ("home", "land")), t)
    with pytest.raises(FrameError, match="labels"):
        check_plan(FlightPlan(np.array([0.0, 1.0]), kp, kc, ("home",)), t)
    with pytest.raises(FrameError, match="finite"):
        check_plan(FlightPlan(np.array([0.0, 1.0]), kp * np.nan, kc, ("home", "land")), t)


def test_old_import_paths_still_work():
    import showc
    import showc.export
    import showc.show
    import showc.untrusted
    from showc.io import attachments, mcap_read, mcap_write, npz, recording

    assert showc.show.Limits is Limits and showc.show.Finding is Finding
    assert showc.Geofence is Geofence and showc.show.InputError is InputError
    assert showc.export.read_mcap is mcap_read.read_mcap
    assert showc.export.write_mcap is mcap_write.write_mcap
    assert showc.export.Recording is recording.Recording
    assert showc.untrusted.extract_files is attachments.extract_files
    assert showc.untrusted.read_npz is npz.read_npz
    assert Path(showc.export.__file__).read_text().count("\n") < 60
