"""Benchmark of the 3D multibody engine on the benchmark bicycle (Meijaard et al. 2007), Sharp's
motorcycle and the reference motorcycle (aprilia_250_1998, elastic tyres).

    python scripts/bench_multibody.py [--runs 5] [--cases ride_5s,benchmark_11_speeds,...]
    python scripts/bench_multibody.py --cases reference_lap_ride,mugello_lap_ride --runs 3
    python scripts/bench_multibody.py --study

Each case in ``CASES`` is a name and a setup (untimed: builds the model, the state) that
returns the timed call; the script prints the median wall and CPU time (time.process_time:
the fairer figure on a shared machine) of ``--runs`` calls, and for a ride (``aprilia_ride``)
the medians of its CPU per simulated second, steps and Newton iterations. The whole laps'
rides (the lap planned and the rider designed untimed; minutes each) run only when named.
``--study`` prints
the numbers of docs/benchmarks-multibody.md, "Nonlinear ride: energy and self-stability":
the integrator options and steps (energy error, contact height drift, constraint residuals at
the end, Newton iterations) and the decay or growth of perturbed rides against the linearised
engine's eigenvalues.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

from moto_exu import ManoeuvreSettings, load_bike, load_track, solve_manoeuvre
from moto_exu.multibody import follow
from moto_exu.multibody.engine import build, straight_running
from moto_exu.multibody.equations import Equations, velocity_rows
from moto_exu.multibody.linearise import linearise
from moto_exu.multibody.motorcycle import motorcycle_layout, multibody_layout
from moto_exu.multibody.ride import quasi_steady_manoeuvre, ride
from moto_exu.multibody.rider import design_rider
from moto_exu.multibody.simulate import (
    DEFAULT_STEP,
    Integrator,
    RideError,
    envelope_ratio,
    modal_eigenvalues,
    perturbed,
    simulate,
)
from moto_exu.multibody.stability import root_locus
from moto_exu.multibody.vehicle import load_vehicle
from moto_exu.reproduction.full_ride import RIDEABLE_MIN_LOAD
from moto_exu.track import canonical

VEHICLE = "meijaard_2007"
REFERENCE = "aprilia_250_1998"


def _model():
    return build(load_vehicle(VEHICLE).layout())


def _ride_5s() -> Callable[[], object]:
    """The 5 s ride at 5 m/s from a roll rate of 0.5 rad/s, default step."""
    model = _model()
    s = perturbed(model, 5.0, roll_rate=0.5)
    return lambda: simulate(model, s, 5.0)


def _locus(vehicle: str, speeds) -> Callable[[], object]:
    """Build the vehicle's model and take its named modes at every speed (the whole job)."""
    layout = load_vehicle(vehicle).layout()
    return lambda: root_locus(layout, speeds)


def _benchmark_11() -> Callable[[], object]:
    """The benchmark bicycle at v = 0, 1, ..., 10 m/s (Table 2)."""
    return _locus(VEHICLE, [float(v) for v in range(11)])


def _sharp_50() -> Callable[[], object]:
    """Sharp's (1971) motorcycle at 50 speeds over 5-60 m/s."""
    return _locus("sharp_1971", list(np.linspace(5.0, 60.0, 50)))


RIDE_SPEED = 35.0  # m/s, the quasi-steady reference on canonical.sweeper (roll to 0.56 rad)
RIDE_TIME = 4.0  # s: the straight and the clothoid into the arc


def _aprilia_ride() -> Callable[[], object]:
    """The reference motorcycle on elastic tyres with the virtual rider along the quasi-steady
    reference at 35 m/s on ``canonical.sweeper`` for 4 s at the ride's default step; the rider
    designed on speeds 30-40 m/s, rolls 0-0.6 rad (designs at 0 and 0.6 rad), untimed."""
    bike = load_bike(REFERENCE)
    model = build(motorcycle_layout(bike), steer_input=True, drive_input=True)
    ip = bike.inplane
    rolls = np.array([0.0, 0.3, 0.6])
    rider = design_rider(model, np.array([30.0, 35.0, 40.0]), rolls, kp=ip.ctrl_kp,
                         kd=ip.ctrl_kd, design_rolls=rolls[::2], rear_grip=ip.ctrl_rear_grip)
    track = canonical.sweeper()
    man = quasi_steady_manoeuvre(track, model.layout, RIDE_SPEED)
    return lambda: ride(model, rider, man, track=track, t_end=RIDE_TIME)


