"""Steady glide of the rigid kite in free flight: the flight-path angle, pitch and either the
airspeed (for a given elevator) or the elevator (for a given airspeed) at which weight,
aerodynamic force and the pitching moment about the cg balance."""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import root

from ..model.dynamics import IN_ELEVATOR, N_INPUTS, N_KITE, make_workspace, particle_forces
from .initial_state import InitialState, InitialStateError, attitude_from_euler, pack_state


def _rigid_state(body_positions, height, speed, gamma, pitch, wind):
    # the root finder may try any pitch on its way: the attitude, not a checked InitialState
    attitude = attitude_from_euler(0.0, math.degrees(pitch), 0.0)
    kite = np.array([0.0, 0.0, height]) + body_positions @ attitude.T
    # heading upwind (-x_W); the air-relative velocity descends at the flight-path angle gamma
    v = np.array([-speed * math.cos(gamma) + wind, 0.0, speed * math.sin(gamma)])
    return pack_state(np.zeros((0, 3)), kite, np.zeros((0, 3)), np.tile(v, (N_KITE, 1)), 1.0, 0.0)


def glide_trim(model, particles, elevator: float | None = None, airspeed: float | None = None,
               height: float = 500.0, wind: float = 0.0) -> tuple[InitialState, float]:
    """A steady, wings-level glide in uniform wind `wind` (m/s along x_W): its free-flight
    InitialState and elevator (rad). Give the elevator (then the airspeed follows) or the
    airspeed (then the elevator follows). The links are internal and cancel in the balance of
    the total force (x, z) and of the moment about the particle model's cg (y)."""
    if model.n_segments != 0:
        raise ValueError("glide_trim is for free flight (no tether)")
    if (elevator is None) == (airspeed is None):
        raise ValueError("glide_trim: give exactly one of elevator and airspeed")
    w = make_workspace(0)
    inputs = np.zeros(N_INPUTS)
    masses = particles.masses
    weight = masses.sum() * model.gravity

    def unpack(x):
        free, gamma, pitch = x
        return (free, elevator, gamma, pitch) if airspeed is None else (airspeed, free, gamma, pitch)

    def balance(x):
        speed, inputs[IN_ELEVATOR], gamma, pitch = unpack(x)
        y = _rigid_state(particles.positions, height, speed, gamma, pitch, wind)
        particle_forces(y, inputs, model, w)
        pos = y[:3 * N_KITE].reshape(N_KITE, 3)
        cg = masses @ pos / masses.sum()
        total = w.forces.sum(axis=0)
        moment = np.cross(pos - cg, w.forces).sum(axis=0)
        return [total[0] / weight, total[2] / weight, moment[1] / weight]

    wing_area = 2.0 * model.surface_area[0]
    guesses = [(math.sqrt(2.0 * weight / (1.225 * wing_area * c)) if airspeed is None else e, p)
               for c, e in ((0.6, 0.0), (0.3, -0.05), (1.0, 0.05)) for p in (0.0, -0.05, 0.05)]
    for first, pitch in guesses:
        solution = root(balance, (first, -0.05, pitch), method="hybr")
        speed, _, gamma, pitch = unpack(solution.x)
        # a balance flying backwards or on its back solves the equations too: not a glide
        upright = speed > 0 and abs(gamma) < math.pi / 2 and abs(pitch) < math.pi / 2
        if solution.success and np.abs(balance(solution.x)).max() < 1e-8 and upright:
            break
    else:
        given = (f"at {airspeed:g} m/s airspeed" if airspeed is not None
                 else f"with the elevator at {math.degrees(elevator):g} deg")
        raise InitialStateError(f"the kite finds no steady glide {given}")
    speed, trim_elevator, gamma, pitch = unpack(solution.x)
    initial = InitialState(position=(0.0, 0.0, height), pitch_deg=math.degrees(pitch),
                           velocity=(-speed * math.cos(gamma) + wind, 0.0, speed * math.sin(gamma)))
    return initial, float(trim_elevator)
