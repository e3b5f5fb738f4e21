"""In-plane results as plain data: arrays over time and arc length, metadata, save/load."""

from __future__ import annotations

import math

import numpy as np

from moto_exu.columns import ColumnResult


def output_times(t0: float, t1: float, dt_out: float) -> np.ndarray:
    """The output grid of both engines: t0 + k dt_out for every k with t <= t1, s.

    One grid for both, computed the same way, so that results compare sample by sample
    (a grid stretched to end exactly at t1 drifts against it by up to a step: 1 ms late in
    a lap, which reads as a 100 N load difference at a touchdown).
    """
    n = max(int(math.floor((t1 - t0) / dt_out + 1e-9)), 1)
    return t0 + dt_out * np.arange(n + 1)

# column name -> unit; strokes > 0 in compression, angles counter-clockwise (nose up > 0)
COLUMNS = {
    "t": "s",
    "s": "m",
    "stroke_f": "m",  # fork stroke from full extension
    "stroke_r": "m",  # rear wheel travel (axle arc) from full extension
    "arm_angle": "rad",  # swingarm angle above the ground, pivot above axle > 0
    "pitch": "rad",  # frame angle theta2 (0 at the static design ride)
    "Nf": "N",
    "Nr": "N",
    "Sf": "N",
    "Sr": "N",
    "Tc": "N",  # chain tension
    "MFf": "N m",  # front brake couple on the wheel
    "MFr": "N m",  # rear brake couple on the wheel
    "u": "m/s",  # tracked speed (forward velocity of the swingarm pivot)
    "u_target": "m/s",
    "g_star": "m/s^2",
    "constraint_error": "1",  # max |constraint residual| (m^2, m or 1)
    # the ten natural coordinates (forces.COORDS); x relative to the target position x_ref(t)
    # (distance the manoeuvre covered since t0; the pivot starts at x2 = 0), y above the ground
    "x1": "m", "y1": "m", "theta1": "rad", "x2": "m", "y2": "m", "c2": "1", "s2": "1",
    "x4": "m", "y4": "m", "theta4": "rad",
}
Q_COLUMNS = ("x1", "y1", "theta1", "x2", "y2", "c2", "s2", "x4", "y4", "theta4")
CSV_NAME, JSON_NAME = "inplane.csv", "inplane.json"


class InplaneResult(ColumnResult):
    """In-plane simulation output: one array per name of ``COLUMNS`` (also attributes) and a
    metadata dict (engine, variant, wall time, bike identity, static state)."""

    COLUMNS = COLUMNS
    CSV_NAME, JSON_NAME = CSV_NAME, JSON_NAME
