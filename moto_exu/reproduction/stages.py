"""The main job: reproduce the paper's study into one directory, with a report that compares.

Stages (each cached by a hash of its inputs; ``force`` recomputes):
1. sweep: the reference manoeuvre on the simple circuit (cold) and the Table 2 variations
   (warm-started on the same mesh); the reference result is the manoeuvre of every later stage;
2. inplane: the Exudyn engine for the reference and the three design variants, the
   hand-written engine for the reference, and the comparison of the two engines;
3. road: beyond the paper, the full Mugello lap on its 3D road (``mugello_3d``) against its
   level twin (moto_exu.road_study, solved in a process of its own beside the 3D lap), with
   the in-plane analysis over both;
4. multibody: the 3D engine against the benchmarks' independent linear models, the reference
   motorcycle's root locus;
5. ride: the reference motorcycle's full multibody model rides the reference manoeuvre with
   the virtual rider (moto_exu.reproduction.full_ride), in a process of its own beside
   stages 2-4;
6. figures and the Rerun recording;
7. report.md: point by point against the paper, every claim with its number.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import time
from pathlib import Path

import numpy as np

from moto_exu import __version__, outputs
from moto_exu.reproduction.stage_cache import cached as _cached
from moto_exu.reproduction.stage_cache import log as _log
from moto_exu.reproduction.stage_cache import mark as _mark
from moto_exu.reproduction.story import PAPER_LAP_S
from moto_exu.sweep.spec import digest

INPLANE_VARIANTS = ("reference", "anti-dive", "progressive", "pinion-down")  # run by Exudyn
ROAD_TRACK = "mugello_3d"  # the 3D stage's track: the full lap, periodic
ROAD_QUICK = (430.0, 1330.0)  # m, the quick run's open part: the paper's San Donato to Poggio Secco


def sweep_spec(quick: bool):
    """The Table 2 sweep; ``quick``: a 300 m open part, coarse mesh, two variations."""
    from moto_exu.sweep import load_spec

    spec = load_spec("table2")
    if not quick:
        return spec
    settings = dataclasses.replace(spec.settings, mode="open", u0=70.0, mesh_step=8.0)
    return dataclasses.replace(spec, name="table2-quick", track="mugello_t1_t3",
                               segment_m=(0.0, 300.0), settings=settings,
                               variations=spec.variations[:2], sensitivity=None)


def stage_sweep(out: Path, quick: bool, force: bool, t0: float):
    """Reference manoeuvre plus Table 2; returns the outcome."""
    from moto_exu.sweep import run_sweep, write_reports

    spec = sweep_spec(quick)
    d = out / "table2"
    if force and d.exists():
        shutil.rmtree(d)
    outcome = run_sweep(spec, d, progress=True)
    write_reports(outcome)
    _log(f"sweep: {outcome.summary()}", t0)
    if not outcome.reference.ok:
        raise RuntimeError("the reference manoeuvre did not converge; see " + str(d))
    return outcome


def stage_inplane(out: Path, man_dir: Path, quick: bool, force: bool, t0: float) -> dict:
    """Both engines on the reference manoeuvre, the variants with Exudyn, and their agreement."""
    from moto_exu.inplane.engines import simulate
    from moto_exu.inplane.exudyn_model import SolverOptions
    from moto_exu.inplane.result import InplaneResult
    from moto_exu.manoeuvre.result import ManoeuvreResult
    from moto_exu.params.motorcycle import load_bike

    man = ManoeuvreResult.load(man_dir)
    bike = load_bike(man.meta["bike"]["name"])
    d = out / "inplane"
    runs = [("exudyn", v) for v in (INPLANE_VARIANTS[:1] if quick else INPLANE_VARIANTS)]
    runs.append(("handwritten", "reference"))
    # the Exudyn solver options in the key: a new default step recomputes the stage
    options = dataclasses.asdict(SolverOptions())
    key = digest(((man_dir / "manoeuvre.csv").read_text(), bike.identity(), runs, __version__,
                  options))
    if _cached(d, key, force):
        _log("inplane: reused (inputs unchanged)", t0)
    else:
        times = {}
        for engine, var in runs:
            t1 = time.perf_counter()
            res = simulate(bike, man, engine=engine, variant=var)
            res.save(d / f"{engine}-{var}")
            times[f"{engine}-{var}"] = time.perf_counter() - t1
            _log(f"inplane: {engine} {var} in {times[f'{engine}-{var}']:.1f} s", t0)
        _mark(d, key, wall_s=times)
    results = {name: InplaneResult.load(d / name) for name in
               (f"{e}-{v}" for e, v in runs)}
    return results


def _track_key(track) -> str:
    """SHA-256 of a track's node data (curvature, widths, the road at the nodes)."""
    import hashlib

    import numpy as np

    s = track.s_nodes
    road = track.road(s) if getattr(track, "is_3d", False) else {}
    arrays = [s, track.kappa_nodes, track.width_left_nodes, track.width_right_nodes,
              *(np.asarray(road[k]) for k in sorted(road))]
    return hashlib.sha256(b"".join(np.ascontiguousarray(a, float).tobytes()
                                   for a in arrays)).hexdigest()


