"""The virtual rider (moto_exu.multibody.rider) and its rides (moto_exu.multibody.ride) on
Sharp's (1971) motorcycle.

The design: the lateral model is the engine's own (its eigenvalues are the straight-running
modes of stability.Analysis) and its steer-torque column predicts Exudyn's integrated
response; the closed loop is stable at every design speed and the discrete Riccati equation
holds; the LQ preview removes the steady offset a constant course-rate defect leaves. The
steady turns on tyres tend to turn.steady_turn's ideal-rolling turns as the cornering
stiffness grows, are odd in roll, and stay steady in Exudyn's integration. The rides: a
perturbed straight ride follows the linear closed loop, a steady-radius turn stays inside
the design's own Bryson tolerances, a braking straight tracks the speed, and failures say
when and where.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg as sla

from moto_exu.multibody import rider as rd
from moto_exu.multibody import senses as sn
from moto_exu.multibody import trim as tm
from moto_exu.multibody.engine import build, straight_running
from moto_exu.multibody.equations import Equations
from moto_exu.multibody.linearise import linearise
from moto_exu.multibody.motorcycle import motorcycle_layout
from moto_exu.multibody.reference import Reference
from moto_exu.multibody.ride import (
    COLUMNS,
    RideFailure,
    place,
    quasi_steady_manoeuvre,
    ride,
    start,
)
from moto_exu.multibody.simulate import simulate
from moto_exu.multibody.speed_law import SpeedLaw, pitch_geometry
from moto_exu.multibody.stability import Analysis
from moto_exu.multibody.turn import steady_turn as rolling_turn
from moto_exu.multibody.vehicle import load_vehicle
from moto_exu.params.motorcycle import load_bike
from moto_exu.track import Arc, Clothoid, Straight, build_strip

SPEEDS = (5.0, 10.0, 20.0, 30.0, 40.0)  # m/s, Sharp's speed range (his root loci)
RIDE_SPEEDS = (15.0, 20.0, 25.0)  # m/s, the rides' design grid
RIDE_ROLLS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)  # rad, the rides' steady-turn table
RIDE_STEP = 5e-3  # s: the turn ride's largest deviation is 0.15348 m at 5 ms, 0.15331 at 2.5


@pytest.fixture(scope="module")
def layout():
    return load_vehicle("sharp_1971").layout()


@pytest.fixture(scope="module")
def model(layout):
    return build(layout, steer_input=True, drive_input=True)


@pytest.fixture(scope="module")
def eq(model):
    return Equations(model)


@pytest.fixture(scope="module")
def law(layout):
    """The in-plane drive's gains of the reference motorcycle's file."""
    ip = load_bike("aprilia_250_1998").inplane
    return SpeedLaw.of(layout, ip.ctrl_kp, ip.ctrl_kd)


@pytest.fixture(scope="module")
def designs(model, eq, law):
    return {v: rd.design_at(model, eq, v, law) for v in sorted(set(SPEEDS + RIDE_SPEEDS))}


@pytest.fixture(scope="module")
def rider(model, eq, designs, layout, law):
    """The rides' rider: straight-running designs at the ride speeds."""
    table = rd.FeedforwardTable.build(model, RIDE_SPEEDS, RIDE_ROLLS, eq)
    return rd.Rider(vehicle=layout.name, names=sn.sense_names(model),
                    designs=tuple((designs[v],) for v in RIDE_SPEEDS), table=table,
                    speed_law=law, lateral=sn.lateral_count(model))


def straight(length: float, width: float = 6.0):
    return build_strip([Straight(length)], width_left=width, width_right=width,
                       name="straight")


# ---------------------------------------------------------------- the lateral design

@pytest.mark.parametrize("speed", SPEEDS)
def test_closed_loop_is_stable(designs, speed):
    """Every eigenvalue of Ad - Bd K inside the unit circle: negative real parts."""
    assert designs[speed].poles().real.max() < 0.0


@pytest.mark.parametrize("speed", SPEEDS)
def test_gains_satisfy_the_riccati_equation(designs, speed):
    assert designs[speed].riccati_residual() < 1e-10