def _lap_ride(track_name: str, mode: str, u0: float | None) -> Callable[[], object]:
    """The reference motorcycle rides a lap planned with the main job's rideable margin
    (``RIDEABLE_MIN_LOAD`` on each tyre), a periodic lap once around from its steadiest
    sample; the plan and the rider (designed for it) untimed."""
    bike = load_bike(REFERENCE)
    track = load_track(track_name)
    settings = ManoeuvreSettings(mode=mode, u0=u0, min_load=RIDEABLE_MIN_LOAD)
    man = follow.as_ridden(solve_manoeuvre(track, bike, settings))
    model = build(motorcycle_layout(bike), steer_input=True, drive_input=True)
    rider = follow.rider_for(model, bike, man)
    return lambda: ride(model, rider, man, track=track)


def _aprilia_locus() -> Callable[[], object]:
    """The reference motorcycle on elastic tyres at 5, 6, ..., 75 m/s: at each speed the driven
    equilibrium (sag, spins, drive torque) and the linearisation (the CLI's whole job)."""
    layout = multibody_layout("aprilia_250_1998")
    return lambda: root_locus(layout, [float(v) for v in range(5, 76)])


# name -> setup (untimed) returning the timed call
CASES: list[tuple[str, Callable[[], Callable[[], object]]]] = [
    ("ride_5s", _ride_5s),
    ("benchmark_11_speeds", _benchmark_11),
    ("sharp_50_speeds", _sharp_50),
    ("aprilia_locus", _aprilia_locus),
    ("aprilia_ride", _aprilia_ride),
    # whole laps (minutes each; only when named in --cases)
    ("reference_lap_ride", lambda: _lap_ride("simple_circuit", "open", 72.0)),
    ("mugello_lap_ride", lambda: _lap_ride("mugello", "lap", None)),
]
LAPS = ("reference_lap_ride", "mugello_lap_ride")


def timed(fn: Callable[[], object], runs: int) -> tuple[float, float, list[float], list]:
    """Median wall time, median CPU time (s), all wall times and the results of ``runs``
    calls."""
    walls, cpus, results = [], [], []
    for _ in range(runs):
        t0, c0 = time.perf_counter(), time.process_time()
        results.append(fn())
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return statistics.median(walls), statistics.median(cpus), walls, results


def ride_figures(results: list) -> str:
    """Medians of a ride's CPU per simulated second, steps and Newton iterations (the rides'
    own counts, ``RideResult.meta``)."""
    metas = [r.meta for r in results]
    cpu = statistics.median(m["cpu_s"] / m["t_end"] for m in metas)
    steps = statistics.median(m["steps"] for m in metas)
    newton = statistics.median(m["newton_iterations"] for m in metas)
    return (f"  ride: {cpu:.3f} s CPU per simulated s, {steps:g} steps, {newton:g} Newton "
            f"iterations ({newton / steps:.2f} a step)")


INTEGRATORS = {
    "generalized-alpha rho 1, index 3 (default)": Integrator(),
    "generalized-alpha rho 0.9": Integrator(spectral_radius=0.9),
    "Newmark, index 3": Integrator(newmark=True),
    "Newmark, index 2": Integrator(newmark=True, index2=True),
    "full Newton": Integrator(modified_newton=False),
    "Newton rtol 1e-6": Integrator(newton_rtol=1e-6),
    "Newton rtol 1e-10": Integrator(newton_rtol=1e-10),
}


