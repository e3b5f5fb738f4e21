"""Does braking change the rider's design? Quasi-steady braked turns of the multibody engine.

    python scripts/braking_probe.py gains --speed 65 --roll 0.4 --brake 300
    python scripts/braking_probe.py ride PLAN_DIR TRACK
                                  --mode base|feedforward|senses|designs|schedule [--brake 200]

A *quasi-steady braked turn* is the steady turn's motion decelerating self-similarly: the
same curvature, every velocity scaled by U(t)/U, so every coordinate's acceleration is the
steady turn's plus eps v (eps = U'/U, 1/s, an unknown in place of the drive torque); the
inputs are given (here a front brake torque). Linearised there it is a frozen-time model
(not an equilibrium: the shift along the path is not neutral). The modes of ``ride``:

- ``base``: the shipped rider;
- ``feedforward``: its feed-forward torque corrected to first order in the plan's torques
  (drive, front and rear brake, from the speed law's feed-forward at the plan's rim forces):
  the braked turns' steering-torque sensitivities on the rider's grid;
- ``senses``: the same and the reference senses corrected likewise;
- ``designs``: every design at a roll > 0 linearised about the turn braked by ``--brake``
  N m in front (the table stays the steady turns');
- ``schedule``: the package's braked designs scheduled on the front brake
  (``follow.rider_for(..., braked_designs=True)``, ``trim.braked_turn``).

Experiments on the package's internals (docs/rider.md, "Braking and the design"); not the
shipped rider.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from moto_exu import load_bike, load_track
from moto_exu.manoeuvre.result import ManoeuvreResult
from moto_exu.multibody import reference as refmod
from moto_exu.multibody import rider as rd
from moto_exu.multibody import trim
from moto_exu.multibody.engine import build
from moto_exu.multibody.equations import Equations
from moto_exu.multibody.follow import as_ridden, ride_manoeuvre, rider_for
from moto_exu.multibody.motorcycle import motorcycle_layout
from moto_exu.multibody.ride import RideFailure
from moto_exu.multibody.speed_law import SpeedLaw
from moto_exu.multibody.turn import TrimError


def _setup():
    bike = load_bike("aprilia_250_1998")
    model = build(motorcycle_layout(bike), steer_input=True, drive_input=True)
    return bike, model, Equations(model)


def _turns(model, eq, speed, roll):
    straight = trim.straight_equilibrium(model, eq, speed)
    near = []
    for r in np.linspace(0.0, roll, 4)[1:]:
        near.append(trim.steady_turn(model, speed, float(r), eq, near, straight))
    return straight, near


def gains(a) -> None:
    """The steady and the braked design at one point; the steady gains on the braked model."""
    bike, model, eq = _setup()
    ip = bike.inplane
    law = SpeedLaw.of(model.layout, ip.ctrl_kp, ip.ctrl_kd, rear_grip=ip.ctrl_rear_grip)
    straight, near = _turns(model, eq, a.speed, a.roll)
    d0 = rd.design_at(model, eq, a.speed, law, a.roll, near=near[:-1], straight=straight)
    braked = trim.braked_turn(model, near[-1], a.brake, eq, straight)
    print(f"braked turn: residual {braked.residual:.1e}, deceleration "
          f"{braked.deceleration:.2f} m/s^2, steering torque {braked.steer_torque:.2f} N m "
          f"(steady {near[-1].steer_torque:.2f})")
    d1 = rd.design_at(model, eq, a.speed, law, a.roll, straight=straight, turn=braked)
    print(f"{'sense':24s} {'steady':>10s} {'braked':>10s}")
    for name, g0, g1 in zip(d0.names[:8], d0.gains, d1.gains, strict=False):
        print(f"{name:24s} {g0:10.4g} {g1:10.4g}")
    for label, d in (("steady", d0), ("braked", d1)):
        ev = np.linalg.eigvals(d.A_open)
        print(f"open loop, {label}: least stable {ev[np.argmax(ev.real)]:.3f} 1/s")
    K = (d0.gains @ d1.C)[None, :]  # the steady gains on the senses, in d1's state basis
    print("steady gains on the braked model: closed loop's largest |eigenvalue| "
          f"{np.abs(np.linalg.eigvals(d1.Ad - d1.Bd @ K)).max():.4f} (discrete, > 1 unstable)")


def _sensitivity_tables(model, eq, rider, step=20.0):
    """d(steering torque)/dT and d(senses)/dT on the rider's table grid, per input (N m)."""
    t = rider.table
    out = []
    for k in range(3):
        dtau = np.zeros((t.speeds.size, t.rolls.size))
        dsen = np.zeros(t.senses.shape)
        for i, speed in enumerate(t.speeds):
            straight = trim.straight_equilibrium(model, eq, float(speed))
            near = []
            for j, roll in enumerate(t.rolls):
                steady = trim.steady_turn(model, float(speed), float(roll), eq, near, straight)
                near.append(steady)
                drive, front, rear = (steady.drive_torque + step * (k == 0), step * (k == 1),
                                      step * (k == 2))
                try:
                    braked = trim.braked_turn(model, steady, front, eq, straight, drive=drive,
                                              brake_rear=rear)
                except TrimError as exc:
                    raise SystemExit(str(exc)) from None
                dtau[i, j] = (braked.steer_torque - steady.steer_torque) / step
                dsen[i, j] = (braked.senses - steady.senses) / step
        table = rd.FeedforwardTable(t.speeds, t.rolls, dtau, 0 * dtau, 0 * dtau, dsen,
                                    t.lateral)
        out.append(table.splines())
    return out


