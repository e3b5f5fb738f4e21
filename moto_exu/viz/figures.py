"""matplotlib versions of the paper's Figs. 2 to 9 (Agg backend, PNG and SVG).

Every ``figN_*`` function returns a Figure whose first axes holds the plotted data as
``ax.lines`` (tests read them with ``get_xydata()``); ``plot_manoeuvre`` and ``plot_inplane``
save them and return the written paths as a :class:`SavedFigures` list that also carries the
figures. Figures 3 to 9 use the paper's x axis, curvilinear abscissa [m] 0 to 900, with the
points A, B, C, ... every 100 m on the top axis. Signs as the paper (SAE): roll > 0 leans
right, steering > 0 to the right, longitudinal force > 0 is thrust.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no screen: set before pyplot is imported anywhere
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from moto_exu.viz.gg import SPEEDS, envelopes, gross_from_meta  # noqa: E402
from moto_exu.viz.road import (  # noqa: E402
    POINT_SPACING,
    on_3d_road,
    point_label,
    road_of,
)

PAPER_XMAX = 900.0  # m, the paper's Figs. 3-9 span 0 to 900 m
FORMATS = ("png", "svg")
# line styles of the Fig. 9 variants as the paper: reference solid, anti-dive dotted,
# progressive rear spring dashed, pinion down dash-dot
VARIANT_STYLES = {"reference": "-", "anti-dive": ":", "progressive": "--", "pinion-down": "-."}
VARIANT_LABELS = {"reference": "reference case", "anti-dive": "anti-dive front suspension",
                  "progressive": "progressive rear spring",
                  "pinion-down": "pinion position 40 mm down"}


class SavedFigures(list):
    """Paths of the written files (a list of Path) plus ``figures``: name -> Figure."""

    def __init__(self, paths=(), figures=None):
        super().__init__(paths)
        self.figures: dict[str, plt.Figure] = dict(figures or {})


def _abscissa_axes(ax, s_max: float, ylabel: str, title: str) -> None:
    ax.set_xlabel("Curvilinear abscissa [m]")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    xmax = PAPER_XMAX if s_max >= PAPER_XMAX else float(s_max)
    ax.set_xlim(0.0, xmax)
    ax.set_xticks(np.arange(0.0, xmax + 1e-9, 100.0))
    ax.grid(True, alpha=0.3)
    top = ax.secondary_xaxis("top")
    ticks = np.arange(0.0, xmax + 1e-9, POINT_SPACING)
    top.set_xticks(ticks, [point_label(i) for i in range(ticks.size)])


def _new(figsize=(7.0, 3.6)):
    fig = plt.figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


# ---------------------------------------------------------------- manoeuvre (Figs. 2-6)

def centre_and_borders(result) -> dict[str, np.ndarray]:
    """Reference line and borders (ISO x, y, m) rebuilt from the result's own columns:
    heading of the reference line psi + alpha, offset n (SAE, > 0 right)."""
    a = result.arrays
    psi_c = a["psi"] + a["alpha"]
    nx, ny = -np.sin(psi_c), np.cos(psi_c)  # unit normal to the left
    xc, yc = a["x"] + a["n"] * nx, a["y"] + a["n"] * ny
    return {"centre": np.column_stack([xc, yc]),
            "left": np.column_stack([xc + a["w_left"] * nx, yc + a["w_left"] * ny]),
            "right": np.column_stack([xc - a["w_right"] * nx, yc - a["w_right"] * ny])}


def fig2_path(result, track=None):
    """Fig. 2: the optimal path (line 0) on the circuit (borders: lines 1, 2), points A, B, ...
    every 100 m on the reference line. Borders from ``track`` if given, else from the result."""
    fig, ax = _new((6.5, 5.5))
    a = result.arrays
    ax.plot(a["x"], a["y"], "r-", lw=1.2, label="optimal path")
    if track is not None:
        s = np.linspace(0.0, track.length, max(int(track.length / 2.0), 2) + 1)
        borders = [np.column_stack(track.border_points(side, s)) for side in ("left", "right")]
        sp = np.arange(0.0, track.length + 1e-6, POINT_SPACING)
        pts = np.column_stack(track.position(sp))
    else:
        cb = centre_and_borders(result)
        borders = [cb["left"], cb["right"]]
        sp = np.arange(0.0, a["s"][-1] + 1e-6, POINT_SPACING)
        pts = np.column_stack([np.interp(sp, a["s"], cb["centre"][:, i]) for i in (0, 1)])
    for b in borders:
        ax.plot(b[:, 0], b[:, 1], "k-", lw=0.8)
    ax.plot(pts[:, 0], pts[:, 1], "ko", ms=3, ls="none")
    for i, (px, py) in enumerate(pts):
        ax.annotate(point_label(i), (px, py), textcoords="offset points", xytext=(5, 5),
                    fontsize=9, fontweight="bold")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (east)")
    ax.set_ylabel("y [m] (north)")
    name = result.meta.get("track", {}).get("name", "")
    ax.set_title(f"Fig. 2 - path on the circuit {name} (points every 100 m)", fontsize=10)
    ax.grid(True, alpha=0.3)
    return fig


def fig3_speed(result):
    """Fig. 3: speed u [m/s] over arc length (axes 0, line 0); on a 3D road (any non-zero
    slope, bank or z) a second panel below (axes 1, line 0): the centre line's elevation
    z [m] over the same arc length. Flat results: the speed panel alone."""
    if not on_3d_road(result):
        fig, ax = _new()
    else:
        fig, (ax, low) = plt.subplots(2, 1, figsize=(7.0, 5.2), sharex=True,
                                      height_ratios=(3, 2), layout="constrained")
    ax.plot(result.s, result.u, "k-", label="simulation")
    _abscissa_axes(ax, result.s[-1], "Velocity [m/s]", "Fig. 3 - velocity")
    if on_3d_road(result):
        ax.set_xlabel("")
        _elevation_panel(low, result)
    return fig


def _elevation_panel(ax, result) -> None:
    """The road's centre-line elevation z [m] against arc length (line 0), shaded below,
    its y range fitted to the part shown (0 to 900 m); the title gives the whole range."""
    z = road_of(result)["z"]
    shown = z[result.s <= ax.get_xlim()[1]]
    lo, hi = float(shown.min()), float(shown.max())
    pad = 0.1 * max(hi - lo, 1.0)
    ax.plot(result.s, z, color="tab:brown", lw=1.2, label="elevation")
    ax.fill_between(result.s, z, lo - pad, color="tab:brown", alpha=0.15, lw=0)
    ax.set_ylim(lo - pad, hi + pad)
    ax.set_ylabel("Elevation z [m]")
    ax.set_xlabel("Curvilinear abscissa [m]")
    ax.set_title(f"road elevation of the centre line (whole result: {z.min():.1f} to "
                 f"{z.max():.1f} m)", fontsize=9)
    ax.grid(True, alpha=0.3)


def fig4_roll(result):
    """Fig. 4: roll angle phi [rad] (> 0 right) over arc length (line 0)."""
    fig, ax = _new()
    ax.plot(result.s, result.phi, "k-", label="simulation")
    _abscissa_axes(ax, result.s[-1], "Roll angle [rad]", "Fig. 4 - roll angle (> 0 right)")
    return fig


def fig5_longitudinal_forces(result):
    """Fig. 5: longitudinal forces [N], front dashed (line 0), rear solid (line 1);
    positive values mean thrust."""
    fig, ax = _new()
    ax.plot(result.s, result.Sf, "k--", label="front wheel")
    ax.plot(result.s, result.Sr, "k-", label="rear wheel")
    ax.legend(fontsize=8)
    _abscissa_axes(ax, result.s[-1], "Longitudinal force [N]",
                   "Fig. 5 - longitudinal forces (front dashed, rear solid; > 0 thrust)")
    return fig


def fig6_steering(result):
    """Fig. 6: handlebar angle ``steer`` [rad] about the steering axis (> 0 right) over arc
    length (line 0); the paper's Fig. 6 is this angle, not the road-plane ``delta``."""
    fig, ax = _new()
    ax.plot(result.s, result.steer, "k-", label="simulation")
    _abscissa_axes(ax, result.s[-1], "Steering angle [rad]",
                   "Fig. 6 - handlebar steering angle (> 0 right)")
    return fig


