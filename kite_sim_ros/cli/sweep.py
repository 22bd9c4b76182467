"""kite_sweep SCENARIO --axis KEY=START:STOP:STEP [--axis ...] [--set KEY=VALUE ...]
[--duration S] [--workers N | --scheduler tcp://HOST:PORT] [--kites-per-task K] [--resume]
--out DIR: fly a scenario over the product of its axes on Dask distributed and write
DIR/results.csv, DIR/results.parquet (one row per run, the names and values of kite_run --json's
summary) and the power curve, force and reel-speed, and success-map figures."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from ..io.signals import StopSignals
from ..sweep.figures import OUTCOMES, draw_all, outcome
from ..sweep.flight import failed_row, load_run
from ..sweep.grid import grid, parse_axis, run_name
from ..sweep.results import (MANIFEST, RESULTS_CSV, RESULTS_PARQUET, Results, read_manifest,
                             read_rows, write_manifest)
from .errors import REFUSED, InputError, describe, one_line_errors
from .progress import progress_bar
from .run import flight_duration, set_overrides


def _axes(items):
    if not items:
        raise InputError("--axis: give at least one axis, KEY=START:STOP:STEP or KEY=V1,V2,...")
    try:
        axes = [parse_axis(item) for item in items]
        return axes, grid(axes)
    except ValueError as e:
        raise InputError(str(e)) from None


def _previous(out: Path, manifest: dict, resume: bool, overwrite: bool, retry_failed: bool):
    """The rows kept from an earlier sweep in `out` ([] for a new one); refuses to mix sweeps."""
    if not (out / MANIFEST).is_file() and not (out / RESULTS_PARQUET).is_file():
        return []
    if overwrite:
        return []
    if not resume:
        raise InputError(f"{out} holds a sweep's results: --resume to go on with it, "
                         "--overwrite to start again")
    # what decides a run's result must match; the axes may gain or lose values (runs are
    # found by name) but not change their keys (the table's columns)
    before = read_manifest(out) or {}
    same = {**manifest, "axes": list(manifest["axes"])}
    for key, value in same.items():
        was = list(before.get("axes", {})) if key == "axes" else before.get(key)
        if was != value:
            raise InputError(f"--resume: {out / MANIFEST} is another sweep (its {key}: {was!r}, "
                             f"here {value!r})")
    rows = read_rows(out)
    return [r for r in rows if not (retry_failed and r["status"] == "failed")]


def _print_table(rows, keys, stream=sys.stdout) -> None:
    """One line per run, in the grid's order."""
    widths = [max(len(k), 6) + 2 for k in keys]
    head = "".join(f"{k:>{w}}" for k, w in zip(keys, widths))
    print(f"{head}{'status':>9}{'cycles':>7}{'P cycle':>9}{'wind':>7}{'band':>7}  outcome",
          file=stream)
    print(f"{'':>{sum(widths)}}{'':>9}{'':>7}{'kW':>9}{'m/s':>7}{'%':>7}", file=stream)
    for r in rows:
        def cell(key, scale=1, fmt="{:.2f}"):
            return "-" if r.get(key) is None else fmt.format(r[key] * scale)
        print("".join(f"{str(r.get(k)):>{w}}" for k, w in zip(keys, widths))
              + f"{r['status']:>9}{cell('cycles', fmt='{:d}'):>7}"
              + f"{cell('mean_cycle_power', 1e-3):>9}{cell('wind_at_height', fmt='{:.1f}'):>7}"
              + f"{cell('band_fraction', 100.0, '{:.1f}'):>7}  {OUTCOMES[outcome(r)][0]}"
              + (f" ({r['error']})" if r["status"] == "failed" and r.get("error") else ""),
              file=stream)


