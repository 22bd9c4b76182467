"""Analytic derivatives of the air's forces for the Jacobian (model/jacobian.py): the surfaces'
lift, drag and moment couples, the parasite and fuselage drag (docs/model.md §3) and the tether's
drag (eq 5.26-5.28), by forward-mode differentiation written out: every intermediate carries its
tangent, the row of its derivatives over the coordinates the force depends on.

- The kite: over its own 36 coordinates, column 3k + c the position of kite particle k (m0..m5)
  and KITE_VELOCITY + 3k + c its velocity. The body axes follow p1..p4 (eq 5.33-5.35), each
  surface's apparent wind its own particle's velocity and height (the wind's shear and the air's
  density), the tail's angle of attack the wing's lift through the downwash.
- A tether segment: over its ends' 12 coordinates, positions then velocities of the near end
  and of the far one.

The table lookups are piecewise linear (aero_tables.aero_lookup): their slopes are those of the
interval holding α, as a difference quotient inside the interval would give. Allocation-free,
numba-compiled; replaces the coloured central differences, whose 72 evaluations of the kite's
forces cost 0.27 ms per Jacobian (scripts/benchmark.py solvers, 6 segments).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .aero_forces import skin_friction, tail_downwash_angle
from .aero_tables import aero_lookup, aero_lookup_slopes
from .atmosphere import DENSITY_SCALE_HEIGHT, air_density
from .dynamics import (N_KITE, surface_area, surface_flap_angle, wind_vector,
                       wind_velocity_slope)
from .kernel import kernel

KITE_COLUMNS = 6 * N_KITE          # positions then velocities of m0..m5
KITE_VELOCITY = 3 * N_KITE
SEGMENT_COLUMNS = 12               # p_near, p_far, v_near, v_far
# the vectors of one evaluation (rows of AirJacobianWorkspace.vec and .dvec)
EX, EY, EZ, EYS, EZS, V_AIR, CROSS, SPAN = range(8)
N_VECTORS = 8
# the scalars' tangents (rows of .dscal)
D_ALPHA, D_SPEED, D_RHO, D_Q, D_COEF, D_MOMENT, D_WING_CL, D_D14 = range(8)
N_SCALARS = 8


class AirJacobianWorkspace(NamedTuple):
    vec: np.ndarray        # (N_VECTORS, 3) values
    dvec: np.ndarray       # (N_VECTORS, 3, KITE_COLUMNS) their tangents
    dscal: np.ndarray      # (N_SCALARS, KITE_COLUMNS)
    forces: np.ndarray     # (N_KITE, 3, KITE_COLUMNS) ∂F of each kite particle
    seg_vec: np.ndarray    # (N_VECTORS, 3) a tether segment's vectors
    seg_dvec: np.ndarray   # (N_VECTORS, 3, SEGMENT_COLUMNS)
    seg_dscal: np.ndarray  # (N_SCALARS, SEGMENT_COLUMNS)
    seg_force: np.ndarray  # (3, SEGMENT_COLUMNS)


def make_air_jacobian_workspace() -> AirJacobianWorkspace:
    return AirJacobianWorkspace(
        np.zeros((N_VECTORS, 3)), np.zeros((N_VECTORS, 3, KITE_COLUMNS)),
        np.zeros((N_SCALARS, KITE_COLUMNS)), np.zeros((N_KITE, 3, KITE_COLUMNS)),
        np.zeros((N_VECTORS, 3)), np.zeros((N_VECTORS, 3, SEGMENT_COLUMNS)),
        np.zeros((N_SCALARS, SEGMENT_COLUMNS)), np.zeros((3, SEGMENT_COLUMNS)))


# --- tangents of vector operations ------------------------------------------------------------

@njit(cache=True, inline='always')
def unit_tangent(v, dv, u, du):
    """u = v/|v| and du = (I - u uᵀ) dv / |v|; returns |v|. u, du may be v, dv (in place)."""
    norm = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    for c in range(3):
        u[c] = v[c] / norm
    for k in range(dv.shape[1]):
        along = u[0] * dv[0, k] + u[1] * dv[1, k] + u[2] * dv[2, k]
        for c in range(3):
            du[c, k] = (dv[c, k] - u[c] * along) / norm
    return norm


@njit(cache=True, inline='always')
def cross_tangent(a, da, b, db, out, dout):
    """out = a × b and dout = da × b + a × db."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    for k in range(da.shape[1]):
        dout[0, k] = da[1, k] * b[2] - da[2, k] * b[1] + a[1] * db[2, k] - a[2] * db[1, k]
        dout[1, k] = da[2, k] * b[0] - da[0, k] * b[2] + a[2] * db[0, k] - a[0] * db[2, k]
        dout[2, k] = da[0, k] * b[1] - da[1, k] * b[0] + a[0] * db[1, k] - a[1] * db[0, k]


