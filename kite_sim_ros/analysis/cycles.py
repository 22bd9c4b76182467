"""Pumping-cycle statistics from a flight's time series: a cycle runs from the start of one
POWER phase to the start of the next (POWER, TRANSITION, REEL_IN); reel-out energy is what the
winch takes in while the kite pulls (POWER and TRANSITION), reel-in energy what it spends in
REEL_IN. Plain arrays in, dicts out (the runner and kite_plot use the same).

The force band (issue 9): while a force controller of the winch controller is in charge (its
flip-flop set: the winch mode "lower_force" or "upper_force", whatever the mixer's fade), the
ground tether force should stay within [f_low − 10 %, f_high + 10 %] of the limits it works to
at that step (they differ by phase: the reel-in works to a lower f_low)."""
from __future__ import annotations

import numpy as np

from ..control.autopilot import FORCE_MODES
from ..model.observables import wind_cosine

REEL_OUT_PHASES = ("power", "transition")
# a wind in the operating envelope (issue 20): a crash-free flight with this many consecutive
# cycles of positive net energy, and the force inside the band this share of the time a force
# controller is in charge
ENVELOPE_CYCLES = 3
ENVELOPE_BAND_FRACTION = 0.98
CYCLE_PHASES = ("power", "transition", "reel_in")
BAND_MARGIN = 0.10      # of f_low below it and of f_high above it


def _integral(t, y, mask):
    """∫ y dt over the steps where mask holds (rectangle rule on the step before each sample)."""
    dt = np.diff(t, prepend=t[0])
    return float(np.sum(y[mask] * dt[mask]))


def phase_spans(phases) -> list[tuple[str, int, int]]:
    """[(phase, first index, end index)] of the runs of equal phases."""
    spans, start = [], 0
    for k in range(1, len(phases) + 1):
        if k == len(phases) or phases[k] != phases[start]:
            spans.append((phases[start], start, k))
            start = k
    return spans


def _dt(t):
    """The step that ends at each sample (the rectangle rule of _integral)."""
    return np.diff(t, prepend=t[0])


def force_band_statistics(t, force, active, f_low, f_high, mask, suffix="") -> dict:
    """Tether force while force-controlled within `mask`: its extremes (NaN if never) and the
    time outside [f_low (1 − BAND_MARGIN), f_high (1 + BAND_MARGIN)], step by step."""
    on = mask & active
    outside = on & ((force < (1.0 - BAND_MARGIN) * f_low) | (force > (1.0 + BAND_MARGIN) * f_high))
    dt = _dt(t)
    return {f"force_min_active{suffix}": float(force[on].min()) if on.any() else float("nan"),
            f"force_max_active{suffix}": float(force[on].max()) if on.any() else float("nan"),
            f"time_force_controlled{suffix}": float(dt[on].sum()),
            f"time_outside_band{suffix}": float(dt[outside].sum())}


