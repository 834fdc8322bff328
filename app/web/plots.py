"""Every inline-SVG figure of the HTML pages, drawn with matplotlib's object API (no pyplot), one
figure at a time under one lock: the report's and studies' line plots (``panels_svg``,
``line_plot_svg``) and the 3D shoulder job report (``force_svg``, ``motions_svg``, ``bow_track_svg``).

``line_plot_svg`` and ``panels_svg`` return an ``<svg>`` element (no XML prolog) that the report
template inserts with ``|safe``. Everything that reaches the figure as text goes through
``safe_text`` first (markup characters and mathtext ``$`` removed), matplotlib escapes the rest,
and every ``id`` in the SVG gets a per-figure prefix so several figures can share one HTML page.
Text is kept as SVG ``<text>`` (``svg.fonttype = none``): small, selectable and printed as vectors.

Reusable for further report sections (numerical vs analytical, C2 study): pass more ``Series``.
"""

from __future__ import annotations

import io
import itertools
import math
import re
import threading
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import matplotlib
from matplotlib.figure import Figure

_LOCK = threading.Lock()  # rcParams are global and matplotlib is not thread-safe: one figure at a time
_COUNTER = itertools.count(1)
_RC = {  # the report's and the studies' line plots
    "svg.fonttype": "none", "svg.hashsalt": "fmax", "font.family": "sans-serif", "font.size": 9.0,
    "axes.titlesize": 10.0, "axes.labelsize": 9.0, "legend.fontsize": 8.0, "axes.grid": True,
    "grid.alpha": 0.35, "grid.linewidth": 0.5, "lines.linewidth": 1.4, "path.simplify": True,
}
_JOB_RC = {  # the 3D shoulder job report
    "svg.fonttype": "none", "svg.hashsalt": "fmax-jobs", "font.family": "sans-serif", "font.size": 9.0,
    "axes.grid": True, "grid.alpha": 0.35, "grid.linewidth": 0.5, "lines.linewidth": 1.3, "legend.fontsize": 8.0,
}
_UNSAFE = re.compile(r"[<>&\"`$\\{}]|--|[\x00-\x08\x0b\x0c\x0e-\x1f\x7f]")


def safe_text(text: object, max_len: int = 120) -> str:
    """Plain text safe for a figure: no markup characters, no mathtext, no XML comment breaks."""
    s = _UNSAFE.sub(" ", str(text))
    s = re.sub(r"\s+", " ", s).strip()
    return s[:max_len]


@dataclass(frozen=True)
class Series:
    x: Sequence[float]
    y: Sequence[float]
    label: str = ""
    style: str = "-"
    color: str | None = None


@dataclass(frozen=True)
class Panel:
    series: tuple[Series, ...]
    xlabel: str = ""
    ylabel: str = ""
    title: str = ""
    hlines: tuple[float, ...] = (0.0,)
    vlines: tuple[float, ...] = ()
    xscale: str = "linear"  # or "log"
    yscale: str = "linear"


def _prefix_ids(svg: str, prefix: str) -> str:
    ids = set(re.findall(r'\bid="([^"]+)"', svg))
    if not ids:
        return svg
    svg = re.sub(r'\bid="([^"]+)"', lambda m: f'id="{prefix}{m.group(1)}"', svg)

    def ref(m):
        name = m.group(2)
        return f"{m.group(1)}#{prefix}{name}" if name in ids else m.group(0)

    return re.sub(r'(xlink:href="|href="|url\()#([^")]+)', ref, svg)


def _to_svg(fig: Figure, description: str, id_prefix: str = "fig") -> str:
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None})
    svg = buf.getvalue()
    svg = svg[svg.index("<svg"):]  # drop the XML prolog and DOCTYPE: inline in HTML
    svg = re.sub(r"<metadata>.*?</metadata>", "", svg, flags=re.S)
    svg = _prefix_ids(svg, f"{id_prefix}{next(_COUNTER)}-")
    label = safe_text(description, 200)
    # responsive and accessible: drop the fixed width/height, keep the viewBox
    svg = re.sub(r'^<svg([^>]*?) width="[^"]*" height="[^"]*"', r"<svg\1", svg, count=1)
    return svg.replace("<svg", f'<svg role="img" aria-label="{label}" class="plot"', 1)