def gg_diagram(result, speeds=SPEEDS):
    """g-g-v diagram: the model's acceleration limits (``viz.gg``) at ``speeds`` (m/s, one
    closed line each, lines 0..k-1, ay [g] right, ax [g] forward up) and the manoeuvre's
    (ay, ax) as points (line k, also scattered coloured by speed)."""
    g = gross_from_meta(result.meta)
    fig, ax = _new((6.8, 6.6))
    a = result.arrays
    lo, hi = min(speeds[0], float(a["u"].min())), max(speeds[-1], float(a["u"].max()))
    cmap, norm = plt.get_cmap("viridis"), plt.Normalize(lo, hi)
    for u, e in envelopes(g, speeds).items():
        ax.plot(e[:, 0] / g.g, e[:, 1] / g.g, color=cmap(norm(u)), lw=1.4,
                label=f"limit at {u:.0f} m/s")
    ax.plot(a["ay"] / g.g, a["ax"] / g.g, ls="none", marker=".", ms=2.5, color="0.3",
            label="manoeuvre")
    sc = ax.scatter(a["ay"] / g.g, a["ax"] / g.g, c=a["u"], cmap=cmap, norm=norm, s=5, zorder=3)
    fig.colorbar(sc, ax=ax, label="speed [m/s]")
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.axvline(0.0, color="0.6", lw=0.6)
    ax.set_aspect("equal")
    ax.set_xlabel("lateral acceleration ay [g] (> 0 right)")
    ax.set_ylabel("longitudinal acceleration ax [g] (> 0 forward)")
    ax.set_title("g-g-v: the model's steady limits and the manoeuvre", fontsize=10)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=4)
    ax.grid(True, alpha=0.3)
    return fig


