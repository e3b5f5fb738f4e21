"""Beyond the paper, in the main job: the reference motorcycle's full multibody model rides the
reference lap with the virtual rider (moto_exu.multibody.follow), the stability along the lap,
and the report's section "Beyond the paper: the full motorcycle rides the reference lap".

Files under ``out/ride``: ``ride.csv``/``ride.json`` (a completed ride), or
``failed/samples.csv`` and ``failed/failure.json`` (a ride that capsized or left the road:
the samples up to there, for diagnosis, never named as a ride result); ``lap_stability.csv``
/``.json`` (weave and wobble at the manoeuvre's speed and roll every
:data:`STABILITY_STEP` m), ``figures/``, ``ride.rrd`` and ``variants/`` (the design variants
in the full model, moto_exu.multibody.variants). ``rideable/`` holds the same lap planned
with :data:`RIDEABLE_MIN_LOAD` on each tyre (``rideable/manoeuvre/``) and its ride, in the
same files (not in the quick run).
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import time
from pathlib import Path

import numpy as np

from moto_exu import __version__, outputs
from moto_exu.multibody.result import RideResult
from moto_exu.reproduction.stage_cache import RECORD, cached, log, mark
from moto_exu.sweep.spec import digest

VARIANT_SPEEDS = tuple(float(v) for v in range(10, 76, 5))  # m/s: design variants, straight
VARIANT_TURN = (45.0, 0.6)  # m/s, rad: the variants' steady turn (a corner of the lap)
STABILITY_STEP = 50.0  # m, the stability along the lap's samples
STABILITY_STEP_QUICK = 150.0  # m
QUICK_T = 2.0  # s: the quick run rides the manoeuvre's first seconds
# 1: each tyre's share of the weight the rideable plan keeps (the gross model's min_load);
# planned with 5 % and 15 % the full model's rear wheel lifts in the first braking
# (docs/rider.md, "Rides")
RIDEABLE_MIN_LOAD = 0.3
RIDEABLE = "rideable"  # its folder under out/ride


class FailedRide(RideResult):
    """The samples of a ride that did not finish, up to its failure (for diagnosis): the
    ride's columns under other file names, so that no reader takes them for a ride."""

    CSV_NAME, JSON_NAME = "samples.csv", "failure.json"


def _key(bike, man_dir: Path, quick: bool) -> str:
    import hashlib

    from moto_exu.manoeuvre.problem import model_fingerprint

    files = [hashlib.sha256((man_dir / n).read_bytes()).hexdigest()
             for n in ("manoeuvre.csv", "manoeuvre.json")]
    return digest((bike.identity(), files, __version__, model_fingerprint(), quick,
                   RIDEABLE_MIN_LOAD))


def stage_ride(out: Path, man_dir: Path, bike, track, quick: bool, force: bool,
               t0: float) -> dict:
    """Ride the manoeuvre in ``man_dir`` (the reference lap) with the full multibody model of
    ``bike``, and the same lap planned with :data:`RIDEABLE_MIN_LOAD` (not in the quick run)
    with the same rider; the stability along it and the design variants; returns {"ride":
    RideResult or None, "failure": None or {"message"}, "failed": the failed ride's samples
    (a RideResult) or None, "stability": LapStabilityResult, "rideable": None or the same
    keys for the second plan and its "plan", "wall_s", "folder"}."""
    from moto_exu.manoeuvre.result import ManoeuvreResult
    from moto_exu.multibody import follow, lap_stability
    from moto_exu.multibody.engine import build
    from moto_exu.multibody.motorcycle import motorcycle_layout

    d = out / "ride"
    key = _key(bike, man_dir, quick)
    if cached(d, key, force):
        log("ride: reused (inputs unchanged)", t0)
        return _load(d)
    if d.exists():
        shutil.rmtree(d)
    t1 = time.perf_counter()
    man = ManoeuvreResult.load(man_dir)
    plan = None if quick else _rideable_plan(man, bike, track, d / RIDEABLE / "manoeuvre", t0)
    layout = motorcycle_layout(bike)
    rider = follow.rider_for(build(layout, steer_input=True, drive_input=True), bike, man,
                             lambda m: log(m, t0), QUICK_T if quick else None,
                             () if plan is None else (plan,))
    step = STABILITY_STEP_QUICK if quick else STABILITY_STEP
    k = lap_stability.samples(man.s, step)
    if quick:
        k = k[man.t[k] - man.t[0] <= QUICK_T]
    stability = lap_stability.stability_along(layout, man.s[k], man.t[k], man.u[k],
                                              man.phi[k])
    stability.meta["step_m"] = step
    stability.save(d)
    failure = _ride(man, bike, track, rider, d, QUICK_T if quick else None, t0, stability)
    rideable = None if plan is None else _ride(plan, bike, track, rider, d / RIDEABLE,
                                               None, t0)
    _variants(bike, quick, d / "variants", t0)
    wall = time.perf_counter() - t1
    mark(d, key, failure=failure, rideable_failure=rideable, wall_s=wall)
    outcome = "" if plan is None else \
        f"; with min_load {RIDEABLE_MIN_LOAD}: {'failed' if rideable else 'completed'}"
    log(f"ride: {'failed' if failure else 'completed'}{outcome}, stability at {k.size} points "
        f"({wall:.0f} s)", t0)
    return _load(d)


