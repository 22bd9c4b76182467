"""The winch controller of thesis Appendix G (docs/model.md §6): its settings, the mixer, the PID law's
anti-windup, bumpless switching, limits and the square-root law, on a quasi-steady kite hung on
the real winch machine, and closed loop on the Simulator."""
import dataclasses
import math

import numpy as np
import pytest

from kite_sim_ros.control.mixer import Mixer
from kite_sim_ros.control.tracking_pid import PIDGains, TrackingPID
from kite_sim_ros.control.winch_channels import UpperForceController
from kite_sim_ros.control.commands import Inputs
from kite_sim_ros.control.winch_controller import (THESIS_WINCH_CONTROL, WinchController,
                                                   WinchControlParameters, WinchMode)
from kite_sim_ros.io.schema import ConfigError
from kite_sim_ros.model.atmosphere import Environment
from kite_sim_ros.model.winch import (WinchParameters, brake_engaged, rate_limited_set_speed,
                                      winch_acceleration)
from kite_sim_ros.sim.scenario import load_scenario
from kite_sim_ros.sim.simulator import Simulator

DT = 0.02
PARAMS = THESIS_WINCH_CONTROL          # the thesis' controller: these tests are about its law
WINCH = WinchParameters()


class QuasiSteadyKite:
    """F = c (v_w - v_ro)² on the asynchronous-machine winch, its set point rate limited and
    braked as the Simulator does; the drum integrated in ten substeps per control step."""

    def __init__(self, v_wind=20.0, c=8.0, v_ro=0.0):
        self.v_wind, self.c, self.v_ro = v_wind, c, v_ro
        self.v_set, self.braking, self.packed = v_ro, False, WINCH.packed()

    @property
    def force(self):
        return self.c * (self.v_wind - self.v_ro) ** 2

    def step(self, v_set_wanted, dt=DT):
        self.v_set = rate_limited_set_speed(v_set_wanted, self.v_set, dt, WINCH)
        self.braking = brake_engaged(self.v_set, self.braking, WINCH)
        for _ in range(10):
            self.v_ro += dt / 10 * winch_acceleration(self.v_ro, self.v_set, self.force,
                                                      self.braking, self.packed)


def fly(wc, kite, seconds, **command):
    """Closed loop: rows of (time, force, v_ro, v_set, mode)."""
    rows = []
    for _ in range(int(round(seconds / DT))):
        v_set = wc.step(kite.force, kite.v_ro, **command)
        kite.step(v_set)
        rows.append((wc.time, kite.force, kite.v_ro, v_set, int(wc.mode)))
    return np.array(rows)


# --- the configuration file --------------------------------------------------------------------

def test_the_thesis_values_and_the_shipped_ones_differ_only_in_blend_and_integrals():
    assert (PARAMS.f_low, PARAMS.f_high, PARAMS.t_blend, PARAMS.dt) == (600.0, 2500.0, 3.0, 0.02)
    assert PARAMS.lower_force == PIDGains(p=1.44e-4, i=7.5e-3, d=0.0, n=15.0, k_b=1.0, k_t=8.0)
    assert PARAMS.upper_force == PIDGains(p=2.31e-3, i=1e-3, d=0.0, n=15.0, k_b=1.0, k_t=10.0)
    # the shipped defaults (docs/force_band.md): a blend as short as WinchControllers.jl's and
    # larger force integrals; everything else, the proportional gains included, the thesis'
    params = WinchControlParameters()
    assert params == dataclasses.replace(
        PARAMS, t_blend=params.t_blend,
        lower_force=dataclasses.replace(PARAMS.lower_force, i=params.lower_force.i),
        upper_force=dataclasses.replace(PARAMS.upper_force, i=params.upper_force.i))
    assert 0.1 <= params.t_blend <= 0.25
    assert params.lower_force.i > PARAMS.lower_force.i and params.upper_force.i > PARAMS.upper_force.i


@pytest.mark.parametrize("text, field", [
    ("upper_force: {p: -1.0}\n", "upper_force.p"),
    ("lower_force: {k_tt: 1.0}\n", "lower_force.k_tt"),
    ("t_blend: 0\n", "t_blend"),
    ("f_low: 3000.0\n", "f_high"),
])
def test_a_bad_field_is_refused_naming_file_and_field(tmp_path, text, field):
    path = tmp_path / "wc.yaml"
    path.write_text("autopilot:\n  winch_control:\n" + "".join(f"    {line}\n"
                                                              for line in text.splitlines()))
    with pytest.raises(ConfigError, match=rf"wc.yaml: autopilot.winch_control.{field}:"):
        load_scenario(path)


