"""Stability derivatives of the particle model (validation/derivatives.py): the trimmed glide has
no moment, the longitudinal and lateral motions do not couple (the kite is symmetric), a stable
aircraft's signs, the pitch derivatives agree with the trimmed glides' elevator slope, and a
dihedral adds the roll-sideslip coupling that strip theory gives."""
import dataclasses
import math

import numpy as np
import pytest

from kite_sim_ros.io.kite_files import load_kite
from kite_sim_ros.model.dynamics import SURF_CL
from kite_sim_ros.validation.derivatives import Derivatives

AIRSPEED = 25.0


@pytest.fixture(scope="module")
def thesis():
    return Derivatives("ap2_thesis", AIRSPEED)


def test_the_trimmed_glide_has_no_moment_and_symmetric_motions_do_not_couple(thesis):
    # roundoff of moments of ~100 N m from forces of ~400 N: 1e-12 of the scale
    assert np.abs(thesis.coefficients(thesis.moment())).max() < 1e-12
    step = 1e-3
    sideslip = thesis.coefficients(thesis.moment(beta=step) - thesis.moment(beta=-step))
    incidence = thesis.coefficients(thesis.moment(alpha=step) - thesis.moment(alpha=-step))
    roll_rate = thesis.coefficients(thesis.moment(rates=(step, 0, 0))
                                    - thesis.moment(rates=(-step, 0, 0)))
    assert abs(sideslip[1]) < 1e-12 * abs(sideslip[2])            # no pitch from sideslip
    assert np.abs(incidence[[0, 2]]).max() < 1e-12 * abs(incidence[1])   # no roll or yaw from α
    assert abs(roll_rate[1]) < 1e-12 * abs(roll_rate[0])


def test_a_stable_aircraft_with_the_models_control_signs(thesis):
    t = thesis.table()
    # damping in every axis, static stability in pitch and yaw
    assert t["Cl_p"] < 0 and t["Cm_q"] < 0 and t["Cn_r"] < 0
    assert t["Cm_alpha"] < 0 and t["Cn_beta"] > 0
    # docs/model.md §1: + aileron rolls left, + elevator pitches down, + rudder yaws left
    assert t["Cl_da"] < 0 and t["Cm_de"] < 0 and t["Cn_dr"] < 0


def test_the_pitch_derivatives_give_the_trimmed_glides_elevator_slope(thesis):
    """Trim is C_m = 0, so along the glides d(elevator)/d(alpha) = -C_m,alpha / C_m,de; the
    glides 1 m/s either side, trimmed on their own, differ by about half a degree of alpha."""
    t = thesis.table()
    slow = Derivatives("ap2_thesis", AIRSPEED - 1.0)
    fast = Derivatives("ap2_thesis", AIRSPEED + 1.0)
    slope = (fast.elevator - slow.elevator) / (fast.alpha - slow.alpha)
    # the secant over the glides against the tangent at the middle one: the tables' curvature
    assert -t["Cm_alpha"] / t["Cm_de"] == pytest.approx(slope, rel=0.01)


def test_a_dihedral_adds_the_roll_due_to_sideslip_of_strip_theory(thesis):
    """A straight tapered wing of dihedral Gamma: dC_l/dbeta = -C_L,alpha Gamma (1 + 2 lambda) /
    (6 (1 + lambda)) (Etkin & Reid, the strip integral of the lift the sideslip adds on each
    half). The model's two halves carry each half's lift at its centroid: the same integral."""
    kite = load_kite("ap2_thesis")
    gamma = math.radians(3.0)
    wing = dataclasses.replace(kite.wing, dihedral_deg=math.degrees(gamma))
    dihedral = Derivatives(dataclasses.replace(kite, name="ap2_dihedral", wing=wing), AIRSPEED)
    added = dihedral.table()["Cl_beta"] - thesis.table()["Cl_beta"]
    # the wing's lift slope, from the model's own lift: C_L of the halves per alpha
    lift_slope = _wing_lift_slope(thesis)
    taper = kite.wing.taper
    strip = -lift_slope * gamma * (1 + 2 * taper) / (6 * (1 + taper))
    assert added < 0
    assert added == pytest.approx(strip, rel=0.15)      # the halves' lumping, the tip's height


def _wing_lift_slope(d, step=1e-3):
    """dC_L/dalpha of the wing: its halves' lift across the flow, per the wing's area."""
    lift = []
    for sign in (1, -1):
        d.moment(alpha=sign * step)
        lift.append(d.last_surfaces[:2, SURF_CL].mean())
    return (lift[0] - lift[1]) / (2 * step)


def test_the_fins_factor_scales_its_yaw_stiffness_and_rudder_and_leaves_pitch_alone(thesis):
    """AeroCorrections.fin_dynamic_pressure_ratio: the fin's force and moment times η_v; the
    rudder's yaw is all fin, the weathercock stiffness the fin's part of it. The pitch moves
    only through the trim: the fin's own drag, above the cg, scales too and shifts the trim
    elevator by 0.02 deg at η_v 0.5, which moves C_n,dr by 2e-6 and C_m,alpha by 5e-4 of
    themselves."""
    kite = load_kite("ap2_thesis")
    models = {}
    for eta in (0.5, 0.75):
        corrections = dataclasses.replace(kite.corrections, fin_dynamic_pressure_ratio=eta)
        models[eta] = Derivatives(dataclasses.replace(kite, corrections=corrections), AIRSPEED)
    models[1.0] = thesis
    tables = {eta: model.table() for eta, model in models.items()}
    assert abs(math.degrees(models[0.5].elevator - thesis.elevator)) < 0.1
    assert tables[0.5]["Cn_dr"] == pytest.approx(0.5 * tables[1.0]["Cn_dr"], rel=1e-4)
    steps = [tables[0.75]["Cn_beta"] - tables[0.5]["Cn_beta"],
             tables[1.0]["Cn_beta"] - tables[0.75]["Cn_beta"]]
    assert steps[0] > 0 and steps[0] == pytest.approx(steps[1], rel=1e-3)
    assert tables[0.5]["Cm_alpha"] == pytest.approx(tables[1.0]["Cm_alpha"], rel=2e-3)
