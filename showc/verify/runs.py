"""Violations merged per drone (pair) into runs of consecutive frames, counted exactly and
listed up to a cap (``_Runs``), and the per-check worst-value ``_Tracker`` built on them.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from showc.model import Finding
from showc.verify.records import Check


def _fragments(
    key: np.ndarray,
    k: np.ndarray,
    v: np.ndarray,
    tv: np.ndarray,
    t0: np.ndarray,
    t1: np.ndarray,
    larger: bool,
) -> tuple[np.ndarray, ...]:
    """Hits (M,) -> fragments: maximal runs of consecutive indices ``k`` of one ``key``.

    Each hit has a value ``v`` at time ``tv`` and covers ``t0``..``t1`` s. Returns arrays
    (key, first k, last k, worst v, its time, start t, end t) sorted by (key, first k);
    the worst is the largest ``v`` when ``larger`` else the smallest (the earliest on ties).
    """
    if key.size == 0:
        z = np.zeros(0, dtype=np.int64)
        return z, z, z, np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0)
    order = np.lexsort((k, key))
    key, k, v, tv, t0, t1 = (x[order] for x in (key, k, v, tv, t0, t1))
    brk = np.flatnonzero((key[1:] != key[:-1]) | (k[1:] != k[:-1] + 1)) + 1
    st = np.concatenate([[0], brk])
    en = np.concatenate([brk, [key.size]]) - 1
    fid = np.repeat(np.arange(st.size), en - st + 1)
    best = np.lexsort((-v if larger else v, fid))[st]  # per fragment, worst first
    return key[st], k[st], k[en], v[best], tv[best], t0[st], t1[en]


class _Runs:
    """Violations of one check merged into runs (consecutive indices of one key), streamed.

    ``add`` takes the hits of one block of indices [k0, k1) as fragments (``_fragments``),
    blocks in increasing order. Every run is counted exactly (``count``); the details of at
    most ``max_listed`` runs (the first to start) are kept. Memory is bounded by the open
    runs (at most one per key, those reaching the end of the last block), whatever the
    number of violations.
    """

    _FIELDS = ("key", "last", "listed", "v", "tv", "t0", "t1")

    def __init__(self, larger: bool, max_listed: int) -> None:
        self.larger = larger
        self.max_listed = max(int(max_listed), 0)
        self.count = 0
        self.assigned = 0
        self.open = self._empty()
        self.done: list[dict[str, np.ndarray]] = []

    @staticmethod
    def _empty() -> dict[str, np.ndarray]:
        z, f = np.zeros(0, dtype=np.int64), np.zeros(0)
        return {"key": z, "last": z, "listed": np.zeros(0, dtype=bool), "v": f, "tv": f,
                "t0": f, "t1": f}  # fmt: skip

    def _close(self, runs: dict[str, np.ndarray]) -> None:
        keep = runs["listed"]
        if keep.any():
            self.done.append({f: a[keep] for f, a in runs.items()})

    def add(
        self,
        frag: tuple[np.ndarray, ...],
        k0: int,
        k1: int,
        exact: Callable[..., tuple[np.ndarray, ...]] | None = None,
    ) -> None:
        """Fragments of every hit with index in [k0, k1), grouped by key (``_fragments``).

        ``exact(key, first k, last k) -> (v, tv, t0, t1)`` when given computes the values
        of the fragments that are kept in detail (the listed runs); the others are only
        counted, so their values may be placeholders.
        """
        key, kf, kl, v, tv, t0, t1 = frag
        o = self.open
        used = np.zeros(key.size, dtype=bool)
        fi = oi = np.zeros(0, dtype=np.int64)
        if o["key"].size and key.size:
            first = np.concatenate([[True], key[1:] != key[:-1]]) & (kf == k0)
            cand = np.flatnonzero(first)
            pos = np.minimum(np.searchsorted(o["key"], key[cand]), o["key"].size - 1)
            hit = (o["key"][pos] == key[cand]) & (o["last"][pos] == k0 - 1)
            fi, oi = cand[hit], pos[hit]
            used[fi] = True
        new = np.flatnonzero(~used)
        new = new[np.lexsort((key[new], kf[new]))]  # listing goes by start
        room = max(self.max_listed - self.assigned, 0)
        listed = np.arange(new.size) < room
        if exact is not None:
            need = np.concatenate([fi[o["listed"][oi]], new[listed]])
            if need.size:
                v, tv, t0, t1 = (x.copy() for x in (v, tv, t0, t1))
                v[need], tv[need], t0[need], t1[need] = exact(key[need], kf[need], kl[need])
        if fi.size:
            better = v[fi] > o["v"][oi] if self.larger else v[fi] < o["v"][oi]
            o["v"][oi] = np.where(better, v[fi], o["v"][oi])
            o["tv"][oi] = np.where(better, tv[fi], o["tv"][oi])
            o["t1"][oi] = t1[fi]
            o["last"][oi] = kl[fi]
        still = o["last"] == k1 - 1
        self._close({f: a[~still] for f, a in o.items()})
        o = {f: a[still] for f, a in o.items()}
        if new.size:
            self.assigned += int(listed.sum())
            self.count += int(new.size)
            runs = {"key": key[new], "last": kl[new], "listed": listed, "v": v[new],
                    "tv": tv[new], "t0": t0[new], "t1": t1[new]}  # fmt: skip
            stays = runs["last"] == k1 - 1
            self._close({f: a[~stays] for f, a in runs.items()})
            if stays.any():
                o = {f: np.concatenate([o[f], runs[f][stays]]) for f in o}
                order = np.argsort(o["key"], kind="stable")
                o = {f: a[order] for f, a in o.items()}
        self.open = o

    def listed(self) -> dict[str, np.ndarray]:
        """Close every open run; the listed runs' fields, ordered by start time then key."""
        self._close(self.open)
        self.open = self._empty()
        if not self.done:
            return self._empty()
        out = {f: np.concatenate([d[f] for d in self.done]) for f in self._FIELDS}
        self.done = [out]
        order = np.lexsort((out["key"], out["t0"]))
        return {f: a[order] for f, a in out.items()}

    def more(self, name: str, limit: float | None) -> list[Finding]:
        """The one finding that stands for the runs that were counted but not listed."""
        n = self.count - self.assigned
        if n <= 0:
            return []
        return [
            Finding(
                name,
                f"... and {n} more {name} violation{'s' if n != 1 else ''} (not listed)",
                limit=limit,
            )
        ]


