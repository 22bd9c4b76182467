"""The inner loops' gains carried to another kite (control/handling.py): on the kite that flies,
a loop asks the air for the moment it asked of the kite it was tuned on, in total with the
kite's own stiffness and damping; a kite whose aileron works twice as hard gets half the bank
gain and half the aileron it may command; the tuning kite keeps its gains to the bit; reversed
controls are refused."""
import dataclasses

import numpy as np
import pytest

from kite_sim_ros.control.flight_path import FlightPathGains
from kite_sim_ros.control.handling import Handling, gains_for_kite, kite_handling
from kite_sim_ros.io.kite_files import load_kite
from kite_sim_ros.io.schema import ConfigError
from kite_sim_ros.validation.derivatives import HANDLING_AIRSPEED, Derivatives

TUNED = FlightPathGains()
H = 1e-3            # rad, rad/s: the size of the perturbations (the derivatives' own step)


@pytest.fixture(scope="module")
def kites():
    """The tuning kite (thesis AP2) and the 2017 AP2 of the calibration, with their gains."""
    return {name: (Derivatives(name, HANDLING_AIRSPEED), gains_for_kite(TUNED, name))
            for name in ("ap2_thesis", "ap2")}


def closed_loop(d, gains, h=H):
    """Moment coefficients per unit of each loop's error with the loop's deflection applied
    (central differences of step h): what the air does to the kite plus what the loop commands.
    Signs of flight_path.py: elevator = kp (α - α_set) + kd q, rudder = -kp β + kd r,
    aileron = kd p (and -kp times the bank error, which the air does not restore)."""
    def slope(**motion):
        plus = d.moment(**{k: v(h) for k, v in motion.items()})
        minus = d.moment(**{k: v(-h) for k, v in motion.items()})
        return d.coefficients((plus - minus) / (2 * h))
    g = gains
    return {
        "pitch stiffness": slope(alpha=lambda e: e,
                                 deflections=lambda e: (0, g.alpha.kp * e, 0))[1],
        "pitch damping": slope(rates=lambda e: (0, e, 0),
                               deflections=lambda e: (0, g.pitch_damping * e, 0))[1],
        "yaw stiffness": slope(beta=lambda e: e,
                               deflections=lambda e: (0, 0, -g.sideslip_kp * e))[2],
        "yaw damping": slope(rates=lambda e: (0, 0, e),
                             deflections=lambda e: (0, 0, g.yaw_damping * e))[2],
        "roll damping": slope(rates=lambda e: (e, 0, 0),
                              deflections=lambda e: (g.roll_damping * e, 0, 0))[0],
        "bank": slope(deflections=lambda e: (-g.bank_kp * e, 0, 0))[0],
    }


def test_the_carried_gains_ask_the_air_for_the_tuning_kites_moments(kites):
    # The two kites differ by a factor 0.3-3 in these derivatives on their own (the aileron
    # twice, C_m,α a third); with the gains, each loop's total is the tuning kite's.
    # The error of the differences: the tables are linear between samples 0.35 deg apart, so
    # a difference whose step straddles a sample mixes the slopes either side (the 2017 kite's
    # pitch total moves by 0.5 % from step H to H/2, the other loops by < 1e-6): the change
    # from H to H/2 estimates it, on each kite; 1e-6 covers the roundoff (~1e-8 here)
    totals = {name: (closed_loop(*kites[name]), closed_loop(*kites[name], h=H / 2))
              for name in kites}
    (tuned, tuned_half), (flown, flown_half) = totals["ap2_thesis"], totals["ap2"]
    for loop in tuned:
        error = abs(tuned[loop] - tuned_half[loop]) + abs(flown[loop] - flown_half[loop])
        assert abs(flown_half[loop] - tuned_half[loop]) <= error + 1e-6 * abs(tuned[loop]), loop
    # and the loops do matter: the 2017 kite's α loop gives 3/4 of its pitch stiffness
    d = kites["ap2"][0].handling()
    assert flown_half["pitch stiffness"] < -4 * d.pitch_stiffness


def test_the_alpha_feed_forward_follows_the_trim_slope(kites):
    """The feed-forward is a fraction of the kite's trim slope (elevator per α along trimmed
    glides, -C_m,α / C_m,δe), the same fraction on both kites."""
    (thesis, _), (fitted, gains) = kites["ap2_thesis"], kites["ap2"]
    fraction = TUNED.alpha_feedforward / thesis.handling().trim_slope
    assert gains.alpha_feedforward == pytest.approx(fraction * fitted.handling().trim_slope,
                                                    rel=1e-12)
    # the 2017 kite trims with a quarter of the thesis kite's elevator per degree of α
    assert 0.2 < gains.alpha_feedforward / TUNED.alpha_feedforward < 0.3


def test_an_aileron_twice_as_effective_halves_the_roll_gains_and_leaves_the_others():
    kite = load_kite("ap2_thesis")
    wing = dataclasses.replace(kite.wing, control=dataclasses.replace(kite.wing.control,
                                                                      effectiveness=2.0))
    gains = gains_for_kite(TUNED, dataclasses.replace(kite, name="ap2_strong_aileron", wing=wing))
    # the aileron's increment is linear in its effectiveness, so its derivative doubles (1e-12
    # here; 1e-4 leaves room for an aero-table sample that the doubled deflection straddles,
    # see above); the roll damping of the air (C_l,p) does not depend on the aileron, so the
    # damping gain halves with the bank gain
    assert gains.bank_kp == pytest.approx(TUNED.bank_kp / 2, rel=1e-4)
    assert gains.roll_damping == pytest.approx(TUNED.roll_damping / 2, rel=1e-4)
    for other in ("sideslip_kp", "yaw_damping", "pitch_damping", "alpha_feedforward"):
        assert getattr(gains, other) == pytest.approx(getattr(TUNED, other), rel=1e-9), other
    assert gains.alpha.kp == pytest.approx(TUNED.alpha.kp, rel=1e-9)
    assert gains.course == TUNED.course
    # at full deflection it would roll twice as hard: the bank loop asks for half of it
    assert gains.aileron_limit == pytest.approx(np.radians(kite.wing.control.max_deflection_deg)
                                                / 2, rel=1e-4)


def test_an_aileron_half_as_effective_keeps_the_kites_own_limit():
    kite = load_kite("ap2_thesis")
    wing = dataclasses.replace(kite.wing, control=dataclasses.replace(kite.wing.control,
                                                                      effectiveness=0.5))
    gains = gains_for_kite(TUNED, dataclasses.replace(kite, name="ap2_weak_aileron", wing=wing))
    assert gains.bank_kp == pytest.approx(2 * TUNED.bank_kp, rel=1e-4)
    assert gains.aileron_limit is None           # the kite's 30 deg: it cannot give more


def test_the_tuning_kite_keeps_its_gains_to_the_bit():
    assert gains_for_kite(TUNED, "ap2_thesis") is TUNED
    assert gains_for_kite(TUNED, load_kite("ap2_thesis")) is TUNED
    assert gains_for_kite(dataclasses.replace(TUNED, tuned_on=None), "sgs136").tuned_on is None


def test_a_kite_with_a_reversed_control_is_refused():
    fitted = kite_handling("ap2")
    reversed_rudder = dataclasses.replace(fitted, yaw_control=-fitted.yaw_control)
    with pytest.raises(ConfigError, match="kite mirrored: vt.control: its yaw_control"):
        reversed_rudder.check("mirrored")
    assert isinstance(fitted, Handling) and fitted.yaw_control > 0
