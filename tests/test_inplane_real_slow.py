"""Both in-plane engines on real optimal manoeuvres: Mugello T1-T3 (open run) and the whole
simple-circuit lap (the issue's reference manoeuvre), solved inside the tests.

Agreement tolerances over the whole run (tyre lifts, touchdowns and suspension stops
included): strokes 0.1 mm, pitch 1e-4 rad, tyre loads 1 % of each wheel's static load.
"""

import numpy as np
import pytest

from moto_exu import ManoeuvreProblem, ManoeuvreSettings, load_track
from moto_exu.inplane.engines import engine_differences, simulate, validation_tolerances
from moto_exu.inplane.result import Q_COLUMNS
from moto_exu.params import load_bike

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs():
    bike = load_bike("aprilia_250_1998")
    man = ManoeuvreProblem(load_track("mugello_t1_t3"),
                           ManoeuvreSettings(mode="open", u0=70.0)).solve(bike)
    cases = (("reference", "exudyn"), ("reference", "handwritten"),
             ("anti-dive", "handwritten"), ("pinion-down", "handwritten"))
    out = {(v, e): simulate(bike, man, engine=e, variant=v) for v, e in cases}
    return bike, man, out


def _assert_engines_agree(bike, e, h):
    """Worst |exudyn - handwritten| over every common output time within the tolerances."""
    worst, tol = engine_differences(e, h), validation_tolerances(bike)
    assert all(worst[k] < tol[k] for k in tol), (worst, tol)


@pytest.mark.xfail(strict=True, reason="load guard brakes less than the manoeuvre: speed RMS "
                   "0.80 m/s here (0.59 on the simple circuit), target 0.5; "
                   "docs/inplane-validation.md")
def test_runs_whole_manoeuvre_and_tracks_speed(runs):
    _, man, out = runs
    for res in out.values():
        assert res.t[-1] == pytest.approx(man.t[-1], abs=0.02)
        assert np.sqrt(np.mean((res.u - res.u_target) ** 2)) < 0.5
        assert np.all(np.abs(res.pitch) < 0.2)  # no flip
        assert all(k in res.arrays for k in Q_COLUMNS)


def test_engines_agree_over_the_whole_run(runs):
    bike, _, out = runs
    e, h = out[("reference", "exudyn")], out[("reference", "handwritten")]
    assert np.any((h.Nf <= 0) | (h.Nr <= 0))  # the run does lift a wheel
    _assert_engines_agree(bike, e, h)


def test_engines_agree_over_the_simple_circuit_lap():
    """The reference manoeuvre of issue 6: the whole simple-circuit lap (periodic, 47.8 s)."""
    bike = load_bike("aprilia_250_1998")
    man = ManoeuvreProblem(load_track("simple_circuit"), ManoeuvreSettings(mode="lap")).solve(bike)
    e, h = simulate(bike, man), simulate(bike, man, engine="handwritten")
    assert e.t[-1] > 47.0
    _assert_engines_agree(bike, e, h)


def test_paper_qualitative_features(runs):
    _, man, out = runs
    ref = out[("reference", "handwritten")]
    s0f, s0r = ref.stroke_f[0], ref.stroke_r[0]
    brake = ref.MFf > 0
    assert brake.any()
    # braking: front compresses beyond its starting stroke, rear extends
    assert np.max(ref.stroke_f[brake]) > s0f + 0.02
    assert np.min(ref.stroke_r[brake]) < s0r - 0.005
    # anti-dive: less front stroke and less nose-down pitch in braking (the maxima are both
    # the 115 mm bump stop here, so compare over the samples braking in both runs)
    ad = out[("anti-dive", "handwritten")]
    both = brake & (ad.MFf > 0)
    assert np.mean(ad.stroke_f[both]) < np.mean(ref.stroke_f[both]) - 0.002
    assert np.min(ad.pitch[both]) > np.min(ref.pitch[both]) + 0.005
    # pinion down: rear differs only under chain pull
    pd = out[("pinion-down", "handwritten")]
    t = ref.t
    r_pd = np.interp(t, pd.t, pd.stroke_r)
    pull = ref.Tc > 500.0
    assert np.max(np.abs(r_pd - ref.stroke_r)[pull]) > 0.005
