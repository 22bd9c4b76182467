"""Aerodynamic forces of the rigid wing's surfaces and its fuselage (docs/model.md §3, thesis
eq 5.33-5.66, 6.1-6.6). 3-vectors in the wind frame; numba-compiled, allocation-free."""
from __future__ import annotations

import math

from numba import njit

from .aero_tables import aero_lookup
from .kernel import kernel

KINEMATIC_VISCOSITY = 1.5e-5   # m²/s (thesis §6.2.2)
MIN_FUSELAGE_REYNOLDS = 1e5    # the turbulent skin-friction law below is meaningless at low Re


@kernel
def unit_vector(x, y, z):
    """(x, y, z) / |(x, y, z)|, as a tuple."""
    n = math.sqrt(x * x + y * y + z * z)
    return x / n, y / n, z / n


@njit(cache=True, inline='always')
def body_axes(p1, p2, p3, p4, e_x, e_y, e_z):
    """Unit vectors of F_B from the particles (eq 5.33-5.35): e_x = unit(p1 - p4),
    e_y = unit(p2 - p3), e_z = unit(e_x × e_y)."""
    e_x[0], e_x[1], e_x[2] = unit_vector(p1[0] - p4[0], p1[1] - p4[1], p1[2] - p4[2])
    e_y[0], e_y[1], e_y[2] = unit_vector(p2[0] - p3[0], p2[1] - p3[1], p2[2] - p3[2])
    e_z[0], e_z[1], e_z[2] = unit_vector(e_x[1] * e_y[2] - e_x[2] * e_y[1],
                                   e_x[2] * e_y[0] - e_x[0] * e_y[2],
                                   e_x[0] * e_y[1] - e_x[1] * e_y[0])


@njit(cache=True, inline='always')
def dihedral_axes(e_y, e_z, dihedral, side, e_ys, e_zs):
    """Span and normal axes of a wing half, F_B turned about x_B by the dihedral so that the
    half's span axis rises towards its tip (Appendix E); side +1 right wing, -1 left wing."""
    c, s = math.cos(dihedral), side * math.sin(dihedral)
    for k in range(3):
        e_ys[k] = c * e_y[k] - s * e_z[k]
        e_zs[k] = s * e_y[k] + c * e_z[k]


@njit(cache=True, inline='always')
def flow_angle(v_a, e_x, e_n):
    """Signed flow angle in the plane of e_x and e_n (eq 5.41-5.44, signed): atan2(w, u) with
    u = -v_a·e_x and w = -v_a·e_n the kite's air-relative velocity components. With e_n the
    surface normal (z) this is α, positive for air from below; with e_n = e_y it is β."""
    u = -(v_a[0] * e_x[0] + v_a[1] * e_x[1] + v_a[2] * e_x[2])
    w = -(v_a[0] * e_n[0] + v_a[1] * e_n[1] + v_a[2] * e_n[2])
    return math.atan2(w, u), math.sqrt(u * u + w * w)


@njit(cache=True, inline='always')
def control_surface_angle(deflection, flap_fraction):
    """Extra angle of attack of a deflected flap by the equivalent flat plate (eq 5.45-5.50):
    c_eff/c = sqrt((1-f)² + f² + 2(1-f) f cos δ), α_cs = asin(f sin δ / (c_eff/c))."""
    f = flap_fraction
    chord = math.sqrt((1.0 - f) ** 2 + f * f + 2.0 * (1.0 - f) * f * math.cos(deflection))
    return math.asin(f * math.sin(deflection) / chord)


def thin_aerofoil_flap_factor(flap_fraction: float) -> float:
    """Glauert's flap factor τ = dα_0/dδ of a plain flap of chord fraction f on a thin aerofoil
    (docs/model.md §3.8): τ = 1 - (θ_f - sin θ_f)/π with cos θ_f = 2 f - 1 (0.60 at f = 0.24,
    where the flat plate of eq 5.45 gives 0.24)."""
    theta = math.acos(2.0 * flap_fraction - 1.0)
    return 1.0 - (theta - math.sin(theta)) / math.pi


@njit(cache=True, inline='always')
def flap_angle(deflection, flap_fraction, tau, effectiveness):
    """A deflected flap's added angle of attack: the equivalent flat plate's (eq 5.45-5.46) when
    tau is 0, the thin aerofoil's τ δ otherwise; times the effectiveness (§3.8)."""
    if tau == 0.0:
        return effectiveness * control_surface_angle(deflection, flap_fraction)
    return effectiveness * tau * deflection


@njit(cache=True, inline='always')
def tail_downwash_angle(wing_cl, kappa, wing_aspect_ratio):
    """The wing's downwash at the horizontal tail, ε = κ 2 C_L,w / (π AR_w) (§3.8; the far
    field of an elliptic wing's trailing vortices at κ = 1)."""
    return kappa * 2.0 * wing_cl / (math.pi * wing_aspect_ratio)


