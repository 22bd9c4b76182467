"""The pumping cycles in the flight's conditions beside the flight (docs/validation.md, The
pumping cycle against FC114): the autopilot flies config/scenarios/pumping_cycles.yaml (the
wind, tether and stroke of FC114's conditions) with each kite; per complete cycle the mean
power, the reel-out's mean tension, speed, power, airspeed and α, the cycle time and the stroke,
beside the same quantities of the flight (the reel-out from the shipped log; the cycle's mean
power and time from config/flightdata/README.md, as the reel-in is held out); and where the
reel-out flew: its mean elevation, cos β cos φ (the share of the wind along the tether, eq 7.2)
and the wind at the kite.

    python scripts/pumping_vs_flight.py [KITE ...] [--seconds 400]      (default: ap2)
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import sys

from kite_sim_ros.io.flight_log import read_flight_log
from kite_sim_ros.sim.runner import run_scenario
from kite_sim_ros.sim.scenario import load_scenario
from kite_sim_ros.validation.reel_out import (FC114_CYCLE, FC114_LOG, FC114_REEL_OUT_START,
                                              reel_out_means)

COLUMNS = ("mean_power_kW", "cycle_s", "tension_kN", "reel_speed", "reel_out_power_kW",
           "airspeed", "alpha_deg", "stroke_m", "elevation_deg", "wind_cosine", "wind_speed")


def flight_row() -> dict:
    return {**FC114_CYCLE,
            **reel_out_means(read_flight_log(FC114_LOG), start=FC114_REEL_OUT_START)}


def kite_rows(kite: str, seconds: float) -> list[dict]:
    """One row per complete cycle of the autopilot flying the pumping cycles with `kite` (the
    cycle statistics of kite_run --json)."""
    scenario = dataclasses.replace(load_scenario("pumping_cycles"), kite=kite)
    return [{"mean_power_kW": 1e-3 * c["mean_power_cycle"], "cycle_s": c["duration"],
             "tension_kN": 1e-3 * c["force_mean_reel_out"], "reel_speed": c["reel_out_speed_mean"],
             "reel_out_power_kW": 1e-3 * c["mean_power_reel_out"],
             "airspeed": c["airspeed_mean_reel_out"],
             "alpha_deg": math.degrees(c["alpha_mean_reel_out"]),
             "stroke_m": c["length_max"] - c["length_min"],
             "elevation_deg": math.degrees(c["elevation_mean_reel_out"]),
             "wind_cosine": c["wind_cosine_reel_out"], "wind_speed": c["wind_speed_mean_reel_out"]}
            for c in run_scenario(scenario, duration=seconds)["pumping_cycles"]]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("kites", nargs="*", default=["ap2"])
    parser.add_argument("--seconds", type=float, default=400.0, help="simulated per kite")
    args = parser.parse_args(argv)
    flight = flight_row()
    print(f"{'':22s}" + "".join(f"{c:>18s}" for c in COLUMNS))
    print(f"{'FC114':22s}" + "".join(f"{flight[c]:18.2f}" for c in COLUMNS), flush=True)
    for kite in args.kites:
        rows = kite_rows(kite, args.seconds)
        for i, row in enumerate(rows):
            print(f"{kite + f' cycle {i + 1}':22s}" + "".join(f"{row[c]:18.2f}" for c in COLUMNS),
                  flush=True)
        if not rows:
            print(f"{kite}: no complete cycle in {args.seconds:g} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
