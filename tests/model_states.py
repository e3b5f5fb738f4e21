"""Shared by the gross-model tests: states by name, the model on a road, the heave at rest."""

import numpy as np
from scipy.optimize import brentq

from moto_exu.manoeuvre.model import FLAT_ROAD, STATES, GrossMotion, param_vector

MODEL = GrossMotion()


def state(**values):
    """State vector (model.STATES order) with the named values, zeros elsewhere."""
    x = dict.fromkeys(STATES, 0.0)
    x.update(values)
    return np.array([x[k] for k in STATES])


def evaluate(bike, x, road=FLAT_ROAD, c=None):
    """(xdot, named outputs) of the model on ``road`` (model.ROAD order)."""
    c = np.zeros(3) if c is None else c
    p = param_vector(bike.gross)
    xdot = np.array(MODEL.f_road(x, c, p, road)).ravel()
    y = np.array(MODEL.outputs_road(x, c, p, road)).ravel()
    return xdot, dict(zip(MODEL.output_names, y, strict=True))


def steady_heave(bike, x, road=FLAT_ROAD):
    """The state ``x`` with its heave where zeta'' = 0 (zeta' = 0) on ``road``: the
    suspensions at rest under the steady load (the heave equation is linear in zeta)."""
    i, j = STATES.index("zeta"), STATES.index("zeta_dot")
    x = np.array(x, float)
    x[j] = 0.0

    def zdd(z):
        x[i] = z
        return evaluate(bike, x, road)[0][j]
    x[i] = brentq(zdd, -0.5, 0.5, xtol=1e-15)
    return x
