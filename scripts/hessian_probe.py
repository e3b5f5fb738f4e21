"""Fewer factorizations? The fast path's cold solve with a modified Lagrangian Hessian.

    python scripts/hessian_probe.py [--case part|simple] [--variants exact,tyre,penalty,...]

IPOPT regularises the Hessian (an extra MUMPS factorization or more) in about a third of the
iterations. Each variant changes only the Hessian IPOPT is given, so the optimum (the KKT
conditions) is the same and the lap time must agree with the exact Hessian's:

- ``exact``: the fast path as shipped;
- ``tyre``: the adherence ellipses' load terms -(fa N)^2 without their negative outer
  product: each ellipse's multiplier times +2 fa^2 grad(N/mg) grad(N/mg)^T added back
  (the ellipse rows are divided by (mg)^2);
- ``penalty``: the rider's rate penalty sum (c_i / c_ref,i)^2 / s' replaced in the Hessian
  by its Gauss-Newton form 2 J^T J of the residuals c_i / (c_ref,i sqrt(s'));
- ``clip``, ``mirror``: every collocation point's whole Lagrangian block projected onto its
  eigenvalues max(e, 0) or |e| (numpy, a Python callback; the start column and the boundary
  exact);
- ``opt:KEY=VALUE[+KEY=VALUE...]``: IPOPT options on the exact Hessian.

Prints one JSON line per variant: iterations, regularised iterations, lap time, CPU.
"""

from __future__ import annotations

import argparse
import json
import time

import casadi as ca
import numpy as np

from moto_exu import ManoeuvreProblem, ManoeuvreSettings, load_bike, load_track
from moto_exu.manoeuvre import curvilinear as cv
from moto_exu.manoeuvre import transcription as tx
from moto_exu.manoeuvre.codegen import compile_functions
from moto_exu.manoeuvre.problem import BC_PARAMS, CONTROLS, PARAMS, RIDER

CASES = {"part": ("mugello_t1_t3", {"mode": "open", "u0": 72.0}),
         "simple": ("simple_circuit", {"mode": "open", "u0": 72.0})}


def _point_symbols(o):
    """The per-point symbols and expressions of ``transcription.point_functions``."""
    nx, nc, npath = len(o.state_names), len(o.control_names), len(o.path_lb)
    s = {"ws": ca.SX.sym("ws", nx), "wc": ca.SX.sym("wc", nc), "p": ca.SX.sym("p", o.n_p),
         "d": ca.SX.sym("d", o.dynamics.size1_in(3)), "h": ca.SX.sym("h"),
         "bh": ca.SX.sym("bh"), "lam_dyn": ca.SX.sym("lam_dyn", nx),
         "lam_path": ca.SX.sym("lam_path", npath), "sigma": ca.SX.sym("sigma")}
    x, c = s["ws"] * ca.DM(o.x_scale), s["wc"] * ca.DM(o.c_scale)
    s.update(x=x, c=c, z=ca.vertcat(s["ws"], s["wc"]),
             res=-s["h"] * o.dynamics(x, c, s["p"], s["d"]) / ca.DM(o.x_scale),
             gp=o.path(x, c, s["p"], s["d"]))
    return s


def _constraint_hessian(s):
    return ca.hessian(ca.dot(s["lam_dyn"], s["res"]) + ca.dot(s["lam_path"], s["gp"]),
                      s["z"])[0]


def tyre_hessian(o, s):
    """The exact point Hessian plus each ellipse multiplier's 2 fa^2 grad n grad n^T
    (n = N / mg, the path rows 2 and 3; the multiplier taken >= 0)."""
    cost = s["sigma"] * s["bh"] * o.running_cost(s["x"], s["c"], s["p"], s["d"])
    H = ca.hessian(cost + ca.dot(s["lam_dyn"], s["res"]) + ca.dot(s["lam_path"], s["gp"]),
                   s["z"])[0]
    fa = s["p"][PARAMS.index("fa")]
    for k in (0, 1):
        jn = ca.jacobian(s["gp"][2 + k], s["z"])
        H += 2 * fa**2 * ca.fmax(s["lam_path"][k], 0) * ca.mtimes(jn.T, jn)
    return H


