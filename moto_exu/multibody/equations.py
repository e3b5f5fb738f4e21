"""The engine's equations of motion, evaluated by Exudyn at any state, and their derivatives.

Exudyn writes the model as ``M(q) q'' = f(q, q', z) - J(q)^T lambda`` with ODE1 states
``z' = h(q, q', z)`` and constraints ``c(q, q') = 0`` (the joints at position level, the
rolling contacts at velocity level). :class:`Equations` sets a state in the assembled system
and reads back M, f, h, c and the constraint Jacobian J from Exudyn's own routines
(``ComputeMassMatrix``, ``ComputeODE2RHS``, ``ComputeODE1RHS``, ``ComputeAlgebraicEquations``,
``ComputeJacobianAE``); :func:`derivative` differentiates any of them numerically by central
differences with one Richardson step (truncation error O(h^4)).
"""

from __future__ import annotations

from collections.abc import Callable

import exudyn as exu
import numpy as np

from moto_exu.multibody.engine import BikeModel, State

STEP = 1e-5  # finite-difference step, in coordinate units (m, rad, m/s, rad/s, N)
ALONG_MOTION = 1e-3  # s, step of the derivatives along the motion q' in accelerations()


class Equations:
    """Exudyn's equations of one assembled model, as functions of the state."""

    def __init__(self, model: BikeModel):
        self.model = model
        self.solver = exu.MainSolverImplicitSecondOrder()
        self.solver.InitializeSolver(model.mbs, exu.SimulationSettings())
        self.n = self.solver.GetODE2size()
        self.n1 = self.solver.GetODE1size()
        self.m = self.solver.GetAEsize()
        self.at_velocity: np.ndarray | None = None  # velocity_rows, found at the first call

    def set(self, s: State) -> None:
        """Write a state into the system's current configuration."""
        data, cur = self.model.mbs.systemData, exu.ConfigurationType.Current
        data.SetODE2Coordinates(list(s.q), configuration=cur)
        data.SetODE2Coordinates_t(list(s.v), configuration=cur)
        if self.n1:
            data.SetODE1Coordinates(list(s.z), configuration=cur)

    def mass(self, s: State) -> np.ndarray:
        """Mass matrix M(q), n x n."""
        self.set(s)
        self.solver.ComputeMassMatrix(self.model.mbs)
        return self.solver.GetSystemMassMatrix()[: self.n, : self.n].copy()

    def forces(self, s: State) -> np.ndarray:
        """Right-hand side f(q, q', z) of the second-order equations (no constraint forces)."""
        self.set(s)
        self.solver.ComputeODE2RHS(self.model.mbs)
        return self.solver.GetSystemResidual()[: self.n].copy()

    def rates(self, s: State) -> np.ndarray:
        """Right-hand side h(q, q', z) of the first-order equations."""
        if not self.n1:
            return np.zeros(0)
        self.set(s)
        self.solver.ComputeODE1RHS(self.model.mbs)
        return self.solver.GetSystemResidual()[self.n: self.n + self.n1].copy()

    def constraints(self, s: State) -> np.ndarray:
        """Constraint residuals c(q, q'): joints at position level, contacts at velocity level."""
        self.set(s)
        self.solver.ComputeAlgebraicEquations(self.model.mbs, False)
        lo = self.n + self.n1
        return self.solver.GetSystemResidual()[lo: lo + self.m].copy()

    def jacobian(self, s: State) -> np.ndarray:
        """Constraint Jacobian J(q), m x n: the directions of the constraint forces J^T lambda."""
        self.set(s)
        mbs = self.model.mbs
        self.solver.ComputeJacobianODE2RHS(mbs, scalarFactor_ODE2=0.0, scalarFactor_ODE2_t=0.0,
                                           scalarFactor_ODE1=0.0)
        self.solver.ComputeJacobianAE(mbs, scalarFactor_ODE2=1.0, scalarFactor_ODE2_t=0.0,
                                      scalarFactor_ODE1=0.0, velocityLevel=False)
        full = self.solver.GetSystemJacobian()
        lo = self.n + self.n1
        return full[: self.n, lo: lo + self.m].T.copy()


def derivative(fun: Callable[[np.ndarray], np.ndarray], x0: np.ndarray,
               step: float = STEP) -> np.ndarray:
    """Jacobian of ``fun`` at ``x0`` by central differences with one Richardson step."""
    x0 = np.asarray(x0, dtype=float)
    cols = []
    for i in range(x0.size):
        e = np.zeros_like(x0)
        e[i] = 1.0

        def central(h, e=e):
            return (fun(x0 + h * e) - fun(x0 - h * e)) / (2.0 * h)

        cols.append((4.0 * central(step / 2.0) - central(step)) / 3.0)
    if not cols:
        return np.zeros((np.size(fun(x0)), 0))
    return np.array(cols).T


def directional(fun: Callable[[np.ndarray], np.ndarray], x0: np.ndarray, d: np.ndarray,
                step: float) -> np.ndarray:
    """Derivative of ``fun`` at ``x0`` along ``d``, central differences with Richardson."""
    def central(h):
        return (fun(x0 + h * d) - fun(x0 - h * d)) / (2.0 * h)

    return (4.0 * central(step / 2.0) - central(step)) / 3.0


def with_q(s: State, q: np.ndarray) -> State:
    """The state ``s`` with other coordinates."""
    return State(q=q, v=s.v, z=s.z)


def with_v(s: State, v: np.ndarray) -> State:
    """The state ``s`` with other velocities."""
    return State(q=s.q, v=v, z=s.z)


def with_z(s: State, z: np.ndarray) -> State:
    """The state ``s`` with other first-order coordinates."""
    return State(q=s.q, v=s.v, z=z)


def accelerations(eq: Equations, s: State) -> tuple[np.ndarray, np.ndarray]:
    """Accelerations q'' and constraint forces lambda at a consistent state.

    Solves ``M a + J^T lambda = f`` with the constraints differentiated once more in time
    along the motion: ``dc/dq' a + dc/dq q' = 0`` for the contacts, ``J a + d(J q')/dq q' = 0``
    for the joints (the position-level rows, whose ``dc/dq' = 0``).
    """
    M, f, J = eq.mass(s), eq.forces(s), eq.jacobian(s)
    at_velocity = velocity_rows(eq, s)
    # the constraint terms as derivatives along q' (one direction, a longer step: they are
    # smooth, and rounding dominates at STEP)
    gamma = directional(lambda q: eq.constraints(with_q(s, q)), s.q, s.v, ALONG_MOTION)
    jv = directional(lambda q: eq.jacobian(with_q(s, q)) @ s.v, s.q, s.v, ALONG_MOTION)
    gamma = np.where(at_velocity, gamma, jv)
    n, m = eq.n, eq.m
    kkt = np.block([[M, J.T], [J, np.zeros((m, m))]])
    sol = np.linalg.solve(kkt, np.concatenate([f, -gamma]))
    return sol[:n], sol[n:]


def velocity_rows(eq: Equations, s: State) -> np.ndarray:
    """Which constraint rows are written at velocity level (they depend on q'): found at the
    first state asked (a row's level is its joint's kind, not the state's), then kept."""
    if eq.at_velocity is None:
        c_v = derivative(lambda v: eq.constraints(with_v(s, v)), s.v)
        eq.at_velocity = np.abs(c_v).max(axis=1) > 1e-9
    return eq.at_velocity.copy()
