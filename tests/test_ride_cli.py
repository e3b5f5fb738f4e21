"""`moto-exu ride`: a manoeuvre the full multibody motorcycle cannot follow ends with exit
status 3, one line with the time, the place and the roll, and no files."""

from __future__ import annotations

import numpy as np
import pytest

from moto_exu.cli import main
from moto_exu.manoeuvre.result import ManoeuvreResult
from moto_exu.multibody.follow import as_ridden, rider_grid
from moto_exu.multibody.motorcycle import motorcycle_layout
from moto_exu.multibody.ride import quasi_steady_manoeuvre
from moto_exu.params.motorcycle import load_bike
from moto_exu.track import load_track

BIKE = "aprilia_250_1998"


@pytest.fixture(scope="module")
def off_road(tmp_path_factory):
    """20 m/s along the simple circuit's first 60 m, its path 8 m right of the centre line,
    beyond the 5 m border."""
    track = load_track("simple_circuit").segment(0.0, 60.0)
    man = quasi_steady_manoeuvre(track, motorcycle_layout(load_bike(BIKE)), 20.0)
    man.arrays["n"] = np.full_like(man.s, 8.0)
    man.arrays["w_right"] = np.full_like(man.s, 5.0)
    man.arrays["steer"] = np.zeros_like(man.s)
    man.arrays["Nf"] = man.arrays["Nr"] = np.zeros_like(man.s)
    man.meta.update(bike={"name": BIKE}, track={"name": "simple_circuit"})
    folder = tmp_path_factory.mktemp("off_road")
    man.save(folder)
    return folder


def test_rider_grid_spans_the_manoeuvre():
    """Speeds on 5 m/s steps around the manoeuvre's range; rolls from 0 past the largest."""
    class Man:
        t = np.linspace(0.0, 10.0, 11)
        u = np.linspace(22.7, 71.9, 11)
        phi = np.linspace(-0.3, 1.01, 11)
    speeds, rolls = rider_grid(Man)
    assert (speeds[0], speeds[-1], speeds.size, rolls[-1] > 1.01, rolls[0]) == \
        (20.0, 75.0, 12, True, 0.0)


def test_ride_off_the_road_exits_3_with_when_and_where(off_road, tmp_path, capsys):
    out = tmp_path / "ride"
    status = main(["ride", str(off_road), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert (status, len(err), "left the road at t = 0.000 s" in err[0], "roll" in err[0],
            out.exists()) == (3, 1, True, True, False)


def _periodic_lap(n: int = 101) -> ManoeuvreResult:
    """A periodic lap of 1000 m in 25 s: the roll a sine, held at 0.5 rad over s = 600-700 m
    (a steady turn), the last sample the first's state."""
    s = np.linspace(0.0, 1000.0, n)
    phi = np.where((s >= 600.0) & (s <= 700.0), 0.5, 0.5 * np.sin(2.0 * np.pi * s / 1000.0))
    omega = np.gradient(phi, s) * 40.0
    arrays = {"s": s, "t": s / 40.0, "u": np.full(n, 40.0), "phi": phi, "omega": omega,
              "domega": np.gradient(omega, s) * 40.0}
    return ManoeuvreResult(arrays=arrays, meta={"settings": {"mode": "lap"}})


def test_periodic_lap_from_a_sample_keeps_its_length_and_time():
    lap = _periodic_lap()
    rolled = lap.periodic_from(30)
    assert (rolled.s[-1] - rolled.s[0], rolled.lap_time, rolled.s.size) == \
        pytest.approx((1000.0, 25.0, lap.s.size), abs=1e-12)


def test_periodic_lap_from_a_sample_runs_on_past_the_lap_end():
    """After the wrap, every sample is the original one a lap later."""
    lap = _periodic_lap()
    rolled = lap.periodic_from(30)
    assert np.array_equal(rolled.phi[70:], lap.phi[:31]) and \
        np.allclose(rolled.s[70:], lap.s[:31] + 1000.0, atol=1e-12) and \
        np.all(np.diff(rolled.s) > 0.0)


def test_periodic_lap_is_ridden_from_its_steadiest_sample():
    """The start is inside the held turn (600-700 m), where roll rate and acceleration
    vanish."""
    assert 600.0 < as_ridden(_periodic_lap()).meta["started_at_s"] < 700.0


def test_open_manoeuvre_is_ridden_as_it_is():
    open_one = _periodic_lap()
    open_one.meta["settings"]["mode"] = "open"
    assert as_ridden(open_one) is open_one
