"""Exudyn multibody model of the in-plane dynamics (the default in-plane engine).

Four planar rigid bodies (``NodeRigidBody2D`` + ``ObjectRigidBody2D``, each node at the body's
centre of mass): 1 rear wheel, 2 frame+rider, 3 swingarm, 4 front wheel. Joints: revolute
frame-swingarm at the pivot P2, revolute swingarm-rear wheel at the axle G1, prismatic front
wheel on the fork axis (marker 0 the wheel centre, marker 1 the frame, rotation free): 12
coordinates, 5 constraints, 7 degrees of freedom, like the hand-written model's 10 - 3.

Every force law comes from :mod:`moto_exu.inplane.forces`; this module only decides how each
load enters Exudyn:

- fork and rear suspension: ``ObjectConnectorLinearSpringDamper`` along the fork axis and
  ``ObjectConnectorTorsionalSpringDamper`` about the pivot, with the parameter values of the
  shared law. Where the law is not linear (progressive spring, stops) the connector carries
  its tangent (numerical slope of the shared law, offset and preload reproducing the law's
  force) at the stroke extrapolated to the step's end;
- tyre radial load: ``ObjectConnectorCartesianSpringDamper`` (vertical stiffness and damping
  only) from the ground to each wheel centre, on while the law gives a load at the state
  extrapolated to the step's end; over a road its offset follows the road there;
- tyre longitudinal force and rolling-resistance couple: one ``ObjectGenericODE2`` on the two
  wheel nodes holding the shared law linearised each step in the wheels' positions and
  velocities (force vector, damping and stiffness matrices), so that the stiff slip
  dynamics stay implicit;
- brakes: ``ObjectConnectorTorsionalSpringDamper`` (zero stiffness) between the brake carrier
  and each wheel, with the shared law linearised in the relative spin;
- chain tension, aerodynamic force: force-plus-couple loads at the bodies' centres of mass,
  extrapolated linearly to the step's end; anti-dive: the fork connector's constant force;
- apparent gravity g*(t): ``LoadMassProportional`` on every body.

All per-step values are computed once per time step in a pre-step function (one call of
:func:`forces.applied_loads`); nothing Python runs inside Newton's iterations. Exudyn's
generalized-alpha enforces the equations at the step's end, so time signals and the speed
controller are evaluated there (the controller on the extrapolated state). What remains is
a second-order error in dt; ``docs/inplane-validation.md`` measures it against the
hand-written engine.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn import itemInterface as ei

from moto_exu.inplane import forces
from moto_exu.inplane.drive import Drive, Inputs, SpeedController, com_geometry
from moto_exu.inplane.forces import NO_CONTROLS, Controls, LoadSet
from moto_exu.inplane.handwritten import Model, configuration, constraints, trim
from moto_exu.inplane.result import Q_COLUMNS, InplaneResult, output_times
from moto_exu.params import Motorcycle

BODIES = (1, 2, 3, 4)  # rear wheel, frame+rider, swingarm, front wheel (node order)
EXPLICIT_LOADS = ("chain", "aero")  # applied as per-step force + couple at the CoM
TYRE_ITEMS = ("tyre_r", "tyre_f")  # the radial connectors, rear then front
FD_STROKE = 1e-7  # m, step of the numerical slope of the suspension laws
FD_RATE = 1e-6  # m/s or rad/s, step of the numerical derivatives of tyre and brake laws
FD_HEIGHT = 1e-7  # m, step of the tyre laws' derivative in the wheel height
TYRE_STEPS = np.array([FD_HEIGHT, FD_HEIGHT, FD_RATE, FD_RATE, FD_RATE])  # x y vx vy w
TYRE_DIAG = np.diag(TYRE_STEPS)


# ---------------------------------------------------------------- geometry and coordinates

def reference_configuration(bike: Motorcycle) -> np.ndarray:
    """Natural coordinates (forces.COORDS) of the model's reference configuration.

    Frame axes level (u2 = (1, 0)), both suspensions at full extension (zero strokes), rear
    axle at (0, R_r). It only fixes the nodes' reference coordinates; runs start elsewhere.
    """
    ip = bike.inplane
    al, z = ip.shock_alpha_ext, ip.fork_z_ext
    x1, y1 = 0.0, bike.gross.R_r
    x2, y2 = x1 + ip.l12 * math.cos(al), y1 + ip.l12 * math.sin(al)
    ce, se = math.cos(ip.axis_eps), math.sin(ip.axis_eps)
    x4, y4 = x2 + ip.axis_l * ce - z * se, y2 + ip.axis_l * se + z * ce
    return np.array([x1, y1, 0.0, x2, y2, 1.0, 0.0, x4, y4, 0.0])


def _frame_offset(bike: Motorcycle, c2: float, s2: float) -> tuple[float, float]:
    """World vector from P2 to the frame's CoM, m."""
    a, b = bike.inplane.com_a, bike.inplane.com_b
    return a * c2 - b * s2, a * s2 + b * c2


def _arm_angle_world(x1, y1, x2, y2) -> float:
    """Direction of P2 -> G1 in world axes, rad."""
    return math.atan2(y1 - y2, x1 - x2)


def body_coordinates(bike: Motorcycle, q, qd, arm_ref: float) -> tuple[np.ndarray, np.ndarray]:
    """Exudyn node coordinates (x, y, theta of each body's CoM, node order) and velocities.

    q, qd: natural coordinates and rates; arm_ref: world angle of P2 -> G1 at the reference
    configuration, rad (the swingarm node's zero rotation).
    """
    ip = bike.inplane
    x1, y1, th1, x2, y2, c2, s2, x4, y4, th4 = (float(v) for v in q)
    vx1, vy1, w1, vx2, vy2, dc2, ds2, vx4, vy4, w4 = (float(v) for v in qd)
    w2 = c2 * ds2 - s2 * dc2
    ox, oy = _frame_offset(bike, c2, s2)
    dx, dy, ddx, ddy = x1 - x2, y1 - y2, vx1 - vx2, vy1 - vy2
    w3 = (dx * ddy - dy * ddx) / (dx * dx + dy * dy)
    xi = ip.xi3
    pos = [x1, y1, th1, x2 + ox, y2 + oy, math.atan2(s2, c2),
           x2 + xi * dx, y2 + xi * dy, _arm_angle_world(x1, y1, x2, y2) - arm_ref, x4, y4, th4]
    vel = [vx1, vy1, w1, vx2 - w2 * oy, vy2 + w2 * ox, w2,
           vx2 + xi * ddx, vy2 + xi * ddy, w3, vx4, vy4, w4]
    return np.array(pos), np.array(vel)


