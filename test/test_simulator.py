"""The Simulator against physics (issue 4 acceptance): free fall and energy, symmetry, control
and stability signs, glide ratio = L/D, rigidity under load, winch tracking, bad input."""
import dataclasses
import logging
import math

import numpy as np
import pytest

from kite_sim_ros.io.kite_files import load_kite
from kite_sim_ros.io.schema import ConfigError
from kite_sim_ros.model.atmosphere import Environment
from kite_sim_ros.model.dynamics import N_KITE
from kite_sim_ros.sim.initial_state import InitialState
from kite_sim_ros.control.commands import Inputs
from kite_sim_ros.sim.simulator import Simulator
from kite_sim_ros.sim.solvers import SOLVERS, SolverSettings

DT = 0.02
STILL_AIR = Environment(v_ref=0.0, profile="uniform")
CASE_1 = Environment(v_ref=35.0, z_ref=6.0)            # thesis §7.1 case 1


def run(sim, seconds, inputs=Inputs()):
    return [sim.step(DT, inputs) for _ in range(int(round(seconds / DT)))]


def energy(sim, obs):
    """Kinetic + potential + link strain energy of the kite particles."""
    m = sim.particles.masses
    kinetic = 0.5 * np.sum(m * np.sum(obs.particle_velocities**2, axis=1))
    potential = np.sum(m * 9.81 * obs.kite_positions[:, 2])
    p, links = obs.kite_positions, sim.particles.links
    stretch = np.linalg.norm(p[links[:, 0]] - p[links[:, 1]], axis=1) - sim.particles.rest_lengths
    return kinetic + potential + 0.5 * sim.model.link_stiffness * np.sum(stretch**2)


TRIM_AIRSPEED = {"ap2_thesis": 22.0, "sgs136": 25.0}


def trimmed_glider(kite="ap2_thesis", airspeed=None, environment=STILL_AIR):
    """A simulator starting in a steady glide, and the elevator that holds it."""
    sim = Simulator(kite, environment=environment, tether=None,
                    initial=InitialState(position=(0.0, 0.0, 500.0),
                                         trim_airspeed=airspeed or TRIM_AIRSPEED[kite]))
    return sim, sim.trim_elevator


# --- conservation ------------------------------------------------------------------------------

def test_in_a_vacuum_without_damping_the_kite_falls_at_g_and_keeps_its_energy():
    sim = Simulator("ap2_thesis", environment=Environment(rho_0=0.0), tether=None,
                    initial=InitialState(position=(0.0, 0.0, 1000.0), attitude_deg=(20.0, 10.0, 0.0),
                                         velocity=(5.0, -3.0, 2.0)),
                    link_damping=0.0, solver=SolverSettings(rtol=1e-8, atol_position=1e-8,
                                                            atol_velocity=1e-8))
    start = sim.observation
    e0 = energy(sim, start)
    history = run(sim, 10.0, Inputs(winch_speed=0.0))
    end = history[-1]
    t = end.time
    assert t == pytest.approx(10.0)
    cg0 = sim.particles.masses @ start.kite_positions / sim.particles.masses.sum()
    cg = sim.particles.masses @ end.kite_positions / sim.particles.masses.sum()
    expected = cg0 + np.array([5.0, -3.0, 2.0]) * t + np.array([0, 0, -0.5 * 9.81 * t * t])
    np.testing.assert_allclose(cg, expected, atol=1e-4)
    kinetic = 0.5 * sim.particles.masses.sum() * np.sum(end.velocity**2)
    drift = max(abs(energy(sim, o) - e0) for o in history[::25])
    assert drift < 1e-3 * kinetic


# --- symmetry ----------------------------------------------------------------------------------