@njit(cache=True, inline='always')
def parasite_drag(v_a, rho, drag_area, force):
    """The non-lifting parts' drag on m0 (§3.8), added into `force`:
    D = ½ rho |v_a|² (C_D S) unit(v_a)."""
    scale = 0.5 * rho * math.sqrt(v_a[0] ** 2 + v_a[1] ** 2 + v_a[2] ** 2) * drag_area
    force[0] += scale * v_a[0]
    force[1] += scale * v_a[1]
    force[2] += scale * v_a[2]


@njit(cache=True, inline='always')
def surface_force(v_a, lift_axis, alpha_eff, speed_proj, rho, area, table, force):
    """Lift and drag of one surface on its particle (eq 5.51-5.62), added into `force`:
    L = ½ rho |v_a,proj|² S C_L unit(v_a × lift_axis), D = ½ rho |v_a|² S C_D unit(v_a).
    The lift axis is the surface's span axis (wing halves, HT: lift along -e_z at positive α)
    or -e_z for the VT (e_z × v_a = v_a × -e_z: a positive C_L pushes the fin to -e_y).
    Returns C_L, C_D, C_M at the effective angle."""
    cl, cd, cm = aero_lookup(table, alpha_eff)
    q_proj = 0.5 * rho * speed_proj * speed_proj * area
    lx = v_a[1] * lift_axis[2] - v_a[2] * lift_axis[1]
    ly = v_a[2] * lift_axis[0] - v_a[0] * lift_axis[2]
    lz = v_a[0] * lift_axis[1] - v_a[1] * lift_axis[0]
    ln = math.sqrt(lx * lx + ly * ly + lz * lz)
    speed = math.sqrt(v_a[0] ** 2 + v_a[1] ** 2 + v_a[2] ** 2)
    if ln > 0.0:
        scale = q_proj * cl / ln
        force[0] += scale * lx
        force[1] += scale * ly
        force[2] += scale * lz
    # ½ rho |v_a|² S C_D unit(v_a) = ½ rho |v_a| S C_D v_a
    drag = 0.5 * rho * speed * area * cd
    force[0] += drag * v_a[0]
    force[1] += drag * v_a[1]
    force[2] += drag * v_a[2]
    return cl, cd, cm


@njit(cache=True, inline='always')
def moment_couple(moment, axis, nose_tail_distance, f_nose, f_tail):
    """A surface moment as a couple on m1 (nose) and m4 (tail) (eq 5.63-5.66): -(M/d) axis on m1,
    +(M/d) axis on m4; axis e_z for a pitching moment (M > 0 nose up), e_y for the VT's yawing
    moment (M > 0 nose left). Added into f_nose and f_tail."""
    c = moment / nose_tail_distance
    for k in range(3):
        f_nose[k] -= c * axis[k]
        f_tail[k] += c * axis[k]


@kernel
def skin_friction(speed, length):
    """Raymer's turbulent C_f = 0.455 / (log10 Re)^2.58 at Re = |v| l / ν (eq 6.3; Re floored
    at MIN_FUSELAGE_REYNOLDS), and its slope dC_f/d|v| = -2.58 C_f / (ln 10 log10(Re) |v|)
    (0 on the floor; for the analytic Jacobian)."""
    reynolds = speed * length / KINEMATIC_VISCOSITY
    log_re = math.log10(max(reynolds, MIN_FUSELAGE_REYNOLDS))
    c_f = 0.455 / log_re ** 2.58
    if reynolds <= MIN_FUSELAGE_REYNOLDS:
        return c_f, 0.0
    return c_f, -2.58 * c_f / (math.log(10.0) * log_re * speed)


@kernel
def fuselage_drag(v_a, rho, wetted_area, form_factor, length, force):
    """Raymer's fuselage drag on m0 (eq 6.1-6.6) with the live Reynolds number, added into
    `force`: D_f = ½ rho |v_a|² S_wet C_f FF unit(v_a), C_f = 0.455 / (log10 Re)^2.58."""
    speed = math.sqrt(v_a[0] ** 2 + v_a[1] ** 2 + v_a[2] ** 2)
    c_f, _ = skin_friction(speed, length)
    scale = 0.5 * rho * speed * wetted_area * c_f * form_factor
    force[0] += scale * v_a[0]
    force[1] += scale * v_a[1]
    force[2] += scale * v_a[2]
    return c_f


def fuselage_wetted_area(top_area: float, side_area: float) -> float:
    """S_wet = 3.4 (A_top + A_side) / 2 (eq 6.2)."""
    return 3.4 * (top_area + side_area) / 2.0


def fuselage_form_factor(length: float, max_diameter: float) -> float:
    """FF = 1 + 60/f³ + f/400 with the fineness ratio f = l_f / d_f (eq 6.4, 6.6)."""
    f = length / max_diameter
    return 1.0 + 60.0 / f**3 + f / 400.0
