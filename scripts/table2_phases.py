"""Split each Table 2 lap-time difference into braking, full power and the rest of the lap.

Reads a finished sweep directory (``moto-exu sweep table2 --out DIR`` or the main job's
``out/table2``). The phases are the reference lap's: braking where Sf + Sr < 0, full power
where the rear force's power Sr u is within 1 % of P_max, the rest elsewhere. A case's
difference dt(s) = t_case(s) - t_ref(s) is summed over the arc-length intervals of each phase.

    .venv/bin/python scripts/table2_phases.py out/table2
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from moto_exu.manoeuvre.result import ManoeuvreResult
from moto_exu.params import load_bike

PHASES = ("braking", "full power", "rest")


def phase_masks(ref: ManoeuvreResult, P_max: float) -> dict[str, np.ndarray]:
    """Boolean masks over the reference's mesh intervals (midpoint values)."""
    mid = {k: 0.5 * (ref.arrays[k][1:] + ref.arrays[k][:-1]) for k in ("Sf", "Sr", "u")}
    braking = mid["Sf"] + mid["Sr"] < 0.0
    power = ~braking & (mid["Sr"] * mid["u"] >= 0.99 * P_max)
    return {"braking": braking, "full power": power, "rest": ~braking & ~power}


def split(ref: ManoeuvreResult, case: ManoeuvreResult, masks) -> dict[str, float]:
    """Lap-time difference of ``case`` against ``ref`` per phase, s."""
    dt = np.interp(ref.s, case.s, case.t) - ref.t
    ddt = np.diff(dt)
    return {name: float(np.sum(ddt[m])) for name, m in masks.items()}


def main() -> None:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", help="sweep output directory (with reference/ and the cases)")
    args = ap.parse_args()
    d = Path(args.sweep_dir)
    ref = ManoeuvreResult.load(d / "reference")
    P_max = load_bike(ref.meta["bike"]["name"]).gross.P_max
    masks = phase_masks(ref, P_max)
    share = {k: float(np.sum(np.diff(ref.s)[m]) / (ref.s[-1] - ref.s[0])) for k, m in masks.items()}
    print("reference phases (share of the lap length): "
          + ", ".join(f"{k} {100 * v:.0f} %" for k, v in share.items()))
    print("| case | total (ms) | " + " | ".join(f"{p} (ms)" for p in PHASES) + " |")
    print("|---|---|" + "---|" * len(PHASES))
    for case_dir in sorted(p for p in d.iterdir() if p.is_dir() and p.name[0].isdigit()):
        case = ManoeuvreResult.load(case_dir)
        parts = split(ref, case, masks)
        total = case.lap_time - ref.lap_time
        print(f"| {case_dir.name} | {1e3 * total:+.1f} | "
              + " | ".join(f"{1e3 * parts[p]:+.1f}" for p in PHASES) + " |")


if __name__ == "__main__":
    main()
