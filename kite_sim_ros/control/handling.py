"""The inner loops' gains carried from the kite they were tuned on to the kite that flies.

The flight path controller (flight_path.py) was tuned on the thesis' AP2 (ap2_thesis). Its
gains are deflections per unit of error, and what a deflection does is the kite's: the
calibrated 2017 AP2 (ap2) rolls twice as hard per degree of aileron as the thesis' (its fitted
aileron effectiveness), its fin holds the nose into the wind with 80 % of the thesis kite's
C_n,β and its tail resists α with a third of its C_m,α. Flown with the thesis kite's gains it
crashed in its second pumping cycle at two of three winds (docs/validation.md); the constants
that fly one kite fly another only by luck.

So each gain is moved so that the loop asks the air for the same moment coefficient, in total
with the kite's own aerodynamic stiffness and damping, as it did on the tuning kite:

    k_kite = (N_tuned + k_tuned C_tuned - N_kite) / C_kite        (k >= 0)

with C the control derivative of the loop's surface and N the kite's own derivative along the
loop: the static stability for a loop on an angle that the air itself restores (C_m,α for α,
C_n,β for the sideslip; none for the bank), the damping derivative for a loop on a body rate
(C_l,p, C_m,q, C_n,r, per rad/s at the airspeed of the derivatives). The integral gain and the
feed-forwards carry ratios: the α feed-forward is the trim slope C_m,α / C_m,δe (rad of elevator
per rad of α) and scales with it; the path pitch feed-forward cancels the air's pitch damping of
a turn (C_m,q / C_m,δe) and scales with that. The course loop is kinematic and stays. Where
the kite's aileron gives more roll moment at full deflection than the tuning kite's, the bank
loop's aileron is limited to the tuning kite's largest roll moment: at a turn's bank step the
saturated aileron otherwise rolls the kite faster than its fin turns the nose after it (the
calibrated 2017 kite sideslipped 44 deg; with the limit 12.6, as the thesis kite). A kite with
the tuning kite's derivatives keeps its gains as they are, to the bit.

Why the moment coefficients and not the angular accelerations (which would bring in the
inertia): the sideslip and α that a disturbing moment coefficient leaves are set by the total
stiffness, and a turn's sideslip is what crashed the 2017 kite (β 22-40 deg at the entry of the
power phase's first turn); matching the stiffness per inertia instead (C_n,β / I_zz) left its
sideslip gain at 1.7 instead of 2.0, and it crashed at one of three winds (docs/validation.md).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

from ..io.schema import ConfigError
from .flight_path import FlightPathGains


@dataclass(frozen=True)
class Handling:
    """The moment derivatives a kite's inner loops act through, signed so that each is positive
    on a conventional stable kite (the derivatives of validation/derivatives.py in a trimmed
    glide; per rad, and per rad/s for the damping)."""
    roll_control: float        # -C_l,δa: +aileron rolls left
    roll_damping: float        # -C_l,p b / 2V
    pitch_control: float       # -C_m,δe: +elevator pitches nose down
    pitch_stiffness: float     # -C_m,α
    pitch_damping: float       # -C_m,q c / 2V
    yaw_control: float         # -C_n,δr: +rudder yaws nose left
    yaw_stiffness: float       # C_n,β
    yaw_damping: float         # -C_n,r b / 2V
    aileron_max: float         # rad, the aileron's largest deflection

    @property
    def trim_slope(self) -> float:
        """Elevator per α in a trimmed glide, rad/rad: C_m,α / C_m,δe."""
        return self.pitch_stiffness / self.pitch_control

    def check(self, name: str) -> None:
        """Refuses (ConfigError naming the kite and the surface) a kite whose surface moves it
        the other way: gains carried to it would turn every loop into positive feedback."""
        controls = {"wing.control": ("roll_control", self.roll_control),
                    "ht.control": ("pitch_control", self.pitch_control),
                    "vt.control": ("yaw_control", self.yaw_control)}
        for field, (what, value) in controls.items():
            if not value > 0.0:
                raise ConfigError(f"kite {name}", field, f"its {what} is {value:.4g}; the "
                                  "autopilot's inner loops need the control surfaces' "
                                  "conventional signs (docs/model.md §1)")


def _matched(gain: float, natural_tuned: float, control_tuned: float, natural: float,
             control: float) -> float:
    """The gain that gives the kite the tuning kite's total natural + gain * control (>= 0)."""
    return max(0.0, (natural_tuned + gain * control_tuned - natural) / control)


