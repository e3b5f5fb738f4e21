"""Whole-run validation of the Exudyn engine against the hand-written one (35 s manoeuvre).

Tolerances over the whole run: strokes 0.1 mm, pitch 1e-4 rad, tyre loads 1 % of each
wheel's static load. Slow (about 10 s per variant).
"""

import numpy as np
import pytest

from moto_exu.inplane import forces as fo
from moto_exu.inplane import handwritten as hw
from moto_exu.inplane.engines import simulate, validation_manoeuvre
from moto_exu.params import load_bike

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def bike():
    return load_bike("aprilia_250_1998")


@pytest.mark.parametrize("name", ["reference", "anti-dive", "progressive", "pinion-down"])
def test_whole_manoeuvre_agrees_with_the_handwritten_engine(bike, name):
    man = validation_manoeuvre(bike)
    re_ = simulate(bike, man, variant=name)
    rh = simulate(bike, man, variant=name, engine="handwritten")
    assert np.allclose(re_.t, rh.t) and re_.t[-1] == pytest.approx(35.0)
    q = hw.static_equilibrium(bike, bike.gross.g)
    static = fo.applied_loads(bike, q, np.zeros(10), hw.NO_CONTROLS, bike.gross.g)
    d = {k: np.max(np.abs(re_.arrays[k] - rh.arrays[k]))
         for k in ("stroke_f", "stroke_r", "pitch", "Nf", "Nr", "u")}
    assert d["stroke_f"] < 1e-4 and d["stroke_r"] < 1e-4, d
    assert d["pitch"] < 1e-4, d
    assert d["Nf"] < 0.01 * static.Nf and d["Nr"] < 0.01 * static.Nr, d
    assert d["u"] < 0.01, d  # same speed tracking (m/s)
