"""The command line end to end on a short open track: solve, plot, inplane, record, list."""

import pytest

from moto_exu.cli import main
from moto_exu.inplane.result import InplaneResult
from moto_exu.manoeuvre.result import ManoeuvreResult
from moto_exu.track import load_track, write_native


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    track = d / "part.track"
    write_native(load_track("mugello_t1_t3").segment(0.0, 300.0, name="part"), track)
    out = d / "man"
    assert main(["solve", "--track", str(track), "--open", "--u0", "70", "--mesh", "8",
                 "--out", str(out), "--quiet"]) == 0
    return d, track, out


def test_solve_writes_result_and_figures(solved):
    _, _, out = solved
    res = ManoeuvreResult.load(out)
    assert res.meta["success"] and res.meta["track"]["name"] == "part"
    assert res.meta["constraint_violation"] < 1e-6
    assert res.meta["baseline_lap_time_s"] > 0  # the quasi-steady baseline is reported
    assert {p.name for p in (out / "figures").glob("*.png")} >= {"fig3_speed.png",
                                                                   "fig4_roll.png"}


def test_solve_keeps_the_min_load_on_each_tyre(solved, tmp_path):
    """--min-load reaches the optimal control: each tyre's load stays at or above that share
    of the weight (the gross model's loads, to the solver's tolerance)."""
    _, track, _ = solved
    out = tmp_path / "m"
    assert main(["solve", "--track", str(track), "--open", "--u0", "70", "--mesh", "8",
                 "--min-load", "0.3", "--out", str(out), "--quiet", "--no-plots"]) == 0
    res = ManoeuvreResult.load(out)
    weight = res.meta["bike"]["gross"]["m"] * res.meta["bike"]["gross"]["g"]
    assert min(res.Nf.min(), res.Nr.min()) >= 0.3 * weight * (1.0 - 1e-6)


def test_inplane_record_and_plot(solved, tmp_path):
    d, track, out = solved
    ip = tmp_path / "ip"
    assert main(["inplane", str(out), "--variant", "reference", "--variant", "anti-dive",
                 "--out", str(ip)]) == 0
    ref = InplaneResult.load(ip / "exudyn-reference")
    assert ref.meta["variant"] == "reference" and len(ref.t) > 100
    assert (ip / "figures" / "fig9_pitch.png").is_file()
    rrd = tmp_path / "m.rrd"
    assert main(["record", str(out), "--track", str(track), "--inplane",
                 str(ip / "exudyn-reference"), "--out", str(rrd)]) == 0
    assert rrd.stat().st_size > 10_000
    assert main(["plot", str(out), "--out", str(tmp_path / "figs")]) == 0
    assert (tmp_path / "figs" / "fig2_path.svg").is_file()


def test_inplane_compare_engines(solved, tmp_path, capsys):
    """--compare runs the hand-written engine beside Exudyn, prints the worst differences
    against the tolerances (met on this short run) and writes the comparison figure."""
    _, _, out = solved
    ip = tmp_path / "cmp"
    assert main(["inplane", str(out), "--compare", "--out", str(ip)]) == 0
    e = InplaneResult.load(ip / "exudyn-reference")
    h = InplaneResult.load(ip / "handwritten-reference")
    assert len(e.t) == len(h.t) and e.meta["speed_rms"] >= 0.0
    printed = capsys.readouterr().out
    assert printed.count(" met") == 5 and "NOT MET" not in printed
    assert (ip / "figures" / "engines_comparison.png").is_file()


def test_bad_input_exit_codes(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("x_m,y_m,w_tr_right_m\n0,0,5\n1,0,5\n")
    assert main(["solve", "--track", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "bad.csv" in capsys.readouterr().err
    assert main(["solve", "--track", "mugello_t1_t3", "--bike", "nope", "--out",
                 str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()
    assert main(["list"]) == 0
    assert "simple_circuit" in capsys.readouterr().out
