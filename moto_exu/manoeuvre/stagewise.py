"""The Radau transcription ordered stage by stage, for a Riccati-based solver (fatrop).

The same NLP as ``transcription.Transcription`` (same scaled variables, residuals, path
constraints, boundary conditions and cost), with its decision vector and constraints
reordered per mesh interval and the continuity written as explicit gaps:

- stage k < N: states ``x_k`` (the scaled mesh state at the interval start), "controls"
  ``u_k`` = the d Radau states of the interval then its d point controls (nx d + nc d);
  stage N: the last mesh state only;
- rows of stage k: first the gap ``x_{k+1} - z_k`` (``z_k`` the last Radau state, the
  interval end), then the stage's rows: on stage 0 the start column's path constraints and
  the boundary rows on the first state, then the d collocation residuals and the d points'
  path constraints; stage N: the boundary rows on the last state.

This is the layout of casadi's fatrop interface with ``structure_detection = "manual"``
(``structure``): the gap's coefficient of ``x_{k+1}`` is exactly 1, and no constraint nor
Hessian entry couples two stages. Boundary rows must each depend on the first or on the last
state only (an open manoeuvre); a periodic lap couples the two and is refused.

Measured on the Mugello part (docs/numerics.md, "fatrop, diagnosed"): fatrop converges on it
from IPOPT's solution with a linearly decreasing barrier parameter, not from the quasi-steady
guess, and each of its iterations costs more than IPOPT's with MUMPS.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from moto_exu.manoeuvre.transcription import Transcription


@dataclass
class StagewiseNLP:
    """A Transcription's NLP in stage order, with the maps to and from its layout.

    ``perm``: stage-wise variable i is the transcription's variable ``perm[i]`` (each interval
    end appears twice, as the last Radau state and as the next stage's state);
    ``rows``: stage-wise constraint i is the transcription's row ``rows[i]`` (-1: a gap).
    """

    nlp: dict
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    perm: np.ndarray
    rows: np.ndarray
    structure: dict  # N, nx, nu, ng (casadi fatrop interface, manual structure)

    def from_transcription(self, w: np.ndarray) -> np.ndarray:
        """Stage-wise decision vector from a transcription's decision vector."""
        return np.asarray(w, float).ravel()[self.perm]

    def to_transcription(self, z: np.ndarray) -> np.ndarray:
        """Transcription's decision vector from a stage-wise one (an interval end from the
        next stage's state; equal to the last Radau state where the gaps are closed)."""
        w = np.empty(int(self.perm.max()) + 1)
        w[self.perm] = np.asarray(z, float).ravel()
        return w

    def multipliers_from_transcription(self, lam_g: np.ndarray) -> np.ndarray:
        """Stage-wise constraint multipliers from the transcription's (gaps: 0)."""
        lam = np.zeros(len(self.rows))
        keep = self.rows >= 0
        lam[keep] = np.asarray(lam_g, float).ravel()[self.rows[keep]]
        return lam


def variable_permutation(tr: Transcription) -> np.ndarray:
    """Transcription indices of the stage-wise decision vector (see the module docstring)."""
    nx, nc, d, N = tr.nx, tr.nc, tr.degree, tr.N
    nX = nx * tr.n_cols
    xi, ci = np.arange(nx), np.arange(nc)
    parts = []
    for k in range(N):
        parts.append((k * d) * nx + xi)
        parts += [(k * d + j) * nx + xi for j in range(1, d + 1)]
        parts += [nX + (k * d + j - 1) * nc + ci for j in range(1, d + 1)]
    parts.append((N * d) * nx + xi)
    return np.concatenate(parts)


def boundary_split(tr: Transcription) -> tuple[np.ndarray, np.ndarray]:
    """Boundary rows on the first state only and on the last state only; ValueError for a
    row on both (periodicity) or on neither."""
    o, nx = tr.ocp, tr.nx
    x0, xN = ca.SX.sym("x0", nx), ca.SX.sym("xN", nx)
    p = ca.SX.sym("p", o.n_p)
    g = o.boundary(x0, xN, p)
    on0 = np.array(ca.DM(ca.jacobian(g, x0).sparsity(), 1)).sum(axis=1) > 0
    onN = np.array(ca.DM(ca.jacobian(g, xN).sparsity(), 1)).sum(axis=1) > 0
    if np.any(on0 & onN) or np.any(~on0 & ~onN):
        raise ValueError("stage-wise ordering needs every boundary row on the first or the "
                         "last state only (an open manoeuvre, not a periodic lap)")
    return np.flatnonzero(on0), np.flatnonzero(onN)