@one_line_errors("kite_sweep")
def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="kite_sweep", description=__doc__)
    parser.add_argument("scenario", help="a scenario YAML, or a name under config/scenarios")
    parser.add_argument("--axis", action="append", default=[], metavar="KEY=START:STOP:STEP",
                        help="a swept scenario key (dotted, as --set), its values a range with "
                             "STOP included or a list V1,V2,...; several axes: their product")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a key of the scenario in every run (as kite_run --set)")
    parser.add_argument("--duration", type=float, help="simulated seconds per run "
                                                        "(default: the scenario's)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, help="processes of the local Dask cluster "
                                                   "(default: one per core)")
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                       help="run on this Dask scheduler's cluster instead of a local one")
    parser.add_argument("--kites-per-task", type=int, default=1, metavar="K",
                        help="fly up to K runs per task together through the batch stepper "
                             "(sim/batch_runner.py; default 1: one run per task)")
    parser.add_argument("--resume", action="store_true",
                        help="go on with the sweep in --out: run only what its results lack")
    parser.add_argument("--retry-failed", action="store_true",
                        help="with --resume, run again the runs that failed")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace the results of an earlier sweep in --out")
    parser.add_argument("--out", type=Path, required=True, help="folder for results and figures")
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers: must be at least 1 (got {args.workers})")
    if args.kites_per_task < 1:
        raise InputError(f"--kites-per-task: must be at least 1 (got {args.kites_per_task})")
    if args.retry_failed and not args.resume:
        raise InputError("--retry-failed: goes with --resume")
    if args.resume and args.overwrite:
        raise InputError("--resume and --overwrite: give one of them")
    axes, points = _axes(args.axis)
    sets = set_overrides(args.set)
    base = load_run(args.scenario, sets, {})
    duration = flight_duration(args.duration, base)
    manifest = {"scenario": args.scenario, "set": list(args.set), "duration": duration,
                "axes": {a.key: list(a.values) for a in axes}}
    results = Results(args.out, [a.key for a in axes],
                      _previous(args.out, manifest, args.resume, args.overwrite, args.retry_failed))
    named = {run_name(p): p for p in points}
    runs, refused = [], []
    for name, point in named.items():
        if name in results.done:
            continue
        try:
            runs.append((name, load_run(args.scenario, sets, point)))
        except REFUSED as e:          # this run's values are refused: a failed row, not a stop
            refused.append((name, describe(e)))
    if refused and not runs and not results.rows:
        raise InputError(refused[0][1])
    args.out.mkdir(parents=True, exist_ok=True)
    if args.overwrite:
        for name in (MANIFEST, RESULTS_CSV, RESULTS_PARQUET):
            (args.out / name).unlink(missing_ok=True)
    write_manifest(args.out, manifest)
    for name, error in refused:
        results.add({**named[name], "run": name, **failed_row(error)})
    print(f"kite_sweep: {args.scenario}, {len(points)} runs of {duration:g} s "
          f"({len(points) - len(runs) - len(refused)} done before, {len(refused)} refused, "
          f"{len(runs)} to fly) into {args.out}", file=sys.stderr, flush=True)
    began = time.perf_counter()
    if runs:
        _fly(runs, named, results, duration, args)
    wall = time.perf_counter() - began
    order = {name: k for k, name in enumerate(named)}       # the grid's, then runs of before
    rows = sorted(results.rows, key=lambda r: order.get(r["run"], len(order)))
    _print_table(rows, [a.key for a in axes])
    flown = sum(r.get("sim_time") or 0.0 for r in results.rows if r["run"] in dict(runs))
    counts = {status: sum(r["status"] == status for r in rows)
              for status in ("ok", "cut_out", "crashed", "failed")}
    print(f"{len(rows)} runs: " + ", ".join(f"{n} {s}" for s, n in counts.items())
          + f"; {len(runs)} flown in {wall:.0f} s of wall time, the cluster's start included "
          f"({flown / wall if wall > 0 else 0.0:.1f} simulated s per wall s)")
    overridden = f" ({', '.join(args.set)})" if args.set else ""      # e.g. another kite
    title = f"{Path(args.scenario).stem}{overridden}: {base.description}".rstrip(": ")
    for path in draw_all(rows, axes, title, args.out):
        print(f"  wrote {path}")
    print(f"  wrote {args.out / RESULTS_CSV}, {args.out / RESULTS_PARQUET}")
    return 0


def _fly(runs, named, results, duration, args) -> None:
    """The runs on Dask, each row written as it lands. SIGINT or SIGTERM stops the sweep: the
    runs under way are cancelled, what finished is kept, the exit code is 128 + the signal."""
    from ..sweep.engine import dask_client, fly_all
    if args.scheduler is None:
        _compile_once(runs[0][1])
    stop = StopSignals()
    try:
        with dask_client(args.workers, args.scheduler) as client, \
                progress_bar(len(runs), "runs", "kite_sweep") as progress:
            flown = fly_all(client, runs, duration, stop, per_task=args.kites_per_task)
            for done, (name, row) in enumerate(flown, start=1):
                results.add({**named[name], "run": name, **row})
                progress(done)
    finally:
        stop.restore()
    if stop():
        print(f"kite_sweep: stopped; {len(results.rows)} of {len(named)} runs are in "
              f"{args.out} (--resume goes on)", file=sys.stderr)
        raise SystemExit(128 + stop())


def _compile_once(scenario) -> None:
    """Compile the model here first if this version has not been (about a minute): the local
    workers then load it, instead of each compiling it at once."""
    from .. import compile_cache
    if compile_cache.compiled_before():
        return
    import os
    from ..sim.runner import build
    print("kite_sweep: " + compile_cache.COMPILING.format(folder=os.environ.get(
        "NUMBA_CACHE_DIR", "")), file=sys.stderr, flush=True)
    sim, _ = build(scenario)
    sim.warm_up(1.0 / scenario.rate_hz)


if __name__ == "__main__":
    sys.exit(main())
