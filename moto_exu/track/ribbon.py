"""The road as a ribbon: its frame from yaw, slope and bank, and the frame's rates.

Road frame (x tangent, y lateral to the left, z normal, up off the surface) in the ISO
ground frame (x east, y north, z up): ``R = Rz(psi) Ry(-theta) Rx(beta)`` with yaw psi
(counter-clockwise from east), slope theta (> 0 uphill) and bank beta (> 0 when the right
edge is lower). Its angular velocity per metre of arc length s, in road axes, is
(geodesic torsion, -kappa_n, geodesic curvature kappa_g):

    torsion = beta' + psi' sin(theta)
    kappa_n = theta' cos(beta) - psi' cos(theta) sin(beta)    (> 0 in a dip)
    kappa_g = psi' cos(theta) cos(beta) + theta' sin(beta)    (> 0 turning left)

(' = d/ds, 1/m). docs/tracks.md derives them and gives the banked-circle check.
"""

from __future__ import annotations

import numpy as np


def yaw_rate(kappa_g, theta, theta_rate, beta):
    """psi' (rad/m) from the geodesic curvature (1/m), slope (rad), its rate (rad/m), bank."""
    return (kappa_g - theta_rate * np.sin(beta)) / (np.cos(theta) * np.cos(beta))


def geodesic_curvature(psi_rate, theta, theta_rate, beta):
    """kappa_g (1/m) from yaw rate (rad/m), slope (rad), slope rate (rad/m) and bank (rad)."""
    return psi_rate * np.cos(theta) * np.cos(beta) + theta_rate * np.sin(beta)


def normal_curvature(psi_rate, theta, theta_rate, beta):
    """kappa_n (1/m), > 0 where the road is concave upwards (a dip: loads increase)."""
    return theta_rate * np.cos(beta) - psi_rate * np.cos(theta) * np.sin(beta)


def geodesic_torsion(psi_rate, theta, beta_rate):
    """Roll rate of the road frame per metre (rad/m) about its tangent."""
    return beta_rate + psi_rate * np.sin(theta)


def frame(psi, theta, beta) -> np.ndarray:
    """Rotation matrices (..., 3, 3) road -> ground; columns: tangent, left, normal."""
    cp, sp = np.cos(psi), np.sin(psi)
    ct, st = np.cos(theta), np.sin(theta)
    cb, sb = np.cos(beta), np.sin(beta)
    tangent = np.stack([ct * cp, ct * sp, st], axis=-1)
    left = np.stack([-st * sb * cp - cb * sp, -st * sb * sp + cb * cp, ct * sb], axis=-1)
    normal = np.stack([-st * cb * cp + sb * sp, -st * cb * sp - sb * cp, ct * cb], axis=-1)
    return np.stack([tangent, left, normal], axis=-1)


def hermite(y0, y1, d0, d1, h, t):
    """Cubic Hermite value and derivative at offset t (m) in a segment of length h (m)."""
    u = t / h
    u2, u3 = u * u, u * u * u
    value = ((2 * u3 - 3 * u2 + 1) * y0 + (u3 - 2 * u2 + u) * h * d0
             + (-2 * u3 + 3 * u2) * y1 + (u3 - u2) * h * d1)
    slope = ((6 * u2 - 6 * u) * (y0 - y1) / h + (3 * u2 - 4 * u + 1) * d0
             + (3 * u2 - 2 * u) * d1)
    return value, slope