def study_integrators(model) -> None:
    """Energy error, contact drift and end residuals of the 5 s ride per option and step."""
    s = perturbed(model, 5.0, roll_rate=0.5)
    eq = Equations(model)
    at_velocity = velocity_rows(eq, s)
    print("| integrator | dt ms | energy error | contact drift m | joints m | contacts m/s "
          "| Newton its | wall s |")
    print("|---|---|---|---|---|---|---|---|")
    for factor in (1, 2, 4):
        dt = factor * DEFAULT_STEP
        for name, opt in INTEGRATORS.items():
            wall = timed(lambda dt=dt, opt=opt: simulate(model, s, 5.0, dt=dt,
                                                               integrator=opt), 1)[0]
            ride = simulate(model, s, 5.0, dt=dt, integrator=opt)
            c = np.abs(eq.constraints(ride.final))
            print(f"| {name} | {dt * 1e3:g} | {ride.energy_error():.2e} | "
                  f"{ride.contact_drift():.1e} | {c[~at_velocity].max():.0e} | "
                  f"{c[at_velocity].max():.0e} | {ride.newton_iterations} | {wall:.2f} |")


def study_steps(model) -> None:
    """The default integrator's energy error at dt, 2 dt, 4 dt, 8 dt: observed order."""
    print("| roll rate rad/s | dt ms | energy error | order | contact drift m |")
    print("|---|---|---|---|---|")
    for rate in (0.1, 0.5, 2.0):
        s = perturbed(model, 5.0, roll_rate=rate)
        previous = None
        for factor in (1, 2, 4, 8):
            ride = simulate(model, s, 5.0, dt=factor * DEFAULT_STEP, output_step=0.02)
            e = ride.energy_error()
            order = f"{np.log2(e / previous):.3f}" if previous else ""
            print(f"| {rate} | {factor * DEFAULT_STEP * 1e3:g} | {e:.3e} | {order} | "
                  f"{ride.contact_drift():.2e} |")
            previous = e


RIDES = ((3.0, 3.0), (4.0, 5.0), (5.0, 5.0), (6.0, 5.0), (7.0, 5.0), (7.0, 10.0))


def _modes(ride) -> str:
    lam, amp = modal_eigenvalues(ride.t, ride.roll, 4)
    keep = np.abs(amp) >= 1e-3 * np.abs(amp).max()
    lam = sorted(lam[keep], key=lambda x: -x.real)
    return ", ".join(f"{x.real:.5f}{x.imag:+.5f}i" if x.imag > 0 else f"{x.real:.5f}"
                     for x in lam if x.imag >= 0)


def study_stability(model) -> None:
    """Envelope ratio and identified modes of perturbed rides against the linearisation."""
    print("| v m/s | t_end s | roll rate rad/s | envelope last/first s | identified modes 1/s "
          "| linearised 1/s |")
    print("|---|---|---|---|---|---|")
    for speed, t_end in RIDES:
        lam = np.linalg.eigvals(linearise(model, straight_running(model, speed)).A)
        lam = sorted(lam[(np.abs(lam) > 1e-4) & (lam.imag >= 0)], key=lambda x: -x.real)
        linear = ", ".join(f"{x.real:.5f}{x.imag:+.5f}i" if x.imag > 0 else f"{x.real:.5f}"
                           for x in lam)
        for rate in (1e-3, 1e-2, 0.5):
            try:
                ride = simulate(model, perturbed(model, speed, roll_rate=rate), t_end)
            except RideError as exc:
                print(f"| {speed:g} | {t_end:g} | {rate:g} | failed: {exc} | | |")
                continue
            print(f"| {speed:g} | {t_end:g} | {rate:g} | {envelope_ratio(ride):.4g} | "
                  f"{_modes(ride)} | {linear} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--cases", default=",".join(name for name, _ in CASES if name not in LAPS))
    ap.add_argument("--study", action="store_true", help="print the docs' tables instead")
    args = ap.parse_args()
    if args.study:
        model = _model()
        for study in (study_integrators, study_steps, study_stability):
            study(model)
            print()
        return
    chosen = args.cases.split(",")
    for name, setup in CASES:
        if name in chosen:
            wall, cpu, walls, results = timed(setup(), args.runs)
            print(f"{name}: median wall {wall:.3f} s, CPU {cpu:.3f} s "
                  f"(runs {', '.join(f'{w:.3f}' for w in walls)})")
            if all(hasattr(r, "meta") and "cpu_s" in r.meta for r in results):
                print(ride_figures(results))


if __name__ == "__main__":
    main()