def test_symmetric_start_and_wind_stay_symmetric():
    sim = Simulator("ap2_thesis")
    history = run(sim, 5.0)
    scale = max(np.abs(o.particle_positions).max() for o in history)
    on_plane = [i for i in range(sim.n_particles) if i - (sim.n_particles - N_KITE) not in (2, 3)]
    lateral = max(np.abs(o.particle_positions[on_plane, 1]).max() for o in history)
    mirror = max(abs(o.kite_positions[2, 1] + o.kite_positions[3, 1]) for o in history)
    assert lateral < 1e-6 * scale and mirror < 1e-6 * scale
    roll = max(abs(o.euler[0]) for o in history)
    yaw = max(abs(abs(o.euler[2]) - math.pi) for o in history)
    assert roll < 1e-6 and yaw < 1e-6
    assert all(abs(o.body_rates[0]) < 1e-6 and abs(o.body_rates[2]) < 1e-6 for o in history)


# --- signs -------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def glider():
    return trimmed_glider()


def response(glider, seconds, initial=None, **deflection):
    sim, elevator = glider
    sim = Simulator(sim.kite, environment=sim.environment, tether=None, initial=initial or sim.initial)
    deflection["elevator"] = elevator + deflection.get("elevator", 0.0)
    return run(sim, seconds, Inputs(**deflection))


def test_the_trimmed_glider_is_steady(glider):
    history = response(glider, 2.0)
    assert max(np.abs(o.body_rates).max() for o in history) < 1e-3
    assert np.ptp([o.airspeed for o in history]) < 0.05


def test_a_glide_slower_than_any_lift_can_carry_is_refused_in_one_line():
    # at 3 m/s the AP2's wing (about 3 m², C_L below 2) lifts under 35 N of its 330 N weight: no
    # steady glide exists; the root finder's balances on its back or flying backwards are not one
    from kite_sim_ros.sim.initial_state import InitialStateError
    with pytest.raises(InitialStateError, match="no steady glide at 3 m/s airspeed"):
        trimmed_glider(airspeed=3.0)


@pytest.mark.parametrize("surface,rate,name", [("aileron", 0, "roll"), ("elevator", 1, "pitch"),
                                               ("rudder", 2, "yaw")])
def test_positive_deflections_give_negative_rates(glider, surface, rate, name):
    # Table 5.7: +aileron rolls left, +elevator pitches nose down, +rudder yaws nose left.
    history = response(glider, 0.3, **{surface: math.radians(5.0)})
    assert history[-1].body_rates[rate] < -0.02, name
    opposite = response(glider, 0.3, **{surface: math.radians(-5.0)})
    assert opposite[-1].body_rates[rate] > 0.02, name


@pytest.mark.parametrize("pitch_deg", [5.0, -15.0])
def test_positive_angle_of_attack_lifts_upward(pitch_deg):
    # at rest, facing a level 20 m/s wind: the angle of attack is the pitch
    sim = Simulator("ap2_thesis", environment=Environment(v_ref=20.0, profile="uniform"),
                    tether=None,
                    initial=InitialState(position=(0.0, 0.0, 100.0), pitch_deg=pitch_deg))
    o = sim.observation
    assert o.angle_of_attack == pytest.approx(math.radians(pitch_deg), abs=1e-9)
    wing = o.surfaces[0]
    # the wing (4° incidence, zero lift near -4°) lifts at +5°, pushes down at -15°
    assert (wing.cl > 0) == (pitch_deg > 0)
    assert (o.aero_force[2] > 0) == (pitch_deg > 0)
    assert o.aero_force[0] > 0                                # drag is downwind


def test_a_slower_glide_flies_at_more_lift_held_by_up_elevator(glider):
    sim, elevator = glider
    slow, slow_elevator = trimmed_glider(airspeed=18.0)
    assert slow.observation.angle_of_attack > sim.observation.angle_of_attack
    assert slow.observation.lift_coefficient > sim.observation.lift_coefficient
    assert slow_elevator < elevator                           # trailing edge further up


