"""kite_plot BAG [--out DIR]: figures of a flight (thesis Figs 7.1, 7.4, 7.10, 7.11) and
summary.json, from any bag with our topics (kite_run or the live node)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..analysis.bag_data import flight_summary, read_flight
from ..analysis.cycles import cycles_report
from ..analysis.figures import FIGURES, OPTIONAL_FIGURES, save
from .errors import one_line_errors


@one_line_errors("kite_plot")
def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="kite_plot", description=__doc__)
    parser.add_argument("bag", type=Path, help="a rosbag2 bag folder")
    parser.add_argument("--out", type=Path, help="folder for the figures (default BAG/plots)")
    parser.add_argument("--flight", type=int, default=0,
                        help="of a bag with resets in it, the flight to draw (1 = the first; "
                             "default: the last)")
    args = parser.parse_args(argv)
    try:
        flight = read_flight(args.bag)
    except Exception as e:   # rosbags raises its own errors for missing or broken bags
        print(f"kite_plot: cannot read {args.bag}: {e}", file=sys.stderr)
        return 2
    count = len(flight.starts)
    if not 0 <= args.flight <= count:
        print(f"kite_plot: {args.bag} holds {count} flight{'s' * (count > 1)}, not a flight "
              f"{args.flight}", file=sys.stderr)
        return 2
    if count > 1:
        k = args.flight - 1 if args.flight else count - 1
        print(f"  {args.bag} holds {count} flights (resets); drawing flight {k + 1} "
              f"(from {flight.starts[k]:.2f} s; --flight N for another)")
        flight = flight.flight(k)
    missing = [t for t in ("position", "winch/state", "power", "telemetry/airspeed") if t not in flight]
    if missing:
        print(f"kite_plot: {args.bag} lacks the topics {', '.join(missing)}", file=sys.stderr)
        return 2
    out = args.out or args.bag / "plots"
    out.mkdir(parents=True, exist_ok=True)
    figures = {**FIGURES, **{name: draw for name, (draw, needs) in OPTIONAL_FIGURES.items()
                             if needs in flight}}
    for name, draw in figures.items():
        save(draw(flight), out / name)
        print(f"  wrote {out / name}")
    summary = flight_summary(flight)
    for line in cycles_report(summary.get("pumping_cycles")):
        print(line)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(f"  wrote {out / 'summary.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