def manoeuvre_figures(result, track=None) -> dict[str, plt.Figure]:
    """Figs. 2 to 6 and the g-g diagram of a ManoeuvreResult, by file stem."""
    return {"fig2_path": fig2_path(result, track), "fig3_speed": fig3_speed(result),
            "fig4_roll": fig4_roll(result), "fig5_longitudinal_forces":
            fig5_longitudinal_forces(result), "fig6_steering": fig6_steering(result),
            "gg_diagram": gg_diagram(result)}


def telemetry_overlay(result, overlay):
    """Log against the optimum over arc length: speed (axes 0: optimum line 0, log line 1),
    roll (axes 1: same order) and the running time difference t_log - t_opt (axes 2,
    line 0; > 0: the log is behind)."""
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 7.5), sharex=True, layout="constrained")
    rows = ((result.u, overlay.u_log, "speed [m/s]"),
            (result.phi, overlay.phi_log, "roll [rad] (> 0 right)"))
    for ax, (opt, log, label) in zip(axes, rows, strict=False):
        ax.plot(result.s, opt, "k-", lw=1.2, label="optimum")
        ax.plot(overlay.s, log, color="tab:red", lw=1.0, label="log")
        ax.set_ylabel(label)
        ax.legend(fontsize=8, loc="upper right")
        ax.grid(True, alpha=0.3)
    axes[2].plot(overlay.s, overlay.dt, color="tab:blue", lw=1.2)
    axes[2].axhline(0.0, color="0.5", lw=0.6)
    axes[2].set_ylabel("time lost to the optimum [s]")
    axes[2].set_xlabel("Curvilinear abscissa [m]")
    axes[2].grid(True, alpha=0.3)
    dx, dy = overlay.gps_offset
    fig.suptitle(f"Telemetry overlay: GPS offset ({dx:.1f}, {dy:.1f}) m removed, time offset "
                 f"{overlay.time_offset:.3f} s", fontsize=10)
    return fig


