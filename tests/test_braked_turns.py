"""Quasi-steady braked turns of the reference motorcycle and the rider's braked designs.

A braked turn (``trim.braked_turn``) is a steady turn's motion decelerating self-similarly
under a front brake torque (docs/rider.md, "Braking and the design"). Checks: Newton's law
for the whole vehicle with the wheels' spin inertias (straight running, the brake's lever the
loaded front axle height, the rolling radii from the spins); the steering torque odd in roll;
the rider's schedule between its unbraked and braked designs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from moto_exu.multibody import rider as rd
from moto_exu.multibody import trim as tm
from moto_exu.multibody.follow import hardest_front_brake
from moto_exu.multibody.senses import WHEELS
from moto_exu.params.motorcycle import load_bike

SPEED = 40.0  # m/s
BRAKE = 200.0  # N m


@pytest.fixture(scope="module")
def straight_braking(aprilia):
    """Straight running at 40 m/s, coasting and braked by 200 N m in front."""
    model, eq, _ = aprilia
    straight = tm.straight_equilibrium(model, eq, SPEED)
    turn = tm.steady_turn(model, SPEED, 0.0, eq, (), straight)
    coast = tm.braked_turn(model, turn, 0.0, eq, straight)
    braked = tm.braked_turn(model, turn, BRAKE, eq, straight)
    return turn, coast, braked


def _axle_height(model, state, wheel: str) -> float:
    ref = np.asarray(model.mbs.GetNodeParameter(model.nodes[wheel], "referenceCoordinates"))
    return float(ref[0] + state.q[model.coordinates(wheel)[0]])


def _effective_mass(model, turn) -> float:
    """m + sum I / r^2 over the wheels, r = U / spin (the rolling radius, kg)."""
    layout = model.layout
    mass = layout.mass()
    for name, wheel in zip(WHEELS, (layout.rear_wheel, layout.front_wheel), strict=True):
        radius = turn.speed / abs(turn.state.v[model.coordinates(name)[5]])
        mass += wheel.body.inertia[1][1] / radius ** 2
    return mass


def test_coasting_decelerates_by_the_resistances(aprilia, straight_braking):
    """Drive off: (m + sum I/r^2) a = T_drive / h_rear, the resistances the steady drive
    torque held (h_rear: the loaded rear axle height, the drive's lever); within 0.5 % (the
    rolling resistance moves with the load transfer; measured 0.06 %)."""
    model, _, _ = aprilia
    turn, coast, _ = straight_braking
    expected = turn.drive_torque / _axle_height(model, turn.state, "rear_wheel") \
        / _effective_mass(model, turn)
    assert coast.deceleration == pytest.approx(expected, rel=5e-3)


def test_braking_decelerates_by_the_brake_over_its_lever(aprilia, straight_braking):
    """(m + sum I/r^2) da = dT_brake / h_front (the loaded front axle height in the braked
    turn); within 0.5 % (measured 0.15 %)."""
    model, _, _ = aprilia
    turn, coast, braked = straight_braking
    slope = (braked.deceleration - coast.deceleration) / BRAKE
    expected = 1.0 / (_axle_height(model, braked.state, "front_wheel")
                      * _effective_mass(model, turn))
    assert slope == pytest.approx(expected, rel=5e-3)


def test_braked_straight_running_needs_no_steering_torque(straight_braking):
    """Symmetric: braking straight asks for no steering torque."""
    assert abs(straight_braking[2].steer_torque) < 1e-9


@pytest.mark.slow
def test_braked_turn_steering_torque_is_odd_in_roll(aprilia):
    model, eq, _ = aprilia
    right, left = (tm.braked_turn(model, tm.steady_turn(model, SPEED, phi, eq), BRAKE, eq)
                   for phi in (0.3, -0.3))
    assert abs(right.steer_torque + left.steer_torque) < 1e-8


def test_braked_level_follows_the_friction_circle(aprilia):
    """Full at zero roll, zero where tan(roll) reaches the adherence fa = 1.3."""
    layout = aprilia[0].layout
    fa = layout.front_wheel.elastic.fa
    levels = [rd.braked_level(layout, BRAKE, phi) for phi in (0.0, 0.5, math.atan(fa), 1.2)]
    expected = [BRAKE, BRAKE * math.sqrt(fa ** 2 - math.tan(0.5) ** 2) / fa, 0.0, 0.0]
    assert levels == pytest.approx(expected, abs=1e-9)


@pytest.fixture(scope="module")
def braked_rider(aprilia):
    """A rider on two speeds at zero roll with braked designs at 200 N m."""
    model, eq, law = aprilia
    ip = load_bike("aprilia_250_1998").inplane
    return rd.design_rider(model, (35.0, 40.0), (0.0, 0.1), kp=ip.ctrl_kp, kd=ip.ctrl_kd,
                           rear_grip=ip.ctrl_rear_grip, eq=eq, brake_front=BRAKE)


def _ladder(rider):
    """At 40 m/s and roll 0: the unbraked design and those braked by half and all of 200 N m."""
    return rider.designs[1][0], rider.braked[0][1][0], rider.braked[1][1][0]


def test_braked_designs_brake_by_their_levels(braked_rider):
    assert [d.brake_front for d in _ladder(braked_rider)] == [0.0, 0.5 * BRAKE, BRAKE]


def test_braked_design_is_stable_on_its_braked_model(braked_rider):
    assert _ladder(braked_rider)[2].poles().real.max() < 0.0


def test_a_brake_between_two_levels_takes_their_mean(braked_rider):
    """Between a point's unbraked (0 N m) and half-braked design the gains are linear in the
    front brake torque applied."""
    unbraked, half, _ = _ladder(braked_rider)
    assert np.allclose(braked_rider.gains(40.0, 0.0, 0.25 * BRAKE),
                       0.5 * (unbraked.gains + half.gains), rtol=1e-12, atol=1e-12)


def test_braking_harder_than_the_designs_holds_the_hardest(braked_rider):
    assert np.array_equal(braked_rider.gains(40.0, 0.0, 3.0 * BRAKE),
                          _ladder(braked_rider)[2].gains)


def test_braking_changes_the_gains(braked_rider):
    """The braked design is not the unbraked one (the front load, the fork's dive)."""
    unbraked, _, braked = _ladder(braked_rider)
    assert np.abs(braked.gains - unbraked.gains).max() > 0.01 * np.abs(unbraked.gains).max()


class _Plan:
    """Rim forces (N) of a manoeuvre at its speeds (m/s) and rolls (rad)."""

    def __init__(self, Bf, Br, u, phi):
        self.Bf, self.Br, self.u, self.phi = (np.asarray(a, float) for a in (Bf, Br, u, phi))


def test_hardest_front_brake_is_the_speed_laws_largest(aprilia):
    """The braked designs' level: the largest front brake torque of the speed law's
    feed-forward over the plan's samples (here the hardest of three)."""
    _, _, law = aprilia
    plan = _Plan([-100.0, -900.0, -400.0], [-50.0, -300.0, 100.0], [50.0] * 3, [0.1] * 3)
    each = [law.torques(bf, br, 0.0, 0.0, 50.0, 50.0, 0.1)[1] for bf, br in
            zip(plan.Bf, plan.Br, strict=True)]
    assert hardest_front_brake(law, plan) == max(each) > 0.0


@pytest.mark.slow
def test_braked_turn_from_a_neighbour_is_the_one_from_the_steady_turn(aprilia):
    """The same braked turn (65 m/s, 0.4 rad, 300 N m) from the steady turn and from the
    braked turn at 0.2 rad re-leaned: the solution, not the start."""
    model, eq, _ = aprilia
    straight = tm.straight_equilibrium(model, eq, 65.0)
    low = tm.steady_turn(model, 65.0, 0.2, eq, (), straight)
    high = tm.steady_turn(model, 65.0, 0.4, eq, (low,), straight)
    neighbour = tm.braked_turn(model, low, 300.0, eq, straight)
    direct = tm.braked_turn(model, high, 300.0, eq, straight)
    from_neighbour = tm.braked_turn(model, high, 300.0, eq, straight, neighbour)
    assert from_neighbour.steer_torque == pytest.approx(direct.steer_torque, abs=1e-7)


def test_no_braking_leaves_the_operating_point(braked_rider):
    assert braked_rider.braking_offset(40.0, 0.0, 0.0) == (0.0, None)


def test_braking_straight_dives_the_front(braked_rider):
    """The braked designs' operating point at the hardest brake, less straight running: the
    front frame (steering head, stanchions) lower (the dive; 26.5 mm at 200 N m)."""
    _, senses = braked_rider.braking_offset(40.0, 0.0, BRAKE)
    assert senses[braked_rider.names.index("height_front_frame")] < -1e-3


def test_braking_straight_asks_no_lateral_offset(braked_rider):
    """Symmetric: the lateral senses and the torque of the braked straight running are the
    straight running's."""
    torque, senses = braked_rider.braking_offset(40.0, 0.0, BRAKE)
    assert max(abs(torque), np.abs(senses[:braked_rider.lateral]).max()) < 1e-9


@pytest.fixture(scope="module")
def hard_braking(aprilia):
    """60 m/s, roll 0.6 rad: the steady turn and its straight running."""
    model, eq, _ = aprilia
    straight = tm.straight_equilibrium(model, eq, 60.0)
    return tm.steady_turn(model, 60.0, 0.6, eq, (), straight), straight


@pytest.mark.slow
def test_hard_braking_tops_out_the_rear_shock(aprilia, hard_braking):
    """441 N m of front brake at 60 m/s and 0.6 rad (12 m/s^2): the rear axle at full
    extension (measured stroke -0.6 mm), on its stop."""
    model, eq, _ = aprilia
    turn, straight = hard_braking
    braked = tm.braked_turn(model, turn, 441.0, eq, straight)
    assert not tm.off_the_stops(model, braked.state)


@pytest.mark.slow
def test_a_braked_design_stays_off_the_stops(aprilia, hard_braking):
    """The design's level there (519 N m on the friction circle: 441 N m) tops the rear out,
    so the design brakes by half of it (the rear stroke then 4 mm)."""
    model, eq, law = aprilia
    turn, straight = hard_braking
    level = rd.braked_level(model.layout, 519.0, 0.6)
    d = rd._braked_design(model, eq, 60.0, law, 0.6, 519.0, rd.Weights(), rd.RIDER_DT,
                          straight, {(60.0, 0.6): turn})
    assert d.brake_front == pytest.approx(0.5 * level, rel=1e-12)
