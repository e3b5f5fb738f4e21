"""Every output channel with unit, sign convention and meaning: docs/channels.md is generated
from here (``python -m moto_exu.viz.channels > docs/channels.md``) and a test keeps the two
equal. Units come from the results' own column declarations (``COLUMNS`` of
``manoeuvre.result`` and ``inplane.result``); this module adds sign and meaning, and a test
fails if a column is declared without a description or described without a declaration.
"""

from __future__ import annotations

from moto_exu.inplane.result import COLUMNS as INPLANE_COLUMNS
from moto_exu.manoeuvre.result import COLUMNS as MANOEUVRE_COLUMNS
from moto_exu.multibody.result import RideResult, StabilityResult
from moto_exu.telemetry import CHANNELS as LOG_CHANNELS

MANOEUVRE = {  # column -> (sign convention, meaning)
    "s": ("", "arc length along the track's reference line"),
    "t": ("", "time since the start"),
    "x": ("ISO, east", "position of the CoM's ground point"),
    "y": ("ISO, north", "position of the CoM's ground point"),
    "psi": ("ISO, counter-clockwise from east", "heading of the motorcycle"),
    "n": ("SAE, > 0 right of the reference line", "lateral offset from the reference line"),
    "alpha": ("SAE, > 0 heading right of the road", "heading relative to the road tangent"),
    "u": ("> 0 forward", "forward speed"),
    "v": ("SAE, > 0 right", "lateral speed of the CoM's ground point"),
    "r": ("SAE, > 0 turning right", "yaw rate"),
    "phi": ("SAE, > 0 leaning right", "roll angle"),
    "omega": ("SAE, > 0 rolling right", "roll rate phi'"),
    "delta": ("SAE, > 0 steering right", "kinematic steering angle in the road plane"),
    "steer": ("SAE, > 0 steering right", "handlebar angle about the steering axis (the "
              "paper's Fig. 6)"),
    "Ff": ("SAE, > 0 pushing right", "front tyre lateral force, in the wheel's frame"),
    "Fr": ("SAE, > 0 pushing right", "rear tyre lateral force"),
    "Bf": ("> 0 driving", "front rim force: wheel torque over rolling radius (brake < 0)"),
    "Br": ("> 0 driving", "rear rim force: wheel torque over rolling radius"),
    "Sf": ("> 0 driving", "front ground longitudinal force: Bf less the wheel's spin-up"),
    "Sr": ("> 0 driving", "rear ground longitudinal force: Br less the wheel's spin-up"),
    "Nf": ("> 0 pressing", "front tyre load"),
    "Nr": ("> 0 pressing", "rear tyre load"),
    "ax": ("> 0 forward", "longitudinal acceleration of the CoM"),
    "ay": ("SAE, > 0 right", "lateral acceleration of the CoM"),
    "jFf": ("as Ff", "rate of the front lateral force dFf/dt"),
    "jBf": ("as Bf", "rate of the front rim force (rider's control)"),
    "jBr": ("as Br", "rate of the rear rim force (rider's control)"),
    "jdelta": ("as delta", "steering rate d(delta)/dt (rider's control)"),
    "du": ("> 0 speeding up", "u'"),
    "dv": ("as v", "v'"),
    "dr": ("as r", "r'"),
    "domega": ("as omega", "roll acceleration phi''"),
    "zeta": ("> 0 extended", "the body's heave on its suspensions and tyres, 0 at the load m g"),
    "zeta_dot": ("> 0 extending", "heave rate"),
    "kappa": ("ISO, > 0 turning left", "curvature of the reference line"),
    "w_left": ("", "distance from the reference line to the left border"),
    "w_right": ("", "distance from the reference line to the right border"),
    "slope": ("> 0 uphill", "road slope: the tangent's angle above the horizontal (0 in 2D)"),
    "bank": ("SAE, > 0 right edge lower", "road bank: the cross slope (0 on 2D tracks)"),
    "kappa_n": ("> 0 in a dip", "road's normal curvature along its tangent (0 on 2D tracks)"),
    "z": ("", "elevation of the reference line (0 on 2D tracks)"),
}

