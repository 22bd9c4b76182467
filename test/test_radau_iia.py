"""radau_iia (issue 8): the method's constants and order, the kite's Jacobian against finite
differences, and the solver on the kite: agreement with Radau5ODE, persistence, abrupt inputs,
a slack tether, and failure and recovery."""
import math

import numpy as np
import pytest
from scipy.linalg import expm

from kite_sim_ros.model.atmosphere import Environment
from kite_sim_ros.model.air_jacobian import air_force_jacobian, make_air_jacobian_workspace
from kite_sim_ros.model.dynamics import (IN_AILERON, IN_BRAKE, IN_ELEVATOR, IN_RUDDER, IN_V_SET,
                                         kite_air_forces, make_workspace, state_derivative,
                                         tether_drag_forces)
from kite_sim_ros.model.jacobian import acceleration_jacobian_blocks, make_jacobian_workspace
from kite_sim_ros.sim import radau_iia as radau
from kite_sim_ros.sim.second_order import LinearOscillator, to_model_layout, to_solver_layout
from kite_sim_ros.control.commands import Inputs
from kite_sim_ros.sim.simulator import Simulator
from kite_sim_ros.sim.solvers import SolverSettings

DT = 0.02
CASE_1 = Environment(v_ref=35.0, z_ref=6.0)
TIGHT = dict(rtol=1e-8, atol_position=1e-8, atol_velocity=1e-8)


# --- the method -----------------------------------------------------------------------------

def radau_iia_matrix():
    """A of the 3-stage Radau IIA: a_ij = ∫_0^{c_i} l_j, the Lagrange basis on the nodes."""
    c = np.array([radau.C1, radau.C2, 1.0])
    a = np.zeros((3, 3))
    for j in range(3):
        others = np.delete(c, j)
        basis = np.poly1d(others, r=True) / np.prod(c[j] - others)
        a[:, j] = [basis.integ()(ci) for ci in c]
    return a


def test_the_transformation_block_diagonalises_the_inverse_radau_matrix():
    t = np.array([[radau.T11, radau.T12, radau.T13], [radau.T21, radau.T22, radau.T23],
                  [radau.T31, radau.T32, radau.T33]])
    ti = np.array([[radau.TI11, radau.TI12, radau.TI13], [radau.TI21, radau.TI22, radau.TI23],
                   [radau.TI31, radau.TI32, radau.TI33]])
    np.testing.assert_allclose(ti @ t, np.eye(3), atol=1e-14)
    block = ti @ np.linalg.inv(radau_iia_matrix()) @ t
    expected = np.array([[radau.U1, 0, 0], [0, radau.ALPH, -radau.BETA], [0, radau.BETA, radau.ALPH]])
    np.testing.assert_allclose(block, expected, atol=1e-12)


def fixed_step_errors(stiffness, damping, y0, t_end, steps):
    """|y_N - y(t_end)| of each component after N fixed steps of Radau IIA, per N."""
    n2 = stiffness.shape[0]
    exact = expm(np.block([[np.zeros((n2, n2)), np.eye(n2)], [-stiffness, -damping]]) * t_end) @ y0
    problem = LinearOscillator(stiffness, damping)
    errors = []
    for n in steps:
        memory = radau.make_memory(y0, np.full(y0.shape, 1e-13), 1e-12, t_end / n, fixed_step=True)
        for k in range(n):
            assert radau.advance(problem, memory, (k + 1) * t_end / n) == radau.STATUS_OK
        errors.append(np.abs(memory.y - exact))
    return np.array(errors)


@pytest.mark.parametrize("omega2,damping", [(4.0, 0.1), (1e8, 2e4)], ids=["non-stiff", "stiff"])
def test_the_fixed_step_error_falls_at_order_five(omega2, damping):
    # x1'' = -x1 drives x2 through a spring-damper: x2'' = -ω²(x2 - x1) - c(x2' - x1'). Stiff:
    # ω = 1e4 critically damped, h|λ| = 150 .. 2500. A linear constant-coefficient problem moves
    # every eigenmode by R(hλ): the slow ones with the classical order 2s - 1 = 5, the stiff ones
    # damped by R(∞) = 0 (L-stability) as the exact flow damps them, so there is no reduction to
    # the stage order 3 here (that needs time-dependent forcing or nonlinearity, HW IV.15).
    stiffness = np.array([[1.0, 0.0], [-omega2, omega2]])
    c = np.array([[0.0, 0.0], [-damping, damping]])
    steps = [8, 16, 32, 64]
    errors = fixed_step_errors(stiffness, c, np.array([1.0, 1.0, 0.0, 0.0]), 2.0, steps)
    slopes = -np.diff(np.log(errors), axis=0) / np.log(2.0)   # halving h divides the error by 2^p
    assert errors[-1].max() < 1e-9                     # far above roundoff: the slopes mean something
    np.testing.assert_allclose(slopes, 5.0, atol=0.3)


