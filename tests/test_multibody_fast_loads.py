"""The user-function loads' fast paths against the reference computations.

Checks: the nodes' kinematics of ``nodestates.NodeStates`` (from the coordinates) against
Exudyn's own node outputs; the torus contact and the elastic tyre's loads in Python floats
against the numpy array versions (``contact.torus_contact``, ``contact.elastic_loads`` with
``tyre.NUMPY``), and the chain's run against ``loads.chain_run``, each to 1e-12; the
generalised forces of a torque on a node against Exudyn's own ``LoadTorqueVector``; the
loads kept per state give the same right-hand side at a state seen before, after another
state, and after new inputs at the same state, as a model that never saw the other; with
``nodestates.numerical_jacobian`` the loads' derivative is in Exudyn's Jacobian.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest
from exudyn import itemInterface as ei
from exudyn.rigidBodyUtilities import RotXYZ2RotationMatrix

from moto_exu import load_bike, tyre
from moto_exu.multibody import contact, loads
from moto_exu.multibody.engine import State, build, straight_running
from moto_exu.multibody.equations import Equations, with_q
from moto_exu.multibody.motorcycle import motorcycle_layout
from moto_exu.multibody.nodestates import (
    GeneralisedLoads,
    Node,
    NodeStates,
    numerical_jacobian,
)

CUR = exu.ConfigurationType.Current
OUT = exu.OutputVariableType
TOL = 1e-12


@pytest.fixture(scope="module")
def model():
    layout = motorcycle_layout(load_bike("aprilia_250_1998"))
    return build(layout, steer_input=True, drive_input=True)


def _disturbed(model, seed: int) -> State:
    """Straight running at 30 m/s with every coordinate, velocity and tyre state moved."""
    rng = np.random.default_rng(seed)
    s = straight_running(model, 30.0)
    return State(q=s.q + rng.normal(0.0, 0.02, s.q.size),
                 v=s.v + rng.normal(0.0, 0.5, s.v.size),
                 z=s.z + rng.normal(0.0, 100.0, s.z.size))


def _set(model, s: State) -> None:
    data = model.mbs.systemData
    data.SetODE2Coordinates(list(s.q), configuration=CUR)
    data.SetODE2Coordinates_t(list(s.v), configuration=CUR)
    data.SetODE1Coordinates(list(s.z), configuration=CUR)


@pytest.mark.parametrize("output", ["Position", "Velocity", "RotationMatrix",
                                    "AngularVelocity"])
def test_node_states_equal_exudyn_node_outputs(model, output):
    _set(model, _disturbed(model, 1))
    snap = NodeStates(model.nodes.values()).get(model.mbs)
    worst = 0.0
    for node in model.nodes.values():
        n = snap.nodes[node]
        ours = {"Position": n.position, "Velocity": n.velocity,
                "RotationMatrix": np.ravel(n.rotation), "AngularVelocity": n.omega}[output]
        exact = np.ravel(model.mbs.GetNodeOutput(node, getattr(OUT, output), configuration=CUR))
        worst = max(worst, float(np.abs(np.asarray(ours) - exact).max()))
    assert worst < TOL


def _hubs(n: int = 40, seed: int = 2):
    """Random hub states: yaw, roll up to 0.9 rad and spin; velocities; heights near the
    rolling radius."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        angles = [rng.uniform(-np.pi, np.pi), rng.uniform(-0.9, 0.9), rng.uniform(-np.pi, np.pi)]
        rot = np.asarray(RotXYZ2RotationMatrix(angles))
        position = np.array([rng.uniform(0.2, 0.3), rng.normal(0, 10), rng.normal(0, 10)])
        velocity = rng.normal(0.0, 1.0, 3) + np.array([0.0, 30.0, 0.0])
        omega = rng.normal(0.0, 5.0, 3) + 100.0 * rot[:, 2]
        out.append((position, velocity, rot, omega))
    return out


def _arrays(hubs):
    return tuple(np.array([h[i] for h in hubs]) for i in range(4))


