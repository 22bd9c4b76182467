"""Pumping-cycle statistics from a flight's time series: a cycle runs from the start of one
POWER phase to the start of the next (POWER, TRANSITION, REEL_IN); reel-out energy is what the
winch takes in while the kite pulls (POWER and TRANSITION), reel-in energy what it spends in
REEL_IN. Plain arrays in, dicts out (the runner and kite_plot use the same)."""
from __future__ import annotations

import numpy as np

REEL_OUT_PHASES = ("power", "transition")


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


def cycle_statistics(t, phases, power, force, length, reel_out_speed, airspeed) -> list[dict]:
    """One dict per complete cycle (a POWER start followed by the next POWER start)."""
    t, power, force = np.asarray(t, float), np.asarray(power, float), np.asarray(force, float)
    length, v_ro, airspeed = map(lambda a: np.asarray(a, float), (length, reel_out_speed, airspeed))
    phases = np.asarray(phases)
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
            "mean_power_reel_out": float(power[power_phase].mean()) if power_phase.any() else 0.0,
            "peak_power": float(power[window].max()),
            "mean_power_cycle": (e_out - e_in) / duration if duration > 0 else 0.0,
            "force_min": float(force[window].min()), "force_max": float(force[window].max()),
            "reel_out_speed_mean": float(v_ro[power_phase].mean()) if power_phase.any() else 0.0,
            "reel_in_speed_mean": float(-v_ro[reel_in].mean()) if reel_in.any() else 0.0,
            "airspeed_min": float(airspeed[window].min()), "airspeed_max": float(airspeed[window].max()),
            "length_min": float(length[window].min()), "length_max": float(length[window].max()),
        })
    return cycles


CYCLE_COLUMNS = (   # key, header, unit, scale
    ("duration", "time", "s", 1.0), ("energy_reel_out", "E out", "kJ", 1e-3),
    ("energy_reel_in", "E in", "kJ", 1e-3), ("energy_net", "E net", "kJ", 1e-3),
    ("reel_in_fraction", "in/out", "%", 100.0), ("mean_power_reel_out", "P out", "kW", 1e-3),
    ("mean_power_cycle", "P cycle", "kW", 1e-3), ("peak_power", "P peak", "kW", 1e-3),
    ("force_min", "F min", "N", 1.0), ("force_max", "F max", "N", 1.0),
    ("reel_out_speed_mean", "v out", "m/s", 1.0), ("reel_in_speed_mean", "v in", "m/s", 1.0),
    ("airspeed_min", "va min", "m/s", 1.0), ("airspeed_max", "va max", "m/s", 1.0))


def cycle_table(cycles) -> str:
    """The cycles as a text table, one row per cycle."""
    head = "cycle" + "".join(f"{h:>9}" for _, h, _, _ in CYCLE_COLUMNS)
    units = "     " + "".join(f"{u:>9}" for _, _, u, _ in CYCLE_COLUMNS)
    rows = [f"{k + 1:>5}" + "".join(f"{c[key] * scale:>9.1f}" for key, _, _, scale in CYCLE_COLUMNS)
            for k, c in enumerate(cycles)]
    return "\n".join([head, units, *rows])
