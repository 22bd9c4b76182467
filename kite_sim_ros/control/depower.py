"""Depower in strong wind: while the winch reels out at its limit and the tether force is still
above f_high, the reel-out phase's α set point moves down, learnt on the pattern's straight
stretches and held through its turns, and comes back up where a stretch pulls well below
f_high.

Why: above rated wind the drum already turns at the machine's largest reel-out speed and only
the kite can shed force (the operating strategy above rated wind of Luchsinger 2013, "Pumping
cycle kite power", in Airborne Wind Energy, Springer: force and reel-out speed at their limits,
the kite depowered). The α ceiling of force_alpha.py acts within each stretch and winds back in
each turn, where the force dips: at v_ref 13 m/s (17.9 m/s at height) every straight stretch
began at full power, the winch at 8 m/s, α down at 0–1° only after the force had passed
f_high, and the force swung 2.1–3.1 kN (the band: up to 2.75 kN) at the figure's rhythm
(docs/power_curve.md). The depower carries what
the stretches need from one to the next and across the cycles: the wind does not change with
the figure. `next_depower` is pure; the autopilot keeps the value in its step record.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..model.fields import Checked, setting


@dataclass(frozen=True)
class DepowerSettings(Checked):
    enabled: bool = setting(False, "α moves down while the winch reels out at its limit and the "
                            "force is above f_high")
    rate_deg_s: float = setting(0.5, "how fast the depower grows, deg/s", gt=0.0)
    recovery_deg_s: float = setting(0.25, "how fast it comes back on a stretch that pulls less "
                                    "than recovery_force times f_high, deg/s", gt=0.0)
    # not "the winch off its limit": after each turn the drum takes 1-2 s to speed up from
    # 3 to 8 m/s (at 4 m/s²) with the force already at f_high, and the depower came back there
    recovery_force: float = setting(0.8, "the depower comes back below this times f_high",
                                    gt=0.0, lt=1.0)
    max_deg: float = setting(8.0, "the largest depower, deg (the α set point stays at or above "
                             "the phase's alpha_min_deg)", gt=0.0)


def next_depower(settings: DepowerSettings, depower: float, *, stretch: bool,
                 at_reel_out_limit: bool, force: float, f_high: float, dt: float) -> float:
    """The next depower (deg, ≥ 0) from this one: grows on a straight stretch while the winch is
    at its reel-out limit and the force above f_high, shrinks on a stretch that pulls less than
    recovery_force f_high, holds otherwise (and in the turns)."""
    if not settings.enabled or not stretch:
        return depower
    if at_reel_out_limit and force > f_high:
        return min(depower + settings.rate_deg_s * dt, settings.max_deg)
    if force < settings.recovery_force * f_high:
        return max(depower - settings.recovery_deg_s * dt, 0.0)
    return depower
