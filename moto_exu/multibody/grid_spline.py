"""Several tensor-product splines on one grid, evaluated together.

The rider's steady-turn table (:class:`moto_exu.multibody.rider.FeedforwardTable`) fits one
interpolating spline of (speed, roll) per quantity through the same grid, so every one has
the same knots and degrees: ``f_m(x, y) = sum_ij c_ijm B_i(x) B_j(y)``. :class:`JointSpline`
evaluates them as one vector-valued spline: in x, the spline whose coefficients are every
quantity's y-coefficients ``c_ijm`` (giving ``d_jm(x)``), then in y the spline of the
coefficients ``d_jm``: two B-spline evaluations instead of one FITPACK call per quantity.
Like FITPACK's evaluation it holds the spline's edge values beyond its domain.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.interpolate import BSpline, RectBivariateSpline


class JointSpline:
    """Splines of (x, y) with the same knots and degrees (``RectBivariateSpline``s)."""

    def __init__(self, splines: Sequence[RectBivariateSpline]):
        if not splines:
            raise ValueError("JointSpline: no splines")
        (self.tx, self.ty), (self.kx, self.ky) = splines[0].get_knots(), splines[0].degrees
        shape = (self.tx.size - self.kx - 1, self.ty.size - self.ky - 1)
        for s in splines:
            tx, ty = s.get_knots()
            if s.degrees != (self.kx, self.ky) or not (np.array_equal(tx, self.tx)
                                                        and np.array_equal(ty, self.ty)):
                raise ValueError("JointSpline: the splines' knots or degrees differ")
        coeffs = np.stack([s.get_coeffs().reshape(shape) for s in splines], axis=-1)
        self.m = len(splines)
        # x-splines whose coefficients are the y-coefficients of every spline: (j, m) at x
        self._along_x = BSpline.construct_fast(self.tx, coeffs.reshape(shape[0], -1), self.kx)

    def _clip(self, t: np.ndarray, k: int, v) -> np.ndarray:
        return np.clip(np.asarray(v, dtype=float), t[k], t[-k - 1])

    def ev(self, x, y) -> np.ndarray:
        """(N, m): every spline at the points (x, y) (arrays of one shape, or a number x
        held over the points y)."""
        y = np.atleast_1d(self._clip(self.ty, self.ky, y))
        if np.ndim(x) == 0:
            at_x = self._along_x(self._clip(self.tx, self.kx, x)).reshape(-1, self.m)
            return BSpline.construct_fast(self.ty, at_x, self.ky)(y)
        x = self._clip(self.tx, self.kx, x)
        at_x = self._along_x(x).reshape(x.size, -1, self.m)  # (N, j, m)
        by = BSpline.design_matrix(y, self.ty, self.ky).toarray()  # (N, j)
        return np.einsum("nj,njm->nm", by, at_x)
