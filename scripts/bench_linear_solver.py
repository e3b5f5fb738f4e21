"""Benchmark of IPOPT's linear solver on the fast path: MUMPS against SPRAL (SSIDS).

    python scripts/bench_linear_solver.py [--runs 3] [--cases part,simple,lap]
                                          [--configs mumps,spral-tuned]

The IPOPT of the casadi wheel is built with SPRAL's SSIDS (``linear_solver = "spral"``).
SPRAL runs on OpenMP and wants ``OMP_CANCELLATION=TRUE`` and ``OMP_PROC_BIND=TRUE`` before
the process starts (libgomp reads them when it is loaded), so every case and configuration
runs in a fresh process started with its own environment (``CONFIGS``: label -> IPOPT
options on top of the fast path's, environment variables). Each process builds the
problem once and solves it ``--runs`` times cold from the quasi-steady guess, with IPOPT's
timing statistics and its detailed log in a temporary file: from it the number of numerical
factorizations (SPRAL: one ``SPRAL: delays`` line each; MUMPS: one ``INFO(10)`` line each).
Prints per case and configuration the medians over the runs: iterations, iterations with a
regularised Hessian, CPU time of the process (all threads; on a shared machine the measure
to compare), wall time, IPOPT's time in the KKT solves (``StdAugSystemSolverMultiSolve``),
of it the back-solves and the symbolic phase, and the numerical factorizations' time (the
KKT solves less back-solves and symbolic phase: IPOPT 3.14 times MUMPS's factorization
under neither timer) per factorization; the lap time (s, full digits) and its difference
to the first configuration's; the load average before and after.
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

from bench_manoeuvre import CASES as MANOEUVRE_CASES  # this folder's manoeuvre benchmark

CASES = {k: MANOEUVRE_CASES[k] for k in ("part", "simple", "lap")}
SPRAL = {"linear_solver": "spral", "spral_use_gpu": "no"}
OMP = {"OMP_CANCELLATION": "TRUE", "OMP_PROC_BIND": "TRUE"}
# label -> (IPOPT options on top of the fast path's, environment variables of the process)
CONFIGS = {
    "mumps": ({}, {}),  # the fast path as it ships (solver.FAST_IPOPT)
    "spral": (SPRAL, OMP),  # SPRAL's defaults: matching-based ordering and scaling
    "spral-metis": ({**SPRAL, "spral_order": "metis"}, OMP),
    "spral-metis-none": ({**SPRAL, "spral_order": "metis", "spral_scaling": "none"}, OMP),
    "spral-metis-mc64": ({**SPRAL, "spral_order": "metis", "spral_scaling": "mc64"}, OMP),
    "spral-metis-ruiz": ({**SPRAL, "spral_order": "metis", "spral_scaling": "ruiz"}, OMP),
    # the best of the part's trials: METIS, Ruiz scaling, little node amalgamation
    "spral-tuned": ({**SPRAL, "spral_order": "metis", "spral_scaling": "ruiz",
                     "spral_nemin": 4}, OMP),
    "spral-tuned-1t": ({**SPRAL, "spral_order": "metis", "spral_scaling": "ruiz",
                        "spral_nemin": 4}, {**OMP, "OMP_NUM_THREADS": "1"}),
    "spral-tuned-thr": ({**SPRAL, "spral_order": "metis", "spral_scaling": "ruiz",
                         "spral_nemin": 4, "spral_pivot_method": "threshold"}, OMP),
    "spral-tuned-small": ({**SPRAL, "spral_order": "metis", "spral_scaling": "ruiz",
                           "spral_nemin": 4, "spral_small": 1e-14}, OMP),
    "spral-tuned-noenv": ({**SPRAL, "spral_order": "metis", "spral_scaling": "ruiz",
                           "spral_nemin": 4}, {}),
}
TIMERS = ("StdAugSystemSolverMultiSolve", "LinearSystemBackSolve",
          "LinearSystemSymbolicFactorization", "LinearSystemFactorization")
FACTOR_LINE = re.compile(r"^(SPRAL: delays|Number of integers for MUMPS to hold factoriz)",
                         re.M)


def _timer(block: str, name: str) -> float:
    """CPU seconds (user and system, all threads) of one of IPOPT's timers in a ``Timing
    Statistics`` block."""
    m = re.search(name + r"\.*:\s+([\d.]+) \(sys:\s+([\d.]+)", block)
    return float(m.group(1)) + float(m.group(2)) if m else float("nan")


def _log_split(text: str) -> list[dict]:
    """Per solve in IPOPT's log: its factorizations and timers (CPU s)."""
    out = []
    for solve in text.split("This is Ipopt version")[1:]:
        timing = solve.split("Timing Statistics:")[-1]
        out.append({"factorizations": len(FACTOR_LINE.findall(solve)),
                    **{k: _timer(timing, k) for k in TIMERS}})
    return out


