"""The ground (docs/model.md §5.3; not in the thesis, whose flights ended at the first touch): a
particle below z = 0 is held up by a spring-damper scaled with its mass and braked by Coulomb
friction, so that a slack tether lies on the ground and a kite may land; whether a touchdown is
a crash is the Simulator's call (GroundContact.crash_sink_speed). Numba-compiled, allocation-free."""
from __future__ import annotations

import math
from dataclasses import dataclass

from .fields import Checked, setting
from .kernel import kernel


@dataclass(frozen=True)
class GroundContact(Checked):
    """The ground under the kite and the tether. The contact's natural frequency sets how far a
    particle sinks under its weight, g / ω² (2.5 mm at 10 Hz); critically damped, it does not
    bounce."""
    frequency_hz: float = setting(10.0, "natural frequency of a particle on the ground, Hz",
                                  gt=0.0, le=100.0)
    damping_ratio: float = setting(1.0, "damping ratio of the contact", ge=0.0, le=10.0)
    friction: float = setting(0.5, "Coulomb friction coefficient μ (grass: about 0.5)", ge=0.0,
                              le=2.0)
    friction_speed: float = setting(0.1, "the friction is regularised below this sliding speed, "
                                    "m/s", gt=0.0)
    crash_sink_speed: float = setting(2.0, "a kite particle touching down faster than this "
                                      "downwards crashes the kite, m/s", gt=0.0)

    def packed(self) -> tuple[float, float, float, float]:
        """(ω², 2ζω, μ, v_ε) as ground_force takes them."""
        omega = 2.0 * math.pi * self.frequency_hz
        return omega * omega, 2.0 * self.damping_ratio * omega, self.friction, self.friction_speed


@kernel
def normal_force(z, v_z, mass, stiffness, damping):
    """F_n = max(0, m (ω² (-z) - 2ζω v_z)) below the ground (z < 0), else 0: it pushes only."""
    if z >= 0.0:
        return 0.0
    return max(mass * (stiffness * (-z) - damping * v_z), 0.0)


@kernel
def ground_force(p, v, mass, stiffness, damping, friction, friction_speed, out):
    """The ground's force on a particle at p moving at v, added into `out`: the normal force
    F_n up, and Coulomb friction against the horizontal velocity v_t, regularised,
    F_t = -μ F_n v_t / sqrt(|v_t|² + v_ε²). Returns F_n."""
    f_n = normal_force(p[2], v[2], mass, stiffness, damping)
    if f_n > 0.0:
        scale = -friction * f_n / math.sqrt(v[0] * v[0] + v[1] * v[1] + friction_speed ** 2)
        out[0] += scale * v[0]
        out[1] += scale * v[1]
        out[2] += f_n
    return f_n


@kernel
def ground_force_jacobian(p, v, mass, stiffness, damping, friction, friction_speed, jx, jv):
    """∂F/∂p into jx (3, 3) and ∂F/∂v into jv (3, 3) of ground_force (zero off the ground):
    ∂F_n/∂z = -m ω², ∂F_n/∂v_z = -2ζω m; F_t = -μ F_n g(v_t) with g = v_t / sqrt(|v_t|² + v_ε²),
    ∂g/∂v_t = (I (|v_t|² + v_ε²) - v_t v_tᵀ) / (|v_t|² + v_ε²)^(3/2)."""
    jx[:, :] = 0.0
    jv[:, :] = 0.0
    f_n = normal_force(p[2], v[2], mass, stiffness, damping)
    if f_n <= 0.0:
        return
    dfn_dz, dfn_dvz = -mass * stiffness, -mass * damping
    speed2 = v[0] * v[0] + v[1] * v[1] + friction_speed ** 2
    root = math.sqrt(speed2)
    jx[2, 2] = dfn_dz
    jv[2, 2] = dfn_dvz
    for a in range(2):
        g = v[a] / root
        jx[a, 2] = -friction * g * dfn_dz
        jv[a, 2] = -friction * g * dfn_dvz
        for b in range(2):
            dg = ((speed2 if a == b else 0.0) - v[a] * v[b]) / (speed2 * root)
            jv[a, b] = -friction * f_n * dg
