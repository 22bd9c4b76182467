"""kite_validate FLIGHT.csv: the model against a measured flight (docs/validation.md). Windows
start from measured samples every --every s and fly open loop on the measured deflections, reel
speed and wind; for each horizon the RMSE and mean error (bias) of airspeed, α, β, roll, pitch,
p, q, r, tether tension and position over the first h seconds of every window, as a table, as
JSON (--json, on stdout) and as figures (--out). The particle tether is the thesis' unless
--set tether.KEY=VALUE says what the flight flew (FC114: docs/validation.md)."""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

from ..io.flight_log import read_flight_log
from ..io.schema import build
from ..model.tether import TetherParameters
from ..validation.replay import (QUANTITIES, TETHERS, WINCH_MODES, WIND_FIELDS, ReplaySettings,
                                 validate)
from .errors import InputError, one_line_errors
from .progress import progress_bar
from .run import set_overrides

UNITS = {"airspeed": "m/s", "alpha": "deg", "beta": "deg", "roll": "deg", "pitch": "deg",
         "p": "deg/s", "q": "deg/s", "r": "deg/s", "tension": "N", "tension_pct": "%",
         "position": "m"}


def _horizons(text: str) -> tuple:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise InputError(f"--horizons: expected numbers separated by commas, got {text!r}") \
            from None
    if not values or any(not (0.0 < v < 3600.0) for v in values):
        raise InputError(f"--horizons: every horizon must be in (0, 3600) s, got {text!r}")
    return tuple(sorted(set(values)))


def flight_tether(items) -> TetherParameters:
    """The tether of --set tether.KEY=VALUE items (the scenario's keys), the thesis' where left
    out; anything but tether.* is refused in one line."""
    overrides = set_overrides(items)
    other = sorted(set(overrides) - {"tether"})
    if other:
        raise InputError(f"--set: only the flight's tether.KEY=VALUE is taken (got {other[0]})")
    return build(TetherParameters, overrides.get("tether", {}), "--set", prefix="tether")


def table(summary: dict) -> list[str]:
    """The report's lines: one row a quantity, RMSE (bias) per horizon."""
    horizons = list(summary["horizons"])
    lines = [f"{summary['kite']} against {summary['file']}: {summary['windows']} windows"
             + (f", {summary['skipped_for_gaps']} skipped for gaps" if summary["skipped_for_gaps"]
                else "")
             + (f", {summary['ended_early']} ended early (crash or solver failure)"
                if summary["ended_early"] else "")
             + (f", {summary['tension_fit_missed']} started off the measured tension (no "
                f"tether length gives it; worst {100 * summary['tension_fit_worst']:.0f} %)"
                if summary["tension_fit_missed"] else ""),
             f"the log's length budget (distance gained less tether reeled and stretched) "
             f"swings by {summary['length_budget_swing_m']:.1f} m; a taut tether's shape "
             "holds about a metre (docs/validation.md)",
             f"{'RMSE (bias)':<18}" + "".join(f"{h + ' s':>20}" for h in horizons)]
    for name in QUANTITIES[:-2] + ("tension", "tension_pct", "position"):
        cells = []
        for h in horizons:
            e = summary["horizons"][h][name]
            cells.append("(an input)" if e["rmse"] is None else
                         f"{e['rmse']:9.3g} ({e['bias']:+.3g})")
        lines.append(f"{name + ' ' + UNITS[name]:<18}" + "".join(f"{c:>20}" for c in cells))
    return lines


@one_line_errors("kite_validate")
def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="kite_validate", description=__doc__.split("\n\n")[0])
    parser.add_argument("flight", type=Path, help="a flight log CSV (config/flightdata/README.md)")
    parser.add_argument("--kite", default="ap2", help="a kite name or definition file")
    parser.add_argument("--horizons", default="0.5,1,2,5", help="s, comma separated")
    parser.add_argument("--every", type=float, default=1.0, help="s between window starts")
    parser.add_argument("--wind", default="reconstructed", choices=WIND_FIELDS,
                        help="the wind at the kite (docs/validation.md)")
    parser.add_argument("--winch", default="speed", choices=WINCH_MODES,
                        help="the winch follows the measured reel speed, the measured tension, "
                        "or the reel speed with the length budget's slow rate (kinematic)")
    parser.add_argument("--tether", default="model", choices=TETHERS,
                        help="the particle tether, or the measured tension pulling the kite "
                        "(the aircraft alone; the tension not compared)")
    parser.add_argument("--set", action="append", default=[], metavar="tether.KEY=VALUE",
                        help="the flight's tether, as a scenario's tether keys (docs/settings.md; "
                        "FC114's is config/scenarios/pumping_cycles.yaml's); default: the thesis'")
    parser.add_argument("--out", type=Path, help="a folder for the figures")
    parser.add_argument("--json", action="store_true", help="the summary as JSON on stdout")
    args = parser.parse_args(argv)
    settings = ReplaySettings(horizons=_horizons(args.horizons), every=args.every,
                              wind_field=args.wind, winch=args.winch, tether=args.tether)
    tether = flight_tether(args.set)
    log = read_flight_log(args.flight)
    with progress_bar(1.0, "windows", "kite_validate") as update:
        result = validate(log, args.kite, settings, tether=tether,
                          progress=lambda done, total: update(done / total))
    summary = {**result.summary(), "tether": dataclasses.asdict(tether)}
    if not result.tracks:
        raise InputError(f"{args.flight}: no window of {max(settings.horizons):g} s fits "
                         f"(the log spans {log.t[-1] - log.t[0]:.2f} s)")
    if args.out is not None:
        from ..validation.figures import save_all
        for path in save_all(result, log, args.out):
            print(f"wrote {path}", file=sys.stderr)
    if args.json:
        print(json.dumps(summary, indent=1))
    else:
        print("\n".join(table(summary)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
