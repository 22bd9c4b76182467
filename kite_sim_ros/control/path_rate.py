"""The angular velocity of the flight path on the wind-window sphere (world frame, rad/s): the
turn of the velocity along the sphere about the tether direction e_r, from successive control
steps, plus the rotation that following the sphere itself takes, e_r × v_t / r.

Why: a damper on the raw body rates opposes every turn. A kite turning on the sphere yaws and
pitches with its path (in a banked turn q ≈ χ̇ sin φ, r ≈ χ̇ cos φ), so dampers on q and r push
the elevator and rudder against the turn: sideslip builds up as the kite rolls in, the roll
turns it into a loss of α (α̇ ≈ q − p β), and the tether force drops. Damping the body rates
relative to the path's leaves the turn alone and still damps the kite's own oscillations. Only
the motion along the sphere counts: the radial motion (the kite bouncing on the tether's
stretch at about 1 Hz) is an oscillation the pitch damper must keep damping.
`calc_output` is pure, `update` commits the step.
"""
from __future__ import annotations

import math

import numpy as np

from .tracking_pid import low_pass


def _cross(a, b):
    """a × b of two 3-vectors, as np.cross computes it (which costs ~10 µs a call on 3-vectors,
    a tenth of the autopilot's step)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _norm(a) -> float:
    """|a| of a 3-vector, as np.linalg.norm computes it (√(a·a)) at a third of its cost."""
    return math.sqrt(a @ a)


def tangential(position, velocity):
    """(e_r, the velocity's part in the sphere's tangent plane at position)."""
    e_r = position / _norm(position)
    return e_r, velocity - (velocity @ e_r) * e_r


class PathRate:
    def __init__(self, filter_time: float = 0.05):
        if not filter_time > 0.0:
            raise ValueError(f"PathRate: filter_time must be > 0 (got {filter_time})")
        self.filter_time = filter_time
        self.reset()

    def reset(self) -> None:
        self.tangential: np.ndarray | None = None    # the last step's tangential velocity
        self.turn_rate = 0.0                          # filtered, rad/s about e_r

    def advance(self, position, velocity, dt: float) -> tuple[np.ndarray, tuple]:
        """This step's angular velocity of the path (world frame) and the next state (pure)."""
        e_r, v_t = tangential(np.asarray(position, float), np.asarray(velocity, float))
        speed2 = float(v_t @ v_t)
        turn_rate = self.turn_rate
        if self.tangential is not None and speed2 > 0.0:
            raw = float(_cross(self.tangential, v_t) @ e_r) / (speed2 * dt)
            turn_rate = low_pass(turn_rate, raw, dt, self.filter_time)
        position = np.asarray(position, float)
        distance = _norm(position)
        e_r = position / distance
        omega = turn_rate * e_r + _cross(e_r, v_t) / distance
        return omega, (turn_rate, v_t)

    def commit(self, next_state: tuple) -> None:
        self.turn_rate, self.tangential = next_state

    def calc_output(self, position, velocity, dt: float) -> np.ndarray:
        return self.advance(position, velocity, dt)[0]

    def update(self, position, velocity, dt: float) -> None:
        self.commit(self.advance(position, velocity, dt)[1])
