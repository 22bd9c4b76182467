"""The flight controller's blocks that keep the tether force in its band (issue 9,
docs/force_band.md): α giving way to the force, the set point holding the lift in turns and
across phases, and the path rate the dampers leave alone. Each with a pure calc_output and a
state-committing update."""
import dataclasses
import math

import numpy as np
import pytest

from kite_sim_ros.control.alpha_set_point import AlphaSetPoint, LiftHoldSettings
from kite_sim_ros.control.autopilot import PhaseSettings
from kite_sim_ros.control.figure_eight import FigureEightPlanner, FigureEightSettings
from kite_sim_ros.control.flight_path import FlightPathController
from kite_sim_ros.control.force_alpha import ForceAlphaGains, ForceAlphaLimiter
from kite_sim_ros.control.path_rate import PathRate
from test_autopilot import state_at

DT = 0.02
CEILING = ForceAlphaGains(kp=3.0, ki=10.0, ceiling=1.0, floor=0.95)
HOLD = ForceAlphaGains(kp=5.0, ki=20.0, floor=0.95, hold_floor=True)


def run(limiter, gains, forces, f_low=600.0, f_high=2500.0, span=(-8.0, 4.0)):
    out = []
    for force in forces:
        out.append(limiter.calc_output(gains, force, f_low, f_high, DT, span))
        limiter.update(gains, force, f_low, f_high, DT, span)
    return np.array(out)


# --- α gives way to the force ------------------------------------------------------------------

def test_alpha_gives_way_only_outside_floor_and_ceiling_and_winds_back_to_the_phase_alpha():
    limiter = ForceAlphaLimiter()
    inside = run(limiter, CEILING, [2000.0] * 50)
    assert np.all(inside == 0.0)
    over = run(limiter, CEILING, [2750.0] * 100)              # 10 % over f_high for 2 s
    assert over[0] == pytest.approx(-3.0 * 0.1 - 10.0 * 0.1 * DT)     # P at once, then I
    assert np.all(np.diff(over) < 0.0)                         # keeps depowering
    back = run(limiter, CEILING, [2000.0] * 200)
    assert back[-1] == 0.0 and np.all(back <= 0.0)             # back to zero, not beyond
    under = run(limiter, CEILING, [500.0] * 10)                # below 0.95 f_low: more α
    assert np.all(under > 0.0)


def test_without_a_floor_a_raised_alpha_winds_back_and_never_becomes_nan():
    # a phase change carries the last phase's higher α as an integral; in PARK (no floor, and
    # gains zero: its α never gives way) that was 0·∞: a NaN elevator on the park request
    for gains in (ForceAlphaGains(), ForceAlphaGains(kp=3.0, ki=10.0)):
        shift, integral = ForceAlphaLimiter(2.0).advance(gains, 1700.0, 600.0, 2500.0, DT)
        assert (shift, integral) == (0.0, 0.0)


def test_the_error_is_relative_to_the_limit():
    # 10 % over at a 300 N ceiling moves α as 10 % over at 2500 N does
    low, high = ForceAlphaLimiter(), ForceAlphaLimiter()
    a = run(low, CEILING, [330.0] * 20, f_low=100.0, f_high=300.0)
    b = run(high, CEILING, [2750.0] * 20)
    assert np.allclose(a, b)


def test_the_integral_stops_at_the_phases_alpha_limit_and_lets_go_at_once():
    limiter = ForceAlphaLimiter()
    held = run(limiter, CEILING, [6000.0] * 1000)             # 20 s far above any ceiling
    proportional = limiter.proportional(CEILING, 6000.0, 600.0, 2500.0)
    assert held[-1] == -8.0                                    # the span's end
    assert limiter.integral == pytest.approx(-8.0 - proportional)   # and no further: no windup
    released = run(limiter, CEILING, [2000.0] * 5)
    assert released[0] > -8.0                                  # winding back from the first step


def test_holding_the_floor_regulates_both_ways_and_a_large_error_is_clipped():
    limiter = ForceAlphaLimiter()
    assert run(limiter, HOLD, [400.0], f_low=300.0)[0] < 0.0   # above 0.95 f_low: less α
    limiter.reset()
    assert run(limiter, HOLD, [250.0], f_low=300.0)[0] > 0.0   # below it: more α
    clipped = ForceAlphaGains(kp=5.0, ki=20.0, floor=0.95, hold_floor=True, max_error=0.3)
    far, near = ForceAlphaLimiter(), ForceAlphaLimiter()
    assert run(far, clipped, [900.0], f_low=300.0)[0] == pytest.approx(
        run(near, clipped, [0.95 * 300.0 * 1.3], f_low=300.0)[0])


