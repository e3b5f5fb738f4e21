"""The rigid nodes' kinematics at the system's current state, computed once per state for
every user-function load of the multibody engine.

Exudyn asks each load's user function in turn at one state (and again at every Newton
iteration); reading each node's outputs through ``GetNodeOutput`` in each of them, with numpy
on 3-vectors, was most of a ride's time. :class:`NodeStates` reads the system's coordinates
(three calls), keys them by their exact bytes, and gives every ``NodeRigidBodyRxyz`` node's
position, velocity, rotation matrix and angular velocity as Python floats from its
reference coordinates (Tait-Bryan x-y-z: ``R = Rx(a) Ry(b) Rz(c)``, ``omega = G(a, b)
(a', b', c')``, Exudyn's own definitions). :attr:`Snapshot.memo` holds what a load computed at
that state, shared by the callbacks that need it (force, torque, rate); a state that differs
from the last in the ODE1 coordinates alone (Exudyn's differences for their Jacobian) keeps
its nodes and :attr:`Snapshot.geometry` (a tyre's contact).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn import itemInterface as ei

CUR = exu.ConfigurationType.Current

JACOBIAN = "generalised_loads_jacobian"  # mbs.variables key: the object and its zero Jacobian
Vec = tuple[float, float, float]
Mat = tuple[Vec, Vec, Vec]  # rows


class Node:
    """One rigid node at one state: position and velocity (m, m/s), the rotation matrix
    (rows), the angular velocity (rad/s), engine axes; ``sc``: sin and cos of its first two
    angles (for :meth:`generalised_torque`)."""

    __slots__ = ("position", "velocity", "rotation", "omega", "sc")

    def __init__(self, position: Vec, velocity: Vec, rotation: Mat, omega: Vec,
                 sc: tuple = (0.0, 1.0, 0.0, 1.0)):
        self.position, self.velocity, self.rotation, self.omega = (position, velocity,
                                                                   rotation, omega)
        self.sc = sc

    def column(self, j: int) -> Vec:
        """The rotation applied to the local axis j (its column j)."""
        r = self.rotation
        return (r[0][j], r[1][j], r[2][j])

    def generalised_torque(self, torque: Vec) -> Vec:
        """The generalised forces on the three angles of a torque (global, N m): ``G^T
        torque`` with ``omega = G (a', b', c')``."""
        sa, ca, sb, cb = self.sc
        t0, t1, t2 = torque
        return (t0, ca * t1 + sa * t2, sb * t0 - sa * cb * t1 + ca * cb * t2)


@dataclass
class Snapshot:
    """The nodes (by their number) and the ODE1 coordinates at one state; ``memo`` for the
    loads' own results at it, ``geometry`` for what depends on the nodes alone (shared by
    the snapshots of the same coordinates and velocities, e.g. Exudyn's differences in the
    ODE1 coordinates)."""

    nodes: dict
    ode1: list
    memo: dict = field(default_factory=dict)
    geometry: dict = field(default_factory=dict)


def _node(ref, q, v, i: int) -> Node:
    a, b, c = ref[3] + q[i + 3], ref[4] + q[i + 4], ref[5] + q[i + 5]
    sa, ca, sb, cb, sc, cc = (math.sin(a), math.cos(a), math.sin(b), math.cos(b),
                              math.sin(c), math.cos(c))
    rotation = ((cb * cc, -cb * sc, sb),
                (ca * sc + sa * sb * cc, ca * cc - sa * sb * sc, -sa * cb),
                (sa * sc - ca * sb * cc, sa * cc + ca * sb * sc, ca * cb))
    da, db, dc = v[i + 3], v[i + 4], v[i + 5]
    omega = (da + sb * dc, ca * db - sa * cb * dc, sa * db + ca * cb * dc)
    return Node((ref[0] + q[i], ref[1] + q[i + 1], ref[2] + q[i + 2]),
                (v[i], v[i + 1], v[i + 2]), rotation, omega, (sa, ca, sb, cb))


class NodeStates:
    """The current state of a model's rigid nodes (``nodes``: node numbers, each a
    ``NodeRigidBodyRxyz``), one :class:`Snapshot` per exact state; the indices are read at
    the first call (the system assembled)."""

    def __init__(self, nodes):
        self.numbers = tuple(nodes)
        self._index: dict | None = None
        self._system_order = False  # the nodes' coordinates are the whole ODE2 vector, in order
        self._key: tuple | None = None
        self._snapshot: Snapshot | None = None
        self._mbs = self._data = None

    def _indices(self, mbs) -> dict:
        if self._index is None:
            self._index = {n: (mbs.GetNodeODE2Index(n),
                               tuple(float(x) for x in
                                     mbs.GetNodeParameter(n, "referenceCoordinates")))
                           for n in self.numbers}
            starts = [i for i, _ in self._index.values()]
            self._system_order = (starts == list(range(0, 6 * len(starts), 6)) and
                                  mbs.systemData.GetODE2Coordinates(CUR).size == 6 * len(starts))
        return self._index

    def _system_data(self, mbs):
        if mbs is not self._mbs:
            self._mbs, self._data = mbs, mbs.systemData
        return self._data

    def get(self, mbs) -> Snapshot:
        """The snapshot of ``mbs``'s current state (the last one if the state is unchanged)."""
        data = self._system_data(mbs)
        # positional arguments: pybind11's keyword parsing costs more than the copy
        q = data.GetODE2Coordinates(CUR).tolist()
        v = data.GetODE2Coordinates_t(CUR).tolist()
        z = data.GetODE1Coordinates(CUR).tolist()
        key = (q, v, z)
        if key != self._key:
            self._indices(mbs)
            self._key, self._snapshot = key, self._new(q, v, z, self._nodes_of)
        return self._snapshot

    def _nodes_of(self, q: list, v: list) -> dict:
        return {n: _node(ref, q, v, i) for n, (i, ref) in self._index.items()}

    def _nodes_in_order(self, q: list, v: list) -> dict:
        return {n: _node(self._index[n][1], q, v, 6 * k) for k, n in enumerate(self.numbers)}

    def _new(self, q: list, v: list, z: list, nodes_of) -> Snapshot:
        """A snapshot at (q, v, z); the nodes and their geometry those of the last snapshot
        when only z differs (the same lists of floats: the same nodes)."""
        last = self._snapshot
        if last is not None and self._key is not None and self._key[0] == q and \
                self._key[1] == v:
            return Snapshot(nodes=last.nodes, ode1=z, geometry=last.geometry)
        return Snapshot(nodes=nodes_of(q, v), ode1=z)

    def of(self, mbs, q: list, v: list) -> Snapshot:
        """The snapshot at the nodes' coordinates ``q`` and velocities ``v`` (lists, the
        nodes in :attr:`numbers` order, six each) and ``mbs``'s current ODE1 coordinates."""
        self._indices(mbs)
        z = self._system_data(mbs).GetODE1Coordinates(CUR).tolist()
        if not self._system_order:
            return Snapshot(nodes=self._nodes_in_order(q, v), ode1=z)
        key = (q, v, z)
        if key != self._key:
            self._key, self._snapshot = key, self._new(q, v, z, self._nodes_in_order)
        return self._snapshot


class GeneralisedLoads:
    """Loads on the rigid nodes of :attr:`states` as the generalised forces of one
    ``ObjectGenericODE2`` on all of them, and first-order states' rates as one
    ``ObjectGenericODE1`` on their nodes: one Python call each per evaluation.

    Each part, ``part(snapshot)``, gives ``(node, force, torque)`` triples, a force (N,
    global, at the node's position) and a torque (N m, global), either None. The loads are
    not in Exudyn's Jacobian (a zero Jacobian function, as loads without
    ``computeLoadsJacobian``): measured on the reference motorcycle's ride, its numerical
    Jacobian saves a sixth of the Newton iterations and costs four times the time. Each rate,
    ``rate(snapshot, z)``, gives the rate of its ``NodeGenericODE1`` node's one coordinate z.
    """

    def __init__(self, states: NodeStates):
        self.states = states
        self.parts: list = []
        self.rates: list = []  # (ODE1 node, rate)

    def add(self, part) -> None:
        """Add a part: ``part(snapshot) -> iterable of (node, force, torque)``."""
        self.parts.append(part)

    def add_rate(self, node: int, rate) -> None:
        """Add the rate of a one-coordinate ODE1 node: ``rate(snapshot, z) -> float``."""
        self.rates.append((node, rate))

    def attach(self, mbs) -> None:
        """Add the ``ObjectGenericODE1`` of the rates and the ``ObjectGenericODE2`` of the
        parts (each only if any)."""
        if self.rates:
            def rhs(mbs_, t, item, z):
                snap = self.states.get(mbs_)
                return [rate(snap, z[k]) for k, (_, rate) in enumerate(self.rates)]

            mbs.AddObject(ei.ObjectGenericODE1(nodeNumbers=[n for n, _ in self.rates],
                                               rhsUserFunction=rhs))
        if not self.parts:
            return
        n = 6 * len(self.states.numbers)
        zero = np.zeros((n, n))
        offset = {node: 6 * k for k, node in enumerate(self.states.numbers)}

        def force(mbs_, t, item, q, q_t):
            snap = self.states.of(mbs_, q, q_t)
            out = [0.0] * n
            for part in self.parts:
                for node, f, torque in part(snap):
                    i = offset[node]
                    if f is not None:
                        out[i] += f[0]
                        out[i + 1] += f[1]
                        out[i + 2] += f[2]
                    if torque is not None:
                        g = snap.nodes[node].generalised_torque(torque)
                        out[i + 3] += g[0]
                        out[i + 4] += g[1]
                        out[i + 5] += g[2]
            return out

        def no_jacobian(*args):
            return zero

        item = mbs.AddObject(ei.ObjectGenericODE2(
            nodeNumbers=list(self.states.numbers), massMatrix=zero, stiffnessMatrix=zero,
            dampingMatrix=zero, forceVector=np.zeros(n), forceUserFunction=force,
            jacobianUserFunction=no_jacobian))
        mbs.variables[JACOBIAN] = (item, no_jacobian)


def numerical_jacobian(mbs, on: bool) -> None:
    """Put the loads of a model's :class:`GeneralisedLoads` into Exudyn's Jacobian (its
    numerical differences of the whole generalised force, on) or leave them out (off, the
    default), as ``computeLoadsJacobian`` does for loads; nothing without such loads."""
    if JACOBIAN in mbs.variables:
        item, no_jacobian = mbs.variables[JACOBIAN]
        mbs.SetObjectParameter(item, "jacobianUserFunction", 0 if on else no_jacobian)


def dot(a: Vec, b: Vec) -> float:
    """Scalar product of two 3-vectors."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Vec, b: Vec) -> Vec:
    """Cross product of two 3-vectors."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def sub(a: Vec, b: Vec) -> Vec:
    """a - b."""
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def add(a: Vec, b: Vec) -> Vec:
    """a + b."""
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def scale(s: float, a: Vec) -> Vec:
    """s a."""
    return (s * a[0], s * a[1], s * a[2])


def apply(r: Mat, a: Vec) -> Vec:
    """The rotation (rows) applied to a."""
    return (dot(r[0], a), dot(r[1], a), dot(r[2], a))