@njit(cache=True, inline='always')
def quadratic_drag_tangent(v, dv, rho, drho, coefficient, dcoefficient, out):
    """The tangent of F = ½ ρ c |v| v, added into out:
    ½ [(dρ c + ρ dc) |v| v + ρ c ((v̂·dv) v + |v| dv)] (v the flow, c a drag area)."""
    speed = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    if speed == 0.0:
        return
    for k in range(dv.shape[1]):
        d_speed = (v[0] * dv[0, k] + v[1] * dv[1, k] + v[2] * dv[2, k]) / speed
        size = 0.5 * (drho[k] * coefficient + rho * dcoefficient[k]) * speed
        shape = 0.5 * rho * coefficient
        for c in range(3):
            out[c, k] += size * v[c] + shape * (d_speed * v[c] + speed * dv[c, k])


# --- the kite ---------------------------------------------------------------------------------

@njit(cache=True, inline='always')
def difference_tangent(i, j, dout):
    """The tangent of p_i - p_j over the kite's columns."""
    dout[:, :] = 0.0
    for c in range(3):
        dout[c, 3 * i + c] = 1.0
        dout[c, 3 * j + c] = -1.0


@njit(cache=True, inline='always')
def body_axes_tangent(kite_pos, aw):
    """e_x = unit(p1 - p4), e_y = unit(p2 - p3), e_z = unit(e_x × e_y) (eq 5.33-5.35) with their
    tangents, into aw.vec / aw.dvec rows EX, EY, EZ; returns d14 = |p1 - p4| (tangent ±e_x on
    p1/p4, into aw.dscal[D_D14])."""
    v, dv = aw.vec, aw.dvec
    for c in range(3):
        v[EX, c] = kite_pos[1, c] - kite_pos[4, c]
        v[EY, c] = kite_pos[2, c] - kite_pos[3, c]
    difference_tangent(1, 4, dv[EX])
    difference_tangent(2, 3, dv[EY])
    d14 = unit_tangent(v[EX], dv[EX], v[EX], dv[EX])
    unit_tangent(v[EY], dv[EY], v[EY], dv[EY])
    cross_tangent(v[EX], dv[EX], v[EY], dv[EY], v[EZ], dv[EZ])
    unit_tangent(v[EZ], dv[EZ], v[EZ], dv[EZ])
    dd14 = aw.dscal[D_D14]
    dd14[:] = 0.0
    for c in range(3):
        dd14[3 + c] = v[EX, c]
        dd14[12 + c] = -v[EX, c]
    return d14


@njit(cache=True, inline='always')
def combine_tangent(a, ia, b, ib, v, dv, out):
    """v[out] = a v[ia] + b v[ib] and its tangent (the dihedral axes, aero_forces.dihedral_axes)."""
    for c in range(3):
        v[out, c] = a * v[ia, c] + b * v[ib, c]
        for k in range(dv.shape[2]):
            dv[out, c, k] = a * dv[ia, c, k] + b * dv[ib, c, k]


@njit(cache=True, inline='always')
def apparent_wind_tangent(k, p, vel, m, aw):
    """v_a = v_w(z) - v at kite particle k into aw.vec[V_AIR] with its tangent (-I on the
    velocity, the shear on the height), and ρ(z) with its tangent into aw.dscal[D_RHO]."""
    v_air, dv_air, drho = aw.vec[V_AIR], aw.dvec[V_AIR], aw.dscal[D_RHO]
    wind_vector(p[2], m.wind, v_air)
    shear = wind_velocity_slope(p[2], m.wind)
    dv_air[:, :] = 0.0
    drho[:] = 0.0
    for c in range(3):
        v_air[c] -= vel[c]
        dv_air[c, KITE_VELOCITY + 3 * k + c] = -1.0
        dv_air[c, 3 * k + 2] = shear * m.wind.direction[c]
    rho = air_density(p[2], m.rho_0)
    drho[3 * k + 2] = -rho / DENSITY_SCALE_HEIGHT
    return rho