def test_sideslip_is_turned_back_by_the_fin(glider):
    # the nose 5° left of the flight path: air from the right, β > 0; the fin yaws it right
    start = glider[0].start
    initial = dataclasses.replace(start, attitude_deg=(0.0, start.pitch_deg, -5.0))
    history = response(glider, 4.0, initial=initial)
    first = Simulator(glider[0].kite, environment=STILL_AIR, tether=None, initial=initial).observation
    assert first.sideslip > math.radians(4.0)
    assert history[5].body_rates[2] > 0.01                   # yaw rate to the right
    # a damped (Dutch-roll) oscillation: the last second's swing is a fraction of the start
    assert max(abs(o.sideslip) for o in history[-50:]) < 0.25 * first.sideslip


def test_a_pitch_disturbance_decays(glider):
    initial = dataclasses.replace(glider[0].start, pitch_deg=glider[0].start.pitch_deg + 3.0)
    trim_alpha = glider[0].observation.angle_of_attack
    history = response(glider, 3.0, initial=initial)
    early = max(abs(o.angle_of_attack - trim_alpha) for o in history[:25])
    late = max(abs(o.angle_of_attack - trim_alpha) for o in history[-25:])
    assert early > math.radians(2.0) and late < 0.3 * early


# --- glide -------------------------------------------------------------------------------------

@pytest.mark.parametrize("kite", ["ap2_thesis", "sgs136"])
def test_steady_glide_ratio_equals_lift_to_drag(kite):
    sim, elevator = trimmed_glider(kite, environment=Environment(v_ref=6.92, profile="uniform"))
    history = run(sim, 4.0, Inputs(elevator=elevator))
    o = history[-1]
    air = o.velocity - o.wind
    glide_ratio = math.hypot(air[0], air[1]) / -air[2]
    assert glide_ratio == pytest.approx(o.lift_to_drag, rel=0.03)
    assert glide_ratio > 10


# --- rigidity, tethered case 1 ------------------------------------------------------------------

@pytest.fixture(scope="module")
def case_1():
    sim = Simulator("ap2_thesis", environment=CASE_1)
    return sim, [sim.observation] + run(sim, 60.0)


def test_case_1_runs_a_minute_without_an_unrecovered_solver_failure(case_1):
    _, history = case_1
    assert not any(o.solver.failed for o in history)
    assert not any(o.crashed for o in history)
    assert history[-1].time == pytest.approx(60.0)


def test_case_1_the_kite_stays_rigid(case_1):
    sim, history = case_1
    first = history[0].mass_properties
    loaded = [o for o in history if o.time <= 30.0]
    weight = sim.particles.masses.sum() * 9.81
    assert max(o.lift for o in loaded) > 15 * weight           # the thesis saw up to 18x
    for name in ("Ixx", "Iyy", "Izz"):
        change = max(abs(o.mass_properties[name] / first[name] - 1) for o in loaded)
        assert change < 1e-3, name                             # thesis: < 0.05 %
    shift = np.array([o.mass_properties["cg"] - first["cg"] for o in loaded])
    assert np.abs(shift[:, 0]).max() < 1e-3                    # thesis: x_cg <= 0.4 mm
    assert np.abs(shift[:, 1]).max() < 1e-6
    # m0..m4 are coplanar, so only the slanted links to the fin particle carry loads normal to
    # that plane: the cg sags elastically, in proportion to the lift, by millimetres
    lift = np.array([o.lift for o in loaded])
    slope, _ = np.polyfit(lift, shift[:, 2], 1)
    assert np.corrcoef(lift, shift[:, 2])[0, 1] < -0.99
    assert 0.0 < -slope < 2e-6                                 # less than 2 mm per kN of lift


# --- winch -------------------------------------------------------------------------------------