def natural_coordinates(bike: Motorcycle, pos, vel) -> tuple[np.ndarray, np.ndarray]:
    """Natural coordinates and rates (forces.COORDS) from Exudyn node coordinates (absolute,
    node order) and velocities; inverse of :func:`body_coordinates` on the constraint set."""
    th2, w2 = float(pos[5]), float(vel[5])
    c2, s2 = math.cos(th2), math.sin(th2)
    ox, oy = _frame_offset(bike, c2, s2)
    q = np.array([pos[0], pos[1], pos[2], pos[3] - ox, pos[4] - oy, c2, s2,
                  pos[9], pos[10], pos[11]])
    qd = np.array([vel[0], vel[1], vel[2], vel[3] + w2 * oy, vel[4] - w2 * ox, -s2 * w2,
                   c2 * w2, vel[9], vel[10], vel[11]])
    return q, qd


def body_wrench(load: forces.BodyLoad, centre) -> tuple[float, float, float]:
    """A load as force (N) and moment (N m) about a body's centre of mass."""
    return load.force[0], load.force[1], load.torque_about(centre)


# ---------------------------------------------------------------- the Exudyn system

@dataclass
class ExudynModel:
    """An assembled Exudyn system with named handles (indices) of its items."""

    bike: Motorcycle
    SC: exu.SystemContainer
    mbs: exu.MainSystem
    nodes: dict[int, int]
    bodies: dict[int, int]
    ref_pos: np.ndarray  # (12,) node reference coordinates
    arm_ref: float  # rad, world angle of P2 -> G1 in the reference configuration
    items: dict[str, int] = field(default_factory=dict)
    loads: dict[str, int] = field(default_factory=dict)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Current absolute node coordinates and velocities (12,) each, node order."""
        sd = self.mbs.systemData
        return self.ref_pos + np.asarray(sd.GetODE2Coordinates()), \
            np.asarray(sd.GetODE2Coordinates_t())

    def natural_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Current natural coordinates and rates (forces.COORDS order)."""
        return natural_coordinates(self.bike, *self.state())

    def set_initial_state(self, q, qd) -> None:
        """Initial node coordinates and velocities from natural ones (also the current state)."""
        pos, vel = body_coordinates(self.bike, q, qd, self.arm_ref)
        sd = self.mbs.systemData
        for cfg in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
            sd.SetODE2Coordinates(pos - self.ref_pos, cfg)
            sd.SetODE2Coordinates_t(vel, cfg)


def _add_bodies(mbs, bike: Motorcycle, pos0: np.ndarray) -> tuple[dict, dict]:
    ip = bike.inplane
    props = {1: (ip.m1, ip.I1), 2: (ip.m2, ip.I2), 3: (ip.m3, ip.I3), 4: (ip.m4, ip.I4)}
    nodes, bodies = {}, {}
    for k, b in enumerate(BODIES):
        ref = [float(v) for v in pos0[3 * k:3 * k + 2]] + [0.0]
        nodes[b] = mbs.AddNode(ei.NodeRigidBody2D(referenceCoordinates=ref))
        m, inertia = props[b]
        bodies[b] = mbs.AddObject(ei.ObjectRigidBody2D(mass=m, inertia=inertia,
                                                       nodeNumber=nodes[b]))
    return nodes, bodies


def _marker(mbs, body: int, local=(0.0, 0.0)) -> int:
    return mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=body,
                                            localPosition=[float(local[0]), float(local[1]), 0.0]))


def _local(pos0: np.ndarray, k: int, point) -> tuple[float, float]:
    """Body-fixed coordinates of a world point in the reference configuration (all reference
    rotations are zero, so local = world offset from the CoM)."""
    return point[0] - pos0[3 * k], point[1] - pos0[3 * k + 1]


