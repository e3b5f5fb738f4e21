"""The manoeuvre as the virtual rider reads it along a ride (docs/rider.md, "The ride"):
the path x(s), y(s) of the whole centre of mass's ground point (ISO), its own arc length and
curvature, the speed, roll, time, rim forces, offsets and borders on a uniform grid of the
track's arc length, with the rider's steady-turn reference (feed-forward torque, senses,
course-rate defect) and the lateral reference ahead for the preview.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.interpolate import CubicSpline

from moto_exu.multibody.grid_spline import JointSpline
from moto_exu.multibody.rider import Rider

GRID = 0.25  # m, arc-length step of the reference's signals
PROJECT_ITERATIONS = 4  # Newton steps of the projection onto the path per rider sample


@dataclass(frozen=True)
class Reference:
    """The manoeuvre as the rider reads it, on a uniform grid of the track's arc length."""

    s: np.ndarray  # m
    path: CubicSpline  # s -> (x, y), ISO, m
    sigma: np.ndarray  # m, arc length along the path itself
    t: np.ndarray  # s, the manoeuvre's time
    u: np.ndarray  # m/s
    phi: np.ndarray  # rad
    n: np.ndarray  # m, the path's offset from the centre line (> 0 right)
    w_left: np.ndarray  # m
    w_right: np.ndarray  # m
    Bf: np.ndarray  # N, rim forces
    Br: np.ndarray  # N
    steer_torque: np.ndarray  # N m, the feed-forward
    senses: np.ndarray  # (s, senses): the rider's reference senses
    defect: np.ndarray  # rad/s, the course-rate defect w = u (kappa_trim - kappa_path)
    kappa: np.ndarray  # 1/m, the path's curvature, > 0 right
    names: tuple[str, ...]  # the rider's senses
    sense_table: JointSpline  # the steady turns' senses of (speed, roll), together

    @classmethod
    def of(cls, man, rider: Rider, spin_inertia: tuple[float, float] = (0.0, 0.0),
           radii: tuple[float, float] = (1.0, 1.0)) -> Reference:
        """The reference of a manoeuvre (a ManoeuvreResult or any object with arrays ``s, t,
        x, y, u, phi`` and ``Bf, Br`` or ``Sf, Sr``; optionally ``n, w_left, w_right``).
        Ground forces get the wheels' spin-up, ``I / R^2 u'`` (``spin_inertia``: front and
        rear spin inertias, kg m^2; ``radii``: rolling radii, m)."""
        s_m = np.asarray(man.s, dtype=float)
        if s_m.size < 4 or np.any(np.diff(s_m) <= 0.0):
            raise ValueError("ride: the manoeuvre's s must increase (4 samples or more)")
        s = np.linspace(s_m[0], s_m[-1], max(int(math.ceil((s_m[-1] - s_m[0]) / GRID)), 3) + 1)
        path = CubicSpline(s_m, np.column_stack([man.x, man.y]))
        d1, d2 = path(s, 1), path(s, 2)
        speed = np.hypot(d1[:, 0], d1[:, 1])
        sigma = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(s))])
        kappa = -(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / speed ** 3  # ISO left -> right

        def at(name, default=None):
            value = getattr(man, name, None)
            if value is None:
                return default
            return CubicSpline(s_m, np.asarray(value, dtype=float))(s)

        u, phi, t = at("u"), at("phi"), at("t")
        Bf, Br = at("Bf"), at("Br")
        if Bf is None or Br is None:
            du = CubicSpline(s_m, np.asarray(man.u, dtype=float))(s, 1) * u
            Bf = at("Sf") + spin_inertia[0] / radii[0] ** 2 * du
            Br = at("Sr") + spin_inertia[1] / radii[1] ** 2 * du
        wide = np.full_like(s, np.inf)
        table = rider.table.splines()
        torque = table["steer_torque"].ev(u, phi)
        sense_table = JointSpline([table[k] for k in range(len(rider.names))])
        senses = sense_table.ev(u, phi)
        # the reference's rates follow the manoeuvre: roll and steer rates d/dt along it
        for name, angle in (("roll_rate", "roll"), ("steer_rate", "steer")):
            k, a = rider.names.index(name), rider.names.index(angle)
            senses[:, k] = np.gradient(senses[:, a], s) * u
        defect = u * (table["curvature"].ev(u, phi) - kappa)
        return cls(s=s, path=path, sigma=sigma, t=t, u=u, phi=phi, n=at("n", np.zeros_like(s)),
                   w_left=at("w_left", wide), w_right=at("w_right", wide), Bf=Bf, Br=Br,
                   steer_torque=torque, senses=senses, defect=defect, kappa=kappa,
                   names=tuple(rider.names), sense_table=sense_table)

    def lateral_ahead(self, speed: float, phi: np.ndarray, dt: float) -> np.ndarray:
        """(N, senses): the steady turns' senses at ``speed`` (m/s, now's) and the
        manoeuvre's rolls ``phi`` (rad) at the rider's samples ahead, one per ``dt`` (s): the
        lateral reference ahead with the speed held (the speed loop's job); the roll and
        steer rates are the samples' differences."""
        senses = self.sense_table.ev(speed, phi)
        for name, angle in (("roll_rate", "roll"), ("steer_rate", "steer")):
            k, a = self.names.index(name), self.names.index(angle)
            senses[:, k] = np.gradient(senses[:, a], dt) if phi.size > 1 else 0.0
        return senses

    @cached_property
    def _pieces(self) -> tuple[np.ndarray, list]:
        """The path's breakpoints and each piece's coefficients as floats, [piece][x|y][4]
        (highest power first)."""
        return self.path.x, self.path.c.transpose(1, 2, 0).tolist()

    def on_path(self, s: float) -> tuple[tuple, tuple, tuple]:
        """The path's point, first and second derivative in s (ISO, 2-tuples) at s, from
        its cubic pieces (the last one beyond its end)."""
        breaks, pieces = self._pieces
        i = min(max(int(np.searchsorted(breaks, s, side="right")) - 1, 0), len(pieces) - 1)
        h = s - float(breaks[i])
        out = []
        for a, b, c, d in pieces[i]:
            out.append((((a * h + b) * h + c) * h + d, (3.0 * a * h + 2.0 * b) * h + c,
                        6.0 * a * h + 2.0 * b))
        (x, x1, x2), (y, y1, y2) = out
        return (x, y), (x1, y1), (x2, y2)

    def project(self, point, s0: float) -> float:
        """The arc length s (m) of the path point nearest ``point`` (ISO, m), Newton from s0."""
        s, lo, hi = s0, float(self.s[0]), float(self.s[-1])
        px, py = float(point[0]), float(point[1])
        for _ in range(PROJECT_ITERATIONS):
            (x, y), (x1, y1), (x2, y2) = self.on_path(s)
            rx, ry = x - px, y - py
            s = min(max(s - (rx * x1 + ry * y1) / (x1 * x1 + y1 * y1 + rx * x2 + ry * y2),
                        lo), hi)
        return s

    def tangent(self, s: float) -> tuple[np.ndarray, float]:
        """The path's point (ISO, m) and heading (ISO, rad) at s."""
        point, (x1, y1), _ = self.on_path(s)
        return np.array(point), math.atan2(y1, x1)

    def along_all(self, s: np.ndarray, values: np.ndarray) -> np.ndarray:
        """Linear interpolation of the columns of ``values`` at the arc lengths ``s``."""
        return np.column_stack([np.interp(s, self.s, v) for v in values.T])

    def along(self, s: float, values: np.ndarray):
        """Linear interpolation of a signal (or of each column of ``values``) at s, held
        beyond the grid."""
        if values.ndim == 1:
            return np.interp(s, self.s, values)
        i = int(np.clip(np.searchsorted(self.s, s) - 1, 0, self.s.size - 2))
        w = min(max((s - self.s[i]) / (self.s[i + 1] - self.s[i]), 0.0), 1.0)
        return values[i] + w * (values[i + 1] - values[i])
