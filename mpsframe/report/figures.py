"""PNG figures of a run (matplotlib ``Figure`` objects on the Agg canvas; no pyplot state).

Each function draws one figure and saves it; titles carry the partial-record tag, and
any measured data drawn is labelled with its experiment (citations in the footer).
"""
from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from mpsframe.report.metrics import GaugeMetrics

_TYPE_STYLE = {  # type code -> (label, colour)
    1: ("wall", "0.35"),
    2: ("dummy", "0.75"),
}


@dataclass
class GaugeSeries:
    """What one gauge panel shows: simulated h(t), and the measured one if referenced."""

    name: str
    t_sim: np.ndarray
    h_sim: np.ndarray
    metrics: GaugeMetrics
    t_meas: np.ndarray | None = None
    h_meas: np.ndarray | None = None
    meas_label: str | None = None
    meas_nature: str | None = None  # "digitized" -> markers, "measured" -> line
    where: str = ""  # e.g. "x = 19.5 m, bed 0 m"
    t_ref: np.ndarray | None = None  # a second model's h(t), e.g. the shallow-water reference
    h_ref: np.ndarray | None = None
    ref_label: str | None = None


def _new(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)
    return fig


def _footer(fig: Figure, citations: list[str], width_chars: int = 150) -> float:
    """Write the citations under the axes; return the bottom margin (figure fraction) used."""
    if not citations:
        return 0.0
    text = "Measured data:\n" + "\n".join(
        textwrap.fill(f"[{i + 1}] {c}", width_chars) for i, c in enumerate(citations))
    fig.text(0.01, 0.005, text, fontsize=6.5, va="bottom", ha="left")
    return min(0.5, (text.count("\n") + 1.5) * 0.12 / fig.get_figheight())


def plot_gauges(path: Path, series: list[GaugeSeries], title: str, citations: list[str],
                t_reached: float | None, end_time: float | None, partial: bool, dpi: int = 120) -> None:
    """h(t) per gauge (one panel each), simulation against the measured series, 0..end_time."""
    n = max(len(series), 1)
    fig = _new(9.0, 1.9 * n + 1.4)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    tmax = end_time or max([s.t_sim[-1] for s in series if len(s.t_sim)] +
                           [s.t_meas[-1] for s in series if s.t_meas is not None and len(s.t_meas)] + [1e-9])
    for ax, s in zip(axes, series):
        if s.t_meas is not None and len(s.t_meas):
            if s.meas_nature == "digitized":
                ax.plot(s.t_meas, s.h_meas, "o", ms=2.5, mfc="none", color="k", label=s.meas_label)
            else:
                ax.plot(s.t_meas, s.h_meas, "-", lw=0.9, color="k", label=s.meas_label)
        if s.t_ref is not None:
            ax.plot(s.t_ref, s.h_ref, "--", lw=0.9, color="tab:orange", label=s.ref_label)
        ax.plot(s.t_sim, s.h_sim, "-", lw=1.1, color="tab:blue", label="mpsframe (this run)")
        m = s.metrics
        if m.arrival_sim_s is not None:
            ax.axvline(m.arrival_sim_s, color="tab:blue", ls=":", lw=0.8)
        if m.arrival_meas_s is not None:
            ax.axvline(m.arrival_meas_s, color="k", ls=":", lw=0.8)
        if partial and t_reached is not None and t_reached < tmax:
            ax.axvspan(t_reached, tmax, color="0.9", zorder=0, label="not simulated (run stopped)")
        ax.set_ylabel("h (m)")
        head = f"{s.name}" + (f" ({s.where})" if s.where else "")
        if m.arrival_error_s is not None:
            head += f" — arrival error {m.arrival_error_s:+.2f} s"
        if m.nrms is not None:
            head += f", nRMS {m.nrms:.3f}"
        ax.set_title(head, fontsize=8.5, loc="left")
        ax.legend(fontsize=7, loc="best", framealpha=0.8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    axes[-1].set_xlim(0.0, tmax)
    fig.suptitle(title + "\nwater depth above the local bed at the gauges (dotted: arrival)", fontsize=10)
    bottom = _footer(fig, citations)
    fig.tight_layout(rect=(0, bottom, 1, 1))
    fig.savefig(path, dpi=dpi)


def plot_free_surface_2d(path: Path, panels: list[tuple[str, dict]], title: str,
                         gauges: list[tuple[str, float]], dpi: int = 120) -> None:
    """2D particle snapshots along the channel (x along, z up), coloured by type."""
    n = max(len(panels), 1)
    fig = _new(12.0, 1.8 * n + 1.0)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    for ax, (label, snap) in zip(axes, panels):
        x, typ = snap["x"], snap["type"]
        surf = snap.get("surface", np.zeros(len(x), bool)).astype(bool)
        for code, (name, colour) in _TYPE_STYLE.items():
            sel = typ == code
            if np.any(sel):
                ax.scatter(x[sel, 0], x[sel, 1], s=0.5, c=colour, lw=0, label=name)
        fl = typ == 0
        ax.scatter(x[fl & ~surf, 0], x[fl & ~surf, 1], s=0.5, c="tab:blue", lw=0, label="fluid")
        ax.scatter(x[fl & surf, 0], x[fl & surf, 1], s=0.8, c="tab:red", lw=0, label="free surface")
        for g, gx in gauges:
            ax.axvline(gx, color="0.5", ls="--", lw=0.6)
            ax.text(gx, 0.97, f" {g}", transform=ax.get_xaxis_transform(), fontsize=6.5, ha="left", va="top")
        ax.set_title(label, fontsize=8.5, loc="left")
        ax.set_ylabel("z (m)")
    axes[0].legend(fontsize=6.5, markerscale=8, loc="upper right", ncol=4, framealpha=0.8)
    axes[-1].set_xlabel("x along the channel (m); vertical scale exaggerated")
    fig.suptitle(title + "\nparticles at the snapshot times", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)


def plot_column_curve(path: Path, T: np.ndarray, Z: np.ndarray, T_meas: np.ndarray, Z_meas: np.ndarray,
                      meas_label: str, head: str, title: str, citations: list[str], xlabel: str, ylabel: str,
                      subtitle: str, dpi: int = 120) -> None:
    """A dimensionless curve of a collapsing column (the surge front Z(T), the back-wall
    height H(tau)): the measured one and this run's."""
    fig = _new(7.0, 4.8)
    ax = fig.subplots()
    dense = len(T_meas) > 30
    ax.plot(T_meas, Z_meas, "k-" if dense else "ko", lw=2.0, ms=4, mfc="none", label=meas_label)
    ax.plot(T, Z, "-", lw=1.2, color="tab:blue", label="mpsframe (this run, one point per snapshot)")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_xlim(0, max(T[-1] if len(T) else 0.0, T_meas[-1] if len(T_meas) else 0.0, 1e-9))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="best", framealpha=0.8)
    ax.set_title(head, fontsize=8.5, loc="left")
    bottom = _footer(fig, citations)
    fig.suptitle(f"{title}\n{subtitle}", fontsize=10)
    fig.tight_layout(rect=(0, bottom, 1, 1))
    fig.savefig(path, dpi=dpi)