def _add_joints_and_suspensions(m: ExudynModel, q_ref: np.ndarray, pos0: np.ndarray) -> None:
    """Revolute joints at P2 and G1, prismatic fork, fork and rear spring-dampers."""
    mbs, ip, b = m.mbs, m.bike.inplane, m.bodies
    P2, G1 = (q_ref[3], q_ref[4]), (q_ref[0], q_ref[1])
    mk = {"frame_P2": _marker(mbs, b[2], _local(pos0, 1, P2)),
          "arm_P2": _marker(mbs, b[3], _local(pos0, 2, P2)),
          "arm_G1": _marker(mbs, b[3], _local(pos0, 2, G1)),
          "rear": _marker(mbs, b[1]), "front": _marker(mbs, b[4])}
    ce, se = math.cos(ip.axis_eps), math.sin(ip.axis_eps)
    foot = (P2[0] + ip.axis_l * ce, P2[1] + ip.axis_l * se)  # foot of P2's normal on the axis
    mk["frame_axis"] = _marker(mbs, b[2], _local(pos0, 1, foot))
    mk["frame_G4"] = _marker(mbs, b[2], _local(pos0, 1, (q_ref[7], q_ref[8])))
    m.items["pivot"] = mbs.AddObject(ei.ObjectJointRevolute2D(
        markerNumbers=[mk["frame_P2"], mk["arm_P2"]]))
    m.items["axle"] = mbs.AddObject(ei.ObjectJointRevolute2D(
        markerNumbers=[mk["arm_G1"], mk["rear"]]))
    m.items["fork_slide"] = mbs.AddObject(ei.ObjectJointPrismatic2D(
        markerNumbers=[mk["front"], mk["frame_axis"]], axisMarker0=[-se, ce, 0.0],
        normalMarker1=[ce, se, 0.0], constrainRotation=False))
    m.items["fork"] = mbs.AddObject(ei.ObjectConnectorLinearSpringDamper(
        markerNumbers=[mk["frame_axis"], mk["front"]], axisMarker0=[-se, ce, 0.0],
        stiffness=ip.fork_k, damping=ip.fork_c, offset=ip.fork_z_ext, force=ip.fork_preload))
    l2 = ip.l12 ** 2
    m.items["shock"] = mbs.AddObject(ei.ObjectConnectorTorsionalSpringDamper(
        markerNumbers=[mk["frame_P2"], mk["arm_P2"]], stiffness=ip.shock_k * l2,
        damping=ip.shock_c * l2, offset=0.0, torque=-ip.l12 * ip.shock_preload))
    for name, (carrier, wheel) in {"brake_f": (mk["frame_G4"], mk["front"]),
                                   "brake_r": (mk["arm_G1"], mk["rear"])}.items():
        m.items[name] = mbs.AddObject(ei.ObjectConnectorTorsionalSpringDamper(
            markerNumbers=[carrier, wheel], stiffness=0.0, damping=0.0))
    m.items.update({f"marker_{k}": v for k, v in mk.items()})


def _add_tyres_and_loads(m: ExudynModel) -> None:
    """Tyre radial connectors, the linearised tyre-force element, loads and g*."""
    mbs, bike = m.mbs, m.bike
    ip, gp = bike.inplane, bike.gross
    ground = mbs.AddObject(ei.ObjectGround(referencePosition=[0.0, 0.0, 0.0]))
    mg = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    for name, body, R, k, c in (("tyre_r", 1, gp.R_r, ip.tyre_k_r, ip.tyre_c_r),
                                ("tyre_f", 4, gp.R_f, ip.tyre_k_f, ip.tyre_c_f)):
        mw = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=m.bodies[body]))
        m.items[name] = mbs.AddObject(ei.ObjectConnectorCartesianSpringDamper(
            markerNumbers=[mg, mw], stiffness=[0.0, k, 0.0], damping=[0.0, c, 0.0],
            offset=[0.0, R, 0.0]))
    z6 = np.zeros((6, 6))
    m.items["tyre_slip"] = mbs.AddObject(ei.ObjectGenericODE2(
        nodeNumbers=[m.nodes[1], m.nodes[4]], massMatrix=z6, stiffnessMatrix=z6,
        dampingMatrix=z6, forceVector=np.zeros(6)))
    for b in BODIES:
        mm = mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=m.bodies[b]))
        m.loads[f"gravity_{b}"] = mbs.AddLoad(ei.LoadMassProportional(
            markerNumber=mm, loadVector=[0.0, -gp.g, 0.0]))
    for b in (1, 2):
        mc = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=m.bodies[b]))
        m.loads[f"force_{b}"] = mbs.AddLoad(ei.LoadForceVector(markerNumber=mc,
                                                               loadVector=[0.0, 0.0, 0.0]))
        m.loads[f"torque_{b}"] = mbs.AddLoad(ei.LoadTorqueVector(markerNumber=mc,
                                                                 loadVector=[0.0, 0.0, 0.0]))


