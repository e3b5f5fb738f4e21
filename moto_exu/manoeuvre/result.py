"""The optimal manoeuvre as plain data: arrays over arc length and time, metadata, save/load.

Signs: ground positions x, y and heading psi in the track's ISO frame (x east, y north,
counter-clockwise angles); everything relative to the vehicle or the road in the vehicle's SAE
signs (n, alpha, v, r, phi, delta, lateral forces and accelerations > 0 to the right).
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

COLUMNS = {
    "s": "m", "t": "s", "x": "m", "y": "m", "psi": "rad", "n": "m", "alpha": "rad",
    "u": "m/s", "v": "m/s", "r": "rad/s", "phi": "rad", "omega": "rad/s", "delta": "rad",
    "Ff": "N", "Fr": "N", "Sf": "N", "Sr": "N", "Nf": "N", "Nr": "N",
    "ax": "m/s^2", "ay": "m/s^2", "jFf": "N/s", "jSf": "N/s", "jSr": "N/s", "jdelta": "rad/s",
    "dv": "m/s^2", "dr": "rad/s^2", "domega": "rad/s^2",  # model derivatives v', r', phi''

    "kappa": "1/m", "w_left": "m", "w_right": "m",
}
CSV_NAME, JSON_NAME = "manoeuvre.csv", "manoeuvre.json"


@dataclass
class ManoeuvreResult:
    """Optimal (or quasi-steady) manoeuvre sampled at the collocation points.

    ``arrays`` holds one numpy array per name of ``COLUMNS`` (units there); every name is also
    an attribute (``result.u``). ``meta`` holds solver status, timing, mesh, violations,
    penalty share and the identities of track, motorcycle and settings.
    """

    arrays: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)

    def __getattr__(self, name: str) -> np.ndarray:
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(name)

    @property
    def lap_time(self) -> float:
        """Time to cover the manoeuvre, s."""
        return float(self.arrays["t"][-1] - self.arrays["t"][0])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ManoeuvreResult):
            return NotImplemented
        return (self.arrays.keys() == other.arrays.keys()
                and all(np.array_equal(self.arrays[k], other.arrays[k]) for k in self.arrays)
                and _jsonable(self.meta) == _jsonable(other.meta))

    def save(self, directory: str | Path) -> Path:
        """Write ``manoeuvre.csv`` (arrays) and ``manoeuvre.json`` (metadata) atomically."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        names = list(self.arrays)
        data = np.column_stack([self.arrays[k] for k in names])
        header = ",".join(f"{k}[{COLUMNS.get(k, '')}]" for k in names)
        _atomic_write(d / CSV_NAME, lambda f: np.savetxt(f, data, delimiter=",", header=header,
                                                         comments="", fmt="%.17g"))
        _atomic_write(d / JSON_NAME, lambda f: f.write(
            json.dumps(_jsonable(self.meta), indent=2, sort_keys=True).encode()))
        return d

    @classmethod
    def load(cls, directory: str | Path) -> ManoeuvreResult:
        """Read a result written by :meth:`save`."""
        d = Path(directory)
        csv, meta = d / CSV_NAME, d / JSON_NAME
        for f in (csv, meta):
            if not f.is_file():
                raise FileNotFoundError(f"{f}: not a manoeuvre result (missing file)")
        with open(csv) as fh:
            header = fh.readline().strip().split(",")
        names = [h.split("[")[0] for h in header]
        data = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
        arrays = {k: data[:, i].copy() for i, k in enumerate(names)}
        return cls(arrays=arrays, meta=json.loads(meta.read_text()))


def _jsonable(obj):
    """Metadata as JSON-safe plain data (tuples to lists, numpy to Python)."""
    return json.loads(json.dumps(obj, default=_default))


def _default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o)}")


def _atomic_write(path: Path, write) -> None:
    """Write through a temporary file and rename, so no half-written file is left."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
