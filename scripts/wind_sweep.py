#!/usr/bin/env python3
"""How the autopilot's pumping cycles hold up in other winds.

Flies a pumping scenario (default config/scenarios/pumping_cycles.yaml, tuned at v_ref 9.3 m/s)
at several v_ref and prints, per wind: the complete cycles, the mean cycle power, the net energy
and the reel-in's share of the reel-out energy per cycle, the tether force range while a force
controller of the winch is in charge and the seconds per cycle it spent outside
[f_low - 10 %, f_high + 10 %] (the force band of docs/force_band.md), per phase.

    python scripts/wind_sweep.py [--scenario pumping_cycles] [--v-ref 8.5 9.0 9.3 ...]
        [--duration 650] [--set power.force_alpha.ceiling=0.97 ...] [--jobs 2] [--figure PNG]

`--set KEY=VALUE` overrides a key of the scenario (dotted, YAML value), e.g.
`autopilot.reel_in.winch.v_set_in=-2.5`, so that a variant of the controller can be compared
over the same winds.
"""
from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np

from kite_sim_ros.analysis.cycles import CYCLE_PHASES
from kite_sim_ros.io.schema import assignments, merged
from kite_sim_ros.sim.runner import run_scenario
from kite_sim_ros.sim.scenario import load_scenario

WINDS = (8.5, 9.0, 9.2, 9.3, 9.4, 9.6, 10.0)


def fly(scenario: str, v_ref: float, overrides: dict, duration: float | None) -> dict:
    """One wind: the scenario's summary, reduced to the per-wind row."""
    loaded = load_scenario(scenario, merged(overrides, {"environment": {"v_ref": v_ref}}))
    s = run_scenario(loaded, out=None, duration=duration)
    cycles = s.get("cycles", [])

    def mean(key):
        return float(np.mean([c[key] for c in cycles])) if cycles else float("nan")

    def extreme(key, pick):
        values = [c[key] for c in cycles if np.isfinite(c.get(key, np.nan))]
        return float(pick(values)) if values else float("nan")

    return {"v_ref": v_ref, "cycles": len(cycles), "crashed": bool(s["crashed"]),
            "power": mean("mean_power_cycle"),
            "energy_net": mean("energy_net"), "reel_in_fraction": mean("reel_in_fraction"),
            "force_min": extreme("force_min_active", min), "force_max": extreme("force_max_active", max),
            **{f"outside_{p}": mean(f"time_outside_band_{p}") for p in CYCLE_PHASES}}


def print_row(r: dict) -> None:
    outside = " ".join(f"{r[f'outside_{p}']:10.2f}" for p in CYCLE_PHASES)
    print(f"{r['v_ref']:6.2f} {r['cycles']:6d} {'yes' if r['crashed'] else 'no':>7s} "
          f"{r['power'] / 1e3:8.2f} {r['energy_net'] / 1e3:8.0f} {100 * r['reel_in_fraction']:7.1f} "
          f"{r['force_min']:7.0f} {r['force_max']:7.0f} {outside}", flush=True)


def plot(rows, path: str) -> None:
    """Seconds outside the band per cycle (stacked by phase) and the mean cycle power."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    v = np.array([r["v_ref"] for r in rows])
    width = 0.6 * (np.min(np.diff(v)) if len(v) > 1 else 0.5)
    fig, (ax0, ax1) = plt.subplots(2, 1, sharex=True, figsize=(7, 5.5))
    bottom = np.zeros(len(rows))
    for phase, colour in zip(CYCLE_PHASES, ("tab:green", "tab:orange", "tab:blue")):
        values = np.nan_to_num([r[f"outside_{phase}"] for r in rows])
        ax0.bar(v, values, width, bottom=bottom, color=colour, label=phase.replace("_", "-"))
        bottom += values
    ax0.set_ylabel("outside the band\n[s per cycle]")
    ax0.legend(fontsize=8)
    ax0.grid(True, axis="y", alpha=0.3)
    ax1.plot(v, [r["power"] / 1e3 for r in rows], "o-")
    ax1.set_ylabel("mean cycle power [kW]")
    ax1.set_xlabel("v_ref at 6 m [m/s]")
    ax1.grid(True, alpha=0.3)
    ax0.set_title("pumping cycles in other winds")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="pumping_cycles")
    parser.add_argument("--v-ref", type=float, nargs="+", default=list(WINDS), help="m/s at z_ref")
    parser.add_argument("--duration", type=float, default=None, help="s (default: the scenario's)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario key (dotted; the value is YAML)")
    parser.add_argument("--jobs", type=int, default=2, help="flights at once")
    parser.add_argument("--figure", help="write the table as a PNG figure")
    args = parser.parse_args()
    try:
        overrides = assignments(args.set)
    except ValueError as e:
        parser.error(f"--set {e}")
    load_scenario(args.scenario, overrides)              # a bad key fails here, once
    print(f"{args.scenario} at {len(args.v_ref)} winds" + (f", with {', '.join(args.set)}" if args.set else ""))
    outside = " ".join(f"{p.replace('_', '-'):>10s}" for p in CYCLE_PHASES)
    print(f"{'v_ref':>6s} {'cycles':>6s} {'crashed':>7s} {'P kW':>8s} {'E net kJ':>8s} {'in/out%':>7s} "
          f"{'F min':>7s} {'F max':>7s} {outside}")
    print(f"{'m/s':>6s} {'':>6s} {'':>7s} {'':>8s} {'':>8s} {'':>7s} {'N':>7s} {'N':>7s} "
          + " ".join(f"{'s out/cyc':>10s}" for _ in CYCLE_PHASES))
    start, rows = time.perf_counter(), []
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = [pool.submit(fly, args.scenario, v, overrides, args.duration) for v in args.v_ref]
        for future in as_completed(futures):             # each row as its flight lands
            rows.append(future.result())
            print_row(rows[-1])
    rows.sort(key=lambda r: r["v_ref"])
    total = sum(np.nansum([r[f"outside_{p}"] for p in CYCLE_PHASES]) for r in rows)
    print(f"({time.perf_counter() - start:.0f} s; {total:.2f} s per cycle outside the band, summed "
          f"over the winds; F min / F max: while a force controller is in charge)")
    if args.figure:
        plot(rows, args.figure)
        print(f"wrote {args.figure}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
