"""The autopilot (issue 9): guidance geometry and signs, the flight path controller's signs and
anti-windup, the planner's and the cycle's state transitions, the cycle statistics; and, flown
on the simulator, thesis cases 3 and 4 and five pumping cycles."""
import functools
import math
from dataclasses import replace

import numpy as np
import pytest

from kite_sim_ros.analysis.cycles import BAND_MARGIN, CYCLE_PHASES, cycle_statistics
from kite_sim_ros.control.autopilot import (Autopilot, AutopilotSettings, CycleSettings,
                                            WinchSetPoint)
from kite_sim_ros.control.figure_eight import FigureEightPlanner, FigureEightSettings
from kite_sim_ros.control.flight_path import (PI, FlightPathController, PIGains, bearing,
                                              wrap)
from kite_sim_ros.control.force_alpha import ForceAlphaLimiter
from kite_sim_ros.control.glide_back import GlideBackSettings
from kite_sim_ros.control.kite_state import KiteState
from kite_sim_ros.io.schema import ConfigError
from kite_sim_ros.model.observables import sphere_axes
from kite_sim_ros.sim.initial_state import crosswind_attitude
from kite_sim_ros.validation.reel_out import reel_out_means

RAD = math.radians


def state_at(elevation_deg=27.0, azimuth_deg=0.0, course_deg=90.0, roll_deg=0.0, alpha_deg=5.0,
             sideslip=0.0, force=2000.0, length=400.0, speed=40.0):
    """A kite on the sphere flying along a course, rolled about its flight direction."""
    e_r, e_up, e_az = sphere_axes(RAD(elevation_deg), RAD(azimuth_deg))
    c = RAD(course_deg)
    velocity = speed * (math.cos(c) * e_up + math.sin(c) * e_az)
    attitude = crosswind_attitude(velocity, np.zeros(3), e_r, 0.0)
    roll = RAD(roll_deg)        # about body x: right wing down for roll > 0
    rx = np.array([[1, 0, 0], [0, math.cos(roll), -math.sin(roll)], [0, math.sin(roll), math.cos(roll)]])
    return KiteState(0.0, length * e_r, velocity, attitude @ rx, np.zeros(3), speed,
                     RAD(alpha_deg), sideslip, force, length, 0.0)


# --- geometry and signs -------------------------------------------------------------------------

def test_bearing_on_the_sphere_is_zero_up_and_plus_ninety_towards_plus_azimuth():
    assert bearing(0.0, 0.0, RAD(10), 0.0) == pytest.approx(0.0)
    assert bearing(0.0, 0.0, 0.0, RAD(10)) == pytest.approx(math.pi / 2)
    assert bearing(RAD(30), 0.0, RAD(30), RAD(-20)) < -math.pi / 2 + 0.2     # west, a bit up
    assert wrap(3 * math.pi / 2) == pytest.approx(-math.pi / 2)


def test_the_kite_states_course_and_bank_have_the_documented_signs():
    s = state_at(course_deg=90.0)
    assert s.course == pytest.approx(RAD(90)) and s.bank == pytest.approx(0.0, abs=1e-12)
    assert state_at(roll_deg=20.0).bank == pytest.approx(RAD(20))   # right wing to the station
    assert state_at(course_deg=-45.0).course == pytest.approx(RAD(-45))


def test_flight_path_controller_signs():
    fpc = FlightPathController()
    # course set point clockwise of the course: bank right, which needs -aileron (+ rolls left)
    assert fpc.calc_output(state_at(course_deg=90.0), RAD(120), RAD(5), 0.02).aileron < 0
    assert fpc.calc_output(state_at(course_deg=90.0), RAD(60), RAD(5), 0.02).aileron > 0
    # too much alpha: more +elevator (nose down) than at the set point; a larger set point
    # more -elevator at once (the trim slope's feed-forward); sideslip from the right: -rudder
    at_set = fpc.calc_output(state_at(alpha_deg=5.0), RAD(90), RAD(5), 0.02).elevator
    assert fpc.calc_output(state_at(alpha_deg=8.0), RAD(90), RAD(5), 0.02).elevator > at_set
    assert fpc.calc_output(state_at(alpha_deg=5.0), RAD(90), RAD(8), 0.02).elevator < at_set
    assert fpc.calc_output(state_at(sideslip=0.1), RAD(90), RAD(5), 0.02).rudder < 0
    # a forced anticlockwise turn goes the long way round
    ccw = fpc.calc_output(state_at(course_deg=90.0), RAD(120), RAD(5), 0.02, turn=-1)
    assert ccw.aileron > 0


def test_pi_integral_stops_at_saturation_and_recovers_at_once():
    pi = PI(PIGains(kp=1.0, ki=1.0, limit=1.0))
    for _ in range(500):
        pi.update(5.0, 0.02)                   # 10 s far beyond the limit
    assert pi.integral <= 1.0 + 0.1
    assert pi.calc_output(-0.5, 0.02) < 0.6    # the error reversed: the output follows


