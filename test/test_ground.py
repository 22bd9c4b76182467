"""The ground (docs/model.md §5.3): it only pushes, holds a particle at rest a few millimetres
deep, brakes sliding by Coulomb friction (never feeding energy in), and its Jacobian is that of
its force; a slack tether lies on it, a kite lands on it or crashes into it."""
import math

import numpy as np
import pytest

from kite_sim_ros import Environment, InitialState, Inputs, Simulator
from kite_sim_ros.model.ground import GroundContact, ground_force, ground_force_jacobian

G = GroundContact()
K, C, MU, EPS = G.packed()


def force(p, v, mass=0.1):
    out = np.zeros(3)
    f_n = ground_force(np.array(p, float), np.array(v, float), mass, K, C, MU, EPS, out)
    return out, f_n


def test_it_only_pushes_and_only_below_the_ground():
    assert force((0, 0, 0.01), (1, 0, -1))[1] == 0.0
    out, f_n = force((0, 0, -0.01), (0, 0, 0))
    assert f_n == pytest.approx(0.1 * K * 0.01) and out[2] == f_n
    # leaving the ground faster than its spring pushes: no pull
    assert force((0, 0, -1e-4), (0, 0, 5.0))[1] == 0.0


def test_a_particle_rests_at_g_over_omega_squared_below_it():
    depth = 9.81 / K                                   # 2.5 mm at 10 Hz
    out, f_n = force((3.0, 2.0, -depth), (0, 0, 0), mass=0.3)
    assert f_n == pytest.approx(0.3 * 9.81)
    assert depth == pytest.approx(9.81 / (2 * math.pi * 10) ** 2) and depth < 3e-3


def test_friction_opposes_sliding_with_mu_times_the_normal_force_and_never_feeds_energy():
    rng = np.random.default_rng(0)
    for _ in range(200):
        v = rng.normal(size=3) * 3
        out, f_n = force((0, 0, -0.002), v)
        horizontal = out[:2]
        assert horizontal @ v[:2] <= 0.0
        assert np.linalg.norm(horizontal) <= MU * f_n * (1 + 1e-12)
    out, f_n = force((0, 0, -0.002), (5.0, 0.0, 0.0))   # well above the regularisation speed
    assert -out[0] == pytest.approx(MU * f_n, rel=1e-3)


def test_its_jacobian_is_that_of_its_force():
    rng = np.random.default_rng(1)
    for _ in range(20):
        p, v = np.array([0.0, 0.0, -rng.uniform(1e-3, 1e-2)]), rng.normal(size=3) * 0.5
        jx, jv = np.zeros((3, 3)), np.zeros((3, 3))
        ground_force_jacobian(p, v, 0.1, K, C, MU, EPS, jx, jv)
        h = 2.0 ** -24
        for block, base, jac in ((0, p, jx), (1, v, jv)):
            for d in range(3):
                plus, minus = base.copy(), base.copy()
                plus[d] += h
                minus[d] -= h
                args_p = (plus, v) if block == 0 else (p, plus)
                args_m = (minus, v) if block == 0 else (p, minus)
                column = (force(*args_p)[0] - force(*args_m)[0]) / (2 * h)
                # the force is smooth here (F_n > 0): a central difference is exact to O(h²)
                np.testing.assert_allclose(jac[:, d], column, rtol=1e-6, atol=1e-6 * K * 0.1)


def test_a_kite_set_down_gently_lands_and_one_dropped_crashes():
    vacuum = Environment(rho_0=0.0)
    gentle = Simulator("ap2_thesis", environment=vacuum, tether=None,
                       initial=InitialState(position=(0.0, 0.0, 0.1)))    # 1.4 m/s at contact
    history = [gentle.step(0.02) for _ in range(150)]
    assert sum(o.touchdown for o in history) == 1 and not history[-1].crashed
    assert history[-1].kite_on_ground and np.abs(history[-1].kite_velocities).max() < 0.05
    depth = -history[-1].kite_positions[:, 2].min()
    assert 0.0 < depth < 5e-3                          # resting a few millimetres deep
    dropped = Simulator("ap2_thesis", environment=vacuum, tether=None,
                        initial=InitialState(position=(0.0, 0.0, 2.0)))
    history = [dropped.step(0.02) for _ in range(50)]
    crash = next(o for o in history if o.crashed)      # 6 m/s at impact, beyond 2 m/s
    assert crash.crash_particle.startswith("m") and history[-1].time == crash.time


def test_a_slack_tether_lies_on_the_ground_pulls_only_and_the_kite_flies_on():
    # the shipped example commands (msg_examples/) at thesis Table 5.10's start: the kite sinks
    # towards the station, the tether goes slack and a particle lands; before, the compressed
    # tether pushed (-262 N) and the first particle on the ground ended the flight at 3.8 s
    sim = Simulator("ap2_thesis", environment=Environment(v_ref=6.92))
    history = [sim.step(0.02, Inputs(elevator=-0.05, winch_speed=2.0)) for _ in range(1500)]
    assert not any(o.crashed or o.failed or o.solver.failed for o in history)
    assert any(o.particles_on_ground > 0 for o in history)
    assert min(min(o.tether_force_ground, o.tether_force_kite) for o in history) >= 0.0
    assert min(o.height for o in history) > 50.0
