"""A simulated flight written as a flight log (the columns of io/flight_log.py): what
kite_validate must reproduce to within roundoff and its own start-up assumptions."""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..control.autopilot import Autopilot
from ..control.kite_state import KiteState
from ..sim.runner import build
from .frames import WindFrame, euler_ned

EXCITATION_HOLD = 0.2        # s: the random binary signal's shortest level


def simulated_log(scenario, seconds: float, heading_deg: float = 104.0,
                  excitation_deg: float = 0.0, seed: int = 0) -> dict:
    """{column: (n,) array} of `scenario` flown by its autopilot for `seconds` at its rate, in
    a NED frame whose x_W points `heading_deg` east of north (a log's frame is not the model's).
    The deflections are the commanded ones, as a log has them. `excitation_deg`: a random
    binary signal of that amplitude added to each surface's command (its own, switching at
    most every EXCITATION_HOLD s), as system identification flies, so that a regression can
    tell the surfaces apart from the autopilot's answers to the state."""
    frame = WindFrame(math.radians(heading_deg))
    rng = np.random.default_rng(seed)
    hold = max(1, int(round(EXCITATION_HOLD * scenario.rate_hz)))
    excitation = np.zeros(3)
    sim, _ = build(scenario)
    autopilot = Autopilot(scenario.autopilot, kite=sim.kite)
    dt = 1.0 / scenario.rate_hz
    rows = []
    obs = sim.observation
    for _ in range(int(round(seconds * scenario.rate_hz)) + 1):
        inputs = autopilot.step(KiteState.from_observation(obs), dt).inputs
        if excitation_deg and len(rows) % hold == 0:
            excitation = math.radians(excitation_deg) * rng.choice([-1.0, 1.0], size=3)
        if excitation_deg:
            inputs = dataclasses.replace(inputs, aileron=inputs.aileron + excitation[0],
                                         elevator=inputs.elevator + excitation[1],
                                         rudder=inputs.rudder + excitation[2])
        rows.append(_row(obs, inputs, frame))
        obs = sim.step(dt, inputs)
        if obs.crashed or obs.failed:
            raise RuntimeError(f"the simulated flight ended at {obs.time:.2f} s")
    return {name: np.array([row[name] for row in rows]) for name in rows[0]}


def _row(obs, inputs, frame: WindFrame) -> dict:
    ned_from_body = frame.ned_from_body(obs.attitude)
    row = {"t": obs.time, "aileron": inputs.aileron, "elevator": inputs.elevator,
           "rudder": inputs.rudder}
    for prefix, vector in (("wind", obs.wind), ("pos", obs.position), ("vel", obs.velocity)):
        row.update(zip((f"{prefix}_n", f"{prefix}_e", f"{prefix}_d"), frame.to_ned(vector)))
    row.update({f"R{i}{j}": ned_from_body[i, j] for i in range(3) for j in range(3)})
    row.update(zip(("p", "q", "r"), obs.body_rates))
    row.update(zip(("roll", "pitch", "yaw"), euler_ned(ned_from_body)))
    row.update(airspeed=obs.airspeed, alpha=obs.angle_of_attack, beta=obs.sideslip,
               tether_tension=obs.tether_force_ground, tether_speed=obs.reel_out_speed)
    return row
