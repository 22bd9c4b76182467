"""Calibrate a kite's few bounded correction parameters on a flight log (docs/validation.md,
Calibration): scipy's least_squares on the errors of kite_validate's open-loop replays at a 1 s
horizon, each quantity over its target (airspeed 1.5 m/s, α 1.5°, β 2°, roll 4°, pitch 3°; the
tension reported, not fitted), the parameters within physical bounds and drawn weakly to their
priors (a parameter the data cannot see stays where physics put it).

The fit flies the aircraft pulled by the measured tension (--tether measured: the aircraft
alone, its tether a straight line) or on the particle tether with the drum at the measured reel
speed plus the length budget's slow rate (--tether model --winch kinematic): with the measured
reel speed alone, the tether's length budget, which FC114's kinematics leave open by 20 m over
a loop (docs/validation.md), would set the errors and bend the aircraft's parameters to it.
Every mode is reported before and after.

Fit on the AP2's reel-out only: the reel-in of the same cycle is held out, to judge the result.

    python scripts/calibrate_kite.py config/flightdata/ap2_fc114_reel_out.csv \
        --kite ap2_2017 --out calibrated.yaml [--max-evaluations 80]

Prints the parameters and the errors before and after; writes the calibrated values into a copy
of the kite's YAML file (--out), everything else as it was.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from kite_sim_ros.cli.errors import one_line_errors
from kite_sim_ros.cli.validate import flight_tether
from kite_sim_ros.io.flight_log import read_flight_log
from kite_sim_ros.io.kite_files import load_kite
from kite_sim_ros.model.tether import TetherParameters
from kite_sim_ros.paths import resolve
from kite_sim_ros.validation.replay import ANGLES, WINCH_MODES, ReplaySettings, errors, validate

HORIZON = 1.0                      # s: the fit's horizon (2 s is reported, not fitted)
# the targets at 1 s (issue 21), the residuals' units. The tension is reported, not fitted: its
# error at these horizons is the tether's start state (docs/validation.md, A window's start),
# which no kite parameter mends; fitted, it would bend the kite's parameters to the tether's.
TARGETS = {"airspeed": 1.5, "alpha": 1.5, "beta": 2.0, "roll": 4.0, "pitch": 3.0}
REPORTED = {**TARGETS, "tension_pct": 20.0}
PRIOR_WEIGHT = 10.0                # a move over a parameter's whole range costs this residual
ENDED = 10.0                       # the residual of each sample a window did not fly


@dataclass(frozen=True)
class Parameter:
    path: str                      # dotted, in the kite definition
    low: float
    high: float
    prior: float
    why: str


PARAMETERS = (
    Parameter("ht.incidence_deg", -3.0, 3.0, 0.0, "the tail's rigging to the wing, unpublished"),
    Parameter("corrections.tail_downwash", 0.5, 1.5, 1.0, "κ of ε = κ 2 C_L/(π AR)"),
    Parameter("corrections.tail_dynamic_pressure_ratio", 0.8, 1.0, 0.9, "η_t, the tail's q"),
    Parameter("ht.control.effectiveness", 0.6, 1.2, 1.0, "the elevator on Glauert's τ"),
    Parameter("wing.control.effectiveness", 0.5, 2.0, 1.0, "the ailerons on the flat plate"),
    # the fin as a whole (its force, moment and rudder): C_n,beta and C_n,dr together
    Parameter("corrections.fin_dynamic_pressure_ratio", 0.4, 1.0, 0.56,
              "η_v (1 - dσ/dβ), the fin's q and sidewash"),
    Parameter("corrections.parasite_drag_area", 0.0, 0.08, 0.04, "C_D S of pod, boom, gear"),
    # the high wing's sideslip-roll coupling as a dihedral (docs/validation.md, Stability
    # derivatives): 2.2 deg gives the identified aircraft's C_l,beta -0.062
    Parameter("wing.dihedral_deg", 0.0, 6.0, 2.2, "the wing's effective dihedral, deg"),
)


def replaced(obj, path: str, value):
    """A frozen dataclass with the field at a dotted path replaced."""
    head, _, rest = path.partition(".")
    if not rest:
        return dataclasses.replace(obj, **{head: value})
    return dataclasses.replace(obj, **{head: replaced(getattr(obj, head), rest, value)})


def value_at(obj, path: str):
    for name in path.split("."):
        obj = getattr(obj, name)
    return obj


def kite_with(kite, values):
    for parameter, value in zip(PARAMETERS, values):
        kite = replaced(kite, parameter.path, float(value))
    return kite


def residuals(kite, log, settings, samples: int, tether: TetherParameters) -> np.ndarray:
    """Every sample's error over its target, each window padded to `samples` with ENDED."""
    result = validate(log, kite, settings, tether=tether)
    parts = []
    for track in result.tracks:
        e = errors(track, HORIZON)
        for name, target in TARGETS.items():
            r = e[name] * (math.degrees(1.0) if name in ANGLES else 1.0) / target
            parts.append(np.concatenate([r, np.full(samples - len(r), ENDED)]))
    return np.concatenate(parts)


