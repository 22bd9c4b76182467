"""A consistent initial state (thesis Table 5.10 by default): the kite at rest facing upwind on a
straight, pre-tensioned tether whose inner particles hang in static equilibrium; or, in free
flight, the kite anywhere with a given velocity."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, root
from scipy.spatial.transform import Rotation

from ..model.dynamics import (DIAG_GROUND_FORCE, N_INPUTS, N_KITE, ModelArrays, make_workspace,
                              moving_particles, particle_forces, state_size, wind_velocity)
from ..model.fields import Checked, setting
from ..model.observables import WORLD_FROM_NED, orthonormal_body_frame, sphere_axes

# a free-flying kite without a position starts this high above the ground station, m
DEFAULT_HEIGHT = 200.0


@dataclass(frozen=True)
class InitialState(Checked):
    """Where a flight starts; angles in degrees. Tethered: at rest at `elevation_deg`,
    `azimuth_deg` (> 0 to the left, +y_W) and `pitch_deg` on a straight tether pretensioned to
    `pretension` (none: the kite's weight); or flying along `course_deg` on the wind-window sphere
    (0 up, 90 towards +azimuth) at `speed` over the ground, belly to the ground station, wings
    level on the sphere, at `angle_of_attack_deg` to the air; or any kite state (`position`,
    `velocity`, `attitude_deg` or `attitude_wxyz`, `body_rates`) with a straight tether to it, e.g.
    one read from a recorded flight. Free flight: `position` (none: 200 m above the station),
    `velocity` and the attitude, or `trim_airspeed` for a steady glide (whose trim elevator the
    Simulator reports: a schedule holds it unless told otherwise)."""
    elevation_deg: float = setting(60.0, "tethered at rest: elevation on the sphere, deg",
                                   ge=0.0, le=90.0)
    azimuth_deg: float = setting(0.0, "tethered: azimuth, deg, > 0 to the left (+y_W)",
                                 ge=-90.0, le=90.0)
    pitch_deg: float = setting(0.0, "at rest: pitch, deg, > 0 nose up (attitude_deg overrides)",
                               ge=-90.0, le=90.0)
    reel_out_speed: float = setting(0.0, "the drum's speed at the start, m/s (> 0 reels out)")
    pretension: float | None = setting(None, "tether tension at the start, N (none: the kite's "
                                       "weight)", ge=0.0)
    position: tuple | None = setting(None, "m0 (the cg) in the world frame, m (none: on the "
                                     "sphere, or 200 m above the station in free flight)",
                                     length=3)
    velocity: tuple = setting((0.0, 0.0, 0.0), "velocity in the world frame, m/s", length=3)
    attitude_deg: tuple | None = setting(None, "roll, pitch, yaw, deg, relative to level and "
                                         "facing upwind (none: pitch_deg)", length=3,
                                         ge=-180.0, le=180.0)
    attitude_wxyz: tuple | None = setting(None, "world-from-body (FRD) quaternion w, x, y, z; "
                                          "overrides attitude_deg", length=4)
    body_rates: tuple = setting((0.0, 0.0, 0.0), "p, q, r, rad/s (FRD)", length=3)
    course_deg: float | None = setting(None, "tethered and flying: course on the sphere, deg, "
                                       "0 up, 90 towards +azimuth")
    speed: float = setting(0.0, "flying on the sphere: speed over the ground, m/s", ge=0.0)
    angle_of_attack_deg: float = setting(5.0, "flying on the sphere: angle of attack, deg",
                                         ge=-30.0, le=30.0)
    trim_airspeed: float | None = setting(None, "free flight: a steady glide at this airspeed, "
                                          "m/s", gt=0.0)
    tether_fit: str = setting("stretch", "tethered, from `position`: the tether as long as the "
                              "distance shortened by the stretch under `pretension`, its inner "
                              "particles hanging at rest (stretch); or as long as makes the "
                              "tension at the ground `pretension`, the inner particles in the "
                              "drag of their motion too (tension: a state read from a log)",
                              choices=("stretch", "tension"))
    loaded: bool = setting(True, "the kite's particles start in the shape the start's loads "
                           "give its structure, the links stretched by their fractions of a "
                           "millimetre (false: undeformed, as the thesis starts; its stiff "
                           "links then ring at about 1 kHz through the first second)")

    def free_flight_position(self) -> np.ndarray:
        return (np.array(self.position, float) if self.position is not None
                else np.array([0.0, 0.0, DEFAULT_HEIGHT]))


# how much longer than its chord a fitted tether may be (its bow and sag), a fraction, and the
# step of the lengths tried on the way there, a fraction of the chord
BOWED_EXCESS = 0.1
LENGTH_STEP = 2.5e-4


def kite_attitude(initial: InitialState) -> np.ndarray:
    """World-from-body rotation (columns e_x, e_y, e_z of FRD in the wind frame)."""
    if initial.attitude_wxyz is not None:
        w, x, y, z = initial.attitude_wxyz
        return Rotation.from_quat([x, y, z, w]).as_matrix()
    roll, pitch, yaw = (initial.attitude_deg if initial.attitude_deg is not None
                        else (0.0, initial.pitch_deg, 0.0))
    return attitude_from_euler(roll, pitch, yaw)


def attitude_from_euler(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """World-from-body rotation of roll, pitch, yaw (ZYX, deg) relative to level and facing
    upwind (-x_W), as InitialState.attitude_deg."""
    ned = Rotation.from_euler("ZYX", [math.radians(180.0 + yaw), math.radians(pitch),
                                      math.radians(roll)]).as_matrix()
    return WORLD_FROM_NED @ ned


def crosswind_attitude(velocity, wind, e_r, angle_of_attack: float) -> np.ndarray:
    """World-from-body rotation of a kite flying at `velocity` in `wind` with its belly to the
    ground station (body z towards -e_r), wings level on the sphere, nose up by the angle of
    attack from the air-relative velocity."""
    air = np.asarray(velocity, float) - np.asarray(wind, float)
    x_air = air / np.linalg.norm(air)
    z_air = -e_r - (-e_r @ x_air) * x_air
    z_air /= np.linalg.norm(z_air)
    ca, sa = math.cos(angle_of_attack), math.sin(angle_of_attack)
    e_x, e_z = ca * x_air - sa * z_air, sa * x_air + ca * z_air
    return np.column_stack([e_x, np.cross(e_z, e_x), e_z])


def pack_state(tether_positions, kite_positions, tether_velocities, kite_velocities,
               tether_length, reel_out_speed) -> np.ndarray:
    """y from its parts (the layout of model.dynamics)."""
    pos = np.vstack([tether_positions, kite_positions])
    vel = np.vstack([tether_velocities, kite_velocities])
    return np.concatenate([pos.ravel(), vel.ravel(), [tether_length, reel_out_speed]])


class InitialStateError(ValueError):
    """No consistent initial state: the tether finds no static equilibrium."""


def hanging_tether(m: ModelArrays, y: np.ndarray, n: int, pretension: float,
                   straight: np.ndarray) -> np.ndarray:
    """The inner tether particles' positions (flat) in static equilibrium between the ground
    station and the kite of state y: Powell's hybrid method, and Levenberg-Marquardt where
    strong wind bows the tether far from the straight starting line; where neither converges
    from the straight line (a long, heavy tether sags far from it), by continuation: gravity and
    wind grown in steps from nothing, each solve starting from the last."""
    w = make_workspace(n)
    inputs = np.zeros(N_INPUTS)

    def solve(model, start):
        def inner_forces(x):
            y[:3 * (n - 1)] = x
            particle_forces(y, inputs, model, w)
            return w.forces[:n - 1].ravel() / max(pretension, 1.0)
        for method in ("hybr", "lm"):
            solution = root(inner_forces, start, method=method)
            if np.abs(inner_forces(solution.x)).max() < 1e-6:
                return solution.x
        return None

    found = solve(m, straight)
    if found is not None:
        return found
    x = straight
    for share in (0.1, 0.25, 0.5, 0.75, 1.0):
        x = solve(m._replace(gravity=share * m.gravity,
                                wind=m.wind._replace(v_ref=share * m.wind.v_ref)), x)
        if x is None:
            break
    if x is None:
        raise InitialStateError(
            f"the tether ({n} segments) finds no static equilibrium between the station and the "
            f"kite under a pretension of {pretension:.0f} N: raise initial.pretension, or shorten "
            "or lighten the tether")
    return x


def initial_state(m: ModelArrays, body_positions: np.ndarray, initial: InitialState,
                  tether_length: float) -> np.ndarray:
    """y0 for the model: kite pose and velocity, and the tether of `tether_length` (unstretched)
    in static equilibrium."""
    attitude = kite_attitude(initial)
    n = m.n_segments
    if n == 0:
        offsets = body_positions @ attitude.T
        omega = attitude @ np.asarray(initial.body_rates, float)
        v = np.asarray(initial.velocity, float) + np.cross(omega, offsets)
        return pack_state(np.zeros((0, 3)), initial.free_flight_position() + offsets,
                          np.zeros((0, 3)), v, tether_length, 0.0)
    pretension = (initial.pretension if initial.pretension is not None
                  else float(np.sum(m.kite_masses)) * m.gravity)
    # n segments each stretched by T/k_s = T l_s / c: the whole tether by T l_t / c
    stretch = 1.0 + pretension / m.tether_unit_stiffness
    velocity = np.asarray(initial.velocity, float)
    if initial.position is not None:               # any kite state: the tether reaches it
        cg = np.asarray(initial.position, float)
        tether_length = float(np.linalg.norm(cg)) / stretch
    else:
        el, az = math.radians(initial.elevation_deg), math.radians(initial.azimuth_deg)
        e_r, e_up, e_az = sphere_axes(el, az)
        cg = tether_length * stretch * e_r
        if initial.course_deg is not None:
            course = math.radians(initial.course_deg)
            velocity = initial.speed * (math.cos(course) * e_up + math.sin(course) * e_az)
            wind = wind_velocity(cg[2], m.wind) * np.array(m.wind.direction)
            attitude = crosswind_attitude(velocity, wind, e_r, math.radians(initial.angle_of_attack_deg))
    offsets = body_positions @ attitude.T
    kite = cg + offsets
    omega = attitude @ np.asarray(initial.body_rates, float)
    kite_velocities = velocity + np.cross(omega, offsets)
    fractions = np.arange(1, n)[:, None] / n
    straight = fractions * cg
    # moving: the tether turns with the kite about the ground station, as a straight line would
    tether_velocities = fractions * velocity
    n_p = n - 1 + N_KITE
    y = pack_state(straight, kite, np.zeros((n - 1, 3)), np.zeros((N_KITE, 3)), tether_length, 0.0)
    if initial.tether_fit == "tension" and initial.position is not None:
        y[3 * n_p:6 * n_p] = np.vstack([tether_velocities, kite_velocities]).ravel()
        y = tensioned_tether(m, y, n, pretension, straight.ravel())
    elif n > 1:
        y[:3 * (n - 1)] = hanging_tether(m, y, n, pretension, straight.ravel())
    y[3 * n_p:6 * n_p] = np.vstack([tether_velocities, kite_velocities]).ravel()
    y[-1] = initial.reel_out_speed
    assert y.shape[0] == state_size(n)
    return y


def tensioned_tether(m: ModelArrays, y: np.ndarray, n: int, tension: float,
                     straight: np.ndarray) -> np.ndarray:
    """y with the tether's length and inner particles such that the tension at the ground is
    `tension` and the inner particles are in equilibrium under gravity and the drag of the
    wind and of their motion (the velocities in y): a kite state read from a log, whose tether
    is as long as the measured tension says.

    The tension falls as the tether lengthens, from the chord shortened by twice the stretch to
    one bowed BOWED_EXCESS beyond the chord (a tether swept crosswind bows by metres under its
    drag). The lengths are stepped through in that order, each shape solved from the last
    (the bowed shapes are out of reach of a solve from the straight line), and the crossing
    found by Brent's method within its step. Where no length gives the tension, the stretched
    chord (its own tension)."""
    y = y.copy()
    w = make_workspace(n)
    inputs = np.zeros(N_INPUTS)
    chord = float(np.linalg.norm(y[3 * (n - 1):3 * n]))
    stretch = tension / m.tether_unit_stiffness
    inner = slice(0, 3 * (n - 1))

    def tension_error(length, start):
        y[-2] = length
        if n > 1:
            y[inner] = hanging_tether(m, y, n, max(tension, 1.0), start)
        particle_forces(y, inputs, m, w)
        return w.diag[DIAG_GROUND_FORCE] - tension

    def stretched_chord():
        try:
            tension_error(chord / (1.0 + stretch), straight)
        except InitialStateError:
            pass
        return y

    length, step = chord / (1.0 + 2.0 * stretch + 1e-4), max(stretch, LENGTH_STEP) * chord
    try:
        error = tension_error(length, straight)
    except InitialStateError:
        return stretched_chord()
    if error < 0.0:                       # slacker than asked even at the most stretched
        return stretched_chord()
    shape = y[inner].copy()
    while length < chord * (1.0 + BOWED_EXCESS):
        try:
            next_error = tension_error(length + step, shape)
        except InitialStateError:         # too long to hang in equilibrium: slack
            return stretched_chord()
        if next_error <= 0.0:
            start = shape.copy()
            tension_error(brentq(lambda x: tension_error(x, start), length, length + step,
                                 xtol=1e-9 * chord), start)
            return y
        length, shape = length + step, y[inner].copy()
    return stretched_chord()


def loaded_structure(m: ModelArrays, y: np.ndarray, inputs: np.ndarray,
                     omega: np.ndarray) -> np.ndarray:
    """y with the kite's particles m1 .. m5 moved to the shape its loads give the structure:
    the particle system is stiff but not rigid, and in flight its links stretch by millimetres
    (the wing tips bend up under lift), so a kite placed undeformed at a measured state rings
    and its body rates jump in the first step. Solved: every kite particle's acceleration F_i/m_i
    equal to one rigid body's, a_0 + α × r_i + ω × (ω × r_i) (a_0 and α unknowns too, ω the
    state's, world frame), with m0 and the body axes of eq 5.33-5.35 where they were. The
    velocities stay the rigid ones (the deformation's rate is the links' business)."""
    n_p = moving_particles(m.n_segments)
    ko = n_p - N_KITE
    y = y.copy()
    pos = y[:3 * n_p].reshape(n_p, 3)
    base = pos[ko:].copy()
    attitude = orthonormal_body_frame(base)
    w = make_workspace(m.n_segments)
    scale = m.gravity

    def residual(x):
        pos[ko + 1:] = base[1:] + x[:15].reshape(5, 3)
        particle_forces(y, inputs, m, w)
        r = pos[ko:] - pos[ko]
        rigid = x[15:18] + np.cross(x[18:21], r) + np.cross(omega, np.cross(omega, r))
        acceleration = w.forces[ko:] / w.masses[ko:, None]
        turn = attitude.T @ orthonormal_body_frame(pos[ko:])        # identity when unturned
        axes = np.array([turn[2, 1] - turn[1, 2], turn[0, 2] - turn[2, 0], turn[1, 0] - turn[0, 1]])
        return np.concatenate([((acceleration - rigid) / scale).ravel(), 1e3 * axes])

    particle_forces(y, inputs, m, w)
    start = np.zeros(21)
    start[15:18] = w.forces[ko:].sum(axis=0) / w.masses[ko:].sum()
    solution = root(residual, start, method="hybr")
    # 1e-5 g: a picometre of the links' stretch moves an acceleration by about that much
    if np.abs(residual(solution.x)).max() > 1e-5:
        raise InitialStateError(f"the kite's structure finds no loaded shape ({solution.message})")
    residual(solution.x)
    return y
