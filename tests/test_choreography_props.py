"""Property (issue 15): any generated show using the choreography keys either compiles and
passes ``showc check``, or fails with a positioned error (FILE:LINE:COL) or with a finding
made while planning, before anything is flown, that names where the plan goes wrong."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from showc.model import InputError
from showc.pipeline import compile_show

POSITIONED = re.compile(r"^.+:\d+:\d+: \S")

transition = st.one_of(
    st.none(),
    st.fixed_dictionaries(
        {
            "style": st.sampled_from(["synchronized", "staggered"]),
            "order": st.sampled_from(["distance", "height", "axis", "wave"]),
            "spread": st.sampled_from([0, 2, 5, 30]),  # 30 s is more than any window allows
            "profile": st.sampled_from(["smooth", "linear", "smooth-in", "smooth-out"]),
        }
    ),
)
motion = st.one_of(
    st.none(),
    st.fixed_dictionaries(
        {
            "rotate": st.fixed_dictionaries(
                {"axis": st.sampled_from(["x", "z"]), "degrees": st.sampled_from([30, 90, 720])}
            ),
            "scale": st.sampled_from([0.5, 1.0, 1.2]),
        }
    ),
)


def _flow(v) -> str:
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_flow(x)}" for k, x in v.items()) + "}"
    return str(v)


@st.composite
def shows(draw) -> str:
    n = draw(st.integers(12, 24))
    lines = [f"show: prop\ndrones: {n}", "formations:"]
    t = 30.0
    for i in range(draw(st.integers(1, 2))):
        k = draw(st.one_of(st.none(), st.integers(3, n)))
        size = k or n
        radius = round(size * 2.6 / (2 * np.pi) + 2.0, 1)
        hold = draw(st.sampled_from([0, 6]))
        lines.append(f"  - name: f{i}\n    at: {t:g}\n    hold: {hold}")
        lines.append(f"    shape: {{circle: {{radius: {radius}}}}}\n    center: [0, 0, 25]")
        if k is not None:
            lines.append(f"    drones: {k}")
        tr = draw(transition)
        if tr is not None:
            lines.append(f"    transition: {_flow(tr)}")
        mo = draw(motion) if hold else None
        if mo is not None:
            lines.append(f"    motion: {_flow(mo)}")
        t += hold + 30.0
    land = t + 15.0
    lines.append(f"land: {land:g}")
    if draw(st.booleans()):
        lines.append("parking: ground")
    lt = draw(transition)
    if lt is not None:
        lines.append(f"landing: {_flow(lt)}")
    return "\n".join(lines) + "\n"


@settings(
    max_examples=8,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(text=shows())
def test_generated_shows_pass_or_fail_with_a_positioned_reason(tmp_path: Path, text: str):
    path = tmp_path / "prop.yaml"
    path.write_text(text)
    try:
        compiled = compile_show(path)
    except InputError as e:
        assert POSITIONED.match(str(e)), f"{e}\n---\n{text}"
        assert str(e).startswith(str(path)), f"{e}\n---\n{text}"
        return
    report = compiled.report
    if report.ok:
        return
    planning = [f for f in compiled.findings if f.planning and f.severity == "error"]
    assert planning, f"failed with no planning finding:\n{report.summary()}\n---\n{text}"
    assert all(f.where and f.time is not None for f in planning), report.summary()