def build_model(bike: Motorcycle) -> ExudynModel:
    """Assemble the four-body Exudyn model in its reference configuration."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    q_ref = reference_configuration(bike)
    arm_ref = _arm_angle_world(q_ref[0], q_ref[1], q_ref[3], q_ref[4])
    pos0, _ = body_coordinates(bike, q_ref, np.zeros(10), arm_ref)
    nodes, bodies = _add_bodies(mbs, bike, pos0)
    m = ExudynModel(bike, SC, mbs, nodes, bodies, pos0, arm_ref)
    _add_joints_and_suspensions(m, q_ref, pos0)
    _add_tyres_and_loads(m)
    mbs.Assemble()
    return m


def degrees_of_freedom(m: ExudynModel) -> int:
    """Numerical degree of freedom of the assembled system (Exudyn's rank test)."""
    return int(m.mbs.ComputeSystemDegreeOfFreedom()["degreeOfFreedom"])


# ---------------------------------------------------------------- inputs and per-step update

def _elastic_tangent(stroke: float, k, preload, travel, k_stop, prog) -> tuple[float, float]:
    """(force, slope) of the shared suspension law without damping, N and N/m."""
    s = np.array([stroke, stroke - FD_STROKE, stroke + FD_STROKE])
    f = forces.suspension_force(s, 0.0, k, 0.0, preload, travel, k_stop, prog)
    return float(f[0]), float((f[2] - f[1]) / (2.0 * FD_STROKE))


def _is_linear(stroke: float, travel: float, prog: float) -> bool:
    """True where the shared suspension law is exactly the connector's linear law."""
    return prog == 0.0 and FD_STROKE < stroke < travel - FD_STROKE


@dataclass(frozen=True)
class _TyreConstants:
    """Tyre-law constants: arrays repeated for the five perturbed evaluations of each wheel
    (rear first), and per-wheel Python floats for the per-step scalar calls."""

    R: np.ndarray
    k: np.ndarray
    c: np.ndarray
    R_list: tuple[float, float]  # rolling radii (rear, front), m
    k_list: tuple[float, float]  # radial stiffness, N/m
    c_list: tuple[float, float]  # radial damping, N s/m
    band: float  # m, deflection over which the radial damping builds up

    @classmethod
    def of(cls, bike: Motorcycle) -> _TyreConstants:
        ip, gp = bike.inplane, bike.gross
        R, k, c = (gp.R_r, gp.R_f), (ip.tyre_k_r, ip.tyre_k_f), (ip.tyre_c_r, ip.tyre_c_f)
        return cls(np.repeat(R, 5), np.repeat(k, 5), np.repeat(c, 5), R, k, c,
                   ip.tyre_damping_band)


def _ground(road, x: float) -> tuple[float, float]:
    """Road height (m) and slope (1) at x; flat ground without a road."""
    return (0.0, 0.0) if road is None else (road.height(x), road.slope(x))


def _tyre_jacobians(bike: Motorcycle, tc: _TyreConstants, base: np.ndarray, pos, vel,
                    road) -> np.ndarray:
    """Derivatives of the shared tyre laws' longitudinal force S (N) and rolling couple M
    (N m) of both wheels in (x, y, vx, vy, omega), by one-sided differences from ``base``
    ((2, 2): S and M of rear and front at the current state). Returns (2, 2, 5)."""
    ip, gp = bike.inplane, bike.gross
    state = np.array([[pos[0], pos[1], vel[0], vel[1], vel[2]],
                      [pos[9], pos[10], vel[9], vel[10], vel[11]]])
    X = (state[:, None, :] + TYRE_DIAG).reshape(10, 5)
    h = np.zeros(10)
    dh = np.zeros(10)
    if road is not None:
        for i in range(10):
            h[i], dh[i] = _ground(road, X[i, 0])
    N = forces.tyre_normal_force(tc.R - X[:, 1] + h, dh * X[:, 2] - X[:, 3], tc.k, tc.c,
                                 tc.band)
    kappa = forces.longitudinal_slip(X[:, 2], X[:, 4], tc.R, ip.v_reg)
    S = forces.longitudinal_force(kappa, N, ip.mf_B, ip.mf_C, gp.fa, ip.mf_E)
    M = forces.rolling_resistance_torque(N, X[:, 4], tc.R, gp.f_roll, ip.v_reg)
    SM = np.array([S.reshape(2, 5), M.reshape(2, 5)]).transpose(1, 0, 2)
    return (SM - base[:, :, None]) / TYRE_STEPS


class StepUpdater:
    """Pre-step function: evaluates the shared loads once per step and writes them into the
    Exudyn items; records the outputs on the grid t0 + k dt_out.

    Each step's size is read from the solver (``solver`` given; else ``dt``): a step Exudyn
    repeats with a smaller size (after a failed Newton iteration) calls the pre-step again
    with the same start state, and the steps after it are shorter. Output times between
    step ends (dt not dividing dt_out, or shortened steps) take the cubic Hermite
    interpolant of the node coordinates and velocities (fourth order), evaluated through
    the shared laws.
    """

    def __init__(self, model: ExudynModel, inputs: Inputs, dt: float, dt_out: float,
                 jacobian_every: int = 1, t0: float = 0.0, solver=None):
        self.m, self.inp, self.dt, self.dt_out, self.t0 = model, inputs, dt, dt_out, t0
        self.solver = solver  # Exudyn dynamic solver (current step size), None: fixed dt
        self.jac_every, self.steps, self.dSM = jacobian_every, 0, None
        self.n_out = 0  # outputs written so far (next output time t0 + n_out dt_out)
        self.rows: list[tuple] = []
        self.states: list[tuple[np.ndarray, np.ndarray]] = []
        self.qrows: list[tuple[float, ...]] = []
        self._last = {}  # last values written, to skip unchanged writes
        self.tyre = _TyreConstants.of(model.bike)
        # tyre element: K, D, f of the wheel nodes (x, y, theta) x 2
        self.K, self.D, self.f = np.zeros((6, 6)), np.zeros((6, 6)), np.zeros(6)
        self.ref = model.ref_pos.tolist()
        self._start = None  # (t, pos, vel) at the current step's start
        self.stats: dict[str, int] = {}
        self.progress = None  # None or a callable of the simulated time, s (per output)
        # explicit loads at the previous and the current step start: (t, aero, chain per N)
        self._explicit_hist = (None, None)

    def step_size(self) -> float:
        """Size of the step being taken, s."""
        return self.solver.it.currentStepSize if self.solver is not None else self.dt

    def __call__(self, mbs, t: float) -> bool:
        """Exudyn pre-step hook. Exudyn passes the step's end time t (s) while the state is
        still the one at the step's start t - h."""
        h = self.step_size()
        self.update(t - h, h)
        return True

    def update(self, t: float, h: float | None = None, record: bool = True,
               advance: bool = True) -> LoadSet:
        """Write all per-step values for the step [t, t + h] (h: default ``dt``); returns the
        loads used. ``record``: write the outputs due up to t; ``advance``: t starts a new
        step (False for an evaluation that is not a step, like the one before the run).

        Exudyn's generalized-alpha enforces the equations at the step's end, so time signals
        (g*, controls) are taken at t + h, the controller seeing the pivot's position and
        speed extrapolated to t + h with its current speed and acceleration; state-dependent
        loads are linearised about the state at t.
        """
        m = self.m
        h = self.dt if h is None else h
        pos, vel = m.state()
        q, qd = natural_coordinates(m.bike, pos, vel)
        acc = np.asarray(m.mbs.systemData.GetODE2Coordinates_tt())
        a2 = self._pivot_acceleration(pos, vel, acc)
        q_end = q + qd * h  # the guard's geometry at the step's end (slow: first order)
        c = self.inp.controls(t + h, q[3] + (qd[3] + 0.5 * a2 * h) * h, qd[3] + a2 * h,
                              com_geometry(m.bike, q_end))
        ls = forces.applied_loads(m.bike, q, qd, c, self.inp.g_star(t + h), road=self.inp.road)
        new_step = advance and (self._start is None or t > self._start[0] + 1e-12)
        if record and new_step:
            self._record_until(t, pos, vel, q, qd, ls)
        if new_step:
            self._start = (t, pos, vel)
        self._gravity(self.inp.g_star(t + h))
        self._explicit(ls, pos, t, h, new_step)
        self._suspensions(ls, h)
        self._brakes(c, vel)
        self._tyres(ls, pos, vel, acc, h)
        return ls

    def finish(self, t: float) -> None:
        """Write the outputs due up to the run's end time t (s) from the final state."""
        pos, vel = self.m.state()
        q, qd = natural_coordinates(self.m.bike, pos, vel)
        self._record_until(t, pos, vel, q, qd, None)

    def _record_until(self, t: float, pos, vel, q, qd, ls: LoadSet | None) -> None:
        """Outputs at the grid times in (previous step start, t]: the state itself at t, the
        cubic Hermite interpolant of the node coordinates between the two step starts. A step
        end within eps of a grid time (rounding of the solver's time) counts as that time."""
        eps = 1e-6 * self.dt
        while (t_o := self.t0 + self.dt_out * self.n_out) <= t + eps:
            if abs(t_o - t) <= eps or self._start is None:
                self.record(t_o, q, qd, ls)
            else:
                self.record(t_o, *natural_coordinates(self.m.bike,
                                                       *self._hermite(t_o, t, pos, vel)))
            self.n_out += 1
            if self.progress is not None:
                self.progress(t_o)

    def _hermite(self, t_o: float, t1: float, p1, v1) -> tuple[np.ndarray, np.ndarray]:
        """Node coordinates and velocities at t_o between the step start and (t1, p1, v1)."""
        t0, p0, v0 = self._start
        h = t1 - t0
        s = (t_o - t0) / h
        h00, h10, h01, h11 = (2 * s ** 3 - 3 * s ** 2 + 1, s ** 3 - 2 * s ** 2 + s,
                              -2 * s ** 3 + 3 * s ** 2, s ** 3 - s ** 2)
        d00, d10, d01, d11 = (6 * s ** 2 - 6 * s, 3 * s ** 2 - 4 * s + 1,
                              -6 * s ** 2 + 6 * s, 3 * s ** 2 - 2 * s)
        pos = h00 * p0 + h10 * h * v0 + h01 * p1 + h11 * h * v1
        vel = (d00 * p0 + d01 * p1) / h + d10 * v0 + d11 * v1
        return pos, vel

    def _pivot_acceleration(self, pos, vel, acc) -> float:
        """Forward acceleration of the pivot P2, m/s^2, from the frame node's accelerations."""
        ox, oy = _frame_offset(self.m.bike, math.cos(pos[5]), math.sin(pos[5]))
        return float(acc[3] + acc[5] * oy + vel[5] ** 2 * ox)

    def _set(self, key, kind: str, index: int, name: str, value) -> None:
        """Write an item parameter unless it is unchanged."""
        if self._last.get(key) == value:
            return
        self._last[key] = value
        if kind == "load":
            self.m.mbs.SetLoadParameter(index, name, value)
        else:
            self.m.mbs.SetObjectParameter(index, name, value)

    def _gravity(self, g_star: float) -> None:
        for b in BODIES:
            self._set(("g", b), "load", self.m.loads[f"gravity_{b}"], "loadVector",
                      [0.0, -g_star, 0.0])

    def _explicit(self, ls: LoadSet, pos, t: float, h: float, new_step: bool) -> None:
        """Chain and aerodynamic loads as force + couple at the CoMs of bodies 1 and 2.

        Both are evaluated at the step's start t; to stand for the step's end t + h they are
        extrapolated linearly from the previous step's start (second order): the aerodynamic
        wrench itself, the chain's wrench per newton of tension (its geometry) times the
        tension for this step. The first step, and a step after the chain went slack,
        use the current values.
        """
        aero, chain = [0.0] * 6, [0.0] * 6  # (Fx, Fy, Mz) of body 1 then body 2
        for ld in ls.loads:
            if ld.name not in EXPLICIT_LOADS:
                continue
            j = 3 * (ld.body - 1)
            (fx, fy), (px, py) = ld.force, ld.point
            mz = (px - pos[j]) * fy - (py - pos[j + 1]) * fx + ld.torque
            acc = aero if ld.name == "aero" else chain
            acc[j], acc[j + 1], acc[j + 2] = acc[j] + fx, acc[j + 1] + fy, acc[j + 2] + mz
        unit = [c / ls.Tc for c in chain] if ls.Tc > 0.0 else None
        prev, cur = self._explicit_hist
        if new_step:
            prev = cur
            self._explicit_hist = (prev, (t, aero, unit))
        if prev is not None and t > prev[0]:
            r = h / (t - prev[0])
            aero = [a + r * (a - b) for a, b in zip(aero, prev[1], strict=True)]
            if unit is not None and prev[2] is not None:
                chain = [ls.Tc * (a + r * (a - b)) for a, b in zip(unit, prev[2], strict=True)]
        w = [a + b for a, b in zip(aero, chain, strict=True)]
        mbs, loads = self.m.mbs, self.m.loads
        for b, j in ((1, 0), (2, 3)):
            mbs.SetLoadParameter(loads[f"force_{b}"], "loadVector", [w[j], w[j + 1], 0.0])
            mbs.SetLoadParameter(loads[f"torque_{b}"], "loadVector", [0.0, 0.0, w[j + 2]])

    def _suspensions(self, ls: LoadSet, h: float) -> None:
        """Fork and rear connectors: the law's own linear parameters where it is linear over
        the step, else its tangent at the stroke extrapolated to the step's end (so that a
        stop reached within the step acts at the step's end)."""
        ip, kin, items = self.m.bike.inplane, ls.kin, self.m.items
        sf, sf_end = kin.stroke_f, kin.stroke_f + kin.stroke_rate_f * h
        if _is_linear(sf, ip.fork_travel, 0.0) and _is_linear(sf_end, ip.fork_travel, 0.0):
            params = (ip.fork_k, ip.fork_z_ext, ip.fork_preload + ls.F_anti_dive)
        else:
            f, k = _elastic_tangent(sf_end, ip.fork_k, ip.fork_preload, ip.fork_travel,
                                    ip.fork_k_stop, 0.0)
            params = (k, sf_end + ip.fork_z_ext, f + ls.F_anti_dive)
        for name, v in zip(("stiffness", "offset", "force"), params, strict=True):
            self._set(("fork", name), "obj", items["fork"], name, v)
        l12, prog = ip.l12, ip.shock_prog
        sr, sr_end = kin.stroke_r, kin.stroke_r + kin.stroke_rate_r * h
        if _is_linear(sr, ip.shock_travel, prog) and _is_linear(sr_end, ip.shock_travel, prog):
            params = (ip.shock_k * l12 ** 2, 0.0, -l12 * ip.shock_preload)
        else:
            f, k = _elastic_tangent(sr_end, ip.shock_k, ip.shock_preload, ip.shock_travel,
                                    ip.shock_k_stop, prog)
            params = (k * l12 ** 2, -sr_end / l12, -l12 * f)
        for name, v in zip(("stiffness", "offset", "torque"), params, strict=True):
            self._set(("shock", name), "obj", items["shock"], name, v)

    def _brakes(self, c: Controls, vel) -> None:
        gp, ip = self.m.bike.gross, self.m.bike.inplane
        for name, demand, w_rel, R in (("brake_f", c.MFf, vel[11] - vel[5], gp.R_f),
                                       ("brake_r", c.MFr, vel[2] - vel[8], gp.R_r)):
            item = self.m.items[name]
            if demand == 0.0 and self._last.get((name, "t")) == 0.0:
                continue
            w = np.array([w_rel, w_rel + FD_RATE])
            tau = forces.brake_torque(demand, w, R, ip.v_reg)
            d = -float(tau[1] - tau[0]) / FD_RATE
            self._set((name, "d"), "obj", item, "damping", d)
            self._set((name, "v"), "obj", item, "velocityOffset", float(w_rel) if d else 0.0)
            self._set((name, "t"), "obj", item, "torque", -float(tau[0]))

    def _tyres(self, ls: LoadSet, pos, vel, acc, dt: float) -> None:
        m, tc, road = self.m, self.tyre, self.inp.road
        Mr, Mf = (ld.torque for ld in ls.loads if ld.name in ("tyre_r", "tyre_f"))
        base = ((ls.Sr, Mr), (ls.Sf, Mf))
        if self.dSM is None or self.steps % self.jac_every == 0:
            self.dSM = _tyre_jacobians(m.bike, tc, np.array(base), pos, vel, road).tolist()
        self.steps += 1
        dSM = self.dSM
        p, v, a, ref = pos.tolist(), vel.tolist(), acc.tolist(), self.ref
        K, D, f = self.K, self.D, self.f
        for j, k in ((0, 0), (1, 9)):
            # generalised force on the wheel's (x, y, theta): (S, 0, R S + M); rows x and
            # theta differentiated in (x, y) and (vx, vy, w): K = -dF/dq, D = -dF/dv
            R, (S0, M0), (dS, dM) = tc.R_list[j], base[j], dSM[j]
            dT = [R * u + w for u, w in zip(dS, dM, strict=True)]
            z = (p[k] - ref[k], p[k + 1] - ref[k + 1], v[k], v[k + 1], v[k + 2])
            i = 3 * j
            K[i, i], K[i, i + 1], K[i + 2, i], K[i + 2, i + 1] = -dS[0], -dS[1], -dT[0], -dT[1]
            D[i, i], D[i, i + 1], D[i, i + 2] = -dS[2], -dS[3], -dS[4]
            D[i + 2, i], D[i + 2, i + 1], D[i + 2, i + 2] = -dT[2], -dT[3], -dT[4]
            f[i] = S0 - sum(u * w for u, w in zip(dS, z, strict=True))
            f[i + 2] = R * S0 + M0 - sum(u * w for u, w in zip(dT, z, strict=True))
            # radial connector on while the shared law gives a load at the state extrapolated
            # to the step's end, with the law's damping there; over a road its offset follows
            # the road there
            vx, vy = v[k] + a[k] * dt, v[k + 1] + a[k + 1] * dt
            xe = p[k] + (v[k] + 0.5 * a[k] * dt) * dt
            ye = p[k + 1] + (v[k + 1] + 0.5 * a[k + 1] * dt) * dt
            h, dh = _ground(road, xe)
            d_end, c = R - ye + h, tc.c_list[j]
            on = forces.tyre_normal_force(d_end, dh * vx - vy, tc.k_list[j], c, tc.band) > 0.0
            name = TYRE_ITEMS[j]
            self._set((name, "on"), "obj", m.items[name], "activeConnector", on)
            c_end = forces.tyre_damping(d_end, c, tc.band)
            if on:
                self._set((name, "c"), "obj", m.items[name], "damping", [0.0, c_end, 0.0])
            if road is not None:
                self._set((name, "off"), "obj", m.items[name], "offset", [0.0, R + h, 0.0])
                f[i + 1] = c_end * dh * vx if on else 0.0
        item = m.items["tyre_slip"]
        m.mbs.SetObjectParameter(item, "stiffnessMatrix", K)
        m.mbs.SetObjectParameter(item, "dampingMatrix", D)
        m.mbs.SetObjectParameter(item, "forceVector", f)

    def record(self, t: float, q, qd, ls: LoadSet | None = None) -> None:
        """Store the outputs at time t (s) from the natural state (controls and g* at t).

        ``ls``: the step's loads at this state (controls at t + dt), if at hand: then only
        the control-dependent outputs (chain tension, brake couples) are re-evaluated with
        the controls at t, through the same laws.
        """
        inp, bike = self.inp, self.m.bike
        c = inp.controls(t, q[3], qd[3], com_geometry(bike, q))
        if ls is None:
            ls = forces.applied_loads(bike, q, qd, c, inp.g_star(t), road=inp.road)
        kin, gp, v_reg = ls.kin, bike.gross, bike.inplane.v_reg
        tau_f = float(forces.brake_torque(c.MFf, kin.omega4 - kin.omega2, gp.R_f, v_reg))
        tau_r = float(forces.brake_torque(c.MFr, kin.omega1 - kin.omega3, gp.R_r, v_reg))
        self.states.append((np.array(q), np.array(qd)))
        self.rows.append((t, inp.arc(t), kin.stroke_f, kin.stroke_r, kin.arm_angle,
                          kin.pitch, ls.Nf, ls.Nr, ls.Sf, ls.Sr, c.Tc, tau_f, tau_r,
                          qd[3], inp.u_ref(t), inp.g_star(t),
                          float(np.max(np.abs(constraints(bike, q))))))
        xr = inp.drive.x_ref(t) if inp.drive else 0.0  # stored x relative to x_ref (result.py)
        self.qrows.append(tuple(float(v) - (xr if i in (0, 3, 7) else 0.0)
                                for i, v in enumerate(q)))


OUTPUTS = ("t", "s", "stroke_f", "stroke_r", "arm_angle", "pitch", "Nf", "Nr", "Sf", "Sr", "Tc",
           "MFf", "MFr", "u", "u_target", "g_star", "constraint_error")




# ---------------------------------------------------------------- checks at one state

def shared_body_forces(bike: Motorcycle, ls: LoadSet, pos) -> np.ndarray:
    """Generalised forces (12,) on the Exudyn node coordinates from the shared loads ``ls``
    (force and moment about each body's CoM at node positions ``pos``), gravity included."""
    Q = np.zeros(12)
    for ld in ls.loads:
        k = BODIES.index(ld.body)
        Q[3 * k:3 * k + 3] += body_wrench(ld, (pos[3 * k], pos[3 * k + 1]))
    return Q


def exudyn_body_forces(m: ExudynModel, q, qd, inputs: Inputs, t: float = 0.0,
                       q_eval=None, qd_eval=None) -> np.ndarray:
    """Exudyn's applied generalised forces (ODE2 right-hand side without constraint
    reactions, 12,) at the natural state (q_eval, qd_eval) after the per-step update at
    (q, qd) and time t (s); q_eval defaults to q (the linearisation point itself)."""
    upd = StepUpdater(m, inputs, 0.0, 1.0)
    m.set_initial_state(q, qd)
    upd.update(t, record=False)
    sim = exu.SimulationSettings()
    sim.staticSolver.verboseMode = 0
    solver = exu.MainSolverStatic()
    solver.InitializeSolver(m.mbs, sim)
    m.set_initial_state(q if q_eval is None else q_eval, qd if qd_eval is None else qd_eval)
    solver.ComputeODE2RHS(m.mbs)
    rhs = np.array(solver.GetSystemResidual())[:12]
    solver.FinalizeSolver(m.mbs, sim)
    return rhs


# ---------------------------------------------------------------- statics

def _lock_rigid_motion(m: ExudynModel) -> None:
    """Fix the rear axle's x and both wheels' spin (the three motions without stiffness at
    rest) with coordinate constraints to the ground, for the static solver."""
    mbs = m.mbs
    ground = mbs.AddNode(ei.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    mg = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    for body, coord in ((1, 0), (1, 2), (4, 2)):
        mc = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=m.nodes[body], coordinate=coord))
        mbs.AddObject(ei.ObjectConnectorCoordinate(markerNumbers=[mg, mc]))
    mbs.Assemble()


