"""Track geometry over arc length: curvature, widths and the start pose.

A :class:`Track` stores arc-length nodes ``s_nodes`` (m) with curvature ``kappa`` (1/m,
positive = left turn) and border distances ``width_left``/``width_right`` (m), all
interpolated piecewise-linearly between nodes, plus the start pose ``(x0, y0, psi0)`` in the
ISO ground frame (x east, y north, psi counter-clockwise from +x). Heading is the exact
integral of the linear curvature (quadratic per segment); x and y integrate
``(cos psi, sin psi)`` per segment by 10-point Gauss-Legendre quadrature, exact for
straights, arcs and clothoids to round-off for segments turning less than about 2 rad.

A 3D track (``is_3d``) also carries slope theta and bank beta (rad) with their rates
(rad/m) at the nodes, cubic Hermite between them; ``kappa`` is then the geodesic curvature
on the road surface, s the arc length along the 3D centreline, and heading, x, y, z
integrate the ribbon's yaw rate and tangent (module ``ribbon``; docs/tracks.md).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.ndimage import gaussian_filter1d

from moto_exu.track import ribbon

_GAUSS_T, _GAUSS_W = np.polynomial.legendre.leggauss(10)
_GAUSS_T = 0.5 * (_GAUSS_T + 1.0)  # nodes on [0, 1]
_GAUSS_W = 0.5 * _GAUSS_W


def _gauss_integration_matrix() -> np.ndarray:
    """A with  int_0^{g_k} f  ~=  sum_j A[k, j] f(g_j)  on [0, 1] (g: the Gauss nodes), exact
    for polynomials of degree <= 9: the heading at the nodes from the yaw rate there."""
    from numpy.polynomial import legendre

    x = 2.0 * _GAUSS_T - 1.0
    lagrange = np.linalg.inv(legendre.legvander(x, x.size - 1))  # node values -> coefficients
    ints = np.column_stack([legendre.legval(x, legendre.legint(np.eye(x.size)[p], lbnd=-1.0))
                            for p in range(x.size)])
    return 0.5 * ints @ lagrange


_GAUSS_INT = _gauss_integration_matrix()

# the native .track file's columns: written by Track.to_native, read by formats.read_native
NATIVE_COLUMNS = ("s_m", "kappa_1pm", "w_left_m", "w_right_m")
# a 3D native file's further columns (slope, bank: rad; their rates along s: rad/m)
ROAD_COLUMNS = ("slope_rad", "bank_rad", "slope_rate_radpm", "bank_rate_radpm")
ROAD_FIELDS = ("slope", "bank", "slope_rate", "bank_rate")
# rad: largest disagreement, over one segment, between an angle's change and the trapezoidal
# integral of its given rate (fastest-lap's files agree to 1e-16 rad: they integrate so)
ANGLE_TOL_RAD = 1e-3


class TrackError(ValueError):
    """Invalid track data; the message names the file, the field and the line if known."""


def _where(source: str, field: str, line: int | None = None) -> str:
    """Location prefix for error messages: 'file: field f, line n: '."""
    loc = f"{source}: field '{field}'"
    return loc + (f", line {line}: " if line is not None else ": ")


FIELDS = ("s", "kappa", "width_left", "width_right")


def validate_nodes(s, kappa, wl, wr, where: str = "<track>", lines=None,
                   min_points: int = 2, fields=FIELDS) -> None:
    """Raise TrackError for NaN, too few nodes, non-increasing s, widths <= 0, crossing normals.

    ``lines`` optionally maps node index -> source line number, ``fields`` names the four
    quantities as the file does, for the messages.
    """
    f_s, f_k, f_wl, f_wr = fields

    def line(i):
        return None if lines is None else int(lines[i])

    for field, arr in zip(fields, (s, kappa, wl, wr), strict=True):
        if arr.ndim != 1 or arr.size != s.size:
            raise TrackError(_where(where, field) + "arrays must be 1-D and of equal length")
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise TrackError(_where(where, field, line(bad[0])) + "value is NaN or infinite")
    if s.size < min_points:
        raise TrackError(_where(where, f_s) + f"needs at least {min_points} points, got {s.size}")
    bad = np.flatnonzero(np.diff(s) <= 0.0)
    if bad.size:
        i = bad[0] + 1
        raise TrackError(_where(where, f_s, line(i)) + f"arc length not increasing ({s[i]:g})")
    for field, arr in ((f_wl, wl), (f_wr, wr)):
        bad = np.flatnonzero(arr <= 0.0)
        if bad.size:
            i = bad[0]
            raise TrackError(_where(where, field, line(i)) + f"width must be > 0, got {arr[i]}")
    for field, reach in ((f_wl, wl * kappa), (f_wr, -wr * kappa)):
        bad = np.flatnonzero(reach >= 1.0)
        if bad.size:
            i = bad[0]
            raise TrackError(
                _where(where, field, line(i))
                + f"border offset {abs(reach[i] / kappa[i]):.3f} m >= curvature radius "
                f"{1.0 / abs(kappa[i]):.3f} m at s = {s[i]:.3f} m (normals cross)"
            )


def validate_road(s, slope, bank, slope_rate=None, bank_rate=None, where: str = "<track>",
                  lines=None, fields=ROAD_FIELDS) -> None:
    """Raise TrackError for NaN, wrong length, |slope| or |bank| >= pi/2 (rad), and rates
    (rad/m) disagreeing with their angle by more than ANGLE_TOL_RAD over a segment.

    ``lines``: the source line of each node, or a dict field -> line (one XML element each).
    """
    arrays = (slope, bank, slope_rate, bank_rate)
    for field, arr in zip(fields, arrays, strict=True):
        if arr is None:
            continue
        if arr.ndim != 1 or arr.size != s.size:
            raise TrackError(_where(where, field) + f"{arr.size} values for {s.size} nodes")
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise TrackError(_where(where, field, _line(lines, field, bad[0]))
                             + "value is NaN or infinite")
    for field, arr in zip(fields[:2], arrays[:2], strict=True):
        bad = np.flatnonzero(np.abs(arr) >= 0.5 * np.pi)
        if bad.size:
            i = bad[0]
            raise TrackError(_where(where, field, _line(lines, field, i))
                             + f"|angle| {abs(arr[i]):.4f} rad >= pi/2 at s = {s[i]:.3f} m "
                             "(not a road)")
    for k in (0, 1):
        if arrays[k + 2] is not None:
            check_rate(s, arrays[k], arrays[k + 2], where, fields[k + 2], fields[k], lines)


def check_rate(s, angle, rate, where: str, field: str, angle_field: str, lines=None) -> None:
    """Raise TrackError where the change of ``angle`` (rad) over a segment of s (m) differs
    from the trapezoidal integral of ``rate`` (rad/m) by more than ANGLE_TOL_RAD."""
    h = np.diff(s)
    miss = np.diff(angle) - 0.5 * h * (rate[1:] + rate[:-1])
    bad = np.flatnonzero(np.abs(miss) > ANGLE_TOL_RAD)
    if bad.size:
        i = bad[0]
        raise TrackError(
            _where(where, field, _line(lines, field, i + 1))
            + f"disagrees with the derivative of '{angle_field}' at s = {s[i]:.3f}.."
            f"{s[i + 1]:.3f} m: angle change {np.diff(angle)[i]:.3e} rad, integrated rate "
            f"{np.diff(angle)[i] - miss[i]:.3e} rad (tolerance {ANGLE_TOL_RAD:g} rad)")


def _line(lines, field: str, i: int) -> int | None:
    """Source line of node i of ``field``: lines per node, per field (dict), or None."""
    if lines is None:
        return None
    if isinstance(lines, dict):
        return lines.get(field)
    return int(lines[i])


def spline_rate(s, angle, closed: bool) -> np.ndarray:
    """Rate (rad/m) of an angle (rad) at the nodes s (m): a C2 cubic spline's derivative
    (periodic for a closed track whose last node repeats the first, else not-a-knot)."""
    if s.size < 4:
        return np.gradient(angle, s)
    periodic = closed and abs(angle[-1] - angle[0]) < 1e-12
    return CubicSpline(s, angle, bc_type="periodic" if periodic else "not-a-knot")(s, 1)


class Track:
    """A racing strip: piecewise-linear curvature and widths over arc length, SI units.

    For closed tracks every query s (m) wraps modulo ``length``; for open tracks s must lie
    in [0, length]. Heading of a closed track is continuous within one lap and jumps by the
    lap's total heading change (about +-2 pi) when s wraps.

    Given ``slope`` or ``bank`` (rad per node; rates in rad/m, spline derivatives if not
    given; start elevation ``z0``, m) the track is a 3D ribbon (``is_3d``): ``kappa`` is
    then the geodesic curvature and s the arc length along the 3D centreline.
    """

    def __init__(self, s_nodes, kappa, width_left, width_right, *, x0=0.0, y0=0.0, psi0=0.0,
                 closed=False, name="track", source="", where=None, lines=None,
                 fields=FIELDS, slope=None, bank=None, slope_rate=None, bank_rate=None,
                 z0=0.0, road_fields=ROAD_FIELDS):
        s = np.asarray(s_nodes, float)
        arrays = [np.asarray(a, float) for a in (kappa, width_left, width_right)]
        validate_nodes(s, *arrays, where=where or name, lines=lines, fields=fields)
        self.s_nodes = s - s[0]
        self.kappa_nodes, self.width_left_nodes, self.width_right_nodes = arrays
        self.x0, self.y0, self.psi0, self.z0 = float(x0), float(y0), float(psi0), float(z0)
        self.closed, self.name, self.source = bool(closed), str(name), str(source)
        self.reconstruction_error: float | None = None
        self._is_3d = slope is not None or bank is not None
        self._set_road(slope, bank, slope_rate, bank_rate, where or name, lines, road_fields)
        self._integrate_nodes()

    def _set_road(self, slope, bank, slope_rate, bank_rate, where, lines, fields) -> None:
        """Slope, bank (rad) and their rates (rad/m) at the nodes; zeros for a 2D track.

        A rate not given is the derivative of a C2 cubic spline through the angle.
        """
        s = self.s_nodes
        angles = [np.zeros_like(s) if a is None else np.asarray(a, float) for a in (slope, bank)]
        rates = [None if r is None else np.asarray(r, float) for r in (slope_rate, bank_rate)]
        if self._is_3d:
            validate_road(s, *angles, *rates, where=where, lines=lines, fields=fields)
            rates = [spline_rate(s, a, self.closed) if r is None else r
                     for a, r in zip(angles, rates, strict=True)]
        else:
            rates = [np.zeros_like(s), np.zeros_like(s)]
        self.slope_nodes, self.bank_nodes = angles
        self.slope_rate_nodes, self.bank_rate_nodes = rates

    @property
    def is_3d(self) -> bool:
        """True when the track carries slope and bank (a 3D ribbon), even if they are zero."""
        return self._is_3d

    @property
    def length(self) -> float:
        """Total arc length (m)."""
        return float(self.s_nodes[-1])

    def __repr__(self) -> str:
        kind = "closed" if self.closed else "open"
        n = self.s_nodes.size
        dims = ", 3D" if self.is_3d else ""
        return f"Track({self.name!r}, {kind}{dims}, length={self.length:.3f} m, {n} nodes)"

    def _integrate_nodes(self) -> None:
        """Heading and position at every node (exact heading, Gauss quadrature for x, y)."""
        h = np.diff(self.s_nodes)
        i = np.arange(h.size)
        if self.is_3d:
            dpsi = h * (self._yaw_rate(i[:, None], h[:, None] * _GAUSS_T) @ _GAUSS_W)
        else:
            k0, k1 = self.kappa_nodes[:-1], self.kappa_nodes[1:]
            dpsi = 0.5 * (k0 + k1) * h
        self._psi = self.psi0 + np.concatenate(([0.0], np.cumsum(dpsi)))
        dx, dy, dz = self._chord(i, h)
        self._x = self.x0 + np.concatenate(([0.0], np.cumsum(dx)))
        self._y = self.y0 + np.concatenate(([0.0], np.cumsum(dy)))
        self._z = self.z0 + np.concatenate(([0.0], np.cumsum(dz)))

    def _angles(self, i, t):
        """Slope, slope rate, bank, bank rate (rad, rad/m) at offset t (m) in segment i."""
        h = self.s_nodes[i + 1] - self.s_nodes[i]
        out = []
        for a, r in ((self.slope_nodes, self.slope_rate_nodes),
                     (self.bank_nodes, self.bank_rate_nodes)):
            out.extend(ribbon.hermite(a[i], a[i + 1], r[i], r[i + 1], h, t))
        return out

    def _yaw_rate(self, i, t):
        """psi' (rad/m) at offset t (m) inside segment i (arrays broadcast)."""
        h = self.s_nodes[i + 1] - self.s_nodes[i]
        k = self.kappa_nodes[i] + (self.kappa_nodes[i + 1] - self.kappa_nodes[i]) * (t / h)
        th, th_rate, be, _ = self._angles(i, t)
        return ribbon.yaw_rate(k, th, th_rate, be)

    def _heading_in(self, i, t):
        """Heading (rad) at offset t (m) inside segment i (arrays broadcast)."""
        if not self.is_3d:
            k0 = self.kappa_nodes[i]
            dk = (self.kappa_nodes[i + 1] - k0) / (self.s_nodes[i + 1] - self.s_nodes[i])
            return self._psi[i] + k0 * t + 0.5 * dk * t**2
        tau = t[..., None] * _GAUSS_T
        return self._psi[i] + t * (self._yaw_rate(i[..., None], tau) @ _GAUSS_W)

    def _chord(self, i, t):
        """Displacement (dx, dy, dz) (m) from node i over arc length t (m) inside segment i."""
        tau = t[:, None] * _GAUSS_T[None, :]
        if not self.is_3d:
            psi = self._heading_in(i[:, None], tau)
            return (t * (np.cos(psi) @ _GAUSS_W), t * (np.sin(psi) @ _GAUSS_W),
                    np.zeros_like(t))
        rate = self._yaw_rate(i[:, None], tau)
        psi = self._psi[i][:, None] + t[:, None] * (rate @ _GAUSS_INT.T)
        th = self._angles(i[:, None], tau)[0]
        ct = np.cos(th)
        return (t * ((ct * np.cos(psi)) @ _GAUSS_W), t * ((ct * np.sin(psi)) @ _GAUSS_W),
                t * (np.sin(th) @ _GAUSS_W))

    def _locate(self, s):
        """Segment index and offset (m) of query s; wraps closed tracks, checks open ones."""
        s = np.asarray(s, float)
        L = self.length
        if self.closed:
            s = np.mod(s, L)
        else:
            tol = 1e-9 * max(L, 1.0)
            if np.any((s < -tol) | (s > L + tol)):
                raise ValueError(f"{self.name}: s outside [0, {L}] m on an open track")
            s = np.clip(s, 0.0, L)
        i = np.clip(np.searchsorted(self.s_nodes, s, side="right") - 1, 0, self.s_nodes.size - 2)
        return i, s - self.s_nodes[i]

    def _linear(self, values, s):
        i, t = self._locate(s)
        h = self.s_nodes[i + 1] - self.s_nodes[i]
        return values[i] + (values[i + 1] - values[i]) * (t / h)

    def curvature(self, s):
        """Curvature kappa(s) (1/m), positive for left turns (geodesic on a 3D track)."""
        return self._linear(self.kappa_nodes, s)

    def width_left(self, s):
        """Distance (m) from the reference line to the left border."""
        return self._linear(self.width_left_nodes, s)

    def width_right(self, s):
        """Distance (m) from the reference line to the right border."""
        return self._linear(self.width_right_nodes, s)

    def heading(self, s):
        """Heading psi(s) (rad) of the plan tangent, counter-clockwise from +x (east)."""
        i, t = self._locate(s)
        return self._heading_in(i, t)

    def position(self, s):
        """Centreline plan position (x, y) (m) at arc length s (m)."""
        return self.position_3d(s)[:2]

    def position_3d(self, s):
        """Centreline position (x, y, z) (m) at arc length s (m); z = 0 on a 2D track."""
        shape = np.shape(s)
        i, t = self._locate(np.ravel(s))
        dx, dy, dz = self._chord(i, t)
        return tuple((base[i] + d).reshape(shape)
                     for base, d in ((self._x, dx), (self._y, dy), (self._z, dz)))

    def road(self, s) -> dict:
        """The road at arc lengths s (m): arrays of slope, bank (rad), kappa_n, torsion (1/m),
        z (m), slope_rate, bank_rate (rad/m); all zeros on a 2D track (docs/tracks.md)."""
        shape = np.shape(s)
        i, t = self._locate(np.ravel(s))
        th, th_rate, be, be_rate = self._angles(i, t)
        psi_rate = self._yaw_rate(i, t)
        out = {
            "slope": th, "bank": be,
            "kappa_n": ribbon.normal_curvature(psi_rate, th, th_rate, be),
            "torsion": ribbon.geodesic_torsion(psi_rate, th, be_rate),
            "z": self._z[i] + self._chord(i, t)[2],
            "slope_rate": th_rate, "bank_rate": be_rate,
        }
        return {k: np.asarray(v, float).reshape(shape) + 0.0 for k, v in out.items()}

    def frame(self, s) -> np.ndarray:
        """Road frame (..., 3, 3), road -> ground: columns tangent, left, normal (ISO)."""
        i, t = self._locate(s)
        th, _, be, _ = self._angles(i, t)
        return ribbon.frame(self._heading_in(i, t), th, be)

    def surface_point(self, s, n):
        """Point (x, y, z) (m) of the road surface at arc length s and lateral offset n (m,
        > 0 left), along the road's lateral axis."""
        x, y, z = self.position_3d(s)
        left = self.frame(s)[..., :, 1]
        n = np.asarray(n, float)
        return x + n * left[..., 0], y + n * left[..., 1], z + n * left[..., 2]

    def x(self, s):
        """Centreline east coordinate x(s) (m)."""
        return self.position(s)[0]

    def y(self, s):
        """Centreline north coordinate y(s) (m)."""
        return self.position(s)[1]

    def border_points(self, side: str, s):
        """Border points (x, y) (m) on side 'left' or 'right' at arc length s (m)."""
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        n = self.width_left(s) if side == "left" else -self.width_right(s)
        if self.is_3d:  # the plan projection of the surface point
            return self.surface_point(s, n)[:2]
        x, y = self.position(s)
        psi = self.heading(s)
        return x - n * np.sin(psi), y + n * np.cos(psi)

    def closure_error(self) -> tuple[float, float]:
        """(position gap (m, 3D), heading change (rad)) between s = length and s = 0."""
        gap = float(np.sqrt((self._x[-1] - self.x0) ** 2 + (self._y[-1] - self.y0) ** 2
                            + (self._z[-1] - self.z0) ** 2))
        return gap, float(self._psi[-1] - self.psi0)

    def road_nodes(self, s) -> dict:
        """Constructor keywords (slope, bank and rates) sampled at s (m); {} if 2D."""
        if not self.is_3d:
            return {}
        r = self.road(s)
        return {"slope": r["slope"], "bank": r["bank"], "slope_rate": r["slope_rate"],
                "bank_rate": r["bank_rate"]}

    def with_road(self, slope=0.0, bank=0.0, slope_rate=None, bank_rate=None, z0=0.0,
                  keep: str = "geodesic") -> Track:
        """This track's nodes as a 3D ribbon: slope and bank (rad; a number or one value per
        node), rates (rad/m; spline derivatives if None), start elevation z0 (m).

        keep="geodesic": the curvature nodes stay the geodesic curvature kappa_g;
        keep="yaw": they are read as the yaw rate psi' (rad/m) and converted at the nodes,
        kappa_g = psi' cos(theta) cos(beta) + theta' sin(beta), so the heading over s is kept
        (exactly for constant angles: a banked flat circle keeps its horizontal radius;
        between nodes of varying angles to the interpolation's order).
        """
        if keep not in ("geodesic", "yaw"):
            raise ValueError(f"keep must be 'geodesic' or 'yaw', got {keep!r}")
        s = self.s_nodes
        th, be, th_rate, be_rate = (
            None if a is None else np.broadcast_to(np.asarray(a, float), s.shape).copy()
            for a in (slope, bank, slope_rate, bank_rate))
        road = {"slope": th, "bank": be, "slope_rate": th_rate, "bank_rate": be_rate}
        probe = Track(s, self.kappa_nodes, self.width_left_nodes, self.width_right_nodes,
                      closed=self.closed, **road)  # validates, fills the rates
        kappa = self.kappa_nodes
        if keep == "yaw":
            kappa = ribbon.geodesic_curvature(kappa, th, probe.slope_rate_nodes, be)
        road.update(slope_rate=probe.slope_rate_nodes, bank_rate=probe.bank_rate_nodes)
        return self._with(s, kappa, self.width_left_nodes, self.width_right_nodes, z0=z0,
                          source=self.source + f"\nwith a road (slope, bank; keep {keep})",
                          **road)

    def _with(self, s, kappa, wl, wr, **changes) -> Track:
        """A Track like this one with new nodes; pass road_nodes(...) for a 3D track."""
        kw = dict(x0=self.x0, y0=self.y0, psi0=self.psi0, z0=self.z0, closed=self.closed,
                  name=self.name, source=self.source)
        kw.update(changes)
        return Track(s, kappa, wl, wr, **kw)

    def _uniform(self, ds: float) -> np.ndarray:
        if not ds > 0.0:
            raise ValueError(f"ds must be > 0 m, got {ds}")
        n = max(int(np.ceil(self.length / ds)), 3)
        return np.linspace(0.0, self.length, n + 1)

    def resampled(self, ds: float) -> Track:
        """New Track with uniform nodes of spacing <= ds (m), sampled from this one."""
        s = self._uniform(ds)
        return self._with(s, self.curvature(s), self.width_left(s), self.width_right(s),
                          source=self.source + f"\nresampled at ds <= {ds} m",
                          **self.road_nodes(s))

    def smoothed(self, sigma_m: float) -> Track:
        """New Track with curvature Gaussian-smoothed over sigma_m (m); widths kept.

        Closed tracks are smoothed periodically and then re-closed exactly by the small
        smooth curvature correction used for laps read from points; open tracks use
        edge-value padding.
        """
        if not sigma_m > 0.0:
            raise ValueError(f"sigma_m must be > 0 m, got {sigma_m}")
        s = self._uniform(min(sigma_m / 4.0, float(np.min(np.diff(self.s_nodes))) * 2.0))
        h = s[1] - s[0]
        k = self.curvature(s)
        if self.closed:
            ks = gaussian_filter1d(k[:-1], sigma_m / h, mode="wrap")
            ks = np.append(ks, ks[0])
            pose = (self.x0, self.y0, self.psi0)
            ks = _close_loop(s, ks, self.width_left(s), self.width_right(s), pose, self.name,
                             road=self.road_nodes(s), z0=self.z0)[0]
        else:
            ks = gaussian_filter1d(k, sigma_m / h, mode="nearest")
        return self._with(s, ks, self.width_left(s), self.width_right(s),
                          source=self.source + f"\ncurvature smoothed, sigma = {sigma_m} m",
                          **self.road_nodes(s))

    def segment(self, s0: float, s1: float, name: str | None = None) -> Track:
        """Open sub-part from s0 to s1 (m), arc length restarting at 0, real start pose.

        On a closed track s1 may exceed length (the part wraps through s = 0).
        """
        L = self.length
        if not s1 > s0:
            raise ValueError(f"segment needs s1 > s0, got {s0}, {s1}")
        if not self.closed and (s0 < 0.0 or s1 > L):
            raise ValueError(f"segment [{s0}, {s1}] outside [0, {L}] m of an open track")
        if self.closed and s1 - s0 > L:
            raise ValueError(f"segment longer than the lap ({L} m)")
        laps = np.arange(np.floor(s0 / L), np.floor(s1 / L) + 1) if self.closed else [0.0]
        nodes = np.concatenate([self.s_nodes + k * L for k in laps])
        gap = 1e-6
        inner = nodes[(nodes > s0 + gap) & (nodes < s1 - gap)]
        s = np.unique(np.concatenate(([s0], inner, [s1])))
        x0, y0, z0 = self.position_3d(np.array([s0]))
        psi0 = self.heading(np.array([s0]))[0]
        src = self.source + f"\nsegment s = {s0} .. {s1} m of '{self.name}'"
        return self._with(s - s0, self.curvature(s), self.width_left(s), self.width_right(s),
                          x0=x0[0], y0=y0[0], psi0=psi0, z0=z0[0], closed=False,
                          name=name or f"{self.name}[{s0:g}:{s1:g}]", source=src,
                          **self.road_nodes(s))

    def to_native(self, path) -> None:
        """Write this track as a native ``.track`` file (format in docs/tracks.md).

        Header keys, then one row of ``NATIVE_COLUMNS`` per node; ``formats.read_native``
        reads it back. A 3D track adds ``dimensions: 3``, ``z0_m`` and the ``ROAD_COLUMNS``,
        and writes every value with 17 significant digits (the round trip is exact).
        """
        head = [
            "# moto_exu native track, format 1 (docs/tracks.md). SI units; kappa > 0 = left turn;",
            "# x east, y north, psi counter-clockwise from +x; x, y by integrating kappa from "
            "the start pose.",
            f"# name: {self.name}",
            f"# closed: {'true' if self.closed else 'false'}",
            f"# length_m: {self.length:.6f}",
            f"# x0_m: {self.x0!r}",
            f"# y0_m: {self.y0!r}",
            f"# psi0_rad: {self.psi0!r}",
        ]
        if self.is_3d:
            head += ["# dimensions: 3", f"# z0_m: {self.z0!r}"]
        head += [f"# source: {line}" for line in self.source.splitlines()]
        columns = [self.s_nodes, self.kappa_nodes, self.width_left_nodes, self.width_right_nodes]
        if self.is_3d:
            head.append(",".join(NATIVE_COLUMNS + ROAD_COLUMNS))
            columns += [self.slope_nodes, self.bank_nodes, self.slope_rate_nodes,
                        self.bank_rate_nodes]
            body = [",".join(repr(float(v)) for v in row) for row in zip(*columns, strict=True)]
        else:
            head.append(",".join(NATIVE_COLUMNS))
            body = [f"{s:.9f},{k:.12e},{wl:.6f},{wr:.6f}"
                    for s, k, wl, wr in zip(*columns, strict=True)]
        Path(path).write_text("\n".join(head + body) + "\n", encoding="utf-8")