def test_the_python_api_checks_the_same_bounds():
    from kite_sim_ros.model.fields import SettingError
    with pytest.raises(SettingError, match="t_blend: must be > 0.0"):
        WinchControlParameters(t_blend=0.0)
    with pytest.raises(SettingError, match=r"f_high: must be > f_low \(3000.0\)"):
        WinchControlParameters(f_low=3000.0)
    with pytest.raises(SettingError, match="p: must be >= 0.0"):
        PIDGains(p=-1.0)


# --- the mixer ---------------------------------------------------------------------------------

def test_the_mixer_blends_over_t_blend_with_weights_summing_to_one():
    mixer = Mixer(3, t_blend=1.0, dt=DT)
    history = []
    for k in range(80):
        history.append(mixer.weights())
        mixer.update(2 if k < 60 else 1)          # fade to C, then hand over from C to B
    w = np.array(history)
    assert np.allclose(w.sum(axis=1), 1.0) and w.min() >= 0.0 and w.max() <= 1.0
    assert w[25, 2] == pytest.approx(0.5) and w[25, 0] == pytest.approx(0.5)   # half way at t_blend/2
    assert w[50, 2] == pytest.approx(1.0) and np.all(np.diff(w[:51, 2]) > 0)  # full at t_blend
    assert w[70, 1] == pytest.approx(0.2) and w[70, 2] == pytest.approx(0.8)  # C → B directly
    assert mixer.calc_output(1.0, 2.0, 3.0) == mixer.calc_output(1.0, 2.0, 3.0)
    assert mixer.calc_output(1.0, 2.0, 3.0) == pytest.approx(w[-1] @ [1.0, 2.0, 3.0] + 0.02 * 1.0,
                                                             abs=0.05)


# --- anti-windup -------------------------------------------------------------------------------

def held_at_the_limit_then_released(k_b, hold):
    """An upper force controller on F = 2 (v_w - v)²: `hold` seconds at v_w 40 m/s, where even
    the largest reel-out speed cannot bring F down to 1500 N, then 30 s at v_w 30 m/s. The
    force and reel-out speed after the release."""
    gains = dataclasses.replace(PARAMS.upper_force, k_b=k_b)
    ufc = UpperForceController(gains, PARAMS.v_ri_max, PARAMS.v_ro_max, 1e3, DT)
    v, n_hold, after = 0.0, int(hold / DT), []
    for k in range(n_hold + 1500):
        force = 2.0 * ((40.0 if k < n_hold else 30.0) - v) ** 2
        v = ufc.calc_output(force, v, 1500.0, 0.0, v)
        ufc.update(force, v, 1500.0, 0.0, v)
        if k >= n_hold:
            after.append((force, v))
    return np.array(after).T


def test_back_calculation_stops_the_windup_and_the_release_is_prompt():
    # the slow thesis I gain needs ~4.5 s to reach the 8 m/s limit; then it holds 5.5 or 25.5 s
    short, long = (held_at_the_limit_then_released(1.0, hold) for hold in (10.0, 30.0))
    # the integrator stopped growing at the limit: how long it was held makes no difference
    assert np.abs(short[0] - long[0]).max() < 1.0
    assert long[1][0] < PARAMS.v_ro_max                      # it leaves the limit at once
    assert long[0].max() <= 1500.0 * 1.01                    # and recovers without overshoot
    assert long[0][-1] == pytest.approx(1500.0, rel=0.03)
    # without back-calculation the integrator winds up for as long as the limit holds
    short_free, long_free = (held_at_the_limit_then_released(0.0, hold) for hold in (10.0, 30.0))
    assert np.abs(short_free[0] - long_free[0]).max() > 300.0
    assert np.count_nonzero(long_free[1] >= PARAMS.v_ro_max) * DT > 15.0


# --- the composite: law, switching, limits -----------------------------------------------------

