"""Equations of motion of the kite, tether and winch (docs/model.md §7): ṗ = v, m v̇ = F, l̇_t = v_ro,
v̇_ro = a. One numba function fills ẏ for a state y; the implicit residual is R = ẏ - f(y).

State layout (n tether segments, N = n - 1 + 6 moving particles; free flight n = 0, N = 6):
    y = [positions (N, 3) | velocities (N, 3) | l_t | v_ro]
particles 0 .. n-2 are the tether's tp1 .. tp(n-1), then the kite's m0 .. m5 (m0 = tpn). The
ground particle tp0 is fixed at the origin and not a state.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .aero_forces import (body_axes, dihedral_axes, flap_angle, flow_angle, fuselage_drag,
                           moment_couple, parasite_drag, surface_force, tail_downwash_angle)
from .atmosphere import air_density, wind_factor, wind_factor_slope
from .ground import ground_force
from .kernel import kernel
from .tether import (spring_damper_force, tether_particle_mass, tether_segment_drag,
                     tether_segment_force, tether_segment_length, tether_segment_stiffness)
from .winch import winch_acceleration

GRAVITY = 9.81
N_KITE = 6
# Inputs of one step, an array the residual reads (set once per step, never inside it).
IN_AILERON, IN_ELEVATOR, IN_RUDDER, IN_V_SET, IN_BRAKE = range(5)
IN_FORCE = 5          # 5:8 an external force on m0 (world, N): a measured tether's pull in a replay
N_INPUTS = 8
# Per-surface diagnostics the force evaluation writes: α_eff, C_L, C_D, C_M, |v_a,proj|.
SURF_ALPHA, SURF_CL, SURF_CD, SURF_CM, SURF_SPEED = range(5)
N_SURFACE_DIAG = 5
# Scalars of the force evaluation: tether tension at the ground and at the kite, fuselage C_f,
# the number of particles on the ground and the ground's normal force on the kite.
DIAG_GROUND_FORCE, DIAG_KITE_TETHER_FORCE, DIAG_FUSELAGE_CF, DIAG_ON_GROUND, DIAG_KITE_GROUND = range(5)
N_DIAG = 5


class WindField(NamedTuple):
    """The wind profile of the model (§5.4): v_w(z) = v_ref wind_factor(z) along `direction`.
    Numbers only, kept apart from ModelArrays: the functions evaluated per particle receive a
    few numbers instead of the whole model (numba hands a tuple over field by field), and no
    array whose reference count each use would update."""
    v_ref: float
    direction: tuple               # (3 floats) the wind's direction in the world frame: x_W
    profile: int
    z_ref: float
    z0: float
    alpha: float
    k_profile: float


class ModelArrays(NamedTuple):
    """Everything constant the equations need, as numba-friendly arrays and numbers."""
    n_segments: int
    kite_masses: np.ndarray        # (6,)
    links: np.ndarray              # (13, 2) int
    rest_lengths: np.ndarray       # (13,)
    link_stiffness: float
    link_damping: float
    tether_diameter: float
    tether_density: float
    tether_drag_coefficient: float
    tether_unit_stiffness: float
    tether_unit_damping: float
    tables: np.ndarray             # (3, N, 3): wing, HT, VT [cl, cd, cm]
    # per surface, 4 floats each (tuples, not arrays: see vec3): right half, left half, HT, VT
    surface_area: tuple            # m² (the VT a single fin)
    surface_chord: tuple           # mean aerodynamic chords, m
    surface_incidence: tuple       # rad
    flap_fraction: tuple
    flap_tau: tuple                # thin-aerofoil flap factor τ; 0: the flat plate
    flap_effectiveness: tuple      # a factor on each flap angle
    tail_downwash: float           # κ of ε = κ 2 C_L,w / (π AR_w); 0: none
    wing_aspect_ratio: float
    tail_q_ratio: float            # η_t = q_HT / q
    fin_q_ratio: float             # η_v (1 - dσ/dβ) at the fin
    parasite_drag_area: float      # C_D S on m0, m²
    dihedral: float                # wing dihedral, rad
    fuselage_wetted_area: float    # 0: no fuselage
    fuselage_form_factor: float
    fuselage_length: float
    wind: WindField                # the wind profile (a small tuple: cheap to hand to a function)
    rho_0: float
    gravity: float
    winch: np.ndarray              # WinchParameters.packed()
    ground: np.ndarray             # GroundContact.packed(): ω², 2ζω, μ, v_ε


def state_size(n_segments: int) -> int:
    """Length of y: positions and velocities of every moving particle, l_t and v_ro."""
    return 6 * moving_particles(n_segments) + 2


def moving_particles(n_segments: int) -> int:
    """Tether particles tp1 .. tp(n-1) and the six kite particles."""
    return max(n_segments - 1, 0) + N_KITE


@njit(cache=True, inline='always')
def wind_velocity(z, wind):
    """Wind speed at height z of the WindField `wind` (§5.4)."""
    return wind.v_ref * wind_factor(z, wind.profile, wind.z_ref, wind.z0, wind.alpha,
                                    wind.k_profile)


@kernel
def wind_velocity_slope(z, wind):
    """dv_w/dz at height z (the wind shear, for the analytic Jacobian)."""
    return wind.v_ref * wind_factor_slope(z, wind.profile, wind.z_ref, wind.z0, wind.alpha,
                                          wind.k_profile)


@njit(cache=True, inline='always')
def wind_at(z, wind):
    """The wind at height z as a 3-tuple: v_w(z) along the wind's direction (x_W; any 3-D
    direction in the replay of a flight log, Simulator.set_wind)."""
    speed = wind_velocity(z, wind)
    return (speed * wind.direction[0], speed * wind.direction[1], speed * wind.direction[2])


@njit(cache=True, inline='always')
def wind_vector(z, wind, out):
    """wind_at(z, wind) into out."""
    out[0], out[1], out[2] = wind_at(z, wind)


@njit(cache=True, inline='always')
def vec3(a, i):
    """Row i of an (N, 3) array as a 3-tuple. The force loops read particles this way: a value
    costs nothing, where each view a[i] costs two atomic reference-count updates, which took
    more than half of the solver's compiled time (perf, scripts/benchmark.py solvers)."""
    return (a[i, 0], a[i, 1], a[i, 2])