def static_equilibrium_exudyn(bike: Motorcycle, g_star: float, *, sweeps: int = 8,
                              tol: float = 1e-12) -> np.ndarray:
    """Configuration q (natural coordinates) at rest under constant apparent gravity g_star
    (m/s^2), by Exudyn's static solver.

    The rear axle's x and the wheel spins are locked; both tyres are in contact. Nonlinear
    suspension laws enter through their tangents, so the solve is repeated with the tangents
    refreshed until the strokes change by less than ``tol`` (m).
    """
    ip = bike.inplane
    m = build_model(bike)
    _lock_rigid_motion(m)
    q = configuration(bike, 0.0, bike.gross.R_r + ip.l12 * math.sin(ip.shock_alpha_ext), 0.0,
                      ip.shock_alpha_ext - 0.25 * ip.shock_travel / ip.l12,
                      ip.fork_z_ext + 0.25 * ip.fork_travel)
    upd = StepUpdater(m, Inputs(g_const=g_star), 0.0, 1.0)
    sim = exu.SimulationSettings()
    sim.staticSolver.verboseMode = 0
    sim.solution.file.write = False
    last = None
    for _ in range(sweeps):
        m.set_initial_state(q, np.zeros(10))
        ls = upd.update(0.0, record=False)
        for name in ("tyre_r", "tyre_f"):
            m.mbs.SetObjectParameter(m.items[name], "activeConnector", True)
        if not m.mbs.SolveStatic(sim):
            raise RuntimeError("Exudyn static solver failed")
        q, _ = m.natural_state()
        strokes = np.array([ls.kin.stroke_f, ls.kin.stroke_r])
        if last is not None and np.max(np.abs(strokes - last)) < tol:
            break
        last = strokes
    return q


