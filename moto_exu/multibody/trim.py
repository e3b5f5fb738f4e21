"""Steady turns of the multibody engine on tyres, with the steering and drive torques that
hold them (docs/rider.md, "Steady turns"): the rider's feed-forward and reference, and the
operating points of the stability along a lap.

One interface, :func:`steady_turn`, for the two contact kinds that carry tyre forces
(:func:`turn_kind`): the tyre force element on rigid frames (Sharp 1971; unknowns in the
benchmark's coordinates) and elastic toroidal tyres (the reference motorcycle; every node's
coordinates). Ideal rolling contacts have their own trim (:mod:`moto_exu.multibody.turn`:
there the yaw rate is kinematic and no drive is needed). ``speed`` here is the whole centre
of mass's ground speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import exudyn as exu
import numpy as np
from exudyn.rigidBodyUtilities import (
    RotationMatrix2RotXYZ,
    RotXYZ2G,
    RotXYZ2G_t,
    RotXYZ2RotationMatrix,
)
from scipy.optimize import root

from moto_exu.multibody import configuration as conf
from moto_exu.multibody import contact
from moto_exu.multibody.engine import BODIES, BikeModel, State, straight_running, strokes
from moto_exu.multibody.equations import (
    ALONG_MOTION,
    Equations,
    directional,
    velocity_rows,
    with_q,
)
from moto_exu.multibody.equilibrium import straight_running_equilibrium
from moto_exu.multibody.senses import WHEELS, body_masses, read_state, tyre_states, wrap
from moto_exu.multibody.turn import TrimError

TRIM_TOL = 1e-8  # 1/s^2, m/s^2, m, 1 (force per unit load): residual of a steady turn
FREE_ITERATIONS = 40  # Gauss-Newton steps of a steady turn on elastic tyres
FREE_TOL = 1e-2 * TRIM_TOL  # their stop: a hundredth of the tolerance (rounding: ~1e-11)
FREE_STEP = 1e-8  # m, rad, rad/s, 1: forward differences (inside the tyres' sag)
CONTINUATION = 4  # halvings of the step in roll from the neighbouring turns
LEANED = 1e-6  # rad: a neighbouring turn leaned less is straight running (no roll to scale)
BRAKED_RATE = 0.01  # 1/s per unit of the braked turn's eps unknown
BRAKE_HALVINGS = 3  # a braked turn not found from the start: continued from 1/8 of the brake
UP = np.array([1.0, 0.0, 0.0])  # engine axes: x up, y forward, z left


def _about_up(rate: float, r: np.ndarray) -> np.ndarray:
    """``rate UP x r``: the velocity (m/s) at ``r`` (m) of a turn at ``rate`` (rad/s) about
    the engine's up axis (np.cross costs ten times more on one 3-vector)."""
    return rate * np.array([0.0, -r[2], r[1]])


@dataclass(frozen=True)
class Trim:
    """A steady turn of the engine (layout signs: right positive), as the rider reads it.
    ``speed`` is the whole centre of mass's ground speed."""

    speed: float  # m/s
    roll: float  # rad
    steer: float  # rad
    sideslip: float  # rad, the centre of mass's velocity right of the rear frame's heading
    yaw_rate: float  # rad/s, > 0 turning right
    steer_torque: float  # N m
    drive_torque: float  # N m, what holds the speed against cornering drag and losses
    state: State
    senses: np.ndarray  # the rider's senses against the turn's own circle (offsets zero)
    residual: float  # largest equation residual left (scaled to units, docs/rider.md)
    unknowns: np.ndarray  # the solver's unknowns (a first guess for a neighbouring turn)
    brake_front: float = 0.0  # N m, the front brake torque of a braked turn
    deceleration: float = 0.0  # m/s^2, the centre of mass's, of a braked turn

    @property
    def curvature(self) -> float:
        """Curvature of the centre of mass's ground path, 1/m, > 0 turning right."""
        return self.yaw_rate / self.speed