def test_the_observed_mass_properties_are_those_of_the_particles_where_they_flew(case_1):
    # the compiled per-step eq 5.3 (observables.body_mass_properties) against the fit's numpy
    # one (mass.particle_mass_properties) of the same particles in the same body frame: a loaded
    # kite, deformed and turned, not the design positions where the two agree by construction
    from kite_sim_ros.model.mass import INERTIA_NAMES, particle_mass_properties
    sim, history = case_1
    o = max(history, key=lambda o: o.lift)
    body = (o.kite_positions - o.position) @ o.attitude
    total, inertia, cg = particle_mass_properties(sim.particles.masses, body)
    scale = np.abs(inertia[:3]).max()
    assert o.mass_properties["mass"] == pytest.approx(total, rel=1e-14)
    for name, value in zip(INERTIA_NAMES, inertia):
        assert abs(o.mass_properties[name] - value) < 1e-12 * scale, name
    np.testing.assert_allclose(o.mass_properties["cg"], cg, rtol=0, atol=1e-12)
    assert np.allclose(o.cg_position, o.position + o.attitude @ cg, rtol=0, atol=1e-9)


def test_a_reel_out_speed_set_point_is_tracked():
    sim = Simulator("ap2_thesis", environment=CASE_1)
    history = run(sim, 6.0, Inputs(winch_speed=4.0))
    steady = history[-25:]
    force = np.mean([o.tether_force_ground for o in steady])
    speed = np.mean([o.reel_out_speed for o in steady])
    assert force > 500.0
    assert speed == pytest.approx(4.0, rel=0.02)
    assert speed > 4.0                     # the tether drags the drum past synchronous speed
    assert np.mean([o.power for o in steady]) > 0


def test_braked_winch_holds_the_tether():
    sim = Simulator("ap2_thesis", environment=CASE_1)
    history = run(sim, 3.0, Inputs(winch_speed=0.0))
    assert all(o.braking for o in history)
    assert abs(history[-1].tether_length - 150.0) < 0.05


def test_a_reel_in_command_beyond_the_drives_range_reels_in_at_its_limit():
    # unbounded, -50 m/s put the machine deep into field weakening, its torque collapsed and the
    # tether paid out at +20 m/s; clamped to the drive's 8 m/s it reels in
    sim = Simulator("ap2_thesis", environment=Environment(v_ref=8.9))
    history = run(sim, 6.0, Inputs(winch_speed=-50.0))
    assert all(o.reel_out_speed <= 1e-3 for o in history)
    assert history[-1].winch_set_speed == -sim.winch.max_reel_in_speed
    assert history[-1].reel_out_speed == pytest.approx(-sim.winch.max_reel_in_speed, rel=0.05)
    assert all(o.inputs_clamped == 1 for o in history)


def test_an_unreachable_force_winds_up_nothing():
    # 3 s of a force no winch holds, then 500 N: the force mode's integral did not wind up
    # (unbounded, it paid the tether out at 20 m/s for 15 s); the set point stays in range
    sim = Simulator("ap2_thesis", environment=CASE_1)
    wound = run(sim, 3.0, Inputs(winch_speed=None, winch_force=1e308))
    assert max(o.winch_set_speed for o in wound) <= sim.winch.max_reel_out_speed
    after = run(sim, 5.0, Inputs(winch_speed=None, winch_force=500.0))
    assert all(-sim.winch.max_reel_in_speed <= o.winch_set_speed <= sim.winch.max_reel_out_speed
               for o in after)
    # the PI now works from zero integral: the set point is its proportional part at most
    assert abs(sim.force_pi.integral) * sim.winch.force_ki < sim.winch.max_reel_out_speed


# --- ground and bad input ------------------------------------------------------------------------

def test_reaching_the_ground_is_a_crash_and_freezes_the_state():
    sim = Simulator("ap2_thesis", environment=Environment(rho_0=0.0), tether=None,
                    initial=InitialState(position=(0.0, 0.0, 2.0)))
    history = run(sim, 1.0)
    crashed = [o for o in history if o.crashed]
    assert crashed and crashed[0].crash_particle
    assert crashed[-1].time == crashed[0].time
    sim.reset()
    assert not sim.observation.crashed and sim.observation.height == pytest.approx(2.0, abs=0.5)