def plot_telemetry(result, overlay, out_dir, close: bool = False) -> SavedFigures:
    """The :func:`telemetry_overlay` figure as telemetry_overlay.png/.svg in out_dir
    (``close``: the figure closed once written)."""
    return save_figures({"telemetry_overlay": telemetry_overlay(result, overlay)}, out_dir,
                        close=close)


# ---------------------------------------------------------------- in-plane (Figs. 7-9)

def _ordered(results: dict) -> list[tuple[str, object]]:
    """Reference first, then the others in the given order."""
    items = list(results.items())
    return sorted(items, key=lambda kv: kv[0] != "reference")


def _variant_lines(ax, results: dict, column: str) -> float:
    s_max = 0.0
    for i, (name, res) in enumerate(_ordered(results)):
        style = VARIANT_STYLES.get(name, ["-", "--", ":", "-."][i % 4])
        ax.plot(res.s, res.arrays[column], style, color="k" if name == "reference" else None,
                lw=1.0, label=VARIANT_LABELS.get(name, name))
        s_max = max(s_max, float(res.s[-1]))
    if len(results) > 1:
        ax.legend(fontsize=8)
    return s_max


def fig7_rear_stroke(results: dict):
    """Fig. 7: rear suspension stroke [m] (> 0 compression), one line per variant,
    reference first."""
    fig, ax = _new()
    s_max = _variant_lines(ax, results, "stroke_r")
    _abscissa_axes(ax, s_max, "Rear spring stroke [m]", "Fig. 7 - rear suspension stroke")
    return fig


def fig8_front_stroke(results: dict):
    """Fig. 8: front suspension stroke [m] (> 0 compression), one line per variant."""
    fig, ax = _new()
    s_max = _variant_lines(ax, results, "stroke_f")
    _abscissa_axes(ax, s_max, "Front spring stroke [m]", "Fig. 8 - front suspension stroke")
    return fig


def fig9_pitch(results: dict):
    """Fig. 9: pitch angle [rad] (nose up > 0) with the design variants overlaid."""
    fig, ax = _new()
    s_max = _variant_lines(ax, results, "pitch")
    _abscissa_axes(ax, s_max, "Pitch angle [rad]",
                   "Fig. 9 - pitch and the effect of design variations")
    return fig


def inplane_figures(results: dict) -> dict[str, plt.Figure]:
    """Figs. 7 to 9 of in-plane results (variant name -> InplaneResult), by file stem."""
    return {"fig7_rear_stroke": fig7_rear_stroke(results),
            "fig8_front_stroke": fig8_front_stroke(results), "fig9_pitch": fig9_pitch(results)}


# ---------------------------------------------------------------- engine validation

ENGINE_ROWS = (("stroke_f", 1e3, "front stroke [mm]"), ("stroke_r", 1e3, "rear stroke [mm]"),
               ("pitch", 1.0, "pitch [rad]"), ("Nf", 1.0, "front load [N]"),
               ("Nr", 1.0, "rear load [N]"))