def turn_kind(model: BikeModel) -> str:
    """How the model's steady turns are found: ``"tyre"`` (knife-edge wheels with the tyre
    force element on rigid frames) or ``"elastic"`` (both wheels elastic); TrimError
    otherwise or without the steer and drive inputs."""
    layout = model.layout
    for name in ("steer_torque", "drive_torque"):
        if name not in model.inputs:
            raise TrimError(f"{layout.name}: the model has no input {name!r} (build with "
                             "steer_input=True, drive_input=True)")
    kinds = {contact.kind(w) for w in (layout.rear_wheel, layout.front_wheel)}
    if kinds == {"elastic"}:
        return "elastic"
    if kinds == {"tyre"} and layout.swingarm is None and layout.fork is None:
        return "tyre"
    raise TrimError(f"{layout.name}: steady turns on tyres need the tyre force element on "
                     "rigid frames or elastic tyres on both wheels (contacts: "
                     f"{', '.join(sorted(kinds))}); docs/rider.md")


class _Constrained:
    """Accelerations by the KKT system of the constraint rows that act (a tyre contact's
    lateral row is free: no force, a zero row), the velocity-level rows found once."""

    def __init__(self, model: BikeModel, eq: Equations, s0: State):
        self.model, self.eq = model, eq
        self.active = np.abs(eq.jacobian(s0)).max(axis=1) > 0.0
        self.at_velocity = velocity_rows(eq, s0)

    def accelerations(self, s: State) -> np.ndarray:
        """q'' at the state ``s`` (the inputs as they are in the model)."""
        eq = self.eq
        M, f, J = eq.mass(s), eq.forces(s), eq.jacobian(s)[self.active]
        if not J.size:
            return np.linalg.solve(M, f)
        gamma = directional(lambda q: eq.constraints(with_q(s, q)), s.q, s.v, ALONG_MOTION)
        jv = directional(lambda q: eq.jacobian(with_q(s, q)) @ s.v, s.q, s.v, ALONG_MOTION)
        gamma = np.where(self.at_velocity, gamma, jv)[self.active]
        n, m = M.shape[0], J.shape[0]
        kkt = np.block([[M, J.T], [J, np.zeros((m, m))]])
        return np.linalg.solve(kkt, np.concatenate([f, -gamma]))[:n]