def test_alpha_holding_the_floor_brings_a_static_kite_to_it():
    # F = 30 N per deg of (α − α_0): the hold settles on 0.95 f_low without oscillating
    limiter, alpha, forces = ForceAlphaLimiter(), 0.0, []
    for _ in range(500):
        force = 30.0 * (alpha + 8.4)
        shift = limiter.calc_output(HOLD, force, 300.0, 2500.0, DT, (-3.0, 9.0))
        limiter.update(HOLD, force, 300.0, 2500.0, DT, (-3.0, 9.0))
        alpha += (shift - alpha) * DT / 0.2                      # α follows in 0.2 s
        forces.append(force)
    assert forces[-1] == pytest.approx(0.95 * 300.0, rel=0.01)
    assert max(forces[100:]) < 1.1 * 0.95 * 300.0


def test_the_limiters_calc_output_is_pure():
    limiter = ForceAlphaLimiter()
    run(limiter, CEILING, [3000.0] * 10)
    before = limiter.integral
    first = limiter.calc_output(CEILING, 3000.0, 600.0, 2500.0, DT)
    assert limiter.calc_output(CEILING, 3000.0, 600.0, 2500.0, DT) == first
    assert limiter.integral == before


# --- the α set point: lift hold and phase changes ----------------------------------------------

REEL_IN = PhaseSettings(alpha_deg=0.0, force_alpha=ForceAlphaGains(), lift_hold=LiftHoldSettings(enabled=True))
A0 = -8.4


def test_the_lift_hold_grows_alpha_by_the_bank_and_the_airspeeds_loss():
    sp = AlphaSetPoint(A0)
    args = (REEL_IN, 300.0, 22.0)
    level = sp.calc_output(*args, 0.0, 300.0, 2500.0, DT)
    banked = sp.calc_output(*args, math.radians(30.0), 300.0, 2500.0, DT)
    assert math.degrees(level) == pytest.approx(0.0)
    # C_L ∝ α − α_0 by 1 / cos φ: the lift along the tether stays
    assert math.degrees(banked) - A0 == pytest.approx(-A0 / math.cos(math.radians(30.0)))
    for _ in range(500):                                       # v̄ settles at 22 m/s
        sp.update(*args, 0.0, 300.0, 2500.0, DT)
    slow = sp.calc_output(REEL_IN, 300.0, 18.0, 0.0, 300.0, 2500.0, DT)
    assert math.degrees(slow) - A0 == pytest.approx(-A0 * (22.0 / 18.0) ** 2, rel=0.01)
    assert sp.calc_output(REEL_IN, 300.0, 5.0, 0.0, 300.0, 2500.0, DT) == pytest.approx(
        math.radians(REEL_IN.alpha_max_deg))                   # within the phase's limits


def test_a_new_phase_never_starts_with_less_alpha_but_may_start_with_more():
    transition = PhaseSettings(alpha_deg=3.0, force_alpha=ForceAlphaGains())
    reel_in = PhaseSettings(alpha_deg=0.0, force_alpha=HOLD)
    power = PhaseSettings(alpha_deg=5.0, force_alpha=CEILING)
    sp = AlphaSetPoint(A0)
    sp.update(transition, 900.0, 22.0, 0.0, 300.0, 2500.0, DT)
    # the reel-in's hold would drop α at once for 900 N; it starts from the transition's 3 deg
    # less one step of its integral
    first = sp.calc_output(reel_in, 900.0, 22.0, 0.0, 300.0, 2500.0, DT, new_phase=True)
    one_step = HOLD.ki * (900.0 / (0.95 * 300.0) - 1.0) * DT
    assert math.degrees(first) == pytest.approx(3.0 - one_step)
    sp.update(reel_in, 900.0, 22.0, 0.0, 300.0, 2500.0, DT, new_phase=True)
    assert math.degrees(sp.calc_output(reel_in, 900.0, 22.0, 0.0, 300.0, 2500.0, DT)) < 3.0
    # from the reel-in's α to the reel-out's larger one at once
    up = sp.calc_output(power, 1500.0, 22.0, 0.0, 600.0, 2500.0, DT, new_phase=True)
    assert math.degrees(up) == pytest.approx(power.alpha_deg)


