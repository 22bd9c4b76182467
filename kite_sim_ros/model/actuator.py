"""The control-surface actuators: a first-order lag behind the command, then a slew-rate limit,
advanced once per control step (the deflection is held over the step, as the commands are)."""
from __future__ import annotations

import math


def actuator_step(deflection: float, command: float, dt: float, rate_limit: float,
                  time_constant: float) -> float:
    """A surface's deflection after dt (rad): lag with time constant τ (exact for a command held
    over dt, none when τ = 0), then at most rate_limit·dt of travel (rad/s). Floats: a step of
    the three surfaces in Python's math costs about a microsecond, less than a numpy or numba
    call on three-element arrays."""
    blend = -math.expm1(-dt / time_constant) if time_constant > 0.0 else 1.0
    lagged = deflection + blend * (command - deflection)
    travel = rate_limit * dt
    return deflection + min(max(lagged - deflection, -travel), travel)


def actuators_step(deflections, commands, dt: float, rate_limits, time_constants) -> list:
    """actuator_step of each surface (sequences of floats, SURFACES' order)."""
    return [actuator_step(d, c, dt, r, tau)
            for d, c, r, tau in zip(deflections, commands, rate_limits, time_constants)]