class _TurnEquations(_Constrained):
    """The residuals of a steady turn on the tyre force element at a speed and roll, in the
    benchmark's coordinates (:mod:`moto_exu.multibody.configuration`; docs/rider.md)."""

    def __init__(self, model: BikeModel, eq: Equations):
        super().__init__(model, eq, straight_running(model, 1.0))
        self.layout = model.layout
        self.z = tyre_states(model)
        self.masses = body_masses(self.layout)
        self.loads = contact.static_loads(self.layout)

    def guess(self, speed: float, roll: float) -> np.ndarray:
        """A kinematic turn whose lean balances gravity and the centrifugal force."""
        omega = self.layout.g * math.tan(roll) / speed
        rear, front = self.loads
        return np.array([self.layout.front_wheel.body.com[0] * omega / speed, 0.0, omega,
                         0.0, 0.0, rear * math.tan(roll), front * math.tan(roll)])

    def state(self, speed: float, roll: float, x) -> tuple[State, np.ndarray, float]:
        """The engine state of unknowns x = (steer, sideslip, yaw rate, steer torque, drive
        torque, rear force, front force); also the rear contact's velocity and yaw rate."""
        steer, beta, omega, _, _, f_rear, f_front = (float(v) for v in x)
        c = conf.solve_pitch(self.layout, conf.Coordinates(roll=roll, steer=steer))
        p = conf.pose(self.layout, c)
        com = sum(self.masses[n] * p.com[n] for n in BODIES) / sum(self.masses.values())
        v_com = speed * np.array([math.cos(beta), math.sin(beta), 0.0])
        # every point turns about the vertical (layout z, down) at the yaw rate
        v_rear = v_com + omega * np.cross([0.0, 0.0, 1.0], p.points["rear_contact"] - com)
        z = np.zeros(self.model.n_ode1)
        z[self.z] = (f_rear, f_front)

        def at(spins) -> State:
            r = conf.Coordinates(x=v_rear[0], y=v_rear[1], yaw=omega, rear_spin=spins[0],
                                 front_spin=spins[1])
            s = conf.engine_state(self.model, c, r)
            return State(s.q, s.v, z)

        rows = self.active & self.at_velocity

        def slip(spins) -> np.ndarray:  # the contacts' longitudinal and normal rows
            return self.eq.constraints(at(spins))[rows]

        guess = np.full(2, -speed / self.layout.rear_wheel.radius)
        base = slip(guess)
        cols = np.array([slip(guess + e) - base for e in np.eye(2)]).T  # affine in the spins
        return at(guess + np.linalg.lstsq(cols, -base, rcond=None)[0]), v_rear, omega

    def angular_acceleration(self, s: State, a: np.ndarray, body: str) -> np.ndarray:
        """A body's angular acceleration (engine axes) from q'' (Tait-Bryan x-y-z rates)."""
        idx = self.model.coordinates(body)[3:]
        angles, rates = s.q[idx], s.v[idx]  # the reference angles are zero (engine.build)
        return RotXYZ2G(angles) @ a[idx] + RotXYZ2G_t(angles, rates) @ rates

    def residual(self, speed: float, roll: float, x) -> np.ndarray:
        """A steady turn's conditions, each scaled to a unit: both frames without angular
        acceleration (about the vertical, the heading and, relative, the steering axis), the
        rear frame's centre of mass with the centripetal acceleration, steady tyre forces."""
        model = self.model
        model.inputs["steer_torque"], model.inputs["drive_torque"] = x[3], x[4]
        s, _, omega = self.state(speed, roll, x)
        a = self.accelerations(s)
        rear = self.angular_acceleration(s, a, "rear_frame")
        front = self.angular_acceleration(s, a, "front_frame")
        axis = RotXYZ2RotationMatrix(s.q[model.coordinates("rear_frame")[3:]]) \
            @ model.steer_axis
        com = model.coordinates("rear_frame")[:3]
        # the layout's yaw rate is about down: about the engine's up it is -omega
        centripetal = _about_up(-omega, s.v[com])
        rates = self.eq.rates(s)[self.z]
        sigma = np.array([w.tyre.sigma for w in (self.layout.rear_wheel,
                                                 self.layout.front_wheel)])
        force = rates * sigma / speed / np.asarray(self.loads)  # force error per unit load
        return np.array([rear[0], rear[1], (front - rear) @ axis,
                         *(a[com] - centripetal)[1:], *force])

    def solve(self, speed: float, roll: float, near) -> tuple[np.ndarray, State, float]:
        """The unknowns, the state and the largest residual; hybrid Powell (MINPACK) from the
        linear extrapolation of the neighbouring turns ``near`` (or the last one scaled)."""
        turns = [t for t in near if abs(t.roll) > LEANED]
        if not turns:
            x0 = self.guess(speed, roll)
        elif len(turns) == 1:
            x0 = turns[0].unknowns * roll / turns[0].roll
        else:
            a, b = turns[-2], turns[-1]
            x0 = b.unknowns + (b.unknowns - a.unknowns) * (roll - b.roll) / (b.roll - a.roll)
        try:
            sol = root(lambda x: self.residual(speed, roll, x), x0, method="hybr",
                       options={"xtol": 1e-13})
        except conf.ConfigurationError as exc:
            raise TrimError(f"{self.layout.name}: no steady turn at {speed} m/s and roll "
                            f"{roll} rad ({exc})") from None
        worst = float(np.abs(self.residual(speed, roll, sol.x)).max())
        return sol.x, self.state(speed, roll, sol.x)[0], worst