def summary_line(result) -> str:
    row = result.horizons
    return "  ".join(f"{h} s: " + ", ".join(f"{k} {_number(row[h][k]['rmse'])}" for k in REPORTED)
                     for h in row)


def _number(value) -> str:
    return "-" if value is None else f"{value:.2f}"


@one_line_errors("calibrate_kite.py")
def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("flight", type=Path)
    parser.add_argument("--kite", default="ap2_2017")
    parser.add_argument("--out", type=Path, required=True, help="the calibrated kite's YAML")
    parser.add_argument("--max-evaluations", type=int, default=80)
    parser.add_argument("--tether", default="measured", choices=("measured", "model"),
                        help="fit the aircraft pulled by the measured tension (default: its "
                        "parameters on its own motion), or on the particle tether")
    parser.add_argument("--winch", default="kinematic", choices=WINCH_MODES,
                        help="with --tether model: the drum at the measured reel speed, the "
                        "measured tension, or the reel speed with the length budget's slow "
                        "rate (default; docs/validation.md)")
    parser.add_argument("--set", action="append", default=[], metavar="tether.KEY=VALUE",
                        help="with --tether model: the flight's tether, as kite_validate's "
                        "--set (default: the thesis')")
    args = parser.parse_args(argv)
    tether = flight_tether(args.set)
    log = read_flight_log(args.flight)
    kite = load_kite(args.kite)
    settings = ReplaySettings(horizons=(HORIZON,), every=1.0, tether=args.tether,
                              winch=args.winch)
    samples = int(round(HORIZON / log.step))
    low = np.array([p.low for p in PARAMETERS])
    span = np.array([p.high - p.low for p in PARAMETERS])
    prior = (np.array([p.prior for p in PARAMETERS]) - low) / span
    start = (np.array([value_at(kite, p.path) for p in PARAMETERS]) - low) / span
    start = np.clip(start, 0.0, 1.0)
    clock, count = time.monotonic(), [0]

    # least_squares steps by diff_step |z| for its differences: on z = 1 + u in [1, 2] that is 2
    # to 4 % of each range everywhere (on u itself a parameter starting at its lower bound, u = 0,
    # would be stepped by roundoff and never move)
    def fun(z):
        count[0] += 1
        u = z - 1.0
        r = residuals(kite_with(kite, low + u * span), log, settings, samples, tether)
        cost = float(r @ r)
        print(f"  evaluation {count[0]:3d} ({time.monotonic() - clock:5.0f} s): cost {cost:10.1f}"
              f"  " + " ".join(f"{v:+.3f}" for v in low + u * span), flush=True)
        return np.concatenate([r, PRIOR_WEIGHT * (u - prior)])

    reports = {f"{pull}, {drum}": ReplaySettings(horizons=(1.0, 2.0), every=1.0,
                                                 tether=pull, winch=drum)
               for pull, drum in (("measured", "speed"), ("model", "speed"),
                                     ("model", "kinematic"))}
    for mode, report in reports.items():
        print(f"before ({mode}): {summary_line(validate(log, kite, report, tether=tether))}",
              flush=True)
    fit = least_squares(fun, 1.0 + start, bounds=(1.0, 2.0), diff_step=0.02, x_scale=1.0,
                        max_nfev=args.max_evaluations)
    values = low + (fit.x - 1.0) * span
    calibrated = kite_with(kite, values)
    for mode, report in reports.items():
        print(f"after ({mode}):  {summary_line(validate(log, calibrated, report, tether=tether))}")
    print(f"{'parameter':42s} {'prior':>8s} {'fitted':>8s}  bounds")
    for p, v in zip(PARAMETERS, values):
        print(f"{p.path:42s} {p.prior:8.3f} {v:8.3f}  [{p.low:g}, {p.high:g}]  {p.why}")
    write_yaml(resolve(args.kite, "kites", suffixes=(".yaml", ".yml")), args.out, values,
               f"{args.flight.name} (--tether {args.tether} --winch {args.winch}"
               + "".join(f" --set {item}" for item in args.set) + ", "
               f"{fit.nfev} evaluations)")
    print(f"wrote {args.out}")
    return 0