def test_bad_input_raises_and_the_simulator_stays_usable():
    sim = Simulator("ap2_thesis", environment=CASE_1)
    with pytest.raises(ValueError, match="aileron"):
        sim.step(DT, Inputs(aileron=math.nan))
    with pytest.raises(ValueError, match="dt"):
        sim.step(-0.02)
    with pytest.raises(ValueError, match="winch"):
        sim.step(DT, Inputs(winch_speed=None, winch_force=None))
    with pytest.raises(ValueError, match="winch"):
        sim.step(DT, Inputs(winch_speed=math.inf))
    o = sim.step(DT)
    assert o.time == pytest.approx(DT) and not o.solver.failed


def test_a_deflection_beyond_the_limit_is_clamped_and_counted():
    sim = Simulator("ap2_thesis", environment=CASE_1)
    o = sim.step(DT, Inputs(aileron=1.0, elevator=-0.1))
    assert o.deflections[0] == pytest.approx(math.radians(30.0))
    assert o.deflections[1] == pytest.approx(-0.1) and o.inputs_clamped == 1


def test_a_kite_without_tables_is_refused():
    kite = load_kite("ap2_thesis")
    bare = dataclasses.replace(kite, ht=dataclasses.replace(kite.ht, aero_table=None))
    with pytest.raises(ConfigError, match="ht.aero_table"):
        Simulator(bare)


def test_a_tether_force_set_point_is_held_by_reeling():
    sim = Simulator("ap2_thesis", environment=CASE_1)
    history = run(sim, 20.0, Inputs(winch_speed=None, winch_force=1500.0))
    late = history[-500:]
    force = np.array([o.tether_force_ground for o in late])
    braked = Simulator("ap2_thesis", environment=CASE_1)
    held = np.array([o.tether_force_ground for o in run(braked, 20.0)[-500:]])
    # the kite swings freely and the set point may change by only 4 m/s² a second, so the
    # force swings too; on average it sits at the set point, far below the braked winch's
    assert force.mean() == pytest.approx(1500.0, rel=0.10)
    assert held.mean() > 1.3 * force.mean()
    assert np.mean([o.reel_out_speed for o in late]) > 2.0       # it reels out to shed force


def test_every_solver_flies_the_same_trajectory():
    runs = {}
    for name in SOLVERS:
        sim = Simulator("ap2_thesis", environment=CASE_1, solver=SolverSettings(name=name))
        assert type(sim.stepper).__name__ == {"radau_iia": "RadauStepper"}.get(name, "AssimuloStepper")
        runs[name] = run(sim, 2.0)[-1]
    a, b, c = runs["radau5dae"], runs["radau5ode"], runs["radau_iia"]
    # integrations of the same equations at rtol 1e-3 (Table 5.9) agree to a few cm after 2 s,
    # and radau_iia at rtol 1e-7 is the more accurate of any pair
    for other in (b, c):
        assert np.linalg.norm(a.position - other.position) < 0.05
        assert a.tether_force_ground == pytest.approx(other.tether_force_ground, rel=0.02)


@pytest.mark.parametrize("name", SOLVERS)
def test_a_persistent_solver_failure_is_reported_not_raised(name):
    # the recovery of the Stepper base class, for each solver behind it
    sim = Simulator("ap2_thesis", environment=CASE_1, solver=SolverSettings(name=name, maxsteps=1,
                                                                     max_retries=2))
    before = sim.observation
    o = sim.step(DT)
    assert o.solver.failed and o.solver.retries == 2 and o.solver.message
    assert o.time == before.time
    np.testing.assert_array_equal(o.particle_positions, before.particle_positions)


# --- actuators (issue 7): a lag, then a slew-rate limit --------------------------------------------

def test_the_actuator_lag_is_exactly_first_order_below_the_rate_limit():
    from kite_sim_ros.model.actuator import actuator_step
    tau, command, d = 0.05, 0.01, 0.0          # small: the rate limit never binds
    for k in range(1, 20):
        d = actuator_step(d, command, DT, rate_limit=10.0, time_constant=tau)
        assert d == pytest.approx(command * (1.0 - math.exp(-k * DT / tau)), rel=1e-12)