class _FreeTurn(_Constrained):
    """The residuals of a steady turn on elastic tyres (no contact joint): every node's six
    coordinates but the gauge (the rear frame's forward and lateral position, its yaw and its
    roll, which is given; the wheels' spin angles), the wheels' spin rates, the yaw rate, the
    sideslip, both torques and the tyre forces are unknowns; every node's velocity is the
    turn's rigid rotation about the vertical (the wheels spinning about their axles); the
    residuals are the engine's accelerations less the turn's (the centripetal ones for the
    positions, zero for the angles), the joints' position residuals and the tyre states'
    rates (docs/rider.md)."""

    def __init__(self, model: BikeModel, eq: Equations, speed: float, roll: float,
                 straight: Straight | None = None):
        straight = straight or straight_equilibrium(model, eq, speed)
        for name in ("steer_torque", "brake_front", "brake_rear"):
            model.inputs[name] = 0.0  # a steady turn is unbraked (the steering torque solved)
        self.straight, self.straight_drive = straight.state, straight.drive_torque
        super().__init__(model, eq, self.straight)
        self.speed, self.roll = speed, roll
        layout = model.layout
        rear = model.coordinates("rear_frame")
        fixed = set(rear[[1, 2, 3, 4]]) | {model.coordinates(w)[5] for w in WHEELS}
        self.q_index = np.array([i for i in range(model.n_ode2) if i not in fixed])
        self.spin_index = np.array([model.coordinates(w)[5] for w in WHEELS])
        self.z = tyre_states(model)
        self.masses = body_masses(layout)
        self.refs = {n: np.asarray(model.mbs.GetNodeParameter(model.nodes[n],
                                                              "referenceCoordinates"))[:3]
                     for n in model.nodes}
        self.loads = np.asarray(contact.static_loads(layout))
        wheel = layout.rear_wheel
        self.torque_scale = layout.mass() * layout.g * (wheel.radius + wheel.crown)
        self.base = self._leaned(self.straight)

    def _leaned(self, s: State, angle: float | None = None) -> State:
        """The state ``s`` leaned by ``angle`` (default: the roll) about the forward axis at
        the tyres' mean crown height (a rigid turn of the whole vehicle; the joints hold)."""
        angle = self.roll if angle is None else angle
        layout, c, sn = self.model.layout, math.cos(angle), math.sin(angle)
        lean = np.array([[c, 0.0, sn], [0.0, 1.0, 0.0], [-sn, 0.0, c]])  # about forward
        height = np.array([0.5 * (layout.rear_wheel.crown + layout.front_wheel.crown), 0, 0])
        q = s.q.copy()
        for name in self.model.nodes:
            idx = self.model.coordinates(name)
            q[idx[:3]] = height + lean @ (self.refs[name] + s.q[idx[:3]] - height) \
                - self.refs[name]
            q[idx[3:]] = RotationMatrix2RotXYZ(lean @ RotXYZ2RotationMatrix(s.q[idx[3:]]))
        return State(q=q, v=s.v.copy(), z=s.z.copy())

    def guess(self, near) -> np.ndarray:
        """The last neighbouring turn of ``near`` leaned to the roll (its sideslip, steering
        torque and forces scaled by the tangents' ratio, its yaw rate as g tan(roll) /
        speed and its spins as the speed), else the leaned straight running turning at
        g tan(roll) / speed with the tyres carrying their static loads' share of it."""
        turns = [t for t in near if abs(t.roll) > LEANED]
        if not turns:
            omega = self.model.layout.g * math.tan(self.roll) / self.speed
            drive = self.straight_drive / self.torque_scale
            return np.concatenate([self.base.q[self.q_index],
                                   self.straight.v[self.spin_index],
                                   [omega, 0.0, 0.0, drive], np.full(2, math.tan(self.roll))])
        last, nq = turns[-1], self.q_index.size
        ratio = math.tan(self.roll) / math.tan(last.roll)
        y = last.unknowns.copy()
        y[:nq] = self._leaned(last.state, self.roll - last.roll).q[self.q_index]
        faster = self.speed / last.speed
        y[nq:nq + 2] *= faster  # spins
        y[nq + 2:nq + 5] *= ratio  # yaw rate, sideslip, steering torque
        y[nq + 2] /= faster
        y[nq + 6:] *= ratio
        return y

    def state(self, y: np.ndarray) -> State:
        """The state of the unknowns ``y``; the torques are set in the model's inputs."""
        model, nq = self.model, self.q_index.size
        q = self.base.q.copy()
        q[self.q_index] = y[:nq]
        spins, (omega, beta, steer, drive) = y[nq:nq + 2], y[nq + 2:nq + 6]
        model.inputs["steer_torque"] = float(steer) * self.torque_scale
        model.inputs["drive_torque"] = float(drive) * self.torque_scale
        position = {n: self.refs[n] + q[model.coordinates(n)[:3]] for n in model.nodes}
        total = sum(self.masses.values())
        com = sum(self.masses[n] * position[n] for n in model.nodes) / total
        # the layout's sideslip and yaw rate are to the right: about the engine's up, minus
        v_com = self.speed * np.array([0.0, math.cos(beta), -math.sin(beta)])
        v = np.zeros(model.n_ode2)
        for name in model.nodes:
            idx = model.coordinates(name)
            v[idx[:3]] = v_com + _about_up(-omega, position[name] - com)
            v[idx[3]] = -omega
        v[self.spin_index] = spins
        z = np.zeros(model.n_ode1)
        z[self.z] = y[nq + 6:nq + 8] * self.loads
        return State(q=q, v=v, z=z)

    def residual(self, y: np.ndarray) -> np.ndarray:
        return self._turn_residual(self.state(y), float(y[self.q_index.size + 2]))

    def _turn_residual(self, s: State, omega: float) -> np.ndarray:
        """The residuals at the state ``s`` turning at ``omega`` (rad/s, layout signs)."""
        model = self.model
        a = self.accelerations(s)
        target = np.zeros(model.n_ode2)
        for name in model.nodes:
            idx = model.coordinates(name)[:3]
            target[idx] = _about_up(-omega, s.v[idx])
        sigma = np.array([w.tyre.sigma for w in (model.layout.rear_wheel,
                                                 model.layout.front_wheel)])
        force = self.eq.rates(s)[self.z] * sigma / self.speed / self.loads
        return np.concatenate([a - target, self.eq.constraints(s), force])

    def _trial(self, y: np.ndarray) -> np.ndarray:
        """The residual, or infinity where the state breaks a load's geometry."""
        try:
            return self.residual(y)
        except (exu.ModelError, ValueError):
            return np.full(self.model.n_ode2, np.inf)

    def solve(self, near) -> tuple[np.ndarray, State, float]:
        """Gauss-Newton with a kept Jacobian (the chord method) and a halving line search,
        to a residual below :data:`FREE_TOL` (or a step below 1e-12)."""
        y = self.guess(near)
        r, jac = self._trial(y), None
        if not np.isfinite(r).all():
            return y, self.state(y), math.inf
        for _ in range(FREE_ITERATIONS):
            if jac is None:
                jac = np.array([(self.residual(y + FREE_STEP * e) - r) / FREE_STEP
                                for e in np.eye(y.size)]).T
            step = np.linalg.lstsq(jac, -r, rcond=1e-10)[0]
            alpha, norm = 1.0, np.linalg.norm(r)
            for _ in range(8):
                r_new = self._trial(y + alpha * step)
                if np.linalg.norm(r_new) < norm:
                    break
                alpha /= 2.0
            y = y + alpha * step
            if np.linalg.norm(r_new) > 0.1 * norm:
                jac = None
            r = r_new
            if np.abs(step).max() < 1e-12 or np.abs(r).max() < FREE_TOL:
                break
        return y, self.state(y), float(np.abs(r).max())