# --- the kite's Jacobian ----------------------------------------------------------------------

@pytest.fixture(scope="module")
def flying():
    sim = Simulator("ap2_thesis", environment=CASE_1)
    for _ in range(25):
        sim.step(DT)
    return sim


def random_state(sim, rng, slack_segment, tension=None, grounded=None):
    """The flying state with random velocities and link stretches, the winch running, and one
    tether segment 5 % slack (its far particle moved towards its near one), or with the spring
    tension `tension` (N: near the rope's smoothed switch, tether.ROPE_SMOOTHING); and tether
    particle `grounded`, if given, 1 mm below the ground sliding at 0.3 m/s."""
    n_p = sim.n_particles
    n3 = 3 * n_p
    y = sim.stepper.y.copy()
    y[:n3] += rng.normal(0.0, 1e-4, n3)     # links stretched by 0.1 mm: 5 kN, the kite at 15 g
    y[n3:2 * n3] += rng.normal(0.0, 3.0, n3)
    y[-1] = rng.uniform(-2.0, 4.0)
    pos = y[:n3].reshape(n_p, 3)
    vel = y[n3:2 * n3].reshape(n_p, 3)
    near = np.zeros(3) if slack_segment == 0 else pos[slack_segment - 1]
    segment = y[2 * n3] / sim.n_segments
    direction = pos[slack_segment] - near
    length = 0.95 * segment
    if tension is not None:
        k_s = sim.model.tether_unit_stiffness / segment
        length = segment + tension / k_s
    pos[slack_segment] = near + length * direction / np.linalg.norm(direction)
    if grounded is not None:
        pos[grounded, 2] = -1e-3
        vel[grounded] = (0.3, -0.2, -0.05)
    return y


def segment_stretches(sim, y):
    n3 = 3 * sim.n_particles
    chain = np.vstack([np.zeros(3), y[:n3].reshape(-1, 3)[:sim.n_segments]])
    return np.linalg.norm(np.diff(chain, axis=0), axis=1) - y[2 * n3] / sim.n_segments


def central_jacobian(function, y, columns, h):
    """Fourth-order central differences of function(y) over the given state indices."""
    out = []
    for k in columns:
        def at(d):
            z = y.copy()
            z[k] += d
            return function(z)
        out.append((8.0 * (at(h) - at(-h)) - (at(2 * h) - at(-2 * h))) / (12.0 * h))
    return np.array(out).T


# How far a difference quotient may lie from the derivative follows from its own scatter. The
# reference takes SAMPLES step sizes h 2^(k/2) over a decade and a half, each rounded to a
# multiple of 2^-30 so that y ± h is exact in binary; the roundoff of f (ε|f|/h, |f| the largest
# term summed, e.g. a link's force) and the truncation's change with h separate them (steps
# within a few per cent of each other gave correlated roundoff: the mean 7 of their standard
# deviations off). The Jacobian under test, which takes its own coloured differences of the
# soft forces, is evaluated at SAMPLES states a few units of the last place apart (its true
# value moves by 1e-12 of itself there, its roundoff does not). Each entry may then be off by Z
# standard deviations of the two together (per column, at its largest row): for normal noise
# P(|x| > 6σ) = 2e-9.
SAMPLES, Z = 8, 6.0
STEP = 2.0 ** -18


