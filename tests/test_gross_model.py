"""Analytic checks of the gross-motion model (shared/docs/gross-motion-model.md)."""

import numpy as np
import pytest
from scipy.optimize import brentq

from moto_exu.manoeuvre.model import STATES, GrossMotion, param_vector
from moto_exu.manoeuvre.qss import accel_limits, speed_profile, top_speed
from moto_exu.params import load_bike

MODEL = GrossMotion()


@pytest.fixture(scope="module")
def bike():
    return load_bike("aprilia_250_1998")


def no_aero(bike, **changes):
    """The reference bike without aerodynamics and rolling resistance, plus changes."""
    b = bike
    for k, v in {"CdA": 0.0, "CzA": 0.0, "f_roll": 0.0, **changes}.items():
        b = b.with_value(f"gross.{k}", v)
    return b


def steady_state(g, u, ay, phi):
    """State of a steady turn with CoM lateral acceleration ``ay``: the CoM runs e sin(phi)
    inside the roll-axis point, so ay = u r - e sin(phi) r^2; the yaw balance splits the
    lateral force as b/p front and a/p rear."""
    e = g.h - g.rt
    es = e * np.sin(phi)
    r = ay / u if abs(es) < 1e-12 else (u - np.sqrt(u**2 - 4 * es * ay)) / (2 * es)
    x = dict.fromkeys(STATES, 0.0)
    x.update(u=u, r=r, phi=phi, Ff=g.m * ay * g.b / g.p, Fr=g.m * ay * g.a / g.p)
    return np.array([x[k] for k in STATES])


def accelerations(bike, x):
    xdot = np.array(MODEL.f(x, np.zeros(3), param_vector(bike.gross))).ravel()
    return xdot[[0, 1, 2, 4]]  # u', v', r', phi''


def roll_of_model(bike, u, ay):
    """Roll angle at which the model's roll acceleration vanishes in a steady turn."""
    g = bike.gross
    return brentq(lambda p: accelerations(bike, steady_state(g, u, ay, p))[3], 0.01, 1.5)


def test_thin_tyres_steady_turn_tan_phi_equals_ay_over_g(bike):
    b = no_aero(bike, rt=0.0, rt_f=0.0, rt_r=0.0, Ie=0.0, Iy=20.0, Iz=20.0)
    u, ay = 30.0, 9.0
    phi = np.arctan(ay / b.gross.g)
    acc = accelerations(b, steady_state(b.gross, u, ay, phi))
    assert np.allclose(acc, 0.0, atol=1e-9)


def test_toroidal_tyres_roll_at_1_3_g(bike):
    b = no_aero(bike, Ie=0.0, Iy=20.0, Iz=20.0)
    g = b.gross
    ay = 1.3 * g.g
    phi = roll_of_model(b, 30.0, ay)
    e = g.h - g.rt
    assert ay / g.g == pytest.approx(e * np.sin(phi) / (g.rt + e * np.cos(phi)), rel=1e-9)
    assert np.degrees(phi) == pytest.approx(57.6, abs=0.1)
    thin = no_aero(bike, rt=0.0, rt_f=0.0, rt_r=0.0, Ie=0.0, Iy=20.0, Iz=20.0)
    assert np.degrees(roll_of_model(thin, 30.0, ay)) == pytest.approx(52.4, abs=0.1)


def test_gyroscopic_term_increases_tan_roll_by_ie_over_mh(bike):
    b = no_aero(bike, rt=0.0, rt_f=0.0, rt_r=0.0, Iy=20.0, Iz=20.0)
    g = b.gross
    u, ay = 30.0, 8.0
    phi = roll_of_model(b, u, ay)
    ratio = np.tan(phi) / (ay / g.g)
    ur = u * steady_state(g, u, ay, phi)[STATES.index("r")]  # = ay + e sin(phi) r^2
    assert ratio == pytest.approx(1 + g.Ie * ur / (g.m * g.h * ay), rel=1e-9)
    assert ratio - 1 == pytest.approx(0.0276, abs=1e-3)  # about 3 %


def test_wheelie_and_stoppie_limits_from_load_transfer(bike):
    b = no_aero(bike, S_max=1e5, P_max=1e7)
    g = b.gross
    ax_max, _, ax_min, _ = accel_limits(g, 5.0, 0.0)
    assert ax_max / g.g == pytest.approx(g.b / g.h, rel=1e-9)  # 0.975 g
    assert -ax_min / g.g == pytest.approx(g.a / g.h, rel=1e-9)  # 1.12 g
    assert g.b / g.h == pytest.approx(0.975, abs=1e-3)
    assert g.a / g.h == pytest.approx(1.12, abs=1e-2)
    # the model's own loads: front unloads exactly at the wheelie limit
    x = dict.fromkeys(STATES, 0.0)
    x.update(u=5.0, Sr=g.m * g.g * g.b / g.h)
    y = dict(zip(MODEL.output_names, np.array(MODEL.outputs(
        [x[k] for k in STATES], np.zeros(3), param_vector(g))).ravel(), strict=True))
    assert y["Nf"] == pytest.approx(0.0, abs=1e-9)
    assert y["ax"] / g.g == pytest.approx(g.b / g.h, rel=1e-12)


def test_power_limited_top_speed(bike):
    g = bike.gross
    u = top_speed(g)
    drag = 0.5 * g.rho * g.CdA * u**2
    rolling = g.f_roll * (g.m * g.g - 0.5 * g.rho * g.CzA * u**2)
    assert g.P_max == pytest.approx((drag + rolling) * u, rel=1e-9)
    assert 70.0 < u < 78.0  # about 265 km/h (parameter-completion.md)
    x = dict.fromkeys(STATES, 0.0)
    x.update(u=u, Sr=g.P_max / u)
    assert accelerations(bike, np.array([x[k] for k in STATES]))[0] == pytest.approx(0, abs=1e-9)
    s = np.linspace(0.0, 8000.0, 4001)
    prof = speed_profile(g, s, np.zeros_like(s), u0=20.0)
    assert prof.u[-1] == pytest.approx(u, rel=2e-3)


def test_rear_relaxation_reaches_the_steady_force(bike):
    g = bike.gross
    x = steady_state(g, 30.0, 5.0, 0.4)
    xdot = np.array(MODEL.f(x, np.zeros(3), param_vector(g))).ravel()
    y = dict(zip(MODEL.output_names, np.array(MODEL.outputs(x, np.zeros(3),
                                                            param_vector(g))).ravel(),
                 strict=True))
    steady = (g.C1_r * y["lam_r"] + g.C2_r * 0.4) * y["Nr"]
    assert xdot[STATES.index("Fr")] == pytest.approx(30.0 / g.sigma_r * (steady - x[6]))
