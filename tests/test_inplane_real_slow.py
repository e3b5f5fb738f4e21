"""Both in-plane engines on a real (short) optimal manoeuvre: Mugello T1-T3, open run."""

import numpy as np
import pytest

from moto_exu import ManoeuvreProblem, ManoeuvreSettings, load_track
from moto_exu.inplane.engines import simulate
from moto_exu.inplane.result import Q_COLUMNS
from moto_exu.params import load_bike

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs():
    bike = load_bike("aprilia_250_1998")
    man = ManoeuvreProblem(load_track("mugello_t1_t3"),
                           ManoeuvreSettings(mode="open", u0=70.0)).solve(bike)
    out = {(v, e): simulate(bike, man, engine=e, variant=v)
           for v in ("reference", "anti-dive", "pinion-down") for e in ("exudyn", "handwritten")}
    return bike, man, out


def _on(res, t):
    return {k: np.interp(t, res.t, res.arrays[k]) for k in res.arrays}


@pytest.mark.xfail(strict=True, reason="load guard brakes less than the manoeuvre: speed RMS "
                   "1.01 m/s here (0.69 on the simple circuit), target 0.5; "
                   "docs/inplane-validation.md")
def test_runs_whole_manoeuvre_and_tracks_speed(runs):
    _, man, out = runs
    for res in out.values():
        assert res.t[-1] == pytest.approx(man.t[-1], abs=0.02)
        assert np.sqrt(np.mean((res.u - res.u_target) ** 2)) < 0.5
        assert np.all(np.abs(res.pitch) < 0.2)  # no flip
        assert all(k in res.arrays for k in Q_COLUMNS)


@pytest.mark.xfail(strict=True, reason="Exudyn's fixed 2.5 ms step at contact and stop events: "
                   "stroke_f 0.46 mm here; docs/inplane-validation.md")
def test_engines_agree_where_wheels_are_down(runs):
    bike, _, out = runs
    e, h = out[("reference", "exudyn")], out[("reference", "handwritten")]
    t = e.t[(e.t >= h.t[0]) & (e.t <= h.t[-1])]
    a, b = _on(e, t), _on(h, t)
    down = np.ones(len(t), bool)
    for r in (a, b):
        down &= (r["Nf"] > 0) & (r["Nr"] > 0)
    nf0, nr0 = 784.9, 901.5
    tol = {"stroke_f": 1e-4, "stroke_r": 1e-4, "pitch": 1e-4, "Nf": 0.01 * nf0, "Nr": 0.01 * nr0}
    for k, tl in tol.items():
        assert np.max(np.abs(a[k] - b[k])[down]) < tl, k


def test_paper_qualitative_features(runs):
    _, man, out = runs
    ref = out[("reference", "handwritten")]
    s0f, s0r = ref.stroke_f[0], ref.stroke_r[0]
    brake = ref.MFf > 0
    assert brake.any()
    # braking: front compresses beyond its starting stroke, rear extends
    assert np.max(ref.stroke_f[brake]) > s0f + 0.02
    assert np.min(ref.stroke_r[brake]) < s0r - 0.005
    # anti-dive: less front stroke in braking
    ad = out[("anti-dive", "handwritten")]
    assert np.max(ad.stroke_f[ad.MFf > 0]) < np.max(ref.stroke_f[brake]) - 0.002
    # pinion down: rear differs only under chain pull
    pd = out[("pinion-down", "handwritten")]
    t = ref.t
    r_pd = np.interp(t, pd.t, pd.stroke_r)
    pull = ref.Tc > 500.0
    assert np.max(np.abs(r_pd - ref.stroke_r)[pull]) > 0.005