def _close_loop(s, kappa, wl, wr, pose, name, road=None, z0=0.0):
    """Add a + b cos(2 pi s/L) + c sin(2 pi s/L) to kappa so the lap closes exactly in x, y
    and heading (``road``: the slope and bank keywords of a 3D track, kept).

    Returns the corrected curvature and the largest correction (1/m).
    """
    L = s[-1]
    basis = np.stack([np.ones_like(s), np.cos(2 * np.pi * s / L), np.sin(2 * np.pi * s / L)])
    turns = np.round(np.trapezoid(kappa, s) / (2 * np.pi))

    def residual(c):
        t = Track(s, kappa + c @ basis, wl, wr, x0=pose[0], y0=pose[1], psi0=pose[2],
                  name=name, z0=z0, closed=True, **(road or {}))
        return np.array([t._x[-1] - t.x0, t._y[-1] - t.y0,
                         t._psi[-1] - t.psi0 - 2 * np.pi * turns])

    c = np.zeros(3)
    for _ in range(6):  # Newton, finite-difference Jacobian (the map is nearly linear)
        r = residual(c)
        if np.max(np.abs(r)) < 1e-10:
            break
        jac = np.column_stack([(residual(c + 1e-7 * e) - r) / 1e-7 for e in np.eye(3)])
        c = c - np.linalg.solve(jac, r)
    corr = c @ basis
    return kappa + corr, float(np.max(np.abs(corr)))