def _road_problem(quick: bool):
    """(3D track, its level twin, settings) of the road stage."""
    from moto_exu.manoeuvre.problem import ManoeuvreSettings
    from moto_exu.road_study.level import level_twin
    from moto_exu.track import load_track

    track = load_track(ROAD_TRACK)
    if quick:
        track = track.segment(*ROAD_QUICK)
        settings = ManoeuvreSettings(mode="open", u0=70.0, mesh_step=8.0)
    else:
        settings = ManoeuvreSettings(mode="lap")
    return track, level_twin(track), settings


def _road_case(d: Path, name: str, quick: bool, bike, start: float) -> dict[str, float]:
    """One case of the road stage (``"road"``: the 3D lap, ``"level"``: its twin) solved into
    ``d / name`` and driven through the Exudyn in-plane engine; ``start``: the main job's
    start (wall clock). Returns the wall times (s)."""
    from moto_exu.manoeuvre.solver import ManoeuvreProblem

    t0 = time.perf_counter() - (time.time() - start)
    track, level, settings = _road_problem(quick)
    tr = {"road": track, "level": level}[name]
    t1 = time.perf_counter()
    res = ManoeuvreProblem(tr, settings).solve(bike)
    res.save(d / name)
    times = {name: time.perf_counter() - t1}
    _log(f"road: {tr.name} {settings.mode} {res.lap_time:.3f} s "
         f"({res.meta['iterations']} iterations, {times[name]:.1f} s)", t0)
    times.update(_road_inplane(d, name, "exudyn", bike, t0))
    return times


def _road_inplane(d: Path, name: str, engine: str, bike, t0: float) -> dict[str, float]:
    """The in-plane ``engine`` driven by the road case ``name``'s manoeuvre (read back from
    ``d``) into ``d / inplane-{engine}-{name}``; returns its wall time (s)."""
    from moto_exu.inplane.engines import simulate
    from moto_exu.manoeuvre.result import ManoeuvreResult

    t1 = time.perf_counter()
    man = ManoeuvreResult.load(d / name)
    key = f"inplane-{engine}-{name}"
    simulate(bike, man, engine=engine, variant="reference").save(d / key)
    wall = time.perf_counter() - t1
    _log(f"road: in-plane {engine} on {name} in {wall:.1f} s", t0)
    return {key: wall}


