"""The Observation of one step: everything a user, a controller or a recorder reads."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model import observables as obs
from ..model.atmosphere import air_density
from ..model.dynamics import (DIAG_GROUND_FORCE, DIAG_KITE_TETHER_FORCE, DIAG_ON_GROUND, N_KITE,
                              apparent_wind, kite_air_force_total, particle_forces, wind_vector)
from ..model.kernel import kernel
from .solvers import StepStatistics

# The Observation's scalars and short vectors, computed in one compiled call from the state
# (kite_values): world = wind frame (x downwind, z up), body FRD, SI units and radians. The
# first STATE columns are what a flight controller or a learner reads of each kite
# (control/kite_state.py); BatchSimulator.state holds all VALUES of each kite.
STATE = ("x", "y", "z", "vx", "vy", "vz", "qw", "qx", "qy", "qz", "roll", "pitch", "yaw",
         "p", "q", "r", "airspeed", "angle_of_attack", "sideslip", "elevation", "azimuth",
         "course", "bank", "tether_force_ground", "tether_force_kite", "tether_length",
         "reel_out_speed", "power")
VALUES = STATE + ("distance", "wind_x", "wind_y", "wind_z", "aero_x", "aero_y", "aero_z",
                  "lift", "drag", "air_density", "particles_on_ground",
                  # the particle model's mass properties in body axes about m0 (eq 5.3)
                  "mass", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", "cg_x", "cg_y", "cg_z")
N_VALUES = len(VALUES)
COLUMN = {name: k for k, name in enumerate(VALUES)}
(X, VX, QW, ROLL, P, AIRSPEED, ELEVATION, FORCE_GROUND, FORCE_KITE, LENGTH, REEL_OUT, POWER,
 DISTANCE, WIND, AERO, LIFT, DRAG, RHO, ON_GROUND, MASS, CG) = (COLUMN[c] for c in (
    "x", "vx", "qw", "roll", "p", "airspeed", "elevation", "tether_force_ground",
    "tether_force_kite", "tether_length", "reel_out_speed", "power", "distance", "wind_x",
    "aero_x", "lift", "drag", "air_density", "particles_on_ground", "mass", "cg_x"))


@kernel
def kite_values(y, inputs, m, w, row, attitude):
    """The VALUES of the state y (the model's layout) into row and the attitude
    (world-from-body) into attitude (3, 3), the workspace w left with the step's forces,
    surfaces and diagnostics (particle_forces). Allocates nothing (a kernel)."""
    if row.shape[0] != N_VALUES:         # compiled code does not check its indices
        raise ValueError("kite_values: the row must have len(VALUES) entries")
    n_p = w.masses.shape[0]
    ko = n_p - N_KITE
    kite_air_force_total(y, inputs, m, w, row[AERO:AERO + 3])
    particle_forces(y, inputs, m, w)
    kite_p = y[3 * ko:3 * n_p].reshape((N_KITE, 3))
    kite_v = y[3 * (n_p + ko):6 * n_p].reshape((N_KITE, 3))
    obs.body_frame_into(kite_p, attitude)
    for c in range(3):
        row[X + c] = kite_p[0, c]
        row[VX + c] = kite_v[0, c]
    obs.quaternion_into(attitude, row[QW:QW + 4])
    obs.tait_bryan_into(attitude, row[ROLL:ROLL + 3])
    obs.body_rates_into(kite_p, kite_v, attitude, row[P:P + 3])
    wind_vector(kite_p[0, 2], m.wind, row[WIND:WIND + 3])
    apparent = w.buf                     # the force loops' scratch, free again
    apparent_wind(kite_p[0], kite_v[0], m.wind, apparent)
    row[AIRSPEED], row[AIRSPEED + 1], row[AIRSPEED + 2] = obs.air_relative_angles(apparent,
                                                                                 attitude)
    row[ELEVATION], row[ELEVATION + 1], row[DISTANCE] = obs.wind_window_position(kite_p[0])
    row[ELEVATION + 2] = obs.course_angle(kite_p[0], kite_v[0])
    row[ELEVATION + 3] = obs.bank_angle(kite_p[0], attitude)
    row[FORCE_GROUND] = w.diag[DIAG_GROUND_FORCE]
    row[FORCE_KITE] = w.diag[DIAG_KITE_TETHER_FORCE]
    row[LENGTH], row[REEL_OUT] = y[6 * n_p], y[6 * n_p + 1]
    row[POWER] = row[FORCE_GROUND] * row[REEL_OUT]
    row[LIFT], row[DRAG] = obs.lift_and_drag(row[AERO:AERO + 3], apparent)
    row[RHO] = air_density(kite_p[0, 2], m.rho_0)
    row[ON_GROUND] = w.diag[DIAG_ON_GROUND]
    obs.body_mass_properties(m.kite_masses, kite_p, attitude, row[MASS:CG + 3])


@dataclass
class SurfaceState:
    """One surface at the end of a step (wing halves, HT, VT)."""
    alpha_effective: float     # rad (the VT: effective sideslip)
    cl: float
    cd: float
    cm: float
    airspeed: float            # m/s in the surface's plane


@dataclass
class Observation:
    """State and derived quantities at time t. World = wind frame (x downwind, y left, z up);
    body = FRD; angles rad; SI units. Its arrays are views of one copy of the state and one of
    the values (position is particle_positions' m0 row, say): copy one before changing it."""
    time: float
    particle_positions: np.ndarray      # (N, 3): tether tp1..tp(n-1), then kite m0..m5
    particle_velocities: np.ndarray
    tether_positions: np.ndarray        # (n+1, 3): tp0 (ground) .. tpn (= m0)
    kite_positions: np.ndarray          # (6, 3) m0..m5
    kite_velocities: np.ndarray         # (6, 3)
    position: np.ndarray                # m0: body-frame origin, the tether point, the design cg
    velocity: np.ndarray
    cg_position: np.ndarray             # the particle model's own centre of mass
    attitude: np.ndarray                # (3, 3) world-from-body, orthonormalised
    quaternion: np.ndarray              # (w, x, y, z) of `attitude`
    euler: np.ndarray                   # roll, pitch, yaw (ZYX, relative to NED with N downwind)
    body_rates: np.ndarray              # p, q, r (FRD)
    wind: np.ndarray                    # wind at m0 (world)
    airspeed: float
    angle_of_attack: float
    sideslip: float
    aero_force: np.ndarray              # total aerodynamic force on the kite (world)
    lift: float
    drag: float
    lift_coefficient: float
    drag_coefficient: float
    lift_to_drag: float
    lift_to_drag_with_tether: float     # with C_D,t,eq = 0.32 C_D,t l_t d_t / S (eq 7.1)
    surfaces: list                      # SurfaceState of right wing, left wing, HT, VT
    deflections: np.ndarray             # aileron, elevator, rudder applied (rad)
    tether_force_ground: float          # N, tension at the winch
    tether_force_kite: float
    tether_length: float
    reel_out_speed: float
    winch_set_speed: float
    braking: bool
    power: float                        # W, F_ground v_ro (mechanical, at the winch)
    power_harvesting_factor: float
    quasi_steady_force: float           # N, the massless quasi-steady theory's at this state (eq 7.2)
    elevation: float
    azimuth: float
    distance: float
    course: float
    height: float
    mass_properties: dict               # particle model in body axes: mass, Ixx..Iyz, cg
    solver: StepStatistics = field(default_factory=StepStatistics)
    crashed: bool = False               # a kite particle hit the ground at speed: frozen
    crash_particle: str = ""
    inputs_clamped: int = 0             # values of the step's command clamped to the limits
    failed: bool = False                # the solver failed the flight: frozen
    particles_on_ground: int = 0        # tether and kite particles resting on the ground
    kite_on_ground: bool = False
    touchdown: bool = False             # the kite touched the ground at this step (an event)
