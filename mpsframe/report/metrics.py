"""Gauge metrics: arrival time, peak depth and normalised RMS error against a measured record.

Definitions (times in s, depths in m):

- initial depth h(0): a record that starts within ``initial_window_s`` of t = 0 gives its own
  first sample; a record that starts later (the CADAM digitizations begin at the front, the
  building records after leading zeros are dropped) takes the simulated h(0) (0 if unknown).
- arrival: the first time ``|h - h(0)|`` exceeds ``threshold`` (by more than 1e-9 m, so a
  digitized 0.01 m step does not count as exceeding 0.01 m) and stays above it for at least
  ``persist_s``; ``None`` if that never happens in the record.  The absolute value makes a
  gauge that starts wet and drains (the building case's G6 in the reservoir, 0.40 m) report
  the arrival of the drawdown wave, and a wet gauge (CADAM G20 in the 0.15 m pool) the
  arrival of the surge above the pool.
- peak: the maximum depth over the overlap of the two records (whole record without a
  reference); error = simulated - measured, relative error = error / measured peak.
- nRMS: sqrt(mean((h_sim(t_k) - h_meas_k)^2)) / measured peak over the measured samples t_k
  inside the overlap, h_sim linearly interpolated onto t_k.  Every measured point counts,
  including repeated digitized times.
"""
from __future__ import annotations

import csv
import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

_EPS_M = 1e-9  # float slack on the threshold comparison, m
_EPS_S = 1e-9  # float slack on the arrival tolerance, s (see arrival_within)


def arrival_within(error_s: float, tolerance_s: float) -> bool:
    """|error| <= tolerance (s), with float slack: arrivals lie on sample grids (2.10 - 1.80
    is 0.30000000000000004), and an error printed as +0.30 meets a 0.3 s tolerance."""
    return abs(error_s) <= tolerance_s + _EPS_S


@dataclass
class GaugeMetrics:
    """One row of the metrics table (None = not defined for this gauge/record)."""

    gauge: str
    reference: str | None = None
    h0_sim_m: float | None = None
    h0_meas_m: float | None = None
    arrival_sim_s: float | None = None
    arrival_meas_s: float | None = None
    arrival_error_s: float | None = None
    arrival_ok: bool | None = None
    peak_sim_m: float | None = None
    peak_meas_m: float | None = None
    peak_error_m: float | None = None
    peak_error_rel: float | None = None
    t_peak_sim_s: float | None = None
    t_peak_meas_s: float | None = None
    nrms: float | None = None
    overlap_start_s: float | None = None
    overlap_end_s: float | None = None
    n_points: int = 0


def initial_depth(t: np.ndarray, h: np.ndarray, window_s: float = 0.5, fallback: float = 0.0) -> float:
    """h(0) of a record: its first sample if it starts by ``window_s``, else ``fallback`` (m)."""
    if len(t) and t[0] <= window_s:
        return float(h[0])
    return float(fallback)


def arrival_time(t: np.ndarray, h: np.ndarray, threshold: float = 0.01,
                 baseline: float | None = None, persist_s: float = 0.0, direction: int = 0) -> float | None:
    """First time h departs from ``baseline`` by more than ``threshold`` (m) for at least
    ``persist_s`` (s), or None: ``direction`` +1 counts a rise only (a wave arriving),
    -1 a fall only (a reservoir drawing down), 0 either.

    ``baseline`` defaults to the first sample.  ``t`` must be sorted (ties allowed).
    """
    t, h = np.asarray(t, float), np.asarray(h, float)
    if t.size == 0:
        return None
    b = float(h[0]) if baseline is None else float(baseline)
    change = h - b if direction > 0 else (b - h if direction < 0 else np.abs(h - b))
    above = change > threshold + _EPS_M
    cand = np.flatnonzero(above)
    if cand.size == 0:
        return None
    if persist_s <= 0.0:
        return float(t[cand[0]])
    below = np.flatnonzero(~above)
    nxt = np.searchsorted(below, cand, side="right")  # first sub-threshold sample after each
    for i, j in zip(cand, nxt):
        if j >= below.size or t[below[j]] - t[i] >= persist_s:
            return float(t[i])
    return None


def peak(t: np.ndarray, h: np.ndarray, t0: float = -math.inf, t1: float = math.inf) -> tuple[float | None, float | None]:
    """(time, value) of the maximum of h over t0 <= t <= t1, or (None, None) if empty."""
    sel = (t >= t0) & (t <= t1)
    if not np.any(sel):
        return None, None
    k = int(np.argmax(np.where(sel, h, -np.inf)))
    return float(t[k]), float(h[k])