def test_the_actuator_rate_limit_binds_on_a_large_step_and_the_command_is_reached():
    from kite_sim_ros.model.actuator import actuator_step
    rate, d, history = math.radians(200.0), 0.0, []
    for _ in range(50):
        d = actuator_step(d, 0.5, DT, rate_limit=rate, time_constant=0.05)
        history.append(d)
    steps = np.diff([0.0] + history)
    assert steps.max() == pytest.approx(rate * DT)        # the limit binds at first
    assert np.all(steps >= -1e-15) and history[-1] == pytest.approx(0.5, abs=1e-4)
    assert actuator_step(0.1, 0.3, DT, rate, 0.0) == pytest.approx(0.1 + rate * DT)   # no lag


def test_the_simulators_surfaces_never_move_faster_than_their_rate_limit():
    sim = Simulator("ap2_thesis", environment=CASE_1)
    rng = np.random.default_rng(7)
    deflections = [sim.step(DT, Inputs(aileron=0.0)).deflections]
    for _ in range(60):
        a, e, r = rng.uniform(-0.6, 0.6, 3)            # beyond the limits too
        deflections.append(sim.step(DT, Inputs(aileron=a, elevator=e, rudder=r)).deflections)
    rates = np.abs(np.diff(deflections, axis=0)) / DT
    assert np.all(rates <= sim.rate_limits * (1 + 1e-12))
    assert rates.max() == pytest.approx(sim.rate_limits.max())     # and it does bind
    assert np.all(np.abs(deflections) <= sim.limits * (1 + 1e-12))


def test_the_compiled_entries_fly_as_the_dispatchers_and_follow_a_new_model():
    # sim/compiled.py skips numba's typing of the arguments: a wrong entry would read the
    # arguments with another layout. Through the entries and through the dispatchers the same
    # flight, also after a new wind replaces the model (the entries are looked up again)
    from kite_sim_ros.sim import radau_iia
    from kite_sim_ros.sim.observation import kite_values

    def fly(through_entries):
        sim = Simulator("ap2", environment=Environment(v_ref=9.0))
        rows = []
        for k in range(60):
            if k == 30:
                sim.set_environment(Environment(v_ref=11.0, profile="log"))
            if not through_entries:
                sim.stepper._advance.reset()
                sim._kite_values.reset()
            o = sim.step(0.02, Inputs(aileron=math.radians(2.0), winch_speed=1.0))
            rows.append(np.concatenate([sim.stepper.y, [o.airspeed, o.tether_force_ground]]))
        assert sim.stepper._advance.call is not radau_iia.advance
        assert sim._kite_values.call is not kite_values
        return np.array(rows)

    assert np.array_equal(fly(True), fly(False))


def test_set_wind_turns_and_scales_the_profile_to_the_wind_at_a_height():
    """A replayed wind (validation): at the given height the wind is the given 3-D vector, below
    it the profile scaled to it (the tether's drag sees it slow towards the ground)."""
    from kite_sim_ros.model.dynamics import wind_velocity, wind_vector
    sim = Simulator("ap2_thesis", environment=Environment(v_ref=8.0))
    wind = np.array([9.0, -3.0, 0.8])
    sim.set_wind(wind, 150.0)
    out = np.zeros(3)
    wind_vector(150.0, sim.model.wind, out)
    assert np.allclose(out, wind, rtol=1e-12)
    wind_vector(40.0, sim.model.wind, out)
    ratio = wind_velocity(40.0, sim.model.wind) / wind_velocity(150.0, sim.model.wind)
    assert 0.8 < ratio < 1.0 and np.allclose(out, ratio * wind, rtol=1e-12)
    obs = sim.step(0.02)
    assert np.allclose(obs.wind / np.linalg.norm(obs.wind), wind / np.linalg.norm(wind))
    sim.set_environment(Environment(v_ref=8.0))               # back along x_W
    wind_vector(150.0, sim.model.wind, out)
    assert out[1] == out[2] == 0.0 and out[0] > 8.0