# --- planner and cycle --------------------------------------------------------------------------

def test_the_planner_turns_up_at_each_end_and_counts_figures():
    planner = FigureEightPlanner(FigureEightSettings(elevation_deg=27, azimuth_deg=30,
                                                     turn_azimuth_deg=25, turn_done_deg=45))
    middle = state_at(azimuth_deg=0.0, course_deg=90.0)
    assert planner.calc_output(middle).phase == "to_left"
    end = state_at(azimuth_deg=26.0, course_deg=90.0)
    g = planner.calc_output(end)
    assert g.phase == "turn_at_left" and g.turn == -1      # up: χ falls through 0
    planner.update(end)
    turned = state_at(azimuth_deg=26.0, elevation_deg=32.0, course_deg=-80.0)
    assert planner.calc_output(turned).phase == "to_right"
    planner.update(turned)
    assert planner.figures == 0.5
    g = planner.calc_output(state_at(azimuth_deg=-26.0, course_deg=-90.0))
    assert g.phase == "turn_at_right" and g.turn == 1



def test_down_loops_turn_each_end_the_other_way_through_the_bottom():
    """turns: down. At the left end (flying towards +azimuth, χ ≈ +π/2) a down-loop turns χ up
    through π (the ground), clockwise; the legs and the figures count as for up-loops."""
    planner = FigureEightPlanner(FigureEightSettings(elevation_deg=27, azimuth_deg=30,
                                                     turn_azimuth_deg=25, turns="down"))
    g = planner.calc_output(state_at(azimuth_deg=26.0, course_deg=90.0))
    assert g.phase == "turn_at_left" and g.turn == 1
    planner.phase = "to_right"
    g = planner.calc_output(state_at(azimuth_deg=-26.0, course_deg=-90.0))
    assert g.phase == "turn_at_right" and g.turn == -1
    # the forced direction is the flight path controller's: from χ = +90° towards the next
    # attractor's bearing (about -90°), clockwise means through 180°, a course error > 0
    error = FlightPathController._course_error(state_at(azimuth_deg=26.0, course_deg=90.0),
                                               RAD(-80.0), 1)
    assert error > 0.0

def test_the_cycle_goes_power_transition_reel_in_power_and_counts():
    settings = AutopilotSettings(cycle=CycleSettings(enabled=True, max_length=490.0, min_length=330.0,
                                                     reel_in_elevation_deg=40.0))
    ap = Autopilot(settings, kite=None)          # the state machine alone
    for length, elevation, expected in ((400, 27, "power"), (491, 27, "transition"),
                                        (495, 35, "transition"), (480, 41, "reel_in"),
                                        (400, 55, "reel_in"), (329, 55, "power")):
        s = state_at(elevation_deg=elevation, length=length)
        assert ap.calc_output(s, 0.02).phase == expected
        ap.update(s, 0.02)
    assert ap.cycles == 1
    ap.request("park")
    out = ap.calc_output(state_at(), 0.02)
    assert out.phase == "park" and out.inputs.winch_speed == 0.0


def test_a_park_request_in_the_reel_out_gives_a_finite_command():
    # the reel-out's α (5 deg) above PARK's (3 deg) is carried into the phase change: it came
    # out as a NaN elevator, which the simulator refuses
    ap = Autopilot(AutopilotSettings(), kite=None)
    s = state_at(length=400)
    ap.update(s, 0.02)
    ap.request("park")
    out = ap.calc_output(s, 0.02)
    assert out.phase == "park" and all(math.isfinite(d) for d in out.inputs.deflections)


def test_the_autopilot_and_the_fly_by_wire_are_told_which_kite_they_fly():
    # their gains are the thesis kite's and the default kite is the calibrated one, on which
    # they crash (docs/validation.md): no default, None only on purpose
    from kite_sim_ros.control.assisted import FlyByWire
    for make in (lambda: Autopilot(AutopilotSettings()), lambda: FlyByWire()):
        with pytest.raises(TypeError, match="kite"):
            make()


def test_calc_output_is_pure_and_step_commits_the_one_evaluation():
    # a pumping cycle's phase change with the winch controller taking over: the step that does
    # the most; calc_output twice gives the same, and step gives that and then moves on
    settings = AutopilotSettings(cycle=CycleSettings(enabled=True), start="reel_in")
    twin, ap = Autopilot(settings, kite=None), Autopilot(settings, kite=None)
    states = [state_at(elevation_deg=55, length=331 - k, force=300.0 + 50 * k, course_deg=80 + 5 * k)
              for k in range(6)]
    for s in states:
        first = ap.calc_output(s, 0.02)
        assert ap.calc_output(s, 0.02) == first
        assert ap.step(s, 0.02) == first
        twin.update(s, 0.02)
    assert ap.phase == twin.phase == "power" and ap.cycles == twin.cycles == 1
    assert ap.calc_output(states[0], 0.02) == twin.calc_output(states[0], 0.02)
    assert ap.winch_engaged and ap.winch.v_set == twin.winch.v_set


