"""User mistakes at solve, plot and record: exit status 2, one line naming the file and the
field, nothing written (no solver runs: everything is rejected before)."""

import numpy as np
import pytest
from synthetic import strip_track, synthetic_manoeuvre

from moto_exu import telemetry as tm
from moto_exu.cli import main
from moto_exu.params.motorcycle import load_bike
from moto_exu.track import write_native


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A synthetic manoeuvre saved with its track as a native file."""
    d = tmp_path_factory.mktemp("views")
    track = strip_track()
    write_native(track, d / "strip.track")
    man = synthetic_manoeuvre(track, load_bike("aprilia_250_1998"))
    man.meta["track"] = {"name": str(d / "strip.track")}
    man.save(d / "man")
    return d, man


def run(argv, capsys):
    """Exit status and the stderr lines of one command."""
    code = main([str(a) for a in argv])
    return code, capsys.readouterr().err.strip().splitlines()


def broken(folder, name, drop_column=None, drop_meta=None):
    d, man = folder
    arrays = {k: v for k, v in man.arrays.items() if k != drop_column}
    meta = {k: v for k, v in man.meta.items() if k != drop_meta}
    out = d / name
    type(man)(arrays, meta).save(out)
    return out


def test_record_missing_column(folder, tmp_path, capsys):
    bad = broken(folder, "no_phi", drop_column="phi")
    code, err = run(["record", bad, "--out", tmp_path / "r.rrd"], capsys)
    assert (code, err) == (2, [f"moto-exu: error: {bad}: manoeuvre column: missing 'phi'"])


def test_record_writes_nothing_on_error(folder, tmp_path, capsys):
    bad = broken(folder, "no_steer", drop_column="steer")
    run(["record", bad, "--out", tmp_path / "r.rrd"], capsys)
    assert list(tmp_path.iterdir()) == []


def test_plot_missing_column(folder, tmp_path, capsys):
    bad = broken(folder, "no_ay", drop_column="ay")
    code, err = run(["plot", bad, "--out", tmp_path / "f"], capsys)
    assert (code, err) == (2, [f"moto-exu: error: {bad}: manoeuvre column: missing 'ay'"])


def test_record_missing_track_key(folder, tmp_path, capsys):
    bad = broken(folder, "no_track", drop_meta="track")
    code, err = run(["record", bad, "--out", tmp_path / "r.rrd"], capsys)
    assert (code, err) == (2, [f"moto-exu: error: {bad}: metadata: missing 'track' "
                               "(pass --track)"])


def test_record_missing_bike_key(folder, tmp_path, capsys):
    bad = broken(folder, "no_bike", drop_meta="bike")
    code, err = run(["record", bad, "--out", tmp_path / "r.rrd"], capsys)
    assert (code, err) == (2, [f"moto-exu: error: {bad}: metadata: missing 'bike'"])


def test_record_missing_folder(tmp_path, capsys):
    code, err = run(["record", tmp_path / "none", "--out", tmp_path / "r.rrd"], capsys)
    assert (code, len(err), "manoeuvre.csv" in err[0]) == (2, 1, True)


def xy_log(man, d):
    """A log of the manoeuvre in the track's x, y (no GPS) and its TOML column map."""
    t = np.arange(0.0, man.t[-1], 0.05)
    rows = np.column_stack([t, *(np.interp(t, man.t, man.arrays[k]) for k in ("u", "phi", "x",
                                                                           "y"))])
    log = d / "log.csv"
    log.write_text("T,V,R,E,N\n" + "\n".join(",".join(f"{v:.6f}" for v in r) for r in rows))
    cmap = d / "map.toml"
    cmap.write_text('[columns]\ntime = ["T", "s", 1]\nspeed = ["V", "m/s", 1]\n'
                    'roll = ["R", "rad", 1]\nx = ["E", "m", 1]\ny = ["N", "m", 1]\n')
    return log, cmap


def test_record_with_telemetry(folder, tmp_path, capsys):
    d, man = folder
    log, cmap = xy_log(man, tmp_path)
    out = tmp_path / "out" / "r.rrd"
    code, _ = run(["record", d / "man", "--out", out, "--telemetry", log, "--log-map", cmap],
                  capsys)
    assert (code, out.is_file()) == (0, True)


def test_plot_with_telemetry(folder, tmp_path, capsys):
    d, man = folder
    log, cmap = xy_log(man, tmp_path)
    out = tmp_path / "figs"
    code, _ = run(["plot", d / "man", "--out", out, "--telemetry", log, "--log-map", cmap],
                  capsys)
    assert (code, (out / "telemetry_overlay.png").is_file()) == (0, True)


def test_telemetry_bad_map(folder, tmp_path, capsys):
    d, _ = folder
    cmap = tmp_path / "map.toml"
    cmap.write_text('[columns]\nspeed = ["V", "knots", 1]\n')
    code, err = run(["record", d / "man", "--out", tmp_path / "r.rrd", "--telemetry",
                     tmp_path / "log.csv", "--log-map", cmap], capsys)
    assert (code, len(err), str(cmap) in err[0], "'speed'" in err[0]) == (2, 1, True, True)


@pytest.mark.parametrize("argv, field", [
    (["--u0", "-5"], "--u0"), (["--u0", "500"], "--u0"), (["--mesh", "0"], "--mesh"),
    (["--mesh", "200"], "--mesh"), (["--min-load", "0.5"], "--min-load"),
    (["--min-load", "-0.1"], "--min-load")])
def test_solve_rejects_non_physical_settings(argv, field, tmp_path, capsys):
    code, err = run(["solve", "--track", "mugello_t1_t3", "--open", *argv, "--out",
                     tmp_path / "s"], capsys)
    assert (code, len(err), err[0].startswith(f"moto-exu: error: {field} =")) == (2, 1, True)


def test_solve_rejects_u0_on_a_lap(tmp_path, capsys):
    code, err = run(["solve", "--track", "simple_circuit", "--lap", "--u0", "50", "--out",
                     tmp_path / "s"], capsys)
    assert (code, err) == (2, ["moto-exu: error: --u0: a periodic lap has no initial speed "
                               "(use --open)"])


def test_header_only_track(tmp_path, capsys):
    track = tmp_path / "h.csv"
    track.write_text("# x_m,y_m,w_tr_right_m,w_tr_left_m\n")
    code, err = run(["solve", "--track", track, "--out", tmp_path / "s"], capsys)
    assert (code, err) == (2, [f"moto-exu: error: {track}: field 'rows': no data rows after "
                               "the header (x_m, y_m, w_tr_right_m, w_tr_left_m)"])


def test_column_map_file_read(tmp_path):
    cmap = tmp_path / "map.toml"
    cmap.write_text('[columns]\nspeed = ["GPS Speed", "km/h", 1]\n')
    assert tm.load_column_map(cmap).columns == {"speed": ("GPS Speed", "km/h", 1)}