ORIGIN = (0.0, 0.0, 0.0)   # the fixed ground particle tp0


@njit(cache=True, inline='always')
def particle_masses(tether_length, m, masses):
    """Masses of the moving particles (§5.5): inner tether particles m_tp, and m0 carrying the
    kite's m0 plus half a tether particle (tpn is merged with it)."""
    n = m.n_segments
    ko = max(n - 1, 0)
    m_tp = 0.0
    if n > 0:
        m_tp = tether_particle_mass(tether_segment_length(tether_length, n), m.tether_diameter,
                                    m.tether_density)
    for i in range(ko):
        masses[i] = m_tp
    kite_masses = m.kite_masses
    for i in range(N_KITE):
        masses[ko + i] = kite_masses[i]
    masses[ko] += 0.5 * m_tp


@njit(cache=True, inline='always')
def gravity_forces(masses, g, forces):
    """Weight of every particle, -m g e_z (§5.7)."""
    for i in range(masses.shape[0]):
        forces[i, 2] -= masses[i] * g


@njit(cache=True, inline='always')
def ground_forces(pos, vel, masses, ko, m, forces, diag):
    """The ground under every moving particle (docs/model.md §5.3): the count of particles on
    it and the normal force on the kite's into diag."""
    g = m.ground
    for i in range(masses.shape[0]):
        if pos[i, 2] < 0.0:
            f_n = ground_force(pos[i], vel[i], masses[i], g[0], g[1], g[2], g[3], forces[i])
            if f_n > 0.0:
                diag[DIAG_ON_GROUND] += 1.0
                if i >= ko:
                    diag[DIAG_KITE_GROUND] += f_n


@njit(cache=True, inline='always')
def kite_link_forces(pos, vel, ko, m, buf, forces):
    """The 13 spring-dampers of the kite, equally stiff in tension and compression (§5.1.2)."""
    links, rest_lengths = m.links, m.rest_lengths     # out of the loop: see vec3
    for k in range(links.shape[0]):
        i, j = ko + links[k, 0], ko + links[k, 1]
        spring_damper_force(vec3(pos, i), vec3(pos, j), vec3(vel, i), vec3(vel, j),
                            rest_lengths[k], m.link_stiffness, m.link_damping, buf)
        for c in range(3):
            forces[j, c] += buf[c]
            forces[i, c] -= buf[c]


