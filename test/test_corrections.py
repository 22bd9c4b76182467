"""The physics beyond the thesis (docs/model.md §3.8): Glauert's flap factor, the tail's
downwash, its dynamic pressure and the non-lifting parts' drag, each as its equation says and
each moving the trimmed glide the way physics says; all off by default (the thesis' kites fly
bit for bit as before: test_flight_reference.py)."""
import dataclasses
import math

import numpy as np
import pytest

from kite_sim_ros.io.kite_files import load_kite
from kite_sim_ros.model.aero_forces import (flap_angle, parasite_drag, tail_downwash_angle,
                                            thin_aerofoil_flap_factor)
from kite_sim_ros.model.kite import AeroCorrections
from kite_sim_ros.sim.initial_state import InitialState
from kite_sim_ros.sim.simulator import Simulator


def test_glauerts_flap_factor_has_its_closed_form_and_limits():
    # f = 1/2: θ = π/2, τ = 1 - (π/2 - 1)/π = 1/2 + 1/π
    assert thin_aerofoil_flap_factor(0.5) == pytest.approx(0.5 + 1.0 / math.pi, rel=1e-12)
    assert thin_aerofoil_flap_factor(0.24) == pytest.approx(0.597, abs=1e-3)   # the AP2 elevator
    assert thin_aerofoil_flap_factor(1e-9) < 1e-4 and thin_aerofoil_flap_factor(1 - 1e-12) > 0.9999
    # for small chords it grows as (4/π) sqrt(f), far above the flat plate's f
    f = 0.01
    assert thin_aerofoil_flap_factor(f) == pytest.approx(4.0 / math.pi * math.sqrt(f), rel=0.01)


def test_a_flap_angle_is_the_flat_plate_unless_the_thin_aerofoil_is_asked_for():
    from kite_sim_ros.model.aero_forces import control_surface_angle
    d = math.radians(10.0)
    assert flap_angle(d, 0.24, 0.0, 1.0) == control_surface_angle(d, 0.24)
    assert flap_angle(d, 0.24, 0.6, 0.8) == pytest.approx(0.48 * d)
    assert flap_angle(-d, 0.24, 0.6, 1.0) == -flap_angle(d, 0.24, 0.6, 1.0)      # odd


def test_downwash_is_the_far_field_of_an_elliptic_wing():
    assert tail_downwash_angle(1.0, 1.0, 9.9) == pytest.approx(2.0 / (math.pi * 9.9))
    assert tail_downwash_angle(1.0, 0.0, 9.9) == 0.0
    assert tail_downwash_angle(-0.5, 1.0, 9.9) < 0.0                  # upwash below zero lift


def test_parasite_drag_opposes_the_motion_through_the_air_with_half_rho_v2_cds():
    force = np.zeros(3)
    v_a = np.array([-20.0, 5.0, 3.0])                                  # air relative to the kite
    parasite_drag(v_a, 1.2, 0.04, force)
    speed = np.linalg.norm(v_a)
    assert np.linalg.norm(force) == pytest.approx(0.5 * 1.2 * speed ** 2 * 0.04)
    assert np.allclose(force / np.linalg.norm(force), v_a / speed)    # along the apparent wind


def _glides(kite, airspeeds=(16.0, 24.0, 32.0)):
    sim = Simulator(kite, tether=None)
    out = []
    for v in airspeeds:
        obs = sim.reset(InitialState(trim_airspeed=v))
        out.append((obs.angle_of_attack, sim.trim_elevator, obs.lift_to_drag))
    return np.array(out)


@pytest.fixture(scope="module")
def thesis():
    return load_kite("ap2_thesis")


@pytest.fixture(scope="module")
def thesis_glides(thesis):
    return _glides(thesis)


def _slope(glides):
    return np.polyfit(glides[:, 0], glides[:, 1], 1)[0]


def test_downwash_and_a_thin_aerofoil_elevator_soften_the_trim_slope(thesis, thesis_glides):
    """dδe/dα = -Cm_α/Cm_δe: downwash lowers |Cm_α|, a stronger elevator raises |Cm_δe|; each
    alone and both together take the slope towards the flight's -0.9 rad/rad."""
    downwash = dataclasses.replace(thesis, corrections=AeroCorrections(tail_downwash=1.0))
    elevator = dataclasses.replace(thesis, ht=dataclasses.replace(
        thesis.ht, control=dataclasses.replace(thesis.ht.control, flap_model="thin_aerofoil")))
    both = dataclasses.replace(elevator, corrections=AeroCorrections(tail_downwash=1.0))
    s0, s_dw, s_el, s_both = (_slope(g) for g in (
        thesis_glides, _glides(downwash), _glides(elevator), _glides(both)))
    assert s0 < -3.0                                   # the thesis' AP2: -3.2
    assert s0 < s_dw < 0.0 and s0 < s_el < 0.0 and max(s_dw, s_el) < s_both < -0.5
    # the elevator alone moves no α at a given airspeed: the same glides, trimmed by less
    assert np.allclose(_glides(elevator)[:, 0], thesis_glides[:, 0], atol=1e-6)


def test_parasite_drag_lowers_the_glide_ratio_most_where_the_lift_is_least(thesis, thesis_glides):
    draggy = _glides(dataclasses.replace(thesis, corrections=AeroCorrections(
        parasite_drag_area=0.04)))
    loss = 1.0 - draggy[:, 2] / thesis_glides[:, 2]
    assert np.all(loss > 0.0) and loss[0] < loss[1] < loss[2]        # 16, 24, 32 m/s
    # at 32 m/s, C_D,p = 0.04 / 3.05 against the model's ~0.015: L/D falls by about half
    assert 0.3 < loss[2] < 0.6


def test_the_tail_dynamic_pressure_ratio_scales_the_tail_s_force_and_moment_only(thesis):
    """η_t scales the HT's lift, drag and moment couple and nothing else: the kite's aerodynamic
    forces are linear in it, m0, m2, m3 and m5 untouched."""
    from kite_sim_ros.model.dynamics import N_KITE, kite_air_forces, make_workspace
    sim = Simulator(thesis, tether=None)
    sim.reset(InitialState(trim_airspeed=20.0))
    sim.step(0.02)                                      # the trim elevator in the inputs
    n_p = sim.n_particles
    pos = sim.stepper.y[:3 * n_p].reshape(n_p, 3)
    vel = sim.stepper.y[3 * n_p:6 * n_p].reshape(n_p, 3)
    forces = []
    for eta in (1.0, 0.8, 0.6):                         # one state, three tails
        w = make_workspace(0)
        w.forces[:, :] = 0.0
        kite_air_forces(pos, vel, n_p - N_KITE, sim._inputs, sim.model._replace(tail_q_ratio=eta),
                        w)
        forces.append(w.forces[n_p - N_KITE:].copy())
    first, second = forces[0] - forces[1], forces[1] - forces[2]
    assert np.abs(first[4]).max() > 1.0                        # the tail's own particle moves
    assert np.allclose(first, second, rtol=1e-6, atol=1e-6)    # linear in η_t
    assert np.abs(first[[0, 2, 3, 5]]).max() < 1e-9            # the wing, fin and m0: untouched
