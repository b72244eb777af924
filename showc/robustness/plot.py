"""A campaign report as a figure: minimum separation and formation error per trial."""

from __future__ import annotations

from pathlib import Path

from showc.robustness.report import CampaignReport


def plot_report(report: CampaignReport, path: Path) -> None:
    """Write histograms of the trials' minimum separation and formation error to ``path``
    (any format matplotlib writes from its suffix, e.g. .png, .svg, .pdf), atomically."""
    import os
    import tempfile

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sep = [t["min_separation"] for t in report.trials]
    err = [t["max_formation_error"] for t in report.trials]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    a.hist(sep, bins=30, color="#2070c0")
    a.axvline(
        report.min_separation, color="red", label=f"min_separation {report.min_separation:g} m"
    )
    a.set_xlabel("minimum separation of the trial (m)")
    a.set_ylabel("trials")
    a.legend()
    b.hist(err, bins=30, color="#c07020")
    b.axvline(report.tolerance, color="red", label=f"tolerance {report.tolerance:g} m")
    b.set_xlabel("largest formation error of a healthy drone (m)")
    b.legend()
    fig.suptitle(
        f"{report.show}: {len(report.trials)} trials, collision-free {report.collision_free.text()}"
    )
    fig.tight_layout()
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent or ".", suffix=path.suffix)
    os.close(fd)
    try:
        fig.savefig(tmp)
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)
