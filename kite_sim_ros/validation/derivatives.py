"""Stability and control derivatives of a kite model (docs/validation.md, Stability derivatives):
the air's moment about the particle model's centre of mass, in the body axes (FRD), of a trimmed
glide in still air, differentiated by central differences in the flow angles, the body rates and
the deflections.

The moment is the sum of r_i x F_i over the six particles about their centre of mass with the
kite moving as a rigid body: the links' forces are central and cancel, the weight has no moment
about the cg, what is left is the air's. Coefficients: C_l = L / (q S b), C_m = M / (q S c),
C_n = N / (q S b), with c = S / b; rates as p b / 2V, q c / 2V, r b / 2V (the convention of the
published derivatives: Malz et al. 2019 and Licitra et al. 2019, as awebox's ampyx_data.py has
them, in FRD).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from ..model.atmosphere import Environment, air_density
from ..model.dynamics import (IN_AILERON, IN_ELEVATOR, IN_RUDDER, N_INPUTS, make_workspace,
                              particle_forces)
from ..sim.initial_state import InitialState, pack_state
from ..sim.simulator import Simulator

HANDLING_AIRSPEED = 25.0          # m/s: the middle of the AP2's pumping cycles (16-37 m/s)
STEP = 1e-3                       # rad, rad/s (scaled to the rates' units) of the differences
ROWS = ("Cl_beta", "Cl_p", "Cl_r", "Cl_da", "Cm_alpha", "Cm_q", "Cm_de", "Cn_beta", "Cn_p",
        "Cn_r", "Cn_dr", "Cn_da")


class Derivatives:
    """One kite trimmed at one airspeed: its air moment in body axes for perturbed motions."""

    def __init__(self, kite, airspeed: float):
        """kite: a name, path or KiteDefinition; airspeed: of the trimmed glide, m/s."""
        self.sim = Simulator(kite, environment=Environment(v_ref=0.0), tether=None)
        obs = self.sim.reset(InitialState(trim_airspeed=airspeed))
        self.attitude, self.velocity = obs.attitude, obs.velocity.copy()
        self.offsets = self.sim.particles.positions @ self.attitude.T      # from m0, world
        self.origin = obs.position.copy()
        self.elevator = self.sim.trim_elevator
        self.airspeed, self.alpha = obs.airspeed, obs.angle_of_attack
        kite = self.sim.kite
        self.span, self.area = kite.wing.span, self.sim.wing_area
        self.chord = self.area / self.span
        self.q = 0.5 * air_density(self.origin[2]) * self.airspeed ** 2

    def moment(self, *, alpha=0.0, beta=0.0, rates=(0.0, 0.0, 0.0), deflections=(0.0, 0.0, 0.0)):
        """The air's moment about the cg in body axes (N m) with the air velocity turned by
        alpha about y_b and beta about z_b, the body rates (rad/s) and the deflections added
        to the trim (rad)."""
        positions, forces, masses, _ = self._particle_forces(alpha, beta, rates, deflections)
        cg = masses @ positions / np.sum(masses)
        return self.attitude.T @ np.sum(np.cross(positions - cg, forces), axis=0)

    def lift(self, alpha=0.0) -> float:
        """The air's force across the air velocity turned by alpha, in the plane of symmetry
        (N, > 0 up): the whole kite's lift, every surface's part in it."""
        _, forces, masses, velocity = self._particle_forces(alpha, 0.0, (0.0, 0.0, 0.0),
                                                            (0.0, 0.0, 0.0))
        weight = np.array([0.0, 0.0, -np.sum(masses) * self.sim.model.gravity])
        air = np.sum(forces, axis=0) - weight          # the forces hold the weight too
        up = np.cross(self.attitude[:, 1], velocity)        # y_b x v: FRD's -z, turned by alpha
        return float(air @ up / np.linalg.norm(up))

    def lift_slope_area(self) -> float:
        """S C_L,α of the whole kite (m²/rad): dL/dα over the dynamic pressure."""
        return (self.lift(STEP) - self.lift(-STEP)) / (2 * STEP * self.q)

    def _particle_forces(self, alpha, beta, rates, deflections):
        """The particles' positions (world), their forces with the weight (N), their masses
        and the turned air velocity (the arguments of moment)."""
        e = self.attitude
        # alpha = atan2(w, u), beta = asin(v / V) of the kite's velocity through still air
        turn = Rotation.from_rotvec(beta * e[:, 2]) * Rotation.from_rotvec(-alpha * e[:, 1])
        velocity = turn.apply(self.velocity)
        omega = e @ np.asarray(rates, float)
        y = pack_state(np.zeros((0, 3)), self.origin + self.offsets, np.zeros((0, 3)),
                       velocity + np.cross(omega, self.offsets), 0.0, 0.0)
        inputs = np.zeros(N_INPUTS)
        inputs[IN_AILERON] = deflections[0]
        inputs[IN_ELEVATOR] = self.elevator + deflections[1]
        inputs[IN_RUDDER] = deflections[2]
        w = make_workspace(0)
        particle_forces(y, inputs, self.sim.model, w)
        self.last_surfaces = w.surfaces.copy()     # (4, N_SURFACE_DIAG): α_eff, C_L, ...
        return y[:3 * len(w.masses)].reshape(-1, 3), w.forces.copy(), w.masses, velocity

    def coefficients(self, moment):
        """A moment in body axes (N m) as C_l, C_m, C_n: over q S b, q S c, q S b."""
        return moment / np.array([self.q * self.area * self.span, self.q * self.area * self.chord,
                                  self.q * self.area * self.span])

    def table(self) -> dict:
        """{name: coefficient derivative} (ROWS), per rad and per normalised rate."""
        b2v, c2v = self.span / (2 * self.airspeed), self.chord / (2 * self.airspeed)

        def d(**kwargs):
            (name, value), = kwargs.items()
            plus = self.moment(**{name: _scaled(value, STEP)})
            minus = self.moment(**{name: _scaled(value, -STEP)})
            return self.coefficients((plus - minus) / (2 * STEP))

        beta, alpha = d(beta=1.0), d(alpha=1.0)
        p, q, r = (d(rates=unit) for unit in np.eye(3))
        da, de, dr = (d(deflections=unit) for unit in np.eye(3))
        return {"Cl_beta": beta[0], "Cl_p": p[0] / b2v, "Cl_r": r[0] / b2v, "Cl_da": da[0],
                "Cm_alpha": alpha[1], "Cm_q": q[1] / c2v, "Cm_de": de[1],
                "Cn_beta": beta[2], "Cn_p": p[2] / b2v, "Cn_r": r[2] / b2v, "Cn_dr": dr[2],
                "Cn_da": da[2]}

    def handling(self):
        """The derivatives the autopilot's inner loops act through (control/handling.py), per
        rad and per rad/s."""
        from ..control.handling import Handling
        t = {name: float(value) for name, value in self.table().items()}
        b2v, c2v = self.span / (2 * self.airspeed), self.chord / (2 * self.airspeed)
        return Handling(roll_control=-t["Cl_da"], roll_damping=-t["Cl_p"] * b2v,
                        pitch_control=-t["Cm_de"], pitch_stiffness=-t["Cm_alpha"],
                        pitch_damping=-t["Cm_q"] * c2v, yaw_control=-t["Cn_dr"],
                        yaw_stiffness=t["Cn_beta"], yaw_damping=-t["Cn_r"] * b2v,
                        aileron_max=math.radians(self.sim.kite.wing.control.max_deflection_deg))


def _scaled(value, step):
    return step * np.asarray(value) if np.ndim(value) else step * value