def cycle_statistics(t, phases, power, force, length, reel_out_speed, airspeed, winch_mode=None,
                     f_low=None, f_high=None, alpha=None, height=None,
                     quasi_steady_force=None, elevation=None, azimuth=None,
                     wind_speed=None) -> list[dict]:
    """One dict per complete cycle (a POWER start followed by the next POWER start). With the
    winch controller's mode and limits at each sample, also the force band: over the cycle and
    per phase (keys suffixed _power, _transition, _reel_in); with the kite's height, its mean
    over the cycle (the operating height a power curve's wind is read at); with the
    quasi-steady theory's force at each sample (eq 7.2), its reel-out means of force and power
    beside the flight's; with the kite's elevation β and azimuth φ (rad, φ from the wind) and
    the wind speed at the kite, their reel-out means and that of cos β cos φ, the share of the
    wind along the tether (eq 7.2: what the reel-out speed is taken from)."""
    t, power, force = np.asarray(t, float), np.asarray(power, float), np.asarray(force, float)
    length, v_ro, airspeed = map(lambda a: np.asarray(a, float), (length, reel_out_speed, airspeed))
    phases = np.asarray(phases)
    band = winch_mode is not None
    if band:
        active = np.isin(np.asarray(winch_mode), FORCE_MODES)
        f_low, f_high = np.asarray(f_low, float), np.asarray(f_high, float)
    starts = [s for phase, s, _ in phase_spans(list(phases)) if phase == "power"]
    cycles = []
    for a, b in zip(starts, starts[1:]):
        window = np.zeros(len(t), bool)
        window[a:b] = True
        out = window & np.isin(phases, REEL_OUT_PHASES)
        power_phase = window & (phases == "power")
        reel_in = window & (phases == "reel_in")
        e_out = _integral(t, power, out)
        e_in = -_integral(t, power, reel_in)
        duration = t[b] - t[a]
        cycles.append({
            "start": float(t[a]), "duration": float(duration),
            "reel_out_time": float(np.ptp(t[power_phase])) if power_phase.any() else 0.0,
            "reel_in_time": float(np.ptp(t[reel_in])) if reel_in.any() else 0.0,
            "energy_reel_out": e_out, "energy_reel_in": e_in, "energy_net": e_out - e_in,
            "reel_in_fraction": e_in / e_out if e_out > 0 else float("inf"),
            "mean_power_reel_out": _mean(power, power_phase),
            "peak_power": float(power[window].max()),
            "mean_power_cycle": (e_out - e_in) / duration if duration > 0 else 0.0,
            "force_min": float(force[window].min()), "force_max": float(force[window].max()),
            "reel_out_speed_mean": _mean(v_ro, power_phase),
            "reel_in_speed_mean": _mean(-v_ro, reel_in),
            "airspeed_min": float(airspeed[window].min()), "airspeed_max": float(airspeed[window].max()),
            "length_min": float(length[window].min()), "length_max": float(length[window].max()),
            # the reel-out (POWER phase) as a flight's is compared (docs/validation.md)
            "force_mean_reel_out": _mean(force, power_phase),
            "airspeed_mean_reel_out": _mean(airspeed, power_phase),
        })
        if alpha is not None:
            cycles[-1]["alpha_mean_reel_out"] = _mean(np.asarray(alpha, float), power_phase)
        if height is not None:
            cycles[-1]["height_mean"] = _integral(t, np.asarray(height, float), window) / duration
        if quasi_steady_force is not None:
            f_qs = np.asarray(quasi_steady_force, float)
            cycles[-1]["force_quasi_steady_reel_out"] = _mean(f_qs, power_phase)
            cycles[-1]["power_quasi_steady_reel_out"] = _mean(f_qs * v_ro, power_phase)
        if elevation is not None and azimuth is not None:
            beta, phi = np.asarray(elevation, float), np.asarray(azimuth, float)
            cycles[-1]["elevation_mean_reel_out"] = _mean(beta, power_phase)
            cycles[-1]["wind_cosine_reel_out"] = _mean(wind_cosine(beta, phi), power_phase)
        if wind_speed is not None:
            cycles[-1]["wind_speed_mean_reel_out"] = _mean(np.asarray(wind_speed, float),
                                                           power_phase)
        if band:
            cycles[-1].update(force_band_statistics(t, force, active, f_low, f_high, window))
            for phase in CYCLE_PHASES:
                cycles[-1].update(force_band_statistics(t, force, active, f_low, f_high,
                                                        window & (phases == phase), f"_{phase}"))
    return cycles


def _mean(values: np.ndarray, where: np.ndarray) -> float:
    return float(values[where].mean()) if where.any() else 0.0


def in_envelope(row: dict) -> bool:
    """Whether a flight (its summary, or a sweep's row) is in the operating envelope: status ok,
    ENVELOPE_CYCLES consecutive cycles of positive net energy, the band held
    ENVELOPE_BAND_FRACTION of the force-controlled time."""
    band = row.get("band_fraction")
    return (row.get("status") == "ok"
            and (row.get("positive_cycles_in_a_row") or 0) >= ENVELOPE_CYCLES
            and band is not None and band >= ENVELOPE_BAND_FRACTION)


def flight_status(crashed: bool, solver_failed: bool, cut_out: bool = False) -> str:
    """How a flight ended: "crashed" (a kite particle hit the ground at speed), "failed" (the
    solver could not go on; kite_sweep also says so of a run that raised), "cut_out" (the
    autopilot gave the cycle up outside the wind it flies in: control/cut_out.py) or "ok"."""
    return ("crashed" if crashed else "failed" if solver_failed else "cut_out" if cut_out
            else "ok")


