"""Probe fatrop (casadi's Riccati-based interior-point solver) on the stage-wise transcription.

Builds the manoeuvre NLP of a track part (the fast path's transcription), reorders it stage
by stage (``moto_exu.manoeuvre.stagewise``), solves it with IPOPT (the shipped default solve,
cached in ``--cache``) and with fatrop from a chosen first iterate, and prints one JSON line:
iterations, wall and CPU seconds, fatrop's status, the lap time and its difference against
IPOPT's. One solve per process (the machine is shared).

    python scripts/fatrop_probe.py --start qss
    python scripts/fatrop_probe.py --start ipopt --opt mu_init=1e-6
    python scripts/fatrop_probe.py --convexify eigen-clip --opt max_iter=300
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np


def _value(text: str):
    """An option's value: int, float, bool or string."""
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return {"true": True, "false": False}.get(text.lower(), text)


def parse(argv=None) -> argparse.Namespace:
    a = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    a.add_argument("--track", default="mugello_t1_t3", help="shipped track (open part)")
    a.add_argument("--bike", default="aprilia_250_1998")
    a.add_argument("--mesh", type=float, default=4.0, help="mesh step, m")
    a.add_argument("--start", choices=("qss", "ipopt"), default="qss",
                   help="first iterate: the quasi-steady guess or IPOPT's solution")
    a.add_argument("--duals", action="store_true",
                   help="with --start ipopt: pass IPOPT's multipliers too (gaps: 0)")
    a.add_argument("--opt", action="append", default=[], metavar="KEY=VALUE",
                   help="a fatrop option (repeatable), e.g. mu_init=1e-6")
    a.add_argument("--convexify", default=None,
                   help="casadi's convexify_strategy: regularize, eigen-reflect, eigen-clip")
    a.add_argument("--margin", type=float, default=None, help="convexify_margin")
    a.add_argument("--no-expand", action="store_true", help="keep the MX graph")
    a.add_argument("--scale", action="append", default=[], metavar="NAME=FACTOR",
                   help="multiply one of the problem's scales (model.Scales: u, force, "
                        "jerk, ...) by FACTOR for the fatrop solve (repeatable)")
    a.add_argument("--ipopt-stagewise", action="store_true",
                   help="solve the stage-wise NLP with IPOPT instead (a check of the ordering)")
    a.add_argument("--cache", default=os.path.join("out", "fatrop_probe"),
                   help="folder of IPOPT's cached solution")
    a.add_argument("--log", default=None, help="write the per-iteration log here")
    a.add_argument("--time-limit", type=float, default=600.0,
                   help="stop the solve after this many seconds of wall time (the solve runs "
                        "in a child process; the report then comes from the log)")
    return a.parse_args(argv)


def last_iteration(log: str | None) -> dict:
    """The last iteration line of a fatrop (or IPOPT) log: iteration, objective, inf_pr,
    inf_du, lg(mu), lg(rg)."""
    if not log or not os.path.exists(log):
        return {}
    last = {}
    with open(log) as f:
        for line in f:
            parts = line.split()
            if len(parts) >= 7 and parts[0].isdigit():
                last = {"iteration": int(parts[0]), "objective": parts[1], "inf_pr": parts[2],
                        "inf_du": parts[3], "lg_mu": parts[4], "lg_rg": parts[6]}
    return last


def ipopt_solution(prob, bike, cache: str) -> dict:
    """IPOPT's solution of the shipped problem (cached by track, mesh and bike)."""
    name = f"{prob.track.name}_{prob.settings.mesh_step:g}_{bike.name}.npz"
    path = os.path.join(cache, name)
    if os.path.exists(path):
        d = np.load(path)
        return {k: d[k] for k in d.files}
    t0, c0 = time.perf_counter(), time.process_time()
    res = prob.solve(bike)
    out = {"w": prob.last_warm.w, "lam_g": prob.last_warm.lam_g,
           "lap": np.array(res.meta["lap_time_s"]), "obj": np.array(res.meta["objective"]),
           "iter": np.array(res.meta["iterations"]), "wall": np.array(time.perf_counter() - t0),
           "cpu": np.array(time.process_time() - c0)}
    os.makedirs(cache, exist_ok=True)
    np.savez(path, **out)
    return out


def rescaled(prob, factors: list[str]):
    """The problem's transcription, or the same OCP and mesh with some of its scales
    multiplied (``NAME=FACTOR`` items)."""
    import dataclasses

    from moto_exu.manoeuvre.model import Scales
    from moto_exu.manoeuvre.problem import build_ocp
    from moto_exu.manoeuvre.transcription import Transcription

    if not factors:
        return prob.tr
    sc = Scales()
    change = {k: getattr(sc, k) * float(v) for k, v in (f.split("=", 1) for f in factors)}
    ocp = build_ocp(prob.track, prob.settings, dataclasses.replace(sc, **change))
    return Transcription(ocp, prob.mesh, prob.settings.degree)