@njit(cache=True, inline='always')
def flow_angle_tangent(v, dv, normal, dscal):
    """α = atan2(w, u), |v_a,proj| = √(u² + w²), u = -v_a·e_x, w = -v_a·e_n (eq 5.41-5.44), with
    dα = (u dw - w du)/(u² + w²) and d|v_a,proj| = (u du + w dw)/|v_a,proj| into dscal."""
    va, ex, en = v[V_AIR], v[EX], v[normal]
    u = -(va[0] * ex[0] + va[1] * ex[1] + va[2] * ex[2])
    w = -(va[0] * en[0] + va[1] * en[1] + va[2] * en[2])
    speed_sq = u * u + w * w
    speed = math.sqrt(speed_sq)
    if speed_sq == 0.0:              # no flow in the surface's plane (still air): α is
        dscal[D_ALPHA, :] = 0.0      # undefined, and the lift and the moment, quadratic in
        dscal[D_SPEED, :] = 0.0      # |v_a,proj|, have a zero derivative; α = atan2(0, 0) = 0
        return 0.0, 0.0              # as in the force's flow_angle
    for k in range(dv.shape[2]):
        du, dw = 0.0, 0.0
        for c in range(3):
            du -= dv[V_AIR, c, k] * ex[c] + va[c] * dv[EX, c, k]
            dw -= dv[V_AIR, c, k] * en[c] + va[c] * dv[normal, c, k]
        dscal[D_ALPHA, k] = (u * dw - w * du) / speed_sq
        dscal[D_SPEED, k] = (u * du + w * dw) / speed
    return math.atan2(w, u), speed


@njit(cache=True, inline='always')
def lift_tangent(q, cl, dcl_dalpha, axis, sign, aw, out):
    """The tangent of L = q C_L unit(v_a × sign·axis) (eq 5.51-5.56), q = ½ ρ |v_a,proj|² S with
    its tangent in aw.dscal[D_Q], the axis the row `axis` of aw.vec (the fin's is -e_z: sign
    -1), added into out."""
    v, dv, ds = aw.vec, aw.dvec, aw.dscal
    cross_tangent(v[V_AIR], dv[V_AIR], v[axis], dv[axis], v[CROSS], dv[CROSS])
    if v[CROSS, 0] == 0.0 and v[CROSS, 1] == 0.0 and v[CROSS, 2] == 0.0:
        return                      # as surface_force: no lift direction, no lift
    unit_tangent(v[CROSS], dv[CROSS], v[CROSS], dv[CROSS])
    for k in range(out.shape[1]):
        size = sign * (ds[D_Q, k] * cl + q * dcl_dalpha * ds[D_ALPHA, k])
        for c in range(3):
            out[c, k] += size * v[CROSS, c] + sign * q * cl * dv[CROSS, c, k]


@njit(cache=True, inline='always')
def couple_tangent(moment, d14, axis, aw, nose, tail):
    """The tangent of the couple ∓(M/d14) axis on m1/m4 (eq 5.63-5.66), M's tangent in
    aw.dscal[D_MOMENT], d14's in aw.dscal[D_D14]."""
    dm, dd, a, da = aw.dscal[D_MOMENT], aw.dscal[D_D14], aw.vec[axis], aw.dvec[axis]
    c = moment / d14
    for k in range(nose.shape[1]):
        dc = dm[k] / d14 - moment * dd[k] / (d14 * d14)
        for i in range(3):
            change = dc * a[i] + c * da[i, k]
            nose[i, k] -= change
            tail[i, k] += change