def stage_road(out: Path, bike, quick: bool, force: bool, t0: float) -> tuple:
    """The 3D road against its level twin for the Table 2 sweep's motorcycle: both manoeuvres,
    then Exudyn over both and the hand-written engine over the 3D one; returns the 3D track
    and the results by name. The level twin is solved in a process of its own beside the 3D
    lap (the machine's second core, shared with the ride stage)."""
    import multiprocessing

    from moto_exu.inplane.result import InplaneResult
    from moto_exu.manoeuvre.problem import model_fingerprint
    from moto_exu.manoeuvre.result import ManoeuvreResult

    track, level, settings = _road_problem(quick)
    d = out / "road"
    key = digest((_track_key(track), bike.identity(), settings.to_dict(), __version__,
                  model_fingerprint()))
    names = {"road": track, "level": level}
    if _cached(d, key, force):
        _log("road: reused (inputs unchanged)", t0)
    else:
        start = time.time() - (time.perf_counter() - t0)  # the main job's start, wall clock
        # a Pool's exit terminates its worker: an interrupt here does not wait for the twin
        with multiprocessing.get_context("spawn").Pool(
                1, initializer=outputs.ignore_stop_signals) as pool:
            twin = pool.apply_async(_road_case, (d, "level", quick, bike, start))
            times = _road_case(d, "road", quick, bike, start)
            times.update(_road_inplane(d, "road", "handwritten", bike, t0))
            times.update(twin.get())
        _mark(d, key, wall_s=times)
    results = {name: ManoeuvreResult.load(d / name) for name in names}
    results.update({f"inplane-{e}-{n}": InplaneResult.load(d / f"inplane-{e}-{n}")
                    for e, n in (("exudyn", "road"), ("exudyn", "level"),
                                 ("handwritten", "road"))})
    return track, results


MULTIBODY_SPEEDS = (5.0, 75.0, 5.0)  # m/s: the reference motorcycle's root locus, start/stop/step
MULTIBODY_SPEEDS_QUICK = (10.0, 60.0, 25.0)


def stage_multibody(out: Path, bike, quick: bool, force: bool, t0: float) -> dict:
    """Beyond the paper, the 3D multibody engine: the benchmark bicycle and Sharp's motorcycle
    against the independent linear models, and the reference motorcycle's straight-running
    root locus (eigenvalues.csv and its figure under ``out/multibody``); returns the numbers."""
    from moto_exu.manoeuvre.problem import model_fingerprint
    from moto_exu.multibody import study
    from moto_exu.multibody.result import StabilityResult
    from moto_exu.viz.root_locus import plot_root_locus

    d = out / "multibody"
    lo, hi, step = MULTIBODY_SPEEDS_QUICK if quick else MULTIBODY_SPEEDS
    speeds = list(np.arange(lo, hi + 0.5 * step, step))
    key = digest((bike.identity(), speeds, __version__, model_fingerprint()))
    if _cached(d, key, force):
        _log("multibody: reused (inputs unchanged)", t0)
        return json.loads((d / "checks.json").read_text()) | {
            "locus": StabilityResult.load(d / "reference")}
    t1 = time.perf_counter()
    checks = {"benchmark": study.benchmark_check(range(0, 11, 5) if quick else range(11)),
              "sharp": study.sharp_check((10.0, 40.0) if quick else
                                         (5.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0))}
    _log(f"multibody: benchmark within {checks['benchmark']['eigenvalues']:.1e} 1/s, Sharp "
         f"within {checks['sharp']['relative']:.1e} of the linear models", t0)
    locus = study.motorcycle_locus(bike, speeds)
    locus.save(d / "reference")
    plot_root_locus(locus, d / "reference")
    checks["wall_s"] = time.perf_counter() - t1
    (d / "checks.json").write_text(json.dumps(checks, indent=2))
    _mark(d, key, wall_s=checks["wall_s"])
    _log(f"multibody: {bike.name} root locus at {len(speeds)} speeds "
         f"({checks['wall_s']:.1f} s)", t0)
    return checks | {"locus": locus}


def _stage_track(spec):
    """The sweep's track (its segment, when the sweep rides one)."""
    from moto_exu.track import load_track

    track = load_track(spec.track)
    return track if spec.segment_m is None else track.segment(*spec.segment_m)


