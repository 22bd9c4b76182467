"""The Observation of one step: everything a user, a controller or a recorder reads."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .solvers import StepStatistics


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
    body = FRD; angles rad; SI units."""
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
