"""Command-line interface: argument parsing, then each subcommand calls the library and
writes its files (published from a temporary folder only on success)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from moto_exu import __version__, outputs

EXIT_NOT_MET, EXIT_INPUT, EXIT_SOLVE = 1, 2, 3


def _err(msg: str) -> None:
    print(f"moto-exu: error: {msg}", file=sys.stderr)


def cmd_solve(a: argparse.Namespace) -> int:
    from moto_exu.manoeuvre.problem import ManoeuvreSettings
    from moto_exu.manoeuvre.solver import ManoeuvreProblem
    from moto_exu.params.motorcycle import load_bike
    from moto_exu.track import load_track

    out = outputs.check_out_dir(a.out)
    outputs.check_solve_folder(out, a.force)
    track, bike = load_track(a.track), load_bike(a.bike)
    mode = "lap" if a.lap else "open" if a.open else ("lap" if track.closed else "open")
    _check_solve(a, track, bike, mode)
    extra = {} if a.min_load is None else {"min_load": a.min_load}
    settings = ManoeuvreSettings(mode=mode, mesh_step=a.mesh, u0=a.u0, **extra)
    t0 = time.perf_counter()
    prob = ManoeuvreProblem(track, settings, solver=a.solver, verbose=not a.quiet,
                            ipopt={"print_frequency_iter": 10} if not a.quiet else None)
    print(f"moto-exu: {track.name} ({track.length:.0f} m, {mode}), {bike.name}: NLP "
          f"{prob.size['variables']} variables, {prob.size['constraints']} constraints, "
          f"built in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    result = prob.solve(bike)
    base = prob.baseline(bike)
    result.meta["baseline_lap_time_s"] = base.lap_time
    with outputs.staging(out) as tmp:
        result.carry_track(track, tmp)
        result.save(tmp)
        if not a.no_plots:
            from moto_exu.viz.figures import plot_manoeuvre

            plot_manoeuvre(result, tmp / "figures", close=True)
            outputs.write_figure_record(tmp / "figures", outputs.manoeuvre_digest(tmp))
        outputs.publish(tmp, out, clear=outputs.SOLVE_OWNS)
    m = result.meta
    print(f"lap time {result.lap_time:.3f} s (quasi-steady centre-line baseline "
          f"{base.lap_time:.3f} s); IPOPT {m['status']}, {m['iterations']} iterations, "
          f"{m['wall_time_s']:.1f} s; max violation {m['constraint_violation']:.1e}; "
          f"penalty share {m['penalty_share']:.1e}; written to {out}")
    return 0


def _check_solve(a: argparse.Namespace, track, bike, mode: str) -> None:
    """Reject settings no motorcycle can meet before anything is solved (ValueError)."""
    from moto_exu.manoeuvre.qss import top_speed
    from moto_exu.params.limits import check_mesh

    check_mesh(a.mesh, track.length)
    if a.min_load is not None and not 0.0 <= a.min_load < 0.5:
        raise ValueError(f"--min-load = {a.min_load}: each tyre's share of the weight must "
                         "lie in [0, 0.5)")
    if a.u0 is None:
        return
    if mode == "lap":
        raise ValueError("--u0: a periodic lap has no initial speed (use --open)")
    v_top = top_speed(bike.gross)
    if not 0 < a.u0 <= v_top:
        raise ValueError(f"--u0 = {a.u0} m/s: must be > 0 and at most {bike.name}'s "
                         f"power-limited top speed {v_top:.1f} m/s")


class _Progress:
    """Simulated time of a long run on stderr, at most twice a second (a callable of t, s)."""

    def __init__(self, label: str, t_end: float):
        self.label, self.t_end, self.last = label, t_end, time.perf_counter()
        self.tty = sys.stderr.isatty()

    def __call__(self, t: float) -> None:
        now = time.perf_counter()
        if now - self.last < (0.5 if self.tty else 10.0):
            return
        self.last = now
        end = "\r" if self.tty else "\n"
        print(f"  {self.label}: t = {t:6.1f} of {self.t_end:.1f} s", end=end, file=sys.stderr,
              flush=True)


def _load_manoeuvre(folder: str):
    """The manoeuvre result in ``folder`` with every column the in-plane drive reads."""
    from moto_exu.columns import load_result
    from moto_exu.inplane.drive import check_manoeuvre
    from moto_exu.manoeuvre.result import ManoeuvreResult

    man = load_result(ManoeuvreResult, folder)
    check_manoeuvre(man, folder)
    return man


def cmd_inplane(a: argparse.Namespace) -> int:
    """Exit 0, or EXIT_NOT_MET when --compare finds a tolerance not met (results written)."""
    from moto_exu.inplane.engines import (
        REFERENCE_ENGINE,
        compare_engines,
        comparison_engine,
        simulate,
    )
    from moto_exu.params.motorcycle import load_bike

    man = _load_manoeuvre(a.result)
    bike = load_bike(a.bike) if a.bike else outputs.result_bike(man, a.result)
    out = outputs.check_out_dir(a.out if a.out else Path(a.result) / "inplane")
    digest = outputs.manoeuvre_digest(a.result)
    clear = outputs.claim_inplane_folder(out, digest, a.force)
    runs = [(a.engine, var) for var in a.variant]
    if a.compare:
        runs.append((comparison_engine(a.engine), a.variant[0]))
    results = {}
    for engine, var in runs:
        t0 = time.perf_counter()
        options = {"dt": a.dt} if a.dt is not None and engine == "exudyn" else {}
        res = simulate(bike, man, engine=engine, variant=var,
                       progress=_Progress(f"{engine} {var}", float(man.t[-1])), **options)
        res.meta["manoeuvre_sha256"] = digest
        results[(engine, var)] = res
        print(f"moto-exu: in-plane {engine} {var}: {time.perf_counter() - t0:.1f} s, "
              f"speed tracking RMS {res.meta['speed_rms']:.3f} m/s", file=sys.stderr)
    comparison = None
    if a.compare:  # the reference engine second
        pair = (runs[0], runs[-1]) if a.engine != REFERENCE_ENGINE else (runs[-1], runs[0])
        comparison = compare_engines(results[pair[0]], results[pair[1]], bike)
    with outputs.staging(out) as tmp:
        for (engine, var), res in results.items():
            res.save(tmp / f"{engine}-{var}")
        if not a.no_plots:
            from moto_exu.viz.figures import plot_engine_comparison, plot_inplane

            plot_inplane({v: r for (e, v), r in results.items() if e == a.engine},
                         tmp / "figures", close=True)
        if comparison is not None:
            print("\n".join(comparison.lines()))
            if not a.no_plots:
                plot_engine_comparison(results[pair[0]], results[pair[1]],
                                       tmp / "figures", comparison.tolerances, close=True)
        if (tmp / "figures").is_dir():
            outputs.write_figure_record(tmp / "figures", digest)
        outputs.publish(tmp, out, clear=clear)
    print(f"in-plane results written to {out}")
    if comparison is not None and not comparison.met:
        _err("the engines differ by more than a validation tolerance (NOT MET above)")
        return EXIT_NOT_MET
    return 0


def _telemetry(a, man, track):
    """The --telemetry log aligned on the manoeuvre, or None."""
    if not a.telemetry:
        return None
    from moto_exu import telemetry as tm

    cmap = tm.load_column_map(a.log_map) if a.log_map else None
    log = tm.read_log(a.telemetry, cmap)
    origin = _origin(a.origin) if a.origin else None
    if log.lat is not None and origin is None:
        raise tm.TelemetryError(f"{a.telemetry}: GPS positions need --origin LAT,LON (the "
                                "track frame's (0, 0))")
    return tm.align(log, man, track, origin=origin)


def _origin(text: str) -> tuple[float, float]:
    from moto_exu.telemetry import TelemetryError

    try:
        lat, lon = (float(v) for v in text.split(","))
    except ValueError:
        raise TelemetryError(f"--origin: expected LAT,LON in degrees, got {text!r}") from None
    if not (-90 <= lat <= 90 and -180 <= lon <= 180):
        raise TelemetryError(f"--origin: {lat}, {lon} is not a latitude, longitude")
    return lat, lon


def cmd_record(a: argparse.Namespace) -> int:
    out = outputs.check_out_file(a.out, a.force)
    from moto_exu.track import load_track
    from moto_exu.viz.check import load_inplane, load_manoeuvre
    from moto_exu.viz.recording import record_manoeuvre

    man = load_manoeuvre(a.result, need_track=a.track is None)
    track = load_track(a.track) if a.track else outputs.result_track(man, a.result)
    digest = outputs.manoeuvre_digest(a.result)
    runs = [(d, load_inplane(d)) for d in a.inplane]
    for d, run in runs:
        outputs.check_inplane_run(run, d, digest)
    inplane = {Path(d).name: run for d, run in runs} or None
    overlay = _telemetry(a, man, track)
    with outputs.staging(out) as tmp:
        part = record_manoeuvre(man, track, tmp / out.name, inplane=inplane,
                                telemetry=overlay, recording_id=f"manoeuvre-{digest}")
        with outputs.deferred_signals():
            part.replace(out)
    print(f"recording written to {out}")
    return 0


def cmd_plot(a: argparse.Namespace) -> int:
    out = outputs.check_out_dir(a.out if a.out else Path(a.result) / "figures")
    from moto_exu.track import load_track
    from moto_exu.viz.check import load_manoeuvre
    from moto_exu.viz.figures import plot_manoeuvre, plot_telemetry

    need_track = bool(a.telemetry) and a.track is None  # the log is projected onto it
    man = load_manoeuvre(a.result, need_track=need_track)
    digest = outputs.manoeuvre_digest(a.result)
    clear = outputs.claim_figure_folder(out, digest, a.force)
    track = load_track(a.track) if a.track else (
        outputs.result_track(man, a.result) if need_track else None)  # else Fig. 2's
    overlay = _telemetry(a, man, track)                                # borders from columns
    with outputs.staging(out) as tmp:
        files = list(plot_manoeuvre(man, tmp, track=track, close=True))
        if overlay is not None:
            files += plot_telemetry(man, overlay, tmp, close=True)
        outputs.write_figure_record(tmp, digest)
        outputs.publish(tmp, out, clear=clear)
    print(f"{len(files)} figure files written to {out}")
    return 0


def cmd_sweep(a: argparse.Namespace) -> int:
    from moto_exu.sweep import sweep_main

    outputs.check_out_dir(a.out)
    return sweep_main(a.spec, a.out, scheduler=a.scheduler, workers=a.workers,
                      solver=a.solver)


def cmd_reproduce(a: argparse.Namespace) -> int:
    outputs.check_out_dir(a.out)
    from moto_exu.reproduction.stages import reproduce

    try:
        return reproduce(Path(a.out), force=a.force, quick=a.quick)
    except BaseException as exc:  # an interrupt's message says what is kept
        exc.add_note(f"its finished stages kept in {a.out} (run it again to resume)")
        raise


def cmd_list(a: argparse.Namespace) -> int:
    from moto_exu.multibody.vehicle import shipped_vehicles
    from moto_exu.params.motorcycle import shipped_bikes
    from moto_exu.track import shipped_names

    print("tracks:", ", ".join(shipped_names()))
    print("motorcycles:", ", ".join(shipped_bikes()))
    print("multibody vehicles:", ", ".join(shipped_vehicles()))
    return 0


def _speeds(text: str) -> list[float]:
    """``START:STOP:STEP`` (STOP included) or a comma list, m/s; ValueError names the cause."""
    try:
        if ":" in text:
            start, stop, step = (float(x) for x in text.split(":"))
            if step <= 0.0 or stop < start:
                raise ValueError
            count = int(round((stop - start) / step)) + 1
            speeds = [start + i * step for i in range(count)]
        else:
            speeds = [float(x) for x in text.split(",")]
    except ValueError:
        raise ValueError(f"--speeds '{text}': expected START:STOP:STEP with STEP > 0 and "
                         "STOP >= START, or a comma-separated list, in m/s") from None
    if min(speeds) < 0.0:
        raise ValueError(f"--speeds '{text}': speeds must be >= 0 m/s")
    return speeds


def cmd_stability(a: argparse.Namespace) -> int:
    out = outputs.check_out_dir(a.out)
    speeds = _speeds(a.speeds)
    from moto_exu import root_locus
    from moto_exu.viz.root_locus import plot_root_locus

    t0 = time.perf_counter()

    def progress(i, n, v):
        if not a.quiet:
            print(f"\rstability: {i}/{n} speeds ({v:g} m/s)", end="", flush=True)

    result = root_locus(a.bike, speeds, roll=a.roll, progress=progress)
    if not a.quiet:
        print()
    with outputs.staging(out) as tmp:
        result.save(tmp)
        plot_root_locus(result, tmp)
        outputs.publish(tmp, out)
    names = ", ".join(result.mode_names())
    print(f"{len(speeds)} speeds, modes {names}: {out / result.CSV_NAME} "
          f"({time.perf_counter() - t0:.1f} s)")
    return 0


def cmd_ride(a: argparse.Namespace) -> int:
    """The full multibody motorcycle rides a manoeuvre: ride.csv/json, the stability along
    it (lap_stability.csv/json), figures/ and ride.rrd in --out (exit 3 on a failed ride,
    nothing written)."""
    from moto_exu.columns import load_result
    from moto_exu.manoeuvre.result import ManoeuvreResult
    from moto_exu.multibody import follow
    from moto_exu.multibody.motorcycle import motorcycle_layout
    from moto_exu.viz.multibody_recording import record_lap_ride
    from moto_exu.viz.ride_figures import plot_ride

    out = outputs.check_out_dir(a.out)
    outputs.check_solve_folder(out, a.force)
    man = load_result(ManoeuvreResult, a.result, ("s", "t", "x", "y", "u", "phi", "steer",
                                                  "Nf", "Nr"))
    bike = outputs.result_bike(man, a.result)
    track = outputs.result_track(man, a.result)
    man = follow.as_ridden(man)
    t0 = time.perf_counter()

    def progress(text: str) -> None:
        if not a.quiet:
            print(f"[{time.perf_counter() - t0:6.1f} s] {text}", flush=True)

    result = follow.ride_manoeuvre(man, bike, track, t_end=a.t_end, progress=progress)
    stability = None
    if a.stability_step > 0.0:
        stability = follow.stability_along_ride(bike, result, a.stability_step, progress)
    with outputs.staging(out) as tmp:
        result.save(tmp)
        if stability is not None:
            stability.save(tmp)
        plot_ride(result, man, tmp / "figures", stability)
        if not a.no_record:
            record_lap_ride(result, motorcycle_layout(bike), track, tmp / "ride.rrd",
                            manoeuvre=man)
        outputs.publish(tmp, out)
    s = result.summary()
    print(f"ride of {result.meta['t_end']:.2f} s: largest deviation {s['max_deviation']:.2f} m, "
          f"RMS roll error {s['rms_roll_error']:.3f} rad, RMS speed error "
          f"{s['rms_speed_error']:.2f} m/s, at the end {1e3 * s['time_error']:+.1f} ms on the "
          f"manoeuvre (> 0 behind), steering torque up to {s['max_steer_torque']:.0f} N m (RMS "
          f"{s['rms_steer_torque']:.0f}); files in {out}")
    return 0


def _telemetry_options(s: argparse.ArgumentParser) -> None:
    s.add_argument("--telemetry", default=None, help="logged lap CSV to overlay "
                   "(docs/channels.md)")
    s.add_argument("--origin", default=None, help="LAT,LON in degrees of the track frame's "
                   "(0, 0), for a log with GPS positions")
    s.add_argument("--log-map", default=None, help="TOML column map of the log (channel = "
                   "[column, unit, sign])")


ENGINE_CHOICES = ("exudyn", "handwritten")  # moto_exu.inplane.engines.ENGINES (tested equal)
SOLVER_CHOICES = ("fast", "reference")  # moto_exu.manoeuvre.solver.SOLVERS (tested equal)


def _solver_option(s: argparse.ArgumentParser) -> None:
    s.add_argument("--solver", choices=SOLVER_CHOICES, default="fast", help="fast (default: "
                   "IPOPT with structured, compiled derivatives) or reference (IPOPT with "
                   "CasADi's AD); same results")


def _force_option(s: argparse.ArgumentParser, what: str) -> None:
    s.add_argument("--force", action="store_true", help=f"replace {what}")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="moto-exu", description=(
        "Race-motorcycle performance studies after Cossalter, Da Lio, Lot and Fabbri (1999): "
        "minimum-time optimal manoeuvres (CasADi/IPOPT) and in-plane multibody dynamics "
        "(Exudyn)."))
    p.add_argument("--version", action="version", version=f"moto-exu {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    s = sub.add_parser("reproduce", help="the main job: reproduce the paper into DIR")
    s.add_argument("--out", required=True, help="output directory")
    s.add_argument("--force", action="store_true", help="recompute stages already done")
    s.add_argument("--quick", action="store_true", help="reduced configuration (tests)")
    s.set_defaults(func=cmd_reproduce)

    s = sub.add_parser("solve", help="minimum-time optimal manoeuvre on a track")
    s.add_argument("--track", required=True, help="shipped track name or track file")
    s.add_argument("--bike", default="aprilia_250_1998", help="shipped motorcycle or TOML file")
    g = s.add_mutually_exclusive_group()
    g.add_argument("--open", action="store_true", help="open manoeuvre (paper's Table 1)")
    g.add_argument("--lap", action="store_true", help="periodic closed lap")
    s.add_argument("--mesh", type=float, default=4.0, help="mesh step in m (default 4)")
    s.add_argument("--u0", type=float, default=None, help="initial speed in m/s (open)")
    s.add_argument("--min-load", type=float, default=None,
                   help="each tyre's least share of the weight (default 0.05; the full "
                   "multibody motorcycle rides laps planned with 0.3, docs/rider.md)")
    s.add_argument("--out", required=True, help="output directory")
    s.add_argument("--quiet", action="store_true", help="no IPOPT progress")
    _solver_option(s)
    s.add_argument("--no-plots", action="store_true", help="skip the figures")
    _force_option(s, "the result in a used --out (its manoeuvre, track, figures and "
                  "in-plane runs)")
    s.set_defaults(func=cmd_solve)

    s = sub.add_parser("sweep", help="parameter sweep (e.g. the paper's Table 2)")
    s.add_argument("spec", help="shipped sweep name (table2) or sweep TOML file")
    s.add_argument("--out", required=True, help="output directory")
    s.add_argument("--scheduler", default=None, help="Dask scheduler address tcp://HOST:PORT")
    s.add_argument("--workers", type=int, default=None, help="local worker processes")
    _solver_option(s)
    s.set_defaults(func=cmd_sweep)

    s = sub.add_parser("inplane", help="in-plane suspension analysis along a manoeuvre")
    s.add_argument("result", help="manoeuvre result directory")
    s.add_argument("--engine", choices=ENGINE_CHOICES, default="exudyn")
    s.add_argument("--variant", action="append", default=None,
                   choices=("reference", "anti-dive", "progressive", "pinion-down"),
                   help="design variant (repeatable; default reference)")
    s.add_argument("--bike", default=None, help="motorcycle (default: the manoeuvre's)")
    s.add_argument("--out", default=None, help="output directory (default RESULT/inplane)")
    s.add_argument("--no-plots", action="store_true", help="skip the figures")
    s.add_argument("--compare", action="store_true",
                   help="also run the other engine on the first variant; print and plot "
                        "their differences against the validation tolerances (exit status 1 "
                        "if one is not met)")
    s.add_argument("--dt", type=float, default=None,
                   help="Exudyn time step in s (default 1e-3, the validated step)")
    _force_option(s, "the in-plane runs and figures in --out, even of another manoeuvre")
    s.set_defaults(func=cmd_inplane)

    s = sub.add_parser("record", help="Rerun recording of a manoeuvre (and in-plane runs)")
    s.add_argument("result", help="manoeuvre result directory")
    s.add_argument("--out", required=True, help="output .rrd file")
    s.add_argument("--track", default=None, help="track (default: the manoeuvre's)")
    s.add_argument("--inplane", action="append", default=[], help="in-plane result directory")
    _telemetry_options(s)
    _force_option(s, "an existing --out file")
    s.set_defaults(func=cmd_record)

    s = sub.add_parser("plot", help="the paper's figures from a manoeuvre result")
    s.add_argument("result", help="manoeuvre result directory")
    s.add_argument("--out", default=None, help="figure directory (default RESULT/figures)")
    s.add_argument("--track", default=None, help="track (default: the manoeuvre's)")
    _telemetry_options(s)
    _force_option(s, "the files in --out, even figures of another manoeuvre")
    s.set_defaults(func=cmd_plot)

    s = sub.add_parser("stability", help="straight-running eigenvalues of a multibody vehicle "
                       "(root locus)")
    s.add_argument("bike", help="a shipped multibody vehicle (meijaard_2007, sharp_1971) or "
                   "motorcycle with a [multibody] section (aprilia_250_1998), or such a file")
    s.add_argument("--speeds", default="0:10:0.5",
                   help="START:STOP:STEP or a comma list, m/s (default 0:10:0.5)")
    s.add_argument("--roll", type=float, default=0.0,
                   help="roll angle in rad of steady turns (default 0: straight running)")
    s.add_argument("--out", required=True, help="output directory")
    s.add_argument("--quiet", action="store_true", help="no progress line")
    s.set_defaults(func=cmd_stability)

    s = sub.add_parser("ride", help="the full multibody motorcycle rides a manoeuvre with the "
                       "virtual rider (steering torque, stability along it)")
    s.add_argument("result", help="manoeuvre result directory")
    s.add_argument("--out", required=True, help="output directory")
    s.add_argument("--force", action="store_true", help="replace the results in --out")
    s.add_argument("--t-end", type=float, default=None,
                   help="ride only the first T s (default: the manoeuvre's duration)")
    s.add_argument("--stability-step", type=float, default=50.0,
                   help="arc length between the samples of the stability along the ride, m "
                   "(0: none; default 50)")
    s.add_argument("--no-record", action="store_true", help="no Rerun recording")
    s.add_argument("--quiet", action="store_true", help="no progress lines")
    s.set_defaults(func=cmd_ride)

    s = sub.add_parser("list", help="list shipped tracks, motorcycles and multibody vehicles")
    s.set_defaults(func=cmd_list)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``moto-exu`` console script."""
    args = build_parser().parse_args(argv)
    if getattr(args, "variant", "x") is None:
        args.variant = ["reference"]
    with outputs.Signals() as signals:
        try:
            return _run(args, signals)
        except outputs.Stop as stop:
            return _stopped(stop.signum, getattr(stop, "__notes__", ()))


