"""A ride of the multibody engine along an optimal manoeuvre, steered by the virtual rider
(moto_exu.multibody.rider; docs/rider.md).

The reference is the manoeuvre's path (its ``x``, ``y`` columns: the centre of mass's ground
point, ISO) with its speed ``u``, roll ``phi``, time ``t`` and rim forces ``Bf``, ``Br`` (or
ground forces ``Sf``, ``Sr``) over the track's arc length ``s``. The road is flat.

Axes (written down once): the track's ISO frame (x east, y north, z up) is the engine's
(x up, y forward, z left) with engine (x, y, z) = ISO (z, x, y), a proper rotation; the
engine's first Tait-Bryan angle (about up) is then the ISO heading psi, and the road plane
x = 0 is the track's. A state of the engine is placed on the path by a turn about the
vertical and a shift in the road plane (:func:`place`).

:func:`ride` integrates with Exudyn's generalized-alpha (spectral radius 0.9) at a fixed
step; a pre-step user function reads the state every rider sample (``rider.dt``), sets
``model.inputs`` (held between samples) and records the channels of :class:`RideResult`.
A capsize (|roll| beyond ``roll_limit``), leaving the road (the offset from the centre line
beyond a border) or a failed step raises :class:`RideFailure` with the time, the place and
the roll.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from scipy.interpolate import CubicSpline

from moto_exu.manoeuvre.result import ManoeuvreResult
from moto_exu.multibody import contact
from moto_exu.multibody.engine import BikeModel, State, strokes
from moto_exu.multibody.equations import Equations
from moto_exu.multibody.nodestates import NodeStates
from moto_exu.multibody.reference import Reference
from moto_exu.multibody.result import COLUMNS, RideResult
from moto_exu.multibody.rider import Rider
from moto_exu.multibody.senses import (
    body_masses,
    com_position,
    plane_names,
    read,
    read_state,
)
from moto_exu.multibody.simulate import (
    DEFAULT_STEP,
    Integrator,
    Poses,
    poses_from_sensors,
    settings,
)
from moto_exu.multibody.simulate import OUTPUTS as POSE_OUTPUTS
from moto_exu.multibody.speed_law import pitch_geometry
from moto_exu.multibody.trim import Trim, steady_turn
from moto_exu.track import Track
from moto_exu.track.projection import project

CUR = exu.ConfigurationType.Current
START = exu.ConfigurationType.StartOfStep
OUT = exu.OutputVariableType
ROLL_LIMIT = 1.2  # rad: a capsize (no Layout has a lean limit; beyond any road machine's)
MIN_STEP = 2.0 ** -8  # of the step: Exudyn halves a step that fails (a wheel touching down)
SPECTRAL_RADIUS = 0.9  # generalized-alpha: damps the stiff tyre states' ringing (docs/rider.md)
NEWTON_RTOL = 1e-6  # Newton's relative tolerance: its error a fiftieth of the step's (rider.md)



class RideFailure(RuntimeError):
    """A ride that capsized, left the road or could not be integrated; ``samples`` holds the
    rider's samples up to the failure (columns of :data:`COLUMNS`), for diagnosis only."""

    def __init__(self, message: str, samples: dict | None = None):
        super().__init__(message)
        self.samples = samples or {}


# ---------------------------------------------------------------- placing a state

def place(model: BikeModel, s: State, point, heading: float, masses) -> State:
    """The state ``s`` turned about the vertical and shifted so that its whole centre of
    mass's ground point is at ``point`` (ISO, m) and its ground velocity along ``heading``
    (ISO, rad). Engine (x, y, z) = ISO (z, x, y), so the turn is about engine x and every
    body's first Tait-Bryan angle grows by it."""
    eq = Equations(model)
    reading = read_state(model, eq, s, masses)
    turn = heading - math.atan2(reading.velocity[1], reading.velocity[0])
    c, sn = math.cos(turn), math.sin(turn)
    rot = np.array([[1.0, 0.0, 0.0], [0.0, c, -sn], [0.0, sn, c]])
    centre = np.array([0.0, *reading.com])
    target = np.array([0.0, *point])
    q, v = s.q.copy(), s.v.copy()
    for name in model.nodes:
        idx = model.coordinates(name)
        ref = np.asarray(model.mbs.GetNodeParameter(model.nodes[name],
                                                    "referenceCoordinates"))[:3]
        q[idx[:3]] = rot @ (ref + s.q[idx[:3]] - centre) + target - ref
        q[idx[3]] += turn
        v[idx[:3]] = rot @ s.v[idx[:3]]
    return State(q=q, v=v, z=s.z.copy())