def test_at_steady_state_the_speed_follows_the_square_root_law():
    wc, kite = WinchController(), QuasiSteadyKite(v_wind=15.0, c=8.0)
    run = fly(wc, kite, 20.0)
    force, v_ro, v_set = run[-1, 1:4]
    assert np.all(run[:, 4] == WinchMode.SPEED)
    assert v_ro == pytest.approx(0.06 * math.sqrt(force), rel=1e-3)
    # the speed controller makes up for the machine's slip: pulled by the tether it runs as a
    # generator, faster than its synchronous speed, so the set point lags the drum
    assert v_ro - v_set > 0.01 and PARAMS.f_low < force < PARAMS.f_high


def test_the_upper_force_controller_holds_f_high_when_the_kite_pulls_hard():
    wc, kite = WinchController(), QuasiSteadyKite(v_wind=22.0, c=8.0)
    run = fly(wc, kite, 30.0)
    assert run[-1, 4] == WinchMode.UPPER_FORCE
    assert run[-1, 1] == pytest.approx(PARAMS.f_high, rel=0.01)
    assert run[-1, 2] > 0.06 * math.sqrt(PARAMS.f_high)     # faster than the law would reel out


def test_the_lower_force_controller_reels_in_at_a_raised_f_low():
    wc, kite = WinchController(), QuasiSteadyKite(v_wind=8.0, c=8.0)
    run = fly(wc, kite, 30.0, f_low=700.0)
    assert run[-1, 4] == WinchMode.LOWER_FORCE
    assert run[-1, 1] == pytest.approx(700.0, rel=0.01)
    assert run[-1, 2] < -1.0                                 # it reels in to keep the force up


def test_the_active_controller_changes_without_a_jump_in_v_set():
    # wind rising and falling through both limits; a short blend so the mixer hides nothing
    params = dataclasses.replace(PARAMS, t_blend=0.1)
    wc, kite = WinchController(params), QuasiSteadyKite(v_wind=15.0, c=8.0)
    channel = {WinchMode.SPEED: wc.speed, WinchMode.LOWER_FORCE: wc.lower,
               WinchMode.UPPER_FORCE: wc.upper}
    v_set, modes, gaps = [], [], []
    for k in range(3000):
        kite.v_wind = 17.0 + 10.0 * math.sin(2 * math.pi * k * DT / 30.0)
        before, mode_before = wc.v_set, wc.mode
        v_set.append(wc.step(kite.force, kite.v_ro))
        modes.append(wc.mode)
        if wc.mode != mode_before:           # the channel taking charge starts at the mix,
            gaps.append(abs(channel[wc.mode].state.pid.output - before))
        kite.step(v_set[-1])
    assert {WinchMode.LOWER_FORCE, WinchMode.SPEED, WinchMode.UPPER_FORCE} <= set(modes)
    # off by no more than its proportional part, which the rate limit caps at one step
    assert len(gaps) >= 4 and max(gaps) <= PARAMS.max_acceleration * DT + 1e-12
    assert np.abs(np.diff(v_set)).max() <= PARAMS.max_acceleration * DT + 1e-12


def test_channels_out_of_charge_track_the_mixed_output():
    wc, kite = WinchController(), QuasiSteadyKite(v_wind=15.0, c=8.0)
    fly(wc, kite, 5.0)
    for block in (wc.lower, wc.upper):
        assert not block.active
        assert block.state.pid.output == pytest.approx(wc.v_set, abs=0.02)


def test_the_set_point_stays_within_its_limits():
    wc = WinchController()
    out = [wc.step(1e6, 0.0) for _ in range(500)]            # a huge force: reel out flat out
    assert max(out) == pytest.approx(PARAMS.v_ro_max)
    assert np.abs(np.diff(out)).max() <= PARAMS.max_acceleration * DT + 1e-12
    wc = WinchController()
    out = [wc.step(0.0, 0.0) for _ in range(1000)]           # no force at all: reel in
    assert min(out) == pytest.approx(-PARAMS.v_ri_max)


def test_a_speed_set_point_is_tracked_with_the_force_controllers_off():
    wc, kite = WinchController(), QuasiSteadyKite(v_wind=22.0, c=8.0)
    run = fly(wc, kite, 20.0, v_set_pc=1.0)
    assert np.all(run[:, 4] == WinchMode.SPEED) and kite.force > PARAMS.f_high
    assert run[-1, 2] == pytest.approx(1.0, abs=0.01)