def nrms_error(t_sim: np.ndarray, h_sim: np.ndarray, t_meas: np.ndarray, h_meas: np.ndarray) -> tuple[float | None, int]:
    """RMS of (sim - measured) at the measured times inside the overlap / measured peak there."""
    if len(t_sim) == 0 or len(t_meas) == 0:
        return None, 0
    sel = (t_meas >= t_sim[0]) & (t_meas <= t_sim[-1])
    if not np.any(sel):
        return None, 0
    hm = h_meas[sel]
    hs = np.interp(t_meas[sel], t_sim, h_sim)
    pk = float(np.max(hm))
    if pk <= 0.0:
        return None, int(sel.sum())
    return float(np.sqrt(np.mean((hs - hm) ** 2)) / pk), int(sel.sum())


def compare_gauge(name: str, t_sim: np.ndarray, h_sim: np.ndarray,
                  t_meas: np.ndarray | None = None, h_meas: np.ndarray | None = None,
                  reference: str | None = None, threshold: float = 0.01, persist_s: float = 0.0,
                  initial_window_s: float = 0.5, arrival_tolerance_s: float = 0.3) -> GaugeMetrics:
    """All metrics of one gauge; the measured part is left None without a reference record."""
    t_sim, h_sim = _clean(t_sim, h_sim)
    m = GaugeMetrics(gauge=name, reference=reference)
    m.h0_sim_m = initial_depth(t_sim, h_sim, initial_window_s, 0.0) if t_sim.size else None
    b_sim = 0.0 if m.h0_sim_m is None else m.h0_sim_m
    if t_meas is None or h_meas is None or len(t_meas) == 0:
        m.arrival_sim_s = arrival_time(t_sim, h_sim, threshold, b_sim, persist_s)
        m.t_peak_sim_s, m.peak_sim_m = peak(t_sim, h_sim)
        return m
    t_meas, h_meas = _clean(t_meas, h_meas)
    m.h0_meas_m = initial_depth(t_meas, h_meas, initial_window_s, b_sim)
    m.arrival_meas_s = arrival_time(t_meas, h_meas, threshold, m.h0_meas_m, persist_s)
    # the simulated arrival is the same kind of event as the measured one: a rise where
    # the measured depth first rises (so a settling pool does not count), a fall where
    # it first falls (a reservoir gauge)
    direction = 0
    if m.arrival_meas_s is not None:
        first = h_meas[np.searchsorted(t_meas, m.arrival_meas_s)]
        direction = 1 if first > m.h0_meas_m else -1
    m.arrival_sim_s = arrival_time(t_sim, h_sim, threshold, b_sim, persist_s, direction)
    if m.arrival_sim_s is not None and m.arrival_meas_s is not None:
        m.arrival_error_s = m.arrival_sim_s - m.arrival_meas_s
        m.arrival_ok = arrival_within(m.arrival_error_s, arrival_tolerance_s)
    if t_sim.size:
        t0, t1 = max(t_sim[0], t_meas[0]), min(t_sim[-1], t_meas[-1])
        if t0 <= t1:
            m.overlap_start_s, m.overlap_end_s = float(t0), float(t1)
            m.t_peak_sim_s, m.peak_sim_m = peak(t_sim, h_sim, t0, t1)
            m.t_peak_meas_s, m.peak_meas_m = peak(t_meas, h_meas, t0, t1)
            if m.peak_sim_m is not None and m.peak_meas_m is not None:
                m.peak_error_m = m.peak_sim_m - m.peak_meas_m
                if m.peak_meas_m > 0:
                    m.peak_error_rel = m.peak_error_m / m.peak_meas_m
        m.nrms, m.n_points = nrms_error(t_sim, h_sim, t_meas, h_meas)
    return m


def write_metrics_csv(rows: list[GaugeMetrics], path: Path) -> None:
    """One row per gauge; empty cell = not defined."""
    names = [f.name for f in fields(GaugeMetrics)]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=names)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else v) for k, v in asdict(r).items()})


