"""What the command line does around the work: output paths checked before it starts, result
folders that hold one run, derived outputs tied to the manoeuvre they came from, the
motorcycle and track a result carries, and interrupts (SIGINT, SIGTERM) that stop a command.

A command's output folder holds one run. ``solve`` refuses a folder that holds files unless
``--force``, which removes what a solve writes there (the manoeuvre, its track, figures and
in-plane runs) and nothing else. ``inplane`` and ``plot`` write folders of runs or figures
derived from one manoeuvre: each records the manoeuvre's hash (``manoeuvre_digest``), and a
folder of another manoeuvre is refused unless ``--force`` clears the runs or figures in it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import os
import shutil
import signal
import sys
import tempfile
import threading
from pathlib import Path

from moto_exu.columns import ResultError, deferred_signals, require_keys

# signal -> exit status 128 + its number (SIGINT 130, SIGTERM 143)
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
# what a solve writes into its folder (removed by ``solve --force`` before publishing)
SOLVE_OWNS = ("manoeuvre.csv", "manoeuvre.json", "track.track", "figures", "inplane")
FIGURES_FILE = "figures.json"  # a figure folder's record: its manoeuvre and files
TRACK_FILE = "track.track"  # the track a result was solved on: ManoeuvreResult.carry_track


class OutputError(ValueError):
    """An output path that cannot receive the command's files (bad input, exit status 2)."""


class Stop(KeyboardInterrupt):
    """SIGINT or SIGTERM received: the command stops (exit status 128 + the signal)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum

    @property
    def exit_status(self) -> int:
        """128 + the signal's number (130 for SIGINT, 143 for SIGTERM)."""
        return 128 + self.signum


REDELIVER_S = 1e-3  # s: a signal lost in a finalizer comes again this much later


class Signals:
    """SIGINT and SIGTERM raise :class:`Stop` while installed (a context manager): in Python
    code at once; inside IPOPT, CasADi turns it into IPOPT's stop, and ``received`` tells the
    caller that the solver's SolveStopped was this interrupt, and CasADi's own warning of it
    on stderr is left out (the command prints one line). A SIGINT ignored by the parent (a
    background job of a non-interactive shell) stays ignored. A signal that arrives while
    Python runs a finalizer or a weak reference's callback, where it ignores exceptions, is
    delivered again at once outside it (``sys.unraisablehook``), so it is never lost."""

    def __init__(self) -> None:
        self.received: int | None = None
        self._old: dict = {}
        self._stderr = None
        self._hook = None

    def _handler(self, signum, frame) -> None:
        self.received = signum
        raise Stop(signum)

    def _unraisable(self, info) -> None:
        if isinstance(info.exc_value, Stop):  # the handler again, once out of the finalizer
            threading.Timer(REDELIVER_S, self._redeliver, (info.exc_value.signum,)).start()
        else:
            self._hook(info)

    def _redeliver(self, signum: int) -> None:
        if self._old:  # still installed (a command that has ended is not stopped)
            os.kill(os.getpid(), signum)

    def __enter__(self) -> Signals:
        if threading.current_thread() is not threading.main_thread():
            return self  # only the main thread may set handlers (it receives the signals)
        for sig in STOP_SIGNALS:
            if signal.getsignal(sig) is signal.SIG_IGN:
                continue
            self._old[sig] = signal.signal(sig, self._handler)
        self._stderr, sys.stderr = sys.stderr, _WithoutInterruptWarning(sys.stderr)
        self._hook, sys.unraisablehook = sys.unraisablehook, self._unraisable
        return self

    def __exit__(self, *exc) -> None:
        for sig, old in self._old.items():
            signal.signal(sig, old)
        self._old = {}
        if self._stderr is not None:
            sys.stderr = self._stderr
        if self._hook is not None:
            sys.unraisablehook = self._hook


class _WithoutInterruptWarning:
    """A text stream that passes everything but CasADi's warning of an interrupted solve (a
    line CasADi writes in pieces: its lines are held until complete)."""

    START, MARK = "CasADi - ", "KeyboardInterruptException"

    def __init__(self, stream) -> None:
        self._stream, self._line = stream, ""

    def write(self, text: str) -> int:
        if not self._line and not text.startswith(self.START):
            return self._stream.write(text)
        self._line += text
        if "\n" in self._line:
            line, self._line = self._line, ""
            if self.MARK not in line:
                self._stream.write(line)
        return len(text)

    def __getattr__(self, name: str):
        return getattr(self._stream, name)


