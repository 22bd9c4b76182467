"""kite_run SCENARIO.yaml [--out BAG] [--duration S] [--set KEY=VALUE ...] [--json]: fly a
scenario headless and record it as a rosbag2 MCAP bag (the topics a live run records)."""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from ..analysis.cycles import cycles_report
from ..io.schema import assignments
from ..io.signals import StopSignals
from ..sim.runner import run_scenario
from ..sim.scenario import load_scenario
from .errors import EXIT_FLIGHT_FAILED, InputError, one_line_errors
from .progress import progress_bar

ROWS = [("sim_time", "sim time", "s", "{:.2f}"), ("wall_time", "wall time", "s", "{:.2f}"),
        ("real_time_factor", "real-time factor", "", "{:.1f}"),
        ("mean_power", "mean power", "kW", "{:.2f}", 1e-3), ("peak_power", "peak power", "kW", "{:.2f}", 1e-3),
        ("tether_reeled_out", "tether reeled out", "m", "{:.1f}"),
        ("airspeed_min", "airspeed min", "m/s", "{:.1f}"), ("airspeed_max", "airspeed max", "m/s", "{:.1f}"),
        ("alpha_min_deg", "alpha min", "deg", "{:.1f}"), ("alpha_max_deg", "alpha max", "deg", "{:.1f}"),
        ("beta_min_deg", "beta min", "deg", "{:.1f}"), ("beta_max_deg", "beta max", "deg", "{:.1f}"),
        ("force_min", "tether force min", "N", "{:.0f}"), ("force_max", "tether force max", "N", "{:.0f}")]


def format_summary(summary: dict) -> str:
    lines = []
    for key, label, unit, fmt, *scale in ROWS:
        value = summary[key] * (scale[0] if scale else 1.0)
        lines.append(f"  {label:<20}{fmt.format(value):>10} {unit}")
    if summary["crashed"]:
        lines.append(f"  crashed: {summary['crash_particle']} reached the ground")
    if summary["cut_out"]:
        lines.append(f"  cut out at {summary['sim_time']:.1f} s: {summary['cut_out']} (the "
                     f"autopilot parks; the landing is not modelled)")
    if summary["solver_failures"]:
        lines.append(f"  solver failures: {summary['solver_failures']}"
                     + (" (the flight failed)" if summary["solver_failed"] else ""))
    if "figures_of_eight" in summary:
        lines.append(f"  {'figures of eight':<20}{summary['figures_of_eight']:>10.1f}")
    lines.extend(cycles_report(summary.get("pumping_cycles")))
    return "\n".join(lines)


def set_overrides(items) -> dict:
    """--set KEY=VALUE items as nested overrides; a malformed one is refused in one line."""
    import yaml
    try:
        return assignments(items)
    except (ValueError, yaml.YAMLError) as e:
        first = str(e).strip().splitlines()[0]
        raise InputError(f"--set: {first}") from None


def flight_duration(given: float | None, scenario) -> float:
    """The flight's duration: finite, and at least one control step."""
    duration = scenario.duration if given is None else given
    step = 1.0 / scenario.rate_hz
    if not (math.isfinite(duration) and duration >= step):
        raise InputError(f"--duration: must be a finite number of seconds, at least one control "
                         f"step ({step:g} s) (got {duration:g})")
    return duration


def _say(text: str) -> None:
    print(f"kite_run: {text}", file=sys.stderr, flush=True)


@one_line_errors("kite_run")
def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="kite_run", description=__doc__)
    parser.add_argument("scenario", help="a scenario YAML, or a name under config/scenarios")
    parser.add_argument("--out", type=Path, help="bag folder (default out/<scenario name>)")
    parser.add_argument("--duration", type=float, help="simulated seconds (default: the scenario's)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument("--no-record", action="store_true", help="do not write a bag")
    parser.add_argument("--overwrite", action="store_true",
                        help="record into --out even if it holds files (they are replaced)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a key of the scenario (dotted, a YAML value), e.g. "
                             "environment.v_ref=9.0 or autopilot.reel_in.winch.v_set_in=-2.5")
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario, set_overrides(args.set))
    duration = flight_duration(args.duration, scenario)
    out = None if args.no_record else (args.out or Path("out") / Path(args.scenario).stem)
    if out is not None and args.overwrite and out.is_dir():
        import shutil
        shutil.rmtree(out)
    stop = StopSignals()
    try:
        with progress_bar(duration, "s sim") as progress:
            summary = run_scenario(scenario, out=out, duration=duration, progress=progress,
                                   stop=stop, announce=_say, name=Path(args.scenario).stem)
    finally:
        stop.restore()
    if out is not None:
        summary["bag"] = str(out)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(f"{Path(args.scenario).stem}: {scenario.description}".rstrip(": ")
              + (f" (with {', '.join(args.set)})" if args.set else ""))
        print(format_summary(summary))
        if out is not None:
            print(f"  bag: {out}")
    if summary["solver_failed"]:
        print(f"kite_run: the solver failed the flight at t = {summary['sim_time']:.2f} s "
              f"({summary['solver_message']})" + (f"; the bag {out} holds it up to then"
                                                   if out is not None else ""), file=sys.stderr)
        return EXIT_FLIGHT_FAILED
    if summary["stopped_by_signal"]:
        return 128 + summary["stopped_by_signal"]
    return 0
