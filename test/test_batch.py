"""The batch stepper (sim/batch.py) flies every kite exactly as that kite flies alone: the same
compiled solver on the same numbers, so the comparison is to the bit, not to a tolerance (no
threaded BLAS: numba's own LU, sim/profile_lu.py). Failure recovery, crashes and the force mode
go through each kite's own Simulator, and are checked the same way."""
import math

import numpy as np
import pytest

from kite_sim_ros.control.commands import Inputs
from kite_sim_ros.control.kite_state import KiteState
from kite_sim_ros.model.atmosphere import Environment, air_density
from kite_sim_ros.model.mass import INERTIA_NAMES
from kite_sim_ros.sim.batch import STATE, VALUES, BatchSimulator
from kite_sim_ros.sim.initial_state import InitialState
from kite_sim_ros.sim.simulator import Simulator
from kite_sim_ros.sim.solvers import SolverSettings

DT = 0.02


def kites():
    """Four different kites of one definition: winds, starts, and one whose solver fails every
    call (at most 5 solver steps, where the launch needs more): retried, failed, and after
    max_failed_steps failures in a row the flight failed."""
    return [
        Simulator("ap2_thesis", environment=Environment(v_ref=30.0)),
        Simulator("ap2_thesis", environment=Environment(v_ref=35.0),
                  initial=InitialState(elevation_deg=40.0, azimuth_deg=10.0)),
        Simulator("ap2_thesis", environment=Environment(v_ref=25.0),
                  solver=SolverSettings(maxsteps=5, max_retries=1)),
        Simulator("ap2_thesis", environment=Environment(v_ref=32.0)),
    ]


def command(k: int, t: float) -> Inputs:
    """Each kite its own manoeuvre; kite 3 with its winch in force mode (which reads the tension
    of the last state, from the batch's compiled observation)."""
    surfaces = dict(aileron=math.radians(8.0 * math.sin(2.0 * t + k)),
                    elevator=math.radians(2.0 * math.cos(t) + k), rudder=math.radians(k - 1.5))
    if k == 3:
        return Inputs(**surfaces, winch_speed=None, winch_force=2500.0)
    return Inputs(**surfaces, winch_speed=0.5 * k)


def test_a_batch_flies_each_kite_as_it_flies_alone_to_the_bit():
    batch, alone = BatchSimulator(kites(), threads=2), kites()
    retried = failed = 0
    for step in range(75):
        t = step * DT
        state = batch.step(DT, [command(k, t) for k in range(4)])
        for k, sim in enumerate(alone):
            o = sim.step(DT, command(k, t))
            b = batch.simulators[k]
            assert b.time == sim.time
            assert np.array_equal(b.stepper.y, sim.stepper.y), (step, k)
            retried += o.solver.retries > 0
            failed += o.solver.failed
            assert (b.observation.solver.retries, b.observation.solver.failed) == (
                o.solver.retries, o.solver.failed)
        if step % 15 == 0:          # the compiled rows are the Observations' values
            for k, o in enumerate(batch.observations()):
                s = KiteState.from_observation(o)
                expected = [*o.position, *o.velocity, *o.quaternion, *o.euler, *o.body_rates,
                            o.airspeed, o.angle_of_attack, o.sideslip, o.elevation, o.azimuth,
                            o.course, s.bank, o.tether_force_ground, o.tether_force_kite,
                            o.tether_length, o.reel_out_speed, o.power, o.distance, *o.wind,
                            *o.aero_force, o.lift, o.drag,
                            air_density(o.height, batch.simulators[k].model.rho_0),
                            o.particles_on_ground, o.mass_properties["mass"],
                            *(o.mass_properties[name] for name in INERTIA_NAMES),
                            *o.mass_properties["cg"]]
                assert len(expected) == len(VALUES) and VALUES[:len(STATE)] == STATE
                np.testing.assert_array_equal(state[k], expected)
    assert retried > 0 and failed > 0     # kite 2's recovery was exercised, and matched
    assert batch.frozen.tolist() == [sim.frozen for sim in alone] == [False, False, True, False]
    batch.close()


def test_a_crash_in_a_batch_freezes_that_kite_only():
    vacuum = Environment(rho_0=0.0)
    dropped = lambda: Simulator("ap2_thesis", environment=vacuum, tether=None,      # noqa: E731
                                initial=InitialState(position=(0.0, 0.0, 2.0)))
    batch = BatchSimulator([dropped(),
                            Simulator("ap2_thesis", environment=Environment(v_ref=30.0))])
    alone = dropped()
    crashed_at = None
    for _ in range(50):
        batch.step(DT)
        alone.step(DT)
        if batch.frozen[0] and crashed_at is None:
            crashed_at = batch.simulators[0].time
    assert alone.crashed and batch.simulators[0].crashed
    assert batch.simulators[0].crash_particle == alone.crash_particle
    assert crashed_at == alone.observation.time            # the same step, then frozen
    assert batch.frozen.tolist() == [True, False]
    assert batch.simulators[1].time == pytest.approx(50 * DT)
    batch.reset()
    assert not batch.frozen.any() and batch.simulators[0].time == 0.0


def test_a_batch_refuses_what_it_cannot_step():
    with pytest.raises(ValueError, match="radau_iia"):
        BatchSimulator([Simulator("ap2_thesis", solver=SolverSettings(name="radau5ode"))])
    batch = BatchSimulator([Simulator("ap2_thesis")])
    with pytest.raises(ValueError, match="1 kites"):
        batch.step(DT, [Inputs(), Inputs()])


def _same(a, b) -> bool:
    """Equal to the bit, NaN equal to NaN (a phase with no force control has no force extremes),
    through the lists and dicts of a summary."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b or (a != a and b != b)


def test_scenarios_flown_in_a_batch_end_as_they_end_alone_to_the_bit():
    # the pumping cycles at the design wind, below cut-in (the autopilot cuts out at 60 s) and
    # a schedule (thesis case 1): each summary is run_scenario's but for the wall times
    from kite_sim_ros.sim.batch_runner import run_scenarios
    from kite_sim_ros.sim.runner import run_scenario
    from kite_sim_ros.sim.scenario import load_scenario
    scenarios = [load_scenario("pumping_cycles", {"duration": 70.0}),
                 load_scenario("pumping_cycles", {"duration": 70.0,
                                                  "environment": {"v_ref": 4.0}}),
                 load_scenario("case1_rigidity", {"duration": 10.0})]
    together = run_scenarios(scenarios)
    assert [s["status"] for s in together] == ["ok", "cut_out", "ok"]
    for summary, scenario in zip(together, scenarios):
        alone = run_scenario(scenario)
        keys = set(alone) - {"wall_time", "real_time_factor", "startup_time"}
        assert keys <= set(summary) and len(keys) > 40
        for key in keys:
            assert _same(summary[key], alone[key]), key
