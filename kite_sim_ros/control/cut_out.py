"""The autopilot's supervisor: the pumping cycle is flown only in the wind its envelope spans.
Outside it the autopilot gives the cycle up (cut-out), parks (PARK: the holding pattern, the
drum held) and says why; kite_run ends the flight there, status `cut_out`: landing is not
modelled.

Why: below cut-in the wind no longer carries the reel-out's pattern. At v_ref 4.0 m/s (5.2 m/s
at the kite) the calibrated AP2's tether force fell below f_low in every turn, the lower force
controller towed the kite in at up to 8 m/s (330 → about 224 m of tether in 138 s), and it
dived in at 139 s. Neither PARK's pattern nor the reel-in's holds it up there either: sent to
them at 40 s, held it crashed at 130 s, towed in at 71 s (docs/power_curve.md). A real
system's supervisor does not launch in such wind, or lands; this one gives the cycle up.

The measure is what a turbine's supervisor uses, the mean wind speed: at the kite, from its
air data (KiteState.wind), through a first-order low pass of `averaging_time` (started at the
first sample), judged once a whole `averaging_time` has been seen. A gust does not cut out,
and in a steady wind the decision comes after one averaging time. The thresholds are the
kite's: the shipped `min_wind` is where the calibrated AP2's sweep flies no complete cycle
(v_ref 4.5: 6.0 m/s at its mean height; the first cycle of positive net energy at v_ref 5.0,
6.7 m/s). `next_cut_out` is pure; the autopilot keeps the state in its step record.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..model.fields import Checked, SettingError, setting
from .tracking_pid import low_pass


@dataclass(frozen=True)
class CutOutSettings(Checked):
    enabled: bool = setting(True, "give the pumping cycle up outside [min_wind, max_wind]")
    min_wind: float = setting(6.0, "the mean wind at the kite below which the cycle is given "
                              "up (cut-in), m/s", ge=0.0)
    # the calibrated AP2 flew its cycles without a crash up to 27.6 m/s at its height, its
    # tether force peaking at 6.5 kN there: the limit is the tether's strength, not the flight's
    max_wind: float | None = setting(None, "the mean wind at the kite above which it is given "
                                     "up (storm cut-out), m/s; none: no limit", gt=0.0)
    averaging_time: float = setting(60.0, "time constant of the mean wind, s; it is judged "
                                    "once this long has been seen", gt=0.0)

    def check(self) -> None:
        if self.max_wind is not None and not self.min_wind < self.max_wind:
            raise SettingError("max_wind", f"must be > min_wind ({self.min_wind}) "
                               f"(got {self.max_wind})")


@dataclass(frozen=True)
class CutOutState:
    mean_wind: float | None = None   # m/s (None: no sample yet)
    seen: float = 0.0                # s of wind averaged
    reason: str = ""                 # why the cycle was given up ("": it was not)


def judging(settings: CutOutSettings, state: CutOutState) -> bool:
    """Whether the supervisor still reads the wind: enabled, and the cycle not given up (once
    given up it stays so, the reason kept, until the autopilot is told otherwise)."""
    return settings.enabled and not state.reason


def next_cut_out(settings: CutOutSettings, state: CutOutState, wind_speed: float,
                 dt: float) -> CutOutState:
    """The supervisor's state after this step's wind speed at the kite (m/s; not read when it
    is not judging)."""
    if not judging(settings, state):
        return state
    mean = (wind_speed if state.mean_wind is None
            else low_pass(state.mean_wind, wind_speed, dt, settings.averaging_time))
    seen = state.seen + dt
    reason = ""
    if seen >= settings.averaging_time and math.isfinite(mean):
        if mean < settings.min_wind:
            reason = (f"below cut-in: the mean wind at the kite {mean:.1f} m/s < min_wind "
                      f"{settings.min_wind:g} m/s")
        elif settings.max_wind is not None and mean > settings.max_wind:
            reason = (f"storm: the mean wind at the kite {mean:.1f} m/s > max_wind "
                      f"{settings.max_wind:g} m/s")
    return CutOutState(mean, seen, reason)