def panels_svg(panels: Iterable[Panel], *, title: str = "", width_in: float = 7.0, panel_height_in: float = 2.6,
               columns: int = 1) -> str:
    """Several stacked (or side-by-side) line-plot panels in one SVG figure."""
    panels = list(panels)
    rows = -(-len(panels) // columns)
    with _LOCK, matplotlib.rc_context(_RC):
        height_in = panel_height_in * rows + (0.3 if title else 0.0)
        fig = Figure(figsize=(width_in, height_in))
        # fixed margins in inches (constrained layout would double the rendering time)
        left, right, bottom, top, wgap, hgap = 0.7, 0.15, 0.48, 0.32 + (0.3 if title else 0.0), 0.75, 0.7
        fig.subplots_adjust(left=left / width_in, right=1 - right / width_in, bottom=bottom / height_in,
                            top=1 - top / height_in, wspace=wgap / ((width_in - left - right - wgap * (columns - 1)) / columns),
                            hspace=hgap / ((height_in - top - bottom - hgap * (rows - 1)) / rows))
        axes = fig.subplots(rows, columns, squeeze=False).ravel()
        for ax, p in zip(axes, panels):
            for h in p.hlines:
                ax.axhline(h, color="0.6", linewidth=0.6)
            for v in p.vlines:
                ax.axvline(v, color="0.6", linewidth=0.6, linestyle=":")
            labelled = False
            for s in p.series:
                lbl = safe_text(s.label)
                labelled |= bool(lbl)
                ax.plot(list(s.x), list(s.y), s.style, color=s.color, label=lbl or None)
            if p.xscale != "linear":
                ax.set_xscale(p.xscale)
            if p.yscale != "linear":
                ax.set_yscale(p.yscale)
            ax.set_xlabel(safe_text(p.xlabel))
            ax.set_ylabel(safe_text(p.ylabel))
            if p.title:
                ax.set_title(safe_text(p.title), loc="left")
            if labelled:
                ax.legend(loc="best", frameon=False)
            ax.margins(x=0)
        for ax in axes[len(panels):]:
            ax.set_visible(False)
        if title:
            fig.suptitle(safe_text(title), fontsize=10)
        return _to_svg(fig, title or " / ".join(p.title for p in panels))


def line_plot_svg(series: Sequence[Series], xlabel: str, ylabel: str, title: str = "", **kw) -> str:
    """One line plot as inline SVG: ``series`` of ``Series(x, y, label)``."""
    return panels_svg([Panel(tuple(series), xlabel, ylabel, title)], **kw)


# ---------------------------------------------------------------- the 3D shoulder job report

def _nan(v):
    return [math.nan if x is None else float(x) for x in v]


def local_peaks(t: list[float], f: list[float], floor: float) -> list[tuple[float, float]]:
    """Local maxima of a sampled history above ``floor``."""
    out = []
    for i in range(1, len(f) - 1):
        if f[i] > floor and f[i] >= f[i - 1] and f[i] > f[i + 1]:
            out.append((t[i], f[i]))
    return out


def force_svg(result: dict) -> str:
    th = result["time_history"]
    t, f = _nan(th["time_s"]), _nan(th["force_mn"])
    fmax, tmax = result["fmax_mn"], result["time_of_max_s"]
    est = (result.get("estimate") or {}).get("fmax_mn")
    with _LOCK, matplotlib.rc_context(_JOB_RC):
        fig = Figure(figsize=(7.0, 2.8), layout="constrained")
        ax = fig.subplots()
        ax.plot(t, f, color="#1f5f99", label="3D normal force")
        peaks = local_peaks(t, f, 0.05 * fmax) if fmax else []
        if peaks:
            ax.plot([p[0] for p in peaks], [p[1] for p in peaks], "v", color="#d9822b", ms=5, label="contact peaks")
        ax.plot([tmax], [fmax], "o", color="#b22222", ms=7, label=f"Fmax {fmax:.3g} MN at {tmax:.3g} s")
        if est is not None:
            ax.axhline(est, color="0.35", linestyle="--", linewidth=1.0, label=f"1D estimate {est:.3g} MN")
        ax.axhline(0.0, color="0.6", linewidth=0.6)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("force [MN]")
        ax.margins(x=0)
        ax.legend(loc="best", frameon=False)
        return _to_svg(fig, "force history with the peaks marked", "jfig")


MOTIONS = (("surge_m", "surge [m]"), ("sway_m", "sway [m]"), ("heave_m", "heave [m]"),
           ("roll_deg", "roll [deg]"), ("pitch_deg", "pitch [deg]"), ("yaw_deg", "yaw [deg]"))


def motions_svg(result: dict) -> str:
    t = _nan(result["time_history"]["time_s"])
    sm = result["ship_motion"]
    with _LOCK, matplotlib.rc_context(_JOB_RC):
        fig = Figure(figsize=(7.0, 5.2), layout="constrained")
        axes = fig.subplots(3, 2, sharex=True).ravel()
        for ax, (key, label) in zip(axes, MOTIONS):
            ax.plot(t, _nan(sm[key]), color="#2b7a3d")
            ax.axhline(0.0, color="0.6", linewidth=0.6)
            ax.set_ylabel(safe_text(label))
            ax.margins(x=0)
        for ax in axes[-2:]:
            ax.set_xlabel("time [s]")
        return _to_svg(fig, "ship motions: surge, sway, heave, roll, pitch, yaw", "jfig")


def bow_track_svg(result: dict, ship: dict) -> str:
    """Plan view of the wedge bow waterline (stem at x = L/2, body axes from the CG) and the
    contact point's track projected on it (the plate is flared: the track lies off the waterline)."""
    L, B = float(ship["length_m"]), float(ship["beam_m"])
    alpha = math.radians(float(ship["waterline_angle_deg"]))
    x_stem = L / 2
    x_sh = x_stem - (B / 2) / math.tan(alpha)
    tr = result["contact_track_hull_m"]
    x, y = _nan(tr["x"]), _nan(tr["y"])
    finite = [(a, b) for a, b in zip(x, y) if math.isfinite(a) and math.isfinite(b)]
    x_aft = min([x_sh - 0.25 * B] + [a - 0.1 * B for a, _ in finite])
    with _LOCK, matplotlib.rc_context(_JOB_RC):
        fig = Figure(figsize=(7.0, 3.4), layout="constrained")
        ax = fig.subplots()
        ax.plot([x_aft, x_sh, x_stem, x_sh, x_aft], [B / 2, B / 2, 0.0, -B / 2, -B / 2], color="0.2", label="waterline")
        ax.axhline(0.0, color="0.6", linewidth=0.6, linestyle=":")
        if finite:
            ax.plot(x, y, color="#b22222", label="contact point track")
            ax.plot([finite[0][0]], [finite[0][1]], "o", color="#1f5f99", ms=5, label="first contact")
            ax.plot([finite[-1][0]], [finite[-1][1]], "s", color="#d9822b", ms=5, label="last contact")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x forward of the CG [m]")
        ax.set_ylabel("y to port [m]")
        ax.legend(loc="lower left", frameon=False)
        return _to_svg(fig, "plan view of the bow with the track of the contact point", "jfig")


def motion_peak_svg(geom: dict) -> str:
    """Plan and profile (earth axes) at the time of peak force: the hull the model used (keel,
    waterline and deck outlines), the floe, the water line, the contact track and the force on the
    floe as an arrow; the 3D view's fallback without WebGL or JavaScript, and its printed form.
    ``geom`` is ``app.services.motion.peak_geometry``."""
    import numpy as np
    from scipy.spatial import ConvexHull

    rings, rims, track, c = geom["rings"], geom["floe_rims"], geom["track"], geom["contact"]
    allhull = np.vstack([rg["points"] for rg in rings])
    floe = np.vstack(rims)
    fmax = geom["fmax_mn"] or 0.0
    f = geom["force_mn"] or 0.0
    span = float(np.ptp(allhull[:, 0]))
    arrow = 0.25 * span * (f / fmax if fmax > 0 else 0.0)
    n = geom["normal"]
    styles = {"keel": dict(color="0.45", linestyle="--", linewidth=0.9), "waterline": dict(color="#1f3f66", linewidth=1.4),
              "deck": dict(color="0.2", linewidth=0.9)}
    with _LOCK, matplotlib.rc_context(_JOB_RC):
        fig = Figure(figsize=(7.0, 5.6), layout="constrained")
        ax_p, ax_s = fig.subplots(2, 1, height_ratios=[1.5, 1.0])
        for ax, (a, b), lab in ((ax_p, (0, 1), "y to port [m]"), (ax_s, (0, 2), "z up [m]")):
            for pts, col in ((allhull, "#c9d3de"), (floe, "#eef4fa")):
                hull2 = ConvexHull(pts[:, [a, b]])
                v = pts[hull2.vertices][:, [a, b]]
                ax.fill(v[:, 0], v[:, 1], color=col, zorder=1)
            for rg in rings:
                p = np.vstack([rg["points"], rg["points"][:1]])
                ax.plot(p[:, a], p[:, b], zorder=2, label=f"hull {rg['name']}" if ax is ax_p else None, **styles[rg["name"]])
            for k, rim in enumerate(rims):
                p = np.vstack([rim, rim[:1]])
                ax.plot(p[:, a], p[:, b], color="#5b8db8", linewidth=0.9 if k == 0 else 0.6,
                        linestyle="-" if k == 0 else ":", zorder=2, label=("floe top rim" if k == 0 else "floe bottom rim") if ax is ax_p else None)
            if ax is ax_s:
                lo, hi = min(allhull[:, 0].min(), floe[:, 0].min()), max(allhull[:, 0].max(), floe[:, 0].max())
                ax.plot([lo, hi], [geom["water_z_m"]] * 2, color="#3a7bd5", linewidth=0.8, label="water")
            ok = np.isfinite(track[:, 0])
            if ok.any():
                ax.plot(track[ok, a], track[ok, b], color="#b22222", linewidth=1.0, zorder=3,
                        label="contact track" if ax is ax_p else None)
            if np.isfinite(c[0]):
                ax.plot([c[a]], [c[b]], "o", color="#b22222", ms=5, zorder=4, label="contact at Fmax" if ax is ax_p else None)
                if arrow > 0:
                    ax.annotate("", xy=(c[a] + arrow * n[a], c[b] + arrow * n[b]), xytext=(c[a], c[b]), zorder=5,
                                arrowprops=dict(arrowstyle="-|>", color="#d9822b", linewidth=1.6))
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_ylabel(lab)
        ax_p.set_title(f"plan at t = {geom['time_s']:.3f} s, F = {f:.3g} MN (arrow: force on the floe)", fontsize=9)
        ax_s.set_title("profile (looking from port)", fontsize=9)
        ax_s.set_xlabel("x forward of the initial CG [m]")
        ax_p.legend(loc="upper left", frameon=False, fontsize=7, ncols=2)
        return _to_svg(fig, "plan and profile at the time of peak force with the contact track", "jfig")
