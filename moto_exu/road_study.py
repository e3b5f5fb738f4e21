"""What the third dimension is worth: a lap on its 3D road against the same lap made level.

The level twin (:func:`level_twin`) keeps the 3D track's arc length, road-plane (geodesic)
curvature, widths and start pose and drops slope, bank and normal curvature, so the two
solves differ only by gravity's road-frame components and the vertical curvature's load
(docs/model.md, "On a three-dimensional road"). :func:`sectors` splits the lap-time
difference over stretches of arc length with the road's rise, slope and bank there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from moto_exu.track import Track

SECTOR_M = 250.0  # m, length of the comparison's sectors


def level_twin(track) -> Track:
    """The 3D ``track`` made level: same nodes, road-plane curvature, widths, pose."""
    if not getattr(track, "is_3d", False):
        raise ValueError(f"track '{track.name}' is not 3D: it has no slope or bank to remove")
    return Track(track.s_nodes, track.kappa_nodes, track.width_left_nodes,
                 track.width_right_nodes, x0=track.x0, y0=track.y0, psi0=track.psi0,
                 closed=track.closed, name=f"{track.name}_level",
                 source=f"{track.name} without slope, bank and normal curvature")


@dataclass(frozen=True)
class Sector:
    """One stretch of arc length [s0, s1] (m) of the comparison."""

    s0: float
    s1: float
    dt: float  # s, time on the 3D road minus time on the level twin (> 0: 3D slower)
    rise: float  # m, elevation change over the sector
    slope_mean: float  # rad, mean slope (> 0 uphill)
    bank_max: float  # rad, largest |bank|
    kappa_n_min: float  # 1/m, sharpest crest (most negative normal curvature)
    load_min: float  # 1, smallest total tyre load over the weight m g on the 3D road
    load_min_level: float  # 1, the same on the level twin


def _time_at(res, s):
    return np.interp(s, res.s, res.t)


def _load(res) -> np.ndarray:
    """Total tyre load over the weight m g (1) of a result (its motorcycle from the meta)."""
    g = res.meta["bike"]["gross"]
    return (res.Nf + res.Nr) / (g["m"] * g["g"])


def sectors(road, level, spacing: float = SECTOR_M) -> list[Sector]:
    """The lap-time difference of ``road`` (3D result) against ``level`` (its level twin's
    result), split over sectors of ``spacing`` metres of arc length."""
    length = float(min(road.s[-1], level.s[-1]))
    edges = np.append(np.arange(0.0, length, spacing), length)
    if edges[-1] - edges[-2] < 0.2 * spacing:  # no sliver at the end
        edges = np.delete(edges, -2)
    ta, tb = _time_at(road, edges), _time_at(level, edges)
    load_road, load_level = _load(road), _load(level)
    out = []
    for i in range(edges.size - 1):
        m = (road.s >= edges[i]) & (road.s <= edges[i + 1])
        ml = (level.s >= edges[i]) & (level.s <= edges[i + 1])
        z = np.interp(edges[i:i + 2], road.s, road.z)
        out.append(Sector(
            s0=float(edges[i]), s1=float(edges[i + 1]),
            dt=float((ta[i + 1] - ta[i]) - (tb[i + 1] - tb[i])), rise=float(z[1] - z[0]),
            slope_mean=float(np.mean(road.slope[m])),
            bank_max=float(np.max(np.abs(road.bank[m]))),
            kappa_n_min=float(np.min(road.kappa_n[m])),
            load_min=float(np.min(load_road[m])), load_min_level=float(np.min(load_level[ml]))))
    return out


def summary(road, level) -> dict:
    """Headline numbers of the comparison (SI units)."""
    return {
        "lap_time_3d_s": road.lap_time, "lap_time_level_s": level.lap_time,
        "difference_s": road.lap_time - level.lap_time,
        "top_speed_3d_mps": float(np.max(road.u)), "top_speed_level_mps": float(np.max(level.u)),
        "elevation_range_m": float(np.ptp(road.z)),
        "slope_range_rad": (float(np.min(road.slope)), float(np.max(road.slope))),
        "bank_range_rad": (float(np.min(road.bank)), float(np.max(road.bank))),
        "load_range": (float(np.min(_load(road))), float(np.max(_load(road)))),
        "load_range_level": (float(np.min(_load(level))), float(np.max(_load(level)))),
    }


def markdown(road, level, spacing: float = SECTOR_M) -> str:
    """The comparison as Markdown: headline and the sector table, largest differences first
    marked."""
    sm = summary(road, level)
    secs = sectors(road, level, spacing)
    worst = sorted(secs, key=lambda x: abs(x.dt), reverse=True)[:3]
    lines = [
        "| | 3D road | level twin |", "|---|---|---|",
        f"| lap time (s) | {sm['lap_time_3d_s']:.3f} | {sm['lap_time_level_s']:.3f} |",
        f"| top speed (m/s) | {sm['top_speed_3d_mps']:.1f} | {sm['top_speed_level_mps']:.1f} |",
        "| total tyre load over m g, min-max | {:.2f}-{:.2f} | {:.2f}-{:.2f} |".format(
            *sm["load_range"], *sm["load_range_level"]),
        "",
        f"The 3D road is {sm['difference_s']:+.3f} s against the level twin; elevation range "
        f"{sm['elevation_range_m']:.1f} m, slope {np.degrees(sm['slope_range_rad'][0]):+.1f} to "
        f"{np.degrees(sm['slope_range_rad'][1]):+.1f} deg, bank "
        f"{np.degrees(sm['bank_range_rad'][0]):+.1f} to "
        f"{np.degrees(sm['bank_range_rad'][1]):+.1f} deg. Largest sector differences: "
        + ", ".join(f"{x.s0:.0f}-{x.s1:.0f} m {1e3 * x.dt:+.0f} ms" for x in worst) + ".",
        "",
        "| sector (m) | time 3D - level (ms) | rise (m) | mean slope (deg) | max bank (deg) | "
        "sharpest crest radius (m) | min load 3D (m g) | min load level (m g) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for x in secs:
        crest = f"{-1.0 / x.kappa_n_min:.0f}" if x.kappa_n_min < -1e-6 else "none"
        lines.append(f"| {x.s0:.0f}-{x.s1:.0f} | {1e3 * x.dt:+.1f} | {x.rise:+.1f} | "
                     f"{np.degrees(x.slope_mean):+.2f} | {np.degrees(x.bank_max):.2f} | "
                     f"{crest} | {x.load_min:.2f} | {x.load_min_level:.2f} |")
    return "\n".join(lines) + "\n"


CREST_COUNT = 3  # the sharpest crests compared in the in-plane analysis


def crests(road, count: int = CREST_COUNT, apart: float = 200.0) -> list[float]:
    """Arc lengths (m) of the ``count`` strongest crests of a 3D result: where the road's
    curvature unloads the motorcycle most (the most negative u^2 kappa_n), at least ``apart``
    metres from each other."""
    unload = road.u**2 * road.kappa_n
    order = np.argsort(unload)
    picked: list[float] = []
    for i in order:
        if unload[i] >= 0.0 or len(picked) == count:
            break
        if all(abs(road.s[i] - s) >= apart for s in picked):
            picked.append(float(road.s[i]))
    return sorted(picked)


def strokes_at(inplane, s: float, half: float = 25.0) -> tuple[float, float]:
    """Fork and rear strokes (m, > 0 compression) of an in-plane result, their smallest values
    within ``half`` metres of arc length s: how far the suspensions extend over a crest."""
    m = np.abs(inplane.s - s) <= half
    return float(np.min(inplane.stroke_f[m])), float(np.min(inplane.stroke_r[m]))


def crest_markdown(road, inplane_road, inplane_level) -> str:
    """The suspensions over the strongest crests, 3D road against its level twin (Exudyn)."""
    lines = ["| crest at (m) | radius (m) | speed (m/s) | unloading u^2 kappa_n (g) | "
             "fork stroke min, 3D / level (mm) | rear stroke min, 3D / level (mm) |",
             "|---|---|---|---|---|---|"]
    for s in crests(road):
        i = int(np.argmin(np.abs(road.s - s)))
        f3, r3 = strokes_at(inplane_road, s)
        fl, rl = strokes_at(inplane_level, s)
        g = road.meta["bike"]["gross"]["g"]
        lines.append(f"| {s:.0f} | {-1.0 / road.kappa_n[i]:.0f} | {road.u[i]:.1f} | "
                     f"{road.u[i] ** 2 * road.kappa_n[i] / g:+.2f} | "
                     f"{1e3 * f3:.1f} / {1e3 * fl:.1f} | {1e3 * r3:.1f} / {1e3 * rl:.1f} |")
    return "\n".join(lines) + "\n"