# ---------------------------------------------------------------- the ride

@dataclass
class _Pilot:
    """The pre-step user function: the rider's sample, the inputs, the records."""

    model: BikeModel
    rider: Rider
    ref: Reference
    roll_limit: float
    masses: dict
    s: float  # m, the last projection
    pitch_index: int  # the rear frame's pitch among the reading's in-plane senses
    states: list = field(default_factory=list)  # every node's outputs at each sample
    rows: list = field(default_factory=list)
    failure: str = ""
    error: BaseException | None = None
    next_time: float = 0.0
    reader: NodeStates | None = None  # the nodes' kinematics for the tyres' contacts

    def __call__(self, mbs, t: float) -> bool:
        # Exudyn calls with the step's end time; the state is its start (halved steps too)
        now = mbs.systemData.GetTime(START)
        if now + 1e-9 < self.next_time:
            return True
        try:
            return self.sample(now)
        except Exception as exc:  # an exception inside Exudyn's loop: stop and re-raise
            self.error = exc
            return False

    def sample(self, now: float) -> bool:
        """Read, steer, drive, record; False (stop) on a capsize or off the road."""
        self.next_time = now + self.rider.dt
        ref, r = self.ref, read(self.model, self.masses)
        self.s = ref.project(r.com, self.s)
        point, tangent = ref.tangent(self.s)
        y = r.senses(point, tangent)
        phi_ref = float(np.interp(self.s, ref.s, ref.phi))
        s_now = float(np.interp(now + ref.t[0], ref.t, ref.s))  # where the manoeuvre is
        lag = float(np.interp(s_now, ref.s, ref.sigma) - np.interp(self.s, ref.s, ref.sigma))
        u_ref = float(np.interp(s_now, ref.s, ref.u))
        contacts = elastic_contacts(self.model, self.reader)
        loads = tyre_loads(contacts)
        drive = self.rider.speed_law.torques(
            float(np.interp(s_now, ref.s, ref.Bf)), float(np.interp(s_now, ref.s, ref.Br)),
            lag, u_ref - r.forward_speed, u_ref, r.forward_speed, r.roll,
            self.pitch_balance(contacts))
        brake = drive[1]  # the steering designs' schedule: the front brake applied now
        gains = self.rider.gains(r.speed, phi_ref, brake)
        offset_torque, offset_senses = self.rider.braking_offset(r.speed, phi_ref, brake)
        y_ref = ref.along(self.s, ref.senses)
        if offset_senses is not None:  # the braked designs' operating point
            y_ref = y_ref + offset_senses
        here = float(np.interp(self.s, ref.s, ref.t))  # the manoeuvre's time at the machine
        steps = np.arange(self.rider.horizon(r.speed) + 1)
        ahead = np.interp(here + self.rider.dt * steps, ref.t, ref.s)
        rolls = np.interp(ahead, ref.s, ref.phi)
        parts = (float(ref.along(self.s, ref.steer_torque)) + offset_torque,  # feed-forward
                 -float(gains @ (y - y_ref)),  # feedback
                 self.rider.path_torque(r.speed, rolls[:-1],  # the path ahead
                                        np.interp(ahead[:-1], ref.s, ref.defect), brake)
                 + self.rider.reference_torque(r.speed, rolls, ref.lateral_ahead(
                     r.speed, rolls, self.rider.dt), brake))  # the reference's changes ahead
        torque = sum(parts)
        inputs = self.model.inputs
        inputs["steer_torque"] = torque
        inputs["drive_torque"], inputs["brake_front"], inputs["brake_rear"] = drive
        n = float(np.interp(self.s, ref.s, ref.n)) + y[0]
        pitch = r.plane[self.pitch_index]
        self.rows.append((now + ref.t[0], self.s, *r.com, n, r.forward_speed, r.roll,
                          r.steer, torque, *drive, y[0], y[1], r.roll - phi_ref,
                          u_ref - r.forward_speed, lag, u_ref, phi_ref, r.heading,
                          r.yaw_rate, pitch, r.forces[1], r.forces[0], *loads,
                          *strokes(self.model), *parts))
        self.record_state(now + ref.t[0])
        return self.check(now, r.roll, n)

    def pitch_balance(self, contacts: dict | None) -> tuple | None:
        """The load guard's geometry: the whole centre of mass's place over the contact
        points (:func:`moto_exu.multibody.speed_law.pitch_geometry`); None on rigid contacts
        (the layout's geometry at rest). Its apparent gravity is a steady turn's at the
        machine's roll (:meth:`SpeedLaw.torques`)."""
        if contacts is None:
            return None
        com = com_position(self.model, self.masses)
        return pitch_geometry(com, contacts["rear_wheel"][0].point,
                              contacts["front_wheel"][0].point)

    def record_state(self, t: float) -> None:
        """Every node's position, velocity, rotation matrix and angular velocity (engine
        axes) and the tyre states at the sample time ``t`` (s)."""
        mbs, row = self.model.mbs, {"t": t}
        for name, node in self.model.nodes.items():
            for kind in POSE_OUTPUTS:
                row[name, kind] = np.ravel(mbs.GetNodeOutput(node, getattr(OUT, kind),
                                                             configuration=CUR))
        z = np.asarray(mbs.systemData.GetODE1Coordinates(configuration=CUR))
        for wheel, node in self.model.tyre_nodes.items():
            row[wheel, "tyre_state"] = z[mbs.GetNodeODE1Index(node):][:1]
        self.states.append(row)

    def poses(self) -> Poses | None:
        """The samples' poses (world axes = the track's ISO frame, simulate.Poses), with the
        contact forces of elastic tyres (none on knife-edge contacts)."""
        if not self.states:
            return None
        t = np.array([row["t"] for row in self.states])
        data = {key: np.column_stack([t, np.array([row[key] for row in self.states])])
                for key in self.states[0] if key != "t"}
        wheels = (self.model.layout.rear_wheel, self.model.layout.front_wheel)
        forces = all(contact.kind(w) == "elastic" for w in wheels)
        return poses_from_sensors(self.model, data, t, forces=forces)

    def samples(self) -> dict[str, np.ndarray]:
        """The samples so far, by column."""
        data = np.array(self.rows)
        return {k: data[:, i] for i, k in enumerate(COLUMNS) if i < data.shape[1]}

    def check(self, now: float, roll: float, n: float) -> bool:
        """Record a capsize or leaving the road; False stops the ride."""
        if self.failure:
            return False
        where = f"at t = {now + self.ref.t[0]:.3f} s, s = {self.s:.2f} m, roll {roll:.3f} rad"
        name = self.model.layout.name
        if abs(roll) > self.roll_limit:
            self.failure = (f"{name}: capsize {where} (|roll| > {self.roll_limit} rad)")
        right = float(np.interp(self.s, self.ref.s, self.ref.w_right))
        left = float(np.interp(self.s, self.ref.s, self.ref.w_left))
        if not self.failure and not -left <= n <= right:
            self.failure = (f"{name}: left the road {where} (offset {n:.2f} m from the "
                            f"centre line; borders {-left:.2f} and {right:.2f} m)")
        return not self.failure