def test_alpha_gives_way_to_the_force_above_f_high():
    ap = Autopilot(AutopilotSettings(), kite=None)
    p, limits = ap.settings.power, (600.0, 2500.0)

    def alpha_set(force):
        s = state_at(force=force)
        return ap.alpha.calc_output(p, s.tether_force, s.airspeed, s.bank, *limits, 0.02)
    assert alpha_set(2000.0) == pytest.approx(RAD(p.alpha_deg))
    assert alpha_set(3000.0) < RAD(p.alpha_deg)
    assert alpha_set(1e5) == pytest.approx(RAD(p.alpha_min_deg))


def test_the_winch_limits_rise_to_a_new_phases_at_the_configured_rate():
    settings = AutopilotSettings(cycle=CycleSettings(enabled=True), start="reel_in")
    ap, dt = Autopilot(settings, kite=None), 0.02
    f_lows = []
    for length in [340.0] * 5 + [329.0] * 400:            # reel-in, then the reel-out's f_low
        s = state_at(elevation_deg=55.0, length=length, force=500.0)
        f_lows.append(ap.calc_output(s, dt).force_limits[0])
        ap.update(s, dt)
    rise = np.diff(f_lows)
    assert f_lows[0] == settings.reel_in.winch.f_low
    assert rise.max() == pytest.approx(settings.force_limit_rate * dt)
    assert f_lows[-1] == settings.winch_control.f_low and rise.min() >= 0.0


def figure_eight_return(**changes) -> AutopilotSettings:
    """The shipped autopilot with the return before the glide back: the reel-in's figures of
    eight high in the window, the lower force controller reeling in at 200 N towards 6 m/s."""
    d = AutopilotSettings()
    return replace(d, transition=replace(d.transition, glide_back=GlideBackSettings(),
                                         winch=WinchSetPoint(f_low=200.0)),
                   reel_in=replace(d.reel_in, glide_back=GlideBackSettings(),
                                   winch=WinchSetPoint(f_low=200.0, v_set_in=-6.0)), **changes)


def test_a_reel_in_on_its_speed_controller_alone_gives_alpha_no_force_to_hold():
    # f_low 0 with the force hold of the figure-eight reel-in: a ceiling of 0 N, which divided
    # by zero; it is no limit, and α keeps its set point whatever the force
    d = AutopilotSettings()
    settings = replace(d, cycle=CycleSettings(enabled=True), start="reel_in",
                       reel_in=replace(d.reel_in, glide_back=GlideBackSettings()))
    assert settings.reel_in.winch.f_low == 0.0 and settings.reel_in.force_alpha.hold_floor
    ap = Autopilot(settings, kite=None)
    for force in (0.0, 100.0, 5000.0):
        out = ap.calc_output(state_at(elevation_deg=55.0, length=400.0, force=force), 0.02)
        assert all(math.isfinite(d) for d in out.inputs.deflections)
        assert ap.alpha.limiter.calc_output(settings.reel_in.force_alpha, force, 0.0, 2500.0,
                                            0.02) == 0.0


def test_at_the_winchs_reel_in_limit_alpha_holds_f_low_itself():
    # in the figure-eight reel-in alpha holds the force just under f_low so that the lower force
    # controller reels in faster; once the winch reels in at its limit, at f_low itself
    # (limit_floor)
    settings = figure_eight_return(cycle=CycleSettings(enabled=True), start="reel_in")
    ap, dt = Autopilot(settings, kite=None), 0.02
    f_low, f_high = settings.reel_in.winch.f_low, settings.winch_control.f_high
    between = 0.5 * (settings.reel_in.force_alpha.floor + 1.0) * f_low

    def alpha_shift():
        """Where a fresh limiter moves alpha at a force between the two floors."""
        gains = ap._alpha_settings("reel_in").force_alpha
        return ForceAlphaLimiter().calc_output(gains, between, f_low, f_high, dt)

    shifts = []
    for force in [100.0] * 500 + [2000.0] * 300:      # far too little force, then a pull
        s = state_at(elevation_deg=55.0, length=400.0, force=force)
        ap.calc_output(s, dt)
        ap.update(s, dt)
        shifts.append((ap.winch.at_reel_in_limit, alpha_shift()))
    at_limit, shift = np.array(shifts).T
    assert at_limit[250:500].all() and not at_limit[525:].any()
    assert np.all(shift[at_limit == 1] > 0.0)           # at the limit: up to f_low
    assert np.all(shift[at_limit == 0] < 0.0)           # else: down to 0.97 f_low