def _stage_function(tr: Transcription) -> ca.Function:
    """(x_k, u_k, p, D_k, h_k) -> (gap end z_k, collocation residuals, path rows, cost) of
    one interval, in scaled variables (SX)."""
    o, nx, nc, d = tr.ocp, tr.nx, tr.nc, tr.degree
    xk = ca.SX.sym("xk", nx)
    uk = ca.SX.sym("uk", nx * d + nc * d)
    p = ca.SX.sym("p", o.n_p)
    D = ca.SX.sym("D", o.dynamics.size1_in(3), d)
    h = ca.SX.sym("h")
    Z = ca.reshape(uk[: nx * d], nx, d)
    C = ca.reshape(uk[nx * d:], nc, d)
    cols = [xk] + [Z[:, j] for j in range(d)]
    xs, cs = ca.DM(o.x_scale), ca.DM(o.c_scale)
    res, path, cost = [], [], 0
    for j in range(1, d + 1):
        x, c = cols[j] * xs, C[:, j - 1] * cs
        xdot = sum(tr.C[r, j] * cols[r] for r in range(d + 1))
        res.append(xdot - h * o.dynamics(x, c, p, D[:, j - 1]) / xs)
        path.append(o.path(x, c, p, D[:, j - 1]))
        cost += tr.B[j] * h * o.running_cost(x, c, p, D[:, j - 1])
    return ca.Function("stage", [xk, uk, p, D, h],
                       [Z[:, d - 1], ca.vertcat(*res), ca.vertcat(*path), cost])


def _original_rows(tr: Transcription, b0: np.ndarray, bN: np.ndarray) -> np.ndarray:
    """Transcription rows in stage-wise order (-1 for each gap row)."""
    nx, d, N = tr.nx, tr.degree, tr.N
    npath = len(tr.ocp.path_lb)
    nb = tr.n_dyn + tr.n_path
    gap, qi = -np.ones(nx, int), np.arange(npath)
    parts = []
    for k in range(N):
        parts.append(gap)
        if k == 0:
            parts += [tr.n_dyn + qi, nb + b0]
        parts += [k * nx * d + (j - 1) * nx + np.arange(nx) for j in range(1, d + 1)]
        parts += [tr.n_dyn + (1 + (j - 1) * N + k) * npath + qi for j in range(1, d + 1)]
    parts.append(nb + bN)
    return np.concatenate(parts)


def stagewise(tr: Transcription) -> StagewiseNLP:
    """The transcription's NLP in stage order (MX graph of one SX stage function mapped over
    the intervals); equal to the transcription's NLP up to the order and the gap rows."""
    o, nx, nc, d, N = tr.ocp, tr.nx, tr.nc, tr.degree, tr.N
    nu = nx * d + nc * d
    b0, bN = boundary_split(tr)
    z = ca.MX.sym("z", N * (nx + nu) + nx)
    S = ca.reshape(z[:N * (nx + nu)], nx + nu, N)
    Xk = ca.horzcat(S[:nx, :], z[N * (nx + nu):])
    Uk = S[nx:, :]
    p = ca.MX.sym("p", o.n_p)
    data = o.data(tr.s_cols)
    D = ca.DM(data[:, 1:])  # (n_d, N d): Radau columns, interval by interval
    Dk = ca.horzcat(*[D[:, k * d:(k + 1) * d] for k in range(N)])
    z_end, res, path, cost = _stage_function(tr).map(N)(
        Xk[:, :N], Uk, ca.repmat(p, 1, N), Dk, ca.DM(tr.h).T)
    w0c = Uk[nx * d:nx * d + nc, 0] * ca.DM(o.c_scale)
    path0 = o.path(Xk[:, 0] * ca.DM(o.x_scale), w0c, p, ca.DM(data[:, 0]))
    bnd = o.boundary(Xk[:, 0] * ca.DM(o.x_scale), Xk[:, N] * ca.DM(o.x_scale), p)
    gaps = Xk[:, 1:] - z_end
    g = []
    for k in range(N):
        g.append(gaps[:, k])
        if k == 0:
            g += [path0, bnd[b0.tolist()]]
        g += [res[:, k], path[:, k]]
    g.append(bnd[bN.tolist()])
    f = ca.sum2(cost) + o.terminal_cost(Xk[:, N] * ca.DM(o.x_scale), p)
    rows = _original_rows(tr, b0, bN)
    lbg_t, ubg_t = np.r_[tr.lbg], np.r_[tr.ubg]
    lbg = np.where(rows >= 0, lbg_t[np.maximum(rows, 0)], 0.0)
    ubg = np.where(rows >= 0, ubg_t[np.maximum(rows, 0)], 0.0)
    perm = variable_permutation(tr)
    npath = len(o.path_lb)
    ng = [npath + len(b0) + (nx + npath) * d] + [(nx + npath) * d] * (N - 1) + [len(bN)]
    structure = {"N": N, "nx": [nx] * (N + 1), "nu": [nu] * N + [0], "ng": ng}
    return StagewiseNLP({"x": z, "p": p, "f": f, "g": ca.vertcat(*g)},
                        tr.lbw[perm], tr.ubw[perm], lbg, ubg, perm, rows, structure)


def fatrop_solver(sw: StagewiseNLP, fatrop: dict | None = None, *, expand: bool = True,
                  **opts) -> ca.Function:
    """casadi's fatrop on the stage-wise NLP with the manual structure; ``fatrop``: fatrop's
    own options, ``opts``: the interface's (e.g. ``convexify_strategy``)."""
    return ca.nlpsol("stagewise", "fatrop", sw.nlp,
                     {"structure_detection": "manual", **sw.structure, "expand": expand,
                      "fatrop": fatrop or {}, "print_time": False, **opts})