@pytest.mark.parametrize("speed", (10.0, 30.0))
def test_lateral_model_has_the_engines_modes(layout, designs, speed):
    """The lateral part's eigenvalues (less the heading and sideways drifts) are among the
    straight-running eigenvalues of stability.Analysis (the quotient by every drift)."""
    values = np.linalg.eigvals(designs[speed].A_open)
    values = values[np.abs(values) > 1e-4]
    engine = Analysis(layout).linear(speed).eigen()[0]
    distance = [np.abs(engine - lam).min() / abs(lam) for lam in values]
    assert max(distance) < 1e-8


def _mirror_gains(model, eq, d: rd.LateralDesign) -> np.ndarray:
    """The same LQR on the mirror-antisymmetric part of straight running (the lateral
    motions alone), its gains on the lateral senses."""
    lin = linearise(model, straight_running(model, d.speed), eq, inputs=("steer_torque",))
    T = np.vstack([lin.to_q, lin.to_v, lin.to_z])
    flip = np.linalg.lstsq(T, rd.mirror(model)[:, None] * T, rcond=None)[0]
    L = sla.null_space(flip + np.eye(flip.shape[0]), rcond=1e-8)
    n = sn.lateral_count(model)
    C = rd._sense_matrix(model, eq, straight_running(model, d.speed), T @ L,
                         sn.body_masses(model.layout))[:n]
    Ad, Bd = rd._discrete(L.T @ lin.A @ L, L.T @ lin.B, d.dt)
    Q = C.T @ np.diag(rd.Weights().sense_weights(d.names[:n])) @ C
    P = sla.solve_discrete_are(Ad, Bd, Q, d.R)
    K = np.linalg.solve(d.R + Bd.T @ P @ Bd, Bd.T @ P @ Ad)
    return (K @ np.linalg.inv(C))[0]


def test_straight_design_is_the_lateral_design(model, eq, designs):
    """At 20 m/s the design on every motion (speed loop closed) has the gains of the same
    LQR on the lateral motions alone (the mirror-antisymmetric subspace)."""
    d = designs[20.0]
    lateral = _mirror_gains(model, eq, d)
    assert np.abs(d.gains[:lateral.size] - lateral).max() < 1e-7 * np.abs(lateral).max()


def test_straight_design_ignores_the_in_plane_senses(model, designs):
    d = designs[20.0]
    n = sn.lateral_count(model)
    assert np.abs(d.gains[n:]).max() < 1e-7 * np.abs(d.gains[:n]).max()


def test_turn_design_is_stable(model, eq, law):
    """About the steady turn at 20 m/s and roll 0.4 rad."""
    assert rd.design_at(model, eq, 20.0, law, 0.4).poles().real.max() < 0.0


def test_doubling_solves_the_same_riccati_equation(designs):
    """The structure-preserving doubling fallback against scipy's Schur method."""
    d = designs[20.0]
    assert np.abs(rd.doubling(d.Ad, d.Bd, d.Q, d.R) - d.P).max() < 1e-10 * np.abs(d.P).max()


def _response(model, speed: float, dt: float) -> tuple[float, float]:
    for name in model.inputs:
        model.inputs[name] = 0.0
    model.inputs["steer_torque"] = 1.0
    try:
        out = simulate(model, straight_running(model, speed), 0.1, dt=dt, output_step=0.01)
    finally:
        model.inputs["steer_torque"] = 0.0
    return out.roll[-1], out.steer[-1]


def test_torque_column_predicts_the_integrated_response(model, designs):
    """1 N m of steering torque for 0.1 s from straight running at 20 m/s: roll and steer of
    Exudyn's integration (Richardson on the step, second order: 7.3e-4 and 1.8e-4 relative
    at 1 and 0.5 ms) against C int_0^0.1 e^(A t) dt B of the rider's lateral model."""
    d = designs[20.0]
    n = d.A.shape[0]
    block = np.zeros((n + 1, n + 1))
    block[:n, :n], block[:n, n:] = 0.1 * d.A_open, 0.1 * d.B
    predicted = d.C @ sla.expm(block)[:n, n]
    coarse, fine = _response(model, 20.0, 1e-3), _response(model, 20.0, 5e-4)
    steer = (4.0 * fine[1] - coarse[1]) / 3.0
    assert abs(steer / predicted[d.names.index("steer")] - 1.0) < 2e-5