def elastic_contacts(model: BikeModel, states: NodeStates | None = None) -> dict | None:
    """Each elastic tyre's contact and loads at the current configuration, front and rear:
    (:class:`moto_exu.multibody.contact.TorusContact`, :class:`~moto_exu.multibody.contact.
    ElasticLoads` with the lateral-force state), in Python floats (the loads' own
    functions); None on rigid contacts. ``states``: the model's nodes' reader, kept by a
    caller that asks at every sample."""
    wheels = {name: getattr(model.layout, name) for name in ("front_wheel", "rear_wheel")}
    if any(w.elastic is None for w in wheels.values()):
        return None
    snap = (states or NodeStates(model.nodes.values())).get(model.mbs)
    out = {}
    for name, wheel in wheels.items():
        c = contact.torus_contact_floats(snap.nodes[model.nodes[name]], wheel.radius,
                                         wheel.crown)
        lateral = snap.ode1[model.mbs.GetNodeODE1Index(model.tyre_nodes[name])]
        out[name] = c, contact.elastic_loads_floats(c, lateral, wheel.tyre, wheel.elastic)
    return out


def tyre_loads(contacts: dict | None) -> tuple[float, ...]:
    """(Nf, Nr, Sf, Sr), N: the radial loads and longitudinal ground forces (> 0 driving) of
    :func:`elastic_contacts`; NaN on rigid contacts."""
    if contacts is None:
        return (math.nan,) * 4
    f, r = contacts["front_wheel"][1], contacts["rear_wheel"][1]
    return float(f.normal), float(r.normal), float(f.longitudinal), float(r.longitudinal)


