"""Gross-motion model of the motorcycle, written once as CasADi expressions (time domain).

One rigid body (frame, rider, wheels) with toroidal tyres, rolling about the line of the crown
centres at height ``rt``. Axes and signs (SAE, as the paper's figures): x forward, y right,
z down; roll ``phi`` > 0 leans right, yaw rate ``r`` > 0 turns right, lateral forces > 0 push
right, longitudinal forces > 0 drive forward. The derivation is in docs/model.md.

States (time domain): u, v, r, phi, omega (= phi'), Ff, Fr, Sf, Sr, delta (steering angle).
Controls: jdelta = d(delta)/dt, jSf = dSf/dt, jSr = dSr/dt (their squares are the paper's
penalties). Both lateral tyre forces follow their relaxation laws, so the front force is "the
result of steering" (the paper) and both tyres' stiffnesses act on the motion (Table 2).
The parameters enter as a CasADi vector so that one transcribed problem serves every
parameter variation (sweeps warm-start, sensitivities come from the same NLP).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import casadi as ca
import numpy as np

from moto_exu.params import GrossParameters

STATES = ("u", "v", "r", "phi", "omega", "Ff", "Fr", "Sf", "Sr", "delta")
CONTROLS = ("jdelta", "jSf", "jSr")
PARAMS = tuple(f.name for f in fields(GrossParameters))


def param_vector(gross: GrossParameters) -> np.ndarray:
    """Numeric parameter vector in the order of ``PARAMS``."""
    return np.array([getattr(gross, k) for k in PARAMS], dtype=float)


@dataclass(frozen=True)
class Scales:
    """Typical magnitudes used to scale decision variables (SI)."""

    u: float = 40.0
    v: float = 1.0
    r: float = 1.0
    phi: float = 1.0
    omega: float = 1.0
    force: float = 1700.0  # about m g
    jerk: float = 1.7e4  # N/s: a full-weight force change in 0.1 s
    steer: float = 0.05  # rad
    steer_rate: float = 0.5  # rad/s


class GrossMotion:
    """Symbolic gross-motion model: dynamics, tyre loads, outputs, with parameters symbolic."""

    def __init__(self) -> None:
        self.x = ca.SX.sym("x", len(STATES))
        self.c = ca.SX.sym("c", len(CONTROLS))
        self.p = ca.SX.sym("p", len(PARAMS))
        self._P = {k: self.p[i] for i, k in enumerate(PARAMS)}
        self._X = {k: self.x[i] for i, k in enumerate(STATES)}
        self._C = {k: self.c[i] for i, k in enumerate(CONTROLS)}
        self.xdot, self.out = self._build()
        args = [self.x, self.c, self.p]
        self.f = ca.Function("gross_dynamics", args, [self.xdot], ["x", "c", "p"], ["xdot"])
        self.outputs = ca.Function("gross_outputs", args, [ca.vertcat(*self.out.values())],
                                   ["x", "c", "p"], ["y"])
        self.output_names = tuple(self.out)

    def loads(self, u, phi, Sx, n_tot):
        """Tyre loads Nf, Nr (N) sharing the total load ``n_tot`` (N) by the pitch balance with
        the CoM's x acceleration m a_Gx = Sx - drag (no pitch motion; docs/model.md)."""
        P = self._P
        H = P["rt"] + (P["h"] - P["rt"]) * ca.cos(phi)
        drag = 0.5 * P["rho"] * P["CdA"] * u**2
        transfer = (H * (Sx - drag) + drag * P["h_aero"]) / P["p"]
        nf = n_tot * P["b"] / P["p"] - transfer
        nr = n_tot * (P["p"] - P["b"]) / P["p"] + transfer
        return nf, nr

    def _build(self):
        P, X, C = self._P, self._X, self._C
        u, v, r, phi, om = X["u"], X["v"], X["r"], X["phi"], X["omega"]
        Ff, Fr, Sf, Sr, delta = X["Ff"], X["Fr"], X["Sf"], X["Sr"], X["delta"]
        m, Ix, Iy, Iz, Ixz, Ie = P["m"], P["Ix"], P["Iy"], P["Iz"], P["Ixz"], P["Ie"]
        a, b = P["p"] - P["b"], P["b"]
        e = P["h"] - P["rt"]
        s, c = ca.sin(phi), ca.cos(phi)
        H = P["rt"] + e * c
        drag = 0.5 * P["rho"] * P["CdA"] * u**2
        n_tot = m * P["g"] - 0.5 * P["rho"] * P["CzA"] * u**2
        rolling = P["f_roll"] * n_tot
        # front tyre forces act in the steered wheel's frame (ground steer angle ~ delta)
        Fxf = Sf * ca.cos(delta) - Ff * ca.sin(delta)
        Fyf = Sf * ca.sin(delta) + Ff * ca.cos(delta)
        Sx = Fxf + Sr - rolling  # net longitudinal ground force, N
        # Newton x, y; roll; yaw (docs/model.md), linear in [u', v', r', phi'']:
        #   m u' - m e s r'                    = R0
        #   m v' + m e c phi''                 = R1
        #   -Ixz c r' + Ix phi''               = R2
        #   -Ie s u' + Ipsi r' - Ixz c phi''   = R3,   Ipsi = Iy s^2 + Iz c^2
        R0 = Sx - drag + m * v * r + 2 * m * e * c * r * om
        R1 = Fyf + Fr - m * u * r + m * e * s * r**2 + m * e * s * om**2
        R2 = e * s * n_tot - H * (Fyf + Fr) - (Iz - Iy) * s * c * r**2 - Ie * c * u * r
        R3 = (a * Fyf - b * Fr + e * s * Sx - 2 * (Iy - Iz) * s * c * r * om
              - Ixz * s * om**2 + Ie * c * u * om)
        # eliminate u' (row 1) and v' (row 2); Cramer on the remaining 2x2 in (r', phi'')
        k11 = Iy * s**2 + Iz * c**2 - Ie * e * s**2
        k12 = -Ixz * c
        q1 = R3 + Ie * s * R0 / m
        det = k11 * Ix - k12 * k12
        dr = (q1 * Ix - k12 * R2) / det
        dom = (k11 * R2 - k12 * q1) / det
        du = (R0 + m * e * s * dr) / m
        dv = (R1 - m * e * c * dom) / m
        nf, nr = self.loads(u, phi, Sx, n_tot)
        # sideslip angles: kinematic steering (small angles), contact-point lateral speeds
        lam_r = (b * r - v) / u
        lam_f = delta - (v + a * r) / u
        dFr = u / P["sigma_r"] * ((P["C1_r"] * lam_r + P["C2_r"] * phi) * nr - Fr)
        dFf = u / P["sigma_f"] * ((P["C1_f"] * lam_f + P["C2_f"] * phi) * nf - Ff)
        xdot = ca.vertcat(du, dv, dr, om, dom, dFf, dFr, C["jSf"], C["jSr"], C["jdelta"])
        out = {"Nf": nf, "Nr": nr, "jFf": dFf,
               "ax": (Sx - drag) / m,  # CoM longitudinal acceleration, m/s^2
               "ay": (Fyf + Fr) / m,  # CoM lateral acceleration, m/s^2
               "lam_f": lam_f, "lam_r": lam_r, "H": H, "du": du, "dr": dr, "dv": dv,
               "domega": dom}
        return xdot, out