def _steady_offset(d: rd.LateralDesign, preview_sum: float) -> float:
    """The lateral offset the closed loop settles at under a constant course-rate defect of
    1 rad/s when the preview gains sum to ``preview_sum``."""
    acl = d.Ad - d.Bd @ d.K
    x = np.linalg.solve(np.eye(acl.shape[0]) - acl, (d.Ed - d.Bd * preview_sum)[:, 0])
    return float((d.C @ x)[d.names.index("lateral")])


@pytest.mark.parametrize("speed", (10.0, 40.0))
def test_infinite_preview_leaves_no_steady_offset(designs, speed):
    """LQ preview: the offset is a drift (nothing depends on it), so the optimal steady state
    under a constant defect has none; the preview series summed to 60 s (its slowest closed-loop
    rate, 0.54 1/s, leaves 1e-14 of it)."""
    d = designs[speed]
    acl, S = d.Ad - d.Bd @ d.K, d.R + d.Bd.T @ d.P @ d.Bd
    total, v = 0.0, d.P @ d.Ed
    for _ in range(int(60.0 / d.dt)):
        total += float(np.linalg.solve(S, d.Bd.T @ v)[0, 0])
        v = acl.T @ v
    assert abs(_steady_offset(d, total)) < 1e-9 * abs(_steady_offset(d, 0.0))


@pytest.mark.parametrize("speed", (10.0, 40.0))
def test_truncated_preview_keeps_the_offset_within_its_tolerance(designs, speed):
    d = designs[speed]
    ratio = abs(_steady_offset(d, d.preview.sum()) / _steady_offset(d, 0.0))
    assert ratio <= rd.PREVIEW_TOL * (1.0 + 1e-9)


# ---------------------------------------------------------------- steady turns on tyres

def _stiff(layout, factor):
    """Sharp's layout with the cornering stiffness times ``factor`` (None: ideal rolling)."""
    wheels = {}
    for name in ("rear_wheel", "front_wheel"):
        w = getattr(layout, name)
        tyre = None if factor is None else dataclasses.replace(w.tyre, C1=w.tyre.C1 * factor)
        wheels[name] = dataclasses.replace(w, tyre=tyre)
    return dataclasses.replace(layout, **wheels)


def test_tyre_turns_tend_to_the_ideal_rolling_turn(layout):
    """20 m/s (rear contact), roll 0.3 rad: turn.steady_turn on rolling contacts against the
    rider's trim on tyres with the cornering stiffness x 1e3 and x 1e4 at the same centre of
    mass speed, Richardson-extrapolated in 1/C1 (the differences scale as 1/C1: 1.1e-5 and
    1.1e-6 N m)."""
    rolling = build(_stiff(layout, None), steer_input=True, drive_input=True)
    eq = Equations(rolling)
    turn = rolling_turn(rolling, 20.0, 0.3, eq)
    speed = sn.read_state(rolling, eq, turn.state, sn.body_masses(layout)).speed
    torques = [tm.steady_turn(build(_stiff(layout, f), steer_input=True, drive_input=True),
                              speed, 0.3).steer_torque for f in (1e3, 1e4)]
    extrapolated = (10.0 * torques[1] - torques[0]) / 9.0
    assert abs(extrapolated - turn.steer_torque) < 1e-8


def test_steady_turn_is_odd_in_roll(model, eq):
    right, left = (tm.steady_turn(model, 20.0, phi, eq) for phi in (0.3, -0.3))
    assert abs(right.steer_torque + left.steer_torque) < 1e-9


