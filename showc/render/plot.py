"""The time-series plot of a verification ``Report`` (.png / .svg / .html).

The only module of showc that imports matplotlib (apart from the text shape's font
outlines).
"""

from __future__ import annotations

import io
from pathlib import Path

from showc.io.atomic import write_bytes
from showc.model import InputError
from showc.model.causes import printable
from showc.render.html import html
from showc.verify.records import Report


def plot(report: Report, path: str | Path) -> Path:
    """Write the time-series plot to ``path``: ``.png``, ``.svg`` or report-contained
    ``.html``.

    Three panels over show time: minimum separation, peak speeds, peak acceleration, with
    the limits drawn as dashed lines and formation windows shaded. Drawn on a
    ``matplotlib.figure.Figure`` of its own (no pyplot, no global backend switch), with
    every text taken literally (a name like ``$\\frac{1}$`` is not mathtext).
    """
    path = Path(path)
    ext = path.suffix.lower()
    if ext not in (".png", ".html", ".htm", ".svg"):
        raise InputError(str(path), "plot file must end in .png, .svg or .html")
    if path.exists() and not path.is_file():
        raise InputError(str(path), "cannot write here: not a regular file")
    import matplotlib

    with matplotlib.rc_context({"text.parse_math": False, "text.usetex": False}):
        fig = figure(report)
        if ext in (".png", ".svg"):
            out = io.BytesIO()
            fig.savefig(out, format=ext[1:], dpi=110)
            data = out.getvalue()
        else:
            buf = io.StringIO()
            fig.savefig(buf, format="svg")
            data = html(report, buf.getvalue()).encode("utf-8")
    # Atomic: an error, Ctrl-C or SIGTERM never leaves half a plot or clobbers the old one.
    return write_bytes(path, data)


def figure(report: Report):  # noqa: ANN202 - matplotlib figure
    """The plot as a stand-alone ``Figure`` on an Agg canvas (``savefig`` picks the
    SVG canvas itself). Texts are drawn with ``parse_math=False``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    s = report.series
    lim = report.limits
    fig = Figure(figsize=(11, 8))
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 1, sharex=True)
    lit = {"parse_math": False}
    t = s.times
    ax = axes[0]
    ax.plot(t, s.min_separation, color="tab:blue", lw=1, label="closest pair")
    ax.axhline(lim.min_separation, color="tab:red", ls="--", lw=1, label="min_separation")
    ax.set_ylabel("min separation (m)", **lit)
    ax.set_ylim(0, max(s.horizon * 1.05, lim.min_separation * 1.2))
    ax = axes[1]
    ax.plot(t, s.speed_xy, lw=1, color="tab:blue", label="horizontal")
    ax.plot(t, s.speed_up, lw=1, color="tab:green", label="climb")
    ax.plot(t, s.speed_down, lw=1, color="tab:orange", label="descent")
    ax.axhline(lim.max_speed_xy, color="tab:blue", ls="--", lw=0.8)
    ax.axhline(lim.max_speed_up, color="tab:green", ls="--", lw=0.8)
    ax.axhline(lim.max_speed_down, color="tab:orange", ls="--", lw=0.8)
    ax.set_ylabel("peak speed (m/s)", **lit)
    ax = axes[2]
    ax.plot(t, s.acceleration, lw=1, color="tab:purple", label="acceleration")
    ax.axhline(lim.max_acceleration, color="tab:purple", ls="--", lw=0.8, label="limit")
    ax.set_ylabel("peak accel (m/s²)", **lit)
    ax.set_xlabel("show time (s)", **lit)
    ax0 = axes[0]
    ax0.axhline(s.horizon, color="0.5", ls=":", lw=0.8, label="series clipped above")
    for w in report.windows:
        if w.kind != "formation":
            continue
        if w.end > w.start:
            for a in axes:
                a.axvspan(w.start, w.end, color="0.85", alpha=0.6, lw=0)
        else:
            for a in axes:
                a.axvline(w.start, color="0.6", lw=0.8)
        ax0.text(
            (w.start + w.end) / 2,
            0.02,
            printable(w.label),
            transform=ax0.get_xaxis_transform(),
            ha="center",
            va="bottom",
            fontsize=7,
            color="0.3",
            **lit,
        )
    for f in report.findings:
        if f.time is not None and f.check in ("min_separation",):
            axes[0].axvline(f.time, color="tab:red", lw=0.5, alpha=0.5)
    for a in axes:
        a.legend(loc="best", fontsize=7)
        a.grid(alpha=0.3)
    title = printable(f"showc check {report.name}".rstrip())
    fig.suptitle(f"{title}: {'PASS' if report.ok else 'FAIL'}", **lit)
    fig.tight_layout()
    return fig