def distance_to_curve(track: Track, px, py, ds: float = 0.25, pz=None) -> np.ndarray:
    """Distance (m) from points (px, py) (plan) or (px, py, pz) (3D, m) to the track's
    centreline (polyline at ds, m)."""
    from scipy.spatial import cKDTree

    s = np.linspace(0.0, track.length, int(np.ceil(track.length / ds)) + 1)
    c = np.column_stack(track.position_3d(s) if pz is not None else track.position(s))
    p = np.column_stack([px, py] if pz is None else [px, py, pz])
    nearest = cKDTree(c).query(p)[1]
    best = np.full(p.shape[0], np.inf)
    for j0 in (nearest - 1, nearest):
        j0 = np.clip(j0, 0, s.size - 2)
        a, e = c[j0], c[j0 + 1] - c[j0]
        t = np.clip(np.sum((p - a) * e, axis=1) / np.sum(e * e, axis=1), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(p - a - t[:, None] * e, axis=1))
    return best


def _norm(components):
    """Euclidean norm of 2 or 3 component arrays (np.hypot in the plan, as before 3D)."""
    if len(components) == 2:
        return np.hypot(*components)
    return np.sqrt(sum(c**2 for c in components))


def from_centreline(x, y, wl, wr, *, closed: bool, name: str, source: str = "",
                    where: str | None = None, lines=None, ds: float = 1.0,
                    fields=("x_m,y_m", "curvature", "width_left", "width_right"),
                    z=None, bank=None) -> Track:
    """Track from centreline points (m) and border distances (m) by an interpolating spline.

    An interpolating cubic spline (periodic if closed) through the points gives curvature
    (continuous) sampled every ~ds m of arc length; closed laps get a small smooth curvature
    correction so they close exactly. The provenance records the reconstruction error
    (largest distance of an input point from the integrated centreline).

    With elevations ``z`` (m) and optionally ``bank`` = (the points' own arc length (m),
    bank (rad), bank rate (rad/m); zero if omitted) the spline is 3D: slope from its
    tangent, geodesic curvature on the surface, bank by cubic Hermite in the points' arc
    length; the error is then 3D.
    """
    where = where or name
    cols = [np.asarray(a, float) for a in ((x, y) if z is None else (x, y, z))]
    wl, wr = np.asarray(wl, float), np.asarray(wr, float)
    if closed and cols[0].size > 1 and _norm([c[-1] - c[0] for c in cols]) < 1e-9:
        cols, wl, wr = [c[:-1] for c in cols], wl[:-1], wr[:-1]
        lines = None if lines is None else lines[:-1]
        bank = None if bank is None else [np.asarray(a)[:-1] for a in bank]
    chord = _norm([np.diff(c) for c in cols])
    validate_nodes(np.concatenate(([0.0], np.cumsum(chord))), np.zeros_like(wl), wl, wr,
                   where=where, lines=lines, min_points=4, fields=fields)
    s, us, d1, d2, u = _sample_spline(cols, closed, ds)
    wls, wrs = (np.append(a, a[0]) for a in (wl, wr)) if closed else (wl, wr)
    wln, wrn = np.interp(us, u, wls), np.interp(us, u, wrs)
    road = {}
    if z is None:
        kappa = (d1[0] * d2[1] - d1[1] * d2[0]) / np.hypot(d1[0], d1[1]) ** 3
    else:
        beta, beta_rate = _bank_at_nodes(bank, us, u, closed, s)
        theta, theta_rate, kappa = _ribbon_nodes(d1, d2, beta, beta_rate)
        road = {"slope": theta, "bank": beta, "slope_rate": theta_rate, "bank_rate": beta_rate}
    pose = (cols[0][0], cols[1][0], float(np.arctan2(d1[1][0], d1[0][0])))
    z0 = 0.0 if z is None else float(cols[2][0])
    node_lines = None
    if lines is not None:
        n = cols[0].size
        idx = np.clip(np.rint(np.interp(us, u, np.arange(u.size))).astype(int), 0, n - 1)
        node_lines = np.asarray(lines)[idx]
    validate_nodes(s, kappa, wln, wrn, where=where, lines=node_lines, fields=fields)
    note = ""
    if closed:
        kappa[-1] = kappa[0] = 0.5 * (kappa[0] + kappa[-1])
        for key in road:
            road[key][-1] = road[key][0] = 0.5 * (road[key][0] + road[key][-1])
        kappa, corr = _close_loop(s, kappa, wln, wrn, pose, name, road=road, z0=z0)
        note = f"; closure correction of curvature <= {corr:.2e} 1/m"
    track = Track(s, kappa, wln, wrn, x0=pose[0], y0=pose[1], psi0=pose[2], closed=closed,
                  name=name, where=where, lines=node_lines, fields=fields, z0=z0, **road)
    err = distance_to_curve(track, cols[0], cols[1], pz=None if z is None else cols[2])
    kind = "" if z is None else "3D "
    track.source = (source + f"\ncurvature from an interpolating cubic spline, nodes every "
                    f"{s[1]:.3f} m{note}; {kind}reconstruction error max {err.max():.3f} m, "
                    f"rms {np.sqrt(np.mean(err**2)):.3f} m")
    track.reconstruction_error = float(err.max())
    return track