def _set_state(mbs, s: State) -> None:
    data = mbs.systemData
    for cfg in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
        data.SetODE2Coordinates(list(s.q), configuration=cfg)
        data.SetODE2Coordinates_t(list(s.v), configuration=cfg)
        if s.z.size:
            data.SetODE1Coordinates(list(s.z), configuration=cfg)


def start(model: BikeModel, rider: Rider, ref: Reference, roll_offset: float = 0.0,
          eq: Equations | None = None) -> tuple[State, Trim]:
    """The initial state: the engine's steady turn at the manoeuvre's first speed and roll
    (plus ``roll_offset``, rad), placed on the path's start along its tangent."""
    trim = steady_turn(model, float(ref.u[0]), float(ref.phi[0]) + roll_offset, eq)
    point, tangent = ref.tangent(float(ref.s[0]))
    return place(model, trim.state, point, tangent, body_masses(model.layout)), trim


def ride(model: BikeModel, rider: Rider, manoeuvre, *, track: Track | None = None,
         t_end: float | None = None, dt: float = DEFAULT_STEP, roll_offset: float = 0.0,
         roll_limit: float = ROLL_LIMIT, integrator: Integrator | None = None
         ) -> RideResult:
    """Ride ``manoeuvre`` with ``rider`` on ``model`` (built with steer and drive inputs)
    for ``t_end`` s (default: the manoeuvre's duration) at the fixed step ``dt`` (s; the
    rider's sample time must be a whole multiple of it), from the steady turn at its first
    speed and roll (plus ``roll_offset``). ``track``: the offset ``n`` from its centre line
    is then its projection (else the path's own offset plus the deviation); ``integrator``
    (default: generalized-alpha with spectral radius :data:`SPECTRAL_RADIUS`, a failed step
    halved down to ``dt * MIN_STEP``, Newton's Jacobian renewed every step, its relative
    tolerance :data:`NEWTON_RTOL`). Raises
    :class:`RideFailure` on a capsize, off the road, or a failed step."""
    ratio = rider.dt / dt
    if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
        raise ValueError(f"ride: the rider's sample time {rider.dt} s must be a whole "
                         f"multiple of dt = {dt} s")
    layout = model.layout
    ref = Reference.of(manoeuvre, rider, _spin_inertias(model), _radii(model))
    duration = float(ref.t[-1] - ref.t[0])
    t_end = duration if t_end is None else float(t_end)
    n_steps = int(round(t_end / dt))
    state0, trim = start(model, rider, ref, roll_offset)
    masses = body_masses(layout)
    pilot = _Pilot(model=model, rider=rider, ref=ref, roll_limit=roll_limit,
                   masses=masses, s=float(ref.s[0]),
                   pitch_index=plane_names(model).index("pitch_rear_frame") - 1,
                   reader=NodeStates(model.nodes.values()))
    mbs = model.mbs
    _set_state(mbs, state0)
    clock = time.process_time()
    if not pilot.sample(0.0):
        raise RideFailure(pilot.failure, pilot.samples())
    mbs.SetPreStepUserFunction(pilot)
    solver = exu.MainSolverImplicitSecondOrder()
    try:
        integrator = integrator or Integrator(min_step=dt * MIN_STEP, jacobian_per_step=True,
                                              spectral_radius=SPECTRAL_RADIUS,
                                              newton_rtol=NEWTON_RTOL)
        ok = solver.SolveSystem(mbs, settings(n_steps * dt, n_steps, integrator))
        reason = "" if ok else (solver.GetErrorString() or "the solver returned False")
    except exu.SolverError as exc:
        reason = " ".join(str(exc).split())
    except exu.ModelError as exc:  # a load's geometry broken by the state (a crash)
        lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
        reason = next((ln for ln in lines[1:] if "Error" in ln), lines[0] if lines else
                      "a load's user function failed")
    finally:
        mbs.SetPreStepUserFunction(0)
    cpu = time.process_time() - clock
    if pilot.error is not None:
        raise pilot.error
    if pilot.failure:
        raise RideFailure(pilot.failure, pilot.samples())
    if reason:
        last = pilot.rows[-1]
        raise RideFailure(f"{layout.name}: the integrator failed after t = {last[0]:.3f} s, "
                          f"s = {last[1]:.2f} m, roll {last[6]:.3f} rad (dt = {dt} s): "
                          f"{reason}", pilot.samples())
    pilot.sample(n_steps * dt)
    if pilot.failure:
        raise RideFailure(pilot.failure, pilot.samples())
    return _result(pilot, track, trim, {"cpu_s": cpu, "steps": int(solver.it.currentStepIndex),
                                        "newton_iterations": int(solver.it.newtonStepsCount),
                                        "dt": dt, "t_end": n_steps * dt})


