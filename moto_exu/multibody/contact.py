"""Wheel-road contacts of the multibody engine: ideal rolling, a tyre force element, or an
elastic toroidal tyre.

One function per kind in :data:`CONTACTS`, chosen by the wheel (:func:`kind`: ``Wheel.elastic``
set is the elastic tyre, else ``Wheel.tyre is None`` is ideal rolling). The first two use
Exudyn's ``ObjectJointRollingDisc`` on the road plane x = 0 (engine axes: x up, y forward,
z left), whose constraints are written at velocity level in the contact frame: lateral,
longitudinal, normal.

- ``rolling``: all three constrained (a knife-edge disc that rolls without slip).
- ``tyre``: longitudinal and normal constrained, the lateral direction free; the lateral force
  F is a first-order state (``NodeGenericODE1`` + ``ObjectGenericODE1``) with the relaxation
  law of :mod:`moto_exu.tyre`, ``F' = (u / sigma) (F_ss - F)``, towards the steady force
  ``F_ss = (C1 slip + C2 camber) N`` of the contact point's slip and the wheel's camber; it
  acts at the contact point with the aligning moment ``trail F`` about the road normal (one
  ``LoadForceVector`` at the hub and one ``LoadTorqueVector``, both user functions). N is the
  wheel's static load (:func:`static_loads`): load transfer does not enter the lateral force.

- ``elastic``: no constraint at all. The tyre is a torus (crown radius ``crown`` round the
  centre line of radius ``radius``) on the road, :func:`torus_contact`; the laws of
  :mod:`moto_exu.tyre` give at the contact point the radial load N (unilateral spring and
  damper on the deflection), the longitudinal force (Magic Formula of the longitudinal slip,
  with the wheel's spin and the contact's forward speed), the lateral force (the relaxation
  state as for ``tyre``, with the actual N), the aligning moment and a rolling-resistance
  couple: a force and a torque on the wheel's node and the state's rate, parts of the
  model's :class:`~moto_exu.multibody.nodestates.GeneralisedLoads` (Python floats:
  :func:`torus_contact_floats`, :func:`elastic_loads_floats`; the array versions for
  samples).

Sign conventions (layout axes, y to the right): slip is ``-v_lat / u`` with v_lat the contact
point's lateral velocity to the right and u the hub's forward speed; camber is positive when
the wheel leans to the right; F is positive to the right.

The kinematic functions (:func:`contact_point`, :func:`torus_contact`) take arrays of samples
as well: vectors along the last axis, rotation matrices along the last two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import exudyn as exu
import numpy as np
from exudyn import itemInterface as ei

from moto_exu import tyre
from moto_exu.multibody import nodestates as ns
from moto_exu.multibody.layout import ElasticTyre, Layout, Tyre, Wheel
from moto_exu.params.schema import ParameterError

UP = np.array([1.0, 0.0, 0.0])  # road normal, engine axes (x up, y forward, z left)
AXLE = np.array([0.0, 0.0, 1.0])  # a wheel's axle in its node's local frame, pointing left


@dataclass(frozen=True)
class ContactPoint:
    """Kinematics of a wheel's contact with the road, engine axes."""

    point: np.ndarray  # contact point, m
    forward: np.ndarray  # unit, in the road plane, along the wheel's heading
    right: np.ndarray  # unit, in the road plane, to the rider's right
    camber: float  # rad, positive leaning right
    slip_velocity: float  # m/s, the contact material point's velocity to the right
    speed: float  # m/s, the hub's velocity along ``forward``


def _dot(a, b):
    """Scalar products along the last axis."""
    return np.sum(a * b, axis=-1)