def _sample_spline(points, closed: bool, ds: float):
    """Interpolating cubic spline through point columns (periodic if closed), sampled every
    ~ds m of its arc length: (s, spline parameter at s, d1, d2, u of the points)."""
    from scipy.integrate import cumulative_simpson
    from scipy.interpolate import splev, splprep

    pts = [np.append(a, a[0]) for a in points] if closed else list(points)
    u = np.concatenate(([0.0], np.cumsum(_norm([np.diff(a) for a in pts]))))
    tck = splprep(pts, u=u, s=0.0, k=3, per=int(closed), quiet=2)[0]
    ud = np.linspace(0.0, u[-1], 16 * u.size + 1)
    sd = cumulative_simpson(_norm(splev(ud, tck, der=1)), x=ud, initial=0.0)
    s = np.linspace(0.0, sd[-1], max(int(np.ceil(sd[-1] / ds)), 3) + 1)
    us = np.interp(s, sd, ud)
    return s, us, np.array(splev(us, tck, der=1)), np.array(splev(us, tck, der=2)), u


def _ribbon_nodes(d1, d2, beta, beta_rate):
    """Slope, its rate, and the geodesic curvature (rad, rad/m, 1/m) at the nodes from a 3D
    spline's derivatives d1, d2 (3, n) and the bank (rad) there."""
    speed, plan = np.linalg.norm(d1, axis=0), np.hypot(d1[0], d1[1])
    theta = np.arctan2(d1[2], plan)
    theta_rate = (d2[2] * speed**2 - d1[2] * np.sum(d1 * d2, axis=0)) / (speed**3 * plan)
    psi_rate = (d1[0] * d2[1] - d1[1] * d2[0]) / (plan**2 * speed)
    return theta, theta_rate, ribbon.geodesic_curvature(psi_rate, theta, theta_rate, beta)