@njit(cache=True, inline='always')
def tether_forces(pos, vel, tether_length, m, buf, forces, diag):
    """The reeling tether (§5.5): n segments from the fixed ground particle to m0, springs and
    dampers scaled with the segment length, perpendicular drag split to the segment ends.
    Writes the tension at the ground and at the kite into diag."""
    tether_spring_forces(pos, vel, tether_length, m, buf, forces, diag)
    tether_drag_forces(pos, vel, m, buf, forces, 0, m.n_segments)


@njit(cache=True, inline='always')
def tether_spring_forces(pos, vel, tether_length, m, buf, forces, diag):
    """The segments' spring-dampers (eq 5.23), which only pull, with length-scaled k_s, k_d
    (§5.5); the tension at the ground and at the kite into diag."""
    n = m.n_segments
    l_s = tether_segment_length(tether_length, n)
    k_s, k_d = tether_segment_stiffness(l_s, m.tether_unit_stiffness, m.tether_unit_damping)
    for j in range(n):
        a, b = j - 1, j        # particle indices of the segment's ends; a = -1 is the ground
        p_a = ORIGIN if a < 0 else vec3(pos, a)
        v_a = ORIGIN if a < 0 else vec3(vel, a)
        tension = tether_segment_force(p_a, vec3(pos, b), v_a, vec3(vel, b), l_s, k_s, k_d, buf)
        if j == 0:
            diag[DIAG_GROUND_FORCE] = tension
        if j == n - 1:
            diag[DIAG_KITE_TETHER_FORCE] = tension
        for c in range(3):
            forces[b, c] += buf[c]
            if a >= 0:
                forces[a, c] -= buf[c]


@njit(cache=True, inline='always')
def tether_drag_forces(pos, vel, m, buf, forces, first, last):
    """Perpendicular drag of segments first .. last-1 (eq 5.26-5.28), half on each end."""
    for j in range(first, last):
        a, b = j - 1, j
        p_a = ORIGIN if a < 0 else vec3(pos, a)
        v_a = ORIGIN if a < 0 else vec3(vel, a)
        z_mid = 0.5 * (p_a[2] + pos[b, 2])
        tether_segment_drag(p_a, vec3(pos, b), v_a, vec3(vel, b), wind_at(z_mid, m.wind),
                            air_density(z_mid, m.rho_0), m.tether_diameter,
                            m.tether_drag_coefficient, buf)
        for c in range(3):
            forces[b, c] += 0.5 * buf[c]
            if a >= 0:
                forces[a, c] += 0.5 * buf[c]


@njit(cache=True, inline='always')
def apparent_wind_of(p, v, wind):
    """v_a = v_w(z) - v at a particle (§5.2), as a 3-tuple."""
    w = wind_at(p[2], wind)
    return (w[0] - v[0], w[1] - v[1], w[2] - v[2])


@njit(cache=True, inline='always')
def apparent_wind(p, v, wind, out):
    """apparent_wind_of(p, v, wind) into out."""
    out[0], out[1], out[2] = apparent_wind_of(p, v, wind)


@njit(cache=True, inline='always')
def surface_flap_angle(s, inputs, m):
    """The α its flap adds to surface s (aero_forces.flap_angle): the ailerons ± by side
    (s = 0 right, 1 left), the elevator, and the rudder, whose trailing edge left takes from
    the fin's α (its sideslip)."""
    if s == 3:
        return -flap_angle(inputs[IN_RUDDER], m.flap_fraction[s], m.flap_tau[s],
                           m.flap_effectiveness[s])
    command = inputs[IN_ELEVATOR] if s == 2 else (1.0 if s == 0 else -1.0) * inputs[IN_AILERON]
    return flap_angle(command, m.flap_fraction[s], m.flap_tau[s], m.flap_effectiveness[s])


@njit(cache=True, inline='always')
def surface_area(s, m):
    """Surface s's area times its dynamic-pressure ratio (the tail's η_t, the fin's η_v)."""
    if s == 2:
        return m.surface_area[s] * m.tail_q_ratio
    if s == 3:
        return m.surface_area[s] * m.fin_q_ratio
    return m.surface_area[s]