def test_steady_turn_stays_steady_in_the_integration(model, eq):
    """0.5 s of Exudyn's integration from the trim with its torques held: the roll moves
    less than 1e-5 rad (the turn is unstable, capsize at 0.076 1/s, but from 1e-9)."""
    trim = tm.steady_turn(model, 20.0, 0.3, eq)
    try:
        out = simulate(model, trim.state, 0.5, dt=2.5e-3, output_step=0.05)
    finally:
        model.inputs["steer_torque"] = model.inputs["drive_torque"] = 0.0
    assert np.abs(out.roll - 0.3).max() < 1e-5


def test_placed_state_sits_on_the_path(model, eq, layout):
    """A trim placed at (10, -5) m heading 2 rad: its centre of mass's ground point there,
    its ground velocity along the heading, every constraint kept."""
    trim = tm.steady_turn(model, 20.0, 0.3, eq)
    placed = place(model, trim.state, (10.0, -5.0), 2.0, sn.body_masses(layout))
    reading = sn.read_state(model, eq, placed, sn.body_masses(layout))
    errors = np.abs(reading.senses((10.0, -5.0), 2.0)[:2]).max()
    assert max(errors, np.abs(eq.constraints(placed)[tm._TurnEquations(model, eq).active])
               .max()) < 1e-9


def test_rider_needs_tyre_contacts():
    bench = build(load_vehicle("meijaard_2007").layout(), steer_input=True, drive_input=True)
    with pytest.raises(rd.RiderError, match="tyre force element"):
        rd.design_rider(bench, [5.0], [0.0], kp=2.0, kd=3.0)


# ---------------------------------------------------------------- rides

def test_capsize_says_when_and_where(model, rider):
    man = quasi_steady_manoeuvre(straight(100.0), model.layout, 20.0)
    with pytest.raises(RideFailure, match=r"capsize at t = 0\.000 s, s = 0\.00 m, roll 0\.050"):
        ride(model, rider, man, t_end=1.0, roll_offset=0.05, roll_limit=0.04, dt=RIDE_STEP)


def test_leaving_the_road_says_when_and_where(model, rider):
    """A 2 cm wide road: the drift of a perturbed start leaves it."""
    man = quasi_steady_manoeuvre(straight(100.0, width=0.01), model.layout, 20.0)
    with pytest.raises(RideFailure, match=r"left the road at t = \d\.\d+ s, s = \d+\.\d+ m"):
        ride(model, rider, man, t_end=2.0, roll_offset=0.05, dt=RIDE_STEP)


def test_rider_sample_time_must_be_a_multiple_of_the_step(model, rider):
    man = quasi_steady_manoeuvre(straight(100.0), model.layout, 20.0)
    with pytest.raises(ValueError, match="whole multiple"):
        ride(model, rider, man, t_end=1.0, dt=3e-3)


@pytest.fixture(scope="module")
def perturbed_ride(model, rider):
    """A straight at 20 m/s from the steady turn at roll 0.01 rad (2 s, the engine's step)."""
    man = quasi_steady_manoeuvre(straight(100.0), model.layout, 20.0)
    return man, ride(model, rider, man, t_end=2.0, roll_offset=0.01, dt=2.5e-3)


@pytest.mark.slow
def test_perturbed_ride_follows_the_linear_closed_loop(model, eq, rider, designs,
                                                       perturbed_ride):
    """The deviation from the path over 2 s against the discrete closed loop of the 20 m/s
    design from the same initial senses: within 1.5 % of its peak (the held input's first
    order effect in the trapezoidal rule: 1.7 % at 5 ms, 0.4 % at 1.25 ms)."""
    man, out = perturbed_ride
    d = designs[20.0]
    ref = Reference.of(man, rider)
    state, _ = start(model, rider, ref, 0.01, eq)
    point, tangent = ref.tangent(0.0)
    x = np.linalg.pinv(d.C) @ sn.read_state(model, eq, state, sn.body_masses(model.layout)
                                            ).senses(point, tangent)
    acl, linear = d.Ad - d.Bd @ d.K, []
    for _ in out.t:
        linear.append((d.C @ x)[0])
        x = acl @ x
    linear = np.array(linear)
    assert np.abs(out.deviation - linear).max() < 0.015 * np.abs(linear).max()