@kernel
def surface_tangent(s, kite_pos, kite_vel, inputs, m, d14, wing_cl, aw):
    """Surface s's force on its particle and its couple on m1/m4 (kite_aerodynamic_forces),
    their tangents added into aw.forces; returns the surface's C_L (the wing's, for the tail's
    downwash), its slope's tangent dC_L = C_L' dα left in aw.dscal[D_COEF]."""
    v, dv, ds = aw.vec, aw.dvec, aw.dscal
    k = 2 + s
    rho = apparent_wind_tangent(k, kite_pos[k], kite_vel[k], m, aw)
    area = surface_area(s, m)
    if s < 2:                       # a wing half: the dihedral's axes
        side = 1.0 if s == 0 else -1.0
        cos_d, sin_d = math.cos(m.dihedral), side * math.sin(m.dihedral)
        combine_tangent(cos_d, EY, -sin_d, EZ, v, dv, EYS)
        combine_tangent(sin_d, EY, cos_d, EZ, v, dv, EZS)
        alpha, speed = flow_angle_tangent(v, dv, EZS, ds)
        alpha += surface_flap_angle(s, inputs, m)
        lift_axis, lift_sign, table = EYS, 1.0, m.tables[0]
    elif s == 2:                    # the horizontal tail, in the wing's downwash
        alpha, speed = flow_angle_tangent(v, dv, EZ, ds)
        alpha += surface_flap_angle(s, inputs, m)
        alpha -= tail_downwash_angle(wing_cl, m.tail_downwash, m.wing_aspect_ratio)
        downwash = tail_downwash_angle(1.0, m.tail_downwash, m.wing_aspect_ratio)  # dε/dC_L,w
        for col in range(ds.shape[1]):
            ds[D_ALPHA, col] -= downwash * ds[D_WING_CL, col]
        lift_axis, lift_sign, table = EY, 1.0, m.tables[1]
    else:                           # the fin: sideslip; its lift along -e_z
        alpha, speed = flow_angle_tangent(v, dv, EY, ds)
        alpha += surface_flap_angle(s, inputs, m)
        lift_axis, lift_sign, table = EZ, -1.0, m.tables[2]
    alpha += m.surface_incidence[s]
    cl, cd, cm = aero_lookup(table, alpha)
    dcl, dcd, dcm = aero_lookup_slopes(table, alpha)
    q = 0.5 * rho * speed * speed * area
    moment_arm = m.surface_chord[s] * (math.cos(m.dihedral) if s < 2 else 1.0)
    for col in range(ds.shape[1]):
        ds[D_Q, col] = 0.5 * area * (ds[D_RHO, col] * speed * speed
                                     + 2.0 * rho * speed * ds[D_SPEED, col])
        ds[D_MOMENT, col] = (ds[D_Q, col] * cm + q * dcm * ds[D_ALPHA, col]) * moment_arm
        ds[D_COEF, col] = area * dcd * ds[D_ALPHA, col]
    lift_tangent(q, cl, dcl, lift_axis, lift_sign, aw, aw.forces[k])
    quadratic_drag_tangent(v[V_AIR], dv[V_AIR], rho, ds[D_RHO], area * cd, ds[D_COEF],
                           aw.forces[k])
    couple_tangent(q * cm * moment_arm, d14, EY if s == 3 else EZ, aw, aw.forces[1], aw.forces[4])
    for col in range(ds.shape[1]):
        ds[D_COEF, col] = dcl * ds[D_ALPHA, col]
    return cl


@kernel
def body_drag_tangent(kite_pos, kite_vel, m, aw):
    """The parasite and fuselage drag on m0 (aero_forces.parasite_drag, fuselage_drag), the
    fuselage's C_f following the airspeed (aero_forces.skin_friction)."""
    if m.parasite_drag_area <= 0.0 and m.fuselage_wetted_area <= 0.0:
        return
    v, dv, ds = aw.vec, aw.dvec, aw.dscal
    rho = apparent_wind_tangent(0, kite_pos[0], kite_vel[0], m, aw)
    va, dva, dcoef = v[V_AIR], dv[V_AIR], ds[D_COEF]
    if m.parasite_drag_area > 0.0:
        dcoef[:] = 0.0
        quadratic_drag_tangent(va, dva, rho, ds[D_RHO], m.parasite_drag_area, dcoef,
                               aw.forces[0])
    if m.fuselage_wetted_area > 0.0:
        speed = math.sqrt(va[0] ** 2 + va[1] ** 2 + va[2] ** 2)
        c_f, slope = skin_friction(speed, m.fuselage_length)
        area = m.fuselage_wetted_area * m.fuselage_form_factor
        for col in range(dcoef.shape[0]):
            d_speed = va[0] * dva[0, col] + va[1] * dva[1, col] + va[2] * dva[2, col]
            dcoef[col] = area * slope * d_speed / speed if speed > 0.0 else 0.0
        quadratic_drag_tangent(va, dva, rho, ds[D_RHO], area * c_f, dcoef, aw.forces[0])


@kernel
def kite_air_jacobian(kite_pos, kite_vel, inputs, m, aw):
    """∂F/∂(p, v) of the air's forces on the six kite particles over their 36 coordinates, into
    aw.forces (N_KITE, 3, KITE_COLUMNS)."""
    aw.forces[:, :, :] = 0.0
    d14 = body_axes_tangent(kite_pos, aw)
    wing_cl = 0.0
    d_wing_cl = aw.dscal[D_WING_CL]
    d_wing_cl[:] = 0.0
    for s in range(4):
        cl = surface_tangent(s, kite_pos, kite_vel, inputs, m, d14, wing_cl, aw)
        if s < 2:                   # the wing's C_L: the mean of its halves'
            wing_cl += 0.5 * cl
            for col in range(d_wing_cl.shape[0]):
                d_wing_cl[col] += 0.5 * aw.dscal[D_COEF, col]
    body_drag_tangent(kite_pos, kite_vel, m, aw)


# --- the tether -------------------------------------------------------------------------------