def power_curve_statistics(cycles, wind_speed_at, flight_height: float) -> dict:
    """What a power curve reads of one flight, over its complete cycles (kite_run --json's
    summary and kite_sweep's rows carry the same): `cycles` (how many), `mean_cycle_power`
    (W: their net energy over their duration), the spread of the cycles' mean powers, the
    mean reel-out and reel-in energy per cycle, force and reel speeds, where the reel-out flew
    (its mean elevation, rad, and cos β cos φ), `band_fraction` (of the
    force-controlled time inside [f_low − 10 %, f_high + 10 %]; the time outside, in all and
    per phase, summed over the cycles) and `wind_at_height`
    (`wind_speed_at(z)`, m/s, at the cycles' mean height; `flight_height`, the whole flight's,
    without a cycle). A quantity that no cycle gives is None."""
    def values(key):
        return np.array([c[key] for c in cycles if key in c and np.isfinite(c[key])], float)

    def reduced(key, how=np.mean):
        v = values(key)
        return float(how(v)) if v.size else None

    duration = values("duration").sum()
    controlled, outside = values("time_force_controlled").sum(), values("time_outside_band").sum()
    heights = values("height_mean")
    height = (float(np.sum(heights * values("duration")) / duration) if heights.size == len(cycles)
              and duration > 0 else float(flight_height))
    streak = longest = 0
    for c in cycles:
        streak = streak + 1 if c["energy_net"] > 0.0 else 0
        longest = max(longest, streak)
    return {
        "cycles": len(cycles), "positive_cycles_in_a_row": longest,
        "mean_cycle_power": float(values("energy_net").sum() / duration) if duration > 0 else None,
        "cycle_power_min": reduced("mean_power_cycle", np.min),
        "cycle_power_max": reduced("mean_power_cycle", np.max),
        "energy_reel_out": reduced("energy_reel_out"), "energy_reel_in": reduced("energy_reel_in"),
        "force_min_active": reduced("force_min_active", np.min),
        "force_max_active": reduced("force_max_active", np.max),
        "force_mean_reel_out": reduced("force_mean_reel_out"),
        "mean_power_reel_out": reduced("mean_power_reel_out"),
        "force_quasi_steady_reel_out": reduced("force_quasi_steady_reel_out"),
        "power_quasi_steady_reel_out": reduced("power_quasi_steady_reel_out"),
        "reel_out_speed_mean": reduced("reel_out_speed_mean"),
        "reel_in_speed_mean": reduced("reel_in_speed_mean"),
        "elevation_mean_reel_out": reduced("elevation_mean_reel_out"),
        "wind_cosine_reel_out": reduced("wind_cosine_reel_out"),
        "time_force_controlled": float(controlled), "time_outside_band": float(outside),
        **{f"time_outside_band_{phase}": float(values(f"time_outside_band_{phase}").sum())
           for phase in CYCLE_PHASES},
        "band_fraction": float(1.0 - outside / controlled) if controlled > 0 else None,
        "height_mean": height, "wind_at_height": float(wind_speed_at(height)),
    }


CYCLE_COLUMNS = (   # key, header, unit, scale
    ("duration", "time", "s", 1.0), ("energy_reel_out", "E out", "kJ", 1e-3),
    ("energy_reel_in", "E in", "kJ", 1e-3), ("energy_net", "E net", "kJ", 1e-3),
    ("reel_in_fraction", "in/out", "%", 100.0), ("mean_power_reel_out", "P out", "kW", 1e-3),
    ("mean_power_cycle", "P cycle", "kW", 1e-3), ("peak_power", "P peak", "kW", 1e-3),
    ("force_min", "F min", "N", 1.0), ("force_max", "F max", "N", 1.0),
    ("reel_out_speed_mean", "v out", "m/s", 1.0), ("reel_in_speed_mean", "v in", "m/s", 1.0),
    ("airspeed_min", "va min", "m/s", 1.0), ("airspeed_max", "va max", "m/s", 1.0))
# the force band, shown when the statistics have it: force while force-controlled, time outside
BAND_COLUMNS = (("force_min_active", "Fc min", "N", 1.0), ("force_max_active", "Fc max", "N", 1.0),
                ("time_outside_band", "t out", "s", 1.0))


def cycle_table(cycles) -> str:
    """The cycles as a text table, one row per cycle."""
    columns = CYCLE_COLUMNS + (BAND_COLUMNS if cycles and BAND_COLUMNS[0][0] in cycles[0] else ())
    head = "cycle" + "".join(f"{h:>9}" for _, h, _, _ in columns)
    units = "     " + "".join(f"{u:>9}" for _, _, u, _ in columns)
    rows = [f"{k + 1:>5}" + "".join(f"{c[key] * scale:>9.1f}" for key, _, _, scale in columns)
            for k, c in enumerate(cycles)]
    return "\n".join([head, units, *rows])


def band_table(cycles) -> str:
    """The force band per cycle and phase: force while force-controlled and the time outside."""
    head = "cycle" + "".join(f"{p + ' F':>20}{'t out':>7}" for p in CYCLE_PHASES)
    units = "     " + "".join(f"{'N':>20}{'s':>7}" for _ in CYCLE_PHASES)
    rows = []
    for k, c in enumerate(cycles):
        cells = []
        for p in CYCLE_PHASES:
            lo, hi = c[f"force_min_active_{p}"], c[f"force_max_active_{p}"]
            span = "-" if np.isnan(lo) else f"{lo:.0f}..{hi:.0f}"
            cells.append(f"{span:>20}{c[f'time_outside_band_{p}']:>7.1f}")
        rows.append(f"{k + 1:>5}" + "".join(cells))
    return "\n".join([head, units, *rows])


def cycles_report(cycles) -> list[str]:
    """The cycle table and, when the statistics have it, the force band's, with their captions,
    indented (kite_run and kite_plot print the same); [] without cycles."""
    if not cycles:
        return []
    lines = ["pumping cycles (E: winch energy in reel-out / reel-in; in/out: their ratio)",
             *cycle_table(cycles).splitlines()]
    if BAND_COLUMNS[0][0] in cycles[0]:
        margin = f"{BAND_MARGIN:.0%}".replace("%", " %")
        lines += [f"force band: tether force while a force controller of the winch is in charge,"
                  f" and the time outside [f_low - {margin}, f_high + {margin}]",
                  *band_table(cycles).splitlines()]
    return ["  " + line for line in lines]