def _rideable_plan(man, bike, track, folder: Path, t0: float):
    """The manoeuvre's lap planned again with each tyre keeping :data:`RIDEABLE_MIN_LOAD` of
    the weight (its other settings the manoeuvre's), saved in ``folder``; None when the
    optimal control does not converge."""
    from moto_exu.manoeuvre.problem import ManoeuvreSettings
    from moto_exu.manoeuvre.solver import solve_manoeuvre

    settings = dataclasses.replace(ManoeuvreSettings(**man.meta["settings"]),
                                   min_load=RIDEABLE_MIN_LOAD)
    plan = solve_manoeuvre(track, bike, settings)
    if not plan.meta.get("success", False):
        log(f"ride: the plan with min_load {RIDEABLE_MIN_LOAD} did not converge "
            f"({plan.meta.get('status')}); no rideable plan", t0)
        return None
    plan.save(folder)
    log(f"ride: the lap planned with min_load {RIDEABLE_MIN_LOAD}: {plan.lap_time:.3f} s "
        f"(against {man.lap_time:.3f} s)", t0)
    return plan


def _ride(man, bike, track, rider, folder: Path, t_end, t0: float, stability=None):
    """Ride ``man`` with ``rider``: the ride's files, figures and recording in ``folder`` (or
    the failed ride's samples and figures in ``folder/failed``); the failure ({"message"})
    or None."""
    from moto_exu.multibody import follow
    from moto_exu.multibody.motorcycle import motorcycle_layout
    from moto_exu.multibody.ride import RideFailure
    from moto_exu.viz.multibody_recording import record_lap_ride
    from moto_exu.viz.ride_figures import plot_ride

    try:
        ride = follow.ride_manoeuvre(man, bike, track, t_end=t_end, rider=rider,
                                     progress=lambda m: log(m, t0))
    except RideFailure as exc:
        log(f"ride: {exc}", t0)
        failed = FailedRide(arrays=exc.samples, meta={"failure": str(exc)})
        failed.save(folder / "failed")
        plot_ride(failed, man, folder / "failed" / "figures")
        return {"message": str(exc)}
    ride.save(folder)
    plot_ride(ride, man, folder / "figures", stability)
    record_lap_ride(ride, motorcycle_layout(bike), track, folder / "ride.rrd", manoeuvre=man)
    return None


def _variants(bike, quick: bool, folder: Path, t0: float) -> None:
    """The design variants in the full model (moto_exu.multibody.variants): weave and wobble
    over speed, the steering torque in one steady turn, the dive under braking; files and
    figure in ``folder``."""
    from moto_exu.multibody.variants import design_variants
    from moto_exu.viz.multibody_variants import plot_variants

    speed, roll = VARIANT_TURN
    study = design_variants(bike, (20.0, 50.0) if quick else VARIANT_SPEEDS, (speed,), (roll,))
    study.save(folder)
    plot_variants(study, folder)
    log(f"ride: design variants {', '.join(study.damping.meta['variants'])}", t0)