def _bank_at_nodes(bank, us, u, closed: bool, s):
    """Bank and bank rate (rad, rad/m) at the nodes (spline parameter us, arc length s, m)
    from the points' (arc length s_p (m), bank (rad), bank rate (rad/m)) by cubic Hermite;
    zero if ``bank`` is None."""
    from scipy.interpolate import CubicHermiteSpline

    if bank is None:
        return np.zeros_like(s), np.zeros_like(s)
    sp, b, rate = (np.asarray(a, float) for a in bank)
    if closed:  # the lap's closing segment, as long as its chord
        sp = np.append(sp, sp[-1] + u[-1] - u[-2])
        b, rate = np.append(b, b[0]), np.append(rate, rate[0])
    s_file = np.interp(us, u, sp)
    spline = CubicHermiteSpline(sp, b, rate)
    return spline(s_file), spline(s_file, 1) * np.gradient(s_file, s)


def project(track: Track, px, py, ds: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
    """Arc length s (m) and lateral offset n (m, ISO: > 0 left of the reference line) of the
    points (px, py) (m): the nearest point of the centreline, sampled as a polyline every
    ds m (error below ds^2 / (8 R), 0.1 mm for ds = 0.25 m on a 60 m radius)."""
    from scipy.spatial import cKDTree

    px, py = np.atleast_1d(np.asarray(px, float)), np.atleast_1d(np.asarray(py, float))
    s = np.linspace(0.0, track.length, int(np.ceil(track.length / ds)) + 1)
    cx, cy = track.position(s)
    nearest = cKDTree(np.column_stack([cx, cy])).query(np.column_stack([px, py]))[1]
    best = np.full(px.size, np.inf)
    s_out, n_out = np.zeros(px.size), np.zeros(px.size)
    for j0 in (nearest - 1, nearest):  # the two segments beside the nearest node
        j0 = np.clip(j0, 0, s.size - 2)
        ex, ey = cx[j0 + 1] - cx[j0], cy[j0 + 1] - cy[j0]
        rx, ry = px - cx[j0], py - cy[j0]
        t = np.clip((rx * ex + ry * ey) / (ex**2 + ey**2), 0.0, 1.0)
        d = np.hypot(rx - t * ex, ry - t * ey)
        better = d < best
        best = np.where(better, d, best)
        s_out = np.where(better, s[j0] + t * (s[j0 + 1] - s[j0]), s_out)
        side = np.sign(ex * ry - ey * rx)  # > 0: the point is left of the segment
        n_out = np.where(better, side * d, n_out)
    return s_out, n_out


def project_path(track: Track, px, py, ds: float = 0.25, reach: float = 5.0
                 ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`project` for an ordered path (a logged lap): where the track passes near
    itself, each point takes, among the centreline samples within ``reach`` m of its nearest
    distance, the one closest in arc length to the previous point's."""
    from scipy.spatial import cKDTree

    px, py = np.asarray(px, float), np.asarray(py, float)
    s = np.linspace(0.0, track.length, int(np.ceil(track.length / ds)) + 1)
    cx, cy = track.position(s)
    tree = cKDTree(np.column_stack([cx, cy]))
    dist, cand = tree.query(np.column_stack([px, py]), k=min(64, s.size))
    s_guess = np.empty(px.size)
    prev = None
    for i in range(px.size):
        ok = cand[i][dist[i] <= dist[i, 0] + reach]
        pick = ok[0] if prev is None else ok[np.argmin(np.abs(s[ok] - prev))]
        s_guess[i] = prev = s[pick]
    s_all, n_all = project(track, px, py, ds)
    far = np.abs(s_all - s_guess) > 2 * reach  # nearest point on another pass of the track
    if far.any():
        s_loc, n_loc = _project_near(track, px[far], py[far], s_guess[far], reach, ds)
        s_all[far], n_all[far] = s_loc, n_loc
    return s_all, n_all


def _project_near(track: Track, px, py, s0, reach: float, ds: float):
    """Projection of each point onto the centreline within s0 +- 4 reach (m), by samples."""
    s_out, n_out = np.empty(px.size), np.empty(px.size)
    for i in range(px.size):
        lo, hi = max(s0[i] - 4 * reach, 0.0), min(s0[i] + 4 * reach, track.length)
        s = np.linspace(lo, hi, int(np.ceil((hi - lo) / ds)) + 1)
        cx, cy = track.position(s)
        j = int(np.argmin(np.hypot(cx - px[i], cy - py[i])))
        psi = track.heading(np.array([s[j]]))[0]
        rx, ry = px[i] - cx[j], py[i] - cy[j]
        s_out[i] = s[j] + rx * np.cos(psi) + ry * np.sin(psi)
        n_out[i] = -rx * np.sin(psi) + ry * np.cos(psi)
    return s_out, n_out