def penalty_hessian(o, s):
    """The constraints' exact Hessian plus the rate penalty's Gauss-Newton 2 J^T J."""
    P = dict(zip(PARAMS + RIDER + BC_PARAMS, ca.vertsplit(s["p"]), strict=True))
    X = dict(zip(o.state_names, ca.vertsplit(s["x"]), strict=True))
    C = dict(zip(CONTROLS, ca.vertsplit(s["c"]), strict=True))
    sd = cv.sdot(X["u"], X["v"], X["n"], X["alpha"], s["d"][0])
    r = ca.vertcat(C["jdelta"] / P["steer_rate_ref"], C["jBf"] / P["force_rate_ref"],
                   C["jBr"] / P["force_rate_ref"]) / ca.sqrt(sd)
    J = ca.jacobian(r, s["z"])
    return _constraint_hessian(s) + s["sigma"] * s["bh"] * 2 * ca.mtimes(J.T, J)


def with_point_hessian(prob, hessian):
    """The problem's fast-path derivatives with the point Hessian ``hessian(o, symbols)``."""
    o = prob.ocp
    pf = tx.point_functions(o)
    s = _point_symbols(o)
    Hu = ca.triu(hessian(o, s))
    args = [s[k] for k in ("ws", "wc", "p", "d", "h", "bh", "lam_dyn", "lam_path", "sigma")]
    pf.funcs["hess"] = ca.Function("pt_hess", args, [ca.vertcat(*Hu.nonzeros())])
    pf.sparsity["hess"] = Hu.sparsity().get_triplet()
    funcs = compile_functions(pf.funcs) or pf.funcs
    jac_g, hess_lag = tx.structured_derivatives(prob.tr, pf, funcs)
    return {"jac_g": jac_g, "hess_lag": hess_lag}


