#!/usr/bin/env python3
"""A sweep's power curve beside the measured flight (docs/power_curve.md): kite_sweep's
power-curve figure of a sweep folder with FC114's pumping cycle drawn in, its mean cycle power
(config/flightdata/README.md) and its reel-out's mean power from the shipped log, at the log's
mean wind at the aircraft.

    python scripts/power_curve.py DIR [--out docs/power_curve.png]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from kite_sim_ros.io.flight_log import read_flight_log
from kite_sim_ros.sweep.figures import power_curve
from kite_sim_ros.sweep.results import read_manifest, read_rows
from kite_sim_ros.validation.reel_out import (FC114_CYCLE, FC114_LOG, FC114_REEL_OUT_START,
                                              reel_out_means)

FLIGHT_CYCLE_KW = FC114_CYCLE["mean_power_kW"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", type=Path, help="a kite_sweep folder")
    parser.add_argument("--out", type=Path, default=Path("docs/power_curve.png"))
    args = parser.parse_args(argv)
    rows, manifest = read_rows(args.folder), read_manifest(args.folder)
    log = read_flight_log(FC114_LOG)
    reel_out = log.t >= FC114_REEL_OUT_START
    wind = float(np.mean(np.linalg.norm(log.wind_ned[reel_out, :2], axis=1)))
    means = reel_out_means(log, start=FC114_REEL_OUT_START)
    overridden = f" ({', '.join(manifest['set'])})" if manifest.get("set") else ""
    fig = power_curve(rows, list(manifest["axes"]), f"{manifest['scenario']}{overridden}: the AP2 "
                      "over the wind, by the shipped autopilot")
    ax = fig.axes[0]
    ax.plot([wind], [FLIGHT_CYCLE_KW], "*", color="black", markersize=12,
            label=f"FC114, the flight: cycle mean ({wind:.1f} m/s at the aircraft)")
    ax.plot([wind], [means["reel_out_power_kW"]], "*", color="black", mfc="white", markersize=12,
            label="FC114: its reel-out's mean power")
    ax.legend(fontsize=7, loc="upper left")
    fig.savefig(args.out, dpi=110)
    print(f"FC114: wind {wind:.2f} m/s at the aircraft, cycle {FLIGHT_CYCLE_KW} kW, reel-out "
          f"{means['reel_out_power_kW']:.2f} kW; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