class _BrakedTurn(_FreeTurn):
    """A steady turn's motion decelerating under given torques, frozen in time (a
    quasi-steady braked turn, docs/rider.md): the same curvature with every velocity scaled
    by U(t) / U, so every coordinate's acceleration is the steady turn's plus eps v (eps =
    U' / U, 1/s); the unknowns are the steady turn's with eps in place of the drive torque
    (``torques``: the drive, front and rear brake torques, N m, given)."""

    def __init__(self, model: BikeModel, eq: Equations, turn: Trim, torques: dict,
                 straight: Straight):
        super().__init__(model, eq, turn.speed, turn.roll, straight)
        self.torques = torques

    def state(self, y: np.ndarray) -> State:
        s = super().state(y)
        self.model.inputs.update(self.torques)
        return s

    def rate(self, y: np.ndarray) -> float:
        """eps, 1/s: the unknown in the drive torque's place (scaled as the torques are)."""
        return float(y[self.q_index.size + 5]) * BRAKED_RATE

    def residual(self, y: np.ndarray) -> np.ndarray:
        s = self.state(y)
        r = super()._turn_residual(s, float(y[self.q_index.size + 2]))
        r[:self.model.n_ode2] -= self.rate(y) * s.v
        return r


def _rate_guess(layout, turn: Trim, torques: dict) -> float:
    """eps (1/s) of the whole mass decelerated by the brakes and the resistances the steady
    turn's drive held, less the drive, over the wheels' unloaded radii (a first guess)."""
    front = layout.front_wheel.radius + layout.front_wheel.crown
    rear = layout.rear_wheel.radius + layout.rear_wheel.crown
    force = torques["brake_front"] / front \
        + (turn.drive_torque - torques["drive_torque"] + torques["brake_rear"]) / rear
    return -force / (layout.mass() * turn.speed)