def _corrected_reference(tables, with_senses: bool):
    """Reference.of with the feed-forward (and senses) corrected for the plan's torques."""
    real = refmod.Reference.of.__func__

    def of(cls, man, rider, spin_inertia=(0.0, 0.0), radii=(1.0, 1.0)):
        ref = real(cls, man, rider, spin_inertia, radii)
        law = rider.speed_law
        plan = np.array([law.torques(bf, br, 0.0, 0.0, u, u, p, None)
                         for bf, br, u, p in zip(ref.Bf, ref.Br, ref.u, ref.phi, strict=True)])
        plan[:, 0] -= rider.table.splines()["drive_torque"].ev(ref.u, ref.phi)
        tau = ref.steer_torque + sum(tables[k]["steer_torque"].ev(ref.u, ref.phi) * plan[:, k]
                                     for k in range(3))
        senses = ref.senses.copy()
        for m, name in enumerate(ref.names if with_senses else ()):
            if name not in ("roll_rate", "steer_rate"):
                senses[:, m] += sum(tables[k][m].ev(ref.u, ref.phi) * plan[:, k]
                                    for k in range(3))
        return dataclasses.replace(ref, steer_torque=tau, senses=senses)
    return classmethod(of)


def _braked_designs(brake: float):
    """rider.design_at with every design at a roll > 0 about the turn braked by ``brake``."""
    real = rd.design_at

    def design_at(model, eq, speed, law, roll=0.0, weights=None, dt=rd.RIDER_DT,
                  near=(), straight=None):
        weights = weights or rd.Weights()
        if roll == 0.0:
            return real(model, eq, speed, law, roll, weights, dt, near, straight)
        steady = trim.steady_turn(model, speed, roll, eq, near, straight)
        try:
            braked = trim.braked_turn(model, steady, brake, eq, straight)
        except TrimError:  # (the largest rolls at high speed): the steady one
            return real(model, eq, speed, law, roll, weights, dt, near, straight)
        d = real(model, eq, speed, law, roll, weights, dt, near, straight, braked)
        model.inputs["brake_front"] = 0.0
        return dataclasses.replace(d, trim=steady)
    return design_at


def ride(a) -> None:
    """Ride a saved plan with the rider of ``--mode``; print the summary."""
    bike, model, eq = _setup()
    man = ManoeuvreResult.load(a.plan)
    if a.mode == "designs":
        rd.design_at = _braked_designs(a.brake)
    clock = time.process_time()
    rider = rider_for(model, bike, as_ridden(man), braked_designs=a.mode == "schedule")
    print(f"rider: {time.process_time() - clock:.0f} s CPU", flush=True)
    if a.mode in ("feedforward", "senses"):
        tables = _sensitivity_tables(model, eq, rider)
        refmod.Reference.of = _corrected_reference(tables, a.mode == "senses")
    try:
        res = ride_manoeuvre(man, bike, load_track(a.track), rider=rider)
    except RideFailure as exc:
        raise SystemExit(f"ride failed: {exc}") from None
    s, dev = res.s, np.abs(res.deviation)
    first = s < s[0] + 150.0
    print(res.summary())
    print(f"largest |deviation| {dev.max():.3f} m at s = {s[np.argmax(dev)]:.0f} m; in the "
          f"first 150 m {dev[first].max():.3f} m")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("gains")
    g.add_argument("--speed", type=float, default=65.0)
    g.add_argument("--roll", type=float, default=0.4)
    g.add_argument("--brake", type=float, default=300.0)
    r = sub.add_parser("ride")
    r.add_argument("plan")
    r.add_argument("track")
    r.add_argument("--mode", default="base", choices=("base", "feedforward", "senses",
                                                      "designs", "schedule"))
    r.add_argument("--brake", type=float, default=200.0)
    a = ap.parse_args()
    {"gains": gains, "ride": ride}[a.cmd](a)


if __name__ == "__main__":
    main()
