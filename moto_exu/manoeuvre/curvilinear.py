"""Track-frame kinematics: the vehicle's motion in curvilinear road coordinates.

The vehicle model uses SAE signs (y right); the track uses ISO signs (curvature > 0 turns left,
n > 0 lies left). In the vehicle's signs the road curvature is ``kappa_sae = -kappa_iso`` and
the lateral offset ``n_sae = -n_iso``; with those, the equations keep their textbook form:

    ds/dt     = (u cos(alpha) - v sin(alpha)) / (1 - n kappa)
    dn/dt     =  u sin(alpha) + v cos(alpha)
    dalpha/dt =  r - kappa ds/dt

where alpha is the heading relative to the road tangent (> 0 to the right).
"""

from __future__ import annotations

import casadi as ca


def sdot(u, v, n, alpha, kappa):
    """Rate of arc length along the reference line, m/s (vehicle signs)."""
    return (u * ca.cos(alpha) - v * ca.sin(alpha)) / (1 - n * kappa)


def ndot(u, v, alpha):
    """Rate of lateral offset from the reference line, m/s (positive to the right)."""
    return u * ca.sin(alpha) + v * ca.cos(alpha)


def alphadot(r, kappa, s_dot):
    """Rate of heading relative to the road tangent, rad/s (positive to the right)."""
    return r - kappa * s_dot
