"""The rigid-wing particle system of a kite: six particles, their masses and 13 links (§5.1)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import KITE_LINKS, PARTICLE_NAMES, link_rest_lengths, particle_positions
from .kite import KiteDefinition
from .mass import INERTIA_NAMES, BasinHoppingSettings, fit_particle_masses, particle_mass_properties


@dataclass(frozen=True)
class ParticleModel:
    """Particles m0..m5 in the body frame F_B (FRD, origin at the cg) and their links."""
    names: tuple
    masses: np.ndarray        # (6,) kg
    positions: np.ndarray     # (6, 3) m
    links: np.ndarray         # (13, 2) particle indices
    rest_lengths: np.ndarray  # (13,) m


def assemble_particle_model(kite: KiteDefinition, masses: np.ndarray) -> ParticleModel:
    """The particle model of a kite for given masses (positions from eq 5.2)."""
    positions = particle_positions(kite)
    return ParticleModel(PARTICLE_NAMES, np.asarray(masses, dtype=float), positions, KITE_LINKS,
                         link_rest_lengths(positions))


def build_particle_model(kite: KiteDefinition,
                         settings: BasinHoppingSettings = BasinHoppingSettings()) -> ParticleModel:
    """Positions from eq 5.2 and masses fitted by eq 5.4."""
    masses = fit_particle_masses(particle_positions(kite), kite.mass_properties, settings)
    return assemble_particle_model(kite, masses)


def mass_property_comparison(kite: KiteDefinition, model: ParticleModel) -> dict:
    """Input versus particle-model mass properties, as thesis Table 5.4."""
    total, inertia, cg = particle_mass_properties(model.masses, model.positions)
    target = kite.mass_properties
    table = {"mass": {"input": target.mass, "model": float(total)}}
    for name, value in zip(INERTIA_NAMES, inertia):
        table[name] = {"input": getattr(target, name), "model": float(value)}
    table["cg"] = {"input": [0.0, 0.0, 0.0], "model": [float(c) for c in cg]}
    return table