# ---------------------------------------------------------------- running

@dataclass(frozen=True)
class SolverOptions:
    """Numerical settings of the Exudyn run (not physics).

    The default step, 1/1200 s, is the one that meets the validation tolerances against the
    hand-written engine over the whole simple-circuit lap, tyre lifts, touchdowns and
    suspension stops included, with a margin of at least 1.6 (docs/inplane-validation.md: the
    error is second order in dt; 2.5 ms suffices on flat ground without such events).
    """

    dt: float = 1.0 / 1200.0  # s, fixed time step
    spectral_radius: float = 0.9  # generalized-alpha numerical damping at infinite frequency
    newton_rtol: float = 1e-8  # Newton relative tolerance
    dt_out: float = 0.01  # s, output interval
    jacobian_every: int = 1  # steps between refreshes of the tyre laws' derivatives


def _simulation_settings(opt: SolverOptions, t0: float, t1: float) -> exu.SimulationSettings:
    sim = exu.SimulationSettings()
    ti = sim.timeIntegration
    ti.startTime, ti.endTime = t0, t1
    ti.numberOfSteps = max(int(round((t1 - t0) / opt.dt)), 1)
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = opt.spectral_radius
    ti.newton.relativeTolerance = opt.newton_rtol
    ti.newton.useModifiedNewton = True
    ti.newton.modifiedNewtonJacUpdatePerStep = True
    sim.solution.file.write = False
    sim.solution.sensors.writePeriod = t1 - t0
    sim.show.statistics = False
    sim.show.computationTime = False
    sim.timeIntegration.stepInformation = 0
    return sim


