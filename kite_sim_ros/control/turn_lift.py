"""The lift a turn needs: a floor under the α set point of the phases that fly a depowered kite
high in the window, so that the tether force the phase holds never costs the kite its turns.

Why: in the reel-in α holds the tether force at f_low (force_alpha.py), and in weak wind the
force a slow kite pulls at a given lift is larger (the air comes more from its own motion, less
from the wind), so the hold takes α down to where the lift no longer turns it. At v_ref 7 m/s
the calibrated AP2 flew its reel-in's stretch banked at the pattern's 35° limit for 16 s with α
at −4°, its course sinking from −97° to −135° instead of turning up, and spiralled from 42° to
3° of elevation into the ground (docs/power_curve.md, The reel-in in weak wind).

On the sphere the tether holds the kite to, the weight's part in the tangent plane is
m g cos ε, down the sphere (ε the elevation). The lift, banked φ out of the radial plane, turns
the course up with L sin φ; to turn up at the pattern's largest bank φ_max the kite needs

    L ≥ m g cos ε / sin φ_max,

and with C_L = C_L,α (α − α_0) and q = ρ(z) v² / 2

    α ≥ α_0 + margin · m g cos ε / (sin φ_max · q · S C_L,α).

The floor does not ask for a force; the extra lift pulls the tether harder, and the winch
controller reels in faster at it (its speed controller towards v_set_in). S C_L,α and m are the
kite's own (`KiteLift`, from its trimmed glide: validation/derivatives.py); ρ the standard
atmosphere's at the kite's height (docs/model.md §4), which the margin covers within 10 %.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..model.atmosphere import air_density
from ..model.dynamics import GRAVITY

MIN_DYNAMIC_PRESSURE = 1.0      # Pa: a kite at rest has no floor it could reach


@dataclass(frozen=True)
class KiteLift:
    """What the floor needs of a kite: its mass and its lift per dynamic pressure and α."""
    mass: float                 # kg
    lift_slope_area: float      # S C_L,α of the whole kite, m²/rad


def turn_lift_floor_deg(lift: KiteLift, *, margin: float, elevation: float, airspeed: float,
                        height: float, max_bank: float, zero_lift_alpha_deg: float) -> float:
    """The least α (deg) at which the kite turns up at `max_bank` (rad) against its weight
    at `elevation` (rad), flying at `airspeed` (m/s) at `height` (m), times `margin`."""
    q = max(0.5 * air_density(max(height, 0.0)) * airspeed ** 2, MIN_DYNAMIC_PRESSURE)
    needed = margin * lift.mass * GRAVITY * max(math.cos(elevation), 0.0) / math.sin(max_bank)
    return zero_lift_alpha_deg + math.degrees(needed / (q * lift.lift_slope_area))


def kite_lift(kite) -> KiteLift:
    """A kite's KiteLift (a name, path or KiteDefinition), from its trimmed glide."""
    from .handling import trimmed_glide
    glide = trimmed_glide(kite)
    return KiteLift(float(glide.sim.particles.masses.sum()), glide.lift_slope_area())