def variants_table(folder: Path) -> str:
    """The report's table of the design variants (the files of :func:`_variants`)."""
    from moto_exu.multibody.variants import DesignVariants

    study = DesignVariants.load(folder)
    speed, roll = VARIANT_TURN
    rows = [f"| variant | weave least damped | wobble least damped | wobble unstable from | "
            f"steering torque at {speed:.0f} m/s, {roll:.1f} rad | largest fork stroke "
            "braking |", "|---|---|---|---|---|---|"]
    for name in study.damping.meta["variants"]:
        info = study.summary.get(name, {})
        (vw, zw), (vb, zb) = info["weave_least_damped"], info["wobble_least_damped"]
        lost = info.get("wobble_critical_speeds") or []
        stroke = info.get("max_stroke_f")
        rows.append(f"| {name} | {zw:.3f} at {vw:.0f} m/s | {zb:.3f} at {vb:.0f} m/s | "
                    f"{', '.join(f'{v:.1f}' for v in lost) or 'stable'} m/s | "
                    f"{study.torque.at(name, 'steer_torque', speed, roll):.2f} N m | "
                    f"{'-' if stroke is None else f'{1e3 * stroke:.1f} mm'} |")
    return "\n".join(rows)


def start_stage_ride(out: Path, man_dir: Path, spec, quick: bool, force: bool, t0: float):
    """:func:`stage_ride` in a process of its own beside the main job's other stages (the
    second core); returns a handle whose ``result()`` is the stage's dict, read back from its
    files (the ride's poses are in its recording). The process is a ``multiprocessing.Pool``
    worker: an interrupted main job terminates it on its way out instead of waiting for it."""
    import multiprocessing

    start = time.time() - (time.perf_counter() - t0)  # the main job's start, wall clock
    pool = multiprocessing.get_context("spawn").Pool(1, initializer=outputs.ignore_stop_signals)
    pending = pool.apply_async(_stage_ride_process, (out, man_dir, spec, quick, force, start))
    pool.close()
    return _Pending(pending, pool, out / "ride")


class _Pending:
    """A ride stage running in another process."""

    def __init__(self, pending, pool, folder: Path):
        self.pending, self.pool, self.folder = pending, pool, folder

    def result(self) -> dict:
        self.pending.get()  # re-raises the stage's error
        self.pool.join()
        return _load(self.folder)


def _stage_ride_process(out: Path, man_dir: Path, spec, quick: bool, force: bool,
                        start: float) -> None:
    from moto_exu.track import load_track

    track = load_track(spec.track)
    if spec.segment_m is not None:
        track = track.segment(*spec.segment_m)
    t0 = time.perf_counter() - (time.time() - start)
    stage_ride(out, man_dir, spec.load_bike(), track, quick, force, t0)


def compare_with_inplane(out: Path, man, inplane) -> Path | None:
    """The ride's comparison figure again with the in-plane engine's loads and strokes along
    the same manoeuvre (``inplane``: its InplaneResult), over the completed ride or the
    failed one's samples; the figure's path (None without a ride)."""
    from moto_exu.viz.figures import save_figures
    from moto_exu.viz.ride_figures import ride_comparison

    d = out / "ride"
    if (d / RideResult.CSV_NAME).is_file():
        ride, folder = RideResult.load(d), d / "figures"
    elif (d / "failed" / FailedRide.CSV_NAME).is_file():
        ride, folder = FailedRide.load(d / "failed"), d / "failed" / "figures"
    else:
        return None
    save_figures({"ride_comparison": ride_comparison(ride, man, inplane)}, folder,
                 close=True)
    return folder / "ride_comparison.png"


