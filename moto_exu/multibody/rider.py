"""The virtual rider of the multibody engine: the steering torque for the path, the drive and
brake torques for the speed (docs/rider.md).

Steering torque is the only lateral input (no rider lean). With ``y`` the rider's senses
(:func:`sense_names`: the lateral offset and course error of the whole centre of mass's
ground point from the path, roll, steer, the sideways velocity, yaw, roll and steer rates,
the tyres' lateral forces, SAE signs, > 0 to the right; then the forward speed and every
body's height, pitch and their rates and the wheels' spins) and ``y_ref`` the same senses of
the engine's own steady turn at the manoeuvre's speed and roll::

    tau = tau_ff(U, phi_ref) - G(U, phi_ref) (y - y_ref) - sum_i Kw_i(U, phi_ref) w(k + i)

- ``tau_ff``: the steady-turn steering torque of the engine (:func:`steady_turn`: on the
  tyre force element, or on elastic tyres), tabulated once on a (speed, roll) grid
  (:class:`FeedforwardTable`);
- ``G``: a discrete LQR (:func:`design_at`) on the engine's linearisation about straight
  running or the steady turn (:func:`moto_exu.multibody.linearise.linearise`, turning axes,
  the steer-torque column), less its neutral directions (the contact heights, the wheels'
  spin angles, the shift along the path), with the speed law's speed feedback closed and
  Bryson's weights (:class:`Weights`); full-state gains written on the senses, designed on
  a (speed, roll) grid and interpolated; optionally (elastic tyres) also about the
  quasi-steady braked turns (:func:`moto_exu.multibody.trim.braked_turn`) up to the
  manoeuvre's hardest front braking, interpolated in the front brake torque applied;
- ``Kw_i``: the LQ preview gains (the same Riccati solution) on the course-rate defect ahead,
  ``w = U (kappa_trim(U, phi_ref) - kappa_path)``: how much faster the steady turn at the
  manoeuvre's roll turns than the path does.

Longitudinal (:class:`SpeedLaw`): the in-plane drive's speed controller, ``F = Bf + Br +
m (kp e_x + kd e_u)`` with the manoeuvre's rim forces as feed-forward, its load guard (both
wheels keep 5 % of the load) and rear-grip limit; F >= 0 drives the rear wheel, F < 0 brakes
both as the manoeuvre splits its braking.

Axes: the engine's (x up, y forward, z left); the road plane's (y, z) are the track's ISO
(x east, y north), so a heading is the engine's first Tait-Bryan angle (docs/rider.md).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg as sla
from scipy.interpolate import RectBivariateSpline

from moto_exu.multibody.engine import BikeModel, State, straight_running
from moto_exu.multibody.equations import Equations
from moto_exu.multibody.linearise import linearise
from moto_exu.multibody.senses import (
    WHEELS,
    body_masses,
    lateral_count,
    read_state,
    sense_names,
)
from moto_exu.multibody.speed_law import SpeedLaw
from moto_exu.multibody.trim import (
    Straight,
    Trim,
    braked_turn,
    off_the_stops,
    steady_turn,
    straight_equilibrium,
    turn_kind,
)
from moto_exu.multibody.turn import TrimError
from moto_exu.tyre import longitudinal_adherence

RIDER_DT = 0.01  # s, the rider's sample time (zero-order hold), docs/rider.md
LATERAL_TOL = 0.5  # m, Bryson: the largest acceptable offset from the path
ROLL_TOL = 0.03  # rad, Bryson: the largest acceptable roll error
TORQUE_TOL = 20.0  # N m, Bryson: the largest feedback torque (10-20 % of a rider's 100-200)
PREVIEW_TOL = 0.01  # 1, the preview's truncated tail relative to its full sum
PREVIEW_MAX = 5.0  # s, the longest preview
SENSE_STEP = 1e-6  # reduced-state units, central differences of the senses
INVARIANCE_TOL = 1e-8  # relative: the neutral directions' image under A must vanish
BRAKE_LEVELS = (0.5, 1.0)  # the braked designs' brakes, fractions of the hardest's
UP = np.array([1.0, 0.0, 0.0])  # engine axes: x up, y forward, z left


class RiderError(ValueError):
    """A rider that cannot be designed for this model (one line saying why)."""


@dataclass(frozen=True)
class FeedforwardTable:
    """Steady turns of the engine on a (speed, roll) grid, as splines in speed and roll.

    The lateral quantities are odd in roll and the drive torque even: the grid's rolls are
    >= 0 and the splines are fitted through the mirrored table (smooth through zero roll).
    """

    speeds: np.ndarray  # m/s
    rolls: np.ndarray  # rad, >= 0, starting at 0
    steer_torque: np.ndarray  # N m, (speeds, rolls)
    curvature: np.ndarray  # 1/m, > 0 right, of the centre of mass's ground path
    drive_torque: np.ndarray  # N m
    senses: np.ndarray  # (speeds, rolls, senses)
    lateral: int  # the first ``lateral`` senses are odd in roll, the others even

    @classmethod
    def build(cls, model: BikeModel, speeds, rolls, eq: Equations | None = None,
              known: dict | None = None) -> FeedforwardTable:
        """Solve every steady turn, continuing in roll from the last one at each speed;
        ``known``: turns already solved, by (speed, roll)."""
        eq = eq or Equations(model)
        speeds, rolls = np.asarray(speeds, dtype=float), np.asarray(rolls, dtype=float)
        if rolls[0] != 0.0 or np.any(np.diff(rolls) <= 0.0) or np.any(np.diff(speeds) <= 0.0):
            raise RiderError(f"{model.layout.name}: the table's rolls must start at 0 and "
                             "both grids increase")
        known = known or {}
        trims = [[None] * rolls.size for _ in speeds]
        for i, v in enumerate(speeds):
            straight = straight_equilibrium(model, eq, float(v)) \
                if turn_kind(model) == "elastic" else None
            for j, phi in enumerate(rolls):
                trims[i][j] = known.get((float(v), float(phi))) or steady_turn(
                    model, float(v), float(phi), eq, trims[i][:j], straight)
        model.inputs["steer_torque"] = model.inputs["drive_torque"] = 0.0

        def grid(f):
            return np.array([[f(t) for t in row] for row in trims])

        return cls(speeds, rolls, grid(lambda t: t.steer_torque),
                   grid(lambda t: t.curvature), grid(lambda t: t.drive_torque),
                   np.array([[t.senses for t in row] for row in trims]), lateral_count(model))

    def _spline(self, values: np.ndarray, odd: bool) -> RectBivariateSpline:
        rolls = np.concatenate([-self.rolls[:0:-1], self.rolls])
        mirrored = np.hstack([(-1.0 if odd else 1.0) * values[:, :0:-1], values])
        kx, ky = min(3, self.speeds.size - 1), min(3, rolls.size - 1)
        return RectBivariateSpline(self.speeds, rolls, mirrored, kx=kx, ky=ky)

    def splines(self) -> dict:
        """Splines of (speed, roll): steer_torque, curvature, drive_torque and each sense."""
        out = {"steer_torque": self._spline(self.steer_torque, True),
               "curvature": self._spline(self.curvature, True),
               "drive_torque": self._spline(self.drive_torque, False)}
        for k in range(self.senses.shape[2]):
            out[k] = self._spline(self.senses[:, :, k], k < self.lateral)
        return out


# ---------------------------------------------------------------- the lateral design

@dataclass(frozen=True)
class Weights:
    """Bryson's rule: each weighted quantity's largest acceptable value (docs/rider.md).

    ``Q = C^T diag(1 / tol^2) C`` on the senses named here (the others unweighted),
    ``R = 1 / torque^2``.
    """

    lateral: float = LATERAL_TOL  # m
    roll: float = ROLL_TOL  # rad
    torque: float = TORQUE_TOL  # N m

    def sense_weights(self, names) -> np.ndarray:
        """1 / tol^2 per sense (0: unweighted)."""
        tol = {"lateral": self.lateral, "roll": self.roll}
        return np.array([1.0 / tol[n] ** 2 if n in tol else 0.0 for n in names])


def _straight(model: BikeModel, eq: Equations, speed: float,
              straight: Straight | None = None) -> State:
    """Straight running: the reference configuration, or the sagged one on elastic tyres
    (``straight`` when already solved); the model's inputs set to hold it."""
    for name in ("steer_torque", "brake_front", "brake_rear"):
        model.inputs[name] = 0.0
    if turn_kind(model) == "elastic":
        straight = straight or straight_equilibrium(model, eq, speed)
        model.inputs["drive_torque"] = straight.drive_torque
        return straight.state
    model.inputs["drive_torque"] = 0.0
    return straight_running(model, speed)