INPLANE = {
    "t": ("", "time (the manoeuvre's)"),
    "s": ("", "arc length covered (the manoeuvre's)"),
    "stroke_f": ("> 0 compressed", "fork stroke from full extension"),
    "stroke_r": ("> 0 compressed", "rear wheel travel (axle arc) from full extension"),
    "arm_angle": ("> 0 pivot above the axle", "swingarm angle above the ground"),
    "pitch": ("> 0 nose up", "frame angle theta2, 0 at the static design ride"),
    "Nf": ("> 0 pressing", "front tyre load"),
    "Nr": ("> 0 pressing", "rear tyre load"),
    "Sf": ("> 0 driving", "front ground longitudinal force"),
    "Sr": ("> 0 driving", "rear ground longitudinal force"),
    "Tc": (">= 0", "chain tension (the controller's drive)"),
    "MFf": (">= 0", "front brake couple applied to the wheel, opposing its spin"),
    "MFr": (">= 0", "rear brake couple applied to the wheel, opposing its spin"),
    "u": ("> 0 forward", "tracked speed (forward velocity of the swingarm pivot)"),
    "u_target": ("> 0 forward", "the manoeuvre's speed the controller tracks"),
    "g_star": ("> 0 down", "apparent gravity g*(t) of the leaning plane"),
    "constraint_error": ("", "largest constraint residual (m^2, m or 1)"),
    "x1": ("> 0 forward", "rear wheel centre, from the target position x_ref(t)"),
    "y1": ("> 0 up", "rear wheel centre above the ground"),
    "theta1": ("counter-clockwise", "rear wheel spin angle"),
    "x2": ("> 0 forward", "swingarm pivot, from the target position x_ref(t)"),
    "y2": ("> 0 up", "swingarm pivot above the ground"),
    "c2": ("", "cosine of the frame angle"),
    "s2": ("", "sine of the frame angle"),
    "x4": ("> 0 forward", "front wheel centre, from the target position x_ref(t)"),
    "y4": ("> 0 up", "front wheel centre above the ground"),
    "theta4": ("counter-clockwise", "front wheel spin angle"),
}


STABILITY = {
    "speed": ("> 0 forward", "forward speed of the straight run or steady turn"),
    "mode": ("", "the mode's name, as an index into eigenvalues.json's `modes`"),
    "real": ("< 0 decaying", "real part of the eigenvalue"),
    "imag": (">= 0", "imaginary part (one row per complex pair, its upper member)"),
    "frequency": (">= 0", "damped natural frequency imag / (2 pi)"),
    "damping_ratio": ("< 0 unstable", "-real / |eigenvalue|"),
    "roll_amplitude": ("", "roll in the mode shape (the larger of roll and steer is 1)"),
    "steer_amplitude": ("", "steer angle about the steering axis in the mode shape"),
    "yaw_amplitude": ("", "heading of the rear frame in the mode shape"),
    "lateral_amplitude": ("", "lateral position of the rear contact in the mode shape"),
    "steer_phase": ("> 0 leads the roll", "phase of the steer relative to the roll"),
    "yaw_phase": ("> 0 leads the roll", "phase of the yaw relative to the roll"),
    "lateral_phase": ("> 0 leads the roll", "phase of the lateral position relative to roll"),
}