def braked_turn(model: BikeModel, turn: Trim, brake_front: float,
                eq: Equations | None = None, straight: Straight | None = None,
                near: Trim | None = None, *, drive: float = 0.0, brake_rear: float = 0.0
                ) -> Trim:
    """The quasi-steady braked turn of an elastic-tyre ``model`` at the speed, roll and
    curvature of the steady ``turn`` (:func:`steady_turn`), with the front brake torque
    ``brake_front`` (N m; ``drive`` and ``brake_rear``, N m, default off): its state,
    steering torque and deceleration (frozen in time, not an equilibrium; docs/rider.md).
    From ``near`` (a braked turn at the same speed and a lower roll, re-leaned) when given,
    else from the steady turn; where Gauss-Newton does not converge from there, by
    continuation in the brakes from an eighth of them (:data:`BRAKE_HALVINGS`); TrimError
    if it still does not."""
    if turn_kind(model) != "elastic":
        raise TrimError(f"{model.layout.name}: braked turns need elastic tyres")
    eq = eq or Equations(model)
    straight = straight or straight_equilibrium(model, eq, turn.speed)

    def attempt(share: float, start):
        """Solve with the brakes times ``share`` from ``start``: None (the steady turn, eps
        from Newton's law), a Trim (a neighbour, re-leaned) or unknowns."""
        torques = {"drive_torque": drive, "brake_front": share * brake_front,
                   "brake_rear": share * brake_rear}
        solver = _BrakedTurn(model, eq, turn, torques, straight)
        if start is None:
            guess = turn.unknowns.copy()
            guess[solver.q_index.size + 5] = _rate_guess(model.layout, turn, torques) \
                / BRAKED_RATE
        else:
            guess = solver.guess([start]) if isinstance(start, Trim) else start.copy()
        solver.guess = lambda near: guess
        try:
            return (solver, *solver.solve(()))
        except (np.linalg.LinAlgError, exu.ModelError, ValueError):
            return solver, guess, None, math.inf

    worst = math.inf
    if near is not None and abs(near.roll) > LEANED:
        solver, y, s, worst = attempt(1.0, near)
    if not worst < TRIM_TOL:
        solver, y, s, worst = attempt(1.0, None)
    if not worst < TRIM_TOL:  # continuation in the brakes: 1 / 2^k of them up to all
        y = None
        for k in range(BRAKE_HALVINGS, -1, -1):
            solver, y, s, worst = attempt(0.5 ** k, y)
            if not worst < TRIM_TOL:
                break
    if not worst < TRIM_TOL:
        raise TrimError(f"{model.layout.name}: no braked turn at {turn.speed} m/s, roll "
                        f"{turn.roll} rad, front brake {brake_front} N m (largest residual "
                        f"{worst:.2e})")
    reading = read_state(model, eq, s, body_masses(model.layout))
    course = math.atan2(reading.velocity[1], reading.velocity[0])
    return Trim(speed=turn.speed, roll=turn.roll, steer=reading.steer,
                sideslip=wrap(reading.heading - course), yaw_rate=reading.yaw_rate,
                steer_torque=float(model.inputs["steer_torque"]), drive_torque=drive, state=s,
                senses=reading.senses(reading.com, course), residual=worst, unknowns=y,
                brake_front=brake_front, deceleration=-solver.rate(y) * turn.speed)