def test_cycle_statistics_integrate_power_per_phase():
    t = np.arange(0, 30.0, 0.1)
    phases = ["power"] * 100 + ["transition"] * 50 + ["reel_in"] * 100 + ["power"] * 50
    power = np.where(np.array(phases) == "reel_in", -1000.0, 5000.0)
    cycles = cycle_statistics(t, phases, power, np.full(300, 1e3), np.linspace(330, 490, 300),
                              power / 1e3, np.full(300, 30.0))
    assert len(cycles) == 1
    c = cycles[0]
    assert c["energy_reel_out"] == pytest.approx(5000.0 * 15.0, rel=0.01)
    assert c["energy_reel_in"] == pytest.approx(1000.0 * 10.0, rel=0.01)
    assert c["reel_in_fraction"] == pytest.approx(10.0 / 75.0, rel=0.02)


def test_cycle_statistics_average_the_reel_out_alone():
    """The means a flight's reel-out is compared with (docs/validation.md): over the POWER
    samples of the cycle only, not its transition and reel-in."""
    t = np.arange(0, 30.0, 0.1)
    phases = np.array(["power"] * 100 + ["transition"] * 50 + ["reel_in"] * 100 + ["power"] * 50)
    force = np.where(phases == "power", 1500.0, 300.0)
    airspeed = np.where(phases == "power", 30.0, 20.0)
    alpha = np.where(phases == "power", 0.08, -0.05)
    # reel-out: figures of eight at 30 deg elevation, +-20 deg azimuth; high above for the rest
    elevation = np.radians(np.where(phases == "power", 30.0, 60.0))
    azimuth = np.radians(np.where(phases == "power", 20.0, 0.0) * (-1.0) ** np.arange(300))
    wind = np.where(phases == "power", 12.0, 14.0)
    c = cycle_statistics(t, phases, np.zeros(300), force, np.full(300, 400.0), np.zeros(300),
                         airspeed, alpha=alpha, elevation=elevation, azimuth=azimuth,
                         wind_speed=wind)[0]
    assert (c["force_mean_reel_out"], c["airspeed_mean_reel_out"]) == (1500.0, 30.0)
    assert c["alpha_mean_reel_out"] == pytest.approx(0.08)
    assert c["elevation_mean_reel_out"] == pytest.approx(math.radians(30.0))
    # eq 7.2's share of the wind along the tether: even in the azimuth
    assert c["wind_cosine_reel_out"] == pytest.approx(math.cos(math.radians(30.0))
                                                      * math.cos(math.radians(20.0)))
    assert c["wind_speed_mean_reel_out"] == pytest.approx(12.0)


def test_the_force_band_counts_only_force_controlled_steps_against_their_own_limits():
    # 10 s: power at f_low 600 / f_high 2500, then reel-in at f_low 300, then power again
    t = np.arange(0, 10.0, 0.1)
    phases = np.array(["power"] * 40 + ["reel_in"] * 50 + ["power"] * 10)
    f_low = np.where(phases == "reel_in", 300.0, 600.0)
    f_high = np.full(100, 2500.0)
    mode = np.array(["upper_force"] * 20 + ["speed"] * 20 + ["lower_force"] * 50 + ["speed"] * 10)
    force = np.full(100, 1500.0)
    force[5:10] = 2800.0           # above f_high + 10 % while upper-force-controlled: counts
    force[25:30] = 4000.0          # above it, but in speed control: does not count
    force[50:53] = 280.0           # below the reel-in f_low, inside its band: does not count
    force[60:64] = 250.0           # below f_low - 10 % of the reel-in: counts
    c = cycle_statistics(t, phases, np.ones(100), force, np.full(100, 400.0), np.zeros(100),
                         np.full(100, 30.0), mode, f_low, f_high)[0]
    assert c["force_max_active_power"] == 2800.0 and c["force_min_active_reel_in"] == 250.0
    assert c["time_outside_band_power"] == pytest.approx(0.5)
    assert c["time_outside_band_reel_in"] == pytest.approx(0.4)
    assert c["time_outside_band"] == pytest.approx(0.9)
    assert c["time_force_controlled"] == pytest.approx(6.9)   # 70 samples; the first ends no step
    assert math.isnan(c["force_min_active_transition"]) and c["time_outside_band_transition"] == 0.0


def test_autopilot_settings_errors_name_the_file_and_field(tmp_path):
    from kite_sim_ros.io.autopilot_file import load_autopilot
    with pytest.raises(ConfigError, match=r"scenario.yaml: autopilot.cycle.max_length: must be >"):
        load_autopilot(None, {"cycle": {"enabled": True, "max_length": 300.0}},
                       overrides_path="scenario.yaml")
    with pytest.raises(ConfigError, match=r"autopilot.power.alpha_deg: must be <= 15"):
        load_autopilot(None, {"power": {"alpha_deg": 40.0}}, overrides_path="scenario.yaml")
    with pytest.raises(ConfigError, match=r"autopilot.reel_in.winch.v_set_in: must be within"):
        load_autopilot(None, {"reel_in": {"winch": {"v_set_in": -9.0}}},
                       overrides_path="scenario.yaml")
    with pytest.raises(ConfigError, match=r"autopilot.power.glide_back.enabled: only the return"):
        load_autopilot(None, {"power": {"glide_back": {"enabled": True}}},
                       overrides_path="scenario.yaml")
    own = tmp_path / "mine.yaml"                    # a file of the user's: its keys, named as such
    own.write_text("cycle: {enabled: true}\npark: {alpha_deg: 20.0}\n")
    with pytest.raises(ConfigError, match=r"mine.yaml: park.alpha_deg: must be <= 15"):
        load_autopilot(own)