def reproduce(out: Path, *, force: bool = False, quick: bool = False) -> int:
    """Run every stage into ``out``; returns the exit status (0 when all succeeded)."""
    t0 = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    timings: dict[str, float] = {}
    _log(f"moto-exu {__version__}: reproducing Cossalter et al. (1999) into {out}", t0)

    t1 = time.perf_counter()
    outcome = stage_sweep(out, quick, force, t0)
    timings["reference manoeuvre + Table 2 sweep"] = time.perf_counter() - t1
    man_dir = out / "manoeuvre"
    from moto_exu.sweep.records import case_dir

    if man_dir.exists():
        shutil.rmtree(man_dir)
    shutil.copytree(case_dir(out / "table2", "reference"), man_dir)
    from moto_exu.reproduction.full_ride import start_stage_ride

    t_ride = time.perf_counter()  # the full motorcycle's ride, beside the next stages
    pending_ride = start_stage_ride(out, man_dir, outcome.spec, quick, force, t0)

    t1 = time.perf_counter()
    inplane = stage_inplane(out, man_dir, quick, force, t0)
    timings["in-plane (Exudyn variants + hand-written)"] = time.perf_counter() - t1

    t1 = time.perf_counter()
    road_track, road = stage_road(out, outcome.spec.load_bike(), quick, force, t0)
    timings["3D road (Mugello lap, 3D and level, in-plane)"] = time.perf_counter() - t1

    t1 = time.perf_counter()
    multibody = stage_multibody(out, outcome.spec.load_bike(), quick, force, t0)
    timings["multibody engine (benchmarks, root locus)"] = time.perf_counter() - t1

    ride = pending_ride.result()
    from moto_exu.manoeuvre.result import ManoeuvreResult
    from moto_exu.reproduction.full_ride import compare_with_inplane

    compare_with_inplane(out, ManoeuvreResult.load(man_dir), inplane["exudyn-reference"])
    timings["full multibody motorcycle rides the lap (beside the stages above)"] = \
        time.perf_counter() - t_ride

    t1 = time.perf_counter()
    from moto_exu.inplane.engines import validation_tolerances
    from moto_exu.manoeuvre.result import ManoeuvreResult
    from moto_exu.params.motorcycle import load_bike
    from moto_exu.viz import (
        plot_engine_comparison,
        plot_inplane,
        plot_manoeuvre,
        plot_road_comparison,
        record_manoeuvre,
    )

    man = ManoeuvreResult.load(man_dir)
    bike = load_bike(man.meta["bike"]["name"])
    spec = outcome.spec
    track = _stage_track(spec)
    exu = {k.split("-", 1)[1]: v for k, v in inplane.items() if k.startswith("exudyn-")}
    figs = list(plot_manoeuvre(man, out / "figures", track=track, close=True))
    figs += list(plot_inplane(exu, out / "figures", close=True))
    figs += list(plot_engine_comparison(
        inplane["exudyn-reference"], inplane["handwritten-reference"], out / "figures",
        validation_tolerances(bike), close=True))
    figs += list(plot_road_comparison(road["road"], road["level"], out / "figures"))
    rrd = record_manoeuvre(man, track, out / "moto_exu.rrd", inplane=exu)
    record_manoeuvre(road["road"], road_track, out / "road" / "road_3d.rrd",
                     inplane={"reference": road["inplane-exudyn-road"]})
    timings["figures + recording"] = time.perf_counter() - t1
    _log(f"figures: {len(figs)} files; recording {rrd}", t0)

    from moto_exu.inplane.engines import engine_differences
    from moto_exu.reproduction.report import write_report

    agreement = engine_differences(inplane["exudyn-reference"],
                                   inplane["handwritten-reference"])
    timings["total"] = time.perf_counter() - t0
    report = write_report(out, man, outcome, inplane, agreement, timings, bike, road,
                          multibody, ride)
    _log(f"report: {report}", t0)
    print(f"lap time {man.lap_time:.3f} s (paper {PAPER_LAP_S} s); "
          f"sweep {outcome.summary()}; engines agree: "
          f"strokes {1e3 * max(agreement['stroke_f'], agreement['stroke_r']):.3f} mm, "
          f"pitch {agreement['pitch']:.2e} rad; total {timings['total']:.0f} s; "
          f"files in {out}")
    return 0 if not outcome.failed else 1
