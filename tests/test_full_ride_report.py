"""The main job's ride section: the targets table says which target a finished ride meets."""

import numpy as np

from moto_exu.multibody.result import RideResult
from moto_exu.reproduction.full_ride import _outcome


class _Plan:
    t = np.linspace(0.0, 10.0, 11)


def _finished(deviation: float, roll_error: float, lag: float) -> dict:
    n = 101
    arrays = {"s": np.linspace(0.0, 500.0, n), "t": np.linspace(0.0, 10.0, n),
              "u": np.full(n, 50.0), "deviation": np.linspace(0.0, deviation, n),
              "roll_error": np.full(n, roll_error), "speed_error": np.full(n, 0.1),
              "steer_torque": np.full(n, 20.0), "lag": np.full(n, lag)}
    return {"ride": RideResult(arrays=arrays, meta={"t_end": 10.0}), "failed": None,
            "failure": None}


def _rows(text: str) -> dict:
    return {cells[0]: cells[-1] for cells in
            ([c.strip() for c in line.strip("|").split("|")] for line in text.splitlines()
             if line.startswith("| ") and not line.startswith("| measure"))}


def test_a_deviation_beyond_half_a_metre_misses_its_target():
    rows = _rows(_outcome(_finished(0.6, 0.01, 0.0), _Plan, "ride"))
    assert rows["largest deviation from the optimal path"] == "no"


def test_a_small_roll_error_meets_its_target():
    rows = _rows(_outcome(_finished(0.6, 0.01, 0.0), _Plan, "ride"))
    assert rows["RMS roll error"] == "yes"


def test_arriving_late_by_more_than_half_a_percent_misses_the_time_target():
    """3 m behind at 50 m/s: 0.06 s, 0.6 % of the 10 s manoeuvre."""
    rows = _rows(_outcome(_finished(0.1, 0.01, 3.0), _Plan, "ride"))
    assert rows["elapsed time against the manoeuvre's"] == "no"


def test_a_missed_deviation_is_traced_from_where_it_last_changed_sign():
    """Deviation +0.1 m up to s = 100 m, then down to -0.6 m at s = 300 m and back: the
    report's account of it starts at the first sample past the sign change."""
    stage = _finished(0.0, 0.01, 0.0)
    s = stage["ride"].arrays["s"]
    stage["ride"].arrays["deviation"] = np.where(s <= 100.0, 0.1,
                                                 -0.6 * np.exp(-((s - 300.0) / 120.0) ** 2))
    text = _outcome(stage, _Plan, "ride")
    assert "builds up from s = 105 m to s = 300 m" in text


def test_a_met_deviation_is_not_traced():
    assert "builds up" not in _outcome(_finished(0.3, 0.01, 0.0), _Plan, "ride")