@pytest.mark.slow
def test_perturbed_ride_returns_upright(perturbed_ride):
    """The roll of the last 0.5 s below a tenth of the initial 0.01 rad."""
    out = perturbed_ride[1]
    assert np.abs(out.phi[out.t >= out.t[-1] - 0.5]).max() < 1e-3


@pytest.mark.slow
def test_ride_writes_every_channel(perturbed_ride, tmp_path):
    out = perturbed_ride[1]
    assert set(out.arrays) == set(COLUMNS) and type(out).load(out.save(tmp_path)) == out


@pytest.fixture(scope="module")
def turn_ride(model, rider):
    """20 m straight, 30 m clothoid, 60 m of a 100 m right-hand arc at 20 m/s."""
    track = build_strip([Straight(20.0), Clothoid(30.0, -0.01), Arc(60.0, -0.01)],
                        width_left=6.0, width_right=6.0, name="turn", ds=1.0)
    return ride(model, rider, quasi_steady_manoeuvre(track, model.layout, 20.0), track=track,
                dt=RIDE_STEP)


@pytest.mark.slow
def test_turn_ride_stays_within_the_lateral_tolerance(turn_ride):
    """The design's Bryson tolerance on the offset, 0.5 m."""
    assert np.abs(turn_ride.deviation).max() < rd.LATERAL_TOL


@pytest.mark.slow
def test_turn_ride_roll_error_within_the_roll_tolerance(turn_ride):
    """RMS of phi - phi_ref below the design's Bryson tolerance on roll, 0.03 rad."""
    assert np.sqrt(np.mean(turn_ride.roll_error ** 2)) < rd.ROLL_TOL


@pytest.mark.slow
def test_braking_straight_tracks_the_speed(model, rider):
    """25 to 15 m/s at 3 m/s^2 on a straight: the rim forces as feed-forward are exact for
    the rigid longitudinal dynamics, so the speed error stays within 1 cm/s (RMS)."""
    a, v0, v1 = 3.0, 25.0, 15.0
    d_brake = (v0 ** 2 - v1 ** 2) / (2.0 * a)

    def speed(s):
        return np.sqrt(np.maximum(v0 ** 2 - 2.0 * a * np.clip(s - 10.0, 0.0, d_brake), 0.0))

    man = quasi_steady_manoeuvre(straight(90.0), model.layout, speed, ds=0.5)
    out = ride(model, rider, man, dt=RIDE_STEP)
    assert np.sqrt(np.mean(out.speed_error ** 2)) < 0.01


# ---------------------------------------------------------------- the reference motorcycle

def test_elastic_turn_is_odd_in_roll(aprilia):
    model, eq, _ = aprilia
    right, left = (tm.steady_turn(model, 30.0, phi, eq) for phi in (0.3, -0.3))
    assert abs(right.steer_torque + left.steer_torque) < 1e-9


def test_elastic_turn_stays_steady_in_the_integration(aprilia):
    """0.5 s of Exudyn's integration from the trim at 30 m/s and roll 0.3 rad with its
    torques held: the roll moves less than 1e-8 rad (measured 5e-11)."""
    model, eq, _ = aprilia
    trim = tm.steady_turn(model, 30.0, 0.3, eq)
    try:
        out = simulate(model, trim.state, 0.5, dt=2.5e-3, output_step=0.05)
    finally:
        for name in model.inputs:
            model.inputs[name] = 0.0
    assert np.abs(out.roll - 0.3).max() < 1e-8


@pytest.mark.parametrize("speed", (10.0, 30.0, 60.0))
def test_reference_straight_design_is_stable(aprilia, speed):
    """Straight running; at 30 and 60 m/s the machine's own wobble is unstable."""
    model, eq, law = aprilia
    assert rd.design_at(model, eq, speed, law).poles().real.max() < 0.0


@pytest.mark.slow
def test_reference_turn_design_is_stable(aprilia):
    """About the steady turn at 50 m/s and roll 1 rad (the straight design's gains leave it
    unstable there: docs/rider.md)."""
    model, eq, law = aprilia
    assert rd.design_at(model, eq, 50.0, law, 1.0).poles().real.max() < 0.0


