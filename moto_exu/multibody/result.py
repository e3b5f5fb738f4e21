"""The multibody results as plain data: the stability result (eigenvalues, names and mode
shapes over speed, :func:`moto_exu.multibody.stability.root_locus`) and the ride result (a
virtual rider's ride along a manoeuvre, :func:`moto_exu.multibody.ride.ride`).

Read by the views (the root-locus figure, docs/channels.md) and scripts without the engine;
CSV (units in the header) plus JSON, like the project's other results
(:class:`moto_exu.columns.ColumnResult`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from moto_exu.columns import ColumnResult


class StabilityResult(ColumnResult):
    """Eigenvalues over speed: one row per mode and speed; mode names in ``meta["modes"]``.

    The shape columns: each coordinate's amplitude in the mode, scaled so that the larger of
    roll and steer is 1, and its phase relative to the roll (positive leads).
    """

    COLUMNS = {"speed": "m/s", "mode": "index into meta.modes", "real": "1/s",
               "imag": "rad/s", "frequency": "Hz", "damping_ratio": "1",
               "roll_amplitude": "rad per unit", "steer_amplitude": "rad per unit",
               "yaw_amplitude": "rad per unit", "lateral_amplitude": "m per unit",
               "steer_phase": "rad", "yaw_phase": "rad", "lateral_phase": "rad"}
    CSV_NAME = "eigenvalues.csv"
    JSON_NAME = "eigenvalues.json"

    def mode_names(self) -> list[str]:
        """Mode names, in the order of the ``mode`` column's indices."""
        return list(self.meta["modes"])


class LapStabilityResult(ColumnResult):
    """Weave and wobble along a lap: one row per sample and mode (the least damped of that
    name), at the sample's arc length, time, speed and roll; mode names in ``meta["modes"]``
    (:func:`moto_exu.multibody.lap_stability.stability_along`)."""

    COLUMNS = {"s": "m", "t": "s", "speed": "m/s", "roll": "rad",
               "mode": "index into meta.modes", "real": "1/s", "imag": "rad/s",
               "frequency": "Hz", "damping_ratio": "1"}
    CSV_NAME = "lap_stability.csv"
    JSON_NAME = "lap_stability.json"


# the ride's channels, units: docs/channels.md
COLUMNS = {
    "t": "s", "s": "m", "x": "m", "y": "m", "n": "m", "u": "m/s", "phi": "rad",
    "steer": "rad", "steer_torque": "N m", "drive_torque": "N m", "brake_front": "N m",
    "brake_rear": "N m", "deviation": "m", "course_error": "rad", "roll_error": "rad",
    "speed_error": "m/s", "lag": "m", "u_ref": "m/s", "phi_ref": "rad", "psi": "rad",
    "r": "rad/s", "pitch": "rad", "Ff": "N", "Fr": "N",
    "Nf": "N", "Nr": "N", "Sf": "N", "Sr": "N",  # elastic tyres only (NaN on rigid contacts)
    "stroke_f": "m", "stroke_r": "m",  # NaN without the suspension
    "torque_ff": "N m", "torque_feedback": "N m", "torque_preview": "N m",  # steer_torque's
}


@dataclass(eq=False)
class RideResult(ColumnResult):
    """A ride sampled every rider sample: time ``t``; ``s`` the track's arc length of the
    manoeuvre's path point nearest the machine; ``x``, ``y`` the whole centre of mass's
    ground point (ISO); ``n`` its offset from the track's centre line (> 0 right, as the
    manoeuvre's); ``u`` its forward speed; ``phi`` the rear frame's roll, ``steer`` the
    steering joint's angle (SAE, > 0 right); the rider's torques (``brake_*`` demands >= 0);
    ``deviation`` the lateral offset from the manoeuvre's path (> 0 right), ``course_error``
    the ground velocity's angle right of the path, ``roll_error`` phi - phi_ref,
    ``speed_error`` u_ref(t) - u, ``lag`` the distance behind the manoeuvre along its path;
    on elastic tyres the radial loads ``Nf``, ``Nr``."""

    COLUMNS = COLUMNS
    CSV_NAME, JSON_NAME = "ride.csv", "ride.json"
    # every body's pose and each wheel's contact at the samples (a
    # moto_exu.multibody.simulate.Poses, for a recording; not saved); None when loaded
    poses: object = field(default=None, repr=False)

    def summary(self) -> dict[str, float]:
        """Largest |deviation| (m), RMS roll error (rad), RMS speed error (m/s), largest and
        RMS |steer_torque| (N m), and the time error (s): how much later than the manoeuvre
        the machine reaches the manoeuvre's place at the last sample, its lag over its
        speed there (> 0 behind; NaN without a ``lag`` column)."""
        def rms(a):
            return float(np.sqrt(np.mean(np.square(a))))
        return {"max_deviation": float(np.abs(self.deviation).max()),
                "rms_roll_error": rms(self.roll_error), "rms_speed_error": rms(self.speed_error),
                "max_steer_torque": float(np.abs(self.steer_torque).max()),
                "rms_steer_torque": rms(self.steer_torque),
                "time_error": (float(self.lag[-1] / self.u[-1]) if "lag" in self.arrays
                               else float("nan"))}