class ProjectedHessian(ca.Callback):
    """The fast path's Hessian with each collocation point's block projected onto
    eigenvalues max(e, 0) (``clip``) or |e| (``mirror``); dense blocks on the variables the
    exact block touches."""

    def __init__(self, prob, mode: str):
        ca.Callback.__init__(self)
        tr, pf = prob.tr, tx.point_functions(prob.ocp)
        funcs = compile_functions(pf.funcs) or pf.funcs
        L = tx._layout(tr)
        self.M, self.mode = L["M"], mode
        self.nw, self.ng, self.npar = L["nX"] + tr.nc * L["M"], len(tr.lbg), tr.ocp.n_p
        self.raw = self._raw(tr, L, funcs)
        (hr, hc), (h0r, h0c), (hbr, hbc) = (pf.sparsity[k] for k in ("hess", "hess0", "hessb"))
        act = np.unique(np.concatenate([hr, hc]))
        pos = {v: i for i, v in enumerate(act)}
        self.na = len(act)
        self.ar = np.array([pos[v] for v in hr])
        self.ac = np.array([pos[v] for v in hc])
        self.iu, self.ju = np.triu_indices(self.na)
        rows = np.concatenate([L["z"][:, act][:, self.iu].ravel(), L["z0"][h0r], L["zb"][hbr]])
        cols = np.concatenate([L["z"][:, act][:, self.ju].ravel(), L["z0"][h0c], L["zb"][hbc]])
        key = cols.astype(np.int64) * self.nw + rows
        uniq, self.inv = np.unique(key, return_inverse=True)
        self.sp = ca.Sparsity.triplet(self.nw, self.nw, list(map(int, uniq % self.nw)),
                                      list(map(int, uniq // self.nw)))
        self.construct("hess_projected", {})

    def _raw(self, tr, L, funcs):
        nw, M, npath = self.nw, self.M, len(tr.ocp.path_lb)
        w, p = ca.MX.sym("x", nw), ca.MX.sym("p", tr.ocp.n_p)
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", self.ng)
        a = tx._point_args(tr, L, w, p)
        lam_dyn = ca.reshape(lam_g[:tr.n_dyn], tr.nx, M)
        lam_path = ca.reshape(lam_g[L["path_rows"].ravel().tolist()], npath, M)
        hv = funcs["hess"].map(M)(a["W"][:, 1:], a["Wc"], a["P"], a["D"], a["H"], a["BH"],
                                  lam_dyn, lam_path, ca.repmat(lam_f, 1, M))
        h0 = funcs["hess0"](a["W"][:, 0], a["Wc"][:, 0], a["p"], a["D0"],
                            lam_g[tr.n_dyn:tr.n_dyn + npath])
        hb = funcs["hessb"](a["W"][:, 0], a["W"][:, -1], a["p"], lam_g[tr.n_dyn + tr.n_path:],
                            lam_f)
        return ca.Function("raw", [w, p, lam_f, lam_g], [hv, h0, hb])

    def get_n_in(self):
        return 4

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ["x", "p", "lam_f", "lam_g"][i]

    def get_name_out(self, i):
        return "triu_hess_gamma_x_x"

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense([self.nw, self.npar, 1, self.ng][i], 1)

    def get_sparsity_out(self, i):
        return self.sp

    def eval(self, arg):
        v, v0, vb = (np.asarray(z) for z in self.raw(*arg))
        B = np.zeros((self.M, self.na, self.na))
        B[:, self.ar, self.ac] = v.T
        B = B + np.transpose(B, (0, 2, 1)) - B * np.eye(self.na)[None]
        e, V = np.linalg.eigh(B)
        e = np.maximum(e, 0.0) if self.mode == "clip" else np.abs(e)
        Bp = np.einsum("mij,mj,mkj->mik", V, e, V)
        vals = np.concatenate([Bp[:, self.iu, self.ju].ravel(), v0.ravel(), vb.ravel()])
        return [ca.DM(self.sp, np.bincount(self.inv, weights=vals, minlength=self.sp.nnz()))]


def run(case: str, variant: str) -> dict:
    """One cold solve of ``case`` with the Hessian or option ``variant``."""
    track, settings = CASES[case]
    bike = load_bike("aprilia_250_1998")
    ipopt = {}
    for item in variant[4:].split("+") if variant.startswith("opt:") else ():
        key, val = item.split("=", 1)
        try:
            ipopt[key] = float(val)
        except ValueError:
            ipopt[key] = val
    prob = ManoeuvreProblem(load_track(track), ManoeuvreSettings(**settings), ipopt=ipopt)
    if variant in ("tyre", "penalty"):
        prob._derivatives = with_point_hessian(
            prob, {"tyre": tyre_hessian, "penalty": penalty_hessian}[variant])
    elif variant in ("clip", "mirror"):
        prob._derivatives = {**prob._derivatives, "hess_lag": ProjectedHessian(prob, variant)}
    prob.solver = prob._cold_solver = prob.nlpsol(prob._cold_opts)
    c0 = time.process_time()
    try:
        res = prob.solve(bike)
        lap, it, fb = res.lap_time, res.meta["iterations"], res.meta["fallback"]
    except Exception as exc:  # a non-converged variant is a measurement, not an error
        lap, it, fb = float("nan"), str(exc).splitlines()[0][:160], None
    reg = prob.last_stats["iterations"]["regularization_size"]
    return {"case": case, "variant": variant, "iterations": it, "fallback": fb,
            "regularised": sum(1 for r in reg if r > 0), "lap_s": lap,
            "cpu_s": round(time.process_time() - c0, 2)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="part", choices=sorted(CASES))
    ap.add_argument("--variants", default="exact,tyre,penalty")
    a = ap.parse_args()
    for v in a.variants.split(","):
        print(json.dumps(run(a.case, v)), flush=True)


if __name__ == "__main__":
    main()