def ignore_stop_signals() -> None:
    """Ignore SIGINT in a worker process: the submitting process stops its workers itself."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _writable_parent(path: Path, what: str) -> None:
    """Raise OutputError unless ``path``'s nearest existing ancestor is a writable folder."""
    parent = path.parent
    while not parent.exists():
        if parent.is_symlink() or parent == parent.parent:
            raise OutputError(f"{what} {path}: its folder {parent} cannot be created")
        parent = parent.parent
    if not parent.is_dir():
        raise OutputError(f"{what} {path}: lies under {parent}, which is a file")
    try:
        fd, probe = tempfile.mkstemp(dir=parent, prefix=".moto-exu-probe-")
    except OSError as exc:
        raise OutputError(f"{what} {path}: {parent} is not writable ({exc.strerror})") from None
    os.close(fd)
    os.unlink(probe)


def check_out_dir(path, what: str = "--out") -> Path:
    """An output folder, checked before the work: not a file, not under a file, writable."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise OutputError(f"{what} {out}: is a file, not a folder")
    if out.is_dir():
        try:
            fd, probe = tempfile.mkstemp(dir=out, prefix=".moto-exu-probe-")
        except OSError as exc:
            raise OutputError(f"{what} {out}: not writable ({exc.strerror})") from None
        os.close(fd)
        os.unlink(probe)
        return out
    _writable_parent(out, what)
    return out


def check_out_file(path, force: bool, what: str = "--out") -> Path:
    """An output file, checked before the work: its folder writable, and the file absent
    (or replaced with ``force``); never a folder."""
    out = Path(path)
    if out.is_dir():
        raise OutputError(f"{what} {out}: is a folder, not a file")
    if out.exists() and not force:
        raise OutputError(f"{what} {out}: exists (pass --force to replace it)")
    _writable_parent(out, what)
    return out


def check_solve_folder(out: Path, force: bool) -> None:
    """Refuse a used result folder unless ``force``; a result folder holds one run."""
    if out.is_dir() and any(out.iterdir()) and not force:
        raise OutputError(f"--out {out}: holds files already (a result folder holds one run: "
                          "pass --force to replace the result there, or choose a new folder)")


def publish(tmp: Path, out: Path, clear=()) -> None:
    """Move the finished files of ``tmp`` into ``out``, first removing the entries ``clear``
    of ``out`` and any entry ``tmp`` replaces; interrupts are held until every file is in
    place."""
    with deferred_signals():
        out.mkdir(parents=True, exist_ok=True)
        for name in {*clear, *(f.name for f in tmp.iterdir())}:
            _remove(out / name)
        for f in tmp.iterdir():
            shutil.move(str(f), out / f.name)


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    elif path.exists() or path.is_symlink():
        path.unlink()


def manoeuvre_digest(folder) -> str:
    """SHA-256 of a manoeuvre result's files (manoeuvre.csv, then manoeuvre.json)."""
    from moto_exu.manoeuvre.result import CSV_NAME, JSON_NAME

    h = hashlib.sha256()
    for name in (CSV_NAME, JSON_NAME):
        h.update((Path(folder) / name).read_bytes())
    return h.hexdigest()


def _run_digests(folder: Path) -> dict[str, str | None]:
    """In-plane runs and figure records in ``folder``: entry -> manoeuvre hash (None if none)."""
    from moto_exu.inplane.result import InplaneResult

    found: dict[str, str | None] = {}
    for entry in sorted(folder.iterdir()):
        meta = entry / InplaneResult.JSON_NAME
        if meta.is_file():
            found[entry.name] = _read_json(meta).get("manoeuvre_sha256")
        elif entry.name == "figures" and entry.is_dir():
            found[entry.name] = _read_json(entry / FIGURES_FILE).get("manoeuvre_sha256")
    return found


def _read_json(path: Path) -> dict:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def claim_inplane_folder(out: Path, digest: str, force: bool) -> list[str]:
    """The entries of an in-plane folder to clear before publishing: none when every run in
    it came from the manoeuvre ``digest``; all its runs and figures with ``force``; else
    OutputError (runs of another manoeuvre would mix with these)."""
    if not out.is_dir():
        return []
    runs = _run_digests(out)
    if force:
        return list(runs)
    stale = [k for k, v in runs.items() if v != digest]
    if stale:
        raise OutputError(f"--out {out}: holds in-plane runs of another manoeuvre "
                          f"({', '.join(stale)}; pass --force to clear them)")
    return []