@pytest.mark.slow
def test_reference_perturbed_ride_returns_upright(aprilia):
    """30 m/s from the steady turn at roll 0.02 rad, 1.5 s: the roll of the last 0.5 s within
    a tenth of the initial."""
    model, eq, law = aprilia
    table = rd.FeedforwardTable.build(model, (25.0, 30.0, 35.0), (0.0, 0.1), eq)
    designs = tuple((rd.design_at(model, eq, v, law),) for v in (25.0, 30.0, 35.0))
    rider = rd.Rider(vehicle=model.layout.name, names=sn.sense_names(model), designs=designs,
                     table=table, speed_law=law, lateral=sn.lateral_count(model))
    man = quasi_steady_manoeuvre(straight(100.0), model.layout, 30.0)
    out = ride(model, rider, man, t_end=1.5, roll_offset=0.02, dt=2.5e-3)
    assert np.abs(out.phi[out.t >= out.t[-1] - 0.5]).max() < 2e-3


# ---------------------------------------------------------------- the reference preview

def _trajectory(d: rd.LateralDesign, n: int, seed: int = 3):
    """A reference that is the design's own linear motion under the feed-forward changes du
    and the course-rate changes dw: x(i+1) = Ad x(i) + Bd du(i) - Ed dw(i), x(0) = 0."""
    rng = np.random.default_rng(seed)
    du = np.concatenate([[0.0], np.cumsum(rng.normal(0.0, 0.5, n))])
    dw = np.concatenate([[0.0], np.cumsum(rng.normal(0.0, 1e-3, n))])
    x = np.zeros((n + 1, d.Ad.shape[0]))
    for i in range(n):
        x[i + 1] = d.Ad @ x[i] + d.Bd[:, 0] * du[i] - d.Ed[:, 0] * dw[i]
    return x, du, dw


def test_reference_that_the_model_follows_previews_no_torque(designs, model):
    """The preview acts on the reference's defect in the linear model: a reference that is
    the model's own motion under its feed-forward has none (the speed sense held)."""
    d = designs[20.0]
    n = d.reference_gains.shape[0]
    x, du, dw = _trajectory(d, n)
    speed = sn.lateral_count(model)
    y = x @ d.C.T
    y[:, speed] = 0.0
    x_back = y @ d.pinv_C.T
    assert np.abs(x_back - x).max() < 1e-9 * np.abs(x).max()  # the speed stays put
    torque = d.reference_torque(y, du, dw, speed)
    scale = np.abs(d.reference_gains).max() * np.abs(x).max()
    assert abs(torque) < 1e-9 * scale


def test_reference_course_rate_previews_as_the_path_defect(designs, model):
    """The reference's course rate changing by dw ahead gives the torque the path preview
    gives the defect -dw (two writings of the same LQ preview: reference_gains against
    the scalar preview gains)."""
    d = designs[20.0]
    n = d.preview.size
    dw = 1e-3 * np.sin(np.linspace(0.0, 3.0, n + 1))
    dw -= dw[0]
    y = np.zeros((n + 1, d.C.shape[0]))
    torque = d.reference_torque(y, np.zeros(n + 1), dw, sn.lateral_count(model))
    assert torque == pytest.approx(float(d.preview @ dw[:-1]), rel=1e-10, abs=1e-12)


def _steady_turns(d, n: int):
    """A reference of the design's own steady turns: the senses of equilibria of its linear
    model, (Ad - I) x + Bd du = Ed dw, for course rates dw changing ahead (x, du by least
    squares; the residual is returned to check the equilibria are exact)."""
    dw = 1e-3 * np.sin(np.linspace(0.0, 3.0, n + 1))
    dw -= dw[0]
    lhs = np.hstack([d.Ad - np.eye(d.Ad.shape[0]), d.Bd])
    sol = np.linalg.lstsq(lhs, np.outer(d.Ed[:, 0], dw), rcond=None)[0]
    residual = np.abs(lhs @ sol - np.outer(d.Ed[:, 0], dw)).max() / np.abs(d.Ed).max()
    return sol[:-1].T @ d.C.T, sol[-1], dw, residual