def run(model: ExudynModel, q0, qd0, inputs: Inputs, t0: float, t1: float,
        opt: SolverOptions = SolverOptions(), progress=None) -> StepUpdater:
    """Integrate from the natural state (q0, qd0) at t0 to t1 (s); returns the updater holding
    the recorded outputs (rows and natural states every ``opt.dt_out``) and step counts.
    ``progress``: None or a callable of the simulated time (s), called at every output."""
    solver = exu.MainSolverImplicitSecondOrder()
    upd = StepUpdater(model, inputs, opt.dt, opt.dt_out, opt.jacobian_every, t0, solver)
    upd.progress = progress
    model.set_initial_state(q0, qd0)
    upd.update(t0, record=False, advance=False)  # initial accelerations see the loads at t0
    model.mbs.SetPreStepUserFunction(upd)
    try:
        ok = solver.SolveSystem(model.mbs, _simulation_settings(opt, t0, t1))
    except exu.SolverError as exc:  # Exudyn raises on a failed step
        ok = False
        reason = str(exc)
    else:
        reason = "solver returned False"
    if not ok:
        t_fail = upd.rows[-1][0] if upd.rows else t0
        raise RuntimeError(f"Exudyn time integration failed near t = {t_fail:.4f} s "
                           f"(dt = {opt.dt} s): {reason}")
    upd.finish(t1)
    upd.stats = {"steps": int(solver.it.currentStepIndex),
                 "newton_iterations": int(solver.it.newtonStepsCount)}
    return upd


