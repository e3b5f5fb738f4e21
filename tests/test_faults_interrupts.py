"""Ctrl-C (SIGINT) and SIGTERM stop a command at once, at any stage: no fall-back re-solve,
exit status 128 + the signal (130, 143), one line on stderr, no traceback, no result files; a
sweep keeps the cases it finished. The solves are short open parts of Mugello on coarse
meshes; each signal is sent after the stage it tests has started."""

import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from moto_exu.cli import main
from moto_exu.manoeuvre.problem import ManoeuvreSettings
from moto_exu.manoeuvre.result import ManoeuvreResult
from moto_exu.manoeuvre.solver import ManoeuvreProblem, SolveStopped
from moto_exu.params.motorcycle import load_bike
from moto_exu.sweep import SweepSpec, Variation
from moto_exu.sweep.records import REFERENCE, read_record
from moto_exu.track import load_track

pytestmark = pytest.mark.usefixtures("terminal_sigint")

# 900 m of Mugello on a 4 m mesh: about 50 IPOPT iterations, seconds of solving
SOLVE = ["solve", "--track", "mugello_t1_t3", "--open", "--mesh", "4", "--quiet",
         "--no-plots"]


def _default_signals() -> None:
    """In the child: SIGINT and SIGTERM as a terminal gives them (a test run as a background
    job of a non-interactive shell, as CI may be, inherits SIGINT ignored)."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_DFL)


def _cli(args, tmp_path):
    return subprocess.Popen([sys.executable, "-m", "moto_exu.cli", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=tmp_path, preexec_fn=_default_signals)


def _signal_when_solving(proc, sig, delay=0.5):
    """Send ``sig`` ``delay`` s after the problem is built (the solve's first stderr line)."""
    line = proc.stderr.readline()
    assert "built in" in line, line
    time.sleep(delay)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    return proc.returncode, out, err.strip().splitlines()


@pytest.fixture(scope="module")
def interrupted_solve(tmp_path_factory):
    """A solve into results/man, sent SIGINT a second into IPOPT's iterations."""
    d = tmp_path_factory.mktemp("solve")
    proc = _cli([*SOLVE, "--out", d / "results" / "man"], d)
    return (d / "results", *_signal_when_solving(proc, signal.SIGINT))


STOP_LINE = "moto-exu: error: interrupted ({}): stopped, no result written"


def test_sigint_while_solving_exits_130(interrupted_solve):
    assert interrupted_solve[1] == 130


def test_sigint_while_solving_prints_one_line(interrupted_solve):
    """After the build line: the stop alone (no traceback, no CasADi warning)."""
    assert interrupted_solve[3] == [STOP_LINE.format("SIGINT")]


def test_sigint_while_solving_writes_nothing(interrupted_solve):
    results = interrupted_solve[0]
    assert not results.exists() or list(results.iterdir()) == []


def test_sigterm_while_solving_exits_143_with_one_line(tmp_path):
    code, _, err = _signal_when_solving(_cli([*SOLVE, "--out", tmp_path / "m"], tmp_path),
                                        signal.SIGTERM)
    assert (code, err) == (143, [STOP_LINE.format("SIGTERM")])


def _interrupt_soon(delay):
    pid = os.getpid()
    timer = threading.Timer(delay, lambda: os.kill(pid, signal.SIGINT))
    timer.start()
    return timer


@pytest.fixture(scope="module")
def problem():
    track = load_track("mugello_t1_t3")
    return ManoeuvreProblem(track, ManoeuvreSettings(mode="open", mesh_step=4.0))


def test_interrupted_ipopt_is_not_solved_again(problem):
    """Python's own SIGINT handler (a library user's Ctrl-C): IPOPT stops, the solver raises
    SolveStopped and never builds the fall-back solver."""
    timer = _interrupt_soon(1.0)
    with pytest.raises(SolveStopped):
        problem.solve(load_bike("aprilia_250_1998"))
    timer.cancel()
    assert problem._fallback_solver is None


def test_interrupt_while_building(tmp_path, capsys):
    """SIGINT 0.2 s into the command: loading and transcribing the full Mugello lap on a
    2 m mesh takes longer, so the stop comes before the build line."""
    timer = _interrupt_soon(0.2)
    code = main(["solve", "--track", "mugello", "--mesh", "2", "--quiet", "--no-plots",
                 "--out", str(tmp_path / "m")])
    timer.cancel()
    err = capsys.readouterr().err.strip().splitlines()
    assert (code, err) == (130, [STOP_LINE.format("SIGINT")])


def _sweep_file(tmp_path):
    spec = SweepSpec(name="stop", bike="aprilia_250_1998", track="mugello_t1_t3",
                     segment_m=(0.0, 300.0), settings=ManoeuvreSettings(mesh_step=8.0, u0=70.0),
                     variations=tuple(Variation(f"h +{k}%", "gross.h", relative=k / 100)
                                      for k in range(1, 13)))
    path = tmp_path / "stop.toml"
    path.write_text(spec.to_toml())
    return path


@pytest.fixture(scope="module")
def interrupted_sweep(tmp_path_factory):
    """A sweep of twelve variations on two worker processes, interrupted once its
    reference and a first variation are on disk."""
    d = tmp_path_factory.mktemp("sweep")
    out = d / "out"
    proc = _cli(["sweep", _sweep_file(d), "--out", out, "--workers", "2"], d)
    deadline = time.time() + 120
    while time.time() < deadline and len([p for p in out.glob("h_*")
                                          if (p / "record.json").is_file()]) < 1:
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    t0 = time.time()
    _, err = proc.communicate(timeout=60)
    return out, proc.returncode, err.strip().splitlines(), time.time() - t0


@pytest.mark.slow  # two worker processes start, import and build: > 10 s
def test_interrupted_sweep_exits_130_with_one_line(interrupted_sweep):
    _, code, err, _ = interrupted_sweep
    assert code == 130 and err[-1].startswith("moto-exu: error: interrupted (SIGINT): "
                                              "stopped, ") and "kept in" in err[-1]


@pytest.mark.slow  # two worker processes start, import and build: > 10 s
def test_interrupted_sweep_stops_at_once(interrupted_sweep):
    """Its running solves are ended, not awaited (one solve takes seconds)."""
    assert interrupted_sweep[3] < 5.0


@pytest.mark.slow  # two worker processes start, import and build: > 10 s
def test_interrupted_sweep_keeps_every_finished_case_whole(interrupted_sweep):
    out = interrupted_sweep[0]
    cases = [p for p in out.iterdir() if p.is_dir() and not p.name.startswith(".")]
    assert REFERENCE in {p.name for p in cases} and len(cases) >= 2
    for case in cases:
        assert read_record(case).ok and ManoeuvreResult.load(case).meta["success"]


@pytest.mark.slow  # two worker processes start, import and build: > 10 s
def test_interrupted_sweep_leaves_no_partial_case_or_table(interrupted_sweep):
    out = interrupted_sweep[0]
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == []
    assert not (out / "table.csv").exists()


@pytest.mark.slow  # two worker processes start, import and build: > 10 s
def test_a_sweep_case_carries_its_varied_motorcycle(interrupted_sweep):
    """The case result holds the motorcycle it was solved with, the varied value included."""
    out = interrupted_sweep[0]
    base = load_bike("aprilia_250_1998").gross.h
    case = next(p for p in out.glob("h_*") if (p / "record.json").is_file())
    rec = json.loads((case / "record.json").read_text())
    meta = ManoeuvreResult.load(case).meta
    assert meta["bike"]["gross"]["h"] == pytest.approx(rec["value"], rel=1e-15)
    assert rec["value"] != base


def test_interrupt_during_an_inplane_run(tmp_path, capsys):
    """SIGINT inside Exudyn's step loop (its pre-step user function raises the stop, which
    Exudyn reports as its own failure): still the interrupt, 130, nothing written."""
    from moto_exu.inplane.synthetic import Phase, synthetic_manoeuvre

    bike = load_bike("aprilia_250_1998")
    man = synthetic_manoeuvre(bike, u0=30.0, phases=(Phase(40.0, 0.0, 0.0),))  # 2-3 s of wall time
    names = ("t", "s", "u", "v", "r", "phi", "Sf", "Sr", "Bf", "Br")
    ManoeuvreResult({k: getattr(man, k) for k in names}, {"bike": bike.identity()}
                    ).save(tmp_path / "m")
    timer = _interrupt_soon(0.5)
    code = main(["inplane", str(tmp_path / "m"), "--no-plots", "--out", str(tmp_path / "ip")])
    timer.cancel()
    err = capsys.readouterr().err.strip().splitlines()
    assert (code, err[-1:], (tmp_path / "ip").exists()) == (
        130, [STOP_LINE.format("SIGINT")], False)


@pytest.mark.slow  # two worker processes start, import and build: > 10 s
def test_a_sweep_case_carries_its_track(interrupted_sweep):
    """The case's track file, with the hash its metadata gives."""
    import hashlib

    out = interrupted_sweep[0]
    case = next(p for p in out.glob("h_*") if (p / "record.json").is_file())
    meta = ManoeuvreResult.load(case).meta["track"]
    assert hashlib.sha256((case / meta["file"]).read_bytes()).hexdigest() == meta["sha256"]


def test_sigint_while_the_command_line_loads(tmp_path):
    """SIGINT 0.25 s after start, while the command line and its libraries are still being
    imported (or just after): exit 130, one line, nothing written."""
    proc = subprocess.Popen([sys.executable, "-m", "moto_exu", *SOLVE, "--out", "res"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=tmp_path, preexec_fn=_default_signals)
    time.sleep(0.25)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert (proc.returncode, err.strip().splitlines(), (tmp_path / "res").exists()) == (
        130, [STOP_LINE.format("SIGINT")], False)


def _main_job_in_its_inplane_stage(d, preexec_fn):
    """The quick main job (output merged) once its in-plane stage has started: the ride
    stage runs in its own process then (for another half a minute and more)."""
    proc = subprocess.Popen([sys.executable, "-m", "moto_exu.cli", "reproduce", "--quick",
                             "--out", str(d / "out")], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, cwd=d, preexec_fn=preexec_fn)
    for line in proc.stdout:
        if "inplane:" in line:
            break
    return proc


@pytest.fixture(scope="module")
def interrupted_main_job(tmp_path_factory):
    """The quick main job sent SIGTERM once its in-plane stage has started."""
    proc = _main_job_in_its_inplane_stage(tmp_path_factory.mktemp("reproduce"),
                                          _default_signals)
    proc.send_signal(signal.SIGTERM)
    t0 = time.time()
    out, _ = proc.communicate(timeout=120)
    return proc.returncode, out.strip().splitlines(), time.time() - t0


@pytest.mark.slow  # the quick main job's sweep and first in-plane run: > 10 s
def test_interrupted_main_job_exits_143(interrupted_main_job):
    assert interrupted_main_job[0] == 143


@pytest.mark.slow
def test_interrupted_main_job_does_not_wait_for_its_ride_stage(interrupted_main_job):
    """Its worker processes are terminated on the way out (the ride stage would run on for
    tens of seconds and write its files)."""
    assert interrupted_main_job[2] < 10.0


def test_a_stop_lost_in_a_finalizer_is_delivered_again():
    """Python ignores an exception raised in a finalizer or a weak reference's callback and
    hands it to ``sys.unraisablehook``; there a lost stop is sent again, so the command still
    stops."""
    import types

    from moto_exu import outputs

    stopped = False
    with outputs.Signals():
        try:
            sys.unraisablehook(types.SimpleNamespace(exc_value=outputs.Stop(signal.SIGINT)))
            deadline = time.time() + 2.0
            while time.time() < deadline:
                pass
        except outputs.Stop:
            stopped = True
    assert stopped


def _new_session_with_default_signals() -> None:
    os.setsid()  # its own process group: a terminal's Ctrl-C reaches every process in it
    _default_signals()


@pytest.fixture(scope="module")
def ctrl_c_main_job(tmp_path_factory):
    """The quick main job and its worker processes sent SIGINT together (a terminal's Ctrl-C)
    once its in-plane stage has started."""
    proc = _main_job_in_its_inplane_stage(tmp_path_factory.mktemp("reproduce_ctrl_c"),
                                          _new_session_with_default_signals)
    os.killpg(proc.pid, signal.SIGINT)
    out, _ = proc.communicate(timeout=120)
    return proc.returncode, out


@pytest.mark.slow  # the quick main job's sweep and first in-plane run: > 10 s
def test_ctrl_c_on_the_main_job_exits_130(ctrl_c_main_job):
    assert ctrl_c_main_job[0] == 130


@pytest.mark.slow
def test_ctrl_c_on_the_main_job_prints_no_traceback_from_its_workers(ctrl_c_main_job):
    assert "Traceback" not in ctrl_c_main_job[1]
