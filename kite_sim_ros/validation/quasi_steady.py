"""Quasi-steady relations of a flight log: the lift coefficient from the force balance."""
from __future__ import annotations

import numpy as np
from scipy.signal import savgol_filter

from ..io.flight_log import FlightLog
from ..model.atmosphere import DENSITY_SCALE_HEIGHT, RHO_0
from ..model.dynamics import GRAVITY
from ..model.observables import air_velocity_body

# the velocity's derivative: a quadratic over 0.22 s (11 samples at 50 Hz), which passes the
# manoeuvres (~1 Hz) and not the INS' sample noise
SMOOTHING_SAMPLES = 11


def log_derivative(log: FlightLog, values: np.ndarray,
                   samples: int = SMOOTHING_SAMPLES) -> np.ndarray:
    """d/dt of a log's samples (n, ...) along its time: a quadratic Savitzky-Golay fit over
    `samples` (odd; fewer in a short log)."""
    window = min(samples, len(log.t) // 2 * 2 - 1)
    return savgol_filter(values, window, 2, deriv=1, delta=log.step, axis=0)


def log_lift_coefficient(log: FlightLog, mass: float, wing_area: float) -> np.ndarray:
    """(n,) C_L = L / (q S) of the log: the aerodynamic force m a - m g - T û (û from the kite
    to the ground station, the tension measured at the ground as the kite's: a straight, light
    tether), its part across the measured air velocity."""
    acceleration = log_derivative(log, log.velocity_ned)
    to_station = -log.position_ned / np.linalg.norm(log.position_ned, axis=1)[:, None]
    weight = mass * np.array([0.0, 0.0, GRAVITY])
    aero = mass * acceleration - weight - log.tether_tension[:, None] * to_station
    air = np.einsum("nij,nj->ni", log.ned_from_body,
                    air_velocity_body(log.airspeed, log.alpha, log.beta))
    along = air / np.linalg.norm(air, axis=1)[:, None]
    lift = aero - np.sum(aero * along, axis=1)[:, None] * along
    rho = RHO_0 * np.exp(log.position_ned[:, 2] / DENSITY_SCALE_HEIGHT)    # height = -pos_d
    return np.linalg.norm(lift, axis=1) / (0.5 * rho * log.airspeed ** 2 * wing_area)