def test_the_shipped_autopilot_is_the_settings_defaults_and_a_file_overrides_keys(tmp_path):
    from kite_sim_ros.io.autopilot_file import load_autopilot
    assert load_autopilot() == AutopilotSettings()
    own = tmp_path / "mine.yaml"
    own.write_text("cycle: {enabled: true}\nwinch_control: {t_blend: 1.0}\n")
    settings = load_autopilot(own, {"cycle": {"max_length": 450.0}})
    assert settings.cycle.enabled and settings.cycle.max_length == 450.0
    assert settings.winch_control.t_blend == 1.0
    assert settings.power == AutopilotSettings().power


# --- flown on the simulator ---------------------------------------------------------------------

@functools.lru_cache(maxsize=None)
def _flight(name, duration=None, kite=None):
    """A scenario flown once per test session (the tests only read the summary); `kite`: flown
    with another kite than the scenario's."""
    from kite_sim_ros.sim.runner import run_scenario
    from kite_sim_ros.sim.scenario import load_scenario
    scenario = load_scenario(name, {"kite": kite} if kite else None)
    return run_scenario(scenario, out=None, duration=duration)


@pytest.mark.parametrize("case,thesis_kw", [("case3_reelout", 9.8), ("case4_reelout", 7.6)])
def test_thesis_reel_out_cases_fly_figures_of_eight_at_the_thesis_power(case, thesis_kw):
    """The thesis' kite at the thesis' power; the calibrated AP2 (the scenarios' kite) flies the
    same figures of eight and makes less: its glide ratio is half the thesis kite's or less at
    the reel-out's airspeeds (docs/validation.md, trimmed glides)."""
    thesis, calibrated = _flight(case, kite="ap2_thesis"), _flight(case)
    for s in (thesis, calibrated):
        assert s["sim_time"] >= 60.0 and not s["crashed"] and s["solver_failures"] == 0
        assert s["figures_of_eight"] >= 3
        # no stall: the kite's alpha stays below the wing's stall (about 13 deg kite alpha
        # here) and the airspeed above the stall speed (about 17 m/s for the 33 kg AP2)
        assert s["alpha_max_deg"] < 10.0 and s["airspeed_min"] > 17.0
    assert thesis["mean_power"] / 1e3 == pytest.approx(thesis_kw, rel=0.4)
    assert 0.0 < calibrated["mean_power"] < thesis["mean_power"]


def test_five_pumping_cycles_each_gain_energy_and_reel_in_costs_under_a_quarter():
    s = _flight("pumping_cycles")
    assert not s["crashed"] and s["solver_failures"] == 0
    cycles = s["pumping_cycles"]
    assert len(cycles) >= 5
    for c in cycles[:5]:
        assert c["energy_net"] > 0.0
        assert c["reel_in_fraction"] < 0.25
        # the turn out begins 30 m before min_length 330 m with the drum slowing to 3 m/s, and
        # ends the reel-in once the kite flies across the tether (measured: 330-337 m)
        assert 310.0 < c["length_min"] and c["length_max"] < 520.0
        # the reel-out's force controllers take charge at its limits; the glide back reels in on
        # the speed controller alone (f_low 0: its 30-160 N are the kite's drag)
        assert c["time_force_controlled_power"] > 0.0
        assert c["time_force_controlled_reel_in"] == 0.0


def test_the_pumping_cycles_in_fc114s_conditions_fly_the_flights_cycle():
    """docs/validation.md, The pumping cycle against FC114: the calibrated AP2 flown by the
    autopilot in the flight's wind, tether, stroke, pattern height and speed law, returning by
    the glide back, makes the flight's cycle power within ±20 % and pulls the flight's reel-out
    tension at its airspeed, each within ±15 % (measured at v_ref 9.3: 4.33 kW, −12 %; 1.54 kN,
    −1 %; 28.7 m/s, +1 %), and its return is about as short as the flight's and cheaper (FC114:
    23 s and 22 kJ, 8 % of the reel-out's 265 kJ; here 26 s, 13.5 kJ, 5 %)."""
    from kite_sim_ros.io.flight_log import read_flight_log
    from kite_sim_ros.validation.reel_out import FC114_CYCLE, FC114_LOG, FC114_REEL_OUT_START
    flight = reel_out_means(read_flight_log(FC114_LOG), start=FC114_REEL_OUT_START)
    cycles = _flight("pumping_cycles")["pumping_cycles"][1:]      # the first starts from launch
    assert len(cycles) >= 4
    for c in cycles:
        assert c["mean_power_cycle"] / 1e3 == pytest.approx(FC114_CYCLE["mean_power_kW"], rel=0.2)
        assert 1e-3 * c["force_mean_reel_out"] == pytest.approx(flight["tension_kN"], rel=0.15)
        assert c["airspeed_mean_reel_out"] == pytest.approx(flight["airspeed"], rel=0.15)
        assert c["reel_in_time"] < 30.0 and c["reel_in_fraction"] < 0.08


