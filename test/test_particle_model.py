"""The particle model of thesis §5.1: positions (eq 5.2), masses (eq 5.4), links."""
import numpy as np
import pytest
from scipy.optimize import linprog

from kite_sim_ros.io.kite_files import load_kite
from kite_sim_ros.model.geometry import (KITE_LINKS, mac_spanwise_station,
                                         mean_aerodynamic_chord)
from kite_sim_ros.model.mass import (fit_particle_masses, mass_fit_objective,
                                     particle_mass_properties)
from kite_sim_ros.model.particle_model import build_particle_model

# Thesis Table 5.3 (AP2): mass kg, x, y, z in F_B (m).
TABLE_5_3 = np.array([
    [4.218, 0.000, 0.000, 0.000],
    [2.713, 1.908, 0.000, 0.000],
    [11.429, 0.042, 1.283, 0.000],
    [11.429, 0.042, -1.283, 0.000],
    [2.416, -1.908, 0.000, 0.000],
    [0.807, -1.903, 0.000, -0.306]])
# Thesis Table 5.4, the particle model column.
TABLE_5_4_MODEL = {"mass": 33.012, "Ixx": 37.727, "Iyy": 21.722, "Izz": 59.298, "Ixz": 0.470}


@pytest.fixture(scope="module")
def ap2():
    kite = load_kite("ap2_thesis")
    return kite, build_particle_model(kite)


def test_mac_formulas_on_planforms_with_known_answers():
    # Rectangle: MAC is the chord, at a quarter of the full span; triangle: 2/3 c at b/6.
    assert mean_aerodynamic_chord(0.3, 1.0) == pytest.approx(0.3)
    assert mac_spanwise_station(2.0, 1.0) == pytest.approx(0.5)
    assert mean_aerodynamic_chord(0.3, 0.0) == pytest.approx(0.2)
    assert mac_spanwise_station(2.0, 0.0) == pytest.approx(2.0 / 6.0)


def test_ap2_positions_match_table_5_3(ap2):
    _, model = ap2
    # The table is printed to the millimetre.
    np.testing.assert_allclose(model.positions, TABLE_5_3[:, 1:], atol=0.6e-3)


def test_ap2_masses_match_table_5_3_within_one_percent(ap2):
    _, model = ap2
    np.testing.assert_allclose(model.masses, TABLE_5_3[:, 0], rtol=0.01)


def test_ap2_mass_properties_match_input_within_a_tenth_percent(ap2):
    kite, model = ap2
    total, inertia, cg = particle_mass_properties(model.masses, model.positions)
    target = kite.mass_properties
    assert total == pytest.approx(target.mass, rel=1e-3)
    for value, wanted in zip(inertia[[0, 1, 2, 4]], (target.Ixx, target.Iyy, target.Izz, target.Ixz)):
        assert value == pytest.approx(wanted, rel=1e-3)
    assert abs(inertia[3]) < 1e-4 and abs(inertia[5]) < 1e-4
    # The fin (m5) sits above the cg, so the model's cg rises: -7.5 mm, as the thesis found.
    assert cg[2] == pytest.approx(-7.5e-3, abs=0.2e-3)
    assert abs(cg[0]) < 1e-4 and abs(cg[1]) < 1e-6


def test_ap2_reproduces_the_thesis_particle_model(ap2):
    _, model = ap2
    total, inertia, _ = particle_mass_properties(model.masses, model.positions)
    got = {"mass": total, "Ixx": inertia[0], "Iyy": inertia[1], "Izz": inertia[2], "Ixz": inertia[4]}
    for name, wanted in TABLE_5_4_MODEL.items():
        assert got[name] == pytest.approx(wanted, abs=1.5e-3), name


