"""The control-surface actuators: a first-order lag behind the command, then a slew-rate limit,
advanced once per control step (the deflection is held over the step, as the commands are)."""
from __future__ import annotations

import math

from numba import vectorize


def actuator_step(deflection, command, dt, rate_limit, time_constant):
    """Deflections after dt (rad): lag with time constant τ (exact for a command held over dt,
    none when τ = 0), then at most rate_limit·dt of travel (rad/s). Works elementwise."""
    return _actuator_step(deflection, command, dt, rate_limit, time_constant)


# a compiled ufunc: a step of the three surfaces costs a microsecond, not the 40 of numpy's
# dozen small-array operations (a ufunc takes no keywords: hence the function above)
@vectorize(cache=True)          # compiled on first use (a signature would compile at import)
def _actuator_step(deflection, command, dt, rate_limit, time_constant):
    blend = -math.expm1(-dt / time_constant) if time_constant > 0.0 else 1.0
    lagged = deflection + blend * (command - deflection)
    travel = rate_limit * dt
    return deflection + min(max(lagged - deflection, -travel), travel)