def _failure_story(failed, man) -> str:
    """What the samples of a failed ride say: how it tracked until the rear tyre's load first
    vanished, and where, against what the manoeuvre planned there."""
    if failed is None or not failed.t.size:
        return ""
    lifted = np.flatnonzero(failed.Nr <= 0.0) if "Nr" in failed.arrays else np.array([])
    k = int(lifted[0]) if lifted.size else failed.t.size
    before = RideResult(arrays={c: v[:max(k, 1)] for c, v in failed.arrays.items()})
    s = before.summary()
    text = (f"Until {'the rear wheel lifted' if lifted.size else 'then'}: largest deviation "
            f"{s['max_deviation']:.2f} m, RMS roll error {s['rms_roll_error']:.3f} rad, "
            f"steering torque up to {s['max_steer_torque']:.0f} N m.")
    if lifted.size:
        planned = float(np.interp(failed.s[k], man.s, man.Nr))
        text += (f" The rear tyre's load first fell to 0 N at t = {failed.t[k]:.2f} s, "
                 f"s = {failed.s[k]:.0f} m, braking at {failed.brake_front[k]:.0f} N m in "
                 f"front, where the gross model planned {planned:.0f} N: its quasi-static "
                 "load transfer on a fixed geometry has neither the fork's dive nor the "
                 "rear's top-out and hop (docs/rider.md).")
    return text


def _load(d: Path) -> dict:
    from moto_exu.multibody.result import LapStabilityResult

    info = json.loads((d / RECORD).read_text())
    return {**_rides(d), "failure": info["failure"], "wall_s": info["wall_s"],
            "stability": LapStabilityResult.load(d), "folder": str(d),
            "rideable": _rideable(d / RIDEABLE, info.get("rideable_failure"))}


def _rides(d: Path) -> dict:
    """{"ride": the completed ride in ``d`` or None, "failed": the failed one's samples or
    None}."""
    ride = RideResult.load(d) if (d / RideResult.CSV_NAME).is_file() else None
    failed = FailedRide.load(d / "failed") if (d / "failed" / FailedRide.CSV_NAME).is_file() \
        else None
    return {"ride": ride, "failed": failed}


def _rideable(d: Path, failure) -> dict | None:
    """The rideable plan and its ride (None when there is none)."""
    from moto_exu.manoeuvre.result import ManoeuvreResult

    if not (d / "manoeuvre" / "manoeuvre.csv").is_file():
        return None
    return {**_rides(d), "plan": ManoeuvreResult.load(d / "manoeuvre"), "failure": failure,
            "folder": str(d)}


def ride_section(stage: dict, man, bike) -> str:
    """The report's section on the full motorcycle's ride (``stage``: :func:`stage_ride`)."""
    from moto_exu.multibody.lap_stability import least_damped

    stability = stage["stability"]
    lines = ["| mode | least damped at s | speed | roll | frequency | damping ratio |",
             "|---|---|---|---|---|---|"]
    for mode in stability.meta["modes"]:
        if (stability.mode == stability.meta["modes"].index(mode)).any():
            w = least_damped(stability, mode)
            lines.append(f"| {mode} | {w['s']:.0f} m | {w['speed']:.1f} m/s | "
                         f"{w['roll']:.2f} rad | {w['frequency']:.2f} Hz | "
                         f"{w['damping_ratio']:.3f} |")
    outcome = _outcome(stage, man, "ride")
    rideable = _rideable_paragraph(stage.get("rideable"), man)
    return f"""## Beyond the paper: the full motorcycle rides the reference lap

The reference motorcycle ({bike.name}) as a full multibody model (rear frame with the rider,
front assembly on the steering head, fork slider and swingarm with the `[inplane]` springs,
dampers and chain force, elastic toroidal tyres, drag and lift) rides the optimal manoeuvre
with a virtual rider: steering torque from the steady turns' feed-forward, an LQR with
Bryson's weights on the engine's own linearisation and the LQ preview of the path and of the
reference ahead; drive and brakes from the in-plane drive's speed controller with its load
guard on the machine's own geometry (docs/rider.md).

{outcome}
{rideable}
Stability along the lap: weave and wobble of the engine linearised about the steady turn at
the manoeuvre's speed and roll every {stability.meta["step_m"]:.0f} m
(`ride/lap_stability.csv`, figure `ride/figures/ride_stability.png`):

{chr(10).join(lines)}

Design variants in the full model (`ride/variants/`, figure `ride/variants/
multibody_variants.png`; straight running for weave and wobble, docs/multibody.md):

{variants_table(Path(stage["folder"]) / "variants")}
"""