def _result(upd: StepUpdater, meta: dict) -> InplaneResult:
    data, qd = np.array(upd.rows), np.array(upd.qrows)
    arrays = {name: data[:, i] for i, name in enumerate(OUTPUTS)}
    arrays.update({name: qd[:, i] for i, name in enumerate(Q_COLUMNS)})
    return InplaneResult(arrays, meta)


def simulate_free_exudyn(bike: Motorcycle, q0, qd0, t_end: float, *, g_star: float,
                         controls: Controls = NO_CONTROLS, road=None,
                         opt: SolverOptions = SolverOptions()):
    """Run at constant g_star (m/s^2) and constant controls from (q0, qd0) for t_end s, on
    flat ground or over ``road`` (see :func:`forces.applied_loads`).

    Same contract as :func:`moto_exu.inplane.handwritten.simulate_free`: returns (t, q, qd)
    arrays of shapes (n,), (n, 10), (n, 10) every ``opt.dt_out``.
    """
    upd = run(build_model(bike), q0, qd0,
              Inputs(g_const=g_star, controls_const=controls, road=road), 0.0, t_end, opt)
    t = np.array([r[0] for r in upd.rows])
    return t, np.array([s[0] for s in upd.states]), np.array([s[1] for s in upd.states])


def simulate_exudyn(bike: Motorcycle, manoeuvre, *, dt: float = SolverOptions.dt,
                    variant: str | None = None, v_at: str = "com", road=None,
                    opt: SolverOptions | None = None, progress=None) -> InplaneResult:
    """Follow a manoeuvre's speed with the PD controller under its apparent gravity (Exudyn).

    Same inputs, initial state (the hand-written engine's trim at the initial speed) and
    output columns as :func:`moto_exu.inplane.handwritten.simulate_handwritten`. ``variant``:
    a Fig. 9 design variant APPLIED here to ``bike`` (None: use ``bike`` as given; do not pass
    a bike that already carries it: "pinion-down" would be applied twice); dt: time step,
    s (ignored if ``opt`` is given); road: None (flat) or a road profile as in
    :func:`forces.applied_loads`, at absolute x (the run starts with the rear axle near 0);
    progress: None or a callable of the simulated time (s), called at every output.
    """
    from moto_exu.inplane.parameters import variant as apply_variant  # noqa: PLC0415

    wall = time.perf_counter()
    if variant is not None:
        bike = apply_variant(bike, variant)
    opt = opt or SolverOptions(dt=dt)
    drive = Drive.from_manoeuvre(bike, manoeuvre, v_at=v_at)
    ctrl = SpeedController.for_bike(bike)
    c0 = ctrl.controls(drive, drive.t0, 0.0, drive.u(drive.t0))
    q0, qd0, _ = trim(Model.build(bike), drive.g_star(drive.t0), drive.u(drive.t0), c0)
    inputs = Inputs(drive, ctrl, x2_0=float(q0[3]), road=road)
    t_end = float(output_times(drive.t0, drive.t1, opt.dt_out)[-1])
    upd = run(build_model(bike), q0, qd0, inputs, drive.t0, t_end, opt, progress)
    meta = {"engine": "exudyn", "variant": variant or "reference", "dt": opt.dt,
            **upd.stats,
            "spectral_radius": opt.spectral_radius, "newton_rtol": opt.newton_rtol,
            "bike": bike.identity(), "v_at": v_at, "exudyn": exu.__version__}
    res = _result(upd, meta)
    res.meta["wall_time"] = time.perf_counter() - wall
    return res