class _Tracker:
    """Worst value and violation runs of one check whose LARGER value is worse, fed block by
    block in increasing index order.

    Every quantity is fed oriented so that larger is worse (a bound from below, like the
    ground, is fed negated: depth = home_z - z = offset + (-z)), and the checked value is
    ``sqrt(vals)`` (when ``sqrt``) ``+ offset``: increasing by construction, so the row
    maximum of the screened values is always the row's worst drone and no check can be
    screened in the wrong direction.
    """

    def __init__(self, name: str, limit: float, unit: str, n_index: int, max_listed: int) -> None:
        self.name, self.limit, self.unit = name, float(limit), unit
        self.peak = np.full(n_index, -np.inf)
        self.arg = np.full(n_index, -1, dtype=np.int64)
        self.when = np.full(n_index, np.nan)  # time of the peak (nan: the index's own time)
        self.runs = _Runs(True, max_listed)
        self.screened = np.zeros(n_index, dtype=bool)  # peak only a float32 screen value
        self.exact: Callable[[np.ndarray], np.ndarray] | None = None
        self.margin = 0.0

    def feed(
        self,
        vals: np.ndarray,
        k0: int,
        times: np.ndarray,
        span: int,
        *,
        sqrt: bool = False,
        offset: float = 0.0,
        margin: float = 0.0,
        exact: Callable[[np.ndarray], np.ndarray] | None = None,
        cols: np.ndarray | None = None,
        when: np.ndarray | None = None,
    ) -> None:
        """Screen ``vals`` (F, N), larger is worse, for indices k0..k0+F-1.

        The checked quantity is ``sqrt(vals) + offset`` (``sqrt``) or ``vals + offset``.
        Rows whose worst is within ``margin`` of the limit are recomputed by
        ``exact(indices) -> (len, N) float64`` (the checked quantity itself) when given, so
        float32 screening never decides a pass or a fail; ``result`` recomputes the rows
        within ``margin`` of the overall worst, so the reported worst is exact too.
        ``margin`` must bound the screening's rounding error. ``cols`` (N,) maps columns to
        drone ids when ``vals`` holds only some drones; ``when`` (F, N) gives the time of
        each value (default: the index's time). Index k covers ``times[k]`` to
        ``times[k + span]``.
        """
        F = vals.shape[0]
        if F == 0:
            return

        def checked(x: np.ndarray) -> np.ndarray:
            x = x.astype(np.float64)
            return (np.sqrt(x) if sqrt else x) + offset

        rows = np.arange(F)
        if vals.shape[1] == 0:
            self.runs.add(_fragments(*(np.zeros(0),) * 6, True), k0, k0 + F)
            return
        arg = np.argmax(vals, axis=1)
        pk = checked(vals[rows, arg])
        sus = np.flatnonzero(pk > self.limit - margin)
        f = n = np.zeros(0, dtype=np.int64)
        hv = np.zeros(0)
        if sus.size:
            ev = exact(sus + k0) if exact is not None else checked(vals[sus])
            a2 = np.argmax(ev, axis=1)
            pk[sus] = ev[np.arange(len(sus)), a2]
            arg[sus] = a2
            fi, n = np.nonzero(ev > self.limit)
            f, hv = sus[fi], ev[fi, n]
        tk = times[k0 : k0 + F]
        tw = tk[rows] if when is None else when[rows, arg]
        ht = tk[f] if when is None else when[f, n]
        if cols is not None:
            arg, n = cols[arg], cols[n]
        sl = slice(k0, k0 + F)
        better = pk > self.peak[sl]
        self.peak[sl] = np.where(better, pk, self.peak[sl])
        self.arg[sl] = np.where(better, arg, self.arg[sl])
        self.when[sl] = np.where(better, tw, self.when[sl])
        if exact is not None:
            scr = np.ones(F, dtype=bool)
            scr[sus] = False
            self.screened[sl] |= scr & better
            self.exact, self.margin = exact, max(self.margin, margin)
        kk = f + k0
        frag = _fragments(n.astype(np.int64), kk, hv, ht, times[kk], times[kk + span], True)
        self.runs.add(frag, k0, k0 + F)

    def result(self, times: np.ndarray, what: str) -> tuple[Check, list[Finding]]:
        """The check (worst value, exact violation count) and at most ``max_listed`` findings."""
        findings: list[Finding] = []
        r = self.runs.listed()
        for n, v, tv, t0, t1 in zip(
            r["key"].tolist(), r["v"].tolist(), r["tv"].tolist(), r["t0"].tolist(),
            r["t1"].tolist(), strict=True,
        ):  # fmt: skip
            findings.append(
                Finding(
                    self.name,
                    f"drone {n} {what} {v:.3f} {self.unit} at t={tv:.2f} s "
                    f"(limit {self.limit:g} {self.unit}) during {t0:.2f}-{t1:.2f} s",
                    time=t0,
                    end=t1,
                    drones=(n,),
                    value=v,
                    limit=self.limit,
                )
            )
        findings += self.runs.more(self.name, self.limit)
        if self.exact is not None and len(self.peak) and np.isfinite(self.peak).any():
            # the rows that may hold the worst, if only screened: recomputed exactly
            top = np.flatnonzero(self.screened & (self.peak >= self.peak.max() - self.margin))
            for b0 in range(0, top.size, 128):
                k = top[b0 : b0 + 128]
                ev = self.exact(k)
                a = np.argmax(ev, axis=1)
                self.peak[k], self.arg[k] = ev[np.arange(k.size), a], a
            self.screened[top] = False
        if len(self.peak) and np.isfinite(self.peak).any():
            k = int(np.argmax(self.peak))
            t = float(self.when[k]) if np.isfinite(self.when[k]) else float(times[k])
            worst, drone = float(self.peak[k]), (int(self.arg[k]),)
        else:
            worst, drone, t = None, (), None
        n_viol = self.runs.count
        check = Check(self.name, n_viol == 0, worst, self.limit, self.unit, "max", drone, t, n_viol)
        return check, findings