def test_preview_of_one_designs_steady_turns_is_its_lq_preview(rider, model):
    """Each step of the reference weighed by the design at its roll: on a reference of one
    design's steady turns this is that design's LQ preview of the reference's defect."""
    speed, d = RIDE_SPEEDS[0], rider.designs[0][0]
    n = d.reference_gains.shape[0]
    y, du, dw, residual = _steady_turns(d, n)
    assert residual < 1e-12
    k = sn.lateral_count(model)
    y[:, k] = 0.0
    expected = d.reference_torque(y, du, dw, k)
    got = rider.reference_torque(speed, np.full(n + 1, d.roll), y)
    assert got == pytest.approx(expected, rel=1e-9)


def test_preview_of_the_mirror_image_is_the_opposite_torque(rider, model):
    """The reference's mirror image (lateral senses and rolls negated) previews the opposite
    torque."""
    speed, d = RIDE_SPEEDS[0], rider.designs[0][0]
    n = d.reference_gains.shape[0]
    y = np.random.default_rng(3).normal(0.0, 1e-2, (n + 1, d.C.shape[0]))
    mirrored = y.copy()
    mirrored[:, :sn.lateral_count(model)] *= -1.0
    rolls = np.linspace(0.01, 0.3, n + 1)
    assert rider.reference_torque(speed, -rolls, mirrored) == pytest.approx(
        -rider.reference_torque(speed, rolls, y), rel=1e-12)


def test_path_preview_at_one_designs_rolls_is_its_preview(rider):
    """The path preview weighed by the designs at the rolls ahead, all one design's: the
    design's preview gains on the defect."""
    speed, d = RIDE_SPEEDS[0], rider.designs[0][0]
    defect = 1e-3 * np.cos(np.linspace(0.0, 2.0, d.preview.size))
    got = rider.path_torque(speed, np.zeros(d.preview.size), defect)
    assert got == pytest.approx(-float(d.preview @ defect), rel=1e-12)


def test_pitch_geometry_of_a_tilted_triangle():
    """b, h, p of a centre of mass 0.6 m ahead of the rear contact and 0.55 m off the line to
    a front contact 1.4 m away, in a frame turned and leaned arbitrarily."""
    from scipy.spatial.transform import Rotation

    turn = Rotation.from_euler("zyx", [0.7, -0.3, 0.9]).as_matrix()
    origin = np.array([3.0, -2.0, 0.4])
    rear, front, com = (origin + turn @ np.array(p) for p in
                        ([0, 0, 0], [1.4, 0, 0], [0.6, 0, 0.55]))
    assert np.allclose(pitch_geometry(com, rear, front), (0.6, 0.55, 1.4), atol=1e-14)


def test_stability_along_goes_on_from_a_hair_of_roll():
    """A sample at roll -1e-29 rad (the manoeuvre's start) is straight running: the next
    sample's steady turn does not scale it by the tangents' ratio."""
    from moto_exu.multibody.lap_stability import stability_along

    layout = motorcycle_layout(load_bike("aprilia_250_1998"))
    result = stability_along(layout, [0.0, 50.0], [0.0, 0.7], [40.0, 40.0], [-1e-29, 0.3])
    assert np.unique(result.s).size == 2


def test_weave_along_a_lap_is_the_straight_running_weave_continued():
    """At a hair of roll (0.02 rad) the weave along the lap is within 1 % of straight
    running's (the pitch-bounce mode, which gains roll in turns, is not taken for it)."""
    from moto_exu.multibody.lap_stability import stability_along

    layout = motorcycle_layout(load_bike("aprilia_250_1998"))
    r = stability_along(layout, [0.0, 50.0], [0.0, 1.0], [45.0, 45.0], [0.0, 0.02])
    weave = r.mode == r.meta["modes"].index("weave")
    f = r.frequency[weave]
    assert abs(f[1] - f[0]) < 0.01 * f[0]