def write_yaml(source: Path, out: Path, values, fitted_on: str = "") -> None:
    """The source YAML with each parameter's value set (added where the file lacks it) and
    marked, and a closing block naming what was fitted, on what (`fitted_on`), within which
    bounds: the kite file stays readable by hand."""
    text = source.read_text()
    bounded = sum(math.isclose(v, p.low, abs_tol=1e-6 * (p.high - p.low))
                  or math.isclose(v, p.high, abs_tol=1e-6 * (p.high - p.low))
                  for p, v in zip(PARAMETERS, values))
    lines = ["", f"# fitted by scripts/calibrate_kite.py{' on ' + fitted_on if fitted_on else ''};",
             f"# {bounded} of {len(PARAMETERS)} values at a bound (docs/validation.md)"]
    for p, v in zip(PARAMETERS, values):
        lines.append(f"#   {p.path} = {v:.4g}  (bounds [{p.low:g}, {p.high:g}], prior {p.prior:g})")
    for p, v in zip(PARAMETERS, values):
        text = set_yaml_value(text, p.path, round(float(v), 4))
    text = re.sub(r"^name: .*$", f"name: {out.stem}", text, count=1, flags=re.M)
    text = text.replace(" Not yet calibrated.", "\n# Calibrated: the values at the end.")
    out.write_text(text.rstrip("\n") + "\n" + "\n".join(lines) + "\n")


def set_yaml_value(text: str, path: str, value) -> str:
    """A simple edit in the kite files' layout (two-level blocks and flow mappings): a fitted
    line says so, its comment (the prior's source) kept after it; the result is read back and
    checked by load_kite."""
    *parents, key = path.split(".")
    if parents and parents[-1] == "control":          # `control: {...}` flow mapping
        surface = parents[0]
        block = re.search(rf"^{surface}:\n((?:[ #].*\n|\n)*)", text, re.M)
        body = block.group(1)
        flow = re.search(r"control: \{([^}]*)\}", body, re.S)
        items = [i.strip() for i in flow.group(1).split(",") if i.strip()]
        items = [i for i in items if not i.startswith(f"{key}:")] + [f"{key}: {value}"]
        new_body = body[:flow.start(1)] + ", ".join(items) + body[flow.end(1):]
        return text[:block.start(1)] + new_body + text[block.end(1):]
    section = parents[0]
    block = re.search(rf"^{section}:\n((?:[ #].*\n|\n)*)", text, re.M)
    body = block.group(1)
    line = re.search(rf"^  {key}:[^#\n]*(?:#\s*(.*))?$", body, re.M)
    if line:
        note = f"  # fitted; the prior's source: {line.group(1)}" if line.group(1) else "  # fitted"
        new_body = body[:line.start()] + f"  {key}: {value}{note}" + body[line.end():]
    else:
        new_body = f"  {key}: {value}  # fitted\n" + body
    return text[:block.start(1)] + new_body + text[block.end(1):]


if __name__ == "__main__":
    sys.exit(main())
