"""The control-surface actuators: a first-order lag behind the command, then a slew-rate limit,
advanced once per control step (the deflection is held over the step, as the commands are)."""
from __future__ import annotations

import numpy as np


def actuator_step(deflection, command, dt, rate_limit, time_constant):
    """Deflections after dt (rad): lag with time constant τ (exact for a command held over dt,
    none when τ = 0), then at most rate_limit·dt of travel (rad/s). Works elementwise."""
    deflection, command = np.asarray(deflection, float), np.asarray(command, float)
    tau = np.asarray(time_constant, float)
    with np.errstate(divide="ignore", over="ignore"):
        blend = np.where(tau > 0.0, -np.expm1(-dt / np.where(tau > 0.0, tau, 1.0)), 1.0)
    lagged = deflection + blend * (command - deflection)
    travel = np.asarray(rate_limit, float) * dt
    return deflection + np.clip(lagged - deflection, -travel, travel)
