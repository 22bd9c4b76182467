"""Jacobian of the accelerations (docs/model.md §7) in second-order form, for the Radau IIA solver:
with x = (positions, l_t) and v = (velocities, v_ro), the blocks ∂a/∂x and ∂a/∂v of
a = (F_i / m_i, v̇_ro), each of size 3N + 1, row and column 3i + c for particle i, 3N for the
winch. All analytic: the spring-dampers (eq 5.23) with the tether's length-scaled rest length,
stiffness and masses (§5.5; a slack segment carries nothing), gravity, the ground (§5.3), the
winch (§6), and the air's forces (model/air_jacobian.py: the surfaces' lift, drag and moment
couples, the fuselage drag, §3, and the tether drag, eq 5.26-5.28). Allocation-free,
numba-compiled.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .air_jacobian import AirJacobianWorkspace, air_force_jacobian, make_air_jacobian_workspace
from .dynamics import DIAG_GROUND_FORCE, IN_BRAKE, IN_V_SET, N_KITE, ORIGIN, particle_forces, vec3
from .ground import ground_force, ground_force_jacobian
from .kernel import kernel
from .tether import (rope_tension, tether_particle_mass, tether_segment_length,
                     tether_segment_stiffness)
from .winch import winch_acceleration_derivatives

class JacobianWorkspace(NamedTuple):
    air: AirJacobianWorkspace  # the air's forces' tangents
    kx: np.ndarray         # (3, 3) ∂F/∂s of one spring-damper
    kv: np.ndarray         # (3, 3) ∂F/∂ṡ
    unit: np.ndarray       # (3,) ŝ
    grad: np.ndarray       # (3,) ∂|F|/∂s


def make_jacobian_workspace() -> JacobianWorkspace:
    """The Jacobian's buffers (the same for every tether)."""
    return JacobianWorkspace(make_air_jacobian_workspace(), np.zeros((3, 3)), np.zeros((3, 3)),
                             np.zeros(3), np.zeros(3))


@njit(cache=True, inline='always')
def spring_damper_jacobian(p_i, p_j, v_i, v_j, rest_length, k_s, k_d, rope, jw):
    """Derivatives of the force F = g ŝ on j of the spring-damper i→j (eq 5.23), s = p_i - p_j,
    with the spring's part S = k_s(|s| - l) and the damper's D = k_d ŝ·ṡ: g = S + D for a link,
    g = T(S, D) for a `rope` (a tether segment, rope_tension). With ∂S/∂s = k_s ŝ,
    ∂D/∂s = (k_d/|s|)(ṡ - (ŝ·ṡ)ŝ) and ∂D/∂ṡ = k_d ŝ: jw.grad = ∂g/∂s, jw.kx = ∂F/∂s =
    ŝ ⊗ ∂g/∂s + (g/|s|)(I - ŝŝᵀ), jw.kv = ∂F/∂ṡ = ŝ ⊗ ∂g/∂ṡ, ŝ in jw.unit. Returns g,
    ∂g/∂S, ∂g/∂D (1, 1 for a link), ŝ·ṡ and |s|."""
    u, grad, kx, kv = jw.unit, jw.grad, jw.kx, jw.kv
    length = math.sqrt((p_i[0] - p_j[0]) ** 2 + (p_i[1] - p_j[1]) ** 2 + (p_i[2] - p_j[2]) ** 2)
    for c in range(3):
        u[c] = (p_i[c] - p_j[c]) / length
    rate = 0.0
    for c in range(3):
        rate += u[c] * (v_i[c] - v_j[c])
    spring, damper = k_s * (length - rest_length), k_d * rate
    if rope:
        g, dg_ds, dg_dd = rope_tension(spring, damper)
    else:
        g, dg_ds, dg_dd = spring + damper, 1.0, 1.0
    for c in range(3):
        grad[c] = dg_ds * k_s * u[c] + dg_dd * k_d / length * ((v_i[c] - v_j[c]) - rate * u[c])
    for c in range(3):
        for d in range(3):
            kx[c, d] = u[c] * grad[d] + g / length * ((1.0 if c == d else 0.0) - u[c] * u[d])
            kv[c, d] = dg_dd * k_d * u[c] * u[d]
    return g, dg_ds, dg_dd, rate, length


@njit(cache=True, inline='always')
def add_spring_blocks(i, j, masses, jw, jx, jv):
    """The blocks of one spring-damper i→j into ∂a/∂x and ∂a/∂v; i < 0 is the fixed ground."""
    kxs, kvs = jw.kx, jw.kv          # out of the loop (dynamics.vec3)
    for c in range(3):
        for d in range(3):
            kx, kv = kxs[c, d], kvs[c, d]
            jx[3 * j + c, 3 * j + d] -= kx / masses[j]
            jv[3 * j + c, 3 * j + d] -= kv / masses[j]
            if i >= 0:
                jx[3 * j + c, 3 * i + d] += kx / masses[j]
                jv[3 * j + c, 3 * i + d] += kv / masses[j]
                jx[3 * i + c, 3 * i + d] -= kx / masses[i]
                jv[3 * i + c, 3 * i + d] -= kv / masses[i]
                jx[3 * i + c, 3 * j + d] += kx / masses[i]
                jv[3 * i + c, 3 * j + d] += kv / masses[i]