def mirror(model: BikeModel) -> np.ndarray:
    """The reflection in the plane of symmetry on a full state (q, v, z), as signs: each
    node's lateral position (engine z), yaw and roll, and the tyres' forces change sign."""
    d = np.ones(model.n_ode2)
    for name in model.nodes:
        idx = model.coordinates(name)
        d[idx[[2, 3, 4]]] = -1.0
    return np.concatenate([d, d, -np.ones(model.n_ode1)])


def _sense_matrix(model: BikeModel, eq: Equations, s0: State, columns: np.ndarray,
                  masses) -> np.ndarray:
    """d senses / d x along each full-state column (q, v, z), central differences, against
    the straight path through the state's centre of mass along its ground velocity."""
    n, n1 = model.n_ode2, model.n_ode1
    base = read_state(model, eq, s0, masses)
    point, tangent = base.com, math.atan2(base.velocity[1], base.velocity[0])

    def senses(d) -> np.ndarray:
        s = State(s0.q + d[:n], s0.v + d[n:2 * n], s0.z + d[2 * n:2 * n + n1])
        return read_state(model, eq, s, masses).senses(point, tangent)

    h = SENSE_STEP
    return np.array([(senses(h * c) - senses(-h * c)) / (2.0 * h) for c in columns.T]).T