def test_the_scenarios_pattern_height_and_speed_law_are_the_flights_and_so_is_its_first_reel_out():
    """pumping_cycles.yaml flies the figure of eight at FC114's mean height over its reel-out
    (179 m) and the winch on the least-squares speed law of that reel-out (k 0.156; the
    autopilot's own is 0.06), both read off the log, nothing fitted. Its first reel-out (from the
    crosswind start at 27 deg; the flight's began at 29) pulls the flight's tension at its
    airspeed, each within the acceptance's ±15 % (measured: −11 %, −5 %; it reels out 15 %
    slower, 5.0 m/s: the turns, docs/validation.md), flying where the flight flew: cos β cos φ,
    the share of the wind along the tether, within 0.05 of the flight's 0.83 (here 0.84)."""
    from kite_sim_ros.io.flight_log import read_flight_log
    from kite_sim_ros.sim.runner import build
    from kite_sim_ros.sim.scenario import load_scenario
    from kite_sim_ros.validation.reel_out import FC114_LOG, FC114_REEL_OUT_START
    flight = reel_out_means(read_flight_log(FC114_LOG), start=FC114_REEL_OUT_START)
    scenario = load_scenario("pumping_cycles")
    assert scenario.autopilot.power.pattern.height_m == pytest.approx(flight["height_m"], abs=0.5)
    assert scenario.autopilot.winch_control.speed_law_gain == pytest.approx(
        flight["speed_law_gain"], abs=0.001)
    sim, _ = build(scenario)
    autopilot = Autopilot(scenario.autopilot, kite=sim.kite)
    dt, samples = 1.0 / scenario.rate_hz, []
    while True:
        command = autopilot.step(KiteState.from_observation(sim.observation), dt)
        if command.phase != "power":
            break
        o = sim.step(dt, command.inputs)
        assert not (o.crashed or o.failed) and o.time < 60.0
        samples.append((o.tether_force_ground, o.airspeed,
                        math.cos(o.elevation) * math.cos(o.azimuth)))
    tension, airspeed, wind_cosine = np.mean(samples, axis=0)
    assert 1e-3 * tension == pytest.approx(flight["tension_kN"], rel=0.15)
    assert airspeed == pytest.approx(flight["airspeed"], rel=0.15)
    assert wind_cosine == pytest.approx(flight["wind_cosine"], abs=0.05)


def test_the_2017_kite_flies_the_pumping_cycles_on_the_gains_carried_to_it():
    """control/handling.py: the calibrated 2017 AP2 rolls twice as hard per degree of aileron as
    the thesis' kite, and its tail resists α with a third of the thesis kite's C_m,α. At v_ref
    9.0 m/s, on the thesis kite's gains as they are, it crashed at 163 s, in its second cycle
    (as at 9.6; at 9.3 it flew, 85 % of the force-controlled time in its band; measured on the
    thesis' tether and reel-in); on the gains carried to its derivatives it flies its cycles,
    each gaining energy."""
    from kite_sim_ros.sim.runner import run_scenario
    from kite_sim_ros.sim.scenario import load_scenario
    scenario = load_scenario("pumping_cycles", {"environment": {"v_ref": 9.0}})
    s = run_scenario(scenario, out=None, duration=260.0)
    assert not s["crashed"] and s["solver_failures"] == 0 and s["sim_time"] >= 259.9
    cycles = s["pumping_cycles"]
    assert len(cycles) >= 2
    for c in cycles:
        assert c["energy_net"] > 0.0 and c["reel_in_fraction"] < 0.25
        assert c["alpha_mean_reel_out"] < math.radians(9.0)     # below the stall, by far
    # on the flight's speed law the force controllers are in charge only at the limits, 4 s of
    # each 56 s cycle, and after the first (from the launch: 3.4 s) the force leaves the band
    # at a turn's end for 1.3 s of those (the band's fraction, 66 %, is of that short time);
    # the figure-eight return left it for 2-5 s of each cycle's 52 s force-controlled
    for c in cycles[1:]:
        assert c["time_outside_band"] < 2.0
    # the aileron's limit carried too: a turn's bank step no longer rolls the kite faster than
    # its yaw follows (44 deg of sideslip without it; the thesis kite: 12 deg)
    assert max(-s["beta_min_deg"], s["beta_max_deg"]) < 20.0