_MD_COLUMNS = [  # (header, attribute, format)
    ("gauge", "gauge", "{}"), ("reference", "reference", "`{}`"),
    ("arrival sim (s)", "arrival_sim_s", "{:.2f}"), ("arrival meas. (s)", "arrival_meas_s", "{:.2f}"),
    ("arrival err. (s)", "arrival_error_s", "{:+.2f}"), ("arrival ok", "arrival_ok", "{}"),
    ("peak sim (m)", "peak_sim_m", "{:.3f}"), ("peak meas. (m)", "peak_meas_m", "{:.3f}"),
    ("peak err. (m)", "peak_error_m", "{:+.3f}"), ("peak err. (%)", "peak_error_rel", "{:+.1%}"),
    ("nRMS", "nrms", "{:.3f}"), ("overlap (s)", None, None),
]


def metrics_markdown(rows: list[GaugeMetrics]) -> str:
    """The metrics as a GitHub-flavoured markdown table ('—' = not defined)."""
    head = "| " + " | ".join(h for h, _, _ in _MD_COLUMNS) + " |"
    sep = "|" + "|".join("---" for _ in _MD_COLUMNS) + "|"
    lines = [head, sep]
    for r in rows:
        cells = []
        for _, attr, fmt in _MD_COLUMNS:
            if attr is None:
                ok = r.overlap_start_s is not None
                cells.append(f"{r.overlap_start_s:.1f}–{r.overlap_end_s:.1f}" if ok else "—")
                continue
            v = getattr(r, attr)
            cells.append("—" if v is None else fmt.format(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _clean(t, h) -> tuple[np.ndarray, np.ndarray]:
    """Finite samples, stable-sorted by time."""
    t, h = np.asarray(t, float), np.asarray(h, float)
    keep = np.isfinite(t) & np.isfinite(h)
    order = np.argsort(t[keep], kind="stable")
    return t[keep][order], h[keep][order]


@dataclass
class ClockOffset:
    """Every shift tried of the simulated record against a measured one, and its misfit;
    the best shift and the misfits quoted follow from them."""

    shifts_s: np.ndarray  # every shift tried, s; s > 0: the simulated record reaches the measured values s later
    rms_by_shift_m: np.ndarray  # RMS of h_sim(t + s) - h_meas(t) over the window at each, m
    n_points: int  # measured samples in the window

    @property
    def shift_s(self) -> float:
        return float(self.shifts_s[int(np.argmin(self.rms_by_shift_m))])

    @property
    def rms_m(self) -> float:
        return float(self.rms_by_shift_m.min())

    @property
    def rms_unshifted_m(self) -> float:
        return float(self.rms_by_shift_m[int(np.argmin(np.abs(self.shifts_s)))])

    def rms_at(self, shift_s: float) -> float:
        """The misfit at one shift, m (interpolated between the shifts tried)."""
        return float(np.interp(shift_s, self.shifts_s, self.rms_by_shift_m))


def clock_offset(t_sim: np.ndarray, h_sim: np.ndarray, t_meas: np.ndarray, h_meas: np.ndarray,
                 t_from: float, t_to: float, max_shift_s: float = 0.5, step_s: float = 0.01) -> ClockOffset:
    """Scan shifts s in [-max_shift_s, max_shift_s] (step step_s) for the least RMS of
    h_sim(t_k + s) - h_meas(t_k) over the measured samples t_from <= t_k <= t_to whose
    shifted time lies inside the simulated record (depths in m, times in s).  A gauge
    that records the release itself (a reservoir's drawdown) tells by its offset whether
    the two clocks agree, independently of the fronts downstream."""
    t_sim, h_sim = np.asarray(t_sim, float), np.asarray(h_sim, float)
    t_meas, h_meas = np.asarray(t_meas, float), np.asarray(h_meas, float)
    win = (t_meas >= t_from) & (t_meas <= t_to)
    tk, hk = t_meas[win], h_meas[win]
    shifts = np.round(np.arange(-max_shift_s, max_shift_s + 0.5 * step_s, step_s) / step_s) * step_s
    # score every shift on the same samples: those that stay inside the record for all of them
    inside = (tk - max_shift_s >= t_sim[0]) & (tk + max_shift_s <= t_sim[-1]) if t_sim.size else tk < -np.inf
    tk, hk = tk[inside], hk[inside]
    if not tk.size:
        raise ValueError(f"no measured sample in {t_from:g}-{t_to:g} s lies inside the simulated record "
                         f"shifted by up to {max_shift_s:g} s")
    rms = np.array([math.sqrt(float(np.mean((np.interp(tk + s, t_sim, h_sim) - hk) ** 2))) for s in shifts])
    return ClockOffset(shifts, rms, int(tk.size))
