"""The virtual rider's speed loop (docs/rider.md, "The speed loop"): the in-plane drive's
speed controller on the multibody layout's geometry, with its load guard at a steady turn's
apparent gravity and the machine's pitch geometry; F >= 0 drives the rear wheel, F < 0 brakes
both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from moto_exu.inplane.controller import LOAD_MARGIN, SpeedController
from moto_exu.inplane.drive import DriveSample
from moto_exu.multibody import contact
from moto_exu.multibody.layout import Layout
from moto_exu.multibody.senses import WHEELS


@dataclass(frozen=True)
class SpeedLaw:
    """The in-plane drive's speed controller (:class:`moto_exu.inplane.drive.SpeedController`:
    its PD law ``F = Bf + Br + m (kp e_x + kd e_u)``, its load guard and its rear-grip limit)
    on the layout's geometry. e_x is the distance behind the manoeuvre along its path (m),
    e_u its speed less the machine's (m/s); the load guard keeps each wheel's quasi-static
    load above ``load_margin`` of ``m g* - L`` with the apparent gravity of a steady turn at
    the machine's roll, ``g* = g / cos(roll)``. F >= 0 is the drive torque ``F R_r`` at the
    rear wheel; F < 0 are the brake demands (N m)."""

    controller: SpeedController
    rear_radius: float  # m, the rear wheel's rolling radius
    g: float  # m/s^2

    @classmethod
    def of(cls, layout: Layout, kp: float, kd: float, load_margin: float = LOAD_MARGIN,
           rear_grip: float = 0.0) -> SpeedLaw:
        """The law for ``layout`` with the gains ``kp`` (1/s^2) and ``kd`` (1/s), the load
        guard's ``load_margin`` (1; 0: none) and the rear braking held within ``rear_grip``
        (1; 0: none) of the elastic rear tyre's adherence at its quasi-static load (a
        motorcycle file's ``inplane.ctrl_rear_grip``)."""
        rear, front = contact.static_loads(layout)
        com, hub = layout.com(), layout.front_wheel.body.com
        aero = layout.aero
        radius = {w: getattr(layout, w).radius + getattr(layout, w).crown for w in WHEELS}
        elastic = layout.rear_wheel.elastic
        half_rho = 0.0 if aero is None else 0.5 * aero.rho
        controller = SpeedController(
            m=layout.mass(), kp=kp, kd=kd, R_f=radius["front_wheel"],
            R_r=radius["rear_wheel"], r_c=radius["rear_wheel"],  # tension x r_c: the torque
            static_front_share=front / (rear + front), b=float(com[0]), h=float(-com[2]),
            p=float(hub[0]), h_aero=0.0 if aero is None else -aero.centre[1],
            half_rho_CdA=0.0 if aero is None else half_rho * aero.CdA,
            half_rho_CzA=0.0 if aero is None else half_rho * aero.CzA,
            load_margin=load_margin, rear_grip=rear_grip if elastic is not None else 0.0,
            mu_peak=0.0 if elastic is None else elastic.fa)
        return cls(controller, radius["rear_wheel"], layout.g)

    @property
    def speed_gain(self) -> float:
        """The linear law's drive torque per unit speed error, ``R_r m kd``, N m s/m."""
        return self.controller.r_c * self.controller.m * self.controller.kd

    def torques(self, Bf: float, Br: float, e_x: float, e_u: float, u_ref: float,
                speed: float, roll: float, geometry: tuple[float, float, float] | None = None
                ) -> tuple[float, float, float]:
        """(drive, brake_front, brake_rear), N m, at the manoeuvre's rim forces ``Bf``,
        ``Br`` (N), the errors e_x (m) and e_u (m/s), its speed ``u_ref`` and the machine's
        ``speed`` (m/s) and ``roll`` (rad); the load guard at a steady turn's apparent
        gravity g / cos(roll) and the machine's ``geometry`` (b, h, p:
        :func:`pitch_geometry`; None: the layout's at rest). The in-plane drive's g* formula
        on the measured yaw rate would carry the weave's yaw oscillation times the speed into
        the quasi-static balance (docs/rider.md, "The speed loop")."""
        sample = DriveSample(g_star=self.g / math.cos(roll), u=u_ref, x_ref=e_x, Bf=Bf, Br=Br,
                             g_long=0.0)
        c = self.controller.controls_at(sample, 0.0, u_ref - e_u, geometry)
        return c.Tc * self.controller.r_c, c.brake_f, c.brake_r


def pitch_geometry(com, rear_contact, front_contact) -> tuple[float, float, float]:
    """(b, h, p), m: the centre of mass's distance ``b`` along the line through the contact
    points from the rear one, its distance ``h`` from that line (in the machine's leaning
    plane: the in-plane balance's CoM height) and the contacts' distance ``p``; points in
    any one frame."""
    rear = np.asarray(rear_contact, dtype=float)
    line = np.asarray(front_contact, dtype=float) - rear
    p = float(np.linalg.norm(line))
    d = np.asarray(com, dtype=float) - rear
    b = float(d @ line) / p
    return b, float(np.linalg.norm(d - b * line / p)), p