def _band(phase, scenario="pumping_cycles"):
    """[f_low − 10 %, f_high + 10 %] of a phase, from the scenario's autopilot settings."""
    from kite_sim_ros.sim.scenario import load_scenario
    settings = load_scenario(scenario).autopilot
    w, c = getattr(settings, phase).winch, settings.winch_control
    f_low = w.f_low if w.f_low is not None else c.f_low
    f_high = w.f_high if w.f_high is not None else c.f_high
    return (1.0 - BAND_MARGIN) * f_low, (1.0 + BAND_MARGIN) * f_high


def test_the_tether_force_stays_in_its_band_while_the_force_controllers_are_active():
    """docs/force_band.md: met by the thesis' kite on its own tether and reel-in
    (pumping_cycles_thesis) since the third round (the reel-in reverses the drum on a speed
    while the force is high, and alpha holds f_low itself while the winch is at its limit).
    The calibrated AP2 in FC114's conditions (the flight's speed law, the glide back) has its
    force controllers in charge only at the reel-out's limits, 3.5 s of each 55 s cycle, and
    after the first cycle (from the launch) leaves the band for 1.0 s of those, after the turns
    (down to 333 N; the reel-out's start stays inside, up to 2.74 kN): 69 % of the
    force-controlled time inside, the 98 % of issue 20 not met; the figure-eight return left it
    for 2-5 s of each cycle's 52 s (93 %)."""
    cycles = _flight("pumping_cycles_thesis")["pumping_cycles"]
    assert len(cycles) >= 5
    for c in cycles:
        for phase in CYCLE_PHASES:
            low, high = _band(phase, "pumping_cycles_thesis")
            # the statistics hold each step to the limits in use then (rising to a new phase's
            # at the autopilot's force_limit_rate); the phase's own limits bound them
            assert c[f"time_outside_band_{phase}"] == 0.0, phase
            assert c[f"force_max_active_{phase}"] <= high, phase
            if phase == "reel_in":
                assert c[f"force_min_active_{phase}"] >= low
    for c in _flight("pumping_cycles")["pumping_cycles"][1:]:
        assert c["time_outside_band"] < 2.0


def test_a_recorded_pumping_cycle_is_drawn_and_tabulated_from_its_bag(tmp_path):
    import json
    import subprocess
    import sys
    from kite_sim_ros.sim.runner import run_scenario
    from kite_sim_ros.sim.scenario import load_scenario
    summary = run_scenario(load_scenario("pumping_cycles"), out=tmp_path / "bag", duration=80.0)
    assert len(summary["pumping_cycles"]) == 1
    result = subprocess.run([sys.executable, "-m", "kite_sim_ros.cli.plot", str(tmp_path / "bag"),
                             "--out", str(tmp_path / "plots")], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "plots" / "pumping_cycles.png").read_bytes()[:4] == b"\x89PNG"
    from_bag = json.loads((tmp_path / "plots" / "summary.json").read_text())["pumping_cycles"]
    assert len(from_bag) == 1
    for key, value in summary["pumping_cycles"][0].items():
        assert from_bag[0][key] == pytest.approx(value, rel=1e-9, abs=1e-9, nan_ok=True), key
    assert "time_outside_band_reel_in" in from_bag[0]        # the bag carries the winch mode


def test_stamp_sync_matches_by_stamp_and_drops_what_a_reset_left_pending():
    pytest.importorskip("rclpy")
    from types import SimpleNamespace as M
    from kite_sim_ros.ros.autopilot_node import StampSync

    def msg(sec, tag):
        return M(header=M(stamp=M(sec=sec, nanosec=0)), tag=tag)
    sync = StampSync(("odom", "wind", "winch"))
    assert sync.add("wind", msg(5, "old wind")) is None          # from before a reset
    assert sync.add("odom", msg(1, "odom")) is None              # after it: 5 s is dropped
    assert sync.add("winch", msg(1, "winch")) is None
    step = sync.add("wind", msg(1, "wind"))
    assert {k: v.tag for k, v in step.items()} == {"odom": "odom", "wind": "wind", "winch": "winch"}
    for topic in ("odom", "winch"):
        assert sync.add(topic, msg(5, topic)) is None
    assert sync.add("wind", msg(5, "new wind"))["wind"].tag == "new wind"