RADIUS, CROWN = 0.22, 0.06  # m


def _node(hub) -> Node:
    p, v, r, w = hub
    return Node(tuple(p), tuple(v), tuple(map(tuple, r)), tuple(w))


@pytest.mark.parametrize("field", [f.name for f in contact.TorusContact.__dataclass_fields__
                                   .values()])
def test_torus_contact_in_floats_equals_the_array_version(field):
    hubs = _hubs()
    reference = getattr(contact.torus_contact(*_arrays(hubs), RADIUS, CROWN), field)
    fast = np.array([getattr(contact.torus_contact_floats(_node(h), RADIUS, CROWN), field)
                     for h in hubs])
    assert np.abs(fast - reference).max() < TOL * max(1.0, np.abs(reference).max())


@pytest.mark.parametrize("field", ["normal", "longitudinal", "rolling", "force", "torque"])
def test_elastic_loads_in_floats_equal_the_array_version(model, field):
    wheel = model.layout.rear_wheel
    hubs = _hubs(seed=3)
    arrays = _arrays(hubs)
    # heights that deflect the tyre by 0 to 15 mm, so that every law acts
    arrays[0][:, 0] = np.linspace(0.0, 0.015, len(hubs))
    lateral = np.linspace(-800.0, 800.0, len(hubs))
    c = contact.torus_contact(*arrays, wheel.radius, wheel.crown)
    arrays[0][:, 0] += wheel.radius * np.cos(c.camber) + wheel.crown - 0.015
    c = contact.torus_contact(*arrays, wheel.radius, wheel.crown)
    reference = getattr(contact.elastic_loads(c, lateral, wheel.tyre, wheel.elastic,
                                              tyre.NUMPY), field)
    fast = []
    for k in range(len(hubs)):
        hub = tuple(a[k] for a in arrays)
        cf = contact.torus_contact_floats(_node(hub), wheel.radius, wheel.crown)
        fast.append(getattr(contact.elastic_loads_floats(cf, float(lateral[k]), wheel.tyre,
                                                         wheel.elastic), field))
    assert np.abs(np.asarray(reference)).max() > 1.0  # the loads act
    assert np.abs(np.array(fast) - reference).max() < TOL * np.abs(reference).max()


def test_generalised_torque_equals_exudyn_torque_load():
    """A torque as the generalised forces of GeneralisedLoads and as a LoadTorqueVector."""
    torque = (1.0, -2.0, 3.0)
    rhs = []
    for as_part in (True, False):
        mbs = exu.SystemContainer().AddSystem()
        node = mbs.AddNode(ei.NodeRigidBodyRxyz(referenceCoordinates=[0.1, 0.2, 0.3, 0.4,
                                                                       -0.5, 0.6]))
        mbs.AddObject(ei.ObjectRigidBody(mass=1.0, nodeNumber=node,
                                         inertia=[1.0, 1.0, 1.0, 0.0, 0.0, 0.0]))
        if as_part:
            applied = GeneralisedLoads(NodeStates([node]))
            applied.add(lambda snap, node=node: ((node, None, torque),))
            applied.attach(mbs)
        else:
            marker = mbs.AddMarker(ei.MarkerNodeRigid(nodeNumber=node))
            mbs.AddLoad(ei.LoadTorqueVector(markerNumber=marker, loadVector=list(torque)))
        mbs.Assemble()
        solver = exu.MainSolverImplicitSecondOrder()
        solver.InitializeSolver(mbs, exu.SimulationSettings())
        mbs.systemData.SetODE2Coordinates([0.01, 0.02, 0.03, 0.3, 0.2, -1.1], configuration=CUR)
        solver.ComputeODE2RHS(mbs)
        rhs.append(np.array(solver.GetSystemResidual()))
    assert np.abs(rhs[0] - rhs[1]).max() < TOL


