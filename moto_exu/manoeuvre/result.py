"""The optimal manoeuvre as plain data: arrays over arc length and time, metadata, save/load.

Signs: ground positions x, y and heading psi in the track's ISO frame (x east, y north,
counter-clockwise angles); everything relative to the vehicle or the road in the vehicle's SAE
signs (n, alpha, v, r, phi, delta, steer, lateral forces and accelerations > 0 to the right).
``delta`` is the kinematic steering angle in the road plane, ``steer`` the handlebar angle
about the steering axis (the paper's Fig. 6); ``Bf``, ``Br`` are rim forces (wheel torque over
rolling radius), ``Sf``, ``Sr`` the ground forces, which differ by the wheels' spin-up.
The road: ``slope`` (> 0 uphill), ``bank`` (> 0 right edge lower), ``kappa_n`` (normal
curvature, > 0 in a dip) and the centre line's elevation ``z``; all zero on 2D tracks.
"""

from __future__ import annotations

import copy
import hashlib
from pathlib import Path

import numpy as np

from moto_exu.columns import ColumnResult

COLUMNS = {
    "s": "m", "t": "s", "x": "m", "y": "m", "psi": "rad", "n": "m", "alpha": "rad",
    "u": "m/s", "v": "m/s", "r": "rad/s", "phi": "rad", "omega": "rad/s", "delta": "rad",
    "zeta": "m", "zeta_dot": "m/s",
    "steer": "rad", "Ff": "N", "Fr": "N", "Bf": "N", "Br": "N", "Sf": "N", "Sr": "N",
    "Nf": "N", "Nr": "N", "ax": "m/s^2", "ay": "m/s^2", "jFf": "N/s", "jBf": "N/s",
    "jBr": "N/s", "jdelta": "rad/s",
    "du": "m/s^2", "dv": "m/s^2", "dr": "rad/s^2", "domega": "rad/s^2",  # u', v', r', phi''
    "kappa": "1/m", "w_left": "m", "w_right": "m",
    "slope": "rad", "bank": "rad", "kappa_n": "1/m", "z": "m",  # the road (zeros when flat)
}
CSV_NAME, JSON_NAME = "manoeuvre.csv", "manoeuvre.json"
TRACK_FILE = "track.track"  # the track a result was solved on, beside it (native format)


class ManoeuvreResult(ColumnResult):
    """Optimal (or quasi-steady) manoeuvre sampled at the collocation points.

    ``arrays`` holds one numpy array per name of ``COLUMNS`` (units there); every name is also
    an attribute (``result.u``). ``meta`` holds solver status, timing, mesh, violations,
    penalty share and the identities of track, motorcycle and settings.
    """

    COLUMNS = COLUMNS
    CSV_NAME, JSON_NAME = CSV_NAME, JSON_NAME

    def carry_track(self, track, folder) -> Path:
        """Write ``track`` into the result folder ``folder`` (``TRACK_FILE``, native format)
        and its file name and SHA-256 into the metadata's 'track' table (before ``save``)."""
        from moto_exu.track import write_native

        path = Path(folder) / TRACK_FILE
        path.parent.mkdir(parents=True, exist_ok=True)
        write_native(track, path)
        self.meta.setdefault("track", {}).update(
            file=TRACK_FILE, sha256=hashlib.sha256(path.read_bytes()).hexdigest())
        return path

    @property
    def lap_time(self) -> float:
        """Time to cover the manoeuvre, s."""
        return float(self.arrays["t"][-1] - self.arrays["t"][0])

    def periodic_from(self, k: int) -> ManoeuvreResult:
        """The periodic lap (its last sample the first's state) started at sample ``k`` and
        run once around: the samples from k to the end, then the lap again up to k, with
        ``s`` and ``t`` going on past the lap's end (plus its length and time) and
        ``meta["started_at_s"]`` the new start's arc length (m)."""
        n = self.arrays["s"].size
        if not 0 <= k < n - 1:
            raise ValueError(f"periodic_from: sample {k} is not in the lap (0 to {n - 2})")
        idx = np.r_[k:n - 1, 0:k + 1]
        wrap = n - 1 - k
        shift = {"s": self.arrays["s"][-1] - self.arrays["s"][0], "t": self.lap_time}
        arrays = {}
        for name, values in self.arrays.items():
            a = np.asarray(values, dtype=float)[idx].copy()
            a[wrap:] += shift.get(name, 0.0)
            arrays[name] = a
        meta = copy.deepcopy(self.meta)
        meta["started_at_s"] = float(self.arrays["s"][k])
        return ManoeuvreResult(arrays=arrays, meta=meta)