def off_the_stops(model: BikeModel, state: State) -> bool:
    """Both suspensions compressed from full extension at ``state`` (the fork's and the rear
    axle's strokes > 0, :func:`moto_exu.multibody.engine.strokes`): off the top-out stops,
    where the model is smooth (the model's current configuration is set to the state)."""
    model.mbs.systemData.SetODE2Coordinates(list(state.q),
                                            configuration=exu.ConfigurationType.Current)
    return all(not stroke <= 0.0 for stroke in strokes(model))


class Straight(NamedTuple):
    """Straight running on elastic tyres at one speed: the sagged equilibrium and the drive
    torque (N m) that holds its speed (:func:`straight_equilibrium`)."""

    state: State
    drive_torque: float


def straight_equilibrium(model: BikeModel, eq: Equations, speed: float) -> Straight:
    """Straight running at ``speed`` (m/s) on elastic tyres, unbraked and unsteered
    (:func:`moto_exu.multibody.equilibrium.straight_running_equilibrium`)."""
    for name in ("steer_torque", "brake_front", "brake_rear"):
        model.inputs[name] = 0.0  # straight running is symmetric and unbraked
    state = straight_running_equilibrium(model, speed, eq)
    return Straight(state, float(model.inputs["drive_torque"]))


def _solve_turn(model: BikeModel, eq: Equations, kind: str, speed: float, roll: float, near,
                straight: Straight | None):
    if kind == "tyre":
        return _TurnEquations(model, eq).solve(speed, roll, near)
    try:
        return _FreeTurn(model, eq, speed, roll, straight).solve(near)
    except (np.linalg.LinAlgError, exu.ModelError, ValueError):
        return None, None, math.inf


def steady_turn(model: BikeModel, speed: float, roll: float, eq: Equations | None = None,
                near=(), straight: Straight | None = None) -> Trim:
    """The steady turn of ``model`` at the centre of mass's ground ``speed`` (m/s) and
    ``roll`` (rad, > 0 right), with the steering and drive torques that hold it
    (:func:`turn_kind`; docs/rider.md). ``near``: turns already solved at the same speed and
    lower rolls (first guesses); ``straight``: the straight running at ``speed`` on elastic
    tyres when already solved. The model's inputs are left at the trim's torques."""
    kind = turn_kind(model)
    eq = eq or Equations(model)
    if kind == "elastic" and straight is None:
        straight = straight_equilibrium(model, eq, speed)
    x, s, worst = _solve_turn(model, eq, kind, speed, roll, near, straight)
    turns = [t for t in near if abs(t.roll) > LEANED]
    last = turns[-1].roll if turns else 0.0
    for _ in range(CONTINUATION):  # too far from the neighbours: halfway first
        if worst < TRIM_TOL or abs(roll - last) < 1e-3:
            break
        turns.append(steady_turn(model, speed, 0.5 * (last + roll), eq, turns, straight))
        last = turns[-1].roll
        x, s, worst = _solve_turn(model, eq, kind, speed, roll, turns, straight)
    if not worst < TRIM_TOL:
        raise TrimError(f"{model.layout.name}: no steady turn at {speed} m/s and roll {roll} "
                        f"rad (largest residual {worst:.2e})")
    reading = read_state(model, eq, s, body_masses(model.layout))
    course = math.atan2(reading.velocity[1], reading.velocity[0])
    return Trim(speed=speed, roll=roll, steer=reading.steer,
                sideslip=wrap(reading.heading - course), yaw_rate=reading.yaw_rate,
                steer_torque=float(model.inputs["steer_torque"]),
                drive_torque=float(model.inputs["drive_torque"]), state=s,
                senses=reading.senses(reading.com, course), residual=worst, unknowns=x)
