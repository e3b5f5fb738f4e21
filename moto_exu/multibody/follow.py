"""A motorcycle file's full multibody model rides an optimal manoeuvre with the virtual rider:
the rider designed for the manoeuvre's speeds and rolls, the ride, and the stability along it.

The rider's grid covers the manoeuvre's speed range (every :data:`SPEED_STEP` m/s, one step
beyond each end) and its rolls from zero to one step beyond the largest (every
:data:`ROLL_STEP` rad, the designs and the feed-forward table on the same points: the table's
bicubic splines through 0.2 rad steps differ from those through 0.1 rad steps by at most
0.015 N m of steering torque and 0.4 % of curvature on the reference motorcycle,
docs/rider.md). Everything else is the rider's own design rule (moto_exu.multibody.rider).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from moto_exu.multibody import lap_stability
from moto_exu.multibody.engine import build
from moto_exu.multibody.equations import Equations
from moto_exu.multibody.motorcycle import motorcycle_layout
from moto_exu.multibody.result import LapStabilityResult, RideResult
from moto_exu.multibody.ride import ride
from moto_exu.multibody.rider import Rider, design_rider
from moto_exu.multibody.speed_law import SpeedLaw
from moto_exu.multibody.trim import turn_kind

SPEED_STEP = 5.0  # m/s, the rider's design speeds
ROLL_STEP = 0.2  # rad, the rider's design rolls and the feed-forward table's
STABILITY_STEP = 50.0  # m, arc length between the samples of the stability along the ride
STEADY_TIME = 0.2  # s: a periodic lap's ride starts where |phi'| + STEADY_TIME |phi''| is least

Progress = Callable[[str], None]


def as_ridden(manoeuvre):
    """The manoeuvre as the rider rides it: a periodic lap (its settings' mode "lap") once
    around from its sample nearest a steady turn, the least |phi'| + STEADY_TIME |phi''|
    (the ride starts from a steady turn; the lap's own start may be in the middle of a roll
    reversal), :meth:`ManoeuvreResult.periodic_from`; any other manoeuvre as it is."""
    meta = getattr(manoeuvre, "meta", {})
    if meta.get("settings", {}).get("mode") != "lap" or "started_at_s" in meta:
        return manoeuvre
    steadiness = (np.abs(manoeuvre.omega) + STEADY_TIME * np.abs(manoeuvre.domega))[:-1]
    return manoeuvre.periodic_from(int(np.argmin(steadiness)))


def rider_grid(manoeuvre, t_end: float | None = None, *others
               ) -> tuple[np.ndarray, np.ndarray]:
    """(speeds m/s, rolls rad) of the rider's designs for a manoeuvre's ``u`` and ``phi``
    (over its first ``t_end`` s and one more second, when given) and for the whole of any
    ``others``: one grid for every manoeuvre the rider rides."""
    u, phi = [], []
    for k, man in enumerate((manoeuvre, *others)):
        t = np.asarray(man.t, dtype=float)
        keep = t - t[0] <= (np.inf if t_end is None or k else t_end + 1.0)
        u.append(np.asarray(man.u)[keep])
        phi.append(np.asarray(man.phi)[keep])
    u, phi = np.concatenate(u), np.concatenate(phi)
    lo = SPEED_STEP * math.floor(float(np.min(u)) / SPEED_STEP)
    hi = SPEED_STEP * math.ceil(float(np.max(u)) / SPEED_STEP)
    lo = max(lo, SPEED_STEP)
    hi = max(hi, lo + SPEED_STEP)  # two speeds at least: the table's splines need them
    speeds = np.arange(lo, hi + 0.5 * SPEED_STEP, SPEED_STEP)
    top = ROLL_STEP * (math.floor(float(np.max(np.abs(phi))) / ROLL_STEP) + 1)
    return speeds, np.arange(0.0, top + 0.5 * ROLL_STEP, ROLL_STEP)


def rider_for(model, bike, manoeuvre, progress: Progress | None = None,
              t_end: float | None = None, others=(), braked_designs: bool = False) -> Rider:
    """The virtual rider of ``model`` (built with steer and drive inputs) for a manoeuvre
    (its first ``t_end`` s) and the whole of any ``others``, with the motorcycle file's
    speed-loop gains (``inplane.ctrl_kp``, ``ctrl_kd``, ``ctrl_rear_grip``);
    ``braked_designs``: also designs about braked turns up to the manoeuvres' hardest front
    braking (elastic tyres; measured, not the default: docs/rider.md)."""
    speeds, rolls = rider_grid(manoeuvre, t_end, *others)
    ip = bike.inplane
    clock = time.process_time()
    law = SpeedLaw.of(model.layout, ip.ctrl_kp, ip.ctrl_kd, rear_grip=ip.ctrl_rear_grip)
    brake = hardest_front_brake(law, manoeuvre, *others) \
        if braked_designs and turn_kind(model) == "elastic" else 0.0
    rider = design_rider(model, speeds, rolls, kp=ip.ctrl_kp, kd=ip.ctrl_kd,
                         design_rolls=rolls, rear_grip=ip.ctrl_rear_grip, eq=Equations(model),
                         brake_front=brake)
    if progress is not None:
        braked = [d for level in rider.braked for row in level for d in row if d is not None]
        extra = f", {len(braked)} designs braked (up to {brake:.0f} N m)" if braked else ""
        progress(f"rider: {speeds.size} speeds {speeds[0]:g}-{speeds[-1]:g} m/s x "
                 f"{rolls.size} rolls to {rolls[-1]:.1f} rad{extra} "
                 f"({time.process_time() - clock:.0f} s CPU)")
    return rider


def hardest_front_brake(law: SpeedLaw, *manoeuvres) -> float:
    """The largest front brake torque (N m) the speed law's feed-forward gives for the
    manoeuvres' rim forces (``Bf``, ``Br``; no tracking errors), at their speeds and rolls:
    the braked designs' level (docs/rider.md)."""
    return max((law.torques(bf, br, 0.0, 0.0, u, u, p)[1]
                for man in manoeuvres
                for bf, br, u, p in zip(man.Bf, man.Br, man.u, man.phi, strict=True)),
               default=0.0)


def ride_manoeuvre(manoeuvre, bike, track=None, *, t_end: float | None = None,
                   progress: Progress | None = None, rider: Rider | None = None
                   ) -> RideResult:
    """The ride of ``bike``'s full multibody model (its ``[multibody]`` section) along
    ``manoeuvre`` (a ManoeuvreResult; a periodic lap :func:`as_ridden`) with the virtual
    rider designed for it (or ``rider``, :func:`rider_for` the same motorcycle); ``track``:
    the offsets from its centre line and its borders. Raises RideFailure (capsize, off the
    road, a failed step) with the time, place and roll."""
    manoeuvre = as_ridden(manoeuvre)
    start = getattr(manoeuvre, "meta", {}).get("started_at_s")
    if progress is not None and start is not None:
        progress(f"periodic lap: ridden once around from s = {start:.0f} m (the sample "
                 "nearest a steady turn)")
    model = build(motorcycle_layout(bike), steer_input=True, drive_input=True)
    if rider is None:
        rider = rider_for(model, bike, manoeuvre, progress, t_end)
    result = ride(model, rider, manoeuvre, track=track, t_end=t_end)
    result.meta["rider_grid"] = {"speeds": rider.speeds.tolist(),
                                 "rolls": rider.rolls.tolist()}
    if start is not None:
        result.meta["started_at_s"] = start
    if progress is not None:
        s = result.summary()
        progress(f"ride: {result.meta['t_end']:.2f} s in {result.meta['cpu_s']:.0f} s CPU; "
                 f"largest deviation {s['max_deviation']:.2f} m, RMS roll error "
                 f"{s['rms_roll_error']:.3f} rad, largest steering torque "
                 f"{s['max_steer_torque']:.0f} N m")
    return result


def stability_along_ride(bike, result: RideResult, step: float = STABILITY_STEP,
                         progress: Progress | None = None) -> LapStabilityResult:
    """Weave and wobble at the ride's speed and roll every ``step`` m of its arc length
    (moto_exu.multibody.lap_stability)."""
    k = lap_stability.samples(result.s, step)

    def report(done, total, s):
        if progress is not None and (done == total or done % 5 == 0):
            progress(f"stability along the ride: {done}/{total} (s = {s:.0f} m)")

    return lap_stability.stability_along(motorcycle_layout(bike), result.s[k], result.t[k],
                                         result.u[k], result.phi[k], progress=report)