def _result(pilot: _Pilot, track: Track | None, trim: Trim, stats: dict) -> RideResult:
    arrays = pilot.samples()
    if track is not None:
        s_track, n_iso = project(track, arrays["x"], arrays["y"])
        arrays["n"] = -n_iso  # ISO > 0 left -> the manoeuvre's > 0 right
        left, right = track.width_left(s_track), track.width_right(s_track)
        off = (arrays["n"] > right) | (-arrays["n"] > left)
        if off.any():
            k = int(np.argmax(off))
            raise RideFailure(f"{pilot.model.layout.name}: left the road at t = "
                              f"{arrays['t'][k]:.3f} s, s = {s_track[k]:.2f} m, roll "
                              f"{arrays['phi'][k]:.3f} rad (offset {arrays['n'][k]:.2f} m)")
    rider = pilot.rider
    meta = {"vehicle": pilot.model.layout.name, "rider_dt": rider.dt,
            "design_speeds": rider.speeds.tolist(), "senses": list(rider.names),
            "initial_trim": {"speed": trim.speed, "roll": trim.roll,
                             "steer_torque": trim.steer_torque},
            "reference": "the manoeuvre's path x(s), y(s); flat road", **stats}
    result = RideResult(arrays=arrays, meta=meta, poses=pilot.poses())
    result.meta["summary"] = result.summary()
    return result


def _spin_inertias(model: BikeModel) -> tuple[float, float]:
    lay = model.layout
    return tuple(float(w.body.inertia_matrix()[1, 1]) for w in (lay.front_wheel,
                                                               lay.rear_wheel))


def _radii(model: BikeModel) -> tuple[float, float]:
    lay = model.layout
    return tuple(w.radius + w.crown for w in (lay.front_wheel, lay.rear_wheel))


# ---------------------------------------------------------------- synthetic references

def quasi_steady_manoeuvre(track: Track, layout, speed, ds: float = 1.0) -> ManoeuvreResult:
    """A quasi-steady reference along ``track``'s centre line for ``layout``: the speed
    ``speed`` (m/s; a number, or a callable of the arc length s, m, giving arrays), the roll
    of a point mass in a steady turn of the centre line's curvature, ``phi =
    -atan(u^2 kappa / g)`` (SAE, kappa ISO), and the rim forces that accelerate the layout's
    mass and its wheels' spin inertias at ``u'`` against its aerodynamic drag and its elastic
    tyres' rolling resistance at the static loads: braking on both wheels in the static load
    shares, traction on the rear. Columns s, t, x, y, psi, n (0), u, phi, Bf, Br, w_left,
    w_right, kappa."""
    s = np.linspace(0.0, track.length, int(math.ceil(track.length / ds)) + 1)
    u = np.asarray(speed(s) if callable(speed) else np.full_like(s, float(speed)), dtype=float)
    t = np.concatenate([[0.0], np.cumsum(2.0 * np.diff(s) / (u[1:] + u[:-1]))])
    kappa = track.curvature(s)
    x, y = track.position(s)
    du = CubicSpline(t, u)(t, 1)
    wheels = (layout.front_wheel, layout.rear_wheel)
    inertia = sum(w.body.inertia_matrix()[1, 1] / (w.radius + w.crown) ** 2 for w in wheels)
    rear_load, front_load = contact.static_loads(layout)
    losses = np.zeros_like(u)
    if layout.aero is not None:
        losses += 0.5 * layout.aero.rho * layout.aero.CdA * u ** 2
    for wheel, load in zip(wheels, (front_load, rear_load), strict=True):
        if wheel.elastic is not None:
            losses += wheel.elastic.f_roll * load * np.tanh(u / wheel.elastic.v_reg)
    total = (layout.mass() + inertia) * du + losses
    Bf = np.where(total < 0.0, front_load / (front_load + rear_load) * total, 0.0)
    arrays = {"s": s, "t": t, "x": x, "y": y, "psi": track.heading(s),
              "n": np.zeros_like(s), "u": u, "phi": -np.arctan(u ** 2 * kappa / layout.g),
              "Bf": Bf, "Br": total - Bf, "w_left": track.width_left(s),
              "w_right": track.width_right(s), "kappa": kappa}
    return ManoeuvreResult(arrays=arrays, meta={"source": "ride.quasi_steady_manoeuvre",
                                                "track": track.name, "vehicle": layout.name})