def scaled_gains(gains: FlightPathGains, kite: Handling, tuned: Handling) -> FlightPathGains:
    """The gains tuned on a kite of handling `tuned`, for a kite of handling `kite`."""
    if kite == tuned:
        return gains
    g = gains
    pitch_ratio = tuned.pitch_control / kite.pitch_control
    # the largest roll moment the bank loop asks for: the tuning kite's at its limit (none: at
    # full aileron); a kite that cannot give that much flies to its own limit
    tuned_limit = tuned.aileron_max if g.aileron_limit is None else g.aileron_limit
    aileron_limit = tuned_limit * tuned.roll_control / kite.roll_control
    return replace(
        g,
        aileron_limit=aileron_limit if aileron_limit < kite.aileron_max else None,
        bank_kp=_matched(g.bank_kp, 0.0, tuned.roll_control, 0.0, kite.roll_control),
        roll_damping=_matched(g.roll_damping, tuned.roll_damping, tuned.roll_control,
                              kite.roll_damping, kite.roll_control),
        sideslip_kp=_matched(g.sideslip_kp, tuned.yaw_stiffness, tuned.yaw_control,
                             kite.yaw_stiffness, kite.yaw_control),
        yaw_damping=_matched(g.yaw_damping, tuned.yaw_damping, tuned.yaw_control,
                             kite.yaw_damping, kite.yaw_control),
        alpha=replace(g.alpha,
                      kp=_matched(g.alpha.kp, tuned.pitch_stiffness, tuned.pitch_control,
                                  kite.pitch_stiffness, kite.pitch_control),
                      ki=g.alpha.ki * pitch_ratio),
        pitch_damping=_matched(g.pitch_damping, tuned.pitch_damping, tuned.pitch_control,
                               kite.pitch_damping, kite.pitch_control),
        alpha_feedforward=g.alpha_feedforward * kite.trim_slope / tuned.trim_slope,
        path_pitch_feedforward=g.path_pitch_feedforward
        * (kite.pitch_damping / kite.pitch_control) / (tuned.pitch_damping / tuned.pitch_control))


@lru_cache(maxsize=16)
def trimmed_glide(kite):
    """A kite (a name, path or KiteDefinition) trimmed in a glide at HANDLING_AIRSPEED, the
    autopilot's model of it (validation/derivatives.py; about 0.1 s once the model is compiled)."""
    from ..sim.initial_state import InitialStateError
    from ..validation.derivatives import Derivatives, HANDLING_AIRSPEED
    name = kite if isinstance(kite, str) else kite.name
    try:
        return Derivatives(kite, HANDLING_AIRSPEED)
    except InitialStateError as e:
        raise InitialStateError(f"the autopilot's model of kite {name} (its derivatives in a "
                                f"trimmed glide at {HANDLING_AIRSPEED:g} m/s): {e}; "
                                "autopilot.gains.tuned_on: null flies the gains as they "
                                "are, and turn_lift_margin: null in every phase without "
                                "the lift floor") from e


def kite_handling(kite) -> Handling:
    """A kite's Handling (a name, path or KiteDefinition), from its trimmed glide's derivatives."""
    name = kite if isinstance(kite, str) else kite.name
    handling = trimmed_glide(kite).handling()
    handling.check(name)
    return handling


def gains_for_kite(gains: FlightPathGains, kite) -> FlightPathGains:
    """`gains`, tuned on the kite `gains.tuned_on` names, for `kite` (a name, path or
    KiteDefinition); none: the gains as they are."""
    if kite is None or gains.tuned_on is None:
        return gains
    from ..io.kite_files import load_kite
    flown, tuned = (load_kite(k) if isinstance(k, str) else k for k in (kite, gains.tuned_on))
    if flown == tuned:                  # the tuning kite itself: nothing to compute
        return gains
    return replace(scaled_gains(gains, kite_handling(flown), kite_handling(tuned)),
                   tuned_on=None)
