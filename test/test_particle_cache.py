"""The particle model cache: keyed on the definition's content, robust to bad cache files."""
import dataclasses
import os

import numpy as np

from kite_sim_ros.io.kite_files import load_kite
from kite_sim_ros.sim.particle_cache import load_particle_model


def test_second_load_comes_from_the_cache_with_the_same_masses(tmp_path):
    kite = load_kite("ap2_thesis")
    first, cached_first = load_particle_model(kite, directory=tmp_path)
    second, cached_second = load_particle_model(kite, directory=tmp_path)
    assert (cached_first, cached_second) == (False, True)
    np.testing.assert_array_equal(first.masses, second.masses)


def test_a_changed_definition_is_refitted(tmp_path):
    kite = load_kite("ap2_thesis")
    load_particle_model(kite, directory=tmp_path)
    heavier = dataclasses.replace(kite, mass_properties=dataclasses.replace(
        kite.mass_properties, mass=40.0))
    model, cached = load_particle_model(heavier, directory=tmp_path)
    assert not cached
    assert model.masses.sum() > 34.0


def test_corrupt_cache_file_is_refitted_not_trusted(tmp_path):
    kite = load_kite("ap2_thesis")
    reference, _ = load_particle_model(kite, directory=tmp_path)
    (path,) = tmp_path.glob("particles-ap2_thesis-*.json")
    path.write_text('{"key": "')
    model, cached = load_particle_model(kite, directory=tmp_path)
    assert not cached
    np.testing.assert_array_equal(model.masses, reference.masses)


def test_unwritable_cache_still_gives_a_model(tmp_path):
    blocked = tmp_path / "file-not-dir"
    blocked.write_text("")
    model, cached = load_particle_model(load_kite("ap2_thesis"), directory=blocked / "sub")
    assert not cached and model.masses.sum() > 33.0
    assert os.path.isfile(blocked)


def test_the_cache_key_follows_the_mass_and_geometry_not_the_aerodynamics():
    """A calibration of the aerodynamics keeps the fitted particles; a new mass refits them."""
    import dataclasses
    from kite_sim_ros.io.kite_files import load_kite
    from kite_sim_ros.model.kite import AeroCorrections
    from kite_sim_ros.model.mass import BasinHoppingSettings
    from kite_sim_ros.sim.particle_cache import definition_key
    kite, fit = load_kite("ap2_thesis"), BasinHoppingSettings()
    aero = dataclasses.replace(
        kite, corrections=AeroCorrections(tail_downwash=1.0),
        ht=dataclasses.replace(kite.ht, incidence_deg=2.0, control=dataclasses.replace(
            kite.ht.control, flap_model="thin_aerofoil", effectiveness=0.8)))
    assert definition_key(aero, fit) == definition_key(kite, fit)
    heavier = dataclasses.replace(kite, mass_properties=dataclasses.replace(
        kite.mass_properties, mass=36.8))
    assert definition_key(heavier, fit) != definition_key(kite, fit)
    longer = dataclasses.replace(kite, ht=dataclasses.replace(kite.ht, span=1.5))
    assert definition_key(longer, fit) != definition_key(kite, fit)
