#!/usr/bin/env python3
"""Quasi-steady check of the autopilot's crosswind flight (issue 9): the mean tether force on
straight crosswind stretches against the massless quasi-steady theory,

    F = ½ ρ v_w² S C_R [1 + (L/D)²] (cos β cos φ − f)²,   f = v_ro / v_w,

with β the elevation, φ the azimuth, C_R = sqrt(C_L² + C_D²) and L/D of the kite alone and of the
kite with the tether's equivalent drag (0.32 C_D,t l d / S, eq 7.1); the thesis found its forces
69-78 % below this and blamed the massless theory.

    python scripts/quasi_steady_check.py [SCENARIO ...]      (default: case3_reelout case4_reelout)
"""
from __future__ import annotations

import math
import sys

import numpy as np

from kite_sim_ros.control.autopilot import Autopilot
from kite_sim_ros.model.atmosphere import air_density
from kite_sim_ros.model.observables import quasi_steady_tether_force
from kite_sim_ros.control.kite_state import KiteState
from kite_sim_ros.sim.runner import build
from kite_sim_ros.sim.scenario import load_scenario

STRAIGHT_AZIMUTH_DEG = 15.0     # |azimuth| below this on a to_left / to_right stretch


def straight_stretches(name: str):
    scenario = load_scenario(name)
    sim, _ = build(scenario)
    autopilot = Autopilot(scenario.autopilot, kite=sim.kite)
    dt = 1.0 / scenario.rate_hz
    rows = []
    for _ in range(int(round(scenario.duration / dt))):
        inputs = autopilot.step(KiteState.from_observation(sim.observation), dt).inputs
        o = sim.step(dt, inputs)
        straight = (autopilot.planner.phase in ("to_left", "to_right")
                    and abs(math.degrees(o.azimuth)) < STRAIGHT_AZIMUTH_DEG and o.time > 10.0)
        if not straight:
            continue
        rho = air_density(o.height, sim.model.rho_0)
        v_w = float(o.wind[0])
        cd_tether = o.lift_coefficient / o.lift_to_drag_with_tether - o.drag_coefficient
        f = o.reel_out_speed / v_w
        geometry = (math.cos(o.elevation) * math.cos(o.azimuth) - f) ** 2
        # the kite alone, and with the tether's equivalent drag (the Observation's own)
        predicted = [quasi_steady_tether_force(rho, v_w, sim.wing_area, o.lift_coefficient, cd,
                                               o.elevation, o.azimuth, o.reel_out_speed)
                     for cd in (o.drag_coefficient, o.drag_coefficient + cd_tether)]
        rows.append((o.tether_force_kite, o.tether_force_ground, *predicted,
                     o.lift_to_drag, o.lift_to_drag_with_tether, o.airspeed,
                     v_w * math.sqrt(geometry) * math.sqrt(1.0 + o.lift_to_drag_with_tether**2)))
    return np.array(rows)


def main(names) -> int:
    print(f"{'scenario':<15}{'samples':>8}{'F kite':>9}{'F ground':>9}{'F qs kite':>11}"
          f"{'F qs +tether':>13}{'kite/qs':>9}{'L/D':>6}{'L/D+t':>7}{'v_a':>6}{'v_a qs':>8}")
    for name in names:
        r = straight_stretches(name)
        m = r.mean(axis=0)
        print(f"{name:<15}{len(r):>8}{m[0]:>9.0f}{m[1]:>9.0f}{m[2]:>11.0f}{m[3]:>13.0f}"
              f"{100 * (m[0] / m[3] - 1):>8.0f}%{m[4]:>6.1f}{m[5]:>7.1f}{m[6]:>6.1f}{m[7]:>8.1f}")
    print("(F qs: the quasi-steady force with the kite's L/D, and with the tether's equivalent drag; "
          "kite/qs: the measured force at the kite against the latter; v_a qs: the airspeed the "
          "theory gives, v_w (cos β cos φ - f) sqrt(1 + (L/D)²))")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:] or ["case3_reelout", "case4_reelout"]))
