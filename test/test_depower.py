"""Depower in strong wind (control/depower.py): learnt on the stretches while the winch is at its
reel-out limit above f_high, held through the turns, given back where a stretch pulls well below
f_high; the reel-out's α set point lowered by it; and, flown at v_ref 13 m/s, the force band of
the reel-out it exists for."""
import pytest

from kite_sim_ros.control.autopilot import Autopilot, AutopilotSettings
from kite_sim_ros.control.depower import DepowerSettings, next_depower
from kite_sim_ros.control.winch_controller import WinchControlParameters, WinchController

ON = DepowerSettings(enabled=True)
F_HIGH, DT = 2500.0, 0.02


def run(steps, depower=0.0, settings=ON, **kwargs):
    for _ in range(steps):
        depower = next_depower(settings, depower, f_high=F_HIGH, dt=DT, **kwargs)
    return depower


def test_the_depower_grows_only_on_a_stretch_with_the_winch_at_its_limit_above_f_high():
    pulled = dict(stretch=True, at_reel_out_limit=True, force=1.1 * F_HIGH)
    assert run(100, **pulled) == pytest.approx(100 * DT * ON.rate_deg_s)
    # the winch still has room, or the force is within its limit: nothing to learn
    assert run(100, 1.0, **{**pulled, "at_reel_out_limit": False}) == 1.0
    assert run(100, 1.0, **{**pulled, "force": 0.9 * F_HIGH}) == 1.0
    # in a turn it holds, whatever the force does there (it dips, and the drum slows)
    for force in (0.3 * F_HIGH, 1.2 * F_HIGH):
        assert run(100, 1.0, stretch=False, at_reel_out_limit=False, force=force) == 1.0
    assert run(10_000, **pulled) == ON.max_deg
    assert run(100, settings=DepowerSettings(), **pulled) == 0.0


def test_the_depower_comes_back_where_a_stretch_pulls_well_below_f_high():
    below = dict(stretch=True, at_reel_out_limit=False, force=0.7 * F_HIGH)
    assert run(100, 3.0, **below) == pytest.approx(3.0 - 100 * DT * ON.recovery_deg_s)
    assert run(10_000, 3.0, **below) == 0.0
    # the drum speeding up after a turn with the force already near f_high: not a reason
    assert run(100, 3.0, **{**below, "force": 0.95 * F_HIGH}) == 3.0


def test_the_winch_controller_knows_when_it_reels_out_at_its_limit():
    params = WinchControlParameters()
    controller = WinchController(params)
    controller.reset(params.v_ro_max)
    assert controller.at_reel_out_limit and not controller.at_reel_in_limit
    controller.reset(0.9 * params.v_ro_max)
    assert not controller.at_reel_out_limit


def test_the_reel_outs_alpha_set_point_is_lowered_by_the_depower_down_to_alpha_min():
    from test_autopilot import state_at

    def alpha_set(phase, depower):
        """The α (deg) the autopilot sets in a phase at a force inside its limits."""
        settings = AutopilotSettings(start=phase)
        ap = Autopilot(settings, kite=None)
        ap.depower = depower
        force = 2000.0 if phase == "power" else settings.reel_in.winch.f_low
        return ap.advance(state_at(force=force), 0.02).alpha_next[2]

    p = AutopilotSettings().power
    assert alpha_set("power", 0.0) == p.alpha_deg
    assert alpha_set("power", 2.5) == p.alpha_deg - 2.5
    assert alpha_set("power", ON.max_deg) == p.alpha_min_deg
    # the phases that do not depower keep their α
    assert alpha_set("park", 2.5) == AutopilotSettings().park.alpha_deg


@pytest.fixture(scope="module")
def strong_wind():
    """The pumping cycles at v_ref 13 m/s (17.9 m/s at height), with and without the depower."""
    from kite_sim_ros.sim.runner import run_scenario
    from kite_sim_ros.sim.scenario import load_scenario
    flights = {}
    for enabled in (False, True):
        scenario = load_scenario("pumping_cycles", {"environment": {"v_ref": 13.0},
                                                    "autopilot": {"power": {"depower": {
                                                        "enabled": enabled}}}})
        flights[enabled] = run_scenario(scenario, out=None)
    return flights


def test_in_strong_wind_the_depower_keeps_the_reel_out_nearer_its_force_band(strong_wind):
    """docs/power_curve.md, Depower in strong wind: at the winch's 8 m/s only the kite can shed
    force. Without the depower each cycle's reel-out left its band for 10.6-11.0 s at v_ref 13;
    with it, learnt over the first two cycles, 4.3-7.6 s from the third on (650 s each), at
    about 5 % of the cycle power. Asserted: a quarter less time outside, a lower mean force."""
    learnt = {enabled: s["pumping_cycles"][2:] for enabled, s in strong_wind.items()}
    for s in strong_wind.values():
        assert not s["crashed"] and len(s["pumping_cycles"]) >= 6
        assert all(c["energy_net"] > 0.0 for c in s["pumping_cycles"])

    def mean(enabled, key):
        return sum(c[key] for c in learnt[enabled]) / len(learnt[enabled])
    assert mean(True, "time_outside_band_power") < 0.75 * mean(False, "time_outside_band_power")
    assert mean(True, "force_mean_reel_out") < mean(False, "force_mean_reel_out")