def _cross(a, b):
    """Cross products along the last axis (np.cross costs several times more on 3-vectors)."""
    a, b = np.asarray(a), np.asarray(b)
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def wheel_axes(rotation) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A wheel's axle (left), heading (forward, in the road plane), right (in the road plane)
    and down (in the wheel plane, towards the road), unit vectors from its rotation matrix."""
    axle = np.asarray(rotation)[..., :, 2]  # the rotation applied to AXLE, local z
    forward = _cross(axle, UP)
    forward = forward / np.sqrt(_dot(forward, forward))[..., None]
    return axle, forward, _cross(forward, UP), _cross(axle, forward)


def contact_point(position, velocity, rotation, omega, radius: float) -> ContactPoint:
    """The contact point of a knife-edge disc of ``radius`` on the road, from its hub's state."""
    axle, forward, right, down = wheel_axes(rotation)
    arm = radius * down
    point = np.asarray(position) + arm
    material = np.asarray(velocity) + _cross(omega, arm)
    camber = np.arcsin(np.clip(_dot(axle, UP), -1.0, 1.0))
    return ContactPoint(point=point, forward=forward, right=right, camber=camber,
                        slip_velocity=_dot(material, right),
                        speed=_dot(np.asarray(velocity), forward))


@dataclass(frozen=True)
class TorusContact:
    """Kinematics of a toroidal tyre's contact with the road, engine axes."""

    point: np.ndarray  # contact point on the road, under the crown circle's lowest centre, m
    arm: np.ndarray  # m, from the hub to the contact point
    forward: np.ndarray  # unit, in the road plane, along the wheel's heading
    right: np.ndarray  # unit, in the road plane, to the rider's right
    axle: np.ndarray  # unit, the wheel's axle (left when upright)
    camber: float  # rad, positive leaning right
    deflection: float  # m, crown radius minus the height of the crown circle's centre
    deflection_rate: float  # m/s
    slip_velocity: float  # m/s, the contact material point's velocity to the right
    speed: float  # m/s, the hub's velocity along ``forward``
    spin: float  # rad/s, the wheel's angular velocity about its axle (> 0 rolling forward)
    rolling_radius: float  # m, hub to contact point along the wheel plane's down
    forward_speed: float  # m/s, forward velocity at the contact of the wheel without its spin


def torus_contact(position, velocity, rotation, omega, radius: float,
                  crown: float) -> TorusContact:
    """The contact of a toroidal tyre on the road (x = 0) from its hub's state.

    The crown circle's centre nearest the road is ``centre = hub + radius * down``; the contact
    point is that centre moved ``crown`` against the road normal, i.e. its projection on the
    road, and the deflection is ``crown - height(centre)`` (the hub ``radius cos(camber) +
    crown`` above the road at zero deflection, :func:`moto_exu.tyre.toroidal_contact`).
    """
    axle, forward, right, down = wheel_axes(rotation)
    position, velocity, omega = (np.asarray(x) for x in (position, velocity, omega))
    centre = position + radius * down
    height = _dot(centre, UP)
    arm = centre - height[..., None] * UP - position  # hub to contact point
    spin = _dot(omega, axle)
    rolling_radius = _dot(arm, down)
    material = velocity + _cross(omega, arm)
    return TorusContact(
        point=position + arm, arm=arm, forward=forward, right=right, axle=axle,
        camber=np.arcsin(np.clip(_dot(axle, UP), -1.0, 1.0)),
        deflection=crown - height,
        deflection_rate=-_dot(velocity + _cross(omega, radius * down), UP),
        slip_velocity=_dot(material, right), speed=_dot(velocity, forward), spin=spin,
        rolling_radius=rolling_radius,
        # the spin about the axle moves the contact point by -spin * rolling_radius forward
        forward_speed=_dot(material, forward) + spin * rolling_radius)


