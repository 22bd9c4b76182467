"""The lift a turn needs (control/turn_lift.py): the kite's lift and lift slope from its trimmed
glide, the α floor's physics, the force hold that winds no further than the floor, and, flown,
the reel-in in weak wind that spiralled into the ground without the floor."""
import math

import pytest

from kite_sim_ros.control.alpha_set_point import AlphaSetPoint
from kite_sim_ros.control.autopilot import AutopilotSettings
from kite_sim_ros.control.turn_lift import kite_lift, turn_lift_floor_deg
from kite_sim_ros.model.dynamics import GRAVITY
from kite_sim_ros.validation.derivatives import HANDLING_AIRSPEED, Derivatives


@pytest.mark.parametrize("kite", ["ap2", "ap2_thesis"])
def test_the_lift_of_a_trimmed_glide_carries_the_weight_across_the_glide_path(kite):
    # in a steady glide the air's force balances the weight: its part across the path, the
    # lift, is m g cos γ (γ the glide angle below the horizon)
    d = Derivatives(kite, HANDLING_AIRSPEED)
    weight = float(d.sim.particles.masses.sum()) * GRAVITY
    gamma = math.asin(-d.velocity[2] / float(abs(d.velocity @ d.velocity)) ** 0.5)
    assert 0.0 < gamma < math.radians(10.0)                  # a glide, not a dive
    # the trim (scipy's hybr) stops at a relative step of 1.5e-8 in its unknowns, which moves
    # the lift by a few times that: 1e-6 bounds it (measured: 5e-14)
    assert d.lift() == pytest.approx(weight * math.cos(gamma), rel=1e-6)


@pytest.mark.parametrize("kite", ["ap2", "ap2_thesis"])
def test_the_autopilots_zero_lift_alpha_is_the_kites_lift_line(kite):
    # the lift hold and the floor both take C_L = C_L,α (α − α_0) with the autopilot's α_0: the
    # kite's lift line through its trimmed glide (in its linear range) must cross zero there.
    # The wing's profile gives -4.4 deg less its 4 deg incidence; the tail's downwash and lift
    # move the whole kite's line by a fraction of a degree (measured: -7.9 deg for ap2)
    d = Derivatives(kite, HANDLING_AIRSPEED)
    slope = d.lift_slope_area()
    zero_lift = math.degrees(d.alpha - d.lift() / (d.q * slope))
    assert zero_lift == pytest.approx(AutopilotSettings().zero_lift_alpha_deg, abs=1.0)
    # a finite wing of the AP2's aspect ratio (about 10): C_L,α below thin-aerofoil theory's 2π,
    # above the finite wing's 2π AR/(AR + 2) with a real profile's slope, about 0.9 of 2π (the
    # tail's lift adds to the whole kite's; measured 5.5 and 5.8 per rad)
    aspect = d.span ** 2 / d.area
    assert 2 * math.pi * aspect / (aspect + 2) * 0.9 < slope / d.area < 2 * math.pi


def test_the_floor_asks_for_the_lift_that_beats_the_weight_down_the_sphere():
    lift = kite_lift("ap2")
    args = dict(margin=1.0, airspeed=26.0, height=300.0, max_bank=math.radians(35.0),
                zero_lift_alpha_deg=-8.4)
    floor = turn_lift_floor_deg(lift, elevation=math.radians(40.0), **args)
    # at that α the lift's part in the tangent plane, banked 35 deg, is the weight's there
    from kite_sim_ros.model.atmosphere import air_density
    q = 0.5 * air_density(300.0) * 26.0 ** 2
    lifted = q * lift.lift_slope_area * math.radians(floor + 8.4)
    assert lifted * math.sin(math.radians(35.0)) == pytest.approx(
        lift.mass * GRAVITY * math.cos(math.radians(40.0)), rel=1e-12)
    # higher in the window the weight pulls less down the sphere, faster the air lifts more,
    # a steeper bank turns more of the lift: each lowers the floor
    assert turn_lift_floor_deg(lift, elevation=math.radians(60.0), **args) < floor
    assert turn_lift_floor_deg(lift, elevation=math.radians(40.0),
                               **{**args, "airspeed": 30.0}) < floor
    assert turn_lift_floor_deg(lift, elevation=math.radians(40.0),
                               **{**args, "max_bank": math.radians(45.0)}) < floor
    # overhead the weight is along the tether: no lift is needed to turn
    overhead = turn_lift_floor_deg(lift, elevation=math.pi / 2, **args)
    assert overhead == pytest.approx(-8.4, abs=1e-12)


def test_the_force_hold_winds_no_further_down_than_the_floor():
    """The reel-in's α holds f_low; far above it the hold takes α to its minimum, with a floor
    to the floor. When the floor goes, α leaves it at the hold's own rate: the limiter's
    integral had not wound on below it (a step down would drop the tether force at once)."""
    p = AutopilotSettings().reel_in
    dt, f_low, f_high, floor = 0.02, 200.0, 2500.0, -2.0

    def fly(steps, floor_deg, alpha=None):
        alpha = alpha or AlphaSetPoint(-8.4)
        out = []
        for _ in range(steps):
            a, nxt = alpha.advance(p, 2000.0, 25.0, 0.0, f_low, f_high, dt, floor_deg=floor_deg)
            alpha.commit(nxt)
            out.append(math.degrees(a))
        return alpha, out

    _, free = fly(500, None)
    assert free[-1] == pytest.approx(p.alpha_min_deg)
    held, floored = fly(500, floor)
    assert floored[-1] == pytest.approx(floor)
    _, after = fly(5, None, held)
    # the integral had stopped where the floor held the output, its proportional part in it:
    # each step moves α by the integral's rate at the clipped error (max_error 0.3), ki 0.3 dt
    rate = p.force_alpha.ki * p.force_alpha.max_error * dt
    steps = [floor - after[0]] + [a - b for a, b in zip(after, after[1:])]
    assert steps == pytest.approx([rate] * len(after), rel=1e-9)


def test_the_floor_yields_to_the_stall_limit():
    p = AutopilotSettings().reel_in
    a, _ = AlphaSetPoint(-8.4).advance(p, 2000.0, 25.0, 0.0, 200.0, 2500.0, 0.02, floor_deg=20.0)
    assert math.degrees(a) == pytest.approx(p.alpha_max_deg)


def test_the_reel_in_in_weak_wind_keeps_its_turns():
    """docs/power_curve.md, The reel-in in weak wind: at v_ref 7 m/s the calibrated AP2's
    reel-in held the tether at f_low with α down to -5 deg, flew banked at its 35 deg limit
    while its course sank, and spiralled from 42 deg of elevation into the ground at 249 s.
    With the floor it flies its reel-ins high in the window."""
    from kite_sim_ros.sim.runner import run_scenario
    from kite_sim_ros.sim.scenario import load_scenario
    scenario = load_scenario("pumping_cycles", {"environment": {"v_ref": 7.0}})
    s = run_scenario(scenario, out=None, duration=300.0)
    assert not s["crashed"] and s["sim_time"] >= 299.9
    cycles = s["pumping_cycles"]
    assert len(cycles) >= 2
    for c in cycles:
        assert c["energy_net"] > 0.0