def engine_comparison(exudyn, handwritten, tolerances: dict | None = None):
    """Validation figure against time: each quantity from both in-plane engines (left) and
    their difference (right) with the +-tolerance band (``tolerances`` by column, SI units,
    e.g. ``engines.validation_tolerances(bike)``) and the worst difference marked. The two
    results share their output grid."""
    n = min(len(exudyn.t), len(handwritten.t))
    t = exudyn.t[:n]
    fig, axes = plt.subplots(len(ENGINE_ROWS), 2, figsize=(11.0, 10.0), sharex=True,
                             layout="constrained")
    for (ax, dx), (col, scale, label) in zip(axes, ENGINE_ROWS, strict=True):
        a, b = scale * exudyn.arrays[col][:n], scale * handwritten.arrays[col][:n]
        ax.plot(t, b, color="0.65", lw=2.2, label="hand-written (reference)")
        ax.plot(t, a, "k", lw=0.6, label="Exudyn")
        ax.set_ylabel(label)
        d = a - b
        i = int(np.argmax(np.abs(d)))
        dx.plot(t, d, color="tab:blue", lw=0.6)
        dx.plot(t[i], d[i], "o", color="tab:blue", ms=4,
                label=f"worst {abs(d[i]):.3g} at {t[i]:.2f} s")
        if tolerances and col in tolerances:
            tol = scale * tolerances[col]
            dx.axhline(tol, color="tab:red", ls="--", lw=0.8, label=f"tolerance {tol:.3g}")
            dx.axhline(-tol, color="tab:red", ls="--", lw=0.8)
        dx.set_ylabel("Exudyn - hand-written")
        dx.legend(fontsize=7, loc="upper right")
        for x in (ax, dx):
            x.grid(True, lw=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    axes[-1, 1].set_xlabel("time [s]")
    fig.suptitle("In-plane engines: Exudyn multibody model against the hand-written "
                 "natural coordinates")
    return fig


# ---------------------------------------------------------------- 3D road

def road_comparison(road, level):
    """A lap on its 3D road against its level twin over arc length: speeds, the running time
    difference (3D minus level, > 0: the 3D road is behind) and the road's elevation."""
    fig, (a, b, c) = plt.subplots(3, 1, figsize=(11.0, 8.0), sharex=True, layout="constrained",
                                  height_ratios=(3, 2, 2))
    a.plot(level.s, level.u, color="0.6", lw=1.4, label=f"level twin, {level.lap_time:.3f} s")
    a.plot(road.s, road.u, "k", lw=0.8, label=f"3D road, {road.lap_time:.3f} s")
    a.set_ylabel("speed [m/s]")
    a.legend(fontsize=8, loc="lower right")
    s = road.s
    dt = road.t - np.interp(s, level.s, level.t)
    b.plot(s, 1e3 * dt, color="tab:blue", lw=0.9)
    b.axhline(0.0, color="0.5", lw=0.5)
    b.set_ylabel("time 3D - level [ms]")
    c.plot(s, road.z, color="tab:brown", lw=0.9)
    c.set_ylabel("elevation z [m]")
    c.set_xlabel("arc length s [m]")
    for x in (a, b, c):
        x.grid(True, lw=0.3)
    fig.suptitle(f"{road.meta['track']['name']}: the 3D road against its level twin")
    return fig


def plot_road_comparison(road, level, out_dir) -> SavedFigures:
    """Write ``road_3d_vs_level`` (see :func:`road_comparison`) into ``out_dir``."""
    return save_figures({"road_3d_vs_level": road_comparison(road, level)}, out_dir, close=True)


# ---------------------------------------------------------------- saving

def save_figures(figures: dict, out_dir, formats=FORMATS, close: bool = False) -> SavedFigures:
    """Write each figure as out_dir/<name>.<format>; returns the paths (and the figures)."""
    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, fig in figures.items():
        for fmt in formats:
            p = d / f"{name}.{fmt}"
            fig.savefig(p, dpi=150)
            paths.append(p)
        if close:
            plt.close(fig)
    return SavedFigures(paths, {} if close else figures)


def plot_manoeuvre(result, out_dir, track=None, close: bool = False) -> SavedFigures:
    """Figs. 2 to 6 and the g-g diagram of a ManoeuvreResult as PNG and SVG in out_dir;
    returns the paths (``close``: the figures closed once written)."""
    return save_figures(manoeuvre_figures(result, track), out_dir, close=close)


def plot_engine_comparison(exudyn, handwritten, out_dir,
                           tolerances: dict | None = None, close: bool = False
                           ) -> SavedFigures:
    """The :func:`engine_comparison` figure as engines_comparison.png/.svg in out_dir
    (``close``: the figure closed once written)."""
    return save_figures({"engines_comparison": engine_comparison(exudyn, handwritten,
                                                                 tolerances)}, out_dir,
                        close=close)


def plot_inplane(results: dict, out_dir, close: bool = False) -> SavedFigures:
    """Figs. 7 to 9 of in-plane results (variant name -> InplaneResult) as PNG and SVG
    (``close``: the figures closed once written)."""
    if not isinstance(results, dict):
        results = {results.meta.get("variant", "reference"): results}
    return save_figures(inplane_figures(results), out_dir, close=close)