def torus_contact_floats(hub: ns.Node, radius: float, crown: float) -> TorusContact:
    """:func:`torus_contact` of one hub state in Python floats (the vectors as 3-tuples)."""
    p, v, w = hub.position, hub.velocity, hub.omega
    axle = hub.column(2)
    norm = math.sqrt(axle[2] * axle[2] + axle[1] * axle[1])
    forward = (0.0, axle[2] / norm, -axle[1] / norm)  # axle x UP, normalised
    right = (0.0, forward[2], -forward[1])  # forward x UP
    down = ns.cross(axle, forward)
    rd = ns.scale(radius, down)
    height = p[0] + rd[0]  # the crown circle's centre above the road
    arm = (-p[0], rd[1], rd[2])  # hub to the centre's projection on the road
    spin = ns.dot(w, axle)
    rolling_radius = ns.dot(arm, down)
    material = ns.add(v, ns.cross(w, arm))
    return TorusContact(
        point=(0.0, p[1] + arm[1], p[2] + arm[2]), arm=arm, forward=forward, right=right,
        axle=axle, camber=math.asin(max(-1.0, min(1.0, axle[0]))),
        deflection=crown - height,
        deflection_rate=-(v[0] + w[1] * rd[2] - w[2] * rd[1]),
        slip_velocity=ns.dot(material, right), speed=ns.dot(v, forward), spin=spin,
        rolling_radius=rolling_radius,
        forward_speed=ns.dot(material, forward) + spin * rolling_radius)


def static_loads(layout: Layout) -> tuple[float, float]:
    """Static loads (N) on the rear and front contact points, upright at rest."""
    x_com = layout.com()[0]
    x_front = layout.front_wheel.body.com[0]
    weight = layout.mass() * layout.g
    front = weight * x_com / x_front
    return weight - front, front


def _hub_state(mbs, node: int):
    cur = exu.ConfigurationType.Current
    out = exu.OutputVariableType
    return (mbs.GetNodeOutput(node, out.Position, configuration=cur),
            mbs.GetNodeOutput(node, out.Velocity, configuration=cur),
            np.asarray(mbs.GetNodeOutput(node, out.RotationMatrix, configuration=cur))
            .reshape(3, 3),
            mbs.GetNodeOutput(node, out.AngularVelocity, configuration=cur))


def add_rolling(mbs, road: int, hub: int, node: int, wheel: Wheel, radius: float,
                load: float, applied: ns.GeneralisedLoads | None = None) -> dict:
    """Ideal rolling: the disc joint with all three directions constrained."""
    joint = mbs.AddObject(ei.ObjectJointRollingDisc(
        markerNumbers=[road, hub], constrainedAxes=[1, 1, 1], discRadius=radius,
        discAxis=list(AXLE), planeNormal=list(UP)))
    return {"joint": joint}


def add_tyre(mbs, road: int, hub: int, node: int, wheel: Wheel, radius: float,
             load: float, applied: ns.GeneralisedLoads | None = None) -> dict:
    """The tyre force element: lateral force as a relaxation state, at the contact point."""
    law = wheel.tyre
    joint = mbs.AddObject(ei.ObjectJointRollingDisc(
        markerNumbers=[road, hub], constrainedAxes=[0, 1, 1], discRadius=radius,
        discAxis=list(AXLE), planeNormal=list(UP)))
    state = mbs.AddNode(ei.NodeGenericODE1(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                                           numberOfODE1Coordinates=1))
    cur = exu.ConfigurationType.Current
    # Exudyn asks for the rate, the force and the torque at one state in turn: the last
    # kinematics are kept, keyed by the exact hub state they were computed at
    memo: dict = {}

    def kinematics(mbs_):
        hub = _hub_state(mbs_, node)
        key = b"".join(np.asarray(x, dtype=float).tobytes() for x in hub)
        if memo.get("hub") != key:
            memo.update(hub=key, contact=contact_point(*hub, radius))
        return memo["contact"]

    def force_now(mbs_) -> float:
        return float(np.ravel(mbs_.GetNodeOutput(state, exu.OutputVariableType.Coordinates,
                                                 configuration=cur))[0])

    def rate(mbs_, t, item, z):
        c = kinematics(mbs_)
        steady = tyre.lateral_force(-c.slip_velocity / c.speed, c.camber, load, law.C1, law.C2)
        return [tyre.lateral_force_rate(z[0], steady, c.speed, law.sigma)]

    def force(mbs_, t, vec):
        c = kinematics(mbs_)
        return list(force_now(mbs_) * c.right)

    def torque(mbs_, t, vec):
        c = kinematics(mbs_)
        f = force_now(mbs_)
        position = _hub_state(mbs_, node)[0]
        return list(np.cross(c.point - position, f * c.right) + law.trail * f * UP)

    mbs.AddObject(ei.ObjectGenericODE1(nodeNumbers=[state], rhsUserFunction=rate))
    position = mbs.AddMarker(ei.MarkerNodePosition(nodeNumber=node))
    rigid = mbs.AddMarker(ei.MarkerNodeRigid(nodeNumber=node))
    mbs.AddLoad(ei.LoadForceVector(markerNumber=position, loadVectorUserFunction=force))
    mbs.AddLoad(ei.LoadTorqueVector(markerNumber=rigid, loadVectorUserFunction=torque))
    return {"tyre_node": state, "joint": joint}


