"""In-plane results as plain data: arrays over time and arc length, metadata, save/load."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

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


@dataclass
class InplaneResult:
    """In-plane simulation output: one array per name of ``COLUMNS`` (also attributes) and a
    metadata dict (engine, variant, wall time, bike identity, static state)."""

    arrays: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)

    def __getattr__(self, name: str) -> np.ndarray:
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(name)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, InplaneResult):
            return NotImplemented
        return (self.arrays.keys() == other.arrays.keys()
                and all(np.array_equal(self.arrays[k], other.arrays[k]) for k in self.arrays)
                and _plain(self.meta) == _plain(other.meta))

    def save(self, directory: str | Path) -> Path:
        """Write ``inplane.csv`` (arrays, full precision) and ``inplane.json`` (metadata)."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        names = list(self.arrays)
        header = ",".join(f"{k}[{COLUMNS.get(k, '')}]" for k in names)
        data = np.column_stack([np.asarray(self.arrays[k], dtype=float) for k in names])
        np.savetxt(d / CSV_NAME, data, delimiter=",", header=header, comments="", fmt="%.17g")
        (d / JSON_NAME).write_text(json.dumps(_plain(self.meta), indent=2, sort_keys=True))
        return d

    @classmethod
    def load(cls, directory: str | Path) -> InplaneResult:
        """Read a result written by :meth:`save`."""
        d = Path(directory)
        with open(d / CSV_NAME) as fh:
            names = [h.split("[")[0] for h in fh.readline().strip().split(",")]
        data = np.loadtxt(d / CSV_NAME, delimiter=",", skiprows=1, ndmin=2)
        arrays = {k: data[:, i].copy() for i, k in enumerate(names)}
        return cls(arrays, json.loads((d / JSON_NAME).read_text()))


def _plain(obj):
    """JSON-compatible copy (numpy scalars and arrays to Python types)."""
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    return obj
