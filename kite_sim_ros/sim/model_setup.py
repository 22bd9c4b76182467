"""Turn a kite definition, environment, tether and winch into the arrays the equations take."""
from __future__ import annotations

import math

import numpy as np

from ..io.aero_files import surface_table
from ..model.aero_forces import (fuselage_form_factor, fuselage_wetted_area,
                                 thin_aerofoil_flap_factor)
from ..model.atmosphere import Environment
from ..model.dynamics import GRAVITY, ModelArrays, WindField
from ..model.geometry import geometric_aspect_ratio, mean_aerodynamic_chord, planform_area
from ..model.kite import KiteDefinition
from ..model.particle_model import ParticleModel
from ..model.ground import GroundContact
from ..model.tether import TetherParameters
from ..model.winch import WinchParameters

LINK_STIFFNESS = 5e7   # N/m (thesis §5.1.2)
LINK_DAMPING = 100.0   # N s/m
X_WIND = np.array([1.0, 0.0, 0.0])   # the environment's wind blows along x_W (docs/model.md §4)


def floats(values) -> tuple:
    """Values as a tuple of Python floats: the form ModelArrays' per-surface numbers take."""
    return tuple(float(v) for v in values)


def wind_field(environment: Environment) -> WindField:
    """The environment's wind profile as the model carries it, blowing along x_W."""
    profile, z_ref, z0, alpha, k = environment.profile_parameters()
    return WindField(v_ref=environment.v_ref, direction=floats(X_WIND), profile=profile,
                     z_ref=z_ref, z0=z0, alpha=alpha, k_profile=k)


def build_model_arrays(kite: KiteDefinition, particles: ParticleModel, environment: Environment,
                       tether: TetherParameters | None, winch: WinchParameters,
                       ground: GroundContact = GroundContact(),
                       link_stiffness: float = LINK_STIFFNESS,
                       link_damping: float = LINK_DAMPING) -> ModelArrays:
    """The constant part of the equations of motion; tether None is free flight."""
    tables = np.stack([surface_table(kite, s).coefficients() for s in kite.SURFACES])
    wing, ht, vt = kite.wing, kite.ht, kite.vt
    half_wing = planform_area(wing) / 2.0
    mac = [mean_aerodynamic_chord(s.root_chord, s.taper) for s in (wing, wing, ht, vt)]
    incidence = [math.radians(s.incidence_deg) for s in (wing, wing, ht, vt)]
    flaps = [s.control.chord_pct / 100.0 for s in (wing, wing, ht, vt)]
    corrections = kite.corrections
    tau = [thin_aerofoil_flap_factor(f) if s.control.flap_model == "thin_aerofoil" else 0.0
           for f, s in zip(flaps, (wing, wing, ht, vt))]
    if kite.fuselage is not None:
        f = kite.fuselage
        fuselage = (fuselage_wetted_area(f.top_area, f.side_area),
                    fuselage_form_factor(f.length, f.max_diameter), f.length)
    else:
        fuselage = (0.0, 1.0, 1.0)
    t = tether or TetherParameters()
    return ModelArrays(
        n_segments=tether.segments if tether is not None else 0,
        kite_masses=np.array(particles.masses, dtype=float),
        links=np.ascontiguousarray(particles.links, dtype=np.int64),
        rest_lengths=np.array(particles.rest_lengths, dtype=float),
        link_stiffness=float(link_stiffness), link_damping=float(link_damping),
        tether_diameter=t.diameter, tether_density=t.density,
        tether_drag_coefficient=t.drag_coefficient, tether_unit_stiffness=t.unit_stiffness,
        tether_unit_damping=t.unit_damping,
        tables=np.ascontiguousarray(tables),
        surface_area=floats([half_wing, half_wing, planform_area(ht), planform_area(vt)]),
        surface_chord=floats(mac), surface_incidence=floats(incidence),
        flap_fraction=floats(flaps), flap_tau=floats(tau),
        flap_effectiveness=floats([s.control.effectiveness for s in (wing, wing, ht, vt)]),
        tail_downwash=corrections.tail_downwash,
        wing_aspect_ratio=geometric_aspect_ratio(wing, is_fin=False),
        tail_q_ratio=corrections.tail_dynamic_pressure_ratio,
        fin_q_ratio=corrections.fin_dynamic_pressure_ratio,
        parasite_drag_area=corrections.parasite_drag_area,
        dihedral=math.radians(wing.dihedral_deg),
        fuselage_wetted_area=fuselage[0], fuselage_form_factor=fuselage[1],
        fuselage_length=fuselage[2],
        wind=wind_field(environment), rho_0=environment.rho_0, gravity=GRAVITY,
        winch=winch.packed(),
        ground=np.array(ground.packed()))
