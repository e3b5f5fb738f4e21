"""Benchmark the in-plane engines on the ~35 s synthetic manoeuvre.

Runs the Exudyn engine (default time step) and the hand-written engine several times, prints
the median wall times and the largest differences between the two runs (validation
quantities: strokes, pitch, tyre loads).

    .venv/bin/python scripts/bench_inplane.py [--runs 5] [--dt 0.0025] [--hand-runs 3]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np

from moto_exu.inplane.engines import validation_manoeuvre
from moto_exu.inplane.exudyn_model import SolverOptions, simulate_exudyn
from moto_exu.inplane.handwritten import simulate_handwritten
from moto_exu.params import load_bike


def timed(fn, runs: int):
    """(median wall time in s, all times, last result) of ``runs`` calls of fn()."""
    times, res = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        res = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times, res


def worst_differences(a, b) -> dict[str, float]:
    """Largest absolute differences of the validation quantities between two results."""
    n = min(len(a.t), len(b.t))
    return {k: float(np.max(np.abs(a.arrays[k][:n] - b.arrays[k][:n])))
            for k in ("stroke_f", "stroke_r", "pitch", "Nf", "Nr")}


def main() -> None:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5, help="Exudyn runs (median reported)")
    ap.add_argument("--hand-runs", type=int, default=3, help="hand-written runs")
    ap.add_argument("--dt", type=float, default=SolverOptions.dt, help="Exudyn time step, s")
    args = ap.parse_args()
    bike = load_bike("aprilia_250_1998")
    man = validation_manoeuvre(bike)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}; manoeuvre {man.lap_time:.1f} s")
    med_e, all_e, res_e = timed(lambda: simulate_exudyn(bike, man, dt=args.dt), args.runs)
    print(f"exudyn (dt = {args.dt * 1e3:g} ms): median {med_e:.2f} s  runs "
          + " ".join(f"{t:.2f}" for t in all_e))
    med_h, all_h, res_h = timed(lambda: simulate_handwritten(bike, man), args.hand_runs)
    print(f"handwritten (RK45, rtol 1e-7): median {med_h:.2f} s  runs "
          + " ".join(f"{t:.2f}" for t in all_h))
    d = worst_differences(res_e, res_h)
    print("worst |exudyn - handwritten|: "
          f"stroke_f {d['stroke_f'] * 1e3:.4f} mm, stroke_r {d['stroke_r'] * 1e3:.4f} mm, "
          f"pitch {d['pitch']:.2e} rad, Nf {d['Nf']:.2f} N, Nr {d['Nr']:.2f} N")


if __name__ == "__main__":
    main()