@njit(cache=True, inline='always')
def kite_aerodynamic_forces(pos, vel, ko, inputs, m, axes, forces, surf):
    """Lift, drag and moment of the four surfaces, the moment couples on m1/m4 and the fuselage
    drag (docs/model.md §3). `axes` (5, 3) receives e_x, e_y, e_z and the dihedral axes' scratch;
    `surf` (4, N_SURFACE_DIAG) receives each surface's α_eff, C_L, C_D, C_M, |v_a,proj|."""
    e_x, e_y, e_z, e_ys, e_zs = axes[0], axes[1], axes[2], axes[3], axes[4]
    body_axes(vec3(pos, ko + 1), vec3(pos, ko + 2), vec3(pos, ko + 3), vec3(pos, ko + 4),
              e_x, e_y, e_z)
    f_nose, f_tail = forces[ko + 1], forces[ko + 4]
    d14 = math.sqrt((pos[ko + 4, 0] - pos[ko + 1, 0]) ** 2 + (pos[ko + 4, 1] - pos[ko + 1, 1]) ** 2
                    + (pos[ko + 4, 2] - pos[ko + 1, 2]) ** 2)
    wing_cl = 0.0
    for s in range(4):
        i = ko + 2 + s
        v_a = apparent_wind_of(vec3(pos, i), vec3(vel, i), m.wind)
        rho = air_density(pos[i, 2], m.rho_0)
        area = surface_area(s, m)
        if s < 2:      # wing halves (s = 0 right, 1 left): dihedral axes
            dihedral_axes(e_y, e_z, m.dihedral, 1.0 if s == 0 else -1.0, e_ys, e_zs)
            alpha, speed = flow_angle(v_a, e_x, e_zs)
            alpha += surface_flap_angle(s, inputs, m)
            table = m.tables[0]
            lift_axis = (e_ys[0], e_ys[1], e_ys[2])
        elif s == 2:   # horizontal tail: body axes, in the wing's downwash
            alpha, speed = flow_angle(v_a, e_x, e_z)
            alpha += surface_flap_angle(s, inputs, m)
            alpha -= tail_downwash_angle(wing_cl, m.tail_downwash, m.wing_aspect_ratio)
            table = m.tables[1]
            lift_axis = (e_y[0], e_y[1], e_y[2])
        else:          # vertical tail: sideslip in the xy plane
            alpha, speed = flow_angle(v_a, e_x, e_y)
            alpha += surface_flap_angle(s, inputs, m)
            table = m.tables[2]
            lift_axis = (-e_z[0], -e_z[1], -e_z[2])
        alpha += m.surface_incidence[s]
        cl, cd, cm = surface_force(v_a, lift_axis, alpha, speed, rho, area, table, forces[i])
        if s < 2:
            wing_cl += 0.5 * cl       # the wing's C_L: the mean of its halves' (equal areas)
        moment = 0.5 * rho * speed * speed * area * cm * m.surface_chord[s]
        if s < 2:
            moment *= math.cos(m.dihedral)
            moment_couple(moment, e_z, d14, f_nose, f_tail)
        elif s == 2:
            moment_couple(moment, e_z, d14, f_nose, f_tail)
        else:
            moment_couple(moment, e_y, d14, f_nose, f_tail)
        surf[s, SURF_ALPHA], surf[s, SURF_CL], surf[s, SURF_CD] = alpha, cl, cd
        surf[s, SURF_CM], surf[s, SURF_SPEED] = cm, speed


@kernel
def particle_forces(y, inputs, m, w):
    """Total force on every moving particle into w.forces; fills the diagnostics too."""
    n_p = w.masses.shape[0]
    pos = y[0:3 * n_p].reshape((n_p, 3))
    vel = y[3 * n_p:6 * n_p].reshape((n_p, 3))
    tether_length = y[6 * n_p]
    ko = n_p - N_KITE
    w.forces[:, :] = 0.0
    particle_masses(tether_length, m, w.masses)
    gravity_forces(w.masses, m.gravity, w.forces)
    kite_link_forces(pos, vel, ko, m, w.buf, w.forces)
    w.diag[:] = 0.0
    ground_forces(pos, vel, w.masses, ko, m, w.forces, w.diag)
    if m.n_segments > 0:
        tether_forces(pos, vel, tether_length, m, w.buf, w.forces, w.diag)
    kite_air_forces(pos, vel, ko, inputs, m, w)
    forces = w.forces
    for c in range(3):
        forces[ko, c] += inputs[IN_FORCE + c]