def test_a_loaded_structure_accelerates_as_one_rigid_body_with_its_pose_kept():
    """settle_structure: the kite particles moved (millimetres) so that each accelerates as a
    rigid body would; m0 and the body axes stay; the undeformed start does not."""
    from kite_sim_ros.model.dynamics import make_workspace, particle_forces
    from kite_sim_ros.sim.scenario import load_scenario
    scenario = load_scenario("case3_reelout")
    sim = Simulator("ap2_thesis", environment=scenario.environment, tether=scenario.tether,
                    initial=dataclasses.replace(scenario.initial, loaded=False))
    before = sim.observation
    after = sim.settle_structure()
    assert np.array_equal(after.position, before.position)
    assert np.allclose(after.attitude, before.attitude, atol=1e-9)
    moved = np.linalg.norm(after.kite_positions - before.kite_positions, axis=1)
    assert moved[0] == 0.0 and 1e-4 < moved.max() < 0.02           # mm: 1.7 here

    def rigidity(y):
        """The largest deviation of the kite particles' accelerations from the best rigid
        field fitted to them, m/s²."""
        w = make_workspace(sim.n_segments)
        particle_forces(y, sim._inputs, sim.model, w)
        ko = sim.n_particles - N_KITE
        a = w.forces[ko:] / w.masses[ko:, None]
        r = sim.observation.kite_positions - sim.observation.kite_positions[0]
        omega = sim.observation.attitude @ sim.observation.body_rates
        centripetal = np.cross(omega, np.cross(omega, r))
        # a_i = a0 + alpha x r_i + centripetal_i: least squares for a0, alpha
        rows = [np.hstack([np.eye(3), -_skew(ri)]) for ri in r]
        x, *_ = np.linalg.lstsq(np.vstack(rows), (a - centripetal).ravel(), rcond=None)
        return np.abs(np.vstack(rows) @ x - (a - centripetal).ravel()).max()
    settled = rigidity(sim.stepper.y)
    sim.reset()
    # the solve's residual is below 1e-5 g (1e-4 m/s²); undeformed, the links' start-up accelerations
    # are tens of m/s² (97 here)
    assert settled < 1e-3 and rigidity(sim.stepper.y) > 1.0
    # the default start is the loaded one: settling it again moves nothing but roundoff
    loaded = Simulator("ap2_thesis", environment=scenario.environment, tether=scenario.tether,
                       initial=scenario.initial)
    start = loaded.observation.kite_positions.copy()
    np.testing.assert_allclose(start, after.kite_positions, rtol=0, atol=1e-9)
    np.testing.assert_allclose(loaded.settle_structure().kite_positions, start, rtol=0,
                               atol=1e-9)


def test_a_start_whose_structure_finds_no_loaded_shape_starts_undeformed_and_says_so(
        caplog, monkeypatch):
    # (water for air, rho_0 = 1000, is such a start here: its solve stops making progress; the
    # failure is forced, so that no CPU's rounding can make that solve converge)
    import kite_sim_ros.sim.simulator as simulator
    from kite_sim_ros.sim.initial_state import InitialStateError

    def no_shape(*args):
        raise InitialStateError("the kite's structure finds no loaded shape (forced)")
    monkeypatch.setattr(simulator, "loaded_structure", no_shape)
    with caplog.at_level(logging.WARNING, logger="kite_sim_ros.sim.simulator"):
        sim = Simulator("ap2_thesis", environment=CASE_1)
    assert any("starts undeformed" in r.getMessage() for r in caplog.records)
    undeformed = Simulator("ap2_thesis", environment=CASE_1, initial=InitialState(loaded=False))
    np.testing.assert_array_equal(sim.stepper.y, undeformed.stepper.y)
    assert sim.step(DT).solver.failed is False


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