def claim_figure_folder(out: Path, digest: str, force: bool) -> list[str]:
    """The files of a figure folder to clear before publishing: those its record lists when
    it holds figures of the manoeuvre ``digest`` or with ``force``; else OutputError."""
    if not out.is_dir() or not any(out.iterdir()):
        return []
    record = _read_json(out / FIGURES_FILE)
    if record.get("manoeuvre_sha256") != digest and not force:
        raise OutputError(f"--out {out}: holds files that are not figures of this manoeuvre "
                          "(pass --force to replace the figures there)")
    owned = [str(f) for f in record.get("files", []) if isinstance(f, str) and "/" not in f]
    return [*owned, FIGURES_FILE]


def write_figure_record(folder: Path, digest: str) -> None:
    """Record in a figure folder the manoeuvre it was drawn from and its files."""
    files = sorted(f.name for f in Path(folder).iterdir() if f.name != FIGURES_FILE)
    text = json.dumps({"manoeuvre_sha256": digest, "files": files}, indent=2)
    (Path(folder) / FIGURES_FILE).write_text(text)


def check_inplane_run(run, folder, digest: str) -> None:
    """Refuse an in-plane run that was not computed from the manoeuvre ``digest``."""
    got = run.meta.get("manoeuvre_sha256")
    if got != digest:
        said = "records no manoeuvre" if got is None else f"is of manoeuvre {got[:12]}"
        raise ResultError(f"{folder}: in-plane run {said}, not of this one ({digest[:12]}): "
                          "run `moto-exu inplane` on this result again")


def result_track(man, folder):
    """The track a result carries (its file, checked against its hash); for a result that
    carries none, the track its metadata names."""
    from moto_exu.track import TrackError, load_track

    meta = man.meta.get("track")
    if not isinstance(meta, dict):
        raise ResultError(f"{folder}: metadata: missing 'track' (pass --track)")
    if "file" in meta:
        path = Path(folder) / str(meta["file"])
        if not path.is_file():
            raise ResultError(f"{folder}: the track file {meta['file']} named in the metadata "
                              "is missing (pass --track)")
        sha = hashlib.sha256(path.read_bytes()).hexdigest()
        if sha != meta.get("sha256"):
            raise ResultError(f"{path}: does not match the hash in the result's metadata "
                              "(changed after the solve; pass --track)")
        return load_track(path)
    require_keys(meta, ("name",), f"{folder}: metadata 'track' (or pass --track)")
    try:
        return load_track(meta["name"])
    except (TrackError, FileNotFoundError) as exc:
        raise ResultError(f"{folder}: the result carries no track and names {meta['name']!r}"
                          f": {str(exc).splitlines()[0]} (pass --track)") from None


def result_bike(man, folder):
    """The motorcycle a result was solved with, rebuilt from its metadata ('bike': every
    parameter of every section, checked like a motorcycle file); a result whose 'bike' holds
    only a name loads that motorcycle."""
    from moto_exu.params.motorcycle import load_bike

    bike = man.meta.get("bike")
    if not isinstance(bike, dict) or "name" not in bike:
        raise ResultError(f"{folder}: metadata has no 'bike' -> 'name' (pass --bike)")
    if set(bike) == {"name"}:
        return load_bike(bike["name"])
    return bike_from_identity(bike, f"{folder}: metadata 'bike'")


def bike_from_identity(ident: dict, where: str):
    """A Motorcycle from ``Motorcycle.identity()``'s plain data, every value checked by the
    motorcycle file's loader (units from the schema, source: the result)."""
    from moto_exu.multibody.motorcycle_parameters import MultibodyParameters
    from moto_exu.params.inplane import InplaneParameters
    from moto_exu.params.motorcycle import (
        GrossParameters,
        Motorcycle,
        ParameterError,
        RiderParameters,
        load_section,
    )

    classes = {"gross": GrossParameters, "rider": RiderParameters,
               "inplane": InplaneParameters, "multibody": MultibodyParameters}
    require_keys(ident, ("gross", "rider"), where)
    sections = {}
    for name, cls in classes.items():
        values = ident.get(name)
        if values is None:
            continue
        table = {f.name: {"value": values[f.name], "unit": f.metadata["unit"],
                          "source": "the result's metadata"}
                 for f in dataclasses.fields(cls) if f.name in values}
        sections[name] = load_section(cls, table, file=where, section=name)
    if "multibody" in sections:
        try:
            sections["multibody"].check_with(sections["gross"], sections.get("inplane"))
        except ParameterError as exc:
            raise ParameterError(f"{where}: {exc}") from None
    return Motorcycle(name=str(ident["name"]), description="", path="", **sections)


@contextlib.contextmanager
def staging(out: Path):
    """A temporary folder beside ``out`` (same file system), removed afterwards."""
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out.parent, prefix=".moto-exu-") as tmp:
        yield Path(tmp)
