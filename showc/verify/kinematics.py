"""The per-drone kinematic checks: ``max_speed_xy`` / ``max_speed_up`` /
``max_speed_down``, ``max_acceleration``, ``max_altitude`` and ``ground``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from showc.model import Finding, Limits
from showc.verify.records import GROUND_TOLERANCE, Check, VerifyOptions
from showc.verify.runs import _Tracker


@dataclass(frozen=True)
class _Kin:
    checks: list[Check]
    findings: list[Finding]
    series: dict[str, np.ndarray]


def _kinematics(
    times: np.ndarray,
    P: np.ndarray,
    limits: Limits,
    home_z: float,
    opt: VerifyOptions,
) -> _Kin:
    """Segment speeds, frame accelerations, altitudes and depths, block by block over frames.

    Every quantity goes to its ``_Tracker`` oriented so that larger is worse: altitude is
    ``z - home_z``, the ground check's depth is ``home_z - z`` fed as ``-z`` (the lowest
    drone is the row maximum). Float32 input is screened in float32; every frame whose
    worst value is within a small margin of a limit is recomputed in float64 before
    anything is decided.
    """
    T, N = P.shape[:2]
    nseg = max(T - 1, 0)
    inv_dt = 1.0 / np.diff(times)
    # accelerations at frames 1..T-2: (v_k - v_{k-1}) / h_k
    inv_h = np.zeros(T)
    if T >= 3:
        inv_h[1:-1] = 2.0 / (times[2:] - times[:-2])
    work = np.float32 if P.dtype == np.float32 else np.float64
    f32 = work == np.float32
    rel = 1e-4 if f32 else 0.0
    cap = opt.max_findings
    sxy = _Tracker("max_speed_xy", limits.max_speed_xy, "m/s", nseg, cap)
    sup = _Tracker("max_speed_up", limits.max_speed_up, "m/s", nseg, cap)
    sdn = _Tracker("max_speed_down", limits.max_speed_down, "m/s", nseg, cap)
    acc = _Tracker("max_acceleration", limits.max_acceleration, "m/s^2", T, cap)
    alt = _Tracker("max_altitude", limits.max_altitude, "m", T, cap)
    # Below the home plane is underground: checked at the frames, which is exact for the
    # straight segments between them (z is linear, so its minimum is at an end).
    gnd = _Tracker("ground", GROUND_TOLERANCE, "m", T, cap)

    def vel64(k: np.ndarray) -> np.ndarray:  # segments k -> (len, N, 3) float64
        return (P[k + 1].astype(np.float64) - P[k].astype(np.float64)) * inv_dt[k, None, None]

    def acc64(k: np.ndarray) -> np.ndarray:  # frames k (1..T-2) -> (len, N)
        A = (vel64(k) - vel64(k - 1)) * inv_h[k, None, None]
        return np.sqrt(np.einsum("fni,fni->fn", A, A))

    def heights(Z: np.ndarray, k0: int) -> None:  # frames k0.. : altitude and depth
        alt.feed(
            Z, k0, times, 0, offset=-home_z, exact=lambda k: P[k, :, 2].astype(np.float64) - home_z
        )
        gnd.feed(
            np.negative(Z),
            k0,
            times,
            0,
            offset=home_z,
            exact=lambda k: home_z - P[k, :, 2].astype(np.float64),
        )

    ex = (lambda f: None) if not f32 else (lambda f: f)  # noqa: E731 - exact only for float32
    prev_v = None
    for f0 in range(0, max(nseg, 1), opt.chunk):
        f1 = min(nseg, f0 + opt.chunk)
        X = P[f0 : f1 + 1]  # frames f0..f1
        heights(X[: max(f1 - f0, 1), :, 2], f0)
        if nseg == 0:
            break
        V = np.diff(X, axis=0)
        V *= inv_dt[f0:f1, None, None].astype(work)  # segments f0..f1-1
        vmax = float(np.abs(V).max(initial=0.0))
        h2 = V[..., 0] * V[..., 0]
        h2 += V[..., 1] * V[..., 1]
        m_v = rel * limits.max_speed_xy + 1e-6 * f32
        sxy.feed(
            h2,
            f0,
            times,
            1,
            sqrt=True,
            margin=m_v,
            exact=ex(lambda k: np.hypot(*np.moveaxis(vel64(k)[..., :2], -1, 0))),
        )
        vz = np.ascontiguousarray(V[..., 2])
        sup.feed(
            vz,
            f0,
            times,
            1,
            margin=rel * limits.max_speed_up + 1e-6 * f32,
            exact=ex(lambda k: vel64(k)[..., 2]),
        )
        np.negative(vz, out=vz)
        sdn.feed(
            vz,
            f0,
            times,
            1,
            margin=rel * limits.max_speed_down + 1e-6 * f32,
            exact=ex(lambda k: -vel64(k)[..., 2]),
        )
        # accelerations at frames max(f0, 1)..f1-1
        Vx = V if prev_v is None else np.concatenate([prev_v[None], V])
        k0 = f0 if prev_v is None else f0 - 1  # segment index of Vx[0]
        if len(Vx) >= 2:
            kf = np.arange(k0 + 1, k0 + len(Vx))  # frames between consecutive segments
            A = np.diff(Vx, axis=0)
            A *= inv_h[kf, None, None].astype(work)
            a2 = np.einsum("fni,fni->fn", A, A)
            m_a = rel * limits.max_acceleration + 16 * 1.2e-7 * vmax * float(inv_h[kf].max()) * f32
            acc.feed(a2, int(kf[0]), times, 0, sqrt=True, margin=m_a, exact=ex(acc64))
        prev_v = V[-1]
    if nseg:
        heights(P[T - 1 : T, :, 2], T - 1)
    checks, findings = [], []
    for tr, what in (
        (sxy, "horizontal speed"),
        (sup, "climb speed"),
        (sdn, "descent speed"),
        (acc, "acceleration"),
        (alt, "altitude"),
        (gnd, "depth below the home plane"),
    ):
        c, fs = tr.result(times, what)
        if tr is acc and T < 3:
            c = Check(c.name, True, None, c.limit, c.unit, skipped=True)
        checks.append(c)
        findings += fs

    def frame_series(seg: np.ndarray) -> np.ndarray:
        out = np.zeros(T)
        if len(seg):
            s = np.where(np.isfinite(seg), seg, 0.0)
            out[:-1] = s
            out[1:] = np.maximum(out[1:], s)
        return out

    acc_s = np.where(np.isfinite(acc.peak), acc.peak, 0.0)
    series = {
        "speed_xy": frame_series(sxy.peak),
        "speed_up": np.maximum(frame_series(sup.peak), 0.0),
        "speed_down": np.maximum(frame_series(sdn.peak), 0.0),
        "acceleration": acc_s,
        "altitude": np.where(np.isfinite(alt.peak), alt.peak, 0.0),
    }
    return _Kin(checks, findings, series)
