"""Builder of curvature-defined strips from straights, circular arcs and clothoids.

Curvature is piecewise linear in arc length, so a strip is represented exactly by the
element end nodes (plus optional subdivision every ``ds`` m for smooth interpolants).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from moto_exu.track.geometry import Track


@dataclass(frozen=True)
class Straight:
    """Zero curvature over length_m (m)."""

    length_m: float


@dataclass(frozen=True)
class Arc:
    """Constant curvature kappa_1pm (1/m, > 0 left) over length_m (m)."""

    length_m: float
    kappa_1pm: float


@dataclass(frozen=True)
class Clothoid:
    """Curvature varying linearly from the current value to kappa_end_1pm over length_m."""

    length_m: float
    kappa_end_1pm: float


def curvature_nodes(elements, kappa_start: float = 0.0):
    """Arc-length nodes (m) and curvature (1/m) at the element ends, starting at kappa_start.

    A Straight or Arc after a different curvature starts with a jump (a duplicate s is
    avoided by requiring continuity: use a Clothoid to change curvature).
    """
    s, k = [0.0], [float(kappa_start)]
    for el in elements:
        if not el.length_m > 0.0:
            raise ValueError(f"{el}: length must be > 0 m")
        target = {Straight: 0.0}.get(type(el))
        if isinstance(el, Arc):
            target = el.kappa_1pm
        if target is not None and abs(target - k[-1]) > 1e-12:
            raise ValueError(f"{el}: curvature jumps from {k[-1]} to {target} 1/m; "
                             "insert a Clothoid")
        end = el.kappa_end_1pm if isinstance(el, Clothoid) else k[-1]
        s.append(s[-1] + el.length_m)
        k.append(float(end))
    return np.array(s), np.array(k)


def build_strip(elements, *, width_left: float, width_right: float, kappa_start: float = 0.0,
                x0: float = 0.0, y0: float = 0.0, psi0: float = 0.0, closed: bool = False,
                name: str = "strip", source: str = "built from elements",
                ds: float | None = None) -> Track:
    """Track from elements with constant widths (m), start pose (m, m, rad).

    ds (m), if given, subdivides elements so node spacing is <= ds (geometry unchanged).
    """
    s, k = curvature_nodes(elements, kappa_start)
    if ds is not None:
        fine = [np.linspace(a, b, max(int(np.ceil((b - a) / ds)), 1) + 1)[:-1]
                for a, b in zip(s[:-1], s[1:], strict=True)]
        sf = np.concatenate(fine + [s[-1:]])
        k, s = np.interp(sf, s, k), sf
    ones = np.ones_like(s)
    return Track(s, k, width_left * ones, width_right * ones, x0=x0, y0=y0, psi0=psi0,
                 closed=closed, name=name, source=source)