def _outcome(stage: dict, man, folder: str) -> str:
    """What became of a ride: its targets when it finished, else where and why it failed."""
    ride = stage["ride"]
    if ride is None:
        return (f"The ride did not finish: {stage['failure']['message']}. The samples up to "
                f"there are in `{folder}/failed/samples.csv` with their figures "
                f"(`{folder}/failed/figures/`). " + _failure_story(stage["failed"], man))
    s = ride.summary()
    k = int(np.argmax(np.abs(ride.deviation)))
    duration = man.t[-1] - man.t[0]
    rows = [("largest deviation from the optimal path",
             f"{s['max_deviation']:.2f} m at s = {ride.s[k]:.0f} m", "0.5 m",
             s["max_deviation"] <= 0.5),
            ("RMS roll error", f"{s['rms_roll_error']:.3f} rad", "0.03 rad",
             s["rms_roll_error"] <= 0.03),
            ("RMS speed error", f"{s['rms_speed_error']:.2f} m/s", "0.5 m/s",
             s["rms_speed_error"] <= 0.5),
            ("elapsed time against the manoeuvre's",
             f"{s['time_error']:+.3f} s ({100 * s['time_error'] / duration:+.3f} %)",
             "0.5 %", abs(s["time_error"]) <= 0.005 * duration),
            ("inside the borders", "everywhere", "everywhere", True)]
    table = "\n".join(["| measure | ride | target | met |", "|---|---|---|---|"] +
                       [f"| {a} | {b} | {c} | {'yes' if ok else 'no'} |"
                        for a, b, c, ok in rows])
    return (f"The ride finished ({ride.meta['t_end']:.2f} s of {duration:.2f} s; "
            f"`{folder}/ride.csv`, recording `{folder}/ride.rrd`):\n\n{table}\n\n"
            + ("" if s["max_deviation"] <= 0.5 else _deviation_story(ride) + " ")
            + f"The rider's steering torque peaks at {s['max_steer_torque']:.0f} N m (RMS "
            f"{s['rms_steer_torque']:.0f} N m; `{folder}/figures/ride_steering.png` beside "
            "Fig. 6).")


def _deviation_story(ride) -> str:
    """How the largest deviation built up: from where the deviation last had the other sign
    (or the start) to its peak, the roll error's range and the speed and front load there."""
    dev = np.asarray(ride.deviation)
    k = int(np.argmax(np.abs(dev)))
    other = np.nonzero(np.sign(dev[:k + 1]) != np.sign(dev[k]))[0]
    j = int(other[-1]) + 1 if other.size else 0
    span = slice(j, k + 1)
    roll = ride.roll_error[span]
    text = (f"The largest deviation builds up from s = {ride.s[j]:.0f} m to s = "
            f"{ride.s[k]:.0f} m ({ride.t[k] - ride.t[j]:.2f} s), the machine's roll "
            f"{roll.min():+.3f} to {roll.max():+.3f} rad from the plan's there, its speed "
            f"from {ride.u[j]:.1f} to {ride.u[k]:.1f} m/s")
    if "Nf" in ride.arrays and np.isfinite(ride.arrays["Nf"][span]).all():
        nf = ride.arrays["Nf"][span]
        text += f", its front load {nf.min():.0f}-{nf.max():.0f} N"
    return text + (": the rider's designs are linearised about steady turns at a constant "
                   "speed, without the load transfer of braking or driving (docs/rider.md).")


def _rideable_paragraph(rideable: dict | None, man) -> str:
    """The report's paragraph on the lap planned with :data:`RIDEABLE_MIN_LOAD`."""
    if rideable is None:
        return ""
    plan = rideable["plan"]
    return (f"\nPlanned again with each tyre keeping {100 * RIDEABLE_MIN_LOAD:.0f} % of the "
            f"weight (the gross model's `min_load`, {100 * man.meta['settings']['min_load']:.0f}"
            f" % above; `ride/{RIDEABLE}/manoeuvre/`), the lap takes {plan.lap_time:.3f} s "
            f"against {man.lap_time:.3f} s. " + _outcome(rideable, plan, f"ride/{RIDEABLE}")
            + "\n")