class ElasticLoads(NamedTuple):
    """The loads of an elastic tyre at one state: on the road contact and about the hub."""

    normal: float  # N, radial load along the road normal
    longitudinal: float  # N, along the heading (> 0 forward)
    lateral: float  # N, to the right (the relaxation state)
    rolling: float  # N m, rolling-resistance couple (> 0 opposes forward rolling)
    force: np.ndarray  # N, the total force at the contact point, engine axes
    torque: np.ndarray  # N m, its moment about the hub plus the couples, engine axes


def _laws(c: TorusContact, el: ElasticTyre, ops):
    """The radial load N, the longitudinal force S (N) and the rolling-resistance couple M
    (N m) of :mod:`moto_exu.tyre` at contact ``c``."""
    N = tyre.normal_force(c.deflection, c.deflection_rate, el.k, el.c, el.band, ops)
    # the in-plane laws count a spin counter-clockwise seen from the right: -spin here
    kappa = tyre.longitudinal_slip(c.forward_speed, -c.spin, c.rolling_radius, el.v_reg, ops)
    S = tyre.longitudinal_force(kappa, N, el.B, el.C, el.fa, el.E, ops)
    M = tyre.rolling_resistance_torque(N, -c.spin, c.rolling_radius, el.f_roll, el.v_reg, ops)
    return N, S, M


def elastic_loads(c: TorusContact, lateral: float, law: Tyre, el: ElasticTyre,
                  ops=tyre.MATH) -> ElasticLoads:
    """Forces and couples of an elastic tyre at contact ``c`` with lateral force ``lateral`` (N).

    ``ops``: :data:`moto_exu.tyre.MATH` for one sample (Python floats), NUMPY for arrays.
    """
    N, S, M = _laws(c, el, ops)
    force = (np.multiply.outer(N, UP) + np.multiply(np.expand_dims(S, -1), c.forward)
             + np.multiply(np.expand_dims(lateral, -1), c.right))
    torque = (_cross(c.arm, force)
              + np.multiply.outer(law.trail * np.asarray(lateral), UP)
              - np.expand_dims(M, -1) * c.axle)
    return ElasticLoads(normal=N, longitudinal=S, lateral=lateral, rolling=M, force=force,
                        torque=torque)


def elastic_loads_floats(c: TorusContact, lateral: float, law: Tyre,
                         el: ElasticTyre) -> ElasticLoads:
    """:func:`elastic_loads` of one sample in Python floats (``c`` of
    :func:`torus_contact_floats`; force and torque as 3-tuples), the same laws."""
    N, S, M = _laws(c, el, tyre.MATH)
    f, r = c.forward, c.right
    force = (N + S * f[0] + lateral * r[0], S * f[1] + lateral * r[1],
             S * f[2] + lateral * r[2])
    t = ns.cross(c.arm, force)
    a = c.axle
    torque = (t[0] + law.trail * lateral - M * a[0], t[1] - M * a[1], t[2] - M * a[2])
    return ElasticLoads(normal=N, longitudinal=S, lateral=lateral, rolling=M, force=force,
                        torque=torque)