def test_the_set_points_calc_output_is_pure():
    sp = AlphaSetPoint(A0)
    for _ in range(10):
        sp.update(REEL_IN, 250.0, 22.0, 0.3, 300.0, 2500.0, DT)
    state = (sp.limiter.integral, sp.slow_airspeed, sp.alpha_deg)
    first = sp.calc_output(REEL_IN, 250.0, 20.0, 0.3, 300.0, 2500.0, DT)
    assert sp.calc_output(REEL_IN, 250.0, 20.0, 0.3, 300.0, 2500.0, DT) == first
    assert (sp.limiter.integral, sp.slow_airspeed, sp.alpha_deg) == state


# --- the path rate and the dampers -------------------------------------------------------------

def circling(turn_rate, radius=400.0, speed=30.0, bounce=0.0, steps=200):
    """A kite at 40 deg elevation turning at turn_rate on the sphere; `bounce` m/s of radial
    velocity oscillating at 1 Hz (the tether's stretch). The PathRate that saw it, the next
    state and the estimate for it."""
    rate, course = PathRate(), 0.0
    for k in range(steps + 1):
        s = state_at(elevation_deg=40.0, course_deg=math.degrees(course), speed=speed, length=radius)
        velocity = s.velocity + bounce * math.sin(2 * math.pi * k * DT) * s.position / radius
        estimate = rate.calc_output(s.position, velocity, DT)
        if k < steps:
            rate.update(s.position, velocity, DT)
        course += turn_rate * DT
    return rate, s, estimate


def test_the_path_rate_is_the_turn_about_the_tether_plus_following_the_sphere():
    _, s, estimate = circling(turn_rate=0.5)
    e_r = s.position / np.linalg.norm(s.position)
    # a course growing (clockwise) turns the velocity about -e_r
    expected = -0.5 * e_r + np.cross(e_r, s.velocity) / np.linalg.norm(s.position)
    assert estimate == pytest.approx(expected, abs=0.01)
    _, _, bouncing = circling(turn_rate=0.5, bounce=2.0)
    assert bouncing == pytest.approx(estimate, abs=0.01)    # the radial motion does not count


def test_the_dampers_leave_a_steady_turn_alone():
    rate, s, path = circling(turn_rate=0.5)
    fpc = FlightPathController()
    fpc.path_rate = rate                                   # it has seen the turn
    q_path = (s.attitude.T @ path)[1]
    turning = dataclasses.replace(s, body_rates=s.attitude.T @ path)
    c = fpc.calc_output(turning, s.course, s.angle_of_attack, DT)
    # no sideslip, α on its set point, the body turning with the path: the rudder does nothing
    # and the elevator is the feed-forwards' alone (trim slope, the turn's pitch rate)
    g = fpc.gains
    assert c.rudder == pytest.approx(0.0, abs=1e-9)
    assert c.elevator == pytest.approx(-g.alpha_feedforward * s.angle_of_attack
                                       - g.path_pitch_feedforward * q_path, abs=1e-9)
    # the same rates without the turn are damped
    spinning = FlightPathController().calc_output(turning, s.course, s.angle_of_attack, DT)
    assert abs(spinning.rudder) > 0.01


# --- the planner: gentle turns and descents ----------------------------------------------------

def test_the_pattern_limits_the_bank_and_the_descent():
    pattern = FigureEightSettings(elevation_deg=27.0, max_bank_deg=35.0, max_descent_deg=10.0)
    planner = FigureEightPlanner(pattern)
    high = state_at(elevation_deg=60.0, azimuth_deg=0.0, course_deg=90.0)
    g = planner.calc_output(high)
    assert g.max_bank == pytest.approx(math.radians(35.0))
    diving = FigureEightPlanner(FigureEightSettings(elevation_deg=27.0)).calc_output(high)
    assert abs(g.course) < abs(diving.course)      # aims less far down (course pi = straight down)
    fpc = FlightPathController()
    far = fpc.calc_output(high, high.course + 2.0, high.angle_of_attack, DT, 0, g.max_bank)
    unlimited = FlightPathController().calc_output(high, high.course + 2.0, high.angle_of_attack, DT)
    # a bank short of 35 deg asks for less aileron than one short of 50 deg
    assert abs(far.aileron) < abs(unlimited.aileron)