@njit(cache=True, inline='always')
def kite_air_forces(pos, vel, ko, inputs, m, w):
    """The surfaces' forces and couples and the fuselage drag, added into w.forces."""
    kite_aerodynamic_forces(pos, vel, ko, inputs, m, w.axes, w.forces, w.surfaces)
    if m.parasite_drag_area > 0.0 or m.fuselage_wetted_area > 0.0:
        v_a = apparent_wind_of(vec3(pos, ko), vec3(vel, ko), m.wind)
        rho = air_density(pos[ko, 2], m.rho_0)
        if m.parasite_drag_area > 0.0:
            parasite_drag(v_a, rho, m.parasite_drag_area, w.forces[ko])
        if m.fuselage_wetted_area > 0.0:
            w.diag[DIAG_FUSELAGE_CF] = fuselage_drag(v_a, rho, m.fuselage_wetted_area,
                                                     m.fuselage_form_factor, m.fuselage_length,
                                                     w.forces[ko])


@kernel
def kite_air_force_total(y, inputs, m, w, out):
    """Sum of the aerodynamic forces on the kite (surfaces and fuselage), into out (3,)."""
    n_p = w.masses.shape[0]
    pos = y[0:3 * n_p].reshape((n_p, 3))
    vel = y[3 * n_p:6 * n_p].reshape((n_p, 3))
    ko = n_p - N_KITE
    w.forces[:, :] = 0.0
    kite_air_forces(pos, vel, ko, inputs, m, w)
    out[:] = 0.0
    forces = w.forces
    for i in range(ko, n_p):
        for c in range(3):
            out[c] += forces[i, c]


@njit(cache=True, inline='always')
def state_derivative(y, inputs, m, w, yd):
    """ẏ = f(y) (§5.7-5.8): velocities, accelerations F/m, and the winch (§5b). Allocation-free."""
    particle_forces(y, inputs, m, w)
    forces, masses = w.forces, w.masses
    n_p = masses.shape[0]
    for i in range(n_p):
        for c in range(3):
            yd[3 * i + c] = y[3 * n_p + 3 * i + c]
            yd[3 * n_p + 3 * i + c] = forces[i, c] / masses[i]
    v_ro = y[6 * n_p + 1]
    if m.n_segments > 0:
        yd[6 * n_p] = v_ro
        yd[6 * n_p + 1] = winch_acceleration(v_ro, inputs[IN_V_SET], w.diag[DIAG_GROUND_FORCE],
                                             inputs[IN_BRAKE] > 0.5, m.winch)
    else:
        yd[6 * n_p] = 0.0
        yd[6 * n_p + 1] = 0.0


@kernel
def implicit_residual(y, yd, inputs, m, w, res):
    """R(t, y, ẏ) = ẏ - f(y) (§5.8), into res."""
    state_derivative(y, inputs, m, w, res)
    for k in range(res.shape[0]):
        res[k] = yd[k] - res[k]


class Workspace(NamedTuple):
    """Preallocated buffers of one model evaluation (and its diagnostics)."""
    forces: np.ndarray     # (N, 3)
    masses: np.ndarray     # (N,)
    buf: np.ndarray        # (3,) scratch: one spring's or segment's force
    axes: np.ndarray       # (5, 3) e_x, e_y, e_z, wing-half axes
    surfaces: np.ndarray   # (4, N_SURFACE_DIAG)
    diag: np.ndarray       # (N_DIAG,)
    origin: np.ndarray     # (3,) zeros: the ground particle


def make_workspace(n_segments: int) -> Workspace:
    n_p = moving_particles(n_segments)
    return Workspace(np.zeros((n_p, 3)), np.zeros(n_p), np.zeros(3), np.zeros((5, 3)),
                     np.zeros((4, N_SURFACE_DIAG)), np.zeros(N_DIAG), np.zeros(3))