def measure(case: str, config: str, runs: int) -> dict:
    """Build once, ``runs`` cold solves, in this (fresh) process."""
    from moto_exu import ManoeuvreProblem, ManoeuvreSettings, load_bike, load_track

    track, settings = CASES[case]
    extra, _ = CONFIGS[config]
    bike = load_bike("aprilia_250_1998")
    out = {"walls": [], "cpus": [], "iters": [], "regularised": [], "laps": [],
           "fallback": [], "load": [os.getloadavg()[0]]}
    with tempfile.TemporaryDirectory() as tmp:
        log = os.path.join(tmp, "ipopt.log")
        ipopt = {**extra, "print_timing_statistics": "yes", "output_file": log,
                 "file_print_level": 6}
        prob = ManoeuvreProblem(load_track(track), ManoeuvreSettings(**settings), ipopt=ipopt)
        out["variables"] = prob.size["variables"]
        for _ in range(runs):
            t0, c0 = time.perf_counter(), time.process_time()
            res = prob.solve(bike)
            out["walls"].append(time.perf_counter() - t0)
            out["cpus"].append(time.process_time() - c0)
            out["iters"].append(res.meta["iterations"])
            reg = prob.last_stats["iterations"]["regularization_size"]
            out["regularised"].append(sum(1 for r in reg if r > 0))
            out["laps"].append(res.lap_time)
            out["fallback"].append(bool(res.meta["fallback"]))
        with open(log) as f:
            out["solves"] = _log_split(f.read())
    out["load"].append(os.getloadavg()[0])
    return out


def run(case: str, config: str, runs: int) -> dict:
    """``measure`` in a fresh process with the configuration's environment."""
    env = {**os.environ, **CONFIGS[config][1]}
    proc = subprocess.run([sys.executable, __file__, "--worker", case, config, str(runs)],
                          env=env, capture_output=True, text=True, check=False)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")]
    if proc.returncode or not lines:
        return {"error": (proc.stderr.strip().splitlines() or ["no output"])[-1]}
    return json.loads(lines[-1][len("RESULT "):])


def row(case: str, config: str, m: dict, lap_ref: float | None) -> str:
    """One line of medians."""
    if "error" in m:
        return f"{case:6s} {config:18s} failed: {m['error']}"
    med = statistics.median
    sol = m["solves"]
    n_fact = med([s["factorizations"] for s in sol]) if sol else float("nan")
    kkt = med([s["StdAugSystemSolverMultiSolve"] for s in sol])
    back = med([s["LinearSystemBackSolve"] for s in sol])
    sym = med([s["LinearSystemSymbolicFactorization"] for s in sol])
    per = (kkt - back - sym) / n_fact if n_fact else float("nan")
    lap = m["laps"][-1]
    diff = "" if lap_ref is None else f" (diff {abs(lap - lap_ref):.1e} s)"
    return (f"{case:6s} {config:18s} {m['variables']:6d} vars  it {med(m['iters']):.0f}"
            f" {m['iters']}  regularised {med(m['regularised']):.0f}"
            f"  CPU {med(m['cpus']):.2f} s {[round(c, 2) for c in m['cpus']]}"
            f"  wall {med(m['walls']):.2f} s  KKT solves {kkt:.2f} s (back-solves {back:.2f},"
            f" symbolic {sym:.2f}), {n_fact:.0f} factorizations, {per * 1e3:.1f} ms each"
            f"  lap {lap!r}{diff}  fallback {any(m['fallback'])}"
            f"  load {m['load'][0]:.2f}-{m['load'][1]:.2f}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--cases", default="part,simple,lap")
    ap.add_argument("--configs", default="mumps,spral-tuned")
    ap.add_argument("--worker", nargs=3, metavar=("CASE", "CONFIG", "RUNS"),
                    help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        case, config, runs = a.worker
        print("RESULT " + json.dumps(measure(case, config, int(runs))), flush=True)
        return
    for case in a.cases.split(","):
        lap_ref = None
        for config in a.configs.split(","):
            m = run(case, config, a.runs)
            print(row(case, config, m, lap_ref), flush=True)
            if lap_ref is None and "error" not in m:
                lap_ref = m["laps"][-1]


if __name__ == "__main__":
    main()
