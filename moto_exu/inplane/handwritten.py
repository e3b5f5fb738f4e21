"""Hand-written natural-coordinate model of Appendix 1 (the reference in-plane engine).

Ten coordinates q = (x1, y1, theta1, x2, y2, c2, s2, x4, y4, theta4), three constraints
(eq. A1.1), constant mass matrix from the kinetic energy, generalised forces by virtual work
from :func:`moto_exu.inplane.forces.applied_loads`. The index-3 DAE
M q'' + Phi_q^T lambda = Q, Phi(q) = 0 is integrated in index-1 form with Baumgarte
stabilisation, Phi_q q'' = -(Phi_q q')_q q' - 2 a Phi' - a^2 Phi, by an explicit Runge-Kutta
method (scipy solve_ivp). Derivation: docs/inplane-derivation.md.

The x coordinates enter the dynamics only through differences (flat ground), so the state holds
x - x_ref(t), with x_ref the target distance: positions stay near zero over a whole lap.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from moto_exu.inplane.drive import Drive, Inputs, SpeedController, com_geometry
from moto_exu.inplane.forces import (
    NO_CONTROLS,
    Controls,
    LoadSet,
    applied_loads,
    elastic_energy,
)
from moto_exu.inplane.result import Q_COLUMNS, InplaneResult, output_times
from moto_exu.params import Motorcycle

IX = np.array([0, 3, 7])  # indices of the x coordinates


# ---------------------------------------------------------------- the DAE's ingredients

def mass_matrix(bike: Motorcycle) -> np.ndarray:
    """Constant 10x10 mass matrix of the four bodies in natural coordinates, SI units."""
    ip = bike.inplane
    xi, J = ip.xi3, ip.I12 / ip.l12 ** 2
    mA, mB, m2, a, b = ip.m1 + ip.m3 * xi, ip.m3 * (1.0 - xi), ip.m2, ip.com_a, ip.com_b
    M = np.zeros((10, 10))
    for i, j in ((0, 3), (1, 4)):  # (x1, x2), (y1, y2)
        M[i, i] = mA + J
        M[j, j] = mB + m2 + J
        M[i, j] = M[j, i] = -J
    M[2, 2], M[9, 9], M[7, 7], M[8, 8] = ip.I1, ip.I4, ip.m4, ip.m4
    M[5, 5] = M[6, 6] = m2 * (a * a + b * b) + ip.I2
    M[3, 5], M[3, 6], M[4, 5], M[4, 6] = m2 * a, -m2 * b, m2 * b, m2 * a
    return np.triu(M) + np.triu(M, 1).T


def constraints(bike: Motorcycle, q) -> np.ndarray:
    """Residuals of eq. A1.1: |u2|^2 - 1 (1), |P2 - G1|^2 - l12^2 (m^2), axis distance - l (m)."""
    ip = bike.inplane
    x1, y1, _, x2, y2, c2, s2, x4, y4, _ = q
    ce, se = math.cos(ip.axis_eps), math.sin(ip.axis_eps)
    return np.array([c2 * c2 + s2 * s2 - 1.0, (x2 - x1) ** 2 + (y2 - y1) ** 2 - ip.l12 ** 2,
                     (x4 - x2) * (c2 * ce - s2 * se) + (y4 - y2) * (s2 * ce + c2 * se)
                     - ip.axis_l])


def constraint_jacobian(bike: Motorcycle, q) -> np.ndarray:
    """Phi_q, 3x10."""
    ip = bike.inplane
    x1, y1, _, x2, y2, c2, s2, x4, y4, _ = q
    ce, se = math.cos(ip.axis_eps), math.sin(ip.axis_eps)
    nx, ny = c2 * ce - s2 * se, s2 * ce + c2 * se
    dx, dy = x4 - x2, y4 - y2
    J = np.zeros((3, 10))
    J[0, 5], J[0, 6] = 2 * c2, 2 * s2
    ex, ey = 2.0 * (x2 - x1), 2.0 * (y2 - y1)
    J[1, 0], J[1, 1], J[1, 3], J[1, 4] = -ex, -ey, ex, ey
    J[2, 7], J[2, 8], J[2, 3], J[2, 4] = nx, ny, -nx, -ny
    J[2, 5], J[2, 6] = dx * ce + dy * se, -dx * se + dy * ce
    return J


def constraint_bias(bike: Motorcycle, q, qd) -> np.ndarray:
    """gamma = -(Phi_q q')_q q', so that Phi'' = Phi_q q'' - gamma."""
    ip = bike.inplane
    _, _, _, x2, y2, c2, s2, x4, y4, _ = q
    vx1, vy1, _, vx2, vy2, dc2, ds2, vx4, vy4, _ = qd
    ce, se = math.cos(ip.axis_eps), math.sin(ip.axis_eps)
    dnx, dny = dc2 * ce - ds2 * se, ds2 * ce + dc2 * se
    return np.array([-2.0 * (dc2 * dc2 + ds2 * ds2),
                     -2.0 * ((vx2 - vx1) ** 2 + (vy2 - vy1) ** 2),
                     -2.0 * ((vx4 - vx2) * dnx + (vy4 - vy2) * dny)])


def generalised_forces(bike: Motorcycle, q, ls: LoadSet) -> np.ndarray:
    """Q (10,) by virtual work of every load in ``ls``.

    Wheels: force on the centre, moment about it on theta. Frame: force on P2, moment M about
    P2 as (-M s2, M c2) on (c2, s2). Swingarm: force on P2, moment M about P2 as
    (-M dy, M dx)/l12^2 on (x1, y1) and the opposite on (x2, y2), d = G1 - P2.
    Components along the constraint gradients, which these forms omit, only change lambda.
    """
    x1, y1, _, x2, y2, c2, s2, x4, y4, _ = q
    l2 = bike.inplane.l12 ** 2
    dx, dy = x1 - x2, y1 - y2
    Q = np.zeros(10)
    refs = {1: (x1, y1), 2: (x2, y2), 3: (x2, y2), 4: (x4, y4)}
    slots = {1: (0, 1), 2: (3, 4), 3: (3, 4), 4: (7, 8)}
    for ld in ls.loads:
        i, j = slots[ld.body]
        Q[i] += ld.force[0]
        Q[j] += ld.force[1]
        m = ld.torque_about(refs[ld.body])
        if ld.body == 1:
            Q[2] += m
        elif ld.body == 4:
            Q[9] += m
        elif ld.body == 2:
            Q[5] -= m * s2
            Q[6] += m * c2
        else:
            Q[0] -= m * dy / l2
            Q[1] += m * dx / l2
            Q[3] += m * dy / l2
            Q[4] -= m * dx / l2
    return Q


@dataclass(frozen=True)
class Model:
    """The bike with its constant mass matrix and the Baumgarte rate a (1/s)."""

    bike: Motorcycle
    M: np.ndarray
    Minv: np.ndarray
    baumgarte: float

    @classmethod
    def build(cls, bike: Motorcycle, baumgarte: float = 20.0) -> Model:
        """Assemble; ``baumgarte`` (1/s, numerical) is the constraint-error decay rate."""
        M = mass_matrix(bike)
        return cls(bike, M, np.linalg.inv(M), baumgarte)

    def accelerations(self, q, qd, ls: LoadSet) -> tuple[np.ndarray, np.ndarray]:
        """(q'', lambda) of the stabilised index-1 system, by the 3x3 Schur complement."""
        J = constraint_jacobian(self.bike, q)
        a = self.baumgarte
        rhs = (constraint_bias(self.bike, q, qd) - 2.0 * a * (J @ qd)
               - a * a * constraints(self.bike, q))
        Q = generalised_forces(self.bike, q, ls)
        MJ = self.Minv @ J.T
        lam = np.linalg.solve(J @ MJ, J @ (self.Minv @ Q) - rhs)
        return self.Minv @ Q - MJ @ lam, lam

    def energy(self, q, qd, g_star: float, road=None) -> float:
        """Kinetic + gravitational (datum y = 0) + elastic energy, J."""
        ip = self.bike.inplane
        xi = ip.xi3
        yG2 = q[4] + ip.com_a * q[6] + ip.com_b * q[5]
        yG3 = q[4] + xi * (q[1] - q[4])
        V = g_star * (ip.m1 * q[1] + ip.m2 * yG2 + ip.m3 * yG3 + ip.m4 * q[8])
        return float(0.5 * qd @ self.M @ qd + V + elastic_energy(self.bike, q, road=road))


# ---------------------------------------------------------------- configurations

def configuration(bike: Motorcycle, x2: float, y2: float, pitch: float, alpha: float,
                  z_f: float) -> np.ndarray:
    """q satisfying the constraints from pivot position (m), frame pitch (rad), swingarm angle
    below the frame's -a axis (rad) and front axle position up the fork axis (m)."""
    ip = bike.inplane
    c2, s2 = math.cos(pitch), math.sin(pitch)
    la, lb = -ip.l12 * math.cos(alpha), -ip.l12 * math.sin(alpha)
    th = pitch + ip.axis_eps
    na, ta = (math.cos(th), math.sin(th)), (-math.sin(th), math.cos(th))
    return np.array([x2 + la * c2 - lb * s2, y2 + la * s2 + lb * c2, 0.0, x2, y2, c2, s2,
                     x2 + ip.axis_l * na[0] + z_f * ta[0], y2 + ip.axis_l * na[1] + z_f * ta[1],
                     0.0])


def _rigid_velocity(q, speed: float, w1: float, w4: float) -> np.ndarray:
    qd = np.zeros(10)
    qd[IX] = speed
    qd[2], qd[9] = w1, w4
    return qd


def _pose_guess(bike: Motorcycle, g_star: float) -> np.ndarray:
    """(y2, pitch, alpha, z_f) from the gross static loads: tyre deflections and strokes of
    each suspension under its share of the load, wheels on the ground."""
    ip, gp = bike.inplane, bike.gross
    Nf = gp.m * g_star * gp.b / gp.p
    Nr = gp.m * g_star - Nf
    F_f = (Nf - ip.m4 * g_star) * math.cos(ip.axis_eps)
    F_r = Nr - (ip.m1 + ip.m3 * (1.0 - ip.xi3)) * g_star
    sf = min(max((F_f - ip.fork_preload) / ip.fork_k, 0.0), ip.fork_travel)
    sr = min(max((F_r - ip.shock_preload) / ip.shock_k, 0.0), ip.shock_travel)
    al, zf = ip.shock_alpha_ext - sr / ip.l12, ip.fork_z_ext + sf

    def touch(v):
        q = configuration(bike, 0.0, v[0], v[1], al, zf)
        return [q[1] - gp.R_r + Nr / ip.tyre_k_r, q[8] - gp.R_f + Nf / ip.tyre_k_f]

    y2, th = fsolve(touch, [gp.R_r + ip.l12 * math.sin(al), 0.0], xtol=1e-9)
    return np.array([y2, th, al, zf])


def trim(model: Model, g_star: float, speed: float = 0.0,
         controls: Controls = NO_CONTROLS) -> tuple[np.ndarray, np.ndarray, float]:
    """Quasi-static state: all bodies move at ``speed`` (m/s) with one common acceleration and
    no relative motion under constant g_star (m/s^2) and controls. Returns (q, qd, accel).

    At speed 0 this is the static equilibrium (the wheels do not spin); otherwise the wheel
    spins are solved too, so that both slips stay constant while accelerating.
    """
    bike = model.bike
    R_r, R_f = bike.gross.R_r, bike.gross.R_f

    def state(v):
        q = configuration(bike, 0.0, *v[:4])
        w = (v[4], v[5]) if speed else (0.0, 0.0)
        return q, _rigid_velocity(q, speed, *w)

    def residual(v):
        q, qd = state(v)
        qdd, _ = model.accelerations(q, qd, applied_loads(bike, q, qd, controls, g_star))
        f = model.M @ qdd  # generalised force imbalance: well scaled for light wheels
        r = [f[1], f[4], q[5] * f[6] - q[6] * f[5], f[8]]
        if speed:
            k_r, k_f = -(qd[2] * R_r) / speed, -(qd[9] * R_f) / speed  # 1 + slip
            r += [f[2] + model.M[2, 2] * qdd[3] * k_r / R_r,
                  f[9] + model.M[9, 9] * qdd[3] * k_f / R_f]
        return r

    v0 = _pose_guess(bike, g_star)
    if speed:
        v0 = np.concatenate([v0, [-speed / R_r, -speed / R_f]])
    v, info, ier, msg = fsolve(residual, v0, xtol=1e-13, full_output=True)
    if ier != 1:
        raise RuntimeError(f"trim did not converge: {msg}")
    q, qd = state(v)
    qdd, _ = model.accelerations(q, qd, applied_loads(bike, q, qd, controls, g_star))
    return q, qd, float(qdd[3])


def static_equilibrium(bike: Motorcycle, g_star: float) -> np.ndarray:
    """Configuration q at rest under constant apparent gravity g_star (m/s^2)."""
    return trim(Model.build(bike), g_star)[0]


# ---------------------------------------------------------------- time integration

def _loads(bike: Motorcycle, inp: Inputs, t: float, q, qd) -> LoadSet:
    """All applied loads at time t for the stored state (x relative to x_ref)."""
    x_ref = inp.x_ref(t)
    c = inp.controls(t, x_ref + q[3], qd[3], com_geometry(bike, q))
    return applied_loads(bike, q, qd, c, inp.g_star(t), road=inp.road, x_offset=x_ref)


def _rhs(model: Model, inp: Inputs, progress=None):
    def f(t, y):
        if progress is not None:
            progress(t)
        q, qd = y[:10], y[10:]
        qdd, _ = model.accelerations(q, qd, _loads(model.bike, inp, t, q, qd))
        dq = qd.copy()
        dq[IX] -= inp.u_ref(t)
        return np.concatenate([dq, qdd])
    return f


def integrate(model: Model, q0, qd0, t_eval, inp: Inputs, *, method: str = "RK45",
              rtol: float = 1e-7, atol: float = 1e-9, progress=None):
    """solve_ivp on the stabilised system; returns the scipy solution (x stored as x - x_ref).
    ``progress``: None or a callable of the simulated time (s), called at every evaluation."""
    sol = solve_ivp(_rhs(model, inp, progress), (t_eval[0], t_eval[-1]),
                    np.concatenate([q0, qd0]),
                    method=method, t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"in-plane integration failed: {sol.message}")
    return sol


def simulate_free(bike: Motorcycle, q0, qd0, t_end: float, *, g_star: float,
                  controls: Controls = NO_CONTROLS, dt_out: float = 0.01, road=None, **kw):
    """Run at constant g_star (m/s^2) and constant controls from (q0, qd0) for t_end s,
    on flat ground or over ``road`` (see :func:`forces.applied_loads`).

    Returns (t, q, qd) arrays, shapes (n,), (n, 10), (n, 10); keywords go to :func:`integrate`.
    """
    model = Model.build(bike, **({"baumgarte": kw.pop("baumgarte")} if "baumgarte" in kw else {}))
    t = output_times(0.0, t_end, dt_out)
    sol = integrate(model, np.asarray(q0, float), np.asarray(qd0, float), t,
                    Inputs(g_const=g_star, controls_const=controls, road=road), **kw)
    return sol.t, sol.y[:10].T, sol.y[10:].T


def simulate_handwritten(bike: Motorcycle, manoeuvre, *, dt_out: float = 0.01,
                         variant: str | None = None, v_at: str = "com", rtol: float = 1e-7,
                         atol: float = 1e-9, method: str = "RK45", road=None,
                         progress=None) -> InplaneResult:
    """Follow a manoeuvre's speed with the PD controller under its apparent gravity.

    ``variant``: a Fig. 9 design variant APPLIED here to ``bike`` (None: ``bike`` as given;
    same meaning as in ``simulate_exudyn`` and ``engines.simulate``: do not pass a bike that
    already carries it); ``v_at``: see
    :meth:`Drive.from_manoeuvre`. Starts from the trimmed state at the manoeuvre's initial
    speed (on flat ground: put a ``road`` feature after the start). Output every ``dt_out`` s;
    ``progress``: None or a callable of the simulated time (s), called as the run goes.
    """
    from moto_exu.inplane.parameters import variant as apply_variant  # noqa: PLC0415

    wall = time.perf_counter()
    if variant is not None:
        bike = apply_variant(bike, variant)
    model = Model.build(bike)
    drive = Drive.from_manoeuvre(bike, manoeuvre, v_at=v_at)
    ctrl = SpeedController.for_bike(bike)
    c0 = ctrl.controls(drive, drive.t0, 0.0, drive.u(drive.t0))
    q0, qd0, _ = trim(model, drive.g_star(drive.t0), drive.u(drive.t0), c0)
    inp = Inputs(drive, ctrl, x2_0=float(q0[3]), road=road)
    t = output_times(drive.t0, drive.t1, dt_out)
    sol = integrate(model, q0, qd0, t, inp, method=method, rtol=rtol, atol=atol,
                    progress=progress)
    meta = {"engine": "handwritten", "variant": variant or "reference", "method": method,
            "rtol": rtol, "atol": atol, "baumgarte": model.baumgarte, "nfev": int(sol.nfev),
            "bike": bike.identity(), "v_at": v_at}
    res = _collect(model, inp, sol.t, sol.y[:10].T, sol.y[10:].T)
    res.meta.update(meta, g_star_range=[float(res.g_star.min()), float(res.g_star.max())],
                    wall_time=time.perf_counter() - wall)
    return res


def _collect(model: Model, inp: Inputs, t, q, qd) -> InplaneResult:
    """Outputs of a run at the times t from states (x stored as x - x_ref)."""
    rows = []
    for k, tk in enumerate(t):
        ls = _loads(model.bike, inp, tk, q[k], qd[k])
        kin = ls.kin
        rows.append((kin.stroke_f, kin.stroke_r, kin.arm_angle, kin.pitch, ls.Nf, ls.Nr, ls.Sf,
                     ls.Sr, ls.Tc, ls.tau_f, ls.tau_r, qd[k, 3], inp.u_ref(tk), inp.g_star(tk),
                     float(np.max(np.abs(constraints(model.bike, q[k]))))))
    cols = ("stroke_f", "stroke_r", "arm_angle", "pitch", "Nf", "Nr", "Sf", "Sr", "Tc", "MFf",
            "MFr", "u", "u_target", "g_star", "constraint_error")
    data = np.array(rows)
    arrays = {"t": np.asarray(t, float),
              "s": np.array([inp.drive.s(tk) for tk in t]) if inp.drive else np.zeros(len(t))}
    arrays.update({name: data[:, i] for i, name in enumerate(cols)})
    arrays.update({name: np.array(q[:, i], dtype=float) for i, name in enumerate(Q_COLUMNS)})
    return InplaneResult(arrays, {})