def elastic_lateral_rate(c: TorusContact, lateral, normal, law: Tyre):
    """dF/dt (N/s) of the lateral force F, :func:`moto_exu.tyre.lateral_force_rate` towards
    ``(C1 slip + C2 camber) N`` multiplied through by the speed u, so that it also holds at
    standstill (where the tyre is a lateral spring of stiffness C1 N / sigma)."""
    camber_part = tyre.lateral_force(0.0, c.camber, normal, law.C1, law.C2)
    return (tyre.lateral_force_rate(lateral, camber_part, c.speed, law.sigma)
            + tyre.lateral_force(-c.slip_velocity, 0.0, normal, law.C1, law.C2) / law.sigma)


def add_elastic(mbs, road: int, hub: int, node: int, wheel: Wheel, radius: float,
                load: float, applied: ns.GeneralisedLoads | None = None) -> dict:
    """The elastic toroidal tyre: no constraint; every contact force a load on the wheel's
    node and the lateral force's rate, parts of ``applied`` (the model's
    :class:`~moto_exu.multibody.nodestates.GeneralisedLoads`; else the tyre's own, attached
    here).

    ``radius`` (the rolling radius ``wheel.radius + wheel.crown``) and ``load`` (the static
    load) are not used: the torus is ``wheel``'s, the load the radial law's.
    """
    law, el = wheel.tyre, wheel.elastic
    if law is None:
        raise ParameterError(f"wheel '{wheel.body.name}': an elastic tyre needs Wheel.tyre "
                             "(its lateral law: C1, C2, sigma, trail)")
    state = mbs.AddNode(ei.NodeGenericODE1(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                                           numberOfODE1Coordinates=1))
    own = applied is None
    applied = applied or ns.GeneralisedLoads(ns.NodeStates([node]))
    index: list[int] = []  # the lateral state's ODE1 index, known once assembled
    key = ("elastic", node)

    # Exudyn asks for the loads and the rate at one state in turn: the kinematics and loads
    # are computed once per state (the snapshot's memo), the contact once per node state
    def at(snap: ns.Snapshot) -> tuple[TorusContact, ElasticLoads]:
        found = snap.memo.get(key)
        if found is None:
            if not index:
                index.append(mbs.GetNodeODE1Index(state))
            c = snap.geometry.get(key)
            if c is None:
                c = snap.geometry[key] = torus_contact_floats(snap.nodes[node], wheel.radius,
                                                              wheel.crown)
            found = snap.memo[key] = (c, elastic_loads_floats(c, snap.ode1[index[0]], law, el))
        return found

    def rate(snap: ns.Snapshot, z: float) -> float:
        c, loads = at(snap)
        return elastic_lateral_rate(c, z, loads.normal, law)

    def part(snap: ns.Snapshot):
        loads = at(snap)[1]
        return ((node, loads.force, loads.torque),)

    applied.add_rate(state, rate)
    applied.add(part)
    if own:
        applied.attach(mbs)
    return {"tyre_node": state}


CONTACTS = {"rolling": add_rolling, "tyre": add_tyre, "elastic": add_elastic}
NORMAL = 2  # the normal direction's row among a rolling-disc joint's three constraints


def kind(wheel: Wheel) -> str:
    """The contact kind of a wheel: ``"elastic"`` (``Wheel.elastic`` set), ``"rolling"``
    (no tyre) or ``"tyre"``."""
    if wheel.elastic is not None:
        return "elastic"
    return "rolling" if wheel.tyre is None else "tyre"