def test_chain_run_in_floats_equals_chain_run():
    hub = (0.31, 1.2, -0.05)
    rot = np.asarray(RotXYZ2RotationMatrix([0.3, -0.4, 0.1]))
    rear = Node((0.7, 1.8, 0.0), (0.0, 0.0, 0.0), tuple(map(tuple, rot)), (0.0, 0.0, 0.0))
    pinion = (0.62, 1.9, -0.04)
    reference = loads.chain_run(np.array(hub), np.array(pinion), rot, 0.1, 0.04)
    fast = loads._chain_run_floats(hub, pinion, rear, 0.1, 0.04)
    assert max(np.abs(np.asarray(f) - r).max() for f, r in zip(fast, reference,
                                                                strict=True)) < TOL


def _after_and_fresh(model, a: State, b: State) -> tuple[np.ndarray, np.ndarray]:
    """The right-hand side (forces, rates) at ``a`` right after one at ``b``, and that of a
    fresh model with the same inputs that saw ``a`` only."""
    eq = Equations(model)
    eq.forces(b), eq.rates(b)
    again = np.concatenate([eq.forces(a), eq.rates(a)])
    fresh = build(model.layout, steer_input=True, drive_input=True)
    fresh.inputs.update(model.inputs)
    eq_fresh = Equations(fresh)
    return again, np.concatenate([eq_fresh.forces(a), eq_fresh.rates(a)])


def test_loads_kept_per_state_are_not_stale(model):
    """The right-hand side at state a after state b equals that of a model that saw a only."""
    a, b = _disturbed(model, 4), _disturbed(model, 5)
    model.inputs.update(steer_torque=3.0, drive_torque=40.0, brake_front=5.0, brake_rear=2.0)
    assert np.array_equal(*_after_and_fresh(model, a, b))


def test_loads_after_a_change_of_the_tyre_states_alone_are_fresh(model):
    """At state a after a state differing only in the tyre states (the nodes' kinematics and
    contact geometry then kept), the right-hand side equals that of a model that saw a only."""
    a = _disturbed(model, 7)
    model.inputs.update(steer_torque=2.0, drive_torque=30.0, brake_front=4.0, brake_rear=1.0)
    assert np.array_equal(*_after_and_fresh(model, a, State(q=a.q, v=a.v, z=a.z + 150.0)))


def test_loads_follow_the_inputs_at_an_unchanged_state(model):
    """New inputs at the same state give the right-hand side of a model built with them."""
    s = _disturbed(model, 6)
    eq = Equations(model)
    model.inputs.update(steer_torque=0.0, drive_torque=0.0, brake_front=0.0, brake_rear=0.0)
    eq.forces(s)
    model.inputs.update(steer_torque=-4.0, drive_torque=60.0, brake_front=8.0, brake_rear=3.0)
    changed = eq.forces(s)
    fresh = build(model.layout, steer_input=True, drive_input=True)
    fresh.inputs.update(model.inputs)
    assert np.array_equal(changed, Equations(fresh).forces(s))


def test_numerical_jacobian_holds_the_tyre_stiffness(model):
    """With the loads in Exudyn's Jacobian its rear-wheel height entry changes by the
    loads' own derivative (central differences of the right-hand side): the radial
    stiffness."""
    s = straight_running(model, 20.0)
    i = model.coordinates("rear_wheel")[0]
    s.q[i] -= 0.005  # the rear tyre deflected
    eq = Equations(model)
    entry = []
    for on in (False, True):
        numerical_jacobian(model.mbs, on)
        eq.set(s)
        eq.solver.ComputeJacobianODE2RHS(model.mbs, 1.0, 0.0, 1.0)
        entry.append(np.array(eq.solver.GetSystemJacobian())[i, i])
    numerical_jacobian(model.mbs, False)
    h = np.zeros(s.q.size)
    h[i] = 1e-6
    slope = (eq.forces(with_q(s, s.q + h)) - eq.forces(with_q(s, s.q - h)))[i] / 2e-6
    assert abs(entry[1] - entry[0] - slope) < 1e-6 * abs(slope)