@pytest.mark.parametrize("v_wind,mode,force,v_ro", [
    (15.0, WinchMode.SPEED, None, -2.0),                  # 2.3 kN at -2 m/s: the given speed
    (20.0, WinchMode.UPPER_FORCE, PARAMS.f_high, None),   # 3.9 kN at -2 m/s: reel out to f_high
    (3.0, WinchMode.LOWER_FORCE, None, None),             # 200 N: reel in as fast as it may
])
def test_a_given_speed_replaces_the_law_and_the_force_controllers_still_hold_the_limits(
        v_wind, mode, force, v_ro):
    wc, kite = WinchController(), QuasiSteadyKite(v_wind=v_wind, c=8.0)
    run = fly(wc, kite, 30.0, v_set_in=-2.0)
    assert run[-1, 4] == mode
    if force is not None:
        assert run[-1, 1] == pytest.approx(force, rel=0.01)
    if v_ro is not None:
        assert run[-1, 2] == pytest.approx(v_ro, abs=0.02)
    # only the lower force controller wants more reel-in than the winch gives (600 N would
    # take 5.7 m/s here): the set point sits at the limit, and that is reported
    assert wc.at_reel_in_limit == (mode == WinchMode.LOWER_FORCE)
    if mode == WinchMode.LOWER_FORCE:
        assert run[-1, 3] == pytest.approx(-PARAMS.v_ri_max, abs=1e-3) and run[-1, 1] < PARAMS.f_low


def test_no_reeling_in_for_f_low_during_the_startup_time():
    wc = WinchController()
    modes = []
    for _ in range(20):
        wc.step(0.0, 0.0)
        modes.append(wc.mode)
    n_startup = int(round(PARAMS.t_startup / DT))
    assert set(modes[:n_startup]) == {WinchMode.SPEED}
    assert modes[n_startup + 1] == WinchMode.LOWER_FORCE


def test_calc_output_is_pure_and_update_commits_the_same_step():
    wc, kite = WinchController(), QuasiSteadyKite(v_wind=22.0, c=8.0)
    fly(wc, kite, 3.0)
    before = (wc.time, wc.v_set, wc.weights(), wc.upper.state, wc.speed.state)
    first = wc.calc_output(2600.0, 2.0)
    assert wc.calc_output(2600.0, 2.0) == first
    assert (wc.time, wc.v_set, wc.weights(), wc.upper.state, wc.speed.state) == before
    assert wc.step(2600.0, 2.0) == first and wc.time == pytest.approx(before[0] + DT)


def test_the_derivative_filter_is_a_lagged_derivative():
    # D·N·s/(s + N): a force ramp of 1000 N/s gives D·1000 once the filter has settled
    pid = TrackingPID(PIDGains(d=1e-4, n=15.0, k_b=0.0), -10.0, 10.0, 1e3, DT)
    state, out = pid.engaged_state(0.0), []
    for k in range(100):
        o, state = pid.step(state, 1000.0 * k * DT)
        out.append(o)
    assert out[-1] == pytest.approx(1e-4 * 1000.0, rel=0.02)
    assert out[3] < 0.7 * out[-1]                            # and it rises with the lag 1/N


# --- closed loop on the Simulator --------------------------------------------------------------

def fly_on_the_simulator(environment, seconds, **command):
    """The AP2 on 150 m of tether, unsteered, the WinchController choosing v_set at 50 Hz."""
    sim, wc = Simulator("ap2_thesis", environment=environment), WinchController()
    o, rows = sim.observation, []
    for _ in range(int(round(seconds / DT))):
        v_set = wc.step(o.tether_force_ground, o.reel_out_speed, **command)
        o = sim.step(DT, Inputs(winch_speed=v_set))
        rows.append((o.time, o.tether_force_ground, o.reel_out_speed, int(wc.mode)))
    return np.array(rows)


def test_on_the_simulator_the_upper_force_controller_holds_its_limit():
    # thesis case 1: the unsteered AP2 would pull 0.8-6 kN on a braked winch, and ~1960 N on
    # the square-root law; an upper limit of 1800 N is then held by reeling out at ~5 m/s
    run = fly_on_the_simulator(Environment(v_ref=35.0, z_ref=6.0), 30.0, f_high=1800.0)
    late = run[-500:]
    assert np.all(late[:, 3] == WinchMode.UPPER_FORCE)
    assert late[:, 1].mean() == pytest.approx(1800.0, rel=0.05)
    assert late[:, 1].std() < 0.02 * 1800.0                  # held steadily, not oscillating
    assert late[:, 2].mean() > 0.06 * math.sqrt(1800.0)      # faster than the law alone