def plot_centreline(path: Path, profiles: list[tuple[str, dict]], title: str, estimator: str,
                    dpi: int = 120) -> None:
    """3D centre-line water level (and bed) against arclength, one line per time."""
    fig = _new(10.0, 4.2)
    ax = fig.subplots()
    for i, (label, prof) in enumerate(profiles):
        ax.plot(prof["s"], prof["level"], lw=1.2, label=label)
        if i == 0:
            ax.plot(prof["s"], prof["bed"], color="k", lw=1.0, label="bed (from wall particles)")
    ax.set_xlabel("arclength along the centre line (m)")
    ax.set_ylabel("water level z (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="best", framealpha=0.8)
    fig.suptitle(f"{title}\ncentre-line water level ({estimator} estimator)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)


def plot_speed_map(path: Path, xe: np.ndarray, ye: np.ndarray, speed: np.ndarray, label: str,
                   title: str, centreline=None, gauges: list[tuple[str, float, float]] = (),
                   dpi: int = 120) -> None:
    """Plan view of the surface speed (m/s) on the plan grid, with centre line and gauges."""
    w = xe[-1] - xe[0]
    h = ye[-1] - ye[0]
    fig = _new(9.0, max(3.0, min(9.0, 9.0 * h / max(w, 1e-9) + 1.2)))
    ax = fig.subplots()
    mesh = ax.pcolormesh(xe, ye, np.ma.masked_invalid(speed), cmap="viridis", shading="flat")
    fig.colorbar(mesh, ax=ax, label="surface speed |v| (m/s)", shrink=0.8)
    if centreline is not None:
        c = np.asarray(centreline)
        ax.plot(c[:, 0], c[:, 1], "w--", lw=0.8)
    for g, gx, gy in gauges:
        if xe[0] <= gx <= xe[-1] and ye[0] <= gy <= ye[-1]:
            ax.plot(gx, gy, "r+", ms=6)
            ax.annotate(g, (gx, gy), fontsize=7, color="r", xytext=(3, 3), textcoords="offset points")
    ax.set_aspect("equal")
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.suptitle(f"{title}\nsurface speed of the topmost fluid particles, {label}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)


@dataclass
class VelocityPanel:
    """One gauge's row of the velocity figure: measured samples and simulated series."""

    name: str
    t_meas: np.ndarray | None
    uv_meas: np.ndarray | None  # (n, 2) m/s
    simulated: list[tuple[str, np.ndarray, np.ndarray]]  # (label, t, (n, k) m/s)
    head: str = ""  # e.g. the metrics


def plot_gauge_velocities(path: Path, panels: list[VelocityPanel], k: int, title: str, meas_label: str | None,
                          citations: list[str], t_end: float | None, dpi: int = 120) -> None:
    """u(t) (and v(t) in 3D) per gauge, each simulated estimator against the measured samples."""
    n = max(len(panels), 1)
    fig = _new(5.0 * k + 1.5, 1.8 * n + 1.4)
    axes = fig.subplots(n, k, sharex=True, squeeze=False)
    colours = ("tab:blue", "tab:orange", "tab:green")
    for row, p in zip(axes, panels):
        for c, ax in enumerate(row):
            if p.t_meas is not None and len(p.t_meas):
                ax.plot(p.t_meas, p.uv_meas[:, c], ".", ms=2.0, color="k", label=meas_label)
            for j, (label, t, uv) in enumerate(p.simulated):
                ax.plot(t, uv[:, c], "-", lw=1.0, color=colours[j % len(colours)], label=label)
            ax.set_ylabel(f"{'uv'[c]} (m/s)")
            ax.set_title(f"{p.name}: {'uv'[c]} along {'xy'[c]}" + (f" — {p.head}" if p.head and c == 0 else ""),
                         fontsize=8, loc="left")
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="best", framealpha=0.8)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
        if t_end:
            ax.set_xlim(0.0, t_end)
    fig.suptitle(title + "\nplan velocity at the gauges (empty where the simulated gauge is dry)", fontsize=10)
    bottom = _footer(fig, citations, width_chars=110)
    fig.tight_layout(rect=(0, bottom, 1, 1))
    fig.savefig(path, dpi=dpi)


def plot_discharges(path: Path, series: list[tuple[str, str, np.ndarray, np.ndarray]], unit: str,
                    volume_unit: str, title: str, end_time: float | None, dpi: int = 120) -> None:
    """Hydrographs Q(t) of every section (top) and the volume each has passed (bottom);
    ``series`` holds (section, label, t, Q), and a section's second series is dashed in
    the colour of its first."""
    fig = _new(10, 6.5)
    ax_q, ax_v = fig.subplots(2, 1, sharex=True)
    colours = {}
    for section, label, t, q in series:
        ok = np.isfinite(q)
        style = {"lw": 1.1, "label": label}
        if section in colours:
            style.update(color=colours[section], ls="--")
        line, = ax_q.plot(t[ok], q[ok], **style)
        colours.setdefault(section, line.get_color())
        ax_v.plot(t[ok], cumulative_volume(t[ok], q[ok]), **{**style, "color": line.get_color()})
    ax_q.axhline(0.0, color="0.6", lw=0.6)
    ax_q.set_ylabel(f"discharge Q ({unit})")
    ax_v.set_ylabel(f"volume passed ({volume_unit})")
    ax_v.set_xlabel("t (s)")
    if end_time:
        ax_v.set_xlim(0.0, end_time)
    for ax in (ax_q, ax_v):
        ax.grid(alpha=0.3)
    ax_q.legend(fontsize=7 if len(series) > 4 else 8, loc="upper right", ncol=2 if len(series) > 4 else 1)
    ax_q.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)


def plot_pressures(path: Path, panels: list, title: str, citations: list[str], end_time: float | None,
                   dpi: int = 120) -> None:
    """One panel per probe: the simulated pressure p(t) (Pa), and the measured one where
    given; ``panels`` holds (label, t, p, measured (t, p) or None, measured label or None,
    running mean or None, its window in s or None)."""
    n = len(panels)
    fig = _new(10, 2.4 * n + 1.0)
    axes = np.atleast_1d(fig.subplots(n, 1, sharex=True))
    for ax, (label, t, p, measured, measured_label, mean, window) in zip(axes, panels):
        ok = np.isfinite(p)
        ax.plot(t[ok], p[ok], lw=0.9, label=f"{label}, simulated", alpha=0.45 if mean is not None else 1.0)
        if mean is not None:
            good = np.isfinite(mean)
            ax.plot(t[good], mean[good], lw=1.4, color="C3", label=f"{label}, simulated, {window:g} s mean")
        if measured is not None:
            ax.plot(measured[0], measured[1], "k.", ms=3, label=measured_label or "measured")
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_ylabel("p (Pa)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    axes[-1].set_xlabel("t (s)")
    if end_time:
        axes[-1].set_xlim(0.0, end_time)
    axes[0].set_title(title, fontsize=10)
    bottom = _footer(fig, citations) if citations else 0.0
    fig.tight_layout(rect=(0, bottom, 1, 1))
    fig.savefig(path, dpi=dpi)


def cumulative_volume(t: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The running trapezoid integral of q over t (the volume passed since the first sample)."""
    if len(t) < 2:
        return np.zeros(len(t))
    return np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] + q[:-1]) * np.diff(t))])