def test_wing_particles_are_mirror_images(ap2):
    _, model = ap2
    m, p = model.masses, model.positions
    assert p[2, 1] == -p[3, 1] and p[2, 1] > 0          # m2 is the right wing (+y_B)
    assert np.array_equal(p[2, [0, 2]], p[3, [0, 2]])
    assert m[2] == m[3]
    assert np.all(p[[0, 1, 4, 5], 1] == 0.0)
    assert p[1, 0] == -p[4, 0] and p[1, 0] > 0           # m1 mirrors the HT ahead of the cg


def test_thirteen_links_make_a_rigid_framework(ap2):
    _, model = ap2
    pairs = {tuple(sorted(l)) for l in KITE_LINKS.tolist()}
    assert len(pairs) == 13
    assert pairs == {(0, 1), (0, 2), (0, 3), (0, 4), (1, 2), (1, 3), (2, 4), (3, 4),
                     (0, 5), (1, 5), (2, 5), (3, 5), (4, 5)}
    # Infinitesimal rigidity: the rigidity matrix of 6 particles in 3D has rank 3*6 - 6 = 12,
    # i.e. only the six rigid-body motions leave every link length unchanged.
    p = model.positions
    rigidity = np.zeros((13, 18))
    for row, (i, j) in enumerate(KITE_LINKS):
        d = p[i] - p[j]
        rigidity[row, 3 * i:3 * i + 3] = d
        rigidity[row, 3 * j:3 * j + 3] = -d
    assert np.linalg.matrix_rank(rigidity) == 12
    np.testing.assert_allclose(model.rest_lengths,
                               np.linalg.norm(p[KITE_LINKS[:, 0]] - p[KITE_LINKS[:, 1]], axis=1))


def test_fit_is_repeatable_and_no_worse_than_the_thesis_masses(ap2):
    kite, model = ap2
    again = fit_particle_masses(model.positions, kite.mass_properties)
    np.testing.assert_array_equal(again, model.masses)
    thesis = mass_fit_objective(TABLE_5_3[:, 0], model.positions, kite.mass_properties)
    assert mass_fit_objective(model.masses, model.positions, kite.mass_properties) <= thesis


def _best_attainable_error(positions, target):
    """Smallest worst-case relative error of M, Ixx, Iyy, Izz, Ixz over all masses in the
    thesis bounds with the cg on the x axis (xcg = 0) and m2 = m3: a linear programme."""
    x, y, z = positions.T
    rows = np.array([np.ones(6) / target.mass, (y**2 + z**2) / target.Ixx,
                     (x**2 + z**2) / target.Iyy, (x**2 + y**2) / target.Izz, x * z / target.Ixz])
    a_ub = np.vstack([np.hstack([rows, -np.ones((5, 1))]), np.hstack([-rows, -np.ones((5, 1))])])
    b_ub = np.r_[np.ones(5), -np.ones(5)]
    a_eq = np.array([[*x, 0.0], [0, 0, 1, -1, 0, 0, 0]])
    res = linprog(np.r_[np.zeros(6), 1.0], A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=[0.0, 0.0],
                  bounds=[(target.mass / 100, target.mass)] * 6 + [(0, None)])
    assert res.success
    return res.x[-1]


def test_sgs136_fit_is_as_good_as_its_geometry_allows():
    kite = load_kite("sgs136")
    model = build_particle_model(kite)
    target = kite.mass_properties
    total, inertia, cg = particle_mass_properties(model.masses, model.positions)
    errors = np.abs(np.array([total / target.mass, inertia[0] / target.Ixx, inertia[1] / target.Iyy,
                              inertia[2] / target.Izz, inertia[4] / target.Ixz]) - 1.0)
    bound = _best_attainable_error(model.positions, target)
    # With 4 deg of dihedral the wing particles sit 0.21 m above the cg: Ixx + Iyy - Izz = 2 sum
    # m z^2 and Ixz = sum m x z then ask incompatible things of m2, m3 and m5, and no six masses
    # match every input within 0.5 %. The eq 5.4 fit must stay within that bound.
    assert bound > 0.005
    assert errors.max() <= bound
    assert abs(cg[0]) < 0.01 and abs(cg[1]) < 1e-6