def test_the_flights_statistics_stream_one_cycle_at_a_time_and_agree_with_the_whole():
    # kite_run keeps no per-step history (before, ~87 MB per simulated hour): the running
    # statistics hold the cycle under way only, and give the cycles computed from the whole
    from types import SimpleNamespace
    from kite_sim_ros.control.autopilot import AutopilotOutput
    from kite_sim_ros.control.commands import Inputs
    from kite_sim_ros.sim.runner import FlightStatistics
    rng = np.random.default_rng(3)
    pattern = ["power"] * 300 + ["transition"] * 50 + ["reel_in"] * 150
    phases = ["reel_in"] * 40 + pattern * 5 + ["power"] * 10
    rows = []
    first = None
    for k, phase in enumerate(phases):
        o = SimpleNamespace(time=0.02 * k, power=rng.normal(3e3, 1e3), airspeed=rng.uniform(15, 40),
                            angle_of_attack=0.05, sideslip=0.0, tether_force_ground=rng.uniform(300, 2800),
                            tether_length=400.0, reel_out_speed=rng.normal(1, 3), failed=False,
                            crashed=False, crash_particle="", height=rng.uniform(100, 300),
                            quasi_steady_force=rng.uniform(500, 3500),
                            elevation=rng.uniform(0.3, 1.0), azimuth=rng.uniform(-0.6, 0.6),
                            wind=np.array([rng.uniform(5, 15), rng.uniform(-2, 2), 0.0]),
                            solver=SimpleNamespace(failed=False, retries=0, message=""))
        mode = "lower_force" if k % 7 == 0 else "speed"
        command = AutopilotOutput(Inputs(), phase, "to_left", mode, (300.0, 2500.0))
        first = first or o
        rows.append((o, command))
    stats = FlightStatistics(first)
    longest = 0
    for o, command in rows:
        stats.add(o, command)
        longest = max(longest, len(stats.window["times"]))
    whole = cycle_statistics([o.time for o, _ in rows], [c.phase for _, c in rows],
                             [o.power for o, _ in rows], [o.tether_force_ground for o, _ in rows],
                             [o.tether_length for o, _ in rows], [o.reel_out_speed for o, _ in rows],
                             [o.airspeed for o, _ in rows], [c.winch_mode for _, c in rows],
                             [300.0] * len(rows), [2500.0] * len(rows),
                             height=[o.height for o, _ in rows],
                             quasi_steady_force=[o.quasi_steady_force for o, _ in rows],
                             elevation=[o.elevation for o, _ in rows],
                             azimuth=[o.azimuth for o, _ in rows],
                             wind_speed=[math.hypot(*o.wind[:2]) for o, _ in rows])
    assert len(whole) == 5 and "wind_cosine_reel_out" in whole[0] and longest <= len(pattern) + 1
    for streamed, reference in zip(stats.cycles(), whole):
        for key, value in reference.items():
            assert streamed[key] == pytest.approx(value, nan_ok=True), key


@functools.lru_cache(maxsize=None)
def _first_reel_out(*settings, duration=50.0):
    """The first reel-out of pumping_cycles (v_ref 9.3) with `settings` ("KEY=VALUE"), from its
    first turn on: per step whether the pattern turns, the kite's climb rate (m/s), the tether
    force at the ground (N) and the reel-out speed (m/s)."""
    from kite_sim_ros.io.schema import assignments
    from kite_sim_ros.sim.runner import build
    from kite_sim_ros.sim.scenario import load_scenario
    scenario = load_scenario("pumping_cycles", assignments(list(settings)))
    sim, _ = build(scenario)
    autopilot = Autopilot(scenario.autopilot, kite=sim.kite)
    rows = []
    for _ in range(int(duration * 50)):
        state = KiteState.from_observation(sim.observation)
        command = autopilot.step(state, 0.02)
        sim.step(0.02, command.inputs)
        turning = command.pattern_phase.startswith("turn_at")
        if command.phase == "power" and (rows or turning):
            rows.append((turning, state.velocity[2], state.tether_force, state.reel_out_speed))
    assert autopilot.cycles == 0 and not sim.frozen
    turning, climb, force, speed = map(np.array, zip(*rows))
    return {"turning": turning, "climb": climb, "force": force, "speed": speed}


def test_up_loops_climb_in_their_turns_and_down_loops_dive_and_keep_the_tension():
    """Up-loops trade airspeed for height in the turns (FC114 flew them; the model's lose
    10 m/s there, and the force dips to a fifth of the stretch's as they end); down-loops turn
    with gravity and keep the tension (docs/power_curve.md, Up- or down-loops)."""
    up = _first_reel_out("autopilot.power.pattern.turns=up")
    down = _first_reel_out("autopilot.power.pattern.turns=down")
    assert up["climb"][up["turning"]].mean() > 3.0
    assert down["climb"][down["turning"]].mean() < -3.0
    assert down["force"].min() > 1.5 * up["force"].min()      # measured 947 against 352 N


def test_a_drum_held_in_the_turns_leaves_the_kite_the_energy_to_keep_its_tension():
    """turn_law_factor 0: in the turns the speed controller's set point is 0 instead of the law.
    The drum takes T v from the kite while it climbs its up-loop (1.4 kN at 6 m/s, 8 kW, beside
    the 5 kW the climb costs); held, the force after the turns stays far higher."""
    law = _first_reel_out("autopilot.power.pattern.turns=up")
    held = _first_reel_out("autopilot.power.winch.turn_law_factor=0")
    assert held["speed"][held["turning"]].mean() < 0.5 * law["speed"][law["turning"]].mean()
    assert held["force"].min() > 1.5 * law["force"].min()     # measured 731 against 352 N
