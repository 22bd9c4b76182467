"""What a user observes of the particle system (docs/model.md §1, §7): attitude and body rates from
the particles, air-relative angles, kite forces and coefficients, position on the wind window,
power. Evaluated once per step, not inside the solver; the attitude functions are compiled,
because in numpy and scipy (whose Rotation takes 0.1 ms a call) they cost several solver steps."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .aero_forces import unit_vector
from .kernel import kernel

# world (wind frame: x downwind, y left, z up) from the north-east-down-like frame of the Euler
# angles, whose north is downwind
WORLD_FROM_NED = np.diag([1.0, -1.0, -1.0])


@kernel
def body_frame_into(kite_positions, frame):
    """World-from-body rotation from the particles (eq 5.33-5.35), orthonormalised, into frame
    (3, 3): e_x from m4 to m1, e_z normal to e_x and the m3→m2 span line, e_y = e_z × e_x."""
    p = kite_positions
    x0, x1, x2 = unit_vector(p[1, 0] - p[4, 0], p[1, 1] - p[4, 1], p[1, 2] - p[4, 2])
    s0, s1, s2 = p[2, 0] - p[3, 0], p[2, 1] - p[3, 1], p[2, 2] - p[3, 2]
    z0, z1, z2 = unit_vector(x1 * s2 - x2 * s1, x2 * s0 - x0 * s2, x0 * s1 - x1 * s0)
    frame[0, 0], frame[1, 0], frame[2, 0] = x0, x1, x2
    frame[0, 1], frame[1, 1], frame[2, 1] = z1 * x2 - z2 * x1, z2 * x0 - z0 * x2, z0 * x1 - z1 * x0
    frame[0, 2], frame[1, 2], frame[2, 2] = z0, z1, z2


@njit(cache=True)
def orthonormal_body_frame(kite_positions: np.ndarray) -> np.ndarray:
    """body_frame_into as a new (3, 3) array."""
    frame = np.empty((3, 3))
    body_frame_into(kite_positions, frame)
    return frame


@kernel
def quaternion_into(attitude, q):
    """Unit quaternion (w, x, y, z), w >= 0, of a rotation matrix into q (4,) (Shepperd's
    method: from the largest of the trace and the diagonal, so no division by a small
    number)."""
    m = attitude
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    largest = max(trace, m[0, 0], m[1, 1], m[2, 2])
    if largest == trace:
        a, b, c, d = 1.0 + trace, m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]
    elif largest == m[0, 0]:
        a, b, c, d = (m[2, 1] - m[1, 2], 1.0 + 2.0 * m[0, 0] - trace, m[0, 1] + m[1, 0],
                      m[0, 2] + m[2, 0])
    elif largest == m[1, 1]:
        a, b, c, d = (m[0, 2] - m[2, 0], m[0, 1] + m[1, 0], 1.0 + 2.0 * m[1, 1] - trace,
                      m[1, 2] + m[2, 1])
    else:
        a, b, c, d = (m[1, 0] - m[0, 1], m[0, 2] + m[2, 0], m[1, 2] + m[2, 1],
                      1.0 + 2.0 * m[2, 2] - trace)
    norm = math.sqrt(a * a + b * b + c * c + d * d)
    if a < 0.0:
        norm = -norm
    q[0], q[1], q[2], q[3] = a / norm, b / norm, c / norm, d / norm


@njit(cache=True)
def quaternion_wxyz(attitude: np.ndarray) -> np.ndarray:
    """quaternion_into as a new (4,) array."""
    q = np.empty(4)
    quaternion_into(attitude, q)
    return q


@kernel
def tait_bryan_into(attitude, angles):
    """Roll φ, pitch θ, yaw ψ (rad, aircraft ZYX) of FRD relative to north-east-down, with north
    = downwind x_W and down = -z_W, into angles (3,); a kite facing upwind has ψ = ±π."""
    # NED from FRD = WORLD_FROM_NED @ attitude = R_z(ψ) R_y(θ) R_x(φ): rows 1 and 2 negated
    m = attitude
    # (+ 0.0: an exact zero negated stays +0.0, as in the product, so that a kite facing
    # exactly upwind has ψ = +π and not -π)
    angles[0] = math.atan2(-m[2, 1] + 0.0, -m[2, 2] + 0.0)
    angles[1] = math.asin(max(-1.0, min(1.0, m[2, 0])))
    angles[2] = math.atan2(-m[1, 0] + 0.0, m[0, 0])


@njit(cache=True)
def tait_bryan_angles(attitude: np.ndarray) -> np.ndarray:
    """tait_bryan_into as a new (3,) array."""
    angles = np.empty(3)
    tait_bryan_into(attitude, angles)
    return angles


@kernel
def body_rates_into(kite_positions, kite_velocities, attitude, rates):
    """p, q, r (rad/s, FRD) into rates (3,): the ω fitting v_i - v_0 = ω × (p_i - p_0) in least
    squares, from its normal equations Σ(|r_i|² I - r_i r_iᵀ) ω = Σ r_i × (v_i - v_0), whose
    matrix (the particles' inertia tensor about m0 per unit mass) is symmetric positive
    definite: solved by its adjugate."""
    a00 = a01 = a02 = a11 = a12 = a22 = 0.0
    b0 = b1 = b2 = 0.0
    p, v = kite_positions, kite_velocities
    for i in range(1, p.shape[0]):
        r0, r1, r2 = p[i, 0] - p[0, 0], p[i, 1] - p[0, 1], p[i, 2] - p[0, 2]
        u0, u1, u2 = v[i, 0] - v[0, 0], v[i, 1] - v[0, 1], v[i, 2] - v[0, 2]
        rr = r0 * r0 + r1 * r1 + r2 * r2
        a00 += rr - r0 * r0
        a11 += rr - r1 * r1
        a22 += rr - r2 * r2
        a01 -= r0 * r1
        a02 -= r0 * r2
        a12 -= r1 * r2
        b0 += r1 * u2 - r2 * u1
        b1 += r2 * u0 - r0 * u2
        b2 += r0 * u1 - r1 * u0
    c00, c01, c02 = a11 * a22 - a12 * a12, a02 * a12 - a01 * a22, a01 * a12 - a02 * a11
    c11, c12, c22 = a00 * a22 - a02 * a02, a01 * a02 - a00 * a12, a00 * a11 - a01 * a01
    det = a00 * c00 + a01 * c01 + a02 * c02
    w0 = (c00 * b0 + c01 * b1 + c02 * b2) / det
    w1 = (c01 * b0 + c11 * b1 + c12 * b2) / det
    w2 = (c02 * b0 + c12 * b1 + c22 * b2) / det
    for c in range(3):                     # attitude.T @ ω
        rates[c] = attitude[0, c] * w0 + attitude[1, c] * w1 + attitude[2, c] * w2


@njit(cache=True)
def body_rates(kite_positions, kite_velocities, attitude) -> np.ndarray:
    """body_rates_into as a new (3,) array."""
    rates = np.empty(3)
    body_rates_into(kite_positions, kite_velocities, attitude, rates)
    return rates


@kernel
def air_relative_angles(apparent_wind, attitude):
    """Airspeed, α = atan2(w, u) and β = asin(v / V) of the air-relative velocity -v_a in FRD."""
    u = -(attitude[0, 0] * apparent_wind[0] + attitude[1, 0] * apparent_wind[1]
          + attitude[2, 0] * apparent_wind[2])
    v = -(attitude[0, 1] * apparent_wind[0] + attitude[1, 1] * apparent_wind[1]
          + attitude[2, 1] * apparent_wind[2])
    w = -(attitude[0, 2] * apparent_wind[0] + attitude[1, 2] * apparent_wind[1]
          + attitude[2, 2] * apparent_wind[2])
    speed = math.sqrt(u * u + v * v + w * w)
    if speed == 0.0:
        return 0.0, 0.0, 0.0
    return speed, math.atan2(w, u), math.asin(max(-1.0, min(1.0, v / speed)))


def air_velocity_body(airspeed, alpha, beta) -> np.ndarray:
    """The air-relative velocity in FRD from airspeed, α and β, the inverse of
    air_relative_angles (the air data's definition: u = V cos α cos β, v = V sin β,
    w = V sin α cos β). Floats give a (3,) array, arrays of a shape (..., 3)."""
    # one kite's air data, as a controller reads it each step, in math on floats: 1 µs instead
    # of numpy's 8 on 0-d arrays
    floats = isinstance(airspeed, float) and isinstance(alpha, float) and isinstance(beta, float)
    if not floats:
        airspeed, alpha, beta = (np.asarray(a, float) for a in (airspeed, alpha, beta))
    cos, sin = (math.cos, math.sin) if floats else (np.cos, np.sin)
    cos_beta = cos(beta)
    u, v, w = (airspeed * cos(alpha) * cos_beta, airspeed * sin(beta),
               airspeed * sin(alpha) * cos_beta)
    return np.array([u, v, w]) if floats else np.stack([u, v, w], axis=-1)


@kernel
def lift_and_drag(force, apparent_wind):
    """The aerodynamic force split into drag along v_a and lift across it (magnitudes)."""
    speed = math.sqrt(apparent_wind[0] ** 2 + apparent_wind[1] ** 2 + apparent_wind[2] ** 2)
    if speed == 0.0:
        return 0.0, 0.0
    along = (force[0] * apparent_wind[0] + force[1] * apparent_wind[1]
             + force[2] * apparent_wind[2]) / speed
    across = 0.0
    for c in range(3):
        across += (force[c] - along * apparent_wind[c] / speed) ** 2
    return math.sqrt(across), along


def equivalent_tether_drag_coefficient(tether_cd, tether_length, tether_diameter, wing_area,
                                       factor=0.32):
    """C_D,t,eq = 0.32 C_D,t l_t d_t / S (eq 7.1; the literature's usual factor is 0.25)."""
    return factor * tether_cd * tether_length * tether_diameter / wing_area


def quasi_steady_tether_force(rho, wind_speed, wing_area, lift_coefficient, drag_coefficient,
                              elevation, azimuth, reel_out_speed):
    """The massless quasi-steady theory's tether force of crosswind flight (eq 7.2; Schmehl,
    Noom and van der Vlugt 2013): F = ½ rho v_w² S C_R (1 + (C_L / C_D)²) (cos β cos φ − f)²,
    f = v_ro / v_w, C_R = sqrt(C_L² + C_D²), with C_D the kite's and the tether's equivalent
    (eq 7.1). 0 where the theory has no crosswind flight: no wind, no drag, or f at or above
    cos β cos φ (reeling out as fast as the wind along the tether, or faster). It assumes
    crosswind flight throughout: of a depowered reel-in it says nothing."""
    if wind_speed <= 0.0 or drag_coefficient <= 0.0:
        return 0.0
    radial = math.cos(elevation) * math.cos(azimuth) - reel_out_speed / wind_speed
    if radial <= 0.0:
        return 0.0
    glide = lift_coefficient / drag_coefficient
    resultant = math.hypot(lift_coefficient, drag_coefficient)
    return 0.5 * rho * wind_speed**2 * wing_area * resultant * (1.0 + glide**2) * radial**2


def power_harvesting_factor(power, rho, wind_speed, wing_area):
    """ζ = P / (½ rho v_w³ S) (eq 2.2)."""
    flux = 0.5 * rho * wind_speed**3 * wing_area
    return power / flux if flux > 0.0 else 0.0


@kernel
def wind_window_position(position):
    """Elevation and azimuth (> 0 towards +y_W, left looking downwind) of a point, and the
    distance from the ground station."""
    x, y, z = position[0], position[1], position[2]
    return math.atan2(z, math.hypot(x, y)), math.atan2(y, x), math.sqrt(x * x + y * y + z * z)


def wind_window_angles(positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Elevations and azimuths (rad, as wind_window_position's) of (n, 3) points."""
    angles = np.array([wind_window_position(p)[:2] for p in np.asarray(positions, float)])
    return angles.reshape(-1, 2).T


def wind_cosine(elevation, azimuth):
    """cos β cos φ of elevations β and azimuths φ from the wind (rad; arrays): the share of the
    wind along the tether, which eq 7.2 takes the reel-out speed from
    (quasi_steady_tether_force's radial term, there in scalars for the step)."""
    return np.cos(elevation) * np.cos(azimuth)


@kernel
def sphere_axis_tuples(elevation: float, azimuth: float):
    """e_r (out along the tether), e_up (towards the zenith) and e_az (towards +azimuth) at a
    point of the wind-window sphere, as tuples."""
    ce, se, ca, sa = math.cos(elevation), math.sin(elevation), math.cos(azimuth), math.sin(azimuth)
    return (ce * ca, ce * sa, se), (-se * ca, -se * sa, ce), (-sa, ca, 0.0)


@njit(cache=True)
def sphere_axes(elevation: float, azimuth: float):
    """sphere_axis_tuples as three (3,) arrays."""
    e_r, e_up, e_az = sphere_axis_tuples(elevation, azimuth)
    return np.array(e_r), np.array(e_up), np.array(e_az)


@kernel
def course_angle(position, velocity):
    """Direction of flight on the wind-window sphere: 0 straight up towards the zenith, π/2
    towards increasing azimuth (left looking downwind)."""
    elevation, azimuth, _ = wind_window_position(position)
    _, e_up, e_az = sphere_axis_tuples(elevation, azimuth)
    return math.atan2(velocity[0] * e_az[0] + velocity[1] * e_az[1] + velocity[2] * e_az[2],
                      velocity[0] * e_up[0] + velocity[1] * e_up[1] + velocity[2] * e_up[2])


@kernel
def bank_angle(position, attitude):
    """Roll of the wings out of the sphere's tangent plane at `position`, > 0 right wing towards
    the ground station: a positive bank tilts the lift to the right and turns the course up."""
    distance = math.sqrt(position[0] ** 2 + position[1] ** 2 + position[2] ** 2)
    along = (attitude[0, 1] * position[0] + attitude[1, 1] * position[1]
             + attitude[2, 1] * position[2]) / distance
    return math.asin(max(-1.0, min(1.0, -along)))


@kernel
def body_mass_properties(masses, kite_positions, attitude, out):
    """The kite particles' mass, inertia entries (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) and cg (3) in the
    (orthonormalised) body frame about m0, into out (10,): eq 5.3 of the particles where the
    flight has carried them (mass.particle_mass_properties, the fit's, of the design positions;
    compiled here because it runs every step)."""
    out[:] = 0.0
    for i in range(kite_positions.shape[0]):
        d0 = kite_positions[i, 0] - kite_positions[0, 0]
        d1 = kite_positions[i, 1] - kite_positions[0, 1]
        d2 = kite_positions[i, 2] - kite_positions[0, 2]
        x = d0 * attitude[0, 0] + d1 * attitude[1, 0] + d2 * attitude[2, 0]   # d @ attitude
        y = d0 * attitude[0, 1] + d1 * attitude[1, 1] + d2 * attitude[2, 1]
        z = d0 * attitude[0, 2] + d1 * attitude[1, 2] + d2 * attitude[2, 2]
        mi = masses[i]
        out[0] += mi
        out[1] += mi * (y * y + z * z)
        out[2] += mi * (x * x + z * z)
        out[3] += mi * (x * x + y * y)
        out[4] += mi * x * y
        out[5] += mi * x * z
        out[6] += mi * y * z
        out[7] += mi * x
        out[8] += mi * y
        out[9] += mi * z
    for c in range(7, 10):
        out[c] /= out[0]