def _discrete(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation: (e^{A dt}, int_0^dt e^{A t} dt B)."""
    n, m = A.shape[0], B.shape[1]
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = A * dt, B * dt
    e = sla.expm(block)
    return e[:n, :n], e[:n, n:]


@dataclass(frozen=True)
class LateralDesign:
    """The rider's steering loop at one speed and roll: the engine's linear model there (the
    speed loop closed), its discrete LQR and the preview gains (docs/rider.md)."""

    speed: float  # m/s
    roll: float  # rad, >= 0
    dt: float  # s
    names: tuple[str, ...]  # the senses
    A_open: np.ndarray  # 1/s, the linearisation less its neutral directions
    A: np.ndarray  # 1/s, the same with the speed law's speed feedback closed
    B: np.ndarray  # (n, 1), steering torque column, per N m
    E: np.ndarray  # (n, 1), the course-rate defect's column, per rad/s
    C: np.ndarray  # senses from the states
    Ad: np.ndarray
    Bd: np.ndarray
    Ed: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    P: np.ndarray  # the discrete Riccati equation's stabilising solution
    K: np.ndarray  # (1, n): tau = -K x
    gains: np.ndarray  # (senses,): tau = -gains . (y - y_ref), N m per sense unit
    preview: np.ndarray  # (N,): tau -= preview . w[k:k+N], N m per rad/s
    trim: Trim | None = None  # the steady (or braked) turn it was designed about (None:
    # straight running)
    # a braked design's operating point less the steady turn's at its speed and roll: the
    # steering torque (N m) and the senses
    offset_torque: float = 0.0
    offset_senses: np.ndarray | None = None

    @property
    def brake_front(self) -> float:
        """The front brake torque (N m) of the braked turn it was designed about, else 0."""
        return self.trim.brake_front if self.trim is not None else 0.0

    def poles(self) -> np.ndarray:
        """The closed loop's eigenvalues as continuous rates, log(z) / dt, 1/s."""
        z = np.linalg.eigvals(self.Ad - self.Bd @ self.K)
        return np.log(z.astype(complex)) / self.dt

    def riccati_residual(self) -> float:
        """|A'PA - P - A'PB (R + B'PB)^-1 B'PA + Q| relative to |P| (max norms)."""
        Ad, Bd, P = self.Ad, self.Bd, self.P
        S = self.R + Bd.T @ P @ Bd
        res = Ad.T @ P @ Ad - P - Ad.T @ P @ Bd @ np.linalg.solve(S, Bd.T @ P @ Ad) + self.Q
        return float(np.abs(res).max() / np.abs(P).max())

    @property
    def preview_time(self) -> float:
        """Length of the preview, s."""
        return self.preview.size * self.dt

    @cached_property
    def reference_gains(self) -> np.ndarray:
        """(N, n): the LQ preview gains on the reference's defect, row i ``S^-1 Bd^T
        (Acl^T)^i P`` (N the preview's length): tau += sum_i row_i . d(k + i)."""
        S = self.R + self.Bd.T @ self.P @ self.Bd
        Acl = self.Ad - self.Bd @ self.K
        rows, v = [], self.P.copy()
        for _ in range(self.preview.size):
            rows.append(np.linalg.solve(S, self.Bd.T @ v)[0])
            v = Acl.T @ v
        return np.array(rows).reshape(-1, self.Ad.shape[0])

    def reference_torque(self, senses: np.ndarray, torques: np.ndarray,
                         course_rates: np.ndarray, speed: int) -> float:
        """The preview torque (N m) of the reference ahead, at the rider's samples from now:
        the steady turns' ``senses`` (N + 1, senses), feed-forward ``torques`` (N + 1,) and
        course rates ``U kappa_trim`` (N + 1,, rad/s); the sense at index ``speed`` (the
        forward speed: the speed loop's) does not count. The reference's defect in the
        linear model, ``d(i) = dx(i+1) - Ad dx(i) - Bd du(i) + Ed dw(i)`` (dx, du, dw from
        now's; dx the senses' state by pinv(C); Ed dw the path turning with the trim, which
        makes every steady turn an equilibrium of the path-relative model), weighted by
        :attr:`reference_gains`. Zero for a reference that stays a steady turn."""
        n = min(self.reference_gains.shape[0], senses.shape[0] - 1)
        dy = senses[:n + 1] - senses[0]
        dy[:, speed] = 0.0
        dx = dy @ self.pinv_C.T
        du, dw = torques[:n + 1] - torques[0], course_rates[:n + 1] - course_rates[0]
        d = (dx[1:] - dx[:-1] @ self.Ad.T - np.outer(du[:-1], self.Bd[:, 0])
             + np.outer(dw[:-1], self.Ed[:, 0]))
        return float(np.sum(self.reference_gains[:n] * d))

    @cached_property
    def sense_rows(self) -> np.ndarray:
        """(N, senses): :attr:`reference_gains` on the senses, ``row_i pinv(C)``: the preview
        torque (N m) per unit step of the senses between the samples i and i + 1 ahead."""
        return self.reference_gains @ self.pinv_C

    @cached_property
    def pinv_C(self) -> np.ndarray:
        """The states from the senses (C has full column rank)."""
        return np.linalg.pinv(self.C)


def _preview(Ad, Bd, Ed, P, K, S, dt: float) -> np.ndarray:
    """Kw_i = S^-1 Bd^T (Acl^T)^i P Ed, truncated where the tail is PREVIEW_TOL of the sum."""
    Acl = Ad - Bd @ K
    full = float(np.linalg.solve(S, Bd.T @ np.linalg.solve(np.eye(Ad.shape[0]) - Acl.T,
                                                           P @ Ed))[0, 0])
    gains, v = [], P @ Ed
    for _ in range(int(round(PREVIEW_MAX / dt))):
        gains.append(float(np.linalg.solve(S, Bd.T @ v)[0, 0]))
        v = Acl.T @ v
        if abs(sum(gains) - full) <= PREVIEW_TOL * abs(full):
            break
    return np.array(gains)


def doubling(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray,
             tol: float = 1e-13, iterations: int = 60) -> np.ndarray:
    """The discrete Riccati equation's stabilising solution by the structure-preserving
    doubling algorithm (of E. K.-W. Chu, H.-Y. Fan, W.-W. Lin and co-authors): H_k -> P,
    quadratically."""
    A_k, G_k, H_k = A.copy(), B @ np.linalg.solve(R, B.T), Q.copy()
    eye = np.eye(A.shape[0])
    for _ in range(iterations):
        W = eye + G_k @ H_k
        A_w, G_w = np.linalg.solve(W, A_k), np.linalg.solve(W, G_k)
        H_next = H_k + A_k.T @ H_k @ A_w
        G_k, A_k = G_k + A_k @ G_w @ A_k.T, A_k @ A_w
        done = np.abs(H_next - H_k).max() <= tol * np.abs(H_next).max()
        H_k = 0.5 * (H_next + H_next.T)
        if done:
            return H_k
    raise RiderError(f"the doubling algorithm did not converge in {iterations} steps")


def riccati(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray:
    """The discrete Riccati equation's stabilising solution: scipy's (the generalized Schur
    method), or :func:`doubling` where its reordering is too ill-conditioned."""
    try:
        return sla.solve_discrete_are(A, B, Q, R)
    except (ValueError, np.linalg.LinAlgError):
        return doubling(A, B, Q, R)


def _motion_directions(model: BikeModel, s0: State, yaw_rate: float, masses) -> np.ndarray:
    """Full-state columns (q, v, z): the wheels' spin angles, the steady motion's own time
    derivative (q' = v, v' = the centripetal accelerations; a shift along the path) and a
    turn of the whole vehicle clockwise about its centre of mass's ground point (the path's
    heading turning the other way: the course error alone)."""
    n, n1 = model.n_ode2, model.n_ode1
    cols = []
    for w in WHEELS:
        e = np.zeros(2 * n + n1)
        e[model.coordinates(w)[5]] = 1.0
        cols.append(e)
    up = yaw_rate * UP
    shift = np.concatenate([s0.v, np.zeros(n), np.zeros(n1)])
    turn = np.zeros(2 * n + n1)
    total = sum(masses.values())
    position = {k: np.asarray(model.mbs.GetNodeParameter(model.nodes[k],
                                                         "referenceCoordinates"))[:3]
                + s0.q[model.coordinates(k)[:3]] for k in model.nodes}
    centre = sum(masses[k] * position[k] for k in model.nodes) / total
    centre[0] = 0.0
    for name in model.nodes:
        idx = model.coordinates(name)
        shift[n + idx[:3]] = np.cross(up, s0.v[idx[:3]])
        turn[idx[:3]] = -np.cross(UP, position[name] - centre)
        turn[idx[3]] = -1.0
        turn[n + idx[:3]] = -np.cross(UP, s0.v[idx[:3]])
    return np.column_stack(cols + [shift, turn])


def design_at(model: BikeModel, eq: Equations, speed: float, law: SpeedLaw,
              roll: float = 0.0, weights: Weights = Weights(), dt: float = RIDER_DT,
              near=(), straight: Straight | None = None, turn: Trim | None = None
              ) -> LateralDesign:
    """The steering design at ``speed`` (m/s) and ``roll`` (rad, >= 0) from the engine's
    linearisation about straight running or the steady turn there (``near``: turns solved
    at lower rolls, first guesses; ``straight``: the straight running on elastic tyres when
    already solved), with the speed law's speed feedback closed. ``turn``: the turn to
    design about when already solved, a steady one or a quasi-steady braked one
    (:func:`moto_exu.multibody.trim.braked_turn`: frozen in time, its shift along the path
    is not neutral; the model's inputs must hold its torques, as ``braked_turn`` leaves
    them)."""
    trim = turn
    if turn is None and roll == 0.0:
        s0, yaw = _straight(model, eq, speed, straight), 0.0
    else:
        trim = turn or steady_turn(model, speed, roll, eq, near, straight)
        s0, yaw = trim.state, -trim.yaw_rate  # about the engine's up
    masses = body_masses(model.layout)
    lin = linearise(model, s0, eq, yaw_rate=yaw, inputs=("steer_torque", "drive_torque"))
    T = np.vstack([lin.to_q, lin.to_v, lin.to_z])
    motion = np.linalg.lstsq(T, _motion_directions(model, s0, yaw, masses), rcond=None)[0]
    # the contact heights' conserved functionals, the spins and the shift along the path
    U = sla.null_space(lin.heights.T) if lin.heights.size else np.eye(lin.A.shape[0])
    basis = U @ sla.null_space((U.T @ motion[:, :3]).T)
    names = sense_names(model)
    C = _sense_matrix(model, eq, s0, T @ basis, masses)
    if np.linalg.matrix_rank(C) < basis.shape[1]:
        raise RiderError(f"{model.layout.name}: the senses do not determine the state at "
                         f"{speed} m/s, roll {roll} rad")
    speed_row = C[names.index("speed")]
    A_open = basis.T @ lin.A @ basis
    A = A_open - law.speed_gain * np.outer(basis.T @ lin.B[:, 1], speed_row)
    neutral = motion[:, :3]
    frozen = trim is not None and trim.brake_front > 0.0  # a braked turn: no equilibrium
    if not frozen and np.abs(lin.A @ neutral).max() > INVARIANCE_TOL * \
            np.abs(lin.A).max() * np.abs(neutral).max():
        raise RiderError(f"{model.layout.name}: the spins and the shift along the path are "
                         f"not neutral at {speed} m/s, roll {roll} rad")
    B, E = basis.T @ lin.B[:, :1], basis.T @ motion[:, 3:]
    Ad, BE = _discrete(A, np.hstack([B, E]), dt)
    Bd, Ed = BE[:, :1], BE[:, 1:]
    Q = C.T @ np.diag(weights.sense_weights(names)) @ C
    R = np.array([[1.0 / weights.torque ** 2]])
    P = riccati(Ad, Bd, Q, R)
    S = R + Bd.T @ P @ Bd
    K = np.linalg.solve(S, Bd.T @ P @ Ad)
    return LateralDesign(speed=speed, roll=roll, dt=dt, names=names, A_open=A_open, A=A, B=B,
                         E=E, C=C, Ad=Ad, Bd=Bd, Ed=Ed, Q=Q, R=R, P=P, K=K,
                         gains=(K @ np.linalg.pinv(C))[0],
                         preview=_preview(Ad, Bd, Ed, P, K, S, dt), trim=trim)


# ---------------------------------------------------------------- the rider

@dataclass(frozen=True)
class Rider:
    """Steering designs on a (speed, roll) grid, the steady-turn table and the speed law;
    optionally designs about braked turns on the same grid at several brake levels,
    interpolated piecewise linearly in the front brake torque from each point's unbraked
    design (0 N m) through its braked ones."""

    vehicle: str
    names: tuple[str, ...]
    designs: tuple[tuple[LateralDesign, ...], ...]  # [speed][roll], rolls >= 0
    table: FeedforwardTable
    speed_law: SpeedLaw
    lateral: int  # how many senses are lateral (odd under the mirror)
    braked: tuple = ()  # [level][speed][roll]: LateralDesign, or None where there is none

    @property
    def dt(self) -> float:
        """The rider's sample time, s."""
        return self.designs[0][0].dt

    @property
    def speeds(self) -> np.ndarray:
        """The design speeds, m/s."""
        return np.array([row[0].speed for row in self.designs])

    @property
    def rolls(self) -> np.ndarray:
        """The design rolls, rad (>= 0)."""
        return np.array([d.roll for d in self.designs[0]])

    def point_designs(self, speed: float, rolls: np.ndarray, brake: float = 0.0
                      ) -> list[tuple[LateralDesign, np.ndarray]]:
        """[(design, weights)]: the designs around ``speed`` (m/s) and each of ``|rolls|``
        (rad) with their bilinear weights, one per roll (held beyond the grid); with a front
        brake torque ``brake`` (N m) each point's weight split between the two of its designs
        whose brakes bracket it (the unbraked one at 0 N m; held beyond the hardest)."""
        points = self._grid_points(speed, rolls)
        if brake <= 0.0 or not self.braked:
            return [(self.designs[sp][b], w) for sp, b, w in points]
        out = []
        for sp, b, w in points:
            out += [(d, w * g) for d, g in self._brake_weights(sp, b, brake)]
        return out

    def _brake_weights(self, sp: int, b: int, brake: float) -> list:
        """[(design, weight)] at the grid point (sp, b) for the front brake ``brake`` (N m)."""
        ladder = [self.designs[sp][b]] + sorted(
            (lv[sp][b] for lv in self.braked if lv[sp][b] is not None),
            key=lambda d: d.brake_front)
        for lo, hi in zip(ladder[:-1], ladder[1:], strict=True):
            if brake < hi.brake_front:
                f = (brake - lo.brake_front) / (hi.brake_front - lo.brake_front)
                return [(d, g) for d, g in ((lo, 1.0 - f), (hi, f)) if g > 0.0]
        return [(ladder[-1], 1.0)]

    def _grid_points(self, speed: float, rolls: np.ndarray) -> list:
        """[(speed index, roll index, bilinear weights per roll)] around ``speed``, |rolls|."""
        i, j, wi = _bracket(self.speeds, speed)
        grid, a = self.rolls, np.abs(np.asarray(rolls, dtype=float))
        if grid.size == 1:
            at = [np.ones_like(a)]
        else:
            k = np.clip(np.searchsorted(grid, a) - 1, 0, grid.size - 2)
            wk = np.clip((a - grid[k]) / (grid[k + 1] - grid[k]), 0.0, 1.0)
            at = [np.where(k == b, 1.0 - wk, 0.0) + np.where(k + 1 == b, wk, 0.0)
                  for b in range(grid.size)]
        return [(sp, b, ws * w) for sp, ws in ((i, 1.0 - wi), (j, wi))
                if ws > 0.0 for b, w in enumerate(at) if w.any()]

    def horizon(self, speed: float) -> int:
        """The longest preview (samples) of the designs around ``speed`` (m/s)."""
        i, j, _ = _bracket(self.speeds, speed)
        rows = [self.designs[i], self.designs[j]]
        rows += [lv[k] for lv in self.braked for k in (i, j)]
        return max(d.preview.size for row in rows for d in row if d is not None)

    def reference_torque(self, speed: float, rolls: np.ndarray, senses: np.ndarray,
                         brake: float = 0.0) -> float:
        """The preview torque (N m) of the reference ahead: the steady turns' ``senses``
        (N + 1, senses) at the rider's samples from now at ``speed`` (m/s, held; its sense,
        the one after the lateral ones, does not count) and the manoeuvre's ``rolls`` (N + 1,
        rad) there. Each step of the senses between the samples i and i + 1 is weighed by
        the designs at the roll of sample i (:attr:`LateralDesign.sense_rows`, mirrored for a
        negative roll): on a reference of one design's steady turns the LQ preview
        :meth:`LateralDesign.reference_torque` itself, and a roll reversal is previewed with
        the designs of the rolls it passes through, not with the one of now; ``brake``: the
        front brake torque now (N m, :meth:`point_designs`)."""
        n = senses.shape[0] - 1
        dy = np.diff(senses, axis=0)
        dy[:, self.lateral] = 0.0
        dy[:, self.lateral:] *= np.where(np.asarray(rolls[:n]) < 0.0, -1.0, 1.0)[:, None]
        total = 0.0
        for d, w in self.point_designs(speed, rolls[:n], brake):
            m = min(d.sense_rows.shape[0], n)
            total += float(np.sum(w[:m, None] * d.sense_rows[:m] * dy[:m]))
        return total

    def path_torque(self, speed: float, rolls: np.ndarray, defect: np.ndarray,
                    brake: float = 0.0) -> float:
        """The path preview's torque (N m): ``-sum_i Kw_i defect_i`` over the course-rate
        defects ``defect`` (rad/s) at the rider's samples ahead, each weighed by the
        designs at the manoeuvre's roll there (``rolls``, rad; the mirror leaves Kw) and the
        front brake torque now (``brake``, N m, :meth:`point_designs`)."""
        total = 0.0
        for d, w in self.point_designs(speed, rolls, brake):
            m = min(d.preview.size, len(rolls))
            total -= float(np.sum(w[:m] * d.preview[:m] * np.asarray(defect)[:m]))
        return total

    def braking_offset(self, speed: float, roll: float, brake: float
                       ) -> tuple[float, np.ndarray | None]:
        """(torque N m, senses): the braked designs' operating points less the steady turns'
        at ``speed`` (m/s), ``roll`` (rad) and the front brake ``brake`` (N m), weighed as
        their gains are (mirrored for a negative roll: the lateral ones change sign); (0,
        None) without braking."""
        if brake <= 0.0 or not self.braked:
            return 0.0, None
        torque, senses = 0.0, np.zeros(len(self.names))
        for d, w in self.point_designs(speed, np.array([abs(roll)]), brake):
            if d.offset_senses is not None:
                torque += w[0] * d.offset_torque
                senses += w[0] * d.offset_senses
        if roll < 0.0:
            torque, senses = -torque, senses.copy()
            senses[:self.lateral] *= -1.0
        return torque, senses

    def gains(self, speed: float, roll: float = 0.0, brake: float = 0.0) -> np.ndarray:
        """Sense gains at ``speed`` (m/s), ``roll`` (rad) and the front brake torque
        ``brake`` (N m), interpolated between the designs (held beyond them,
        :meth:`point_designs`). A negative roll is the mirror image: the in-plane gains
        change sign."""
        gains = sum(w[0] * d.gains
                    for d, w in self.point_designs(speed, np.array([roll]), brake))
        if roll < 0.0:
            gains = gains.copy()
            gains[self.lateral:] *= -1.0
        return gains


def _bracket(grid: np.ndarray, x: float) -> tuple[int, int, float]:
    """(i, j, w): x lies a fraction w from grid[i] to grid[j] (clamped; i = j on one point)."""
    if grid.size == 1:
        return 0, 0, 0.0
    i = int(np.clip(np.searchsorted(grid, x) - 1, 0, grid.size - 2))
    return i, i + 1, float(np.clip((x - grid[i]) / (grid[i + 1] - grid[i]), 0.0, 1.0))


def design_rider(model: BikeModel, speeds, rolls, *, kp: float, kd: float,
                 design_rolls=(0.0,), rear_grip: float = 0.0, weights: Weights = Weights(),
                 dt: float = RIDER_DT, eq: Equations | None = None,
                 brake_front: float = 0.0, brake_levels=BRAKE_LEVELS) -> Rider:
    """The rider of ``model`` (built with steer and drive inputs): the speed law with gains
    ``kp`` (1/s^2), ``kd`` (1/s) and ``rear_grip`` (the in-plane drive's: a motorcycle file's
    ``inplane.ctrl_kp``, ``ctrl_kd``, ``ctrl_rear_grip``); steering designs at ``speeds``
    (m/s) x ``design_rolls`` (rad, from 0); the steady-turn table on ``speeds`` x ``rolls``
    (rad, from 0). With ``brake_front`` (N m, elastic tyres) also designs about the braked
    turns at each point, braked by each of ``brake_levels`` (fractions) of
    :func:`braked_level` (none where it is zero)."""
    try:
        turn_kind(model)
    except TrimError as exc:
        raise RiderError(str(exc)) from None
    eq = eq or Equations(model)
    law = SpeedLaw.of(model.layout, kp, kd, rear_grip=rear_grip)
    designs, braked, known = [], [], {}
    for v in speeds:
        row: list[LateralDesign] = []
        near: list[Trim] = []
        straight = straight_equilibrium(model, eq, float(v)) \
            if turn_kind(model) == "elastic" else None
        for phi in design_rolls:
            row.append(design_at(model, eq, float(v), law, float(phi), weights, dt, near,
                                 straight))
            if row[-1].trim is not None:
                near.append(row[-1].trim)
                known[float(v), float(phi)] = row[-1].trim
        designs.append(tuple(row))
        if brake_front:
            braked.append([_braked_row(model, eq, float(v), law, design_rolls,
                                       level * brake_front, weights, dt, straight, known)
                           for level in brake_levels])
    table = FeedforwardTable.build(model, speeds, rolls, eq, known)
    for name in ("brake_front", "brake_rear"):
        model.inputs[name] = 0.0
    return Rider(vehicle=model.layout.name, names=sense_names(model), designs=tuple(designs),
                 table=table, speed_law=law, lateral=lateral_count(model),
                 braked=tuple(tuple(row[k] for row in braked) for k in range(
                     len(brake_levels) if braked else 0)))


def braked_level(layout, brake_front: float, roll: float) -> float:
    """The front brake torque (N m) of the braked design at ``roll`` (rad): ``brake_front``
    scaled by the longitudinal adherence a steady turn there leaves on the front tyre, the
    friction circle's sqrt(fa^2 - tan^2 roll) / fa (zero where tan roll >= fa)."""
    fa = layout.front_wheel.elastic.fa
    return brake_front * longitudinal_adherence(math.tan(abs(roll)), fa) / fa


BRAKED_HALVINGS = 3  # a braked turn not found (a suspension at its stop): half the brake


def _braked_row(model, eq, speed, law, rolls, brake_front, weights, dt, straight, known
                ) -> tuple[LateralDesign | None, ...]:
    """The braked designs at one speed, each braked turn from the last one found."""
    row, last = [], None
    for phi in rolls:
        row.append(_braked_design(model, eq, speed, law, float(phi), brake_front, weights,
                                  dt, straight, known, last))
        if row[-1] is not None:
            last = row[-1].trim
    return tuple(row)


def _braked_design(model, eq, speed, law, roll, brake_front, weights, dt, straight, known,
                   near: Trim | None = None) -> LateralDesign | None:
    """The design about the braked turn at (speed, roll) braked by :func:`braked_level`, or
    by half of it (up to :data:`BRAKED_HALVINGS` times) where that turn is not found or has
    a suspension at its top-out stop (:func:`moto_exu.multibody.trim.off_the_stops`: a kink
    of the model, where no linearisation holds beyond the stop); None where the level is
    0 N m or no such turn is found."""
    level = braked_level(model.layout, brake_front, roll)
    if level <= 0.0:
        return None
    turn = known.get((speed, roll)) or steady_turn(model, speed, roll, eq, (), straight)
    known.setdefault((speed, roll), turn)
    for k in range(BRAKED_HALVINGS + 1):
        try:
            braked = braked_turn(model, turn, level * 0.5 ** k, eq, straight, near)
        except TrimError:
            continue
        if not off_the_stops(model, braked.state):
            continue
        d = design_at(model, eq, speed, law, roll, weights, dt, (), straight, braked)
        return dataclasses.replace(d, offset_torque=braked.steer_torque - turn.steer_torque,
                                   offset_senses=braked.senses - turn.senses)
    return None