def reference_differences(function, y, columns, h=STEP):
    steps = [round(h * 2.0 ** (k / 2.0) * 2.0 ** 30) * 2.0 ** -30 for k in range(SAMPLES)]
    d = np.array([central_jacobian(function, y, columns, step) for step in steps])
    return d[SAMPLES // 2], d.std(axis=0, ddof=1)     # the middle step: its roundoff the scatter's


def scattered(jacobian, y, index):
    """(J at y, the std of J over states moved by k 2^-36 in the coordinates `index`)."""
    runs = []
    for k in range(SAMPLES):
        z = y.copy()
        z[index] += k * 2.0 ** -36
        runs.append(jacobian(z))
    return runs[0], np.std(runs, axis=0, ddof=1)


def assert_within_their_scatter(got, spread_got, want, spread_want):
    noise = Z * np.sqrt(spread_got ** 2 + spread_want ** 2).max(axis=0)
    allowed = noise + 1e-12 * np.abs(want).max(axis=0)        # exactly linear columns
    off = np.abs(got - want).max(axis=0)
    worst = int(np.argmax(off / np.where(allowed > 0, allowed, np.inf) + (off > allowed)))
    assert off[worst] <= allowed[worst], (
        f"column {worst}: {off[worst]:.3g} off, {Z:g} σ of the differences' scatter "
        f"{noise[worst]:.3g}")


@pytest.mark.parametrize("seed,braking,tension,grounded", [
    (1, False, None, None), (2, True, None, None), (3, False, None, None),
    (4, False, 3.0, None), (5, False, -2.0, 2), (6, True, 20.0, 3)])
def test_the_jacobian_equals_finite_differences(flying, seed, braking, tension, grounded):
    # a segment slack, or at a spring tension within the rope's smoothed switch, and a tether
    # particle on the ground
    sim = flying
    m, n_p = sim.model, sim.n_particles
    n3, n2 = 3 * n_p, 3 * n_p + 1
    inputs = sim._inputs.copy()
    inputs[IN_V_SET], inputs[IN_BRAKE] = (0.0, 1.0) if braking else (2.5, 0.0)
    y = random_state(sim, np.random.default_rng(seed), slack_segment=seed % sim.n_segments,
                     tension=tension, grounded=grounded)
    stretch = segment_stretches(sim, y)
    assert (stretch > 0.01).any() and ((stretch < -0.01).any() or tension is not None)
    def jacobian(z):
        w, jw = make_workspace(m.n_segments), make_jacobian_workspace()
        jx, jv = np.zeros((n2, n2)), np.zeros((n2, n2))
        acceleration_jacobian_blocks(z, inputs, m, w, jw, jx, jv)
        return np.stack([jx, jv])

    def accelerations(z):
        yd = np.zeros_like(z)
        state_derivative(z, inputs, m, make_workspace(m.n_segments), yd)
        return np.concatenate([yd[n3:2 * n3], yd[-1:]])

    (jx, jv), (sx, sv) = scattered(jacobian, y, slice(0, n3))
    x_columns, v_columns = list(range(n3)) + [2 * n3], list(range(n3, 2 * n3)) + [2 * n3 + 1]
    for got, spread, columns in ((jx, sx, x_columns), (jv, sv, v_columns)):
        want, want_spread = reference_differences(accelerations, y, columns)
        assert_within_their_scatter(got, spread, want, want_spread)
        # the winch row on its own (the springs dominate the columns it shares)
        assert_within_their_scatter(got[n3:], spread[n3:], want[n3:], want_spread[n3:])
        # and the test has power: what it allows is a small part of each column
        scale = np.abs(want).max(axis=0)
        noise = Z * np.sqrt(spread ** 2 + want_spread ** 2).max(axis=0)
        assert np.median(noise[scale > 0] / scale[scale > 0]) < 1e-5
    assert abs(jv[n3, n3]) > 0 and (braking or np.abs(jx[n3, :n3]).max() > 0)


@pytest.mark.parametrize("seed,profile", [(4, "fitted"), (5, "power"), (7, "log")])
def test_the_analytic_derivatives_of_the_air_forces_equal_finite_differences(flying, seed,
                                                                             profile):
    # the springs dominate every column of the full Jacobian; here the air's forces alone (the
    # surfaces with every flap deflected, the tail in the wing's downwash, a thin-aerofoil
    # elevator, the parasite and the fuselage drag, the tether's drag), in a sheared wind
    sim = flying
    pid, _, z0, alpha, _ = Environment(profile=profile).profile_parameters()
    m = sim.model._replace(wind=sim.model.wind._replace(profile=pid, z0=z0, alpha=alpha),
                           tail_downwash=1.2,
                           flap_tau=(0.0, 0.0, 0.6, 0.0), parasite_drag_area=0.08,
                           fuselage_wetted_area=1.1, fuselage_form_factor=1.2,
                           fuselage_length=1.6)
    n_p = sim.n_particles
    n3, n2, ko = 3 * n_p, 3 * n_p + 1, n_p - 6
    y = random_state(sim, np.random.default_rng(seed), slack_segment=1)
    inputs = sim._inputs.copy()
    inputs[IN_AILERON], inputs[IN_ELEVATOR], inputs[IN_RUDDER] = np.radians([7.0, -12.0, 5.0])
    w = make_workspace(m.n_segments)
    state_derivative(y, inputs, m, w, np.zeros_like(y))

    def jacobian(z, model=m):
        sx, sv = np.zeros((n2, n2)), np.zeros((n2, n2))
        air_force_jacobian(z[:n3].reshape(n_p, 3), z[n3:2 * n3].reshape(n_p, 3), inputs, model,
                           w.masses, w.origin, make_air_jacobian_workspace(), sx, sv)
        return np.stack([sx, sv])

    def air_accelerations(z):
        ws = make_workspace(m.n_segments)
        pos, vel = z[:n3].reshape(n_p, 3), z[n3:2 * n3].reshape(n_p, 3)
        kite_air_forces(pos, vel, ko, inputs, m, ws)
        tether_drag_forces(pos, vel, m, ws.buf, ws.forces, 0, m.n_segments)
        return np.concatenate([(ws.forces / w.masses[:, None]).ravel(), [0.0]])

    (sx, sv), (spread_x, spread_v) = scattered(jacobian, y, slice(0, n3))
    x_columns, v_columns = list(range(n3)) + [2 * n3], list(range(n3, 2 * n3)) + [2 * n3 + 1]
    for got, spread, columns in ((sx, spread_x, x_columns), (sv, spread_v, v_columns)):
        want, want_spread = reference_differences(air_accelerations, y, columns)
        assert_within_their_scatter(got, spread, want, want_spread)
    assert np.abs(sx[:3 * ko, 3 * ko:]).max() > 0          # the last segment's drag reaches tp(n-1)
    # the tail feels the wing's lift through the downwash: the wing's velocity moves the tail's
    # force (m4's row also holds every surface's couple, with or without the downwash)
    tail, wing = 3 * (ko + 4), 3 * (ko + 2)
    without = jacobian(y, m._replace(tail_downwash=0.0))[1]
    assert np.abs(sv - without)[tail:tail + 3, wing:wing + 3].max() > 1e-3 * np.abs(sv).max()



def test_in_still_air_the_air_forces_derivatives_are_zero(flying):
    # every air force is quadratic in the apparent wind: at none (no wind, the kite at rest)
    # its derivatives vanish, where the flow angles have none
    sim = flying
    m = sim.model._replace(wind=sim.model.wind._replace(v_ref=0.0))
    n_p = sim.n_particles
    n3, n2 = 3 * n_p, 3 * n_p + 1
    y = sim.stepper.y.copy()
    y[n3:2 * n3] = 0.0
    w = make_workspace(m.n_segments)
    state_derivative(y, sim._inputs, m, w, np.zeros_like(y))
    sx, sv = np.ones((n2, n2)), np.ones((n2, n2))
    air_force_jacobian(y[:n3].reshape(n_p, 3), y[n3:2 * n3].reshape(n_p, 3), sim._inputs, m,
                       w.masses, w.origin, make_air_jacobian_workspace(), sx, sv)
    np.testing.assert_array_equal(sx, 1.0)
    np.testing.assert_array_equal(sv, 1.0)

def test_the_layouts_are_inverse():
    y = np.arange(6 * 11 + 2, dtype=float)
    x = to_solver_layout(y)
    assert x[33] == y[66] and x[-1] == y[67] and x[34] == y[33]
    np.testing.assert_array_equal(to_model_layout(x), y)


# --- on the kite ------------------------------------------------------------------------------

def fly(settings, seconds, command=lambda t: Inputs(), environment=CASE_1):
    sim = Simulator("ap2_thesis", environment=environment, solver=settings)
    return sim, [sim.step(DT, command(sim.time)) for _ in range(int(round(seconds / DT)))]


def test_at_tight_tolerance_it_flies_radau5odes_trajectory():
    _, ours = fly(SolverSettings(name="radau_iia", **TIGHT), 1.0)
    _, theirs = fly(SolverSettings(name="radau5ode", **TIGHT), 1.0)
    deviation = max(np.abs(a.particle_positions - b.particle_positions).max()
                    for a, b in zip(ours, theirs))
    assert deviation < 1e-5


def test_it_keeps_step_size_jacobian_and_factorisation_between_calls():
    # tolerances at which steady flight allows steps longer than the 20 ms control step, so a
    # step size lost at a call's end would show (the default 1e-7 takes about 1.4 steps a call)
    loose = SolverSettings(name="radau_iia", rtol=1e-6, atol_position=1.8e-3, atol_velocity=3e-5)
    _, history = fly(loose, 4.0)
    steady = history[100:]                   # after the launch transient
    assert not any(o.solver.failed or o.solver.retries for o in steady)
    # one step spans the control step: h persists across calls, no remnant step at a call's end
    assert np.mean([o.solver.steps for o in steady]) < 1.2
    # the Jacobian and factorisations of one call serve the next ones
    assert sum(o.solver.jacobians for o in steady) < 0.5 * len(steady)
    assert sum(o.solver.factorisations for o in steady) < 0.5 * len(steady)


def aileron_steps(t):
    """Full aileron, reversed every 0.1 s."""
    return Inputs(aileron=math.radians(30.0) * (1 if int(t / 0.1 + 1e-9) % 2 == 0 else -1))


def test_abrupt_aileron_steps_neither_fail_nor_lose_accuracy():
    _, history = fly(SolverSettings(name="radau_iia"), 2.0, aileron_steps)
    _, reference = fly(SolverSettings(name="radau_iia", **TIGHT), 2.0, aileron_steps)
    assert not any(o.solver.failed for o in history)
    assert np.ptp([o.body_rates[0] for o in history]) > 1.0       # the steps do shake the kite
    deviation = max(np.linalg.norm(a.position - b.position) for a, b in zip(history, reference))
    assert deviation < 0.01


def manoeuvre(t):
    """scripts/benchmark.py's manoeuvre: rolling reversals every second while reeling out."""
    return Inputs(aileron=math.radians(10.0) * (1 if int(t) % 2 == 0 else -1),
                  elevator=math.radians(-2.0), winch_speed=2.0)


@pytest.mark.parametrize("command", [lambda t: Inputs(), manoeuvre], ids=["case 1", "manoeuvre"])
def test_default_tolerances_stay_within_a_centimetre_of_the_tight_reference_for_60_s(command):
    _, history = fly(SolverSettings(name="radau_iia"), 60.0, command)
    _, reference = fly(SolverSettings(name="radau_iia", **TIGHT), 60.0, command)
    assert not any(o.solver.failed for o in history)
    for particle in (0, 2):                  # m0 at the cg and m2 at the right wing tip
        deviation = max(np.linalg.norm(a.kite_positions[particle] - b.kite_positions[particle])
                        for a, b in zip(history, reference))
        assert deviation < 0.01


def test_a_slack_tether_is_flown_through():
    # almost no wind: the kite drops towards the winch and the tether folds
    sim, history = fly(SolverSettings(name="radau_iia"), 2.0,
                       environment=Environment(v_ref=2.0, z_ref=6.0))
    slack = [o for o in history
             if (np.linalg.norm(np.diff(o.tether_positions, axis=0), axis=1)
                 < o.tether_length / sim.n_segments).any()]
    assert len(slack) > 10
    assert not any(o.solver.failed for o in history)
    _, reference = fly(SolverSettings(name="radau_iia", **TIGHT), 2.0,
                       environment=Environment(v_ref=2.0, z_ref=6.0))
    assert np.linalg.norm(history[-1].position - reference[-1].position) < 0.01


def test_a_step_floor_failure_is_reported_and_the_state_kept():
    sim = Simulator("ap2_thesis", environment=CASE_1,
                    solver=SolverSettings(name="radau_iia", min_step=0.05, max_retries=2))
    before = sim.observation
    o = sim.step(DT)
    assert o.solver.failed and o.solver.retries == 2 and "min_step" in o.solver.message
    assert o.time == before.time
    np.testing.assert_array_equal(o.particle_positions, before.particle_positions)


def test_a_broken_solver_state_is_mended_by_a_restart_from_the_last_good_state():
    settings = SolverSettings(name="radau_iia")
    sim, _ = fly(settings, 0.5)
    twin, _ = fly(settings, 0.5)
    sim.stepper.memory.cont[:] = np.nan      # starting values from which Newton cannot converge
    broken = sim.step(DT)
    assert broken.solver.retries == 1 and not broken.solver.failed
    o = twin.step(DT)
    assert broken.time == pytest.approx(o.time)
    assert np.linalg.norm(broken.position - o.position) < 1e-3