RIDE = {
    "t": ("", "time since the start of the ride"),
    "s": ("", "arc length of the manoeuvre's path point nearest the machine (a periodic "
               "lap, ridden once around from its steadiest sample, runs on past the lap's "
               "length)"),
    "x": ("ISO, east", "ground point of the whole centre of mass"),
    "y": ("ISO, north", "ground point of the whole centre of mass"),
    "n": ("SAE, > 0 right of the reference line", "offset from the track's centre line"),
    "u": ("> 0 forward", "forward speed of the whole centre of mass"),
    "phi": ("SAE, > 0 leaning right", "roll of the rear frame"),
    "steer": ("SAE, > 0 steering right", "steering joint's angle (handlebar)"),
    "steer_torque": ("SAE, > 0 steering right", "the rider's steering torque"),
    "drive_torque": ("> 0 driving", "drive torque at the rear wheel (through the chain)"),
    "brake_front": (">= 0", "front brake demand: the couple opposing the wheel's spin"),
    "brake_rear": (">= 0", "rear brake demand: the couple opposing the wheel's spin"),
    "deviation": ("SAE, > 0 right", "lateral offset from the manoeuvre's path"),
    "course_error": ("SAE, > 0 right", "ground velocity's angle from the path's tangent"),
    "roll_error": ("as phi", "phi - phi_ref"),
    "speed_error": ("> 0 slower", "u_ref - u"),
    "lag": ("> 0 behind", "distance behind the manoeuvre's position along its path"),
    "u_ref": ("> 0 forward", "the manoeuvre's speed at this time"),
    "phi_ref": ("as phi", "the manoeuvre's roll at the machine's s"),
    "psi": ("ISO, counter-clockwise from east", "heading of the rear frame"),
    "r": ("SAE, > 0 turning right", "yaw rate of the rear frame"),
    "pitch": ("> 0 nose up", "rear frame's forward axis above the road"),
    "Ff": ("SAE, > 0 pushing right", "front tyre lateral force (its relaxation state)"),
    "Fr": ("SAE, > 0 pushing right", "rear tyre lateral force (its relaxation state)"),
    "Nf": ("> 0 pressing", "front tyre radial load (elastic tyres; NaN on rigid contacts)"),
    "Nr": ("> 0 pressing", "rear tyre radial load (elastic tyres; NaN on rigid contacts)"),
    "Sf": ("> 0 driving", "front ground longitudinal force (elastic tyres; else NaN)"),
    "Sr": ("> 0 driving", "rear ground longitudinal force (elastic tyres; else NaN)"),
    "stroke_f": ("> 0 compressed", "fork stroke from full extension (NaN without a fork)"),
    "stroke_r": ("> 0 compressed", "rear wheel travel (axle arc) from full extension "
                 "(NaN without a swingarm)"),
    "torque_ff": ("as steer_torque", "its feed-forward: the steady turn's torque (with braked "
                  "designs, their braked turns' offset)"),
    "torque_feedback": ("as steer_torque", "its feedback on the senses' errors"),
    "torque_preview": ("as steer_torque", "its preview of the path and the reference ahead"),
}


def _table(columns: dict, described: dict) -> list[str]:
    rows = ["| column | unit | sign | meaning |", "|---|---|---|---|"]
    for name, unit in columns.items():
        sign, meaning = described[name]
        rows.append(f"| `{name}` | {unit or '-'} | {sign or '-'} | {meaning} |")
    return rows


def markdown() -> str:
    """The text of docs/channels.md."""
    log = ["| channel | SI unit | meaning |", "|---|---|---|"]
    log += [f"| `{k}` | {u} | {m} |" for k, (u, m) in LOG_CHANNELS.items()]
    return "\n".join([
        "# Output channels", "",
        "Generated by `python -m moto_exu.viz.channels > docs/channels.md` from the results' "
        "column declarations; `tests/test_channels.py` keeps this file equal to the code.",
        "ISO: x east, y north, z up, angles counter-clockwise (the track's frame). SAE: "
        "x forward, y right, z down (the vehicle's frame, as the paper's figures).", "",
        "## Manoeuvre (`manoeuvre.csv`, `ManoeuvreResult`)", "",
        *_table(MANOEUVRE_COLUMNS, MANOEUVRE), "",
        "## In-plane (`inplane.csv`, `InplaneResult`)", "",
        *_table(INPLANE_COLUMNS, INPLANE), "",
        "## Stability (`eigenvalues.csv`, `StabilityResult`, `moto-exu stability`)", "",
        "Signs of the mode shapes as the vehicle's frame (SAE): roll, steer and yaw > 0 to "
        "the right, lateral > 0 to the right.", "",
        *_table(StabilityResult.COLUMNS, STABILITY), "",
        "## Ride of the multibody motorcycle (`ride.csv`, `RideResult`)", "",
        *_table(RideResult.COLUMNS, RIDE), "",
        "## Telemetry log (input, `telemetry.read_log`)", "",
        "A CSV with one header row; the default column names are the channels' names in SI "
        "units (latitude and longitude in degrees). A `telemetry.ColumnMap` maps a logger's "
        "own export: channel -> (column, unit, sign), units `s`, `ms`, `m`, `km`, `m/s`, "
        "`km/h`, `mph`, `rad`, `deg`, sign -1 for a roll logged > 0 to the left. `time` or "
        "`distance`, `speed` and `roll` are needed; positions (`lat`, `lon` or `x`, `y`) are "
        "optional: without them the log is aligned by its distance (or integrated speed) "
        "from the reference's start.", "",
        *log, "",
    ])


if __name__ == "__main__":
    print(markdown(), end="")