def _stopped(signum: int, notes=()) -> int:
    """One line for a command stopped by a signal (what it kept, else that it wrote
    nothing); its exit status, 128 + the signal."""
    kept = "; ".join(notes) or "no result written"
    with outputs.deferred_signals():
        _err(f"interrupted ({outputs.Stop(signum)}): stopped, {kept}")
    return outputs.Stop(signum).exit_status


def _run(args: argparse.Namespace, signals: outputs.Signals) -> int:
    """Run the subcommand; its errors as one line and an exit status (Stop passes). An
    error raised after a signal arrived is that signal (IPOPT and Exudyn turn the Stop
    raised in their callbacks into their own failures)."""
    try:
        return int(args.func(args) or 0)
    except Exception as exc:
        if signals.received is not None:
            return _stopped(signals.received, getattr(exc, "__notes__", ()))
        return _failed(exc)


def _failed(exc: Exception) -> int:
    """One line for a command's error and its exit status; re-raises an unexpected one."""
    from moto_exu.columns import ResultError
    from moto_exu.inplane.errors import InplaneError
    from moto_exu.manoeuvre.solver import SolveError
    from moto_exu.multibody.ride import RideFailure
    from moto_exu.multibody.turn import TrimError
    from moto_exu.params.motorcycle import ParameterError
    from moto_exu.telemetry import TelemetryError
    from moto_exu.track import TrackError

    if isinstance(exc, InplaneError):
        _err(f"{exc} (no in-plane result written)")
        return EXIT_SOLVE
    if isinstance(exc, (TrackError, ParameterError, TelemetryError, FileNotFoundError,
                        ResultError, ValueError)):
        _err(str(exc))
        return EXIT_INPUT
    if isinstance(exc, (SolveError, TrimError, RideFailure)):
        _err(f"{exc} (no result written)")
        return EXIT_SOLVE
    raise exc


if __name__ == "__main__":
    sys.exit(main())