@kernel
def spring_jacobian(pos, vel, tether_length, v_ro, inputs, m, w, jw, jx, jv):
    """Kite links, tether segments (with their dependence on l_t through l_s = l_t/n,
    k = c/l_s, k_d = d/l_s) and the winch's dependence on the ground tension."""
    n_p = w.masses.shape[0]
    ko = n_p - N_KITE
    n3 = 3 * n_p
    masses, unit, forces = w.masses, jw.unit, w.forces     # out of the loops (dynamics.vec3)
    links, rest_lengths = m.links, m.rest_lengths
    for k in range(links.shape[0]):
        i, j = ko + links[k, 0], ko + links[k, 1]
        spring_damper_jacobian(vec3(pos, i), vec3(pos, j), vec3(vel, i), vec3(vel, j),
                               rest_lengths[k], m.link_stiffness, m.link_damping, False, jw)
        add_spring_blocks(i, j, masses, jw, jx, jv)
    n = m.n_segments
    if n == 0:
        return
    l_s = tether_segment_length(tether_length, n)
    k_s, k_d = tether_segment_stiffness(l_s, m.tether_unit_stiffness, m.tether_unit_damping)
    da_dv, da_df = winch_acceleration_derivatives(v_ro, inputs[IN_V_SET], w.diag[DIAG_GROUND_FORCE],
                                                  inputs[IN_BRAKE] > 0.5, m.winch)
    for j in range(n):
        a, b = j - 1, j
        p_a = ORIGIN if a < 0 else vec3(pos, a)
        v_a = ORIGIN if a < 0 else vec3(vel, a)
        g, dg_ds, dg_dd, rate, length = spring_damper_jacobian(p_a, vec3(pos, b), v_a,
                                                               vec3(vel, b), l_s, k_s, k_d, True,
                                                               jw)
        add_spring_blocks(a, b, masses, jw, jx, jv)
        # F_b = g ŝ, F_a = -F_b; ∂g/∂l_t through S = k_s(|s| - l_s) and D = k_d ŝ·ṡ, with
        # l_s = l_t/n, k_s = c/l_s, k_d = d/l_s
        dg_dl = (dg_ds * (-k_s / tether_length * (length - l_s) - k_s / n)
                 - dg_dd * k_d / tether_length * rate)
        for c in range(3):
            jx[3 * b + c, n3] += unit[c] * dg_dl / masses[b]
            if a >= 0:
                jx[3 * a + c, n3] -= unit[c] * dg_dl / masses[a]
        if j == 0:   # the winch feels the ground tension g of this segment, s = 0 - p_b
            grad = jw.grad
            for d in range(3):
                jx[n3, 3 * b + d] -= da_df * grad[d]
                jv[n3, 3 * b + d] -= da_df * dg_dd * k_d * unit[d]
            jx[n3, n3] += da_df * dg_dl
    jv[n3, n3] += da_dv
    # the tether particles' masses grow with l_t: ∂(F/m)/∂l_t gains (∂F/∂l_t - a ∂m/∂l_t)/m, with
    # ∂F/∂l_t from the forces that scale with the mass: gravity and the ground's (∝ m)
    dm_tp = tether_particle_mass(l_s, m.tether_diameter, m.tether_density) / tether_length
    gp = m.ground
    ground = jw.grad
    for i in range(ko + 1):
        dm = dm_tp if i < ko else 0.5 * dm_tp
        ground[:] = 0.0
        ground_force(vec3(pos, i), vec3(vel, i), masses[i], gp[0], gp[1], gp[2], gp[3], ground)
        for c in range(3):
            accel = forces[i, c] / masses[i]
            gravity = -m.gravity * dm if c == 2 else 0.0
            proportional = gravity + ground[c] / masses[i] * dm
            jx[3 * i + c, n3] += (proportional - accel * dm) / masses[i]


@kernel
def ground_jacobian(pos, vel, masses, m, jw, jx, jv):
    """The ground's blocks (docs/model.md §5.3): each particle on it, its own 3 x 3."""
    g = m.ground
    for i in range(masses.shape[0]):
        if pos[i, 2] >= 0.0:
            continue
        ground_force_jacobian(pos[i], vel[i], masses[i], g[0], g[1], g[2], g[3], jw.kx, jw.kv)
        for c in range(3):
            for d in range(3):
                jx[3 * i + c, 3 * i + d] += jw.kx[c, d] / masses[i]
                jv[3 * i + c, 3 * i + d] += jw.kv[c, d] / masses[i]


@kernel
def acceleration_jacobian_blocks(y, inputs, m, w, jw, jx, jv):
    """∂a/∂x into jx and ∂a/∂v into jv at the model state y (layout of dynamics.py)."""
    n_p = w.masses.shape[0]
    n3 = 3 * n_p
    pos = y[0:n3].reshape((n_p, 3))
    vel = y[n3:2 * n3].reshape((n_p, 3))
    particle_forces(y, inputs, m, w)
    jx[:, :] = 0.0
    jv[:, :] = 0.0
    spring_jacobian(pos, vel, y[2 * n3], y[2 * n3 + 1], inputs, m, w, jw, jx, jv)
    ground_jacobian(pos, vel, w.masses, m, jw, jx, jv)
    air_force_jacobian(pos, vel, inputs, m, w.masses, w.origin, jw.air, jx, jv)