@kernel
def segment_drag_tangent(p_a, p_b, v_a, v_b, m, aw):
    """The tangent of the drag of the segment a→b (tether.tether_segment_drag: the apparent
    wind at the midpoint perpendicular to the segment, F = ½ ρ |v⊥| |s| d C_D v⊥) over its
    ends' 12 coordinates, into aw.seg_force."""
    v, dv, ds, out = aw.seg_vec, aw.seg_dvec, aw.seg_dscal, aw.seg_force
    dv[:, :, :] = 0.0
    ds[:, :] = 0.0
    out[:, :] = 0.0
    z_mid = 0.5 * (p_a[2] + p_b[2])
    wind_vector(z_mid, m.wind, v[V_AIR])
    shear = wind_velocity_slope(z_mid, m.wind)
    rho = air_density(z_mid, m.rho_0)
    for c in range(3):
        v[SPAN, c] = p_b[c] - p_a[c]
        dv[SPAN, c, c] = -1.0
        dv[SPAN, c, 3 + c] = 1.0
        v[V_AIR, c] -= 0.5 * (v_a[c] + v_b[c])
        dv[V_AIR, c, 2] = dv[V_AIR, c, 5] = 0.5 * shear * m.wind.direction[c]
        dv[V_AIR, c, 6 + c] = dv[V_AIR, c, 9 + c] = -0.5
    ds[D_RHO, 2] = ds[D_RHO, 5] = -0.5 * rho / DENSITY_SCALE_HEIGHT
    length = unit_tangent(v[SPAN], dv[SPAN], v[SPAN], dv[SPAN])
    u, du, a, da = v[SPAN], dv[SPAN], v[V_AIR], dv[V_AIR]
    along = a[0] * u[0] + a[1] * u[1] + a[2] * u[2]
    for c in range(3):
        v[CROSS, c] = a[c] - along * u[c]
    for k in range(SEGMENT_COLUMNS):
        d_along = 0.0
        for c in range(3):
            d_along += da[c, k] * u[c] + a[c] * du[c, k]
        for c in range(3):
            dv[CROSS, c, k] = da[c, k] - d_along * u[c] - along * du[c, k]
    for c in range(3):              # d|s| = ŝ·ds, ds = ∓I on the near and far end's positions
        ds[D_COEF, c] = -u[c] * m.tether_diameter * m.tether_drag_coefficient
        ds[D_COEF, 3 + c] = u[c] * m.tether_diameter * m.tether_drag_coefficient
    quadratic_drag_tangent(v[CROSS], dv[CROSS], rho, ds[D_RHO],
                           length * m.tether_diameter * m.tether_drag_coefficient, ds[D_COEF], out)


@njit(cache=True, inline='always')
def scatter_segment(a, b, masses, out, jx, jv):
    """Half the segment's drag acts on each end (dynamics.tether_drag_forces): its tangent into
    the rows of a and b of ∂a/∂x and ∂a/∂v; a < 0 is the fixed ground."""
    for r in (a, b):
        if r < 0:
            continue
        for c in range(3):
            row = 3 * r + c
            for d in range(3):
                if a >= 0:
                    jx[row, 3 * a + d] += 0.5 * out[c, d] / masses[r]
                    jv[row, 3 * a + d] += 0.5 * out[c, 6 + d] / masses[r]
                jx[row, 3 * b + d] += 0.5 * out[c, 3 + d] / masses[r]
                jv[row, 3 * b + d] += 0.5 * out[c, 9 + d] / masses[r]


# --- both, into the Jacobian --------------------------------------------------------------------

@kernel
def air_force_jacobian(pos, vel, inputs, m, masses, origin, aw, jx, jv):
    """The air's forces' derivatives divided by the masses, added into ∂a/∂x (jx) and ∂a/∂v (jv)
    of dynamics' layout: the kite's block and every tether segment's."""
    n_p = masses.shape[0]
    ko = n_p - N_KITE
    kite_air_jacobian(pos[ko:], vel[ko:], inputs, m, aw)
    for r in range(N_KITE):
        for c in range(3):
            row = 3 * (ko + r) + c
            for col in range(KITE_VELOCITY):
                jx[row, 3 * ko + col] += aw.forces[r, c, col] / masses[ko + r]
                jv[row, 3 * ko + col] += aw.forces[r, c, KITE_VELOCITY + col] / masses[ko + r]
    for j in range(m.n_segments):
        a, b = j - 1, j
        p_a = origin if a < 0 else pos[a]
        v_a = origin if a < 0 else vel[a]
        segment_drag_tangent(p_a, pos[b], v_a, vel[b], m, aw)
        scatter_segment(a, b, masses, aw.seg_force, jx, jv)