def main(argv=None) -> int:
    """One probe in a child process, stopped after ``--time-limit`` seconds."""
    import multiprocessing as mp

    a = parse(argv)
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=lambda: queue.put(run(a)))
    t0 = time.perf_counter()
    child.start()
    child.join(a.time_limit)
    if child.is_alive():
        child.kill()
        child.join()
        report = {"track": a.track, "start": a.start, "options": a.opt,
                  "convexify": a.convexify, "success": False,
                  "status": f"stopped after {a.time_limit:g} s of wall time (build included)",
                  "wall_s": round(time.perf_counter() - t0, 1),
                  "last_logged": last_iteration(a.log)}
    else:
        report = queue.get() if not queue.empty() else {"status": "child failed"}
    print(json.dumps(report))
    return 0 if report.get("success") else 1


def run(a: argparse.Namespace) -> dict:
    """Build, solve, report (plain data)."""
    import casadi as ca

    from moto_exu.manoeuvre.problem import OCP_STATES, ManoeuvreSettings
    from moto_exu.manoeuvre.solver import ManoeuvreProblem
    from moto_exu.manoeuvre.stagewise import fatrop_solver, stagewise
    from moto_exu.params.motorcycle import load_bike
    from moto_exu.track import load_track

    track, bike = load_track(a.track), load_bike(a.bike)
    prob = ManoeuvreProblem(track, ManoeuvreSettings(mode="open", mesh_step=a.mesh))
    ref = ipopt_solution(prob, bike, a.cache)
    p = prob.parameters(bike)
    t0 = time.perf_counter()
    tr = rescaled(prob, a.scale)
    sw = stagewise(tr)
    fopts = dict(kv.split("=", 1) for kv in a.opt)
    fopts = {k: _value(v) for k, v in fopts.items()}
    iface = {}
    if a.convexify:
        iface["convexify_strategy"] = a.convexify
    if a.margin is not None:
        iface["convexify_margin"] = a.margin
    if a.ipopt_stagewise:
        solver = ca.nlpsol("sw_ipopt", "ipopt", sw.nlp,
                           {"expand": not a.no_expand, "print_time": False,
                            "ipopt": {"tol": 1e-8, "constr_viol_tol": 1e-8, "sb": "yes",
                                      "mu_strategy": "adaptive", "print_level": 5,
                                      **fopts}})
    else:
        solver = fatrop_solver(sw, fopts, expand=not a.no_expand, **iface)
    build = time.perf_counter() - t0
    w0 = ref["w"] if a.start == "ipopt" else prob.initial_guess(bike)
    z0 = sw.from_transcription(tr.pack(*prob.tr.unpack(w0)))
    args = {"x0": z0, "p": p, "lbx": sw.lbx, "ubx": sw.ubx, "lbg": sw.lbg, "ubg": sw.ubg}
    if a.duals and a.start == "ipopt":
        args["lam_g0"] = sw.multipliers_from_transcription(ref["lam_g"])
    log = None
    if a.log:
        log = os.open(a.log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        sys.stdout.flush()
        saved = os.dup(1)
        os.dup2(log, 1)
    t1, c1 = time.perf_counter(), time.process_time()
    sol = solver(**args)
    wall, cpu = time.perf_counter() - t1, time.process_time() - c1
    if log is not None:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(log)
    st = solver.stats()
    X, U = tr.unpack(sw.to_transcription(np.array(sol["x"]).ravel()))
    w = prob.tr.pack(X, U)
    lap = float(X[OCP_STATES.index("t"), -1] - X[OCP_STATES.index("t"), 0])
    ref_obj = float(ref["obj"])
    return {
        "track": a.track, "start": a.start, "duals": a.duals, "options": fopts,
        "interface": iface, "scale": a.scale, "expand": not a.no_expand,
        "ipopt_stagewise": a.ipopt_stagewise,
        "variables": int(sw.nlp["x"].numel()), "constraints": int(sw.nlp["g"].numel()),
        "build_s": round(build, 2), "success": bool(st["success"]),
        "status": st["return_status"], "iterations": int(st.get("iter_count", -1)),
        "fatrop_flag": st.get("fatrop", {}).get("return_flag"),
        "fatrop_times_s": {k: round(v, 2) for k, v in st.get("fatrop", {}).items()
                           if k.endswith("_time")},
        "wall_s": round(wall, 2), "cpu_s": round(cpu, 2), "objective": float(sol["f"]),
        "lap_time_s": lap, "ipopt_lap_time_s": float(ref["lap"]),
        "lap_minus_ipopt_s": lap - float(ref["lap"]),
        "objective_minus_ipopt": float(sol["f"]) - ref_obj,
        "violation": prob.tr.violation(w, p),
        "max_dw_from_ipopt": float(np.max(np.abs(w - ref["w"]))),
        "ipopt": {"iterations": int(ref["iter"]), "wall_s": round(float(ref["wall"]), 2),
                  "cpu_s": round(float(ref["cpu"]), 2)},
        "last_logged": last_iteration(a.log)}


if __name__ == "__main__":
    raise SystemExit(main())
