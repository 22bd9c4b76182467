"""A consistent initial state (thesis Table 5.10 by default): the kite at rest facing upwind on a
straight, pre-tensioned tether whose inner particles hang in static equilibrium; or, in free
flight, the kite anywhere with a given velocity."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import root
from scipy.spatial.transform import Rotation

from ..model.dynamics import N_KITE, ModelArrays, make_workspace, particle_forces, state_size
from ..model.observables import WORLD_FROM_NED


@dataclass(frozen=True)
class InitialState:
    """Where the run starts. Angles in degrees; yaw 0 = nose upwind, pitch > 0 nose up,
    roll > 0 right wing down. Tethered: elevation, azimuth (> 0 to the left, y_W), tether length
    and a pretension (None: the kite's weight). Free flight: height and a world velocity."""
    elevation_deg: float = field(default=60.0, metadata={"ge": 0.0, "le": 90.0})
    azimuth_deg: float = field(default=0.0, metadata={"ge": -90.0, "le": 90.0})
    tether_length: float = field(default=150.0, metadata={"gt": 0.0})
    reel_out_speed: float = 0.0
    pretension: float | None = field(default=None, metadata={"ge": 0.0})
    pitch_deg: float = field(default=0.0, metadata={"ge": -90.0, "le": 90.0})
    yaw_deg: float = field(default=0.0, metadata={"ge": -180.0, "le": 180.0})
    roll_deg: float = field(default=0.0, metadata={"ge": -180.0, "le": 180.0})
    height: float = field(default=200.0, metadata={"gt": 0.0})
    velocity: tuple = (0.0, 0.0, 0.0)
    position: tuple | None = None       # free flight: m0 in the world (default: above the origin)


def kite_attitude(initial: InitialState) -> np.ndarray:
    """World-from-body rotation (columns e_x, e_y, e_z of FRD in the wind frame)."""
    ned = Rotation.from_euler("ZYX", [math.radians(180.0 + initial.yaw_deg),
                                      math.radians(initial.pitch_deg),
                                      math.radians(initial.roll_deg)]).as_matrix()
    return WORLD_FROM_NED @ ned


def pack_state(tether_positions, kite_positions, tether_velocities, kite_velocities,
               tether_length, reel_out_speed) -> np.ndarray:
    """y from its parts (the layout of model.dynamics)."""
    pos = np.vstack([tether_positions, kite_positions])
    vel = np.vstack([tether_velocities, kite_velocities])
    return np.concatenate([pos.ravel(), vel.ravel(), [tether_length, reel_out_speed]])


def initial_state(m: ModelArrays, body_positions: np.ndarray, initial: InitialState) -> np.ndarray:
    """y0 for the model: kite pose and velocity, and the tether in static equilibrium."""
    attitude = kite_attitude(initial)
    n = m.n_segments
    if n == 0:
        cg = (np.array(initial.position, float) if initial.position is not None
              else np.array([0.0, 0.0, initial.height]))
        kite = cg + body_positions @ attitude.T
        v = np.tile(np.asarray(initial.velocity, float), (N_KITE, 1))
        return pack_state(np.zeros((0, 3)), kite, np.zeros((0, 3)), v, initial.tether_length, 0.0)
    el, az = math.radians(initial.elevation_deg), math.radians(initial.azimuth_deg)
    direction = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    pretension = (initial.pretension if initial.pretension is not None
                  else float(np.sum(m.kite_masses)) * m.gravity)
    # n segments each stretched by T/k_s = T l_s / c: the whole tether by T l_t / c
    distance = initial.tether_length * (1.0 + pretension / m.tether_unit_stiffness)
    cg = distance * direction
    kite = cg + body_positions @ attitude.T
    fractions = np.arange(1, n)[:, None] / n
    straight = fractions * cg
    zeros = np.zeros((n - 1, 3))
    y = pack_state(straight, kite, zeros, np.zeros((N_KITE, 3)), initial.tether_length, 0.0)
    w = make_workspace(n)
    inputs = np.zeros(5)

    def inner_forces(x):
        y[:3 * (n - 1)] = x
        particle_forces(y, inputs, m, w)
        return w.forces[:n - 1].ravel() / max(pretension, 1.0)

    # Powell's hybrid method, and Levenberg-Marquardt where strong wind bows the tether far from
    # the straight starting line
    for method in ("hybr", "lm"):
        solution = root(inner_forces, straight.ravel(), method=method)
        if np.abs(inner_forces(solution.x)).max() < 1e-6:
            break
    else:
        raise RuntimeError(f"static tether solve failed: {solution.message}")
    y[:3 * (n - 1)] = solution.x
    y[-1] = initial.reel_out_speed
    assert y.shape[0] == state_size(n)
    return y
